// Gyro heading with the zero-angular-rate update and the initial alignment.
#include "beltnav/core/heading_estimator.h"

namespace beltnav::core {

HeadingEstimator::HeadingEstimator(const HeadingEstimatorSettings& settings) : settings_(settings) {
    reset();
}

void HeadingEstimator::reset() {
    diag_ = HeadingDiagnostics{};
    corrected_.setZero();
    run_sum_.setZero();
    run_n_ = 0;
    run_start_s_ = 0.0;
    in_run_ = false;
    t0_s_ = 0.0;
    t_prev_s_ = 0.0;
    dt_s_ = 0.0;
    heading_unwrapped_ = settings_.initial_heading_rad;
    started_ = false;
}

double HeadingEstimator::yawRate(const AttitudeTrig& c, const Vec3& w) {
    if (std::abs(c.cos_pitch) < kGimbalLockCos)
        return -w.x() / c.sin_pitch;
    return (c.sin_roll * w.y() + c.cos_roll * w.z()) / c.cos_pitch;
}

double HeadingEstimator::verticalRate(const AttitudeTrig& c, const Vec3& w) {
    return -c.sin_pitch * w.x() + c.cos_pitch * (c.sin_roll * w.y() + c.cos_roll * w.z());
}

const Vec3& HeadingEstimator::updateRate(double t_s, const Vec3& gyro_radps) {
    if (!started_) {
        started_ = true;
        t0_s_ = t_s;
        t_prev_s_ = t_s;
        diag_.aligning = settings_.alignment_s > 0.0;
    }
    dt_s_ = t_s - t_prev_s_;
    if (!(dt_s_ >= 0.0 && dt_s_ <= settings_.max_dt_s)) {
        dt_s_ = 0.0;
        // Nothing is known of the gap (a dropped link): a still run does not span it, or two
        // quiet samples either side of it would set the bias.
        in_run_ = false;
        diag_.stationary = false;
        diag_.stationary_for_s = 0.0;
    }
    t_prev_s_ = t_s;

    // During the alignment the bias is unknown: measure rest against the stand's own mean.
    Vec3 reference = diag_.bias_radps;
    if (diag_.aligning)
        reference = run_n_ > 0 ? Vec3(run_sum_ / static_cast<double>(run_n_)) : gyro_radps;
    diag_.rate3d_radps = (gyro_radps - reference).norm();

    if (diag_.rate3d_radps < settings_.stationary_rate_radps) {
        if (!in_run_) {
            in_run_ = true;
            run_start_s_ = t_s;
            run_sum_.setZero();
            run_n_ = 0;
        }
        run_sum_ += gyro_radps;
        ++run_n_;
        diag_.stationary_for_s = t_s - run_start_s_;
        const bool long_enough = diag_.stationary_for_s >= settings_.stationary_time_s;
        if (!diag_.stationary && (long_enough || diag_.aligning)) {
            diag_.stationary = true;
            ++diag_.zaru_periods;
        }
        if (diag_.stationary && long_enough) {
            diag_.bias_radps = run_sum_ / static_cast<double>(run_n_);
            diag_.bias_valid = true;
        }
    } else {
        in_run_ = false;
        diag_.stationary = false;
        diag_.aligning = false;
        diag_.stationary_for_s = 0.0;
    }
    if (diag_.aligning && t_s - t0_s_ >= settings_.alignment_s)
        diag_.aligning = false;

    corrected_ = gyro_radps - diag_.bias_radps;
    return corrected_;
}

void HeadingEstimator::integrate(const AttitudeTrig& attitude) {
    double rate = 0.0;
    if (!diag_.stationary)
        rate = settings_.yaw_rate == YawRateMode::kVertical ? verticalRate(attitude, corrected_)
                                                            : yawRate(attitude, corrected_);
    // Trapezoid: exact for rates linear in time, so ramps into and out of a turn add no error.
    const double dpsi = 0.5 * (diag_.yaw_rate_radps + rate) * dt_s_;
    heading_unwrapped_ += dpsi;
    diag_.integrated_yaw_rad += dpsi;
    diag_.yaw_rate_radps = rate;
}

double HeadingEstimator::update(double t_s, const Vec3& gyro_radps, double roll_rad,
                                double pitch_rad) {
    updateRate(t_s, gyro_radps);
    integrate(attitudeTrig(roll_rad, pitch_rad));
    return heading_rad();
}

}  // namespace beltnav::core
