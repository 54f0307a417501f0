// Shared pieces of the beltnav-cli subcommands: argument scanning, reading a recording or an
// IMU CSV as calibrated samples, the walker profile, and JSON output helpers.
#pragma once

#include <signal.h>

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/pipeline.h"
#include "beltnav/core/step_length.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/session_clock.h"

namespace beltnav::cli {

/// A bad input or usage: the subcommand stops, main() prints "beltnav-cli: <what>" and
/// exits with kExitUsage, kExitInput or kExitInterrupted.
struct CliError : std::runtime_error {
    CliError(int exit_code, const std::string& what) : std::runtime_error(what), code(exit_code) {}
    int code;
};
inline constexpr int kExitUsage = 2;  ///< wrong arguments
inline constexpr int kExitInput = 1;  ///< an input that cannot be read or used
/// Stopped by SIGINT or SIGTERM (128 + SIGINT, as a shell reports Ctrl-C).
inline constexpr int kExitInterrupted = 130;

/// Scans "--name value" options and positional arguments of one subcommand.
class Args {
  public:
    /// `value_options` take a value, `flags` do not; anything else starting with "--" is an
    /// error. "--name=value" is accepted too; "--" ends the options (what follows is positional).
    Args(const QStringList& args, const QStringList& value_options, const QStringList& flags);
    std::optional<QString> value(const QString& name) const;
    QStringList values(const QString& name) const;  ///< every occurrence, in order
    bool flag(const QString& name) const { return flags_.contains(name); }
    const QStringList& positional() const { return positional_; }
    double number(const QString& name, double fallback) const;

