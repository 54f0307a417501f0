// Live plots on a simulated walk: every buffered sample drawn once, the ZARU shading where the
// heading estimator was stationary, markers one per step, the rolling window and pause.
#include <qcustomplot.h>

#include <QStandardPaths>
#include <QTest>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/scenario.h"
#include "beltnav/widgets/live_plots.h"
#include "test_support.h"

using namespace beltnav;

namespace {
// A processor and the plots drawing it, 900 × 500 px, with a time window (s).
struct Rig {
    explicit Rig(double window_s) {
        plots.resize(900, 500);
        plots.setProcessor(&processor);
        plots.setWindow_s(window_s);
    }
    device::LiveProcessor processor;
    widgets::LivePlots plots;
};
}  // namespace

class TestLivePlots : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { beltnav::test::startWithAFreshProfile(); }

    void rateAxisShowsTurnsWhole() {
        // The rectangle's corners turn the body faster than the 2 rad/s floor of the ω3D axis:
        // after each refresh the axis spans every ω3D sample in the window.
        Rig rig(20.0);
        auto& p = rig.processor;
        auto& plots = rig.plots;
        device::ScenarioSimulator sim(device::rectangleWalkScenario(25.2, 7.0, 2));
        p.setCalibration(device::toCoreCalibration(sim.unitErrors()));
        core::RawSample raw;
        double max_seen = 0.0;
        int batches = 0;
        while (sim.next(raw)) {
            p.processRaw(raw, raw.t_s);
            if (++batches % 100 != 0)
                continue;
            plots.refresh();
            const QCPRange x = plots.rateGraph()->keyAxis()->range();
            double in_window = 0.0;
            for (auto it = plots.rateGraph()->data()->constBegin();
                 it != plots.rateGraph()->data()->constEnd(); ++it)
                if (it->key >= x.lower && it->key <= x.upper)
                    in_window = std::max(in_window, it->value);
            max_seen = std::max(max_seen, in_window);
            const QCPRange y = plots.rateGraph()->valueAxis()->range();
            QVERIFY2(y.upper >= in_window,
                     qPrintable(QStringLiteral("axis %1 < ω3D %2").arg(y.upper).arg(in_window)));
            QVERIFY(y.upper >= 2.0);
            // The short strips keep to a few labels as their ranges grow (a turn's ψ spans
            // 100-400°): five had been drawn into 45 px, over the axis title.
            plots.plot()->replot();
            for (const QCPAxis* axis :
                 {plots.rateGraph()->valueAxis(), plots.headingGraph()->valueAxis()}) {
                int labels = 0;
                for (double v : axis->tickVector())
                    labels += axis->range().contains(v) ? 1 : 0;
                QVERIFY2(labels >= 2 && labels <= 4,
                         qPrintable(QStringLiteral("%1 ticks over %2 to %3")
                                        .arg(labels)
                                        .arg(axis->range().lower)
                                        .arg(axis->range().upper)));
            }
            // ψ in eighth turns or coarser: a corner of the walk reads off the axis.
            for (double v : plots.headingGraph()->valueAxis()->tickVector())
                QVERIFY2(std::abs(std::remainder(v, 45.0)) < 1e-9, qPrintable(QString::number(v)));
        }
        QVERIFY2(max_seen > 2.0, qPrintable(QString::number(max_seen)));  // the case is met
    }

    void drawsWhatTheProcessorBuffered() {
        Rig rig(15.0);
        auto& p = rig.processor;
        auto& plots = rig.plots;
        plots.show();
        QVERIFY(QTest::qWaitForWindowExposed(&plots));
        device::ScenarioSimulator sim(device::straightWalkScenario(20.0, 4));
        p.setCalibration(device::toCoreCalibration(sim.unitErrors()));
        core::RawSample raw;
        int batches = 0;
        while (sim.next(raw)) {
            p.processRaw(raw, raw.t_s);
            if (++batches % 50 == 0)
                plots.refresh();  // several pulls, as the timer would make them
        }
        plots.refresh();

        // The plots hold the window and 2 s before it, every such sample once.
        const auto& ring = p.samples();
        const double cut = ring.back().t_s - 15.0 - 2.0;
        std::size_t kept = 0, stationary = 0, shaded = 0;
        for (auto s = ring.beginSeq(); s < ring.endSeq(); ++s) {
            if (ring.at(s).t_s < cut)
                continue;
            ++kept;
            stationary += ring.at(s).stationary ? 1 : 0;
        }
        QVERIFY(kept < ring.size());
        QCOMPARE(std::size_t(plots.filteredGraph()->dataCount()), kept);
        QCOMPARE(std::size_t(plots.rateGraph()->dataCount()), kept);
        // Shading exactly where the ZARU was active.
        for (auto it = plots.stationaryGraph()->data()->constBegin();
             it != plots.stationaryGraph()->data()->constEnd(); ++it)
            shaded += it->value > 0.0 ? 1 : 0;
        QCOMPARE(shaded, stationary);
        QVERIFY(stationary > 0);
        // One marker of each kind per step in the kept span.
        int n_max = 0, n_min = 0, n_step = 0;
        for (const auto& st : p.pipeline().steps()) {
            n_max += st.event.t_max_s >= cut ? 1 : 0;
            n_min += st.event.t_min_s >= cut ? 1 : 0;
            n_step += st.event.t_s >= cut ? 1 : 0;
        }
        QVERIFY(n_step > 10);
        QCOMPARE(plots.maxPeakGraph()->dataCount(), n_max);
        QCOMPARE(plots.minPeakGraph()->dataCount(), n_min);
        QCOMPARE(plots.stepGraph()->dataCount(), n_step);
        // A wider window pulls the trimmed samples back from the ring.
        plots.setWindow_s(60.0);
        QCOMPARE(std::size_t(plots.filteredGraph()->dataCount()), ring.size());
        QCOMPARE(std::size_t(plots.stepGraph()->dataCount()), p.pipeline().steps().size());
        plots.setWindow_s(15.0);
        // The window ends at the newest sample, in the walk's time (from its first sample).
        const double t0_s = p.firstSampleTime_s();
        QCOMPARE(t0_s, ring.at(ring.beginSeq()).t_s);
        const QCPRange x = plots.plot()->axisRect(0)->axis(QCPAxis::atBottom)->range();
        BELTNAV_COMPARE_NEAR(x.upper, ring.back().t_s - t0_s, 1e-9);
        BELTNAV_COMPARE_NEAR(x.size(), 15.0, 1e-9);

        // Paused: the view stays put; resumed, it catches up from the rings.
        plots.setPaused(true);
        const device::LiveSample last = ring.back();
        for (int i = 1; i <= 200; ++i) {
            core::RawSample still = raw;
            still.t_s = last.t_s + 0.01 * i;
            p.processRaw(still, still.t_s);
        }
        plots.refresh();
        QCOMPARE(plots.plot()->axisRect(0)->axis(QCPAxis::atBottom)->range().upper, x.upper);
        plots.setPaused(false);
        BELTNAV_COMPARE_NEAR(plots.plot()->axisRect(0)->axis(QCPAxis::atBottom)->range().upper,
                             p.samples().back().t_s - t0_s, 1e-9);
        QTest::qWait(100);  // the queued replot
        QVERIFY(plots.grab().save(beltnav::test::testOutputDir() + "/live_plots_unit.png"));

        // A reset empties the plots.
        p.reset();
        QCOMPARE(plots.filteredGraph()->dataCount(), 0);
    }
};

QTEST_MAIN(TestLivePlots)
#include "test_live_plots.moc"
