// Input reading, options and JSON helpers shared by the beltnav-cli subcommands.
#include "cli_common.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>

#include "beltnav/core/mounting.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/csv_io.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/recording_import.h"
#include "beltnav/device/save_file.h"
#include "beltnav/device/session_clock.h"
#include "beltnav/device/walker_profile.h"

namespace beltnav::cli {

namespace {

[[noreturn]] void fail(int code, const QString& what) {
    throw CliError(code, what.toStdString());
}

}  // namespace

Args::Args(const QStringList& args, const QStringList& value_options, const QStringList& flags) {
    for (qsizetype i = 0; i < args.size(); ++i) {
        const QString& a = args[i];
        if (a == QLatin1String("--")) {  // the end of the options: a file may be named "--x"
            positional_ << args.mid(i + 1);
            break;
        }
        if (!a.startsWith(QLatin1String("--"))) {
            positional_ << a;
            continue;
        }
        QString name = a.mid(2);
        QString value;
        bool has_value = false;
        if (const qsizetype eq = name.indexOf(QLatin1Char('=')); eq >= 0) {
            value = name.mid(eq + 1);
            name = name.left(eq);
            has_value = true;
        }
        if (flags.contains(name)) {
            if (has_value)
                fail(kExitUsage, QStringLiteral("option --%1 takes no value").arg(name));
            flags_ << name;
        } else if (value_options.contains(name)) {
            if (!has_value) {
                if (i + 1 >= args.size())
                    fail(kExitUsage, QStringLiteral("option --%1 needs a value").arg(name));
                value = args[++i];
            }
            values_.append({name, value});
        } else {
            fail(kExitUsage, QStringLiteral("unknown option --%1").arg(name));
        }
    }
}

std::optional<QString> Args::value(const QString& name) const {
    std::optional<QString> out;
    for (const auto& [n, v] : values_)
        if (n == name)
            out = v;  // the last occurrence wins
    return out;
}

QStringList Args::values(const QString& name) const {
    QStringList out;
    for (const auto& [n, v] : values_)
        if (n == name)
            out << v;
    return out;
}

double Args::number(const QString& name, double fallback) const {
    const auto v = value(name);
    return v ? parseNumber(*v, QStringLiteral("--") + name) : fallback;
}

double parseNumber(const QString& text, const QString& what) {
    bool ok = false;
    const double v = text.toDouble(&ok);
    if (!ok || !std::isfinite(v))
        fail(kExitUsage, QStringLiteral("%1: '%2' is not a number").arg(what, text));
    return v;
}

double nominalPeriod_s(const device::RecordingHeader& header) {
    const double rate_hz = header.sample_rate_hz;
    return std::isfinite(rate_hz) && rate_hz > 0.0 ? 1.0 / rate_hz : 0.01;
}

namespace {
QString g_command;
}  // namespace

void setCommandName(const QString& command) {
    g_command = command;
}

QString aboutFile(const QString& path, const QString& why) {
    return why.contains(path) ? why : QStringLiteral("%1: %2").arg(path, why);
}

void warn(const QString& message) {
    const QString who = g_command.isEmpty() ? QStringLiteral("beltnav-cli")
                                            : QStringLiteral("beltnav-cli ") + g_command;
    std::fprintf(stderr, "%s: %s\n", qPrintable(who), qPrintable(message));
}

void warnReading(const QString& path, const device::SessionClock& clock,
                 const device::RecordingReader& reader) {
    // The samples read are used; what was not is said here, not only in a JSON field.
    const QString name = QFileInfo(path).fileName();
    if (!reader.diagnostics().clean())
        warn(QStringLiteral("%1: damaged recording: %2").arg(name, reader.describe()));
    if (clock.splices() > 0)
        warn(QStringLiteral("%1: the module's clock went back %2 time(s) (a reset); the time "
                            "line goes on one sample period after the last sample there")
                 .arg(name)
                 .arg(clock.splices()));
    if (clock.implausible() > 0)
        warn(QStringLiteral("%1: %2 sample(s) skipped whose time their sequence number rules "
                            "out (damaged frames that passed their CRC)")
                 .arg(name)
                 .arg(clock.implausible()));
}

bool isRecording(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return false;
    const QByteArray head = f.read(sizeof(device::kRecordingMagic));
    return head.size() == sizeof(device::kRecordingMagic) &&
           std::memcmp(head.constData(), device::kRecordingMagic,
                       sizeof(device::kRecordingMagic)) == 0;
}

device::CalibrationFile loadCalibration(const QString& path) {
    QString err;
    const auto file = device::readCalibrationFile(path, &err);
    if (!file)
        fail(kExitInput, err.contains(path) ? QStringLiteral("calibration: %1").arg(err)
                                            : QStringLiteral("calibration %1: %2").arg(path, err));
    return *file;
}

InputInfo forEachSample(const QString& path,
                        const std::optional<device::CalibrationFile>& calibration,
                        const std::function<void(const core::ImuSample&)>& sink,
                        const std::function<void(const InputInfo&)>& begin,
                        const std::function<void(double rate_hz)>& rate_changed) {
    InputInfo info;
    info.path = path;
    if (!QFile::exists(path))
        fail(kExitInput, QStringLiteral("%1: no such file").arg(path));
    if (isRecording(path)) {
        info.format = QStringLiteral("beltnav-recording");
        device::RecordingReader reader;
        QString err;
        if (!reader.open(path, &err))
            fail(kExitInput, aboutFile(path, err));
        info.sample_rate_hz = reader.header().sample_rate_hz;
        info.sample_rate_source = QStringLiteral("header");
        double period_s = nominalPeriod_s(reader.header());
        if (!(std::isfinite(info.sample_rate_hz) && info.sample_rate_hz > 0.0)) {
            // "Unknown" in the header: the detector's window is 0.1 s at the module's rate,
            // so a guess of 100 Hz would count a 200 Hz walk's steps wrong.
            info.sample_rate_hz = device::measuredSampleRate_hz(path);
            if (info.sample_rate_hz > 0.0) {
                info.sample_rate_source = QStringLiteral("measured");
                period_s = 1.0 / info.sample_rate_hz;
                warn(QStringLiteral("%1: the header gives no sample rate; %2 Hz from the "
                                    "device times")
                         .arg(QFileInfo(path).fileName())
                         .arg(info.sample_rate_hz, 0, 'f', 1));
            } else {
                info.sample_rate_source = QStringLiteral("none");
                warn(QStringLiteral("%1: neither the header nor the samples give a sample "
                                    "rate; 100 Hz assumed")
                         .arg(QFileInfo(path).fileName()));
            }
        }
        device::CalibrationFile cal;
        info.calibration_source = QStringLiteral("none (datasheet scales)");
        if (calibration) {
            cal = *calibration;
            info.calibration_source = QStringLiteral("file");
            if (device::isImportedFromSi(reader.header()))
                warn(QStringLiteral("%1 was imported from SI samples, which are calibrated "
                                    "already: --calibration corrects them a second time (leave "
                                    "it out to track the samples as they are)")
                         .arg(QFileInfo(path).fileName()));
        } else if (!reader.header().calibration.isEmpty()) {
            const QByteArray json = QJsonDocument(reader.header().calibration).toJson();
            const auto file = device::parseCalibrationFile(json, &err);
            if (!file)
                fail(kExitInput,
                     QStringLiteral("%1: calibration in the header: %2").arg(path, err));
            cal = *file;
            info.calibration_source = QStringLiteral("recording-header");
        }
        info.calibration_description = device::describeCalibration(cal);
        device::RecordedFrame frame;
        device::SessionClock clock(period_s);
        core::RawSample raw;
        if (begin)
            begin(info);
        double rate_hz = info.sample_rate_hz;  // in effect now (0: none known)
        // A measured or assumed rate is an estimate until the module names one.
        bool estimated = info.sample_rate_source != QLatin1String("header");
        while (reader.next(frame)) {
            if (frame.type == static_cast<std::uint8_t>(device::FrameType::DeviceInfo)) {
                // The module's word on its rate, where it came in the stream: a SetRate between
                // two streams of one recording is answered with one. The detector's window and
                // the clock's splice step follow it, as in the workstation's replay. Where the
                // rate was an estimate, the first one only makes it known (a change only if it
                // is more than 1 % from the measured rate).
                const auto m = device::parseMessage(frame.frame());
                const auto* d = m ? std::get_if<device::DeviceInfo>(&*m) : nullptr;
                if (d && d->sample_rate_hz > 0 && d->sample_rate_hz != rate_hz) {
                    const double before_hz = rate_hz;
                    rate_hz = d->sample_rate_hz;
                    clock.setNominalPeriod(1.0 / rate_hz);
                    const bool changed =
                        !estimated ||
                        (before_hz > 0.0 && std::abs(rate_hz - before_hz) > 0.01 * rate_hz);
                    if (changed)
                        info.rate_changes.push_back({info.samples > 0 ? raw.t_s : 0.0, rate_hz});
                    if (rate_changed)
                        rate_changed(rate_hz);
                }
                if (d && d->sample_rate_hz > 0)
                    estimated = false;
                continue;
            }
            if (frame.type != static_cast<std::uint8_t>(device::FrameType::Sample))
                continue;
            const auto s = device::parseSample(frame.frame());
            if (!s)
                continue;
            const std::optional<double> t_s = clock.place(s->sequence, s->device_time_us);
            if (!t_s)
                continue;  // a time its sequence number rules out (warned below)
            raw.t_s = *t_s;
            for (int i = 0; i < 3; ++i) {
                raw.accel_lsb[i] = s->accel_lsb[i];
                raw.gyro_lsb[i] = s->gyro_lsb[i];
            }
            raw.temperature_lsb = s->temperature_lsb;
            sink(cal.calibration.apply(raw));
            ++info.samples;
        }
        const auto& d = reader.diagnostics();
        info.reader = QJsonObject{
            {QStringLiteral("frames"), static_cast<double>(d.frames)},
            {QStringLiteral("sample_frames"), static_cast<double>(d.sample_frames)},
            {QStringLiteral("crc_errors"), static_cast<double>(d.crc_errors)},
            {QStringLiteral("corrupt_bytes"), static_cast<double>(d.corrupt_bytes)},
            {QStringLiteral("truncated_tail_bytes"), static_cast<double>(d.truncated_tail_bytes)},
            {QStringLiteral("read_error"),
             d.read_error.isEmpty() ? QJsonValue() : QJsonValue(d.read_error)},
            {QStringLiteral("clock_splices"), static_cast<double>(clock.splices())},
            {QStringLiteral("implausible_samples"), static_cast<double>(clock.implausible())},
            {QStringLiteral("summary"), reader.describe()},
        };
        warnReading(path, clock, reader);
    } else {
        info.format = QStringLiteral("csv");
        std::vector<core::ImuSample> samples;
        std::string err;
        device::CsvImportReport report;
        if (!device::importImuCsv(path.toStdString(), samples, &err, &report)) {
            // The reader's message starts with the path; it is said once.
            QString why = QString::fromStdString(err);
            if (why.startsWith(path + QStringLiteral(": ")))
                why.remove(0, path.size() + 2);
            fail(kExitInput,
                 QStringLiteral("%1: not a beltnav recording, and as CSV: %2").arg(path, why));
        }
        if (samples.empty())
            fail(kExitInput, QStringLiteral("%1: no samples").arg(path));
        info.calibration_source =
            calibration ? QStringLiteral("file") : QStringLiteral("none (CSV is SI)");
        info.calibration_description = calibration
                                           ? device::describeCalibration(*calibration)
                                           : QStringLiteral("none: the CSV is in SI units already");
        info.sample_rate_hz = device::medianSampleRate_hz(samples);
        info.sample_rate_source = QStringLiteral("sample times");
        QJsonArray ignored;
        for (const auto& c : report.ignored_columns)
            ignored.append(QString::fromStdString(c));
        info.reader = QJsonObject{{QStringLiteral("rows"), static_cast<double>(report.rows)},
                                  {QStringLiteral("ignored_columns"), ignored}};
        if (begin)
            begin(info);
        for (const auto& s : samples) {
            sink(calibration ? calibration->calibration.apply(s.t_s, s.accel_mps2, s.gyro_radps,
                                                              s.temperature_degc)
                             : s);
            ++info.samples;
        }
    }
    if (info.samples == 0)
        fail(kExitInput, QStringLiteral("%1: no samples").arg(path));
    return info;
}

QJsonObject stepLengthToJson(const core::StepLengthSettings& s) {
    QJsonObject o{{QStringLiteral("k"), s.k},
                  {QStringLiteral("exponent"), s.exponent},
                  {QStringLiteral("k_per_hz"), s.k_per_hz},
                  {QStringLiteral("reference_frequency_hz"), s.reference_frequency_hz},
                  {QStringLiteral("min_frequency_hz"), s.min_frequency_hz},
                  {QStringLiteral("max_frequency_hz"), s.max_frequency_hz},
                  {QStringLiteral("walk_end_fraction"), s.walk_end_fraction}};
    if (!s.k_table.empty())
        o[QStringLiteral("k_table")] = device::gainTableToJson(s.k_table);
    return o;
}

QJsonObject loadJson(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        fail(kExitInput, QStringLiteral("%1: cannot open (%2)").arg(path, f.errorString()));
    QJsonParseError pe;
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &pe);
    if (pe.error != QJsonParseError::NoError)
        fail(kExitInput, QStringLiteral("%1: invalid JSON at byte %2: %3")
                             .arg(path)
                             .arg(pe.offset)
                             .arg(pe.errorString()));
    if (!doc.isObject())
        fail(kExitInput, QStringLiteral("%1: the JSON is not an object").arg(path));
    return doc.object();
}

