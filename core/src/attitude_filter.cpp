// Complementary roll/pitch filter: Euler kinematics (eq. 9) plus accelerometer angles (eq. 10).
#include "beltnav/core/attitude_filter.h"

#include <algorithm>

namespace beltnav::core {

namespace {

constexpr double kHalfPi = kPi / 2.0;

}  // namespace

AttitudeTrig attitudeTrig(double roll_rad, double pitch_rad) {
    return {std::sin(roll_rad), std::cos(roll_rad), std::sin(pitch_rad), std::cos(pitch_rad)};
}

AttitudeFilter::AttitudeFilter(const AttitudeFilterSettings& settings) : settings_(settings) {}

void AttitudeFilter::reset() {
    roll_ = 0.0;
    pitch_ = 0.0;
    trig_ = AttitudeTrig{};
    gyro_trig_ = AttitudeTrig{};
    diag_ = AttitudeDiagnostics{};
    accel_sum_.setZero();
    t0_s_ = 0.0;
    t_prev_s_ = 0.0;
    started_ = false;
}

bool AttitudeFilter::accelAngles(const Vec3& f, double& roll_rad, double& pitch_rad) {
    const double h = std::sqrt(f.y() * f.y() + f.z() * f.z());
    pitch_rad = std::atan2(-f.x(), h);
    // In gimbal lock f_y and f_z hold only noise, so their atan2 would be a random roll.
    if (h <= kGimbalLockCos * std::abs(f.x()))
        return false;
    roll_rad = std::atan2(f.y(), f.z());
    return true;
}

void AttitudeFilter::eulerRates(const AttitudeTrig& c, const Vec3& w, double& roll_rate,
                                double& pitch_rate) {
    pitch_rate = c.cos_roll * w.y() - c.sin_roll * w.z();
    if (std::abs(c.cos_pitch) < kGimbalLockCos) {
        // Roll and yaw turn about the same axis here; the heading estimator takes it.
        roll_rate = 0.0;
        return;
    }
    const double tan_pitch = c.sin_pitch / c.cos_pitch;
    roll_rate = w.x() + (c.sin_roll * w.y() + c.cos_roll * w.z()) * tan_pitch;
}

void AttitudeFilter::align() {
    const Vec3 mean = accel_sum_ / static_cast<double>(std::max(diag_.alignment_samples, 1));
    double roll = 0.0;
    double pitch = 0.0;
    diag_.accel_roll_defined = accelAngles(mean, roll, pitch);
    roll_ = roll;
    pitch_ = pitch;
    trig_ = attitudeTrig(roll_, pitch_);
    diag_.gyro_roll_rad = roll_;
    diag_.gyro_pitch_rad = pitch_;
    gyro_trig_ = trig_;
}

void AttitudeFilter::update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps) {
    if (!started_) {
        started_ = true;
        t0_s_ = t_s;
        t_prev_s_ = t_s;
    }
    double dt = t_s - t_prev_s_;
    t_prev_s_ = t_s;

    const double norm = accel_mps2.norm();
    diag_.accel_norm_mps2 = norm;
    const bool roll_defined = accelAngles(accel_mps2, diag_.accel_roll_rad, diag_.accel_pitch_rad);
    diag_.accel_roll_defined = roll_defined;
    diag_.accel_gated = !(std::abs(norm - settings_.gravity_mps2) <= settings_.accel_gate_mps2);

    if (diag_.aligned && !(dt >= 0.0 && dt <= settings_.max_dt_s)) {
        // Nothing is known of the gap (a dropped link; the module may have been moved): align
        // again on the mean of what follows, as at the start. One sample of a walk carries the
        // gait's accelerations (10° off at 0.8 m/s); the mean over a stride cancels them.
        diag_.aligned = false;
        accel_sum_.setZero();
        diag_.alignment_samples = 0;
        t0_s_ = t_s;
        ++diag_.realignments;
    }
    if (!diag_.aligned) {
        accel_sum_ += accel_mps2;
        ++diag_.alignment_samples;
        // The mean so far is the attitude meanwhile: the heading integrates with it, so a turn
        // in the first second (a recording that starts mid-turn) sees the module's tilt.
        align();
        diag_.aligned = t_s - t0_s_ >= settings_.alignment_s;
        diag_.gimbal_lock = std::abs(trig_.cos_pitch) < kGimbalLockCos;
        return;
    }

    double roll_rate = 0.0;
    double pitch_rate = 0.0;
    eulerRates(trig_, gyro_radps, roll_rate, pitch_rate);
    roll_ += roll_rate * dt;
    pitch_ += pitch_rate * dt;

    if (settings_.track_gyro_only) {
        eulerRates(gyro_trig_, gyro_radps, roll_rate, pitch_rate);
        diag_.gyro_roll_rad = wrapAngle_rad(diag_.gyro_roll_rad + roll_rate * dt);
        diag_.gyro_pitch_rad =
            std::clamp(diag_.gyro_pitch_rad + pitch_rate * dt, -kHalfPi, kHalfPi);
        gyro_trig_ = attitudeTrig(diag_.gyro_roll_rad, diag_.gyro_pitch_rad);
    }

    if (!diag_.accel_gated) {
        // First-order complementary filter in its recursive form: the accelerometer enters
        // with weight dt/(tau + dt), which low-passes it and high-passes the gyro path.
        // tau ≤ 0 (or NaN) is the accelerometer alone; a repeated time stamp (dt = 0) then
        // must not make 0/0.
        const double tau = std::max(0.0, settings_.tau_s);
        const double k = !(tau + dt > 0.0) ? 1.0 : dt / (tau + dt);
        if (roll_defined)
            roll_ += k * wrapAngle_rad(diag_.accel_roll_rad - roll_);
        pitch_ += k * (diag_.accel_pitch_rad - pitch_);
    }
    roll_ = wrapAngle_rad(roll_);
    pitch_ = std::clamp(pitch_, -kHalfPi, kHalfPi);
    trig_ = attitudeTrig(roll_, pitch_);
    diag_.gimbal_lock = std::abs(trig_.cos_pitch) < kGimbalLockCos;
}

}  // namespace beltnav::core
