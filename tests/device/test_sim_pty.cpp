// beltnav-sim as a child process: the pty path on its first stdout line, commands answered
// over the pty, 10 s of 100 Hz samples without a gap, samples that match its truth file, and,
// through SerialTransport, link loss when it exits and resumption when it restarts behind the
// same symlink.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <memory>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/serial_transport.h"
#include "beltnav/device/sim_commands.h"
#include "beltnav/device/truth.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

#ifdef BELTNAV_SIM_PATH
const QString kSimPath = QStringLiteral(BELTNAV_SIM_PATH);
#else
const QString kSimPath;
#endif

// Starts beltnav-sim and reads the pty path from its first line.
std::unique_ptr<QProcess> startSim(const QStringList& args, QString* pty_path) {
    auto p = std::make_unique<QProcess>();
    p->setProcessChannelMode(QProcess::SeparateChannels);
    p->start(kSimPath, args);
    if (!p->waitForStarted(5000)) {
        return nullptr;
    }
    QElapsedTimer wait;
    wait.start();
    while (!p->canReadLine() && wait.elapsed() < 10000) {
        p->waitForReadyRead(100);
    }
    *pty_path = QString::fromLocal8Bit(p->readLine()).trimmed();
    return p;
}

void stopSim(QProcess& p) {
    p.terminate();  // SIGTERM: a clean exit
    if (!p.waitForFinished(5000)) {
        p.kill();
        p.waitForFinished(2000);
    }
}

// A plain POSIX host on the pty.
struct PosixHost {
    int fd = -1;
    std::vector<SampleFrame> samples;
    std::vector<DeviceInfo> infos;
    std::vector<Ack> acks;
    std::vector<SimScenarioEnded> ends;
    FrameDecoder decoder{[this](const Frame& f) {
        const auto m = parseMessage(f);
        if (!m) {
            return;
        }
        if (const auto* s = std::get_if<SampleFrame>(&*m)) {
            samples.push_back(*s);
        } else if (const auto* i = std::get_if<DeviceInfo>(&*m)) {
            infos.push_back(*i);
        } else if (const auto* a = std::get_if<Ack>(&*m)) {
            acks.push_back(*a);
        } else if (const auto* e = std::get_if<SimEvent>(&*m)) {
            if (const auto ended = parseSimEvent(e->payload))
                ends.push_back(*ended);
        }
    }};

    bool open(const QString& path) {
        fd = ::open(QFile::encodeName(path).constData(), O_RDWR | O_NOCTTY | O_NONBLOCK);
        if (fd < 0) {
            return false;
        }
        termios tio{};
        tcgetattr(fd, &tio);
        cfmakeraw(&tio);
        tcsetattr(fd, TCSANOW, &tio);
        return true;
    }
    ~PosixHost() {
        if (fd >= 0) {
            ::close(fd);
        }
    }
    bool send(const Message& m) {
        const auto bytes = FrameEncoder().frame(m);
        return ::write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size());
    }
    // Reads until `done` or the wall-clock limit.
    template <class Done>
    void readUntil(Done done, int limit_ms) {
        QElapsedTimer t;
        t.start();
        std::uint8_t buf[4096];
        while (!done() && t.elapsed() < limit_ms) {
            pollfd p{fd, POLLIN, 0};
            if (poll(&p, 1, 50) > 0 && (p.revents & POLLIN) != 0) {
                const ssize_t n = ::read(fd, buf, sizeof buf);
                if (n > 0) {
                    decoder.feed(buf, static_cast<std::size_t>(n));
                }
            }
        }
    }
};

}  // namespace

class TestSimPty : public QObject {
    Q_OBJECT

  private slots:
    void initTestCase() {
        if (kSimPath.isEmpty() || !QFileInfo::exists(kSimPath)) {
            QSKIP("beltnav-sim was not built (app/CMakeLists.sim.cmake not included)");
        }
    }