  private:
    QList<QPair<QString, QString>> values_;
    QStringList flags_;
    QStringList positional_;
};

/// Where the samples came from and what was done to them.
struct InputInfo {
    QString path;
    QString format;  ///< "beltnav-recording" or "csv"
    double sample_rate_hz = 0.0;
    /// Where the rate comes from: "header", "measured" (a recording whose header gives none:
    /// from the device times of its first samples) or "sample times" (a CSV's median).
    QString sample_rate_source;
    QString calibration_source;  ///< "file", "recording-header", "none (datasheet scales)"
    /// device::describeCalibration() of the calibration applied (module, made when and by whom).
    QString calibration_description;
    std::int64_t samples = 0;
    QJsonObject reader;  ///< reader diagnostics (frames, CRC errors, ignored columns)
    /// A recording's module set to another rate part way (a SetRate between two streams, which
    /// the module answers with a DeviceInfo): the rate from `t_s` on, the time of the last
    /// sample before the DeviceInfo (0 before the first).
    struct RateChange {
        double t_s = 0.0;
        double sample_rate_hz = 0.0;
    };
    std::vector<RateChange> rate_changes;
};

/// True when the file starts with the beltnav recording magic.
bool isRecording(const QString& path);

/// Sample period a recording's header implies (1 / sample_rate_hz), 0.01 s when it has none:
/// the step a SessionClock assumes across a device clock that went back.
double nominalPeriod_s(const device::RecordingHeader& header);
/// The command being run ("track", ...), named by every warning as errors are.
void setCommandName(const QString& command);
/// "PATH: why", or `why` alone when it already names the file (saveFile()'s "cannot write
/// PATH: …" does): a message names its file once.
QString aboutFile(const QString& path, const QString& why);
/// One line on stderr, "beltnav-cli <command>: <message>", the form of the error lines: what
/// was used anyway, skipped or changed.
void warn(const QString& message);

/// On stderr, after reading a recording: what `reader` skipped (a damaged recording), that
/// the time line was spliced where the device clock went back (a module reset, as the live
/// link does), and how many samples `clock` refused.
void warnReading(const QString& path, const device::SessionClock& clock,
                 const device::RecordingReader& reader);

/// Calls `sink` with each calibrated sample of INPUT in time order, streaming (a recording is
/// read frame by frame, so memory does not grow with its length). A recording's times start
/// at 0 s at its first sample and follow the device clock; where that clock went back (a
/// module reset) the time line is spliced one sample period on (device::SessionClock).
/// `calibration` replaces the recording header's calibration; for a CSV (already SI) it is applied
/// only when given. `begin`, when given, is called once before the first sample with what is
/// known of the input by then: its format and its sample rate (a recording's header; a CSV's
/// median interval), which sizes the step detector's moving average. `rate_changed`, when
/// given, is called with the new rate where a recording's DeviceInfo names another rate than
/// the one in effect, before the samples that follow it (InputInfo::rate_changes lists them).
/// Throws CliError on a bad input.
InputInfo forEachSample(const QString& path,
                        const std::optional<device::CalibrationFile>& calibration,
                        const std::function<void(const core::ImuSample&)>& sink,
                        const std::function<void(const InputInfo&)>& begin = {},
                        const std::function<void(double rate_hz)>& rate_changed = {});

/// `settings` for an input of `sample_rate_hz` (the step detector's moving average is a time);
/// a rate that is not finite or not positive (a header without one) keeps the default.
core::PipelineSettings forSampleRate(core::PipelineSettings settings, double sample_rate_hz);

/// Reads a calibration file (device/calibration_file.h format); throws CliError.
device::CalibrationFile loadCalibration(const QString& path);

/// Walker profile: {"format": "beltnav-walker-profile", "step_length": {...}}.
QJsonObject stepLengthToJson(const core::StepLengthSettings& s);
core::StepLengthSettings loadProfile(const QString& path);
/// Before any work: refuses (kExitUsage) an output option among `outputs` that names one of
/// the inputs (the positional files and the `input_options`) or another output, and
/// (kExitInput) one whose directory does not exist, so that a command fails before it has
/// written or replaced anything. "-" and special files such as /dev/null are not compared.
void checkOutputs(const Args& args, const QStringList& outputs,
                  const QStringList& input_options = {});
/// An output written beside its target and renamed over it by commit(), so a command that
/// fails or is interrupted before then leaves an existing file as it was. A command with
/// several outputs writes them all before it commits any, so a failed one has replaced none.
/// The part file is removed unless committed. A special file (a FIFO, /dev/null) and "-"
/// (standard output) are written in place. A symlink is written through: its target is
/// replaced, as a plain write to it would.
class PartFile {
  public:
    explicit PartFile(const QString& target);
    ~PartFile();
    PartFile(const PartFile&) = delete;
    PartFile& operator=(const PartFile&) = delete;
    /// Where to write: "TARGET.part", or the target itself when it is a special file or "-".
    const QString& path() const { return path_; }
    /// The output as the operator named it.
    const QString& target() const { return target_; }
    /// A writer's error about path() said of the target ("TARGET.part" is no name of theirs).
    QString explain(const QString& why) const;
    /// Renames the part file over the target; throws CliError (kExitInput) when it cannot.
    void commit();

  private:
    QString target_;
    QString path_;
    QString rename_to_;  // the file a symlink target_ names; empty: target_ itself
    bool committed_ = false;
};
/// While one lives, Ctrl-C and SIGTERM only set a flag that the command polls, so it can stop
/// and remove its part files (an interrupted command replaces nothing and leaves nothing);
/// the previous handlers come back when it ends.
class StopSignals {
  public:
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;
    static bool requested();

  private:
    struct sigaction old_int_ {};
    struct sigaction old_term_ {};
};

void saveJson(const QJsonObject& object, const QString& path);  ///< "-" is stdout
void saveBytes(const QByteArray& bytes, const QString& path);   ///< "-" is stdout
/// Writes the output to `part.path()` (stdout for "-"), to be committed with the others.
void saveJson(const QJsonObject& object, const PartFile& part);
void saveBytes(const QByteArray& bytes, const PartFile& part);
QJsonObject loadJson(const QString& path);

/// The pipeline settings of --mount / --k / --profile.
core::PipelineSettings pipelineSettings(const Args& args);
QJsonObject settingsToJson(const core::PipelineSettings& s);

/// Parses a number strictly ("1.5e3"; no trailing text), throwing CliError naming `what`.
double parseNumber(const QString& text, const QString& what);

}  // namespace beltnav::cli
