// The bytes a module has sent that its link has not taken yet, under a transmit buffer's limit
// (beltnav-sim's pty: a host that reads slowly, or not at all for a while).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace beltnav::device {

/// A chunk of whole frames that does not fit under the limit is dropped whole, as a module's
/// firmware checks for room before it queues a frame: the link loses frames, never carries a
/// cut one. (Taking what fits cut the frame at the limit in two, and the host counted the
/// damage as a corrupt link.)
class TransmitQueue {
  public:
    /// `limit_bytes`: the most that may wait; a chunk longer than that is never queued.
    explicit TransmitQueue(std::size_t limit_bytes) : limit_bytes_(limit_bytes) {}

    /// Queues `chunk` (whole frames) when it fits beside what waits; otherwise drops it whole
    /// and counts it. True when queued; an empty chunk is queued.
    bool offer(std::span<const std::uint8_t> chunk);
    /// The bytes waiting, oldest first.
    std::span<const std::uint8_t> pending() const { return bytes_; }
    /// The first `n` pending bytes were sent (n beyond them: all).
    void consume(std::size_t n);
    /// Nothing that waits is sent (the host went away; the next one starts on a frame).
    void clear() { bytes_.clear(); }

    std::size_t limitBytes() const { return limit_bytes_; }
    std::uint64_t droppedBytes() const { return dropped_bytes_; }
    std::uint64_t droppedChunks() const { return dropped_chunks_; }

  private:
    std::size_t limit_bytes_;
    std::vector<std::uint8_t> bytes_;
    std::uint64_t dropped_bytes_ = 0;
    std::uint64_t dropped_chunks_ = 0;
};

}  // namespace beltnav::device
