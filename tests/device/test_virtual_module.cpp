// The virtual belt module as a host sees it: bytes in, frames out. Answers to every command,
// stream rates and counts, replay by seed, and the sensor values against the unit's true
// calibration (closed forms of a still pose and a rate table) and the offline simulator.
#include <Eigen/LU>
#include <QTest>
#include <cmath>
#include <random>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/sim_commands.h"
#include "beltnav/device/transmit_queue.h"
#include "beltnav/device/virtual_module.h"
#include "test_support.h"

using namespace beltnav::device;
using beltnav::core::kDegToRad;
using beltnav::core::kStandardGravity_mps2;

namespace {

struct Received {
    std::uint8_t type = 0;
    std::vector<std::uint8_t> payload;
    std::optional<Message> message() const { return parseMessage(type, payload); }
};

// Decodes everything the module sent (and drains it).
struct Host {
    std::vector<Received> frames;
    FrameDecoder decoder{[this](const Frame& f) {
        frames.push_back({f.type, {f.payload.begin(), f.payload.end()}});
    }};
    void drain(VirtualModule& m) {
        const std::vector<std::uint8_t> bytes = m.takeOutput();
        decoder.feed(bytes.data(), bytes.size());
    }
    std::vector<SampleFrame> samples() const {
        std::vector<SampleFrame> out;
        for (const auto& f : frames) {
            if (f.type == static_cast<std::uint8_t>(FrameType::Sample)) {
                out.push_back(std::get<SampleFrame>(*f.message()));
            }
        }
        return out;
    }
    // The single frame of the last exchange.
    Received only() const {
        if (frames.size() != 1) {
            qWarning("expected one frame, got %zu", frames.size());
            return {};
        }
        return frames.front();
    }
};

std::vector<std::uint8_t> frameOf(const Message& m) {
    return FrameEncoder().frame(m);
}

// Sends one frame and returns the module's single answer.
Received ask(VirtualModule& m, const std::vector<std::uint8_t>& bytes) {
    m.clearOutput();
    m.receive(bytes);
    Host host;
    host.drain(m);
    return host.only();
}

Ack ackOf(const Received& r) {
    const auto msg = r.message();
    if (!msg || !std::holds_alternative<Ack>(*msg)) {
        qWarning("not an Ack: type 0x%02x", r.type);
        return {0xFF, AckStatus::Unsupported};
    }
    return std::get<Ack>(*msg);
}

DeviceInfo infoOf(VirtualModule& m) {
    const Received r = ask(m, frameOf(GetInfo{}));
    const auto msg = r.message();
    if (!msg || !std::holds_alternative<DeviceInfo>(*msg)) {
        qWarning("not a DeviceInfo: type 0x%02x", r.type);
        return {};
    }
    return std::get<DeviceInfo>(*msg);
}

constexpr auto kStart = static_cast<std::uint8_t>(FrameType::StartStreaming);

// Streams `duration_s` from the module's current time in 10 ms host steps.
std::vector<SampleFrame> stream(VirtualModule& m, double duration_s, Host* host_out = nullptr) {
    Host host;
    m.receive(frameOf(StartStreaming{}));
    const double t0 = m.time_s();
    const int steps = static_cast<int>(std::lround(duration_s / 0.01));
    for (int i = 1; i <= steps; ++i) {
        m.advance(t0 + 0.01 * i);
        host.drain(m);
    }
    m.receive(frameOf(StopStreaming{}));
    host.drain(m);
    if (host_out != nullptr) {
        *host_out = std::move(host);
        return host_out->samples();
    }
    return host.samples();
}

Vec3 meanAccel_si(const std::vector<SampleFrame>& s) {
    Vec3 sum = Vec3::Zero();
    for (const auto& f : s) {
        sum += Vec3(f.accel_lsb[0], f.accel_lsb[1], f.accel_lsb[2]);
    }
    return sum / static_cast<double>(s.size()) * kAccelScale_mps2PerLsb;
}

Vec3 meanGyro_si(const std::vector<SampleFrame>& s) {
    Vec3 sum = Vec3::Zero();
    for (const auto& f : s) {
        sum += Vec3(f.gyro_lsb[0], f.gyro_lsb[1], f.gyro_lsb[2]);
    }
    return sum / static_cast<double>(s.size()) * kGyroScale_radpsPerLsb;
}

VirtualModuleSettings quietSettings(std::uint64_t seed) {
    VirtualModuleSettings s;
    s.seed = seed;
    s.announce_at_power_up = false;
    return s;
}

}  // namespace

