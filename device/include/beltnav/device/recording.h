// Recordings of a belt-module session (docs/recording-format.md): a self-checking header, then
// the protocol frames as they arrived. The writer is crash safe (write-through); the reader
// returns every complete frame of a cut or damaged file and says what it could not read.
#pragma once

#include <QDateTime>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonObject>
#include <QString>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/protocol.h"

namespace beltnav::device {

inline constexpr std::uint8_t kRecordingMagic[8] = {0x42, 0x4E, 0x52, 0x45, 0x43, 0x0D, 0x0A, 0x1A};
inline constexpr std::uint16_t kRecordingFormatVersion = 1;
/// magic (8) + format_version (2) + flags (2) + header_length (4)
inline constexpr std::size_t kRecordingPreludeBytes = 16;
inline constexpr std::size_t kRecordingMaxHeaderJsonBytes = 1u << 20;

/// What the header says about the session. Unknown JSON keys are ignored on reading.
struct RecordingHeader {
    QString software;
    QDateTime start_time_utc;     ///< host clock when recording began
    double sample_rate_hz = 0.0;  ///< rate in effect at the start, 0 = unknown
    std::optional<DeviceInfo> device;
    QJsonObject calibration;  ///< the calibration in effect, opaque here; empty = none
    QString notes;
};

QJsonObject toJson(const RecordingHeader& header);
/// Fills `header` from its JSON; false (and a message) when a known key has the wrong type.
bool fromJson(const QJsonObject& object, RecordingHeader& header, QString* error = nullptr);
/// The header's bytes on disk (prelude, JSON, CRC): what RecordingWriter writes first.
QByteArray encodeRecordingHeader(const RecordingHeader& header);

/// Write policy. By default every append goes to the OS at once (a killed process loses
/// nothing it appended), and these settings say how often the OS is asked to put data on the
/// disk; `write_through` = false trades that for speed where no one needs it.
struct RecordingWriterSettings {
    int sync_interval_ms = 100;   ///< fdatasync at least this often while frames arrive
    int sync_every_frames = 200;  ///< and after this many frames, whichever comes first
    bool sync_to_disk = true;     ///< false: leave it to the OS (tests, tmpfs)
    /// Each frame goes to the OS as it is appended (one write() per frame), so a kill -9
    /// loses nothing appended. false: frames collect in QFile's buffer and reach the OS at each
    /// sync point and at close(), where a failed write is still counted and reported; for files
    /// made offline (an import writes a temporary file and renames it when complete).
    bool write_through = true;
};

struct RecordingWriterDiagnostics {
    std::uint64_t frames_written = 0;
    std::uint64_t bytes_written = 0;  ///< header included
    std::uint64_t syncs = 0;
    std::uint64_t rejected_frames = 0;  ///< appendFrame() given something that is no good frame
    std::uint64_t write_errors = 0;
};

class RecordingWriter {
  public:
    explicit RecordingWriter(const RecordingWriterSettings& settings = {});
    ~RecordingWriter();
    RecordingWriter(const RecordingWriter&) = delete;
    RecordingWriter& operator=(const RecordingWriter&) = delete;

    /// Creates (truncates) `path` and writes the header. False with a message on failure.
    bool open(const QString& path, const RecordingHeader& header, QString* error = nullptr);
    bool isOpen() const { return file_.isOpen(); }
    /// Appends one complete protocol frame (sync to CRC). Frames whose sync, length or CRC
    /// are wrong are refused (counted), so the file only ever holds good frames.
    bool appendFrame(std::span<const std::uint8_t> frame);
    /// Encodes and appends a message (tests, and tools that synthesise recordings).
    bool appendMessage(const Message& message);
    /// Puts everything appended so far on the disk (fdatasync). Fails, counted once as a
    /// write error, once the file was removed or another took its name while open (a file
    /// moved, its folder renamed, is written on).
    bool flush();
    /// Flushes and closes; safe to call twice.
    void close();

