// The PDR chain: mounting, ZARU, attitude, heading, steps, step length, dead reckoning.
#include "beltnav/core/pipeline.h"

#include <algorithm>
#include <cmath>

namespace beltnav::core {

Pipeline::Pipeline(const PipelineSettings& settings)
    : settings_(settings),
      up_axis_(settings.up_axis),
      attitude_(settings.attitude),
      heading_(settings.heading),
      step_detector_(settings.step_detector),
      step_length_(settings.step_length),
      dead_reckoner_(settings.dead_reckoner) {
    const double n = std::ceil(std::max(settings_.up_axis.duration_s, 0.0) *
                               std::max(settings_.max_rate_hz, 1.0));
    pending_.reserve(static_cast<std::size_t>(n) + 2);
    steps_.reserve(settings_.dead_reckoner.reserve_steps);
    heading_delay_ = headingDelaySamples(settings_);
    reset();
}

int Pipeline::headingDelaySamples(const PipelineSettings& settings) {
    const int delay = settings.heading_delay_samples >= 0
                          ? settings.heading_delay_samples
                          : (settings.step_detector.movingAverageSamples() - 1) / 2;
    return std::clamp(delay, 0, kMaxHeadingDelaySamples);
}

void Pipeline::setSampleRate(double rate_hz) {
    if (!(std::isfinite(rate_hz) && rate_hz > 0.0))
        return;
    settings_.step_detector.sample_rate_hz = rate_hz;
    step_detector_.setSampleRate(rate_hz);
    const int delay = headingDelaySamples(settings_);
    if (delay == heading_delay_)
        return;
    // Keep the newest ψ values that fit the new delay line, oldest first from index 0.
    const int old_size = heading_delay_ + 1;
    const int new_size = delay + 1;
    const int have = static_cast<int>(std::min<std::int64_t>(processed_, old_size));
    const int keep = std::min(have, new_size);
    const int oldest = processed_ >= old_size ? ring_pos_ : 0;
    std::array<double, kMaxHeadingDelaySamples + 1> ring{};
    for (int i = 0; i < keep; ++i)
        ring[static_cast<std::size_t>(i)] =
            psi_ring_[static_cast<std::size_t>((oldest + have - keep + i) % old_size)];
    psi_ring_ = ring;
    heading_delay_ = delay;
    processed_ = keep;
    ring_pos_ = keep == new_size ? 0 : keep;
}

void Pipeline::reset() {
    up_axis_.reset();
    pending_.clear();
    attitude_.reset();
    heading_.reset();
    step_detector_.reset();
    dead_reckoner_.reset();
    steps_.clear();
    new_steps_begin_ = 0;
    samples_ = 0;
    non_finite_ = 0;
    implausible_ = 0;
    out_of_order_ = 0;
    time_gaps_ = 0;
    time_gap_s_ = 0.0;
    longest_gap_s_ = 0.0;
    last_t_s_ = -std::numeric_limits<double>::infinity();
    body_accel_.setZero();
    body_rate_.setZero();
    psi_ring_.fill(0.0);
    ring_pos_ = 0;
    processed_ = 0;
    window_start_heading_ = 0.0;
    heading_sum_ = 0.0;
    heading_time_s_ = 0.0;
    t_prev_s_ = kNaN;
    last_step_t_s_ = kNaN;
    mounting_known_ = false;
    mounting_ = Mounting{};
    if (settings_.mounting_mode == MountingMode::kFixed)
        startMounting(settings_.mounting);
    pose_ = Pose{};
    pose_.x_m = dead_reckoner_.x_m();
    pose_.y_m = dead_reckoner_.y_m();
    pose_.heading_rad = heading_.heading_rad();
}

void Pipeline::startMounting(const Mounting& m) {
    mounting_ = m;
    mounting_known_ = true;
}

std::span<const PdrStep> Pipeline::newSteps() const {
    return std::span<const PdrStep>(steps_).subspan(new_steps_begin_);
}

int Pipeline::update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps) {
    new_steps_begin_ = steps_.size();
    ++samples_;
    // One NaN in a filter's state stays there: the level, the attitude and the heading would
    // be NaN for the rest of the walk. A sample that is not finite is counted and skipped.
    if (!(std::isfinite(t_s) && accel_mps2.allFinite() && gyro_radps.allFinite())) {
        ++non_finite_;
        return 0;
    }
    if (accel_mps2.cwiseAbs().maxCoeff() > settings_.max_accel_mps2 ||
        gyro_radps.cwiseAbs().maxCoeff() > settings_.max_rate_radps) {
        ++implausible_;
        return 0;
    }
    // A repeated or backward time would give the filters a time step of zero or less (the step
    // detector would refuse every step until time caught up). Skipped, as if it had not come.
    if (!(t_s > last_t_s_)) {
        ++out_of_order_;
        return 0;
    }
    // -inf before the first sample: no interval, no gap.
    if (const double dt = t_s - last_t_s_; std::isfinite(dt) && dt > settings_.attitude.max_dt_s) {
        ++time_gaps_;
        time_gap_s_ += dt;
        longest_gap_s_ = std::max(longest_gap_s_, dt);
    }
    last_t_s_ = t_s;
    if (mounting_known_) {
        process(t_s, accel_mps2, gyro_radps);
    } else {
        pending_.push_back(ImuSample{t_s, accel_mps2, gyro_radps, kNaN});
        const bool full = pending_.size() >= pending_.capacity();
        if (!up_axis_.update(t_s, accel_mps2) && full)
            up_axis_.finish();
        if (up_axis_.done()) {
            const UpAxisDetection& d = up_axis_.result();
            Mounting m;  // identity if the stand gave nothing usable
            if (d.valid)
                m = settings_.mounting_mode == MountingMode::kAutoLevelled ? d.levelled
                                                                           : d.mounting;
            startMounting(m);
            for (const ImuSample& s : pending_)
                process(s.t_s, s.accel_mps2, s.gyro_radps);
            pending_.clear();
        }
    }
    return static_cast<int>(steps_.size() - new_steps_begin_);
}

