#pragma once
// The session time line from the module's clock. Every reader of sample frames (the live link,
// the command-line readers of recordings) goes through it, so they agree on time.
#include <cstddef>
#include <cstdint>
#include <optional>

namespace beltnav::device {

/// Maps the module's microsecond clock to session time in seconds: 0 at the first sample, then
/// the clock's own time, so a pause in streaming stays on the time line as it happened. A clock
/// that does not go forward (a module that reset) is spliced: the session goes on one nominal
/// sample period after the last sample, and the splice is counted.
class SessionClock {
  public:
    /// `nominal_period_s` (default 0.01 s, 100 Hz) is the step assumed across a splice; a
    /// value that is not positive and finite keeps the default.
    explicit SessionClock(double nominal_period_s = 0.01);

    /// The step assumed across a later splice (the module's rate became known or changed);
    /// a value that is not positive and finite is ignored.
    void setNominalPeriod(double period_s);
    double nominalPeriod_s() const { return period_s_; }

    /// Session time of a sample with sequence number `sequence`, or nullopt for a sample
    /// that cannot be where its sequence number puts it: it continues the sequence (1 to 2³¹
    /// on from the last sample placed) yet its clock stood still, went back, or ran further
    /// ahead than that many samples at the slowest rate allow (2 × steps × 20 ms + 1 s). Such
    /// a frame passed its CRC by chance (one damaged frame in 65536 does), and one of them
    /// would move the whole time line; it is counted in implausible() and leaves the time
    /// line as it was. A restarted sequence (a reset, StartStreaming) is placed by map().
    /// Should the clock really jump with the sequence going on, three samples in a row that
    /// agree with each other are taken as the new run (two are lost).
    std::optional<double> place(std::uint32_t sequence, std::uint64_t device_time_us);
    /// The fewest sequence steps across which place() accepts a clock advance of
    /// `advance_us` (at least 1). A writer that numbers samples itself (an import) moves its
    /// sequence on by at least this much at a gap in time, so no reader refuses the sample
    /// after the gap.
    static std::uint32_t minimumSequenceSteps(std::uint64_t advance_us);
    /// Samples place() refused.
    std::size_t implausible() const { return implausible_; }
    /// Sequence number of the last sample place() placed; none before the first (or after
    /// reset()). The live link counts lost samples from it.
    std::optional<std::uint32_t> lastSequence() const {
        return has_sequence_ ? std::optional<std::uint32_t>(last_sequence_) : std::nullopt;
    }

    /// The next sample starts a new sequence (another module, or one not known to be the same,
    /// on another port): place() neither judges it against the last sequence number nor
    /// counts a gap from it. The time line goes on as map() places it.
    void forgetSequence() {
        has_sequence_ = false;
        candidates_ = 0;
    }
    /// Session time of a sample stamped `device_time_us`, in seconds.
    double map(std::uint64_t device_time_us);

    /// Starts a new session: the next sample is at 0 again; the splice count is cleared.
    void reset();

    /// Whether a sample has been mapped since construction or reset().
    bool started() const { return started_; }
    /// Times the device clock went back (or stood still) and was spliced.
    std::size_t splices() const { return splices_; }
    /// Session time of the last sample mapped, in seconds (0 before the first).
    double lastTime_s() const { return last_t_s_; }

  private:
    double period_s_;
    bool started_ = false;
    std::uint64_t base_us_ = 0;  // device time at the start of the current run
    std::uint64_t last_us_ = 0;  // device time of the last sample
    double base_t_s_ = 0.0;      // session time at base_us_
    double last_t_s_ = 0.0;
    std::size_t splices_ = 0;
    // place(): the last sample placed, and a run of refused ones that agree with each other.
    bool has_sequence_ = false;
    std::uint32_t last_sequence_ = 0;
    std::uint32_t candidate_sequence_ = 0;
    std::uint64_t candidate_us_ = 0;
    int candidates_ = 0;
    std::size_t implausible_ = 0;
};

}  // namespace beltnav::device
