// Walk page: arranges the walk views and connects them to the processor and session.
#include "beltnav/widgets/walk_page.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QJsonDocument>
#include <QLabel>
#include <QMessageBox>
#include <QMetaObject>
#include <QProgressDialog>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <thread>

#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/path_export.h"
#include "beltnav/device/recording_import.h"
#include "beltnav/device/replay_transport.h"
#include "beltnav/device/save_file.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/serial_number.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/widgets/eliding_label.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "beltnav/widgets/image_file.h"
#include "beltnav/widgets/known_distance_dialog.h"
#include "beltnav/widgets/live_plots.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_figures.h"
#include "beltnav/widgets/walk_overview.h"
#include "beltnav/widgets/walker_profile_dialog.h"

namespace beltnav::widgets {

namespace {
constexpr auto kPlanKey = "walk/planAlignment";
constexpr auto kSpeedKey = "walk/replaySpeed";

QString profilesPath() {
    const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
    QDir().mkpath(dir);
    return dir + QStringLiteral("/walkers.json");
}

QString sidecar(const QString& recording, const QString& suffix) {
    const QFileInfo info(recording);
    return info.path() + QLatin1Char('/') + info.completeBaseName() + suffix;
}

std::vector<QPointF> truthPolyline(const device::Truth& truth) {
    std::vector<QPointF> p;
    p.reserve(truth.trajectory.size());
    for (const auto& pose : truth.trajectory)
        p.emplace_back(pose.position_m.x(), pose.position_m.y());
    return p;
}
}  // namespace

WalkPage::WalkPage(device::DeviceLink* link, QWidget* parent) : QWidget(parent), link_(link) {
    setObjectName(QStringLiteral("walkPage"));
    processor_ = new device::LiveProcessor({}, this);
    session_ = new device::WalkSession(processor_, {}, this);
    processor_->attach(link_);

    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(4, 6, 4, 4);  // the tab frame is margin enough
    layout->setSpacing(6);

    auto* left = new QWidget(this);
    auto* left_layout = new QVBoxLayout(left);
    left_layout->setContentsMargins(0, 0, 0, 0);
    left_layout->setSpacing(8);
    figures_ = new WalkFigures(left);
    left_layout->addWidget(buildSessionBox());
    left_layout->addWidget(figures_);
    left_layout->addWidget(buildWalkerBox());
    left_layout->addWidget(buildDemoBox());
    auto* replay_box = new QGroupBox(tr("Replay"), left);
    auto* replay_layout = new QVBoxLayout(replay_box);
    replay_bar_ = new ReplayBar(replay_box);
    replay_layout->addWidget(replay_bar_);
    left_layout->addWidget(replay_box);
    left_layout->addWidget(buildExportBox());
    left_layout->addStretch(1);
    auto* scroll = new QScrollArea(this);
    scroll->setWidget(left);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    scroll->setFixedWidth(left->sizeHint().width() + 16);
    layout->addWidget(scroll);

    auto* splitter = new QSplitter(Qt::Vertical, this);
    splitter->setObjectName(QStringLiteral("walkSplitter"));
    auto* plots_box = new QGroupBox(tr("Live signals"), splitter);
    auto* plots_layout = new QVBoxLayout(plots_box);
    plots_layout->setContentsMargins(6, 6, 6, 6);
    plots_ = new LivePlots(plots_box);
    plots_->setProcessor(processor_);
    plots_layout->addWidget(plots_);
    auto* plan_box = new QGroupBox(tr("Floor plan"), splitter);
    auto* plan_layout = new QVBoxLayout(plan_box);
    plan_layout->setContentsMargins(6, 6, 6, 6);
    floor_plan_ = new FloorPlanView(plan_box);
    floor_plan_->setProcessor(processor_);
    QWidget* plan_bar = buildPlanBar();
    plan_layout->addWidget(plan_bar);
    plan_layout->addWidget(floor_plan_, 1);
    // Tab goes through the bar before the plan under it (the plan was made first).
    QWidget::setTabOrder(plan_bar->findChildren<QToolButton*>().constLast(), floor_plan_);
    splitter->addWidget(plots_box);
    splitter->addWidget(plan_box);
    splitter->setStretchFactor(0, 3);
    splitter->setStretchFactor(1, 2);
    // Start at about 3:2 whatever the minimum heights (which stay small so the page fits a
    // short screen): the signals need the height more than the plan.
    splitter->setSizes({460, 300});
    layout->addWidget(splitter, 1);

    // Saved plan alignment (also the start point and heading).
    const QByteArray stored = QSettings().value(QLatin1String(kPlanKey)).toByteArray();
    if (!stored.isEmpty())
        floor_plan_->setAlignment(planAlignmentFromJson(QJsonDocument::fromJson(stored).object()));
    applyStart();
    connect(floor_plan_, &FloorPlanView::startChanged, this,
            [this](QPointF, double) { applyStart(); });
    connect(floor_plan_, &FloorPlanView::alignmentChanged, this, [this] {
        if (!live_plan_)  // a replay's plan is not the operator's
            QSettings().setValue(QLatin1String(kPlanKey),
                                 QJsonDocument(toJson(floor_plan_->alignment())).toJson());
    });
    connect(floor_plan_, &FloorPlanView::scalePointsPicked, this, &WalkPage::pickScale);

    replay_bar_->setSpeed(QSettings().value(QLatin1String(kSpeedKey), 4.0).toDouble());
    connect(replay_bar_, &ReplayBar::openRequested, this, &WalkPage::openRecordingDialog);
    connect(replay_bar_, &ReplayBar::stopRequested, this, [this] {
        stopReplay();
        emit activity(tr("Replay stopped; back to the live link"));
    });
    connect(replay_bar_, &ReplayBar::speedChanged, this, [this](double speed) {
        processor_->setReplaySpeed(speed);
        QSettings().setValue(QLatin1String(kSpeedKey), speed);
    });
    connect(processor_, &device::LiveProcessor::replayProgress, replay_bar_,
            &ReplayBar::setProgress);
    connect(processor_, &device::LiveProcessor::replayFinished, this, [this] {
        session_->stop();
        // A damaged file replays as far as it can be read, and says so: a recording cut short
        // (a full card, a crash) would otherwise pass for a whole walk.
        const device::ReplayTransport* replay = processor_->replayTransport();
        const QString damage = replay && !replay->readDiagnostics().clean()
                                   ? tr(", of a damaged recording (%1)").arg(replay->lastError())
                                   : QString();
        emit activity(tr("Replay finished: %1 steps, %2 m%3; Stop in the replay bar returns to "
                         "the live link")
                          .arg(processor_->diagnostics().steps)
                          .arg(processor_->diagnostics().distance_m, 0, 'f', 2)
                          .arg(damage));
    });
    // While a replay is on screen its Link row is the recording's (updateFigures()).
    // The live row is the link in use, as the Link health box and the status line show it.
    connect(link_, &device::DeviceLink::healthUpdated, this, [this] {
        if (!processor_->replaying())
            figures_->setLinkHealth(link_->connectionHealth());
    });

    loadProfiles();
    figures_timer_.setInterval(100);
    connect(&figures_timer_, &QTimer::timeout, this, &WalkPage::updateFigures);
    // New steps on the plot reach the counter at once, not at the next figure tick.
    connect(plots_, &LivePlots::stepsDrawn, this, &WalkPage::updateFigures);
    figures_timer_.start();
}

WalkPage::~WalkPage() {
    session_->stopRecording();
}

// What the status line says as the walk begins: whether the stand gave the heading its gyro
// bias, and whether that bias can be believed.
QString WalkPage::standText(const device::StandCheck& check) const {
    // Short enough for the status line of the default window (a test checks it is not cut):
    // what went wrong and what to do, in one line.
    if (!check.bias_measured)
        return tr("Walking, but the walker moved during the stand: no gyro bias, the heading may "
                  "drift. Stop and start again, standing still for %1 s")
            .arg(session_->stand_s(), 0, 'g', 3);
    if (check.bias_large)
        return tr("Walking, but the gyro read %1 °/s during the stand, taken as bias. A turn? "
                  "Stop and start again, standing still. If not, calibrate the module")
            .arg(check.bias_dps, 0, 'f', 1);
    return tr("Walking: heading aligned; steps and the path follow as you walk");
}

QGroupBox* WalkPage::buildSessionBox() {
    auto* box = new QGroupBox(tr("Session"), this);
    auto* grid = new QGridLayout(box);
    start_button_ = new QPushButton(tr("Start walk"), box);
    start_button_->setObjectName(QStringLiteral("startWalk"));
    start_button_->setToolTip(tr("Stand still for %1 s (heading alignment), then walk")
                                  .arg(session_->stand_s(), 0, 'g', 3));
    stop_button_ = new QPushButton(tr("Stop"), box);
    stop_button_->setObjectName(QStringLiteral("stopWalk"));
    stop_button_->setEnabled(false);
    record_check_ = new QCheckBox(tr("Record to disk while walking"), box);
    record_check_->setObjectName(QStringLiteral("recordWalk"));
    grid->addWidget(start_button_, 0, 0);
    grid->addWidget(stop_button_, 0, 1);
    grid->addWidget(record_check_, 1, 0, 1, 2);
    connect(start_button_, &QPushButton::clicked, this, &WalkPage::startWalk);
    connect(record_check_, &QCheckBox::toggled, this, &WalkPage::onRecordToggled);
    connect(stop_button_, &QPushButton::clicked, this, &WalkPage::stopWalk);
    connect(session_, &device::WalkSession::stateChanged, this, [this](device::WalkState s) {
        const bool running = session_->running();
        start_button_->setEnabled(!running);
        // Run walk starts a walk as Start walk does; a replay gives way to it.
        demo_button_->setEnabled(!running || processor_->replaying());
        // A replay is stopped in its own bar; this Stop is the live walk's.
        stop_button_->setEnabled(running && !processor_->replaying());
        emit walkControlsChanged(start_button_->isEnabled(), stop_button_->isEnabled());
        updateFigures();
        // The countdown's "stand still" would otherwise stay on the status line all walk.
        if (s == device::WalkState::kWalking && !processor_->replaying())
            emit activity(standText(session_->standCheck()));
    });
    connect(session_, &device::WalkSession::standRestarted, this, [this](double gap_s) {
        emit activity(tr("No samples for %1 s during the stand: stand still for %2 s again")
                          .arg(gap_s, 0, 'f', 1)
                          .arg(session_->stand_s(), 0, 'g', 3));
    });
    connect(processor_, &device::LiveProcessor::walkEnded, this, [this] {
        if (announce_stop_)
            announceStop();
    });
    connect(session_, &device::WalkSession::walkEndedByModuleChange, this,
            [this](std::uint32_t from, std::uint32_t to, bool recording_closed) {
                if (link_ && !processor_->replaying())
                    link_at_stop_ = link_->health();
                const auto d = processor_->diagnostics();
                const QString text =
                    tr("Module %1 was replaced by %2: the walk ended there with %3 steps, "
                       "%4 m, all from %1%5. Start a new walk for %2 with its own calibration.")
                        .arg(device::serialNumberText(from), device::serialNumberText(to))
                        .arg(d.steps)
                        .arg(d.distance_m, 0, 'f', 2)
                        .arg(recording_closed ? tr("; its recording is closed") : QString());
                emit activity(text);
                auto* warning =
                    new QMessageBox(QMessageBox::Warning, tr("Walk"), text, QMessageBox::Ok, this);
                warning->setObjectName(QStringLiteral("moduleChanged"));
                warning->setAttribute(Qt::WA_DeleteOnClose);
                warning->open();
            });
    connect(session_, &device::WalkSession::recordingFailed, this,
            [this](const QString& path, const QString& why) {
                const QString text =
                    tr("Recording to %1 stopped: %2. What it holds so far is kept; the walk "
                       "goes on unrecorded.")
                        .arg(QFileInfo(path).fileName(), why);
                emit activity(text);
                // open() returns at once: the walk and its plots go on behind the box (it
                // is window-modal, so Stop waits for OK).
                auto* warning = new QMessageBox(QMessageBox::Warning, tr("Record"), text,
                                                QMessageBox::Ok, this);
                warning->setObjectName(QStringLiteral("recordingFailed"));
                warning->setAttribute(Qt::WA_DeleteOnClose);
                warning->open();
            });
    return box;
}

QGroupBox* WalkPage::buildWalkerBox() {
    auto* box = new QGroupBox(tr("Walker"), this);
    auto* grid = new QGridLayout(box);
    profile_combo_ = new QComboBox(box);
    profile_combo_->setObjectName(QStringLiteral("walkerProfile"));
    auto* edit = new QPushButton(tr("Edit…"), box);
    edit->setObjectName(QStringLiteral("editProfile"));
    auto* fit = new QPushButton(tr("Known distance…"), box);
    fit->setObjectName(QStringLiteral("knownDistance"));
    fit->setToolTip(tr("Fit K from the last walk over a measured distance"));
    grid->addWidget(profile_combo_, 0, 0, 1, 2);
    grid->addWidget(edit, 1, 0);
    grid->addWidget(fit, 1, 1);
    // A replay that brings its own walker (the examples) says so here, where the operator's
    // walker is named, for as long as it plays.
    replay_walker_ = new ElidingLabel(box);  // one line: the column must not need a scroll bar
    replay_walker_->setObjectName(QStringLiteral("replayWalker"));
    replay_walker_->setStyleSheet(QStringLiteral("QLabel { color: #1f5fa8; }"));
    replay_walker_->hide();
    grid->addWidget(replay_walker_, 2, 0, 1, 2);
    connect(edit, &QPushButton::clicked, this, &WalkPage::editProfile);
    connect(fit, &QPushButton::clicked, this, &WalkPage::knownDistance);
    connect(profile_combo_, &QComboBox::textActivated, this, [this](const QString& name) {
        if (const auto* p = profiles_.find(name))
            setProfile(*p);
    });
    return box;
}

QGroupBox* WalkPage::buildDemoBox() {
    demo_box_ = new QGroupBox(tr("Virtual module"), this);
    auto* grid = new QGridLayout(demo_box_);
    demo_combo_ = new QComboBox(demo_box_);
    demo_combo_->setObjectName(QStringLiteral("demoScenario"));
    demo_combo_->addItem(tr("Rectangle 25.2 × 7 m"), 0);
    demo_combo_->addItem(tr("Straight line 30 m"), 1);
    demo_button_ = new QPushButton(tr("Run walk"), demo_box_);
    demo_button_->setObjectName(QStringLiteral("runDemo"));
    demo_button_->setToolTip(
        tr("The virtual module walks the scenario; its true path is overlaid"));
    grid->addWidget(demo_combo_, 0, 0);
    grid->addWidget(demo_button_, 0, 1);
    connect(demo_button_, &QPushButton::clicked, this, [this] {
        QString error;
        if (!runDemo(&error))
            emit activity(error);
    });
    demo_box_->setEnabled(false);
    return demo_box_;
}

QGroupBox* WalkPage::buildExportBox() {
    auto* box = new QGroupBox(tr("Export"), this);
    auto* grid = new QGridLayout(box);
    auto* csv = new QPushButton(tr("Path CSV…"), box);
    auto* report = new QPushButton(tr("Report…"), box);
    auto* png = new QPushButton(tr("Plan PNG…"), box);
    auto* svg = new QPushButton(tr("Plan SVG…"), box);
    grid->addWidget(csv, 0, 0);
    grid->addWidget(report, 0, 1);
    grid->addWidget(png, 1, 0);
    grid->addWidget(svg, 1, 1);
    auto ask = [this](const QString& title, const QString& name, const QString& filter) {
        return QFileDialog::getSaveFileName(this, title, name, filter);
    };
    auto done = [this](bool ok, const QString& path, const QString& error) {
        if (ok)
            emit activity(tr("Saved %1").arg(QFileInfo(path).fileName()));
        else
            QMessageBox::warning(this, tr("Export"), error);
    };
    connect(csv, &QPushButton::clicked, this, [=, this] {
        const QString p = ask(tr("Export path"), QStringLiteral("path.csv"), tr("CSV (*.csv)"));
        QString e;
        if (!p.isEmpty())
            done(exportPath(p, &e), p, e);
    });
    connect(report, &QPushButton::clicked, this, [=, this] {
        const QString p =
            ask(tr("Session report"), QStringLiteral("walk.html"), tr("HTML (*.html)"));
        QString e;
        if (!p.isEmpty())
            done(exportReport(p, &e), p, e);
    });
    connect(png, &QPushButton::clicked, this, [=, this] {
        const QString p = ask(tr("Export plan"), QStringLiteral("plan.png"), tr("PNG (*.png)"));
        QString e;
        if (!p.isEmpty())
            done(floor_plan_->exportPng(p, &e), p, e);
    });
    connect(svg, &QPushButton::clicked, this, [=, this] {
        const QString p = ask(tr("Export plan"), QStringLiteral("plan.svg"), tr("SVG (*.svg)"));
        QString e;
        if (!p.isEmpty())
            done(floor_plan_->exportSvg(p, &e), p, e);
    });
    return box;
}

QWidget* WalkPage::buildPlanBar() {
    auto* bar = new QWidget(this);
    auto* h = new QHBoxLayout(bar);
    h->setContentsMargins(0, 0, 0, 0);
    auto button = [bar, h](const QString& text, const QString& tip) {
        auto* b = new QToolButton(bar);
        b->setText(text);
        b->setToolTip(tip);
        h->addWidget(b);
        return b;
    };
    auto* load = button(tr("Load plan…"), tr("A PNG, JPEG or SVG floor plan"));
    auto* scale =
        button(tr("Set scale"), tr("Click two points of the plan, then type their distance"));
    auto* start =
        button(tr("Set start"), tr("Press at the start point and drag toward the initial heading"));
    auto* fit = button(tr("Fit"), tr("Show the plan and the whole path"));
    auto* clear = button(tr("No plan"), tr("Remove the plan; show the metric grid"));
    clear->setObjectName(QStringLiteral("noPlan"));
    scale->setCheckable(true);
    start->setCheckable(true);
    h->addStretch(1);
    // Elided, not a minimum: the window must fit a small laptop's screen.
    auto* hint = new ElidingLabel(bar);
    hint->setText(tr("drag to pan · wheel to zoom"));
    hint->setToolTip(hint->text());
    hint->setStyleSheet(QStringLiteral("QLabel { color: #777; }"));
    h->addWidget(hint);
    connect(load, &QToolButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Load floor plan"), QString(),
                                                          tr("Plans (*.png *.jpg *.jpeg *.svg)"));
        QString error;
        if (!path.isEmpty() && !floor_plan_->loadPlan(path, &error))
            QMessageBox::warning(this, tr("Floor plan"), error);
    });
    connect(scale, &QToolButton::toggled, this, [this, start](bool on) {
        if (on)
            start->setChecked(false);
        floor_plan_->setMode(on ? FloorPlanView::Mode::kScale : FloorPlanView::Mode::kNavigate);
    });
    connect(start, &QToolButton::toggled, this, [this, scale](bool on) {
        if (on)
            scale->setChecked(false);
        floor_plan_->setMode(on ? FloorPlanView::Mode::kStart : FloorPlanView::Mode::kNavigate);
    });
    connect(floor_plan_, &FloorPlanView::startChanged, start,
            [start](QPointF, double) { start->setChecked(false); });
    connect(floor_plan_, &FloorPlanView::scalePointsPicked, scale,
            [scale](QPointF, QPointF) { scale->setChecked(false); });
    connect(fit, &QToolButton::clicked, floor_plan_, &FloorPlanView::fitAll);
    connect(clear, &QToolButton::clicked, floor_plan_, &FloorPlanView::clearPlan);
    return bar;
}

