// The beltnav main window shell.
#include "beltnav/widgets/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDesktopServices>
#include <QDockWidget>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>
#include <QTabWidget>
#include <QUrl>
#include <QVBoxLayout>

#include "beltnav/widgets/eliding_label.h"

// Resources compiled into the static widgets library must be registered by name.
static void initBeltnavResources() {
    Q_INIT_RESOURCE(beltnav);
}

namespace beltnav::widgets {

namespace {
constexpr auto kGeometryKey = "mainWindow/geometry";
constexpr auto kStateKey = "mainWindow/state";
constexpr auto kPageKey = "mainWindow/page";
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    initBeltnavResources();
    setWindowTitle(QStringLiteral("beltnav"));
    setWindowIcon(QIcon(QStringLiteral(":/beltnav/icons/beltnav.svg")));
    setObjectName(QStringLiteral("beltnavMainWindow"));
    // The pages sit in a plain container so a banner (the welcome) can go above them.
    central_ = new QWidget(this);
    auto* central_layout = new QVBoxLayout(central_);
    central_layout->setContentsMargins(0, 0, 0, 0);
    central_layout->setSpacing(0);
    pages_ = new QTabWidget(central_);
    pages_->setDocumentMode(true);
    pages_->setObjectName(QStringLiteral("pages"));
    central_layout->addWidget(pages_, 1);
    setCentralWidget(central_);
    setDockNestingEnabled(true);
    createActions();
    createMenus();

    link_label_ = new QLabel(tr("Not connected"), this);
    link_label_->setObjectName(QStringLiteral("linkStatus"));
    // Messages are often longer than the bar beside the link status: they end in "…", and
    // the whole message is the tooltip.
    activity_label_ = new ElidingLabel(this);
    activity_label_->setObjectName(QStringLiteral("activityStatus"));
    statusBar()->addWidget(activity_label_, 1);
    statusBar()->addPermanentWidget(link_label_);
    resize(1280, 800);
}

MainWindow::~MainWindow() = default;

int MainWindow::addPage(QWidget* page, const QString& title, const QIcon& icon) {
    return pages_->addTab(page, icon, title);
}

void MainWindow::setBanner(QWidget* banner) {
    auto* layout = static_cast<QVBoxLayout*>(central_->layout());
    banner->setParent(central_);
    // Inset like a page's content, so it lines up with the group boxes below it.
    auto* holder = new QWidget(central_);
    auto* h = new QVBoxLayout(holder);
    h->setContentsMargins(8, 8, 8, 0);
    h->addWidget(banner);
    holder->setObjectName(QStringLiteral("bannerHolder"));
    layout->insertWidget(0, holder);
    // The holder follows the banner's visibility (closing the banner leaves no gap).
    banner->installEventFilter(this);
    holder->setVisible(!banner->isHidden());
    banner_holder_ = holder;
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    if (banner_holder_ && watched->parent() == banner_holder_ &&
        (event->type() == QEvent::ShowToParent || event->type() == QEvent::HideToParent))
        banner_holder_->setVisible(event->type() == QEvent::ShowToParent);
    return QMainWindow::eventFilter(watched, event);
}

void MainWindow::showPage(int index) {
    pages_->setCurrentIndex(index);
}

QDockWidget* MainWindow::addDock(QWidget* widget, const QString& title, const QString& object_name,
                                 Qt::DockWidgetArea area) {
    auto* dock = new QDockWidget(title, this);
    dock->setObjectName(object_name);
    dock->setWidget(widget);
    dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                      QDockWidget::DockWidgetClosable);
    addDockWidget(area, dock);
    view_menu_->addAction(dock->toggleViewAction());
    return dock;
}

QString linkQualityStyle(device::LinkQuality quality) {
    // A plain colour cue beside the words, so the state reads at a glance on any theme: green
    // streaming as it should, amber open but losing samples or slow, red down.
    switch (quality) {
        case device::LinkQuality::kGood:
            return QStringLiteral("QLabel { color: #1b7a3a; }");
        case device::LinkQuality::kDegraded:
            return QStringLiteral("QLabel { color: #b26a00; font-weight: bold; }");
        case device::LinkQuality::kDown:
            break;
    }
    return QStringLiteral("QLabel { color: #b3261e; }");
}

void MainWindow::setLinkStatus(const QString& text, device::LinkQuality quality) {
    link_label_->setText(text);
    link_label_->setStyleSheet(linkQualityStyle(quality));
}

void MainWindow::setActivity(const QString& text) {
    activity_label_->setText(text);
}