int Pipeline::update(const ImuSample& sample) {
    return update(sample.t_s, sample.accel_mps2, sample.gyro_radps);
}

void Pipeline::process(double t_s, const Vec3& accel_sensor, const Vec3& gyro_sensor) {
    const Mat3& r = mounting_.bodyFromSensor();
    body_accel_ = r * accel_sensor;
    const Vec3 gyro_body = r * gyro_sensor;

    // The ZARU's bias-corrected rate feeds the attitude, whose sin/cos the heading reuses.
    body_rate_ = heading_.updateRate(t_s, gyro_body);
    attitude_.update(t_s, body_accel_, body_rate_);
    heading_.integrate(attitude_.trig());
    const double psi = heading_.unwrappedHeading_rad();

    // ψ delayed like the step detector's crossings (the oldest value of the ring).
    const int ring_size = heading_delay_ + 1;
    psi_ring_[static_cast<std::size_t>(ring_pos_)] = psi;
    ring_pos_ = ring_pos_ + 1 == ring_size ? 0 : ring_pos_ + 1;
    ++processed_;
    const double psi_delayed =
        processed_ >= ring_size ? psi_ring_[static_cast<std::size_t>(ring_pos_)] : psi_ring_[0];

    // ∫(ψ − ψ at the window start) dt keeps the sum small whatever the number of turns.
    if (std::isnan(t_prev_s_)) {
        window_start_heading_ = psi_delayed;
        heading_sum_ = 0.0;
        heading_time_s_ = 0.0;
    } else {
        const double dt = t_s - t_prev_s_;
        if (dt > 0.0 && dt <= settings_.max_step_period_s) {
            heading_sum_ += (psi_delayed - window_start_heading_) * dt;
            heading_time_s_ += dt;
        }
    }
    t_prev_s_ = t_s;

    // Rotation keeps |a|: reuse the attitude filter's norm instead of a second sqrt.
    const auto event = step_detector_.updateMagnitude(t_s, attitude_.diagnostics().accel_norm_mps2);
    if (event) {
        PdrStep step;
        step.event = *event;
        const double since = event->t_s - last_step_t_s_;
        step.period_s = since > 0.0 && since <= settings_.max_step_period_s ? since : kNaN;
        step.length_m =
            step_length_.walkStepLength_m(*event, step.period_s, std::isnan(step.period_s));
        step.instantaneous_heading_rad = wrapAngle_rad(psi_delayed);
        // The detector emits a step after its cycle ended (the next crossing, or a stop): the
        // stretch from that end to this sample belongs to the next step's window.
        const double over = std::clamp(t_s - event->t_end_s, 0.0, heading_time_s_);
        const double own_sum = heading_sum_ - (psi_delayed - window_start_heading_) * over;
        const double own_time = heading_time_s_ - over;
        const double mean =
            own_time > 0.0 ? window_start_heading_ + own_sum / own_time : psi_delayed;
        step.heading_unwrapped_rad =
            settings_.step_heading == StepHeadingMode::kStepAverage ? mean : psi_delayed;
        step.heading_rad = wrapAngle_rad(step.heading_unwrapped_rad);
        const PathPoint p = dead_reckoner_.update(event->t_s, step.length_m, step.heading_rad);
        step.x_m = p.x_m;
        step.y_m = p.y_m;
        steps_.push_back(step);
        last_step_t_s_ = event->t_s;
        window_start_heading_ = psi_delayed;
        heading_sum_ = 0.0;
        heading_time_s_ = over;
    } else if (heading_time_s_ > settings_.max_step_period_s) {
        window_start_heading_ = psi_delayed;
        heading_sum_ = 0.0;
        heading_time_s_ = 0.0;
    }

    pose_.t_s = t_s;
    pose_.x_m = dead_reckoner_.x_m();
    pose_.y_m = dead_reckoner_.y_m();
    pose_.heading_rad = wrapAngle_rad(psi);
    pose_.roll_rad = attitude_.roll_rad();
    pose_.pitch_rad = attitude_.pitch_rad();
}

double headingSpread_rad(std::span<const PdrStep> steps) {
    if (steps.size() < 2)
        return 0.0;
    const auto [lo, hi] =
        std::minmax_element(steps.begin(), steps.end(), [](const PdrStep& a, const PdrStep& b) {
            return a.heading_unwrapped_rad < b.heading_unwrapped_rad;
        });
    return hi->heading_unwrapped_rad - lo->heading_unwrapped_rad;
}

PipelineDiagnostics Pipeline::diagnostics() const {
    PipelineDiagnostics d;
    d.samples = samples_;
    d.non_finite_samples = non_finite_;
    d.implausible_samples = implausible_;
    d.out_of_order_samples = out_of_order_;
    d.time_gaps = time_gaps_;
    d.time_gap_s = time_gap_s_;
    d.longest_gap_s = longest_gap_s_;
    d.mounting_known = mounting_known_;
    d.up_axis = up_axis_.result();
    d.attitude = attitude_.diagnostics();
    d.heading = heading_.diagnostics();
    d.step_detector = step_detector_.diagnostics();
    d.dead_reckoner = dead_reckoner_.diagnostics();
    d.body_accel_mps2 = body_accel_;
    d.body_rate_radps = body_rate_;
    return d;
}

}  // namespace beltnav::core
