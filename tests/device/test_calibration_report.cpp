// The printable calibration report: every row holds what the file and the solution say, in the
// report's units (mg, °/s, UTC), text from a file or a module cannot break the HTML, an unknown
// creation time reads "unknown", and figures are embedded or referenced as asked.
#include <QRegularExpression>
#include <QTest>
#include <QTimeZone>

#include "beltnav/device/calibration_report.h"

using namespace beltnav;

namespace {

device::CalibrationFile file() {
    device::CalibrationFile f;
    core::Calibration& c = f.calibration;
    c.accel_inv_a << 1.25, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.75;
    c.accel_bias_mps2 = core::Vec3(2.0, -1.0, 0.5) * core::kStandardGravity_mps2 / 1000.0;
    c.gyro_temperature.k0 = core::Vec3(1.5, 0.0, -2.0) * core::kDegToRad;
    c.temperature_ref_degc = 28.0;
    c.temperature_min_degc = 22.0;
    c.temperature_max_degc = 35.0;
    f.device_serial = 0x5EB17000;
    f.firmware = QStringLiteral("1.0.0 <rc & 2>");  // a module may report anything
    f.created_utc = QDateTime(QDate(2026, 12, 13), QTime(8, 15, 30), Qt::UTC);
    f.operator_name = QStringLiteral("Ann <QA> & Bo");
    return f;
}

device::CalibrationSolution solution(device::Verdict verdict) {
    device::CalibrationSolution s;
    s.temperature_calibrated = true;
    s.verdict = verdict;
    s.verdict_reason = "pose 3 residual > 5 mg";
    s.six_pose.condition_number = 1.5;
    s.six_pose.rms_residual_mg = 0.25;
    s.six_pose.residual_mg = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};  // a repeated pose
    s.leave_one_out = "no pose stands out";
    return s;
}

// The text of the report's row `key`, markup removed.
QString row(const QString& html, const QString& key) {
    const QRegularExpression re(QStringLiteral("<tr><td><b>%1</b></td><td>(.*?)</td></tr>")
                                    .arg(QRegularExpression::escape(key)));
    const QRegularExpressionMatch m = re.match(html);
    if (!m.hasMatch())
        return QStringLiteral("(no row %1)").arg(key);
    return m.captured(1).remove(QRegularExpression(QStringLiteral("<[^>]*>")));
}

}  // namespace

class TestCalibrationReport : public QObject {
    Q_OBJECT
  private slots:
    void rowsHoldTheFile();
    void unknownCreationTime();
    void numbersInTheReportsUnits();
    void figuresEmbeddedOrReferenced();
    void verificationSection();
};

void TestCalibrationReport::rowsHoldTheFile() {
    const QString h = device::calibrationReportHtml(file(), solution(device::Verdict::Warn), {});
    QCOMPARE(row(h, QStringLiteral("Device serial")), QStringLiteral("5EB17000"));
    QCOMPARE(row(h, QStringLiteral("Created (UTC)")), QStringLiteral("2026-12-13T08:15:30Z"));
    // Markup characters from a file or a module arrive as text, not as tags.
    QCOMPARE(row(h, QStringLiteral("Operator")), QStringLiteral("Ann &lt;QA&gt; &amp; Bo"));
    QCOMPARE(row(h, QStringLiteral("Firmware")), QStringLiteral("1.0.0 &lt;rc &amp; 2&gt;"));
    QCOMPARE(row(h, QStringLiteral("Valid temperature")),
             QStringLiteral("22.0 – 35.0 °C (reference 28.0 °C)"));
    QCOMPARE(row(h, QStringLiteral("Verdict")), QStringLiteral("WARN — pose 3 residual &gt; 5 mg"));
    QVERIFY(h.contains(QStringLiteral("<span class='warn'>")));

    device::CalibrationSolution bias_only = solution(device::Verdict::Fail);
    bias_only.temperature_calibrated = false;
    const QString f = device::calibrationReportHtml(file(), bias_only, {});
    QVERIFY(row(f, QStringLiteral("Valid temperature")).endsWith(QStringLiteral(", bias only")));
    QVERIFY(f.contains(QStringLiteral("<span class='fail'><b>FAIL</b>")));
}

void TestCalibrationReport::unknownCreationTime() {
    device::CalibrationFile f = file();
    f.created_utc = QDateTime();  // a calibration made before any was exported
    const QString h = device::calibrationReportHtml(f, solution(device::Verdict::Pass), {});
    QCOMPARE(row(h, QStringLiteral("Created (UTC)")), QStringLiteral("unknown"));
    // A time given in another zone is printed in UTC.
    f.created_utc = QDateTime(QDate(2026, 12, 13), QTime(9, 15, 30), QTimeZone(3600));
    QCOMPARE(row(device::calibrationReportHtml(f, solution(device::Verdict::Pass), {}),
                 QStringLiteral("Created (UTC)")),
             QStringLiteral("2026-12-13T08:15:30Z"));
}