core::StepLengthSettings loadProfile(const QString& path) {
    // Either one profile (what fit-k --profile-out writes) or the workstation's profile list,
    // of which the current profile is used.
    const QJsonObject o = loadJson(path);
    QString err;
    device::WalkerProfile profile;
    if (o.contains(QStringLiteral("profiles"))) {
        const auto list = device::loadWalkerProfiles(path, &err);
        if (!list)
            fail(kExitInput, QStringLiteral("%1: %2").arg(path, err));
        const device::WalkerProfile* p = list->find(list->current);
        // The current profile unreadable: no other walker's model is taken in its place.
        for (const QJsonValue& bad : list->unreadable)
            if (!p && bad.toObject().value(QStringLiteral("name")).toString() == list->current)
                fail(kExitInput, QStringLiteral("%1: %2").arg(path, err));
        if (!err.isEmpty())
            warn(QStringLiteral("%1: %2").arg(path, err));
        if (list->profiles.empty())
            fail(kExitInput, QStringLiteral("%1: the profile list is empty").arg(path));
        // No current walker: only a list of one says whose it is (one readable among several
        // written is not one: which was meant is not known).
        if (!p && list->current.isEmpty() && list->profiles.size() == 1 && list->unreadable.empty())
            p = &list->profiles.front();
        if (!p) {
            QStringList names;
            for (const device::WalkerProfile& q : list->profiles)
                names.append(q.name);
            fail(kExitInput,
                 QStringLiteral("%1: %2; the list holds %3")
                     .arg(path,
                          list->current.isEmpty()
                              ? QStringLiteral("no current walker is named")
                              : QStringLiteral("no profile is named \"%1\"").arg(list->current),
                          names.join(QStringLiteral(", "))));
        }
        profile = *p;
    } else {
        if (!o.contains(QStringLiteral("k")))
            fail(kExitInput, QStringLiteral("%1: not a walker profile (no \"k\"; write "
                                            "one with fit-k --profile-out)")
                                 .arg(path));
        // fit-k's result (--json) has a "k" too, but not the model it belongs to.
        if (o.contains(QStringLiteral("walks")))
            fail(kExitInput,
                 QStringLiteral("%1: this is fit-k's result (--json), not a walker profile; "
                                "write the profile with fit-k --profile-out")
                     .arg(path));
        if (!device::fromJson(o, profile, &err))
            fail(kExitInput, QStringLiteral("%1: %2").arg(path, err));
    }
    return profile.effectiveStepLength();
}