void WalkPage::pickScale(QPointF a, QPointF b) {
    bool ok = false;
    const double d =
        QInputDialog::getDouble(this, tr("Plan scale"), tr("Distance between the two points (m):"),
                                5.0, 0.01, 10000.0, 2, &ok);
    if (ok)
        floor_plan_->setScaleFromPoints(a, b, d);
}

void WalkPage::applyStart() {
    const PlanAlignment& a = floor_plan_->alignment();
    processor_->setStart(a.start_m.x(), a.start_m.y(), a.start_heading_rad);
}

void WalkPage::setCalibrationFile(const device::CalibrationFile& file) {
    before_demo_.reset();
    processor_->setCalibrationFile(file);
    emit liveCalibrationChanged();
}

void WalkPage::setTransport(device::Transport* transport) {
    virtual_ = qobject_cast<device::VirtualTransport*>(transport);
    demo_box_->setEnabled(virtual_ != nullptr);
    // The virtual unit's calibration is no calibration of a real module.
    if (before_demo_ && transport && !virtual_)
        setCalibrationFile(*before_demo_);
    live_source_ = transport ? transport->description() : QString();
    if (!processor_->replaying())
        source_ = live_source_;
}

void WalkPage::stopReplay() {
    // The replay's walk ends with it (Start walk again, not a walk on the live link that no
    // one started).
    if (processor_->replaying())
        session_->stop();
    processor_->stopReplay();
    if (link_)
        figures_->setLinkHealth(link_->connectionHealth());  // live again, not at its next tick
    replay_bar_->setReplaying(false);
    replay_walker_->hide();
    processor_->setStepLength(profile_.effectiveStepLength());
    setTruth(std::nullopt);
    source_ = live_source_;
    restoreLivePlan();
}

