// SI samples written as a beltnav recording: read back through the recording reader and the
// datasheet scales, every reading must come back to within half a count, readings beyond the
// belt's range at its limit (and counted), the header must say what was done; bad input must
// fail clearly and leave no file.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QDir>
#include <QFileInfo>
#include <QJsonDocument>
#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "beltnav/core/sensor_model.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/recording_import.h"
#include "beltnav/device/session_clock.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

// A second of a made-up motion at 100 Hz: gravity on z, a swaying accelerometer and a turning
// gyro, die temperature rising from 20 °C, with values that are not on the LSB grid.
std::vector<core::ImuSample> motion() {
    std::vector<core::ImuSample> out;
    for (int i = 0; i < 100; ++i) {
        core::ImuSample s;
        s.t_s = 2.0 + 0.01 * i;
        const double ph = 0.37 * i;
        s.accel_mps2 =
            core::Vec3(1.3 * std::sin(ph), -0.7 * std::cos(ph), 9.81 + 2.1 * std::sin(2 * ph));
        s.gyro_radps = core::Vec3(0.11 * std::cos(ph), 0.053, -1.9 * std::sin(ph));
        s.temperature_degc = 20.0 + 0.05 * i;
        out.push_back(s);
    }
    return out;
}

std::vector<SampleFrame> readBack(const QString& path, RecordingHeader* header = nullptr) {
    RecordingReader reader;
    QString err;
    if (!reader.open(path, &err)) {
        qWarning("%s", qPrintable(err));
        return {};
    }
    if (header)
        *header = reader.header();
    return sampleFrames(reader.readAll());
}

}  // namespace

