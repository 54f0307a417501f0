// Simulator scenarios, their JSON form and the sample generator: see scenario.h.
#include "beltnav/device/scenario.h"

#include <Eigen/Geometry>
#include <QJsonArray>
#include <QJsonDocument>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "beltnav/device/json_file.h"

namespace beltnav::device {

namespace {

using core::kDegToRad;

const Vec3 kGravityWorld(0.0, 0.0, -core::kStandardGravity_mps2);

void setError(QString* error, const QString& message) {
    if (error != nullptr) {
        *error = message;
    }
}

double smooth(double x) {
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}
double smoothD(double x) {
    return 30.0 * x * x * (x - 1.0) * (x - 1.0);
}
double smoothDd(double x) {
    return 60.0 * x * (2.0 * x - 1.0) * (x - 1.0);
}

// ---- motions -------------------------------------------------------------------------------

class PoseMotion final : public Motion {
  public:
    PoseMotion(std::vector<PoseStep> poses, double transition_s)
        : poses_(std::move(poses)), transition_s_(transition_s) {
        if (poses_.empty()) {
            throw std::invalid_argument("poses scenario: no poses");
        }
        double t = 0.0;
        for (std::size_t i = 0; i < poses_.size(); ++i) {
            if (!(poses_[i].duration_s > 0.0)) {
                throw std::invalid_argument("poses scenario: durations must be positive");
            }
            hold_begin_.push_back(t);
            t += poses_[i].duration_s;
            if (i + 1 < poses_.size()) {
                const Eigen::AngleAxisd rel(poses_[i].world_from_body.transpose() *
                                            poses_[i + 1].world_from_body);
                rotvec_.push_back(rel.angle() * rel.axis());
                t += transition_s_;
            }
        }
        duration_ = t;
    }

    double holdBegin(std::size_t i) const { return hold_begin_[i]; }

    BodyState at(double t_s) const override {
        BodyState b;
        b.t_s = t_s;
        std::size_t i = 0;
        while (i + 1 < poses_.size() && t_s >= hold_begin_[i + 1]) {
            ++i;
        }
        const double hold_end = hold_begin_[i] + poses_[i].duration_s;
        b.world_from_body = poses_[i].world_from_body;
        if (i + 1 < poses_.size() && t_s > hold_end && transition_s_ > 0.0) {
            // A single-axis rotation, so the body rate is Ṡ·r with r fixed in the body.
            const double x = (t_s - hold_end) / transition_s_;
            const Vec3& r = rotvec_[i];
            const double angle = r.norm();
            if (angle > 0.0) {
                b.world_from_body =
                    poses_[i].world_from_body *
                    Eigen::AngleAxisd(smooth(x) * angle, r / angle).toRotationMatrix();
            }
            b.rate_body_radps = smoothD(x) / transition_s_ * r;
            b.angular_accel_body_radps2 = smoothDd(x) / (transition_s_ * transition_s_) * r;
        }
        return b;
    }
    double duration_s() const override { return duration_; }

  private:
    std::vector<PoseStep> poses_;
    double transition_s_;
    std::vector<double> hold_begin_;
    std::vector<Vec3> rotvec_;
    double duration_ = 0.0;
};

class RateTableMotion final : public Motion {
  public:
    struct Piece {
        double t0, rate0, accel, theta0;
    };

    RateTableMotion(const Vec3& axis_body, const std::vector<RateStep>& steps, double accel_dps2,
                    double rest_s)
        : axis_(axis_body.normalized()) {
        if (!(axis_body.norm() > 0.0) || !(accel_dps2 > 0.0) || steps.empty()) {
            throw std::invalid_argument("rate table: needs an axis, an acceleration and steps");
        }
        base_ = Eigen::Quaterniond::FromTwoVectors(axis_, Vec3::UnitZ()).toRotationMatrix();
        const double accel = accel_dps2 * kDegToRad;
        double t = 0.0, rate = 0.0, theta = 0.0;
        auto add = [&](double duration, double target) {
            // Ramp at the table's acceleration, then hold the rate for the rest of `duration`.
            const double ramp = std::min(duration, std::abs(target - rate) / accel);
            const double a = target > rate ? accel : -accel;
            if (ramp > 0.0) {
                pieces_.push_back({t, rate, a, theta});
                theta += rate * ramp + 0.5 * a * ramp * ramp;
                rate += a * ramp;
                t += ramp;
            }
            steady_.emplace_back(t, t + duration - ramp);
            pieces_.push_back({t, rate, 0.0, theta});
            theta += rate * (duration - ramp);
            t += duration - ramp;
        };
        pieces_.push_back({0.0, 0.0, 0.0, 0.0});
        t = rest_s;
        for (const RateStep& s : steps) {
            if (!(s.duration_s > 0.0)) {
                throw std::invalid_argument("rate table: step durations must be positive");
            }
            add(s.duration_s, s.rate_dps * kDegToRad);
            rates_.push_back(s.rate_dps * kDegToRad);
        }
        add(std::max(rest_s, std::abs(rate) / accel), 0.0);
        duration_ = t;
    }

