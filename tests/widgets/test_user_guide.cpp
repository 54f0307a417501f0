// docs/user-guide.md, performed: the real Workstation is driven through each task of the guide
// (first run on the virtual module, calibration through the wizard's buttons, a live walk on
// the virtual module, the replay of a bundled example, the exports), and every screenshot the
// guide shows is saved as ${BELTNAV_TEST_OUTPUT_DIR}/user-guide/<name>.png, so the pictures
// never go stale (tools/user_guide_images.sh copies them to docs/images/). The last check
// reads the guide and fails if it shows an image this run did not make.
#include <qcustomplot.h>

#include <QAction>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QMenu>
#include <QPushButton>
#include <QRegularExpression>
#include <QSet>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTest>
#include <QTimer>
#include <cmath>
#include <memory>

#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/virtual_module.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "beltnav/widgets/live_plots.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_page.h"
#include "beltnav/widgets/welcome_panel.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;
using widgets::CalibrationWizard;

namespace {

constexpr int kLongMs = 120000;

// The virtual module on a clock running `speed` times real time, so a calibration session
// (minutes of still poses and table rates) takes seconds.
class QuickModule : public device::Transport {
  public:
    explicit QuickModule(double speed) : speed_(speed) {
        timer_.setInterval(10);
        connect(&timer_, &QTimer::timeout, this, [this] {
            t_s_ += 0.01 * speed_;
            module_.advance(t_s_);
            const std::vector<std::uint8_t> out = module_.takeOutput();
            if (!out.empty())
                emit bytesReceived(QByteArray(reinterpret_cast<const char*>(out.data()),
                                              static_cast<qsizetype>(out.size())));
        });
    }
    QString kind() const override { return QStringLiteral("virtual"); }
    QString description() const override { return QStringLiteral("Virtual belt module"); }
    void open() override {
        setState(State::Open);
        timer_.start();
    }
    void close() override {
        timer_.stop();
        setState(State::Closed);
    }
    bool write(const QByteArray& bytes) override {
        if (state() != State::Open)
            return false;
        module_.receive(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                        static_cast<std::size_t>(bytes.size()));
        return true;
    }

  private:
    double speed_;
    double t_s_ = 0.0;
    device::VirtualModule module_;
    QTimer timer_;
};

QString shotDir() {
    return test::testOutputDir() + QStringLiteral("/user-guide");
}

void click(QWidget* root, const char* name) {
    auto* b = root->findChild<QPushButton*>(QString::fromLatin1(name));
    QVERIFY2(b, name);
    QVERIFY2(b->isEnabled(), name);
    QTest::mouseClick(b, Qt::LeftButton);
}

}  // namespace

class TestUserGuide : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase();
    void cleanupTestCase();
    void firstRun();
    void connect();
    void calibrate();
    void walk();
    void replayAnExample();
    void exportTheWalk();
    void guideShowsOnlyWhatTheRunMade();

  private:
    void shot(QWidget* w, const QString& name);
    std::unique_ptr<app::Workstation> ws_;
    QSet<QString> made_;
    QString plan_before_replay_;  ///< the operator's plan before the example borrowed one
};

void TestUserGuide::initTestCase() {
    // A first run: no walker profiles saved by an earlier run of this test either.
    beltnav::test::startWithAFreshProfile();
    // Only this run's pictures count.
    QDir(shotDir()).removeRecursively();
    QVERIFY(QDir().mkpath(shotDir()));
    app::Workstation::Options o;
    o.welcome = true;                     // as the program starts the first time
    o.wizard.sim_time_constant_s = 30.0;  // the warm-up is over within the capture
    ws_ = std::make_unique<app::Workstation>(o);
    ws_->window()->resize(1280, 800);
    ws_->show();
    QVERIFY(QTest::qWaitForWindowExposed(ws_->window()));
}

void TestUserGuide::cleanupTestCase() {
    ws_.reset();
    QSettings().clear();
}

void TestUserGuide::shot(QWidget* w, const QString& name) {
    QTest::qWait(150);  // a refresh tick and a queued replot
    QVERIFY(w->grab().save(shotDir() + QLatin1Char('/') + name + QStringLiteral(".png")));
    made_.insert(name);
}

