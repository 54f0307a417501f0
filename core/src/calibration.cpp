// Calibration value type: applying eq. (5)/(6) and checking a calibration before it is used.
#include "beltnav/core/calibration.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace beltnav::core {

const char* toString(FitStatus status) {
    switch (status) {
        case FitStatus::kOk:
            return "ok";
        case FitStatus::kTooFewSamples:
            return "too few samples";
        case FitStatus::kTooNarrowSpan:
            return "temperature span too narrow";
        case FitStatus::kDegenerate:
            return "degenerate inputs";
        case FitStatus::kNonFiniteInput:
            return "non-finite input";
    }
    return "unknown";
}

bool Calibration::operator==(const Calibration& o) const {
    return scales == o.scales && accel_inv_a == o.accel_inv_a &&
           accel_bias_mps2 == o.accel_bias_mps2 && accel_temperature == o.accel_temperature &&
           gyro_inv_a == o.gyro_inv_a && gyro_temperature == o.gyro_temperature &&
           temperature_ref_degc == o.temperature_ref_degc &&
           temperature_min_degc == o.temperature_min_degc &&
           temperature_max_degc == o.temperature_max_degc;
}

double Calibration::tauDegc(double temperature_degc) const {
    if (std::isnan(temperature_degc)) {
        return 0.0;
    }
    // std::clamp needs lo <= hi; an inverted range is refused by validate() but must not be UB.
    const double lo = std::min(temperature_min_degc, temperature_max_degc);
    const double hi = std::max(temperature_min_degc, temperature_max_degc);
    return std::clamp(temperature_degc, lo, hi) - temperature_ref_degc;
}

Vec3 Calibration::applyAccel(const Vec3& accel_mps2, double temperature_degc) const {
    const double tau = tauDegc(temperature_degc);
    return accel_inv_a * (accel_mps2 - accel_temperature.at(tau) - accel_bias_mps2);
}

Vec3 Calibration::applyGyro(const Vec3& gyro_radps, double temperature_degc) const {
    const double tau = tauDegc(temperature_degc);
    return gyro_inv_a * (gyro_radps - gyro_temperature.at(tau));
}

ImuSample Calibration::apply(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps,
                             double temperature_degc) const {
    ImuSample out;
    out.t_s = t_s;
    out.accel_mps2 = applyAccel(accel_mps2, temperature_degc);
    out.gyro_radps = applyGyro(gyro_radps, temperature_degc);
    out.temperature_degc = temperature_degc;
    return out;
}

ImuSample Calibration::apply(const RawSample& raw) const {
    return apply(raw.t_s, scales.accelSi(raw.accel_lsb), scales.gyroSi(raw.gyro_lsb),
                 scales.temperatureDegc(raw.temperature_lsb));
}

void Calibration::foldGyroRestBias(const Vec3& rest_bias_radps, double rest_temperature_degc) {
    const double tau = tauDegc(rest_temperature_degc);
    gyro_temperature.k0 += rest_bias_radps - gyro_temperature.at(tau);
}

bool Calibration::isFinite() const {
    return std::isfinite(scales.accel_mps2_per_lsb) && std::isfinite(scales.gyro_lsb_per_dps) &&
           std::isfinite(scales.temperature_lsb_per_degc) &&
           std::isfinite(scales.temperature_offset_lsb) &&
           std::isfinite(scales.temperature_offset_degc) && accel_inv_a.allFinite() &&
           accel_bias_mps2.allFinite() && accel_temperature.isFinite() && gyro_inv_a.allFinite() &&
           gyro_temperature.isFinite() && std::isfinite(temperature_ref_degc) &&
           std::isfinite(temperature_min_degc) && std::isfinite(temperature_max_degc);
}

