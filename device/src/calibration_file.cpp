// Calibration file JSON: writing, and reading with a check of every field.
#include "beltnav/device/calibration_file.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <cmath>

#include "beltnav/device/save_file.h"
#include "beltnav/device/serial_number.h"

namespace beltnav::device {

namespace {

QJsonValue number(double v) {
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue(QJsonValue::Null);
}
QJsonArray vec(const core::Vec3& v) {
    return QJsonArray{number(v.x()), number(v.y()), number(v.z())};
}
QJsonArray mat(const core::Mat3& m) {
    QJsonArray rows;
    for (int r = 0; r < 3; ++r)
        rows.append(vec(m.row(r).transpose()));
    return rows;
}
QJsonArray list(const std::vector<double>& values) {
    QJsonArray a;
    for (double v : values)
        a.append(number(v));
    return a;
}
QJsonObject poly(const core::TemperatureBias& b) {
    return QJsonObject{{QStringLiteral("k0"), vec(b.k0)},
                       {QStringLiteral("k1"), vec(b.k1)},
                       {QStringLiteral("k2"), vec(b.k2)}};
}

// Reads fields by dotted path, remembering the first problem.
class Reader {
  public:
    QString error;
    bool ok() const { return error.isEmpty(); }

    QJsonObject object(const QJsonObject& parent, const QString& key, const QString& path) {
        if (!ok())
            return {};
        const QJsonValue v = parent.value(key);
        if (v.isUndefined())
            return fail(QStringLiteral("missing field \"%1\"").arg(path)), QJsonObject{};
        if (!v.isObject())
            return fail(QStringLiteral("\"%1\" must be an object").arg(path)), QJsonObject{};
        return v.toObject();
    }
    double real(const QJsonValue& v, const QString& path) {
        if (!ok())
            return 0.0;
        if (v.isUndefined())
            return fail(QStringLiteral("missing field \"%1\"").arg(path)), 0.0;
        if (v.isNull())
            return fail(QStringLiteral("\"%1\" is not a finite number (null)").arg(path)), 0.0;
        if (!v.isDouble())
            return fail(QStringLiteral("\"%1\" must be a number").arg(path)), 0.0;
        const double d = v.toDouble();
        if (!std::isfinite(d))
            return fail(QStringLiteral("\"%1\" is not a finite number").arg(path)), 0.0;
        return d;
    }
    double real(const QJsonObject& o, const QString& key, const QString& path) {
        return real(o.value(key), path);
    }
    core::Vec3 vec3(const QJsonValue& v, const QString& path) {
        core::Vec3 out = core::Vec3::Zero();
        if (!ok())
            return out;
        if (v.isUndefined())
            return fail(QStringLiteral("missing field \"%1\"").arg(path)), out;
        if (!v.isArray() || v.toArray().size() != 3)
            return fail(QStringLiteral("\"%1\" must be an array of 3 numbers").arg(path)), out;
        const QJsonArray a = v.toArray();
        for (int i = 0; i < 3; ++i)
            out[i] = real(a.at(i), QStringLiteral("%1[%2]").arg(path).arg(i));
        return out;
    }
    core::Mat3 mat3(const QJsonValue& v, const QString& path) {
        core::Mat3 out = core::Mat3::Identity();
        if (!ok())
            return out;
        if (v.isUndefined())
            return fail(QStringLiteral("missing field \"%1\"").arg(path)), out;
        if (!v.isArray() || v.toArray().size() != 3)
            return fail(QStringLiteral("\"%1\" must be 3 rows of 3 numbers").arg(path)), out;
        const QJsonArray rows = v.toArray();
        for (int r = 0; r < 3; ++r) {
            const QJsonValue row = rows.at(r);
            if (!row.isArray() || row.toArray().size() != 3)
                return fail(QStringLiteral("\"%1\" must be 3 rows of 3 numbers").arg(path)), out;
            out.row(r) = vec3(row, QStringLiteral("%1[%2]").arg(path).arg(r)).transpose();
        }
        return out;
    }
    core::TemperatureBias poly3(const QJsonObject& parent, const QString& key,
                                const QString& path) {
        core::TemperatureBias b;
        const QJsonObject o = object(parent, key, path);
        b.k0 = vec3(o.value(QStringLiteral("k0")), path + QStringLiteral(".k0"));
        b.k1 = vec3(o.value(QStringLiteral("k1")), path + QStringLiteral(".k1"));
        b.k2 = vec3(o.value(QStringLiteral("k2")), path + QStringLiteral(".k2"));
        return b;
    }
    QString string(const QJsonObject& o, const QString& key, const QString& path) {
        if (!ok())
            return {};
        const QJsonValue v = o.value(key);
        if (v.isUndefined())
            return fail(QStringLiteral("missing field \"%1\"").arg(path)), QString{};
        if (!v.isString())
            return fail(QStringLiteral("\"%1\" must be a string").arg(path)), QString{};
        return v.toString();
    }
    // Quality figures are informative: absent or null reads as unknown, a wrong type fails.
    double optionalReal(const QJsonObject& o, const QString& key, const QString& path) {
        const QJsonValue v = o.value(key);
        if (v.isUndefined() || v.isNull())
            return core::kNaN;
        return real(v, path);
    }
    std::vector<double> optionalList(const QJsonObject& o, const QString& key,
                                     const QString& path) {
        std::vector<double> out;
        const QJsonValue v = o.value(key);
        if (v.isUndefined() || v.isNull() || !ok())
            return out;
        if (!v.isArray())
            return fail(QStringLiteral("\"%1\" must be an array of numbers").arg(path)), out;
        const QJsonArray a = v.toArray();
        for (int i = 0; i < a.size(); ++i)
            out.push_back(a.at(i).isNull()
                              ? core::kNaN
                              : real(a.at(i), QStringLiteral("%1[%2]").arg(path).arg(i)));
        return out;
    }
    void fail(const QString& message) {
        if (ok())
            error = message;
    }
};

}  // namespace

QByteArray toJson(const CalibrationFile& file, bool compact) {
    const core::Calibration& c = file.calibration;
    QJsonObject root;
    root[QStringLiteral("format")] = QString::fromLatin1(CalibrationFile::kFormat);
    root[QStringLiteral("schema_version")] = CalibrationFile::kSchemaVersion;
    // null: not known, for the datasheet calibration beltnav starts with (never computed).
    root[QStringLiteral("created_utc")] =
        file.created_utc.isValid()
            // To the second as beltnav makes them; a third party's milliseconds are kept.
            ? QJsonValue(file.created_utc.toUTC().toString(
                  file.created_utc.time().msec() != 0 ? Qt::ISODateWithMs : Qt::ISODate))
            : QJsonValue(QJsonValue::Null);
    root[QStringLiteral("operator")] = file.operator_name;
    root[QStringLiteral("device")] =
        QJsonObject{{QStringLiteral("serial"), serialNumberText(file.device_serial)},
                    {QStringLiteral("firmware"), file.firmware}};
    root[QStringLiteral("scales")] = QJsonObject{
        {QStringLiteral("accel_mps2_per_lsb"), number(c.scales.accel_mps2_per_lsb)},
        {QStringLiteral("gyro_lsb_per_dps"), number(c.scales.gyro_lsb_per_dps)},
        {QStringLiteral("temperature_lsb_per_degc"), number(c.scales.temperature_lsb_per_degc)},
        {QStringLiteral("temperature_offset_lsb"), number(c.scales.temperature_offset_lsb)},
        {QStringLiteral("temperature_offset_degc"), number(c.scales.temperature_offset_degc)}};
    root[QStringLiteral("temperature")] =
        QJsonObject{{QStringLiteral("reference_degc"), number(c.temperature_ref_degc)},
                    {QStringLiteral("min_degc"), number(c.temperature_min_degc)},
                    {QStringLiteral("max_degc"), number(c.temperature_max_degc)},
                    {QStringLiteral("calibrated"), file.quality.temperature_calibrated}};
    root[QStringLiteral("accelerometer")] =
        QJsonObject{{QStringLiteral("inv_a"), mat(c.accel_inv_a)},
                    {QStringLiteral("bias_mps2"), vec(c.accel_bias_mps2)},
                    {QStringLiteral("temperature_bias_mps2"), poly(c.accel_temperature)}};
    root[QStringLiteral("gyroscope")] =
        QJsonObject{{QStringLiteral("inv_a"), mat(c.gyro_inv_a)},
                    {QStringLiteral("temperature_bias_radps"), poly(c.gyro_temperature)}};
    const CalibrationQuality& q = file.quality;
    if (!compact || !q.verdict.isEmpty()) {
        root[QStringLiteral("quality")] =
            QJsonObject{{QStringLiteral("verdict"), q.verdict},
                        {QStringLiteral("reason"), q.reason},
                        {QStringLiteral("accel_rms_residual_mg"), number(q.accel_rms_residual_mg)},
                        {QStringLiteral("accel_condition"), number(q.accel_condition)},
                        {QStringLiteral("pose_residual_mg"), list(q.pose_residual_mg)},
                        {QStringLiteral("leave_one_out"), q.leave_one_out},
                        {QStringLiteral("gyro_rms_residual_dps"), number(q.gyro_rms_residual_dps)},
                        {QStringLiteral("gyro_condition"), number(q.gyro_condition)},
                        {QStringLiteral("rate_residual_dps"), list(q.rate_residual_dps)}};
    }
    return QJsonDocument(root).toJson(compact ? QJsonDocument::Compact : QJsonDocument::Indented);
}

std::optional<CalibrationFile> parseCalibrationFile(const QByteArray& json, QString* error) {
    auto refuse = [error](const QString& why) {
        if (error)
            *error = why;
        return std::nullopt;
    };
    QJsonParseError parse_error;
    const QJsonDocument doc = QJsonDocument::fromJson(json, &parse_error);
    if (parse_error.error != QJsonParseError::NoError)
        return refuse(QStringLiteral("invalid JSON at byte %1: %2")
                          .arg(parse_error.offset)
                          .arg(parse_error.errorString()));
    if (!doc.isObject())
        return refuse(QStringLiteral("malformed file: the top level must be a JSON object"));
    const QJsonObject root = doc.object();
    if (root.value(QStringLiteral("format")).toString() != QLatin1String(CalibrationFile::kFormat))
        return refuse(QStringLiteral("not a beltnav calibration file (\"format\" is not \"%1\")")
                          .arg(QLatin1String(CalibrationFile::kFormat)));
    const QJsonValue version = root.value(QStringLiteral("schema_version"));
    if (version.isUndefined())
        return refuse(QStringLiteral("missing field \"schema_version\""));
    if (!version.isDouble() || version.toDouble() != std::floor(version.toDouble()) ||
        version.toDouble() < 1)
        return refuse(QStringLiteral("\"schema_version\" must be a positive whole number"));
    // Compared as a double: toInt() reads a version beyond int's range as 0.
    if (version.toDouble() > CalibrationFile::kSchemaVersion)
        return refuse(QStringLiteral("schema version %1 is newer than this beltnav reads (%2); "
                                     "update beltnav to read it")
                          .arg(version.toDouble(), 0, 'f', 0)
                          .arg(CalibrationFile::kSchemaVersion));

    Reader r;
    CalibrationFile f;
    core::Calibration& c = f.calibration;
    const bool created_known = !root.value(QStringLiteral("created_utc")).isNull();
    const QString created =
        created_known ? r.string(root, QStringLiteral("created_utc"), QStringLiteral("created_utc"))
                      : QString();
    if (r.ok() && created_known) {
        f.created_utc = QDateTime::fromString(created, Qt::ISODate);
        if (!f.created_utc.isValid())
            r.fail(QStringLiteral("\"created_utc\" is not an ISO 8601 date and time"));
    }
    f.operator_name = r.string(root, QStringLiteral("operator"), QStringLiteral("operator"));
    const QJsonObject dev = r.object(root, QStringLiteral("device"), QStringLiteral("device"));
    const QString serial = r.string(dev, QStringLiteral("serial"), QStringLiteral("device.serial"));
    if (r.ok()) {
        bool ok = false;
        f.device_serial = serial.toUInt(&ok, 16);
        if (!ok)
            r.fail(QStringLiteral("\"device.serial\" must be a hexadecimal number"));
    }
    f.firmware = r.string(dev, QStringLiteral("firmware"), QStringLiteral("device.firmware"));

    const QJsonObject sc = r.object(root, QStringLiteral("scales"), QStringLiteral("scales"));
    c.scales.accel_mps2_per_lsb = r.real(sc, QStringLiteral("accel_mps2_per_lsb"),
                                         QStringLiteral("scales.accel_mps2_per_lsb"));
    c.scales.gyro_lsb_per_dps =
        r.real(sc, QStringLiteral("gyro_lsb_per_dps"), QStringLiteral("scales.gyro_lsb_per_dps"));
    c.scales.temperature_lsb_per_degc = r.real(sc, QStringLiteral("temperature_lsb_per_degc"),
                                               QStringLiteral("scales.temperature_lsb_per_degc"));
    c.scales.temperature_offset_lsb = r.real(sc, QStringLiteral("temperature_offset_lsb"),
                                             QStringLiteral("scales.temperature_offset_lsb"));
    c.scales.temperature_offset_degc = r.real(sc, QStringLiteral("temperature_offset_degc"),
                                              QStringLiteral("scales.temperature_offset_degc"));

    const QJsonObject t =
        r.object(root, QStringLiteral("temperature"), QStringLiteral("temperature"));
    c.temperature_ref_degc =
        r.real(t, QStringLiteral("reference_degc"), QStringLiteral("temperature.reference_degc"));
    c.temperature_min_degc =
        r.real(t, QStringLiteral("min_degc"), QStringLiteral("temperature.min_degc"));
    c.temperature_max_degc =
        r.real(t, QStringLiteral("max_degc"), QStringLiteral("temperature.max_degc"));
    if (r.ok()) {
        const QJsonValue cal = t.value(QStringLiteral("calibrated"));
        if (!cal.isBool())
            r.fail(QStringLiteral("\"temperature.calibrated\" must be true or false"));
        f.quality.temperature_calibrated = cal.toBool();
    }

    const QJsonObject a =
        r.object(root, QStringLiteral("accelerometer"), QStringLiteral("accelerometer"));
    c.accel_inv_a = r.mat3(a.value(QStringLiteral("inv_a")), QStringLiteral("accelerometer.inv_a"));
    c.accel_bias_mps2 =
        r.vec3(a.value(QStringLiteral("bias_mps2")), QStringLiteral("accelerometer.bias_mps2"));
    c.accel_temperature = r.poly3(a, QStringLiteral("temperature_bias_mps2"),
                                  QStringLiteral("accelerometer.temperature_bias_mps2"));
    const QJsonObject g = r.object(root, QStringLiteral("gyroscope"), QStringLiteral("gyroscope"));
    c.gyro_inv_a = r.mat3(g.value(QStringLiteral("inv_a")), QStringLiteral("gyroscope.inv_a"));
    c.gyro_temperature = r.poly3(g, QStringLiteral("temperature_bias_radps"),
                                 QStringLiteral("gyroscope.temperature_bias_radps"));

    const QJsonValue qv = root.value(QStringLiteral("quality"));
    if (r.ok() && !qv.isUndefined()) {
        if (!qv.isObject()) {
            r.fail(QStringLiteral("\"quality\" must be an object"));
        } else {
            const QJsonObject q = qv.toObject();
            CalibrationQuality& fq = f.quality;
            fq.verdict = q.value(QStringLiteral("verdict")).toString();
            fq.reason = q.value(QStringLiteral("reason")).toString();
            fq.leave_one_out = q.value(QStringLiteral("leave_one_out")).toString();
            fq.accel_rms_residual_mg =
                r.optionalReal(q, QStringLiteral("accel_rms_residual_mg"),
                               QStringLiteral("quality.accel_rms_residual_mg"));
            fq.accel_condition = r.optionalReal(q, QStringLiteral("accel_condition"),
                                                QStringLiteral("quality.accel_condition"));
            fq.gyro_rms_residual_dps =
                r.optionalReal(q, QStringLiteral("gyro_rms_residual_dps"),
                               QStringLiteral("quality.gyro_rms_residual_dps"));
            fq.gyro_condition = r.optionalReal(q, QStringLiteral("gyro_condition"),
                                               QStringLiteral("quality.gyro_condition"));
            fq.pose_residual_mg = r.optionalList(q, QStringLiteral("pose_residual_mg"),
                                                 QStringLiteral("quality.pose_residual_mg"));
            fq.rate_residual_dps = r.optionalList(q, QStringLiteral("rate_residual_dps"),
                                                  QStringLiteral("quality.rate_residual_dps"));
        }
    }
    if (!r.ok())
        return refuse(r.error);
    const std::string why = c.validate();
    if (!why.empty())
        return refuse(QStringLiteral("unusable calibration: %1").arg(QString::fromStdString(why)));
    if (error)
        error->clear();
    return f;
}

std::optional<CalibrationFile> readCalibrationFile(const QString& path, QString* error) {
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly)) {
        if (error)
            *error = QStringLiteral("cannot open %1: %2").arg(path, file.errorString());
        return std::nullopt;
    }
    return parseCalibrationFile(file.readAll(), error);
}

