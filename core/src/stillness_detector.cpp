// Sliding-window stillness detector with hysteresis.
#include "beltnav/core/stillness_detector.h"

#include <algorithm>
#include <cmath>

namespace beltnav::core {

StillnessDetector::StillnessDetector(const StillnessSettings& settings) : settings_(settings) {
    const double n = std::round(settings_.window_s * settings_.sample_rate_hz);
    capacity_ = std::isfinite(n) ? static_cast<int>(std::clamp(n, 2.0, 1e7)) : 2;
    ring_.assign(static_cast<std::size_t>(capacity_), Channels::Zero());
    reset();
}

void StillnessDetector::reset() {
    head_ = 0;
    count_ = 0;
    mean_.setZero();
    m2_.setZero();
    quiet_since_s_ = kNaN;
    still_since_s_ = kNaN;
    diag_ = StillnessDiagnostics{};
}

Vec3 StillnessDetector::meanAccel_mps2() const {
    return mean_.head<3>();
}
Vec3 StillnessDetector::meanGyro_radps() const {
    return mean_.segment<3>(4);
}

bool StillnessDetector::update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps) {
    if (!(std::isfinite(t_s) && accel_mps2.allFinite() && gyro_radps.allFinite())) {
        const long long seen = diag_.non_finite_samples + 1;
        reset();
        diag_.non_finite_samples = seen;
        return false;
    }
    Channels x;
    x << accel_mps2, accel_mps2.norm(), gyro_radps, gyro_radps.norm();

    // Welford's update, and its inverse for the sample leaving the window: unlike running sums
    // of x and x², no cancellation between large means (1 g) and small variances.
    Channels& slot = ring_[static_cast<std::size_t>(head_)];
    if (count_ < capacity_) {
        ++count_;
        const Channels delta = x - mean_;
        mean_ += delta / count_;
        m2_ += delta.cwiseProduct(x - mean_);
    } else {
        const Channels old = slot;
        const Channels old_mean = mean_;
        mean_ += (x - old) / count_;
        m2_ += (x - old).cwiseProduct(x - mean_ + old - old_mean);
        m2_ = m2_.cwiseMax(0.0);
    }
    slot = x;
    head_ = head_ + 1 == capacity_ ? 0 : head_ + 1;
    diag_.window_full = count_ == capacity_;

    if (count_ < 2) {
        return diag_.still;
    }
    const Channels var = m2_ / (count_ - 1);
    diag_.accel_spread_mps2 = settings_.accel_spread == AccelSpread::kPerAxis
                                  ? std::sqrt(var.head<3>().sum())
                                  : std::sqrt(var(3));
    diag_.gyro_level_radps = settings_.gyro_level == GyroLevel::kMeanMagnitude
                                 ? mean_(7)
                                 : std::sqrt(var.segment<3>(4).sum());

    const double ra = diag_.accel_spread_mps2 / settings_.accel_threshold_mps2;
    const double rg = diag_.gyro_level_radps / settings_.gyro_threshold_radps;
    const double worst = std::max(ra, rg);
    diag_.stillness = std::clamp(1.0 - worst, 0.0, 1.0);

    const bool quiet = worst < 1.0;
    if (!quiet) {
        quiet_since_s_ = kNaN;
    } else if (std::isnan(quiet_since_s_)) {
        quiet_since_s_ = t_s;
    }
    diag_.quiet_s = quiet ? t_s - quiet_since_s_ : 0.0;

    if (diag_.still) {
        if (worst > std::max(settings_.leave_factor, 1.0)) {
            diag_.still = false;
            still_since_s_ = kNaN;
            ++diag_.transitions;
        }
    } else if (quiet && diag_.window_full && diag_.quiet_s >= settings_.min_still_s) {
        diag_.still = true;
        still_since_s_ = t_s;
        ++diag_.transitions;
    }
    diag_.still_s = diag_.still ? t_s - still_since_s_ : 0.0;
    diag_.hold_progress = diag_.still
                              ? 1.0
                              : (settings_.min_still_s > 0.0
                                     ? std::clamp(diag_.quiet_s / settings_.min_still_s, 0.0, 1.0)
                                     : (quiet ? 1.0 : 0.0));
    return diag_.still;
}

}  // namespace beltnav::core
