// The host side of the belt-module link: decodes what any Transport delivers, keeps the
// session's samples and health counters across link losses, sends commands one at a time
// (with the protocol's 250 ms retry) and optionally records the good frames.
#pragma once

#include <QByteArray>
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "beltnav/core/types.h"
#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"
#include "beltnav/device/session_clock.h"
#include "beltnav/device/transport.h"

namespace beltnav::device {

class RecordingWriter;

struct DeviceLinkSettings {
    double rate_window_s = 1.0;    ///< sliding window of the measured sample rates
    int command_timeout_ms = 250;  ///< protocol: retry a command unanswered this long
    int command_retries = 2;       ///< retries before a command is given up
    int health_interval_ms = 100;  ///< health() refresh / recording flush timer
    /// Sample period assumed when the device clock goes back (a device reset), to splice the
    /// session time line. A sequence restart with the clock going on (StartStreaming after a
    /// pause) keeps the clock's time.
    double nominal_period_s = 0.01;
    /// Samples kept in memory (the oldest are dropped beyond it); 30 min at 200 Hz, about
    /// 17 MB. A long session goes to disk through the recorder; views keep their own windows.
    std::size_t max_retained_samples = 360000;
    /// After a reconnection, a link that was asked to stream and has had no sample for this
    /// long asks the module again (GetInfo, StartStreaming): a module that reset while the
    /// link was down boots silent. Not sooner, as a module that kept streaming would restart
    /// its sequence and hide what was lost meanwhile. 0: never.
    int restart_stream_after_ms = 1500;
    /// LinkHealth::samples_lost_recent counts the samples lost within this window (s).
    double recent_loss_window_s = 10.0;
};

/// One decoded sample with its provenance.
struct LinkSample {
    core::RawSample raw;  ///< t_s: session time from device_time_us (see DeviceLink)
    std::uint32_t sequence = 0;
    std::uint64_t device_time_us = 0;
    double arrival_s = 0.0;  ///< host monotonic clock at decoding (s since the link began)
};

struct LinkHealth {
    Transport::State state = Transport::State::Closed;
    double rate_arrival_hz = 0.0;  ///< samples that arrived within the last window, per second
    double rate_device_hz = 0.0;   ///< from device timestamps over the last window
    std::uint64_t bytes_received = 0;
    std::uint64_t frames_ok = 0;
    std::uint64_t crc_errors = 0;
    std::uint64_t bytes_skipped = 0;   ///< incl. partial frames cut off by a link loss
    std::uint64_t dropped_frames = 0;  ///< CRC valid but unknown type / version / length
    std::uint64_t samples = 0;
    std::uint64_t samples_lost = 0;  ///< sequence numbers missing, across link losses too
    std::uint64_t sequence_gaps = 0;
    std::uint64_t sequence_restarts = 0;  ///< device resets (sequence went back)
    std::uint64_t clock_splices = 0;      ///< device clock went back, time line spliced
    /// Samples dropped because their time contradicts their sequence number (a damaged frame
    /// that passed its CRC; SessionClock::place); each also shows in samples_lost.
    std::uint64_t implausible_samples = 0;
    std::uint64_t link_losses = 0;
    int reconnects = 0;
    double last_frame_age_s = -1.0;  ///< -1 before the first frame
    int commands_pending = 0;
    std::uint64_t commands_failed = 0;  ///< unanswered after the retries
    /// Times StartStreaming was sent again because a reconnection brought no samples.
    std::uint64_t stream_restarts = 0;
    /// Of samples_lost, those lost within the last recent_loss_window_s (10 s).
    std::uint64_t samples_lost_recent = 0;
    /// The module's own rate (its DeviceInfo), 0 until it is known.
    double nominal_rate_hz = 0.0;
};

/// How a link is doing, for the colour of its status: down (not open), degraded (open but
/// losing samples, slower than the module's rate, or silent), good.
enum class LinkQuality { kDown, kDegraded, kGood };

/// Thresholds of assessLink(), with their defaults.
struct LinkQualitySettings {
    /// Slower than this fraction of nominal_rate_hz is degraded (a Bluetooth link that cannot
    /// keep up); faster is not (a replay, a fast virtual module). 0.8 leaves room for the
    /// jitter of a 1 s window on a link that delivers in bursts, so the colour does not flicker.
    double min_rate_fraction = 0.8;
    /// A frame older than this (s) is degraded: the stream has stopped.
    double max_frame_age_s = 1.0;
};

/// The link's quality, and in `why` (when not good) a few words for the operator: "lost 12
/// in the last 10 s", "59 of 100 Hz", "no frame for 2.5 s", "reconnecting".
LinkQuality assessLink(const LinkHealth& health, QString* why = nullptr,
                       const LinkQualitySettings& settings = {});
/// The link in a few words for a status line: "100 Hz · lost 0", "98 Hz · lost 12 (12 in the
/// last 10 s)", "48 of 100 Hz · lost 0", "0 Hz · lost 0 · no frame for
/// 2.5 s", "reconnecting"; `quality` gets assessLink().
QString linkSummary(const LinkHealth& health, LinkQuality* quality = nullptr,
                    const LinkQualitySettings& settings = {});

class DeviceLink : public QObject {
    Q_OBJECT
  public:
    explicit DeviceLink(const DeviceLinkSettings& settings = {}, QObject* parent = nullptr);
    ~DeviceLink() override;

