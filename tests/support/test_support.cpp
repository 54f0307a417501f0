// Helpers shared by the beltnav test suites.
#include "test_support.h"

#include <sys/resource.h>

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSettings>
#include <QStandardPaths>
#include <QTextStream>
#include <algorithm>
#include <cmath>
#include <csignal>

namespace {

// What main() names too. Without an organisation QSettings reports every access as failed
// (status() is AccessError even when the file was written), and the workstation tells the
// operator when the calibration in effect could not be kept.
void nameTheOrganisation() {
    QCoreApplication::setOrganizationName(QStringLiteral("beltnav"));
}

}  // namespace

Q_COREAPP_STARTUP_FUNCTION(nameTheOrganisation)

namespace beltnav::test {

QString sharedDataDir() {
    return QDir::cleanPath(QStringLiteral(BELTNAV_SHARED_DATA_DIR));
}

QString mobgapDir() {
    return sharedDataDir() + QStringLiteral("/mobgap-lowerback");
}

QString testOutputDir() {
    QString dir = qEnvironmentVariable("BELTNAV_TEST_OUTPUT_DIR");
    if (dir.isEmpty())
        dir = QDir::tempPath() + QStringLiteral("/beltnav-test-output");
    QDir().mkpath(dir);
    return dir;
}

void startWithAFreshProfile() {
    QStandardPaths::setTestModeEnabled(true);
    QSettings settings;
    settings.clear();
    settings.sync();
    for (const auto location : {QStandardPaths::AppDataLocation, QStandardPaths::CacheLocation})
        QDir(QStandardPaths::writableLocation(location)).removeRecursively();
}

QString testDataDir() {
    return QStringLiteral(BELTNAV_SOURCE_DIR) + QStringLiteral("/tests/data");
}

QStringList mobgapRecordings() {
    QDir dir(mobgapDir());
    QStringList out;
    for (const QString& f : dir.entryList({QStringLiteral("*.csv")}, QDir::Files, QDir::Name))
        out << dir.filePath(f);
    return out;
}

static std::vector<double> toDoubles(const QJsonArray& a) {
    std::vector<double> v;
    v.reserve(static_cast<std::size_t>(a.size()));
    for (const auto& x : a)
        v.push_back(x.toDouble());
    return v;
}

bool writeLongImuCsv(const QString& path, int rows) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        return false;
    QByteArray text = "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
    text.reserve(static_cast<qsizetype>(rows) * 62);
    for (int i = 0; i < rows; ++i)
        text += QByteArray::number(0.01 * i, 'f', 2) + ',' +
                QByteArray::number(9.81 + 0.5 * std::sin(0.07 * i), 'f', 4) +
                ",0.12,-0.31,0.002,-0.001,0.004\n";
    return f.write(text) == text.size();
}

