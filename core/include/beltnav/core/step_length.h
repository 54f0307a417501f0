// Step length, eq. (8): Weinberg's model SL = K·(a_max − a_min)^p, p = 1/4 by default, with
// K fitted from walks of known distance, and a speed-adaptive K(step frequency).
#pragma once

#include <vector>

#include "beltnav/core/step_detector.h"

namespace beltnav::core {

/// One point of a tabulated K(f) (StepLengthSettings::k_table).
struct GainPoint {
    double frequency_hz = 0.0;  ///< step frequency (Hz)
    double k = 0.0;             ///< K there (m per (m/s²)^p)
};

/// Weinberg step-length model with an optional linear dependence of K on step frequency:
/// SL = K(f)·(a_max − a_min)^p, K(f) = k + k_per_hz·(f − reference_frequency_hz).
struct StepLengthSettings {
    /// K (m per (m/s²)^p). 0.475 is the paper's mean optimum over ten people (Table 2).
    double k = 0.475;
    /// Exponent p. 1/4 as in Weinberg's note (the printed square root is a misprint, see
    /// ALGORITHMS.md).
    double exponent = 0.25;
    /// dK/df (m per (m/s²)^p per Hz). 0 = the paper's fixed K. The paper's centre-mount
    /// optima (0.54 at 1 step/s, 0.425 fast) imply a negative slope.
    double k_per_hz = 0.0;
    /// Frequency (Hz) at which K(f) = k. 1.8 Hz is a typical adult cadence.
    double reference_frequency_hz = 1.8;
    /// The step frequency used in K(f) is clamped to this range (Hz), and a step period
    /// outside it (or NaN, the first step of a walk) uses reference_frequency_hz: one odd
    /// period (a pause, a missed step) must not produce an absurd K.
    double min_frequency_hz = 0.5;
    double max_frequency_hz = 3.5;
    /// Length of a walk's first step (step period NaN) and last step (StepEvent::flushed, the
    /// detector's end-of-walk stop) relative to what the amplitude gives. Weinberg's relation
    /// holds for steady steps; gait initiation starts from rest and termination stops at the
    /// top of the vault, and their a_max − a_min says "a normal step" (the fourth root hardly
    /// moves) while the steps are about a fifth shorter (gait-initiation and -termination
    /// studies: first and last steps 0.7-0.9 of steady). Uncorrected, a K fitted on one short
    /// walk absorbs that per-walk excess and every longer walk comes out short
    /// (docs/accuracy.md, Table 5). 1 = the paper's model, every step alike.
    double walk_end_fraction = 0.8;
    /// Tabulated K(f), as fitStepLength() fits it from walks at three or more paces: with two
    /// or more points (frequencies strictly ascending), K(f) follows the monotone piecewise
    /// cubic through them (Fritsch-Carlson, MATLAB's pchip: between two points it stays
    /// between their K, through points on a line it is that line; two points give the
    /// straight line) and keeps the first or last point's K beyond them; k and
    /// k_per_hz are then not used. reference_frequency_hz still stands in for a step without
    /// a usable period or outside min/max_frequency_hz, as above, so a point beyond those
    /// limits is never reached (a fitted table's points are paces within them). Empty (the
    /// default): the linear K(f) above.
    std::vector<GainPoint> k_table;
};

class StepLengthModel {
  public:
    explicit StepLengthModel(const StepLengthSettings& settings = {});

    /// Steady-gait length (m) of `step`, K(f)·(a_max − a_min)^p; `step_period_s` is the time
    /// since the previous step (NaN for the first step of a walk). No walk-end factor.
    double length_m(const StepEvent& step, double step_period_s) const;
    /// The length the pipeline gives a step of a walk: length_m() times endFactor().
    double walkStepLength_m(const StepEvent& step, double step_period_s, bool first_of_walk) const;
    /// walk_end_fraction for a walk's first step or its last (flushed) step, else 1.
    double endFactor(const StepEvent& step, bool first_of_walk) const;
    /// K(f) for a step period (s), following the rules above; never negative.
    double gain(double step_period_s) const;
    /// (a_max − a_min)^p, the part of the model that does not depend on K.
    double amplitudeTerm(const StepEvent& step) const;

    const StepLengthSettings& settings() const { return settings_; }