void WalkPage::restoreLivePlan() {
    if (live_plan_) {
        const PlanAlignment plan = *live_plan_;
        live_plan_.reset();  // first: setAlignment() saves the operator's plan again
        floor_plan_->setAlignment(plan);
    }
    applyStart();
}

void WalkPage::startWalk() {
    if (!start_button_->isEnabled()) {
        emit activity(processor_->replaying()
                          ? tr("A replay is running: Stop in the replay bar ends it")
                          : tr("A walk is running: Stop ends it before a new one starts"));
        return;
    }
    beginWalk();
}

void WalkPage::beginWalk() {
    if (processor_->replaying())
        stopReplay();
    applyStart();
    processor_->setStepLength(profile_.effectiveStepLength());
    walk_walker_ = profile_.name;
    setTruth(std::nullopt);  // the demo's walked path is no new walk's (runDemo sets its own)
    announce_stop_ = false;  // the last walk's end is not this one's
    session_->start();       // first: it closes a recording the last walk still finished
    if (record_check_->isChecked())
        recordLiveWalk();
    session_started_ = QDateTime::currentDateTime();
    link_at_start_ = link_ ? std::optional(link_->health()) : std::nullopt;
    link_at_stop_.reset();
    emit activity(
        tr("Walk started: stand still for %1 s, then walk").arg(session_->stand_s(), 0, 'g', 3));
}