namespace {

// Why `inv_a` cannot be a sensor's A⁻¹, or an empty string.
std::string checkInverseGain(const Mat3& inv_a, const char* name) {
    const Eigen::JacobiSVD<Mat3> svd(inv_a);
    const Vec3 sv = svd.singularValues();  // sorted, largest first
    std::ostringstream why;
    if (!(sv(2) > Calibration::kMinReciprocalCondition * sv(0))) {
        why << name << " A⁻¹ is singular (singular values " << sv(0) << ", " << sv(1) << ", "
            << sv(2) << ")";
    } else if (inv_a.determinant() < 0.0) {
        why << name << " A⁻¹ is a reflection (negative determinant)";
    } else if (sv(0) > Calibration::kMaxGain || sv(2) < Calibration::kMinGain) {
        why << name << " A⁻¹ scales outside [" << Calibration::kMinGain << ", "
            << Calibration::kMaxGain << "] (singular values " << sv(0) << ", " << sv(1) << ", "
            << sv(2) << ")";
    }
    return why.str();
}

}  // namespace

std::string Calibration::validate() const {
    if (!isFinite()) {
        return "calibration holds a non-finite value";
    }
    if (!(scales.accel_mps2_per_lsb > 0.0) || !(scales.gyro_lsb_per_dps > 0.0) ||
        !(scales.temperature_lsb_per_degc > 0.0)) {
        return "datasheet scales must be positive";
    }
    const SensorScales datasheet;
    const auto near = [](double v, double nominal) {
        return v >= kMinGain * nominal && v <= kMaxGain * nominal;
    };
    if (!near(scales.accel_mps2_per_lsb, datasheet.accel_mps2_per_lsb) ||
        !near(scales.gyro_lsb_per_dps, datasheet.gyro_lsb_per_dps) ||
        !near(scales.temperature_lsb_per_degc, datasheet.temperature_lsb_per_degc)) {
        return "datasheet scales are not the ADXL345's and ITG3200's (more than 2x off)";
    }
    const auto plausible = [](double t_degc) {
        return t_degc >= kMinTemperatureDegc && t_degc <= kMaxTemperatureDegc;
    };
    if (!plausible(temperature_ref_degc) || !plausible(temperature_min_degc) ||
        !plausible(temperature_max_degc) || !plausible(scales.temperature_offset_degc) ||
        std::abs(scales.temperature_offset_lsb) > 32768.0) {
        std::ostringstream why;
        why << "temperatures outside " << kMinTemperatureDegc << " to " << kMaxTemperatureDegc
            << " °C (or a temperature register offset beyond 16 bits)";
        return why.str();
    }
    if (std::string why = checkInverseGain(accel_inv_a, "accelerometer"); !why.empty()) {
        return why;
    }
    if (std::string why = checkInverseGain(gyro_inv_a, "gyroscope"); !why.empty()) {
        return why;
    }
    if (temperature_min_degc > temperature_max_degc) {
        std::ostringstream why;
        why << "temperature range is inverted (min " << temperature_min_degc << " °C > max "
            << temperature_max_degc << " °C)";
        return why.str();
    }
    // The largest bias over the valid range: a quadratic's extremes lie at the range's ends
    // or at its vertex, so 65 points over the range bound it closely enough.
    double accel_bias = 0.0, gyro_bias = 0.0;
    for (int i = 0; i <= 64; ++i) {
        const double t =
            temperature_min_degc + (temperature_max_degc - temperature_min_degc) * i / 64.0;
        const double tau = t - temperature_ref_degc;
        accel_bias = std::max(accel_bias,
                              (accel_bias_mps2 + accel_temperature.at(tau)).cwiseAbs().maxCoeff());
        gyro_bias = std::max(gyro_bias, gyro_temperature.at(tau).cwiseAbs().maxCoeff());
    }
    if (accel_bias > kMaxAccelBias_mps2 || gyro_bias > kMaxGyroBias_radps) {
        std::ostringstream why;
        why << (accel_bias > kMaxAccelBias_mps2 ? "accelerometer" : "gyroscope")
            << " bias implausible: up to "
            << (accel_bias > kMaxAccelBias_mps2 ? accel_bias / kStandardGravity_mps2
                                                : gyro_bias * kRadToDeg)
            << (accel_bias > kMaxAccelBias_mps2 ? " g" : " °/s")
            << " over the valid temperature range";
        return why.str();
    }
    return {};
}

}  // namespace beltnav::core
