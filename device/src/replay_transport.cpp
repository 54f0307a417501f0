// ReplayTransport: frame times come from the Sample frames' device clock; other frames take
// the time of the sample before them. The replay clock advances by wall time x speed.
#include "beltnav/device/replay_transport.h"

#include <QFileInfo>
#include <algorithm>

namespace beltnav::device {

ReplayTransport::ReplayTransport(const ReplaySettings& settings, QObject* parent)
    : Transport(parent), settings_(settings) {
    timer_.setSingleShot(true);
    connect(&timer_, &QTimer::timeout, this, &ReplayTransport::tick);
}

QString ReplayTransport::description() const {
    return QFileInfo(settings_.path).fileName();
}

void ReplayTransport::open() {
    setState(State::Opening);
    RecordingReader reader;
    QString error;
    if (!reader.open(settings_.path, &error)) {
        setLastError(error);
        setState(State::Failed);
        emit errorOccurred(error);
        return;
    }
    header_ = reader.header();
    bytes_.clear();
    offsets_.clear();
    times_.clear();
    RecordedFrame f;
    bool have_time = false;
    std::uint64_t last_us = 0;
    std::uint64_t elapsed_us = 0;  // integer, so a seek to a device time hits it exactly
    const auto max_gap_us = static_cast<std::uint64_t>(settings_.max_gap_s * 1e6);
    while (reader.next(f)) {
        if (f.type == static_cast<std::uint8_t>(FrameType::Sample)) {
            if (auto s = parseSample(f.frame())) {
                if (have_time && s->device_time_us > last_us)
                    elapsed_us += std::min(max_gap_us, s->device_time_us - last_us);
                have_time = true;
                last_us = s->device_time_us;
            }
        }
        const double t = static_cast<double>(elapsed_us) / 1e6;
        offsets_.push_back(static_cast<std::size_t>(bytes_.size()));
        bytes_.append(reinterpret_cast<const char*>(f.bytes.data()),
                      static_cast<qsizetype>(f.bytes.size()));
        times_.push_back(t);
    }
    offsets_.push_back(static_cast<std::size_t>(bytes_.size()));
    read_diag_ = reader.diagnostics();
    setLastError(read_diag_.clean() ? QString() : reader.describe());
    next_ = 0;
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
    const auto it = std::lower_bound(times_.begin(), times_.end(), t_s);
    next_ = static_cast<std::size_t>(it - times_.begin());
    position_s_ = std::clamp(t_s, 0.0, duration_s());
    emit progress(position_s_, duration_s());
    schedule();
}

void ReplayTransport::schedule() {
    if (state() != State::Open || paused_)
        return;
    wall_.start();
    timer_.start(settings_.speed > 0.0 ? settings_.tick_ms : 0);
}

void ReplayTransport::emitUpTo(std::size_t end) {
    if (end <= next_)
        return;
    const std::size_t from = offsets_[next_];
    emit bytesReceived(
        bytes_.mid(static_cast<qsizetype>(from), static_cast<qsizetype>(offsets_[end] - from)));
    next_ = end;
}

void ReplayTransport::tick() {
    if (state() != State::Open || paused_)
        return;
    std::size_t end = next_;
    if (settings_.speed <= 0.0) {
        end = std::min(times_.size(), next_ + static_cast<std::size_t>(
                                                  std::max(1, settings_.frames_per_chunk_fast)));
        position_s_ = end < times_.size() ? times_[end] : duration_s();
    } else {
        position_s_ += static_cast<double>(wall_.restart()) * 1e-3 * settings_.speed;
        while (end < times_.size() && times_[end] <= position_s_)
            ++end;
        position_s_ = std::min(position_s_, duration_s());
    }
    emitUpTo(end);
    emit progress(position_s_, duration_s());
    if (next_ >= times_.size()) {
        emit finished();
        close();
        return;
    }
    timer_.start(settings_.speed > 0.0 ? settings_.tick_ms : 0);
}

}  // namespace beltnav::device
