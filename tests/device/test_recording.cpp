// Recording format tests: header round trip, every kind of damaged header rejected clearly
// (also a CRC-valid one with bad content, built from the documented layout), body corruption
// skipped without losing good frames, and a writer killed with SIGKILL read back up to its last
// complete frame.
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <QTimeZone>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <utility>

#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/recording.h"
#include "recording_sample_pattern.h"
#include "test_support.h"

using namespace beltnav::device;
using beltnav::test::recordingSampleAt;

namespace {

RecordingHeader exampleHeader() {
    RecordingHeader h;
    h.software = QStringLiteral("beltnav test");
    h.start_time_utc = QDateTime(QDate(2024, 5, 1), QTime(10, 22, 3, 120), QTimeZone::utc());
    h.sample_rate_hz = 100.0;
    DeviceInfo d;
    d.serial_number = 4711;
    d.firmware_major = 1;
    d.firmware_minor = 2;
    d.firmware_patch = 3;
    d.sample_rate_hz = 100;
    d.calibration_bytes = 321;
    h.device = d;
    h.calibration[QStringLiteral("accel_bias_mps2")] = QJsonArray{0.01, -0.02, 0.03};
    h.notes = QStringLiteral("corridor walk, belt at L5 — ünïcode");
    return h;
}

QByteArray fileBytes(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return f.readAll();
}

/// A recording of `count` sample frames, recordingSampleAt(0..count-1), under exampleHeader().
bool writeSamples(const QString& path, std::uint32_t count) {
    RecordingWriter w;
    if (!w.open(path, exampleHeader()))
        return false;
    for (std::uint32_t k = 0; k < count; ++k)
        if (!w.appendMessage(recordingSampleAt(k)))
            return false;
    return true;
}

void writeBytes(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(bytes);
}

/// A recording's bytes that read as a failing disk does: fine up to `fail_at`, then every read
/// fails with EIO's message.
class FailingDevice : public QIODevice {
  public:
    FailingDevice(QByteArray bytes, qint64 fail_at) : bytes_(std::move(bytes)), fail_at_(fail_at) {}

  protected:
    qint64 readData(char* data, qint64 max) override {
        if (at_ >= fail_at_) {
            setErrorString(QStringLiteral("Input/output error"));
            return -1;
        }
        const qint64 n = std::min({max, fail_at_ - at_, bytes_.size() - at_});  // 0: the end
        std::memcpy(data, bytes_.constData() + at_, static_cast<std::size_t>(n));
        at_ += n;
        return n;
    }
    qint64 writeData(const char*, qint64) override { return -1; }

  private:
    QByteArray bytes_;
    qint64 fail_at_ = 0;
    qint64 at_ = 0;
};

/// A recording header built from the layout in docs/recording-format.md around `json` as given
/// (the encoder only writes headers it made), its CRC valid; `length` overrides header_length.
QByteArray headerAround(const QByteArray& json, std::uint16_t flags = 0,
                        std::optional<std::uint32_t> length = std::nullopt) {
    QByteArray out("BNREC\r\n\x1a", 8);
    const std::uint32_t h = length.value_or(static_cast<std::uint32_t>(json.size()));
    const unsigned char fields[8] = {1,
                                     0,
                                     static_cast<unsigned char>(flags & 0xff),
                                     static_cast<unsigned char>(flags >> 8),
                                     static_cast<unsigned char>(h & 0xff),
                                     static_cast<unsigned char>((h >> 8) & 0xff),
                                     static_cast<unsigned char>((h >> 16) & 0xff),
                                     static_cast<unsigned char>(h >> 24)};
    out.append(reinterpret_cast<const char*>(fields), 8);
    out.append(json);
    const auto* crc_from = reinterpret_cast<const std::uint8_t*>(out.constData()) + 8;
    const std::uint16_t crc = crc16CcittFalse(crc_from, static_cast<std::size_t>(out.size()) - 8);
    out.append(static_cast<char>(crc & 0xff));
    out.append(static_cast<char>(crc >> 8));
    return out;
}

}  // namespace