    QString path() const { return file_.fileName(); }
    QString lastError() const { return last_error_; }
    const RecordingWriterDiagnostics& diagnostics() const { return diag_; }
    const RecordingWriterSettings& settings() const { return settings_; }

  private:
    QString writeFailure() const;
    bool stillAtItsPath();
    bool writeAll(const char* data, qint64 n);

    RecordingWriterSettings settings_;
    RecordingWriterDiagnostics diag_;
    QFile file_;
    QElapsedTimer since_sync_;
    int frames_since_sync_ = 0;
    bool lost_ = false;  ///< the file lost its last name while open (said once)
    QString last_error_;
};

/// One frame of a recording, copied out of the file.
struct RecordedFrame {
    std::uint8_t type = 0;            ///< FrameType code
    std::vector<std::uint8_t> bytes;  ///< the whole frame, sync to CRC
    std::span<const std::uint8_t> payload() const {
        return std::span<const std::uint8_t>(bytes).subspan(
            kHeaderBytes, bytes.size() - kHeaderBytes - kCrcBytes);
    }
    Frame frame() const;
};

/// What reading the body found besides good frames.
struct RecordingReadDiagnostics {
    std::uint64_t body_bytes = 0;
    std::uint64_t frames = 0;
    std::uint64_t sample_frames = 0;
    std::uint64_t crc_errors = 0;
    std::uint64_t corrupt_bytes = 0;         ///< bytes in no valid frame, before the tail
    std::uint64_t dropped_frames = 0;        ///< CRC valid but unknown type / version / length
    std::uint64_t truncated_tail_bytes = 0;  ///< an incomplete frame at the end of the file
    /// The system's reason when reading stopped on an error (EIO from a failing card or a
    /// dropped network share) rather than at the end: the frames before it were read, the
    /// rest of the file was not. Empty when the whole file was read.
    QString read_error;
    bool truncated() const { return truncated_tail_bytes > 0; }
    bool clean() const {
        return crc_errors == 0 && corrupt_bytes == 0 && !truncated() && read_error.isEmpty();
    }
};

/// Reads a recording, whole or frame by frame.
class RecordingReader {
  public:
    RecordingReader();

    /// Opens `path` and reads its header. False with a clear message for a file that is
    /// not a recording, has a partial or corrupt header, or an unsupported version.
    bool open(const QString& path, QString* error = nullptr);
    /// The same from any device (opened for reading here if it is not); `name` stands for it
    /// in messages. Tests give it devices that fail part way.
    bool open(std::unique_ptr<QIODevice> device, const QString& name, QString* error = nullptr);
    const RecordingHeader& header() const { return header_; }
    /// The next good frame; false at the end of the file (diagnostics() then final).
    bool next(RecordedFrame& frame);
    /// All remaining good frames.
    std::vector<RecordedFrame> readAll();
    const RecordingReadDiagnostics& diagnostics() const { return diag_; }
    QString lastError() const { return last_error_; }

    /// A summary for people ("12000 frames, truncated tail of 17 bytes").
    QString describe() const;

  private:
    bool fill();
    void finish();
    void closeDevice();

    std::unique_ptr<QIODevice> device_;
    RecordingHeader header_;
    FrameDecoder decoder_;
    std::deque<RecordedFrame> pending_;
    RecordingReadDiagnostics diag_;
    bool at_end_ = false;
    QString last_error_;
    QByteArray chunk_;  ///< read buffer, kept between reads
};

/// The Sample frames of a list of recorded frames, decoded.
std::vector<SampleFrame> sampleFrames(const std::vector<RecordedFrame>& frames);

/// The module's rate (Hz) from the device times of a recording's first samples, for a header
/// that gives none: the median time per sequence step over up to 512 consecutive pairs one to
/// ten steps apart (a lost sample or two does not move it). 0 when there are not enough, or
/// the file cannot be read. Every reader of such a file (beltnav-cli, the replay) counts the
/// detector's window at this rate.
double measuredSampleRate_hz(const QString& path);

}  // namespace beltnav::device
