// The calibration of one belt module as a value type: everything paper eq. (3)-(6) needs to turn
// a raw sample into SI (A⁻¹, b and temperature bias per sensor), applied sample by sample.
#pragma once

#include <string>

#include "beltnav/core/sensor_model.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// Outcome of the calibration solvers (six-pose, rate table, temperature fit).
enum class FitStatus {
    kOk,
    kTooFewSamples,   ///< fewer samples/poses/rates than the model needs
    kTooNarrowSpan,   ///< temperature span below the setting
    kDegenerate,      ///< inputs do not constrain every parameter (e.g. rates in one plane)
    kNonFiniteInput,  ///< NaN or infinity among the inputs
};
const char* toString(FitStatus status);

/// Model, with V the datasheet-scaled reading (SI), t the die temperature and
/// τ = clamp(t, temperature_min_degc, temperature_max_degc) − temperature_ref_degc:
///   accelerometer  u = A⁻¹·(V − b_T(τ) − b)      (eq. 5)
///   gyroscope      u = A⁻¹·(V − b_T(τ))          (eq. 6)
///
/// The temperature polynomials are evaluated on the clamped τ: outside the fitted range a
/// quadratic extrapolates badly, so the bias is held at its value at the range edge. An unknown
/// temperature (NaN) uses τ = 0, the reference temperature.
///
/// Accelerometer: the temperature fit is made in one static pose, so its constant term holds
/// gravity; keep only its shape (accel_temperature.k0 = 0, b_T(t_ref) = 0) and let the six-pose
/// solve on temperature-compensated poses supply b.
///
/// Gyroscope: the bias at rest equals the temperature bias (paper, III.3), so there is no
/// separate b. The whole at-rest bias lives in gyro_temperature: k0 is the bias at t_ref, and a
/// bias measured at rest at some temperature is folded in by foldGyroRestBias(), which shifts k0
/// so that the polynomial passes through that measurement and keeps the fitted k1, k2.
struct Calibration {
    SensorScales scales;

    Mat3 accel_inv_a = Mat3::Identity();  ///< A⁻¹ of the accelerometer (dimensionless)
    Vec3 accel_bias_mps2 = Vec3::Zero();  ///< b at the reference temperature
    TemperatureBias accel_temperature;    ///< m/s², m/s²/°C, m/s²/°C²
    Mat3 gyro_inv_a = Mat3::Identity();   ///< A⁻¹ of the gyroscope (dimensionless)
    TemperatureBias gyro_temperature;     ///< rad/s, rad/s/°C, rad/s/°C²
    double temperature_ref_degc = 25.0;   ///< t_ref, centre of the polynomials
    double temperature_min_degc = -40.0;  ///< valid range (ITG3200 operating range
    double temperature_max_degc = 85.0;   ///< by default); τ is clamped to it

    /// Refusal threshold of validate(): A⁻¹ with σ_min/σ_max below this is singular.
    static constexpr double kMinReciprocalCondition = 1e-6;
    /// A⁻¹ singular values outside [kMinGain, kMaxGain] are no calibration of this module.
    static constexpr double kMinGain = 0.5;
    static constexpr double kMaxGain = 2.0;
    /// Largest plausible bias over the valid temperature range: 2 g for the accelerometer
    /// (the ADXL345's 0 g offset is at most 0.25 g), 200 °/s for the gyroscope (ITG3200:
    /// ±40 °/s). Beyond them a file is no calibration of this module.
    static constexpr double kMaxAccelBias_mps2 = 2.0 * kStandardGravity_mps2;
    static constexpr double kMaxGyroBias_radps = 200.0 * kDegToRad;
    /// Temperatures a calibration may name (°C): beyond the sensors' storage range.
    static constexpr double kMinTemperatureDegc = -60.0;
    static constexpr double kMaxTemperatureDegc = 150.0;

    bool operator==(const Calibration& o) const;

    /// Datasheet scales, then the model above. Keeps t_s and the measured temperature.
    ImuSample apply(const RawSample& raw) const;
    /// The model above on readings already in SI (datasheet-scaled).
    ImuSample apply(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps,
                    double temperature_degc) const;
    Vec3 applyAccel(const Vec3& accel_mps2, double temperature_degc) const;
    Vec3 applyGyro(const Vec3& gyro_radps, double temperature_degc) const;

    /// τ used for `temperature_degc`: clamped to the valid range, 0 when NaN.
    double tauDegc(double temperature_degc) const;

    /// Sets gyro_temperature.k0 so that b_T(τ(rest_temperature_degc)) = rest_bias_radps.
    void foldGyroRestBias(const Vec3& rest_bias_radps, double rest_temperature_degc);

    bool isFinite() const;
    /// Empty when usable; otherwise why not (non-finite, singular or implausible A⁻¹, inverted
    /// or implausible temperatures, datasheet scales not within kMinGain-kMaxGain of the
    /// datasheets', a bias beyond kMaxAccelBias_mps2 / kMaxGyroBias_radps anywhere in the
    /// valid temperature range).
    std::string validate() const;
};

}  // namespace beltnav::core
