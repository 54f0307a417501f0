// beltnav-cli evaluate: scores a track result against a simulator truth or a mobgap reference
// (step precision/recall, distance, RMS position and closure errors, bout turns).
#include <Eigen/Geometry>
#include <QJsonArray>
#include <algorithm>
#include <cmath>
#include <limits>

#include "beltnav/core/metrics.h"
#include "beltnav/device/truth.h"
#include "cli_commands.h"

namespace beltnav::cli {

namespace {

[[noreturn]] void fail(int code, const QString& what) {
    throw CliError(code, what.toStdString());
}

struct ResultStep {
    double t_s = 0.0;
    double length_m = 0.0;
    double heading_rad = 0.0;
    /// Continuous heading (older results lack it: NaN, and turns fall back to summing
    /// wrapped step-to-step differences, ambiguous for steps that span half a turn).
    double heading_unwrapped_rad = core::kNaN;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
};

/// How detections and reference steps are paired.
enum class MatchRule {
    kBeltnav,    ///< greedy in time order, reference contacts < 0.1 s apart merged
    kMobilised,  ///< mutual nearest, the reference as given (mobgap's scorer)
};

std::vector<ResultStep> readResult(const QJsonObject& o, const QString& path) {
    // A truth has steps too: given as the result, it scored itself perfect.
    if (const QString format = o.value(QStringLiteral("format")).toString();
        format != QLatin1String("beltnav-track"))
        fail(kExitInput,
             QStringLiteral("%1: not a track result (its \"format\" is %2, not \"beltnav-track\"; "
                            "beltnav-cli track --json writes one)")
                 .arg(path, format.isEmpty() ? QStringLiteral("missing")
                                             : QLatin1Char('"') + format + QLatin1Char('"')));
    const QJsonValue steps = o.value(QStringLiteral("steps"));
    if (!steps.isArray())
        fail(kExitInput,
             QStringLiteral("%1: no \"steps\" array (is it a track result?)").arg(path));
    std::vector<ResultStep> out;
    for (const QJsonValue& v : steps.toArray()) {
        const QJsonObject s = v.toObject();
        for (const char* key : {"t_s", "length_m", "heading_rad", "x_m", "y_m"})
            if (!s.value(QLatin1String(key)).isDouble())
                fail(kExitInput, QStringLiteral("%1: step %2 lacks a numeric %3")
                                     .arg(path)
                                     .arg(out.size())
                                     .arg(QLatin1String(key)));
        const QJsonValue unwrapped = s.value(QStringLiteral("heading_unwrapped_rad"));
        out.push_back({s[QStringLiteral("t_s")].toDouble(),
                       s[QStringLiteral("length_m")].toDouble(),
                       s[QStringLiteral("heading_rad")].toDouble(),
                       unwrapped.isDouble() ? unwrapped.toDouble() : core::kNaN,
                       Eigen::Vector2d(s[QStringLiteral("x_m")].toDouble(),
                                       s[QStringLiteral("y_m")].toDouble())});
        if (out.size() > 1 && out.back().t_s < out[out.size() - 2].t_s)
            fail(kExitInput, QStringLiteral("%1: step times go back").arg(path));
    }
    return out;
}

QJsonObject scoresJson(const core::StepMatchResult& m) {
    return QJsonObject{{QStringLiteral("reference"), m.reference},
                       {QStringLiteral("detected"), m.detected},
                       {QStringLiteral("true_positives"), m.true_positives},
                       {QStringLiteral("precision"), m.precision},
                       {QStringLiteral("recall"), m.recall},
                       {QStringLiteral("mean_offset_s"), m.mean_offset_s}};
}

QJsonValue num(double v) {
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue();
}

core::StepMatchResult match(MatchRule rule, const std::vector<double>& ref,
                            const std::vector<double>& det, double tolerance_s) {
    return rule == MatchRule::kMobilised ? core::matchStepsMutualNearest(ref, det, tolerance_s)
                                         : core::matchSteps(ref, det, tolerance_s);
}

QString ruleName(MatchRule rule) {
    return rule == MatchRule::kMobilised ? QStringLiteral("mobilise-d") : QStringLiteral("beltnav");
}

QJsonObject evaluateSim(const std::vector<ResultStep>& est, const device::Truth& truth,
                        double tolerance_s, MatchRule rule) {
    std::vector<double> ref_t, det_t;
    for (const auto& s : truth.steps)
        ref_t.push_back(s.t_s);
    for (const auto& s : est)
        det_t.push_back(s.t_s);
    const core::StepMatchResult m = match(rule, ref_t, det_t, tolerance_s);
    double distance = 0.0;
    for (const auto& s : est)
        distance += s.length_m;
    const core::DistanceError de = core::distanceError(distance, truth.distance_m);

    // The PDR frame starts at the origin facing the initial direction of travel; the truth's
    // world frame is turned into it (rotation by the first true heading, start at the origin).
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    double psi0 = 0.0;
    if (!truth.trajectory.empty()) {
        origin = truth.trajectory.front().position_m.head<2>();
        psi0 = truth.trajectory.front().heading_rad;
    }
    const Eigen::Rotation2Dd to_pdr(-psi0);
    std::vector<Eigen::Vector2d> est_p, ref_p;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const int r = m.match_of_detection[i];
        if (r < 0)
            continue;
        const auto& ts = truth.steps[static_cast<std::size_t>(r)];
        est_p.push_back(est[i].p);
        ref_p.push_back(to_pdr * (Eigen::Vector2d(ts.x_m, ts.y_m) - origin));
    }
    const double rms = core::rmsPairedError_m(est_p, ref_p);
    std::vector<Eigen::Vector2d> path{Eigen::Vector2d::Zero()};
    for (const auto& s : est)
        path.push_back(s.p);
    const core::ClosureError ce = core::closureError(path);
    double true_closure = core::kNaN;
    if (truth.trajectory.size() > 1)
        true_closure = (truth.trajectory.back().position_m - truth.trajectory.front().position_m)
                           .head<2>()
                           .norm();
    const Eigen::Vector2d final_est = path.back();
    const Eigen::Vector2d final_ref =
        truth.steps.empty()
            ? Eigen::Vector2d::Zero()
            : Eigen::Vector2d(
                  to_pdr *
                  (Eigen::Vector2d(truth.steps.back().x_m, truth.steps.back().y_m) - origin));
    return QJsonObject{
        {QStringLiteral("reference"), QStringLiteral("simulator")},
        {QStringLiteral("rule"), ruleName(rule)},
        {QStringLiteral("tolerance_s"), tolerance_s},
        {QStringLiteral("steps"), scoresJson(m)},
        {QStringLiteral("step_count_error"), m.detected - m.reference},
        {QStringLiteral("distance_m"), distance},
        {QStringLiteral("true_distance_m"), truth.distance_m},
        {QStringLiteral("distance_error_m"), num(de.error_m)},
        {QStringLiteral("distance_error_percent"),
         num(truth.distance_m > 0 ? 100.0 * de.error_m / truth.distance_m : core::kNaN)},
        {QStringLiteral("rms_position_error_m"), num(rms)},
        {QStringLiteral("rms_position_error_percent"),
         num(truth.distance_m > 0 ? 100.0 * rms / truth.distance_m : core::kNaN)},
        {QStringLiteral("final_position_error_m"), (final_est - final_ref).norm()},
        {QStringLiteral("closure_error_m"), num(ce.error_m)},
        {QStringLiteral("closure_error_percent"), num(ce.percent_of_length)},
        {QStringLiteral("true_closure_m"), num(true_closure)},
    };
}

// Contacts listed twice (< 0.1 s apart) in the mobgap reference are one contact.
std::vector<double> mergeDuplicates(const QJsonArray& a) {
    std::vector<double> out;
    for (const QJsonValue& v : a)
        if (out.empty() || v.toDouble() - out.back() >= 0.1)
            out.push_back(v.toDouble());
    return out;
}

// Empty when `truth` is a usable mobgap reference; otherwise what is wrong, naming the bout.
QString mobgapProblem(const QJsonObject& truth) {
    const QJsonValue bouts = truth.value(QStringLiteral("walking_bouts"));
    if (!bouts.isArray())
        return QStringLiteral("walking_bouts is not an array");
    const auto number = [](const QJsonObject& o, const char* key) {
        const QJsonValue v = o.value(QLatin1String(key));
        return v.isDouble() && std::isfinite(v.toDouble());
    };
    qsizetype i = 0;
    for (const QJsonValue& bv : bouts.toArray()) {
        const QString which = QStringLiteral("walking bout %1").arg(i++);
        if (!bv.isObject())
            return which + QStringLiteral(" is not an object");
        const QJsonObject b = bv.toObject();
        for (const char* key : {"start_s", "end_s", "length_m"})
            if (!number(b, key))
                return QStringLiteral("%1: %2 is missing or not a number")
                    .arg(which, QLatin1String(key));
        if (!(b.value(QStringLiteral("end_s")).toDouble() >=
              b.value(QStringLiteral("start_s")).toDouble()))
            return which + QStringLiteral(": end_s is before start_s");
        if (!(b.value(QStringLiteral("length_m")).toDouble() >= 0.0))
            return which + QStringLiteral(": length_m is negative");
        const QJsonValue contacts = b.value(QStringLiteral("initial_contacts_s"));
        if (!contacts.isArray())
            return which + QStringLiteral(": initial_contacts_s is missing or not an array");
        double previous = -std::numeric_limits<double>::infinity();
        for (const QJsonValue& c : contacts.toArray()) {
            if (!c.isDouble() || !std::isfinite(c.toDouble()) || c.toDouble() < previous)
                return which + QStringLiteral(": initial_contacts_s must be numbers in order");
            previous = c.toDouble();
        }
        if (b.contains(QStringLiteral("turn_angles_deg"))) {
            const QJsonValue turns = b.value(QStringLiteral("turn_angles_deg"));
            bool ok = turns.isArray();
            for (const QJsonValue& a : turns.toArray())
                ok = ok && a.isDouble() && std::isfinite(a.toDouble());
            if (!ok)
                return which + QStringLiteral(": turn_angles_deg must be an array of numbers");
        }
    }
    return {};
}

QJsonObject evaluateMobgap(const std::vector<ResultStep>& est, const QJsonObject& truth,
                           double tolerance_s, MatchRule rule) {
    QJsonArray bouts;
    core::StepMatchResult total;
    double abs_dist_err = 0.0, ref_dist = 0.0;
    double offset_sum_s = 0.0;  // of the matched pairs, over all bouts
    for (const QJsonValue& bv : truth.value(QStringLiteral("walking_bouts")).toArray()) {
        const QJsonObject b = bv.toObject();
        const double start = b[QStringLiteral("start_s")].toDouble();
        const double end = b[QStringLiteral("end_s")].toDouble();
        const QJsonArray contacts = b[QStringLiteral("initial_contacts_s")].toArray();
        std::vector<double> ref;
        if (rule == MatchRule::kMobilised)
            for (const QJsonValue& c : contacts)
                ref.push_back(c.toDouble());
        else
            ref = mergeDuplicates(contacts);
        std::vector<std::size_t> in;
        std::vector<double> det;
        for (std::size_t i = 0; i < est.size(); ++i)
            if (est[i].t_s >= start - tolerance_s && est[i].t_s <= end + tolerance_s) {
                in.push_back(i);
                det.push_back(est[i].t_s);
            }
        const core::StepMatchResult m = match(rule, ref, det, tolerance_s);
        total.reference += m.reference;
        total.detected += m.detected;
        total.true_positives += m.true_positives;
        if (m.true_positives > 0)
            offset_sum_s += m.mean_offset_s * m.true_positives;
        // The bout's length runs from its first contact to its last: the step that lands on
        // the first contact does not belong to it.
        double dist = 0.0;
        for (std::size_t j = 0; j < in.size(); ++j)
            if (m.match_of_detection[j] != 0)
                dist += est[in[j]].length_m;
        const double ref_len = b[QStringLiteral("length_m")].toDouble();
        abs_dist_err += std::abs(dist - ref_len);
        ref_dist += ref_len;
        // Net turn over the bout, from its first step to its last: the continuous heading
        // when the result has it, else the wrapped step-to-step differences summed.
        double turn = 0.0;
        if (in.size() > 1 && std::isfinite(est[in.front()].heading_unwrapped_rad) &&
            std::isfinite(est[in.back()].heading_unwrapped_rad)) {
            turn = est[in.back()].heading_unwrapped_rad - est[in.front()].heading_unwrapped_rad;
        } else {
            for (std::size_t j = 1; j < in.size(); ++j)
                turn += core::wrapAngle_rad(est[in[j]].heading_rad - est[in[j - 1]].heading_rad);
        }
        double ref_turn = 0.0;
        for (const QJsonValue& a : b[QStringLiteral("turn_angles_deg")].toArray())
            ref_turn += a.toDouble();
        bouts.append(
            QJsonObject{{QStringLiteral("start_s"), start},
                        {QStringLiteral("end_s"), end},
                        {QStringLiteral("speed_mps"), b[QStringLiteral("walking_speed_mps")]},
                        {QStringLiteral("steps"), scoresJson(m)},
                        {QStringLiteral("distance_m"), dist},
                        {QStringLiteral("true_distance_m"), ref_len},
                        {QStringLiteral("distance_error_m"), dist - ref_len},
                        {QStringLiteral("net_turn_deg"), turn * core::kRadToDeg},
                        {QStringLiteral("reference_net_turn_deg"), ref_turn}});
    }
    core::finishScores(total);
    if (total.true_positives > 0)
        total.mean_offset_s = offset_sum_s / total.true_positives;
    return QJsonObject{
        {QStringLiteral("reference"), QStringLiteral("mobgap")},
        {QStringLiteral("rule"), ruleName(rule)},
        {QStringLiteral("tolerance_s"), tolerance_s},
        {QStringLiteral("steps"), scoresJson(total)},
        {QStringLiteral("mean_abs_bout_distance_error_m"),
         bouts.isEmpty() ? QJsonValue()
                         : QJsonValue(abs_dist_err / static_cast<double>(bouts.size()))},
        {QStringLiteral("abs_bout_distance_error_percent"),
         ref_dist > 0 ? QJsonValue(100.0 * abs_dist_err / ref_dist) : QJsonValue()},
        {QStringLiteral("bouts"), bouts},
    };
}

}  // namespace

