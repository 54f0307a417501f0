// A recording played back as a link: the frames come out as bytesReceived at 1x, N x or as
// fast as the event loop takes them, paced by the device timestamps, with pause and seek.
// Commands written to it are accepted and dropped (a recording cannot answer).
// The file is streamed, not loaded: it is scanned once for its length and frame count and
// playback reads it frame by frame, so memory does not grow with the recording (an 8-hour
// 200 Hz file is 190 MB). A seek re-reads the file from its start up to the target. A large
// file is scanned in a worker thread while it already plays, so opening one does not hold up
// the GUI (a full scan takes about 0.5 s for 4 h at 200 Hz).
#pragma once

#include <QByteArray>
#include <QElapsedTimer>
#include <QString>
#include <QTimer>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>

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
    /// Files up to this size (32 MiB, about 80 min at 200 Hz) are scanned inside open();
    /// larger ones in a worker thread, and until it is done durationKnown() is false.
    qint64 sync_scan_max_bytes = qint64{32} << 20;
};

class ReplayTransport : public Transport {
    Q_OBJECT
  public:
    explicit ReplayTransport(const ReplaySettings& settings, QObject* parent = nullptr);
    ~ReplayTransport() override;

    QString kind() const override { return QStringLiteral("replay"); }
    QString description() const override;
    /// Opens the recording and starts playing (unless paused first). A file that is not a
    /// readable recording, or holds no frame, ends in Failed with the reader's message. The
    /// scan for the length is done here or, for a large file, in the background.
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
    /// after it. Works while paused. Reads the file up to `t_s` (O(frames before it)).
    void seek(double t_s);

    /// Replay time of the next frame to be sent, and the recording's length (s). While a
    /// background scan runs, duration_s() is -1 and progress() says -1 too.
    double position_s() const { return position_s_; }
    double duration_s() const { return duration_known_ ? duration_s_ : -1.0; }
    bool durationKnown() const { return duration_known_; }
    /// Frames in the file (0 until the scan is done); hasFrames() is known at open().
    std::size_t frameCount() const { return frame_count_; }
    bool hasFrames() const { return has_frames_; }
    std::size_t framesSent() const { return next_; }
    const RecordingHeader& header() const { return header_; }
    /// The recording's rate (Hz): its header's, or where the header gives none the rate
    /// measured from its first samples' device times (measuredSampleRate_hz()); 0 when
    /// neither is known. Known at open().
    double sampleRate_hz() const { return sample_rate_hz_; }
    const RecordingReadDiagnostics& readDiagnostics() const { return read_diag_; }

  signals:
    void progress(double position_s, double duration_s);
    /// The background scan is done: duration_s(), frameCount() and readDiagnostics() hold.
    void scanned();
    /// All frames were sent; the state then becomes Closed.
    void finished();

  private:
    // Replay time of frames: the Sample frames' device clock, steps capped at max_gap_s;
    // other frames take the time of the sample before them. Integer µs, so a seek to a
    // device time hits it exactly.
    struct Clock {
        bool have_time = false;
        std::uint64_t last_us = 0;
        std::uint64_t elapsed_us = 0;
        double timeOf(const RecordedFrame& f, std::uint64_t max_gap_us);
    };

    struct Scan {
        bool ok = false;
        QString error;
        std::size_t frames = 0;
        double duration_s = 0.0;
        RecordingReadDiagnostics diagnostics;
        QString summary;
    };
    static Scan scanFile(const QString& path, std::uint64_t max_gap_us,
                         const std::atomic<bool>* cancel);
    void applyScan(const Scan& scan);
    void stopScan();
    void tick();
    void schedule();
    bool rewind(QString* error);  // the playback cursor back to the first frame
    void advance();               // the next frame into ahead_

    ReplaySettings settings_;
    RecordingHeader header_;
    double sample_rate_hz_ = 0.0;
    RecordingReadDiagnostics read_diag_;
    std::size_t frame_count_ = 0;
    double duration_s_ = 0.0;
    bool duration_known_ = false;
    bool has_frames_ = false;
    std::thread scan_thread_;
    std::atomic<bool> scan_cancel_{false};
    std::uint64_t scan_generation_ = 0;        // GUI thread only: which open() a result belongs to
    std::unique_ptr<RecordingReader> reader_;  // playback cursor
    Clock clock_;
    RecordedFrame ahead_;  // the next frame to send (valid while has_ahead_)
    bool has_ahead_ = false;
    double ahead_t_s_ = 0.0;  // its replay time; after the end, the last frame's
    QByteArray chunk_;        // the frames of one bytesReceived, reused
    std::size_t next_ = 0;    // index of ahead_ = frames sent
    double position_s_ = 0.0;
    bool paused_ = false;
    QTimer timer_;
    QElapsedTimer wall_;
};

}  // namespace beltnav::device
