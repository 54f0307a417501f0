// The virtual belt module: a byte-level stand-in for the firmware. Host bytes go in, protocol
// frames come out (answers, samples at the set rate with the unit's sensor errors and timing
// jitter, simulator events). Its motion is a live, commandable state: a still pose, a rate
// table, or a scripted Scenario of the physics library. Plain C++ (no QObject), driven by
// the host time passed to advance(), so a seed and a command script replay bit for bit.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/sensor_error_model.h"
#include "beltnav/device/sim_commands.h"
#include "beltnav/device/truth.h"

namespace beltnav::device {

/// One virtual unit. Defaults: seed 1, a typical low-cost unit, 100 Hz, warmed up, no faults.
struct VirtualModuleSettings {
    std::uint64_t seed = 1;
    /// Magnitudes the unit's errors are drawn from (with the seed, as ScenarioSimulator does),
    /// and the sample-time jitter (sample_jitter_s). Its sample_loss_probability is ignored:
    /// loss is a link fault here (sample_loss_probability below).
    SensorErrorSettings errors = SensorErrorSettings::typicalLowCost();
    /// Exact unit errors; when absent they are drawn from `errors`.
    std::optional<ImuErrors> unit_errors;
    std::uint16_t rate_hz = 100;  ///< 50, 100 or 200 at power-up
    std::uint32_t serial_number = 0x5EB1'7000;
    std::uint8_t firmware_major = 1;
    std::uint8_t firmware_minor = 0;
    std::uint8_t firmware_patch = 0;
    /// Die temperature over module time (s since power-up); the default is warmed up.
    TemperatureProfile temperature;
    /// Sends DeviceInfo at construction, as the firmware does at power-up.
    bool announce_at_power_up = true;
    double drop_byte_probability = 0.0;     ///< per sent byte
    double corrupt_byte_probability = 0.0;  ///< per sent byte
    double sample_loss_probability = 0.0;   ///< per sample (its sequence number is used up)
    /// Output bytes beyond this, when nobody drains output(), are dropped and counted.
    std::size_t output_limit_bytes = std::size_t{4} << 20;
};

/// What drives the sensors.
enum class MotionMode { Still, RateTable, Scenario };

struct VirtualModuleDiagnostics {
    double t_s = 0.0;  ///< module time (s since power-up), the last advance()
    bool streaming = false;
    std::uint16_t rate_hz = 100;
    MotionMode mode = MotionMode::Still;
    SimScenario scenario = SimScenario::Still;  ///< when mode == Scenario
    bool scenario_waiting = false;              ///< armed, starts with the next stream
    double scenario_elapsed_s = 0.0;
    double temperature_degc = 0.0;      ///< true die temperature now
    std::uint32_t next_sequence = 0;    ///< of the next sample instant
    std::uint64_t bytes_in = 0;         ///< host bytes received
    std::uint64_t commands = 0;         ///< host frames answered
    std::uint64_t nacks = 0;            ///< of them, answered with a non-Ok Ack
    std::uint64_t samples_sent = 0;     ///< sample frames sent
    std::uint64_t samples_lost = 0;     ///< sample instants withheld by the loss fault
    std::uint64_t bytes_sent = 0;       ///< bytes put into the output (after drops)
    std::uint64_t bytes_dropped = 0;    ///< by the drop fault
    std::uint64_t bytes_corrupted = 0;  ///< by the corruption fault
    std::uint64_t output_overflow_bytes = 0;
    std::uint64_t scenario_runs = 0;  ///< scenario starts, loops included
    std::uint64_t scenarios_ended = 0;
};

/// The preset scenarios by id. `size` in metres (walks) or seconds (still, warm-up: whole
/// run; poses, rate table: each step), 0 for the default (60 s still, 10 s per pose or rate
/// step, a 50 m line, a 20 m × 10 m rectangle, a 1800 s warm-up). Throws
/// std::invalid_argument for SimScenario::Loaded (no preset).
Scenario presetScenario(SimScenario id, double size = 0.0, std::uint64_t seed = 1);

/// The sensor attitude (world_from_sensor) of a calibration pose.
Mat3 calibrationPoseAttitude(CalibrationPose pose);

class VirtualModule {
  public:
    explicit VirtualModule(const VirtualModuleSettings& settings = {});
    ~VirtualModule();
    VirtualModule(const VirtualModule&) = delete;
    VirtualModule& operator=(const VirtualModule&) = delete;

    /// Host bytes, handled at the current module time (the last advance()). Answers go to
    /// output() at once.
    void receive(const std::uint8_t* data, std::size_t n);
    void receive(std::span<const std::uint8_t> bytes) { receive(bytes.data(), bytes.size()); }

    /// Moves module time to `t_s` (s since power-up; earlier times are ignored) and emits
    /// the samples due up to it, and any scenario-end event.
    void advance(double t_s);

    /// Bytes for the host, in order, since the last clearOutput().
    const std::vector<std::uint8_t>& output() const { return output_; }
    void clearOutput() { output_.clear(); }
    /// output() moved out (and cleared); allocates, for tests and tools.
    std::vector<std::uint8_t> takeOutput();

