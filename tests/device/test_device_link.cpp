// DeviceLink on an in-test transport: health counters for a stream with known CRC errors and
// gaps fed in odd chunk sizes, the session surviving a link loss, the rates, the command queue
// (ping, calibration chunks acked one by one, retry) and recording of the good frames.

#include <QFileInfo>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <tuple>

#include "beltnav/device/device_link.h"
#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

// A transport the test drives by hand; it keeps what the host writes.
class FeedTransport : public Transport {
  public:
    QString kind() const override { return QStringLiteral("test"); }
    QString description() const override { return QStringLiteral("test feed"); }
    void open() override { setState(State::Open); }
    void close() override { setState(State::Closed); }
    bool write(const QByteArray& bytes) override {
        if (state() != State::Open)
            return false;
        written += bytes;
        return true;
    }
    void feed(const QByteArray& bytes) { emit bytesReceived(bytes); }
    void feed(const std::vector<std::uint8_t>& bytes) {
        feed(QByteArray(reinterpret_cast<const char*>(bytes.data()),
                        static_cast<qsizetype>(bytes.size())));
    }
    void fail() { setState(State::Failed); }
    void lose() {
        setState(State::Reconnecting);
        emit linkLost(QStringLiteral("test loss"));
    }
    void reconnect() {
        countReconnect();
        setState(State::Open);
    }
    QByteArray written;
};

SampleFrame sampleAt(std::uint32_t k) {
    SampleFrame s;
    s.sequence = k;
    s.device_time_us = 7'000'000ull + 10'000ull * k;  // 100 Hz, clock not at zero
    s.accel_lsb[0] = static_cast<std::int16_t>(k % 100);
    s.accel_lsb[2] = 250;
    s.gyro_lsb[1] = static_cast<std::int16_t>(-static_cast<int>(k % 77));
    s.temperature_lsb = -13200;
    return s;
}

std::vector<std::uint8_t> encode(const Message& m) {
    return FrameEncoder().frame(m);
}

/// A walk on the feed: transport open, link, processor attached, session.
class WalkRig {
  public:
    explicit WalkRig(const WalkSessionSettings& settings = {}) : session_(&processor_, settings) {
        link_.setTransport(&transport_);
        transport_.open();
        processor_.attach(&link_);
    }
    std::tuple<FeedTransport&, DeviceLink&, LiveProcessor&, WalkSession&> parts() {
        return {transport_, link_, processor_, session_};
    }

  private:
    FeedTransport transport_;
    DeviceLink link_;
    LiveProcessor processor_;
    WalkSession session_;
};

/// Sample frames of a simulated walk, as its module would send them.
class WalkFeed {
  public:
    explicit WalkFeed(const Scenario& scenario) : sim_(scenario) {}
    const ScenarioSimulator& simulator() const { return sim_; }
    /// Feeds the samples up to (not including) time `until_s` to `t`, ten frames a chunk;
    /// returns how many.
    int feedUntil(FeedTransport& t, double until_s) {
        int n = 0;
        std::vector<std::uint8_t> chunk;
        while (pending_ || sim_.next(raw_)) {
            pending_ = raw_.t_s >= until_s;  // kept for the next call
            if (pending_)
                break;
            append(chunk);
            ++n;
            if (n % 10 == 0) {
                t.feed(chunk);
                chunk.clear();
            }
        }
        if (!chunk.empty())
            t.feed(chunk);
        return n;
    }
    /// Then the rest.
    int feedRest(FeedTransport& t) { return feedUntil(t, kInf); }

  private:
    void append(std::vector<std::uint8_t>& chunk) {
        SampleFrame f;
        f.sequence = sequence_++;
        f.device_time_us = static_cast<std::uint64_t>(std::llround(raw_.t_s * 1e6));
        std::copy(std::begin(raw_.accel_lsb), std::end(raw_.accel_lsb), f.accel_lsb);
        std::copy(std::begin(raw_.gyro_lsb), std::end(raw_.gyro_lsb), f.gyro_lsb);
        f.temperature_lsb = raw_.temperature_lsb;
        const auto bytes = encode(f);
        chunk.insert(chunk.end(), bytes.begin(), bytes.end());
    }
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    ScenarioSimulator sim_;
    beltnav::core::RawSample raw_;
    std::uint32_t sequence_ = 0;
    bool pending_ = false;
};

// Messages the host wrote, decoded.
std::vector<std::vector<std::uint8_t>> hostFrames(const QByteArray& written,
                                                  std::vector<std::uint8_t>* types) {
    std::vector<std::vector<std::uint8_t>> payloads;
    FrameDecoder d([&](const Frame& f) {
        payloads.emplace_back(f.payload.begin(), f.payload.end());
        types->push_back(f.type);
    });
    d.feed(reinterpret_cast<const std::uint8_t*>(written.constData()),
           static_cast<std::size_t>(written.size()));
    return payloads;
}

}  // namespace

class TestDeviceLink : public QObject {
    Q_OBJECT
  private slots:
    void countersForCorruptAndGappyStream() {
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        // 1000 samples; 5 damaged (one payload bit: a CRC error each), 7 never sent.
        const std::vector<std::uint32_t> damaged = {17, 203, 404, 650, 901};
        const std::vector<std::uint32_t> dropped = {50, 51, 52, 300, 777, 778, 990};
        std::vector<std::uint8_t> stream = encode(DeviceInfo{});
        for (std::uint32_t k = 0; k < 1000; ++k) {
            if (std::find(dropped.begin(), dropped.end(), k) != dropped.end())
                continue;
            std::vector<std::uint8_t> f = encode(sampleAt(k));
            if (std::find(damaged.begin(), damaged.end(), k) != damaged.end())
                f[kHeaderBytes + 13] ^= 0x02;  // accel x high byte: no false sync possible
            stream.insert(stream.end(), f.begin(), f.end());
        }
        QSignalSpy batches(&link, &DeviceLink::samplesReceived);
        QSignalSpy infos(&link, &DeviceLink::deviceInfoReceived);
        std::uint32_t lcg = 12345;
        std::size_t pos = 0;
        while (pos < stream.size()) {
            lcg = lcg * 1664525u + 1013904223u;
            const std::size_t n = std::min<std::size_t>(1 + (lcg >> 24) % 97, stream.size() - pos);
            t.feed(
                std::vector<std::uint8_t>(stream.begin() + static_cast<std::ptrdiff_t>(pos),
                                          stream.begin() + static_cast<std::ptrdiff_t>(pos + n)));
            pos += n;
        }
        const LinkHealth h = link.health();
        QCOMPARE(h.samples, 988u);
        QCOMPARE(h.frames_ok, 989u);  // + DeviceInfo
        QCOMPARE(h.crc_errors, 5u);
        QCOMPARE(h.bytes_skipped, 5 * kSampleFrameBytes);
        QCOMPARE(h.samples_lost, 12u);
        QCOMPARE(h.sequence_gaps,
                 9u);  // 5 damaged + 4 dropped runs (50..52 and 777..778 are one each)
        QCOMPARE(h.sequence_restarts, 0u);
        QCOMPARE(h.bytes_received, static_cast<std::uint64_t>(stream.size()));
        QCOMPARE(infos.count(), 1);
        QVERIFY(link.deviceInfo().has_value());
        // Batches carry every sample once, in order, with the device time line from zero.
        std::size_t total = 0;
        for (const auto& args : batches)
            total += args.at(0).value<std::vector<LinkSample>>().size();
        QCOMPARE(total, std::size_t{988});
        for (const LinkSample& s : link.samples()) {
            QCOMPARE(s.raw.t_s, static_cast<double>(s.device_time_us) * 1e-6 - 7.0);
            const SampleFrame e = sampleAt(s.sequence);
            QCOMPARE(s.raw.accel_lsb[0], e.accel_lsb[0]);
            QCOMPARE(s.raw.gyro_lsb[1], e.gyro_lsb[1]);
            QCOMPARE(s.raw.temperature_lsb, e.temperature_lsb);
        }
    }