    /// Uses `transport` (not owned; may be null to detach). The session is kept: attach a
    /// new transport and the time line, counters and samples continue.
    void setTransport(Transport* transport);
    Transport* transport() const { return transport_; }
    /// Starts appending every good received frame to `writer` (not owned); null stops.
    void setRecorder(RecordingWriter* writer);

    // Commands, queued and sent one at a time, each awaiting its answer.
    void startStreaming();
    void stopStreaming();
    /// Asks the module for another rate (50, 100 or 200 Hz; it refuses while streaming), then
    /// for its DeviceInfo, so the nominal rate follows what the module says it runs at.
    void setRate(std::uint16_t rate_hz);
    void getInfo();
    /// Returns the token sent; the answer is pongReceived(token, round_trip_s).
    std::uint32_t ping();
    /// Splits the blob into chunks, each acked before the next; calibrationStored() ends it.
    /// False when the blob is empty or too long.
    bool storeCalibration(const QByteArray& blob);
    /// Sends a message at once without waiting for an answer (simulator commands).
    bool sendFrame(const Message& message);

    /// The retained samples, in arrival order: the last max_retained_samples of the session.
    /// samples()[i] is the session's sample number firstSampleIndex() + i.
    const std::deque<LinkSample>& samples() const { return samples_; }
    /// Session sample number of samples().front() (samples dropped from memory before it).
    std::size_t firstSampleIndex() const { return first_index_; }
    /// Samples received in the session (retained or not): one past the newest sample number.
    std::size_t sampleCount() const { return first_index_ + samples_.size(); }
    /// Retained samples numbered [index, sampleCount()); index is typically the previous
    /// sampleCount(). Samples already dropped from memory are skipped.
    std::vector<LinkSample> samplesSince(std::size_t index) const;
    /// What the module last said of itself; none after setTransport() until the module on the
    /// new transport says it.
    std::optional<DeviceInfo> deviceInfo() const { return device_info_; }
    /// The session's health: counters over every transport the session has used, so a walk
    /// can take the difference across a reconnection.
    LinkHealth health() const;
    /// The same, for the transport in use only (counted from the setTransport() that attached
    /// it; its own reconnections included): what the Link health box and the status line show.
    /// Another port that never delivered reads 0 frames, no rate and "never", not the last
    /// port's figures.
    LinkHealth connectionHealth() const;

    /// For tests: the host monotonic clock (ns). Default: a QElapsedTimer.
    void setClock(std::function<std::int64_t()> now_ns);

  signals:
    /// Samples decoded from one chunk of bytes (a natural batch: one read of the transport).
    void samplesReceived(const std::vector<beltnav::device::LinkSample>& batch);
    void deviceInfoReceived(const beltnav::device::DeviceInfo& info);
    void ackReceived(const beltnav::device::Ack& ack);
    void pongReceived(std::uint32_t token, double round_trip_s);
    void simEventReceived(const QByteArray& payload);
    /// A queued command was refused by the module (a nack: "refused by the module (busy,
    /// status 4)") or got no answer after the retries ("no answer after 3 attempts").
    void commandFailed(std::uint8_t command, const QString& reason);
    void calibrationProgress(int bytes_sent, int bytes_total);
    void calibrationStored(bool ok, const QString& message);
    void linkLost(const QString& reason);
    /// The recorder could not write (a full disk, a USB stick pulled): it is detached, and
    /// the frames written before stay in its file.
    void recordingFailed(const QString& reason);
    void stateChanged(beltnav::device::Transport::State state);
    /// Emitted by the health timer.
    void healthUpdated(const beltnav::device::LinkHealth& health);