    void versionAndBadFlags() {
        QProcess p;
        p.start(kSimPath, {QStringLiteral("--version")});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitCode(), 0);
        QVERIFY(QString::fromLocal8Bit(p.readAllStandardOutput()).startsWith("beltnav-sim "));
        p.start(kSimPath, {QStringLiteral("--scenario"), QStringLiteral("jog")});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitCode(), 2);
        p.start(kSimPath, {QStringLiteral("--rate"), QStringLiteral("75")});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitCode(), 2);
        // A walk too long to run (it aborted with std::length_error), and a scenario file at a
        // rate the module has not (it streamed at 100 Hz without a word): refused, with why.
        p.start(kSimPath, {QStringLiteral("--scenario"), QStringLiteral("walk-line"),
                           QStringLiteral("--length"), QStringLiteral("1e12")});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 2);
        QVERIFY2(p.readAllStandardError().contains("the scenario cannot be run: the scenario would "
                                                   "run"),
                 "no reason given");
        QTemporaryDir dir;
        const QString file = dir.filePath(QStringLiteral("walk-1khz.json"));
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(R"({"kind": "walk", "rate_hz": 1000, "path_m": [[0, 0], [10, 0]]})");
        }
        p.start(kSimPath, {QStringLiteral("--scenario-file"), file});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitCode(), 2);
        const QByteArray said = p.readAllStandardError();
        QVERIFY2(said.contains("rate_hz 1000 is no rate of the belt module"), said.constData());
        // --length would be ignored by a file's walk: refused rather than dropped.
        p.start(kSimPath, {QStringLiteral("--scenario-file"), file, QStringLiteral("--rate"),
                           QStringLiteral("100"), QStringLiteral("--length"), QStringLiteral("5")});
        QVERIFY(p.waitForFinished(5000));
        QCOMPARE(p.exitCode(), 2);
        QVERIFY(p.readAllStandardError().contains("--length is for a named scenario"));
    }

    // A scenario file's sample loss reaches the link: samples are withheld, their sequence
    // numbers used up, about as often as the file says (it used to stream every sample).
    void aScenarioFilesSampleLossReachesTheLink() {
        QTemporaryDir dir;
        const QString file = dir.filePath(QStringLiteral("lossy.json"));
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(R"({"kind": "walk", "rate_hz": 100, "path_m": [[0, 0], [10, 0]],
                        "errors": {"preset": "typical", "sample_loss_probability": 0.25}})");
        }
        QString pty;
        auto sim = startSim({QStringLiteral("--scenario-file"), file}, &pty);
        QVERIFY(sim);
        QVERIFY2(pty.startsWith(QStringLiteral("/dev/")), qPrintable(pty));
        PosixHost host;
        QVERIFY(host.open(pty));
        QVERIFY(host.send(StartStreaming{}));
        host.readUntil([&] { return !host.samples.empty() && host.samples.back().sequence >= 400; },
                       20000);
        stopSim(*sim);
        QVERIFY(!host.samples.empty());
        const double instants = host.samples.back().sequence + 1.0;
        const double lost = 1.0 - static_cast<double>(host.samples.size()) / instants;
        qInfo("%.0f sample instants, %.1f %% lost", instants, 100.0 * lost);
        QVERIFY(instants >= 400.0);
        // 0.25 over >= 400 independent draws: the standard deviation is 0.022.
        QVERIFY2(lost > 0.17 && lost < 0.33, qPrintable(QString::number(lost)));
        QVERIFY(host.decoder.diagnostics().sequence_gaps > 0);
        QCOMPARE(host.decoder.diagnostics().crc_errors, 0u);
    }

    // --exit-at-end: the host gets the scenario's every sample and its ScenarioEnded event
    // before the simulator goes. It exited at once, and closing the pty discarded what the
    // host had not read yet (the last sample and the event).
    void exitAtEndHandsOverTheLastSamples() {
        QTemporaryDir dir;
        const QString file = dir.filePath(QStringLiteral("short.json"));
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(R"({"kind": "poses", "rate_hz": 100, "errors": {"preset": "perfect"},
                        "poses": [{"up": "+z", "duration_s": 2}]})");
        }
        QString pty;
        auto sim = startSim(
            {QStringLiteral("--scenario-file"), file, QStringLiteral("--exit-at-end")}, &pty);
        QVERIFY(sim);
        PosixHost host;
        QVERIFY(host.open(pty));
        QVERIFY(host.send(StartStreaming{}));
        host.readUntil([&] { return !host.ends.empty(); }, 15000);
        QVERIFY(sim->waitForFinished(10000));
        QCOMPARE(sim->exitCode(), 0);
        QCOMPARE(host.ends.size(), std::size_t{1});
        const SimScenarioEnded& end = host.ends.front();
        QVERIFY2(end.samples >= 200, qPrintable(QString::number(end.samples)));
        // Every instant of the run (the stream and the scenario start together), none lost
        // ("perfect" errors, a host that keeps up).
        const auto in_run =
            std::count_if(host.samples.begin(), host.samples.end(),
                          [&](const SampleFrame& f) { return f.sequence < end.samples; });
        QCOMPARE(static_cast<std::size_t>(in_run), static_cast<std::size_t>(end.samples));
    }

    void streamsTenSecondsWithoutGaps() {
        QTemporaryDir dir;
        const QString truth_path = dir.filePath(QStringLiteral("truth.json"));
        QString pty;
        auto sim = startSim(
            {QStringLiteral("--scenario"), QStringLiteral("still"), QStringLiteral("--seed"),
             QStringLiteral("9"), QStringLiteral("--truth"), truth_path},
            &pty);
        QVERIFY(sim);
        QVERIFY2(pty.startsWith(QStringLiteral("/dev/")), qPrintable(pty));

        PosixHost host;
        QVERIFY(host.open(pty));
        QVERIFY(host.send(GetInfo{}));
        host.readUntil([&] { return !host.infos.empty(); }, 5000);
        QCOMPARE(host.infos.size(), std::size_t{1});
        QCOMPARE(host.infos[0].sample_rate_hz, std::uint16_t{100});
        QCOMPARE(host.infos[0].flags, std::uint8_t{0});

        QVERIFY(host.send(StartStreaming{}));
        // 10 simulated seconds are samples 0..1000; the stream is real time, so ~10 s.
        host.readUntil([&] { return host.samples.size() >= 1001; }, 30000);
        QVERIFY(host.send(StopStreaming{}));
        host.readUntil([&] { return host.acks.size() >= 2; }, 5000);
        stopSim(*sim);
        QCOMPARE(sim->exitStatus(), QProcess::NormalExit);
        QCOMPARE(sim->exitCode(), 0);

        QVERIFY2(host.samples.size() >= 1001, qPrintable(QString::number(host.samples.size())));
        QCOMPARE(host.acks.size(), std::size_t{2});
        QVERIFY(host.acks[0].ok() && host.acks[1].ok());
        for (std::size_t k = 0; k < host.samples.size(); ++k) {
            QCOMPARE(host.samples[k].sequence, static_cast<std::uint32_t>(k));
        }
        QCOMPARE(host.decoder.diagnostics().sequence_gaps, 0u);
        QCOMPARE(host.decoder.diagnostics().crc_errors, 0u);
        const double span_s = static_cast<double>(host.samples[1000].device_time_us -
                                                  host.samples[0].device_time_us) *
                              1e-6;
        BELTNAV_COMPARE_NEAR(span_s, 10.0, 0.002);  // 1000 periods, sub-millisecond jitter

        // The truth file is this unit: through its calibration the still module reads +1 g on z.
        Truth truth;
        QString error;
        QVERIFY2(loadTruth(truth_path, truth, &error), qPrintable(error));
        QCOMPARE(truth.seed, std::uint64_t{9});
        Vec3 mean = Vec3::Zero();
        for (const auto& s : host.samples) {
            beltnav::core::RawSample raw;
            std::copy(std::begin(s.accel_lsb), std::end(s.accel_lsb), std::begin(raw.accel_lsb));
            std::copy(std::begin(s.gyro_lsb), std::end(s.gyro_lsb), std::begin(raw.gyro_lsb));
            raw.temperature_lsb = s.temperature_lsb;
            mean += calibrateWithTruth(raw, truth.calibration).accel_mps2;
        }
        mean /= static_cast<double>(host.samples.size());
        BELTNAV_COMPARE_NEAR(mean.x(), 0.0, 0.01);
        BELTNAV_COMPARE_NEAR(mean.y(), 0.0, 0.01);
        BELTNAV_COMPARE_NEAR(mean.z(), beltnav::core::kStandardGravity_mps2, 0.01);
    }

    // A host that stops reading and then goes away (a program killed mid-stream): what it did
    // not read stays neither queued nor in the pty. The next host's stream starts on a frame
    // and goes on without a gap; it used to get seconds-old samples first, the first of them
    // possibly cut, then a jump in the sequence.
    void aHostThatLeftLeavesNothingForTheNext() {
        QString pty;
        auto sim = startSim({QStringLiteral("--scenario"), QStringLiteral("still"),
                             QStringLiteral("--rate"), QStringLiteral("200")},
                            &pty);
        QVERIFY(sim);
        {
            PosixHost first;
            QVERIFY(first.open(pty));
            QVERIFY(first.send(StartStreaming{}));
            first.readUntil([&] { return first.samples.size() >= 20; }, 5000);
            QVERIFY(first.samples.size() >= 20);
            QTest::qWait(3000);  // reads nothing more: about 20 kB wait in the pty and queue
        }
        QTest::qWait(200);  // the simulator sees the hang-up
        PosixHost next;
        QVERIFY(next.open(pty));
        QElapsedTimer opened;
        opened.start();
        next.readUntil([&] { return next.samples.size() >= 200; }, 10000);
        const double reading_s = static_cast<double>(opened.elapsed()) * 1e-3;
        stopSim(*sim);
        QVERIFY(next.samples.size() >= 200);
        const FrameDecoderDiagnostics& d = next.decoder.diagnostics();
        QCOMPARE(d.bytes_skipped, std::uint64_t{0});
        QCOMPARE(d.crc_errors, std::uint64_t{0});
        QCOMPARE(d.sequence_gaps, std::uint64_t{0});
        // Fresh: the samples read span no more device time than the reading took.
        const double span_s = static_cast<double>(next.samples.back().device_time_us -
                                                  next.samples.front().device_time_us) *
                              1e-6;
        qInfo("next host: %zu samples over %.2f s of device time in %.2f s of reading",
              next.samples.size(), span_s, reading_s);
        QVERIFY(span_s <= reading_s + 0.1);
    }

    void serialTransportSeesLossAndResumes() {
        QTemporaryDir dir;
        const QString link = dir.filePath(QStringLiteral("belt"));
        const QStringList args = {QStringLiteral("--scenario"), QStringLiteral("walk-line"),
                                  QStringLiteral("--loop"), QStringLiteral("--link-symlink"), link};
        QString pty;
        auto sim = startSim(args, &pty);
        QVERIFY(sim);
        QVERIFY(QFileInfo(link).isSymLink());

        SerialTransportSettings settings;
        settings.path = link;
        settings.reconnect_initial_ms = 100;
        settings.reconnect_max_ms = 200;
        SerialTransport serial(settings);
        std::size_t samples = 0;
        FrameDecoder decoder(
            [&](const Frame& f) { samples += f.frameType() == FrameType::Sample; });
        connect(&serial, &Transport::bytesReceived, [&](const QByteArray& b) {
            decoder.feed(reinterpret_cast<const std::uint8_t*>(b.constData()),
                         static_cast<std::size_t>(b.size()));
        });
        const auto start = FrameEncoder().frame(StartStreaming{});
        const QByteArray start_bytes(reinterpret_cast<const char*>(start.data()),
                                     static_cast<qsizetype>(start.size()));
        // On every (re)connection the host asks for the stream again, as DeviceLink would.
        connect(&serial, &Transport::stateChanged, [&](Transport::State s) {
            if (s == Transport::State::Open) {
                serial.write(start_bytes);
            }
        });
        QSignalSpy lost(&serial, &Transport::linkLost);
        serial.open();
        QTRY_VERIFY_WITH_TIMEOUT(samples >= 50, 5000);

        stopSim(*sim);
        QElapsedTimer since_exit;
        since_exit.start();
        // The pty's master closed: the port must notice at once, not via the 2 s watchdog.
        QVERIFY(lost.wait(1000) || lost.count() > 0);
        qInfo("link loss reported %lld ms after the simulator exited", since_exit.elapsed());
        QCOMPARE(serial.diagnostics().losses_on_silence, 0);

        const std::size_t before = samples;
        sim = startSim(args, &pty);
        QVERIFY(sim);
        QTRY_VERIFY_WITH_TIMEOUT(serial.state() == Transport::State::Open, 5000);
        QTRY_VERIFY_WITH_TIMEOUT(samples >= before + 50, 5000);
        QVERIFY(serial.reconnects() >= 1);
        // A new module starts its sequence at 0 again: a restart, not a gap.
        QVERIFY(decoder.diagnostics().sequence_restarts >= 1);
        serial.close();
        stopSim(*sim);
        QCOMPARE(sim->exitCode(), 0);
        QVERIFY(!QFileInfo::exists(link));  // the simulator removed its symlink
    }
};

QTEST_GUILESS_MAIN(TestSimPty)
#include "test_sim_pty.moc"