class TestVirtualModule : public QObject {
    Q_OBJECT

  private slots:
    // beltnav-sim's pty to a host that reads more slowly than the module sends: the queue
    // under its limit drops the module's output in whole frames, so the host decodes every
    // frame that reaches it, and the frames lost are exactly the sequence numbers missing.
    // Taking the part of a chunk that fits (as the simulator did) cut a frame at the limit.
    void aFullTransmitQueueDropsWholeFrames() {
        VirtualModule m(quietSettings(7));
        m.receive(frameOf(StartStreaming{}));
        TransmitQueue queue(300);
        std::vector<std::uint32_t> sequences;
        FrameDecoder decoder([&](const Frame& f) {
            if (const auto s = parseSample(f))
                sequences.push_back(s->sequence);
        });
        std::uint64_t offered = 0;
        for (int i = 1; i <= 400; ++i) {  // 4 s in 10 ms host steps, 400 samples
            m.advance(0.01 * i);
            offered += m.output().size();
            queue.offer(m.output());
            m.clearOutput();
            // The host takes 17 bytes a step: a sample frame is longer, so the queue fills.
            const std::size_t n = std::min<std::size_t>(17, queue.pending().size());
            decoder.feed(queue.pending().data(), n);
            queue.consume(n);
            QVERIFY(queue.pending().size() <= queue.limitBytes());
        }
        const std::size_t left = queue.pending().size();
        decoder.feed(queue.pending().data(), left);
        queue.consume(left);
        QVERIFY(queue.pending().empty());
        const FrameDecoderDiagnostics& d = decoder.diagnostics();
        QVERIFY(queue.droppedChunks() > 100);
        QCOMPARE(d.bytes_received + queue.droppedBytes(), offered);
        QCOMPARE(d.crc_errors, std::uint64_t{0});
        QCOMPARE(d.bytes_skipped, std::uint64_t{0});
        QCOMPARE(decoder.bufferedBytes(), std::size_t{0});
        // Every sample the module sent either arrived or went in a dropped chunk.
        const std::uint64_t sent = m.diagnostics().samples_sent;
        QCOMPARE(sequences.size() + d.samples_lost, sent);
        QVERIFY(d.samples_lost > 0);
        qInfo("%zu samples arrived, %llu dropped in %llu chunks", sequences.size(),
              static_cast<unsigned long long>(d.samples_lost),
              static_cast<unsigned long long>(queue.droppedChunks()));
    }

    void aChunkLongerThanTheLimitIsNeverQueued() {
        TransmitQueue queue(8);
        const std::vector<std::uint8_t> five(5, 0xAA), nine(9, 0xBB);
        QVERIFY(queue.offer(five));
        QVERIFY(!queue.offer(five));  // 10 > 8: dropped whole, nothing of it queued
        QCOMPARE(queue.pending().size(), std::size_t{5});
        QVERIFY(!queue.offer(nine));
        queue.consume(100);  // more than waits: all of it
        QVERIFY(queue.pending().empty());
        QVERIFY(!queue.offer(nine));
        QVERIFY(queue.offer(std::vector<std::uint8_t>(8, 0xCC)));
        QCOMPARE(queue.droppedChunks(), std::uint64_t{3});
        QCOMPARE(queue.droppedBytes(), std::uint64_t{23});
        queue.clear();
        QVERIFY(queue.pending().empty());
    }

    void announcesItselfAtPowerUp() {
        VirtualModuleSettings s;
        s.serial_number = 0x12345678;
        s.firmware_minor = 4;
        VirtualModule m(s);
        Host host;
        host.drain(m);
        const Received r = host.only();
        QCOMPARE(r.type, static_cast<std::uint8_t>(FrameType::DeviceInfo));
        const DeviceInfo info = std::get<DeviceInfo>(*r.message());
        QCOMPARE(info.serial_number, 0x12345678u);
        QCOMPARE(info.firmware_minor, std::uint8_t{4});
        QCOMPARE(info.sample_rate_hz, std::uint16_t{100});
        QCOMPARE(info.calibration_bytes, std::uint16_t{0});
        QCOMPARE(info.flags, std::uint8_t{0});
    }

