// Ground-truth records of the simulator and their JSON form: see truth.h.
#include "beltnav/device/truth.h"

#include <Eigen/LU>
#include <QJsonDocument>

#include "beltnav/device/json_file.h"

namespace beltnav::device {

namespace {

void setError(QString* error, const QString& message) {
    if (error != nullptr) {
        *error = message;
    }
}

QString footName(Foot foot) {
    return foot == Foot::Left ? QStringLiteral("left") : "right";
}

QJsonObject sensorToJson(const SensorErrors& e, double lsb_scale, const char* unit) {
    QJsonObject o;
    o["unit"] = QString::fromLatin1(unit);
    o["lsb_scale"] = lsb_scale;
    o["scale"] = vec3ToJson(e.scale);
    o["misalignment"] = mat3ToJson(e.misalignment);
    o["A"] = mat3ToJson(e.A());
    o["bias_k0"] = vec3ToJson(e.bias.k0);
    o["bias_k1_per_degc"] = vec3ToJson(e.bias.k1);
    o["bias_k2_per_degc2"] = vec3ToJson(e.bias.k2);
    o["noise_std"] = e.noise_std;
    return o;
}

bool sensorFromJson(const QJsonObject& o, SensorErrors& e, QString* error) {
    SensorErrors r;
    if (!vec3FromJson(o["scale"], r.scale) || !mat3FromJson(o["misalignment"], r.misalignment) ||
        !vec3FromJson(o["bias_k0"], r.bias.k0) || !vec3FromJson(o["bias_k1_per_degc"], r.bias.k1) ||
        !vec3FromJson(o["bias_k2_per_degc2"], r.bias.k2)) {
        setError(error, QStringLiteral("sensor errors need scale, misalignment, bias_k0..k2"));
        return false;
    }
    r.noise_std = o["noise_std"].toDouble(0.0);
    e = r;
    return true;
}

}  // namespace

QJsonArray vec3ToJson(const Vec3& v) {
    return QJsonArray{v.x(), v.y(), v.z()};
}

bool vec3FromJson(const QJsonValue& value, Vec3& out) {
    const QJsonArray a = value.toArray();
    if (a.size() != 3 || !a[0].isDouble() || !a[1].isDouble() || !a[2].isDouble()) {
        return false;
    }
    out = Vec3(a[0].toDouble(), a[1].toDouble(), a[2].toDouble());
    return true;
}

QJsonArray mat3ToJson(const Mat3& m) {
    QJsonArray rows;
    for (int r = 0; r < 3; ++r) {
        rows.append(vec3ToJson(m.row(r).transpose()));
    }
    return rows;
}

bool mat3FromJson(const QJsonValue& value, Mat3& out) {
    const QJsonArray rows = value.toArray();
    if (rows.size() != 3) {
        return false;
    }
    Mat3 m;
    for (int r = 0; r < 3; ++r) {
        Vec3 row;
        if (!vec3FromJson(rows[r], row)) {
            return false;
        }
        m.row(r) = row.transpose();
    }
    out = m;
    return true;
}

QJsonObject toJson(const ImuErrors& errors) {
    QJsonObject o;
    o["model"] =
        QStringLiteral("V = A*u + k0 + k1*tau + k2*tau^2, tau = T - T_ref, V = raw*lsb_scale");
    o["reference_temperature_degc"] = errors.reference_temperature_degc;
    o["temperature_noise_degc"] = errors.temperature_noise_degc;
    o["accel"] = sensorToJson(errors.accel, kAccelScale_mps2PerLsb, "m/s^2");
    o["gyro"] = sensorToJson(errors.gyro, kGyroScale_radpsPerLsb, "rad/s");
    return o;
}

bool fromJson(const QJsonObject& o, ImuErrors& errors, QString* error) {
    ImuErrors r;
    if (!sensorFromJson(o["accel"].toObject(), r.accel, error) ||
        !sensorFromJson(o["gyro"].toObject(), r.gyro, error)) {
        return false;
    }
    r.reference_temperature_degc = o["reference_temperature_degc"].toDouble(25.0);
    r.temperature_noise_degc = o["temperature_noise_degc"].toDouble(0.0);
    errors = r;
    return true;
}

QJsonObject toJson(const TemperatureProfile& p) {
    QJsonObject o;
    o["ambient_degc"] = p.ambient_degc;
    o["operating_degc"] = p.operating_degc;
    o["time_constant_s"] = p.time_constant_s;
    o["power_on_s"] = p.power_on_s;
    return o;
}

bool fromJson(const QJsonObject& o, TemperatureProfile& p, QString* error) {
    TemperatureProfile r;
    r.ambient_degc = o["ambient_degc"].toDouble(r.ambient_degc);
    r.operating_degc = o["operating_degc"].toDouble(r.operating_degc);
    r.time_constant_s = o["time_constant_s"].toDouble(r.time_constant_s);
    r.power_on_s = o["power_on_s"].toDouble(r.power_on_s);
    if (!(r.time_constant_s >= 0.0)) {
        setError(error, QStringLiteral("temperature time_constant_s must be >= 0"));
        return false;
    }
    p = r;
    return true;
}

QJsonObject toJson(const Truth& t) {
    QJsonObject o;
    o["scenario"] = QString::fromStdString(t.scenario_name);
    o["kind"] = QString::fromStdString(t.kind);
    o["rate_hz"] = t.rate_hz;
    o["seed"] = QString::number(t.seed);  // a string: JSON numbers lose 64-bit seeds
    o["duration_s"] = t.duration_s;
    o["distance_m"] = t.distance_m;
    o["step_length_m"] = t.step_length_m;
    o["step_frequency_hz"] = t.step_frequency_hz;
    o["step_count"] = static_cast<int>(t.steps.size());
    o["calibration"] = toJson(t.calibration);
    o["temperature"] = toJson(t.temperature);
    o["body_from_sensor"] = mat3ToJson(t.body_from_sensor);
    o["mount_offset_m"] = vec3ToJson(t.mount_offset_m);

    QJsonArray steps;
    for (const TrueStep& s : t.steps) {
        QJsonObject so;
        so["index"] = s.index;
        so["t_s"] = s.t_s;
        so["foot"] = footName(s.foot);
        so["length_m"] = s.length_m;
        so["x_m"] = s.x_m;
        so["y_m"] = s.y_m;
        so["heading_rad"] = s.heading_rad;
        steps.append(so);
    }
    o["steps"] = steps;

    // Columns rather than objects: a long walk's trajectory stays a readable size.
    QJsonArray tt, x, y, z, heading, yaw;
    for (const TruePose& p : t.trajectory) {
        tt.append(p.t_s);
        x.append(p.position_m.x());
        y.append(p.position_m.y());
        z.append(p.position_m.z());
        heading.append(p.heading_rad);
        yaw.append(p.yaw_rad);
    }
    QJsonObject trajectory;
    trajectory["t_s"] = tt;
    trajectory["x_m"] = x;
    trajectory["y_m"] = y;
    trajectory["z_m"] = z;
    trajectory["heading_rad"] = heading;
    trajectory["yaw_rad"] = yaw;
    o["trajectory"] = trajectory;

    QJsonArray segments;
    for (const TrueSegment& s : t.segments) {
        QJsonObject so;
        so["label"] = QString::fromStdString(s.label);
        so["begin_s"] = s.begin_s;
        so["end_s"] = s.end_s;
        so["specific_force_mps2"] = vec3ToJson(s.specific_force_mps2);
        so["rate_radps"] = vec3ToJson(s.rate_radps);
        segments.append(so);
    }
    o["segments"] = segments;
    return o;
}

bool fromJson(const QJsonObject& o, Truth& truth, QString* error) {
    Truth t;
    t.scenario_name = o["scenario"].toString().toStdString();
    t.kind = o["kind"].toString().toStdString();
    t.rate_hz = o["rate_hz"].toDouble();
    bool seed_ok = false;
    t.seed = o["seed"].isString() ? o["seed"].toString().toULongLong(&seed_ok)
                                  : static_cast<std::uint64_t>(o["seed"].toDouble());
    if (o["seed"].isString() && !seed_ok) {
        setError(error, QStringLiteral("truth seed is not an unsigned integer"));
        return false;
    }
    t.duration_s = o["duration_s"].toDouble();
    t.distance_m = o["distance_m"].toDouble();
    t.step_length_m = o["step_length_m"].toDouble();
    t.step_frequency_hz = o["step_frequency_hz"].toDouble();
    if (!fromJson(o["calibration"].toObject(), t.calibration, error) ||
        !fromJson(o["temperature"].toObject(), t.temperature, error)) {
        return false;
    }
    if (!mat3FromJson(o["body_from_sensor"], t.body_from_sensor) ||
        !vec3FromJson(o["mount_offset_m"], t.mount_offset_m)) {
        setError(error, QStringLiteral("truth needs body_from_sensor and mount_offset_m"));
        return false;
    }
    for (const QJsonValue& v : o["steps"].toArray()) {
        const QJsonObject so = v.toObject();
        TrueStep s;
        s.index = so["index"].toInt();
        s.t_s = so["t_s"].toDouble();
        s.foot = so["foot"].toString() == QStringLiteral("right") ? Foot::Right : Foot::Left;
        s.length_m = so["length_m"].toDouble();
        s.x_m = so["x_m"].toDouble();
        s.y_m = so["y_m"].toDouble();
        s.heading_rad = so["heading_rad"].toDouble();
        t.steps.push_back(s);
    }
    const QJsonObject tr = o["trajectory"].toObject();
    const QJsonArray tt = tr["t_s"].toArray(), x = tr["x_m"].toArray(), y = tr["y_m"].toArray(),
                     z = tr["z_m"].toArray(), heading = tr["heading_rad"].toArray(),
                     yaw = tr["yaw_rad"].toArray();
    if (x.size() != tt.size() || y.size() != tt.size() || z.size() != tt.size() ||
        heading.size() != tt.size() || yaw.size() != tt.size()) {
        setError(error, QStringLiteral("truth trajectory columns differ in length"));
        return false;
    }
    t.trajectory.reserve(static_cast<std::size_t>(tt.size()));
    for (qsizetype i = 0; i < tt.size(); ++i) {
        TruePose p;
        p.t_s = tt[i].toDouble();
        p.position_m = Vec3(x[i].toDouble(), y[i].toDouble(), z[i].toDouble());
        p.heading_rad = heading[i].toDouble();
        p.yaw_rad = yaw[i].toDouble();
        t.trajectory.push_back(p);
    }
    for (const QJsonValue& v : o["segments"].toArray()) {
        const QJsonObject so = v.toObject();
        TrueSegment s;
        s.label = so["label"].toString().toStdString();
        s.begin_s = so["begin_s"].toDouble();
        s.end_s = so["end_s"].toDouble();
        if (!vec3FromJson(so["specific_force_mps2"], s.specific_force_mps2) ||
            !vec3FromJson(so["rate_radps"], s.rate_radps)) {
            setError(error, QStringLiteral("truth segment needs specific_force_mps2, rate_radps"));
            return false;
        }
        t.segments.push_back(s);
    }
    truth = std::move(t);
    return true;
}

bool saveTruth(const Truth& truth, const QString& path, QString* error) {
    return writeJsonObjectFile(path, toJson(truth), error);
}

bool loadTruth(const QString& path, Truth& truth, QString* error) {
    QJsonObject object;
    return readJsonObjectFile(path, object, error) && fromJson(object, truth, error);
}

core::ImuSample calibrateWithTruth(const core::RawSample& raw, const ImuErrors& errors) {
    core::ImuSample s;
    s.t_s = raw.t_s;
    s.temperature_degc = temperatureFromLsb(raw.temperature_lsb);
    Vec3 accel, gyro;
    for (int i = 0; i < 3; ++i) {
        accel[i] = raw.accel_lsb[i] * kAccelScale_mps2PerLsb;
        gyro[i] = raw.gyro_lsb[i] * kGyroScale_radpsPerLsb;
    }
    s.accel_mps2 =
        errors.accel.correct(accel, s.temperature_degc, errors.reference_temperature_degc);
    s.gyro_radps = errors.gyro.correct(gyro, s.temperature_degc, errors.reference_temperature_degc);
    return s;
}

core::Calibration toCoreCalibration(const ImuErrors& errors) {
    core::Calibration c;
    c.accel_inv_a = errors.accel.A().inverse();
    c.accel_bias_mps2 = errors.accel.bias.k0;
    c.accel_temperature.k1 = errors.accel.bias.k1;
    c.accel_temperature.k2 = errors.accel.bias.k2;
    c.gyro_inv_a = errors.gyro.A().inverse();
    c.gyro_temperature.k0 = errors.gyro.bias.k0;
    c.gyro_temperature.k1 = errors.gyro.bias.k1;
    c.gyro_temperature.k2 = errors.gyro.bias.k2;
    c.temperature_ref_degc = errors.reference_temperature_degc;
    return c;
}

}  // namespace beltnav::device
