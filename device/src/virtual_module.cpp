// The virtual belt module (firmware stand-in): see virtual_module.h and docs/protocol.md.
#include "beltnav/device/virtual_module.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace beltnav::device {

namespace {

// Seed streams: 0 unit errors, 1 sensor noise, 2 sample clock (the same as ScenarioSimulator,
// so a scenario streamed from its start reproduces the offline samples), then the module's own.
constexpr std::uint64_t kStreamUnit = 0;
constexpr std::uint64_t kStreamNoise = 1;
constexpr std::uint64_t kStreamClock = 2;
constexpr std::uint64_t kStreamLink = 10;
constexpr std::uint64_t kStreamLoss = 11;

const Vec3 kUpForce(0.0, 0.0, core::kStandardGravity_mps2);  // f = Rᵀ(a − g) at rest

bool isSupportedRate(std::uint16_t rate) {
    return std::find(std::begin(kSupportedRates_hz), std::end(kSupportedRates_hz), rate) !=
           std::end(kSupportedRates_hz);
}

bool isHostCommand(std::uint8_t type) {
    switch (static_cast<FrameType>(type)) {
        case FrameType::StartStreaming:
        case FrameType::StopStreaming:
        case FrameType::SetRate:
        case FrameType::GetInfo:
        case FrameType::StoreCalibration:
        case FrameType::Ping:
        case FrameType::SimCommand:
            return true;
        default:
            return false;
    }
}

ImuErrors unitOf(const VirtualModuleSettings& s) {
    return s.unit_errors ? *s.unit_errors
                         : drawImuErrors(s.errors, deriveSeed(s.seed, kStreamUnit));
}

TemperatureProfile shifted(TemperatureProfile p, double by_s) {
    p.power_on_s += by_s;
    return p;
}

double clampProbability(double p) {
    return std::isfinite(p) ? std::clamp(p, 0.0, 1.0) : 0.0;
}

}  // namespace

Mat3 calibrationPoseAttitude(CalibrationPose pose) {
    const int i = static_cast<int>(pose);
    return poseWithAxisUp(i / 2, i % 2 == 0 ? 1 : -1);
}

Scenario presetScenario(SimScenario id, double size, std::uint64_t seed) {
    auto pick = [size](double fallback) { return size > 0.0 ? size : fallback; };
    Scenario s;
    s.seed = seed;
    switch (id) {
        case SimScenario::Still:
            s.name = "still";
            s.kind = ScenarioKind::Poses;
            s.poses = {PoseStep{calibrationPoseAttitude(CalibrationPose::ZUp), pick(60.0), "+z"}};
            return s;
        case SimScenario::Poses:
            s.name = "six poses";
            s.kind = ScenarioKind::Poses;
            s.poses = sixPoses(pick(10.0));
            return s;
        case SimScenario::RateTable: {
            s.name = "rate table";
            s.kind = ScenarioKind::RateTable;
            s.rate_axis_body = Vec3::UnitZ();
            const double step = pick(10.0);
            // Both signs of two rates: the bias cancels in the differences, the scale does not.
            s.rate_steps = {{100.0, step}, {-100.0, step}, {300.0, step}, {-300.0, step}};
            return s;
        }
        case SimScenario::WalkLine: {
            Scenario w = straightWalkScenario(pick(50.0), seed);
            w.name = "walk line";
            return w;
        }
        case SimScenario::WalkRectangle: {
            const double width = pick(20.0);
            Scenario w = rectangleWalkScenario(width, 0.5 * width, seed);
            w.name = "walk rectangle";
            return w;
        }
        case SimScenario::Warmup:
            s.name = "warm-up";
            s.kind = ScenarioKind::Poses;
            s.poses = {PoseStep{calibrationPoseAttitude(CalibrationPose::ZUp), pick(1800.0), "+z"}};
            s.temperature.power_on_s = 0.0;
            return s;
        case SimScenario::Loaded:
            break;
    }
    throw std::invalid_argument("presetScenario: no preset for this scenario id");
}