void checkOutputs(const Args& args, const QStringList& outputs, const QStringList& input_options) {
    // Two names are one file when their canonical paths agree (existing files, through
    // symlinks) or, for a file not there yet, their absolute paths do.
    const auto key = [](const QString& path) {
        const QFileInfo info(path);
        return info.exists() ? info.canonicalFilePath() : info.absoluteFilePath();
    };
    const auto special = [](const QString& path) {
        const QFileInfo info(path);
        return path == QLatin1String("-") || (info.exists() && !info.isFile());
    };
    QList<QPair<QString, QString>> seen;  // key, what it is
    QStringList inputs = args.positional();
    for (const QString& option : input_options)
        if (const auto in = args.value(option))
            inputs.append(*in);
    for (const QString& in : inputs)
        if (!special(in) && QFileInfo(in).isFile())
            seen.append({key(in), QStringLiteral("the input %1").arg(in)});
    for (const QString& option : outputs) {
        const auto path = args.value(option);
        if (!path)
            continue;
        // Refused here, not when it is written: by then other outputs would be replaced.
        if (QFileInfo(*path).isDir())
            fail(kExitInput, QStringLiteral("cannot write %1: it is a directory").arg(*path));
        if (special(*path))
            continue;
        if (path->isEmpty())
            fail(kExitUsage, QStringLiteral("--%1 needs a file name").arg(option));
        const QString k = key(*path);
        for (const auto& [other, what] : seen)
            if (other == k)
                fail(kExitUsage, QStringLiteral("--%1 %2 is %3: it would be overwritten")
                                     .arg(option, *path, what));
        const QFileInfo info(*path);
        if (!info.absoluteDir().exists())
            fail(kExitInput, QStringLiteral("cannot write %1: no directory %2")
                                 .arg(*path, QDir::toNativeSeparators(info.absolutePath())));
        seen.append({k, QStringLiteral("the file of --%1").arg(option)});
    }
}