bool loadRealWalk(const QString& csv_path, RealWalk& walk, QString* error) {
    auto fail = [&](const QString& why) {
        if (error)
            *error = csv_path + QStringLiteral(": ") + why;
        return false;
    };
    QFile csv(csv_path);
    if (!csv.open(QIODevice::ReadOnly | QIODevice::Text))
        return fail(csv.errorString());
    QTextStream in(&csv);
    const QString header = in.readLine().trimmed();
    const QString expected =
        QStringLiteral("t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps");
    if (header != expected)
        return fail(QStringLiteral("unexpected header '%1'").arg(header));
    walk = RealWalk{};
    walk.name = QFileInfo(csv_path).completeBaseName();
    while (!in.atEnd()) {
        const QString line = in.readLine();
        if (line.isEmpty())
            continue;
        const auto parts = QStringView(line).split(u',');
        if (parts.size() != 7)
            return fail(QStringLiteral("bad row '%1'").arg(line));
        double v[7];
        for (int i = 0; i < 7; ++i) {
            bool ok = false;
            v[i] = parts[i].toDouble(&ok);
            if (!ok)
                return fail(QStringLiteral("bad number in '%1'").arg(line));
        }
        core::ImuSample s;
        s.t_s = v[0];
        s.accel_mps2 = core::Vec3(v[1], v[2], v[3]);
        s.gyro_radps = core::Vec3(v[4], v[5], v[6]);
        walk.samples.push_back(s);
    }
    QString truth_path = csv_path;
    truth_path.replace(QStringLiteral(".csv"), QStringLiteral(".truth.json"));
    QFile tf(truth_path);
    if (!tf.open(QIODevice::ReadOnly))
        return fail(QStringLiteral("no reference file ") + truth_path);
    QJsonParseError perr;
    const QJsonDocument doc = QJsonDocument::fromJson(tf.readAll(), &perr);
    if (doc.isNull())
        return fail(perr.errorString());
    const QJsonObject root = doc.object();
    walk.rate_hz = root.value(QStringLiteral("sample_rate_hz")).toDouble();
    const QJsonObject who = root.value(QStringLiteral("participant")).toObject();
    walk.height_m = who.value(QStringLiteral("height_m")).toDouble();
    walk.sensor_height_m = who.value(QStringLiteral("sensor_height_m")).toDouble();
    for (const auto& b : root.value(QStringLiteral("walking_bouts")).toArray()) {
        const QJsonObject o = b.toObject();
        RealBout bout;
        bout.start_s = o.value(QStringLiteral("start_s")).toDouble();
        bout.end_s = o.value(QStringLiteral("end_s")).toDouble();
        bout.length_m = o.value(QStringLiteral("length_m")).toDouble();
        bout.speed_mps = o.value(QStringLiteral("walking_speed_mps")).toDouble();
        bout.initial_contacts_s =
            toDoubles(o.value(QStringLiteral("initial_contacts_s")).toArray());
        bout.turn_angles_deg = toDoubles(o.value(QStringLiteral("turn_angles_deg")).toArray());
        walk.bouts.push_back(std::move(bout));
    }
    if (walk.samples.empty())
        return fail(QStringLiteral("no samples"));
    return true;
}

CalibrationErrors calibrationErrors(const core::Calibration& got, const core::Calibration& truth,
                                    double operating_degc) {
    CalibrationErrors e;
    e.accel_inv_a_rel = (got.accel_inv_a - truth.accel_inv_a).norm() / truth.accel_inv_a.norm();
    const core::Vec3 b_got =
        got.accel_bias_mps2 + got.accel_temperature.at(got.tauDegc(operating_degc));
    const core::Vec3 b_true =
        truth.accel_bias_mps2 +
        truth.accel_temperature.at(operating_degc - truth.temperature_ref_degc);
    e.accel_bias_mg = (b_got - b_true).norm() / core::kStandardGravity_mps2 * 1000.0;
    for (int i = 0; i < 3; ++i)
        e.gyro_scale_rel = std::max(e.gyro_scale_rel,
                                    std::abs(got.gyro_inv_a(i, i) / truth.gyro_inv_a(i, i) - 1.0));
    for (int k = 0; k <= 20; ++k) {
        const double t = got.temperature_min_degc +
                         (got.temperature_max_degc - got.temperature_min_degc) * k / 20.0;
        const core::Vec3 d = got.gyro_temperature.at(got.tauDegc(t)) -
                             truth.gyro_temperature.at(t - truth.temperature_ref_degc);
        e.gyro_temperature_bias_dps =
            std::max(e.gyro_temperature_bias_dps, d.cwiseAbs().maxCoeff() * core::kRadToDeg);
    }
    return e;
}

bool underFileSizeLimit(long limit_bytes, const std::function<bool()>& write) {
    rlimit before{};
    if (::getrlimit(RLIMIT_FSIZE, &before) != 0)
        return true;
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lower = before;
    lower.rlim_cur = static_cast<rlim_t>(limit_bytes);
    if (::setrlimit(RLIMIT_FSIZE, &lower) != 0) {
        std::signal(SIGXFSZ, old_handler);
        return true;
    }
    const bool result = write();
    ::setrlimit(RLIMIT_FSIZE, &before);
    std::signal(SIGXFSZ, old_handler);
    return result;
}

}  // namespace beltnav::test