    void answersEveryCommand() {
        VirtualModule m(quietSettings(3));
        // Ping echoes its token.
        const Received pong = ask(m, frameOf(Ping{0xDEADBEEF}));
        QCOMPARE(pong.type, static_cast<std::uint8_t>(FrameType::Pong));
        QCOMPARE(std::get<Pong>(*pong.message()).token, 0xDEADBEEFu);

        // SetRate: the three rates are taken, anything else is an invalid argument.
        for (std::uint16_t rate : {std::uint16_t{50}, std::uint16_t{200}, std::uint16_t{100}}) {
            const Ack a = ackOf(ask(m, frameOf(SetRate{rate})));
            QCOMPARE(a.command, static_cast<std::uint8_t>(FrameType::SetRate));
            QCOMPARE(a.status, AckStatus::Ok);
            QCOMPARE(infoOf(m).sample_rate_hz, rate);
        }
        QCOMPARE(ackOf(ask(m, frameOf(SetRate{75}))).status, AckStatus::InvalidArgument);
        QCOMPARE(ackOf(ask(m, frameOf(SetRate{0}))).status, AckStatus::InvalidArgument);
        QCOMPARE(infoOf(m).sample_rate_hz, std::uint16_t{100});

        // Streaming shows in the flags; the rate cannot change meanwhile.
        const Ack start = ackOf(ask(m, frameOf(StartStreaming{})));
        QCOMPARE(start.command, kStart);
        QCOMPARE(start.status, AckStatus::Ok);
        QCOMPARE(infoOf(m).flags, DeviceInfo::kFlagStreaming);
        QCOMPARE(ackOf(ask(m, frameOf(SetRate{200}))).status, AckStatus::Busy);
        const Ack stop = ackOf(ask(m, frameOf(StopStreaming{})));
        QCOMPARE(stop.command, static_cast<std::uint8_t>(FrameType::StopStreaming));
        QCOMPARE(stop.status, AckStatus::Ok);
        QCOMPARE(infoOf(m).flags, std::uint8_t{0});

        // Unknown type codes and frames only a module sends are unknown commands.
        FrameEncoder enc;
        std::vector<std::uint8_t> raw;
        const std::uint8_t junk[] = {1, 2, 3};
        enc.appendRaw(0x42, junk, raw);
        Ack a = ackOf(ask(m, raw));
        QCOMPARE(a.command, std::uint8_t{0x42});
        QCOMPARE(a.status, AckStatus::UnknownCommand);
        a = ackOf(ask(m, frameOf(Ack{0x10, AckStatus::Ok})));
        QCOMPARE(a.command, static_cast<std::uint8_t>(FrameType::Ack));
        QCOMPARE(a.status, AckStatus::UnknownCommand);

        // A known command with a wrong payload length.
        raw.clear();
        enc.appendRaw(static_cast<std::uint8_t>(FrameType::Ping), junk, raw);
        a = ackOf(ask(m, raw));
        QCOMPARE(a.command, static_cast<std::uint8_t>(FrameType::Ping));
        QCOMPARE(a.status, AckStatus::BadLength);

        // Line noise in front of a command does not stop it being answered.
        raw = {0x00, 0xA5, 0x13, 0xA5, 0x5A, 0x01};
        const auto ping = frameOf(Ping{7});
        raw.insert(raw.end(), ping.begin(), ping.end());
        QCOMPARE(std::get<Pong>(*ask(m, raw).message()).token, 7u);

        // Simulator commands: good, unknown opcode, bad length, bad argument.
        constexpr auto kSim = static_cast<std::uint8_t>(FrameType::SimCommand);
        a = ackOf(ask(m, simCommandFrame(SimSetPose{CalibrationPose::XDown})));
        QCOMPARE(a.command, kSim);
        QCOMPARE(a.status, AckStatus::Ok);
        BELTNAV_COMPARE_NEAR(m.truthAt(m.time_s()).specific_force_mps2.x(), -kStandardGravity_mps2,
                             1e-12);
        const std::uint8_t bad_opcode[] = {0x6E, 0};
        raw.clear();
        enc.appendRaw(kSim, bad_opcode, raw);
        QCOMPARE(ackOf(ask(m, raw)).status, AckStatus::UnknownCommand);
        const std::uint8_t short_pose[] = {static_cast<std::uint8_t>(SimOpcode::SetPose)};
        raw.clear();
        enc.appendRaw(kSim, short_pose, raw);
        QCOMPARE(ackOf(ask(m, raw)).status, AckStatus::BadLength);
        const std::uint8_t pose_seven[] = {static_cast<std::uint8_t>(SimOpcode::SetPose), 7};
        raw.clear();
        enc.appendRaw(kSim, pose_seven, raw);
        QCOMPARE(ackOf(ask(m, raw)).status, AckStatus::InvalidArgument);
        a = ackOf(ask(m, simCommandFrame(SimRunScenario{SimScenario::Loaded, false, 0})));
        QCOMPARE(a.status, AckStatus::InvalidArgument);  // nothing loaded
        a = ackOf(ask(m, simCommandFrame(SimInjectFaults{1.5, 0, 0})));
        QCOMPARE(a.status, AckStatus::InvalidArgument);

        const VirtualModuleDiagnostics& d = m.diagnostics();
        QVERIFY(d.nacks >= 9);
        QCOMPARE(m.decoderDiagnostics().unknown_types, 1u);
    }

