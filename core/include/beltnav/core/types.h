// Basic value types shared by every beltnav::core algorithm. SI units throughout core/.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace beltnav::core {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Standard gravity (m/s²), the magnitude the simulator uses for the Earth's field.
inline constexpr double kStandardGravity_mps2 = 9.80665;
/// The paper's 1 g zero-crossing level for step detection (m/s²).
inline constexpr double kPaperGravity_mps2 = 9.81;
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One calibrated inertial sample in the sensor (body) frame.
struct ImuSample {
    double t_s = 0.0;                ///< sample time (s), monotonic, from the caller
    Vec3 accel_mps2 = Vec3::Zero();  ///< specific force (m/s²), gravity included
    Vec3 gyro_radps = Vec3::Zero();  ///< angular rate (rad/s)
    double temperature_degc = kNaN;  ///< die temperature (°C), NaN when unknown
};

/// One raw sample as the belt module reports it, in sensor LSB.
struct RawSample {
    double t_s = 0.0;                       ///< sample time (s)
    std::int16_t accel_lsb[3] = {0, 0, 0};  ///< ADXL345 output, full-resolution mode
    std::int16_t gyro_lsb[3] = {0, 0, 0};   ///< ITG3200 output
    std::int16_t temperature_lsb = 0;       ///< ITG3200 die temperature register
};

/// Wraps an angle to (-π, π].
inline double wrapAngle_rad(double a_rad) {
    // Already in range (most calls: roll, pitch, a heading short of half a turn): remainder()
    // would return it unchanged (n = 0; at +π the tie rounds to the even 0), so skip the call.
    if (a_rad > -kPi && a_rad <= kPi)
        return a_rad;
    const double r = std::remainder(a_rad, 2.0 * kPi);
    return r <= -kPi ? r + 2.0 * kPi : r;
}

}  // namespace beltnav::core
