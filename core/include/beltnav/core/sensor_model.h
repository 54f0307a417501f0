// Sensor model of the belt module, paper eq. (1)-(6): datasheet scales from raw LSB to SI, and
// the per-axis second-order temperature bias b(t) = k2·τ² + k1·τ + k0 with τ = t − t_ref.
#pragma once

#include <cstdint>

#include "beltnav/core/types.h"

namespace beltnav::core {

/// Datasheet conversions of the ADXL345 (full-resolution mode) and the ITG3200. These are the
/// nominal scales; calibration corrects what is left (A⁻¹, b, temperature bias) in SI.
struct SensorScales {
    /// ADXL345 full resolution: 4 mg/LSB at every range.
    double accel_mps2_per_lsb = 0.004 * kStandardGravity_mps2;
    /// ITG3200 sensitivity, LSB per °/s.
    double gyro_lsb_per_dps = 14.375;
    /// ITG3200 die temperature sensitivity, LSB per °C.
    double temperature_lsb_per_degc = 280.0;
    /// ITG3200 die temperature register value at `temperature_offset_degc`.
    double temperature_offset_lsb = -13200.0;
    double temperature_offset_degc = 35.0;

    bool operator==(const SensorScales&) const = default;

    /// Accelerometer reading (m/s²) from the three output registers.
    Vec3 accelSi(const std::int16_t (&lsb)[3]) const;
    /// Gyroscope reading (rad/s) from the three output registers.
    Vec3 gyroSi(const std::int16_t (&lsb)[3]) const;
    /// Die temperature (°C): T = 35 + (raw + 13200)/280 with the defaults.
    double temperatureDegc(std::int16_t lsb) const;
    /// The register value of temperature `t_degc` (not rounded); the inverse of the above.
    double temperatureLsb(double t_degc) const;
};

/// Per-axis quadratic in the centred temperature τ = t − t_ref (°C). Coefficients carry the
/// unit of the reading they correct (m/s² or rad/s per °C^k). Centring keeps k0 the bias at
/// the reference temperature and makes the fit well conditioned.
struct TemperatureBias {
    Vec3 k0 = Vec3::Zero();  ///< bias at t_ref
    Vec3 k1 = Vec3::Zero();  ///< per °C
    Vec3 k2 = Vec3::Zero();  ///< per °C²

    bool operator==(const TemperatureBias& o) const {
        return k0 == o.k0 && k1 == o.k1 && k2 == o.k2;
    }
    bool isFinite() const { return k0.allFinite() && k1.allFinite() && k2.allFinite(); }
    Vec3 at(double tau_degc) const { return (k2 * tau_degc + k1) * tau_degc + k0; }
};

}  // namespace beltnav::core
