// Roll and pitch of the body frame, eq. (9)-(10) of the paper: Euler kinematics ẋ = C⁻¹·ω
// from the gyro, fused with the accelerometer's roll/pitch by a first-order complementary
// filter, after an initial alignment on the mean specific force of the initial stand.
//
// Conventions: body x forward, y left, z up; Z-Y-X Euler angles, R_nav_from_body =
// Rz(ψ)·Ry(θ)·Rx(φ); roll φ about x, pitch θ about y (so with y left a positive pitch lowers the
// nose). At rest the accelerometer reads the specific force f = g·[−sinθ, sinφ·cosθ, cosφ·cosθ],
// hence (the well-defined form of eq. (10); the printed asin form leaves its domain):
//   φ_a = atan2(f_y, f_z),   θ_a = atan2(−f_x, sqrt(f_y² + f_z²)).
// Six poses: z up (0, 0), z down (±180°, 0), y up (+90°, 0), y down (−90°, 0),
// x up (pitch −90°), x down (pitch +90°). In the last two (gimbal lock, |cos θ| below
// kGimbalLockCos) roll is not observable from the accelerometer and φ̇ is not defined by
// eq. (9): the filter then holds roll (0 after the alignment) and gives the rotation about the
// vertical body x axis to yaw (see HeadingEstimator).
#pragma once

#include <limits>

#include "beltnav/core/types.h"

namespace beltnav::core {

/// Below this |cos θ| (pitch within about 1.15° of ±90°) the attitude is treated as in gimbal lock.
inline constexpr double kGimbalLockCos = 0.02;

struct AttitudeFilterSettings {
    /// Complementary-filter time constant (s): the accelerometer angles are low-passed and the
    /// gyro angles high-passed with this corner (1/(2π·tau) Hz). Default 2 s: the waist's
    /// walking accelerations (1-3 m/s² at ~2 Hz) are attenuated about 25×, while a residual
    /// gyro bias of 0.5 °/s costs at most 1° of roll/pitch. 0 (or less) is the accelerometer
    /// angles alone.
    double tau_s = 2.0;
    /// Initial alignment: roll/pitch from the mean specific force over this long (s) from the
    /// first sample, and again after a gap; the gyro is not used meanwhile, and the angles are
    /// the mean so far. 0 aligns on the first sample.
    double alignment_s = 1.0;
    /// The accelerometer correction is skipped while ||f| − g| exceeds this (m/s²), as carrying
    /// too much linear acceleration to indicate the vertical. Default infinity (no gate):
    /// walking makes |f| swing by more than 2 m/s² at a fixed point of every stride, so a gate
    /// skips a stride-locked part of the gait and the filter settles on the mean of the rest,
    /// which is not the vertical. With a 2 m/s² gate the simulator's walkers' pitch was 2.2° off
    /// at 1.3 m/s and 4.1° at 1.6 m/s (86 % of samples gated); without it 0.1° (docs/decisions.md,
    /// session 25). A gate still suits a carrier with long non-gait pushes.
    double accel_gate_mps2 = std::numeric_limits<double>::infinity();
    /// Magnitude of gravity used by the gate (m/s²).
    double gravity_mps2 = kStandardGravity_mps2;
    /// A gap longer than this between samples (s) is not integrated: the filter aligns again
    /// (alignment_s) on the samples after it.
    double max_dt_s = 0.5;
    /// Also integrate the gyro alone from the alignment (diagnostic; costs two sin/cos).
    bool track_gyro_only = true;
};

/// Sines and cosines of the current roll and pitch, computed once per sample and shared with
/// the heading estimator.
struct AttitudeTrig {
    double sin_roll = 0.0;
    double cos_roll = 1.0;
    double sin_pitch = 0.0;
    double cos_pitch = 1.0;
};

struct AttitudeDiagnostics {
    double accel_roll_rad = 0.0;     ///< φ_a of the last sample
    double accel_pitch_rad = 0.0;    ///< θ_a of the last sample
    bool accel_roll_defined = true;  ///< false in gimbal lock (|f_y|, |f_z| ≈ 0)
    double gyro_roll_rad = 0.0;      ///< gyro-only integration from the alignment
    double gyro_pitch_rad = 0.0;
    double accel_norm_mps2 = 0.0;  ///< |f| of the last sample
    bool accel_gated = false;      ///< the last sample's accelerometer correction was skipped
    bool aligned = false;          ///< the alignment (initial, or after a gap) is complete
    int alignment_samples = 0;     ///< samples of the last alignment
    int realignments = 0;          ///< alignments after a gap (max_dt_s)
    bool gimbal_lock = false;      ///< |cos θ| < kGimbalLockCos
};

class AttitudeFilter {
  public:
    explicit AttitudeFilter(const AttitudeFilterSettings& settings = {});
    void reset();

    /// One sample: body-frame specific force and bias-corrected body rate.
    void update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps);

    double roll_rad() const { return roll_; }
    double pitch_rad() const { return pitch_; }
    const AttitudeTrig& trig() const { return trig_; }
    const AttitudeDiagnostics& diagnostics() const { return diag_; }
    const AttitudeFilterSettings& settings() const { return settings_; }

    /// φ_a, θ_a of a specific force (see the file comment); returns false when roll is not
    /// observable (gimbal lock), in which case roll_rad is left unchanged.
    static bool accelAngles(const Vec3& f, double& roll_rad, double& pitch_rad);
    /// Roll and pitch rates of eq. (9) for body rate w at attitude `trig`.
    static void eulerRates(const AttitudeTrig& trig, const Vec3& w, double& roll_rate,
                           double& pitch_rate);

  private:
    void align();

    AttitudeFilterSettings settings_;
    double roll_ = 0.0;
    double pitch_ = 0.0;
    AttitudeTrig trig_;
    AttitudeTrig gyro_trig_;
    AttitudeDiagnostics diag_;
    Vec3 accel_sum_ = Vec3::Zero();
    double t0_s_ = 0.0;
    double t_prev_s_ = 0.0;
    bool started_ = false;
};

/// sin/cos of roll and pitch.
AttitudeTrig attitudeTrig(double roll_rad, double pitch_rad);

}  // namespace beltnav::core