void TestUserGuide::firstRun() {
    QCOMPARE(ws_->transport()->kind(), QStringLiteral("virtual"));
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->health().rate_arrival_hz > 80.0, 10000);
    QVERIFY(ws_->welcomePanel() && ws_->welcomePanel()->isVisible());
    shot(ws_->window(), QStringLiteral("first-run"));
    QTest::mouseClick(ws_->welcomePanel()->closeButton(), Qt::LeftButton);
    QVERIFY(!ws_->welcomePanel()->isVisible());
}

void TestUserGuide::connect() {
    auto* dock = ws_->window()->findChild<QDockWidget*>(QStringLiteral("connectionDock"));
    QVERIFY(dock);
    auto* panel = ws_->connectionPanel();
    QCOMPARE(panel->selectedPort(), widgets::ConnectionPanel::virtualPort());
    // Disconnect and connect again through the panel's buttons.
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(ws_->transport()->state(), device::Transport::State::Closed, 2000);
    QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(ws_->transport()->state(), device::Transport::State::Open, 2000);
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->deviceInfo().has_value(), 5000);
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->health().rate_arrival_hz > 80.0, 10000);
    shot(dock, QStringLiteral("connection"));
}

void TestUserGuide::calibrate() {
    ws_->useTransport(std::make_unique<QuickModule>(40.0));
    auto* wiz = ws_->calibrationWizard();
    ws_->window()->showPage(ws_->calibrationPageIndex());
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->samples().size() > 100, 10000);

    wiz->showStep(CalibrationWizard::kTemperature);
    wiz->warmupMinutes()->setValue(4.0);
    click(wiz, "startTemperature");
    QTRY_VERIFY_WITH_TIMEOUT(wiz->capture().state() == device::CaptureState::Capturing, 10000);
    QTest::qWait(2500);
    shot(ws_->window()->centralWidget(), QStringLiteral("calibrate-temperature"));
    QTRY_VERIFY_WITH_TIMEOUT(wiz->capture().state() == device::CaptureState::Done, kLongMs);

    wiz->showStep(CalibrationWizard::kPoses);
    click(wiz, "captureAllPoses");
    QTRY_VERIFY_WITH_TIMEOUT(!wiz->busy(), kLongMs);
    for (const auto& p : wiz->capture().poses())
        QVERIFY(p.valid);
    shot(ws_->window()->centralWidget(), QStringLiteral("calibrate-poses"));

    wiz->showStep(CalibrationWizard::kRateTable);
    click(wiz, "runRateTable");
    QTRY_VERIFY_WITH_TIMEOUT(wiz->busy(), 5000);
    QTRY_VERIFY_WITH_TIMEOUT(!wiz->busy(), kLongMs);
    for (const auto& r : wiz->capture().rates())
        QVERIFY(r.valid);
    shot(ws_->window()->centralWidget(), QStringLiteral("calibrate-rate-table"));

    wiz->showStep(CalibrationWizard::kResults);
    click(wiz, "computeResults");
    QVERIFY(wiz->solution());
    QVERIFY2(wiz->solution()->verdict == device::Verdict::Pass,
             wiz->solution()->verdict_reason.c_str());
    shot(ws_->window()->centralWidget(), QStringLiteral("calibrate-results"));

    wiz->showStep(CalibrationWizard::kSave);
    QSignalSpy changed(ws_.get(), &app::Workstation::calibrationChanged);
    click(wiz, "applyCalibration");
    QCOMPARE(changed.count(), 1);
    QVERIFY(ws_->calibration() == wiz->solution()->calibration);
    shot(ws_->window()->centralWidget(), QStringLiteral("calibrate-save"));
}

