// Third-party IMU walks as beltnav recordings (see recording_import.h).
#include "beltnav/device/recording_import.h"

#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <algorithm>
#include <cmath>
#include <vector>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/csv_io.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/session_clock.h"

namespace beltnav::device {

namespace {

// The header note's words that mark an imported recording (isImportedFromSi).
constexpr const char* kImportedNote =
    "SI samples quantised with the belt module's datasheet scales; the source data are "
    "already calibrated, so the calibration in effect is the identity";

/// Device time is a 64-bit count of µs; 1e12 s (some 31,700 years, so Unix times fit) keeps
/// t·1e6 far inside it.
constexpr double kMaxTime_s = 1e12;

/// Rounds `value` (LSB) to the nearest count within ±limit; `clipped` counts the ones beyond.
std::int16_t quantise(double value, int limit, std::size_t& clipped) {
    const double r = std::nearbyint(value);
    if (r > limit || r < -limit - 1) {
        ++clipped;
        return static_cast<std::int16_t>(r > 0 ? limit : -limit - 1);
    }
    return static_cast<std::int16_t>(r);
}

bool finite(const core::ImuSample& s) {
    return std::isfinite(s.t_s) && s.accel_mps2.allFinite() && s.gyro_radps.allFinite() &&
           !std::isinf(s.temperature_degc);
}

}  // namespace

bool isImportedFromSi(const RecordingHeader& header) {
    return header.notes.startsWith(QLatin1String("imported from ")) &&
           header.notes.endsWith(QLatin1String(kImportedNote));
}

bool writeImportedRecording(const QString& path, std::span<const core::ImuSample> samples,
                            const ImuImportSettings& settings, ImuImportReport* report,
                            QString* error, const ProgressCallback& progress) {
    auto failWith = [error](const QString& message) {
        if (error)
            *error = message;
        return false;
    };
    if (samples.empty())
        return failWith(QStringLiteral("no samples to import"));
    for (std::size_t i = 0; i < samples.size(); ++i) {
        if (!finite(samples[i]))
            return failWith(QStringLiteral("sample %1 (t = %2 s) is not a finite number")
                                .arg(i + 1)
                                .arg(samples[i].t_s));
        if (samples[i].t_s < 0.0)
            return failWith(QStringLiteral("sample %1: time %2 s is negative; the recording "
                                           "keeps the source's times, which start at 0 or later")
                                .arg(i + 1)
                                .arg(samples[i].t_s));
        if (samples[i].t_s > kMaxTime_s)
            return failWith(QStringLiteral("sample %1: time %2 s is beyond the recording's "
                                           "microsecond clock (at most %3 s)")
                                .arg(i + 1)
                                .arg(samples[i].t_s)
                                .arg(kMaxTime_s));
        if (i > 0 && samples[i].t_s <= samples[i - 1].t_s)
            return failWith(QStringLiteral("sample %1: time %2 s does not follow %3 s (a "
                                           "recording's times must increase)")
                                .arg(i + 1)
                                .arg(samples[i].t_s)
                                .arg(samples[i - 1].t_s));
    }

    ImuImportReport rep;
    rep.samples = samples.size();
    rep.duration_s = samples.back().t_s - samples.front().t_s;
    rep.first_t_s = samples.front().t_s;
    rep.sample_rate_hz = medianSampleRate_hz(samples);

    RecordingHeader header;
    header.software = settings.software;
    // When the source was recorded is not known: the header says so (an empty time) rather
    // than 1970, which the walk report showed as the walk's start. Imports stay deterministic.
    header.sample_rate_hz = std::round(rep.sample_rate_hz * 1000.0) / 1000.0;
    header.notes =
        QStringLiteral("imported from %1: %2")
            .arg(settings.source.isEmpty() ? QStringLiteral("SI samples") : settings.source,
                 QLatin1String(kImportedNote));
    // Never computed: its time is not known either (null, not 1970).
    CalibrationFile identity;
    identity.quality.reason = QStringLiteral("imported SI samples: no calibration applies");
    header.calibration = QJsonDocument::fromJson(toJson(identity)).object();

    RecordingWriterSettings ws;
    ws.sync_to_disk = false;   // a file made offline: the OS flushes it on close
    ws.write_through = false;  // and no one reads it while it grows
    RecordingWriter writer(ws);
    QString err;
    if (!writer.open(path, header, &err))
        return failWith(err);

    const core::SensorScales& sc = settings.scales;
    const double gyro_lsb_per_radps = core::kRadToDeg * sc.gyro_lsb_per_dps;
    auto temperatureLsb = [&sc](double t_degc) {
        return static_cast<std::int16_t>(
            std::lround(std::clamp(sc.temperatureLsb(t_degc), -32768.0, 32767.0)));
    };
    const std::int16_t default_temperature_lsb = temperatureLsb(settings.temperature_degc);
    SampleFrame frame;
    // Sequence numbers go on like the module's: one a sample, and at a gap in time as many as
    // the samples the gap held, so a reader sees the gap as lost samples on a time line that
    // keeps it (numbered one a sample, a gap over a second was refused as implausible).
    const double period_s = 1.0 / rep.sample_rate_hz;
    std::uint32_t sequence = 0;
    std::uint64_t last_us = 0;
    bool ok = true;
    bool cancelled = false;
    constexpr std::size_t kProgressSamples = 8192;
    for (std::size_t i = 0; i < samples.size() && ok; ++i) {
        if (progress && i % kProgressSamples == 0 &&
            !progress(static_cast<double>(i) / static_cast<double>(samples.size()))) {
            cancelled = true;
            break;
        }
        const core::ImuSample& s = samples[i];
        frame.device_time_us = static_cast<std::uint64_t>(std::llround(s.t_s * 1e6));
        if (i > 0) {
            const std::uint64_t advance_us = frame.device_time_us - last_us;
            const double periods = std::round(static_cast<double>(advance_us) * 1e-6 / period_s);
            const auto steps = static_cast<std::uint32_t>(std::clamp(periods, 1.0, 1.0e9));
            sequence += std::max(steps, SessionClock::minimumSequenceSteps(advance_us));
        }
        frame.sequence = sequence;
        last_us = frame.device_time_us;
        std::size_t clipped_a = 0;
        std::size_t clipped_g = 0;
        for (int k = 0; k < 3; ++k) {
            frame.accel_lsb[k] = quantise(s.accel_mps2[k] / sc.accel_mps2_per_lsb,
                                          settings.accel_limit_lsb, clipped_a);
            frame.gyro_lsb[k] =
                quantise(s.gyro_radps[k] * gyro_lsb_per_radps, settings.gyro_limit_lsb, clipped_g);
        }
        frame.temperature_lsb = std::isnan(s.temperature_degc) ? default_temperature_lsb
                                                               : temperatureLsb(s.temperature_degc);
        rep.clipped_accel += clipped_a;
        rep.clipped_gyro += clipped_g;
        if (clipped_a == 0)
            rep.max_accel_error_mps2 =
                std::max(rep.max_accel_error_mps2,
                         (sc.accelSi(frame.accel_lsb) - s.accel_mps2).cwiseAbs().maxCoeff());
        if (clipped_g == 0)
            rep.max_gyro_error_radps =
                std::max(rep.max_gyro_error_radps,
                         (sc.gyroSi(frame.gyro_lsb) - s.gyro_radps).cwiseAbs().maxCoeff());
        ok = writer.appendMessage(frame);
    }
    writer.close();  // its last flush may be what fails
    const QString write_error = writer.lastError();
    if (!cancelled && progress && !progress(1.0))
        cancelled = true;
    // What was written is removed, but only a file of our own: a FIFO or a device node
    // (/dev/null) is written into, never deleted.
    const auto discard = [&path] {
        const QFileInfo info(path);
        if (info.isFile() && !info.isSymLink())
            QFile::remove(path);
    };
    if (cancelled) {
        discard();
        return failWith(QStringLiteral("cancelled"));
    }
    if (!ok || writer.diagnostics().write_errors > 0) {
        discard();
        return failWith(write_error.isEmpty() ? QStringLiteral("cannot write %1").arg(path)
                                              : write_error);  // it names the file
    }
    if (report)
        *report = rep;
    return true;
}

bool importCsvAsRecording(const QString& csv_path, const QString& recording_path,
                          const ImuImportSettings& settings, ImuImportReport* report,
                          QString* error, bool* csv_has_temperature,
                          const ProgressCallback& progress) {
    // Reading and parsing the CSV takes most of the time, quantising and writing the samples
    // the rest (an hour at 100 Hz here: 0.25 s and 0.06 s; bench_device_import), so the
    // progress is split the same way.
    constexpr double kReadShare = 0.8;
    ProgressCallback reading;
    ProgressCallback writing;
    if (progress) {
        reading = [&progress](double f) { return progress(kReadShare * f); };
        writing = [&progress](double f) { return progress(kReadShare + (1.0 - kReadShare) * f); };
    }
    std::vector<core::ImuSample> samples;
    std::string err;
    CsvImportReport csv;
    if (!importImuCsv(csv_path.toStdString(), samples, &err, &csv, reading)) {
        if (error)
            *error = QString::fromStdString(err);  // it names the file already
        return false;
    }
    if (csv_has_temperature)
        *csv_has_temperature = csv.has_temperature;
    ImuImportSettings s = settings;
    if (s.source.isEmpty())
        s.source = QFileInfo(csv_path).fileName();
    QString werr;
    if (!writeImportedRecording(recording_path, samples, s, report, &werr, writing)) {
        // A sample the recording cannot hold is the CSV's; a failed write is the recording's.
        if (error)
            *error =
                werr.contains(recording_path) ? werr : QStringLiteral("%1: %2").arg(csv_path, werr);
        return false;
    }
    return true;
}

}  // namespace beltnav::device
