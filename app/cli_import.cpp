// beltnav-cli import: a third-party IMU CSV (SI, units in the column names) as a beltnav
// recording, so the workstation replays it and every tool reads it like a belt session.
#include <QFileInfo>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "beltnav/device/recording_import.h"
#include "cli_commands.h"

namespace beltnav::cli {

int runImport(const QStringList& argv) {
    const Args args(
        argv, {QStringLiteral("out"), QStringLiteral("temperature"), QStringLiteral("json")}, {});
    if (args.positional().size() != 1)
        throw CliError(kExitUsage, "import takes one CSV file (see beltnav-cli --help)");
    const auto out = args.value(QStringLiteral("out"));
    if (!out)
        throw CliError(kExitUsage, "import needs --out RECORDING");
    checkOutputs(args, {QStringLiteral("out"), QStringLiteral("json")});
    const QString in = args.positional().front();

    device::ImuImportSettings settings;
    settings.temperature_degc =
        args.number(QStringLiteral("temperature"), settings.temperature_degc);
    // The ITG3200's operating range (-40 to 85 degC) as far as its temperature register holds
    // it: below about -34.886 degC TEMP_OUT is at its limit, and a colder value would be stored
    // as that without a word. The message rounds the limit inwards (-34.88), to a value that is
    // taken: -34.9, the limit rounded to one decimal, is refused.
    const double coldest_degc = std::max(-40.0, settings.scales.temperatureDegc(-32768));
    if (!(settings.temperature_degc >= coldest_degc && settings.temperature_degc <= 85.0))
        throw CliError(kExitUsage,
                       QStringLiteral("--temperature must lie in %1 to 85 degC: the gyroscope's "
                                      "operating range, as far as its temperature register "
                                      "holds it")
                           .arg(std::ceil(coldest_degc * 100.0) / 100.0, 0, 'f', 2)
                           .toStdString());
    settings.software = QStringLiteral("beltnav-cli %1").arg(QStringLiteral(BELTNAV_VERSION));
    device::ImuImportReport rep;
    QString error;
    bool has_temperature = false;
    // Ctrl-C or SIGTERM stops the import at its next progress call (every 8192 lines or
    // samples), and the partial recording is removed instead of being left truncated.
    std::optional<StopSignals> stop(std::in_place);
    PartFile recording(*out);  // an existing file stays until the new one is whole
    const bool ok =
        device::importCsvAsRecording(in, recording.path(), settings, &rep, &error, &has_temperature,
                                     [](double) { return !StopSignals::requested(); });
    const bool interrupted = StopSignals::requested();
    stop.reset();
    if (!ok && interrupted)
        throw CliError(kExitInterrupted, "interrupted; " + out->toStdString() + " was not written");
    if (!ok)  // about the recording (a full disk) or about the CSV
        throw CliError(
            kExitInput,
            (error.contains(recording.path()) ? recording.explain(error) : error).toStdString());

    QJsonObject o{
        {QStringLiteral("input"), in},
        {QStringLiteral("out"), *out},  // named as its option, as calibrate does
        {QStringLiteral("samples"), static_cast<qint64>(rep.samples)},
        {QStringLiteral("duration_s"), rep.duration_s},
        {QStringLiteral("first_t_s"), rep.first_t_s},
        {QStringLiteral("sample_rate_hz"), rep.sample_rate_hz},
        {QStringLiteral("clipped_accel_readings"), static_cast<qint64>(rep.clipped_accel)},
        {QStringLiteral("clipped_gyro_readings"), static_cast<qint64>(rep.clipped_gyro)},
        {QStringLiteral("max_accel_quantisation_error_mps2"), rep.max_accel_error_mps2},
        {QStringLiteral("max_gyro_quantisation_error_radps"), rep.max_gyro_error_radps},
        {QStringLiteral("temperature_column"), has_temperature}};
    const auto json = args.value(QStringLiteral("json"));
    std::optional<PartFile> report;  // written before either is committed
    if (json) {
        report.emplace(*json);
        saveJson(o, *report);
    }
    recording.commit();
    if (report)
        report->commit();
    // A recording's time line starts at its first sample, as a live session's does.
    if (rep.first_t_s != 0.0)
        warn(QStringLiteral("%1: its times start at %2 s and the recording's at 0: what track "
                            "or a replay finds in it is %2 s earlier than in the CSV (subtract "
                            "%2 s from its reference times)")
                 .arg(in)
                 .arg(rep.first_t_s, 0, 'g', 12));
    if (rep.clipped_accel + rep.clipped_gyro > 0)
        warn(QStringLiteral("%1 accelerometer and %2 gyro readings were beyond what the belt "
                            "module's registers hold (±%3 g, ±%4 °/s) and were clipped")
                 .arg(rep.clipped_accel)
                 .arg(rep.clipped_gyro)
                 .arg(settings.accel_limit_lsb * settings.scales.accel_mps2_per_lsb /
                          core::kStandardGravity_mps2,
                      0, 'f', 1)
                 .arg(settings.gyro_limit_lsb / settings.scales.gyro_lsb_per_dps, 0, 'f', 0));
    if (json != QLatin1String("-"))  // the report alone on stdout when it goes there
        std::printf("%s: %zu samples, %.1f s at %.1f Hz -> %s\n", qPrintable(in), rep.samples,
                    rep.duration_s, rep.sample_rate_hz, qPrintable(*out));
    return 0;
}

}  // namespace beltnav::cli
