// beltnav-cli simulate: plays a simulator scenario into a beltnav recording plus its truth
// JSON, the virtual belt module without the GUI.
#include <QFileInfo>
#include <QTimeZone>
#include <cmath>
#include <stdexcept>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/csv_io.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"
#include "cli_commands.h"

namespace beltnav::cli {

namespace {

[[noreturn]] void fail(int code, const QString& what) {
    throw CliError(code, what.toStdString());
}

// Built-in scenarios: the paper's experiments and a calibration session.
std::optional<device::Scenario> builtIn(const QString& name) {
    if (name == QLatin1String("line"))
        return device::straightWalkScenario(14.7);
    if (name == QLatin1String("rectangle"))
        return device::rectangleWalkScenario(25.2, 7.0);
    if (name == QLatin1String("six-poses")) {
        device::Scenario s;
        s.name = "six poses";
        s.kind = device::ScenarioKind::Poses;
        s.poses = device::sixPoses(10.0);
        return s;
    }
    return std::nullopt;
}

}  // namespace

int runSimulate(const QStringList& argv) {
    const Args args(
        argv,
        {QStringLiteral("out"), QStringLiteral("truth"), QStringLiteral("seed"),
         QStringLiteral("speed"), QStringLiteral("leg"), QStringLiteral("errors"),
         QStringLiteral("rate"), QStringLiteral("calibration-out"), QStringLiteral("samples-csv")},
        {});
    if (args.positional().size() != 1)
        fail(kExitUsage, QStringLiteral("simulate needs exactly one SCENARIO (a scenario JSON "
                                        "file or one of: line, rectangle, six-poses)"));
    const auto out = args.value(QStringLiteral("out"));
    if (!out)
        fail(kExitUsage, QStringLiteral("simulate needs --out RECORDING"));
    checkOutputs(args, {QStringLiteral("out"), QStringLiteral("truth"),
                        QStringLiteral("calibration-out"), QStringLiteral("samples-csv")});
    const QString name = args.positional().front();
    device::Scenario scenario;
    if (QFileInfo::exists(name)) {
        QString err;
        if (!device::loadScenario(name, scenario, &err))
            fail(kExitInput, QStringLiteral("%1: %2").arg(name, err));
    } else if (auto b = builtIn(name)) {
        scenario = *b;
    } else {
        fail(kExitInput, QStringLiteral("%1: no such scenario file, and not a built-in scenario "
                                        "(line, rectangle, six-poses)")
                             .arg(name));
    }
    if (const auto seed = args.value(QStringLiteral("seed"))) {
        bool ok = false;
        scenario.seed = seed->toULongLong(&ok);
        if (!ok)
            fail(kExitUsage, QStringLiteral("--seed: '%1' is not an unsigned integer").arg(*seed));
    }
    scenario.walker.speed_mps = args.number(QStringLiteral("speed"), scenario.walker.speed_mps);
    scenario.walker.leg_length_m = args.number(QStringLiteral("leg"), scenario.walker.leg_length_m);
    scenario.rate_hz = args.number(QStringLiteral("rate"), scenario.rate_hz);
    if (const auto e = args.value(QStringLiteral("errors"))) {
        if (*e == QLatin1String("perfect"))
            scenario.errors = device::SensorErrorSettings::perfect();
        else if (*e == QLatin1String("typical"))
            scenario.errors = device::SensorErrorSettings::typicalLowCost();
        else
            fail(kExitUsage, QStringLiteral("--errors must be perfect or typical"));
        scenario.error_preset = e->toStdString();
        scenario.unit_errors.reset();
    }

    if (const QString why = device::validateScenario(scenario); !why.isEmpty())
        fail(kExitUsage, QStringLiteral("%1: unusable scenario: %2").arg(name, why));
    std::unique_ptr<device::ScenarioSimulator> sim;
    try {
        sim = std::make_unique<device::ScenarioSimulator>(scenario);
    } catch (const std::invalid_argument& e) {
        fail(kExitInput,
             QStringLiteral("%1: unusable scenario: %2").arg(name, QString::fromUtf8(e.what())));
    }

    device::RecordingWriterSettings ws;
    ws.sync_to_disk = false;  // a file made offline: the OS flushes it on close
    device::RecordingWriter writer(ws);
    device::RecordingHeader header;
    header.software = QStringLiteral("beltnav-cli %1").arg(QStringLiteral(BELTNAV_VERSION));
    header.start_time_utc = QDateTime::fromSecsSinceEpoch(0, QTimeZone::utc());
    header.sample_rate_hz = scenario.rate_hz;
    header.notes = QStringLiteral("simulated: %1, seed %2")
                       .arg(QString::fromStdString(scenario.name))
                       .arg(scenario.seed);
    QString err;
    PartFile recording(*out);  // an existing file stays until the new one is whole
    if (!writer.open(recording.path(), header, &err))
        fail(kExitInput, recording.explain(err));
    core::RawSample raw;
    device::SampleFrame frame;
    const auto samples_csv = args.value(QStringLiteral("samples-csv"));
    std::vector<core::RawSample> kept;  // only for --samples-csv
    const StopSignals stop;             // Ctrl-C: the part file is removed, the old target kept
    while (sim->next(raw)) {
        if (StopSignals::requested())
            throw CliError(kExitInterrupted,
                           "interrupted; " + out->toStdString() + " was not written");
        if (samples_csv)
            kept.push_back(raw);
        // Device time is the scenario time, so the recording's times equal the truth's.
        frame.device_time_us = static_cast<std::uint64_t>(std::llround(raw.t_s * 1e6));
        frame.sequence = static_cast<std::uint32_t>(std::llround(raw.t_s * scenario.rate_hz));
        for (int i = 0; i < 3; ++i) {
            frame.accel_lsb[i] = raw.accel_lsb[i];
            frame.gyro_lsb[i] = raw.gyro_lsb[i];
        }
        frame.temperature_lsb = raw.temperature_lsb;
        if (!writer.appendMessage(frame))
            fail(kExitInput, recording.explain(writer.lastError()));
    }
    writer.close();  // its last flush may be what fails, with a reason
    if (writer.diagnostics().write_errors > 0)
        fail(kExitInput, recording.explain(writer.lastError()));

    // Every output is written before any is committed: a failed one replaces nothing.
    std::optional<PartFile> csv_part;
    std::optional<PartFile> truth_part;
    std::optional<PartFile> calibration_part;
    if (samples_csv) {
        csv_part.emplace(*samples_csv);
        std::string e;
        if (!device::exportSamplesCsv(csv_part->path().toStdString(), kept, {}, &e))
            fail(kExitInput, csv_part->explain(QString::fromStdString(e)));
    }
    if (const auto t = args.value(QStringLiteral("truth"))) {
        truth_part.emplace(*t);
        if (!device::saveTruth(sim->truth(), truth_part->path(), &err))
            fail(kExitInput, truth_part->explain(err));
    }
    if (const auto c = args.value(QStringLiteral("calibration-out"))) {
        calibration_part.emplace(*c);
        device::CalibrationFile file;
        file.calibration = device::toCoreCalibration(sim->unitErrors());
        // Not computed at any time: the file says so (null) and stays the same on every run.
        file.operator_name = QStringLiteral("simulator truth");
        // The unit's own temperature model, not "bias only": what a warm-up would measure.
        file.quality.temperature_calibrated = true;
        if (!device::writeCalibrationFile(calibration_part->path(), file, &err))
            fail(kExitInput, calibration_part->explain(err));
    }
    recording.commit();
    for (std::optional<PartFile>* part : {&csv_part, &truth_part, &calibration_part})
        if (*part)
            (*part)->commit();
    return 0;
}

}  // namespace beltnav::cli
