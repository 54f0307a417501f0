// Calibration file JSON: a round trip keeps every field bit for bit, the device blob fits the
// protocol, and each file of the bad corpus in tests/data/calibration is refused with its own
// message (listed in expected-messages.json beside the files).
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSet>
#include <QTemporaryDir>
#include <QTest>
#include <QTimeZone>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/protocol.h"
#include "test_support.h"

using namespace beltnav;

namespace {
QString corpusDir() {
    return test::testDataDir() + QStringLiteral("/calibration");
}

device::CalibrationFile sample() {
    device::CalibrationFile f;
    core::Calibration& c = f.calibration;
    c.accel_inv_a << 0.98, 0.012, -0.005, -0.0087, 1.021, 0.0164, 0.0049, -0.0113, 0.99;
    c.accel_bias_mps2 = core::Vec3(0.312, -0.187, 0.405);
    c.accel_temperature.k1 = core::Vec3(0.0061, -0.0042, 0.0088);
    c.accel_temperature.k2 = core::Vec3(1.2e-4, -0.9e-4, 0.5e-4);
    c.gyro_inv_a << 1.018, -0.0102, 0.0066, 0.0141, 0.9817, -0.0123, -0.0071, 0.0092, 1.0252;
    c.gyro_temperature.k0 = core::Vec3(0.0349, -0.0412, 0.0237);
    c.gyro_temperature.k1 = core::Vec3(0.00121, -0.00087, 0.00164);
    c.gyro_temperature.k2 = core::Vec3(2.1e-5, -1.4e-5, 3.0e-5);
    c.temperature_ref_degc = 28.75;
    c.temperature_min_degc = 22.1;
    c.temperature_max_degc = 34.9;
    f.device_serial = 0x5EB17000;
    f.firmware = QStringLiteral("1.0.0");
    f.created_utc = QDateTime(QDate(2024, 5, 14), QTime(9, 30, 0), Qt::UTC);
    f.operator_name = QStringLiteral("A. Field Engineer");
    f.quality.verdict = QStringLiteral("pass");
    f.quality.reason = QStringLiteral("fine");
    f.quality.temperature_calibrated = true;
    f.quality.accel_rms_residual_mg = 0.41;
    f.quality.pose_residual_mg = {0.3, 0.5, 0.4, 0.2, 0.6, 0.3};
    f.quality.rate_residual_dps = {0.02, 0.01};
    f.quality.gyro_condition = 1.03;
    return f;
}
}  // namespace

class TestCalibrationFile : public QObject {
    Q_OBJECT
  private slots:
    void roundTripKeepsEveryField();
    void writeRefusesUnusable();
    void creationTimeRoundTrips();
    void unknownQualityFiguresMayBeNull();
    void deviceBlobFitsTheProtocol();
    void goodCorpusFileLoads();
    void badCorpus_data();
    void badCorpus();
    void badCorpusMessagesAreDistinct();
    void descriptionNamesWhatTheFileKnows();
};

void TestCalibrationFile::roundTripKeepsEveryField() {
    const device::CalibrationFile f = sample();
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("cal.json"));
    QString error;
    QVERIFY2(device::writeCalibrationFile(path, f, &error), qPrintable(error));
    const auto back = device::readCalibrationFile(path, &error);
    QVERIFY2(back, qPrintable(error));
    QVERIFY(back->calibration == f.calibration);  // exact: JSON doubles round-trip
    QCOMPARE(back->device_serial, f.device_serial);
    QCOMPARE(back->firmware, f.firmware);
    QCOMPARE(back->created_utc, f.created_utc);
    QCOMPARE(back->operator_name, f.operator_name);
    QCOMPARE(back->quality.verdict, f.quality.verdict);
    QVERIFY(back->quality.pose_residual_mg == f.quality.pose_residual_mg);
    QVERIFY(back->quality.rate_residual_dps == f.quality.rate_residual_dps);
    QCOMPARE(back->quality.accel_rms_residual_mg, f.quality.accel_rms_residual_mg);
    QVERIFY(std::isnan(back->quality.gyro_rms_residual_dps));  // unknown stays unknown
    QVERIFY(back->quality.temperature_calibrated);
}

