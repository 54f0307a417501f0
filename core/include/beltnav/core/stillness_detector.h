// Stillness detection for calibration poses and zero-rate updates: windowed accelerometer
// spread and gyro level over a sliding window, with enter/leave hysteresis (cf. eq. 11-12).
#pragma once

#include <vector>

#include "beltnav/core/types.h"

namespace beltnav::core {

enum class AccelSpread {
    kPerAxis,    ///< sqrt(σx² + σy² + σz²): also sees slow rotations (pose capture)
    kMagnitude,  ///< σ of |a|: blind to attitude changes, only to shaking
};

enum class GyroLevel {
    kMeanMagnitude,  ///< mean ω3D over the window, the paper's eq. (11); needs a compensated gyro
    kSpread,  ///< sqrt(σx² + σy² + σz²) of ω: ignores a constant bias (uncalibrated gyro)
};

struct StillnessSettings {
    double sample_rate_hz = 100.0;  ///< nominal rate; sizes the window buffer
    double window_s = 0.5;          ///< sliding window (rounded to whole samples, at least 2)
    AccelSpread accel_spread = AccelSpread::kPerAxis;
    GyroLevel gyro_level = GyroLevel::kMeanMagnitude;
    /// Quiet when the accel spread is below this; ADXL345 noise is ~1 LSB = 0.04 m/s² per axis.
    double accel_threshold_mps2 = 0.15;
    /// Quiet when the gyro level is below this (rad/s); ITG3200 noise is 0.38 °/s per axis,
    /// whose ω3D averages about 0.6 °/s.
    double gyro_threshold_radps = 1.5 * kDegToRad;
    /// Still once quiet for this long (s) with a full window.
    double min_still_s = 1.0;
    /// While still, leave at once when either level exceeds its threshold × this (≥ 1).
    double leave_factor = 1.5;
};

struct StillnessDiagnostics {
    double accel_spread_mps2 = kNaN;  ///< NaN until the window has two samples
    double gyro_level_radps = kNaN;
    double quiet_s = 0.0;        ///< time below both thresholds so far
    double still_s = 0.0;        ///< time since becoming still; 0 while moving
    double stillness = 0.0;      ///< 0..1 meter: 1 − (worst level / its threshold), clamped
    double hold_progress = 0.0;  ///< 0..1: quiet_s / min_still_s, 1 once still
    bool window_full = false;
    bool still = false;
    long long transitions = 0;  ///< still/moving changes since reset
    /// Samples with a non-finite reading: each one restarts the window (moving until it
    /// refills), since a NaN would stay in the window's sums for good.
    long long non_finite_samples = 0;
};

/// O(1) per sample: a ring buffer sized at construction and sliding-window mean/variance
/// updates (add the new sample, remove the oldest), no allocation in update().
class StillnessDetector {
  public:
    explicit StillnessDetector(const StillnessSettings& settings = {});
    void reset();
    /// Returns whether the sensor is still after this sample.
    bool update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps);
    bool isStill() const { return diag_.still; }
    /// Window means, e.g. the pose reading once still.
    Vec3 meanAccel_mps2() const;
    Vec3 meanGyro_radps() const;
    int windowSamples() const { return capacity_; }
    const StillnessDiagnostics& diagnostics() const { return diag_; }
    const StillnessSettings& settings() const { return settings_; }

  private:
    static constexpr int kChannels = 8;  // ax ay az |a| wx wy wz ω3D
    using Channels = Eigen::Matrix<double, kChannels, 1>;

    StillnessSettings settings_;
    int capacity_ = 2;
    std::vector<Channels> ring_;
    int head_ = 0;  // next slot to write
    int count_ = 0;
    Channels mean_ = Channels::Zero();
    Channels m2_ = Channels::Zero();  // sum of squared deviations from the mean
    double quiet_since_s_ = kNaN;
    double still_since_s_ = kNaN;
    StillnessDiagnostics diag_;
};

}  // namespace beltnav::core
