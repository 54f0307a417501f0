// beltnav-cli fit-k: K of the step-length model (and its step-frequency slope when the walks
// differ in speed) from walks of known length; writes the walker profile track --profile reads.
#include <QFileInfo>
#include <QJsonArray>
#include <cstdio>
#include <optional>

#include "beltnav/device/walker_profile.h"
#include "cli_commands.h"

namespace beltnav::cli {

int runFitK(const QStringList& argv) {
    const Args args(
        argv,
        {QStringLiteral("distance"), QStringLiteral("calibration"), QStringLiteral("mount"),
         QStringLiteral("profile-out"), QStringLiteral("json"), QStringLiteral("name")},
        {QStringLiteral("fixed"), QStringLiteral("fit-exponent")});
    const QStringList inputs = args.positional();
    if (inputs.isEmpty())
        throw CliError(kExitUsage, "fit-k needs at least one INPUT walk");
    if (args.flag(QStringLiteral("fit-exponent")) && args.flag(QStringLiteral("fixed")))
        throw CliError(kExitUsage, "--fixed and --fit-exponent exclude each other");
    checkOutputs(args, {QStringLiteral("profile-out"), QStringLiteral("json")},
                 {QStringLiteral("calibration")});
    const QStringList d = args.values(QStringLiteral("distance"));
    if (d.isEmpty())
        throw CliError(kExitUsage, "fit-k needs --distance METRES (the true length of the walks)");
    if (d.size() != 1 && d.size() != inputs.size())
        throw CliError(kExitUsage,
                       "fit-k takes one --distance for all walks, or one per walk in order");
    std::optional<device::CalibrationFile> cal;
    if (const auto c = args.value(QStringLiteral("calibration")))
        cal = loadCalibration(*c);
    const core::PipelineSettings settings = pipelineSettings(args);

    std::vector<core::KnownDistanceWalk> walks;
    QJsonArray walk_json;
    for (qsizetype i = 0; i < inputs.size(); ++i) {
        const double dist = parseNumber(d[d.size() == 1 ? 0 : i], QStringLiteral("--distance"));
        if (dist <= 0.0)
            throw CliError(kExitUsage, "--distance must be positive");
        const TrackRun run = trackInput(inputs[i], cal, settings);
        if (run.steps.empty())
            throw CliError(
                kExitInput,
                QStringLiteral("%1: no steps detected, cannot fit K").arg(inputs[i]).toStdString());
        core::KnownDistanceWalk w;
        w.distance_m = dist;
        w.max_step_period_s = settings.max_step_period_s;
        for (const auto& s : run.steps)
            w.steps.push_back(s.event);
        // The pace the fit groups walks by (a pause's interval left out), 0 when none.
        const double pace_hz = core::walkStepFrequency_hz(w, settings.step_length);
        walk_json.append(QJsonObject{
            {QStringLiteral("path"), inputs[i]},
            {QStringLiteral("distance_m"), dist},
            {QStringLiteral("steps"), static_cast<int>(run.steps.size())},
            {QStringLiteral("step_frequency_hz"), std::isfinite(pace_hz) ? pace_hz : 0.0}});
        walks.push_back(std::move(w));
    }
    // A distance no walk of those steps covers, checked before any fit: the message names the
    // walk's mean step, the likely cause (metres typed as centimetres), where the fit's K, out
    // of bounds too, would only say that K is.
    for (qsizetype i = 0; i < inputs.size(); ++i)
        if (const QString problem = device::distanceProblem(walks[static_cast<std::size_t>(i)]);
            !problem.isEmpty())
            throw CliError(kExitInput, QStringLiteral("%1: %2 (--distance)")
                                           .arg(QFileInfo(inputs[i]).fileName(), problem)
                                           .toStdString());
    core::StepLengthSettings base = settings.step_length;
    core::StepLengthFit fit;
    std::optional<core::ExponentFit> exponent_fit;
    if (args.flag(QStringLiteral("fit-exponent"))) {
        // The exponent with a fixed K, from walks of different gaits (core::fitExponent).
        exponent_fit = core::fitExponent(walks, base);
        fit.settings = exponent_fit->settings;
        fit.walks_used = exponent_fit->walks_used;
        if (!exponent_fit->fitted)
            warn(QStringLiteral("the walks' step amplitudes span only %1x (less than 1.3x): too "
                                "alike to tell the exponent, so only K was fitted, at p = %2. "
                                "Add a walk of another pace (slow or brisk).")
                     .arg(exponent_fit->amplitude_spread, 0, 'f', 2)
                     .arg(base.exponent));
    } else if (args.flag(QStringLiteral("fixed"))) {
        fit.settings = base;
        fit.settings.k = core::fitK(walks, base);
        fit.settings.k_per_hz = 0.0;
        fit.settings.k_table.clear();
        fit.walks_used = static_cast<int>(walks.size());
    } else {
        fit = core::fitStepLength(walks, base);
    }
    if (!std::isfinite(fit.settings.k) || fit.settings.k <= 0.0)
        throw CliError(kExitInput, "the fit failed (no usable steps)");
    {
        // What no walker profile may hold (and track --k refuses) is not a result either.
        device::WalkerProfile check;
        check.step_length = fit.settings;
        check.speed_adaptive = fit.adaptive;
        if (const QString problem = device::fitProblem(check); !problem.isEmpty())
            throw CliError(kExitInput, (problem + QStringLiteral(" (--distance)")).toStdString());
    }
    // Per-walk distance with the fitted model, as track gives it.
    const core::StepLengthModel model(fit.settings);
    for (qsizetype i = 0; i < walk_json.size(); ++i) {
        QJsonObject o = walk_json[i].toObject();
        o[QStringLiteral("fitted_distance_m")] =
            core::walkDistance_m(walks[static_cast<std::size_t>(i)], model);
        walk_json[i] = o;
    }
    QJsonObject out{{QStringLiteral("k"), fit.settings.k},
                    {QStringLiteral("exponent"), fit.settings.exponent},
                    {QStringLiteral("k_per_hz"), fit.settings.k_per_hz},
                    {QStringLiteral("reference_frequency_hz"), fit.settings.reference_frequency_hz},
                    {QStringLiteral("adaptive"), fit.adaptive},
                    {QStringLiteral("fixed_k"), core::fitK(walks, base)},
                    {QStringLiteral("walks"), walk_json}};
    if (fit.tabulated)
        out[QStringLiteral("k_table")] = device::gainTableToJson(fit.settings.k_table);
    if (exponent_fit) {
        out[QStringLiteral("exponent_fitted")] = exponent_fit->fitted;
        out[QStringLiteral("amplitude_spread")] = exponent_fit->amplitude_spread;
        out[QStringLiteral("rms_relative_error")] = exponent_fit->rms_relative_error;
    }
    std::optional<PartFile> profile_part;  // written with the result before either commits
    if (const auto p = args.value(QStringLiteral("profile-out"))) {
        // The workstation's walker-profile format (device/walker_profile.h).
        device::WalkerProfile profile;
        profile.name = args.value(QStringLiteral("name")).value_or(QStringLiteral("fit-k walker"));
        profile.speed_adaptive = fit.adaptive;
        profile.step_length = fit.settings;
        QString kind = fit.tabulated ? QStringLiteral(", speed-adaptive K(f) through %1 paces")
                                           .arg(fit.settings.k_table.size())
                       : fit.adaptive ? QStringLiteral(", speed-adaptive K(f)")
                                      : QStringLiteral(", fixed K");
        if (exponent_fit && exponent_fit->fitted)
            kind += QStringLiteral(", exponent %1 fitted").arg(fit.settings.exponent);
        profile.fit_note =
            QStringLiteral("beltnav-cli fit-k on %1 walk(s)%2").arg(walks.size()).arg(kind);
        profile_part.emplace(*p);
        saveJson(device::toJson(profile), *profile_part);
    }
    PartFile result(args.value(QStringLiteral("json")).value_or(QStringLiteral("-")));
    saveJson(out, result);
    if (profile_part)
        profile_part->commit();
    result.commit();
    return 0;
}

}  // namespace beltnav::cli