void TestCalibrationFile::writeRefusesUnusable() {
    device::CalibrationFile f = sample();
    f.calibration.gyro_inv_a.row(2).setZero();
    QTemporaryDir dir;
    QString error;
    QVERIFY(!device::writeCalibrationFile(dir.filePath(QStringLiteral("x.json")), f, &error));
    QVERIFY2(error.contains(QStringLiteral("singular")), qPrintable(error));
    QVERIFY(!QFile::exists(dir.filePath(QStringLiteral("x.json"))));
}

// The datasheet calibration beltnav starts with was never computed: exported, it says
// "created_utc": null, and reads back as not known (it was refused on import before). A date
// that is there but no date is still refused (the corpus' bad_date.json), and so is none at all.
void TestCalibrationFile::creationTimeRoundTrips() {
    device::CalibrationFile f = sample();
    f.created_utc = QDateTime();
    const QByteArray json = device::toJson(f, false);
    QVERIFY(QJsonDocument::fromJson(json).object().value(QStringLiteral("created_utc")).isNull());
    QString error;
    const auto back = device::parseCalibrationFile(json, &error);
    QVERIFY2(back, qPrintable(error));
    QVERIFY(!back->created_utc.isValid());
    QVERIFY(back->calibration == f.calibration);
    // A third party's time with milliseconds keeps them through a re-export; ours have none
    // and are written without.
    f.created_utc = QDateTime(QDate(2025, 3, 9), QTime(14, 2, 7, 250), QTimeZone::utc());
    const auto with_ms = device::parseCalibrationFile(device::toJson(f, true), &error);
    QVERIFY2(with_ms, qPrintable(error));
    QCOMPARE(with_ms->created_utc, f.created_utc);
    QVERIFY(device::toJson(sample(), true).contains("\"2024-05-14T09:30:00Z\""));
    QJsonObject without = QJsonDocument::fromJson(json).object();
    without.remove(QStringLiteral("created_utc"));
    QVERIFY(!device::parseCalibrationFile(QJsonDocument(without).toJson(), &error));
    QVERIFY2(error.contains(QStringLiteral("created_utc")), qPrintable(error));
}

// The format says unknown quality figures are null: a list is no exception (a third party's
// writer, a hand edit). It reads as unknown, and a list of the wrong type is still refused.
void TestCalibrationFile::unknownQualityFiguresMayBeNull() {
    QJsonObject o = QJsonDocument::fromJson(device::toJson(sample(), false)).object();
    QJsonObject quality = o.value(QStringLiteral("quality")).toObject();
    quality.insert(QStringLiteral("pose_residual_mg"), QJsonValue::Null);
    quality.insert(QStringLiteral("rate_residual_dps"), QJsonValue::Null);
    quality.insert(QStringLiteral("accel_rms_residual_mg"), QJsonValue::Null);
    o.insert(QStringLiteral("quality"), quality);
    QString error;
    const auto back = device::parseCalibrationFile(QJsonDocument(o).toJson(), &error);
    QVERIFY2(back, qPrintable(error));
    QVERIFY(back->quality.pose_residual_mg.empty());
    QVERIFY(back->quality.rate_residual_dps.empty());
    QVERIFY(std::isnan(back->quality.accel_rms_residual_mg));
    QVERIFY(back->calibration == sample().calibration);
    quality.insert(QStringLiteral("pose_residual_mg"), QStringLiteral("0.3"));
    o.insert(QStringLiteral("quality"), quality);
    QVERIFY(!device::parseCalibrationFile(QJsonDocument(o).toJson(), &error));
    QVERIFY2(error.contains(QStringLiteral("\"quality.pose_residual_mg\" must be an array")),
             qPrintable(error));
}

void TestCalibrationFile::deviceBlobFitsTheProtocol() {
    const QByteArray blob = device::deviceBlob(sample());
    QVERIFY(blob.size() > 100);
    QVERIFY(static_cast<std::size_t>(blob.size()) <= device::kMaxCalibrationBytes);
    QString error;
    const auto back = device::parseCalibrationFile(blob, &error);
    QVERIFY2(back, qPrintable(error));
    QVERIFY(back->calibration == sample().calibration);
    QVERIFY(back->quality.verdict.isEmpty());
}

void TestCalibrationFile::goodCorpusFileLoads() {
    QString error;
    const auto f = device::readCalibrationFile(corpusDir() + QStringLiteral("/good.json"), &error);
    QVERIFY2(f, qPrintable(error));
    QCOMPARE(f->device_serial, 0x5EB17000u);
    BELTNAV_COMPARE_NEAR(f->calibration.gyro_inv_a(0, 0), 1.0183, 0.0);
    BELTNAV_COMPARE_NEAR(f->calibration.temperature_max_degc, 35.0, 0.0);
}

