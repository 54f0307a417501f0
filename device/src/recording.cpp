// Recording writer and reader (docs/recording-format.md). The body is parsed with the
// protocol's own FrameDecoder, so a damaged file is resynchronised exactly like a noisy link.
#include "beltnav/device/recording.h"

#include <sys/stat.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonValue>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "beltnav/device/frame_encoder.h"

namespace beltnav::device {

namespace {

constexpr qint64 kReadChunkBytes = 64 * 1024;

QJsonObject deviceToJson(const DeviceInfo& d) {
    QJsonObject o;
    o[QStringLiteral("serial_number")] = static_cast<qint64>(d.serial_number);
    o[QStringLiteral("firmware")] = QStringLiteral("%1.%2.%3")
                                        .arg(d.firmware_major)
                                        .arg(d.firmware_minor)
                                        .arg(d.firmware_patch);
    o[QStringLiteral("protocol_version")] = d.protocol_version;
    o[QStringLiteral("accel_range_g")] = d.accel_range_g;
    o[QStringLiteral("flags")] = d.flags;
    o[QStringLiteral("gyro_range_dps")] = d.gyro_range_dps;
    o[QStringLiteral("sample_rate_hz")] = d.sample_rate_hz;
    o[QStringLiteral("calibration_bytes")] = d.calibration_bytes;
    return o;
}

template <typename T>
bool readUnsigned(const QJsonObject& o, const char* key, T& out, QString* error) {
    const QJsonValue v = o.value(QLatin1String(key));
    if (v.isUndefined())
        return true;
    const double x = v.toDouble(-1.0);
    if (!v.isDouble() || x < 0.0 || x > static_cast<double>(std::numeric_limits<T>::max()) ||
        x != static_cast<double>(static_cast<T>(x))) {
        if (error)
            *error = QStringLiteral("header: device.%1 is not a valid number").arg(key);
        return false;
    }
    out = static_cast<T>(x);
    return true;
}

bool deviceFromJson(const QJsonObject& o, DeviceInfo& d, QString* error) {
    const QStringList fw = o.value(QStringLiteral("firmware")).toString().split(u'.');
    if (fw.size() == 3) {
        d.firmware_major = static_cast<std::uint8_t>(fw[0].toUInt());
        d.firmware_minor = static_cast<std::uint8_t>(fw[1].toUInt());
        d.firmware_patch = static_cast<std::uint8_t>(fw[2].toUInt());
    }
    return readUnsigned(o, "serial_number", d.serial_number, error) &&
           readUnsigned(o, "protocol_version", d.protocol_version, error) &&
           readUnsigned(o, "accel_range_g", d.accel_range_g, error) &&
           readUnsigned(o, "flags", d.flags, error) &&
           readUnsigned(o, "gyro_range_dps", d.gyro_range_dps, error) &&
           readUnsigned(o, "sample_rate_hz", d.sample_rate_hz, error) &&
           readUnsigned(o, "calibration_bytes", d.calibration_bytes, error);
}

// A complete frame: sync, a length that matches the size, and a matching CRC.
bool isGoodFrame(std::span<const std::uint8_t> f) {
    if (f.size() < kHeaderBytes + kCrcBytes || f[0] != kSync0 || f[1] != kSync1)
        return false;
    const std::size_t length = wire::getU16(f.data() + 4);
    if (length > kMaxPayloadBytes || f.size() != kHeaderBytes + length + kCrcBytes)
        return false;
    return crc16CcittFalse(f.data() + 2, 4 + length) ==
           wire::getU16(f.data() + kHeaderBytes + length);
}

}  // namespace

QJsonObject toJson(const RecordingHeader& h) {
    QJsonObject o;
    o[QStringLiteral("software")] = h.software;
    o[QStringLiteral("start_time_utc")] = h.start_time_utc.toUTC().toString(Qt::ISODateWithMs);
    o[QStringLiteral("sample_rate_hz")] = h.sample_rate_hz;
    if (h.device)
        o[QStringLiteral("device")] = deviceToJson(*h.device);
    if (!h.calibration.isEmpty())
        o[QStringLiteral("calibration")] = h.calibration;
    o[QStringLiteral("notes")] = h.notes;
    return o;
}

bool fromJson(const QJsonObject& o, RecordingHeader& h, QString* error) {
    auto fail = [&](const QString& why) {
        if (error)
            *error = QStringLiteral("header: ") + why;
        return false;
    };
    RecordingHeader out;
    const QJsonValue software = o.value(QStringLiteral("software"));
    if (!software.isUndefined() && !software.isString())
        return fail(QStringLiteral("software is not a string"));
    out.software = software.toString();
    const QJsonValue start = o.value(QStringLiteral("start_time_utc"));
    if (!start.isUndefined() && !start.toString().isEmpty()) {
        out.start_time_utc = QDateTime::fromString(start.toString(), Qt::ISODateWithMs);
        if (!out.start_time_utc.isValid())
            return fail(QStringLiteral("start_time_utc is not an ISO 8601 time"));
    }
    const QJsonValue rate = o.value(QStringLiteral("sample_rate_hz"));
    if (!rate.isUndefined() && !rate.isDouble())
        return fail(QStringLiteral("sample_rate_hz is not a number"));
    out.sample_rate_hz = rate.toDouble(0.0);
    const QJsonValue device = o.value(QStringLiteral("device"));
    if (!device.isUndefined()) {
        if (!device.isObject())
            return fail(QStringLiteral("device is not an object"));
        DeviceInfo d;
        if (!deviceFromJson(device.toObject(), d, error))
            return false;
        out.device = d;
    }
    const QJsonValue calibration = o.value(QStringLiteral("calibration"));
    if (!calibration.isUndefined() && !calibration.isObject())
        return fail(QStringLiteral("calibration is not an object"));
    out.calibration = calibration.toObject();
    out.notes = o.value(QStringLiteral("notes")).toString();
    h = out;
    return true;
}

QByteArray encodeRecordingHeader(const RecordingHeader& header) {
    const QByteArray json = QJsonDocument(toJson(header)).toJson(QJsonDocument::Compact);
    QByteArray out(static_cast<qsizetype>(kRecordingPreludeBytes), '\0');
    auto* p = reinterpret_cast<std::uint8_t*>(out.data());
    std::memcpy(p, kRecordingMagic, sizeof kRecordingMagic);
    wire::putU16(p + 8, kRecordingFormatVersion);
    wire::putU16(p + 10, 0);
    wire::putU32(p + 12, static_cast<std::uint32_t>(json.size()));
    out += json;
    const auto* checked = reinterpret_cast<const std::uint8_t*>(out.constData()) + 8;
    const std::uint16_t crc = crc16CcittFalse(checked, static_cast<std::size_t>(out.size()) - 8);
    std::uint8_t crc_bytes[2];
    wire::putU16(crc_bytes, crc);
    out.append(reinterpret_cast<const char*>(crc_bytes), 2);
    return out;
}

// ---------------------------------------------------------------------------------------------

RecordingWriter::RecordingWriter(const RecordingWriterSettings& settings) : settings_(settings) {}

RecordingWriter::~RecordingWriter() {
    close();
}

bool RecordingWriter::open(const QString& path, const RecordingHeader& header, QString* error) {
    close();
    diag_ = {};
    lost_ = false;
    // A header its own reader would refuse as corrupt is refused here, before the file is
    // touched (notes of a megabyte: the reader's bound on a damaged length field).
    const QByteArray bytes = encodeRecordingHeader(header);
    if (const std::size_t json_bytes = bytes.size() - kRecordingPreludeBytes - 2;
        json_bytes > kRecordingMaxHeaderJsonBytes) {
        last_error_ = QStringLiteral(
                          "cannot write %1: the header would be %2 bytes of JSON, "
                          "more than a reader accepts (%3); shorten its notes")
                          .arg(path)
                          .arg(json_bytes)
                          .arg(kRecordingMaxHeaderJsonBytes);
        if (error)
            *error = last_error_;
        return false;
    }
    file_.setFileName(path);
    // Write-through (unbuffered): each write() goes straight to the OS, which is what makes
    // kill -9 safe. Buffered only when the settings say no one needs that.
    QIODevice::OpenMode mode = QIODevice::WriteOnly | QIODevice::Truncate;
    if (settings_.write_through)
        mode |= QIODevice::Unbuffered;
    if (!file_.open(mode)) {
        last_error_ = QStringLiteral("cannot create %1: %2").arg(path, file_.errorString());
        if (error)
            *error = last_error_;
        return false;
    }
    if (!writeAll(bytes.constData(), bytes.size()) || !flush()) {
        if (error)
            *error = last_error_;
        file_.close();
        // Not even the header went in (a full disk): no empty recording is left behind. A
        // device node or FIFO given as the path is not ours to remove.
        const QFileInfo info(path);
        if (info.isFile() && !info.isSymLink())
            QFile::remove(path);
        return false;
    }
    return true;
}

QString RecordingWriter::writeFailure() const {
    // A short write (a full disk, a file size limit) sets no errno for Qt to report: its
    // error string is then QIODevice's "Unknown error". Say what it most likely is instead.
    const bool unknown =
        file_.error() == QFileDevice::NoError ||
        file_.errorString() == QCoreApplication::translate("QIODevice", "Unknown error");
    return QStringLiteral("write to %1 failed: %2")
        .arg(file_.fileName(), unknown ? QStringLiteral("not all bytes could be written (is the "
                                                        "disk full?)")
                                       : file_.errorString());
}

bool RecordingWriter::writeAll(const char* data, qint64 n) {
    while (n > 0) {
        const qint64 w = file_.write(data, n);
        if (w <= 0) {
            ++diag_.write_errors;
            last_error_ = writeFailure();
            return false;
        }
        data += w;
        n -= w;
        diag_.bytes_written += static_cast<std::uint64_t>(w);
    }
    return true;
}

bool RecordingWriter::appendFrame(std::span<const std::uint8_t> frame) {
    if (!file_.isOpen())
        return false;
    if (!isGoodFrame(frame)) {
        ++diag_.rejected_frames;
        return false;
    }
    const std::uint64_t before = diag_.bytes_written;
    if (!writeAll(reinterpret_cast<const char*>(frame.data()), static_cast<qint64>(frame.size()))) {
        // A short write (a full disk, a size limit) left part of this frame in the file: cut
        // it off, so the file ends on a whole frame. Truncating needs no space. Buffered
        // files only reach the OS at a sync point, where this frame's bytes are not known.
        if (settings_.write_through && diag_.bytes_written > before &&
            file_.resize(static_cast<qint64>(before)))
            diag_.bytes_written = before;
        return false;
    }
    ++diag_.frames_written;
    ++frames_since_sync_;
    if (frames_since_sync_ >= settings_.sync_every_frames ||
        since_sync_.elapsed() >= settings_.sync_interval_ms)
        return flush();
    return true;
}

bool RecordingWriter::appendMessage(const Message& message) {
    std::uint8_t buffer[kMaxFrameBytes];
    const std::size_t n = FrameEncoder().encode(message, buffer);
    if (n == 0) {
        ++diag_.rejected_frames;
        return false;
    }
    return appendFrame(std::span<const std::uint8_t>(buffer, n));
}

bool RecordingWriter::stillAtItsPath() {
    // Removed (rm, a cleaner) or replaced (mv over it) while open: the writes would go on into
    // a file no one can reach, and the recording would be lost without a word. A file only
    // moved (its folder renamed) still has a name: it is written on.
    if (lost_)
        return false;  // said once
    struct stat open_file {};
    if (::fstat(file_.handle(), &open_file) != 0 || open_file.st_nlink > 0)
        return true;  // nothing known (the writes themselves will tell), or still reachable
    struct stat at_path {};
    const bool named = ::stat(QFile::encodeName(file_.fileName()).constData(), &at_path) == 0;
    const QString why = named ? QStringLiteral(
                                    "another file took its name while it was being "
                                    "recorded")
                              : QStringLiteral("it was removed while being recorded");
    lost_ = true;
    ++diag_.write_errors;
    last_error_ =
        QStringLiteral("%1: %2; nothing after that is on disk").arg(file_.fileName(), why);
    return false;
}

bool RecordingWriter::flush() {
    if (!file_.isOpen())
        return false;
    if (!stillAtItsPath())
        return false;
    frames_since_sync_ = 0;
    since_sync_.start();
    if (!settings_.write_through && !file_.flush()) {
        ++diag_.write_errors;
        last_error_ = writeFailure();
        return false;
    }
    if (!settings_.sync_to_disk)
        return true;
    ++diag_.syncs;
    // EINVAL: a file that cannot be synced (/dev/null, a FIFO) has nothing to put on a disk.
    if (::fdatasync(file_.handle()) != 0 && errno != EINVAL) {
        ++diag_.write_errors;
        last_error_ = QStringLiteral("fdatasync of %1 failed: %2")
                          .arg(file_.fileName(), QString::fromLocal8Bit(std::strerror(errno)));
        return false;
    }
    return true;
}

void RecordingWriter::close() {
    if (!file_.isOpen())
        return;
    flush();
    file_.close();
}

// ---------------------------------------------------------------------------------------------

Frame RecordedFrame::frame() const {
    Frame f;
    f.version = bytes.size() > 2 ? bytes[2] : 0;
    f.type = type;
    f.payload = payload();
    f.bytes = bytes;
    return f;
}

RecordingReader::RecordingReader()
    : decoder_([this](const Frame& f) {
          RecordedFrame r;
          r.type = f.type;
          r.bytes.assign(f.bytes.begin(), f.bytes.end());
          pending_.push_back(std::move(r));
      }) {}

bool RecordingReader::open(const QString& path, QString* error) {
    return open(std::make_unique<QFile>(path), path, error);
}

void RecordingReader::closeDevice() {
    if (device_)
        device_->close();
    device_.reset();
}

bool RecordingReader::open(std::unique_ptr<QIODevice> device, const QString& path, QString* error) {
    auto fail = [&](const QString& why) {
        last_error_ = path + QStringLiteral(": ") + why;
        if (error)
            *error = last_error_;
        closeDevice();
        return false;
    };
    closeDevice();
    decoder_.reset();
    pending_.clear();
    diag_ = {};
    at_end_ = false;
    header_ = {};
    device_ = std::move(device);
    if (!device_ || (!device_->isOpen() && !device_->open(QIODevice::ReadOnly)))
        return fail(device_ ? device_->errorString() : QStringLiteral("no device"));
    const QByteArray prelude = device_->read(static_cast<qint64>(kRecordingPreludeBytes));
    if (prelude.size() < 8 || std::memcmp(prelude.constData(), kRecordingMagic, 8) != 0) {
        if (prelude.size() < 8 && std::memcmp(prelude.constData(), kRecordingMagic,
                                              static_cast<size_t>(prelude.size())) == 0)
            return fail(QStringLiteral("truncated header (%1 bytes)").arg(prelude.size()));
        return fail(QStringLiteral("not a beltnav recording (bad magic)"));
    }
    if (prelude.size() < static_cast<qsizetype>(kRecordingPreludeBytes))
        return fail(QStringLiteral("truncated header (%1 bytes)").arg(prelude.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(prelude.constData());
    const std::uint16_t version = wire::getU16(p + 8);
    const std::uint16_t flags = wire::getU16(p + 10);
    const std::uint32_t json_length = wire::getU32(p + 12);
    if (version != kRecordingFormatVersion)
        return fail(QStringLiteral("unsupported format version %1 (this reader reads %2)")
                        .arg(version)
                        .arg(kRecordingFormatVersion));
    if (flags != 0)
        return fail(QStringLiteral("unsupported header flags 0x%1").arg(flags, 4, 16, QChar(u'0')));
    if (json_length < 2 || json_length > kRecordingMaxHeaderJsonBytes)
        return fail(QStringLiteral("corrupt header (JSON length %1)").arg(json_length));
    const QByteArray rest = device_->read(static_cast<qint64>(json_length) + 2);
    if (rest.size() < static_cast<qsizetype>(json_length) + 2)
        return fail(QStringLiteral("truncated header (%1 of %2 bytes)")
                        .arg(prelude.size() + rest.size())
                        .arg(kRecordingPreludeBytes + json_length + 2));
    std::uint16_t crc = crc16CcittFalse(p + 8, kRecordingPreludeBytes - 8);
    const auto* json = reinterpret_cast<const std::uint8_t*>(rest.constData());
    crc = crc16CcittFalse(json, json_length, crc);
    if (crc != wire::getU16(json + json_length))
        return fail(QStringLiteral("corrupt header (CRC mismatch)"));
    QJsonParseError parse_error;
    const QJsonDocument doc =
        QJsonDocument::fromJson(rest.left(static_cast<qsizetype>(json_length)), &parse_error);
    if (!doc.isObject())
        return fail(parse_error.error != QJsonParseError::NoError
                        ? QStringLiteral("header JSON: %1").arg(parse_error.errorString())
                        : QStringLiteral("header JSON: not an object"));
    QString why;
    if (!fromJson(doc.object(), header_, &why))
        return fail(why);
    return true;
}

bool RecordingReader::fill() {
    while (pending_.empty() && !at_end_) {
        if (!device_ || !device_->isOpen()) {
            at_end_ = true;
            break;
        }
        chunk_.resize(kReadChunkBytes);
        const qint64 n = device_->read(chunk_.data(), chunk_.size());
        if (n < 0) {
            // Not the end: the system refused the rest. What was read stands, and says so.
            diag_.read_error = device_->errorString();
            finish();
            break;
        }
        if (n == 0) {
            finish();
            break;
        }
        diag_.body_bytes += static_cast<std::uint64_t>(n);
        decoder_.feed(reinterpret_cast<const std::uint8_t*>(chunk_.constData()),
                      static_cast<std::size_t>(n));
    }
    return !pending_.empty();
}

void RecordingReader::finish() {
    at_end_ = true;
    decoder_.finish();  // good frames behind a damaged length are still read
    const FrameDecoderDiagnostics& d = decoder_.diagnostics();
    diag_.crc_errors = d.crc_errors;
    diag_.corrupt_bytes = d.bytes_skipped;
    diag_.dropped_frames = d.unknown_types + d.version_mismatches + d.malformed_payloads;
    diag_.truncated_tail_bytes = decoder_.bufferedBytes();
    closeDevice();
}

bool RecordingReader::next(RecordedFrame& frame) {
    if (!fill())
        return false;
    frame = std::move(pending_.front());
    pending_.pop_front();
    ++diag_.frames;
    if (frame.type == static_cast<std::uint8_t>(FrameType::Sample))
        ++diag_.sample_frames;
    return true;
}

std::vector<RecordedFrame> RecordingReader::readAll() {
    std::vector<RecordedFrame> out;
    RecordedFrame f;
    while (next(f))
        out.push_back(std::move(f));
    return out;
}

QString RecordingReader::describe() const {
    QString s = QStringLiteral("%1 frames (%2 samples)").arg(diag_.frames).arg(diag_.sample_frames);
    if (diag_.corrupt_bytes > 0)
        s += QStringLiteral(", %1 corrupt bytes (%2 CRC errors) skipped")
                 .arg(diag_.corrupt_bytes)
                 .arg(diag_.crc_errors);
    if (diag_.truncated())
        s += QStringLiteral(", truncated tail of %1 bytes (file cut mid-frame)")
                 .arg(diag_.truncated_tail_bytes);
    if (!diag_.read_error.isEmpty())
        s += QStringLiteral(", read error after %1 bytes of frames (%2): the rest was not read")
                 .arg(diag_.body_bytes)
                 .arg(diag_.read_error);
    return s;
}

std::vector<SampleFrame> sampleFrames(const std::vector<RecordedFrame>& frames) {
    std::vector<SampleFrame> out;
    out.reserve(frames.size());
    for (const RecordedFrame& r : frames) {
        if (auto s = parseSample(r.frame()))
            out.push_back(*s);
    }
    return out;
}

double measuredSampleRate_hz(const QString& path) {
    RecordingReader reader;
    if (!reader.open(path))
        return 0.0;
    RecordedFrame frame;
    std::vector<double> periods_s;
    std::optional<SampleFrame> last;
    while (periods_s.size() < 512 && reader.next(frame)) {
        if (frame.type != static_cast<std::uint8_t>(FrameType::Sample))
            continue;
        const auto s = parseSample(frame.frame());
        if (!s)
            continue;
        if (last && s->sequence > last->sequence && s->sequence - last->sequence <= 10 &&
            s->device_time_us > last->device_time_us)
            periods_s.push_back(1e-6 *
                                static_cast<double>(s->device_time_us - last->device_time_us) /
                                static_cast<double>(s->sequence - last->sequence));
        last = s;
    }
    if (periods_s.size() < 8)
        return 0.0;
    const auto mid = periods_s.begin() + static_cast<std::ptrdiff_t>(periods_s.size() / 2);
    std::nth_element(periods_s.begin(), mid, periods_s.end());
    return *mid > 0.0 ? 1.0 / *mid : 0.0;
}

}  // namespace beltnav::device
