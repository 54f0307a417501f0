// Peak + zero-crossing step detector on a3D (see step_detector.h).
#include "beltnav/core/step_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace beltnav::core {

StepDetectorSettings paperStepDetectorSettings() {
    StepDetectorSettings s;
    s.track_gravity = false;
    s.fixed_zero_level_mps2 = kPaperGravity_mps2;
    s.max_threshold_offset_mps2 = 1.0;
    s.min_threshold_offset_mps2 = 1.0;
    s.adaptive_threshold_fraction = 0.0;
    s.peak_merge_period_fraction = 0.0;
    s.merge_max_dip_ratio = std::numeric_limits<double>::infinity();
    s.dominant_hump_ratio = 0.0;
    s.settle_period_fraction = 0.0;
    s.calm_margin_fraction = 0.0;
    s.min_step_period_s = 0.0;
    s.max_step_period_s = std::numeric_limits<double>::infinity();
    return s;
}

int StepDetectorSettings::movingAverageSamples() const {
    const double n = moving_average_s * sample_rate_hz;
    if (!std::isfinite(n) || n < 1.5)
        return 1;
    return static_cast<int>(std::lround(std::min(n, 1.0e6)));
}

StepDetector::StepDetector(const StepDetectorSettings& settings)
    : settings_(settings),
      filter_(settings.movingAverageSamples()),
      gravity_max_dt_s_(2.0 / settings.sample_rate_hz) {
    reset();
}

void StepDetector::reset() {
    filter_.reset();
    diag_ = StepDetectorDiagnostics{};
    diag_.zero_level_mps2 = settings_.fixed_zero_level_mps2;
    diag_.max_threshold_mps2 = diag_.zero_level_mps2 + settings_.max_threshold_offset_mps2;
    diag_.min_threshold_mps2 = diag_.zero_level_mps2 - settings_.min_threshold_offset_mps2;
    prev_t_s_ = kNaN;
    prev_x_ = kNaN;
    raw_crossing_t_s_ = kNaN;
    calm_since_t_s_ = kNaN;
    low_since_max_mps2_ = kNaN;
    low_since_max_t_s_ = kNaN;
    foot_t_s_ = kNaN;
    hump_foot_t_s_ = kNaN;
    hump_prev_peak_mps2_ = kNaN;
    decay_dt_s_ = kNaN;
    decay_factor_ = 1.0;
    gravity_weight_ = 0.0;
    next_index_ = 0;
}

void StepDetector::setSampleRate(double rate_hz) {
    if (!(std::isfinite(rate_hz) && rate_hz > 0.0))
        return;
    settings_.sample_rate_hz = rate_hz;
    filter_.resize(settings_.movingAverageSamples());
    gravity_max_dt_s_ = 2.0 / rate_hz;
}

std::optional<StepEvent> StepDetector::update(double t_s, const Vec3& accel_mps2) {
    return updateMagnitude(t_s, accel_mps2.norm());
}

std::optional<StepEvent> StepDetector::closeStep(double t_end_s, bool flushed) {
    // The open step (start crossing, max and min peaks) is complete: emit it unless a period
    // rule rejects it. Either way no step is open afterwards.
    double t0 = diag_.step_start_t_s;
    if (settings_.dominant_hump_ratio > 0.0 && hump_foot_t_s_ > t0 &&
        diag_.max_peak_mps2 - diag_.zero_level_mps2 >
            settings_.dominant_hump_ratio * (hump_prev_peak_mps2_ - diag_.zero_level_mps2)) {
        t0 = hump_foot_t_s_;
        ++diag_.retimed;
    }
    hump_foot_t_s_ = kNaN;
    diag_.step_start_t_s = kNaN;
    std::optional<StepEvent> out;
    if (t_end_s - diag_.max_peak_t_s > settings_.max_step_period_s) {
        ++diag_.rejected_stale;
    } else if (!std::isnan(diag_.last_step_t_s) &&
               t0 - diag_.last_step_t_s < settings_.min_step_period_s) {
        ++diag_.rejected_too_soon;
    } else {
        StepEvent ev;
        ev.index = next_index_++;
        ev.t_s = t0;
        ev.t_end_s = t_end_s;
        ev.flushed = flushed;
        ev.a_max_mps2 = diag_.max_peak_mps2;
        ev.t_max_s = diag_.max_peak_t_s;
        ev.a_min_mps2 = diag_.min_peak_mps2;
        ev.t_min_s = diag_.min_peak_t_s;
        ++diag_.steps;
        if (flushed)
            ++diag_.flushed;
        // Recent period, over steps inside a walk (a gap longer than the slowest step is a
        // new walk, not a period).
        const double period = t0 - diag_.last_step_t_s;
        if (period < settings_.max_step_period_s)
            diag_.step_period_s = std::isnan(diag_.step_period_s)
                                      ? period
                                      : diag_.step_period_s + 0.25 * (period - diag_.step_period_s);
        diag_.last_step_t_s = t0;
        // Recent amplitude: exponential mean over accepted steps, growing window at first.
        const double w = 1.0 / std::min(static_cast<double>(diag_.steps),
                                        std::max(settings_.step_amplitude_steps, 1.0));
        diag_.step_amplitude_up_mps2 +=
            w * (ev.a_max_mps2 - diag_.zero_level_mps2 - diag_.step_amplitude_up_mps2);
        diag_.step_amplitude_down_mps2 +=
            w * (diag_.zero_level_mps2 - ev.a_min_mps2 - diag_.step_amplitude_down_mps2);
        out = ev;
    }
    return out;
}

