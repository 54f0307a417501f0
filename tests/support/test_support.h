// Helpers shared by the beltnav test suites: data locations, tolerance compares and a reader
// for the real lower-back walks in ../shared/data/mobgap-lowerback.
#pragma once

#include <QString>
#include <QStringList>
#include <QTest>
#include <functional>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/types.h"

namespace beltnav::test {

/// ../shared/data beside the source tree (fixed at configure time).
QString sharedDataDir();
/// ../shared/data/mobgap-lowerback; fails the calling test when it is missing.
QString mobgapDir();
/// A folder for files a test run leaves for people to look at (screenshots, reports).
QString testOutputDir();
/// Qt's test mode (settings and data under ~/.qttest, away from the user's) with nothing left
/// from an earlier run of this test: its settings cleared, its data and cache folders removed.
/// A plan, a port or recordings kept by the last run would otherwise reach this one's first
/// walk (an earlier run's start heading turned the next run's walks).
void startWithAFreshProfile();
/// The repository's tests/data folder.
QString testDataDir();

/// One reference walking bout of a real recording (INDIP reference system).
struct RealBout {
    double start_s = 0.0;
    double end_s = 0.0;
    double length_m = 0.0;
    double speed_mps = 0.0;
    std::vector<double> initial_contacts_s;
    std::vector<double> turn_angles_deg;
};

/// A real recording with its reference.
struct RealWalk {
    QString name;
    double rate_hz = 0.0;
    double height_m = 0.0;
    double sensor_height_m = 0.0;
    std::vector<core::ImuSample> samples;
    std::vector<RealBout> bouts;
};

/// The CSV recordings of the mobgap folder, sorted by name (full paths).
QStringList mobgapRecordings();
/// Reads NAME.csv and NAME.truth.json; returns false (with a message in `error`) on failure.
bool loadRealWalk(const QString& csv_path, RealWalk& walk, QString* error = nullptr);

/// Writes `rows` samples at 100 Hz as an IMU CSV (t_s, acc_*_mps2, gyr_*_radps): gravity on x
/// with a slow sway, the rest constant. For tests of long imports (720,000 rows: two hours,
/// some 44 MB). False when the file cannot be written.
bool writeLongImuCsv(const QString& path, int rows);

/// How far a solved calibration is from the unit's true one, in the figures the calibration
/// tests bound (the same arithmetic for the capture, the wizard and `beltnav-cli calibrate`).
struct CalibrationErrors {
    double accel_inv_a_rel = 0.0;  ///< ‖ΔA⁻¹‖F / ‖A⁻¹‖F of the accelerometer
    double accel_bias_mg = 0.0;    ///< |Δ total accel bias| at `operating_degc` (mg)
    double gyro_scale_rel = 0.0;   ///< worst |diag(A⁻¹) / diag(A⁻¹ true) − 1| of the gyro
    /// Worst per-axis gyro temperature-bias error over the solved range, 21 points (°/s).
    double gyro_temperature_bias_dps = 0.0;
};
CalibrationErrors calibrationErrors(const core::Calibration& got, const core::Calibration& truth,
                                    double operating_degc);

/// Runs `write` with the process's file size limit (RLIMIT_FSIZE) lowered to `limit_bytes`,
/// as a disk that fills up after that many bytes of a file, and returns what it returns. A
/// write beyond the limit fails with EFBIG (SIGXFSZ is ignored meanwhile). When the limit
/// cannot be set, true: a caller that expects a failure then fails.
bool underFileSizeLimit(long limit_bytes, const std::function<bool()>& write);

}  // namespace beltnav::test

/// QCOMPARE with an absolute tolerance; prints both values and the difference on failure.
#define BELTNAV_COMPARE_NEAR(actual, expected, tolerance)                            \
    do {                                                                             \
        const double bn_a_ = static_cast<double>(actual);                            \
        const double bn_e_ = static_cast<double>(expected);                          \
        const double bn_t_ = static_cast<double>(tolerance);                         \
        if (!(std::abs(bn_a_ - bn_e_) <= bn_t_)) {                                   \
            QFAIL(qPrintable(QStringLiteral("%1 = %2, expected %3 ± %4 (off by %5)") \
                                 .arg(QStringLiteral(#actual))                       \
                                 .arg(bn_a_, 0, 'g', 10)                             \
                                 .arg(bn_e_, 0, 'g', 10)                             \
                                 .arg(bn_t_, 0, 'g', 4)                              \
                                 .arg(bn_a_ - bn_e_, 0, 'g', 4)));                   \
        }                                                                            \
    } while (false)