void WalkPage::recordLiveWalk() {
    const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) +
                        QStringLiteral("/recordings");
    QDir().mkpath(dir);
    // Named by the local start time; a walk started within the same second (or in the hour
    // that repeats when the clocks go back) gets a suffix rather than the old file.
    const QString stem = dir + QStringLiteral("/walk-") +
                         QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss"));
    QString path = stem + QStringLiteral(".bnrec");
    for (int n = 2; QFileInfo::exists(path); ++n)
        path = stem + QStringLiteral("-%1.bnrec").arg(n);
    QString error;
    if (!startRecording(path, &error))
        QMessageBox::warning(this, tr("Record"), error);
}

void WalkPage::setRecordWhileWalking(bool on) {
    record_check_->setChecked(on);  // comes back here through toggled, once
}

void WalkPage::onRecordToggled(bool on) {
    emit recordWhileWalkingChanged(on);
    const bool live_walk = !processor_->replaying() && session_->running();
    if (!on && session_->recording()) {
        const QString path = session_->recordingPath();
        stopRecording();
        emit activity(tr("Recording stopped: %1").arg(QFileInfo(path).fileName()));
    } else if (on && live_walk && !session_->recording()) {
        recordLiveWalk();  // from now on: the walk so far was not recorded
    }
}

void WalkPage::stopWalk() {
    if (processor_->replaying() && session_->running()) {
        emit activity(tr("A replay is running: Stop in the replay bar ends it"));
        return;
    }
    if (link_ && !processor_->replaying() && session_->state() != device::WalkState::kStopped)
        link_at_stop_ = link_->health();
    const bool was_running = session_->running();
    session_->stop();
    // A step under way is still finished (a second or so of samples): the figures are the
    // walk's once the intake holds.
    if (was_running && processor_->finishing())
        announce_stop_ = true;
    else
        announceStop();
}

void WalkPage::announceStop() {
    announce_stop_ = false;
    emit activity(tr("Walk stopped: %1 steps, %2 m")
                      .arg(processor_->diagnostics().steps)
                      .arg(processor_->diagnostics().distance_m, 0, 'f', 2));
}

bool WalkPage::startRecording(const QString& path, QString* error) {
    device::RecordingHeader h;
    h.software = QStringLiteral("beltnav ") + QStringLiteral(BELTNAV_VERSION);
    h.start_time_utc = QDateTime::currentDateTimeUtc();
    h.device = link_->deviceInfo();
    if (h.device)
        h.sample_rate_hz = h.device->sample_rate_hz;
    // What the samples are corrected with, so that replays and the CLI use the same (the
    // demo's borrowed calibration included).
    const device::CalibrationFile& live = processor_->liveCalibrationFile();
    if (live.calibration.validate().empty())
        h.calibration = QJsonDocument::fromJson(device::toJson(live)).object();
    h.notes = tr("walker: %1").arg(profile_.name);
    if (!session_->startRecording(link_, path, h, error))
        return false;
    // The plan alignment goes with the session; without it the recording still replays, on
    // the plan on screen then.
    QString plan_error;
    if (!device::saveFile(
            sidecar(path, QStringLiteral(".plan.json")),
            QJsonDocument(toJson(floor_plan_->alignment(), QFileInfo(path).absolutePath()))
                .toJson(),
            &plan_error)) {
        emit activity(tr("Recording to %1; its floor plan was not saved: %2")
                          .arg(QFileInfo(path).fileName(), plan_error));
        return true;
    }
    emit activity(tr("Recording to %1").arg(QFileInfo(path).fileName()));
    return true;
}