class TestRecording : public QObject {
    Q_OBJECT
  private slots:
    void roundTrip() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("a.bnrec"));
        RecordingWriter w;
        QString error;
        QVERIFY2(w.open(path, exampleHeader(), &error), qPrintable(error));
        QVERIFY(w.appendMessage(exampleHeader().device.value()));
        for (std::uint32_t k = 0; k < 500; ++k)
            QVERIFY(w.appendMessage(recordingSampleAt(k)));
        QVERIFY(w.appendMessage(Ack{0x10, AckStatus::Ok}));
        // Something that is not one good frame is refused.
        std::vector<std::uint8_t> bad = FrameEncoder().frame(recordingSampleAt(9));
        bad[10] ^= 0x40;
        QVERIFY(!w.appendFrame(bad));
        QVERIFY(!w.appendFrame(std::span<const std::uint8_t>(bad).first(20)));
        QCOMPARE(w.diagnostics().rejected_frames, 2u);
        QCOMPARE(w.diagnostics().frames_written, 502u);
        w.close();

        RecordingReader r;
        QVERIFY2(r.open(path, &error), qPrintable(error));
        const RecordingHeader h = r.header();
        const RecordingHeader e = exampleHeader();
        QCOMPARE(h.software, e.software);
        QCOMPARE(h.start_time_utc, e.start_time_utc);
        QCOMPARE(h.sample_rate_hz, e.sample_rate_hz);
        QVERIFY(h.device.has_value());
        QVERIFY(*h.device == *e.device);
        QCOMPARE(h.calibration, e.calibration);
        QCOMPARE(h.notes, e.notes);
        const std::vector<RecordedFrame> frames = r.readAll();
        QCOMPARE(frames.size(), std::size_t{502});
        QCOMPARE(frames.front().type, std::uint8_t(FrameType::DeviceInfo));
        QCOMPARE(frames.back().type, std::uint8_t(FrameType::Ack));
        const std::vector<SampleFrame> samples = sampleFrames(frames);
        QCOMPARE(samples.size(), std::size_t{500});
        for (std::uint32_t k = 0; k < 500; ++k)
            QVERIFY(samples[k] == recordingSampleAt(k));
        QVERIFY(r.diagnostics().clean());
        QCOMPARE(r.diagnostics().sample_frames, 500u);
    }

    void damagedHeadersAreRejectedClearly() {
        QTemporaryDir dir;
        const QString good = dir.filePath(QStringLiteral("good.bnrec"));
        QVERIFY(writeSamples(good, 3));
        const QByteArray bytes = fileBytes(good);
        const qsizetype header_size = encodeRecordingHeader(exampleHeader()).size();
        const QString bad = dir.filePath(QStringLiteral("bad.bnrec"));
        RecordingReader r;
        QString error;
        // Every cut inside the header is a truncated header, never a recording with 0 frames.
        for (qsizetype cut = 0; cut < header_size; ++cut) {
            writeBytes(bad, bytes.left(cut));
            QVERIFY2(!r.open(bad, &error), qPrintable(QString::number(cut)));
            if (cut > 0)
                QVERIFY2(error.contains(QStringLiteral("truncated header")), qPrintable(error));
        }
        // Cut exactly after the header: a valid recording with no frames.
        writeBytes(bad, bytes.left(header_size));
        QVERIFY2(r.open(bad, &error), qPrintable(error));
        QCOMPARE(r.readAll().size(), std::size_t{0});

        QByteArray flipped = bytes;
        flipped[30] = static_cast<char>(flipped[30] ^ 0x04);  // inside the JSON
        writeBytes(bad, flipped);
        QVERIFY(!r.open(bad, &error));
        QVERIFY2(error.contains(QStringLiteral("corrupt header (CRC mismatch)")),
                 qPrintable(error));

        QByteArray magic = bytes;
        magic[0] = 'X';
        writeBytes(bad, magic);
        QVERIFY(!r.open(bad, &error));
        QVERIFY2(error.contains(QStringLiteral("bad magic")), qPrintable(error));

        QByteArray version = bytes;
        version[8] = 2;
        writeBytes(bad, version);
        QVERIFY(!r.open(bad, &error));
        QVERIFY2(error.contains(QStringLiteral("unsupported format version 2")), qPrintable(error));

        writeBytes(bad, QByteArray("t_s,acc_x_mps2\n0,1\n"));
        QVERIFY(!r.open(bad, &error));
        QVERIFY2(error.contains(QStringLiteral("not a beltnav recording")), qPrintable(error));

        QVERIFY(!r.open(dir.filePath(QStringLiteral("missing.bnrec")), &error));
        QVERIFY(!error.isEmpty());
    }

    // The writer refuses a header its reader would refuse (JSON over the reader's 1 MiB bound)
    // before touching the file; one just under the bound is written and read back.
    void aHeaderTooLargeToReadIsNotWritten() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("notes.bnrec"));
        QVERIFY(writeSamples(path, 3));
        const QByteArray before = fileBytes(path);
        RecordingHeader header = exampleHeader();
        const qsizetype base = encodeRecordingHeader(header).size() -
                               static_cast<qsizetype>(kRecordingPreludeBytes) - 2;
        const auto fits = static_cast<qsizetype>(kRecordingMaxHeaderJsonBytes) - base;
        header.notes += QString(fits, QLatin1Char('n'));
        header.notes += QLatin1Char('!');  // one byte over
        RecordingWriter writer;
        QString error;
        QVERIFY(!writer.open(path, header, &error));
        QVERIFY2(error.contains(QStringLiteral("more than a reader accepts")), qPrintable(error));
        QCOMPARE(fileBytes(path), before);

        header.notes.chop(1);  // exactly at the bound
        const QString at_bound = dir.filePath(QStringLiteral("bound.bnrec"));
        QVERIFY2(writer.open(at_bound, header, &error), qPrintable(error));
        writer.close();
        RecordingReader reader;
        QVERIFY2(reader.open(at_bound, &error), qPrintable(error));
        QCOMPARE(reader.header().notes, header.notes);
    }

    // A header whose CRC holds but whose content does not (another program's writer, a later
    // version, a hand edit) is refused with the field at fault named; the same reader then
    // opens a good recording as if nothing had happened.
    void aHeaderWithBadContentIsRejectedClearly_data() {
        QTest::addColumn<QByteArray>("json");
        QTest::addColumn<int>("flags");
        QTest::addColumn<qint64>("length");  // header_length, -1: the JSON's own
        QTest::addColumn<QString>("error");
        const auto row = [](const char* name, const char* json, const char* error, int flags = 0,
                            qint64 length = -1) {
            QTest::newRow(name) << QByteArray(json) << flags << length << QString::fromUtf8(error);
        };
        row("not JSON", "{\"software\": ", "header JSON: ");
        row("an array", "[1, 2, 3]", "header JSON: not an object");
        row("software", "{\"software\": 7}", "header: software is not a string");
        row("start time", "{\"start_time_utc\": \"last Tuesday\"}",
            "header: start_time_utc is not an ISO 8601 time");
        row("rate", "{\"sample_rate_hz\": \"100\"}", "header: sample_rate_hz is not a number");
        row("device", "{\"device\": [1]}", "header: device is not an object");
        row("serial negative", "{\"device\": {\"serial_number\": -1}}",
            "header: device.serial_number is not a valid number");
        row("rate fractional", "{\"device\": {\"sample_rate_hz\": 99.5}}",
            "header: device.sample_rate_hz is not a valid number");
        row("range too big", "{\"device\": {\"accel_range_g\": 300}}",
            "header: device.accel_range_g is not a valid number");
        row("calibration", "{\"calibration\": \"none\"}", "header: calibration is not an object");
        row("flags", "{}", "unsupported header flags 0x0001", 1);
        row("length 1", "{", "corrupt header (JSON length 1)", 0, 1);
        row("length 2 GiB", "{}", "corrupt header (JSON length 2147483648)", 0, qint64{0x80000000});
    }
    void aHeaderWithBadContentIsRejectedClearly() {
        QFETCH(QByteArray, json);
        QFETCH(int, flags);
        QFETCH(qint64, length);
        QFETCH(QString, error);
        QTemporaryDir dir;
        const QString good = dir.filePath(QStringLiteral("good.bnrec"));
        QVERIFY(writeSamples(good, 3));
        const QByteArray frames =
            fileBytes(good).mid(encodeRecordingHeader(exampleHeader()).size());
        const QString bad = dir.filePath(QStringLiteral("bad.bnrec"));
        writeBytes(bad,
                   headerAround(json, static_cast<std::uint16_t>(flags),
                                length < 0 ? std::nullopt
                                           : std::optional(static_cast<std::uint32_t>(length))) +
                       frames);
        RecordingReader r;
        QString why;
        QVERIFY(!r.open(bad, &why));
        QVERIFY2(why.contains(error), qPrintable(why));
        QVERIFY(r.readAll().empty());  // nothing half-trusted
        QVERIFY2(r.open(good, &why), qPrintable(why));
        QCOMPARE(sampleFrames(r.readAll()).size(), std::size_t{3});
        QCOMPARE(r.header().notes, exampleHeader().notes);
    }

    void corruptBodyKeepsTheGoodFrames() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("c.bnrec"));
        QVERIFY(writeSamples(path, 200));
        QByteArray bytes = fileBytes(path);
        const qsizetype body = encodeRecordingHeader(exampleHeader()).size();
        const auto frame = static_cast<qsizetype>(kSampleFrameBytes);
        // Damage frames 10 and 150 (one payload byte each) and cut frame 199 in half.
        bytes[body + 10 * frame + 14] = static_cast<char>(bytes[body + 10 * frame + 14] ^ 0x01);
        bytes[body + 150 * frame + 20] = static_cast<char>(bytes[body + 150 * frame + 20] ^ 0x01);
        bytes.chop(frame / 2);
        writeBytes(path, bytes);

        RecordingReader r;
        QString error;
        QVERIFY2(r.open(path, &error), qPrintable(error));
        const std::vector<SampleFrame> samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{197});  // 0..198 complete, two damaged
        std::size_t i = 0;
        for (std::uint32_t k = 0; k < 199; ++k) {
            if (k == 10 || k == 150)
                continue;
            QVERIFY(samples[i++] == recordingSampleAt(k));
        }
        QCOMPARE(r.diagnostics().crc_errors, 2u);
        QCOMPARE(r.diagnostics().corrupt_bytes, 2 * kSampleFrameBytes);
        QCOMPARE(r.diagnostics().truncated_tail_bytes, kSampleFrameBytes - kSampleFrameBytes / 2);
        QVERIFY(r.describe().contains(QStringLiteral("truncated tail")));
    }

    // A read error part way (EIO) is not the end of the recording: the frames before it are
    // read, and the diagnostics and the summary say that the rest was not. It used to read
    // as a clean, shorter file.
    void readErrorIsNotTheEnd() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("e.bnrec"));
        QVERIFY(writeSamples(path, 200));
        const QByteArray bytes = fileBytes(path);
        const qint64 body = encodeRecordingHeader(exampleHeader()).size();
        const auto frame = static_cast<qint64>(kSampleFrameBytes);
        const qint64 fail_at = body + 120 * frame + frame / 2;  // mid-frame 120
        RecordingReader r;
        QString error;
        QVERIFY2(r.open(std::make_unique<FailingDevice>(bytes, fail_at), path, &error),
                 qPrintable(error));
        const std::vector<SampleFrame> samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{120});
        for (std::uint32_t k = 0; k < 120; ++k)
            QVERIFY(samples[k] == recordingSampleAt(k));
        QCOMPARE(r.diagnostics().read_error, QStringLiteral("Input/output error"));
        QCOMPARE(r.diagnostics().body_bytes, static_cast<std::uint64_t>(fail_at - body));
        QVERIFY(!r.diagnostics().clean());
        QVERIFY2(r.describe().contains(QStringLiteral("read error after %1 bytes of frames "
                                                      "(Input/output error): the rest was not read")
                                           .arg(fail_at - body)),
                 qPrintable(r.describe()));
        // The whole file through the same path reads clean.
        QVERIFY(r.open(std::make_unique<FailingDevice>(bytes, bytes.size() + 1), path, &error));
        QCOMPARE(sampleFrames(r.readAll()).size(), std::size_t{200});
        QVERIFY(r.diagnostics().clean());
        QVERIFY(r.diagnostics().read_error.isEmpty());
    }

    // A damaged length near the end claims more bytes than the file has left: the frames
    // after it are still read, and the file is not reported as cut mid-frame.
    void damagedLengthNearTheEndKeepsTheFramesAfterIt() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("l.bnrec"));
        QVERIFY(writeSamples(path, 200));
        QByteArray bytes = fileBytes(path);
        const qsizetype body = encodeRecordingHeader(exampleHeader()).size();
        const auto frame = static_cast<qsizetype>(kSampleFrameBytes);
        bytes[body + 195 * frame + 4] = static_cast<char>(240);  // length 240: past the end
        QVERIFY(4 * frame < 240);
        writeBytes(path, bytes);

        RecordingReader r;
        QString error;
        QVERIFY2(r.open(path, &error), qPrintable(error));
        const std::vector<SampleFrame> samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{199});
        std::size_t i = 0;
        for (std::uint32_t k = 0; k < 200; ++k) {
            if (k != 195)
                QVERIFY(samples[i++] == recordingSampleAt(k));
        }
        QCOMPARE(r.diagnostics().corrupt_bytes, kSampleFrameBytes);
        QCOMPARE(r.diagnostics().truncated_tail_bytes, 0u);
        QVERIFY(!r.describe().contains(QStringLiteral("truncated tail")));
    }

    // The buffered writer (write_through = false, for files made offline) writes the same
    // bytes as the default one, and a write the OS refuses is still reported although the
    // bytes were only buffered: on /dev/full (ENOSPC) the header's flush at open() fails,
    // counted, with the device's name. Appends reach the OS through the same flush, at each
    // sync point and at close().
    void bufferedWriterSameBytesAndReportsFailedWrites() {
        QTemporaryDir dir;
        auto writeWith = [&](bool write_through, const QString& path) {
            RecordingWriterSettings ws;
            ws.sync_to_disk = false;
            ws.write_through = write_through;
            RecordingWriter w(ws);
            QString error;
            if (!w.open(path, exampleHeader(), &error))
                return false;
            for (std::uint32_t k = 0; k < 5000; ++k)
                if (!w.appendMessage(recordingSampleAt(k)))
                    return false;
            w.close();
            return w.diagnostics().write_errors == 0 && w.diagnostics().frames_written == 5000;
        };
        const QString a = dir.filePath(QStringLiteral("through.bnrec"));
        const QString b = dir.filePath(QStringLiteral("buffered.bnrec"));
        QVERIFY(writeWith(true, a));
        QVERIFY(writeWith(false, b));
        QCOMPARE(fileBytes(b), fileBytes(a));
        QVERIFY(fileBytes(a).size() > 5000 * 30);

        if (!QFileInfo::exists(QStringLiteral("/dev/full")))
            QSKIP("no /dev/full here");
        RecordingWriterSettings ws;
        ws.sync_to_disk = false;
        ws.write_through = false;
        RecordingWriter w(ws);
        QString error;
        // The header is flushed at open(): refused at once.
        QVERIFY(!w.open(QStringLiteral("/dev/full"), exampleHeader(), &error));
        QVERIFY2(error.contains(QStringLiteral("/dev/full")), qPrintable(error));
        QCOMPARE(w.diagnostics().write_errors, 1u);
    }

    // A recording removed (rm, a cleaner) or replaced (mv over it) while it is written: the
    // writes went on into a file no one could reach, and the walk's recording was lost without
    // a word. The next sync point now fails, counted, saying what happened; a header that
    // cannot be written (a full disk) leaves no empty recording behind.
    void aRecordingThatLeavesItsPathFails() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("walk.bnrec"));
        for (const bool replace : {false, true}) {
            RecordingWriter w;
            QString error;
            QVERIFY2(w.open(path, exampleHeader(), &error), qPrintable(error));
            QVERIFY(w.appendMessage(recordingSampleAt(0)) && w.flush());
            if (replace) {
                const QString other = dir.filePath(QStringLiteral("other"));
                QFile f(other);
                QVERIFY(f.open(QIODevice::WriteOnly) && f.write("not a recording") > 0);
                f.close();
                QVERIFY(std::rename(QFile::encodeName(other).constData(),
                                    QFile::encodeName(path).constData()) == 0);
            } else {
                QVERIFY(QFile::remove(path));
            }
            QVERIFY(!w.flush());
            QVERIFY(!w.flush());  // said once
            QCOMPARE(w.diagnostics().write_errors, 1u);
            QVERIFY2(
                w.lastError().startsWith(path + QStringLiteral(": ")) &&
                    w.lastError().contains(replace ? QStringLiteral("another file took its name")
                                                   : QStringLiteral("it was removed")),
                qPrintable(w.lastError()));
            w.close();
            QFile::remove(path);
        }
        {
            // Only moved (its folder renamed): it still has a name, and is written on whole.
            QDir(dir.path()).mkdir(QStringLiteral("walks"));
            const QString in_folder = dir.filePath(QStringLiteral("walks/walk.bnrec"));
            RecordingWriter w;
            QString error;
            QVERIFY2(w.open(in_folder, exampleHeader(), &error), qPrintable(error));
            QVERIFY(w.appendMessage(recordingSampleAt(0)) && w.flush());
            QVERIFY(QDir(dir.path()).rename(QStringLiteral("walks"), QStringLiteral("moved")));
            QVERIFY2(w.appendMessage(recordingSampleAt(1)) && w.flush(), qPrintable(w.lastError()));
            w.close();
            QCOMPARE(w.diagnostics().write_errors, 0u);
            QCOMPARE(w.diagnostics().frames_written, 2u);
        }
        RecordingWriter w;
        QString error;
        QVERIFY(!beltnav::test::underFileSizeLimit(
            16, [&] { return w.open(path, exampleHeader(), &error); }));
        QVERIFY2(error.contains(path), qPrintable(error));
        QVERIFY(!QFileInfo::exists(path));
    }

    void writerKilledWhileWriting() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("killed.bnrec"));
        QProcess child;
        child.start(QStringLiteral(BELTNAV_RECORDING_WRITER_CHILD), {path, QStringLiteral("free")});
        QVERIFY(child.waitForStarted());
        // Let it write a few thousand frames, then kill it wherever it is.
        long reported = 0;
        QByteArray pending;
        while (reported < 3000 && child.waitForReadyRead(5000)) {
            pending += child.readAllStandardOutput();
            const qsizetype nl = pending.lastIndexOf('\n');
            if (nl < 0)
                continue;
            const QList<QByteArray> lines = pending.left(nl).split('\n');
            reported = lines.back().toLong();
            pending.remove(0, nl + 1);
        }
        child.kill();  // SIGKILL
        QVERIFY(child.waitForFinished(5000));
        QCOMPARE(child.exitStatus(), QProcess::CrashExit);
        // The last numbers on the pipe may not have been read yet.
        pending += child.readAllStandardOutput();
        for (const QByteArray& line : pending.split('\n'))
            if (!line.isEmpty())
                reported = line.toLong();
        QVERIFY(reported >= 3000);

        RecordingReader r;
        QString error;
        QVERIFY2(r.open(path, &error), qPrintable(error));
        const std::vector<SampleFrame> samples = sampleFrames(r.readAll());
        // Every reported frame is there; at most one more was written before its report.
        QVERIFY2(
            static_cast<long>(samples.size()) >= reported &&
                static_cast<long>(samples.size()) <= reported + 1,
            qPrintable(
                QStringLiteral("%1 frames read, %2 reported").arg(samples.size()).arg(reported)));
        for (std::uint32_t k = 0; k < samples.size(); ++k)
            QVERIFY(samples[k] == recordingSampleAt(k));
        QCOMPARE(r.diagnostics().corrupt_bytes, 0u);
        qInfo("killed after %ld reported frames; read back %zu (%s)", reported, samples.size(),
              qPrintable(r.describe()));
    }

    void writerKilledMidFrame() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("partial.bnrec"));
        QProcess child;
        child.start(QStringLiteral(BELTNAV_RECORDING_WRITER_CHILD),
                    {path, QStringLiteral("partial"), QStringLiteral("1234")});
        QVERIFY(child.waitForStarted());
        QByteArray out;
        while (!out.contains("partial") && child.waitForReadyRead(5000))
            out += child.readAllStandardOutput();
        QVERIFY(out.contains("partial"));
        child.kill();
        QVERIFY(child.waitForFinished(5000));

        RecordingReader r;
        QString error;
        QVERIFY2(r.open(path, &error), qPrintable(error));
        const std::vector<SampleFrame> samples = sampleFrames(r.readAll());
        QCOMPARE(samples.size(), std::size_t{1234});
        for (std::uint32_t k = 0; k < samples.size(); ++k)
            QVERIFY(samples[k] == recordingSampleAt(k));
        QVERIFY(r.diagnostics().truncated());
        QCOMPARE(r.diagnostics().truncated_tail_bytes, kSampleFrameBytes / 2);
        QCOMPARE(r.diagnostics().corrupt_bytes, 0u);
    }
};

QTEST_GUILESS_MAIN(TestRecording)
#include "test_recording.moc"
