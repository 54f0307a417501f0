// ReplayTransport: frame times come from the Sample frames' device clock; other frames take
// the time of the sample before them. The replay clock advances by wall time x speed. The
// file is read frame by frame, one frame ahead of what was sent.
#include "beltnav/device/replay_transport.h"

#include <QFileInfo>
#include <QMetaObject>
#include <algorithm>
#include <cmath>

namespace beltnav::device {

ReplayTransport::ReplayTransport(const ReplaySettings& settings, QObject* parent)
    : Transport(parent), settings_(settings) {
    timer_.setSingleShot(true);
    connect(&timer_, &QTimer::timeout, this, &ReplayTransport::tick);
}

QString ReplayTransport::description() const {
    return QFileInfo(settings_.path).fileName();
}

double ReplayTransport::Clock::timeOf(const RecordedFrame& f, std::uint64_t max_gap_us) {
    if (f.type == static_cast<std::uint8_t>(FrameType::Sample)) {
        if (auto s = parseSample(f.frame())) {
            if (have_time && s->device_time_us > last_us)
                elapsed_us += std::min(max_gap_us, s->device_time_us - last_us);
            have_time = true;
            last_us = s->device_time_us;
        }
    }
    return static_cast<double>(elapsed_us) / 1e6;
}

bool ReplayTransport::rewind(QString* error) {
    reader_ = std::make_unique<RecordingReader>();
    if (!reader_->open(settings_.path, error))
        return false;
    clock_ = Clock{};
    next_ = 0;
    has_ahead_ = false;
    ahead_t_s_ = 0.0;
    advance();
    return true;
}

void ReplayTransport::advance() {
    has_ahead_ = reader_ && reader_->next(ahead_);
    if (has_ahead_)  // at the end, ahead_t_s_ stays the last frame's time
        ahead_t_s_ = clock_.timeOf(ahead_, static_cast<std::uint64_t>(settings_.max_gap_s * 1e6));
}

ReplayTransport::~ReplayTransport() {
    stopScan();
}

void ReplayTransport::stopScan() {
    scan_cancel_ = true;
    if (scan_thread_.joinable())
        scan_thread_.join();
    scan_cancel_ = false;
}

ReplayTransport::Scan ReplayTransport::scanFile(const QString& path, std::uint64_t max_gap_us,
                                                const std::atomic<bool>* cancel) {
    // One pass for the length, the frame count and the reader's verdict on the file.
    Scan scan;
    RecordingReader reader;
    if (!reader.open(path, &scan.error))
        return scan;
    RecordedFrame f;
    Clock clock;
    while (reader.next(f)) {
        if (cancel && cancel->load(std::memory_order_relaxed))
            return scan;
        scan.duration_s = clock.timeOf(f, max_gap_us);
        ++scan.frames;
    }
    scan.diagnostics = reader.diagnostics();
    scan.summary = reader.describe();
    scan.ok = true;
    return scan;
}

void ReplayTransport::applyScan(const Scan& scan) {
    frame_count_ = scan.frames;
    duration_s_ = scan.duration_s;
    read_diag_ = scan.diagnostics;
    duration_known_ = true;
    setLastError(read_diag_.clean() ? QString() : scan.summary);
}

void ReplayTransport::open() {
    timer_.stop();
    stopScan();
    ++scan_generation_;
    setState(State::Opening);
    const auto fail = [this](const QString& error) {
        setLastError(error);
        setState(State::Failed);
        emit errorOccurred(error);
    };
    frame_count_ = 0;
    duration_s_ = 0.0;
    duration_known_ = false;
    read_diag_ = {};
    QString error;
    if (!rewind(&error))  // the header, and the first frame
        return fail(error);
    header_ = reader_->header();
    sample_rate_hz_ = std::isfinite(header_.sample_rate_hz) && header_.sample_rate_hz > 0.0
                          ? header_.sample_rate_hz
                          : measuredSampleRate_hz(settings_.path);
    has_frames_ = has_ahead_;
    if (!has_frames_)
        return fail(QStringLiteral("%1 holds no frames").arg(description()));
    const auto max_gap_us = static_cast<std::uint64_t>(settings_.max_gap_s * 1e6);
    if (QFileInfo(settings_.path).size() <= settings_.sync_scan_max_bytes) {
        const Scan scan = scanFile(settings_.path, max_gap_us, nullptr);
        if (!scan.ok)  // the file went away between the two opens
            return fail(scan.error);
        applyScan(scan);
    } else {
        setLastError({});
        // The worker reads its own handle of the file; its result comes back as an event to
        // this object, dropped if the transport is gone (the destructor joins the worker).
        const std::uint64_t generation = scan_generation_;
        scan_thread_ = std::thread([this, path = settings_.path, max_gap_us, generation] {
            const Scan scan = scanFile(path, max_gap_us, &scan_cancel_);
            if (scan_cancel_)
                return;
            QMetaObject::invokeMethod(
                this,
                [this, scan, generation] {
                    // Gone, the playback reached the end first, or the result of an earlier
                    // open() still queued.
                    if (!scan.ok || duration_known_ || generation != scan_generation_)
                        return;
                    applyScan(scan);
                    emit scanned();
                    emit progress(position_s_, duration_s());
                },
                Qt::QueuedConnection);
        });
    }
    position_s_ = 0.0;
    setState(State::Open);
    schedule();
}

void ReplayTransport::close() {
    timer_.stop();
    setState(State::Closed);
}

bool ReplayTransport::write(const QByteArray&) {
    return state() == State::Open;
}

void ReplayTransport::setSpeed(double speed) {
    settings_.speed = std::max(0.0, speed);
    schedule();
}

void ReplayTransport::pause() {
    paused_ = true;
    timer_.stop();
}

void ReplayTransport::resume() {
    paused_ = false;
    schedule();
}

void ReplayTransport::seek(double t_s) {
    if (next_ > 0 && (!has_ahead_ || ahead_t_s_ >= t_s)) {
        QString error;
        if (!rewind(&error)) {
            setLastError(error);
            has_ahead_ = false;
        }
    }
    while (has_ahead_ && ahead_t_s_ < t_s) {
        ++next_;
        advance();
    }
    // Not beyond the end: the length when known, else the last frame if the cursor got there.
    position_s_ = std::max(0.0, t_s);
    if (duration_known_ || !has_ahead_)
        position_s_ = std::min(position_s_, duration_known_ ? duration_s_ : ahead_t_s_);
    emit progress(position_s_, duration_s());
    schedule();
}

void ReplayTransport::schedule() {
    if (state() != State::Open || paused_)
        return;
    wall_.start();
    timer_.start(settings_.speed > 0.0 ? settings_.tick_ms : 0);
}

void ReplayTransport::tick() {
    if (state() != State::Open || paused_)
        return;
    chunk_.resize(0);  // keeps its capacity
    const auto take = [this] {
        chunk_.append(reinterpret_cast<const char*>(ahead_.bytes.data()),
                      static_cast<qsizetype>(ahead_.bytes.size()));
        ++next_;
        advance();
    };
    if (settings_.speed <= 0.0) {
        for (int n = std::max(1, settings_.frames_per_chunk_fast); n > 0 && has_ahead_; --n)
            take();
        position_s_ = ahead_t_s_;
    } else {
        position_s_ += static_cast<double>(wall_.restart()) * 1e-3 * settings_.speed;
        while (has_ahead_ && ahead_t_s_ <= position_s_)
            take();
        if (!has_ahead_)
            position_s_ = std::min(position_s_, ahead_t_s_);
    }
    if (!has_ahead_ && !duration_known_) {
        // Played to the end before the background scan: the end is the length.
        stopScan();
        duration_s_ = ahead_t_s_;
        frame_count_ = next_;
        duration_known_ = true;
        emit scanned();
    }
    if (!chunk_.isEmpty())
        emit bytesReceived(chunk_);
    emit progress(position_s_, duration_s());
    if (!has_ahead_) {
        emit finished();
        close();
        return;
    }
    timer_.start(settings_.speed > 0.0 ? settings_.tick_ms : 0);
}

}  // namespace beltnav::device
