// A recording played back as a link: the frames come out as bytesReceived at 1x, N x or as
// fast as the event loop takes them, paced by the device timestamps, with pause and seek.
// Commands written to it are accepted and dropped (a recording cannot answer).
#pragma once

#include <QByteArray>
#include <QElapsedTimer>
#include <QString>
#include <QTimer>
#include <cstddef>
#include <vector>

#include "beltnav/device/recording.h"
#include "beltnav/device/transport.h"

namespace beltnav::device {

struct ReplaySettings {
    QString path;
    /// Playback speed: 1 = real time, N = N times faster, 0 = as fast as possible.
    double speed = 1.0;
    int tick_ms = 10;  ///< pacing timer at finite speeds
    /// At speed 0, frames handed out per event-loop turn (keeps the GUI responsive).
    int frames_per_chunk_fast = 2000;
    /// Device-clock steps longer than this (a pause of the stream) are replayed this long.
    double max_gap_s = 2.0;
};

class ReplayTransport : public Transport {
    Q_OBJECT
  public:
    explicit ReplayTransport(const ReplaySettings& settings, QObject* parent = nullptr);

    QString kind() const override { return QStringLiteral("replay"); }
    QString description() const override;
    /// Reads the whole recording and starts playing (unless paused first). A file that is not
    /// a readable recording ends in Failed with the reader's message.
    void open() override;
    void close() override;
    /// Accepts and drops host commands while open.
    bool write(const QByteArray& bytes) override;

    void setSpeed(double speed);
    double speed() const { return settings_.speed; }
    void pause();
    void resume();
    bool isPaused() const { return paused_; }
    /// Jumps to replay time `t_s` (0 = the first frame): the next frames sent are those at or
    /// after it. Works while paused.
    void seek(double t_s);

    /// Replay time of the next frame to be sent, and the recording's length (s).
    double position_s() const { return position_s_; }
    double duration_s() const { return times_.empty() ? 0.0 : times_.back(); }
    std::size_t frameCount() const { return times_.size(); }
    std::size_t framesSent() const { return next_; }
    const RecordingHeader& header() const { return header_; }
    const RecordingReadDiagnostics& readDiagnostics() const { return read_diag_; }

  signals:
    void progress(double position_s, double duration_s);
    /// All frames were sent; the state then becomes Closed.
    void finished();

  private:
    void tick();
    void emitUpTo(std::size_t end);
    void schedule();

    ReplaySettings settings_;
    RecordingHeader header_;
    RecordingReadDiagnostics read_diag_;
    QByteArray bytes_;                  // all frames back to back
    std::vector<std::size_t> offsets_;  // frame k is bytes_[offsets_[k], offsets_[k + 1])
    std::vector<double> times_;         // replay time of frame k (s), non-decreasing
    std::size_t next_ = 0;
    double position_s_ = 0.0;
    bool paused_ = false;
    QTimer timer_;
    QElapsedTimer wall_;
};

}  // namespace beltnav::device
