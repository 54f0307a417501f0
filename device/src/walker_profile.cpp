// Walker profile JSON and the known-distance fit.
#include "beltnav/device/walker_profile.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QStringList>
#include <cmath>

#include "beltnav/device/json_file.h"
#include "beltnav/device/save_file.h"

namespace beltnav::device {

core::StepLengthSettings WalkerProfile::effectiveStepLength() const {
    core::StepLengthSettings s = step_length;
    if (!speed_adaptive) {
        s.k_per_hz = 0.0;
        s.k_table.clear();
    }
    return s;
}

QJsonArray gainTableToJson(const std::vector<core::GainPoint>& table) {
    QJsonArray out;
    for (const core::GainPoint& g : table)
        out.append(QJsonArray{g.frequency_hz, g.k});
    return out;
}

QJsonObject toJson(const WalkerProfile& p) {
    QJsonObject o;
    o["name"] = p.name;
    o["model"] = p.speed_adaptive ? QStringLiteral("speed-adaptive") : QStringLiteral("fixed-k");
    o["k"] = p.step_length.k;
    o["exponent"] = p.step_length.exponent;
    o["k_per_hz"] = p.step_length.k_per_hz;
    o["reference_frequency_hz"] = p.step_length.reference_frequency_hz;
    if (!p.step_length.k_table.empty())
        o["k_table"] = gainTableToJson(p.step_length.k_table);  // K(f) through the paces
    // K was fitted with this walk-end factor; a profile read back must use the same one.
    o["walk_end_fraction"] = p.step_length.walk_end_fraction;
    o["leg_length_m"] = p.leg_length_m;
    if (!p.fit_note.isEmpty())
        o["fit_note"] = p.fit_note;
    return o;
}

QString validate(const WalkerProfile& p) {
    // Bounds wide enough for any walker, narrow enough to refuse a garbled file: the
    // exponent's are fitExponent()'s grid, K's and k_per_hz's keep steps under metres.
    if (!(p.step_length.k > 0.0) || !(p.step_length.k <= kMaxStepLengthK))
        return QStringLiteral("K must be positive and at most %1").arg(kMaxStepLengthK);
    if (!(p.step_length.exponent >= 0.05 && p.step_length.exponent <= 2.0))
        return QStringLiteral("the exponent p must be in [0.05, 2]");
    if (!(std::abs(p.step_length.k_per_hz) <= kMaxStepLengthK))
        return QStringLiteral("k_per_hz must be within ±%1").arg(kMaxStepLengthK);
    if (!(p.step_length.reference_frequency_hz > 0.0 &&
          p.step_length.reference_frequency_hz <= 10.0))
        return QStringLiteral("the reference step frequency must be in (0, 10] Hz");
    const auto& table = p.step_length.k_table;
    if (table.size() == 1)
        return QStringLiteral("k_table needs two or more points");
    for (std::size_t i = 0; i < table.size(); ++i) {
        if (!(table[i].frequency_hz > 0.0 && table[i].frequency_hz <= 10.0))
            return QStringLiteral("k_table's step frequencies must be in (0, 10] Hz");
        if (i > 0 && !(table[i].frequency_hz > table[i - 1].frequency_hz))
            return QStringLiteral("k_table's step frequencies must rise");
        if (!(table[i].k > 0.0 && table[i].k <= kMaxStepLengthK))
            return QStringLiteral("k_table's K must be positive and at most %1")
                .arg(kMaxStepLengthK);
    }
    if (!(p.step_length.walk_end_fraction > 0.0) || !(p.step_length.walk_end_fraction <= 1.5))
        return QStringLiteral("the walk-end fraction must be in (0, 1.5]");
    if (!(p.leg_length_m > 0.0 && p.leg_length_m <= 3.0))
        return QStringLiteral("the leg length must be in (0, 3] m");
    return {};
}

QString distanceProblem(const core::KnownDistanceWalk& walk) {
    // A K within bounds can still come from a distance no walk of those steps covers (a
    // distance typed in km, a walk of 1 mm): the profile would be valid and every walk after
    // it wrong. Whatever the model, the mean step is the distance over the steps.
    if (walk.steps.empty())
        return {};
    const double mean_m = walk.distance_m / static_cast<double>(walk.steps.size());
    if (mean_m >= kMinMeanStepLength_m && mean_m <= kMaxMeanStepLength_m)
        return {};
    return QStringLiteral(
               "%1 m over %2 steps is %3 m a step, and a step is %4-%5 m: check the "
               "distance and that every step was detected")
        .arg(walk.distance_m, 0, 'g', 4)
        .arg(walk.steps.size())
        .arg(mean_m, 0, 'g', 3)
        .arg(kMinMeanStepLength_m)
        .arg(kMaxMeanStepLength_m);
}

QString fitProblem(const WalkerProfile& fitted) {
    // Steps missed (a loose belt, a dropped stream) or a distance mistyped.
    const QString bad = validate(fitted);
    if (bad.isEmpty())
        return {};
    return QStringLiteral(
               "the fit gives K %1, k_per_hz %2 (%3): the distance walked does not "
               "match the steps counted; check the distance and that every step was "
               "detected")
        .arg(fitted.step_length.k, 0, 'g', 4)
        .arg(fitted.step_length.k_per_hz, 0, 'g', 4)
        .arg(bad);
}

bool fromJson(const QJsonObject& o, WalkerProfile& out, QString* error) {
    auto fail = [error](const QString& why) {
        if (error)
            *error = why;
        return false;
    };
    WalkerProfile p;
    auto number = [&](const char* key, double& field) {
        const QJsonValue v = o.value(QLatin1String(key));
        if (v.isUndefined())
            return true;
        if (!v.isDouble())
            return false;
        field = v.toDouble();
        return true;
    };
    if (o.contains("name")) {
        if (!o.value("name").isString())
            return fail(QStringLiteral("\"name\" is not a string"));
        p.name = o.value("name").toString();
    }
    if (o.contains("model")) {
        const QString m = o.value("model").toString();
        if (m == QLatin1String("speed-adaptive"))
            p.speed_adaptive = true;
        else if (m == QLatin1String("fixed-k"))
            p.speed_adaptive = false;
        else
            return fail(QStringLiteral("unknown model \"%1\"").arg(m));
    }
    for (auto [key, field] :
         {std::pair{"k", &p.step_length.k}, std::pair{"exponent", &p.step_length.exponent},
          std::pair{"k_per_hz", &p.step_length.k_per_hz},
          std::pair{"reference_frequency_hz", &p.step_length.reference_frequency_hz},
          std::pair{"walk_end_fraction", &p.step_length.walk_end_fraction},
          std::pair{"leg_length_m", &p.leg_length_m}}) {
        if (!number(key, *field))
            return fail(QStringLiteral("\"%1\" is not a number").arg(QLatin1String(key)));
    }
    if (o.contains("k_table")) {
        const QJsonValue table = o.value("k_table");
        if (!table.isArray())
            return fail(QStringLiteral("\"k_table\" is not a list of [frequency, K] pairs"));
        for (const QJsonValue& v : table.toArray()) {
            const QJsonArray pair = v.toArray();
            if (!v.isArray() || pair.size() != 2 || !pair[0].isDouble() || !pair[1].isDouble())
                return fail(QStringLiteral("\"k_table\" is not a list of [frequency, K] pairs"));
            p.step_length.k_table.push_back({pair[0].toDouble(), pair[1].toDouble()});
        }
    }
    if (const QString why = validate(p); !why.isEmpty())
        return fail(why);
    p.fit_note = o.value("fit_note").toString();
    out = p;
    return true;
}

const WalkerProfile* WalkerProfileList::find(const QString& name) const {
    for (const auto& p : profiles)
        if (p.name == name)
            return &p;
    return nullptr;
}

void WalkerProfileList::upsert(const WalkerProfile& profile) {
    for (auto& p : profiles) {
        if (p.name == profile.name) {
            p = profile;
            return;
        }
    }
    profiles.push_back(profile);
}

bool saveWalkerProfiles(const WalkerProfileList& list, const QString& path, QString* error) {
    QJsonArray arr;
    for (const auto& p : list.profiles)
        arr.append(toJson(p));
    for (const auto& kept : list.unreadable)
        arr.append(kept);
    QJsonObject root{{"format", "beltnav-walkers"},
                     {"version", 1},
                     {"profiles", arr},
                     {"current", list.current}};
    return saveFile(path, QJsonDocument(root).toJson(), error);
}

std::optional<WalkerProfileList> loadWalkerProfiles(const QString& path, QString* error) {
    QJsonObject root;
    if (!readJsonObjectFile(path, root, error))
        return std::nullopt;
    WalkerProfileList list;
    QStringList skipped;
    for (const QJsonValue& v : root.value("profiles").toArray()) {
        WalkerProfile p;
        QString why;
        if (!v.isObject()) {
            // Not a profile at all (a number, a null): read as {} it would have become a
            // "Default walker". Kept as it is, and named in the message.
            list.unreadable.push_back(v);
            skipped << QStringLiteral("entry %1 skipped: not a profile (a JSON object)")
                           .arg(list.profiles.size() + list.unreadable.size());
        } else if (fromJson(v.toObject(), p, &why)) {
            list.profiles.push_back(p);
        } else {
            list.unreadable.push_back(v.toObject());
            skipped << QStringLiteral("profile \"%1\" skipped: %2")
                           .arg(v.toObject().value("name").toString(), why);
        }
    }
    list.current = root.value("current").toString();
    if (error)
        *error = skipped.join(QStringLiteral("; "));
    return list;
}

namespace {
std::optional<WalkerProfile> fitUnchecked(const WalkerProfile& base,
                                          const std::vector<core::KnownDistanceWalk>& walks,
                                          bool speed_adaptive, bool fit_exponent) {
    std::size_t steps = 0;
    for (const auto& w : walks)
        steps += w.steps.size();
    if (steps == 0)
        return std::nullopt;
    WalkerProfile p = base;
    if (fit_exponent) {
        const core::ExponentFit fit = core::fitExponent(walks, base.step_length);
        if (!std::isfinite(fit.settings.k))
            return std::nullopt;
        p.step_length = fit.settings;
        p.speed_adaptive = false;
        p.fit_note = fit.fitted
                         ? QStringLiteral("K and exponent p = %1 fitted on %2 walk(s), RMS %3 %")
                               .arg(fit.settings.exponent, 0, 'f', 2)
                               .arg(fit.walks_used)
                               .arg(100.0 * fit.rms_relative_error, 0, 'f', 1)
                         : QStringLiteral(
                               "K fitted on %1 walk(s), p kept at %2: the walks' paces are "
                               "too alike to tell p (add a slower or brisker walk)")
                               .arg(fit.walks_used)
                               .arg(fit.settings.exponent, 0, 'f', 2);
        return p;
    }
    if (speed_adaptive) {
        const core::StepLengthFit fit = core::fitStepLength(walks, base.step_length);
        if (!std::isfinite(fit.settings.k))
            return std::nullopt;
        p.step_length = fit.settings;
        p.speed_adaptive = fit.adaptive;
        const QString model =
            fit.tabulated ? QStringLiteral("K(f) through %1 paces").arg(fit.settings.k_table.size())
            : fit.adaptive ? QStringLiteral("K(f)")
                           : QStringLiteral("K");
        p.fit_note = QStringLiteral("%1 fitted on %2 walk(s), RMS %3 m")
                         .arg(model)
                         .arg(fit.walks_used)
                         .arg(fit.rms_residual_m, 0, 'f', 2);
        return p;
    }
    const double k = core::fitK(walks, base.step_length);
    if (!std::isfinite(k))
        return std::nullopt;
    p.step_length.k = k;
    p.step_length.k_per_hz = 0.0;
    p.step_length.k_table.clear();
    p.speed_adaptive = false;
    // Residual of the fitted model on the walks, for the note.
    const core::StepLengthModel model(p.step_length);
    double sq = 0.0;
    for (const auto& w : walks) {
        const double d = core::walkDistance_m(w, model);
        sq += (d - w.distance_m) * (d - w.distance_m);
    }
    p.fit_note = QStringLiteral("K fitted on %1 walk(s), RMS %2 m")
                     .arg(walks.size())
                     .arg(std::sqrt(sq / static_cast<double>(walks.size())), 0, 'f', 2);
    return p;
}

}  // namespace

std::optional<WalkerProfile> fitWalkerProfile(const WalkerProfile& base,
                                              const std::vector<core::KnownDistanceWalk>& walks,
                                              bool speed_adaptive, bool fit_exponent,
                                              QString* why) {
    auto fitted = fitUnchecked(base, walks, speed_adaptive, fit_exponent);
    if (!fitted) {
        if (why)
            *why = QStringLiteral("no steps in the walks");
        return std::nullopt;
    }
    // Refused here, it is never saved where it would later be refused on reading.
    if (const QString problem = fitProblem(*fitted); !problem.isEmpty()) {
        if (why)
            *why = problem;
        return std::nullopt;
    }
    for (std::size_t i = 0; i < walks.size(); ++i) {
        if (const QString problem = distanceProblem(walks[i]); !problem.isEmpty()) {
            if (why)
                *why = QStringLiteral("walk %1: %2").arg(i + 1).arg(problem);
            return std::nullopt;
        }
    }
    return fitted;
}

}  // namespace beltnav::device