void WalkPage::stopRecording() {
    session_->stopRecording();
}

bool WalkPage::importCsv(const QString& csv_path, const QString& recording_path,
                         device::ImuImportReport* report, QString* error, bool* cancelled) {
    // The import runs on a worker thread while this one keeps its event loop: the window
    // repaints and the link keeps delivering. An hour of 100 Hz CSV takes about 0.3 s, an
    // 8-hour one some 2.5 s. After a moment a window-modal progress dialog names the file, shows
    // how far the import is, and can cancel it. Until the dialog shows, and after a cancel
    // while the worker stops, user input waits (as it would behind a blocking call), so
    // nothing starts a second replay meanwhile; while it shows, its modality does that.
    struct Result {
        bool ok = false;
        device::ImuImportReport report;
        QString error;
    };
    Result result;
    std::atomic<bool> done{false};  // set by the worker itself: see `wait` below
    std::atomic<bool> cancel{false};
    std::atomic<int> percent{0};
    QEventLoop loop;
    QProgressDialog busy(tr("Importing %1…").arg(QFileInfo(csv_path).fileName()), tr("Cancel"), 0,
                         100, this);
    busy.setObjectName(QStringLiteral("importProgress"));
    busy.setWindowTitle(tr("Open recording"));
    busy.setWindowModality(Qt::WindowModal);
    busy.setAutoClose(false);
    busy.setAutoReset(false);
    // Shown by this timer, not by QProgressDialog's own estimate; and setValue() is only
    // called while it shows, because on a modal dialog it also serves pending events.
    busy.setMinimumDuration(std::numeric_limits<int>::max());
    busy.hide();
    connect(&busy, &QProgressDialog::canceled, &loop, [&cancel, &loop] {
        cancel = true;
        loop.quit();
    });
    std::thread worker([&result, &loop, &done, &cancel, &percent, &busy, csv_path, recording_path] {
        device::ImuImportSettings settings;
        settings.software = QStringLiteral("beltnav");
        const device::ProgressCallback progress = [&cancel, &percent, &busy](double fraction) {
            const int p = static_cast<int>(fraction * 100.0);
            if (percent.exchange(p) != p)
                QMetaObject::invokeMethod(
                    &busy,
                    [&busy, &cancel, &percent] {
                        if (busy.isVisible() && !cancel)
                            busy.setValue(std::min(percent.load(), 99));
                    },
                    Qt::QueuedConnection);
            return !cancel;
        };
        result.ok = device::importCsvAsRecording(csv_path, recording_path, settings, &result.report,
                                                 &result.error, nullptr, progress);
        done = true;
        QMetaObject::invokeMethod(&loop, &QEventLoop::quit, Qt::QueuedConnection);
    });
    // Serves events until the worker is done, the dialog is due or Cancel is pressed. While
    // the application quits, exec() returns -1 at once and serves nothing, so the queued
    // quit above would never run: the import is cancelled then and simply joined.
    bool quitting = false;
    auto wait = [&](QEventLoop::ProcessEventsFlags flags) {
        if (!quitting && loop.exec(flags) == -1) {
            quitting = true;
            cancel = true;
        }
    };
    QTimer show_busy;
    show_busy.setSingleShot(true);
    connect(&show_busy, &QTimer::timeout, &loop, &QEventLoop::quit);
    show_busy.start(import_dialog_delay_ms_);
    if (!done)
        wait(QEventLoop::ExcludeUserInputEvents);
    show_busy.stop();
    if (!done && !cancel) {
        busy.setValue(std::min(percent.load(), 99));
        busy.show();
        wait(QEventLoop::AllEvents);
    }
    busy.hide();
    while (!done && !quitting)
        wait(QEventLoop::ExcludeUserInputEvents);
    worker.join();
    const bool was_cancelled = cancel && !result.ok;
    if (cancelled)
        *cancelled = was_cancelled;
    if (!result.ok) {
        if (error)
            *error = was_cancelled
                         ? tr("Import of %1 cancelled").arg(QFileInfo(csv_path).fileName())
                         : result.error;
        return false;
    }
    if (report)
        *report = result.report;
    return true;
}

void WalkPage::sweepStaleImports(const QString& dir) {
    // An import that a crash or a kill cut short leaves its .part behind. One that is still
    // being written (by another beltnav) is touched every few milliseconds, so a .part that
    // has not changed for an hour is left over, and it goes.
    const QDateTime cutoff = QDateTime::currentDateTimeUtc().addSecs(-kStaleImportAge_s);
    const QFileInfoList parts =
        QDir(dir).entryInfoList({QStringLiteral("*.bnrec.part")}, QDir::Files | QDir::Hidden);
    for (const QFileInfo& part : parts)
        if (part.lastModified().toUTC() < cutoff && QFile::remove(part.filePath()))
            emit activity(tr("Removed %1, left over from an import that did not finish")
                              .arg(part.fileName()));
}

