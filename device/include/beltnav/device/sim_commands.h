// Payloads of the simulator-only SimCommand (0x70) and SimEvent (0x71) frames: how a host puts
// the virtual belt module into a pose, onto a rate table, through a scenario or a warm-up, and
// how it injects link faults. Wire layout in docs/protocol.md, "Virtual module commands".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

namespace beltnav::device {

/// First payload byte of a SimCommand.
enum class SimOpcode : std::uint8_t {
    SetPose = 0x01,         ///< u8 pose
    SetAttitude = 0x02,     ///< f32 w, x, y, z
    SetRateTable = 0x03,    ///< u8 pose (the axis pointing up), f32 rate (°/s)
    RunScenario = 0x04,     ///< u8 scenario, u8 flags, f32 size
    SetTemperature = 0x05,  ///< f32 die temperature (°C)
    StartWarmup = 0x06,     ///< f32 ambient (°C), f32 operating (°C), f32 time constant (s)
    InjectFaults = 0x07,    ///< f32 byte drop, f32 byte corruption, f32 sample loss probability
};

/// First payload byte of a SimEvent.
enum class SimEventCode : std::uint8_t {
    ScenarioEnded = 0x01,  ///< u8 scenario, u8 flags, u32 samples, f32 duration (s)
};

/// The six still calibration poses, named by the sensor axis that points up (same order and
/// rotations as sixPoses() of the physics library).
enum class CalibrationPose : std::uint8_t { XUp = 0, XDown, YUp, YDown, ZUp, ZDown };
inline constexpr int kCalibrationPoseCount = 6;

/// Scenarios the module can run by id; Loaded is the one the program handed it (a file).
enum class SimScenario : std::uint8_t {
    Still = 0,
    Poses = 1,
    RateTable = 2,
    WalkLine = 3,
    WalkRectangle = 4,
    Warmup = 5,
    Loaded = 0xFF,
};

/// "still", "poses", "rate-table", "walk-line", "walk-rectangle", "warmup", "loaded".
const char* simScenarioName(SimScenario scenario);
std::optional<SimScenario> simScenarioFromName(std::string_view name);

struct SimSetPose {
    CalibrationPose pose = CalibrationPose::ZUp;
};
/// Any still attitude: the unit quaternion of world_from_sensor (z-up world).
struct SimSetAttitude {
    double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};
/// Still on a rate table turning about the vertical at `rate_dps`, with the axis named by
/// `pose` pointing up (so the sensor rate is ±rate along that axis).
struct SimSetRateTable {
    CalibrationPose pose = CalibrationPose::ZUp;
    double rate_dps = 0.0;
};
/// Runs a scenario from its start. `size` is its length in metres (walks) or seconds (still
/// and warm-up: the whole run; poses and rate table: each step); 0 picks the default.
struct SimRunScenario {
    SimScenario scenario = SimScenario::Still;
    bool loop = false;
    double size = 0.0;
    static constexpr std::uint8_t kFlagLoop = 0x01;
};
/// Holds the die temperature constant from now on.
struct SimSetTemperature {
    double temperature_degc = 25.0;
};
/// Powers the sensors on now from `ambient_degc`, approaching `operating_degc`.
struct SimStartWarmup {
    double ambient_degc = 22.0;
    double operating_degc = 35.0;
    double time_constant_s = 600.0;
};
/// Link faults from now on; each probability in [0, 1], per byte (drop, corrupt) of
/// everything the module sends, or per sample (loss: the sequence number is used up).
struct SimInjectFaults {
    double drop_byte_probability = 0.0;
    double corrupt_byte_probability = 0.0;
    double sample_loss_probability = 0.0;
};

using SimCommandMessage = std::variant<SimSetPose, SimSetAttitude, SimSetRateTable, SimRunScenario,
                                       SimSetTemperature, SimStartWarmup, SimInjectFaults>;

/// A scenario finished (it restarts at once when `restarting`).
struct SimScenarioEnded {
    SimScenario scenario = SimScenario::Still;
    bool restarting = false;
    std::uint32_t samples = 0;  ///< sample instants of the run, lost ones included
    double duration_s = 0.0;
    static constexpr std::uint8_t kFlagRestarting = 0x01;
    friend bool operator==(const SimScenarioEnded&, const SimScenarioEnded&) = default;
};

/// A SimCommand or SimEvent payload in a fixed buffer, so encoding never allocates.
struct SimPayload {
    static constexpr std::size_t kCapacity = 24;
    std::array<std::uint8_t, kCapacity> bytes{};
    std::size_t size = 0;
    std::span<const std::uint8_t> span() const { return {bytes.data(), size}; }
};

/// Why parseSimCommand() refused a payload.
enum class SimParseError { None, Empty, UnknownOpcode, BadLength, InvalidArgument };

SimPayload encodeSimCommand(const SimCommandMessage& command);
/// nullopt with the reason in `error` for an empty, unknown, wrongly sized or out-of-range
/// payload (a pose index > 5, a probability outside [0, 1], a non-finite number...).
std::optional<SimCommandMessage> parseSimCommand(std::span<const std::uint8_t> payload,
                                                 SimParseError* error = nullptr);
SimPayload encodeSimEvent(const SimScenarioEnded& event);
std::optional<SimScenarioEnded> parseSimEvent(std::span<const std::uint8_t> payload);

/// A whole SimCommand frame (header, payload, CRC), for hosts and tests.
std::vector<std::uint8_t> simCommandFrame(const SimCommandMessage& command);

}  // namespace beltnav::device
