// Sync search, CRC check and resynchronisation for the belt-module protocol. The scan is
// stateless apart from its position, so input is parsed in place and only the tail of a
// feed() that holds an incomplete frame is copied.
#include "beltnav/device/frame_decoder.h"

#include <algorithm>
#include <cstring>
#include <utility>

namespace beltnav::device {

FrameDecoder::FrameDecoder(Handler handler, const FrameDecoderSettings& settings)
    : handler_(std::move(handler)), settings_(settings) {}

void FrameDecoder::reset() {
    diag_ = {};
    held_ = 0;
}

namespace {

/// CRC-valid frames seen, delivered or dropped: what a cut-off tail cannot contain.
std::uint64_t framesFound(const FrameDecoderDiagnostics& d) {
    return d.frames_ok + d.unknown_types + d.version_mismatches + d.malformed_payloads;
}

}  // namespace

std::size_t FrameDecoder::finish() {
    std::size_t delivered = 0;
    std::size_t pos = 0;
    // The earliest unfinished candidate after the last frame found, and the counters then.
    std::size_t tail = held_;
    FrameDecoderDiagnostics at_tail;
    while (pos < held_) {
        pos += scan(buffer_.data() + pos, held_ - pos, delivered);
        if (pos >= held_)
            break;
        // The scan stopped at a candidate the end leaves unfinished: a cut-off frame or a
        // false sync. Remember the first such after the last frame, then look past it.
        if (tail == held_ || framesFound(diag_) != framesFound(at_tail)) {
            tail = pos;
            at_tail = diag_;
        }
        ++diag_.bytes_skipped;
        ++pos;
    }
    std::size_t kept = 0;
    if (tail < held_ && framesFound(diag_) == framesFound(at_tail)) {
        // No frame behind it: the bytes from there on are one frame cut off by the end.
        diag_ = at_tail;
        kept = held_ - tail;
        std::memmove(buffer_.data(), buffer_.data() + tail, kept);
    }
    held_ = kept;
    return delivered;
}

std::size_t FrameDecoder::feed(const std::uint8_t* data, std::size_t n) {
    std::size_t delivered = 0;
    diag_.bytes_received += n;
    if (held_ > 0) {
        // Complete the held frame with at most one frame's worth of new bytes.
        const std::size_t old = held_;
        const std::size_t k = std::min(n, buffer_.size() - held_);
        if (k > 0) {
            std::memcpy(buffer_.data() + held_, data, k);
        }
        held_ += k;
        const std::size_t consumed = scan(buffer_.data(), held_, delivered);
        if (consumed < old) {
            // Still inside the held bytes: all of `data` fitted (see buffer_), nothing left.
            if (consumed > 0) {
                std::memmove(buffer_.data(), buffer_.data() + consumed, held_ - consumed);
                held_ -= consumed;
            }
            return delivered;
        }
        // The scan position moved into `data`; continue there in place.
        data += consumed - old;
        n -= consumed - old;
        held_ = 0;
    }
    const std::size_t consumed = scan(data, n, delivered);
    held_ = n - consumed;
    if (held_ > 0) {
        std::memcpy(buffer_.data(), data + consumed, held_);
    }
    return delivered;
}

std::size_t FrameDecoder::scan(const std::uint8_t* data, std::size_t n, std::size_t& delivered) {
    std::size_t pos = 0;
    while (pos < n) {
        const auto* hit =
            static_cast<const std::uint8_t*>(std::memchr(data + pos, kSync0, n - pos));
        if (hit == nullptr) {
            diag_.bytes_skipped += n - pos;
            pos = n;
            break;
        }
        const auto at = static_cast<std::size_t>(hit - data);
        diag_.bytes_skipped += at - pos;
        pos = at;
        const std::size_t avail = n - pos;
        if (avail < 2) {
            break;
        }
        if (data[pos + 1] != kSync1) {
            ++diag_.bytes_skipped;
            ++pos;
            continue;
        }
        if (avail < kHeaderBytes) {
            break;
        }
        const std::size_t length = wire::getU16(data + pos + 4);
        if (length > kMaxPayloadBytes) {
            // Resync at the byte after the false sync rather than trusting this length.
            ++diag_.oversize_frames;
            ++diag_.bytes_skipped;
            ++pos;
            continue;
        }
        const std::size_t total = kHeaderBytes + length + kCrcBytes;
        if (avail < total) {
            break;
        }
        const std::uint16_t crc = crc16CcittFalse(data + pos + 2, 4 + length);
        if (crc != wire::getU16(data + pos + kHeaderBytes + length)) {
            // A good frame may start inside this one: search again from the next byte.
            ++diag_.crc_errors;
            ++diag_.bytes_skipped;
            ++pos;
            continue;
        }
        if (accept(data + pos, length)) {
            ++delivered;
        }
        pos += total;
    }
    return pos;
}

bool FrameDecoder::accept(const std::uint8_t* frame, std::size_t length) {
    const std::uint8_t version = frame[2];
    const std::uint8_t type = frame[3];
    if (version != settings_.expected_version) {
        ++diag_.version_mismatches;
        diag_.last_mismatched_version = version;
        return false;
    }
    if (!isKnownFrameType(type)) {
        ++diag_.unknown_types;
        return false;
    }
    if (!isValidPayloadLength(type, length)) {
        ++diag_.malformed_payloads;
        return false;
    }
    const std::uint8_t* payload = frame + kHeaderBytes;
    if (type == static_cast<std::uint8_t>(FrameType::Sample)) {
        ++diag_.sample_frames;
        trackSequence(wire::getU32(payload));
    }
    ++diag_.frames_ok;
    if (handler_) {
        Frame f;
        f.version = version;
        f.type = type;
        f.payload = std::span<const std::uint8_t>(payload, length);
        f.bytes = std::span<const std::uint8_t>(frame, kHeaderBytes + length + kCrcBytes);
        handler_(f);
    }
    return true;
}

void FrameDecoder::trackSequence(std::uint32_t sequence) {
    if (diag_.has_sequence) {
        const std::uint32_t step = sequence - diag_.last_sequence;
        if (step >= 2 && step <= 0x80000000u) {
            ++diag_.sequence_gaps;
            diag_.samples_lost += step - 1;
        } else if (step != 1) {
            ++diag_.sequence_restarts;
        }
    }
    diag_.has_sequence = true;
    diag_.last_sequence = sequence;
}

}  // namespace beltnav::device