bool WalkPage::startReplay(const QString& path, double speed, QString* error,
                           const ReplayOverrides& overrides) {
    // A CSV walk of another IMU is imported first (device/recording_import.h) into the cache,
    // then replayed like a recording; its sidecars stay the CSV's.
    replay_cancelled_ = false;
    QString recording = path;
    if (QFileInfo(path).suffix().compare(QLatin1String("csv"), Qt::CaseInsensitive) == 0) {
        const QString dir = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) +
                            QStringLiteral("/imported");
        QDir().mkpath(dir);
        recording = dir + u'/' + QFileInfo(path).completeBaseName() + QStringLiteral(".bnrec");
        // Imported beside the cached recording, then put in its place in one rename: a replay
        // still reading the old one (the same walk, or another CSV of that name) keeps its
        // file, and a cancelled or failed import leaves the old one whole.
        const QString part = recording + QStringLiteral(".part");
        sweepStaleImports(dir);
        device::ImuImportReport report;
        QString why;
        if (!importCsv(path, part, &report, &why, &replay_cancelled_)) {
            if (replay_cancelled_)
                emit activity(why);
            if (error)
                *error = why;
            return false;
        }
        if (std::rename(QFile::encodeName(part).constData(),
                        QFile::encodeName(recording).constData()) != 0) {
            const int err = errno;
            QFile::remove(part);
            if (error)
                *error = tr("%1: cannot replace the cached import: %2")
                             .arg(recording, QString::fromLocal8Bit(std::strerror(err)));
            return false;
        }
        if (report.clipped_accel + report.clipped_gyro > 0)
            emit activity(tr("%1: %2 readings beyond the belt module's range were clipped")
                              .arg(QFileInfo(path).fileName())
                              .arg(report.clipped_accel + report.clipped_gyro));
    }
    // The file is read and checked first: one that cannot be replayed leaves the live walk,
    // or the replay on screen, as it was.
    std::unique_ptr<device::ReplayTransport> replay =
        device::LiveProcessor::openReplay(recording, speed, error);
    if (!replay)
        return false;
    // The walk being recorded live ends here, its file closed, rather than going on
    // recording the live link behind the replay.
    if (!processor_->replaying() && session_->running())
        stopWalk();
    std::optional<PlanAlignment> plan = overrides.plan;
    if (QFile f(sidecar(path, QStringLiteral(".plan.json")));
        !plan && f.exists() && f.open(QIODevice::ReadOnly))
        plan = planAlignmentFromJson(QJsonDocument::fromJson(f.readAll()).object(),
                                     QFileInfo(path).absolutePath());
    if (plan) {
        if (!live_plan_)
            live_plan_ = floor_plan_->alignment();
        floor_plan_->setAlignment(*plan);
    } else {
        restoreLivePlan();  // not the plan of the replay before, if it came with one
    }
    device::Truth truth;
    const QString truth_path = sidecar(path, QStringLiteral(".truth.json"));
    if (QFileInfo::exists(truth_path) && device::loadTruth(truth_path, truth))
        setTruth(truth);
    else
        setTruth(std::nullopt);
    applyStart();
    processor_->setStepLength(overrides.walker ? overrides.walker->effectiveStepLength()
                                               : profile_.effectiveStepLength());
    walk_walker_ = overrides.walker ? overrides.walker->name : profile_.name;
    replay_bar_->setSpeed(speed);
    processor_->startReplay(std::move(replay), overrides.calibration);
    session_->start();
    // A recording knows when it was made; an imported CSV does not.
    const QDateTime recorded = processor_->replayTransport()->header().start_time_utc;
    // Imports cached by earlier versions say 1970 for "not known".
    session_started_ = recorded.isValid() && recorded.toSecsSinceEpoch() != 0
                           ? recorded.toLocalTime()
                           : QDateTime();
    replay_bar_->setReplaying(true, QFileInfo(path).fileName());
    source_ = QFileInfo(path).fileName();
    if (overrides.walker) {
        emit activity(tr("Replaying %1 with %2 (K %3; yours is kept)")
                          .arg(QFileInfo(path).fileName(), overrides.walker->name)
                          .arg(overrides.walker->step_length.k, 0, 'f', 3));
        replay_walker_->setText(tr("This replay: K %1, %2")
                                    .arg(overrides.walker->step_length.k, 0, 'f', 3)
                                    .arg(overrides.walker->name));
        replay_walker_->setToolTip(
            tr("The replay uses the walker that came with it; yours is kept for live walks"));
        replay_walker_->show();
    } else {
        replay_walker_->hide();
        emit activity(tr("Replaying %1").arg(QFileInfo(path).fileName()));
    }
    return true;
}

void WalkPage::openRecordingDialog() {
    const QString path =
        QFileDialog::getOpenFileName(this, tr("Open recording"), QString(),
                                     tr("Recordings and CSV walks (*.bnrec *.csv);;All files (*)"));
    if (path.isEmpty())
        return;
    QString error;
    if (!startReplay(path, replay_bar_->speed(), &error) && !replay_cancelled_)
        QMessageBox::warning(this, tr("Replay"), error);
}

bool WalkPage::runDemo(QString* error) {
    if (!virtual_ || !virtual_->module()) {
        if (error)
            *error = tr("The demo needs the virtual module");
        return false;
    }
    if (session_->running() && !processor_->replaying()) {
        // A new walk would reset this one and split its recording in two files. (A replay
        // gives way: its file is whole, and beginWalk() ends it.)
        if (error)
            *error = tr("A walk is running: Stop ends it before a new one starts");
        return false;
    }
    device::VirtualModule* m = virtual_->module();
    device::Scenario s = demo_combo_->currentData().toInt() == 0
                             ? device::rectangleWalkScenario(25.2, 7.0, 1)
                             : device::straightWalkScenario(30.0, 1);
    m->setLoadedScenario(s);
    // The walk starts where the scenario does, facing along its first leg.
    floor_plan_->setStart(
        QPointF(s.path_m.front().x(), s.path_m.front().y()),
        std::atan2(s.path_m[1].y() - s.path_m[0].y(), s.path_m[1].x() - s.path_m[0].x()));
    // The live link's, not a replay's that startWalk() is about to end.
    if (processor_->liveCalibrationFile().calibration == core::Calibration{}) {
        // No calibration yet: the demo uses the virtual unit's own, so it shows the method.
        // It stays in effect for the live link until the operator sets one, and it is what a
        // recording of the demo stores and its report names.
        before_demo_ = processor_->liveCalibrationFile();
        device::CalibrationFile borrowed;
        borrowed.calibration = m->trueCalibration();
        borrowed.device_serial = m->deviceInfo().serial_number;
        borrowed.created_utc = QDateTime::currentDateTimeUtc();
        borrowed.operator_name = tr("the demo (the virtual unit's true calibration)");
        processor_->setCalibrationFile(borrowed);
        emit liveCalibrationChanged();
        emit activity(tr("Demo uses the virtual unit's true calibration (none is set)"));
    }
    beginWalk();
    if (!m->runScenario(device::SimScenario::Loaded)) {
        if (error)
            *error = tr("The virtual module refused the scenario");
        return false;
    }
    setTruth(m->scenarioTruth());
    truth_from_walk_start_ = true;  // scenario time starts with this walk, not the link
    return true;
}

void WalkPage::setTruth(const std::optional<device::Truth>& truth) {
    truth_ = truth;
    truth_from_walk_start_ = false;
    floor_plan_->setTruthPath(truth ? truthPolyline(*truth) : std::vector<QPointF>{});
}

double WalkPage::rmsErrorAgainstTruth() const {
    if (!truth_)
        return core::kNaN;
    // A recording's truth runs on its device clock, as its replayed steps do; the live demo's
    // on the scenario's, which starts with the walk while the steps carry the link's time.
    const double t0_s = processor_->firstSampleTime_s();
    const double offset_s = truth_from_walk_start_ && std::isfinite(t0_s) ? -t0_s : 0.0;
    return device::rmsPositionError_m(*processor_, *truth_, offset_s);
}

bool WalkPage::hasWalk() const {
    return processor_->replaying() || session_->running() || processor_->finishing() ||
           processor_->held();
}

