// Causal O(1) moving average (see moving_average.h).
#include "beltnav/core/moving_average.h"

#include <algorithm>
#include <numeric>
#include <utility>

namespace beltnav::core {

MovingAverage::MovingAverage(int window_samples)
    : buffer_(static_cast<std::size_t>(std::max(window_samples, 1)), 0.0) {}

double MovingAverage::update(double x) {
    if (count_ == buffer_.size()) {
        sum_ -= buffer_[next_];
    } else {
        ++count_;
    }
    buffer_[next_] = x;
    sum_ += x;
    if (++next_ == buffer_.size()) {
        next_ = 0;
        // The running sum picks up rounding error from every add/subtract pair; re-summing
        // once per window keeps it exact over hours of samples at amortised O(1) cost.
        if (count_ == buffer_.size())
            sum_ = std::accumulate(buffer_.begin(), buffer_.end(), 0.0);
    }
    return value();
}

void MovingAverage::resize(int window_samples) {
    const auto size = static_cast<std::size_t>(std::max(window_samples, 1));
    if (size == buffer_.size())
        return;
    // Oldest first: a full ring starts at next_, a filling one at 0.
    const std::size_t oldest = count_ == buffer_.size() ? next_ : 0;
    const std::size_t keep = std::min(count_, size);
    std::vector<double> kept(size, 0.0);
    for (std::size_t i = 0; i < keep; ++i)
        kept[i] = buffer_[(oldest + count_ - keep + i) % buffer_.size()];
    buffer_ = std::move(kept);
    count_ = keep;
    next_ = keep == size ? 0 : keep;
    sum_ =
        std::accumulate(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(keep), 0.0);
}

void MovingAverage::reset() {
    std::fill(buffer_.begin(), buffer_.end(), 0.0);
    next_ = 0;
    count_ = 0;
    sum_ = 0.0;
}

}  // namespace beltnav::core
