// The virtual belt module's sensor physics: ADXL345 + ITG3200 errors with known truth (scale,
// misalignment, temperature-dependent bias, white noise, quantisation, saturation) and the
// sampling clock (jitter, sample loss). Plain C++, seeded, bit-for-bit replayable.
#pragma once

#include <cstdint>
#include <random>

#include "beltnav/core/types.h"

namespace beltnav::device {

using core::Mat3;
using core::Vec3;

/// ADXL345 full-resolution sensitivity, 4 mg/LSB (paper Table 1), in m/s² per LSB.
inline constexpr double kAccelScale_mps2PerLsb = 0.004 * core::kStandardGravity_mps2;
/// ITG3200 sensitivity, 14.375 LSB/(°/s), in rad/s per LSB.
inline constexpr double kGyroScale_radpsPerLsb = core::kDegToRad / 14.375;
/// ITG3200 die temperature register: 280 LSB/°C, −13200 LSB at 35 °C.
inline constexpr double kTemperatureSensitivity_lsbPerDegc = 280.0;
inline constexpr double kTemperatureOffset_lsb = -13200.0;
inline constexpr double kTemperatureOffsetPoint_degc = 35.0;
/// Register limits the outputs clamp at: the ADXL345 full-resolution ±16 g output is 13 bits
/// (±4096 LSB, slightly beyond ±16 g at 4 mg/LSB); the ITG3200 output is a full int16.
inline constexpr int kAccelMin_lsb = -4096;
inline constexpr int kAccelMax_lsb = 4095;
inline constexpr int kGyroMin_lsb = -32768;
inline constexpr int kGyroMax_lsb = 32767;

/// Die temperature (°C) to the ITG3200 register value, rounded and clamped to int16.
std::int16_t temperatureToLsb(double temperature_degc);
/// ITG3200 register value to die temperature (°C).
double temperatureFromLsb(std::int16_t temperature_lsb);

/// Die temperature over time: exponential approach from ambient to operating temperature after
/// power-on, T(t) = T_op + (T_amb − T_op)·exp(−(t − t_on)/τ); T_amb before power-on.
struct TemperatureProfile {
    double ambient_degc = 22.0;
    double operating_degc = 35.0;
    double time_constant_s = 600.0;
    /// Scenario time of power-on; the default (ten hours before t = 0) means "warmed up".
    double power_on_s = -36000.0;

    double at_degc(double t_s) const;
};

/// Per-axis bias polynomial b(τ) = k2·τ² + k1·τ + k0, τ = T − T_ref (T die temperature, °C).
/// Units: the sensor's SI unit (m/s² or rad/s), per °C and per °C² for k1 and k2.
struct BiasPolynomial {
    Vec3 k0 = Vec3::Zero();
    Vec3 k1 = Vec3::Zero();
    Vec3 k2 = Vec3::Zero();

    Vec3 at(double tau_degc) const { return k0 + tau_degc * k1 + tau_degc * tau_degc * k2; }
};

/// One sensor's true errors, in the nominal-scaled domain V = raw_lsb · datasheet scale (SI):
///   V = A·u + b(T − T_ref) + n,  A = S·M,  S = diag(scale),  M unit-diagonal misalignment.
/// Calibration inverts this as u = A⁻¹·(V − b(T − T_ref)). In raw LSB the same model reads
/// V_lsb = (A/scale)·u + b/scale, see lsbMatrix() and lsbBias().
struct SensorErrors {
    Vec3 scale = Vec3::Ones();
    Mat3 misalignment = Mat3::Identity();
    BiasPolynomial bias;
    double noise_std = 0.0;  ///< white noise per axis (SI), before quantisation

