// Builds belt-module protocol frames (docs/protocol.md) into a caller buffer or a vector.
// Used by the host for commands, by the virtual module for samples, and by tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "beltnav/device/protocol.h"

namespace beltnav::device {

class FrameEncoder {
  public:
    /// `version` goes into every frame's header; only tests want another than the default.
    explicit FrameEncoder(std::uint8_t version = kProtocolVersion) : version_(version) {}

    /// Frame size of a message (header + payload + CRC); 0 if its payload is not valid
    /// (e.g. a calibration chunk or simulator payload over the limits).
    static std::size_t frameSize(const Message& message);

    /// Writes one frame into `out`; returns its size, or 0 (nothing written) when `out` is
    /// too small or the message is invalid. Allocation-free.
    std::size_t encode(const Message& message, std::span<std::uint8_t> out) const;
    /// Sample fast path of the above (the virtual module streams these).
    std::size_t encode(const SampleFrame& sample, std::span<std::uint8_t> out) const;
    /// Appends one frame to `out`; returns the bytes appended (0 when invalid).
    std::size_t append(const Message& message, std::vector<std::uint8_t>& out) const;
    /// One frame as a new vector (empty when invalid).
    std::vector<std::uint8_t> frame(const Message& message) const;

    /// Any type code with any payload up to kMaxPayloadBytes, checked against nothing: for
    /// tests (unknown types, bad lengths) and for forwarding frames verbatim.
    std::size_t encodeRaw(std::uint8_t type, std::span<const std::uint8_t> payload,
                          std::span<std::uint8_t> out) const;
    std::size_t appendRaw(std::uint8_t type, std::span<const std::uint8_t> payload,
                          std::vector<std::uint8_t>& out) const;

    std::uint8_t version() const { return version_; }

  private:
    std::uint8_t version_;
};

}  // namespace beltnav::device