    BodyState at(double t_s) const override {
        auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t_s,
                                   [](double t, const Piece& p) { return t < p.t0; });
        const Piece& p = it == pieces_.begin() ? pieces_.front() : *(it - 1);
        const double tau = std::max(0.0, t_s - p.t0);
        BodyState b;
        b.t_s = t_s;
        const double theta = p.theta0 + p.rate0 * tau + 0.5 * p.accel * tau * tau;
        b.world_from_body = base_ * Eigen::AngleAxisd(theta, axis_).toRotationMatrix();
        b.rate_body_radps = (p.rate0 + p.accel * tau) * axis_;
        b.angular_accel_body_radps2 = p.accel * axis_;
        b.heading_rad =
            core::wrapAngle_rad(std::atan2(b.world_from_body(1, 0), b.world_from_body(0, 0)));
        return b;
    }
    double duration_s() const override { return duration_; }
    const std::vector<std::pair<double, double>>& steady() const { return steady_; }
    const std::vector<double>& rates() const { return rates_; }
    const Vec3& axis() const { return axis_; }

  private:
    Vec3 axis_;
    Mat3 base_;
    std::vector<Piece> pieces_;
    std::vector<std::pair<double, double>> steady_;  // per step, then the final rest
    std::vector<double> rates_;
    double duration_ = 0.0;
};

class WalkMotion final : public Motion {
  public:
    WalkMotion(const Scenario& s)
        : gait_(s.walker, s.path_m, s.stand_start_s), duration_(gait_.end_s() + s.stand_end_s) {}
    BodyState at(double t_s) const override { return gait_.at(t_s); }
    double duration_s() const override { return duration_; }
    const GaitModel& gait() const { return gait_; }

