// The walk report's rows: each figure in its unit, signed where a sign means something (the
// turn, the distance error), rows without a value left out rather than printed as nonsense,
// and text from the operator escaped.
#include <QRegularExpression>
#include <QTest>
#include <cmath>

#include "beltnav/device/path_export.h"

using namespace beltnav;

namespace {

// The text of row `key`, or a marker when the report has no such row.
QString row(const QString& html, const QString& key) {
    const QRegularExpression re(
        QStringLiteral("<tr><th>%1</th><td>(.*?)</td></tr>").arg(QRegularExpression::escape(key)));
    const QRegularExpressionMatch m = re.match(html);
    return m.hasMatch() ? m.captured(1) : QStringLiteral("(no row)");
}

device::SessionReport walk() {
    device::SessionReport r;
    r.walker = QStringLiteral("Ann <QA> & Bo");
    r.steps = 90;
    r.distance_m = 62.34;
    r.turned_rad = 1.5 * core::kPi;
    return r;
}

}  // namespace

class TestPathExport : public QObject {
    Q_OBJECT
  private slots:
    void turnedIsSignedAndContinuous() {
        device::SessionReport r = walk();
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Turned")),
                 QStringLiteral("+270.0 °"));
        r.turned_rad = -2.5 * core::kPi;  // one and a quarter turns clockwise: not wrapped
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Turned")),
                 QStringLiteral("-450.0 °"));
        r.turned_rad = -1e-4;  // rounds to zero: neither "+0.0" nor "-0.0"
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Turned")),
                 QStringLiteral("0.0 °"));
        r.turned_rad = core::kNaN;  // unknown: no row
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Turned")),
                 QStringLiteral("(no row)"));
    }

    void distanceErrorOnlyAgainstATruth() {
        device::SessionReport r = walk();
        const QString none = device::sessionReportHtml(r);
        QCOMPARE(row(none, QStringLiteral("True distance")), QStringLiteral("(no row)"));
        QCOMPARE(row(none, QStringLiteral("Distance error")), QStringLiteral("(no row)"));
        r.true_distance_m = 63.62;  // 62.34 - 63.62 = -1.28 m, -2.012 %
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Distance error")),
                 QStringLiteral("-1.28 m (-2.01 %)"));
        r.distance_m = 64.00;  // +0.38 m, +0.597 %
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Distance error")),
                 QStringLiteral("+0.38 m (+0.60 %)"));
        r.distance_m = r.true_distance_m;
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Distance error")),
                 QStringLiteral("0.00 m (0.00 %)"));
        r.true_distance_m = 0.0;  // no per cent of nothing
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Distance error")),
                 QStringLiteral("(no row)"));
    }

    void gapsAreNamed() {
        device::SessionReport r = walk();
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Gaps in the samples")),
                 QStringLiteral("none longer than 0.5 s"));
        r.time_gaps = 2;
        r.time_gap_s = 2.114;
        r.longest_gap_s = 1.5;
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Gaps in the samples")),
                 QStringLiteral("2 longer than 0.5 s, 2.11 s in all (the longest 1.50 s): steps "
                                "and turns in them are missing"));
    }

    // The path's times count from the t0 given (the walk's first sample); the rest is as
    // the pipeline made it.
    void pathTimesCountFromTheWalksStart() {
        std::vector<core::PdrStep> steps(2);
        steps[0].event.t_s = 612.25;
        steps[0].x_m = 0.7;
        steps[0].length_m = 0.7;
        steps[1].event.t_s = 612.8125;
        steps[1].x_m = 1.4;
        steps[1].y_m = -0.03;
        steps[1].heading_rad = -0.5;
        steps[1].length_m = 0.7;
        QCOMPARE(device::pathCsv(steps, 610.0),
                 QStringLiteral("t_s,x_m,y_m,heading_rad,step_length_m\n"
                                "2.25,0.7,0,0,0.7\n"
                                "2.8125,1.4,-0.03,-0.5,0.7\n"));
        QVERIFY(device::pathCsv(steps).contains(QStringLiteral("\n612.25,")));
    }

    void operatorTextIsEscaped() {
        QCOMPARE(row(device::sessionReportHtml(walk()), QStringLiteral("Walker")),
                 QStringLiteral("Ann &lt;QA&gt; &amp; Bo"));
    }

    // The link row counts what it is told, and is left out when the link is not known.
    void linkIsCounted() {
        device::SessionReport r = walk();
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Link")),
                 QStringLiteral("(no row)"));
        r.samples_lost = 12;
        r.crc_errors = 3;
        r.reconnects = 1;
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Link")),
                 QStringLiteral("12 samples lost, 3 CRC errors, 1 reconnects"));
    }

    // The calibration row says what it is told, escaped (an operator's name is in it), and
    // is left out when nothing is known rather than printed empty.
    void calibrationIsNamed() {
        device::SessionReport r = walk();
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Calibration")),
                 QStringLiteral("(no row)"));
        r.calibration = QStringLiteral("module 5EB17000, made by O'Neil & <Co>");
        QCOMPARE(row(device::sessionReportHtml(r), QStringLiteral("Calibration")),
                 QStringLiteral("module 5EB17000, made by O'Neil &amp; &lt;Co&gt;"));
    }
};

QTEST_GUILESS_MAIN(TestPathExport)
#include "test_path_export.moc"