VirtualModule::VirtualModule(const VirtualModuleSettings& settings)
    : settings_(settings),
      unit_(unitOf(settings)),
      sensors_(unit_, deriveSeed(settings.seed, kStreamNoise)),
      decoder_([this](const Frame& f) { onFrame(f); }),
      rate_hz_(isSupportedRate(settings.rate_hz) ? settings.rate_hz : 100),
      attitude_(calibrationPoseAttitude(CalibrationPose::ZUp)),
      temperature_(settings.temperature),
      drop_p_(clampProbability(settings.drop_byte_probability)),
      corrupt_p_(clampProbability(settings.corrupt_byte_probability)),
      loss_p_(clampProbability(settings.sample_loss_probability)),
      link_random_(deriveSeed(settings.seed, kStreamLink)),
      loss_random_(deriveSeed(settings.seed, kStreamLoss)) {
    output_.reserve(64 * 1024);
    pending_blob_.reserve(kMaxCalibrationBytes);
    if (settings_.announce_at_power_up) {
        sendMessage(deviceInfo());
    }
}

VirtualModule::~VirtualModule() = default;

std::vector<std::uint8_t> VirtualModule::takeOutput() {
    std::vector<std::uint8_t> out;
    out.reserve(output_.capacity());
    out.swap(output_);
    return out;
}

// ---- host bytes -----------------------------------------------------------------------------

void VirtualModule::receive(const std::uint8_t* data, std::size_t n) {
    diag_.bytes_in += n;
    // The decoder drops CRC-valid frames of unknown type or bad length without a callback,
    // yet the firmware must nack them. So bytes go in one at a time, and when a drop counter
    // moves, the rejected frame ends at this byte: its header is found in the byte history.
    for (std::size_t i = 0; i < n; ++i) {
        recent_[recent_count_ % recent_.size()] = data[i];
        ++recent_count_;
        const std::uint64_t unknown = decoder_.diagnostics().unknown_types;
        const std::uint64_t malformed = decoder_.diagnostics().malformed_payloads;
        decoder_.feed(data + i, 1);
        if (decoder_.diagnostics().unknown_types == unknown &&
            decoder_.diagnostics().malformed_payloads == malformed) {
            continue;
        }
        std::array<std::uint8_t, kMaxFrameBytes> frame{};
        const std::size_t held = std::min(recent_count_, recent_.size());
        for (std::size_t length = 0; length <= kMaxPayloadBytes; ++length) {
            const std::size_t total = kHeaderBytes + length + kCrcBytes;
            if (total > held) {
                break;
            }
            for (std::size_t k = 0; k < total; ++k) {
                frame[k] = recent_[(recent_count_ - total + k) % recent_.size()];
            }
            if (frame[0] != kSync0 || frame[1] != kSync1 ||
                wire::getU16(frame.data() + 4) != length) {
                continue;
            }
            const std::uint16_t crc = crc16CcittFalse(frame.data() + 2, kHeaderBytes - 2 + length);
            if (crc == wire::getU16(frame.data() + kHeaderBytes + length)) {
                onRejected(frame[3], length);
                break;
            }
        }
    }
}

void VirtualModule::onRejected(std::uint8_t type, std::size_t /*length*/) {
    ++diag_.commands;
    sendAck(type, isHostCommand(type) ? AckStatus::BadLength : AckStatus::UnknownCommand);
}

void VirtualModule::onFrame(const Frame& frame) {
    const std::optional<Message> message = parseMessage(frame);
    ++diag_.commands;
    if (!message) {
        sendAck(frame.type, AckStatus::BadLength);
        return;
    }
    switch (frame.frameType()) {
        case FrameType::StartStreaming:
            startStream();
            sendAck(frame.type, AckStatus::Ok);
            return;
        case FrameType::StopStreaming:
            streaming_ = false;
            sendAck(frame.type, AckStatus::Ok);
            return;
        case FrameType::SetRate: {
            const std::uint16_t rate = std::get<SetRate>(*message).rate_hz;
            if (streaming_) {
                sendAck(frame.type, AckStatus::Busy);
            } else if (!isSupportedRate(rate)) {
                sendAck(frame.type, AckStatus::InvalidArgument);
            } else {
                rate_hz_ = rate;
                sendAck(frame.type, AckStatus::Ok);
            }
            return;
        }
        case FrameType::GetInfo:
            sendMessage(deviceInfo());
            return;
        case FrameType::Ping:
            sendMessage(Pong{std::get<Ping>(*message).token});
            return;
        case FrameType::StoreCalibration:
            handleStoreCalibration(std::get<StoreCalibrationChunk>(*message));
            return;
        case FrameType::SimCommand:
            sendAck(frame.type, handleSimCommand(frame.payload));
            return;
        default:  // module -> host types are no commands
            sendAck(frame.type, AckStatus::UnknownCommand);
            return;
    }
}

