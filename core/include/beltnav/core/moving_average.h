// Causal moving average over the last N samples, O(1) per sample, no allocation after
// construction. Used to smooth a3D before peak and zero-crossing detection (paper, Fig. 4).
#pragma once

#include <cstddef>
#include <vector>

namespace beltnav::core {

/// Mean of the last `window_samples` inputs. Before the window has filled it is the mean of
/// the inputs so far, so the output is defined from the first sample on (no start-up dip).
class MovingAverage {
  public:
    /// `window_samples` < 1 is treated as 1 (no smoothing).
    explicit MovingAverage(int window_samples = 1);

    /// Pushes `x` and returns the new mean.
    double update(double x);
    void reset();
    /// Changes the window to `window_samples` (< 1 treated as 1) and keeps the newest inputs
    /// that fit in it, so the mean goes on from what was averaged instead of starting over.
    void resize(int window_samples);

    double value() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
    int windowSamples() const { return static_cast<int>(buffer_.size()); }
    /// Number of samples currently averaged (saturates at windowSamples()).
    int count() const { return static_cast<int>(count_); }

  private:
    std::vector<double> buffer_;
    std::size_t next_ = 0;
    std::size_t count_ = 0;
    double sum_ = 0.0;
};

}  // namespace beltnav::core
