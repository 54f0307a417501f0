// The first run: without hardware the virtual module streams at once and the welcome panel
// (only when asked for: tests and --screenshot get none) says so, never modal; its buttons
// reach the calibrate page, the walk page and the example walk; "Don't show again" sticks
// across starts and Help > Welcome brings it back; File > Open Example lists the bundled
// examples and opens them.
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QDateTime>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QMenu>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <cmath>
#include <utility>

#include "beltnav/core/metrics.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/example_files.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_page.h"
#include "beltnav/widgets/welcome_panel.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;

namespace {
app::Workstation::Options firstRun() {
    app::Workstation::Options o;
    o.welcome = true;
    return o;
}
app::Workstation::Options onVirtualModule() {
    app::Workstation::Options o;
    o.force_virtual = true;
    return o;
}
QPushButton* button(QWidget* root, const char* name) {
    return root->findChild<QPushButton*>(QString::fromLatin1(name));
}
}  // namespace

namespace {
// The replay's steps within a bout (widened by the ±0.3 s tolerance) against its contacts.
core::StepMatchResult boutScore(const device::LiveProcessor& processor, const test::RealBout& b) {
    std::vector<double> det;
    for (const auto& s : processor.pipeline().steps())
        if (s.event.t_s >= b.start_s - 0.3 && s.event.t_s <= b.end_s + 0.3)
            det.push_back(s.event.t_s);
    return core::matchSteps(b.initial_contacts_s, det, 0.3);
}
}  // namespace