std::optional<StepEvent> StepDetector::enterMaxPhase(double t_s, double x) {
    // The crossing that starts this max phase is the last upward one of the min phase.
    double tc = raw_crossing_t_s_;
    if (std::isnan(tc) || tc < diag_.min_peak_t_s)
        tc = t_s;
    const bool open =
        diag_.state == StepDetectorState::kMinPhase && !std::isnan(diag_.step_start_t_s);
    // Rising out of a stand the filtered signal hovers at the level and may not cross it at
    // the onset (noise keeps it just above): the rise then starts at its foot, the last sample
    // before the monotone climb.
    if (!open && !std::isnan(foot_t_s_) && (std::isnan(raw_crossing_t_s_) || foot_t_s_ > tc))
        tc = foot_t_s_;
    diag_.state = StepDetectorState::kMaxPhase;
    calm_since_t_s_ = kNaN;
    std::optional<StepEvent> out;
    double window_s = settings_.peak_merge_time_s;
    if (settings_.peak_merge_period_fraction > 0.0 && !std::isnan(diag_.step_period_s))
        window_s = std::clamp(
            settings_.peak_merge_period_fraction * diag_.step_period_s, settings_.peak_merge_time_s,
            std::max(settings_.peak_merge_time_s, settings_.peak_merge_max_time_s));
    diag_.merge_window_s = window_s;
    const bool close_humps = open && tc - diag_.max_peak_t_s < window_s;
    const double dip_mps2 = diag_.zero_level_mps2 - diag_.min_peak_mps2;
    const double usual_dip_mps2 =
        std::max(settings_.min_threshold_offset_mps2, diag_.step_amplitude_down_mps2);
    const bool deep_dip = dip_mps2 >= settings_.merge_max_dip_ratio * usual_dip_mps2;
    if (close_humps && deep_dip)
        ++diag_.split_deep_dip;
    if (close_humps && !deep_dip) {
        // A double-humped step whose dip reached the min threshold: one step, keep the larger
        // max, which the continuing max phase does by itself.
        ++diag_.merged_max;
        if (x > diag_.max_peak_mps2) {
            diag_.max_peak_mps2 = x;
            diag_.max_peak_t_s = t_s;
        }
        return out;
    }
    if (open)
        out = closeStep(tc, false);
    else
        ++diag_.walk_starts;
    diag_.last_crossing_t_s = tc;
    diag_.step_start_t_s = tc;
    hump_foot_t_s_ = kNaN;
    diag_.max_peak_mps2 = x;
    diag_.max_peak_t_s = t_s;
    low_since_max_mps2_ = kNaN;
    return out;
}

