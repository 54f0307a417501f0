// The calibration file: a versioned JSON document (docs/calibration-file.md) holding a
// core::Calibration with the device it belongs to, who made it and when, the valid temperature
// range and the quality figures. Reading checks every field and says what is wrong, so a bad
// file never replaces the calibration in effect.
#pragma once

#include <QByteArray>
#include <QDateTime>
#include <QString>
#include <cstdint>
#include <optional>
#include <vector>

#include "beltnav/core/calibration.h"

namespace beltnav::device {

/// What the calibration session measured about its own fit (kept with the parameters).
struct CalibrationQuality {
    QString verdict;  ///< "pass", "warn", "fail" or empty when unknown
    QString reason;
    bool temperature_calibrated = false;  ///< false: bias only (temperature step skipped)
    double accel_rms_residual_mg = core::kNaN;
    double accel_condition = core::kNaN;
    std::vector<double> pose_residual_mg;
    QString leave_one_out;  ///< the leave-one-out finding, for people
    double gyro_rms_residual_dps = core::kNaN;
    double gyro_condition = core::kNaN;
    std::vector<double> rate_residual_dps;
};

struct CalibrationFile {
    static constexpr int kSchemaVersion = 1;
    static constexpr const char* kFormat = "beltnav-calibration";

    core::Calibration calibration;
    std::uint32_t device_serial = 0;
    QString firmware;  ///< "1.0.0"
    QDateTime created_utc;
    QString operator_name;
    CalibrationQuality quality;
};

/// Indented JSON (compact when `compact`). Non-finite quality figures are written as null.
QByteArray toJson(const CalibrationFile& file, bool compact = false);
/// nullopt with a message naming the field and the problem for malformed JSON, a missing or
/// mistyped field, a non-finite number, an unusable (e.g. singular) calibration, or a schema
/// version newer than this build reads.
std::optional<CalibrationFile> parseCalibrationFile(const QByteArray& json, QString* error);
std::optional<CalibrationFile> readCalibrationFile(const QString& path, QString* error);
/// Atomic write (saveFile(): the old file survives a failure, a device node stays one). False with
/// a message when the file cannot be written or the calibration is unusable.
bool writeCalibrationFile(const QString& path, const CalibrationFile& file, QString* error);
/// The blob stored on the module: compact JSON without the quality figures (fits
/// kMaxCalibrationBytes).
QByteArray deviceBlob(const CalibrationFile& file);
/// One line naming a calibration for a report: "none: datasheet scales, no bias correction"
/// for the identity, else what the file knows of itself, each part only when known, e.g.
/// "module 5EB17000, made 2026-05-01 08:15 UTC by R. Tester, temperature-compensated 10 to 45 °C,
/// verdict pass". `note` (e.g. where it came from) goes first when given.
QString describeCalibration(const CalibrationFile& file, const QString& note = {});

}  // namespace beltnav::device