void VirtualModule::handleStoreCalibration(const StoreCalibrationChunk& chunk) {
    constexpr auto kType = static_cast<std::uint8_t>(FrameType::StoreCalibration);
    if (streaming_) {
        sendAck(kType, AckStatus::Busy);
        return;
    }
    if (chunk.offset > 0 && last_chunk_ && last_chunk_->offset == chunk.offset &&
        last_chunk_->blob_length == chunk.blob_length && last_chunk_->blob_crc == chunk.blob_crc &&
        std::equal(chunk.data.begin(), chunk.data.end(), last_chunk_->data.begin(),
                   last_chunk_->data.end())) {
        sendAck(kType, AckStatus::Ok);  // a retry of what was already taken
        return;
    }
    auto refuse = [this] {
        pending_blob_.clear();
        pending_length_ = 0;
        last_chunk_.reset();
        sendAck(kType, AckStatus::CalibrationSequence);
    };
    if (chunk.offset == 0) {
        pending_blob_.clear();
        pending_length_ = chunk.blob_length;
        pending_crc_ = chunk.blob_crc;
    } else if (pending_length_ == 0 || chunk.blob_length != pending_length_ ||
               chunk.blob_crc != pending_crc_ || chunk.offset != pending_blob_.size()) {
        refuse();
        return;
    }
    if (chunk.blob_length == 0 || chunk.blob_length > kMaxCalibrationBytes ||
        chunk.offset + chunk.data.size() > chunk.blob_length) {
        refuse();
        return;
    }
    pending_blob_.insert(pending_blob_.end(), chunk.data.begin(), chunk.data.end());
    last_chunk_ = AcceptedChunk{chunk.blob_length, chunk.offset, chunk.blob_crc,
                                std::vector<std::uint8_t>(chunk.data.begin(), chunk.data.end())};
    if (pending_blob_.size() < pending_length_) {
        sendAck(kType, AckStatus::Ok);
        return;
    }
    if (crc16CcittFalse(pending_blob_) != pending_crc_) {
        refuse();
        return;
    }
    stored_blob_ = pending_blob_;
    pending_blob_.clear();
    pending_length_ = 0;
    sendAck(kType, AckStatus::Ok);
}

AckStatus VirtualModule::handleSimCommand(std::span<const std::uint8_t> payload) {
    SimParseError error = SimParseError::None;
    const std::optional<SimCommandMessage> command = parseSimCommand(payload, &error);
    if (!command) {
        switch (error) {
            case SimParseError::BadLength:
                return AckStatus::BadLength;
            case SimParseError::InvalidArgument:
                return AckStatus::InvalidArgument;
            default:
                return AckStatus::UnknownCommand;
        }
    }
    if (const auto* c = std::get_if<SimSetPose>(&*command)) {
        setPose(c->pose);
    } else if (const auto* a = std::get_if<SimSetAttitude>(&*command)) {
        const Eigen::Quaterniond q(a->w, a->x, a->y, a->z);
        setAttitude(q.normalized().toRotationMatrix());
    } else if (const auto* r = std::get_if<SimSetRateTable>(&*command)) {
        setRateTable(r->pose, r->rate_dps);
    } else if (const auto* s = std::get_if<SimRunScenario>(&*command)) {
        // Not streaming: the scenario waits for the stream, so the host sees it from t = 0.
        if (!runScenario(s->scenario, s->loop, s->size, !streaming_)) {
            return AckStatus::InvalidArgument;
        }
    } else if (const auto* t = std::get_if<SimSetTemperature>(&*command)) {
        setTemperature(t->temperature_degc);
    } else if (const auto* w = std::get_if<SimStartWarmup>(&*command)) {
        startWarmup(w->ambient_degc, w->operating_degc, w->time_constant_s);
    } else if (const auto* f = std::get_if<SimInjectFaults>(&*command)) {
        setLinkFaults(f->drop_byte_probability, f->corrupt_byte_probability,
                      f->sample_loss_probability);
    }
    return AckStatus::Ok;
}