static QJsonObject expectedMessages() {
    QFile file(corpusDir() + QStringLiteral("/expected-messages.json"));
    if (!file.open(QIODevice::ReadOnly))
        return {};
    return QJsonDocument::fromJson(file.readAll()).object();
}

void TestCalibrationFile::badCorpus_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("expected");
    const QJsonObject expected = expectedMessages();
    QVERIFY(expected.size() >= 15);
    // Every bad file in the folder has an expected message, and the other way round.
    const QStringList files =
        QDir(corpusDir()).entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name);
    for (const QString& f : files) {
        if (f == QLatin1String("good.json") || f == QLatin1String("expected-messages.json"))
            continue;
        QVERIFY2(expected.contains(f), qPrintable(f + QStringLiteral(" has no expected message")));
        QTest::newRow(qPrintable(f)) << f << expected.value(f).toString();
    }
    QCOMPARE(files.size() - 2, expected.size());
}

void TestCalibrationFile::badCorpus() {
    QFETCH(QString, file);
    QFETCH(QString, expected);
    QString error;
    const auto f = device::readCalibrationFile(corpusDir() + QLatin1Char('/') + file, &error);
    QVERIFY(!f);
    QVERIFY2(error.contains(expected),
             qPrintable(QStringLiteral("got \"%1\", expected \"%2\"").arg(error, expected)));
}

void TestCalibrationFile::badCorpusMessagesAreDistinct() {
    const QJsonObject expected = expectedMessages();
    QSet<QString> seen;
    for (auto it = expected.begin(); it != expected.end(); ++it) {
        QString error;
        QVERIFY(!device::readCalibrationFile(corpusDir() + QLatin1Char('/') + it.key(), &error));
        seen.insert(error);
    }
    QCOMPARE(seen.size(), expected.size());
}

// The line a walk report names its calibration with: each part from its own field, parts
// the file does not know left out, and the identity called what it is.
void TestCalibrationFile::descriptionNamesWhatTheFileKnows() {
    QCOMPARE(device::describeCalibration(sample()),
             QStringLiteral("module 5EB17000, made 2024-05-14 09:30 UTC by A. Field Engineer, "
                            "temperature-compensated 22 to 35 °C, verdict pass"));
    // A local creation time is shown in UTC.
    device::CalibrationFile local = sample();
    local.created_utc = QDateTime(QDate(2024, 5, 14), QTime(11, 30, 0), QTimeZone(7200));
    QVERIFY(
        device::describeCalibration(local).contains(QStringLiteral("made 2024-05-14 09:30 UTC")));
    // The epoch is what older files wrote for "not known".
    local.created_utc = QDateTime::fromSecsSinceEpoch(0, QTimeZone::utc());
    QVERIFY(device::describeCalibration(local).startsWith(
        QStringLiteral("module 5EB17000, made by A. Field Engineer, ")));

    // Bias and scale only: no serial, no date, no verdict; the note goes first.
    device::CalibrationFile bare;
    bare.calibration.accel_bias_mps2 = core::Vec3(0.1, 0.0, 0.0);
    bare.operator_name = QStringLiteral("B");
    QCOMPARE(device::describeCalibration(bare, QStringLiteral("the recording's own")),
             QStringLiteral("the recording's own, made by B, no temperature compensation"));
    // The flag alone does not make a calibration temperature-compensated; one k2 does.
    bare.quality.temperature_calibrated = true;
    QVERIFY(device::describeCalibration(bare).contains(QStringLiteral("no temperature")));
    bare.calibration.gyro_temperature.k2 = core::Vec3(0.0, 0.0, 1e-6);
    QVERIFY(device::describeCalibration(bare).contains(
        QStringLiteral("temperature-compensated -40 to 85 °C")));

    // The identity is no calibration, whatever the file says about itself.
    device::CalibrationFile none = sample();
    none.calibration = core::Calibration{};
    QCOMPARE(device::describeCalibration(none, QStringLiteral("live")),
             QStringLiteral("live, none: datasheet scales, no bias correction"));
}

QTEST_GUILESS_MAIN(TestCalibrationFile)
#include "test_calibration_file.moc"
