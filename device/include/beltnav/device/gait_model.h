// Physical walking model of the virtual belt module: inverted-pendulum pelvis motion over the
// stance leg with smooth step-to-step transitions, gait initiation and stopping steps, lateral
// sway and pelvis yaw/roll/pitch oscillation, along a polyline path with rounded corners.
// Independent of beltnav's step-length estimator; equations in docs/simulator.md.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "beltnav/device/truth.h"

namespace beltnav::device {

using Vec2 = Eigen::Vector2d;

/// One walker. Defaults: an adult (0.90 m leg) at a normal 1.3 m/s.
struct WalkerSettings {
    double leg_length_m = 0.90;  ///< hip (pelvis centre) height when standing
    double speed_mps = 1.3;      ///< steady walking speed
    /// Steady step length; 0 selects the Froude-scaled walk-ratio model
    /// SL = step_length_coeff · L · (v / √(g·L))^step_length_exponent.
    double step_length_m = 0.0;
    double step_length_coeff = 1.19;
    double step_length_exponent = 0.5;
    /// (SL_left − SL_right) / SL: a limp-like left/right difference (0 = symmetric).
    double step_asymmetry = 0.0;
    /// Length of the step-to-step (double-support) transition as a fraction of the step period.
    double transition_fraction = 0.4;
    double initiation_step_fraction = 0.75;  ///< first step length / steady step length
    double stopping_step_fraction = 0.75;    ///< last step length / steady step length
    double lateral_sway_m = 0.02;            ///< pelvis sway amplitude toward the stance foot
    double pelvis_yaw_deg = 4.0;             ///< pelvic rotation amplitude (stride frequency)
    double pelvis_roll_deg = 3.0;            ///< pelvic obliquity amplitude (stride frequency)
    double pelvis_pitch_deg = 1.5;           ///< pelvic tilt amplitude (step frequency)
    double step_width_m = 0.10;              ///< lateral distance between the feet
    bool first_step_right = true;            ///< the right foot makes the initiation step
    double turn_steps = 2.0;                 ///< a corner's heading change spans this many steps
    double max_turn_rate_dps = 150.0;        ///< and is lengthened to keep the peak yaw rate below
    /// Loading response: after each heel strike the stance knee flexes and extends again, so
    /// the pelvis dips by this depth along a Gaussian of width σ = `loading_dip_width_s`
    /// centred `loading_dip_delay_s` after the strike. Its second derivative is the heel-strike
    /// transient of waist acceleration (a peak of depth/σ²) that the pendulum's smooth
    /// transition lacks, and which dominates slow walking. Negative selects the speed law fitted
    /// to the real walks (`loadingDipDepth_m`, docs/simulator.md); 0 turns the dip off.
    double loading_dip_m = -1.0;
    double loading_dip_width_s = 0.04;
    double loading_dip_delay_s = 0.04;
};

/// The loading dip's depth for a walker at `speed_mps` when `loading_dip_m` is negative:
/// 5.5 mm up to 0.5 m/s, fading (smootherstep) to 0 at 1.3 m/s, where the pendulum's own
/// double-support acceleration is as large as a brisk walker's (docs/simulator.md).
double loadingDipDepth_m(double speed_mps);

/// Numbers derived from the settings, for the UI and the docs.
struct GaitDiagnostics {
    double step_length_m = 0.0;  ///< steady step length after fitting the path
    double step_period_s = 0.0;
    double step_frequency_hz = 0.0;
    double vertical_excursion_m = 0.0;  ///< compass-gait h = L − √(L² − (SL/2)²)
    double pendulum_kappa = 0.0;        ///< speed-profile factor from energy exchange
    double loading_dip_m = 0.0;         ///< depth of the loading-response dip in use
    double distance_m = 0.0;            ///< walked along the corner-rounded path
    int step_count = 0;
    int corner_count = 0;
};

/// A walk along a path: the exact pelvis state at any time and the true steps. Construction
/// allocates; at() does not. Before the start and after the end the walker stands still.
class GaitModel {
  public:
    /// `path_m` is the polyline in the world x-y plane (at least two distinct points); walking
    /// begins at `start_s`. Throws std::invalid_argument on an unusable path or walker.
    GaitModel(const WalkerSettings& walker, const std::vector<Vec2>& path_m, double start_s);

    BodyState at(double t_s) const;

    double start_s() const { return t_.front(); }
    double end_s() const { return t_.back(); }
    const std::vector<TrueStep>& steps() const { return steps_; }
    const GaitDiagnostics& diagnostics() const { return diagnostics_; }
    const WalkerSettings& settings() const { return walker_; }

    /// Position, heading ψ, curvature dψ/ds and its derivative at along-path distance s.
    struct PathPoint {
        Vec2 position = Vec2::Zero();
        double heading_rad = 0.0;
        double curvature_per_m = 0.0;
        double curvature_rate_per_m2 = 0.0;
    };
    PathPoint pathAt(double s_m) const;

  private:
    struct Piece {  // a straight run or a smooth turn of the rounded path
        double s0 = 0.0;
        double length = 0.0;
        Vec2 start = Vec2::Zero();
        double heading0 = 0.0;
        double turn = 0.0;  // heading change over the piece (0: straight)
    };
    struct Phase {  // stance on one foot, between two heel strikes
        double foot_s = 0.0;
        double theta_in = 0.0;
        double theta_out = 0.0;
        double kappa = 0.0;
        int type = 0;  // 0 initiation, 1 steady, 2 stopping
    };
    struct Quintic {
        double c[6] = {0, 0, 0, 0, 0, 0};
        double t0 = 0.0;
        double duration = 1.0;
    };
    struct Jet {  // value and first two time derivatives
        double v = 0.0, d = 0.0, dd = 0.0;
    };

    struct Sagittal {  // along-path progress s and height z of the pelvis
        Jet x, z;
    };

    void buildPath(const std::vector<Vec2>& path_m, double natural_step_m);
    void buildGait(double natural_step_m, double start_s);
    Sagittal pendulum(std::size_t phase, double t) const;
    Sagittal sagittal(double t) const;
    Jet gaitPhase(double t) const;
    Jet envelope(double t) const;
    Jet loadingDip(double t) const;

    WalkerSettings walker_;
    GaitDiagnostics diagnostics_;
    std::vector<Piece> pieces_;
    std::vector<Phase> phases_;
    std::vector<double> t_;            // t_[k]: start of phase k; t_.back(): end of walk
    std::vector<double> window_half_;  // per heel strike k (index k, 1..N), 0 for k = 0
    std::vector<Quintic> window_x_, window_z_, phase_clock_;
    std::vector<TrueStep> steps_;
    double foot0_side_ = 1.0;  // +1: the initiation stance foot is the left one
};

/// Quintic Hermite through (p0, v0, a0) at 0 and (p1, v1, a1) at `duration` (time units).
/// Exposed for tests.
void quinticHermite(double p0, double v0, double a0, double p1, double v1, double a1,
                    double duration, double c[6]);

}  // namespace beltnav::device