// ---- output ---------------------------------------------------------------------------------

void VirtualModule::sendAck(std::uint8_t command, AckStatus status) {
    if (status != AckStatus::Ok) {
        ++diag_.nacks;
    }
    sendMessage(Ack{command, status});
}

void VirtualModule::sendMessage(const Message& message) {
    std::array<std::uint8_t, kMaxFrameBytes> frame{};
    const std::size_t n = encoder_.encode(message, frame);
    sendBytes(frame.data(), n);
}

void VirtualModule::sendBytes(const std::uint8_t* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        std::uint8_t b = data[i];
        // Random numbers are drawn only while a fault is on, so a fault-free run is unaffected.
        if (drop_p_ > 0.0 && link_random_.uniform() < drop_p_) {
            ++diag_.bytes_dropped;
            continue;
        }
        if (corrupt_p_ > 0.0 && link_random_.uniform() < corrupt_p_) {
            b ^= static_cast<std::uint8_t>(1.0 + std::floor(link_random_.uniform() * 255.0));
            ++diag_.bytes_corrupted;
        }
        if (output_.size() >= settings_.output_limit_bytes) {
            ++diag_.output_overflow_bytes;
            continue;
        }
        output_.push_back(b);
        ++diag_.bytes_sent;
    }
}

// ---- time and samples -----------------------------------------------------------------------

void VirtualModule::startStream() {
    streaming_ = true;
    stream_start_s_ = now_s_;
    sequence_ = 0;
    clock_ = std::make_unique<SampleClock>(static_cast<double>(rate_hz_),
                                           settings_.errors.sample_jitter_s, 0.0,
                                           deriveSeed(settings_.seed, kStreamClock));
    pending_ = clock_->next();
    if (scenario_waiting_) {
        startScenarioNow(now_s_);
    }
}

double VirtualModule::motionTime(double stream_tick_s) const {
    // Written so that a scenario started with the stream sees exactly the stream's tick times.
    return (stream_start_s_ - scenario_start_s_) + stream_tick_s;
}

void VirtualModule::advance(double t_s) {
    if (!(t_s > now_s_)) {
        return;
    }
    while (streaming_ && stream_start_s_ + pending_.t_s <= t_s) {
        const double sample_s = stream_start_s_ + pending_.t_s;
        while (mode_ == MotionMode::Scenario && !scenario_waiting_ &&
               motionTime(pending_.t_s) > simulator_->duration_s()) {
            endScenario(scenario_start_s_ + simulator_->duration_s());
        }
        now_s_ = std::max(now_s_, sample_s);
        emitSample(pending_);
        pending_ = clock_->next();
    }
    while (mode_ == MotionMode::Scenario && !scenario_waiting_ &&
           t_s - scenario_start_s_ > simulator_->duration_s()) {
        endScenario(scenario_start_s_ + simulator_->duration_s());
    }
    now_s_ = t_s;
}