class TestWelcome : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { beltnav::test::startWithAFreshProfile(); }
    void cleanupTestCase() { QSettings().clear(); }

    void noPanelUnlessAsked() {
        app::Workstation ws(app::Workstation::Options{});
        ws.show();
        QVERIFY(ws.welcomePanel() == nullptr);
        QVERIFY(ws.window()->findChild<widgets::WelcomePanel*>() == nullptr);
    }

    void firstRunStreamsAndWelcomes() {
        app::Workstation ws(firstRun());
        ws.show();
        // The virtual module streams at once, with nothing attached.
        QCOMPARE(ws.transport()->kind(), QStringLiteral("virtual"));
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->samples().size() > 50, 5000);
        auto* panel = ws.welcomePanel();
        QVERIFY(panel);
        QVERIFY(panel->isVisible());
        QVERIFY(ws.window()->isAncestorOf(panel));
        QVERIFY(QApplication::activeModalWidget() == nullptr);
        const QString where = panel->findChild<QLabel*>("welcomeWhere")->text();
        QVERIFY2(where.contains("virtual belt module"), qPrintable(where));
        const QString steps = panel->findChild<QLabel*>("welcomeSteps")->text();
        QCOMPARE(steps.count("<br>") + 1, 4);  // four short lines after the "where" line
        for (const char* what : {"Calibrate", "Walk", "Replay", "rfcomm"})
            QVERIFY2(steps.contains(QLatin1String(what)), what);
        // The panel fits without squeezing the pages.
        QVERIFY(panel->height() < 260);
        QVERIFY(ws.window()->pages()->height() > 450);
        // And the window keeps its 1280 × 800 (a 1280 × 800 or 1366 × 768 screen): the pages
        // scroll rather than push the window taller.
        QVERIFY2(ws.window()->minimumSizeHint().height() <= 768,
                 qPrintable(QString::number(ws.window()->minimumSizeHint().height())));
        QCOMPARE(ws.window()->size(), QSize(1280, 800));
        QTest::qWait(100);
        QVERIFY(ws.saveScreenshot(test::testOutputDir() + "/welcome.png"));
    }

    void buttonsGoWhereTheySay() {
        app::Workstation ws(firstRun());
        ws.show();
        auto* panel = ws.welcomePanel();
        QVERIFY(panel);
        QTest::mouseClick(button(panel, "welcomeWalk"), Qt::LeftButton);
        QCOMPARE(ws.window()->pages()->currentWidget(), static_cast<QWidget*>(ws.walkPage()));
        QTest::mouseClick(button(panel, "welcomeCalibrate"), Qt::LeftButton);
        QCOMPARE(ws.window()->pages()->currentIndex(), ws.calibrationPageIndex());
        // The example walk: the simulated rectangle replays on the example plan, true path on.
        ws.walkPage()->replayBar()->setSpeed(0.0);
        QTest::mouseClick(button(panel, "welcomeExample"), Qt::LeftButton);
        QCOMPARE(ws.window()->pages()->currentWidget(), static_cast<QWidget*>(ws.walkPage()));
        QVERIFY(ws.walkPage()->processor()->replaying());
        QVERIFY(ws.walkPage()->floorPlan()->hasPlan());
        QVERIFY(ws.walkPage()->truth().has_value());
        QTRY_VERIFY_WITH_TIMEOUT(ws.walkPage()->processor()->diagnostics().steps > 60, 60000);
        QTest::mouseClick(button(panel, "welcomeConnect"), Qt::LeftButton);
        QVERIFY(ws.connectionPanel()->isVisible());
    }

    void dontShowAgainSticks() {
        {
            app::Workstation ws(firstRun());
            ws.show();
            auto* panel = ws.welcomePanel();
            QVERIFY(panel);
            panel->dontShowAgainCheck()->setChecked(true);
            QTest::mouseClick(panel->closeButton(), Qt::LeftButton);
            QVERIFY(!panel->isVisible());
            // Closed: the space above the pages is given back.
            QVERIFY(!ws.window()->findChild<QWidget*>("bannerHolder")->isVisible());
        }
        app::Workstation again(firstRun());
        again.show();
        QVERIFY(again.welcomePanel() == nullptr);
        again.window()->actions().welcome->trigger();  // Help > Welcome
        QVERIFY(again.welcomePanel());
        QVERIFY(again.welcomePanel()->isVisible());
        QVERIFY(again.welcomePanel()->dontShowAgainCheck()->isChecked());
        QSettings().remove("welcome/dontShowAgain");
    }

    void openExampleMenuListsTheBundle() {
        app::Workstation ws(app::Workstation::Options{});
        ws.show();
        QMenu* menu = ws.window()->exampleMenu();
        QVERIFY(menu);
        QStringList files;
        QAction* plan = nullptr;
        for (QAction* a : menu->actions()) {
            if (a->isSeparator())
                continue;
            const QString path = a->data().toString();
            QVERIFY2(QFileInfo::exists(path), qPrintable(a->text()));
            files << QFileInfo(path).fileName();
            if (path.endsWith(".svg"))
                plan = a;
        }
        for (const char* want : {"walk-rectangle.bnrec", "walk-line.bnrec",
                                 "calibration-six-poses.bnrec", "floor-plan-courtyard.svg"})
            QVERIFY2(files.contains(QLatin1String(want)), qPrintable(files.join(", ")));
        // "with true path" only where a path overlay will show: the simulated walks, not the
        // real walk, whose reference is contacts and bouts, nor a calibration session, whose
        // truth walks nowhere. A plan is named once as one.
        auto text = [menu](const char* file) {
            for (QAction* a : menu->actions())
                if (a->objectName() == QStringLiteral("example:") + QLatin1String(file))
                    return a->text();
            return QString();
        };
        QVERIFY2(text("walk-rectangle.bnrec").contains(QStringLiteral("with true path")),
                 qPrintable(text("walk-rectangle.bnrec")));
        const QString real = text("real-walk-ha001-test5.bnrec");
        QVERIFY2(!real.isEmpty() && !real.contains(QStringLiteral("true path")), qPrintable(real));
        QCOMPARE(text("calibration-six-poses.bnrec"), QStringLiteral("Calibration six poses"));
        QCOMPARE(text("floor-plan-courtyard.svg"), QStringLiteral("Courtyard (floor plan)"));
        QVERIFY(plan);
        ws.walkPage()->floorPlan()->clearPlan();  // a plan kept from an earlier start
        QVERIFY(!ws.walkPage()->floorPlan()->hasPlan());
        plan->trigger();
        QVERIFY(ws.walkPage()->floorPlan()->hasPlan());
        QCOMPARE(ws.window()->pages()->currentWidget(), static_cast<QWidget*>(ws.walkPage()));
        QString error;
        QVERIFY(!ws.openExample("/nonexistent/walk-x.bnrec", &error));
        QVERIFY(!error.isEmpty());
    }

    // The bundled real walk, imported at build time as a recording, from the Open Example
    // menu: it replays with the identity calibration of its header (the data are already SI,
    // whatever calibration the user has set) and its steps match the reference contacts of the
    // CSV's truth as well as `beltnav-cli track` on the CSV does (at least 8 of 9).
    void realWalkExampleReplays() {
        app::Workstation ws(onVirtualModule());
        ws.window()->resize(1280, 800);
        ws.show();
        QAction* real = nullptr;
        for (QAction* a : ws.window()->exampleMenu()->actions())
            if (QFileInfo(a->data().toString()).fileName() ==
                QLatin1String("real-walk-ha001-test5.bnrec"))
                real = a;
        QVERIFY(real);
        auto* page = ws.walkPage();
        core::Calibration users;
        users.accel_bias_mps2 = core::Vec3(0.3, -0.2, 0.1);  // a belt unit's, not this sensor's
        ws.setCalibration(users);
        page->replayBar()->setSpeed(0.0);
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        real->trigger();
        QVERIFY(finished.wait(60000));
        QVERIFY(page->processor()->calibration() == core::Calibration{});

        const QString csv = device::findExample(device::exampleDirectories(),
                                                QStringLiteral("real-walk-ha001-test5.csv"));
        test::RealWalk walk;
        QString error;
        QVERIFY2(test::loadRealWalk(csv, walk, &error), qPrintable(error));
        QCOMPARE(walk.bouts.size(), std::size_t(1));
        const auto m = boutScore(*page->processor(), walk.bouts.front());
        qInfo("real walk example: %d steps in the bout, %d of %d contacts matched", m.detected,
              m.true_positives, m.reference);
        QCOMPARE(m.reference, 9);
        QVERIFY(m.true_positives >= 8 && m.detected <= 10);
        // The path is drawn step by step.
        QTRY_COMPARE_WITH_TIMEOUT(page->floorPlan()->drawnSteps().size(),
                                  page->processor()->pipeline().steps().size(), 5000);
        page->floorPlan()->fitAll();
        QTest::qWait(150);  // a refresh tick and the plots' queued replot
        QVERIFY(ws.saveScreenshot(test::testOutputDir() + "/real_walk_example.png"));
        // It came from a CSV: when it was recorded is not known, and its report says so (it
        // used to say 1970-01-01, the time an import wrote in the header).
        const QString report = test::testOutputDir() + "/real_walk_example_report.html";
        QVERIFY2(page->exportReport(report, &error), qPrintable(error));
        QFile html(report);
        QVERIFY(html.open(QIODevice::ReadOnly));
        const QByteArray text = html.readAll();
        QVERIFY2(text.contains("<tr><th>Started</th><td>unknown</td></tr>"), text.constData());
        QSettings().remove("calibration/current");  // the stand-in calibration stays here
    }

    // Open Recording… takes a CSV walk of another IMU: imported on the fly, it replays and
    // its steps match the reference contacts; a CSV that is no IMU walk is refused with its
    // name in the message and nothing started. What an import cut short by a crash left in
    // the cache two hours ago is removed by the next import, and said; a .part written a
    // minute ago (another beltnav importing now) is left alone.
    void csvWalkReplaysThroughImport() {
        app::Workstation ws(onVirtualModule());
        ws.show();
        auto* page = ws.walkPage();
        const QString cache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) +
                              QStringLiteral("/imported");
        QVERIFY(QDir().mkpath(cache));
        const QString crashed = cache + QStringLiteral("/crashed.bnrec.part");
        const QString importing = cache + QStringLiteral("/importing.bnrec.part");
        for (const auto& [path, age_s] : {std::pair{crashed, 7200}, std::pair{importing, 60}}) {
            QFile f(path);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("BNREC partial");
            QVERIFY(f.flush());  // a write after setFileTime would make it new again
            QVERIFY(f.setFileTime(QDateTime::currentDateTimeUtc().addSecs(-age_s),
                                  QFileDevice::FileModificationTime));
        }
        QSignalSpy activity(page, &widgets::WalkPage::activity);
        QTemporaryDir dir;
        const QString bad = dir.filePath("not-a-walk.csv");
        {
            QFile f(bad);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("t_s,pressure_hpa\n0.00,1013.2\n");
        }
        QString error;
        QVERIFY(!page->startReplay(bad, 0.0, &error));
        QVERIFY2(error.contains("not-a-walk.csv"), qPrintable(error));
        QVERIFY(!page->processor()->replaying());

        const QString csv = test::mobgapDir() + QStringLiteral("/MS001_Test5_Trial1.csv");
        test::RealWalk walk;
        QVERIFY2(test::loadRealWalk(csv, walk, &error), qPrintable(error));
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        QVERIFY2(page->startReplay(csv, 0.0, &error), qPrintable(error));
        QVERIFY(finished.wait(60000));
        QVERIFY(page->processor()->calibration() == core::Calibration{});
        const auto m = boutScore(*page->processor(), walk.bouts.front());
        qInfo("CSV replay: %d of %d contacts matched, %d detections", m.true_positives, m.reference,
              m.detected);
        QVERIFY(m.reference >= 8);
        QVERIFY(m.true_positives >= m.reference - 1 && m.detected <= m.reference + 1);
        QVERIFY(!QFileInfo::exists(crashed));
        QVERIFY(QFileInfo::exists(importing));
        QVERIFY(QFile::remove(importing));
        bool said = false;
        for (const auto& args : activity)
            said = said || args.at(0).toString().contains(QStringLiteral("crashed.bnrec.part"));
        QVERIFY(said);
    }

    // The CSV is imported on a worker thread: while MS001's 227 s walk is converted, this
    // thread's event loop keeps running (a 1 ms timer is served; a blocking import serves it
    // not once), and the replay then starts on the imported file as before.
    void csvImportKeepsTheEventLoopRunning() {
        app::Workstation ws(onVirtualModule());
        ws.show();
        auto* page = ws.walkPage();
        const QString csv = test::mobgapDir() + QStringLiteral("/MS001_Test11_Trial1.csv");
        int ticks = 0;
        QTimer tick;
        tick.setInterval(1);
        QObject::connect(&tick, &QTimer::timeout, [&ticks] { ++ticks; });
        tick.start();
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        QElapsedTimer clock;
        clock.start();
        QString error;
        QVERIFY2(page->startReplay(csv, 0.0, &error), qPrintable(error));
        const qint64 ms = clock.elapsed();
        const int ticks_during = ticks;
        tick.stop();
        qInfo("import and replay start: %lld ms, %d timer ticks served meanwhile", ms,
              ticks_during);
        QVERIFY(ticks_during > 0);
        QVERIFY(page->processor()->replaying() || finished.count() == 1);
        QVERIFY(finished.count() == 1 || finished.wait(60000));
        QVERIFY(page->processor()->pipeline().steps().size() > 100);
    }

    // A long CSV import shows its progress and can be cancelled from its dialog: two hours of
    // 100 Hz samples (some 0.6 s to import here) are still being converted when the dialog
    // shows; once it reads 30 % the Cancel button is clicked. The replay does not start, no
    // half-written recording is left in the cache, and the activity line says so. Cancelled
    // while that same walk replays from its cache, the import leaves both alone: the replay
    // goes on and the cached recording is whole. The page then replays a real walk as before.
    void csvImportCanBeCancelled() {
        QTemporaryDir dir;
        const QString csv = dir.filePath(QStringLiteral("two-hours.csv"));
        QVERIFY(test::writeLongImuCsv(csv, 720'000));
        app::Workstation ws(onVirtualModule());
        ws.show();
        auto* page = ws.walkPage();
        // At once: two hours import in well under a second here, and a faster machine must
        // still see the dialog before the import ends.
        page->setImportDialogDelay(0);
        const QString cached = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) +
                               QStringLiteral("/imported/two-hours.bnrec");
        QFile::remove(cached);

        // Opens `csv` and clicks Cancel once the progress dialog reads 30 %.
        auto openAndCancel = [&](QString* error) {
            int value_at_cancel = -1;
            QTimer poll;
            poll.setInterval(10);
            QObject::connect(&poll, &QTimer::timeout, [&] {
                auto* busy = page->findChild<QProgressDialog*>(QStringLiteral("importProgress"));
                if (!busy || !busy->isVisible() || value_at_cancel >= 0)
                    return;
                QCOMPARE(busy->maximum(), 100);
                if (busy->value() >= 30) {
                    value_at_cancel = busy->value();
                    auto* cancel = busy->findChild<QPushButton*>();
                    QVERIFY(cancel);
                    QTest::mouseClick(cancel, Qt::LeftButton);
                }
            });
            poll.start();
            const bool started = page->startReplay(csv, 1.0, error);
            qInfo("cancelled at %d %%: \"%s\"", value_at_cancel, qPrintable(*error));
            return !started && value_at_cancel >= 30 && value_at_cancel < 100 &&
                   error->contains(QStringLiteral("cancelled"));
        };

        QSignalSpy activity(page, &widgets::WalkPage::activity);
        QString error;
        QVERIFY2(openAndCancel(&error), qPrintable(error));
        QVERIFY(!page->processor()->replaying());
        QVERIFY(!QFileInfo::exists(cached));
        bool said = false;
        for (const auto& args : activity)
            said = said || args.at(0).toString().contains(QStringLiteral("cancelled"));
        QVERIFY(said);

        // Replaying the walk in real time, then opening it again and cancelling.
        QVERIFY2(page->startReplay(csv, 1.0, &error), qPrintable(error));
        const qint64 cached_size = QFileInfo(cached).size();
        QVERIFY(cached_size > 720'000 * 30);
        const device::ReplayTransport* replay = page->processor()->replayTransport();
        QVERIFY(replay);
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        QVERIFY2(openAndCancel(&error), qPrintable(error));
        QCOMPARE(page->processor()->replayTransport(), replay);
        // It keeps delivering (the cancel did not stop or cut its file), from where it was.
        const std::uint64_t samples = page->processor()->diagnostics().samples;
        QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > samples + 20, 5000);
        QCOMPARE(finished.count(), 0);
        QCOMPARE(QFileInfo(cached).size(), cached_size);

        const QString walk = test::mobgapDir() + QStringLiteral("/MS001_Test5_Trial1.csv");
        QVERIFY2(page->startReplay(walk, 0.0, &error), qPrintable(error));
        QVERIFY(finished.count() == 1 || finished.wait(60000));
        QVERIFY(page->processor()->pipeline().steps().size() > 5);
    }

    // The application quits (the window is closed, --quit-after) while a CSV imports. A
    // quitting application's event loops serve nothing, so the import must not wait for a
    // queued "done": it is cancelled, joined, and starts no replay. It used to spin for ever.
    void quittingDuringAnImportCancelsIt() {
        QTemporaryDir dir;
        const QString csv = dir.filePath(QStringLiteral("long.csv"));
        QVERIFY(test::writeLongImuCsv(csv, 720'000));
        app::Workstation ws(onVirtualModule());
        ws.show();
        auto* page = ws.walkPage();
        for (const int delay_ms : {60'000, 0}) {  // before the dialog shows, and while it does
            page->setImportDialogDelay(delay_ms);
            QTimer quit;
            quit.setSingleShot(true);
            QObject::connect(&quit, &QTimer::timeout, [] { QCoreApplication::exit(0); });
            quit.start(20);
            QElapsedTimer clock;
            clock.start();
            QString error;
            const bool started = page->startReplay(csv, 1.0, &error);
            qInfo("returned after %lld ms: \"%s\"", clock.elapsed(), qPrintable(error));
            QVERIFY(!started);
            QVERIFY2(error.contains(QStringLiteral("cancelled")), qPrintable(error));
            QVERIFY(!page->processor()->replaying());
            // exec() clears the quit again when it starts and when it ends.
            QTimer::singleShot(0, [] { QCoreApplication::exit(0); });
            QCoreApplication::exec();
        }
    }
};

QTEST_MAIN(TestWelcome)
#include "test_welcome.moc"
