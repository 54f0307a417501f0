// Imports a third-party IMU walk (SI samples, e.g. from device::importImuCsv) as a beltnav
// recording, so the workstation replays it like a session of its own belt module. The samples
// are quantised with the belt's datasheet scales and clipped to its ranges, which is what the
// module would have sent had it worn the same motion; the header says so and carries an
// identity calibration, since the source data are already calibrated SI.
#pragma once

#include <QString>
#include <cstddef>
#include <span>

#include "beltnav/core/sensor_model.h"
#include "beltnav/core/types.h"
#include "beltnav/device/csv_io.h"
#include "beltnav/device/recording.h"

namespace beltnav::device {

struct ImuImportSettings {
    core::SensorScales scales;  ///< SI -> LSB (datasheet scales unless told otherwise)
    /// Die temperature (°C) written when a sample has none (NaN temperature).
    double temperature_degc = 25.0;
    /// ADXL345 full resolution at ±16 g: 13-bit counts, −4096..4095.
    int accel_limit_lsb = 4095;
    /// ITG3200: 16-bit counts (±2000 °/s is ±28750 LSB; the register saturates at ±32767).
    int gyro_limit_lsb = 32767;
    QString source;  ///< where the samples came from, for the header notes
    QString software = QStringLiteral("beltnav");
};

struct ImuImportReport {
    std::size_t samples = 0;
    double duration_s = 0.0;
    double sample_rate_hz = 0.0;  ///< median rate of the sample times, 0 if fewer than 2
    /// The source's first sample time (s). A recording's time line starts at its first sample,
    /// so what a replay or `track` finds in it is this much earlier than in the source.
    double first_t_s = 0.0;
    /// Axis readings beyond the belt's range, written at its limit.
    std::size_t clipped_accel = 0;
    std::size_t clipped_gyro = 0;
    /// Largest quantisation error over the readings that were not clipped.
    double max_accel_error_mps2 = 0.0;
    double max_gyro_error_radps = 0.0;
};

/// Writes `samples` (times strictly ascending, s) to `path` as a recording. Sequence numbers
/// go on one a sample, and across a gap in time by the samples it held, so every reader
/// places every sample at its time. False with a message when there is nothing to write, a
/// sample is not finite, a time repeats, goes back, is negative or is beyond 1e12 s, or the file
/// cannot be written; a partial file is removed. `progress`, if given, is told the fraction of
/// samples written and may cancel: the message is then "cancelled" and no file is left.
bool writeImportedRecording(const QString& path, std::span<const core::ImuSample> samples,
                            const ImuImportSettings& settings, ImuImportReport* report = nullptr,
                            QString* error = nullptr, const ProgressCallback& progress = {});

/// True when `header` is one writeImportedRecording() wrote (its notes say so): the samples are
/// SI readings already calibrated at their source, so a calibration file applied on top of
/// them calibrates them twice.
bool isImportedFromSi(const RecordingHeader& header);

/// Reads an IMU CSV (device::importImuCsv: SI, units in the column names) and writes it as a
/// recording with writeImportedRecording(). False with a message naming the file for an
/// unreadable CSV or a failed write; nothing is left at `recording_path` then. `progress`,
/// if given, is told the fraction done (reading the CSV is the first 80 %, writing the
/// recording the rest) and may cancel: false then with a message ending in "cancelled", and
/// nothing at `recording_path`.
bool importCsvAsRecording(const QString& csv_path, const QString& recording_path,
                          const ImuImportSettings& settings, ImuImportReport* report = nullptr,
                          QString* error = nullptr, bool* csv_has_temperature = nullptr,
                          const ProgressCallback& progress = {});

}  // namespace beltnav::device
