// Walker profiles: who is walking and their step-length model (fixed K or the speed-adaptive
// K(f)), kept as a JSON file, and the fit of a profile from walks of known distance.
#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <QString>
#include <optional>
#include <vector>

#include "beltnav/core/step_length.h"

namespace beltnav::device {

/// Largest K (and |k_per_hz|) a walker profile may hold: K·(a_max − a_min)^p stays a step
/// length for any p in [0.05, 2] only well below it.
inline constexpr double kMaxStepLengthK = 10.0;
/// A walk of known distance whose mean step (distance / steps) is outside this range (m) is
/// refused by fitWalkerProfile(): a shuffle's steps are 0.1-0.3 m, a sprinter's about 2.5 m.
inline constexpr double kMinMeanStepLength_m = 0.05;
inline constexpr double kMaxMeanStepLength_m = 3.0;

struct WalkerProfile {
    QString name = QStringLiteral("Default walker");
    /// false: fixed K (step_length.k_per_hz is ignored and used as 0).
    bool speed_adaptive = false;
    core::StepLengthSettings step_length;
    double leg_length_m = 0.90;  ///< hip height standing (for people; the model does not use it)
    /// How the model was obtained, for people ("fitted on 2 walks, RMS 0.31 m").
    QString fit_note;

    /// The step-length settings the pipeline uses (k_per_hz = 0 and no k_table unless speed
    /// adaptive).
    core::StepLengthSettings effectiveStepLength() const;
};

QJsonObject toJson(const WalkerProfile& profile);
/// A tabulated K(f) (StepLengthSettings::k_table) as profiles hold it: [[step frequency (Hz),
/// K], ...]. Also what `beltnav-cli` prints.
QJsonArray gainTableToJson(const std::vector<core::GainPoint>& table);
/// Empty when `profile` may be saved and used; else why not (K or |k_per_hz| beyond
/// kMaxStepLengthK, p outside [0.05, 2], a reference frequency, walk-end fraction or leg
/// length out of range).
QString validate(const WalkerProfile& profile);
/// validate() for a profile just fitted from walks of known distance: empty when usable, else
/// a sentence for the operator (a K out of bounds means the distance and the steps disagree).
QString fitProblem(const WalkerProfile& fitted);
/// Empty when `walk`'s distance can be walked in its steps, else a sentence for the operator
/// (the mean step is outside [kMinMeanStepLength_m, kMaxMeanStepLength_m]).
QString distanceProblem(const core::KnownDistanceWalk& walk);
/// Missing fields keep their defaults; false with a message for a wrong type or a value
/// validate() refuses.
bool fromJson(const QJsonObject& object, WalkerProfile& profile, QString* error = nullptr);

/// {"profiles": [...], "current": name} on disk.
struct WalkerProfileList {
    std::vector<WalkerProfile> profiles;
    QString current;
    /// Entries of the file that could not be read (loadWalkerProfiles says why). They are
    /// written back unchanged, so a profile no version can read is never lost by a save (nor
    /// an entry that is no object at all).
    std::vector<QJsonValue> unreadable;
    const WalkerProfile* find(const QString& name) const;
    /// Replaces the profile of the same name or appends it.
    void upsert(const WalkerProfile& profile);
};
bool saveWalkerProfiles(const WalkerProfileList& list, const QString& path,
                        QString* error = nullptr);
/// nullopt (and `error`) when the file cannot be read or is no JSON object. Otherwise the
/// profiles it holds; a profile that cannot be read is kept aside in `unreadable` and named
/// in `error` (empty when every profile was read).
std::optional<WalkerProfileList> loadWalkerProfiles(const QString& path, QString* error = nullptr);

/// Fits `base`'s model from known-distance walks: fixed K (core::fitK) unless
/// `speed_adaptive` and the walks span enough speeds (core::fitStepLength), or with
/// `fit_exponent` a fixed K and the exponent when the walks differ enough in pace
/// (core::fitExponent; else K alone at base's exponent, and the note says why). Returns
/// nullopt, and `why`, when no walk has steps, the fitted model fails validate() (the
/// distance does not match the steps), or a walk's mean step is outside
/// [kMinMeanStepLength_m, kMaxMeanStepLength_m].
std::optional<WalkerProfile> fitWalkerProfile(const WalkerProfile& base,
                                              const std::vector<core::KnownDistanceWalk>& walks,
                                              bool speed_adaptive, bool fit_exponent = false,
                                              QString* why = nullptr);

}  // namespace beltnav::device
