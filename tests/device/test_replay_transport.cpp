// ReplayTransport: a recording replayed at full speed through DeviceLink gives back exactly
// the recorded samples; pause holds the stream, seek jumps to a device time, speed N paces
// by the device timestamps; a bad file ends in Failed with the reader's message.
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include "beltnav/device/device_link.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/replay_transport.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

SampleFrame sampleAt(std::uint32_t k) {
    SampleFrame s;
    s.sequence = k;
    s.device_time_us = 3'000'000ull + 5'000ull * k;  // 200 Hz
    for (int a = 0; a < 3; ++a) {
        s.accel_lsb[a] = static_cast<std::int16_t>((k * 31 + static_cast<unsigned>(a)) % 700 - 350);
        s.gyro_lsb[a] = static_cast<std::int16_t>((k * 17 + 5u * static_cast<unsigned>(a)) % 2000);
    }
    s.temperature_lsb = static_cast<std::int16_t>(-13000 - static_cast<int>(k % 100));
    return s;
}

// 10 s at 200 Hz, with a DeviceInfo first.
QString makeRecording(const QTemporaryDir& dir, std::uint32_t n = 2000) {
    const QString path = dir.filePath(QStringLiteral("walk.bnrec"));
    RecordingWriter w;
    RecordingHeader h;
    h.sample_rate_hz = 200.0;
    if (!w.open(path, h))
        return {};
    w.appendMessage(DeviceInfo{});
    for (std::uint32_t k = 0; k < n; ++k)
        w.appendMessage(sampleAt(k));
    return path;
}

}  // namespace