PartFile::PartFile(const QString& target) : target_(target) {
    const QFileInfo info(target);
    if (target == QLatin1String("-") || (info.exists() && !info.isFile())) {
        path_ = target;
        return;
    }
    // Through a symlink: the part goes beside the file it names, and replaces that.
    if (info.isSymLink()) {
        const QString real = info.exists() ? info.canonicalFilePath() : info.symLinkTarget();
        if (!real.isEmpty())
            rename_to_ = real;
    }
    path_ = (rename_to_.isEmpty() ? target : rename_to_) + QStringLiteral(".part");
}

QString PartFile::explain(const QString& why) const {
    QString said = why;
    if (path_ != target_)
        said.replace(path_, target_);
    return aboutFile(target_, said);
}

PartFile::~PartFile() {
    if (!committed_ && path_ != target_)
        QFile::remove(path_);
}

void PartFile::commit() {
    committed_ = true;
    if (path_ == target_)
        return;
    // rename(2) replaces the target in one step; QFile::rename would refuse an existing one.
    const QString to = rename_to_.isEmpty() ? target_ : rename_to_;
    if (std::rename(QFile::encodeName(path_).constData(), QFile::encodeName(to).constData()) != 0) {
        const QString why = QString::fromLocal8Bit(std::strerror(errno));
        QFile::remove(path_);
        fail(kExitInput, QStringLiteral("cannot write %1: %2").arg(target_, why));
    }
}

