// Sensor error model of the virtual belt module: see sensor_error_model.h.
#include "beltnav/device/sensor_error_model.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace beltnav::device {

namespace {

std::int16_t toRegister(double value_lsb, int lo, int hi, bool& clamped) {
    const double rounded = std::nearbyint(value_lsb);
    if (!(rounded >= lo)) {  // NaN clamps low too: never leaves the register undefined
        clamped = true;
        return static_cast<std::int16_t>(lo);
    }
    if (rounded > hi) {
        clamped = true;
        return static_cast<std::int16_t>(hi);
    }
    return static_cast<std::int16_t>(rounded);
}

double symmetric(NormalGenerator& random, double bound) {
    return bound * (2.0 * random.uniform() - 1.0);
}

SensorErrors drawSensor(NormalGenerator& random, double scale_max, double misalignment_max,
                        double bias_min, double bias_max, double k1_max, double k2_max,
                        double noise) {
    SensorErrors e;
    for (int i = 0; i < 3; ++i) {
        e.scale[i] = 1.0 + symmetric(random, scale_max);
    }
    // Unit diagonal, off-diagonals sin(angle): small rotation plus non-orthogonality.
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            if (r != c) {
                e.misalignment(r, c) = std::sin(symmetric(random, misalignment_max));
            }
        }
    }
    for (int i = 0; i < 3; ++i) {
        const double magnitude = bias_min + (bias_max - bias_min) * random.uniform();
        e.bias.k0[i] = random.uniform() < 0.5 ? -magnitude : magnitude;
        e.bias.k1[i] = symmetric(random, k1_max);
        e.bias.k2[i] = symmetric(random, k2_max);
    }
    e.noise_std = noise;
    return e;
}

}  // namespace

std::int16_t temperatureToLsb(double temperature_degc) {
    bool clamped = false;
    return toRegister(
        kTemperatureOffset_lsb +
            kTemperatureSensitivity_lsbPerDegc * (temperature_degc - kTemperatureOffsetPoint_degc),
        -32768, 32767, clamped);
}

double temperatureFromLsb(std::int16_t temperature_lsb) {
    return kTemperatureOffsetPoint_degc +
           (static_cast<double>(temperature_lsb) - kTemperatureOffset_lsb) /
               kTemperatureSensitivity_lsbPerDegc;
}

double TemperatureProfile::at_degc(double t_s) const {
    if (t_s <= power_on_s || time_constant_s <= 0.0) {
        return t_s <= power_on_s ? ambient_degc : operating_degc;
    }
    return operating_degc +
           (ambient_degc - operating_degc) * std::exp(-(t_s - power_on_s) / time_constant_s);
}

Vec3 SensorErrors::correct(const Vec3& v_si, double temperature_degc,
                           double reference_temperature_degc) const {
    return A().partialPivLu().solve(v_si - biasAt(temperature_degc, reference_temperature_degc));
}

SensorErrorSettings SensorErrorSettings::perfect() {
    return {};
}

SensorErrorSettings SensorErrorSettings::typicalLowCost() {
    constexpr double kMg = 0.001 * core::kStandardGravity_mps2;
    constexpr double kDps = core::kDegToRad;
    SensorErrorSettings s;
    s.accel_scale_error_max = 0.03;
    s.accel_misalignment_max_rad = 1.5 * core::kDegToRad;
    s.accel_bias_max_mps2 = 50.0 * kMg;
    s.accel_bias_k1_max_mps2PerDegc = 1.0 * kMg;
    s.accel_bias_k2_max_mps2PerDegc2 = 0.02 * kMg;
    s.accel_noise_mps2 = kAccelScale_mps2PerLsb;  // datasheet: < 1 LSB RMS
    s.gyro_scale_error_max = 0.03;
    s.gyro_misalignment_max_rad = 1.5 * core::kDegToRad;
    s.gyro_bias_min_radps = 1.0 * kDps;
    s.gyro_bias_max_radps = 3.0 * kDps;
    s.gyro_bias_k1_max_radpsPerDegc = 0.1 * kDps;
    s.gyro_bias_k2_max_radpsPerDegc2 = 0.002 * kDps;
    s.gyro_noise_radps = 0.38 * kDps;  // datasheet total RMS noise
    s.temperature_noise_degc = 0.05;
    s.sample_jitter_s = 0.0002;
    return s;
}