void VirtualModule::emitSample(const SampleClock::Tick& tick) {
    Vec3 force = attitude_.transpose() * kUpForce;
    Vec3 rate = table_rate_radps_;
    double temperature = temperature_.at_degc(stream_start_s_ + tick.t_s);
    if (mode_ == MotionMode::Scenario) {
        const SensorTruth truth =
            simulator_->truthAt(scenario_waiting_ ? 0.0 : motionTime(tick.t_s));
        force = truth.specific_force_mps2;
        rate = truth.rate_radps;
        if (!scenario_waiting_) {
            temperature = truth.temperature_degc;
            ++scenario_samples_;
        }
    }
    // Measured even when lost, so a loss does not shift the noise sequence.
    const core::RawSample raw = sensors_.measure(tick.t_s, force, rate, temperature);
    SampleFrame frame;
    frame.sequence = sequence_++;
    frame.device_time_us =
        static_cast<std::uint64_t>(std::llround((stream_start_s_ + tick.t_s) * 1e6));
    std::copy(std::begin(raw.accel_lsb), std::end(raw.accel_lsb), std::begin(frame.accel_lsb));
    std::copy(std::begin(raw.gyro_lsb), std::end(raw.gyro_lsb), std::begin(frame.gyro_lsb));
    frame.temperature_lsb = raw.temperature_lsb;
    if (loss_p_ > 0.0 && loss_random_.uniform() < loss_p_) {
        ++diag_.samples_lost;
        return;
    }
    std::array<std::uint8_t, kSampleFrameBytes> bytes{};
    const std::size_t n = encoder_.encode(frame, bytes);
    sendBytes(bytes.data(), n);
    ++diag_.samples_sent;
}

// ---- motion ---------------------------------------------------------------------------------

void VirtualModule::holdStill(const Mat3& world_from_sensor) {
    // simulator_ is kept: scenarioTruth() still describes the last run.
    scenario_waiting_ = false;
    mode_ = MotionMode::Still;
    attitude_ = world_from_sensor;
    table_rate_radps_ = Vec3::Zero();
}

void VirtualModule::setPose(CalibrationPose pose) {
    holdStill(calibrationPoseAttitude(pose));
}

void VirtualModule::setAttitude(const Mat3& world_from_sensor) {
    holdStill(world_from_sensor);
}

void VirtualModule::setRateTable(CalibrationPose pose, double rate_dps) {
    holdStill(calibrationPoseAttitude(pose));
    mode_ = MotionMode::RateTable;
    // Turning about the world vertical: in the sensor frame that is the axis pointing up.
    table_rate_radps_ = attitude_.transpose() * Vec3::UnitZ() * (rate_dps * core::kDegToRad);
}

void VirtualModule::setLoadedScenario(const Scenario& scenario) {
    loaded_ = scenario;
}

bool VirtualModule::runScenario(SimScenario id, bool loop, double size, bool wait_for_stream) {
    scenario_error_.clear();
    if (id == SimScenario::Loaded && !loaded_) {
        scenario_error_ = QStringLiteral("no scenario is loaded");
        return false;
    }
    Scenario s = id == SimScenario::Loaded ? *loaded_ : presetScenario(id, size, settings_.seed);
    s.rate_hz = rate_hz_;
    s.seed = settings_.seed;
    s.errors = settings_.errors;
    s.errors.sample_loss_probability = 0.0;
    s.unit_errors = unit_;
    if (id != SimScenario::Loaded && id != SimScenario::Warmup) {
        s.temperature = temperature_;  // shifted to the scenario's time origin at its start
    }
    // Checked before it is built: a walk of 1e12 m would not fit in memory.
    if (QString why = validateScenario(s); !why.isEmpty()) {
        scenario_error_ = std::move(why);
        return false;
    }
    try {
        simulator_ = std::make_unique<ScenarioSimulator>(s);
    } catch (const std::exception& e) {
        scenario_error_ = QString::fromStdString(e.what());
        return false;
    }
    scenario_ = std::move(s);
    scenario_id_ = id;
    scenario_loop_ = loop;
    mode_ = MotionMode::Scenario;
    table_rate_radps_ = Vec3::Zero();
    scenario_start_s_ = core::kNaN;
    scenario_waiting_ = wait_for_stream;
    if (!wait_for_stream) {
        startScenarioNow(now_s_);
    }
    return true;
}

void VirtualModule::startScenarioNow(double start_s) {
    const bool own_temperature =
        scenario_id_ == SimScenario::Loaded || scenario_id_ == SimScenario::Warmup;
    if (!own_temperature) {
        scenario_.temperature = shifted(temperature_, -start_s);
        simulator_ = std::make_unique<ScenarioSimulator>(scenario_);
    }
    // From now on the module's temperature is the scenario's, in module time.
    temperature_ = shifted(scenario_.temperature, start_s);
    sensors_.reset();
    scenario_waiting_ = false;
    scenario_start_s_ = start_s;
    scenario_samples_ = 0;
    ++diag_.scenario_runs;
}