  private:
    GaitModel gait_;
    double duration_;
};

// ---- JSON ----------------------------------------------------------------------------------

struct DoubleField {
    const char* name;
    double SensorErrorSettings::*member;
};
constexpr DoubleField kErrorFields[] = {
    {"accel_scale_error_max", &SensorErrorSettings::accel_scale_error_max},
    {"accel_misalignment_max_rad", &SensorErrorSettings::accel_misalignment_max_rad},
    {"accel_bias_max_mps2", &SensorErrorSettings::accel_bias_max_mps2},
    {"accel_bias_k1_max_mps2PerDegc", &SensorErrorSettings::accel_bias_k1_max_mps2PerDegc},
    {"accel_bias_k2_max_mps2PerDegc2", &SensorErrorSettings::accel_bias_k2_max_mps2PerDegc2},
    {"accel_noise_mps2", &SensorErrorSettings::accel_noise_mps2},
    {"gyro_scale_error_max", &SensorErrorSettings::gyro_scale_error_max},
    {"gyro_misalignment_max_rad", &SensorErrorSettings::gyro_misalignment_max_rad},
    {"gyro_bias_min_radps", &SensorErrorSettings::gyro_bias_min_radps},
    {"gyro_bias_max_radps", &SensorErrorSettings::gyro_bias_max_radps},
    {"gyro_bias_k1_max_radpsPerDegc", &SensorErrorSettings::gyro_bias_k1_max_radpsPerDegc},
    {"gyro_bias_k2_max_radpsPerDegc2", &SensorErrorSettings::gyro_bias_k2_max_radpsPerDegc2},
    {"gyro_noise_radps", &SensorErrorSettings::gyro_noise_radps},
    {"reference_temperature_degc", &SensorErrorSettings::reference_temperature_degc},
    {"temperature_noise_degc", &SensorErrorSettings::temperature_noise_degc},
    {"sample_jitter_s", &SensorErrorSettings::sample_jitter_s},
    {"sample_loss_probability", &SensorErrorSettings::sample_loss_probability},
};

struct WalkerField {
    const char* name;
    double WalkerSettings::*member;
};
constexpr WalkerField kWalkerFields[] = {
    {"leg_length_m", &WalkerSettings::leg_length_m},
    {"speed_mps", &WalkerSettings::speed_mps},
    {"step_length_m", &WalkerSettings::step_length_m},
    {"step_length_coeff", &WalkerSettings::step_length_coeff},
    {"step_length_exponent", &WalkerSettings::step_length_exponent},
    {"step_asymmetry", &WalkerSettings::step_asymmetry},
    {"transition_fraction", &WalkerSettings::transition_fraction},
    {"initiation_step_fraction", &WalkerSettings::initiation_step_fraction},
    {"stopping_step_fraction", &WalkerSettings::stopping_step_fraction},
    {"lateral_sway_m", &WalkerSettings::lateral_sway_m},
    {"pelvis_yaw_deg", &WalkerSettings::pelvis_yaw_deg},
    {"pelvis_roll_deg", &WalkerSettings::pelvis_roll_deg},
    {"pelvis_pitch_deg", &WalkerSettings::pelvis_pitch_deg},
    {"step_width_m", &WalkerSettings::step_width_m},
    {"turn_steps", &WalkerSettings::turn_steps},
    {"max_turn_rate_dps", &WalkerSettings::max_turn_rate_dps},
    {"loading_dip_m", &WalkerSettings::loading_dip_m},
    {"loading_dip_width_s", &WalkerSettings::loading_dip_width_s},
    {"loading_dip_delay_s", &WalkerSettings::loading_dip_delay_s},
};

const char* kindName(ScenarioKind kind) {
    switch (kind) {
        case ScenarioKind::Poses:
            return "poses";
        case ScenarioKind::RateTable:
            return "rate_table";
        case ScenarioKind::Walk:
            break;
    }
    return "walk";
}

bool isRotation(const Mat3& m) {
    return (m.transpose() * m - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
           m.determinant() > 0.0;
}

/// A rotation as {"matrix": rows} | {"euler_deg": [roll, pitch, yaw]} (R = Rz·Ry·Rx) |
/// {"quaternion": [w, x, y, z]} | {"up": "+x"} (the pose with that body axis up).
bool rotationFromJson(const QJsonValue& value, Mat3& out, QString* error) {
    const QJsonObject o = value.toObject();
    if (o.contains("matrix")) {
        Mat3 m;
        if (!mat3FromJson(o["matrix"], m) || !isRotation(m)) {
            setError(error, QStringLiteral("rotation matrix is not a proper rotation"));
            return false;
        }
        out = m;
        return true;
    }
    Vec3 v;
    if (vec3FromJson(o["euler_deg"], v)) {
        out = (Eigen::AngleAxisd(v.z() * kDegToRad, Vec3::UnitZ()) *
               Eigen::AngleAxisd(v.y() * kDegToRad, Vec3::UnitY()) *
               Eigen::AngleAxisd(v.x() * kDegToRad, Vec3::UnitX()))
                  .toRotationMatrix();
        return true;
    }
    const QJsonArray q = o["quaternion"].toArray();
    if (q.size() == 4) {
        Eigen::Quaterniond quat(q[0].toDouble(), q[1].toDouble(), q[2].toDouble(), q[3].toDouble());
        if (!(quat.norm() > 1e-9)) {
            setError(error, QStringLiteral("quaternion has zero length"));
            return false;
        }
        out = quat.normalized().toRotationMatrix();
        return true;
    }
    const QString up = o["up"].toString();
    if (up.size() == 2 && (up[0] == '+' || up[0] == '-') && QStringLiteral("xyz").contains(up[1])) {
        out = poseWithAxisUp(static_cast<int>(QStringLiteral("xyz").indexOf(up[1])),
                             up[0] == '+' ? 1 : -1);
        return true;
    }
    setError(error, QStringLiteral("rotation needs matrix, euler_deg, quaternion or up"));
    return false;
}

QJsonObject rotationToJson(const Mat3& m) {
    QJsonObject o;
    o["matrix"] = mat3ToJson(m);
    return o;
}

}  // namespace

// ---- presets -------------------------------------------------------------------------------

Mat3 poseWithAxisUp(int axis, int sign) {
    // Fixed choices, so a pose name always means the same rotation.
    const double q = 0.5 * core::kPi;
    switch (axis * 2 + (sign > 0 ? 0 : 1)) {
        case 0:  // +x up
            return Eigen::AngleAxisd(-q, Vec3::UnitY()).toRotationMatrix();
        case 1:
            return Eigen::AngleAxisd(q, Vec3::UnitY()).toRotationMatrix();
        case 2:  // +y up
            return Eigen::AngleAxisd(q, Vec3::UnitX()).toRotationMatrix();
        case 3:
            return Eigen::AngleAxisd(-q, Vec3::UnitX()).toRotationMatrix();
        case 4:  // +z up
            return Mat3::Identity();
        default:
            return Eigen::AngleAxisd(2.0 * q, Vec3::UnitX()).toRotationMatrix();
    }
}

std::vector<PoseStep> sixPoses(double duration_s) {
    std::vector<PoseStep> poses;
    const char* names[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    for (int i = 0; i < 6; ++i) {
        poses.push_back({poseWithAxisUp(i / 2, i % 2 == 0 ? 1 : -1), duration_s, names[i]});
    }
    return poses;
}

Scenario straightWalkScenario(double length_m, std::uint64_t seed) {
    Scenario s;
    s.name = "straight walk";
    s.kind = ScenarioKind::Walk;
    s.seed = seed;
    s.path_m = {Vec2(0.0, 0.0), Vec2(length_m, 0.0)};
    return s;
}

Scenario rectangleWalkScenario(double width_m, double height_m, std::uint64_t seed) {
    Scenario s = straightWalkScenario(0.0, seed);
    s.name = "rectangle walk";
    s.path_m = {Vec2(0.0, 0.0), Vec2(width_m, 0.0), Vec2(width_m, height_m), Vec2(0.0, height_m),
                Vec2(0.0, 0.0)};
    return s;
}

// ---- scenario JSON -------------------------------------------------------------------------

QJsonObject toJson(const Scenario& s) {
    QJsonObject o;
    o["name"] = QString::fromStdString(s.name);
    o["kind"] = QString::fromLatin1(kindName(s.kind));
    o["rate_hz"] = s.rate_hz;
    o["seed"] = QString::number(s.seed);
    QJsonObject errors;
    errors["preset"] = QString::fromStdString(s.error_preset);
    for (const auto& f : kErrorFields) {
        errors[QString::fromLatin1(f.name)] = s.errors.*f.member;
    }
    o["errors"] = errors;
    if (s.unit_errors) {
        o["unit_errors"] = toJson(*s.unit_errors);
    }
    o["temperature"] = toJson(s.temperature);
    QJsonObject mount;
    mount["body_from_sensor"] = rotationToJson(s.body_from_sensor);
    mount["offset_m"] = vec3ToJson(s.mount_offset_m);
    o["mount"] = mount;
    o["truth_rate_hz"] = s.truth_rate_hz;
    switch (s.kind) {
        case ScenarioKind::Poses: {
            QJsonArray poses;
            for (const PoseStep& p : s.poses) {
                QJsonObject po;
                po["rotation"] = rotationToJson(p.world_from_body);
                po["duration_s"] = p.duration_s;
                po["label"] = QString::fromStdString(p.label);
                poses.append(po);
            }
            o["poses"] = poses;
            o["pose_transition_s"] = s.pose_transition_s;
            break;
        }
        case ScenarioKind::RateTable: {
            QJsonObject table;
            table["axis"] = vec3ToJson(s.rate_axis_body);
            table["accel_dps2"] = s.rate_accel_dps2;
            table["rest_s"] = s.rate_rest_s;
            QJsonArray steps;
            for (const RateStep& r : s.rate_steps) {
                steps.append(QJsonObject{{"rate_dps", r.rate_dps}, {"duration_s", r.duration_s}});
            }
            table["steps"] = steps;
            o["rate_table"] = table;
            break;
        }
        case ScenarioKind::Walk: {
            QJsonObject walker;
            for (const auto& f : kWalkerFields) {
                walker[QString::fromLatin1(f.name)] = s.walker.*f.member;
            }
            walker["first_step_right"] = s.walker.first_step_right;
            o["walker"] = walker;
            QJsonArray path;
            for (const Vec2& p : s.path_m) {
                path.append(QJsonArray{p.x(), p.y()});
            }
            o["path_m"] = path;
            o["stand_start_s"] = s.stand_start_s;
            o["stand_end_s"] = s.stand_end_s;
            break;
        }
    }
    return o;
}

namespace {
// What a disk and a replay can take: a day at 10 kHz is 864 M samples (the module itself
// streams at 50, 100 or 200 Hz).
QString rateProblem(const Scenario& s) {
    if (!(s.rate_hz >= 1.0 && s.rate_hz <= kMaxScenarioRateHz))
        return QStringLiteral("rate_hz must be 1 to %1 Hz").arg(kMaxScenarioRateHz);
    if (!(s.truth_rate_hz >= 0.01 && s.truth_rate_hz <= kMaxScenarioRateHz))
        return QStringLiteral("truth_rate_hz must be 0.01 to %1 Hz").arg(kMaxScenarioRateHz);
    return {};
}
}  // namespace

bool fromJson(const QJsonObject& o, Scenario& scenario, QString* error) {
    Scenario s;
    s.name = o["name"].toString(QString::fromStdString(s.name)).toStdString();
    const QString kind = o["kind"].toString();
    if (kind == "poses" || kind == "still") {
        s.kind = ScenarioKind::Poses;
    } else if (kind == "rate_table") {
        s.kind = ScenarioKind::RateTable;
    } else if (kind == "walk") {
        s.kind = ScenarioKind::Walk;
    } else {
        setError(error, QStringLiteral("scenario kind must be poses, rate_table or walk"));
        return false;
    }
    s.rate_hz = o["rate_hz"].toDouble(s.rate_hz);
    s.truth_rate_hz = o["truth_rate_hz"].toDouble(s.truth_rate_hz);
    if (const QString why = rateProblem(s); !why.isEmpty()) {
        setError(error, why);
        return false;
    }
    if (o["seed"].isString()) {
        bool ok = false;
        s.seed = o["seed"].toString().toULongLong(&ok);
        if (!ok) {
            setError(error, QStringLiteral("seed is not an unsigned integer"));
            return false;
        }
    } else if (o.contains("seed")) {
        const double seed = o["seed"].toDouble(-1.0);
        // Exact in a double up to 2^53; larger seeds are written as strings (toJson does).
        if (!(seed >= 0.0 && seed <= 9007199254740992.0 && seed == std::floor(seed))) {
            setError(error, QStringLiteral("seed must be a whole number 0 to 2^53, or a string"));
            return false;
        }
        s.seed = static_cast<std::uint64_t>(seed);
    }

    const QJsonValue errors = o["errors"];
    const QString preset =
        errors.isString() ? errors.toString() : errors.toObject()["preset"].toString("typical");
    if (preset == "perfect") {
        s.errors = SensorErrorSettings::perfect();
    } else if (preset == "typical") {
        s.errors = SensorErrorSettings::typicalLowCost();
    } else {
        setError(error, QStringLiteral("unknown error preset '%1'").arg(preset));
        return false;
    }
    s.error_preset = preset.toStdString();
    const QJsonObject overrides = errors.toObject();
    for (const auto& f : kErrorFields) {
        s.errors.*f.member = overrides[QString::fromLatin1(f.name)].toDouble(s.errors.*f.member);
    }
    if (o.contains("unit_errors")) {
        ImuErrors unit;
        if (!fromJson(o["unit_errors"].toObject(), unit, error)) {
            return false;
        }
        s.unit_errors = unit;
    }
    if (o.contains("temperature") && !fromJson(o["temperature"].toObject(), s.temperature, error)) {
        return false;
    }
    const QJsonObject mount = o["mount"].toObject();
    if (mount.contains("body_from_sensor") &&
        !rotationFromJson(mount["body_from_sensor"], s.body_from_sensor, error)) {
        return false;
    }
    if (mount.contains("offset_m") && !vec3FromJson(mount["offset_m"], s.mount_offset_m)) {
        setError(error, QStringLiteral("mount offset_m must be [x, y, z]"));
        return false;
    }

    for (const QJsonValue& v : o["poses"].toArray()) {
        const QJsonObject po = v.toObject();
        PoseStep p;
        const QJsonValue rotation = po.contains("rotation") ? po["rotation"] : QJsonValue(po);
        if (!rotationFromJson(rotation, p.world_from_body, error)) {
            return false;
        }
        p.duration_s = po["duration_s"].toDouble(p.duration_s);
        p.label = po["label"].toString(po["up"].toString()).toStdString();
        s.poses.push_back(p);
    }
    s.pose_transition_s = o["pose_transition_s"].toDouble(s.pose_transition_s);

    const QJsonObject table = o["rate_table"].toObject();
    if (table.contains("axis") && !vec3FromJson(table["axis"], s.rate_axis_body)) {
        setError(error, QStringLiteral("rate_table axis must be [x, y, z]"));
        return false;
    }
    s.rate_accel_dps2 = table["accel_dps2"].toDouble(s.rate_accel_dps2);
    s.rate_rest_s = table["rest_s"].toDouble(s.rate_rest_s);
    for (const QJsonValue& v : table["steps"].toArray()) {
        const QJsonObject so = v.toObject();
        s.rate_steps.push_back({so["rate_dps"].toDouble(), so["duration_s"].toDouble(10.0)});
    }

    const QJsonObject walker = o["walker"].toObject();
    for (const auto& f : kWalkerFields) {
        s.walker.*f.member = walker[QString::fromLatin1(f.name)].toDouble(s.walker.*f.member);
    }
    s.walker.first_step_right = walker["first_step_right"].toBool(s.walker.first_step_right);
    for (const QJsonValue& v : o["path_m"].toArray()) {
        const QJsonArray p = v.toArray();
        if (p.size() != 2) {
            setError(error, QStringLiteral("path_m points must be [x, y]"));
            return false;
        }
        if (!p[0].isDouble() || !p[1].isDouble()) {
            setError(error, QStringLiteral("path_m points must be [x, y] numbers"));
            return false;
        }
        s.path_m.emplace_back(p[0].toDouble(), p[1].toDouble());
    }
    s.stand_start_s = o["stand_start_s"].toDouble(s.stand_start_s);
    s.stand_end_s = o["stand_end_s"].toDouble(s.stand_end_s);
    if (const QString why = validateScenario(s); !why.isEmpty()) {
        setError(error, why);
        return false;
    }
    scenario = std::move(s);
    return true;
}

QString validateScenario(const Scenario& s) {
    const auto bad = [](double v, double lo, double hi) { return !(v >= lo && v <= hi); };
    if (const QString why = rateProblem(s); !why.isEmpty())
        return why;
    if (bad(s.errors.sample_loss_probability, 0.0, 0.5))
        return QStringLiteral("errors.sample_loss_probability must be in [0, 0.5]");
    for (const auto& f : kErrorFields)
        if (!std::isfinite(s.errors.*f.member))
            return QStringLiteral("errors.%1 must be a finite number").arg(QLatin1String(f.name));
    for (const auto& f : kWalkerFields)
        if (!std::isfinite(s.walker.*f.member))
            return QStringLiteral("walker.%1 must be a finite number").arg(QLatin1String(f.name));
    if (bad(s.pose_transition_s, 0.0, kMaxScenarioDurationS) ||
        bad(s.rate_rest_s, 0.0, kMaxScenarioDurationS) ||
        bad(s.stand_start_s, 0.0, kMaxScenarioDurationS) ||
        bad(s.stand_end_s, 0.0, kMaxScenarioDurationS))
        return QStringLiteral("transition, rest and stand times must be 0 to %1 s")
            .arg(kMaxScenarioDurationS);
    // How long the recording runs, roughly: what would fill a disk is refused here.
    double duration_s = 0.0;
    switch (s.kind) {
        case ScenarioKind::Poses:
            for (const PoseStep& p : s.poses) {
                if (bad(p.duration_s, 0.0, kMaxScenarioDurationS))
                    return QStringLiteral("pose duration_s must be 0 to %1 s")
                        .arg(kMaxScenarioDurationS);
                duration_s += p.duration_s + s.pose_transition_s;
            }
            break;
        case ScenarioKind::RateTable:
            for (const RateStep& r : s.rate_steps) {
                if (bad(r.duration_s, 0.0, kMaxScenarioDurationS) || !std::isfinite(r.rate_dps))
                    return QStringLiteral(
                               "rate_table steps need a finite rate_dps and a "
                               "duration_s of 0 to %1 s")
                        .arg(kMaxScenarioDurationS);
                duration_s += r.duration_s + s.rate_rest_s;
            }
            break;
        case ScenarioKind::Walk: {
            // The gait model's own bounds (device/src/gait_model.cpp), said here first.
            if (!(s.walker.speed_mps > 0.05 && s.walker.speed_mps < 4.0))
                return QStringLiteral("walker.speed_mps must be above 0.05 and below 4 m/s");
            if (!(s.walker.leg_length_m > 0.3 && s.walker.leg_length_m < 2.0))
                return QStringLiteral("walker.leg_length_m must be above 0.3 and below 2 m");
            if (!(s.walker.transition_fraction > 0.0 && s.walker.transition_fraction <= 0.8))
                return QStringLiteral("walker.transition_fraction must be in (0, 0.8]");
            if (!(s.walker.loading_dip_m < 0.05))
                return QStringLiteral(
                    "walker.loading_dip_m must be below 0.05 m (negative: the speed law)");
            if (!(s.walker.loading_dip_width_s >= 0.01 && s.walker.loading_dip_width_s <= 0.2))
                return QStringLiteral("walker.loading_dip_width_s must be 0.01-0.2 s");
            if (!(std::abs(s.walker.loading_dip_delay_s) <= 0.2))
                return QStringLiteral("walker.loading_dip_delay_s must be within 0.2 s");
            double length_m = 0.0;
            for (std::size_t i = 1; i < s.path_m.size(); ++i)
                length_m += (s.path_m[i] - s.path_m[i - 1]).norm();
            if (!std::isfinite(length_m))
                return QStringLiteral("path_m must hold finite points");
            duration_s = s.stand_start_s + s.stand_end_s + length_m / s.walker.speed_mps;
            break;
        }
    }
    if (!(duration_s <= kMaxScenarioDurationS))
        return QStringLiteral("the scenario would run %1 h; at most %2 h")
            .arg(duration_s / 3600.0, 0, 'f', 1)
            .arg(kMaxScenarioDurationS / 3600.0, 0, 'f', 0);
    return {};
}

bool loadScenario(const QString& path, Scenario& scenario, QString* error) {
    QJsonObject object;
    return readJsonObjectFile(path, object, error) && fromJson(object, scenario, error);
}

bool saveScenario(const Scenario& scenario, const QString& path, QString* error) {
    return writeJsonObjectFile(path, toJson(scenario), error);
}

// ---- simulator -----------------------------------------------------------------------------

namespace {

std::unique_ptr<Motion> makeMotion(const Scenario& s) {
    switch (s.kind) {
        case ScenarioKind::Poses:
            return std::make_unique<PoseMotion>(s.poses, s.pose_transition_s);
        case ScenarioKind::RateTable:
            return std::make_unique<RateTableMotion>(s.rate_axis_body, s.rate_steps,
                                                     s.rate_accel_dps2, s.rate_rest_s);
        case ScenarioKind::Walk:
            break;
    }
    return std::make_unique<WalkMotion>(s);
}

ImuErrors unitErrorsOf(const Scenario& s) {
    if (!(s.rate_hz > 0.0)) {
        throw std::invalid_argument("scenario: rate_hz must be positive");
    }
    if (!isRotation(s.body_from_sensor)) {
        throw std::invalid_argument("scenario: body_from_sensor is not a rotation");
    }
    return s.unit_errors ? *s.unit_errors : drawImuErrors(s.errors, deriveSeed(s.seed, 0));
}

}  // namespace

ScenarioSimulator::ScenarioSimulator(const Scenario& scenario)
    : scenario_(scenario),
      motion_(makeMotion(scenario)),
      errors_(unitErrorsOf(scenario), deriveSeed(scenario.seed, 1)),
      clock_(scenario.rate_hz, scenario.errors.sample_jitter_s,
             scenario.errors.sample_loss_probability, deriveSeed(scenario.seed, 2)) {
    if (scenario.kind == ScenarioKind::Walk) {
        gait_ = &static_cast<const WalkMotion*>(motion_.get())->gait();
    }
    const Mat3& rbs = scenario.body_from_sensor;
    auto steadySegment = [&](std::string label, double begin, double end, const Mat3& r_wb,
                             const Vec3& rate_body) {
        const Vec3& r = scenario.mount_offset_m;
        const Vec3 f_body =
            r_wb.transpose() * (-kGravityWorld) + rate_body.cross(rate_body.cross(r));
        segments_.push_back(
            {std::move(label), begin, end, rbs.transpose() * f_body, rbs.transpose() * rate_body});
    };
    if (scenario.kind == ScenarioKind::Poses) {
        const auto* poses = static_cast<const PoseMotion*>(motion_.get());
        for (std::size_t i = 0; i < scenario.poses.size(); ++i) {
            const PoseStep& p = scenario.poses[i];
            const double begin = poses->holdBegin(i);
            steadySegment(p.label.empty() ? "pose " + std::to_string(i) : p.label, begin,
                          begin + p.duration_s, p.world_from_body, Vec3::Zero());
        }
    } else if (scenario.kind == ScenarioKind::RateTable) {
        const auto* table = static_cast<const RateTableMotion*>(motion_.get());
        const Mat3 base = table->at(0.0).world_from_body;
        for (std::size_t i = 0; i < table->rates().size(); ++i) {
            const auto [begin, end] = table->steady()[i];
            // Rotation about the vertical axis leaves gravity fixed in the body frame.
            steadySegment("rate " + std::to_string(i), begin, end, base,
                          table->rates()[i] * table->axis());
        }
    }
}

ScenarioSimulator::~ScenarioSimulator() = default;

void ScenarioSimulator::reset() {
    errors_.reset();
    clock_.reset();
    diagnostics_ = {};
    last_truth_ = {};
}

double ScenarioSimulator::duration_s() const {
    return motion_->duration_s();
}

SensorTruth ScenarioSimulator::truthAt(double t_s) const {
    SensorTruth out;
    out.t_s = t_s;
    out.body = motion_->at(t_s);
    const BodyState& b = out.body;
    const Vec3& r = scenario_.mount_offset_m;
    // Rigid lever arm: the sensor sees a + α×r + ω×(ω×r) besides the pelvis acceleration.
    const Vec3 f_body = b.world_from_body.transpose() * (b.acceleration_mps2 - kGravityWorld) +
                        b.angular_accel_body_radps2.cross(r) +
                        b.rate_body_radps.cross(b.rate_body_radps.cross(r));
    out.specific_force_mps2 = scenario_.body_from_sensor.transpose() * f_body;
    out.rate_radps = scenario_.body_from_sensor.transpose() * b.rate_body_radps;
    out.temperature_degc = scenario_.temperature.at_degc(t_s);
    return out;
}

bool ScenarioSimulator::next(core::RawSample& out) {
    const double end = motion_->duration_s();
    while (diagnostics_.t_s <= end) {
        const SampleClock::Tick tick = clock_.next();
        if (tick.t_s > end) {
            diagnostics_.t_s = tick.t_s;  // stays past the end: next() keeps returning false
            return false;
        }
        const SensorTruth truth = truthAt(tick.t_s);
        // Measured even when lost, so losses do not shift the noise sequence.
        const core::RawSample raw = errors_.measure(tick.t_s, truth.specific_force_mps2,
                                                    truth.rate_radps, truth.temperature_degc);
        diagnostics_.t_s = tick.t_s;
        diagnostics_.accel_saturated = errors_.diagnostics().accel_saturated;
        diagnostics_.gyro_saturated = errors_.diagnostics().gyro_saturated;
        if (tick.dropped) {
            ++diagnostics_.samples_dropped;
            continue;
        }
        ++diagnostics_.samples_emitted;
        out = raw;
        last_truth_ = truth;
        return true;
    }
    return false;
}

Truth ScenarioSimulator::truth() const {
    Truth t;
    t.scenario_name = scenario_.name;
    t.kind = kindName(scenario_.kind);
    t.rate_hz = scenario_.rate_hz;
    t.seed = scenario_.seed;
    t.duration_s = duration_s();
    t.calibration = errors_.errors();
    t.temperature = scenario_.temperature;
    t.body_from_sensor = scenario_.body_from_sensor;
    t.mount_offset_m = scenario_.mount_offset_m;
    t.segments = segments_;
    if (gait_ != nullptr) {
        t.steps = gait_->steps();
        t.distance_m = gait_->diagnostics().distance_m;
        t.step_length_m = gait_->diagnostics().step_length_m;
        t.step_frequency_hz = gait_->diagnostics().step_frequency_hz;
    }
    const double dt = 1.0 / scenario_.truth_rate_hz;
    const auto count = static_cast<std::int64_t>(std::floor(t.duration_s / dt + 1e-9)) + 1;
    t.trajectory.reserve(static_cast<std::size_t>(count));
    for (std::int64_t i = 0; i < count; ++i) {
        const BodyState b = motion_->at(static_cast<double>(i) * dt);
        t.trajectory.push_back({b.t_s, b.position_m, b.heading_rad,
                                std::atan2(b.world_from_body(1, 0), b.world_from_body(0, 0))});
    }
    return t;
}

}  // namespace beltnav::device