    void simCommandsRoundTrip() {
        const SimCommandMessage commands[] = {
            SimSetPose{CalibrationPose::YDown},
            SimSetAttitude{0.5, 0.5, -0.5, 0.5},
            SimSetRateTable{CalibrationPose::XUp, -123.5},
            SimRunScenario{SimScenario::WalkRectangle, true, 12.5},
            SimSetTemperature{31.25},
            SimStartWarmup{18.0, 41.5, 300.0},
            SimInjectFaults{0.25, 0.125, 0.5},
        };
        for (const auto& c : commands) {
            const SimPayload p = encodeSimCommand(c);
            SimParseError e = SimParseError::Empty;
            const auto back = parseSimCommand(p.span(), &e);
            QVERIFY2(back.has_value(), qPrintable(QString::number(c.index())));
            QCOMPARE(e, SimParseError::None);
            QCOMPARE(back->index(), c.index());
            // All values above are exact in binary32, so the round trip is exact.
            QCOMPARE(encodeSimCommand(*back).span().size(), p.span().size());
            QVERIFY(std::equal(p.span().begin(), p.span().end(),
                               encodeSimCommand(*back).span().begin()));
        }
        const SimScenarioEnded ev{SimScenario::Poses, true, 4321, 70.5};
        QCOMPARE(parseSimEvent(encodeSimEvent(ev).span()).value(), ev);
        QCOMPARE(simScenarioFromName("walk-rectangle").value(), SimScenario::WalkRectangle);
        QCOMPARE(QString::fromLatin1(simScenarioName(SimScenario::RateTable)),
                 QStringLiteral("rate-table"));
        QVERIFY(!simScenarioFromName("jog").has_value());
    }