class TestReplayTransport : public QObject {
    Q_OBJECT
  private slots:
    void maxSpeedReproducesTheRecording() {
        QTemporaryDir dir;
        ReplaySettings settings;
        settings.path = makeRecording(dir);
        settings.speed = 0.0;
        settings.frames_per_chunk_fast = 333;
        ReplayTransport replay(settings);
        DeviceLink link;
        link.setTransport(&replay);
        QSignalSpy finished(&replay, &ReplayTransport::finished);
        QSignalSpy infos(&link, &DeviceLink::deviceInfoReceived);
        replay.open();
        QCOMPARE(replay.state(), Transport::State::Open);
        QCOMPARE(replay.frameCount(), std::size_t{2001});
        BELTNAV_COMPARE_NEAR(replay.duration_s(), 1999 * 0.005, 1e-9);
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 10000);
        QCOMPARE(replay.state(), Transport::State::Closed);
        QCOMPARE(infos.count(), 1);
        const auto& samples = link.samples();
        QCOMPARE(samples.size(), std::size_t{2000});
        for (std::uint32_t k = 0; k < 2000; ++k) {
            const SampleFrame e = sampleAt(k);
            const LinkSample& s = samples[k];
            QCOMPARE(s.sequence, e.sequence);
            QCOMPARE(s.device_time_us, e.device_time_us);
            for (int a = 0; a < 3; ++a) {
                QCOMPARE(s.raw.accel_lsb[a], e.accel_lsb[a]);
                QCOMPARE(s.raw.gyro_lsb[a], e.gyro_lsb[a]);
            }
            QCOMPARE(s.raw.temperature_lsb, e.temperature_lsb);
        }
        const LinkHealth h = link.health();
        QCOMPARE(h.samples_lost, 0u);
        QCOMPARE(h.crc_errors, 0u);
    }

    void pauseAndSeek() {
        QTemporaryDir dir;
        ReplaySettings settings;
        settings.path = makeRecording(dir);
        settings.speed = 0.0;
        ReplayTransport replay(settings);
        DeviceLink link;
        link.setTransport(&replay);
        replay.open();
        replay.pause();
        QTest::qWait(100);
        QCOMPARE(replay.framesSent(), std::size_t{0});
        QCOMPARE(link.samples().size(), std::size_t{0});
        // Seek to 6 s of device time: frames from sample 1200 (3 s + 6 s on the device clock).
        QSignalSpy progress(&replay, &ReplayTransport::progress);
        replay.seek(6.0);
        QCOMPARE(progress.count(), 1);
        BELTNAV_COMPARE_NEAR(progress[0][0].toDouble(), 6.0, 1e-12);
        QTest::qWait(50);
        QCOMPARE(link.samples().size(), std::size_t{0});  // still paused
        QSignalSpy finished(&replay, &ReplayTransport::finished);
        replay.resume();
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 10000);
        QCOMPARE(link.samples().size(), std::size_t{800});
        QCOMPARE(link.samples().front().sequence, 1200u);
        QCOMPARE(link.samples().back().sequence, 1999u);
    }

    // The file is streamed: a seek back re-reads it from the start up to the target.
    void seekBackAfterPlaying() {
        QTemporaryDir dir;
        ReplaySettings settings;
        settings.path = makeRecording(dir);
        settings.speed = 4.0;  // 2.5 s for the whole file: paused well before its end
        ReplayTransport replay(settings);
        DeviceLink link;
        link.setTransport(&replay);
        replay.open();
        QTRY_VERIFY_WITH_TIMEOUT(link.samples().size() >= 400, 10000);
        replay.pause();
        QVERIFY(link.samples().size() < 2000);
        const std::size_t before = link.samples().size();
        QCOMPARE(replay.framesSent(), before + 1);  // the DeviceInfo and the samples
        replay.seek(1.0);                           // device time 4 s: sample 200, the 202nd frame
        QCOMPARE(replay.framesSent(), std::size_t{201});
        BELTNAV_COMPARE_NEAR(replay.position_s(), 1.0, 1e-12);
        QSignalSpy finished(&replay, &ReplayTransport::finished);
        replay.setSpeed(0.0);
        replay.resume();
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 10000);
        QCOMPARE(link.samples().size(), before + 1800);
        QCOMPARE(link.samples()[before].sequence, 200u);
        QCOMPARE(link.samples().back().sequence, 1999u);
        QCOMPARE(replay.framesSent(), replay.frameCount());
        // Forward again from the end: nothing left after the last frame's time.
        replay.seek(replay.duration_s() + 1.0);
        QCOMPARE(replay.framesSent(), replay.frameCount());
    }

    void pacedBySpeedAndPausedMidway() {
        QTemporaryDir dir;
        ReplaySettings settings;
        settings.path = makeRecording(dir, 400);  // 2 s of device time
        settings.speed = 4.0;                     // ~0.5 s of wall time
        ReplayTransport replay(settings);
        DeviceLink link;
        link.setTransport(&replay);
        QSignalSpy progress(&replay, &ReplayTransport::progress);
        QSignalSpy finished(&replay, &ReplayTransport::finished);
        replay.open();
        QTRY_VERIFY_WITH_TIMEOUT(replay.position_s() > 0.5, 5000);
        replay.pause();
        const std::size_t held = link.samples().size();
        QVERIFY(held > 0 && held < 400);
        // Nothing past the replay clock was sent.
        QVERIFY(link.samples().back().raw.t_s <= replay.position_s());
        QTest::qWait(200);
        QCOMPARE(link.samples().size(), held);
        replay.resume();
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 5000);
        QCOMPARE(link.samples().size(), std::size_t{400});
        double last = -1.0;
        for (const auto& args : progress) {
            QVERIFY(args[0].toDouble() >= last);
            last = args[0].toDouble();
        }
        BELTNAV_COMPARE_NEAR(last, replay.duration_s(), 1e-12);
        QVERIFY(progress.count() > 5);  // paced in ticks, not all at once
    }

    void badFileFails() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("junk.bnrec"));
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("definitely not a recording");
        f.close();
        ReplaySettings settings;
        settings.path = path;
        ReplayTransport replay(settings);
        QSignalSpy errors(&replay, &Transport::errorOccurred);
        replay.open();
        QCOMPARE(replay.state(), Transport::State::Failed);
        QCOMPARE(errors.count(), 1);
        QVERIFY2(replay.lastError().contains(QStringLiteral("not a beltnav recording")),
                 qPrintable(replay.lastError()));

        // A header and no frame: nothing to replay, said at open().
        const QString empty = dir.filePath(QStringLiteral("empty.bnrec"));
        {
            RecordingWriter w;
            QVERIFY(w.open(empty, RecordingHeader{}));
        }
        settings.path = empty;
        ReplayTransport none(settings);
        none.open();
        QCOMPARE(none.state(), Transport::State::Failed);
        QVERIFY2(none.lastError().contains(QStringLiteral("holds no frames")),
                 qPrintable(none.lastError()));
    }

    // A file above sync_scan_max_bytes plays at once and is measured in the background: the
    // length and frame count arrive with scanned(), the same as a scan inside open() gives.
    void aLargeFileIsScannedInTheBackground() {
        QTemporaryDir dir;
        ReplaySettings settings;
        settings.path = makeRecording(dir);
        settings.speed = 0.0;
        settings.sync_scan_max_bytes = 0;  // every file is "large"
        ReplayTransport replay(settings);
        QSignalSpy scanned(&replay, &ReplayTransport::scanned);
        QSignalSpy progress(&replay, &ReplayTransport::progress);
        replay.pause();
        replay.open();
        QCOMPARE(replay.state(), Transport::State::Open);
        QVERIFY(replay.hasFrames());
        QVERIFY(!replay.durationKnown());  // the result comes back as an event
        QCOMPARE(replay.duration_s(), -1.0);
        QVERIFY(scanned.wait(10000));
        QVERIFY(replay.durationKnown());
        QCOMPARE(replay.frameCount(), std::size_t{2001});
        BELTNAV_COMPARE_NEAR(replay.duration_s(), 1999 * 0.005, 1e-9);
        QCOMPARE(progress.last().at(1).toDouble(), replay.duration_s());

        // Played to its end, whichever comes first (the scan or the end), the same figures.
        ReplayTransport racing(settings);
        DeviceLink link;
        link.setTransport(&racing);
        QSignalSpy finished(&racing, &ReplayTransport::finished);
        racing.open();
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 10000);
        QVERIFY(racing.durationKnown());
        QCOMPARE(racing.frameCount(), std::size_t{2001});
        BELTNAV_COMPARE_NEAR(racing.duration_s(), 1999 * 0.005, 1e-9);
        QCOMPARE(link.sampleCount(), std::size_t{2000});

        // Destroyed while its scan runs: the worker is stopped and joined, nothing left behind.
        {
            ReplayTransport gone(settings);
            gone.open();
        }
    }
};

QTEST_GUILESS_MAIN(TestReplayTransport)
#include "test_replay_transport.moc"
