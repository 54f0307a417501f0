// Step detection on the acceleration magnitude a3D, eq. (7) and section IV.1 of the paper:
// moving-average filter, max/min peak thresholds with the peak-merge time rule; a step is a
// max and a min peak, timed at the zero crossing (around 1 g) that started its max phase.
#pragma once

#include <cstdint>
#include <optional>

#include "beltnav/core/moving_average.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// One detected step. Times are sample times (s) as passed to StepDetector::update().
struct StepEvent {
    std::int64_t index = 0;  ///< 0-based count of steps since reset
    /// Upward zero-level crossing that started the step's max phase: its heel strike (for
    /// the first step of a walk, the rise out of the stand), late by the filter delay.
    double t_s = 0.0;
    /// End of the step's cycle: the upward crossing that started the next max phase, or, for
    /// a walk's last step, the moment the signal settled between the thresholds.
    double t_end_s = 0.0;
    bool flushed = false;     ///< emitted by the end-of-walk timeout, not by a next step
    double a_max_mps2 = 0.0;  ///< filtered a3D at the step's max peak
    double t_max_s = 0.0;
    double a_min_mps2 = 0.0;  ///< filtered a3D at the step's min peak
    double t_min_s = 0.0;
};

/// Settings of StepDetector. Defaults are the "adaptive" configuration that also counts slow,
/// small-amplitude walks and sensors whose 1 g reading is off by a few per cent; paperSettings()
/// gives the paper's fixed-threshold, fixed-9.81 configuration.
struct StepDetectorSettings {
    /// Moving-average length (s) on a3D. 0.1 s removes the heel-strike spikes and 1-LSB
    /// noise, yet a 2.5 Hz step is attenuated by < 10 %. (Tuned on the mobgap walks at
    /// 100 Hz: 10 samples beat 15 and 20, which blur slow walkers' peaks.) It is a time, not a
    /// sample count, so a module run at 50 or 200 Hz filters the same way and a K fitted at
    /// one rate holds at another: a fixed 10 samples changed the Weinberg amplitude enough to
    /// move the distance by −6 % at 50 Hz and +3 % at 200 Hz.
    double moving_average_s = 0.1;
    /// The sample rate the moving average is counted at (Hz): the module's nominal rate (its
    /// DeviceInfo, a recording's header). The window is movingAverageSamples() samples.
    double sample_rate_hz = 100.0;
    /// round(moving_average_s · sample_rate_hz), at least 1 (a rate or length that is not
    /// finite or not positive gives 1: no smoothing).
    int movingAverageSamples() const;

    /// true: the zero-crossing level follows gravity as a slow low-pass of a3D (the mean of
    /// |a| while walking is close to 1 g, and uncalibrated sensors read 9.5-9.7 m/s²).
    /// false: fixed_zero_level_mps2, the paper's choice.
    bool track_gravity = true;
    /// The fixed zero level, and the tracked level's start value before the first sample.
    double fixed_zero_level_mps2 = kPaperGravity_mps2;
    /// Time constant of the gravity low-pass. 4 s spans several steps, so the step
    /// oscillation leaves < 0.05 m/s² ripple, yet a drifting offset is followed within
    /// seconds. The first samples are averaged with a growing window (initial-stand mean).
    double gravity_time_constant_s = 4.0;

    /// Max threshold = zero level + max(max_threshold_offset_mps2, adaptive part);
    /// min threshold = zero level − max(min_threshold_offset_mps2, adaptive part).
    /// 0.3 m/s² (≈ 8 LSB of the ADXL345) is below the smallest real slow-walk swing and far
    /// above filtered sensor noise (both floors tuned on the mobgap walks among 0.2 … 0.8).
    /// The max floor is higher than the min floor because a3D is skewed: the heel-strike peak
    /// rises further above the level than the trough falls below it (median a_max − level
    /// 2.3 m/s², level − a_min 1.3 m/s² over the mobgap walks' matched steps), so a bump that
    /// rises only 0.3-0.5 m/s² is far more often a trunk movement than a step.
    double max_threshold_offset_mps2 = 0.5;
    double min_threshold_offset_mps2 = 0.3;
    /// Adaptive part = this fraction × the recent step amplitude (mean |a_max − zero| resp.
    /// |a_min − zero| of accepted steps, an exponential average over step_amplitude_steps).
    /// Rejects the secondary wiggles of a large step while still passing slow steps;
    /// 0 disables adaptation (paper).
    double adaptive_threshold_fraction = 0.3;
    double step_amplitude_steps = 4.0;
    /// The recent step amplitude decays with this time constant while no step is accepted, so
    /// a switch from brisk to slow walking (or a new bout) is not locked out.
    double amplitude_decay_time_constant_s = 2.0;