namespace {
volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void onStopRequest(int) {
    g_stop_requested = 1;
}
}  // namespace

StopSignals::StopSignals() {
    struct sigaction stop {};
    stop.sa_handler = onStopRequest;
    sigemptyset(&stop.sa_mask);
    g_stop_requested = 0;
    sigaction(SIGINT, &stop, &old_int_);
    sigaction(SIGTERM, &stop, &old_term_);
}

StopSignals::~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
}

bool StopSignals::requested() {
    return g_stop_requested != 0;
}

void saveJson(const QJsonObject& object, const QString& path) {
    saveBytes(QJsonDocument(object).toJson(QJsonDocument::Indented), path);
}

void saveBytes(const QByteArray& bytes, const QString& path) {
    if (path == QLatin1String("-")) {
        QFile out;
        if (!out.open(stdout, QIODevice::WriteOnly) || out.write(bytes) != bytes.size() ||
            !out.flush())
            fail(kExitInput,
                 QStringLiteral("cannot write to standard output (%1)").arg(out.errorString()));
        return;
    }
    QString error;
    if (!device::saveFile(path, bytes, &error))
        fail(kExitInput, error);
}

void saveJson(const QJsonObject& object, const PartFile& part) {
    saveBytes(QJsonDocument(object).toJson(QJsonDocument::Indented), part);
}