void TestUserGuide::walk() {
    // Back on the real-time virtual module: the same unit (seed 1) the wizard calibrated.
    ws_->connectTo(widgets::ConnectionPanel::virtualPort());
    auto* page = ws_->walkPage();
    QVERIFY(page);
    ws_->window()->showPage(ws_->window()->pages()->indexOf(page));
    // The example plan under the walk (File > Open Example > its floor plan): the virtual
    // module's rectangle is its corridor.
    QAction* plan = nullptr;
    for (QAction* a : ws_->window()->exampleMenu()->actions())
        if (a->objectName() == QLatin1String("example:floor-plan-courtyard.svg"))
            plan = a;
    QVERIFY(plan);
    plan->trigger();
    QVERIFY(page->floorPlan()->hasPlan());
    auto* run = page->findChild<QPushButton*>(QStringLiteral("runDemo"));
    QTRY_VERIFY_WITH_TIMEOUT(run->isEnabled(), 3000);
    QTest::mouseClick(run, Qt::LeftButton);
    QCOMPARE(page->session()->state(), device::WalkState::kCountdown);
    QTRY_COMPARE_WITH_TIMEOUT(page->session()->state(), device::WalkState::kWalking, 10000);
    QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().steps >= 14, 20000);
    // Steps on the live plot and on the plan, one for one.
    QTRY_VERIFY_WITH_TIMEOUT(page->plots()->stepGraph()->dataCount() >= 14, 2000);
    QTRY_VERIFY_WITH_TIMEOUT(page->floorPlan()->drawnSteps().size() >= 14, 2000);
    shot(ws_->window(), QStringLiteral("walk-live"));
    click(page, "stopWalk");
    QVERIFY(page->session()->state() != device::WalkState::kWalking);
}

void TestUserGuide::replayAnExample() {
    auto* page = ws_->walkPage();
    page->replayBar()->setSpeed(0.0);  // as fast as possible
    QAction* example = nullptr;
    for (QAction* a : ws_->window()->exampleMenu()->actions())
        if (a->objectName() == QLatin1String("example:walk-rectangle.bnrec"))
            example = a;
    QVERIFY2(example, "File > Open Example has no walk-rectangle.bnrec");
    QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
    // The operator works without a plan (No plan); the example brings its own.
    page->floorPlan()->setAlignment(widgets::PlanAlignment{});
    plan_before_replay_ = page->floorPlan()->alignment().image_path;
    const QByteArray saved_plan =
        QSettings().value(QStringLiteral("walk/planAlignment")).toByteArray();
    QVERIFY(!saved_plan.isEmpty());
    const QString walker_before = page->profile().name;
    example->trigger();
    QVERIFY(page->processor()->replaying());
    QVERIFY(finished.wait(60000));
    QVERIFY(page->floorPlan()->hasPlan());
    QVERIFY(page->truth().has_value());
    const auto& steps = page->processor()->pipeline().steps();
    QTRY_COMPARE_WITH_TIMEOUT(page->floorPlan()->drawnSteps().size(), steps.size(), 5000);
    // Calibrated by the wizard, the drawn path stays near the true rectangle.
    const double rms = page->rmsErrorAgainstTruth();
    qInfo("example rectangle: %zu steps, RMS %.2f m over %.1f m", steps.size(), rms,
          page->truth()->distance_m);
    QVERIFY(steps.size() + 2 >= page->truth()->steps.size());
    QVERIFY(rms < 0.03 * page->truth()->distance_m);
    // The replay ran with the example walker (K fitted on the example line walk only), so the
    // rectangle's length comes out right too; the operator's unfitted walker stays theirs.
    QCOMPARE(page->profile().name, walker_before);
    // The Walker box says whose K the replay uses.
    const auto* replay_walker = page->findChild<QLabel*>(QStringLiteral("replayWalker"));
    QVERIFY(replay_walker && replay_walker->isVisible());
    const QString used_k =
        QString::number(page->processor()->settings().pipeline.step_length.k, 'f', 3);
    QVERIFY2(replay_walker->text().contains(QStringLiteral("K ") + used_k),
             qPrintable(replay_walker->text() + QStringLiteral(" / K ") + used_k));
    double walked_m = 0.0;
    for (const auto& st : steps)
        walked_m += st.length_m;
    qInfo("example rectangle: %.2f m walked, truth %.2f m", walked_m, page->truth()->distance_m);
    QVERIFY(std::abs(walked_m - page->truth()->distance_m) < 0.02 * page->truth()->distance_m);
    page->floorPlan()->fitAll();
    shot(ws_->window(), QStringLiteral("replay"));
    // The example's plan was borrowed: not saved, and given back when the replay stops.
    QVERIFY(!page->floorPlan()->alignment().image_path.isEmpty());
    QCOMPARE(QSettings().value(QStringLiteral("walk/planAlignment")).toByteArray(), saved_plan);
}