    void memoryKeepsTheNewestSamplesOnly() {
        // A long session must not grow without bound: beyond the cap the oldest samples leave
        // memory, the counts and the numbering go on.
        FeedTransport t;
        DeviceLinkSettings settings;
        settings.max_retained_samples = 100;
        DeviceLink link(settings);
        link.setTransport(&t);
        t.open();
        for (std::uint32_t k = 0; k < 1000; k += 50) {
            std::vector<std::uint8_t> chunk;
            for (std::uint32_t j = k; j < k + 50; ++j) {
                const auto f = encode(sampleAt(j));
                chunk.insert(chunk.end(), f.begin(), f.end());
            }
            t.feed(chunk);
        }
        QCOMPARE(link.samples().size(), std::size_t{100});
        QCOMPARE(link.sampleCount(), std::size_t{1000});
        QCOMPARE(link.firstSampleIndex(), std::size_t{900});
        QCOMPARE(link.samples().front().sequence, 900u);
        QCOMPARE(link.samples().back().sequence, 999u);
        QCOMPARE(link.health().samples, 1000u);
        const auto tail = link.samplesSince(950);
        QCOMPARE(tail.size(), std::size_t{50});
        QCOMPARE(tail.front().sequence, 950u);
        QCOMPARE(link.samplesSince(10).size(), std::size_t{100});  // dropped ones are skipped
        QVERIFY(link.samplesSince(1000).empty());
    }

    void samplesSurviveALinkLoss() {
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        std::vector<std::uint8_t> first;
        for (std::uint32_t k = 0; k < 500; ++k) {
            const auto f = encode(sampleAt(k));
            first.insert(first.end(), f.begin(), f.end());
        }
        const auto cut = encode(sampleAt(500));
        first.insert(first.end(), cut.begin(), cut.begin() + 17);  // the link dies mid-frame
        t.feed(first);
        QSignalSpy lost(&link, &DeviceLink::linkLost);
        t.lose();
        QCOMPARE(lost.count(), 1);
        QCOMPARE(link.samples().size(), std::size_t{500});
        // Back after 20 samples' worth of time: the device kept streaming meanwhile.
        t.reconnect();
        std::vector<std::uint8_t> second;
        for (std::uint32_t k = 520; k < 800; ++k) {
            const auto f = encode(sampleAt(k));
            second.insert(second.end(), f.begin(), f.end());
        }
        t.feed(second);
        const LinkHealth h = link.health();
        QCOMPARE(h.samples, 780u);
        QCOMPARE(h.samples_lost, 20u);
        QCOMPARE(h.sequence_gaps, 1u);
        QCOMPARE(h.crc_errors, 0u);  // the stale half frame did not swallow a good one
        QCOMPARE(h.bytes_skipped, 17u);
        QCOMPARE(h.link_losses, 1u);
        QCOMPARE(h.reconnects, 1);
        QCOMPARE(link.samples()[499].sequence, 499u);
        QCOMPARE(link.samples()[500].sequence, 520u);
        QCOMPARE(link.samples()[500].raw.t_s, 5.2);

        // A device reset (sequence and clock restart) continues the session time line.
        std::vector<std::uint8_t> reset;
        for (std::uint32_t k = 0; k < 10; ++k) {
            SampleFrame s = sampleAt(k);
            s.device_time_us = 100'000 + 10'000ull * k;
            const auto f = encode(s);
            reset.insert(reset.end(), f.begin(), f.end());
        }
        t.feed(reset);
        QCOMPARE(link.health().sequence_restarts, 1u);
        QCOMPARE(link.health().clock_splices, 1u);
        const auto& all = link.samples();
        QCOMPARE(all.size(), std::size_t{790});
        for (std::size_t i = 1; i < all.size(); ++i)
            QVERIFY(all[i].raw.t_s > all[i - 1].raw.t_s);
        BELTNAV_COMPARE_NEAR(all[780].raw.t_s - all[779].raw.t_s, 0.01, 1e-9);

        // Streaming stopped and started again 10 s later: the sequence restarts at 0 but the
        // device clock went on, so the pause stays on the time line.
        std::vector<std::uint8_t> resumed;
        for (std::uint32_t k = 0; k < 10; ++k) {
            SampleFrame s = sampleAt(k);
            s.device_time_us = 100'000 + 10'000ull * 9 + 10'000'000ull + 10'000ull * k;
            const auto f = encode(s);
            resumed.insert(resumed.end(), f.begin(), f.end());
        }
        t.feed(resumed);
        QCOMPARE(link.health().sequence_restarts, 2u);
        QCOMPARE(link.health().clock_splices, 1u);  // the clock went on: nothing spliced
        QCOMPARE(all.size(), std::size_t{800});
        BELTNAV_COMPARE_NEAR(all[790].raw.t_s - all[789].raw.t_s, 10.0, 1e-9);
        BELTNAV_COMPARE_NEAR(all[799].raw.t_s - all[790].raw.t_s, 0.09, 1e-9);
    }

