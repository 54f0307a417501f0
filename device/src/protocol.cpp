// Type table, CRC and payload parsing of the belt-module wire protocol (docs/protocol.md).
#include "beltnav/device/protocol.h"

#include <algorithm>
#include <array>

namespace beltnav::device {

namespace {

constexpr std::array<std::uint16_t, 256> makeCrcTable() {
    std::array<std::uint16_t, 256> table{};
    for (std::size_t i = 0; i < table.size(); ++i) {
        auto crc = static_cast<std::uint16_t>(i << 8);
        for (int bit = 0; bit < 8; ++bit) {
            crc = (crc & 0x8000u) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u)
                                       : static_cast<std::uint16_t>(crc << 1);
        }
        table[i] = crc;
    }
    return table;
}

constexpr std::array<std::uint16_t, 256> kCrcTable = makeCrcTable();

bool sameBytes(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
    return std::ranges::equal(a, b);
}

}  // namespace

std::uint16_t crc16CcittFalse(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
    for (std::size_t i = 0; i < n; ++i) {
        crc = static_cast<std::uint16_t>((crc << 8) ^ kCrcTable[((crc >> 8) ^ data[i]) & 0xFFu]);
    }
    return crc;
}

std::uint16_t crc16CcittFalse(std::span<const std::uint8_t> data, std::uint16_t crc) {
    return crc16CcittFalse(data.data(), data.size(), crc);
}

bool isKnownFrameType(std::uint8_t code) {
    switch (static_cast<FrameType>(code)) {
        case FrameType::Sample:
        case FrameType::DeviceInfo:
        case FrameType::Ack:
        case FrameType::Pong:
        case FrameType::StartStreaming:
        case FrameType::StopStreaming:
        case FrameType::SetRate:
        case FrameType::GetInfo:
        case FrameType::StoreCalibration:
        case FrameType::Ping:
        case FrameType::SimCommand:
        case FrameType::SimEvent:
            return true;
    }
    return false;
}

const char* frameTypeName(std::uint8_t code) {
    switch (static_cast<FrameType>(code)) {
        case FrameType::Sample:
            return "Sample";
        case FrameType::DeviceInfo:
            return "DeviceInfo";
        case FrameType::Ack:
            return "Ack";
        case FrameType::Pong:
            return "Pong";
        case FrameType::StartStreaming:
            return "StartStreaming";
        case FrameType::StopStreaming:
            return "StopStreaming";
        case FrameType::SetRate:
            return "SetRate";
        case FrameType::GetInfo:
            return "GetInfo";
        case FrameType::StoreCalibration:
            return "StoreCalibration";
        case FrameType::Ping:
            return "Ping";
        case FrameType::SimCommand:
            return "SimCommand";
        case FrameType::SimEvent:
            return "SimEvent";
    }
    return "Unknown";
}

const char* ackStatusText(AckStatus status) {
    switch (status) {
        case AckStatus::Ok:
            return "ok";
        case AckStatus::UnknownCommand:
            return "unknown command";
        case AckStatus::BadLength:
            return "bad length";
        case AckStatus::InvalidArgument:
            return "invalid argument";
        case AckStatus::Busy:
            return "busy";
        case AckStatus::CalibrationSequence:
            return "calibration chunk out of sequence";
        case AckStatus::StorageFailed:
            return "storage failed";
        case AckStatus::Unsupported:
            return "unsupported";
    }
    return "unknown status";
}

bool isValidPayloadLength(std::uint8_t code, std::size_t length) {
    switch (static_cast<FrameType>(code)) {
        case FrameType::Sample:
            return length == kSamplePayloadBytes;
        case FrameType::DeviceInfo:
            return length == kDeviceInfoPayloadBytes;
        case FrameType::Ack:
        case FrameType::SetRate:
            return length == 2;
        case FrameType::Pong:
        case FrameType::Ping:
            return length == 4;
        case FrameType::StartStreaming:
        case FrameType::StopStreaming:
        case FrameType::GetInfo:
            return length == 0;
        case FrameType::StoreCalibration:
            return length > kCalibrationChunkHeaderBytes && length <= kMaxPayloadBytes;
        case FrameType::SimCommand:
        case FrameType::SimEvent:
            return length <= kMaxPayloadBytes;
    }
    return false;
}

bool operator==(const StoreCalibrationChunk& a, const StoreCalibrationChunk& b) {
    return a.blob_length == b.blob_length && a.offset == b.offset && a.blob_crc == b.blob_crc &&
           sameBytes(a.data, b.data);
}

bool operator==(const SimCommand& a, const SimCommand& b) {
    return sameBytes(a.payload, b.payload);
}

bool operator==(const SimEvent& a, const SimEvent& b) {
    return sameBytes(a.payload, b.payload);
}