  private:
    struct Pending {
        std::vector<std::uint8_t> frame;
        std::uint8_t type = 0;
        int attempts = 0;
        std::int64_t sent_ns = 0;
        std::uint32_t ping_token = 0;
        bool calibration_chunk = false;
        bool last_chunk = false;
        int chunk_offset = 0;  // first byte of the chunk in the blob
        int chunk_end = 0;     // one past its last
    };

    void onBytes(const QByteArray& bytes);
    /// Fails every command still queued with `why` (another transport: they were meant for
    /// the module behind the last one). The queue is empty before any signal goes out.
    void dropCommands(const QString& why);
    void onFrame(const Frame& frame);
    void onSample(const SampleFrame& s, std::int64_t now_ns);
    void onLinkLost(const QString& reason);
    void onState(Transport::State state);
    void onTimeout();
    void onHealthTimer();
    void enqueue(const Message& message, std::uint32_t token = 0);
    void sendHead();
    void answered(std::uint8_t command, bool ok, const QString& why);
    void flushDecoderTail();
    void deliverBatch();   ///< moves batch_ into samples_ and emits samplesReceived
    void failRecording();  ///< detaches the recorder after a failed write
    std::int64_t now() const { return clock_(); }
    /// health() over the samples numbered from `first_sample` and the frames and losses from
    /// host time `from_ns` on; the counters are the session's.
    LinkHealth measure(std::size_t first_sample, std::int64_t from_ns) const;

    DeviceLinkSettings settings_;
    Transport* transport_ = nullptr;
    RecordingWriter* recorder_ = nullptr;
    FrameDecoder decoder_;
    FrameEncoder encoder_;
    std::function<std::int64_t()> clock_;
    QElapsedTimer elapsed_;
    QTimer command_timer_;
    QTimer health_timer_;
    QTimer restart_timer_;           // restart_stream_after_ms after a reconnection
    bool streaming_wanted_ = false;  // startStreaming() since the last stopStreaming()
    bool link_was_lost_ = false;     // the next Open is a reconnection
    // After another transport is attached, its first sample continues the last sequence (the
    // samples between counted as lost) only if its DeviceInfo, come first, names the module
    // of the transport before; else it starts a sequence of its own.
    bool sequence_unverified_ = false;
    std::uint32_t serial_before_switch_ = 0;
    std::size_t samples_at_reconnect_ = 0;
    std::uint64_t stream_restarts_ = 0;

    // Counters from decoders retired at link losses (the decoder restarts per connection).
    FrameDecoderDiagnostics retired_;
    std::deque<LinkSample> samples_;
    std::size_t first_index_ = 0;
    std::vector<LinkSample> batch_;
    // Sequence and device time tracking over the whole session.
    SessionClock session_clock_;
    std::uint64_t samples_lost_ = 0, sequence_gaps_ = 0, sequence_restarts_ = 0;
    std::deque<std::pair<std::int64_t, std::uint64_t>> recent_losses_;  // (host ns, samples)
    std::uint64_t link_losses_ = 0, commands_failed_ = 0;
    int reconnects_base_ = 0;
    std::int64_t last_frame_ns_ = -1;
    std::int64_t decode_ns_ = 0;  // clock reading for the chunk being decoded
    std::optional<DeviceInfo> device_info_;
    std::deque<Pending> queue_;
    std::uint32_t next_token_ = 1;
    // Where the transport in use began: the session's counters then, its sample count and the
    // host time (connectionHealth()).
    LinkHealth connection_base_;
    std::size_t connection_first_sample_ = 0;
    std::int64_t connection_start_ns_ = std::numeric_limits<std::int64_t>::min();
};

}  // namespace beltnav::device