    void storesCalibrationBlobs() {
        VirtualModule m(quietSettings(4));
        std::vector<std::uint8_t> blob(1000);
        std::mt19937 rng(7);
        for (auto& b : blob) {
            b = static_cast<std::uint8_t>(rng());
        }
        const auto chunks = splitCalibrationBlob(blob);
        QCOMPARE(chunks.size(), std::size_t{4});
        for (const auto& c : chunks) {
            const Ack a = ackOf(ask(m, frameOf(c)));
            QCOMPARE(a.command, static_cast<std::uint8_t>(FrameType::StoreCalibration));
            QCOMPARE(a.status, AckStatus::Ok);
        }
        QCOMPARE(infoOf(m).calibration_bytes, std::uint16_t{1000});
        QVERIFY(m.storedCalibration() == blob);

        // A wrong blob CRC: the last chunk is refused and the old blob stays.
        std::vector<std::uint8_t> other(blob.begin(), blob.begin() + 300);
        auto bad = splitCalibrationBlob(other);
        for (auto& c : bad) {
            c.blob_crc ^= 0x0100;
        }
        QCOMPARE(ackOf(ask(m, frameOf(bad[0]))).status, AckStatus::Ok);
        QCOMPARE(ackOf(ask(m, frameOf(bad[1]))).status, AckStatus::CalibrationSequence);
        QVERIFY(m.storedCalibration() == blob);

        // A chunk out of order, a chunk with no blob begun.
        auto good = splitCalibrationBlob(other);
        QCOMPARE(ackOf(ask(m, frameOf(good[1]))).status, AckStatus::CalibrationSequence);
        QCOMPARE(ackOf(ask(m, frameOf(good[0]))).status, AckStatus::Ok);
        QCOMPARE(ackOf(ask(m, frameOf(good[0]))).status, AckStatus::Ok);  // restarts
        QCOMPARE(ackOf(ask(m, frameOf(good[1]))).status, AckStatus::Ok);
        QCOMPARE(infoOf(m).calibration_bytes, std::uint16_t{300});
        QVERIFY(m.storedCalibration() == other);
        // The host's retry of the last chunk after its Ack was late: acked, nothing changes.
        QCOMPARE(ackOf(ask(m, frameOf(good[1]))).status, AckStatus::Ok);
        QVERIFY(m.storedCalibration() == other);

        // A retry in the middle of a blob is taken once; a chunk at the same offset with other
        // data is no retry.
        for (std::size_t i : {0, 1, 1, 2, 2, 3})
            QCOMPARE(ackOf(ask(m, frameOf(chunks[i]))).status, AckStatus::Ok);
        QVERIFY(m.storedCalibration() == blob);
        QCOMPARE(ackOf(ask(m, frameOf(chunks[0]))).status, AckStatus::Ok);
        QCOMPARE(ackOf(ask(m, frameOf(chunks[1]))).status, AckStatus::Ok);
        std::vector<std::uint8_t> changed(chunks[1].data.begin(), chunks[1].data.end());
        changed[0] ^= 1;
        StoreCalibrationChunk forged = chunks[1];
        forged.data = changed;
        QCOMPARE(ackOf(ask(m, frameOf(forged))).status, AckStatus::CalibrationSequence);
        QCOMPARE(ackOf(ask(m, frameOf(chunks[2]))).status, AckStatus::CalibrationSequence);
        QVERIFY(m.storedCalibration() == blob);

        // Not while streaming.
        ask(m, frameOf(StartStreaming{}));
        QCOMPARE(ackOf(ask(m, frameOf(good[0]))).status, AckStatus::Busy);
    }

    void streamsAtEachRate_data() {
        QTest::addColumn<int>("rate");
        QTest::newRow("50 Hz") << 50;
        QTest::newRow("100 Hz") << 100;
        QTest::newRow("200 Hz") << 200;
    }
    void streamsAtEachRate() {
        QFETCH(int, rate);
        VirtualModule m(quietSettings(5));
        m.advance(1.5);  // streams start whenever the host says
        QCOMPARE(ackOf(ask(m, frameOf(SetRate{static_cast<std::uint16_t>(rate)}))).status,
                 AckStatus::Ok);
        Host host;
        const auto s = stream(m, 10.0, &host);
        // Sample k is due at k / rate (plus jitter below 0.45 period), k = 0 included.
        const double n = 10.0 * rate;
        QVERIFY2(s.size() == std::size_t(n) || s.size() == std::size_t(n) + 1,
                 qPrintable(QString::number(s.size())));
        const double period_us = 1e6 / rate;
        for (std::size_t k = 0; k < s.size(); ++k) {
            QCOMPARE(s[k].sequence, static_cast<std::uint32_t>(k));
            const double nominal_us = 1.5e6 + static_cast<double>(k) * period_us;
            QVERIFY(std::abs(static_cast<double>(s[k].device_time_us) - nominal_us) <=
                    0.45 * period_us + 1.0);
        }
        QCOMPARE(host.decoder.diagnostics().sequence_gaps, 0u);
        QCOMPARE(host.decoder.diagnostics().crc_errors, 0u);
        // Typical unit: 0.2 ms jitter, so the times are not all on the nominal grid.
        int off_grid = 0;
        for (std::size_t k = 0; k < s.size(); ++k) {
            off_grid += std::abs(static_cast<double>(s[k].device_time_us) - 1.5e6 -
                                 static_cast<double>(k) * period_us) > 20.0;
        }
        QVERIFY(off_grid > static_cast<int>(s.size()) / 2);
    }