FrameType frameTypeOf(const Message& message) {
    struct Visitor {
        FrameType operator()(const SampleFrame&) const { return FrameType::Sample; }
        FrameType operator()(const DeviceInfo&) const { return FrameType::DeviceInfo; }
        FrameType operator()(const Ack&) const { return FrameType::Ack; }
        FrameType operator()(const Pong&) const { return FrameType::Pong; }
        FrameType operator()(const StartStreaming&) const { return FrameType::StartStreaming; }
        FrameType operator()(const StopStreaming&) const { return FrameType::StopStreaming; }
        FrameType operator()(const SetRate&) const { return FrameType::SetRate; }
        FrameType operator()(const GetInfo&) const { return FrameType::GetInfo; }
        FrameType operator()(const StoreCalibrationChunk&) const {
            return FrameType::StoreCalibration;
        }
        FrameType operator()(const Ping&) const { return FrameType::Ping; }
        FrameType operator()(const SimCommand&) const { return FrameType::SimCommand; }
        FrameType operator()(const SimEvent&) const { return FrameType::SimEvent; }
    };
    return std::visit(Visitor{}, message);
}

std::optional<SampleFrame> parseSample(const Frame& frame) {
    if (frame.type != static_cast<std::uint8_t>(FrameType::Sample) ||
        frame.payload.size() != kSamplePayloadBytes) {
        return std::nullopt;
    }
    const std::uint8_t* p = frame.payload.data();
    SampleFrame s;
    s.sequence = wire::getU32(p);
    s.device_time_us = wire::getU64(p + 4);
    for (int i = 0; i < 3; ++i) {
        s.accel_lsb[i] = wire::getI16(p + 12 + 2 * i);
        s.gyro_lsb[i] = wire::getI16(p + 18 + 2 * i);
    }
    s.temperature_lsb = wire::getI16(p + 24);
    return s;
}

std::optional<Message> parseMessage(std::uint8_t type, std::span<const std::uint8_t> payload) {
    if (!isValidPayloadLength(type, payload.size())) {
        return std::nullopt;
    }
    const std::uint8_t* p = payload.data();
    switch (static_cast<FrameType>(type)) {
        case FrameType::Sample: {
            Frame f;
            f.type = type;
            f.payload = payload;
            return Message{*parseSample(f)};
        }
        case FrameType::DeviceInfo: {
            DeviceInfo d;
            d.serial_number = wire::getU32(p);
            d.firmware_major = p[4];
            d.firmware_minor = p[5];
            d.firmware_patch = p[6];
            d.protocol_version = p[7];
            d.accel_range_g = p[8];
            d.flags = p[9];
            d.gyro_range_dps = wire::getU16(p + 10);
            d.sample_rate_hz = wire::getU16(p + 12);
            d.calibration_bytes = wire::getU16(p + 14);
            return Message{d};
        }
        case FrameType::Ack:
            return Message{Ack{p[0], static_cast<AckStatus>(p[1])}};
        case FrameType::Pong:
            return Message{Pong{wire::getU32(p)}};
        case FrameType::StartStreaming:
            return Message{StartStreaming{}};
        case FrameType::StopStreaming:
            return Message{StopStreaming{}};
        case FrameType::SetRate:
            return Message{SetRate{wire::getU16(p)}};
        case FrameType::GetInfo:
            return Message{GetInfo{}};
        case FrameType::StoreCalibration: {
            StoreCalibrationChunk c;
            c.blob_length = wire::getU16(p);
            c.offset = wire::getU16(p + 2);
            c.blob_crc = wire::getU16(p + 4);
            c.data = payload.subspan(kCalibrationChunkHeaderBytes);
            return Message{c};
        }
        case FrameType::Ping:
            return Message{Ping{wire::getU32(p)}};
        case FrameType::SimCommand:
            return Message{SimCommand{payload}};
        case FrameType::SimEvent:
            return Message{SimEvent{payload}};
    }
    return std::nullopt;
}

std::optional<Message> parseMessage(const Frame& frame) {
    return parseMessage(frame.type, frame.payload);
}

std::vector<StoreCalibrationChunk> splitCalibrationBlob(std::span<const std::uint8_t> blob,
                                                        std::size_t chunk_bytes) {
    std::vector<StoreCalibrationChunk> chunks;
    if (blob.empty() || blob.size() > kMaxCalibrationBytes || chunk_bytes == 0) {
        return chunks;
    }
    chunk_bytes = std::min(chunk_bytes, kMaxCalibrationChunkBytes);
    const std::uint16_t crc = crc16CcittFalse(blob);
    for (std::size_t offset = 0; offset < blob.size(); offset += chunk_bytes) {
        StoreCalibrationChunk c;
        c.blob_length = static_cast<std::uint16_t>(blob.size());
        c.offset = static_cast<std::uint16_t>(offset);
        c.blob_crc = crc;
        c.data = blob.subspan(offset, std::min(chunk_bytes, blob.size() - offset));
        chunks.push_back(c);
    }
    return chunks;
}

}  // namespace beltnav::device