    // A damaged frame that passed its CRC: its sequence number is right, its time is not (one
    // lost byte made it 4.3·10¹⁷ µs, or 0). It is dropped and counted as lost; the time line
    // runs on as if it had not come, instead of jumping 13,700 years or splicing. A clock that
    // really jumps with the sequence going on is followed from the third sample.
    void aTimeTheSequenceRulesOutIsDropped_data() {
        QTest::addColumn<quint64>("bad_us");
        QTest::newRow("far ahead") << quint64{430'000'000'000'000'000ull};
        QTest::newRow("back to 0") << quint64{0};
        QTest::newRow("standing still") << quint64{7'000'000ull + 10'000ull * 99};
    }
    void aTimeTheSequenceRulesOutIsDropped() {
        QFETCH(quint64, bad_us);
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        std::vector<std::uint8_t> bytes;
        for (std::uint32_t k = 0; k < 200; ++k) {
            SampleFrame s = sampleAt(k);
            if (k == 100)
                s.device_time_us = bad_us;
            const auto f = encode(s);
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);
        const auto& all = link.samples();
        QCOMPARE(all.size(), std::size_t{199});
        for (std::size_t i = 0; i < all.size(); ++i) {
            const std::uint32_t k =
                i < 100 ? static_cast<std::uint32_t>(i) : static_cast<std::uint32_t>(i + 1);
            QCOMPARE(all[i].sequence, k);
            BELTNAV_COMPARE_NEAR(all[i].raw.t_s, 0.01 * k, 1e-9);  // its own time, untouched
        }
        const LinkHealth h = link.health();
        QCOMPARE(h.implausible_samples, 1u);
        QCOMPARE(h.samples_lost, 1u);
        QCOMPARE(h.clock_splices, 0u);
        QCOMPARE(h.sequence_restarts, 0u);

        // The clock jumps 100 s ahead and stays there, the sequence going on: two samples are
        // refused, the third starts the new run, and the time line keeps the jump.
        bytes.clear();
        for (std::uint32_t k = 200; k < 210; ++k) {
            SampleFrame s = sampleAt(k);
            s.device_time_us += 100'000'000ull;
            const auto f = encode(s);
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);
        QCOMPARE(link.health().implausible_samples, 3u);
        QCOMPARE(all.size(), std::size_t{199 + 8});
        QCOMPARE(all[199].sequence, 202u);
        BELTNAV_COMPARE_NEAR(all[199].raw.t_s, 100.0 + 2.02, 1e-9);
        BELTNAV_COMPARE_NEAR(all.back().raw.t_s - all[199].raw.t_s, 0.07, 1e-9);
    }

    // A module that says it streams at 200 Hz and then resets: the time line goes on 5 ms
    // after the last sample, its own period, not the 10 ms assumed before it said.
    void aResetIsSplicedAtTheModulesRate() {
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        DeviceInfo info;
        info.sample_rate_hz = 200;
        t.feed(encode(info));
        QVERIFY(link.deviceInfo());
        std::vector<std::uint8_t> bytes;
        for (std::uint32_t i = 0; i < 20; ++i) {
            SampleFrame s = sampleAt(i % 10);  // sequence 0-9, then 0-9 again
            s.device_time_us = (i < 10 ? 9'000'000ull : 0ull) + 5'000ull * (i % 10);
            const auto f = encode(s);
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);
        QCOMPARE(link.health().clock_splices, 1u);
        const auto& all = link.samples();
        QCOMPARE(all.size(), std::size_t{20});
        for (std::size_t i = 1; i < all.size(); ++i)
            BELTNAV_COMPARE_NEAR(all[i].raw.t_s - all[i - 1].raw.t_s, 0.005, 1e-9);
    }

    // The link drops while a false sync's 240-byte length is still unfinished: the samples
    // received behind it are kept, not thrown away with the partial frame.
    void linkLossReleasesSamplesBehindAFalseSync_data() {
        QTest::addColumn<bool>("disconnect");
        QTest::newRow("link lost") << false;
        QTest::newRow("disconnect") << true;  // Closed, and no linkLost
    }
    void linkLossReleasesSamplesBehindAFalseSync() {
        QFETCH(bool, disconnect);
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        std::vector<std::uint8_t> bytes;
        for (std::uint32_t k = 0; k < 10; ++k) {
            if (k == 5)
                bytes.insert(bytes.end(), {0xA5, 0x5A, 0x01, 0x01, 240, 0x00});
            const auto f = encode(sampleAt(k));
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);
        QCOMPARE(link.samples().size(), std::size_t{5});  // the rest waits for the length
        QSignalSpy received(&link, &DeviceLink::samplesReceived);
        if (disconnect)
            t.close();
        else
            t.lose();
        QCOMPARE(received.count(), 1);
        QCOMPARE(link.samples().size(), std::size_t{10});
        for (std::uint32_t k = 0; k < 10; ++k)
            QCOMPARE(link.samples()[k].sequence, k);
        QCOMPARE(link.health().bytes_skipped, 6u);
        QCOMPARE(link.health().samples_lost, 0u);
    }

    // A module that reset while the Bluetooth link was down boots silent: after the
    // reconnection the link waits restart_stream_after_ms for samples, then asks again
    // (GetInfo, StartStreaming). A module that kept streaming is left alone: asking would
    // restart its sequence and hide what was lost meanwhile.
    void aSilentModuleIsAskedAgainAfterAReconnection() {
        FeedTransport t;
        DeviceLinkSettings settings;
        settings.restart_stream_after_ms = 200;
        DeviceLink link(settings);
        link.setTransport(&t);
        t.open();
        link.startStreaming();
        const auto sentTypes = [&t] {
            std::vector<std::uint8_t> types;
            hostFrames(t.written, &types);
            return types;
        };
        const auto startCount = [&] {
            const auto types = sentTypes();
            return std::count(types.begin(), types.end(),
                              static_cast<std::uint8_t>(FrameType::StartStreaming));
        };
        QCOMPARE(startCount(), 1);
        t.feed(encode(Ack{static_cast<std::uint8_t>(FrameType::StartStreaming)}));
        std::vector<std::uint8_t> bytes;
        for (std::uint32_t k = 0; k < 10; ++k) {
            const auto f = encode(sampleAt(k));
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);

        // Dropped and back, and the module goes on streaming: nothing is sent.
        t.lose();
        t.reconnect();
        bytes.clear();
        for (std::uint32_t k = 30; k < 40; ++k) {
            const auto f = encode(sampleAt(k));
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        t.feed(bytes);
        QTest::qWait(400);
        QCOMPARE(startCount(), 1);
        QCOMPARE(link.health().samples_lost, 20u);  // still counted: the sequence went on

        // Dropped and back, and the module is silent (it reset): asked again, once.
        t.lose();
        t.reconnect();
        QTest::qWait(100);
        QCOMPARE(startCount(), 1);  // not before the wait
        const auto infoCount = [&] {
            const auto types = sentTypes();
            return std::count(types.begin(), types.end(),
                              static_cast<std::uint8_t>(FrameType::GetInfo));
        };
        QTRY_COMPARE_WITH_TIMEOUT(infoCount(), 1, 2000);
        t.feed(encode(DeviceInfo{}));
        QTRY_COMPARE_WITH_TIMEOUT(startCount(), 2, 2000);
        t.feed(encode(Ack{static_cast<std::uint8_t>(FrameType::StartStreaming)}));
        QCOMPARE(link.health().stream_restarts, 1u);
        QTest::qWait(400);
        QCOMPARE(startCount(), 2);

        // Stopped on purpose: a reconnection asks for nothing.
        link.stopStreaming();
        t.lose();
        t.reconnect();
        QTest::qWait(400);
        QCOMPARE(startCount(), 2);
    }

    void ratesFromArrivalAndDeviceTime() {
        FeedTransport t;
        DeviceLink link;
        std::int64_t now_ns = 0;
        link.setClock([&] { return now_ns; });
        link.setTransport(&t);
        t.open();
        // 300 samples at a device rate of 100 Hz, delivered in pairs every 25 ms (80 Hz):
        // a module whose clock runs off from the host's shows both.
        for (std::uint32_t k = 0; k < 300; k += 2) {
            auto f = encode(sampleAt(k));
            const auto g = encode(sampleAt(k + 1));
            f.insert(f.end(), g.begin(), g.end());
            now_ns += 25'000'000;
            t.feed(f);
        }
        const LinkHealth h = link.health();
        BELTNAV_COMPARE_NEAR(h.rate_device_hz, 100.0, 1e-6);
        BELTNAV_COMPARE_NEAR(h.rate_arrival_hz, 80.0, 1e-9);
        BELTNAV_COMPARE_NEAR(h.last_frame_age_s, 0.0, 1e-12);
        now_ns += 400'000'000;
        BELTNAV_COMPARE_NEAR(link.health().last_frame_age_s, 0.4, 1e-9);
        BELTNAV_COMPARE_NEAR(link.health().rate_arrival_hz, 48.0,
                             1e-9);  // 24 pairs in the last 0.6 s of the window
    }

    // The link's quality for its status colour, from the health: a link half a second old
    // measures its rate over that half second (it read half the rate), samples lost colour it
    // amber for 10 s and stay counted after, a silent stream or one slower than the module's
    // own rate is amber, and a link that is down is red.
    void linkQualityFromHealth() {
        FeedTransport t;
        DeviceLink link;
        std::int64_t now_ns = 0;
        link.setClock([&] { return now_ns; });
        link.setTransport(&t);
        t.open();
        DeviceInfo info;
        info.sample_rate_hz = 100;
        t.feed(encode(info));
        std::uint32_t k = 0;
        const auto feedFor = [&](double seconds, int period_ms) {
            for (int i = 0; i < static_cast<int>(seconds * 1000.0) / period_ms; ++i) {
                now_ns += period_ms * 1'000'000ll;
                t.feed(encode(sampleAt(k++)));
            }
        };
        feedFor(0.5, 10);  // 50 samples, the first 10 ms after the start
        LinkHealth h = link.health();
        BELTNAV_COMPARE_NEAR(h.rate_arrival_hz, 50.0 / 0.49, 1e-9);
        QCOMPARE(h.nominal_rate_hz, 100.0);
        QString why = QStringLiteral("stale");
        QCOMPARE(assessLink(h, &why), LinkQuality::kGood);
        QVERIFY(why.isEmpty());

        k += 3;  // three samples never arrive
        feedFor(2.0, 10);
        h = link.health();
        QCOMPARE(h.samples_lost, std::uint64_t{3});
        QCOMPARE(h.samples_lost_recent, std::uint64_t{3});
        QCOMPARE(assessLink(h, &why), LinkQuality::kDegraded);
        QCOMPARE(why, QStringLiteral("3 lost in the last 10 s"));
        QCOMPARE(linkSummary(h), QStringLiteral("100 Hz · lost 3 (3 in the last 10 s)"));
        feedFor(8.5, 10);  // 10.5 s after the loss
        h = link.health();
        QCOMPARE(h.samples_lost, std::uint64_t{3});
        QCOMPARE(h.samples_lost_recent, std::uint64_t{0});
        QCOMPARE(assessLink(h, &why), LinkQuality::kGood);
        QCOMPARE(linkSummary(h), QStringLiteral("100 Hz · lost 3"));

        now_ns += 1'500'000'000;  // the stream stops
        QCOMPARE(assessLink(link.health(), &why), LinkQuality::kDegraded);
        QCOMPARE(why, QStringLiteral("no frame for 1.5 s"));
        feedFor(2.0, 20);  // 50 Hz from a 100 Hz module
        QCOMPARE(assessLink(link.health(), &why), LinkQuality::kDegraded);
        QCOMPARE(why, QStringLiteral("50 of 100 Hz"));
        LinkQuality q = LinkQuality::kGood;
        QCOMPARE(linkSummary(link.health(), &q), QStringLiteral("50 of 100 Hz · lost 3"));
        QCOMPARE(q, LinkQuality::kDegraded);
        feedFor(1.0, 5);  // faster than the module (a replay, a fast virtual module): fine
        QCOMPARE(assessLink(link.health(), &why), LinkQuality::kGood);

        t.lose();
        QCOMPARE(assessLink(link.health(), &why), LinkQuality::kDown);
        QCOMPARE(why, QStringLiteral("reconnecting"));
        QCOMPARE(linkSummary(link.health()), QStringLiteral("reconnecting"));
        t.reconnect();
        t.close();
        QCOMPARE(assessLink(link.health(), &why), LinkQuality::kDown);
        QCOMPARE(why, QStringLiteral("not connected"));
    }

    void commandsOneAtATime() {
        FeedTransport t;
        DeviceLinkSettings settings;
        settings.command_timeout_ms = 50;
        settings.command_retries = 1;
        DeviceLink link(settings);
        link.setTransport(&t);
        t.open();
        QSignalSpy pongs(&link, &DeviceLink::pongReceived);
        QSignalSpy stored(&link, &DeviceLink::calibrationStored);
        QSignalSpy failed(&link, &DeviceLink::commandFailed);

        const std::uint32_t token = link.ping();
        link.startStreaming();
        std::vector<std::uint8_t> types;
        auto payloads = hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{1});  // StartStreaming waits for the Pong
        QCOMPARE(types[0], std::uint8_t(FrameType::Ping));
        QCOMPARE(wire::getU32(payloads[0].data()), token);
        t.feed(encode(Pong{token}));
        QCOMPARE(pongs.count(), 1);
        QCOMPARE(pongs[0][0].value<std::uint32_t>(), token);
        types.clear();
        payloads = hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{2});
        QCOMPARE(types[1], std::uint8_t(FrameType::StartStreaming));
        t.feed(encode(Ack{std::uint8_t(FrameType::StartStreaming), AckStatus::Ok}));

        // A 600-byte calibration blob: three chunks, each sent only after the previous Ack;
        // reassembled here as the module would.
        QByteArray blob(600, '\0');
        for (int i = 0; i < blob.size(); ++i)
            blob[i] = static_cast<char>((i * 37) & 0xFF);
        QVERIFY(link.storeCalibration(blob));
        QByteArray assembled;
        for (int chunk = 0; chunk < 3; ++chunk) {
            types.clear();
            payloads = hostFrames(t.written, &types);
            QCOMPARE(types.size(), static_cast<std::size_t>(3 + chunk));
            const auto& p = payloads.back();
            QCOMPARE(types.back(), std::uint8_t(FrameType::StoreCalibration));
            QCOMPARE(int(wire::getU16(p.data())), 600);
            QCOMPARE(int(wire::getU16(p.data() + 2)), assembled.size());
            assembled.append(reinterpret_cast<const char*>(p.data() + 6),
                             static_cast<qsizetype>(p.size() - 6));
            t.feed(encode(Ack{std::uint8_t(FrameType::StoreCalibration), AckStatus::Ok}));
        }
        QCOMPARE(assembled, blob);
        QCOMPARE(stored.count(), 1);
        QCOMPARE(stored[0][0].toBool(), true);

        // Unanswered: sent, retried once after the timeout, then given up.
        t.written.clear();
        link.getInfo();
        QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 2000);
        types.clear();
        hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{2});
        QCOMPARE(link.health().commands_failed, 1u);

