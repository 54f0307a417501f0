#include "beltnav/device/session_clock.h"

#include <cmath>

namespace beltnav::device {

SessionClock::SessionClock(double nominal_period_s)
    : period_s_(std::isfinite(nominal_period_s) && nominal_period_s > 0.0 ? nominal_period_s
                                                                          : 0.01) {}

void SessionClock::setNominalPeriod(double period_s) {
    if (std::isfinite(period_s) && period_s > 0.0)
        period_s_ = period_s;
}

double SessionClock::map(std::uint64_t device_time_us) {
    if (!started_) {
        started_ = true;
        base_us_ = device_time_us;
        base_t_s_ = 0.0;
    } else if (device_time_us <= last_us_) {
        ++splices_;
        base_us_ = device_time_us;
        base_t_s_ = last_t_s_ + period_s_;
    }
    last_us_ = device_time_us;
    // Integer difference first: times within a run are exact to the microsecond.
    last_t_s_ = base_t_s_ + static_cast<double>(device_time_us - base_us_) * 1e-6;
    return last_t_s_;
}

void SessionClock::reset() {
    started_ = false;
    base_us_ = last_us_ = 0;
    base_t_s_ = last_t_s_ = 0.0;
    splices_ = 0;
}

}  // namespace beltnav::device