void VirtualModule::endScenario(double end_s) {
    const double duration = simulator_->duration_s();
    SimScenarioEnded event;
    event.scenario = scenario_id_;
    event.restarting = scenario_loop_ && duration > 0.0;
    event.samples = scenario_samples_;
    event.duration_s = duration;
    const SimPayload payload = encodeSimEvent(event);
    sendMessage(SimEvent{payload.span()});
    ++diag_.scenarios_ended;
    if (event.restarting) {
        scenario_start_s_ = end_s;
        scenario_samples_ = 0;
        ++diag_.scenario_runs;
        return;
    }
    const SensorTruth last = simulator_->truthAt(duration);
    holdStill(last.body.world_from_body * scenario_.body_from_sensor);
}

void VirtualModule::setTemperature(double temperature_degc) {
    temperature_.ambient_degc = temperature_degc;
    temperature_.operating_degc = temperature_degc;
}

void VirtualModule::startWarmup(double ambient_degc, double operating_degc,
                                double time_constant_s) {
    temperature_.ambient_degc = ambient_degc;
    temperature_.operating_degc = operating_degc;
    temperature_.time_constant_s = time_constant_s;
    temperature_.power_on_s = now_s_;
}

void VirtualModule::setLinkFaults(double drop_byte_probability, double corrupt_byte_probability,
                                  double sample_loss_probability) {
    drop_p_ = clampProbability(drop_byte_probability);
    corrupt_p_ = clampProbability(corrupt_byte_probability);
    loss_p_ = clampProbability(sample_loss_probability);
}

// ---- truth and state ------------------------------------------------------------------------

core::Calibration VirtualModule::trueCalibration() const {
    return toCoreCalibration(unit_);
}

SensorTruth VirtualModule::truthAt(double t_s) const {
    if (mode_ == MotionMode::Scenario) {
        SensorTruth truth = simulator_->truthAt(scenario_waiting_ ? 0.0 : t_s - scenario_start_s_);
        if (scenario_waiting_) {
            truth.temperature_degc = temperature_.at_degc(t_s);
        }
        truth.t_s = t_s;
        return truth;
    }
    SensorTruth truth;
    truth.t_s = t_s;
    truth.specific_force_mps2 = attitude_.transpose() * kUpForce;
    truth.rate_radps = table_rate_radps_;
    truth.temperature_degc = temperature_.at_degc(t_s);
    truth.body.t_s = t_s;
    truth.body.world_from_body = attitude_;
    truth.body.rate_body_radps = table_rate_radps_;
    return truth;
}

std::optional<Truth> VirtualModule::scenarioTruth() const {
    if (!simulator_) {
        return std::nullopt;
    }
    return simulator_->truth();
}

DeviceInfo VirtualModule::deviceInfo() const {
    DeviceInfo info;
    info.serial_number = settings_.serial_number;
    info.firmware_major = settings_.firmware_major;
    info.firmware_minor = settings_.firmware_minor;
    info.firmware_patch = settings_.firmware_patch;
    info.protocol_version = kProtocolVersion;
    info.accel_range_g = 16;
    info.flags = streaming_ ? DeviceInfo::kFlagStreaming : 0;
    info.gyro_range_dps = 2000;
    info.sample_rate_hz = rate_hz_;
    info.calibration_bytes = static_cast<std::uint16_t>(stored_blob_.size());
    return info;
}

const VirtualModuleDiagnostics& VirtualModule::diagnostics() const {
    diag_.t_s = now_s_;
    diag_.streaming = streaming_;
    diag_.rate_hz = rate_hz_;
    diag_.mode = mode_;
    diag_.scenario = scenario_id_;
    diag_.scenario_waiting = mode_ == MotionMode::Scenario && scenario_waiting_;
    diag_.scenario_elapsed_s =
        mode_ == MotionMode::Scenario && !scenario_waiting_ ? now_s_ - scenario_start_s_ : 0.0;
    diag_.temperature_degc = truthAt(now_s_).temperature_degc;
    diag_.next_sequence = sequence_;
    return diag_;
}

}  // namespace beltnav::device
