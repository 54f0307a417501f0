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

namespace {
// Whether a sample `sequence`/`us` can follow one at `from_sequence`/`from_us`: the sequence
// goes on, and the clock by more than nothing and at most what that many samples at 50 Hz,
// the slowest rate, take twice over, plus a second.
constexpr std::uint64_t kStepAllowanceUs = 2 * 20'000;
constexpr std::uint64_t kJumpAllowanceUs = 1'000'000;
bool follows(std::uint32_t from_sequence, std::uint64_t from_us, std::uint32_t sequence,
             std::uint64_t us) {
    const std::uint32_t steps = sequence - from_sequence;
    return us > from_us && us - from_us <= kStepAllowanceUs * steps + kJumpAllowanceUs;
}
bool continues(std::uint32_t from_sequence, std::uint32_t sequence) {
    const std::uint32_t steps = sequence - from_sequence;
    return steps >= 1 && steps <= 0x80000000u;
}
}  // namespace

std::uint32_t SessionClock::minimumSequenceSteps(std::uint64_t advance_us) {
    if (advance_us <= kStepAllowanceUs + kJumpAllowanceUs)
        return 1;
    const std::uint64_t over = advance_us - kJumpAllowanceUs;
    const std::uint64_t steps = (over + kStepAllowanceUs - 1) / kStepAllowanceUs;
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(steps, 0x80000000u));
}

std::optional<double> SessionClock::place(std::uint32_t sequence, std::uint64_t device_time_us) {
    if (has_sequence_ && started_ && continues(last_sequence_, sequence) &&
        !follows(last_sequence_, last_us_, sequence, device_time_us)) {
        const bool agrees = candidates_ > 0 && continues(candidate_sequence_, sequence) &&
                            follows(candidate_sequence_, candidate_us_, sequence, device_time_us);
        candidates_ = agrees ? candidates_ + 1 : 1;
        candidate_sequence_ = sequence;
        candidate_us_ = device_time_us;
        if (candidates_ < 3) {
            ++implausible_;
            return std::nullopt;
        }
    }
    candidates_ = 0;
    has_sequence_ = true;
    last_sequence_ = sequence;
    return map(device_time_us);
}

void SessionClock::reset() {
    started_ = false;
    base_us_ = last_us_ = 0;
    base_t_s_ = last_t_s_ = 0.0;
    splices_ = 0;
    has_sequence_ = false;
    last_sequence_ = candidate_sequence_ = 0;
    candidate_us_ = 0;
    candidates_ = 0;
    implausible_ = 0;
}

}  // namespace beltnav::device