bool writeCalibrationFile(const QString& path, const CalibrationFile& f, QString* error) {
    const std::string why = f.calibration.validate();
    if (!why.empty()) {
        if (error)
            *error = QStringLiteral("unusable calibration: %1").arg(QString::fromStdString(why));
        return false;
    }
    return saveFile(path, toJson(f), error);
}

QByteArray deviceBlob(const CalibrationFile& file) {
    CalibrationFile bare = file;
    bare.quality = CalibrationQuality{};
    bare.quality.temperature_calibrated = file.quality.temperature_calibrated;
    return toJson(bare, true);
}

QString describeCalibration(const CalibrationFile& file, const QString& note) {
    QStringList parts;
    if (!note.isEmpty())
        parts << note;
    if (file.calibration == core::Calibration{}) {
        parts << QStringLiteral("none: datasheet scales, no bias correction");
        return parts.join(QStringLiteral(", "));
    }
    if (file.device_serial != 0)
        parts << QStringLiteral("module %1").arg(serialNumberText(file.device_serial));
    QString made;
    // Files made by earlier versions of `beltnav-cli simulate` say 1970 for "not known".
    if (file.created_utc.isValid() && file.created_utc.toSecsSinceEpoch() != 0)
        made = QStringLiteral("made %1").arg(
            file.created_utc.toUTC().toString(QStringLiteral("yyyy-MM-dd HH:mm 'UTC'")));
    if (!file.operator_name.isEmpty())
        made += (made.isEmpty() ? QStringLiteral("made by %1") : QStringLiteral(" by %1"))
                    .arg(file.operator_name);
    if (!made.isEmpty())
        parts << made;
    // From the polynomials themselves: a file made by hand may carry them without the flag.
    const core::Calibration& c = file.calibration;
    const auto shaped_bias = [](const core::TemperatureBias& b) {
        return b.k1 != core::Vec3::Zero() || b.k2 != core::Vec3::Zero();
    };
    const bool shaped = shaped_bias(c.accel_temperature) || shaped_bias(c.gyro_temperature);
    parts << (shaped ? QStringLiteral("temperature-compensated %1 to %2 °C")
                           .arg(c.temperature_min_degc, 0, 'f', 0)
                           .arg(c.temperature_max_degc, 0, 'f', 0)
                     : QStringLiteral("no temperature compensation"));
    if (!file.quality.verdict.isEmpty())
        parts << QStringLiteral("verdict %1").arg(file.quality.verdict);
    return parts.join(QStringLiteral(", "));
}

}  // namespace beltnav::device