    void sameSeedSameBytes() {
        auto run = [](std::uint64_t seed) {
            VirtualModuleSettings s;
            s.seed = seed;
            VirtualModule m(s);
            std::vector<std::uint8_t> all;
            auto take = [&] {
                const auto out = m.takeOutput();
                all.insert(all.end(), out.begin(), out.end());
            };
            m.receive(simCommandFrame(SimRunScenario{SimScenario::WalkLine, false, 10.0}));
            m.receive(frameOf(StartStreaming{}));
            double t = 0.0;
            for (int i = 0; i < 400; ++i) {
                t += 0.003 + 0.001 * (i % 17);  // irregular host ticks
                m.advance(t);
                take();
                if (i == 150) {
                    m.receive(simCommandFrame(SimInjectFaults{0.001, 0.001, 0.05}));
                }
            }
            return all;
        };
        const auto a = run(11);
        const auto b = run(11);
        const auto c = run(12);
        QVERIFY(a.size() > 100 * kSampleFrameBytes);
        QVERIFY(a == b);
        QVERIFY(a != c);
    }

    void sixPosesGiveTheTrueCalibration() {
        VirtualModule m(quietSettings(21));
        m.setTemperature(30.0);
        const ImuErrors& e = m.trueErrors();
        const Vec3 b = e.accel.biasAt(30.0, e.reference_temperature_degc);
        Vec3 plus[3], minus[3];
        for (int p = 0; p < kCalibrationPoseCount; ++p) {
            const auto pose = static_cast<CalibrationPose>(p);
            m.setPose(pose);
            const Vec3 v = meanAccel_si(stream(m, 10.0));
            // The still sensor feels +1 g along the axis that points up.
            Vec3 u = Vec3::Zero();
            u[p / 2] = (p % 2 == 0 ? 1.0 : -1.0) * kStandardGravity_mps2;
            const Vec3 expected = e.accel.A() * u + b;
            for (int i = 0; i < 3; ++i) {
                // 1000 samples of 1-LSB (0.039 m/s²) noise: standard error 0.0012 m/s².
                BELTNAV_COMPARE_NEAR(v[i], expected[i], 0.006);
            }
            (p % 2 == 0 ? plus : minus)[p / 2] = v;
        }
        // The textbook six-pose solution recovers A and b from the means.
        const Vec3 b_est = (plus[0] + minus[0] + plus[1] + minus[1] + plus[2] + minus[2]) / 6.0;
        for (int k = 0; k < 3; ++k) {
            const Vec3 column = (plus[k] - minus[k]) / (2.0 * kStandardGravity_mps2);
            for (int i = 0; i < 3; ++i) {
                BELTNAV_COMPARE_NEAR(column[i], e.accel.A()(i, k), 5e-4);
            }
            BELTNAV_COMPARE_NEAR(b_est[k], b[k], 0.004);
        }
        // The unit really has errors to find (typical preset).
        QVERIFY((e.accel.A() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3);
        QVERIFY(b.norm() > 0.01);
    }

    void rateTableGivesTheTrueRate_data() {
        QTest::addColumn<int>("pose");
        QTest::addColumn<double>("rate_dps");
        QTest::newRow("+z 100") << int(CalibrationPose::ZUp) << 100.0;
        QTest::newRow("+z -300") << int(CalibrationPose::ZUp) << -300.0;
        QTest::newRow("-x 90") << int(CalibrationPose::XDown) << 90.0;
        QTest::newRow("+y 720") << int(CalibrationPose::YUp) << 720.0;
    }
    void rateTableGivesTheTrueRate() {
        QFETCH(int, pose);
        QFETCH(double, rate_dps);
        VirtualModule m(quietSettings(22));
        m.setTemperature(28.0);
        m.setRateTable(static_cast<CalibrationPose>(pose), rate_dps);
        const auto s = stream(m, 10.0);
        const ImuErrors& e = m.trueErrors();
        // Through the TRUE calibration the mean reading is the table rate about the up axis.
        const Vec3 v = meanGyro_si(s);
        const Vec3 u =
            e.gyro.A().inverse() * (v - e.gyro.biasAt(28.0, e.reference_temperature_degc));
        Vec3 expected = Vec3::Zero();
        expected[pose / 2] = (pose % 2 == 0 ? 1.0 : -1.0) * rate_dps * kDegToRad;
        for (int i = 0; i < 3; ++i) {
            // 0.38 °/s noise over 1000 samples: standard error 0.012 °/s.
            BELTNAV_COMPARE_NEAR(u[i] / kDegToRad, expected[i] / kDegToRad, 0.06);
        }
        // And the raw reading is not that rate (scale, misalignment and bias are there).
        QVERIFY((v - expected).norm() / kDegToRad > 0.5);
        // The table turns about the vertical: gravity stays on the up axis.
        const Vec3 f = e.accel.A().inverse() *
                       (meanAccel_si(s) - e.accel.biasAt(28.0, e.reference_temperature_degc));
        BELTNAV_COMPARE_NEAR(f[pose / 2], (pose % 2 == 0 ? 1.0 : -1.0) * kStandardGravity_mps2,
                             0.01);
    }

    void scenarioStreamEqualsOfflineSimulator() {
        // Armed to start with the stream, the module plays exactly what ScenarioSimulator
        // generates offline for the same seed, unit and rate.
        VirtualModule m(quietSettings(31));
        QCOMPARE(ackOf(ask(m, frameOf(SetRate{200}))).status, AckStatus::Ok);
        QVERIFY(m.runScenario(SimScenario::WalkLine, false, 8.0, true));
        QVERIFY(m.diagnostics().scenario_waiting);
        m.advance(2.0);
        Scenario offline = presetScenario(SimScenario::WalkLine, 8.0, 31);
        offline.rate_hz = 200;
        offline.unit_errors = m.trueErrors();
        ScenarioSimulator sim(offline);
        const double duration = sim.duration_s();

        Host host;
        m.receive(frameOf(StartStreaming{}));
        const int steps = static_cast<int>((duration + 1.0) / 0.01);
        for (int i = 1; i <= steps; ++i) {
            m.advance(2.0 + 0.01 * i);
            host.drain(m);
        }
        const auto s = host.samples();
        std::size_t k = 0;
        beltnav::core::RawSample raw;
        while (sim.next(raw)) {
            QVERIFY(k < s.size());
            for (int i = 0; i < 3; ++i) {
                QCOMPARE(s[k].accel_lsb[i], raw.accel_lsb[i]);
                QCOMPARE(s[k].gyro_lsb[i], raw.gyro_lsb[i]);
            }
            QCOMPARE(s[k].temperature_lsb, raw.temperature_lsb);
            QCOMPARE(s[k].device_time_us,
                     static_cast<std::uint64_t>(std::llround((2.0 + raw.t_s) * 1e6)));
            ++k;
        }
        QVERIFY(k > 1000);
        // Then one ScenarioEnded event, and the module stands still in its last attitude.
        int events = 0;
        for (const auto& f : host.frames) {
            if (f.type == static_cast<std::uint8_t>(FrameType::SimEvent)) {
                const auto ev = parseSimEvent(f.payload);
                QVERIFY(ev.has_value());
                QCOMPARE(ev->scenario, SimScenario::WalkLine);
                QCOMPARE(ev->samples, static_cast<std::uint32_t>(k));
                BELTNAV_COMPARE_NEAR(ev->duration_s, duration, 1e-3);
                ++events;
            }
        }
        QCOMPARE(events, 1);
        QCOMPARE(m.diagnostics().mode, MotionMode::Still);
        QVERIFY(m.scenarioTruth().has_value());
        QCOMPARE(m.scenarioTruth()->distance_m, sim.truth().distance_m);
    }

    void loopingScenarioRestarts() {
        VirtualModule m(quietSettings(32));
        QVERIFY(m.runScenario(SimScenario::Still, true, 2.0));
        Host host;
        stream(m, 7.0, &host);
        int restarting = 0;
        for (const auto& f : host.frames) {
            if (f.type == static_cast<std::uint8_t>(FrameType::SimEvent)) {
                restarting += parseSimEvent(f.payload)->restarting ? 1 : 0;
            }
        }
        QCOMPARE(restarting, 3);  // ends at 2, 4 and 6 s
        QCOMPARE(m.diagnostics().mode, MotionMode::Scenario);
    }

    // A scenario too large to run is refused with its reason, before it is built (a walk of
    // 1e12 m used to abort beltnav-sim with std::length_error); what ran before goes on.
    void aScenarioTooLargeIsRefusedWithItsReason() {
        VirtualModule m(quietSettings(33));
        QVERIFY(m.runScenario(SimScenario::Still, false, 2.0));
        QVERIFY(m.scenarioError().isEmpty());
        for (const double size : {1e12, 1e9}) {
            QVERIFY(!m.runScenario(SimScenario::WalkLine, false, size));
            QVERIFY2(m.scenarioError().contains(QStringLiteral("at most 24 h")),
                     qPrintable(m.scenarioError()));
        }
        QCOMPARE(m.scenarioTruth()->duration_s, 2.0);
        QVERIFY(!m.runScenario(SimScenario::Loaded));
        QCOMPARE(m.scenarioError(), QStringLiteral("no scenario is loaded"));
        QVERIFY(m.runScenario(SimScenario::WalkLine, false, 10.0));
        QVERIFY(m.scenarioError().isEmpty());
    }

    void warmupFollowsTheTemperatureProfile() {
        VirtualModule m(quietSettings(41));
        m.receive(simCommandFrame(SimStartWarmup{20.0, 40.0, 100.0}));
        const auto s = stream(m, 300.0);
        auto meanTemperature = [&](std::size_t from) {
            double sum = 0.0;
            for (std::size_t k = from; k < from + 100; ++k) {
                sum += temperatureFromLsb(s[k].temperature_lsb);
            }
            return sum / 100.0;
        };
        // T(t) = 40 − 20·exp(−t/100), averaged over the first and the last second.
        BELTNAV_COMPARE_NEAR(meanTemperature(0), 40.0 - 20.0 * std::exp(-0.005), 0.1);
        BELTNAV_COMPARE_NEAR(meanTemperature(s.size() - 100), 40.0 - 20.0 * std::exp(-2.995), 0.1);
    }

    void linkFaultsReachTheHost() {
        VirtualModule m(quietSettings(51));
        m.setLinkFaults(0.0, 0.0, 0.1);
        Host host;
        auto s = stream(m, 30.0, &host);
        const auto& d = m.diagnostics();
        // 3000 or 3001 instants, each lost with p = 0.1: 300 ± 16 (1 σ); the host counts what is
        // lost between samples it saw.
        QVERIFY2(d.samples_lost > 240 && d.samples_lost < 360,
                 qPrintable(QString::number(d.samples_lost)));
        const std::uint64_t instants = d.next_sequence;
        QVERIFY(instants == 3000 || instants == 3001);
        QCOMPARE(host.decoder.diagnostics().samples_lost + (instants - 1 - s.back().sequence) +
                     s.front().sequence,
                 d.samples_lost);
        QCOMPARE(s.size() + d.samples_lost, instants);

        VirtualModule c(quietSettings(52));
        c.setLinkFaults(0.002, 0.002, 0.0);
        Host noisy;
        s = stream(c, 30.0, &noisy);
        QVERIFY(c.diagnostics().bytes_dropped > 50);
        QVERIFY(c.diagnostics().bytes_corrupted > 50);
        QVERIFY(noisy.decoder.diagnostics().crc_errors > 50);
        // Frames are lost, never invented: what arrives is in order.
        for (std::size_t k = 1; k < s.size(); ++k) {
            QVERIFY(s[k].sequence > s[k - 1].sequence);
        }
        QVERIFY(s.size() > 2500 && s.size() < 3001);
    }
};

QTEST_GUILESS_MAIN(TestVirtualModule)
#include "test_virtual_module.moc"
