// The walk page driven as a user would, offscreen: K fitted with the known-distance dialog on a
// straight walk, then a simulated 25.2 m × 7 m rectangle recording replayed at max speed
// through the GUI. The drawn path is judged against the simulator's truth, the plot markers
// against the pipeline's step events, and screenshots are saved for people to look at.
#include <qcustomplot.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTimeZone>
#include <QTimer>
#include <QToolButton>
#include <algorithm>
#include <memory>

#include "beltnav/core/metrics.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/example_files.h"
#include "beltnav/device/json_file.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/replay_transport.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/serial_number.h"
#include "beltnav/device/virtual_module.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/device/walker_profile.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/eliding_label.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "beltnav/widgets/known_distance_dialog.h"
#include "beltnav/widgets/live_plots.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_figures.h"
#include "beltnav/widgets/walk_overview.h"
#include "beltnav/widgets/walk_page.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;
using widgets::WalkPage;

namespace {
std::vector<double> keys(QCPGraph* g) {
    std::vector<double> k;
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it)
        k.push_back(it->key);
    return k;
}
std::vector<double> values(QCPGraph* g) {
    std::vector<double> v;
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it)
        v.push_back(it->value);
    return v;
}

bool replay(WalkPage* page, const QString& path) {
    QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
    QString error;
    if (!page->startReplay(path, 0.0, &error)) {
        qWarning("%s", qPrintable(error));
        return false;
    }
    return finished.wait(60000);
}
// The text of row `key` of the HTML walk report at `path`, or a marker when it has none.
QString reportRow(const QString& path, const QString& key) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return QStringLiteral("(no file)");
    const QRegularExpression re(
        QStringLiteral("<tr><th>%1</th><td>(.*?)</td></tr>").arg(QRegularExpression::escape(key)));
    const QRegularExpressionMatch m = re.match(QString::fromUtf8(f.readAll()));
    return m.hasMatch() ? m.captured(1) : QStringLiteral("(no row)");
}
/// The walker the bundled examples bring (example-walker.json); false with `error` set when
/// it cannot be read.
bool exampleWalker(device::WalkerProfile& walker, QString* error) {
    QJsonObject o;
    return device::readJsonObjectFile(device::findExample(device::exampleDirectories(),
                                                          QStringLiteral("example-walker.json")),
                                      o, error) &&
           device::fromJson(o, walker, error);
}

/// The workstation on the virtual module, replaying `path` as `--replay` does.
app::Workstation::Options replayingOnTheVirtualModule(const QString& path) {
    app::Workstation::Options options;
    options.force_virtual = true;
    options.replay = path;
    return options;
}

/// The workstation on the virtual module, opened on the walk page.
app::Workstation::Options onTheWalkPage() {
    app::Workstation::Options options;
    options.force_virtual = true;
    options.page = QStringLiteral("walk");
    return options;
}

// Shows the workstation on the walk page and waits for its virtual module's first samples;
// the page and the module's transport, or nulls when any of that fails.
std::pair<WalkPage*, device::VirtualTransport*> showOnTheVirtualModule(app::Workstation& ws) {
    ws.show();
    auto* page = ws.window()->findChild<WalkPage*>();
    auto* transport = qobject_cast<device::VirtualTransport*>(ws.transport());
    if (!page || !transport ||
        !QTest::qWaitFor([&] { return transport->module() && ws.link()->sampleCount() > 0; }, 5000))
        return {nullptr, nullptr};
    return {page, transport};
}

// Shows the workstation, waits for the virtual module's first samples and starts a walk
// recorded to disk; null when any of that fails.
WalkPage* startRecordedWalk(app::Workstation& ws) {
    ws.show();
    auto* page = ws.window()->findChild<WalkPage*>();
    if (!page || !QTest::qWaitFor([&] { return ws.link()->sampleCount() > 0; }, 5000))
        return nullptr;
    page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
    page->startWalk();
    return page->session()->recording() ? page : nullptr;
}

// Lets the virtual module lose samples with `probability` for `ms`, then waits until 30 good
// ones have come in, so that every loss has been seen by the host.
bool loseSamples(app::Workstation& ws, device::VirtualModule* module, double probability, int ms) {
    module->setLinkFaults(0.0, 0.0, probability);
    QTest::qWait(ms);
    module->setLinkFaults(0.0, 0.0, 0.0);
    const std::size_t from = ws.link()->sampleCount();
    return QTest::qWaitFor([&] { return ws.link()->sampleCount() > from + 30; }, 5000);
}
}  // namespace