  private:
    StepLengthSettings settings_;
};

/// A walk of known distance for fitting: its detected steps (in time order) and the truth.
struct KnownDistanceWalk {
    std::vector<StepEvent> steps;
    double distance_m = 0.0;
    /// The pipeline's PipelineSettings::max_step_period_s (s): a step that long after the one
    /// before (a pause in the walk) begins a walk again, with no period and the walk-end
    /// factor, in the fit as at run time.
    double max_step_period_s = 2.0;
};

/// The distance (m) the pipeline gives `walk` with `model`: the sum of its steps'
/// walkStepLength_m(), each with its period within the walk (none for the first step, nor for
/// one more than walk.max_step_period_s after the step before: a pause begins a walk again).
/// What every fit below minimises against.
double walkDistance_m(const KnownDistanceWalk& walk, const StepLengthModel& model);
/// The walk's pace: the mean frequency (Hz) of its steps, 1 / the time since the step before,
/// over the steps whose frequency lies within settings' min/max_frequency_hz (a pause lies
/// outside them). fitStepLength() groups walks into paces by it. NaN when no step has one.
double walkStepFrequency_hz(const KnownDistanceWalk& walk, const StepLengthSettings& settings);

/// Fixed-K least squares over walks: minimises Σ_w (K·Σ_i e_i·r_i − D_w)² with
/// r_i = (a_max − a_min)^p and e_i the walk-end factor (walk_end_fraction for a walk's first
/// step and its flushed steps, as the pipeline applies it at run time), so
/// K = Σ S_w·D_w / Σ S_w². Returns NaN when no walk has steps.
double fitK(const std::vector<KnownDistanceWalk>& walks, const StepLengthSettings& model);
/// The same with the default model and exponent `exponent`.
double fitK(const std::vector<KnownDistanceWalk>& walks, double exponent = 0.25);

/// Result of fitStepLength().
struct StepLengthFit {
    /// Fitted model: k, k_per_hz and reference_frequency_hz, or k_table (k then holds K at
    /// the reference frequency, for display).
    StepLengthSettings settings;
    bool adaptive = false;         ///< false: fell back to fixed K (k_per_hz = 0, no table)
    bool tabulated = false;        ///< K(f) is the table through the walks' paces
    double rms_residual_m = kNaN;  ///< RMS over walks of predicted − true distance
    int walks_used = 0;
};

/// Fits a speed-adaptive K(f) by linear least squares on the walks' distances (each step's f
/// from its period within the walk, as length_m() sees it at run time). f_ref is set to the
/// step-weighted mean frequency of the walks.
/// - Walks at three or more paces (their mean step frequencies grouped: walks less than
///   `min_frequency_spread_hz` apart share a pace, at their steps' mean frequency): K(f) is
///   the table through the paces (k_table), K at each pace fitted (least squares with the
///   straight lines between the paces, then Gauss-Newton on the cubic). A straight line cannot
///   follow a K that rises steeply below normal pace and levels off above it
///   (docs/accuracy.md, Speed). If the table's least squares is singular or gives a K that is
///   not positive, the line is fitted instead.
/// - Two paces: the line K(f) = k + k_per_hz·(f − f_ref) (f_ref decorrelates k from
///   k_per_hz).
/// - One pace (the walks' mean frequencies span less than `min_frequency_spread_hz`, and
///   always when less than 0.001 Hz): the slope is not identifiable and a fixed K is fitted.
/// `base` supplies the exponent and the frequency limits.
StepLengthFit fitStepLength(const std::vector<KnownDistanceWalk>& walks,
                            const StepLengthSettings& base = {},
                            double min_frequency_spread_hz = 0.2);

/// Result of fitExponent().
struct ExponentFit {
    /// `base` with exponent and k fitted (k_per_hz = 0); when not `fitted`, base's exponent
    /// with k fitted as fitK() does.
    StepLengthSettings settings;
    bool fitted = false;  ///< false: the walks' amplitudes are too alike to tell p apart
    double rms_relative_error = kNaN;  ///< RMS over walks of (predicted − true) / true
    /// Largest over smallest of the walks' mean a_max − a_min (how different their gaits are).
    double amplitude_spread = kNaN;
    int walks_used = 0;
};

/// Fits the exponent p of SL = K·(a_max − a_min)^p together with a fixed K, from walks of
/// known distance and different gaits (a brisk and a slow walk, say). For each p on a grid of
/// 0.01 over [p_min, p_max], K minimises the walks' squared relative distance errors (so a
/// short walk counts as much as a long one, K = Σ q_w / Σ q_w², q_w = S_w / D_w, with S_w the
/// walk-end-weighted sum of (a_max − a_min)^p as in fitK); the p with the least error wins.
/// When the walks' mean amplitudes span less than `min_amplitude_spread` (one gait) p is not
/// identifiable and only K is fitted, at base's exponent. A grid that is empty or not positive
/// (p_min <= 0, p_max < p_min, either not finite) fits nothing: k NaN, walks_used 0.
ExponentFit fitExponent(const std::vector<KnownDistanceWalk>& walks,
                        const StepLengthSettings& base = {}, double min_amplitude_spread = 1.3,
                        double p_min = 0.05, double p_max = 2.0);

}  // namespace beltnav::core