    /// Peak-merge rule: a max phase that begins sooner than the merge window after the open
    /// step's max peak is a second hump of that step (larger peak kept). The window is
    /// peak_merge_period_fraction × the recent step period, clamped to
    /// [peak_merge_time_s, peak_merge_max_time_s]: slow walkers' double humps lie further
    /// apart, while at 2.5 steps/s the window stays at 0.25 s so steps are never merged.
    double peak_merge_time_s = 0.25;
    double peak_merge_max_time_s = 0.4;
    double peak_merge_period_fraction = 0.4;  ///< 0: fixed window peak_merge_time_s (paper)
    /// A dip between the humps deeper than this × the recent trough depth (level − a_min of
    /// recent steps, at least min_threshold_offset_mps2) is a swing phase: the humps are two
    /// steps whatever their spacing (quick turning steps). Infinity: time rule only (paper).
    double merge_max_dip_ratio = 2.0;
    /// A max phase can hold several humps when the signal falls back between them without
    /// reaching the min threshold (a hesitant first step, a shuffle before a turn). If the
    /// hump that set the step's max peak rises more than this × as high above the level as
    /// the peak before it, the step is timed at that hump's foot, its own heel strike, not at
    /// the first small bump. 0 disables (the paper times at the phase's start crossing).
    double dominant_hump_ratio = 3.0;
    /// Physiological step period limits: cadence above 4 steps/s (0.25 s) is not walking,
    /// a max peak older than max_step_period_s at the crossing is dropped (slowest walkers
    /// reach ~0.6 steps/s, 1.7 s).
    double min_step_period_s = 0.25;
    double max_step_period_s = 2.0;
    /// A walk's last step has no next rise to confirm it: it is emitted once the filtered
    /// signal has stayed between the thresholds this long after its min phase. While walking
    /// the signal leaves that band at least twice per step (max and min), so half the longest
    /// step period of calm means the walker has stopped; firing early mid-walk (a very slow
    /// step) only emits the step sooner, the next rise then begins the next step.
    double end_of_walk_timeout_s = 1.0;
    /// A walk's last step ended from its max phase (its trough never reached the min
    /// threshold) is refused when it began sooner than this × the recent step period after
    /// the step before: that is the body settling onto both feet, not a step. 0 disables.
    double settle_period_fraction = 0.5;
    /// A calm spell (for the end-of-walk timeout) is broken by a dip below the min threshold
    /// only when it goes deeper than this × min_threshold_offset_mps2 under it. After a fast
    /// walk the level is biased above the standing reading by the walk's oscillation, so the
    /// standing signal can hover right at the min threshold; without the margin the timeout
    /// restarts until the last step goes stale and is lost.
    double calm_margin_fraction = 0.5;
};

/// The paper's configuration (IV.1): fixed zero level 9.81 m/s², fixed thresholds
/// (±1 m/s² around it; the paper does not print its values), no adaptation, no period limits.
StepDetectorSettings paperStepDetectorSettings();

/// Which side of the thresholds the filtered a3D was last on (a Schmitt trigger: the max
/// phase lasts from rising above the max threshold until falling below the min threshold).
enum class StepDetectorState : std::uint8_t {
    kStart,     ///< neither threshold crossed since reset
    kMaxPhase,  ///< above the max threshold last; tracking the max peak
    kMinPhase,  ///< below the min threshold last; tracking the min peak
};

