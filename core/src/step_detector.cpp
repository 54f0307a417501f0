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
    s.zero_hysteresis_mps2 = 0.0;
    s.min_step_period_s = 0.0;
    s.max_step_period_s = std::numeric_limits<double>::infinity();
    return s;
}

StepDetector::StepDetector(const StepDetectorSettings& settings)
    : settings_(settings), filter_(settings.moving_average_samples) {
    reset();
}

void StepDetector::reset() {
    filter_.reset();
    diag_ = StepDetectorDiagnostics{};
    diag_.zero_level_mps2 = settings_.fixed_zero_level_mps2;
    up_offset_mps2_ = settings_.max_threshold_offset_mps2;
    down_offset_mps2_ = settings_.min_threshold_offset_mps2;
    diag_.max_threshold_mps2 = diag_.zero_level_mps2 + up_offset_mps2_;
    diag_.min_threshold_mps2 = diag_.zero_level_mps2 - down_offset_mps2_;
    prev_t_s_ = kNaN;
    prev_x_ = kNaN;
    raw_crossing_t_s_ = kNaN;
    lobe_peak_mps2_ = kNaN;
    lobe_peak_t_s_ = kNaN;
    last_accept_t_s_ = kNaN;
    amplitude_decay_ = 0.0;
    gravity_weight_ = 0.0;
    next_index_ = 0;
}

std::optional<StepEvent> StepDetector::update(double t_s, const Vec3& accel_mps2) {
    return updateMagnitude(t_s, accel_mps2.norm());
}

void StepDetector::updateThresholds(double t_s) {
    // Only evaluated at lobe ends, so the exponential costs nothing per sample.
    amplitude_decay_ = 0.0;
    if (!std::isnan(last_accept_t_s_)) {
        const double tau = settings_.amplitude_decay_time_constant_s;
        amplitude_decay_ = tau > 0.0 ? std::exp(-(t_s - last_accept_t_s_) / tau) : 1.0;
    }
    const double f = settings_.adaptive_threshold_fraction;
    up_offset_mps2_ = std::max(settings_.max_threshold_offset_mps2,
                               f * diag_.step_amplitude_up_mps2 * amplitude_decay_);
    down_offset_mps2_ = std::max(settings_.min_threshold_offset_mps2,
                                 f * diag_.step_amplitude_down_mps2 * amplitude_decay_);
    diag_.max_threshold_mps2 = diag_.zero_level_mps2 + up_offset_mps2_;
    diag_.min_threshold_mps2 = diag_.zero_level_mps2 - down_offset_mps2_;
}

void StepDetector::endAboveLobe() {
    const double m = lobe_peak_mps2_;
    const double tm = lobe_peak_t_s_;
    if (!(m > diag_.max_threshold_mps2)) {
        ++diag_.rejected_small_max;
        return;
    }
    if (diag_.state == StepDetectorState::kSeekMax) {
        diag_.pending_max_mps2 = m;
        diag_.pending_max_t_s = tm;
        diag_.state = StepDetectorState::kSeekMin;
        return;
    }
    // A second max before any qualifying min: one step with two humps, or a stray peak.
    if (tm - diag_.pending_max_t_s < settings_.peak_merge_time_s) {
        ++diag_.merged_max;
        if (m > diag_.pending_max_mps2) {
            diag_.pending_max_mps2 = m;
            diag_.pending_max_t_s = tm;
        }
    } else {
        ++diag_.orphan_max;
        diag_.pending_max_mps2 = m;
        diag_.pending_max_t_s = tm;
    }
}