QString WalkPage::noWalkText() const {
    return tr("No walk to export: Start walk, Run walk or open a recording first");
}

bool WalkPage::exportPath(const QString& path, QString* error) const {
    if (!hasWalk()) {
        if (error)
            *error = noWalkText();
        return false;
    }
    // Times from the walk's first sample, as the plots show them.
    const double t0_s = processor_->firstSampleTime_s();
    return device::exportPathCsv(path, processor_->pipeline().steps(), error,
                                 std::isfinite(t0_s) ? t0_s : 0.0);
}

QString WalkPage::calibrationText() const {
    using Source = device::LiveProcessor::CalibrationSource;
    QString note;
    switch (processor_->calibrationSource()) {
        case Source::kRecording:
            note = tr("the recording's own");
            break;
        case Source::kFallback:
            note = tr("borrowed for this replay");
            break;
        case Source::kLive:
            if (processor_->replaying())
                note = tr("the live link's (the recording stores none)");
            break;
    }
    return device::describeCalibration(processor_->calibrationFile(), note);
}

bool WalkPage::exportReport(const QString& path, QString* error) {
    if (!hasWalk()) {
        if (error)
            *error = noWalkText();
        return false;
    }
    const auto d = processor_->diagnostics();
    device::SessionReport r;
    // Whose model the walk was made with: another walker chosen since applies to the next one.
    r.walker = walk_walker_.isEmpty() ? profile_.name : walk_walker_;
    r.source = source_;
    r.calibration = calibrationText();
    // When the walk was made: Start walk, or the replayed recording's own start time.
    r.started = session_started_.isValid() ? session_started_.toString(Qt::ISODate) : tr("unknown");
    r.duration_s = d.elapsed_s;
    r.steps = int(d.steps);
    r.distance_m = d.distance_m;
    r.cadence_spm = d.cadence_spm;
    r.mean_step_length_m = d.steps > 0 ? d.distance_m / double(d.steps) : core::kNaN;
    r.final_heading_rad = d.heading_rad;
    r.turned_rad = d.turned_rad;
    r.end_x_m = d.x_m;
    r.end_y_m = d.y_m;
    r.step_length = processor_->pipeline().settings().step_length;
    r.time_gaps = d.time_gaps;
    r.time_gap_s = d.time_gap_s;
    r.longest_gap_s = d.longest_gap_s;
    r.gap_threshold_s = d.gap_threshold_s;
    // The link over the walk: a replay's own (fresh at its start), or the live one since the
    // walk started.
    const device::DeviceLink* over = processor_->replaying() ? processor_->replayLink() : link_;
    const std::optional<device::LinkHealth> from =
        processor_->replaying() ? std::optional(device::LinkHealth{}) : link_at_start_;
    if (over && from) {
        const device::LinkHealth now =
            !processor_->replaying() && link_at_stop_ ? *link_at_stop_ : over->health();
        r.samples_lost = std::int64_t(now.samples_lost - from->samples_lost);
        r.crc_errors = std::int64_t(now.crc_errors - from->crc_errors);
        r.reconnects = now.reconnects - from->reconnects;
    }
    if (truth_) {
        r.rms_error_m = rmsErrorAgainstTruth();
        r.true_distance_m = truth_->distance_m;
    }
    // The views as images beside the report. The report and its figures are replaced together
    // or not at all: a figure that cannot be saved fails the report (a report without its
    // figures would read as complete), and leaves the old report with its own figures.
    const QFileInfo info(path);
    const QString plan_png = info.completeBaseName() + QStringLiteral("-plan.png");
    const QString plots_png = info.completeBaseName() + QStringLiteral("-signals.png");
    const QString steps_png = info.completeBaseName() + QStringLiteral("-steps.png");
    const QString dir = info.path() + QLatin1Char('/');
    std::vector<std::pair<QString, QByteArray>> files;
    const auto figure = [&](const QImage& image, const QString& name, const QString& caption) {
        files.emplace_back(dir + name, encodePng(image, dir + name, error));
        r.figures.push_back({name, caption});
        return !files.back().second.isEmpty();
    };
    // The whole walk step by step; the signals only as the plot's window shows them.
    const auto& steps = processor_->pipeline().steps();
    if (!figure(floor_plan_->renderImage(2.0), plan_png, tr("The dead-reckoned path")) ||
        !figure(
            walkOverviewFigure(steps, processor_->envelope(), processor_->settings().envelope_bin_s,
                               std::isfinite(d.first_t_s) ? d.first_t_s : 0.0)
                .toImage(),
            steps_png,
            tr("The whole walk: the filtered a3D's range every %1 s, and each step's "
               "length, cadence and heading")
                .arg(processor_->settings().envelope_bin_s)) ||
        !figure(plots_->figure().toImage(), plots_png,
                tr("The signals of the last %1 s (the live plots' window): filtered a3D with "
                   "the thresholds, peaks and steps; ω3D; heading")
                    .arg(std::min(plots_->window_s(), d.elapsed_s), 0, 'f', 0)))
        return false;
    files.emplace_back(path, device::sessionReportHtml(r).toUtf8());
    return device::saveFiles(files, error);
}

void WalkPage::updateFigures() {
    // No walk (yet, or since a replay's Stop): the processor runs on the live samples for the
    // plots, but its counts are not a walk's (the time since the connection, steps taken
    // while calibrating).
    figures_->setFigures(hasWalk() ? processor_->diagnostics()
                                   : device::LiveProcessorDiagnostics{});
    figures_->setState(session_->state(), session_->countdown_s(), processor_->replaying());
    if (const device::DeviceLink* replay = processor_->replayLink())
        figures_->setRecordedLink(replay->health());
}

void WalkPage::loadProfiles() {
    // Called while the page is built, before anyone listens: what it has to say waits for
    // the event loop.
    auto say = [this](const QString& text) {
        QTimer::singleShot(0, this, [this, text] { emit activity(text); });
    };
    QString error;
    const QString path = profilesPath();
    if (auto list = device::loadWalkerProfiles(path, &error)) {
        profiles_ = *list;
        if (!error.isEmpty())  // kept in the file as they are, not used
            say(tr("Walker profiles: %1").arg(error));
    } else if (QFileInfo::exists(path)) {
        // Unreadable as a whole: put aside for the operator, not overwritten by the next save.
        const QString aside =
            path + QStringLiteral(".unreadable-") +
            QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyyMMdd-HHmmss"));
        if (QFile::rename(path, aside))
            say(tr("Walker profiles could not be read (%1); the file was kept as %2")
                    .arg(error, QFileInfo(aside).fileName()));
        else
            say(tr("Walker profiles could not be read: %1").arg(error));
    }
    if (profiles_.profiles.empty())
        profiles_.upsert(device::WalkerProfile{});
    const device::WalkerProfile* current = profiles_.find(profiles_.current);
    setProfile(current ? *current : profiles_.profiles.front());
}