void TestCalibrationReport::numbersInTheReportsUnits() {
    const QString h = device::calibrationReportHtml(file(), solution(device::Verdict::Pass), {});
    // b was built from mg, k0 from °/s: the report gives them back in those units.
    QVERIFY2(h.contains(QStringLiteral("b = [2.00, -1.00, 0.50] mg at 28.0 °C")), qPrintable(h));
    QVERIFY(h.contains(QStringLiteral("Bias k0 = [1.500, 0.000, -2.000] °/s")));
    QVERIFY(h.contains(QStringLiteral("<td align='right'>1.250000</td>")));
    QVERIFY(h.contains(QStringLiteral("<td align='right'>0.750000</td>")));
    QVERIFY(h.contains(QStringLiteral("Condition number 1.50, RMS residual 0.25 mg")));
    // One residual row per capture, repeats included, numbered from 1.
    const QRegularExpression residual(
        QStringLiteral("<tr><td>(\\d+)</td><td align='right'>([0-9.]+)</td></tr>"));
    int rows = 0;
    for (auto it = residual.globalMatch(h); it.hasNext(); ++rows) {
        const QRegularExpressionMatch m = it.next();
        QCOMPARE(m.captured(1).toInt(), rows + 1);
        QCOMPARE(m.captured(2), QString::number(0.1 * (rows + 1), 'f', 2));
    }
    QCOMPARE(rows, 7);
}

void TestCalibrationReport::figuresEmbeddedOrReferenced() {
    const QByteArray png("\x89PNG\r\n\x1a\n-not-really-", 20);
    const std::vector<device::ReportFigure> figures = {
        {QStringLiteral("Gyro bias <vs> temperature"), png}, {QStringLiteral("Poses"), png}};
    const QString embedded =
        device::calibrationReportHtml(file(), solution(device::Verdict::Pass), figures, true);
    QCOMPARE(embedded.count(QStringLiteral("src='data:image/png;base64,") +
                            QString::fromLatin1(png.toBase64()) + QLatin1Char('\'')),
             2);
    QVERIFY(embedded.contains(QStringLiteral("<h2>Gyro bias &lt;vs&gt; temperature</h2>")));
    const QString referenced =
        device::calibrationReportHtml(file(), solution(device::Verdict::Pass), figures, false);
    QVERIFY(referenced.contains(QStringLiteral("src='figure0'")));
    QVERIFY(referenced.contains(QStringLiteral("src='figure1'")));
    QVERIFY(!referenced.contains(QStringLiteral("base64")));
}

// The Verify page's readings in the report: one row per pose in the wizard's order, the verdict
// of each against the capture's limits, and the count; a pose never read back says so.
void TestCalibrationReport::verificationSection() {
    const QString none = device::calibrationReportHtml(file(), solution(device::Verdict::Pass), {});
    QVERIFY(none.contains(
        QStringLiteral("Not verified: no pose was read back with this calibration.")));

    std::array<device::VerifyReading, core::kAxisPoseCount> readings{};
    const device::CalibrationCaptureSettings limits;
    const auto set = [&](core::AxisPose pose, double mg, double dps) {
        auto& v = readings[static_cast<std::size_t>(pose)];
        v.valid = true;
        v.accel_error_mg = mg;
        v.accel_norm_mps2 = core::kStandardGravity_mps2 * (1.0 + mg / 1000.0);
        v.gyro_norm_radps = dps * core::kDegToRad;
        v.verdict = device::judgeVerification(mg, dps, limits);
    };
    set(core::AxisPose::kPlusX, 0.42, 0.05);   // within 5 mg and 0.5 °/s
    set(core::AxisPose::kPlusZ, -7.5, 0.10);   // over 5 mg
    set(core::AxisPose::kMinusZ, 1.00, 2.50);  // over 2 °/s
    const QString h =
        device::calibrationReportHtml(file(), solution(device::Verdict::Pass), {}, true, &readings);
    QVERIFY2(h.contains(QStringLiteral("<span class='fail'><b>FAIL</b></span> — 3 of 6 poses "
                                       "verified, 1 over a warn limit, 1 over a fail limit.")),
             qPrintable(h));
    const QRegularExpression re(QStringLiteral(
        "<tr><td>([^<]+) up</td><td align='right'>([^<]+)</td><td align='right'>([^<]+)</td>"
        "<td[^>]*>([^<]+)</td></tr>"));
    QStringList rows;
    for (auto it = re.globalMatch(h); it.hasNext();) {
        const QRegularExpressionMatch m = it.next();
        rows << QStringList{m.captured(1), m.captured(2), m.captured(3), m.captured(4)}.join('|');
    }
    QCOMPARE(
        rows,
        QStringList({QStringLiteral("+X|0.42|0.050|pass"), QStringLiteral("−X|—|—|not verified"),
                     QStringLiteral("+Y|—|—|not verified"), QStringLiteral("−Y|—|—|not verified"),
                     QStringLiteral("+Z|-7.50|0.100|warn"), QStringLiteral("−Z|1.00|2.500|fail")}));
}

QTEST_GUILESS_MAIN(TestCalibrationReport)
#include "test_calibration_report.moc"