ImuErrors drawImuErrors(const SensorErrorSettings& s, std::uint64_t seed) {
    NormalGenerator random(seed);
    ImuErrors e;
    e.accel = drawSensor(random, s.accel_scale_error_max, s.accel_misalignment_max_rad, 0.0,
                         s.accel_bias_max_mps2, s.accel_bias_k1_max_mps2PerDegc,
                         s.accel_bias_k2_max_mps2PerDegc2, s.accel_noise_mps2);
    e.gyro =
        drawSensor(random, s.gyro_scale_error_max, s.gyro_misalignment_max_rad,
                   s.gyro_bias_min_radps, s.gyro_bias_max_radps, s.gyro_bias_k1_max_radpsPerDegc,
                   s.gyro_bias_k2_max_radpsPerDegc2, s.gyro_noise_radps);
    e.reference_temperature_degc = s.reference_temperature_degc;
    e.temperature_noise_degc = s.temperature_noise_degc;
    return e;
}

std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

void NormalGenerator::reseed(std::uint64_t seed) {
    engine_.seed(seed);
    has_spare_ = false;
    spare_ = 0.0;
}

double NormalGenerator::uniform() {
    // 53 random bits, offset by half a step so the result is in (0, 1).
    const auto bits = engine_() >> 11;
    return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

double NormalGenerator::normal() {
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double a = 2.0 * core::kPi * uniform();
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
}

SensorErrorModel::SensorErrorModel(const ImuErrors& errors, std::uint64_t noise_seed)
    : errors_(errors),
      accel_a_(errors.accel.A()),
      gyro_a_(errors.gyro.A()),
      seed_(noise_seed),
      noise_(noise_seed) {}

void SensorErrorModel::reset() {
    noise_.reseed(seed_);
    diagnostics_ = {};
}

core::RawSample SensorErrorModel::measure(double t_s, const Vec3& specific_force_mps2,
                                          const Vec3& rate_radps, double temperature_degc) {
    const double tau = temperature_degc - errors_.reference_temperature_degc;
    Vec3 accel = accel_a_ * specific_force_mps2 + errors_.accel.bias.at(tau);
    Vec3 gyro = gyro_a_ * rate_radps + errors_.gyro.bias.at(tau);
    for (int i = 0; i < 3; ++i) {
        accel[i] += errors_.accel.noise_std * noise_.normal();
    }
    for (int i = 0; i < 3; ++i) {
        gyro[i] += errors_.gyro.noise_std * noise_.normal();
    }
    const double temperature_read =
        temperature_degc + errors_.temperature_noise_degc * noise_.normal();

    core::RawSample raw;
    raw.t_s = t_s;
    bool accel_clamped = false;
    bool gyro_clamped = false;
    for (int i = 0; i < 3; ++i) {
        raw.accel_lsb[i] = toRegister(accel[i] / kAccelScale_mps2PerLsb, kAccelMin_lsb,
                                      kAccelMax_lsb, accel_clamped);
        raw.gyro_lsb[i] =
            toRegister(gyro[i] / kGyroScale_radpsPerLsb, kGyroMin_lsb, kGyroMax_lsb, gyro_clamped);
    }
    raw.temperature_lsb = temperatureToLsb(temperature_read);
    ++diagnostics_.samples;
    diagnostics_.accel_saturated += accel_clamped ? 1 : 0;
    diagnostics_.gyro_saturated += gyro_clamped ? 1 : 0;
    return raw;
}

SampleClock::SampleClock(double rate_hz, double jitter_s, double loss_probability,
                         std::uint64_t seed)
    : rate_hz_(rate_hz),
      jitter_s_(jitter_s),
      loss_probability_(loss_probability),
      seed_(seed),
      random_(seed) {}

void SampleClock::reset() {
    random_.reseed(seed_);
    index_ = 0;
}

SampleClock::Tick SampleClock::next() {
    const double period = 1.0 / rate_hz_;
    const double limit = 0.45 * period;
    double jitter = std::clamp(jitter_s_ * random_.normal(), -limit, limit);
    if (index_ == 0) {
        jitter = std::abs(jitter);  // the first sample never precedes t = 0
    }
    const bool dropped = random_.uniform() < loss_probability_;
    Tick tick;
    tick.index = index_;
    tick.t_s = static_cast<double>(index_) * period + jitter;
    tick.dropped = dropped;
    ++index_;
    return tick;
}

}  // namespace beltnav::device
