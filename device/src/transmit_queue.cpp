#include "beltnav/device/transmit_queue.h"

#include <algorithm>

namespace beltnav::device {

bool TransmitQueue::offer(std::span<const std::uint8_t> chunk) {
    if (chunk.size() > limit_bytes_ - std::min(limit_bytes_, bytes_.size())) {
        dropped_bytes_ += chunk.size();
        ++dropped_chunks_;
        return false;
    }
    bytes_.insert(bytes_.end(), chunk.begin(), chunk.end());
    return true;
}

void TransmitQueue::consume(std::size_t n) {
    bytes_.erase(bytes_.begin(),
                 bytes_.begin() + static_cast<std::ptrdiff_t>(std::min(n, bytes_.size())));
}

}  // namespace beltnav::device