class TestRecordingImport : public QObject {
    Q_OBJECT
  private slots:
    void roundTripsToHalfACount() {
        QTemporaryDir dir;
        const QString path = dir.filePath("walk.bnrec");
        const auto samples = motion();
        ImuImportSettings settings;
        settings.source = QStringLiteral("made-up.csv");
        ImuImportReport rep;
        QString err;
        QVERIFY2(writeImportedRecording(path, samples, settings, &rep, &err), qPrintable(err));
        QCOMPARE(rep.samples, samples.size());
        QCOMPARE(rep.clipped_accel, std::size_t(0));
        QCOMPARE(rep.clipped_gyro, std::size_t(0));
        BELTNAV_COMPARE_NEAR(rep.sample_rate_hz, 100.0, 1e-6);
        BELTNAV_COMPARE_NEAR(rep.duration_s, 0.99, 1e-9);

        RecordingHeader header;
        const auto frames = readBack(path, &header);
        QCOMPARE(frames.size(), samples.size());
        BELTNAV_COMPARE_NEAR(header.sample_rate_hz, 100.0, 1e-9);
        QVERIFY(header.notes.contains("made-up.csv"));
        // The header's calibration is the identity: the samples were already SI.
        QString perr;
        const auto cal = parseCalibrationFile(QJsonDocument(header.calibration).toJson(), &perr);
        QVERIFY2(cal, qPrintable(perr));
        QVERIFY(cal->calibration == core::Calibration{});
        // It was never computed: its time is not known, null as docs/calibration-file.md says
        // (it was written as 1970-01-01T00:00:00Z).
        QVERIFY(header.calibration.contains(QStringLiteral("created_utc")));
        QVERIFY(header.calibration.value(QStringLiteral("created_utc")).isNull());
        QVERIFY(!cal->created_utc.isValid());
        // And it says it is an import, which a recording of the module does not.
        QVERIFY(isImportedFromSi(header));
        RecordingHeader module_header;
        module_header.notes = QStringLiteral("imported from the hallway, by hand");
        QVERIFY(!isImportedFromSi(module_header));
        QVERIFY(!isImportedFromSi(RecordingHeader{}));

        const core::SensorScales sc;
        const double half_a = 0.5 * 0.004 * 9.80665;
        const double half_g = 0.5 / 14.375 * std::numbers::pi / 180.0;
        const double half_t = 0.5 / 280.0;
        double worst_a = 0.0, worst_g = 0.0;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            QCOMPARE(frames[i].sequence, std::uint32_t(i));
            QCOMPARE(frames[i].device_time_us, std::uint64_t(std::llround(samples[i].t_s * 1e6)));
            worst_a = std::max(
                worst_a,
                (sc.accelSi(frames[i].accel_lsb) - samples[i].accel_mps2).cwiseAbs().maxCoeff());
            worst_g = std::max(
                worst_g,
                (sc.gyroSi(frames[i].gyro_lsb) - samples[i].gyro_radps).cwiseAbs().maxCoeff());
            QVERIFY(std::abs(sc.temperatureDegc(frames[i].temperature_lsb) -
                             samples[i].temperature_degc) <= half_t + 1e-12);
        }
        QVERIFY(worst_a <= half_a + 1e-12);
        QVERIFY(worst_g <= half_g + 1e-12);
        // The report's figures are the ones read back, and not trivially zero.
        BELTNAV_COMPARE_NEAR(rep.max_accel_error_mps2, worst_a, 1e-12);
        BELTNAV_COMPARE_NEAR(rep.max_gyro_error_radps, worst_g, 1e-12);
        QVERIFY(worst_a > 0.1 * half_a && worst_g > 0.1 * half_g);
    }

    // A source with gaps in time: every sample must reach a reader at its own time. Numbered
    // one a sample, the sample after a gap of over ~1 s (and the next) were refused by the
    // readers' session clock as implausible for their sequence number. Oracle: the readers'
    // SessionClock::place() on the frames read back, and the source's own times.
    void gapsKeepEverySampleAtItsTime() {
        std::vector<core::ImuSample> samples;
        auto add = [&](double t0, int n, double period) {
            for (int i = 0; i < n; ++i) {
                core::ImuSample s;
                s.t_s = t0 + period * i;
                s.accel_mps2 = core::Vec3(0.0, 0.0, 9.81);
                samples.push_back(s);
            }
        };
        add(0.0, 1000, 0.01);   // 100 Hz
        add(13.0, 1000, 0.01);  // after a 3.01 s gap
        add(323.0, 5, 0.01);    // after a 5-minute gap
        add(330.0, 4, 2.0);     // a slow tail: one sample every 2 s
        QTemporaryDir dir;
        const QString path = dir.filePath("gaps.bnrec");
        QString err;
        QVERIFY2(writeImportedRecording(path, samples, {}, nullptr, &err), qPrintable(err));
        const auto frames = readBack(path);
        QCOMPARE(frames.size(), samples.size());
        SessionClock clock;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const auto t = clock.place(frames[i].sequence, frames[i].device_time_us);
            QVERIFY2(t.has_value(), qPrintable(QString("sample %1 refused").arg(i)));
            BELTNAV_COMPARE_NEAR(*t, samples[i].t_s - samples.front().t_s, 1e-6);
        }
        QCOMPARE(clock.implausible(), std::size_t(0));
        // Within a run one number a sample; a gap counts the samples it held, as a module's
        // lost samples would.
        QCOMPARE(frames[999].sequence - frames[0].sequence, std::uint32_t(999));
        QCOMPARE(frames[1000].sequence - frames[999].sequence, std::uint32_t(301));
        QCOMPARE(frames[2000].sequence - frames[1999].sequence, std::uint32_t(30001));
    }

    void clipsAtTheBeltsRangesAndFillsTemperature() {
        QTemporaryDir dir;
        const QString path = dir.filePath("hard.bnrec");
        auto samples = motion();
        samples[10].accel_mps2 = core::Vec3(200.0, -200.0, 9.81);  // ±20 g: beyond ±16 g
        samples[11].gyro_radps = core::Vec3(0.0, 0.0, 40.0);       // 2292 °/s, 32948 LSB
        for (auto& s : samples)
            s.temperature_degc = core::kNaN;
        ImuImportSettings settings;
        settings.temperature_degc = 31.5;
        ImuImportReport rep;
        QString err;
        QVERIFY2(writeImportedRecording(path, samples, settings, &rep, &err), qPrintable(err));
        QCOMPARE(rep.clipped_accel, std::size_t(2));
        QCOMPARE(rep.clipped_gyro, std::size_t(1));
        const auto frames = readBack(path);
        QCOMPARE(frames.size(), samples.size());
        QCOMPARE(frames[10].accel_lsb[0], std::int16_t(4095));
        QCOMPARE(frames[10].accel_lsb[1], std::int16_t(-4096));
        QCOMPARE(frames[11].gyro_lsb[2], std::int16_t(32767));
        const core::SensorScales sc;
        for (const auto& f : frames)
            QVERIFY(std::abs(sc.temperatureDegc(f.temperature_lsb) - 31.5) <= 0.5 / 280.0);
    }

    void badInputFailsAndLeavesNoFile_data() {
        QTest::addColumn<int>("what");
        QTest::addColumn<QString>("message");
        QTest::newRow("empty") << 0 << "no samples";
        QTest::newRow("time goes back") << 1 << "does not follow";
        QTest::newRow("not finite") << 2 << "not a finite number";
        QTest::newRow("negative time") << 3 << "negative";
        QTest::newRow("time beyond the clock") << 5 << "microsecond clock";
        QTest::newRow("unwritable") << 4 << "";
    }
    void badInputFailsAndLeavesNoFile() {
        QFETCH(int, what);
        QFETCH(QString, message);
        QTemporaryDir dir;
        QString path = dir.filePath("bad.bnrec");
        auto samples = motion();
        switch (what) {
            case 0:
                samples.clear();
                break;
            case 1:
                samples[50].t_s = samples[49].t_s;
                break;
            case 2:
                samples[7].gyro_radps.y() = std::numeric_limits<double>::quiet_NaN();
                break;
            case 3:
                samples.front().t_s = -0.01;
                break;
            case 5:
                samples.back().t_s = 2e12;
                break;
            default:
                path = dir.filePath("no/such/folder/bad.bnrec");
        }
        QString err;
        QVERIFY(!writeImportedRecording(path, samples, {}, nullptr, &err));
        QVERIFY(!err.isEmpty());
        QVERIFY2(err.contains(message), qPrintable(err));
        QVERIFY(!QFileInfo::exists(path));
    }

    // A disk that fills during the import (a 64 KiB file-size limit stands in for it): the
    // error names the recording and what most likely happened, not Qt's "Unknown error" for a
    // short write or a bare "write error" for a failed last flush, and no file is left.
    void aFullDiskIsSaidToBeOne() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("long.bnrec"));
        std::vector<core::ImuSample> samples;
        for (int lap = 0; lap < 60; ++lap)  // 6000 samples, some 180 KB of frames
            for (core::ImuSample s : motion()) {
                s.t_s += lap;
                samples.push_back(s);
            }
        for (const int limit : {8 * 1024, 64 * 1024}) {
            QString err;
            QVERIFY(!test::underFileSizeLimit(
                limit, [&] { return writeImportedRecording(path, samples, {}, nullptr, &err); }));
            // The OS's reason ("File too large" here, "No space left on device" on a full
            // disk) or, for a short write that sets none, "is the disk full?".
            QVERIFY2(err.startsWith(QStringLiteral("write to %1 failed: ").arg(path)) &&
                         !err.contains(QStringLiteral("Unknown error")),
                     qPrintable(err));
            QVERIFY(!QFileInfo::exists(path));
        }
    }

    // A long CSV import tells its progress and can be cancelled: the fractions rise from 0 to
    // 1 (reading the CSV, then writing the recording), the result is the same file as without
    // a callback, and a cancel in either part fails with "cancelled" and leaves no file.
    void reportsProgressAndCancels() {
        QTemporaryDir dir;
        const QString csv = dir.filePath("walk.csv");
        constexpr int kRows = 40000;  // 400 s at 100 Hz: several progress calls per part
        QVERIFY(test::writeLongImuCsv(csv, kRows));
        const QString plain = dir.filePath("plain.bnrec");
        QString err;
        QVERIFY2(importCsvAsRecording(csv, plain, {}, nullptr, &err), qPrintable(err));

        std::vector<double> seen;
        const QString with = dir.filePath("with.bnrec");
        QVERIFY2(importCsvAsRecording(csv, with, {}, nullptr, &err, nullptr,
                                      [&seen](double f) {
                                          seen.push_back(f);
                                          return true;
                                      }),
                 qPrintable(err));
        QVERIFY(seen.size() >= 2 * (kRows / 8192));
        QCOMPARE(seen.front(), 0.0);
        QCOMPARE(seen.back(), 1.0);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));
        // Calls in both parts (reading is the first 80 %).
        const auto reading_done =
            std::find_if(seen.begin(), seen.end(), [](double f) { return f >= 0.8; });
        QVERIFY(reading_done - seen.begin() >= kRows / 8192);
        QVERIFY(seen.end() - reading_done >= kRows / 8192);
        const auto a = readBack(plain);
        const auto b = readBack(with);
        QCOMPARE(b.size(), std::size_t{kRows});
        QCOMPARE(a.size(), b.size());
        for (std::size_t i = 0; i < a.size(); i += 997)
            QVERIFY(std::equal(a[i].accel_lsb, a[i].accel_lsb + 3, b[i].accel_lsb) &&
                    std::equal(a[i].gyro_lsb, a[i].gyro_lsb + 3, b[i].gyro_lsb) &&
                    a[i].device_time_us == b[i].device_time_us);

        for (const double at : {0.3, 0.9}) {
            const QString out = dir.filePath(QStringLiteral("cancel-%1.bnrec").arg(at));
            int calls_after = 0;
            const bool ok =
                importCsvAsRecording(csv, out, {}, nullptr, &err, nullptr, [&](double f) {
                    if (f >= at)
                        ++calls_after;
                    return f < at;
                });
            QVERIFY(!ok);
            QVERIFY2(err.endsWith(QStringLiteral("cancelled")), qPrintable(err));
            QVERIFY2(err.contains(csv), qPrintable(err));
            QCOMPARE(calls_after, 1);  // it stopped at the first refusal
            QVERIFY(!QFileInfo::exists(out));
        }

        // A cancelled import into a FIFO (or /dev/null) leaves it where it was: it is written
        // into, and was deleted like a file of our own.
        const QString fifo = dir.filePath(QStringLiteral("pipe"));
        QVERIFY(::mkfifo(QFile::encodeName(fifo).constData(), 0600) == 0);
        const int reader = ::open(QFile::encodeName(fifo).constData(), O_RDONLY | O_NONBLOCK);
        QVERIFY(reader >= 0);
        const std::vector<core::ImuSample> samples = motion();
        QVERIFY(!writeImportedRecording(fifo, samples, {}, nullptr, &err,
                                        [](double) { return false; }));
        ::close(reader);
        QVERIFY2(err.endsWith(QStringLiteral("cancelled")), qPrintable(err));
        QVERIFY(QFileInfo(fifo).exists());
        QVERIFY(!QFileInfo(fifo).isFile());
    }
};

QTEST_GUILESS_MAIN(TestRecordingImport)
#include "test_recording_import.moc"
