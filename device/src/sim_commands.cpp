// SimCommand / SimEvent payload codec of the virtual belt module: see sim_commands.h.
#include "beltnav/device/sim_commands.h"

#include <bit>
#include <cmath>

#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"

namespace beltnav::device {

namespace {

struct ScenarioName {
    SimScenario id;
    const char* name;
};
constexpr ScenarioName kScenarioNames[] = {
    {SimScenario::Still, "still"},
    {SimScenario::Poses, "poses"},
    {SimScenario::RateTable, "rate-table"},
    {SimScenario::WalkLine, "walk-line"},
    {SimScenario::WalkRectangle, "walk-rectangle"},
    {SimScenario::Warmup, "warmup"},
    {SimScenario::Loaded, "loaded"},
};

// Floats travel as IEEE-754 binary32, little-endian like every other field.
void putF32(std::uint8_t* p, double v) {
    wire::putU32(p, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}
double getF32(const std::uint8_t* p) {
    return static_cast<double>(std::bit_cast<float>(wire::getU32(p)));
}

class Writer {
  public:
    explicit Writer(std::uint8_t code) { u8(code); }
    Writer& u8(std::uint8_t v) {
        out_.bytes[out_.size++] = v;
        return *this;
    }
    Writer& u32(std::uint32_t v) {
        wire::putU32(out_.bytes.data() + out_.size, v);
        out_.size += 4;
        return *this;
    }
    Writer& f32(double v) {
        putF32(out_.bytes.data() + out_.size, v);
        out_.size += 4;
        return *this;
    }
    SimPayload done() const { return out_; }
    // The longest payload (SetAttitude: opcode + four floats) must fit.
    static_assert(SimPayload::kCapacity >= 17);

  private:
    SimPayload out_;
};

bool isProbability(double p) {
    return std::isfinite(p) && p >= 0.0 && p <= 1.0;
}

bool isPose(std::uint8_t v) {
    return v < kCalibrationPoseCount;
}

bool isScenario(std::uint8_t v) {
    for (const auto& s : kScenarioNames) {
        if (static_cast<std::uint8_t>(s.id) == v) {
            return true;
        }
    }
    return false;
}

std::size_t expectedLength(SimOpcode op) {
    switch (op) {
        case SimOpcode::SetPose:
            return 2;
        case SimOpcode::SetAttitude:
            return 17;
        case SimOpcode::SetRateTable:
            return 6;
        case SimOpcode::RunScenario:
            return 7;
        case SimOpcode::SetTemperature:
            return 5;
        case SimOpcode::StartWarmup:
        case SimOpcode::InjectFaults:
            return 13;
    }
    return 0;
}

}  // namespace

const char* simScenarioName(SimScenario scenario) {
    for (const auto& s : kScenarioNames) {
        if (s.id == scenario) {
            return s.name;
        }
    }
    return "unknown";
}

std::optional<SimScenario> simScenarioFromName(std::string_view name) {
    for (const auto& s : kScenarioNames) {
        if (name == s.name) {
            return s.id;
        }
    }
    return std::nullopt;
}

SimPayload encodeSimCommand(const SimCommandMessage& command) {
    struct Visitor {
        SimPayload operator()(const SimSetPose& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::SetPose))
                .u8(static_cast<std::uint8_t>(c.pose))
                .done();
        }
        SimPayload operator()(const SimSetAttitude& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::SetAttitude))
                .f32(c.w)
                .f32(c.x)
                .f32(c.y)
                .f32(c.z)
                .done();
        }
        SimPayload operator()(const SimSetRateTable& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::SetRateTable))
                .u8(static_cast<std::uint8_t>(c.pose))
                .f32(c.rate_dps)
                .done();
        }
        SimPayload operator()(const SimRunScenario& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::RunScenario))
                .u8(static_cast<std::uint8_t>(c.scenario))
                .u8(c.loop ? SimRunScenario::kFlagLoop : 0)
                .f32(c.size)
                .done();
        }
        SimPayload operator()(const SimSetTemperature& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::SetTemperature))
                .f32(c.temperature_degc)
                .done();
        }
        SimPayload operator()(const SimStartWarmup& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::StartWarmup))
                .f32(c.ambient_degc)
                .f32(c.operating_degc)
                .f32(c.time_constant_s)
                .done();
        }
        SimPayload operator()(const SimInjectFaults& c) const {
            return Writer(static_cast<std::uint8_t>(SimOpcode::InjectFaults))
                .f32(c.drop_byte_probability)
                .f32(c.corrupt_byte_probability)
                .f32(c.sample_loss_probability)
                .done();
        }
    };
    return std::visit(Visitor{}, command);
}