std::optional<StepEvent> StepDetector::updateMagnitude(double t_s, double a3d_mps2) {
    ++diag_.samples;
    diag_.a3d_mps2 = a3d_mps2;
    const double x = filter_.update(a3d_mps2);
    diag_.filtered_a3d_mps2 = x;
    const double dt = std::isnan(prev_t_s_) ? 0.0 : t_s - prev_t_s_;

    if (settings_.track_gravity) {
        // Growing-window mean at start (the initial stand), then an exponential low-pass.
        gravity_weight_ += 1.0;
        double alpha = 1.0 / gravity_weight_;
        // Across a gap in the samples (a dropped link, a Bluetooth hiccup of half a second)
        // gravity did not change: the first sample after it is one more sample, not the new
        // level. So a sample weighs its interval up to two nominal periods (jitter), no more.
        if (settings_.gravity_time_constant_s > 0.0) {
            const double weight_s = std::min(dt, gravity_max_dt_s_);
            alpha = std::max(alpha, std::min(1.0, weight_s / settings_.gravity_time_constant_s));
        }
        diag_.zero_level_mps2 += alpha * (a3d_mps2 - diag_.zero_level_mps2);
    }
    if (settings_.adaptive_threshold_fraction > 0.0 &&
        settings_.amplitude_decay_time_constant_s > 0.0 && dt > 0.0) {
        // The sample interval is nearly always the same, so exp() runs once, not per sample.
        if (dt != decay_dt_s_) {
            decay_dt_s_ = dt;
            decay_factor_ = std::exp(-dt / settings_.amplitude_decay_time_constant_s);
        }
        diag_.step_amplitude_up_mps2 *= decay_factor_;
        diag_.step_amplitude_down_mps2 *= decay_factor_;
    }
    const double z = diag_.zero_level_mps2;
    const double f = settings_.adaptive_threshold_fraction;
    diag_.max_threshold_mps2 =
        z + std::max(settings_.max_threshold_offset_mps2, f * diag_.step_amplitude_up_mps2);
    diag_.min_threshold_mps2 =
        z - std::max(settings_.min_threshold_offset_mps2, f * diag_.step_amplitude_down_mps2);

    if (!std::isnan(prev_x_)) {
        const double d0 = prev_x_ - z;
        const double d1 = x - z;
        if (d0 < 0.0 && d1 >= 0.0)
            raw_crossing_t_s_ = prev_t_s_ + dt * (-d0 / (d1 - d0));
        if (x <= prev_x_)
            foot_t_s_ = t_s;
    }

    // A settled signal can sit just under the min threshold (the level is still biased by the
    // walk's oscillation, the threshold creeps up as the amplitude decays): only a clear dip
    // below it ends a calm spell.
    const double calm_margin_mps2 =
        settings_.calm_margin_fraction * settings_.min_threshold_offset_mps2;
    std::optional<StepEvent> out;
    switch (diag_.state) {
        case StepDetectorState::kStart:
            if (x > diag_.max_threshold_mps2) {
                out = enterMaxPhase(t_s, x);
            } else if (x < diag_.min_threshold_mps2) {
                diag_.state = StepDetectorState::kMinPhase;
                diag_.min_peak_mps2 = x;
                diag_.min_peak_t_s = t_s;
            }
            break;
        case StepDetectorState::kMaxPhase:
            if (x > diag_.max_peak_mps2) {
                // First sample of a new hump (it rose from a foot after the last peak) that
                // overtops the step's peak: remember where it began, for the timing rule.
                if (!std::isnan(diag_.step_start_t_s) && foot_t_s_ > diag_.max_peak_t_s) {
                    hump_foot_t_s_ = foot_t_s_;
                    hump_prev_peak_mps2_ = diag_.max_peak_mps2;
                }
                diag_.max_peak_mps2 = x;
                diag_.max_peak_t_s = t_s;
                low_since_max_mps2_ = kNaN;
            }
            if (std::isnan(low_since_max_mps2_) || x < low_since_max_mps2_) {
                low_since_max_mps2_ = x;
                low_since_max_t_s_ = t_s;
            }
            if (x < diag_.min_threshold_mps2) {
                diag_.state = StepDetectorState::kMinPhase;
                diag_.min_peak_mps2 = x;
                diag_.min_peak_t_s = t_s;
                if (x < diag_.min_threshold_mps2 - calm_margin_mps2)
                    calm_since_t_s_ = kNaN;
            } else if (x > diag_.max_threshold_mps2) {
                calm_since_t_s_ = kNaN;
            } else if (std::isnan(calm_since_t_s_)) {
                calm_since_t_s_ = t_s;
            } else if (!std::isnan(diag_.step_start_t_s) && !std::isnan(diag_.last_step_t_s) &&
                       diag_.step_start_t_s - diag_.last_step_t_s <= settings_.max_step_period_s &&
                       t_s - calm_since_t_s_ >= settings_.end_of_walk_timeout_s) {
                // The stopping step: the walker decelerates and settles, so its trough can stay
                // above the min threshold. Inside a walk (a step just before it) the settled
                // signal ends it; a lone bump while standing never becomes a step this way.
                // A bump that rose sooner than half a step period after the last step and
                // never fell through the min threshold is the body settling after that step.
                const double since_s = diag_.step_start_t_s - diag_.last_step_t_s;
                if (settings_.settle_period_fraction > 0.0 && !std::isnan(diag_.step_period_s) &&
                    since_s < settings_.settle_period_fraction * diag_.step_period_s) {
                    diag_.step_start_t_s = kNaN;
                    hump_foot_t_s_ = kNaN;
                    ++diag_.rejected_settle;
                } else {
                    diag_.min_peak_mps2 = low_since_max_mps2_;
                    diag_.min_peak_t_s = low_since_max_t_s_;
                    out = closeStep(calm_since_t_s_, true);
                }
                diag_.state = StepDetectorState::kStart;
                calm_since_t_s_ = kNaN;
            }
            break;
        case StepDetectorState::kMinPhase:
            if (x < diag_.min_peak_mps2) {
                diag_.min_peak_mps2 = x;
                diag_.min_peak_t_s = t_s;
            }
            if (x > diag_.max_threshold_mps2) {
                out = enterMaxPhase(t_s, x);
            } else if (x < diag_.min_threshold_mps2 - calm_margin_mps2) {
                calm_since_t_s_ = kNaN;
            } else if (std::isnan(calm_since_t_s_)) {
                calm_since_t_s_ = t_s;
            } else if (!std::isnan(diag_.step_start_t_s) &&
                       t_s - calm_since_t_s_ >= settings_.end_of_walk_timeout_s) {
                // No next rise: the walker has stopped after this step.
                out = closeStep(calm_since_t_s_, true);
            }
            break;
    }
    prev_t_s_ = t_s;
    prev_x_ = x;
    return out;
}

}  // namespace beltnav::core
