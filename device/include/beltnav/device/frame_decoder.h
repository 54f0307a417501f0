// Byte-stream decoder for the belt-module protocol (docs/protocol.md): finds frames, checks
// their CRC, resynchronises after corruption and counts what it saw. Pure class (bytes in,
// frames and counters out), so transports, replay and the fuzzer drive it alike.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "beltnav/device/protocol.h"

namespace beltnav::device {

struct FrameDecoderSettings {
    /// Protocol version accepted; CRC-valid frames of another version are counted and dropped.
    std::uint8_t expected_version = kProtocolVersion;
};

/// What the decoder has seen since construction or reset(). Counts only grow.
struct FrameDecoderDiagnostics {
    std::uint64_t bytes_received = 0;          ///< bytes passed to feed()
    std::uint64_t frames_ok = 0;               ///< frames delivered to the handler
    std::uint64_t crc_errors = 0;              ///< sync + header found, CRC wrong
    std::uint64_t bytes_skipped = 0;           ///< bytes that ended up in no CRC-valid frame
    std::uint64_t oversize_frames = 0;         ///< header with length > kMaxPayloadBytes
    std::uint64_t unknown_types = 0;           ///< CRC-valid, type code not in protocol v1
    std::uint64_t version_mismatches = 0;      ///< CRC-valid, version != expected_version
    std::uint64_t malformed_payloads = 0;      ///< CRC-valid, payload length wrong for its type
    std::uint64_t sample_frames = 0;           ///< delivered Sample frames
    std::uint64_t sequence_gaps = 0;           ///< times sample sequence numbers skipped ahead
    std::uint64_t samples_lost = 0;            ///< sequence numbers missing in those gaps
    std::uint64_t sequence_restarts = 0;       ///< sequence repeated or went back (device reset)
    std::uint8_t last_mismatched_version = 0;  ///< version byte of the last mismatch
    bool has_sequence = false;                 ///< a sample frame has been seen
    std::uint32_t last_sequence = 0;           ///< its sequence number
};

class FrameDecoder {
  public:
    /// Called once per delivered frame; the Frame's spans are valid only during the call.
    using Handler = std::function<void(const Frame&)>;

    explicit FrameDecoder(Handler handler, const FrameDecoderSettings& settings = {});

    /// Consumes `n` bytes, calling the handler for each complete valid frame; returns the
    /// number delivered. Bytes of an incomplete frame are kept for the next call. No
    /// allocation. Must not be called from inside the handler.
    std::size_t feed(const std::uint8_t* data, std::size_t n);
    std::size_t feed(std::span<const std::uint8_t> bytes) {
        return feed(bytes.data(), bytes.size());
    }

    /// Ends the stream (the link dropped, the file ended): the held bytes will never be
    /// completed, so they are scanned again as the last of the input. A false sync whose
    /// length runs past the end then no longer hides the good frames behind it: its first byte
    /// is skipped and the search goes on. Returns the frames delivered. What is still held
    /// afterwards (bufferedBytes()) is the one frame the end cut off, from its sync on, and is
    /// not counted in bytes_skipped; reset() before a new stream. Must not be called from
    /// inside the handler.
    std::size_t finish();

    /// Forgets buffered bytes, counters and the sequence history.
    void reset();

    /// Bytes held while waiting for the rest of a frame (or the second sync byte).
    std::size_t bufferedBytes() const { return held_; }
    const FrameDecoderDiagnostics& diagnostics() const { return diag_; }
    const FrameDecoderSettings& settings() const { return settings_; }

  private:
    std::size_t scan(const std::uint8_t* data, std::size_t n, std::size_t& delivered);
    bool accept(const std::uint8_t* frame, std::size_t length);
    void trackSequence(std::uint32_t sequence);

    Handler handler_;
    FrameDecoderSettings settings_;
    FrameDecoderDiagnostics diag_;
    // Holds the tail of one feed() (an incomplete frame, < kMaxFrameBytes) and up to one more
    // frame's worth of the next, so a frame split across calls is checked in one piece.
    std::array<std::uint8_t, 2 * kMaxFrameBytes> buffer_{};
    std::size_t held_ = 0;
};

}  // namespace beltnav::device