std::optional<SimCommandMessage> parseSimCommand(std::span<const std::uint8_t> payload,
                                                 SimParseError* error) {
    auto fail = [error](SimParseError e) -> std::optional<SimCommandMessage> {
        if (error != nullptr) {
            *error = e;
        }
        return std::nullopt;
    };
    if (error != nullptr) {
        *error = SimParseError::None;
    }
    if (payload.empty()) {
        return fail(SimParseError::Empty);
    }
    const auto op = static_cast<SimOpcode>(payload[0]);
    const std::size_t expected = expectedLength(op);
    if (expected == 0) {
        return fail(SimParseError::UnknownOpcode);
    }
    if (payload.size() != expected) {
        return fail(SimParseError::BadLength);
    }
    const std::uint8_t* p = payload.data() + 1;
    switch (op) {
        case SimOpcode::SetPose:
            if (!isPose(p[0])) {
                return fail(SimParseError::InvalidArgument);
            }
            return SimSetPose{static_cast<CalibrationPose>(p[0])};
        case SimOpcode::SetAttitude: {
            const SimSetAttitude a{getF32(p), getF32(p + 4), getF32(p + 8), getF32(p + 12)};
            const double n2 = a.w * a.w + a.x * a.x + a.y * a.y + a.z * a.z;
            // Normalised by the receiver, but a vanishing or non-finite one means nothing.
            if (!std::isfinite(n2) || n2 < 0.25) {
                return fail(SimParseError::InvalidArgument);
            }
            return a;
        }
        case SimOpcode::SetRateTable: {
            const double rate = getF32(p + 1);
            if (!isPose(p[0]) || !std::isfinite(rate)) {
                return fail(SimParseError::InvalidArgument);
            }
            return SimSetRateTable{static_cast<CalibrationPose>(p[0]), rate};
        }
        case SimOpcode::RunScenario: {
            const double size = getF32(p + 2);
            if (!isScenario(p[0]) || (p[1] & ~SimRunScenario::kFlagLoop) != 0 ||
                !std::isfinite(size) || size < 0.0) {
                return fail(SimParseError::InvalidArgument);
            }
            return SimRunScenario{static_cast<SimScenario>(p[0]),
                                  (p[1] & SimRunScenario::kFlagLoop) != 0, size};
        }
        case SimOpcode::SetTemperature: {
            const double t = getF32(p);
            if (!std::isfinite(t) || t < -60.0 || t > 150.0) {
                return fail(SimParseError::InvalidArgument);
            }
            return SimSetTemperature{t};
        }
        case SimOpcode::StartWarmup: {
            const SimStartWarmup w{getF32(p), getF32(p + 4), getF32(p + 8)};
            if (!std::isfinite(w.ambient_degc) || !std::isfinite(w.operating_degc) ||
                !std::isfinite(w.time_constant_s) || !(w.time_constant_s > 0.0)) {
                return fail(SimParseError::InvalidArgument);
            }
            return w;
        }
        case SimOpcode::InjectFaults: {
            const SimInjectFaults f{getF32(p), getF32(p + 4), getF32(p + 8)};
            if (!isProbability(f.drop_byte_probability) ||
                !isProbability(f.corrupt_byte_probability) ||
                !isProbability(f.sample_loss_probability)) {
                return fail(SimParseError::InvalidArgument);
            }
            return f;
        }
    }
    return fail(SimParseError::UnknownOpcode);
}

SimPayload encodeSimEvent(const SimScenarioEnded& event) {
    return Writer(static_cast<std::uint8_t>(SimEventCode::ScenarioEnded))
        .u8(static_cast<std::uint8_t>(event.scenario))
        .u8(event.restarting ? SimScenarioEnded::kFlagRestarting : 0)
        .u32(event.samples)
        .f32(event.duration_s)
        .done();
}

std::optional<SimScenarioEnded> parseSimEvent(std::span<const std::uint8_t> payload) {
    if (payload.size() != 11 ||
        payload[0] != static_cast<std::uint8_t>(SimEventCode::ScenarioEnded) ||
        !isScenario(payload[1])) {
        return std::nullopt;
    }
    SimScenarioEnded e;
    e.scenario = static_cast<SimScenario>(payload[1]);
    e.restarting = (payload[2] & SimScenarioEnded::kFlagRestarting) != 0;
    e.samples = wire::getU32(payload.data() + 3);
    e.duration_s = getF32(payload.data() + 7);
    return e;
}

std::vector<std::uint8_t> simCommandFrame(const SimCommandMessage& command) {
    const SimPayload payload = encodeSimCommand(command);
    return FrameEncoder().frame(SimCommand{payload.span()});
}

}  // namespace beltnav::device
