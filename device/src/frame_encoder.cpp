// Frame building for the belt-module protocol: header, little-endian payload, CRC-16.
#include "beltnav/device/frame_encoder.h"

#include <cstring>
#include <variant>

namespace beltnav::device {

namespace {

constexpr std::size_t kInvalid = static_cast<std::size_t>(-1);

// Payload length of a message, kInvalid when it cannot be sent.
std::size_t payloadSize(const Message& message) {
    struct Visitor {
        std::size_t operator()(const SampleFrame&) const { return kSamplePayloadBytes; }
        std::size_t operator()(const DeviceInfo&) const { return kDeviceInfoPayloadBytes; }
        std::size_t operator()(const Ack&) const { return 2; }
        std::size_t operator()(const Pong&) const { return 4; }
        std::size_t operator()(const StartStreaming&) const { return 0; }
        std::size_t operator()(const StopStreaming&) const { return 0; }
        std::size_t operator()(const SetRate&) const { return 2; }
        std::size_t operator()(const GetInfo&) const { return 0; }
        std::size_t operator()(const StoreCalibrationChunk& c) const {
            return c.data.empty() || c.data.size() > kMaxCalibrationChunkBytes
                       ? kInvalid
                       : kCalibrationChunkHeaderBytes + c.data.size();
        }
        std::size_t operator()(const Ping&) const { return 4; }
        std::size_t operator()(const SimCommand& c) const {
            return c.payload.size() > kMaxPayloadBytes ? kInvalid : c.payload.size();
        }
        std::size_t operator()(const SimEvent& e) const {
            return e.payload.size() > kMaxPayloadBytes ? kInvalid : e.payload.size();
        }
    };
    return std::visit(Visitor{}, message);
}

void writeSamplePayload(const SampleFrame& s, std::uint8_t* p) {
    wire::putU32(p, s.sequence);
    wire::putU64(p + 4, s.device_time_us);
    for (int i = 0; i < 3; ++i) {
        wire::putI16(p + 12 + 2 * i, s.accel_lsb[i]);
        wire::putI16(p + 18 + 2 * i, s.gyro_lsb[i]);
    }
    wire::putI16(p + 24, s.temperature_lsb);
}

void copyBytes(std::uint8_t* p, std::span<const std::uint8_t> bytes) {
    if (!bytes.empty()) {
        std::memcpy(p, bytes.data(), bytes.size());
    }
}

// Writes the payload of a message whose payloadSize() is valid.
void writePayload(const Message& message, std::uint8_t* p) {
    struct Visitor {
        std::uint8_t* p;
        void operator()(const SampleFrame& s) const { writeSamplePayload(s, p); }
        void operator()(const DeviceInfo& d) const {
            wire::putU32(p, d.serial_number);
            p[4] = d.firmware_major;
            p[5] = d.firmware_minor;
            p[6] = d.firmware_patch;
            p[7] = d.protocol_version;
            p[8] = d.accel_range_g;
            p[9] = d.flags;
            wire::putU16(p + 10, d.gyro_range_dps);
            wire::putU16(p + 12, d.sample_rate_hz);
            wire::putU16(p + 14, d.calibration_bytes);
        }
        void operator()(const Ack& a) const {
            p[0] = a.command;
            p[1] = static_cast<std::uint8_t>(a.status);
        }
        void operator()(const Pong& pong) const { wire::putU32(p, pong.token); }
        void operator()(const StartStreaming&) const {}
        void operator()(const StopStreaming&) const {}
        void operator()(const SetRate& r) const { wire::putU16(p, r.rate_hz); }
        void operator()(const GetInfo&) const {}
        void operator()(const StoreCalibrationChunk& c) const {
            wire::putU16(p, c.blob_length);
            wire::putU16(p + 2, c.offset);
            wire::putU16(p + 4, c.blob_crc);
            copyBytes(p + kCalibrationChunkHeaderBytes, c.data);
        }
        void operator()(const Ping& ping) const { wire::putU32(p, ping.token); }
        void operator()(const SimCommand& c) const { copyBytes(p, c.payload); }
        void operator()(const SimEvent& e) const { copyBytes(p, e.payload); }
    };
    std::visit(Visitor{p}, message);
}

// Header around a payload already at out + kHeaderBytes, then the CRC.
void finishFrame(std::uint8_t version, std::uint8_t type, std::size_t length, std::uint8_t* out) {
    out[0] = kSync0;
    out[1] = kSync1;
    out[2] = version;
    out[3] = type;
    wire::putU16(out + 4, static_cast<std::uint16_t>(length));
    const std::uint16_t crc = crc16CcittFalse(out + 2, 4 + length);
    wire::putU16(out + kHeaderBytes + length, crc);
}

}  // namespace

std::size_t FrameEncoder::frameSize(const Message& message) {
    const std::size_t n = payloadSize(message);
    return n == kInvalid ? 0 : kHeaderBytes + n + kCrcBytes;
}

std::size_t FrameEncoder::encode(const SampleFrame& sample, std::span<std::uint8_t> out) const {
    if (out.size() < kSampleFrameBytes) {
        return 0;
    }
    writeSamplePayload(sample, out.data() + kHeaderBytes);
    finishFrame(version_, static_cast<std::uint8_t>(FrameType::Sample), kSamplePayloadBytes,
                out.data());
    return kSampleFrameBytes;
}

std::size_t FrameEncoder::encode(const Message& message, std::span<std::uint8_t> out) const {
    const std::size_t n = payloadSize(message);
    if (n == kInvalid || out.size() < kHeaderBytes + n + kCrcBytes) {
        return 0;
    }
    writePayload(message, out.data() + kHeaderBytes);
    finishFrame(version_, static_cast<std::uint8_t>(frameTypeOf(message)), n, out.data());
    return kHeaderBytes + n + kCrcBytes;
}

std::size_t FrameEncoder::append(const Message& message, std::vector<std::uint8_t>& out) const {
    const std::size_t size = frameSize(message);
    if (size == 0) {
        return 0;
    }
    const std::size_t start = out.size();
    out.resize(start + size);
    return encode(message, std::span<std::uint8_t>(out).subspan(start));
}

std::vector<std::uint8_t> FrameEncoder::frame(const Message& message) const {
    std::vector<std::uint8_t> out;
    append(message, out);
    return out;
}

std::size_t FrameEncoder::encodeRaw(std::uint8_t type, std::span<const std::uint8_t> payload,
                                    std::span<std::uint8_t> out) const {
    const std::size_t size = kHeaderBytes + payload.size() + kCrcBytes;
    if (payload.size() > kMaxPayloadBytes || out.size() < size) {
        return 0;
    }
    copyBytes(out.data() + kHeaderBytes, payload);
    finishFrame(version_, type, payload.size(), out.data());
    return size;
}

std::size_t FrameEncoder::appendRaw(std::uint8_t type, std::span<const std::uint8_t> payload,
                                    std::vector<std::uint8_t>& out) const {
    if (payload.size() > kMaxPayloadBytes) {
        return 0;
    }
    const std::size_t start = out.size();
    out.resize(start + kHeaderBytes + payload.size() + kCrcBytes);
    return encodeRaw(type, payload, std::span<std::uint8_t>(out).subspan(start));
}

}  // namespace beltnav::device
