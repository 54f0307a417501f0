// The walk page's figures and the status bar say how the link is doing in words and colour:
// green streaming as it should, amber open but losing samples, silent or slower than the
// module, red down. Fed crafted health, the expected text is the assessment's closed form.
#include <QLabel>
#include <QtTest>

#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/widgets/eliding_label.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/walk_figures.h"
#include "test_support.h"

using namespace beltnav;

class TestWalkFigures : public QObject {
    Q_OBJECT
  private slots:
    void linkFigureSaysHowTheLinkIs_data() {
        QTest::addColumn<int>("state");
        QTest::addColumn<double>("rate_hz");
        QTest::addColumn<int>("lost");
        QTest::addColumn<int>("lost_recent");
        QTest::addColumn<double>("frame_age_s");
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("colour");
        const int open = static_cast<int>(device::Transport::State::Open);
        const int reconnecting = static_cast<int>(device::Transport::State::Reconnecting);
        QTest::newRow("good") << open << 100.0 << 0 << 0 << 0.01 << "100 Hz · lost 0"
                              << "#1b7a3a";
        QTest::newRow("lost long ago") << open << 100.0 << 7 << 0 << 0.01 << "100 Hz · lost 7"
                                       << "#1b7a3a";
        QTest::newRow("losing") << open << 99.0 << 7 << 4 << 0.01
                                << "99 Hz · lost 7 (4 in the last 10 s)"
                                << "#b26a00";
        // A bursty link's 1 s rate jitters: 85 % of the module's rate is not a fault, 61 % is.
        QTest::newRow("jitter") << open << 85.0 << 0 << 0 << 0.01 << "85 Hz · lost 0"
                                << "#1b7a3a";
        QTest::newRow("slow") << open << 61.0 << 0 << 0 << 0.01 << "61 of 100 Hz · lost 0"
                              << "#b26a00";
        QTest::newRow("silent") << open << 0.0 << 0 << 0 << 2.5
                                << "0 Hz · lost 0 · no frame for 2.5 s"
                                << "#b26a00";
        QTest::newRow("down") << reconnecting << 0.0 << 7 << 0 << 3.0 << "reconnecting"
                              << "#b3261e";
    }
    void linkFigureSaysHowTheLinkIs() {
        QFETCH(int, state);
        QFETCH(double, rate_hz);
        QFETCH(int, lost);
        QFETCH(int, lost_recent);
        QFETCH(double, frame_age_s);
        QFETCH(QString, text);
        QFETCH(QString, colour);
        device::LinkHealth h;
        h.state = static_cast<device::Transport::State>(state);
        h.rate_arrival_hz = rate_hz;
        h.samples_lost = static_cast<std::uint64_t>(lost);
        h.samples_lost_recent = static_cast<std::uint64_t>(lost_recent);
        h.last_frame_age_s = frame_age_s;
        h.nominal_rate_hz = 100.0;
        widgets::WalkFigures figures;
        figures.setLinkHealth(h);
        QCOMPARE(figures.text(QStringLiteral("link")), text);
        const auto* label = figures.findChild<QLabel*>(QStringLiteral("figure_link"));
        QVERIFY(label);
        QVERIFY2(label->styleSheet().contains(colour), qPrintable(label->styleSheet()));
        // The status bar takes the same colour for the same quality.
        widgets::MainWindow window;
        window.setLinkStatus(QStringLiteral("module · ") + text, device::assessLink(h));
        const auto* status = window.findChild<QLabel*>(QStringLiteral("linkStatus"));
        QVERIFY(status);
        QCOMPARE(status->text(), QStringLiteral("module · ") + text);
        QVERIFY2(status->styleSheet().contains(colour), qPrintable(status->styleSheet()));
    }

    // The walk's holes in the samples: "none", or how many and how long in amber, since the
    // path is missing what was walked in them.
    void gapsFigureSaysWhatIsMissing() {
        widgets::WalkFigures figures;
        device::LiveProcessorDiagnostics d;
        figures.setFigures(d);
        QCOMPARE(figures.text(QStringLiteral("gaps")), QStringLiteral("none"));
        const auto* label = figures.findChild<QLabel*>(QStringLiteral("figure_gaps"));
        QVERIFY(label && label->styleSheet().isEmpty());
        d.time_gaps = 2;
        d.time_gap_s = 3.24;
        figures.setFigures(d);
        QCOMPARE(figures.text(QStringLiteral("gaps")), QStringLiteral("2 · 3.2 s missing"));
        QVERIFY(label->styleSheet().contains(QStringLiteral("#b26a00")));
        // The tooltip names the threshold the processor counts with, not a fixed 0.5 s.
        QVERIFY2(label->toolTip().startsWith(QStringLiteral("Holes in the samples longer than "
                                                            "0.5 s")),
                 qPrintable(label->toolTip()));
        d.gap_threshold_s = 1.25;
        figures.setFigures(d);
        QVERIFY(
            label->toolTip().startsWith(QStringLiteral("Holes in the samples longer than 1.25 s")));
    }

    // A link that loses samples has the longest summary of all. The walk page's column is as
    // wide as the figures are when the link is good; there the summary is not clipped mid-glyph:
    // it ends in "…" and stays whole as the label's text.
    void aLongLinkSummaryKeepsTheColumn() {
        widgets::WalkFigures figures;
        device::LinkHealth h;
        h.state = device::Transport::State::Open;
        h.rate_arrival_hz = 100.0;
        h.nominal_rate_hz = 100.0;
        h.last_frame_age_s = 0.01;
        figures.setLinkHealth(h);
        const int width = figures.sizeHint().width();
        h.samples_lost = 123456;
        h.samples_lost_recent = 1234;
        figures.setLinkHealth(h);
        const QString whole = QStringLiteral("100 Hz · lost 123456 (1234 in the last 10 s)");
        QCOMPARE(figures.text(QStringLiteral("link")), whole);
        figures.resize(width, figures.sizeHint().height());
        figures.show();
        QVERIFY(QTest::qWaitForWindowExposed(&figures));
        auto* label = figures.findChild<widgets::ElidingLabel*>(QStringLiteral("figure_link"));
        QVERIFY(label);
        QVERIFY(label->isElided());
        QVERIFY2(label->shownText().endsWith(QStringLiteral("…")), qPrintable(label->shownText()));
        QVERIFY(whole.startsWith(label->shownText().chopped(1)));
        figures.grab().save(test::testOutputDir() + QStringLiteral("/walk_figures_losing.png"));
    }
};

QTEST_MAIN(TestWalkFigures)
#include "test_walk_figures.moc"