/// Internals for a live plot and for tests.
struct StepDetectorDiagnostics {
    double a3d_mps2 = 0.0;                  ///< last raw a3D
    double filtered_a3d_mps2 = 0.0;         ///< last moving-average a3D
    double zero_level_mps2 = 0.0;           ///< zero-crossing level in force
    double max_threshold_mps2 = 0.0;        ///< max threshold in force
    double min_threshold_mps2 = 0.0;        ///< min threshold in force
    double step_amplitude_up_mps2 = 0.0;    ///< recent mean a_max − zero (decayed)
    double step_amplitude_down_mps2 = 0.0;  ///< recent mean zero − a_min (decayed)
    StepDetectorState state = StepDetectorState::kStart;
    /// Peak of the current (or last) max phase and min phase.
    double max_peak_mps2 = kNaN;
    double max_peak_t_s = kNaN;
    double min_peak_mps2 = kNaN;
    double min_peak_t_s = kNaN;
    double last_crossing_t_s = kNaN;  ///< crossing that started the last max phase
    double step_start_t_s = kNaN;     ///< start of the step not yet emitted (NaN: none open)
    double last_step_t_s = kNaN;
    double step_period_s = kNaN;   ///< recent step period (exponential mean, steps in a walk)
    double merge_window_s = kNaN;  ///< peak-merge window in force
    std::int64_t samples = 0;
    std::int64_t steps = 0;
    // Candidates that did not become steps, by reason.
    std::int64_t merged_max = 0;      ///< max peaks merged by the peak-merge rule
    std::int64_t split_deep_dip = 0;  ///< humps inside the merge window kept apart by a deep dip
    std::int64_t retimed = 0;         ///< steps timed at their dominant hump's foot
    std::int64_t walk_starts = 0;     ///< max phases that began with no step open (first step)
    std::int64_t flushed = 0;         ///< steps emitted by the end-of-walk timeout
    std::int64_t rejected_too_soon =
        0;                             ///< crossing closer than min_step_period_s to the last step
    std::int64_t rejected_stale = 0;   ///< max peak older than max_step_period_s at the crossing
    std::int64_t rejected_settle = 0;  ///< settling bump after a walk's last step (no trough)
};

/// Peak + zero-crossing step detector on a3D = |a| (paper eq. 7, IV.1). O(1) per sample,
/// no allocation after construction. A step begins at the last upward crossing of the zero
/// level before the signal rises above the max threshold (heel strike); its max peak is the
/// largest filtered a3D of that max phase, its min peak the smallest of the following min
/// phase. Waiting for the threshold rather than the crossing ignores small bumps in the trough
/// (slow walkers' mid-stance) that cross 1 g without being a heel strike. The step is returned
/// by the update() at which the next max phase begins (its cycle is complete), or, after the
/// walk's last step, end_of_walk_timeout_s after the signal settled; so a walk of N heel
/// strikes gives N steps. Peak merge: a min phase shorter than peak_merge_time_s between two
/// max peaks is one step with a double hump, so the maxima merge (larger kept).
class StepDetector {
  public:
    explicit StepDetector(const StepDetectorSettings& settings = {});

    void reset();
    /// The module's rate changed (Hz): the moving average takes the new window length and
    /// keeps the newest samples, the walk's state (level, thresholds, open step) goes on.
    /// A rate that is not finite or not positive is ignored.
    void setSampleRate(double rate_hz);
    /// One calibrated accelerometer sample (any frame: only |a| is used).
    std::optional<StepEvent> update(double t_s, const Vec3& accel_mps2);
    /// Same, with a3D already computed.
    std::optional<StepEvent> updateMagnitude(double t_s, double a3d_mps2);

    double filteredA3d_mps2() const { return diag_.filtered_a3d_mps2; }
    const StepDetectorDiagnostics& diagnostics() const { return diag_; }
    const StepDetectorSettings& settings() const { return settings_; }

  private:
    std::optional<StepEvent> enterMaxPhase(double t_s, double x);
    std::optional<StepEvent> closeStep(double t_end_s, bool flushed);

    StepDetectorSettings settings_;
    MovingAverage filter_;
    StepDetectorDiagnostics diag_;
    double prev_t_s_ = kNaN;
    double prev_x_ = kNaN;
    double raw_crossing_t_s_ = kNaN;    // last time the filtered signal crossed the level upwards
    double calm_since_t_s_ = kNaN;      // since when between the thresholds (min or max phase)
    double low_since_max_mps2_ = kNaN;  // max phase: lowest filtered a3D after the max peak
    double low_since_max_t_s_ = kNaN;
    double foot_t_s_ = kNaN;       // last sample not above its predecessor
    double hump_foot_t_s_ = kNaN;  // open step: foot of the latest hump that set a new max peak
    double hump_prev_peak_mps2_ = kNaN;  // the step's max peak before that hump
    double decay_dt_s_ = kNaN;           // sample interval the cached decay factor is for
    double decay_factor_ = 1.0;          // exp(-dt / amplitude_decay_time_constant_s)
    double gravity_weight_ = 0.0;        // samples averaged so far, for the growing start window
    double gravity_max_dt_s_ = 0.02;     // the most a sample weighs in the level: 2 periods
    std::int64_t next_index_ = 0;
};

}  // namespace beltnav::core