int runEvaluate(const QStringList& argv) {
    const Args args(
        argv, {QStringLiteral("tolerance"), QStringLiteral("json"), QStringLiteral("rule")}, {});
    if (args.positional().size() != 2)
        fail(kExitUsage, QStringLiteral("evaluate needs RESULT.json TRUTH.json"));
    checkOutputs(args, {QStringLiteral("json")});
    MatchRule rule = MatchRule::kBeltnav;
    if (const auto r = args.value(QStringLiteral("rule"))) {
        if (*r == QLatin1String("mobilise-d"))
            rule = MatchRule::kMobilised;
        else if (*r != QLatin1String("beltnav"))
            fail(kExitUsage, QStringLiteral("--rule must be beltnav or mobilise-d"));
    }
    // Each rule's own window: ±0.3 s for ours, ±0.5 s as Mobilise-D scores.
    const double tol =
        args.number(QStringLiteral("tolerance"), rule == MatchRule::kMobilised ? 0.5 : 0.3);
    if (tol <= 0.0)
        fail(kExitUsage, QStringLiteral("--tolerance must be positive"));
    const QString rpath = args.positional()[0];
    const QString tpath = args.positional()[1];
    const std::vector<ResultStep> est = readResult(loadJson(rpath), rpath);
    const QJsonObject t = loadJson(tpath);
    if (t.value(QStringLiteral("format")).toString() == QLatin1String("beltnav-track"))
        fail(kExitInput, QStringLiteral("%1: a track result, not a truth (the truth is a "
                                        "simulator's --truth file or a mobgap .truth.json)")
                             .arg(tpath));
    QJsonObject out;
    if (t.contains(QStringLiteral("walking_bouts"))) {
        if (const QString why = mobgapProblem(t); !why.isEmpty())
            fail(kExitInput,
                 QStringLiteral("%1: not a usable mobgap reference: %2").arg(tpath, why));
        out = evaluateMobgap(est, t, tol, rule);
    } else {
        device::Truth truth;
        QString err;
        if (!device::fromJson(t, truth, &err))
            fail(kExitInput,
                 QStringLiteral("%1: neither a simulator truth nor a mobgap reference: %2")
                     .arg(tpath, err));
        out = evaluateSim(est, truth, tol, rule);
    }
    saveJson(out, args.value(QStringLiteral("json")).value_or(QStringLiteral("-")));
    return 0;
}

}  // namespace beltnav::cli