    // Direct control, the same as the SimCommands (a host sends those instead).
    void setPose(CalibrationPose pose);
    /// Any still attitude, world_from_sensor (a rotation).
    void setAttitude(const Mat3& world_from_sensor);
    void setRateTable(CalibrationPose pose, double rate_dps);
    /// Runs a preset now (or, when `wait_for_stream`, from the next StartStreaming so the
    /// stream and the scenario share time 0). Loaded runs the scenario of setLoadedScenario();
    /// false when there is none, or when the scenario cannot be run (validateScenario: a
    /// `size` that makes it longer than a day, say), with the reason in scenarioError().
    bool runScenario(SimScenario id, bool loop = false, double size = 0.0,
                     bool wait_for_stream = false);
    /// Why the last runScenario() refused (empty after one that ran).
    const QString& scenarioError() const { return scenario_error_; }
    /// The scenario SimScenario::Loaded refers to (e.g. from a file). Its rate, seed and unit
    /// are replaced by the module's when it runs; its temperature profile is kept.
    void setLoadedScenario(const Scenario& scenario);
    void setTemperature(double temperature_degc);
    void startWarmup(double ambient_degc, double operating_degc, double time_constant_s);
    void setLinkFaults(double drop_byte_probability, double corrupt_byte_probability,
                       double sample_loss_probability);

    // Truth, for tests and the UI.
    const ImuErrors& trueErrors() const { return unit_; }
    /// The unit's true calibration in beltnav's form (toCoreCalibration()).
    core::Calibration trueCalibration() const;
    /// The exact sensor inputs at module time `t_s` under the current motion.
    SensorTruth truthAt(double t_s) const;
    /// Ground truth of the running (or last) scenario, its time 0 at the scenario start.
    std::optional<Truth> scenarioTruth() const;
    /// Module time at which the running scenario started (NaN when waiting or none).
    double scenarioStart_s() const { return scenario_start_s_; }
    /// The last calibration blob stored and verified through StoreCalibration.
    const std::vector<std::uint8_t>& storedCalibration() const { return stored_blob_; }
    DeviceInfo deviceInfo() const;
    bool streaming() const { return streaming_; }
    std::uint16_t rate_hz() const { return rate_hz_; }
    double time_s() const { return now_s_; }
    const VirtualModuleDiagnostics& diagnostics() const;
    const VirtualModuleSettings& settings() const { return settings_; }
    /// The decoder of the host bytes (its counters show what the module received).
    const FrameDecoderDiagnostics& decoderDiagnostics() const { return decoder_.diagnostics(); }

  private:
    void onFrame(const Frame& frame);
    void onRejected(std::uint8_t type, std::size_t length);
    void handleStoreCalibration(const StoreCalibrationChunk& chunk);
    AckStatus handleSimCommand(std::span<const std::uint8_t> payload);
    void sendAck(std::uint8_t command, AckStatus status);
    void sendMessage(const Message& message);
    void sendBytes(const std::uint8_t* data, std::size_t n);
    void startStream();
    void startScenarioNow(double start_s);
    void endScenario(double end_s);
    void holdStill(const Mat3& world_from_sensor);
    void emitSample(const SampleClock::Tick& tick);
    double motionTime(double stream_tick_s) const;

    VirtualModuleSettings settings_;
    ImuErrors unit_;
    SensorErrorModel sensors_;
    FrameDecoder decoder_;
    FrameEncoder encoder_;
    std::vector<std::uint8_t> output_;
    double now_s_ = 0.0;

    // Host byte history, to find the header of a frame the decoder rejected (see receive()).
    std::array<std::uint8_t, kMaxFrameBytes> recent_{};
    std::size_t recent_count_ = 0;

    // Streaming.
    bool streaming_ = false;
    std::uint16_t rate_hz_ = 100;
    double stream_start_s_ = 0.0;
    std::uint32_t sequence_ = 0;
    std::unique_ptr<SampleClock> clock_;
    SampleClock::Tick pending_{};

    // Motion.
    MotionMode mode_ = MotionMode::Still;
    Mat3 attitude_ = Mat3::Identity();  // world_from_sensor when still / on the table
    Vec3 table_rate_radps_ = Vec3::Zero();
    TemperatureProfile temperature_;  // in module time
    std::optional<Scenario> loaded_;
    SimScenario scenario_id_ = SimScenario::Still;
    Scenario scenario_;  // prepared, with the module's rate, seed and unit
    std::unique_ptr<ScenarioSimulator> simulator_;
    bool scenario_waiting_ = false;
    QString scenario_error_;
    bool scenario_loop_ = false;
    double scenario_start_s_ = 0.0;
    std::uint32_t scenario_samples_ = 0;

    // Calibration storage.
    std::vector<std::uint8_t> pending_blob_;
    std::uint16_t pending_length_ = 0;
    std::uint16_t pending_crc_ = 0;
    std::vector<std::uint8_t> stored_blob_;
    // The last chunk accepted (offset > 0): the same chunk again is the host's retry after a
    // lost or late Ack, acknowledged again without touching the blob.
    struct AcceptedChunk {
        std::uint16_t blob_length = 0, offset = 0, blob_crc = 0;
        std::vector<std::uint8_t> data;
    };
    std::optional<AcceptedChunk> last_chunk_;

    // Link faults.
    double drop_p_ = 0.0;
    double corrupt_p_ = 0.0;
    double loss_p_ = 0.0;
    NormalGenerator link_random_;
    NormalGenerator loss_random_;

    mutable VirtualModuleDiagnostics diag_;
};

}  // namespace beltnav::device