void WalkPage::saveProfiles() {
    QString error;
    if (!device::saveWalkerProfiles(profiles_, profilesPath(), &error))
        emit activity(tr("Walker profiles not saved: %1").arg(error));
}

void WalkPage::setProfile(const device::WalkerProfile& profile) {
    profile_ = profile;
    profiles_.upsert(profile);
    profiles_.current = profile.name;
    profile_combo_->clear();
    for (const auto& p : profiles_.profiles)
        profile_combo_->addItem(p.name);
    profile_combo_->setCurrentText(profile.name);
    profile_combo_->setToolTip(
        tr("K %1%2")
            .arg(profile.step_length.k, 0, 'f', 4)
            .arg(profile.speed_adaptive ? tr(", speed adaptive") : QString()));
    processor_->setStepLength(profile_.effectiveStepLength());
    saveProfiles();
}

void WalkPage::editProfile() {
    WalkerProfileDialog dialog(profile_, this);
    if (dialog.exec() != QDialog::Accepted)
        return;
    const device::WalkerProfile edited = dialog.profile();
    if (edited.name != profile_.name) {
        // A new name renames this walker; it does not copy it, nor overwrite another one.
        if (profiles_.find(edited.name)) {
            QMessageBox::warning(this, tr("Walker profile"),
                                 tr("A walker named %1 exists already; the profile was not "
                                    "renamed.")
                                     .arg(edited.name));
            return;
        }
        const QString old_name = profile_.name;
        std::erase_if(profiles_.profiles,
                      [&](const device::WalkerProfile& p) { return p.name == old_name; });
        if (auto walks = known_walks_.extract(old_name))
            known_walks_[edited.name] = std::move(walks.mapped());
    }
    setProfile(edited);
}

void WalkPage::knownDistance() {
    std::vector<core::StepEvent> steps;
    for (const auto& s : processor_->pipeline().steps())
        steps.push_back(s.event);
    // The walks fitted so far are this walker's. The walk on screen, if fitted before (the
    // button pressed twice, or pressed mid-walk and again after Stop), is given again with its
    // steps now and its new distance rather than added twice: it is the fitted walk whose steps
    // all begin the steps on screen.
    std::vector<core::KnownDistanceWalk> earlier = known_walks_[profile_.name];
    std::erase_if(earlier, [&](const core::KnownDistanceWalk& w) {
        return !w.steps.empty() && w.steps.size() <= steps.size() &&
               std::equal(w.steps.begin(), w.steps.end(), steps.begin(),
                          [](const core::StepEvent& a, const core::StepEvent& b) {
                              return a.t_s == b.t_s;
                          });
    });
    KnownDistanceDialog dialog(profile_, steps, earlier, this);
    dialog.setTurned_rad(core::headingSpread_rad(processor_->pipeline().steps()));
    if (dialog.exec() != QDialog::Accepted)
        return;
    if (auto fitted = dialog.fitted()) {
        known_walks_[fitted->name] = dialog.walks();
        setProfile(*fitted);
        emit activity(tr("%1: %2").arg(fitted->name, fitted->fit_note));
    }
}

}  // namespace beltnav::widgets

namespace beltnav::app {

QWidget* installWalkPage(widgets::MainWindow* window, device::DeviceLink* link,
                         QObject* workstation, const device::CalibrationFile& calibration,
                         const QString& replay) {
    using widgets::WalkPage;
    auto* page = new WalkPage(link);
    page->setCalibrationFile(calibration);
    window->addPage(page, QObject::tr("Walk"));
    QObject::connect(workstation, SIGNAL(calibrationFileChanged(beltnav::device::CalibrationFile)),
                     page, SLOT(setCalibrationFile(beltnav::device::CalibrationFile)));
    QObject::connect(workstation, SIGNAL(transportChanged(beltnav::device::Transport*)), page,
                     SLOT(setTransport(beltnav::device::Transport*)));
    QObject::connect(page, &WalkPage::activity, window, &widgets::MainWindow::setActivity);
    const auto& a = window->actions();
    QObject::connect(a.start_walk, &QAction::triggered, page, &WalkPage::startWalk);
    // F5 from another page (the Calibrate one): the walk is shown, not counted down unseen.
    QObject::connect(a.start_walk, &QAction::triggered, page, [window, page] {
        if (page->session()->running())
            window->showPage(window->pages()->indexOf(page));
    });
    QObject::connect(a.stop_walk, &QAction::triggered, page, &WalkPage::stopWalk);
    // F5 and Shift+F5 can do what the buttons can, no more.
    a.stop_walk->setEnabled(false);
    QObject::connect(page, &WalkPage::walkControlsChanged, a.start_walk, &QAction::setEnabled);
    QObject::connect(page, &WalkPage::walkControlsChanged, a.stop_walk,
                     [stop = a.stop_walk](bool, bool can_stop) { stop->setEnabled(can_stop); });
    // Ctrl+R and the box are one setting, whichever is used.
    QObject::connect(a.record, &QAction::toggled, page, &WalkPage::setRecordWhileWalking);
    QObject::connect(page, &WalkPage::recordWhileWalkingChanged, a.record, &QAction::setChecked);
    QObject::connect(a.open_recording, &QAction::triggered, page, [page] {
        if (auto* b = page->findChild<QPushButton*>(QStringLiteral("replayOpen")))
            b->click();
    });
    QObject::connect(a.export_path, &QAction::triggered, page, [page] {
        const QString path =
            QFileDialog::getSaveFileName(page, QObject::tr("Export path"),
                                         QStringLiteral("path.csv"), QObject::tr("CSV (*.csv)"));
        QString error;
        if (!path.isEmpty() && !page->exportPath(path, &error))
            QMessageBox::warning(page, QObject::tr("Export path"), error);
    });
    if (!replay.isEmpty()) {
        // At the operator's replay speed, kept between runs (always 1× before, which then
        // became theirs). A file that cannot be replayed is said in the status bar and on
        // stderr, for the shell that started it.
        QTimer::singleShot(0, page, [page, replay] {
            QString error;
            if (!page->startReplay(replay, page->replayBar()->speed(), &error)) {
                emit page->activity(error);
                std::fprintf(stderr, "beltnav: --replay %s: %s\n", qPrintable(replay),
                             qPrintable(error));
            }
        });
    }
    return page;
}

}  // namespace beltnav::app
