// Workstation wiring.
#include "workstation.h"

#include <QAction>
#include <QComboBox>
#include <QDesktopServices>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QPixmap>
#include <QScopedValueRollback>
#include <QSettings>
#include <QTabWidget>
#include <QUrl>
#include <cstdio>

#include "beltnav/device/device_link.h"
#include "beltnav/device/example_files.h"
#include "beltnav/device/json_file.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/serial_number.h"
#include "beltnav/device/serial_ports.h"
#include "beltnav/device/serial_transport.h"
#include "beltnav/device/truth.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/device/walker_profile.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "beltnav/widgets/image_file.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_page.h"
#include "beltnav/widgets/welcome_panel.h"

namespace beltnav::app {

namespace {
constexpr auto kLastPortKey = "connection/lastPort";
constexpr auto kCalibrationKey = "calibration/current";
constexpr auto kExamplePlan = "floor-plan-courtyard.svg";
constexpr auto kExampleWalk = "walk-rectangle.bnrec";
constexpr auto kExampleCalibration = "example-calibration.json";
// The simulated walker's profile, K fitted on the example line walk (built with the examples).
constexpr auto kExampleWalker = "example-walker.json";

// How the example plan sits under the simulated walks: drawn at 1 cm per unit, 32 m wide,
// rasterised 2400 px wide; its corridor's centre line starts at the nav origin heading +x.
widgets::PlanAlignment examplePlanAlignment(const QString& image_path) {
    widgets::PlanAlignment a;
    a.image_path = image_path;
    a.metres_per_pixel = 32.0 / 2400.0;
    a.origin_m = QPointF(-3.4, 10.5);
    a.start_m = QPointF(0.0, 0.0);
    a.start_heading_rad = 0.0;
    return a;
}
}  // namespace

Workstation::Workstation(const Options& options, QObject* parent)
    : QObject(parent),
      options_(options),
      window_(std::make_unique<widgets::MainWindow>()),
      link_(std::make_unique<device::DeviceLink>()) {
    // The calibration in effect survives restarts as its file; a bad stored one is ignored.
    {
        QSettings settings;
        const QByteArray stored = settings.value(QLatin1String(kCalibrationKey)).toByteArray();
        if (!stored.isEmpty()) {
            QString error;
            if (auto file = device::parseCalibrationFile(stored, &error)) {
                calibration_file_ = *file;
                calibration_ = file->calibration;
            }
        }
    }

    connection_panel_ = new widgets::ConnectionPanel;
    window_->addDock(connection_panel_, tr("Connection"), QStringLiteral("connectionDock"),
                     Qt::LeftDockWidgetArea);
    connect(connection_panel_, &widgets::ConnectionPanel::connectRequested, this,
            [this](const QString& port) { connectTo(port); });
    connect(connection_panel_, &widgets::ConnectionPanel::disconnectRequested, this,
            &Workstation::disconnectLink);
    connect(connection_panel_, &widgets::ConnectionPanel::refreshRequested, this,
            &Workstation::refreshPorts);
    connect(connection_panel_, &widgets::ConnectionPanel::rateRequested, this,
            &Workstation::setModuleRate);
    const auto& actions = window_->actions();
    connect(actions.connect, &QAction::triggered, this,
            [this] { connectTo(connection_panel_->selectedPort()); });
    connect(actions.disconnect, &QAction::triggered, this, &Workstation::disconnectLink);
    connect(actions.use_virtual, &QAction::triggered, this,
            [this] { connectTo(widgets::ConnectionPanel::virtualPort()); });
    connect(actions.import_calibration, &QAction::triggered, this, &Workstation::importCalibration);
    connect(actions.export_calibration, &QAction::triggered, this, &Workstation::exportCalibration);

    wizard_ = new widgets::CalibrationWizard(options_.wizard);
    wizard_->setPreviousCalibration(calibration_file_);
    calibrate_page_ = window_->addPage(wizard_, tr("Calibrate"));
    connect(wizard_, &widgets::CalibrationWizard::calibrationAccepted, this,
            &Workstation::setCalibrationFile);
    connect(wizard_, &widgets::CalibrationWizard::exportRequested, this,
            &Workstation::exportCalibration);
    connect(wizard_, &widgets::CalibrationWizard::activity, window_.get(),
            &widgets::MainWindow::setActivity);
    connect(this, &Workstation::transportChanged, this, [this](device::Transport* t) {
        wizard_->setLink(link_.get(), t && t->kind() == QLatin1String("virtual"));
    });

    connect(link_.get(), &device::DeviceLink::healthUpdated, this,
            [this](const device::LinkHealth&) { updateLinkStatus(); });
    connect(link_.get(), &device::DeviceLink::stateChanged, this,
            [this](device::Transport::State) { updateLinkStatus(); });
    // A command the module refused or never answered would otherwise go unseen: a module that
    // does not start streaming looks like a quiet one. A calibration store says so itself
    // (calibrationStored, on the Save page).
    connect(
        link_.get(), &device::DeviceLink::commandFailed, this,
        [this](std::uint8_t command, const QString& reason) {
            if (command == static_cast<std::uint8_t>(device::FrameType::StoreCalibration))
                return;
            if (command == static_cast<std::uint8_t>(device::FrameType::SetRate))
                requested_rate_hz_.reset();
            // A port that did not open has said so in the Connection box; that its commands
            // went unanswered says nothing more (and would blame a module that is not there).
            if (leaving_port_ || !transport_ ||
                transport_->state() != device::Transport::State::Open)
                return;
            window_->setActivity(tr("The module did not take %1: %2.")
                                     .arg(QLatin1String(device::frameTypeName(command)), reason));
        });
    connect(link_.get(), &device::DeviceLink::deviceInfoReceived, this,
            [this](const device::DeviceInfo& info) {
                connection_panel_->setDeviceInfo(info);
                updateCalibrationMatch(true);
                if (requested_rate_hz_ && info.sample_rate_hz == *requested_rate_hz_) {
                    requested_rate_hz_.reset();
                    window_->setActivity(
                        tr("The module now sends %1 samples a second.").arg(info.sample_rate_hz));
                }
            });
    updateCalibrationMatch(false);

    example_dirs_ = device::exampleDirectories();
    // A bundled example given to --replay plays as File ▸ Open Example plays it, with the
    // plan, calibration and walker it was made with: tools/run.sh replays one headless, and
    // replayed plainly its path came out some 8 % long on the default walker.
    QString replay = options_.replay;
    QString replay_example;  // the bundled example --replay names, by any path to it
    if (const QString wanted = QFileInfo(replay).canonicalFilePath(); !wanted.isEmpty())
        for (const QString& dir : example_dirs_) {  // each folder, not only the first with it
            const QFileInfo example(QDir(dir).filePath(QFileInfo(wanted).fileName()));
            if (example.isFile() && example.canonicalFilePath() == wanted) {
                replay_example = example.absoluteFilePath();
                replay.clear();  // opened below, once the walk page is there
                break;
            }
        }

    // BEGIN walk page
    {
        // Declared here so the walk wiring stays in this block; defined beside the page.
        QWidget* installWalkPage(widgets::MainWindow*, device::DeviceLink*, QObject*,
                                 const device::CalibrationFile&, const QString&);
        QWidget* walk =
            installWalkPage(window_.get(), link_.get(), this, calibration_file_, replay);
        walk_page_ = qobject_cast<widgets::WalkPage*>(walk);
        // The Device box names the calibration the live samples are corrected with, the
        // demo's borrowed one included.
        if (walk_page_)
            connect(walk_page_, &widgets::WalkPage::liveCalibrationChanged, this,
                    [this] { updateCalibrationMatch(false); });
        // After the window state is restored (it brings back the last page). A replay asked
        // for on the command line plays on the walk page, so that is where the window opens
        // unless another page is asked for.
        if (options_.page == QLatin1String("walk") ||
            (options_.page.isEmpty() && !options_.replay.isEmpty()))
            QTimer::singleShot(
                0, walk, [this, walk] { window_->showPage(window_->pages()->indexOf(walk)); });
    }
    // END walk page

    // Closing the window ends what runs: the operator confirms it first.
    window_->setCloseGuard([this] { return runningWork().join(QStringLiteral("; ")); });

    populateExampleMenu();
    if (!replay_example.isEmpty())
        QTimer::singleShot(0, this, [this, replay_example] {
            QString error;
            if (!openExample(replay_example, &error)) {
                window_->setActivity(error);
                std::fprintf(stderr, "beltnav: --replay %s: %s\n", qPrintable(options_.replay),
                             qPrintable(error));
            }
        });
    connect(actions.welcome, &QAction::triggered, this, &Workstation::showWelcome);
    connect(actions.user_guide, &QAction::triggered, this, &Workstation::openUserGuide);

    window_->restoreWindowState();
    refreshPorts();

    // Hardware when asked for or remembered and present; otherwise the virtual module.
    QString port;
    QString missing;  // the remembered port, not present now
    if (!options_.force_virtual) {
        port = options_.port;
        if (port.isEmpty()) {
            // As typed: a /dev/serial/by-id link stays the adapter's name across replugs.
            const QString last = QSettings().value(QLatin1String(kLastPortKey)).toString();
            if (device::isListedPort(last, device::availableSerialPorts()))
                port = last;
            else
                missing = last;
        }
    }
    if (port.isEmpty()) {
        // The virtual module stands in; a remembered port stays remembered for the next start.
        connectTo(widgets::ConnectionPanel::virtualPort(), false);
        if (!missing.isEmpty())
            window_->setActivity(tr("%1 is not present: on the virtual module (Connect when the "
                                    "module is there)")
                                     .arg(missing));
    } else {
        connectTo(port);
    }
    if (options_.page == QLatin1String("calibrate") && calibrate_page_ >= 0)
        window_->showPage(calibrate_page_);
    if (options_.welcome && !widgets::WelcomePanel::dontShowAgain())
        showWelcome();
}

Workstation::~Workstation() {
    // The window goes first: its walk page detaches a running recording from the link (and
    // the members would destroy the link before it).
    window_.reset();
    // Nothing is told any more: the commands still queued fail as the transport goes, and
    // what would show it is gone.
    link_->disconnect(this);
    link_->setTransport(nullptr);
}

void Workstation::show() {
    window_->show();
}

bool Workstation::saveScreenshot(const QString& path) const {
    const QFileInfo info(path);
    QDir().mkpath(info.absolutePath());
    return widgets::savePng(window_->grab(), path);
}

void Workstation::setCalibration(const core::Calibration& calibration) {
    device::CalibrationFile file = calibration_file_;
    file.calibration = calibration;
    setCalibrationFile(file);
}

void Workstation::setCalibrationFile(const device::CalibrationFile& file) {
    calibration_file_ = file;
    calibration_ = file.calibration;
    QString not_kept;  // the settings file, when the calibration could not be stored in it
    if (calibration_.validate().empty()) {
        QSettings settings;
        settings.setValue(QLatin1String(kCalibrationKey), device::toJson(file, true));
        settings.sync();
        if (settings.status() != QSettings::NoError)
            not_kept = settings.fileName();
    }
    updateCalibrationMatch(false);
    emit calibrationFileChanged(calibration_file_);
    emit calibrationChanged(calibration_);
    // In effect all the same; only the next start would silently go back to the old one.
    if (!not_kept.isEmpty())
        window_->setActivity(
            tr("The calibration is in effect, but it could not be kept for the next start: %1 "
               "cannot be written (a full disk or a read-only folder), so a start now would go "
               "back to the one before. Export it to keep it (File ▸ Export Calibration…)")
                .arg(not_kept));
}

void Workstation::showWelcome() {
    if (!welcome_) {
        welcome_ = new widgets::WelcomePanel;
        window_->setBanner(welcome_);
        connect(welcome_, &widgets::WelcomePanel::startCalibrationRequested, this, [this] {
            wizard_->showStep(widgets::CalibrationWizard::kTemperature);
            window_->showPage(calibrate_page_);
        });
        connect(welcome_, &widgets::WelcomePanel::showWalkRequested, this, [this] {
            if (walk_page_)
                window_->showPage(window_->pages()->indexOf(walk_page_));
        });
        connect(welcome_, &widgets::WelcomePanel::openExampleWalkRequested, this, [this] {
            QString error;
            const QString path = device::findExample(example_dirs_, QLatin1String(kExampleWalk));
            if (path.isEmpty())
                window_->setActivity(tr("The example walk is not installed"));
            else if (!openExample(path, &error))
                window_->setActivity(error);
        });
        connect(welcome_, &widgets::WelcomePanel::connectModuleRequested, this, [this] {
            if (auto* dock = window_->findChild<QDockWidget*>(QStringLiteral("connectionDock"))) {
                dock->show();
                dock->raise();
            }
            refreshPorts();
            connection_panel_->portCombo()->setFocus();
            window_->setActivity(
                tr("Choose the module's port (a bound /dev/rfcomm0, a USB serial port) and "
                   "press Connect"));
        });
        connect(welcome_, &widgets::WelcomePanel::userGuideRequested, this,
                &Workstation::openUserGuide);
    }
    const bool is_virtual = !transport_ || transport_->kind() == QLatin1String("virtual");
    welcome_->setConnection(is_virtual, transport_ ? transport_->description() : QString());
    welcome_->show();
}

void Workstation::populateExampleMenu() {
    QMenu* menu = window_->exampleMenu();
    menu->clear();
    const auto examples = device::listExamples(example_dirs_);
    bool plans = false;
    for (const auto& e : examples) {
        if (e.kind == device::ExampleFile::Kind::FloorPlan && !plans) {
            menu->addSeparator();
            plans = true;
        }
        QString text = e.title;
        if (e.kind == device::ExampleFile::Kind::FloorPlan) {
            text = tr("%1 (floor plan)").arg(e.title);
        } else if (device::Truth truth; !e.truth_path.isEmpty() &&
                                        device::loadTruth(e.truth_path, truth) &&
                                        truth.distance_m > 0.0) {
            // A simulated walk: its true path is drawn. Not a calibration session, which
            // walks nowhere, nor a real walk, whose reference is contacts and bouts.
            text = tr("%1 (with true path)").arg(e.title);
        }
        QAction* a = menu->addAction(text);
        a->setObjectName(QStringLiteral("example:") + QFileInfo(e.path).fileName());
        a->setData(e.path);
        connect(a, &QAction::triggered, this, [this, path = e.path] {
            QString error;
            if (!openExample(path, &error))
                QMessageBox::warning(window_.get(), tr("Open example"), error);
        });
    }
    if (examples.empty()) {
        QAction* none = menu->addAction(tr("No examples found"));
        none->setEnabled(false);
    }
}

widgets::PlanAlignment Workstation::examplePlan() const {
    QString plan = device::findExample(example_dirs_, QLatin1String(kExamplePlan));
    if (plan.isEmpty())
        plan = QStringLiteral(":/beltnav/examples/") + QLatin1String(kExamplePlan);
    return examplePlanAlignment(plan);
}

void Workstation::loadExamplePlan() {
    walk_page_->floorPlan()->setAlignment(examplePlan());
}

bool Workstation::openExample(const QString& path, QString* error) {
    if (!walk_page_) {
        if (error)
            *error = tr("There is no walk page");
        return false;
    }
    const QFileInfo info(path);
    window_->showPage(window_->pages()->indexOf(walk_page_));
    if (info.suffix().compare(QLatin1String("bnrec"), Qt::CaseInsensitive) != 0) {
        if (info.fileName() == QLatin1String(kExamplePlan)) {
            loadExamplePlan();
            return true;
        }
        return walk_page_->floorPlan()->loadPlan(path, error);
    }
    // What the example borrows for its replay only: the operator's own come back when it
    // stops, and nothing of it is saved.
    widgets::WalkPage::ReplayOverrides borrowed;
    // The simulated walks start at the plan's corridor; the plan goes under them.
    if (info.fileName().startsWith(QLatin1String("walk-")))
        borrowed.plan = examplePlan();
    // Without a calibration of its own the operator would see a raw unit's drift: the
    // examples were simulated on one unit, whose true calibration is bundled beside them.
    if (calibration_ == core::Calibration{}) {
        const QString cal = device::findExample(example_dirs_, QLatin1String(kExampleCalibration));
        QString ignored;
        if (auto file = cal.isEmpty() ? std::nullopt : device::readCalibrationFile(cal, &ignored))
            borrowed.calibration = *file;
    }
    // Likewise the step length: with the population default K the simulated walker's path is
    // some 8 % long. A walker of one's own (fitted or edited) is kept.
    if (info.fileName().startsWith(QLatin1String("walk-")) &&
        walk_page_->profile().fit_note.isEmpty()) {
        const QString w = device::findExample(example_dirs_, QLatin1String(kExampleWalker));
        QJsonObject o;
        device::WalkerProfile profile;
        QString ignored;
        if (!w.isEmpty() && device::readJsonObjectFile(w, o, &ignored) &&
            device::fromJson(o, profile, &ignored))
            borrowed.walker = profile;
    }
    return walk_page_->startReplay(path, walk_page_->replayBar()->speed(), error, borrowed);
}

void Workstation::openUserGuide() {
    const QString guide = device::userGuidePath();
    if (guide.isEmpty()) {
        window_->setActivity(tr("The user guide is not installed"));
        return;
    }
    if (!QDesktopServices::openUrl(QUrl::fromLocalFile(guide)))
        window_->setActivity(tr("No viewer for %1").arg(QDir::toNativeSeparators(guide)));
    else
        window_->setActivity(tr("User guide: %1").arg(QDir::toNativeSeparators(guide)));
}

void Workstation::useTransport(std::unique_ptr<device::Transport> transport) {
    {
        const QScopedValueRollback leaving(leaving_port_, true);
        link_->setTransport(nullptr);
    }
    transport_ = std::move(transport);
    // The port it is on: connectTo() names a serial path after this.
    linked_port_ = transport_->kind() == QLatin1String("virtual")
                       ? widgets::ConnectionPanel::virtualPort()
                       : QString();
    link_->setTransport(transport_.get());
    emit transportChanged(transport_.get());
    if (welcome_)
        welcome_->setConnection(transport_->kind() == QLatin1String("virtual"),
                                transport_->description());
    transport_->open();
    link_->getInfo();
    link_->startStreaming();
    connection_panel_->setDeviceInfo(link_->deviceInfo());
    updateLinkStatus();
}

void Workstation::connectTo(const QString& port, bool remember) {
    const QString chosen = port.trimmed();
    const QString target = chosen.isEmpty() ? widgets::ConnectionPanel::virtualPort() : chosen;
    if (!device::samePort(target, linked_port_) &&
        !mayEndRunningWork(tr("Connecting to %1")
                               .arg(target == widgets::ConnectionPanel::virtualPort()
                                        ? tr("the virtual module")
                                        : target)))
        return;
    if (chosen.isEmpty() || chosen == widgets::ConnectionPanel::virtualPort()) {
        useTransport(std::make_unique<device::VirtualTransport>());
        connection_panel_->setSelectedPort(widgets::ConnectionPanel::virtualPort());
        if (remember)
            QSettings().remove(QLatin1String(kLastPortKey));
        return;
    }
    device::SerialTransportSettings serial;
    serial.path = chosen;
    useTransport(std::make_unique<device::SerialTransport>(serial));
    linked_port_ = chosen;
    connection_panel_->setSelectedPort(chosen);
    updateLinkStatus();
    if (remember)
        QSettings().setValue(QLatin1String(kLastPortKey), chosen);
}

void Workstation::disconnectLink() {
    if (!mayEndRunningWork(tr("Disconnecting")))
        return;
    if (transport_)
        transport_->close();
    updateLinkStatus();
}

void Workstation::refreshPorts() {
    connection_panel_->setPorts(device::availableSerialPorts());
}

QStringList Workstation::runningWork() const {
    QStringList running;
    if (walk_page_ && walk_page_->session()->recording())
        running << tr("A walk is being recorded to %1")
                       .arg(QFileInfo(walk_page_->session()->recordingPath()).fileName());
    else if (walk_page_ && !walk_page_->processor()->replaying() &&
             walk_page_->session()->running())
        running << tr("A walk is running");
    if (wizard_ && wizard_->busy())
        running << tr("A calibration capture is running");
    return running;
}

bool Workstation::mayEndRunningWork(const QString& action) {
    const QStringList running = runningWork();
    if (running.isEmpty())
        return true;
    QMessageBox ask(QMessageBox::Question, tr("Connection"),
                    tr("%1. %2 ends it. Go on?").arg(running.join(QStringLiteral("; ")), action),
                    QMessageBox::Yes | QMessageBox::No, window_.get());
    ask.setObjectName(QStringLiteral("confirmEndWork"));
    ask.setDefaultButton(QMessageBox::No);
    if (ask.exec() != QMessageBox::Yes) {
        connection_panel_->setSelectedPort(linked_port_);  // the box shows the port in use
        window_->setActivity(tr("The link stays as it is: %1.").arg(running.join("; ")));
        return false;
    }
    if (walk_page_ && !walk_page_->processor()->replaying()) {
        if (walk_page_->session()->running())
            walk_page_->stopWalk();  // the walk's own Stop: its figures and announcement
        // Now, not once the step under way is finished: its end would be the other port's,
        // and so would what the recording took meanwhile.
        walk_page_->session()->endNow();
    }
    if (wizard_ && wizard_->busy())
        wizard_->cancelRun();
    return true;
}

void Workstation::setModuleRate(std::uint16_t rate_hz) {
    const QStringList running = runningWork();
    if (!running.isEmpty()) {
        window_->setActivity(
            tr("The sample rate stays as it is: %1.").arg(running.join(QStringLiteral("; "))));
        connection_panel_->setDeviceInfo(link_->deviceInfo());  // the box shows the module's
        return;
    }
    requested_rate_hz_ = rate_hz;
    window_->setActivity(tr("Setting the module to %1 Hz…").arg(rate_hz));
    // Queued in order, each awaiting its answer: the module takes a rate only when stopped.
    link_->stopStreaming();
    link_->setRate(rate_hz);
    link_->startStreaming();
}

void Workstation::updateLinkStatus() {
    const device::LinkHealth h = link_->connectionHealth();  // this port's, not the last one's
    const QString description = transport_ ? transport_->description() : tr("No link");
    device::LinkQuality quality = device::LinkQuality::kDown;
    const QString summary = device::linkSummary(h, &quality);
    window_->setLinkStatus(description + QStringLiteral(" · ") + summary, quality);
    // Why it is down, while it is: a failed open or the loss a reconnect is retrying.
    using S = device::Transport::State;
    const bool down = h.state == S::Failed || h.state == S::Reconnecting;
    // As the panel's button: a link that is open, opening or retrying can be ended.
    window_->actions().disconnect->setEnabled(h.state == S::Open || h.state == S::Opening ||
                                              h.state == S::Reconnecting);
    connection_panel_->setConnection(description, h.state, linked_port_,
                                     down && transport_ ? transport_->lastError() : QString());
    connection_panel_->setHealth(h);
    const QStringList running = runningWork();
    connection_panel_->setRateLock(running.isEmpty()
                                       ? QString()
                                       : tr("%1: the sample rate can change once it ends")
                                             .arg(running.join(QStringLiteral("; "))));
}

void Workstation::updateCalibrationMatch(bool announce) {
    // Calibrations belong to one unit: another module's scale factors and biases would
    // correct this one's samples wrongly, and nothing else would show it.
    const auto serial = device::serialNumberText;
    const auto info = link_->deviceInfo();
    const device::CalibrationFile& f =
        walk_page_ ? walk_page_->processor()->liveCalibrationFile() : calibration_file_;
    if (f.calibration == core::Calibration{}) {
        connection_panel_->setCalibrationMatch(
            tr("datasheet"),
            tr("No calibration is in effect: the datasheet scales, no bias correction. "
               "Calibrate this module on the Calibrate page or import its file."),
            false);
    } else if (f.device_serial == 0) {
        connection_panel_->setCalibrationMatch(
            tr("no serial"), tr("The calibration in effect does not say which module it is for."),
            false);
    } else if (!info) {
        connection_panel_->setCalibrationMatch(
            serial(f.device_serial), tr("Made for module %1.").arg(serial(f.device_serial)), false);
    } else if (info->serial_number == f.device_serial) {
        connection_panel_->setCalibrationMatch(
            tr("this module"), tr("Made for this module: %1.").arg(device::describeCalibration(f)),
            false);
    } else {
        const QString why = tr("The calibration in effect was made for module %1, not for the "
                               "connected %2: calibrate this module or import its file.")
                                .arg(serial(f.device_serial), serial(info->serial_number));
        connection_panel_->setCalibrationMatch(tr("for %1").arg(serial(f.device_serial)), why,
                                               true);
        if (announce)
            window_->setActivity(why);
    }
}

bool Workstation::importCalibrationFrom(const QString& path, QString* error) {
    QString why;
    const auto file = device::readCalibrationFile(path, &why);
    if (!file) {
        window_->setActivity(tr("%1 not imported: %2").arg(QFileInfo(path).fileName(), why));
        if (error)
            *error = why;
        return false;
    }
    setCalibrationFile(*file);
    wizard_->setPreviousCalibration(*file);
    window_->setActivity(tr("Calibration imported from %1").arg(QFileInfo(path).fileName()));
    return true;
}

void Workstation::importCalibration() {
    const QString path = QFileDialog::getOpenFileName(window_.get(), tr("Import calibration"),
                                                      QString(), tr("Calibration files (*.json)"));
    if (path.isEmpty())
        return;
    QString error;
    if (!importCalibrationFrom(path, &error))
        QMessageBox::warning(window_.get(), tr("Import calibration"),
                             tr("%1 was not imported: %2.\nThe current calibration is unchanged.")
                                 .arg(QFileInfo(path).fileName(), error));
}

void Workstation::exportCalibration() {
    const QString path = QFileDialog::getSaveFileName(window_.get(), tr("Export calibration"),
                                                      QStringLiteral("calibration.json"),
                                                      tr("Calibration files (*.json)"));
    if (path.isEmpty())
        return;
    QString error;
    // A fresh wizard result is exported with its report; otherwise the file in effect. A
    // result that failed its checks goes out only when asked for, and says so in its file.
    if (wizard_->solution() && wizard_->solution()->verdict == device::Verdict::Fail &&
        QMessageBox::question(window_.get(), tr("Export calibration"),
                              tr("This calibration FAILED its checks (%1). Export it anyway?")
                                  .arg(QString::fromStdString(
                                      wizard_->solution()->verdict_reason))) != QMessageBox::Yes)
        return;
    bool ok = false;
    if (wizard_->solution()) {
        ok = wizard_->exportTo(path, &error);
        const QString report = QFileInfo(path).path() + QLatin1Char('/') +
                               QFileInfo(path).completeBaseName() + QStringLiteral("-report.pdf");
        QString report_error;
        if (ok && !wizard_->saveReport(report, &report_error))
            QMessageBox::warning(window_.get(), tr("Export calibration"),
                                 tr("%1 was written, but its report was not: %2")
                                     .arg(QFileInfo(path).fileName(), report_error));
    } else {
        ok = device::writeCalibrationFile(path, calibration_file_, &error);
    }
    if (!ok)
        QMessageBox::warning(window_.get(), tr("Export calibration"), error);
    else
        window_->setActivity(tr("Calibration exported to %1").arg(QFileInfo(path).fileName()));
}

}  // namespace beltnav::app