void saveBytes(const QByteArray& bytes, const PartFile& part) {
    if (part.path() == QLatin1String("-")) {
        saveBytes(bytes, part.path());
        return;
    }
    QString error;
    if (!device::saveFile(part.path(), bytes, &error))
        fail(kExitInput, part.explain(error));
}

core::PipelineSettings pipelineSettings(const Args& args) {
    core::PipelineSettings s;
    const QString mount = args.value(QStringLiteral("mount")).value_or(QStringLiteral("auto"));
    if (mount == QLatin1String("auto")) {
        s.mounting_mode = core::MountingMode::kAutoAxisAligned;
    } else if (mount == QLatin1String("auto-levelled")) {
        s.mounting_mode = core::MountingMode::kAutoLevelled;
    } else {
        const auto m = core::Mounting::parse(mount.toStdString());
        if (!m)
            fail(kExitUsage, QStringLiteral("--mount: '%1' is neither auto, auto-levelled nor a "
                                            "mounting name like +z-up+x-forward")
                                 .arg(mount));
        s.mounting_mode = core::MountingMode::kFixed;
        s.mounting = *m;
    }
    const auto k = args.value(QStringLiteral("k"));
    const auto profile = args.value(QStringLiteral("profile"));
    if (k && profile)
        fail(kExitUsage, QStringLiteral("--k and --profile exclude each other"));
    if (profile)
        s.step_length = loadProfile(*profile);
    if (k) {
        s.step_length.k = parseNumber(*k, QStringLiteral("--k"));
        if (!(s.step_length.k > 0.0 && s.step_length.k <= device::kMaxStepLengthK))
            fail(
                kExitUsage,
                QStringLiteral("--k must be positive and at most %1").arg(device::kMaxStepLengthK));
    }
    return s;
}

core::PipelineSettings forSampleRate(core::PipelineSettings settings, double sample_rate_hz) {
    if (std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)
        settings.step_detector.sample_rate_hz = sample_rate_hz;
    return settings;
}

QJsonObject settingsToJson(const core::PipelineSettings& s) {
    QString mode = QStringLiteral("fixed");
    if (s.mounting_mode == core::MountingMode::kAutoAxisAligned)
        mode = QStringLiteral("auto");
    else if (s.mounting_mode == core::MountingMode::kAutoLevelled)
        mode = QStringLiteral("auto-levelled");
    const auto& d = s.step_detector;
    return QJsonObject{
        {QStringLiteral("mount"), mode},
        {QStringLiteral("mounting"), QString::fromStdString(s.mounting.name())},
        {QStringLiteral("step_length"), stepLengthToJson(s.step_length)},
        {QStringLiteral("step_detector"),
         QJsonObject{{QStringLiteral("moving_average_s"), d.moving_average_s},
                     {QStringLiteral("sample_rate_hz"), d.sample_rate_hz},
                     {QStringLiteral("moving_average_samples"), d.movingAverageSamples()},
                     {QStringLiteral("track_gravity"), d.track_gravity},
                     {QStringLiteral("max_threshold_offset_mps2"), d.max_threshold_offset_mps2},
                     {QStringLiteral("min_threshold_offset_mps2"), d.min_threshold_offset_mps2},
                     {QStringLiteral("adaptive_threshold_fraction"), d.adaptive_threshold_fraction},
                     {QStringLiteral("peak_merge_time_s"), d.peak_merge_time_s},
                     {QStringLiteral("min_step_period_s"), d.min_step_period_s},
                     {QStringLiteral("max_step_period_s"), d.max_step_period_s}}},
        {QStringLiteral("step_heading"), s.step_heading == core::StepHeadingMode::kStepAverage
                                             ? QStringLiteral("step-average")
                                             : QStringLiteral("instantaneous")},
        {QStringLiteral("yaw_rate"), s.heading.yaw_rate == core::YawRateMode::kVertical
                                         ? QStringLiteral("vertical")
                                         : QStringLiteral("euler")},
        {QStringLiteral("max_accel_mps2"), s.max_accel_mps2},
        {QStringLiteral("max_rate_radps"), s.max_rate_radps},
    };
}

}  // namespace beltnav::cli
