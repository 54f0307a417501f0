// Heading ψ from the gyro, eq. (11)-(12) of the paper: a yaw rate from the body rates,
// integrated, with a zero-angular-rate update (ZARU) that zeroes the yaw rate while stationary
// and turns the mean rate of each stationary period into the gyro bias.
//
// Conventions: body x forward, y left, z up; ψ counter-clockwise from nav x (a left turn
// increases ψ), Z-Y-X Euler angles as in attitude_filter.h. Two yaw rates (YawRateMode):
// - kVertical (default), the rate about the vertical: ψ̇ = ω·u, with
//   u = (−sin θ, sin φ·cos θ, cos φ·cos θ) the body-frame up of the attitude. An attitude off
//   by δ changes it by a factor cos δ (second order), at any tilt, and it has no singularity.
// - kEuler, the paper's: the third row of C⁻¹ in eq. (9),
//   ψ̇ = (sin φ·ω_y + cos φ·ω_z) / cos θ.
//   Exact with an exact attitude, but a pitch off by δ scales it by cos θ / cos(θ + δ), to
//   first order 1 + δ·tan θ: the complementary filter's angles err by degrees while walking
//   and turning (its accelerometer angles carry the gait's and the turn's accelerations), so
//   a module pitched 30° on the belt turned the simulator's rectangle's 270° as 265.1° (1.33 m
//   off at the end; the vertical rate: 268.8°, 0.29 m). In gimbal lock (|cos θ| < kGimbalLockCos)
//   the attitude filter holds roll, and the first row of eq. (9), φ̇ = ω_x + sin θ·ψ̇, then gives ψ̇ =
//   −ω_x / sin θ.
// The two differ by sin θ·φ̇ (ψ̇_Euler = ω·u + sin θ·φ̇): on a level module only the gait's
// roll sway, which integrates to no turn.
//
// ZARU: ω3D = |ω − b| (b the current bias; eq. (11) on the bias-corrected rate so a known bias
// does not hide rest). Stationary once ω3D < Ω_ω3D has held for Ω_ω; the stationary period
// runs from the first sample below the threshold. While stationary ψ̇ = 0 and b is the mean raw
// rate of the period so far; it is kept (and removed) when motion resumes. b is in the body
// frame per axis; the corrected rate ω − b also feeds the attitude filter.
//
// Initial alignment (the paper's first 5 s at the start): from the first sample the estimator
// is taken as stationary without waiting Ω_ω, ψ is held at initial_heading_rad, and ω3D is
// measured against the running mean of the stand (the bias is not yet known). The alignment
// ends after alignment_s or at the first motion; the bias is adopted if the stand lasted Ω_ω.
#pragma once

#include <cstdint>

#include "beltnav/core/attitude_filter.h"

namespace beltnav::core {

/// Which body-rate combination is integrated as ψ̇.
enum class YawRateMode : std::uint8_t {
    /// ψ̇ of eq. (9), third row: (sin φ·ω_y + cos φ·ω_z) / cos θ, the Euler yaw rate.
    kEuler,
    /// The rate about the vertical, ω·u with u = (−sin θ, sin φ·cos θ, cos φ·cos θ) the
    /// body-frame up of the attitude (default).
    kVertical,
};

struct HeadingEstimatorSettings {
    /// Ω_ω3D (rad/s). Default 0.05 rad/s (2.9 °/s): 4× the ITG3200's 3-axis noise magnitude
    /// (0.38 °/s RMS per axis) and above the sway of a person standing still (the mobgap MS001
    /// stands reach 0.03-0.05 rad/s), far below walking pelvis rates (0.2-1 rad/s).
    double stationary_rate_radps = 0.05;
    /// Ω_ω (s): how long ω3D must stay below the threshold. Default 1 s: longer than the
    /// double-support pauses of slow gait, and long enough that the mean of the period
    /// estimates the bias to ~0.04 °/s at 100 Hz.
    double stationary_time_s = 1.0;
    /// Initial alignment window (s), the paper's 5 s; 0 disables the alignment.
    double alignment_s = 5.0;
    /// Heading at the start (rad): the direction of the initial stand in the nav frame.
    double initial_heading_rad = 0.0;
    /// A gap longer than this between samples (s) is not integrated.
    double max_dt_s = 0.5;
    /// ψ̇ integrated between the ZARU's still spells. Default kVertical, see the file comment.
    YawRateMode yaw_rate = YawRateMode::kVertical;
};

struct HeadingDiagnostics {
    bool stationary = false;  ///< ZARU active: yaw rate forced to zero
    bool aligning = false;    ///< still in the initial alignment
    bool bias_valid = false;  ///< a stationary period long enough has set the bias
    Vec3 bias_radps = Vec3::Zero();
    int zaru_periods = 0;             ///< periods that became stationary (alignment included)
    double rate3d_radps = 0.0;        ///< ω3D of the last sample
    double stationary_for_s = 0.0;    ///< length of the current below-threshold run
    double yaw_rate_radps = 0.0;      ///< ψ̇ used for the last sample (0 while stationary)
    double integrated_yaw_rad = 0.0;  ///< ∫ψ̇ dt since the start, unwrapped
};

class HeadingEstimator {
  public:
    explicit HeadingEstimator(const HeadingEstimatorSettings& settings = {});
    void reset();

    /// Stage 1, the ZARU on one raw body-frame rate sample; returns ω − b.
    const Vec3& updateRate(double t_s, const Vec3& gyro_radps);
    /// Stage 2: integrates ψ over the interval ending at the sample of the last updateRate(),
    /// with the attitude at that sample.
    void integrate(const AttitudeTrig& attitude);
    /// Both stages with the given roll and pitch (rad); returns heading_rad().
    double update(double t_s, const Vec3& gyro_radps, double roll_rad, double pitch_rad);

    /// ψ wrapped to (−π, π].
    double heading_rad() const { return wrapAngle_rad(heading_unwrapped_); }
    /// ψ without wrapping (continuous through full turns).
    double unwrappedHeading_rad() const { return heading_unwrapped_; }
    const Vec3& correctedRate_radps() const { return corrected_; }
    const Vec3& bias_radps() const { return diag_.bias_radps; }
    bool stationary() const { return diag_.stationary; }
    const HeadingDiagnostics& diagnostics() const { return diag_; }
    const HeadingEstimatorSettings& settings() const { return settings_; }

    /// ψ̇ of eq. (9), third row (with the gimbal-lock rule above).
    static double yawRate(const AttitudeTrig& attitude, const Vec3& w);
    /// The rate about the vertical, ω·u (u the body-frame up of the attitude), rad/s.
    static double verticalRate(const AttitudeTrig& attitude, const Vec3& w);

  private:
    HeadingEstimatorSettings settings_;
    HeadingDiagnostics diag_;
    Vec3 corrected_ = Vec3::Zero();
    Vec3 run_sum_ = Vec3::Zero();
    std::int64_t run_n_ = 0;
    double run_start_s_ = 0.0;
    bool in_run_ = false;
    double t0_s_ = 0.0;
    double t_prev_s_ = 0.0;
    double dt_s_ = 0.0;
    double heading_unwrapped_ = 0.0;
    bool started_ = false;
};

}  // namespace beltnav::core