std::optional<StepEvent> StepDetector::endBelowLobe() {
    const double n = lobe_peak_mps2_;
    const double tn = lobe_peak_t_s_;
    const double tc = raw_crossing_t_s_;
    diag_.last_crossing_t_s = tc;
    if (!(n < diag_.min_threshold_mps2)) {
        ++diag_.rejected_small_min;
        return std::nullopt;
    }
    if (diag_.state == StepDetectorState::kSeekMax) {
        // The step this min belongs to was already declared at an earlier crossing; the
        // peak-merge rule for minima only updates the record, it cannot un-declare a step.
        if (!std::isnan(diag_.last_min_t_s) &&
            tn - diag_.last_min_t_s < settings_.peak_merge_time_s) {
            ++diag_.merged_min;
            if (n < diag_.last_min_mps2) {
                diag_.last_min_mps2 = n;
                diag_.last_min_t_s = tn;
            }
        } else {
            ++diag_.orphan_min;
        }
        return std::nullopt;
    }
    diag_.state = StepDetectorState::kSeekMax;
    if (!std::isnan(diag_.last_step_t_s) &&
        tc - diag_.last_step_t_s < settings_.min_step_period_s) {
        ++diag_.rejected_too_soon;
        return std::nullopt;
    }
    StepEvent ev;
    ev.index = next_index_++;
    ev.t_s = tc;
    ev.a_max_mps2 = diag_.pending_max_mps2;
    ev.t_max_s = diag_.pending_max_t_s;
    ev.a_min_mps2 = n;
    ev.t_min_s = tn;

    // Recent step amplitude: exponential mean over accepted steps, starting from the value
    // decayed to now, with a growing window for the first steps.
    ++diag_.steps;
    const double w = 1.0 / std::min(static_cast<double>(diag_.steps),
                                    std::max(settings_.step_amplitude_steps, 1.0));
    const double up = ev.a_max_mps2 - diag_.zero_level_mps2;
    const double down = diag_.zero_level_mps2 - ev.a_min_mps2;
    double& amp_up = diag_.step_amplitude_up_mps2;
    double& amp_down = diag_.step_amplitude_down_mps2;
    amp_up = amp_up * amplitude_decay_ + w * (up - amp_up * amplitude_decay_);
    amp_down = amp_down * amplitude_decay_ + w * (down - amp_down * amplitude_decay_);
    last_accept_t_s_ = tc;
    diag_.last_step_t_s = tc;
    diag_.last_min_mps2 = n;
    diag_.last_min_t_s = tn;
    diag_.pending_max_mps2 = kNaN;
    diag_.pending_max_t_s = kNaN;
    return ev;
}

std::optional<StepEvent> StepDetector::updateMagnitude(double t_s, double a3d_mps2) {
    ++diag_.samples;
    diag_.a3d_mps2 = a3d_mps2;
    const double x = filter_.update(a3d_mps2);
    diag_.filtered_a3d_mps2 = x;

    if (settings_.track_gravity) {
        // Growing-window mean at start (the initial stand), then an exponential low-pass.
        gravity_weight_ += 1.0;
        double alpha = 1.0 / gravity_weight_;
        if (!std::isnan(prev_t_s_) && settings_.gravity_time_constant_s > 0.0)
            alpha = std::max(alpha,
                             std::min(1.0, (t_s - prev_t_s_) / settings_.gravity_time_constant_s));
        diag_.zero_level_mps2 += alpha * (a3d_mps2 - diag_.zero_level_mps2);
    }
    const double z = diag_.zero_level_mps2;
    diag_.max_threshold_mps2 = z + up_offset_mps2_;
    diag_.min_threshold_mps2 = z - down_offset_mps2_;

    std::optional<StepEvent> out;
    if (std::isnan(prev_x_)) {
        diag_.above_zero = x >= z;
        lobe_peak_mps2_ = x;
        lobe_peak_t_s_ = t_s;
    } else {
        const double d0 = prev_x_ - z;
        const double d1 = x - z;
        if (d0 < 0.0 && d1 >= 0.0)
            raw_crossing_t_s_ = prev_t_s_ + (t_s - prev_t_s_) * (-d0 / (d1 - d0));
        const double h = settings_.zero_hysteresis_mps2;
        if (diag_.above_zero) {
            if (x > lobe_peak_mps2_) {
                lobe_peak_mps2_ = x;
                lobe_peak_t_s_ = t_s;
            }
            if (x < z - h || (h <= 0.0 && d1 < 0.0)) {
                updateThresholds(t_s);
                endAboveLobe();
                diag_.above_zero = false;
                lobe_peak_mps2_ = x;
                lobe_peak_t_s_ = t_s;
            }
        } else {
            if (x < lobe_peak_mps2_) {
                lobe_peak_mps2_ = x;
                lobe_peak_t_s_ = t_s;
            }
            if (x > z + h || (h <= 0.0 && d1 >= 0.0)) {
                updateThresholds(t_s);
                out = endBelowLobe();
                diag_.above_zero = true;
                lobe_peak_mps2_ = x;
                lobe_peak_t_s_ = t_s;
            }
        }
    }
    if (diag_.state == StepDetectorState::kSeekMin &&
        t_s - diag_.pending_max_t_s > settings_.max_step_period_s) {
        ++diag_.rejected_stale;
        diag_.state = StepDetectorState::kSeekMax;
        diag_.pending_max_mps2 = kNaN;
        diag_.pending_max_t_s = kNaN;
    }
    prev_t_s_ = t_s;
    prev_x_ = x;
    return out;
}

}  // namespace beltnav::core
