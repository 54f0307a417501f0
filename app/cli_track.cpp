// beltnav-cli track: the PDR pipeline over a recording or CSV, steps and totals as JSON/CSV.
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QTextStream>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "beltnav/core/mounting.h"
#include "cli_commands.h"

namespace beltnav::cli {

TrackRun trackInput(const QString& path, const std::optional<device::CalibrationFile>& calibration,
                    const core::PipelineSettings& settings) {
    TrackRun run;
    run.settings = settings;
    // Built once the input's rate is known: the step detector's moving average is a time.
    std::optional<core::Pipeline> built;
    run.input = forEachSample(
        path, calibration, [&](const core::ImuSample& s) { built->update(s); },
        [&](const InputInfo& info) { built.emplace(forSampleRate(settings, info.sample_rate_hz)); },
        [&](double rate_hz) { built->setSampleRate(rate_hz); });
    if (!built)
        built.emplace(settings);
    const core::Pipeline& pipeline = *built;
    run.steps = pipeline.steps();
    run.diagnostics = pipeline.diagnostics();
    // The pipeline skips what it cannot use; say so, as warnReading() does for the file.
    const auto& d = run.diagnostics;
    if (d.non_finite_samples > 0 || d.implausible_samples > 0 || d.out_of_order_samples > 0)
        warn(QStringLiteral("%1: %2 sample(s) skipped: %3 not finite, %4 beyond %5 m/s² or %6 "
                            "rad/s, %7 with a time not after the one before")
                 .arg(QFileInfo(path).fileName())
                 .arg(d.non_finite_samples + d.implausible_samples + d.out_of_order_samples)
                 .arg(d.non_finite_samples)
                 .arg(d.implausible_samples)
                 .arg(settings.max_accel_mps2)
                 .arg(settings.max_rate_radps)
                 .arg(d.out_of_order_samples));
    if (d.time_gaps > 0)
        warn(QStringLiteral("%1: %2 gap(s) in the samples longer than %3 s (%4 s in all, the "
                            "longest %5 s): steps and turns in them are missing")
                 .arg(QFileInfo(path).fileName())
                 .arg(d.time_gaps)
                 .arg(settings.attitude.max_dt_s)
                 .arg(d.time_gap_s, 0, 'f', 2)
                 .arg(d.longest_gap_s, 0, 'f', 2));
    run.heading_change_rad = run.diagnostics.heading.integrated_yaw_rad;
    run.settings = pipeline.settings();
    if (pipeline.mountingKnown())
        run.settings.mounting = pipeline.mounting();  // what auto found, not its start value
    return run;
}

namespace {

QJsonArray vec(const core::Vec3& v) {
    return QJsonArray{v.x(), v.y(), v.z()};
}

QJsonObject diagnosticsJson(const TrackRun& run) {
    const auto& d = run.diagnostics;
    const auto& sd = d.step_detector;
    QJsonObject up;
    if (d.up_axis.valid)
        up = QJsonObject{{QStringLiteral("up"),
                          QString::fromStdString(std::string(core::axisName(d.up_axis.up)))},
                         {QStringLiteral("tilt_deg"), d.up_axis.tilt_rad * core::kRadToDeg},
                         {QStringLiteral("mean_accel_mps2"), vec(d.up_axis.mean_accel_mps2)},
                         {QStringLiteral("samples"), d.up_axis.samples}};
    return QJsonObject{
        {QStringLiteral("samples"), static_cast<double>(d.samples)},
        {QStringLiteral("skipped_samples"),
         QJsonObject{
             {QStringLiteral("non_finite"), static_cast<double>(d.non_finite_samples)},
             {QStringLiteral("implausible"), static_cast<double>(d.implausible_samples)},
             {QStringLiteral("out_of_order"), static_cast<double>(d.out_of_order_samples)}}},
        {QStringLiteral("time_gaps"),
         QJsonObject{{QStringLiteral("count"), static_cast<double>(d.time_gaps)},
                     {QStringLiteral("total_s"), d.time_gap_s},
                     {QStringLiteral("longest_s"), d.longest_gap_s}}},
        {QStringLiteral("mounting_known"), d.mounting_known},
        {QStringLiteral("up_axis"), up},
        {QStringLiteral("heading"),
         QJsonObject{{QStringLiteral("zaru_periods"), d.heading.zaru_periods},
                     {QStringLiteral("bias_valid"), d.heading.bias_valid},
                     {QStringLiteral("bias_dps"), vec(d.heading.bias_radps * core::kRadToDeg)}}},
        {QStringLiteral("step_detector"),
         QJsonObject{
             {QStringLiteral("steps"), static_cast<double>(sd.steps)},
             {QStringLiteral("merged_max"), static_cast<double>(sd.merged_max)},
             {QStringLiteral("rejected_too_soon"), static_cast<double>(sd.rejected_too_soon)},
             {QStringLiteral("rejected_stale"), static_cast<double>(sd.rejected_stale)},
             {QStringLiteral("zero_level_mps2"), sd.zero_level_mps2}}},
        {QStringLiteral("dead_reckoner"),
         QJsonObject{{QStringLiteral("path_full"), d.dead_reckoner.path_full}}},
    };
}

void writeCsv(const TrackRun& run, const PartFile& part) {
    QByteArray bytes;
    QTextStream out(&bytes);
    out << "index,t_s,period_s,length_m,heading_rad,x_m,y_m,a_max_mps2,a_min_mps2\n";
    out.setRealNumberPrecision(9);
    // A value that is not known (the first step's period) is an empty field, as the JSON's
    // null: "nan" reads as text in a spreadsheet and as an error in most CSV readers.
    const auto number = [&out](double v) -> QTextStream& {
        if (std::isfinite(v))
            out << v;
        return out;
    };
    for (const auto& s : run.steps) {
        out << s.event.index << ',';
        for (double v :
             {s.event.t_s, s.period_s, s.length_m, s.heading_rad, s.x_m, s.y_m, s.event.a_max_mps2})
            number(v) << ',';
        number(s.event.a_min_mps2) << '\n';
    }
    out.flush();
    saveBytes(bytes, part);
}

}  // namespace

QJsonObject trackJson(const TrackRun& run, bool with_steps) {
    QJsonArray steps;
    double distance = 0.0;
    for (const auto& s : run.steps) {
        distance += s.length_m;
        if (with_steps)
            steps.append(
                QJsonObject{{QStringLiteral("t_s"), s.event.t_s},
                            {QStringLiteral("length_m"), s.length_m},
                            {QStringLiteral("heading_rad"), s.heading_rad},
                            {QStringLiteral("heading_unwrapped_rad"), s.heading_unwrapped_rad},
                            {QStringLiteral("x_m"), s.x_m},
                            {QStringLiteral("y_m"), s.y_m},
                            {QStringLiteral("a_max_mps2"), s.event.a_max_mps2},
                            {QStringLiteral("a_min_mps2"), s.event.a_min_mps2}});
    }
    const double fx = run.steps.empty() ? 0.0 : run.steps.back().x_m;
    const double fy = run.steps.empty() ? 0.0 : run.steps.back().y_m;
    QJsonArray rate_changes;
    for (const auto& c : run.input.rate_changes)
        rate_changes.append(QJsonObject{{QStringLiteral("t_s"), c.t_s},
                                        {QStringLiteral("sample_rate_hz"), c.sample_rate_hz}});
    QJsonObject input{
        {QStringLiteral("path"), run.input.path},
        {QStringLiteral("format"), run.input.format},
        {QStringLiteral("samples"), static_cast<double>(run.input.samples)},
        {QStringLiteral("sample_rate_hz"), run.input.sample_rate_hz},
        {QStringLiteral("sample_rate_source"), run.input.sample_rate_source},
        {QStringLiteral("sample_rate_changes"), rate_changes},
        {QStringLiteral("calibration"), run.input.calibration_source},
        {QStringLiteral("calibration_description"), run.input.calibration_description},
        {QStringLiteral("reader"), run.input.reader}};
    QJsonObject out{
        {QStringLiteral("format"), QStringLiteral("beltnav-track")},
        {QStringLiteral("input"), input},
        {QStringLiteral("step_count"), static_cast<int>(run.steps.size())},
        {QStringLiteral("steps"), steps},
        {QStringLiteral("distance_m"), distance},
        {QStringLiteral("final_position_m"), QJsonArray{fx, fy}},
        {QStringLiteral("heading_change_rad"), run.heading_change_rad},
        {QStringLiteral("settings"), settingsToJson(run.settings)},
        {QStringLiteral("diagnostics"), diagnosticsJson(run)},
    };
    if (!run.diagnostics.mounting_known) {  // auto, and no stand to find it from
        QJsonObject settings = out.value(QStringLiteral("settings")).toObject();
        settings.insert(QStringLiteral("mounting"), QJsonValue::Null);
        out.insert(QStringLiteral("settings"), settings);
    }
    if (!with_steps)
        out.remove(QStringLiteral("steps"));
    return out;
}

QByteArray trackJsonText(const TrackRun& run, bool with_steps) {
    QByteArray doc = QJsonDocument(trackJson(run, false)).toJson(QJsonDocument::Indented);
    if (!with_steps)
        return doc;
    std::string text = "{\n    \"steps\": [";
    text.reserve(run.steps.size() * 190 + 64);
    char num[32];
    const auto field = [&](const char* key, double v, bool last) {
        text += '"';
        text += key;
        text += "\": ";
        if (std::isfinite(v)) {
            const auto r = std::to_chars(num, num + sizeof num, v);
            text.append(num, r.ptr);
        } else {
            text += "null";
        }
        if (!last)
            text += ", ";
    };
    for (std::size_t i = 0; i < run.steps.size(); ++i) {
        const auto& s = run.steps[i];
        text += i == 0 ? "\n        {" : ",\n        {";
        field("t_s", s.event.t_s, false);
        field("length_m", s.length_m, false);
        field("heading_rad", s.heading_rad, false);
        field("heading_unwrapped_rad", s.heading_unwrapped_rad, false);
        field("x_m", s.x_m, false);
        field("y_m", s.y_m, false);
        field("a_max_mps2", s.event.a_max_mps2, false);
        field("a_min_mps2", s.event.a_min_mps2, true);
        text += '}';
    }
    text += run.steps.empty() ? "],\n" : "\n    ],\n";
    // The rest of the document follows its opening brace.
    const qsizetype open = doc.indexOf('{');
    doc.replace(0, open + 2, QByteArray::fromStdString(text));
    return doc;
}

int runTrack(const QStringList& argv) {
    const Args args(argv,
                    {QStringLiteral("calibration"), QStringLiteral("k"), QStringLiteral("profile"),
                     QStringLiteral("mount"), QStringLiteral("json"), QStringLiteral("csv")},
                    {QStringLiteral("no-steps")});
    if (args.positional().size() != 1)
        throw CliError(kExitUsage, "track needs exactly one INPUT (see beltnav-cli --help)");
    checkOutputs(args, {QStringLiteral("json"), QStringLiteral("csv")},
                 {QStringLiteral("calibration"), QStringLiteral("profile")});
    const core::PipelineSettings settings = pipelineSettings(args);
    std::optional<device::CalibrationFile> cal;
    if (const auto c = args.value(QStringLiteral("calibration")))
        cal = loadCalibration(*c);
    const TrackRun run = trackInput(args.positional().front(), cal, settings);
    // Both written before either is committed: a failed one replaces neither.
    std::optional<PartFile> csv;
    if (const auto path = args.value(QStringLiteral("csv"))) {
        csv.emplace(*path);
        writeCsv(run, *csv);
    }
    PartFile json(args.value(QStringLiteral("json")).value_or(QStringLiteral("-")));
    saveBytes(trackJsonText(run, !args.flag(QStringLiteral("no-steps"))), json);
    if (csv)
        csv->commit();
    json.commit();
    return 0;
}

}  // namespace beltnav::cli