void MainWindow::createActions() {
    auto make = [this](const QString& text, const QKeySequence& key, const char* name) {
        auto* a = new QAction(text, this);
        a->setObjectName(QString::fromLatin1(name));
        if (!key.isEmpty())
            a->setShortcut(key);
        return a;
    };
    actions_.open_recording =
        make(tr("&Open Recording…"), QKeySequence::Open, "actionOpenRecording");
    actions_.import_calibration = make(tr("&Import Calibration…"), QKeySequence(tr("Ctrl+Shift+I")),
                                       "actionImportCalibration");
    actions_.export_calibration = make(tr("&Export Calibration…"), QKeySequence(tr("Ctrl+Shift+E")),
                                       "actionExportCalibration");
    actions_.export_path =
        make(tr("Export &Path…"), QKeySequence(tr("Ctrl+Shift+P")), "actionExportPath");
    actions_.quit = make(tr("&Quit"), QKeySequence(tr("Ctrl+Q")), "actionQuit");
    actions_.connect = make(tr("&Connect"), QKeySequence(tr("Ctrl+K")), "actionConnect");
    actions_.disconnect =
        make(tr("&Disconnect"), QKeySequence(tr("Ctrl+Shift+K")), "actionDisconnect");
    actions_.use_virtual =
        make(tr("Use &Virtual Module"), QKeySequence(tr("Ctrl+Shift+V")), "actionUseVirtual");
    actions_.start_walk = make(tr("&Start Walk"), QKeySequence(tr("F5")), "actionStartWalk");
    actions_.stop_walk = make(tr("S&top Walk"), QKeySequence(tr("Shift+F5")), "actionStopWalk");
    actions_.record = make(tr("&Record"), QKeySequence(tr("Ctrl+R")), "actionRecord");
    actions_.record->setCheckable(true);
    actions_.user_guide = make(tr("&User Guide"), QKeySequence::HelpContents, "actionUserGuide");
    actions_.welcome = make(tr("&Welcome"), {}, "actionWelcome");
    actions_.about = make(tr("&About beltnav"), {}, "actionAbout");
    connect(actions_.quit, &QAction::triggered, this, &QWidget::close);
    connect(actions_.about, &QAction::triggered, this, &MainWindow::showAbout);
}

void MainWindow::createMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(actions_.open_recording);
    example_menu_ = file->addMenu(tr("Open E&xample"));
    example_menu_->setObjectName(QStringLiteral("menuOpenExample"));
    file->addSeparator();
    file->addAction(actions_.import_calibration);
    file->addAction(actions_.export_calibration);
    file->addAction(actions_.export_path);
    file->addSeparator();
    file->addAction(actions_.quit);
    QMenu* device = menuBar()->addMenu(tr("&Device"));
    device->addAction(actions_.connect);
    device->addAction(actions_.disconnect);
    device->addAction(actions_.use_virtual);
    QMenu* walk = menuBar()->addMenu(tr("&Walk"));
    walk->addAction(actions_.start_walk);
    walk->addAction(actions_.stop_walk);
    walk->addAction(actions_.record);
    view_menu_ = menuBar()->addMenu(tr("&View"));
    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(actions_.welcome);
    help->addAction(actions_.user_guide);
    help->addAction(actions_.about);
}

void MainWindow::showAbout() {
    QMessageBox::about(
        this, tr("About beltnav"),
        tr("<h3>beltnav %1</h3>"
           "<p>Pedestrian dead reckoning with a belt-worn IMU (ADXL345 + ITG3200).</p>"
           "<p>Step detection on the acceleration magnitude, Weinberg step length, "
           "complementary-filter attitude and gyro heading with zero-angular-rate update, "
           "after Kim et al. 2013.</p>"
           "<p>Qt %2, QCustomPlot, Eigen.</p>")
            .arg(QStringLiteral(BELTNAV_VERSION), QString::fromLatin1(qVersion())));
}

void MainWindow::restoreWindowState() {
    QSettings settings;
    restoreGeometry(settings.value(QLatin1String(kGeometryKey)).toByteArray());
    restoreState(settings.value(QLatin1String(kStateKey)).toByteArray());
    const int page = settings.value(QLatin1String(kPageKey), 0).toInt();
    if (page >= 0 && page < pages_->count())
        pages_->setCurrentIndex(page);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (const QString running = close_guard_ ? close_guard_() : QString(); !running.isEmpty()) {
        QMessageBox ask(QMessageBox::Question, tr("Quit beltnav"),
                        tr("%1. Quit anyway?").arg(running), QMessageBox::Yes | QMessageBox::No,
                        this);
        ask.setObjectName(QStringLiteral("confirmQuit"));
        ask.setDefaultButton(QMessageBox::No);
        if (ask.exec() != QMessageBox::Yes) {
            event->ignore();
            return;
        }
    }
    QSettings settings;
    settings.setValue(QLatin1String(kGeometryKey), saveGeometry());
    settings.setValue(QLatin1String(kStateKey), saveState());
    settings.setValue(QLatin1String(kPageKey), pages_->currentIndex());
    emit closing();
    event->accept();
}

}  // namespace beltnav::widgets