void TestUserGuide::exportTheWalk() {
    auto* page = ws_->walkPage();
    const QString dir = shotDir() + QStringLiteral("/export");
    QVERIFY(QDir().mkpath(dir));
    QString error;
    QVERIFY2(page->exportPath(dir + QStringLiteral("/path.csv"), &error), qPrintable(error));
    QFile csv(dir + QStringLiteral("/path.csv"));
    QVERIFY(csv.open(QIODevice::ReadOnly));
    const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
    QCOMPARE(std::size_t(lines.size() - 1), page->processor()->pipeline().steps().size());
    QVERIFY2(page->exportReport(dir + QStringLiteral("/walk.html"), &error), qPrintable(error));
    QVERIFY(QFileInfo(dir + QStringLiteral("/walk.html")).size() > 500);
    // The plan export is itself a picture of the guide.
    QVERIFY2(page->floorPlan()->exportPng(shotDir() + QStringLiteral("/export-plan.png"), &error),
             qPrintable(error));
    made_.insert(QStringLiteral("export-plan"));
    // Export box of the walk page, where the operator clicks.
    QWidget* box = nullptr;
    for (auto* g : page->findChildren<QWidget*>())
        if (g->inherits("QGroupBox") && g->property("title").toString() == QLatin1String("Export"))
            box = g;
    QVERIFY(box);
    shot(box, QStringLiteral("export-buttons"));

    // Stopping the replay gives the operator's plan back, and the live link's signals.
    click(page, "replayStop");
    QVERIFY(!page->processor()->replaying());
    QVERIFY(page->findChild<QLabel*>(QStringLiteral("replayWalker"))->isHidden());
    QCOMPARE(page->floorPlan()->alignment().image_path, plan_before_replay_);
    QVERIFY(!page->truth().has_value());
}

void TestUserGuide::guideShowsOnlyWhatTheRunMade() {
#ifndef BELTNAV_USER_GUIDE_MD
    QSKIP("BELTNAV_USER_GUIDE_MD is not defined (resources/CMakeLists.examples.cmake)");
#else
    QFile guide(QStringLiteral(BELTNAV_USER_GUIDE_MD));
    QVERIFY2(guide.open(QIODevice::ReadOnly), BELTNAV_USER_GUIDE_MD);
    const QString text = QString::fromUtf8(guide.readAll());
    QSet<QString> used;
    static const QRegularExpression image(QStringLiteral(R"(images/([A-Za-z0-9_.-]+)\.png)"));
    for (auto it = image.globalMatch(text); it.hasNext();)
        used.insert(it.next().captured(1));
    QVERIFY2(!used.isEmpty(), "the guide shows no images/<name>.png");
    QStringList missing, unused;
    for (const QString& u : used)
        if (!made_.contains(u) || !QFileInfo::exists(shotDir() + '/' + u + ".png"))
            missing << u;
    for (const QString& m : made_)
        if (!used.contains(m))
            unused << m;
    missing.sort();
    unused.sort();
    if (!unused.isEmpty())
        qInfo("made but not shown in the guide: %s", qPrintable(unused.join(", ")));
    QVERIFY2(missing.isEmpty(), qPrintable(QStringLiteral("the guide shows images no test made: ") +
                                           missing.join(", ")));
    // Every section of the guide is there.
    for (const char* section : {"## Connect", "## Calibrate", "## Walk", "## Replay", "## Export"})
        QVERIFY2(text.contains(QLatin1String(section)), section);
#endif
}

QTEST_MAIN(TestUserGuide)
#include "test_user_guide.moc"