class TestWalkPage : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        beltnav::test::startWithAFreshProfile();
        QVERIFY(dir_.isValid());
    }

    // beltnav --replay FILE: the window opens on the walk page, where the replay plays, at the
    // operator's replay speed, kept between runs (it opened on the last page used, and always
    // played at 1×, which it then kept as the operator's). A --page asked for still wins.
    void replayFromTheCommandLine() {
        const QString path = dir_.filePath("cli-replay.bnrec");
        QString error;
        QVERIFY2(
            device::recordScenario(device::straightWalkScenario(20.0, 5), path, nullptr, &error),
            qPrintable(error));
        {
            app::Workstation::Options options;
            options.force_virtual = true;
            options.page = QStringLiteral("calibrate");  // the last page used
            app::Workstation ws(options);
            ws.show();
            QTRY_COMPARE(ws.window()->pages()->currentIndex(), ws.calibrationPageIndex());
            ws.window()->close();  // which keeps the page for the next start
        }
        QSettings().setValue(QStringLiteral("walk/replaySpeed"), 4.0);
        app::Workstation::Options options = replayingOnTheVirtualModule(path);
        app::Workstation ws(options);
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_COMPARE(ws.window()->pages()->currentWidget(), static_cast<QWidget*>(page));
        QTRY_VERIFY(page->processor()->replaying());
        QCOMPARE(page->processor()->replayTransport()->speed(), 4.0);
        QCOMPARE(page->replayBar()->speed(), 4.0);
        // It reads as a replay, stopped in its own bar: the session's Stop is the live walk's.
        QTRY_COMPARE(page->figures()->text("state"), QStringLiteral("replaying"));
        QVERIFY(!page->findChild<QPushButton*>(QStringLiteral("stopWalk"))->isEnabled());

        options.page = QStringLiteral("calibrate");
        app::Workstation on_calibrate(options);
        on_calibrate.show();
        QTest::qWait(50);
        QCOMPARE(on_calibrate.window()->pages()->currentIndex(),
                 on_calibrate.calibrationPageIndex());
    }

    // A bundled example given to --replay (what tools/run.sh does headless) plays as File ▸
    // Open Example plays it, with the walker it brings; the same recording copied elsewhere is
    // the operator's own and plays plainly, with their walker.
    void anExampleFromTheCommandLinePlaysAsTheMenuPlaysIt() {
        device::WalkerProfile brought;
        QString error;
        QVERIFY2(exampleWalker(brought, &error), qPrintable(error));
        const QString example =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        QVERIFY(!example.isEmpty());
        const QString copy = dir_.filePath(QStringLiteral("walk-line.bnrec"));
        QFile::remove(copy);
        QVERIFY(QFile::copy(example, copy));
        // A link by another name to the example is the example.
        const QString link = dir_.filePath(QStringLiteral("my-walk.bnrec"));
        QFile::remove(link);
        QVERIFY(QFile::link(example, link));
        for (const QString& path : {example, link, copy}) {
            app::Workstation ws(replayingOnTheVirtualModule(path));
            ws.show();
            auto* page = ws.window()->findChild<WalkPage*>();
            QVERIFY(page);
            page->setProfile(device::WalkerProfile{});  // the unfitted Default walker
            QTRY_VERIFY(page->processor()->replaying());
            const QString walker = page->findChild<QLabel*>(QStringLiteral("replayWalker"))->text();
            QVERIFY2(walker.contains(brought.name) == (path != copy), qPrintable(walker));
            page->stopReplay();
        }
    }

    void rectangleReplayThroughTheGui() {
        const app::Workstation::Options options = onTheWalkPage();
        app::Workstation ws(options);
        ws.window()->resize(1280, 800);
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_COMPARE(ws.window()->pages()->currentWidget(), static_cast<QWidget*>(page));

        // Recordings of the simulator, with their truth beside them.
        const device::Scenario rect = device::rectangleWalkScenario(25.2, 7.0, 3);
        const QString rect_path = dir_.filePath("rectangle.bnrec");
        device::Truth truth;
        QString error;
        device::RecordingHeader rect_header;  // recorded in another season, another hour
        rect_header.start_time_utc = QDateTime(QDate(2024, 1, 2), QTime(3, 4, 5), QTimeZone::utc());
        QVERIFY2(device::recordScenario(rect, rect_path, &truth, &error, rect_header),
                 qPrintable(error));
        QVERIFY(device::saveTruth(truth, dir_.filePath("rectangle.truth.json")));
        const QString line_path = dir_.filePath("line.bnrec");
        device::Truth line_truth;
        QVERIFY(device::recordScenario(device::straightWalkScenario(30.0, 11), line_path,
                                       &line_truth, &error));
        // The unit's calibration, as the calibration wizard would have left it.
        ws.setCalibration(device::toCoreCalibration(truth.calibration));
        QCOMPARE(page->processor()->calibration(), device::toCoreCalibration(truth.calibration));

        // Walk a known distance: replay the straight walk, fit K in the dialog.
        page->setProfile(device::WalkerProfile{});  // settings of earlier runs do not count
        QVERIFY(replay(page, line_path));
        const double k_before = page->profile().step_length.k;
        QTimer::singleShot(0, this, [&] {
            auto* dialog =
                qobject_cast<widgets::KnownDistanceDialog*>(QApplication::activeModalWidget());
            QVERIFY(dialog);
            dialog->setDistance_m(line_truth.distance_m);
            dialog->grab().save(beltnav::test::testOutputDir() + "/known_distance_dialog.png");
            dialog->accept();
        });
        QTest::mouseClick(page->findChild<QPushButton*>("knownDistance"), Qt::LeftButton);
        const double k = page->profile().step_length.k;
        qInfo("known distance %.2f m: K %.4f (was %.4f)", line_truth.distance_m, k, k_before);
        QVERIFY(std::abs(k - k_before) > 1e-3);

        // The example plan, aligned so its corridor's centre line starts at the origin.
        widgets::PlanAlignment plan;
        plan.image_path = QStringLiteral(":/beltnav/examples/floor-plan-courtyard.svg");
        plan.metres_per_pixel = 32.0 / 2400.0;  // 32 m drawn 2400 px wide
        plan.origin_m = QPointF(-3.4, 10.5);
        plan.start_m = QPointF(truth.trajectory.front().position_m.x(),
                               truth.trajectory.front().position_m.y());
        plan.start_heading_rad = truth.trajectory.front().heading_rad;
        page->floorPlan()->setAlignment(plan);
        QVERIFY(page->floorPlan()->hasPlan());
        page->plots()->setWindow_s(60.0);

        // The rectangle at max speed through the page.
        QVERIFY(replay(page, rect_path));
        QVERIFY(page->truth().has_value());
        const auto& steps = page->processor()->pipeline().steps();
        QTRY_COMPARE_WITH_TIMEOUT(page->floorPlan()->drawnSteps().size(), steps.size(), 5000);
        QTRY_COMPARE_WITH_TIMEOUT(std::size_t(page->plots()->stepGraph()->dataCount()),
                                  steps.size(), 5000);

        // The drawn path against the truth at each step time.
        const auto& drawn = page->floorPlan()->drawnSteps();
        std::vector<Eigen::Vector2d> est, ref;
        for (std::size_t i = 0; i < drawn.size(); ++i) {
            est.emplace_back(drawn[i].x(), drawn[i].y());
            ref.push_back(device::truthPositionAt(truth, steps[i].event.t_s));
        }
        const double rms = core::rmsPairedError_m(est, ref);
        qInfo("GUI rectangle: %zu steps drawn (truth %zu), RMS %.3f m = %.2f %% of %.2f m",
              drawn.size(), truth.steps.size(), rms, 100.0 * rms / truth.distance_m,
              truth.distance_m);
        QVERIFY(drawn.size() + 2 >= truth.steps.size());
        QVERIFY2(rms <= 0.02 * truth.distance_m, qPrintable(QString::number(rms)));
        BELTNAV_COMPARE_NEAR(page->rmsErrorAgainstTruth(), rms, 1e-9);

        // Markers one for one with the pipeline's steps.
        const auto max_t = keys(page->plots()->maxPeakGraph());
        const auto max_a = values(page->plots()->maxPeakGraph());
        const auto min_t = keys(page->plots()->minPeakGraph());
        const auto min_a = values(page->plots()->minPeakGraph());
        const auto step_t = keys(page->plots()->stepGraph());
        QCOMPARE(max_t.size(), steps.size());
        QCOMPARE(min_t.size(), steps.size());
        for (std::size_t i = 0; i < steps.size(); ++i) {
            QCOMPARE(max_t[i], steps[i].event.t_max_s);
            QCOMPARE(max_a[i], steps[i].event.a_max_mps2);
            QCOMPARE(min_t[i], steps[i].event.t_min_s);
            QCOMPARE(min_a[i], steps[i].event.a_min_mps2);
            QCOMPARE(step_t[i], steps[i].event.t_s);
        }
        // Figures show the pipeline's numbers.
        QTRY_COMPARE_WITH_TIMEOUT(page->figures()->text("steps"), QString::number(steps.size()),
                                  2000);
        // "Turned" is the turn since the start, continuous: the truth's own direction of
        // travel summed along its path (three corners of the rectangle: about +270°), where
        // "Heading" is within ±180°.
        double truth_turn_deg = 0.0;
        for (std::size_t i = 1; i < truth.trajectory.size(); ++i)
            truth_turn_deg += core::wrapAngle_rad(truth.trajectory[i].heading_rad -
                                                  truth.trajectory[i - 1].heading_rad) *
                              core::kRadToDeg;
        const QString turned = page->figures()->text("turned");
        QVERIFY2(turned.startsWith(QLatin1Char('+')) && turned.endsWith(QStringLiteral(" °")),
                 qPrintable(turned));
        const double shown_turn = turned.mid(1, turned.size() - 3).toDouble();
        qInfo("turned: shown %s, truth %.1f°", qPrintable(turned), truth_turn_deg);
        BELTNAV_COMPARE_NEAR(shown_turn, truth_turn_deg, 5.0);
        QVERIFY(std::abs(page->figures()->text("heading").chopped(2).toDouble()) <= 180.0);

        // Exports.
        QString e;
        QVERIFY2(page->exportPath(dir_.filePath("path.csv"), &e), qPrintable(e));
        QFile csv(dir_.filePath("path.csv"));
        QVERIFY(csv.open(QIODevice::ReadOnly));
        const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
        QCOMPARE(lines.front(), QByteArray("t_s,x_m,y_m,heading_rad,step_length_m"));
        QCOMPARE(std::size_t(lines.size() - 1), steps.size());
        const QString out = beltnav::test::testOutputDir();
        QVERIFY(page->exportReport(out + "/walk_report.html", &e));
        // The walk started when its recording did, not when the report was written.
        QFile report(out + "/walk_report.html");
        QVERIFY(report.open(QIODevice::ReadOnly));
        const QString started = rect_header.start_time_utc.toLocalTime().toString(Qt::ISODate);
        QVERIFY2(QString::fromUtf8(report.readAll())
                     .contains(QStringLiteral("<tr><th>Started</th><td>%1</td></tr>").arg(started)),
                 qPrintable(started));
        // Three figures, each with its caption: the path, every step of the walk, and the
        // signals of the plots' window (which the caption says is not the whole walk).
        report.seek(0);
        const QString html = QString::fromUtf8(report.readAll());
        QCOMPARE(html.count(QStringLiteral("<figure>")), 3);
        // A disk that fills while the figures are written: no report that reads as complete
        // without them, and the reason names the figure.
        {
            QTemporaryDir full;
            const QString path = full.filePath(QStringLiteral("walk.html"));
            QVERIFY(!test::underFileSizeLimit(1024, [&] { return page->exportReport(path, &e); }));
            QVERIFY2(e.startsWith(QStringLiteral("cannot write %1: ")
                                      .arg(full.filePath(QStringLiteral("walk-plan.png")))),
                     qPrintable(e));
            QVERIFY(!QFileInfo::exists(path));
            QCOMPARE(QDir(full.path()).entryList(QDir::Files | QDir::Hidden), QStringList());
        }
        // The turn as the Walk box shows it, and the distance error against the truth's own
        // length: the pipeline's distance less the truth's, in metres and per cent.
        QVERIFY2(html.contains(QStringLiteral("<tr><th>Turned</th><td>%1</td></tr>").arg(turned)),
                 qPrintable(turned));
        const double err_m = page->processor()->diagnostics().distance_m - truth.distance_m;
        QVERIFY(std::abs(err_m) > 0.01);  // a sign to show, in both figures
        const QString sign = err_m > 0.0 ? QStringLiteral("+") : QString();
        const QString err = QStringLiteral("%1%2 m (%1%3 %)")
                                .arg(sign)
                                .arg(err_m, 0, 'f', 2)
                                .arg(100.0 * err_m / truth.distance_m, 0, 'f', 2);
        qInfo("report distance error: %s", qPrintable(err));
        // The simulator's recording has every sample: no hole in it to warn of.
        QVERIFY(html.contains(QStringLiteral(
            "<tr><th>Gaps in the samples</th><td>none longer than 0.5 s</td></tr>")));
        QVERIFY2(
            html.contains(QStringLiteral("<tr><th>Distance error</th><td>%1</td></tr>").arg(err)),
            qPrintable(err));
        QVERIFY(html.contains(QStringLiteral("<img src=\"walk_report-steps.png\"")));
        const double shown_s =
            std::min(page->plots()->window_s(), page->processor()->diagnostics().elapsed_s);
        QVERIFY2(html.contains(QStringLiteral("The signals of the last %1 s")
                                   .arg(QString::number(shown_s, 'f', 0))),
                 qPrintable(html));
        const QImage overview(out + "/walk_report-steps.png");
        QCOMPARE(overview.size(), QSize(2000, 1200));  // 1000 × 600 at twice the pixels
        // Its data: one point per step of the pipeline, the cadence from the step times.
        const double t0 = page->processor()->diagnostics().first_t_s;
        const widgets::WalkOverviewSeries series = widgets::walkOverviewSeries(steps, t0);
        QCOMPARE(series.t_s.size(), steps.size());
        QVERIFY(std::isnan(series.cadence_spm.front()));
        for (std::size_t i = 1; i < steps.size(); ++i) {
            BELTNAV_COMPARE_NEAR(series.t_s[i], steps[i].event.t_s - t0, 1e-12);
            BELTNAV_COMPARE_NEAR(series.cadence_spm[i],
                                 60.0 / (steps[i].event.t_s - steps[i - 1].event.t_s), 1e-9);
            BELTNAV_COMPARE_NEAR(series.length_m[i], steps[i].length_m, 0.0);
        }
        // The report's signal figure is the legend and the plots, without the controls above
        // them: as wide as the plot, shorter than the whole widget by the control bar.
        const QImage figure(out + "/walk_report-signals.png");
        QVERIFY(!figure.isNull());
        const auto* plot = page->plots()->plot();
        const auto* pause = page->plots()->findChild<QToolButton*>("plotPause");
        QVERIFY(pause);
        // In device pixels: on a 2× screen the figure has twice the widget's pixels.
        const double dpr = plot->devicePixelRatioF();
        QCOMPARE(figure.width(), qRound(plot->width() * dpr));
        QVERIFY(figure.height() > qRound(plot->height() * dpr));
        QVERIFY2(figure.height() <= qRound((page->plots()->height() - pause->height()) * dpr),
                 qPrintable(QString("figure %1 px, widget %2 px, control bar %3 px")
                                .arg(figure.height())
                                .arg(page->plots()->height())
                                .arg(pause->height())));
        QVERIFY(page->floorPlan()->exportSvg(out + "/floor_plan.svg", &e));

        QTest::qWait(100);
        QVERIFY(ws.window()->grab().save(out + "/walk_page.png"));
        QVERIFY(page->floorPlan()->grab().save(out + "/floor_plan.png"));
        QVERIFY(page->plots()->grab().save(out + "/live_plots.png"));
    }

    void demoRunsOnTheVirtualModule() {
        const app::Workstation::Options options = onTheWalkPage();
        app::Workstation ws(options);
        ws.window()->resize(1280, 800);
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        auto* run = page->findChild<QPushButton*>("runDemo");
        QTRY_VERIFY_WITH_TIMEOUT(run->isEnabled(), 3000);
        // Each time the plot draws new steps, the counter beside it already shows them (it
        // lagged by up to its 100 ms tick).
        int draws = 0;
        QStringList mismatches;
        const auto watch = connect(page->plots(), &widgets::LivePlots::stepsDrawn, this, [&] {
            ++draws;
            const QString shown = page->figures()->text("steps");
            const int drawn = page->plots()->stepGraph()->dataCount();
            if (shown != QString::number(drawn))
                mismatches << QStringLiteral("%1 shown, %2 drawn").arg(shown).arg(drawn);
        });
        QTest::mouseClick(run, Qt::LeftButton);
        QCOMPARE(page->session()->state(), device::WalkState::kCountdown);
        QVERIFY(page->truth().has_value());
        QTRY_VERIFY_WITH_TIMEOUT(page->figures()->text("state").startsWith("stand still"), 3000);
        // The status line says what to do now, and once walking, no longer "stand still".
        auto* status = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
        QVERIFY(status);
        QVERIFY2(status->text().contains("stand still"), qPrintable(status->text()));
        QTest::qWait(1500);
        QVERIFY(ws.window()->grab().save(beltnav::test::testOutputDir() + "/walk_countdown.png"));
        QTRY_COMPARE_WITH_TIMEOUT(page->session()->state(), device::WalkState::kWalking, 8000);
        QVERIFY2(status->text().startsWith("Walking"), qPrintable(status->text()));
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 4, 8000);
        QTRY_VERIFY_WITH_TIMEOUT(draws >= 3, 3000);
        disconnect(watch);
        QVERIFY2(mismatches.isEmpty(), qPrintable(mismatches.join(QStringLiteral("; "))));
        QVERIFY(ws.window()->grab().save(beltnav::test::testOutputDir() + "/walk_demo.png"));
        page->stopWalk();
        QCOMPARE(page->session()->state(), device::WalkState::kStopped);
    }

    // Two walks recorded within one second keep two files, and closing the window while
    // the second records keeps every sample it had written (it used to detach the recorder
    // from a link already destroyed: a use-after-free under ASan).
    void closingWhileRecordingKeepsTheWalk() {
        const app::Workstation::Options options = onTheWalkPage();
        auto ws = std::make_unique<app::Workstation>(options);
        ws->show();
        auto* page = ws->window()->findChild<WalkPage*>();
        QVERIFY(page);
        page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
        auto* start = page->findChild<QPushButton*>(QStringLiteral("startWalk"));
        QTRY_VERIFY_WITH_TIMEOUT(start->isEnabled() && ws->link()->sampleCount() > 0, 5000);
        QTest::mouseClick(start, Qt::LeftButton);
        const QString first = page->session()->recordingPath();
        QVERIFY(page->session()->recording());
        page->stopWalk();
        QTest::mouseClick(start, Qt::LeftButton);
        const QString second = page->session()->recordingPath();
        QVERIFY(page->session()->recording());
        QVERIFY2(second != first, qPrintable(second));
        QVERIFY(QFileInfo::exists(first));
        const std::size_t from = ws->link()->sampleCount();
        QTRY_VERIFY_WITH_TIMEOUT(ws->link()->sampleCount() > from + 50, 5000);
        const std::size_t received = ws->link()->sampleCount() - from;
        ws.reset();

        device::RecordingReader reader;
        QString error;
        QVERIFY2(reader.open(second, &error), qPrintable(error));
        const auto samples = device::sampleFrames(reader.readAll());
        QVERIFY2(samples.size() >= received, qPrintable(QString::number(samples.size())));
        QVERIFY(!reader.diagnostics().truncated());
        QCOMPARE(reader.diagnostics().corrupt_bytes, 0u);
    }

    // F5 and Shift+F5 can do what the buttons can, no more. F5 in the middle of a recorded
    // walk used to throw the walk away and split its recording in two files; Shift+F5 during
    // a replay stopped the session while the replay went on counting steps.
    // Tab follows the page from top to bottom: through the plan bar, then into the plan
    // under it (the plan used to come before its own bar).
    // Before the first Start the Walk box shows no walk: the processor runs on the live
    // samples for the plots, but the time since the connection is no walk's elapsed time.
    void theFiguresWaitForAWalk() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().elapsed_s > 1.0, 5000);
        auto* figures = page->findChild<widgets::WalkFigures*>();
        QVERIFY(figures);
        QTest::qWait(400);  // the figures' refresh
        QCOMPARE(figures->text(QStringLiteral("elapsed")), QStringLiteral("00:00.0"));
        QCOMPARE(figures->text(QStringLiteral("steps")), QStringLiteral("0"));
        QCOMPARE(figures->text(QStringLiteral("cadence")), QStringLiteral("—"));
        page->startWalk();
        QTRY_VERIFY_WITH_TIMEOUT(
            figures->text(QStringLiteral("elapsed")) >= QStringLiteral("00:01.0"), 5000);
        page->stopWalk();
    }

    void tabGoesThroughThePlanBarBeforeThePlan() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        ws.window()->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(ws.window()));
        auto* no_plan = page->findChild<QToolButton*>(QStringLiteral("noPlan"));
        QVERIFY(no_plan);
        no_plan->setFocus(Qt::TabFocusReason);
        QTRY_COMPARE(QApplication::focusWidget(), no_plan);
        QTest::keyClick(no_plan, Qt::Key_Tab);
        QCOMPARE(QApplication::focusWidget(), page->floorPlan());
    }

    void theWalkKeysFollowTheButtons() {
        app::Workstation ws(onTheWalkPage());
        WalkPage* page = startRecordedWalk(ws);
        QVERIFY(page);
        const auto& a = ws.window()->actions();
        auto* start = page->findChild<QPushButton*>(QStringLiteral("startWalk"));
        auto* stop = page->findChild<QPushButton*>(QStringLiteral("stopWalk"));
        QVERIFY(!start->isEnabled() && stop->isEnabled());
        QVERIFY(!a.start_walk->isEnabled() && a.stop_walk->isEnabled());
        const QString path = page->session()->recordingPath();
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().elapsed_s > 1.0, 5000);
        const double elapsed = page->processor()->diagnostics().elapsed_s;
        QTest::keyClick(ws.window(), Qt::Key_F5);
        page->startWalk();  // as a script or a stale shortcut would: refused all the same
        QVERIFY(page->processor()->diagnostics().elapsed_s >= elapsed);
        QVERIFY(page->session()->recording());
        QCOMPARE(page->session()->recordingPath(), path);
        QVERIFY(page->session()->state() == device::WalkState::kCountdown ||
                page->session()->state() == device::WalkState::kWalking);
        a.stop_walk->trigger();
        QCOMPARE(page->session()->state(), device::WalkState::kStopped);
        QVERIFY(a.start_walk->isEnabled() && !a.stop_walk->isEnabled());
        // F5 on another page starts the walk where it can be seen.
        ws.window()->showPage(0);
        QVERIFY(ws.window()->pages()->currentWidget() != page);
        QTest::keyClick(ws.window(), Qt::Key_F5);
        QCOMPARE(page->session()->state(), device::WalkState::kCountdown);
        QCOMPARE(ws.window()->pages()->currentWidget(), page);
        a.stop_walk->trigger();

        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        QVERIFY(!line.isEmpty());
        QString error;
        QVERIFY2(page->startReplay(line, 1.0, &error), qPrintable(error));  // real time
        QVERIFY(!a.start_walk->isEnabled() && !a.stop_walk->isEnabled());
        page->stopWalk();
        QVERIFY(page->processor()->replaying());
        QCOMPARE(page->session()->state(), device::WalkState::kCountdown);
        page->stopReplay();
    }

    // Stop in the replay bar part-way through a replay ends the replay's walk too: it used to
    // go on as a walk on the live link that no one had started, with Start walk and Stop both
    // greyed out, the rate locked and Quit asking about it. Then no walk is on screen: the
    // Walk box's Elapsed ran on over the live samples, and the report exported them.
    void stoppingAReplayPartWayEndsItsWalk() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        const auto& a = ws.window()->actions();
        QVERIFY(a.start_walk->isEnabled() && !a.stop_walk->isEnabled());  // nothing runs yet
        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        QString error;
        QVERIFY2(page->startReplay(line, 1.0, &error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 150, 5000);
        auto* stop_replay =
            page->replayBar()->findChild<QPushButton*>(QStringLiteral("replayStop"));
        QVERIFY(stop_replay && stop_replay->isEnabled());
        QTest::mouseClick(stop_replay, Qt::LeftButton);
        QVERIFY(!page->processor()->replaying());
        QCOMPARE(page->session()->state(), device::WalkState::kStopped);
        QVERIFY(page->findChild<QPushButton*>(QStringLiteral("startWalk"))->isEnabled());
        QVERIFY(a.start_walk->isEnabled() && !a.stop_walk->isEnabled());
        QVERIFY2(ws.runningWork().isEmpty(), qPrintable(ws.runningWork().join("; ")));
        QTest::qWait(300);  // live samples come: no walk counts them
        QCOMPARE(page->session()->state(), device::WalkState::kStopped);
        // Nor does the Walk box (its Elapsed ran on over the live samples), nor an export.
        QVERIFY(!page->hasWalk());
        QVERIFY(page->processor()->diagnostics().elapsed_s > 0.2);
        QTest::qWait(200);  // the figures' refresh
        QCOMPARE(page->figures()->text(QStringLiteral("elapsed")), QStringLiteral("00:00.0"));
        const QString report = dir_.filePath(QStringLiteral("after-replay-stop.html"));
        QVERIFY(!page->exportReport(report, &error));
        QVERIFY2(error.startsWith(QStringLiteral("No walk")), qPrintable(error));
        QVERIFY(!QFileInfo::exists(report));
        QVERIFY(!page->exportPath(dir_.filePath(QStringLiteral("after-replay-stop.csv")), &error));
        QVERIFY2(error.startsWith(QStringLiteral("No walk")), qPrintable(error));
    }

    // A file that cannot be replayed changes nothing: the live walk goes on recording to its
    // file, and a replay on screen keeps playing with its walker, truth and plan. Both used
    // to end before the file was looked at.
    void aFileThatCannotBeReplayedChangesNothing() {
        const QString bad = dir_.filePath(QStringLiteral("not-a-recording.bnrec"));
        {
            QFile f(bad);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("this is no recording\n");
        }
        app::Workstation ws(onTheWalkPage());
        WalkPage* page = startRecordedWalk(ws);
        QVERIFY(page);
        const QString path = page->session()->recordingPath();
        QString error;
        QVERIFY(!page->startReplay(bad, 0.0, &error));
        QVERIFY2(error.contains(QStringLiteral("bad magic")), qPrintable(error));
        QVERIFY(page->session()->recording());
        QCOMPARE(page->session()->recordingPath(), path);
        QVERIFY(page->session()->state() == device::WalkState::kCountdown ||
                page->session()->state() == device::WalkState::kWalking);
        QVERIFY(!page->processor()->replaying());
        page->stopWalk();

        const QString rectangle = device::findExample(device::exampleDirectories(),
                                                      QStringLiteral("walk-rectangle.bnrec"));
        page->replayBar()->setSpeed(1.0);
        QVERIFY2(ws.openExample(rectangle, &error), qPrintable(error));
        QVERIFY(page->truth().has_value());
        const double k = page->processor()->pipeline().settings().step_length.k;
        const QString plan = page->floorPlan()->alignment().image_path;
        QVERIFY(!plan.isEmpty());
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 100, 5000);
        QVERIFY(!page->startReplay(bad, 0.0, &error));
        QVERIFY(page->processor()->replaying());
        QVERIFY(page->truth().has_value());
        QCOMPARE(page->processor()->pipeline().settings().step_length.k, k);
        QCOMPARE(page->floorPlan()->alignment().image_path, plan);
        const std::uint64_t samples = page->processor()->diagnostics().samples;
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > samples + 50, 5000);
        QVERIFY(page->findChild<QPushButton*>(QStringLiteral("replayStop"))->isEnabled());
        page->stopReplay();
        QCOMPARE(page->session()->state(), device::WalkState::kStopped);
    }

    // Ctrl+R and the box are one setting; switched on during a live walk it records from
    // then on, switched off it stops the recording (it used to wait for the next walk).
    void recordSwitchesDuringAWalk() {
        const app::Workstation::Options options = onTheWalkPage();
        app::Workstation ws(options);
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        auto* box = page->findChild<QCheckBox*>(QStringLiteral("recordWalk"));
        QAction* record = ws.window()->actions().record;
        QVERIFY(!box->isChecked() && !record->isChecked());
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 0, 5000);
        page->startWalk();
        QVERIFY(!page->session()->recording());
        record->trigger();  // Ctrl+R
        QVERIFY(box->isChecked());
        QVERIFY(page->session()->recording());
        const QString path = page->session()->recordingPath();
        QTRY_VERIFY_WITH_TIMEOUT(QFileInfo(path).size() > 1000, 5000);
        box->click();
        QVERIFY(!record->isChecked());
        QVERIFY(!page->session()->recording());
        QVERIFY(page->session()->state() == device::WalkState::kCountdown ||
                page->session()->state() == device::WalkState::kWalking);  // the walk goes on
        page->stopWalk();
    }

    // Closing the window while a walk is recorded asks first: No keeps everything running,
    // Yes closes and the recording is complete on disk.
    void closingDuringARecordedWalkAsks() {
        app::Workstation ws(onTheWalkPage());
        WalkPage* page = startRecordedWalk(ws);
        QVERIFY(page);
        const QString path = page->session()->recordingPath();
        QString asked;
        auto answer = [&](QMessageBox::StandardButton button) {
            QTimer::singleShot(0, this, [&asked, button] {
                auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
                QVERIFY(box);
                QCOMPARE(box->objectName(), QStringLiteral("confirmQuit"));
                asked = box->text();
                if (button == QMessageBox::No)
                    box->grab().save(test::testOutputDir() + QStringLiteral("/confirm_quit.png"));
                box->button(button)->click();
            });
        };
        answer(QMessageBox::No);
        QVERIFY(!ws.window()->close());
        QVERIFY2(asked.contains(QFileInfo(path).fileName()), qPrintable(asked));
        QVERIFY(ws.window()->isVisible());
        QVERIFY(page->session()->recording());
        answer(QMessageBox::Yes);
        QVERIFY(ws.window()->close());
        QVERIFY(!ws.window()->isVisible());
    }

    // Stop pressed mid-step on a recorded walk leaves the recording open while the step is
    // finished. Switching port then asks, and Yes ends the walk and closes the file at once:
    // the step would otherwise be finished, and the file go on, with the other port's samples.
    void yesToASwitchEndsAFinishingRecording() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 0, 5000);
        page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
        QString error;
        QVERIFY2(page->runDemo(&error), qPrintable(error));  // the virtual walker walks
        QVERIFY(page->session()->recording());
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 4, 20000);
        QVERIFY(QTest::qWaitFor(  // a step under way: its heel strike seen, its end not yet
            [&] {
                return !std::isnan(
                    page->processor()->pipeline().stepDetector().diagnostics().step_start_t_s);
            },
            3000));
        page->stopWalk();
        QVERIFY(page->processor()->finishing());
        QVERIFY(page->session()->recording());
        QString asked;
        QTimer::singleShot(0, this, [&asked] {
            auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
            QVERIFY(box);
            QCOMPARE(box->objectName(), QStringLiteral("confirmEndWork"));
            asked = box->text();
            box->button(QMessageBox::Yes)->click();
        });
        QTemporaryDir dir;
        ws.connectTo(dir.filePath(QStringLiteral("no-such-rfcomm")));
        QVERIFY2(asked.contains(QStringLiteral("being recorded")), qPrintable(asked));
        QVERIFY(!page->session()->recording());
        QVERIFY(!page->processor()->finishing());
        QVERIFY(page->processor()->held());
    }

    // The demo's truth runs on the scenario's clock, from Run walk; its steps on the link's,
    // from the connection. The RMS error against the truth matches each step with where the
    // simulated walker was at that step (it compared with where the walker was seconds later),
    // and a walk started after the demo is judged against no truth (it kept the demo's).
    void theDemosTruthIsTheDemosOnly() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 300, 10000);  // 3 s connected
        QString error;
        QVERIFY2(page->runDemo(&error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 12, 30000);
        QVERIFY(page->truth());
        QVERIFY(page->processor()->firstSampleTime_s() > 2.5);
        const double rms_m = page->rmsErrorAgainstTruth();
        qInfo("demo after %.1f s connected: RMS %.3f m over %llu steps",
              page->processor()->firstSampleTime_s(), rms_m,
              static_cast<unsigned long long>(page->processor()->diagnostics().steps));
        QVERIFY2(rms_m < 1.2, qPrintable(QString::number(rms_m)));  // on the link's time: 3.1 m
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->held(), 6000);
        page->startWalk();  // a walk of one's own
        QVERIFY(!page->truth());
        QVERIFY(!page->floorPlan()->keyEntries().contains(QStringLiteral("true path")));
        page->stopWalk();
    }

    // A recording cut mid-frame (a full card, a crash) replays as far as it goes, and the
    // end of the replay says the file is damaged: it said "Replay finished" as for a whole one.
    void aCutRecordingIsSaidToBeCut() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        const QString path = dir_.filePath(QStringLiteral("cut.bnrec"));
        QString error;
        QVERIFY2(
            device::recordScenario(device::straightWalkScenario(10.0, 3), path, nullptr, &error),
            qPrintable(error));
        QFile file(path);
        QVERIFY(file.resize(file.size() - 7));  // the last frame cut short
        QSignalSpy said(page, &WalkPage::activity);
        QVERIFY2(page->startReplay(path, 0.0, &error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->session()->state() == device::WalkState::kStopped, 20000);
        QString finished;
        for (const auto& args : said)
            if (args.at(0).toString().startsWith(QStringLiteral("Replay finished")))
                finished = args.at(0).toString();
        QVERIFY2(finished.contains(QStringLiteral("of a damaged recording (")) &&
                     finished.contains(QStringLiteral("cut mid-frame")),
                 qPrintable(finished));
        QVERIFY(page->processor()->diagnostics().steps > 5);  // what was there, replayed
    }

    // A walker chosen during a walk applies from the next walk on (the pipeline keeps the
    // model it started with), so the walk's report names the walker and K it was made with;
    // it named the one chosen since, beside a distance that walker's K did not make.
    void theReportNamesTheModelTheWalkWasMadeWith() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 0, 5000);
        device::WalkerProfile walker;  // not whatever profile an earlier run left current
        walker.name = QStringLiteral("Walker A");
        walker.step_length.k = 0.45;
        page->setProfile(walker);
        const QString first = walker.name;
        QString error;
        QVERIFY2(page->runDemo(&error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 4, 20000);
        const double k_walk = page->processor()->pipeline().settings().step_length.k;
        QCOMPARE(k_walk, 0.45);
        device::WalkerProfile other;
        other.name = QStringLiteral("Walker B");
        other.step_length.k = 0.62;
        page->setProfile(other);  // as choosing it in the Walker box does
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->held(), 6000);
        QCOMPARE(page->processor()->pipeline().settings().step_length.k, k_walk);
        const QString report = dir_.filePath(QStringLiteral("profile-switch.html"));
        QVERIFY2(page->exportReport(report, &error), qPrintable(error));
        QFile f(report);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QString html = QString::fromUtf8(f.readAll());
        QVERIFY2(html.contains(QStringLiteral("<tr><th>Walker</th><td>%1</td></tr>").arg(first)),
                 qPrintable(first));
        QVERIFY2(
            html.contains(
                QStringLiteral("<tr><th>Step-length model</th><td>K %1,").arg(k_walk, 0, 'f', 4)),
            qPrintable(QString::number(k_walk)));

        // A disk that fills during the next export, of a narrower window (a 64 KiB file-size
        // limit stands in for it: the plan, written first, fits; the whole-walk figure, 79 KB,
        // does not) fails it whole: the report and its three figures are the ones written
        // before, byte for byte, and nothing else of the set is left beside them. Before, the
        // new plan replaced the old report's.
        const QDir folder(dir_.path());
        const QStringList set_filter{QStringLiteral("profile-switch*")};
        const QStringList set_files = folder.entryList(set_filter, QDir::Files | QDir::Hidden);
        QCOMPARE(set_files.size(), 4);
        QMap<QString, QByteArray> before;
        for (const QString& name : set_files) {
            QFile file(folder.filePath(name));
            QVERIFY(file.open(QIODevice::ReadOnly));
            before[name] = file.readAll();
            qInfo("%s %lld", qPrintable(name), static_cast<long long>(before[name].size()));
        }
        ws.window()->resize(ws.window()->width() - 120, ws.window()->height());
        QTest::qWait(100);
        QVERIFY(!test::underFileSizeLimit(64 * 1024,
                                          [&] { return page->exportReport(report, &error); }));
        QVERIFY2(error.startsWith(QStringLiteral("cannot write ")), qPrintable(error));
        QCOMPARE(folder.entryList(set_filter, QDir::Files | QDir::Hidden), set_files);
        for (const QString& name : set_files) {
            QFile file(folder.filePath(name));
            QVERIFY(file.open(QIODevice::ReadOnly));
            QVERIFY2(file.readAll() == before[name], qPrintable(name));
        }
        page->setProfile(device::WalkerProfile{});  // the stored current walker as it starts
    }

    // An example replayed with the walker it brings (the operator's is unfitted): the report
    // names that walker and its K, as the Walker box does during the replay. The oracle is the
    // example walker file.
    void anExamplesReportNamesTheWalkerItBrings() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        page->setProfile(device::WalkerProfile{});  // the unfitted Default walker
        device::WalkerProfile brought;
        QString error;
        QVERIFY2(exampleWalker(brought, &error), qPrintable(error));
        QVERIFY(brought.name != page->profile().name);
        QVERIFY(std::abs(brought.step_length.k - page->profile().step_length.k) > 1e-3);
        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        page->replayBar()->setSpeed(0.0);
        QVERIFY2(ws.openExample(line, &error), qPrintable(error));
        QVERIFY(finished.wait(30000));
        const QString report = dir_.filePath(QStringLiteral("example-walker.html"));
        QVERIFY2(page->exportReport(report, &error), qPrintable(error));
        QCOMPARE(reportRow(report, QStringLiteral("Walker")), brought.name.toHtmlEscaped());
        const QString model = reportRow(report, QStringLiteral("Step-length model"));
        QVERIFY2(model.startsWith(QStringLiteral("K %1,").arg(brought.step_length.k, 0, 'f', 4)),
                 qPrintable(model));
        QVERIFY(page->findChild<QLabel*>(QStringLiteral("replayWalker"))
                    ->text()
                    .contains(brought.name));
        page->stopReplay();
    }

    // Run walk during a walk is refused as Start walk is: it restarted the demo, resetting the
    // walk on screen and splitting its recording in two files. A replay still gives way to it.
    void runWalkDuringAWalkIsRefused() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
        auto* run = page->findChild<QPushButton*>(QStringLiteral("runDemo"));
        QTRY_VERIFY_WITH_TIMEOUT(run->isEnabled(), 3000);
        QTest::mouseClick(run, Qt::LeftButton);
        QVERIFY(page->session()->running());
        const QString first = page->session()->recordingPath();
        QVERIFY(!first.isEmpty());
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 100, 5000);
        QVERIFY(!run->isEnabled());
        QString error;
        QVERIFY(!page->runDemo(&error));
        QVERIFY2(error.contains(QStringLiteral("Stop ends it")), qPrintable(error));
        QCOMPARE(page->session()->recordingPath(), first);
        QVERIFY(page->processor()->diagnostics().samples > 100);  // not reset
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(!page->session()->recording(), 5000);
        QTRY_VERIFY_WITH_TIMEOUT(run->isEnabled(), 5000);
        QVERIFY2(page->runDemo(&error), qPrintable(error));  // a new walk, once that one ended
        QVERIFY(page->session()->recordingPath() != first);
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(!page->session()->recording(), 5000);
        // A replay gives way to it (its file is whole): Run walk ends it.
        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        QVERIFY2(page->startReplay(line, 1.0, &error), qPrintable(error));
        QVERIFY(page->session()->running());
        QVERIFY(run->isEnabled());
        QTest::mouseClick(run, Qt::LeftButton);
        QVERIFY(!page->processor()->replaying());
        QVERIFY(page->session()->running());
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(!page->session()->recording(), 5000);
    }

    // Known distance… pressed during a walk and again after its Stop fits that walk once, with
    // the steps it has at the end: the walk on screen had grown by then and went into the fit
    // a second time, as if walked twice.
    void knownDistanceDuringAWalkCountsItOnce() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        page->setProfile(device::WalkerProfile{});
        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        device::Truth truth;
        QVERIFY(device::loadTruth(device::findExample(device::exampleDirectories(),
                                                      QStringLiteral("walk-line.truth.json")),
                                  truth));
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        QString error;
        QVERIFY2(page->startReplay(line, 4.0, &error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->pipeline().steps().size() >= 8, 30000);
        auto* button = page->findChild<QPushButton*>(QStringLiteral("knownDistance"));
        QVERIFY(button && button->isEnabled());
        // Answers the dialog with the walk's distance; the walks it fits and their steps.
        std::vector<std::size_t> fitted_steps;
        auto answer = [&] {
            QTimer::singleShot(0, this, [&] {
                auto* dialog =
                    qobject_cast<widgets::KnownDistanceDialog*>(QApplication::activeModalWidget());
                QVERIFY(dialog);
                dialog->setDistance_m(truth.distance_m);
                fitted_steps.clear();
                for (const auto& w : dialog->walks())
                    fitted_steps.push_back(w.steps.size());
                dialog->accept();
            });
            QTest::mouseClick(button, Qt::LeftButton);
        };
        answer();
        QCOMPARE(fitted_steps.size(), std::size_t{1});
        const std::size_t steps_mid_walk = fitted_steps.front();
        QVERIFY(finished.wait(60000));
        std::vector<core::StepEvent> steps;
        for (const auto& s : page->processor()->pipeline().steps())
            steps.push_back(s.event);
        QVERIFY(steps.size() > steps_mid_walk);
        answer();
        QCOMPARE(fitted_steps, std::vector<std::size_t>{steps.size()});
        // The oracle: the model fitted from that one walk with all its steps.
        const auto alone = device::fitWalkerProfile(
            device::WalkerProfile{}, {core::KnownDistanceWalk{steps, truth.distance_m}}, false);
        QVERIFY(alone);
        BELTNAV_COMPARE_NEAR(page->profile().step_length.k, alone->step_length.k, 1e-12);
        page->stopReplay();
    }

    // What closing the window would end, it names first: a walk that is not recorded, a
    // calibration capture. Answered No, both go on; with nothing running it closes unasked.
    void closingDuringAWalkOrACaptureAsks() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 0, 5000);
        QStringList asked;
        auto answerNo = [&] {
            QTimer::singleShot(0, this, [&asked] {
                auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
                QVERIFY(box);
                asked << box->text();
                box->button(QMessageBox::No)->click();
            });
        };
        page->startWalk();
        QVERIFY(!page->session()->recording());
        answerNo();
        QVERIFY(!ws.window()->close());
        QCOMPARE(asked.size(), 1);
        QVERIFY2(asked[0].contains(QStringLiteral("A walk is running")), qPrintable(asked[0]));
        QVERIFY(page->session()->state() == device::WalkState::kCountdown ||
                page->session()->state() == device::WalkState::kWalking);
        page->stopWalk();

        widgets::CalibrationWizard* wizard = ws.calibrationWizard();
        wizard->startTemperature();  // a 20 min warm-up
        QVERIFY(wizard->busy());
        answerNo();
        QVERIFY(!ws.window()->close());
        QCOMPARE(asked.size(), 2);
        QVERIFY2(asked[1].contains(QStringLiteral("A calibration capture is running")) &&
                     !asked[1].contains(QStringLiteral("walk")),
                 qPrintable(asked[1]));
        QVERIFY(wizard->busy());
        wizard->cancelRun();
        QVERIFY(!wizard->busy());

        // Nothing runs: no question. (Should one come, it is answered No, so the test fails
        // instead of waiting on it.)
        QTimer::singleShot(0, this, [&asked] {
            if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
                asked << box->text();
                box->button(QMessageBox::No)->click();
            }
        });
        QVERIFY(ws.window()->close());
        QCOMPARE(asked.size(), 2);
    }

    // The disk fills during a recorded walk (here: a file-size limit, so writes fail with
    // EFBIG): the page says so in a warning naming the file, the walk goes on with its samples
    // and steps, and the file keeps what was written.
    void aFailedRecordingWarnsAndTheWalkGoesOn() {
        app::Workstation ws(onTheWalkPage());
        ws.window()->resize(1280, 800);
        WalkPage* page = startRecordedWalk(ws);
        QVERIFY(page);
        const QString path = page->session()->recordingPath();
        QTRY_VERIFY_WITH_TIMEOUT(QFileInfo(path).size() > 4096, 5000);

        QMessageBox* warning = nullptr;
        const bool warned = test::underFileSizeLimit(QFileInfo(path).size() + 2000, [&] {
            return QTest::qWaitFor(
                [&] {
                    warning = page->findChild<QMessageBox*>(QStringLiteral("recordingFailed"));
                    return warning != nullptr && warning->isVisible();
                },
                10000);
        });
        QVERIFY(warned);
        QVERIFY2(warning->text().contains(QFileInfo(path).fileName()), qPrintable(warning->text()));
        QVERIFY(!page->session()->recording());
        const std::size_t samples = ws.link()->sampleCount();
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > samples + 50, 5000);  // goes on
        QVERIFY(page->session()->state() == device::WalkState::kWalking ||
                page->session()->state() == device::WalkState::kCountdown);
        QTest::qWait(200);
        QVERIFY(warning->grab().save(test::testOutputDir() +
                                     QStringLiteral("/walk_recording_failed.png")));
        device::RecordingReader reader;
        QVERIFY(reader.open(path));
        const auto frames = reader.readAll();
        QVERIFY(!frames.empty());
        QVERIFY(reader.diagnostics().clean());  // whole frames only, none cut in two
        warning->button(QMessageBox::Ok)->click();
        page->stopWalk();
    }

    // A walk recorded in the workstation keeps the calibration it was corrected with, and
    // the module's rate, in its header: the file read back says so field by field (provenance
    // included), and a replay after the operator has recalibrated still runs on the
    // recording's calibration, not on the new one. Recordings used to store neither, so the
    // CLI tracked them with datasheet scales and a replay with whatever was in effect then.
    void aRecordingKeepsTheCalibrationInEffect() {
        app::Workstation ws(onTheWalkPage());
        device::CalibrationFile in_effect;
        core::Calibration& c = in_effect.calibration;
        c.accel_bias_mps2 = core::Vec3(0.12, -0.08, 0.21);
        c.accel_inv_a.diagonal() = core::Vec3(1.011, 0.994, 1.006);
        c.gyro_temperature.k0 = core::Vec3(0.021, -0.013, 0.034);
        in_effect.operator_name = QStringLiteral("R. Tester");
        in_effect.created_utc = QDateTime(QDate(2026, 5, 1), QTime(8, 15, 0), QTimeZone::utc());
        in_effect.quality.verdict = QStringLiteral("pass");
        QVERIFY(c.validate().empty());
        ws.setCalibrationFile(in_effect);

        WalkPage* page = startRecordedWalk(ws);
        QVERIFY(page);
        const QString path = page->session()->recordingPath();
        QTRY_VERIFY_WITH_TIMEOUT(QFileInfo(path).size() > 4096, 5000);
        page->stopWalk();
        QVERIFY(!page->session()->recording());

        device::RecordingReader reader;
        QString error;
        QVERIFY2(reader.open(path, &error), qPrintable(error));
        QVERIFY(ws.link()->deviceInfo());
        QCOMPARE(reader.header().sample_rate_hz, double(ws.link()->deviceInfo()->sample_rate_hz));
        QVERIFY(!reader.header().calibration.isEmpty());
        const auto stored = device::parseCalibrationFile(
            QJsonDocument(reader.header().calibration).toJson(), &error);
        QVERIFY2(stored, qPrintable(error));
        QVERIFY(stored->calibration == c);
        QCOMPARE(stored->operator_name, in_effect.operator_name);
        QCOMPARE(stored->created_utc, in_effect.created_utc);
        QCOMPARE(stored->quality.verdict, in_effect.quality.verdict);

        ws.setCalibration(core::Calibration{});  // recalibrated since
        QVERIFY2(page->startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(page->processor()->calibration() == c);
        page->stopReplay();
        QVERIFY(page->processor()->calibration() == core::Calibration{});

        // The demo, started while that replay runs, judges the live link's calibration (none),
        // not the replay's, and so borrows the virtual unit's for its walk.
        QVERIFY2(page->startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY2(page->runDemo(&error), qPrintable(error));
        QVERIFY(!page->processor()->replaying());
        auto* virtual_transport = qobject_cast<device::VirtualTransport*>(ws.transport());
        QVERIFY(virtual_transport && virtual_transport->module());
        QVERIFY(page->processor()->calibration() == virtual_transport->module()->trueCalibration());
        page->stopWalk();
    }

    // With no calibration set, the demo borrows the virtual unit's true calibration. A
    // recording of the demo used to store the operator's empty one, so its replay ran on
    // datasheet scales and drew another walk than the one seen live. Now the header holds the
    // unit's own (the module's truth is the oracle), the replay draws the live walk's steps
    // exactly, and the walk report names the calibration each time.
    void theDemoRecordsTheCalibrationItUses() {
        app::Workstation ws(onTheWalkPage());
        ws.setCalibrationFile(device::CalibrationFile{});  // none (an earlier test saved one)
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        const device::VirtualModule* module = virtual_transport->module();
        const core::Calibration unit = module->trueCalibration();
        QVERIFY(!(unit == core::Calibration{}));
        const QString serial = device::serialNumberText(module->deviceInfo().serial_number);

        // The Device box names the calibration the live samples get.
        const auto* in_use = ws.window()->findChild<QLabel*>(QStringLiteral("health_calibration"));
        QVERIFY(in_use);
        QCOMPARE(in_use->text(), QStringLiteral("datasheet"));

        page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
        QString error;
        QVERIFY2(page->runDemo(&error), qPrintable(error));
        QCOMPARE(in_use->text(), QStringLiteral("this module"));
        QVERIFY2(in_use->toolTip().contains(QStringLiteral("true calibration")),
                 qPrintable(in_use->toolTip()));
        QVERIFY(page->session()->recording());
        const QString path = page->session()->recordingPath();
        QVERIFY(page->processor()->calibration() == unit);
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 6, 20000);
        page->stopWalk();
        // The recording ends with the walk: once the step under way at Stop is complete.
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->held(), 5000);
        QVERIFY(!page->session()->recording());
        device::RecordingReader reader;
        QVERIFY2(reader.open(path, &error), qPrintable(error));
        const auto recorded = device::sampleFrames(reader.readAll());
        QVERIFY(!recorded.empty());
        const auto stored = device::parseCalibrationFile(
            QJsonDocument(reader.header().calibration).toJson(), &error);
        QVERIFY2(stored, qPrintable(error));
        QVERIFY(stored->calibration == unit);
        const std::vector<core::PdrStep> live = page->processor()->pipeline().steps();
        QVERIFY(live.size() >= 6);
        // A walk's times start at its first sample: live, the link's clock; replayed, 0.
        const auto& kept = page->processor()->samples();
        QCOMPARE(std::uint64_t(kept.size()), page->processor()->diagnostics().samples);
        const double live_t0_s = kept.at(kept.beginSeq()).t_s;

        const QString live_csv = dir_.filePath(QStringLiteral("demo.csv"));
        QVERIFY2(page->exportPath(live_csv, &error), qPrintable(error));
        const QString live_report = dir_.filePath(QStringLiteral("demo.html"));
        QVERIFY2(page->exportReport(live_report, &error), qPrintable(error));
        const QString live_row = reportRow(live_report, QStringLiteral("Calibration"));
        QVERIFY2(live_row.startsWith(QStringLiteral("module %1, made ").arg(serial)) &&
                     live_row.contains(QStringLiteral("true calibration")),
                 qPrintable(live_row));

        QVERIFY(replay(page, path));
        QCOMPARE(page->processor()->calibrationSource(),
                 device::LiveProcessor::CalibrationSource::kRecording);
        QVERIFY(page->processor()->calibration() == unit);
        // Every live step, the last included: the recording holds the samples that finished it.
        const auto& again = page->processor()->pipeline().steps();
        QCOMPARE(again.size(), live.size());
        const double replay_t0_s =
            page->processor()->samples().at(page->processor()->samples().beginSeq()).t_s;
        // Not bit for bit: the time origins differ, so each dt rounds in its last digit.
        double worst_t_s = 0.0;
        double worst_m = 0.0;
        for (std::size_t i = 0; i < live.size(); ++i) {
            worst_t_s = std::max(worst_t_s, std::abs((again[i].event.t_s - replay_t0_s) -
                                                     (live[i].event.t_s - live_t0_s)));
            worst_m = std::max({worst_m, std::abs(again[i].x_m - live[i].x_m),
                                std::abs(again[i].y_m - live[i].y_m)});
        }
        QVERIFY2(worst_t_s < 1e-9 && worst_m < 1e-9,
                 qPrintable(QStringLiteral("step times %1 s, positions %2 m apart")
                                .arg(worst_t_s)
                                .arg(worst_m)));
        // The exported paths agree too, times included: both count from the walk's first
        // sample (the live one used to count from the connection).
        const QString replay_csv = dir_.filePath(QStringLiteral("demo-replay.csv"));
        QVERIFY2(page->exportPath(replay_csv, &error), qPrintable(error));
        const auto rows = [](const QString& file) {
            std::vector<std::vector<double>> out;
            QFile f(file);
            if (!f.open(QIODevice::ReadOnly))
                return out;
            f.readLine();  // header
            while (!f.atEnd()) {
                std::vector<double> row;
                for (const QByteArray& cell : f.readLine().trimmed().split(','))
                    row.push_back(cell.toDouble());
                out.push_back(row);
            }
            return out;
        };
        const auto live_rows = rows(live_csv);
        const auto replay_rows = rows(replay_csv);
        QCOMPARE(live_rows.size(), live.size());
        QCOMPARE(replay_rows.size(), live_rows.size());
        for (std::size_t i = 0; i < live_rows.size(); ++i)
            for (std::size_t c = 0; c < 5; ++c)
                QVERIFY2(std::abs(live_rows[i][c] - replay_rows[i][c]) < 1e-6,
                         qPrintable(QStringLiteral("row %1 column %2: live %3, replay %4")
                                        .arg(i)
                                        .arg(c)
                                        .arg(live_rows[i][c])
                                        .arg(replay_rows[i][c])));
        const QString replay_report = dir_.filePath(QStringLiteral("demo-replay.html"));
        QVERIFY2(page->exportReport(replay_report, &error), qPrintable(error));
        QCOMPARE(reportRow(replay_report, QStringLiteral("Calibration")),
                 QStringLiteral("the recording's own, ") + live_row);
        page->stopReplay();
        QVERIFY(page->processor()->calibration() == unit);  // still borrowed for the live link
        // A real module does not get the virtual unit's calibration: the operator's comes back
        // (here none) as soon as the link goes to another port.
        ws.connectTo(dir_.filePath(QStringLiteral("no-such-rfcomm")));
        QVERIFY(page->processor()->calibration() == core::Calibration{});
        QCOMPARE(in_use->text(), QStringLiteral("datasheet"));
    }

    // The walk report counts the samples the link lost during the walk, and only then: the
    // module's own count of the samples it withheld is the oracle. Losses before the walk
    // and after its stop are left out.
    void theReportCountsTheWalksLinkLosses() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        device::VirtualModule* module = virtual_transport->module();
        const auto lose = [&](double probability, int ms) {
            return loseSamples(ws, module, probability, ms);
        };
        QVERIFY(lose(0.3, 400));  // before the walk
        const std::uint64_t before = module->diagnostics().samples_lost;
        QVERIFY(before > 0);
        page->startWalk();
        QVERIFY(lose(0.1, 1500));
        const std::uint64_t during = module->diagnostics().samples_lost - before;
        QVERIFY(during > 0);
        page->stopWalk();
        QVERIFY(lose(0.3, 400));  // after the stop
        QVERIFY(module->diagnostics().samples_lost > before + during);

        const QString report = dir_.filePath(QStringLiteral("losses.html"));
        QString error;
        QVERIFY2(page->exportReport(report, &error), qPrintable(error));
        qInfo("module withheld %llu samples during the walk",
              static_cast<unsigned long long>(during));
        QCOMPARE(reportRow(report, QStringLiteral("Link")),
                 QStringLiteral("%1 samples lost, 0 CRC errors, 0 reconnects").arg(during));
    }

    // A recording's floor-plan sidecar that cannot be written (a folder holds its name here)
    // is announced, and the recording goes on; on a good path the sidecar is written whole.
    void aPlanSidecarThatCannotBeWrittenIsAnnounced() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        QTemporaryDir dir;
        QVERIFY(QDir().mkpath(dir.filePath(QStringLiteral("blocked.plan.json"))));
        QSignalSpy said(page, &WalkPage::activity);
        QString error;
        const QString blocked = dir.filePath(QStringLiteral("blocked.bnrec"));
        QVERIFY2(page->startRecording(blocked, &error), qPrintable(error));
        QVERIFY(page->session()->recording());
        QVERIFY(!said.isEmpty());
        const QString text = said.last().at(0).toString();
        QVERIFY2(text.startsWith(QStringLiteral("Recording to blocked.bnrec; its floor plan was "
                                                "not saved: cannot write ")) &&
                     text.endsWith(QStringLiteral("it is a directory")),
                 qPrintable(text));
        const std::size_t from = ws.link()->sampleCount();
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > from + 20, 5000);
        page->stopRecording();
        QVERIFY(QFileInfo(blocked).size() > 1000);  // the samples, recorded all the same

        const QString good = dir.filePath(QStringLiteral("good.bnrec"));
        QVERIFY2(page->startRecording(good, &error), qPrintable(error));
        QCOMPARE(said.last().at(0).toString(), QStringLiteral("Recording to good.bnrec"));
        page->stopRecording();
        QFile plan(dir.filePath(QStringLiteral("good.plan.json")));
        QVERIFY(plan.open(QIODevice::ReadOnly));
        QJsonParseError parse{};
        QVERIFY(QJsonDocument::fromJson(plan.readAll(), &parse).isObject());
        QCOMPARE(parse.error, QJsonParseError::NoError);
    }

    // A replay that comes with no plan is drawn on the operator's plan, not on the plan of the
    // replay before it (an example's courtyard stayed under the next recording opened).
    void aSecondReplayDoesNotKeepTheFirstsPlan() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        widgets::PlanAlignment mine;  // the operator's: no plan, a start of their own
        mine.start_m = QPointF(1.0, 2.0);
        mine.start_heading_rad = 0.25;
        page->floorPlan()->setAlignment(mine);
        widgets::PlanAlignment courtyard;
        courtyard.image_path = QStringLiteral(":/beltnav/examples/floor-plan-courtyard.svg");
        courtyard.metres_per_pixel = 32.0 / 2400.0;
        courtyard.start_m = mine.start_m + QPointF(3.0, -2.0);
        courtyard.start_heading_rad = mine.start_heading_rad + 0.5;
        QVERIFY(courtyard.image_path != mine.image_path);
        const QString line =
            device::findExample(device::exampleDirectories(), QStringLiteral("walk-line.bnrec"));
        WalkPage::ReplayOverrides with_plan;
        with_plan.plan = courtyard;
        QString error;
        QVERIFY2(page->startReplay(line, 1.0, &error, with_plan), qPrintable(error));
        QCOMPARE(page->floorPlan()->alignment().image_path, courtyard.image_path);
        QCOMPARE(page->processor()->pipeline().settings().heading.initial_heading_rad,
                 courtyard.start_heading_rad);
        QVERIFY2(page->startReplay(line, 1.0, &error), qPrintable(error));
        QCOMPARE(page->floorPlan()->alignment().image_path, mine.image_path);
        QCOMPARE(page->floorPlan()->alignment().start_m, mine.start_m);
        // The walk starts from the operator's start again.
        QCOMPARE(page->processor()->pipeline().settings().heading.initial_heading_rad,
                 mine.start_heading_rad);
        page->stopReplay();
        QCOMPARE(page->floorPlan()->alignment().image_path, mine.image_path);
    }

    // During a replay the Walk box's Link row tells of the recording: the samples its link
    // lost (the module's own count of what it withheld while the walk was recorded), not the
    // live link's health behind the replay. Stopping the replay brings the live link back.
    void aReplaysLinkRowIsTheRecordings() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        device::VirtualModule* module = virtual_transport->module();
        QVERIFY(loseSamples(ws, module, 0.3, 400));  // the live link's, before the recording
        QVERIFY(startRecordedWalk(ws) == page);
        const QString path = page->session()->recordingPath();
        QTRY_VERIFY_WITH_TIMEOUT(QFileInfo(path).size() > 4096, 5000);
        const std::uint64_t before = module->diagnostics().samples_lost;
        QVERIFY(loseSamples(ws, module, 0.1, 1000));
        const std::uint64_t recorded_lost = module->diagnostics().samples_lost - before;
        QVERIFY(recorded_lost > 0);
        page->stopWalk();
        QTRY_VERIFY_WITH_TIMEOUT(!page->session()->recording(), 6000);
        const std::uint64_t live_lost = ws.link()->health().samples_lost;
        QVERIFY2(live_lost > recorded_lost, qPrintable(QString::number(live_lost)));

        QString error;
        QVERIFY2(page->startReplay(path, 0.0, &error), qPrintable(error));
        QTRY_VERIFY_WITH_TIMEOUT(page->session()->state() == device::WalkState::kStopped, 10000);
        const QString recorded = QStringLiteral("recorded · lost %1").arg(recorded_lost);
        QTRY_COMPARE_WITH_TIMEOUT(page->figures()->text(QStringLiteral("link")), recorded, 2000);
        QTest::qWait(1200);  // the live link's health ticks do not take the row back
        QCOMPARE(page->figures()->text(QStringLiteral("link")), recorded);

        page->stopReplay();
        const QString live = page->figures()->text(QStringLiteral("link"));
        QVERIFY2(
            live.contains(QStringLiteral(" Hz · lost %1").arg(ws.link()->health().samples_lost)),
            qPrintable(live));
    }

    // The live plots count the walk's own time, as its Elapsed figure does and as the replay
    // of its recording will: a walk started 2 s after connecting used to be drawn from 2 s
    // on (hundreds of seconds, after a long session).
    void livePlotsCountFromTheWalksStart() {
        app::Workstation ws(onTheWalkPage());
        ws.show();
        auto* page = ws.window()->findChild<WalkPage*>();
        QVERIFY(page);
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 200, 5000);
        page->startWalk();
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 100, 5000);
        const auto* filtered = page->plots()->filteredGraph();
        QTRY_VERIFY_WITH_TIMEOUT(filtered->dataCount() > 50, 2000);
        const double t0_s = page->processor()->firstSampleTime_s();
        QVERIFY2(t0_s > 1.5, qPrintable(QString::number(t0_s)));  // the link's clock
        // Every drawn point is its sample's time less the walk's first.
        const auto& ring = page->processor()->samples();
        auto it = filtered->data()->constBegin();
        const double first_key = it->key;
        QCOMPARE(first_key, ring.at(ring.beginSeq()).t_s - t0_s);
        QVERIFY(first_key >= 0.0 && first_key < 0.5);  // (before the mounting is known: none)
        const double last_key = (filtered->data()->constEnd() - 1)->key;
        QVERIFY(last_key <= page->processor()->diagnostics().elapsed_s + 1e-9);
        QVERIFY2(last_key > 0.5, qPrintable(QString::number(last_key)));
        page->stopWalk();
    }

    // A link dropped during a walk leaves a hole in the samples (the module walks on, its
    // output lost). The Walk box and the walk report say how long, and the length agrees
    // with the time the cable was out, measured here on the host's clock.
    // A walk started while the module turns steadily (a swivel chair, here the virtual
    // module's rate table at 30 °/s about its up axis): the alignment cannot tell the turn
    // from gyro bias, and the status line says what it took instead of "heading aligned".
    // Standing still again, the next walk is aligned.
    void aTurnDuringTheStandIsSaid() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        device::VirtualModule* module = virtual_transport->module();
        module->setRateTable(device::CalibrationPose::ZUp, 30.0);
        QTest::qWait(500);  // past the table's ramp (200 °/s²)
        QSignalSpy said(page, &WalkPage::activity);
        page->startWalk();
        QTRY_COMPARE_WITH_TIMEOUT(page->session()->state(), device::WalkState::kWalking, 15000);
        QVERIFY(!said.isEmpty());
        const QString text = said.last().at(0).toString();
        const device::StandCheck& check = page->session()->standCheck();
        QVERIFY2(check.bias_large && std::abs(check.bias_dps - 30.0) < 3.0,
                 qPrintable(QString::number(check.bias_dps)));
        QVERIFY2(
            text.startsWith(QStringLiteral("Walking, but the gyro read %1 °/s during the stand")
                                .arg(check.bias_dps, 0, 'f', 1)),
            qPrintable(text));
        // The whole message reaches the operator: the status line of the default window shows
        // it uncut (a long one ended in "…" before "calibrate the module").
        auto* status =
            ws.window()->findChild<widgets::ElidingLabel*>(QStringLiteral("activityStatus"));
        QVERIFY(status);
        QCOMPARE(status->text(), text);
        QVERIFY2(!status->isElided(), qPrintable(status->shownText()));
        QVERIFY(
            ws.window()->grab().save(beltnav::test::testOutputDir() + "/walk_stand_turning.png"));
        page->stopWalk();

        module->setPose(device::CalibrationPose::ZUp);
        QTest::qWait(500);
        said.clear();
        page->startWalk();
        QTRY_COMPARE_WITH_TIMEOUT(page->session()->state(), device::WalkState::kWalking, 15000);
        QVERIFY(!said.isEmpty());
        QCOMPARE(said.last().at(0).toString(),
                 QStringLiteral("Walking: heading aligned; steps and the path follow as you walk"));
        page->stopWalk();

        // Turning from half a second into the stand (before the ZARU's 1 s): no bias at all.
        said.clear();
        page->startWalk();
        QTest::qWait(500);
        module->setRateTable(device::CalibrationPose::ZUp, 30.0);
        QTRY_COMPARE_WITH_TIMEOUT(page->session()->state(), device::WalkState::kWalking, 15000);
        QVERIFY(!page->session()->standCheck().bias_measured);
        QVERIFY(!said.isEmpty());
        QVERIFY2(said.last().at(0).toString().startsWith(
                     QStringLiteral("Walking, but the walker moved during the stand")),
                 qPrintable(said.last().at(0).toString()));
        QCOMPARE(status->text(), said.last().at(0).toString());
        QVERIFY2(!status->isElided(), qPrintable(status->shownText()));
        page->stopWalk();
    }

    void aDroppedLinkShowsAsAGap() {
        app::Workstation ws(onTheWalkPage());
        const auto [page, virtual_transport] = showOnTheVirtualModule(ws);
        QVERIFY(page && virtual_transport);
        page->startWalk();
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 100, 5000);
        QCOMPARE(page->figures()->text(QStringLiteral("gaps")), QStringLiteral("none"));

        QSignalSpy said(page, &WalkPage::activity);
        QElapsedTimer out;
        virtual_transport->dropLink();
        out.start();
        QTest::qWait(1500);
        virtual_transport->restoreLink();
        const double out_s = double(out.elapsed()) * 1e-3;
        const std::uint64_t back = page->processor()->diagnostics().samples;
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > back + 50, 5000);
        // The drop came during the stand: the walk goes on, its stand counted again from the
        // samples' return (0.5 s ago), and the operator is told.
        QCOMPARE(page->session()->state(), device::WalkState::kCountdown);
        QVERIFY2(page->session()->countdown_s() > 4.0,
                 qPrintable(QString::number(page->session()->countdown_s())));
        QVERIFY(std::any_of(said.begin(), said.end(), [](const QList<QVariant>& args) {
            return args.at(0).toString().contains(QStringLiteral("stand still for 5 s again"));
        }));

        const auto d = page->processor()->diagnostics();
        QCOMPARE(d.time_gaps, std::int64_t{1});
        // Within two of the module's 10 ms ticks of the host's measure, and a little for the
        // event loop turns between the drop, the restore and the timer.
        qInfo("cable out %.3f s on the host clock, gap %.3f s", out_s, d.longest_gap_s);
        BELTNAV_COMPARE_NEAR(d.longest_gap_s, out_s, 0.06);
        QTRY_COMPARE_WITH_TIMEOUT(page->figures()->text(QStringLiteral("gaps")),
                                  QStringLiteral("1 · %1 s missing").arg(d.time_gap_s, 0, 'f', 1),
                                  2000);
        const QString report = dir_.filePath(QStringLiteral("gap.html"));
        QString error;
        QVERIFY2(page->exportReport(report, &error), qPrintable(error));
        const QString row = reportRow(report, QStringLiteral("Gaps in the samples"));
        QVERIFY2(
            row.startsWith(
                QStringLiteral("1 longer than 0.5 s, %1 s in all").arg(d.time_gap_s, 0, 'f', 2)),
            qPrintable(row));
        page->stopWalk();
    }

  private:
    QTemporaryDir dir_;
};

QTEST_MAIN(TestWalkPage)
#include "test_walk_page.moc"
