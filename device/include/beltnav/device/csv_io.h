// CSV in and out of beltnav: export of raw recorded samples with units in the column names,
// and import of third-party IMU walks whose header names each column's quantity and unit.
// A plain C++ interface (no Qt), for the GUI and beltnav-cli alike.
#pragma once

#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "beltnav/core/sensor_model.h"
#include "beltnav/core/types.h"

namespace beltnav::device {

struct CsvExportSettings {
    core::SensorScales scales;  ///< raw LSB -> SI (datasheet scales unless told otherwise)
    bool raw_columns = false;   ///< also write acc_x_lsb ... gyr_z_lsb, temp_lsb
    int precision = 9;          ///< significant digits of the SI columns
};

/// Columns: t_s, acc_x_mps2, acc_y_mps2, acc_z_mps2, gyr_x_radps, gyr_y_radps, gyr_z_radps,
/// temp_degc [, acc_x_lsb, ..., temp_lsb]. One row per sample.
void writeSamplesCsv(std::ostream& out, std::span<const core::RawSample> samples,
                     const CsvExportSettings& settings = {});
/// writeSamplesCsv() into `path`, saved whole (saveFile(): a failure leaves an old file as it
/// was). False with `error` set to "cannot write PATH: why".
bool exportSamplesCsv(const std::string& path, std::span<const core::RawSample> samples,
                      const CsvExportSettings& settings = {}, std::string* error = nullptr);

/// Told now and then how much of a long job is done (a fraction, 0 to 1, rising); returning
/// false cancels the job, which then fails with the message "cancelled". Called on the thread
/// doing the job.
using ProgressCallback = std::function<bool(double fraction)>;

/// What an import found besides the samples.
struct CsvImportReport {
    std::size_t rows = 0;
    std::vector<std::string> ignored_columns;  ///< columns of quantities beltnav does not use
    bool has_temperature = false;
};

/// Reads an IMU CSV. The header names every column as <quantity>_<unit>:
///   time:         t, time, timestamp          with s, ms or us
///   acceleration: acc_x|y|z, accel_x|y|z       with mps2 or g (1 g = 9.80665 m/s²)
///   angular rate: gyr_x|y|z, gyro_x|y|z        with radps, dps or degps
///   temperature:  temp, temperature            with degc (optional)
/// Columns in raw counts (`_lsb`, as the exporter writes them) are ignored.
/// in any order; other columns are ignored (listed in the report). Fails with a message
/// naming the column or line for an unknown unit, a missing or repeated column, a bad or
/// non-finite number (nan, inf, or out of range in SI) or a time that goes back. A UTF-8 byte
/// order mark, CRLF line ends and a '+' before a number are accepted. Output is SI, times in
/// seconds as written. `progress`, if given, is told the fraction of the stream read every few
/// thousand lines (of a stream that can seek; others report 0 until the end) and may cancel;
/// `samples` is untouched then.
bool readImuCsv(std::istream& in, std::vector<core::ImuSample>& samples, std::string* error,
                CsvImportReport* report = nullptr, const ProgressCallback& progress = {});
bool importImuCsv(const std::string& path, std::vector<core::ImuSample>& samples,
                  std::string* error, CsvImportReport* report = nullptr,
                  const ProgressCallback& progress = {});

/// The samples' rate (Hz): one over the median interval between consecutive times, so a gap
/// or a burst does not move it. 0 for fewer than two samples or a median interval ≤ 0.
double medianSampleRate_hz(std::span<const core::ImuSample> samples);

}  // namespace beltnav::device
