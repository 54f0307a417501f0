// The belt-module wire protocol (docs/protocol.md): frame layout constants, type codes,
// payload structs, the CRC and payload parsing. Plain C++, no Qt, so it is fuzzed and shared
// by the host, the virtual module and recordings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

namespace beltnav::device {

inline constexpr std::uint8_t kSync0 = 0xA5;
inline constexpr std::uint8_t kSync1 = 0x5A;
inline constexpr std::uint8_t kProtocolVersion = 1;
/// sync (2) + version + type + length (2)
inline constexpr std::size_t kHeaderBytes = 6;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kMaxPayloadBytes = 256;
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + kMaxPayloadBytes + kCrcBytes;
inline constexpr std::size_t kMaxCalibrationBytes = 4096;
/// StoreCalibration carries blob_length, offset, blob_crc (6 bytes) before its data.
inline constexpr std::size_t kCalibrationChunkHeaderBytes = 6;
inline constexpr std::size_t kMaxCalibrationChunkBytes =
    kMaxPayloadBytes - kCalibrationChunkHeaderBytes;
inline constexpr std::size_t kSamplePayloadBytes = 26;
inline constexpr std::size_t kSampleFrameBytes = kHeaderBytes + kSamplePayloadBytes + kCrcBytes;
inline constexpr std::size_t kDeviceInfoPayloadBytes = 16;

enum class FrameType : std::uint8_t {
    // module -> host
    Sample = 0x01,
    DeviceInfo = 0x02,
    Ack = 0x03,
    Pong = 0x04,
    // host -> module
    StartStreaming = 0x10,
    StopStreaming = 0x11,
    SetRate = 0x12,
    GetInfo = 0x13,
    StoreCalibration = 0x14,
    Ping = 0x15,
    // Simulator only (virtual module), never real firmware; 0x72-0x7F reserved likewise.
    SimCommand = 0x70,
    SimEvent = 0x71,
};

/// True for the type codes of protocol version 1.
bool isKnownFrameType(std::uint8_t code);
/// Printable name of a type code ("Sample", ..., "Unknown").
const char* frameTypeName(std::uint8_t code);
/// Whether `length` is a valid payload length for the type (false for unknown types).
bool isValidPayloadLength(std::uint8_t code, std::size_t length);

/// Ack status; 0 acknowledges, anything else is a nack.
enum class AckStatus : std::uint8_t {
    Ok = 0,
    UnknownCommand = 1,
    BadLength = 2,
    InvalidArgument = 3,
    Busy = 4,
    CalibrationSequence = 5,
    StorageFailed = 6,
    Unsupported = 7,
};
/// What a nack status means, in a few words for the operator ("busy", "invalid argument").
const char* ackStatusText(AckStatus status);

/// Sample rates the module supports (Hz).
inline constexpr std::uint16_t kSupportedRates_hz[] = {50, 100, 200};

/// One raw IMU reading (26-byte payload).
struct SampleFrame {
    std::uint32_t sequence = 0;             ///< +1 per sample frame, wraps at 2^32
    std::uint64_t device_time_us = 0;       ///< module clock (µs since power-up)
    std::int16_t accel_lsb[3] = {0, 0, 0};  ///< ADXL345, full resolution, 4 mg/LSB
    std::int16_t gyro_lsb[3] = {0, 0, 0};   ///< ITG3200, 14.375 LSB/(°/s)
    std::int16_t temperature_lsb = 0;       ///< ITG3200 TEMP_OUT
    friend bool operator==(const SampleFrame&, const SampleFrame&) = default;
};

/// Answer to GetInfo (16-byte payload).
struct DeviceInfo {
    std::uint32_t serial_number = 0;
    std::uint8_t firmware_major = 0;
    std::uint8_t firmware_minor = 0;
    std::uint8_t firmware_patch = 0;
    std::uint8_t protocol_version = kProtocolVersion;
    std::uint8_t accel_range_g = 16;
    std::uint8_t flags = 0;  ///< bit 0: streaming
    std::uint16_t gyro_range_dps = 2000;
    std::uint16_t sample_rate_hz = 100;
    std::uint16_t calibration_bytes = 0;  ///< stored blob length, 0 if none
    static constexpr std::uint8_t kFlagStreaming = 0x01;
    friend bool operator==(const DeviceInfo&, const DeviceInfo&) = default;
};

struct Ack {
    std::uint8_t command = 0;  ///< type code of the answered command (may be unknown)
    AckStatus status = AckStatus::Ok;
    bool ok() const { return status == AckStatus::Ok; }
    friend bool operator==(const Ack&, const Ack&) = default;
};

struct Ping {
    std::uint32_t token = 0;
    friend bool operator==(const Ping&, const Ping&) = default;
};

struct Pong {
    std::uint32_t token = 0;  ///< the Ping's token, echoed
    friend bool operator==(const Pong&, const Pong&) = default;
};

struct StartStreaming {
    friend bool operator==(const StartStreaming&, const StartStreaming&) = default;
};
struct StopStreaming {
    friend bool operator==(const StopStreaming&, const StopStreaming&) = default;
};
struct GetInfo {
    friend bool operator==(const GetInfo&, const GetInfo&) = default;
};

struct SetRate {
    std::uint16_t rate_hz = 100;  ///< 50, 100 or 200 (others are nacked by the module)
    friend bool operator==(const SetRate&, const SetRate&) = default;
};

/// One chunk of a calibration blob. `data` is a view: valid as long as the bytes it was
/// parsed from (or the caller's blob when encoding).
struct StoreCalibrationChunk {
    std::uint16_t blob_length = 0;       ///< 1..kMaxCalibrationBytes, same in every chunk
    std::uint16_t offset = 0;            ///< position of `data` in the blob
    std::uint16_t blob_crc = 0;          ///< crc16CcittFalse of the whole blob
    std::span<const std::uint8_t> data;  ///< 1..kMaxCalibrationChunkBytes
    friend bool operator==(const StoreCalibrationChunk& a, const StoreCalibrationChunk& b);
};

/// Simulator-only command to the virtual module; payload defined by the simulator. View.
struct SimCommand {
    std::span<const std::uint8_t> payload;
    friend bool operator==(const SimCommand& a, const SimCommand& b);
};

/// Simulator-only message from the virtual module; payload defined by the simulator. View.
struct SimEvent {
    std::span<const std::uint8_t> payload;
    friend bool operator==(const SimEvent& a, const SimEvent& b);
};

/// Any protocol message, typed. Alternatives holding spans are views (see above).
using Message = std::variant<SampleFrame, DeviceInfo, Ack, Pong, StartStreaming, StopStreaming,
                             SetRate, GetInfo, StoreCalibrationChunk, Ping, SimCommand, SimEvent>;

/// Type code of a message.
FrameType frameTypeOf(const Message& message);

/// One CRC-valid frame as the decoder hands it over. Views into the decoder's buffer or the
/// caller's input: valid only during the callback.
struct Frame {
    std::uint8_t version = kProtocolVersion;
    std::uint8_t type = 0;                  ///< a FrameType code
    std::span<const std::uint8_t> payload;  ///< `length` bytes
    std::span<const std::uint8_t> bytes;    ///< the whole frame, sync to CRC (for recordings)
    FrameType frameType() const { return static_cast<FrameType>(type); }
};

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR), table-driven.
/// Pass a previous result as `crc` to continue over more bytes.
std::uint16_t crc16CcittFalse(std::span<const std::uint8_t> data, std::uint16_t crc = 0xFFFF);
std::uint16_t crc16CcittFalse(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

/// Decodes a sample payload; nullopt unless the frame is a Sample of the right length.
std::optional<SampleFrame> parseSample(const Frame& frame);
/// Decodes any known frame; nullopt for an unknown type or an invalid payload length.
/// Span members of the result point into `frame.payload`.
std::optional<Message> parseMessage(const Frame& frame);
/// Same, from a type code and payload.
std::optional<Message> parseMessage(std::uint8_t type, std::span<const std::uint8_t> payload);

/// Splits a calibration blob into StoreCalibration chunks (views into `blob`), in sending
/// order. Empty when the blob is empty or longer than kMaxCalibrationBytes.
std::vector<StoreCalibrationChunk> splitCalibrationBlob(
    std::span<const std::uint8_t> blob, std::size_t chunk_bytes = kMaxCalibrationChunkBytes);

/// Little-endian field access, for payload code (the simulator's SimCommand content too).
namespace wire {
inline void putU16(std::uint8_t* p, std::uint16_t v) {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(std::uint8_t* p, std::uint32_t v) {
    putU16(p, static_cast<std::uint16_t>(v));
    putU16(p + 2, static_cast<std::uint16_t>(v >> 16));
}
inline void putU64(std::uint8_t* p, std::uint64_t v) {
    putU32(p, static_cast<std::uint32_t>(v));
    putU32(p + 4, static_cast<std::uint32_t>(v >> 32));
}
inline void putI16(std::uint8_t* p, std::int16_t v) {
    putU16(p, static_cast<std::uint16_t>(v));
}
inline std::uint16_t getU16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t getU32(const std::uint8_t* p) {
    return static_cast<std::uint32_t>(getU16(p)) |
           (static_cast<std::uint32_t>(getU16(p + 2)) << 16);
}
inline std::uint64_t getU64(const std::uint8_t* p) {
    return static_cast<std::uint64_t>(getU32(p)) |
           (static_cast<std::uint64_t>(getU32(p + 4)) << 32);
}
inline std::int16_t getI16(const std::uint8_t* p) {
    return static_cast<std::int16_t>(getU16(p));
}
}  // namespace wire

}  // namespace beltnav::device