    Mat3 A() const { return scale.asDiagonal() * misalignment; }
    /// The total bias b(T − T_ref) at die temperature T (SI).
    Vec3 biasAt(double temperature_degc, double reference_temperature_degc) const {
        return bias.at(temperature_degc - reference_temperature_degc);
    }
    /// A in LSB per SI unit, for a calibration that works on raw counts.
    Mat3 lsbMatrix(double lsb_scale) const { return A() / lsb_scale; }
    /// b(T − T_ref) in LSB.
    Vec3 lsbBias(double temperature_degc, double reference_temperature_degc,
                 double lsb_scale) const {
        return biasAt(temperature_degc, reference_temperature_degc) / lsb_scale;
    }
    /// The true value u = A⁻¹·(V − b) for a nominal-scaled reading V (SI).
    Vec3 correct(const Vec3& v_si, double temperature_degc,
                 double reference_temperature_degc) const;
};

/// The unit's true errors for both sensors: the calibration a solver should recover.
struct ImuErrors {
    SensorErrors accel;                        ///< m/s²
    SensorErrors gyro;                         ///< rad/s
    double reference_temperature_degc = 25.0;  ///< T_ref of both bias polynomials
    double temperature_noise_degc = 0.0;       ///< white noise on the die temperature reading
};

/// Magnitudes from which one unit's errors are drawn (uniformly within ± the bound, seeded).
struct SensorErrorSettings {
    double accel_scale_error_max = 0.0;           ///< |s − 1| bound (fraction)
    double accel_misalignment_max_rad = 0.0;      ///< bound of M's off-diagonal angles
    double accel_bias_max_mps2 = 0.0;             ///< |k0| bound
    double accel_bias_k1_max_mps2PerDegc = 0.0;   ///< |k1| bound
    double accel_bias_k2_max_mps2PerDegc2 = 0.0;  ///< |k2| bound
    double accel_noise_mps2 = 0.0;                ///< white noise std per axis
    double gyro_scale_error_max = 0.0;
    double gyro_misalignment_max_rad = 0.0;
    double gyro_bias_min_radps = 0.0;  ///< |k0| drawn in [min, max] with a random sign
    double gyro_bias_max_radps = 0.0;
    double gyro_bias_k1_max_radpsPerDegc = 0.0;
    double gyro_bias_k2_max_radpsPerDegc2 = 0.0;
    double gyro_noise_radps = 0.0;
    double reference_temperature_degc = 25.0;
    double temperature_noise_degc = 0.0;
    double sample_jitter_s = 0.0;          ///< std of the sample-time jitter
    double sample_loss_probability = 0.0;  ///< independent loss of each sample

    /// No errors at all: outputs are only quantised (and clamped at the register limits).
    static SensorErrorSettings perfect();
    /// A typical low-cost unit: scale ±3 %, misalignment ±1.5°, accel bias ±50 mg with
    /// ±1 mg/°C and ±0.02 mg/°C², gyro bias 1-3 °/s with ±0.1 (°/s)/°C and ±0.002 (°/s)/°C²,
    /// datasheet noise (accel 1 LSB = 4 mg, gyro 0.38 °/s RMS), 0.2 ms sample jitter.
    static SensorErrorSettings typicalLowCost();
};

/// Draws one unit's errors from the magnitudes; the same seed gives the same unit.
ImuErrors drawImuErrors(const SensorErrorSettings& settings, std::uint64_t seed);

/// Derives independent seeds for the simulator's random streams (SplitMix64 finaliser).
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream);

/// Standard normal and uniform variates from std::mt19937_64 (fully specified by the C++
/// standard) through our own Box–Muller transform, so the sequence does not depend on the
/// library's std::normal_distribution. Bit-exact across runs on one platform (libm's log,
/// sin and cos may differ in the last bit elsewhere).
class NormalGenerator {
  public:
    explicit NormalGenerator(std::uint64_t seed = 1) : engine_(seed) {}
    void reseed(std::uint64_t seed);
    /// Uniform in (0, 1), 53-bit resolution, never 0.
    double uniform();
    double normal();

  private:
    std::mt19937_64 engine_;
    double spare_ = 0.0;
    bool has_spare_ = false;
};

/// Counters the UI can show.
struct SensorErrorDiagnostics {
    std::int64_t samples = 0;
    std::int64_t accel_saturated = 0;  ///< samples with at least one clamped accel axis
    std::int64_t gyro_saturated = 0;
};

/// Turns the true specific force and angular rate in the sensor frame into raw LSB.
class SensorErrorModel {
  public:
    SensorErrorModel(const ImuErrors& errors, std::uint64_t noise_seed);

    void reset();
    /// One reading at time t_s (returned in the sample) at die temperature T (°C).
    /// Always draws seven normals, so the noise sequence does not depend on the inputs.
    core::RawSample measure(double t_s, const Vec3& specific_force_mps2, const Vec3& rate_radps,
                            double temperature_degc);

    const ImuErrors& errors() const { return errors_; }
    const SensorErrorDiagnostics& diagnostics() const { return diagnostics_; }

  private:
    ImuErrors errors_;
    Mat3 accel_a_;
    Mat3 gyro_a_;
    std::uint64_t seed_;
    NormalGenerator noise_;
    SensorErrorDiagnostics diagnostics_;
};

/// The module's sample clock: nominal times k/rate plus Gaussian jitter (clipped to ±0.45 of
/// the period so times stay monotonic), and independent sample loss.
class SampleClock {
  public:
    struct Tick {
        std::int64_t index = 0;
        double t_s = 0.0;
        bool dropped = false;
    };

    SampleClock(double rate_hz, double jitter_s, double loss_probability, std::uint64_t seed);
    void reset();
    /// The next sample instant; draws the same random numbers whatever the settings.
    Tick next();
    double rate_hz() const { return rate_hz_; }

  private:
    double rate_hz_;
    double jitter_s_;
    double loss_probability_;
    std::uint64_t seed_;
    NormalGenerator random_;
    std::int64_t index_ = 0;
};

}  // namespace beltnav::device