        // With the link down a command still times out after its retries (it used to wait
        // for ever, and the wizard said "Storing…"), saying why; nothing was written.
        t.written.clear();
        t.lose();
        QVERIFY(link.storeCalibration(blob));
        QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 2, 2000);
        QVERIFY2(failed.last().at(1).toString().contains(QStringLiteral("the link is down")),
                 qPrintable(failed.last().at(1).toString()));
        QCOMPARE(stored.count(), 2);
        QCOMPARE(stored.last().at(0).toBool(), false);
        QVERIFY(t.written.isEmpty());
        // Back within a command's retries: it is resent when the link reopens.
        link.getInfo();
        t.reconnect();
        types.clear();
        hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{1});
        QCOMPARE(types[0], std::uint8_t(FrameType::GetInfo));
    }

    // A chunk the module refuses is named by its own bytes (the second of three: 250-499),
    // not by where it ends.
    void aRefusedChunkIsNamedByItsBytes() {
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        QSignalSpy stored(&link, &DeviceLink::calibrationStored);
        QVERIFY(link.storeCalibration(QByteArray(600, 'x')));
        t.feed(encode(Ack{std::uint8_t(FrameType::StoreCalibration), AckStatus::Ok}));
        t.feed(encode(Ack{std::uint8_t(FrameType::StoreCalibration), AckStatus::StorageFailed}));
        QCOMPARE(stored.count(), 1);
        QCOMPARE(stored[0][0].toBool(), false);
        const QString why = stored[0][1].toString();
        QVERIFY2(why.startsWith(QStringLiteral("calibration bytes 250-499 of 600 failed: ")),
                 qPrintable(why));
    }

    // Bluetooth slower than the command timeout: chunk 0 is sent, resent, and both copies are
    // acked. The second Ack must not count for chunk 1, which the module has not seen: a Ping
    // goes first, and chunk 1 only after its Pong.
    void aLateAckIsNotCreditedToTheNextChunk() {
        FeedTransport t;
        DeviceLinkSettings settings;
        settings.command_timeout_ms = 200;  // resent at 200 ms, again at 400 ms
        settings.command_retries = 2;
        DeviceLink link(settings);
        link.setTransport(&t);
        t.open();
        QSignalSpy stored(&link, &DeviceLink::calibrationStored);
        QSignalSpy progress(&link, &DeviceLink::calibrationProgress);
        QByteArray blob(600, '\0');
        for (int i = 0; i < blob.size(); ++i)
            blob[i] = static_cast<char>((i * 11) & 0xFF);
        QVERIFY(link.storeCalibration(blob));
        std::vector<std::uint8_t> types;
        const auto sent = [&] {
            types.clear();
            hostFrames(t.written, &types);
            return types.size();
        };
        QTRY_COMPARE_WITH_TIMEOUT(sent(), std::size_t{2}, 1000);
        QCOMPARE(types[0], std::uint8_t(FrameType::StoreCalibration));
        QCOMPARE(types[1], std::uint8_t(FrameType::StoreCalibration));
        const Ack ok{std::uint8_t(FrameType::StoreCalibration), AckStatus::Ok};
        t.written.clear();
        t.feed(encode(ok));  // the first copy's Ack, late
        QCOMPARE(progress.count(), 1);
        types.clear();
        auto payloads = hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{1});
        QCOMPARE(types[0], std::uint8_t(FrameType::Ping));
        const std::uint32_t token = wire::getU32(payloads[0].data());
        t.feed(encode(ok));  // the second copy's Ack: a duplicate, dropped
        QCOMPARE(progress.count(), 1);
        types.clear();
        hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{1});  // chunk 1 still waits for the Pong
        t.written.clear();
        t.feed(encode(Pong{token}));
        types.clear();
        payloads = hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{1});
        QCOMPARE(types[0], std::uint8_t(FrameType::StoreCalibration));
        QCOMPARE(int(wire::getU16(payloads[0].data() + 2)), 250);  // chunk 1's offset
        // Answered at once, the rest go without a barrier. The wizard asks for the device's
        // info when the store is done: sent once, not once by the slot and again by the link.
        connect(&link, &DeviceLink::calibrationStored, &link, [&link] { link.getInfo(); });
        for (int chunk = 1; chunk < 3; ++chunk)
            t.feed(encode(ok));
        types.clear();
        hostFrames(t.written, &types);
        QCOMPARE(types.size(), std::size_t{3});
        QCOMPARE(types[2], std::uint8_t(FrameType::GetInfo));
        QCOMPARE(progress.count(), 3);
        QCOMPARE(progress.last().at(0).toInt(), 600);
        QCOMPARE(stored.count(), 1);
        QVERIFY(stored[0][0].toBool());
    }

    // The disk fills during a walk (here: a file-size limit, so writes fail with EFBIG): the
    // walk session hears of it once, the recorder is detached, the walk's samples keep coming,
    // and the file holds every frame written before, readable.
    void aFailedWriteStopsTheRecordingAndSaysSo() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("full.bnrec"));
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        t.open();
        LiveProcessor processor;
        WalkSession session(&processor);
        QVERIFY(session.startRecording(&link, path, RecordingHeader{}));
        QSignalSpy failed(&session, &WalkSession::recordingFailed);

        std::vector<std::uint8_t> stream;
        for (std::uint32_t k = 0; k < 100; ++k) {
            const auto f = encode(sampleAt(k));
            stream.insert(stream.end(), f.begin(), f.end());
        }
        beltnav::test::underFileSizeLimit(QFileInfo(path).size() + 10 * kSampleFrameBytes + 7, [&] {
            t.feed(stream);
            return true;
        });

        QCOMPARE(failed.count(), 1);
        QCOMPARE(failed[0][0].toString(), path);
        QVERIFY2(!failed[0][1].toString().isEmpty(), "no reason given");
        QVERIFY(!session.recording());
        QCOMPARE(link.samples().size(), std::size_t{100});  // the walk goes on
        RecordingReader r;
        QVERIFY(r.open(path));
        const auto samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{10});
        QVERIFY2(r.diagnostics().clean(), qPrintable(r.describe()));  // the cut frame is gone
        for (std::uint32_t k = 0; k < 10; ++k)
            QVERIFY(samples[k] == sampleAt(k));
    }

    // A module swapped behind the same port during a recorded walk (the Bluetooth link
    // dropped and came back to another belt): its DeviceInfo ends the walk at once, with the
    // first module's steps, and the recording closes with only the first module's samples.
    // The same module coming back keeps the walk.
    void anotherModuleOnTheLinkEndsTheWalk() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("swap.bnrec"));
        WalkRig rig;
        auto [t, link, p, session] = rig.parts();  // references, as the tuple holds
        DeviceInfo first;
        first.serial_number = 0x5EB1'7000;
        first.sample_rate_hz = 100;
        t.feed(encode(first));
        session.start();
        QVERIFY(session.startRecording(&link, path, RecordingHeader{}));
        QSignalSpy ended(&session, &WalkSession::walkEndedByModuleChange);
        WalkFeed walk(straightWalkScenario(30.0, 6));
        const Truth truth = walk.simulator().truth();
        std::uint64_t sent = walk.feedUntil(t, truth.steps[6].t_s + 0.2);
        t.lose();
        t.reconnect();
        t.feed(encode(first));
        sent += walk.feedUntil(t, truth.steps[14].t_s + 0.2);
        QCOMPARE(ended.count(), 0);
        QCOMPARE(session.state(), WalkState::kWalking);
        QVERIFY(session.recording());
        const std::size_t steps_before = p.pipeline().steps().size();
        QVERIFY2(steps_before >= 13, qPrintable(QString::number(steps_before)));  // of 15

        t.lose();
        t.reconnect();
        DeviceInfo second = first;
        second.serial_number = 0x0BE1'7001;
        t.feed(encode(second));
        QCOMPARE(ended.count(), 1);
        QCOMPARE(ended[0][0].toUInt(), first.serial_number);
        QCOMPARE(ended[0][1].toUInt(), second.serial_number);
        QVERIFY(ended[0][2].toBool());  // it was recorded
        QCOMPARE(session.state(), WalkState::kStopped);
        QVERIFY(!session.recording());
        QVERIFY(p.held());
        const std::uint64_t rest = walk.feedRest(t);  // the other module walks on
        QVERIFY(rest > 500);
        QCOMPARE(p.pipeline().steps().size(), steps_before);
        QCOMPARE(p.diagnostics().samples, sent);
        QCOMPARE(p.diagnostics().held_samples, rest);
        QCOMPARE(p.moduleSerial(), second.serial_number);
        RecordingReader r;
        QVERIFY(r.open(path));
        QCOMPARE(sampleFrames(r.readAll()).size(), static_cast<std::size_t>(sent));

        session.start();  // a walk of the new module
        QVERIFY(!p.held());
        QCOMPARE(p.moduleSerial(), second.serial_number);
    }

    // The same swap inside one chunk of bytes (a replay at Max speed reads 2000 frames at a
    // time): the samples before the new module's DeviceInfo are the first module's walk, the
    // ones after it are held. They were all delivered after the DeviceInfo, so the walk lost
    // its last samples at Max speed and kept them at 4×.
    void aSwapInsideOneChunkEndsTheWalkWhereItIs() {
        WalkRig rig;
        auto [t, link, p, session] = rig.parts();
        DeviceInfo first;
        first.serial_number = 0x5EB1'7000;
        first.sample_rate_hz = 100;
        t.feed(encode(first));
        session.start();
        std::uint32_t k = 0;
        for (; k < 50; ++k)
            t.feed(encode(sampleAt(k)));
        QCOMPARE(p.diagnostics().samples, std::uint64_t{50});
        QSignalSpy ended(&session, &WalkSession::walkEndedByModuleChange);
        std::vector<std::uint8_t> chunk;
        auto add = [&](const Message& m) {
            const auto bytes = encode(m);
            chunk.insert(chunk.end(), bytes.begin(), bytes.end());
        };
        for (; k < 80; ++k)
            add(sampleAt(k));  // the first module's last 30
        DeviceInfo second = first;
        second.serial_number = 0x0BE1'7001;
        add(second);
        for (; k < 100; ++k)
            add(sampleAt(k));  // the second module's first 20
        t.feed(chunk);
        QCOMPARE(ended.count(), 1);
        QCOMPARE(p.diagnostics().samples, std::uint64_t{80});
        QCOMPARE(p.diagnostics().held_samples, std::uint64_t{20});
        QCOMPARE(link.sampleCount(), std::size_t{100});  // the link keeps every one
    }

    // Stop in the middle of a recorded walk: the recording takes the samples that finish the
    // step under way, so its replay ends as the live walk did, step for step. With no sample to
    // finish it (the link went down), the walk still ends, after the session's finish timeout.
    void aStoppedWalksRecordingReplaysToTheSameSteps() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("stopped.bnrec"));
        WalkSessionSettings settings;
        settings.finish_timeout_ms = 100;
        WalkRig rig(settings);
        auto [t, link, p, session] = rig.parts();  // references, as the tuple holds
        session.start();
        QVERIFY(session.startRecording(&link, path, RecordingHeader{}));
        WalkFeed walk(straightWalkScenario(20.0, 7));
        const Truth truth = walk.simulator().truth();
        walk.feedUntil(t, truth.steps[12].t_s + 0.15);
        session.stop();
        QVERIFY(session.recording());  // until the step under way is complete
        QVERIFY(p.finishing());
        walk.feedRest(t);
        QVERIFY(!session.recording());
        QVERIFY(p.held());
        const auto& live = p.pipeline().steps();
        QCOMPARE(live.size(), std::size_t{13});

        LiveProcessor replay;
        QSignalSpy finished(&replay, &LiveProcessor::replayFinished);
        QString error;
        QVERIFY2(replay.startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(finished.wait(20000));
        const auto& again = replay.pipeline().steps();
        QCOMPARE(again.size(), live.size());
        for (std::size_t i = 0; i < live.size(); ++i) {
            QCOMPARE(again[i].event.t_s, live[i].event.t_s);
            QCOMPARE(again[i].x_m, live[i].x_m);
            QCOMPARE(again[i].y_m, live[i].y_m);
        }

        session.start();
        QVERIFY(session.startRecording(&link, dir.filePath(QStringLiteral("cut.bnrec")),
                                       RecordingHeader{}));
        WalkFeed second(straightWalkScenario(20.0, 8));
        second.feedUntil(t, second.simulator().truth().steps[8].t_s + 0.15);
        session.stop();
        QVERIFY(p.finishing() && session.recording());
        t.lose();  // and nothing more comes
        QTRY_VERIFY_WITH_TIMEOUT(!session.recording(), 2000);
        QVERIFY(p.held());

        t.reconnect();  // Stop, then Start at once: the last walk's recording ends there
        session.start();
        QVERIFY(session.startRecording(&link, dir.filePath(QStringLiteral("third.bnrec")),
                                       RecordingHeader{}));
        WalkFeed third(straightWalkScenario(20.0, 9));
        third.feedUntil(t, third.simulator().truth().steps[8].t_s + 0.15);
        session.stop();
        QVERIFY(p.finishing() && session.recording());
        session.start();
        QVERIFY(!session.recording() && !p.finishing() && !p.held());
    }

    // Another transport is another module, or none (a port that does not open): the last
    // module's DeviceInfo is not shown for it, until the new one answers.
    void anotherTransportForgetsTheModule() {
        FeedTransport a;
        FeedTransport b;
        DeviceLink link;
        link.setTransport(&a);
        a.open();
        DeviceInfo info;
        info.serial_number = 0x5EB1'7000;
        a.feed(encode(info));
        QVERIFY(link.deviceInfo());
        link.setTransport(&a);  // the same one: kept
        QVERIFY(link.deviceInfo());
        link.setTransport(&b);
        QVERIFY(!link.deviceInfo());
        b.open();
        info.serial_number = 0x0BE1'7001;
        b.feed(encode(info));
        QCOMPARE(link.deviceInfo()->serial_number, info.serial_number);
    }

    // The Link health box shows the transport in use. A port that never delivers reads no
    // frames, no rate and "never", not the figures of the port before it; a third that
    // reaches the module counts from its own first frame, its reconnection included. The
    // session's health() keeps every count, for a walk that spans the change.
    void anotherTransportCountsItsOwn() {
        FeedTransport a;
        FeedTransport failing;
        FeedTransport c;
        DeviceLink link;
        std::int64_t now_ns = 0;
        link.setClock([&] { return now_ns; });
        link.setTransport(&a);
        a.open();
        DeviceInfo module;  // the same module on a and c
        module.serial_number = 0x5EB1'7000;
        a.feed(encode(module));
        std::uint32_t k = 0;
        // `n` samples from k on at 100 Hz, one a frame every 10 ms; every 50th is never sent,
        // and the frame after it is damaged when `damage`.
        const auto feed = [&](FeedTransport& t, std::uint32_t n, bool damage) {
            for (std::uint32_t i = 0; i < n; ++i, ++k) {
                now_ns += 10'000'000;
                if (k % 50 == 49)
                    continue;
                auto f = encode(sampleAt(k));
                if (damage && k % 50 == 0 && k > 0)
                    f[kHeaderBytes + 3] ^= 0x40;
                t.feed(f);
            }
        };
        feed(a, 300, true);  // 6 not sent, 5 damaged: 289 frames, 11 lost
        const LinkHealth on_a = link.connectionHealth();
        QCOMPARE(on_a.frames_ok, std::uint64_t{1 + 289});  // its DeviceInfo and the samples
        QCOMPARE(on_a.crc_errors, std::uint64_t{5});
        QCOMPARE(on_a.samples_lost, std::uint64_t{10});  // the 6th unsent is the last: no gap yet
        // Over the last second of device time (k 199-298): 96 received, the first at k 201.
        BELTNAV_COMPARE_NEAR(on_a.rate_device_hz, 95.0 / 0.97, 1e-9);

        now_ns += 1'000'000'000;
        link.setTransport(nullptr);  // as the workstation does: detach, then the next port
        link.setTransport(&failing);
        now_ns += 1'000'000'000;
        failing.fail();
        LinkHealth h = link.connectionHealth();
        QCOMPARE(h.state, Transport::State::Failed);
        QCOMPARE(h.frames_ok, std::uint64_t{0});
        QCOMPARE(h.crc_errors, std::uint64_t{0});
        QCOMPARE(h.samples_lost, std::uint64_t{0});
        QCOMPARE(h.samples, std::uint64_t{0});
        QCOMPARE(h.rate_device_hz, 0.0);
        QCOMPARE(h.rate_arrival_hz, 0.0);
        QCOMPARE(h.last_frame_age_s, -1.0);
        QCOMPARE(h.samples_lost_recent, std::uint64_t{0});
        QCOMPARE(link.health().frames_ok, on_a.frames_ok);                 // the session's, kept
        BELTNAV_COMPARE_NEAR(link.health().last_frame_age_s, 2.01, 1e-9);  // a's last sent

        link.setTransport(nullptr);
        link.setTransport(&c);
        c.open();
        c.feed(encode(module));  // it answers first: the same module, its sequence goes on
        k += 20;                 // 20 samples went while nothing was connected
        feed(c, 100, false);
        c.lose();
        c.reconnect();
        link.setTransport(&c);  // the same one again: still its own counts, its reconnection once
        feed(c, 100, false);
        h = link.connectionHealth();
        QCOMPARE(h.frames_ok, std::uint64_t{1 + 196});
        QCOMPARE(h.crc_errors, std::uint64_t{0});
        // a's last sample (never sent), the 20, and the four c did not send.
        QCOMPARE(h.samples_lost, std::uint64_t{1 + 20 + 4});
        QCOMPARE(h.reconnects, 1);
        QCOMPARE(h.link_losses, std::uint64_t{1});
        BELTNAV_COMPARE_NEAR(h.rate_device_hz, 97.0 / 0.99, 1e-9);  // k 420-519, 98 received
        const LinkHealth all = link.health();
        QCOMPARE(all.frames_ok, std::uint64_t{290 + 197});
        QCOMPARE(all.crc_errors, std::uint64_t{5});
        QCOMPARE(all.samples_lost, std::uint64_t{10 + 25});
        QCOMPARE(all.reconnects, 1);
    }

    // Another module on the next port, its sequence and clock far on from the last one's (a
    // belt that has streamed for an hour): its gapless stream shows no loss and none of its
    // samples is refused. The last module's sequence numbers counted thousands lost (the
    // status line went amber) and refused its first samples as implausible. A port whose
    // samples come before any DeviceInfo is judged the same way: no module is known there.
    void anotherModuleOnTheNextPortStartsItsOwnSequence() {
        for (const bool answers_first : {true, false}) {
            FeedTransport a, b;
            DeviceLink link;
            std::int64_t now_ns = 0;
            link.setClock([&] { return now_ns; });
            link.setTransport(&a);
            a.open();
            DeviceInfo info;
            info.serial_number = 0x5EB1'7000;
            a.feed(encode(info));
            for (std::uint32_t k = 0; k < 1000; ++k, now_ns += 10'000'000)
                a.feed(encode(sampleAt(k)));
            link.setTransport(nullptr);
            link.setTransport(&b);
            b.open();
            info.serial_number = 0x0BE1'7001;
            if (answers_first)
                b.feed(encode(info));
            for (std::uint32_t k = 0; k < 300; ++k, now_ns += 10'000'000) {
                SampleFrame s = sampleAt(k);
                s.sequence = 360'000 + k;
                s.device_time_us = 3'600'000'000ull + 10'000ull * k;
                b.feed(encode(s));
            }
            const LinkHealth h = link.connectionHealth();
            QCOMPARE(h.samples, std::uint64_t{300});
            QCOMPARE(h.samples_lost, std::uint64_t{0});
            QCOMPARE(h.sequence_gaps, std::uint64_t{0});
            QCOMPARE(link.sampleCount(), std::size_t{1300});
            QCOMPARE(link.health().samples_lost, std::uint64_t{0});
            // The session time goes on: the new module's samples after the last one's.
            QVERIFY(link.samples()[1000].raw.t_s > link.samples()[999].raw.t_s);
        }
    }

    // A port chosen while the last one was down is a new connection, not that one's
    // reconnection: no StartStreaming is sent again 1.5 s on, no stream restart counted.
    // And the commands still queued for the last port's module (a rate asked of it while it
    // was out of range) fail, naming why, instead of being carried out by the next module.
    void aNewPortIsANewConnection() {
        FeedTransport a, b;
        DeviceLink link;
        link.setTransport(&a);
        a.open();
        link.startStreaming();
        a.feed(encode(Ack{static_cast<std::uint8_t>(FrameType::StartStreaming), AckStatus::Ok}));
        for (std::uint32_t k = 0; k < 50; ++k)
            a.feed(encode(sampleAt(k)));
        a.lose();              // module A out of range
        link.stopStreaming();  // the operator had asked A for 200 Hz
        link.setRate(200);
        link.startStreaming();
        QSignalSpy failed(&link, &DeviceLink::commandFailed);
        link.setTransport(nullptr);  // and switches to B
        QStringList names;
        for (const auto& f : failed)
            names << QLatin1String(frameTypeName(static_cast<std::uint8_t>(f.at(0).toUInt())));
        QCOMPARE(names.join(u' '), QStringLiteral("StopStreaming SetRate GetInfo StartStreaming"));
        for (const auto& f : failed)
            QVERIFY2(f.at(1).toString().contains(QStringLiteral("port changed")),
                     qPrintable(f.at(1).toString()));
        QCOMPARE(link.health().commands_pending, 0);
        link.setTransport(&b);
        b.open();
        link.getInfo();
        link.startStreaming();
        DeviceInfo info_b;  // B answers both
        info_b.serial_number = 0x0BE1'7001;
        b.feed(encode(info_b));
        b.feed(encode(Ack{static_cast<std::uint8_t>(FrameType::StartStreaming), AckStatus::Ok}));
        QTest::qWait(2000);  // past restart_stream_after_ms
        std::vector<std::uint8_t> types;
        FrameDecoder d([&](const Frame& f) { types.push_back(f.type); });
        d.feed(reinterpret_cast<const std::uint8_t*>(b.written.constData()),
               static_cast<std::size_t>(b.written.size()));
        QVERIFY(std::find(types.begin(), types.end(),
                          static_cast<std::uint8_t>(FrameType::SetRate)) == types.end());
        QCOMPARE(std::count(types.begin(), types.end(),
                            static_cast<std::uint8_t>(FrameType::StartStreaming)),
                 std::ptrdiff_t{1});  // once: no reconnection's restart
        QCOMPARE(link.connectionHealth().stream_restarts, std::uint64_t{0});
    }

    // A calibration being stored when the port changes ends as not stored, once, saying why.
    void aStoreCutByAPortChangeIsNotStored() {
        FeedTransport a, b;
        DeviceLink link;
        link.setTransport(&a);
        a.open();
        QSignalSpy stored(&link, &DeviceLink::calibrationStored);
        link.storeCalibration(QByteArray(300, 'x'));  // several chunks, none acked
        link.setTransport(&b);
        QCOMPARE(stored.count(), 1);
        QCOMPARE(stored.at(0).at(0).toBool(), false);
        QVERIFY2(stored.at(0).at(1).toString().contains(QStringLiteral("port changed")),
                 qPrintable(stored.at(0).at(1).toString()));
        QCOMPARE(link.health().commands_pending, 0);
    }

    void recordsOnlyGoodFrames() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("link.bnrec"));
        RecordingWriter writer;
        QVERIFY(writer.open(path, RecordingHeader{}));
        FeedTransport t;
        DeviceLink link;
        link.setTransport(&t);
        link.setRecorder(&writer);
        t.open();
        std::vector<std::uint8_t> stream = {0x00, 0xA5, 0x13};  // noise
        for (std::uint32_t k = 0; k < 100; ++k) {
            auto f = encode(sampleAt(k));
            if (k == 40)
                f[kHeaderBytes + 5] ^= 0x10;
            stream.insert(stream.end(), f.begin(), f.end());
        }
        t.feed(stream);
        writer.close();
        RecordingReader r;
        QVERIFY(r.open(path));
        const auto samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{99});
        QVERIFY(r.diagnostics().clean());
        QCOMPARE(samples[40].sequence, 41u);
    }
    // The rate is the module's to set, and only while it is not streaming. Against the virtual
    // module (its own rules and its own DeviceInfo are the oracle): a SetRate while streaming
    // is refused as busy and says so; stopped, 200 Hz is taken, the link's nominal rate
    // follows the module's answer and samples then come 200 a second by the device clock; an
    // unsupported rate is refused as an invalid argument and changes nothing.
    void setRateTakesEffectAndARefusalSaysWhy() {
        VirtualTransport t;
        DeviceLink link;
        link.setTransport(&t);
        QSignalSpy failed(&link, &DeviceLink::commandFailed);
        t.open();
        link.getInfo();
        link.startStreaming();
        QTRY_VERIFY_WITH_TIMEOUT(link.sampleCount() > 50, 5000);
        QTRY_COMPARE_WITH_TIMEOUT(link.health().nominal_rate_hz, 100.0, 2000);

        link.setRate(200);
        QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 5000);
        QCOMPARE(failed[0][0].value<std::uint8_t>(), std::uint8_t(FrameType::SetRate));
        QCOMPARE(failed[0][1].toString(), QStringLiteral("refused by the module (busy, status 4)"));

        link.stopStreaming();
        link.setRate(200);
        QTRY_COMPARE_WITH_TIMEOUT(link.deviceInfo()->sample_rate_hz, std::uint16_t{200}, 5000);
        QCOMPARE(link.health().nominal_rate_hz, 200.0);
        link.startStreaming();
        const std::size_t before = link.sampleCount();
        QTRY_VERIFY_WITH_TIMEOUT(link.sampleCount() > before + 400, 10000);
        BELTNAV_COMPARE_NEAR(link.health().rate_device_hz, 200.0, 2.0);
        QCOMPARE(failed.count(), 1);

        link.stopStreaming();
        link.setRate(123);
        QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 2, 5000);
        QCOMPARE(failed[1][1].toString(),
                 QStringLiteral("refused by the module (invalid argument, status 3)"));
        QTest::qWait(100);  // the GetInfo after it
        QCOMPARE(link.deviceInfo()->sample_rate_hz, std::uint16_t{200});
    }
};

QTEST_GUILESS_MAIN(TestDeviceLink)
#include "test_device_link.moc"
