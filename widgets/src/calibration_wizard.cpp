// Calibration wizard pages and their wiring to CalibrationCapture.
#include "beltnav/widgets/calibration_wizard.h"

#include <qcustomplot.h>

#include <QBuffer>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QFontDatabase>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QStackedWidget>
#include <QTableWidget>
#include <QTextBrowser>
#include <QTextDocument>
#include <QTextDocumentFragment>
#include <QTimer>
#include <QUrl>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "beltnav/device/calibration_report.h"
#include "beltnav/device/save_file.h"
#include "beltnav/device/serial_number.h"
#include "beltnav/device/sim_commands.h"
#include "beltnav/widgets/image_file.h"
#include "beltnav/widgets/pose_picture.h"
#include "beltnav/widgets/stillness_meter.h"

namespace beltnav::widgets {

namespace {

using device::CaptureKind;
using device::CaptureState;
constexpr double kMg = 1000.0 / core::kStandardGravity_mps2;
const char* const kPoseNames[] = {"+X up", "−X up", "+Y up", "−Y up", "+Z up", "−Z up"};
const char* const kAxisNames[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
const QColor kAxisColours[] = {QColor(0xc6, 0x28, 0x28), QColor(0x2e, 0x7d, 0x32),
                               QColor(0x15, 0x65, 0xc0)};

QLabel* makeStatus(QWidget* parent) {
    auto* l = new QLabel(parent);
    l->setWordWrap(true);
    l->setMinimumHeight(22);
    return l;
}

QLabel* makeIntro(const QString& text, QWidget* parent) {
    auto* l = new QLabel(text, parent);
    l->setWordWrap(true);
    l->setStyleSheet(QStringLiteral("QLabel { color: #4a5a6a; }"));
    return l;
}

QFont monospace() {
    return QFontDatabase::systemFont(QFontDatabase::FixedFont);
}

/// Which verify limits a reading is over ("over 5 mg, over 0.5 °/s"); empty within them.
QString verifyOverText(const device::VerifyReading& v,
                       const device::CalibrationCaptureSettings& s) {
    const double a = std::abs(v.accel_error_mg), w = v.gyro_norm_radps * core::kRadToDeg;
    QStringList over;
    if (a > s.warn_verify_accel_mg)
        over << QCoreApplication::translate("CalibrationWizard", "over %1 mg")
                    .arg(a > s.fail_verify_accel_mg ? s.fail_verify_accel_mg
                                                    : s.warn_verify_accel_mg);
    if (w > s.warn_verify_gyro_dps)
        over << QCoreApplication::translate("CalibrationWizard", "over %1 °/s")
                    .arg(w > s.fail_verify_gyro_dps ? s.fail_verify_gyro_dps
                                                    : s.warn_verify_gyro_dps);
    return over.join(QStringLiteral(", "));
}

/// The Verify table's check column for one reading: which limit it is over, if any.
QString verifyCheckText(const device::VerifyReading& v,
                        const device::CalibrationCaptureSettings& s) {
    if (v.verdict == device::Verdict::Pass)
        return QCoreApplication::translate("CalibrationWizard", "✓ within limits");
    return (v.verdict == device::Verdict::Fail ? QStringLiteral("✗ ") : QStringLiteral("⚠ ")) +
           verifyOverText(v, s);
}

QColor verdictColour(device::Verdict v) {
    return v == device::Verdict::Pass   ? QColor(0x1b, 0x7a, 0x3a)
           : v == device::Verdict::Warn ? QColor(0x9a, 0x67, 0x00)
                                        : QColor(0xb3, 0x26, 0x1e);
}

}  // namespace

CalibrationWizard::CalibrationWizard(const CalibrationWizardSettings& settings, QWidget* parent)
    : QWidget(parent), settings_(settings), capture_(settings.capture) {
    setObjectName(QStringLiteral("calibrationWizard"));
    auto* outer = new QHBoxLayout(this);
    outer->setContentsMargins(12, 12, 12, 12);
    outer->setSpacing(12);

    steps_ = new QListWidget(this);
    steps_->setObjectName(QStringLiteral("calibrationSteps"));
    const QString names[] = {tr("1  Temperature"), tr("2  Six poses"), tr("3  Rate table"),
                             tr("4  Results"),     tr("5  Verify"),    tr("6  Save")};
    for (const QString& n : names)
        steps_->addItem(n);
    steps_->setFixedWidth(170);
    steps_->setSpacing(3);
    outer->addWidget(steps_);

    auto* right = new QVBoxLayout;
    // Shown while another module than the captures' is connected (checkUnit).
    unit_banner_ = new QWidget(this);
    unit_banner_->setObjectName(QStringLiteral("unitMismatch"));
    unit_banner_->setStyleSheet(
        QStringLiteral("#unitMismatch { background: #fbe9e7; border: 1px solid #b3261e; "
                       "border-radius: 4px; }"));
    auto* banner_row = new QHBoxLayout(unit_banner_);
    unit_label_ = new QLabel(unit_banner_);
    unit_label_->setWordWrap(true);
    banner_row->addWidget(unit_label_, 1);
    auto* start_over = new QPushButton(tr("Start over with this module"), unit_banner_);
    start_over->setObjectName(QStringLiteral("startOver"));
    connect(start_over, &QPushButton::clicked, this, &CalibrationWizard::startOver);
    banner_row->addWidget(start_over);
    unit_banner_->hide();
    right->addWidget(unit_banner_);
    stack_ = new QStackedWidget(this);
    // Each page scrolls when the window is shorter than the page (a 768 px laptop screen, or
    // the welcome panel above the pages), instead of forcing the window taller than the screen.
    for (QWidget* page : {buildTemperaturePage(), buildPosesPage(), buildRatePage(),
                          buildResultsPage(), buildVerifyPage(), buildSavePage()}) {
        auto* scroll = new QScrollArea(stack_);
        scroll->setWidget(page);
        scroll->setWidgetResizable(true);
        scroll->setFrameShape(QFrame::NoFrame);
        // A window narrower than the page scrolls rather than cutting its right edge off.
        scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
        stack_->addWidget(scroll);
    }
    right->addWidget(stack_, 1);
    auto* nav = new QHBoxLayout;
    nav->addStretch(1);
    // Alt+B and Alt+N, as a QWizard has them; no menu or page button takes those letters.
    back_ = new QPushButton(tr("◀ &Back"), this);
    next_ = new QPushButton(tr("&Next ▶"), this);
    back_->setObjectName(QStringLiteral("wizardBack"));
    next_->setObjectName(QStringLiteral("wizardNext"));
    nav->addWidget(back_);
    nav->addWidget(next_);
    right->addLayout(nav);
    outer->addLayout(right, 1);

    connect(steps_, &QListWidget::currentRowChanged, stack_, &QStackedWidget::setCurrentIndex);
    connect(steps_, &QListWidget::currentRowChanged, this, [this](int row) {
        back_->setEnabled(row > 0);
        next_->setEnabled(row < kStepCount - 1);
    });
    connect(back_, &QPushButton::clicked, this, [this] { showStep(currentStep() - 1); });
    connect(next_, &QPushButton::clicked, this, [this] { showStep(currentStep() + 1); });
    steps_->setCurrentRow(0);

    timer_ = new QTimer(this);
    timer_->setInterval(settings_.refresh_ms);
    connect(timer_, &QTimer::timeout, this, [this] {
        pump();
        refresh();
    });
    timer_->start();
}

CalibrationWizard::~CalibrationWizard() = default;

void CalibrationWizard::setLink(device::DeviceLink* link, bool is_virtual) {
    if (link_ && busy()) {
        // Another connection (Connect again, even on the same port): the samples of the one
        // before go before the pause, and the capture resumes once the module is still again,
        // as after a lost link. It would otherwise go on across the change.
        pump();
        capture_.linkLost();
        emit activity(tr("Connection changed: capture paused until the module is still again"));
    }
    if (link_)
        disconnect(link_, nullptr, this, nullptr);
    link_ = link;
    virtual_ = is_virtual;
    // The virtual module is placed in every pose by the wizard; a real one is captured in the
    // pose it is held in, one at a time, so the buttons say what they will do.
    if (auto* all = findChild<QPushButton*>(QStringLiteral("captureAllPoses"))) {
        all->setText(virtual_ ? tr("Capture remaining poses") : tr("Capture this pose"));
        all->setToolTip(virtual_ ? tr("The wizard places the virtual module in each pose")
                                 : tr("Captures the pose the module is held in, once it is still"));
    }
    if (auto* all = findChild<QPushButton*>(QStringLiteral("verifyAllPoses"))) {
        all->setText(virtual_ ? tr("Verify all poses") : tr("Verify this pose"));
        all->setToolTip(virtual_ ? tr("The wizard places the virtual module in each pose")
                                 : tr("Verifies the pose the module is held in, once it is still"));
    }
    next_sample_ = link_ ? link_->sampleCount() : 0;
    checkUnit();
    if (!link_)
        return;
    connect(link_, &device::DeviceLink::deviceInfoReceived, this, &CalibrationWizard::checkUnit);
    // Samples before a loss belong before the pause: drain them first.
    connect(link_, &device::DeviceLink::linkLost, this, [this](const QString& reason) {
        pump();
        capture_.linkLost();
        emit activity(tr("Link lost (%1): capture paused").arg(reason));
    });
    connect(link_, &device::DeviceLink::stateChanged, this, [this](device::Transport::State s) {
        if (s == device::Transport::State::Open) {
            pump();
            capture_.linkRestored();
        } else if (s == device::Transport::State::Closed && busy()) {
            // Disconnect pressed during a capture: no linkLost comes, but it pauses the same
            // way, and Connect resumes it.
            pump();
            capture_.linkLost();
            emit activity(tr("Disconnected: capture paused until the link is open again"));
        }
    });
}

void CalibrationWizard::setPreviousCalibration(const device::CalibrationFile& file) {
    previous_ = file;
}

void CalibrationWizard::showStep(int step) {
    if (step >= 0 && step < kStepCount)
        steps_->setCurrentRow(step);
}

int CalibrationWizard::currentStep() const {
    return steps_->currentRow();
}

QWidget* CalibrationWizard::page(int step) const {
    auto* scroll = qobject_cast<QScrollArea*>(stack_->widget(step));
    return scroll ? scroll->widget() : nullptr;
}

QString CalibrationWizard::statusText(int step) const {
    return step >= 0 && step < kStepCount && status_[step] ? status_[step]->text() : QString();
}

void CalibrationWizard::setStatus(int step, const QString& text, bool error) {
    status_[step]->setText(text);
    status_[step]->setStyleSheet(error ? QStringLiteral("QLabel { color: #b3261e; }")
                                       : QStringLiteral("QLabel { color: #1f2a36; }"));
}

// ---------------------------------------------------------------- pages

QWidget* CalibrationWizard::buildTemperaturePage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("temperaturePage"));
    auto* l = new QVBoxLayout(page);
    l->addWidget(makeIntro(
        tr("Leave the module at rest while it warms up. The bias of each axis is fitted "
           "against the die temperature with a 2nd-order curve. Accept once the span is wide "
           "enough (at least %1 °C), or skip: then only a constant bias is calibrated.")
            .arg(settings_.capture.min_temperature_span_degc, 0, 'f', 0),
        page));
    auto* box = new QGroupBox(tr("Warm-up capture"), page);
    auto* row = new QHBoxLayout(box);
    row->addWidget(new QLabel(tr("Duration"), box));
    warmup_minutes_ = new QDoubleSpinBox(box);
    warmup_minutes_->setObjectName(QStringLiteral("warmupMinutes"));
    warmup_minutes_->setRange(0.1, 240.0);
    warmup_minutes_->setDecimals(1);
    warmup_minutes_->setSuffix(tr(" min"));
    warmup_minutes_->setValue(settings_.warmup_duration_s / 60.0);
    row->addWidget(warmup_minutes_);
    auto* start = new QPushButton(tr("Start warm-up"), box);
    start->setObjectName(QStringLiteral("startTemperature"));
    auto* stop = new QPushButton(tr("Stop and accept"), box);
    stop->setObjectName(QStringLiteral("stopTemperature"));
    auto* skip = new QPushButton(tr("Skip (bias only)"), box);
    skip->setObjectName(QStringLiteral("skipTemperature"));
    row->addWidget(start);
    row->addWidget(stop);
    row->addWidget(skip);
    start_buttons_.push_back(start);
    stop_temperature_ = stop;
    row->addStretch(1);
    temperature_live_ = new QLabel(box);
    temperature_live_->setFont(monospace());
    row->addWidget(temperature_live_);
    l->addWidget(box);
    progress_[kTemperature] = new QProgressBar(page);
    progress_[kTemperature]->setObjectName(QStringLiteral("temperatureProgress"));
    l->addWidget(progress_[kTemperature]);
    status_[kTemperature] = makeStatus(page);
    l->addWidget(status_[kTemperature]);
    temperature_warning_ = new QLabel(page);
    temperature_warning_->setWordWrap(true);
    temperature_warning_->setStyleSheet(
        QStringLiteral("QLabel { background: #fff4ce; color: #5c4400; border: 1px solid #e0c060; "
                       "border-radius: 4px; padding: 6px; }"));
    temperature_warning_->hide();
    l->addWidget(temperature_warning_);

    temperature_plot_ = new QCustomPlot(page);
    temperature_plot_->setObjectName(QStringLiteral("temperaturePlot"));
    temperature_plot_->setMinimumHeight(260);
    temperature_plot_->xAxis->setLabel(tr("Die temperature (°C)"));
    temperature_plot_->yAxis->setLabel(tr("Gyro bias at rest (°/s)"));
    // The legend sits above the axes, measured points in one row and fits in the next, so it
    // never hides the points (a device's biases can lie anywhere in the plot).
    QCPLegend* legend = temperature_plot_->legend;
    legend->setVisible(true);
    temperature_plot_->axisRect()->insetLayout()->take(legend);
    temperature_plot_->axisRect()->insetLayout()->simplify();
    temperature_plot_->plotLayout()->insertRow(0);
    temperature_plot_->plotLayout()->setRowStretchFactor(0, 0.001);
    // A row of its own, left-aligned at its natural width (an empty element takes the rest).
    auto* legend_row = new QCPLayoutGrid;
    temperature_plot_->plotLayout()->addElement(0, 0, legend_row);
    legend_row->addElement(0, 0, legend);
    legend_row->addElement(0, 1, new QCPLayoutElement(temperature_plot_));
    legend_row->setColumnStretchFactor(0, 0.001);
    legend_row->setColumnStretchFactor(1, 1.0);
    legend_row->setMargins(QMargins(0, 0, 0, 0));
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
    legend->setWrap(3);
    legend->setBorderPen(Qt::NoPen);
    legend->setMargins(QMargins(0, 4, 0, 0));
    for (int axis = 0; axis < 3; ++axis) {
        QCPGraph* g = temperature_plot_->addGraph();
        g->setName(tr("%1 measured").arg(QChar(u'x' + axis)));
        g->setLineStyle(QCPGraph::lsNone);
        g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, kAxisColours[axis], 4));
        g->setAdaptiveSampling(true);
    }
    for (int axis = 0; axis < 3; ++axis) {
        QCPGraph* g = temperature_plot_->addGraph();
        g->setName(tr("%1 fit").arg(QChar(u'x' + axis)));
        g->setPen(QPen(kAxisColours[axis].darker(130), 2));
    }
    temperature_plot_->xAxis->setRange(20, 40);
    temperature_plot_->yAxis->setRange(-5, 5);
    l->addWidget(temperature_plot_, 1);

    connect(start, &QPushButton::clicked, this, &CalibrationWizard::startTemperature);
    connect(stop, &QPushButton::clicked, this, &CalibrationWizard::stopTemperature);
    connect(skip, &QPushButton::clicked, this, &CalibrationWizard::skipTemperature);
    setStatus(kTemperature, tr("Not captured yet."));
    return page;
}

QWidget* CalibrationWizard::buildPosesPage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("posesPage"));
    auto* l = new QVBoxLayout(page);
    l->addWidget(makeIntro(
        tr("Place the module still with each axis pointing up in turn, in any order. The pose "
           "the module is in now is framed in blue. A capture with motion or missing samples "
           "is refused; redo any pose without losing the others."),
        page));
    auto* grid_box = new QGroupBox(tr("Poses"), page);
    auto* grid = new QGridLayout(grid_box);
    grid->setSpacing(10);
    for (int i = 0; i < 6; ++i) {
        auto* cell = new QVBoxLayout;
        pictures_[i] = new PosePicture(i, grid_box);
        pictures_[i]->setObjectName(QStringLiteral("posePicture%1").arg(i));
        cell->addWidget(pictures_[i], 1);
        pose_labels_[i] = new QLabel(tr("not captured"), grid_box);
        pose_labels_[i]->setAlignment(Qt::AlignCenter);
        pose_labels_[i]->setFont(monospace());
        cell->addWidget(pose_labels_[i]);
        auto* b = new QPushButton(tr("Capture %1").arg(QString::fromUtf8(kPoseNames[i])), grid_box);
        b->setObjectName(QStringLiteral("capturePose%1").arg(i));
        connect(b, &QPushButton::clicked, this, [this, i] { capturePose(i); });
        start_buttons_.push_back(b);
        cell->addWidget(b);
        grid->addLayout(cell, i / 3, i % 3);
    }
    l->addWidget(grid_box, 1);

    auto* live = new QGroupBox(tr("Now"), page);
    auto* ll = new QHBoxLayout(live);
    detected_label_ = new QLabel(live);
    detected_label_->setFont(monospace());
    detected_label_->setMinimumWidth(260);
    ll->addWidget(detected_label_);
    meter_ = new StillnessMeter(live);
    meter_->setObjectName(QStringLiteral("stillnessMeter"));
    ll->addWidget(meter_, 1);
    auto* all = new QPushButton(tr("Capture remaining poses"), live);
    all->setObjectName(QStringLiteral("captureAllPoses"));
    all->setToolTip(tr("On the virtual module the wizard places it in each pose"));
    connect(all, &QPushButton::clicked, this, &CalibrationWizard::captureAllPoses);
    ll->addWidget(all);
    start_buttons_.push_back(all);
    capture_all_ = all;
    l->addWidget(live);
    progress_[kPoses] = new QProgressBar(page);
    progress_[kPoses]->setObjectName(QStringLiteral("posesProgress"));
    l->addLayout(progressRow(kPoses, page));
    status_[kPoses] = makeStatus(page);
    l->addWidget(status_[kPoses]);
    setStatus(kPoses, tr("No pose captured yet."));
    return page;
}

QWidget* CalibrationWizard::buildRatePage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("ratePage"));
    auto* l = new QVBoxLayout(page);
    l->addWidget(makeIntro(
        tr("Capture the gyro bias at rest, then run each plateau of the rate table: the axis "
           "named points up, the table turns at the rate given (°/s, counter-clockwise seen "
           "from above is positive). Edit the steps as your table allows."),
        page));
    auto* rest_box = new QGroupBox(tr("Bias at rest"), page);
    auto* rl = new QHBoxLayout(rest_box);
    auto* rest = new QPushButton(tr("Capture rest"), rest_box);
    rest->setObjectName(QStringLiteral("captureRest"));
    connect(rest, &QPushButton::clicked, this, &CalibrationWizard::captureRest);
    rl->addWidget(rest);
    start_buttons_.push_back(rest);
    rest_label_ = new QLabel(tr("not captured"), rest_box);
    rest_label_->setObjectName(QStringLiteral("restStatus"));
    rest_label_->setFont(monospace());
    rl->addWidget(rest_label_, 1);
    l->addWidget(rest_box);

    auto* table_box = new QGroupBox(tr("Rate table steps"), page);
    auto* tl = new QVBoxLayout(table_box);
    rate_table_ = new QTableWidget(0, 5, table_box);
    rate_table_->setObjectName(QStringLiteral("rateSteps"));
    rate_table_->setHorizontalHeaderLabels({tr("Axis up"), tr("Rate (°/s)"), tr("Duration (s)"),
                                            tr("Mean reading (°/s)"), tr("Status")});
    // The mean reading (three rates) takes the room it needs; the other columns share the rest.
    rate_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    rate_table_->horizontalHeader()->setSectionResizeMode(3, QHeaderView::ResizeToContents);
    rate_table_->verticalHeader()->setDefaultSectionSize(26);
    fillRateTable();
    tl->addWidget(rate_table_);
    auto* buttons = new QHBoxLayout;
    auto* add = new QPushButton(tr("Add step"), table_box);
    auto* remove = new QPushButton(tr("Remove step"), table_box);
    auto* defaults = new QPushButton(tr("Defaults"), table_box);
    auto* one = new QPushButton(tr("Capture selected"), table_box);
    one->setObjectName(QStringLiteral("captureRateStep"));
    auto* all = new QPushButton(tr("Run whole table"), table_box);
    all->setObjectName(QStringLiteral("runRateTable"));
    for (auto* b : {add, remove, defaults}) {
        buttons->addWidget(b);
        rate_edit_buttons_.push_back(b);
    }
    add->setObjectName(QStringLiteral("addRateStep"));
    remove->setObjectName(QStringLiteral("removeRateStep"));
    rate_edit_triggers_ = rate_table_->editTriggers();
    buttons->addStretch(1);
    buttons->addWidget(one);
    buttons->addWidget(all);
    start_buttons_.push_back(one);
    start_buttons_.push_back(all);
    tl->addLayout(buttons);
    l->addWidget(table_box, 1);
    connect(add, &QPushButton::clicked, this, [this] {
        if (!readRateTable())  // what was typed stays
            return;
        auto steps = capture_.rateSteps();
        steps.push_back(device::RatePlateau{});
        capture_.setRateSteps(steps);
        fillRateTable();
    });
    connect(remove, &QPushButton::clicked, this, [this] {
        if (!readRateTable())
            return;
        auto steps = capture_.rateSteps();
        const int row = rate_table_->currentRow();
        if (row >= 0 && row < static_cast<int>(steps.size())) {
            steps.erase(steps.begin() + row);
            capture_.setRateSteps(steps);
            fillRateTable();
        }
    });
    connect(defaults, &QPushButton::clicked, this, [this] {
        capture_.setRateSteps(device::defaultRateSteps());
        fillRateTable();
    });
    connect(one, &QPushButton::clicked, this,
            [this] { captureRate(std::max(0, rate_table_->currentRow())); });
    connect(all, &QPushButton::clicked, this, &CalibrationWizard::runRateTable);
    progress_[kRateTable] = new QProgressBar(page);
    progress_[kRateTable]->setObjectName(QStringLiteral("rateTableProgress"));
    l->addLayout(progressRow(kRateTable, page));
    status_[kRateTable] = makeStatus(page);
    l->addWidget(status_[kRateTable]);
    setStatus(kRateTable, tr("Not captured yet."));
    return page;
}

QWidget* CalibrationWizard::buildResultsPage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("resultsPage"));
    auto* l = new QVBoxLayout(page);
    auto* row = new QHBoxLayout;
    auto* compute = new QPushButton(tr("Compute calibration"), page);
    compute->setObjectName(QStringLiteral("computeResults"));
    connect(compute, &QPushButton::clicked, this, &CalibrationWizard::computeResults);
    row->addWidget(compute);
    start_buttons_.push_back(compute);
    verdict_label_ = new QLabel(tr("Not computed yet."), page);
    verdict_label_->setObjectName(QStringLiteral("verdictLabel"));
    verdict_label_->setWordWrap(true);
    row->addWidget(verdict_label_, 1);
    l->addLayout(row);
    results_view_ = new QTextBrowser(page);
    results_view_->setObjectName(QStringLiteral("resultsView"));
    l->addWidget(results_view_, 1);
    progress_[kResults] = nullptr;
    status_[kResults] = makeStatus(page);
    l->addWidget(status_[kResults]);
    return page;
}

QWidget* CalibrationWizard::buildVerifyPage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("verifyPage"));
    auto* l = new QVBoxLayout(page);
    const auto& limits = settings_.capture;
    l->addWidget(makeIntro(tr("With the new calibration applied, |a| should read 1 g within %1 mg "
                              "in every pose and the gyro under %2 °/s at rest. Over %3 mg or "
                              "%4 °/s, the calibration or the pose is wrong.")
                               .arg(limits.warn_verify_accel_mg)
                               .arg(limits.warn_verify_gyro_dps)
                               .arg(limits.fail_verify_accel_mg)
                               .arg(limits.fail_verify_gyro_dps),
                           page));
    auto* live_box = new QGroupBox(tr("Live, calibrated"), page);
    auto* ll = new QHBoxLayout(live_box);
    verify_live_ = new QLabel(tr("compute the results first"), live_box);
    verify_live_->setObjectName(QStringLiteral("verifyLive"));
    verify_live_->setFont(monospace());
    ll->addWidget(verify_live_, 1);
    auto* all = new QPushButton(tr("Verify all poses"), live_box);
    all->setObjectName(QStringLiteral("verifyAllPoses"));
    connect(all, &QPushButton::clicked, this, &CalibrationWizard::verifyAllPoses);
    ll->addWidget(all);
    start_buttons_.push_back(all);
    l->addWidget(live_box);
    verify_table_ = new QTableWidget(6, 5, page);
    verify_table_->setObjectName(QStringLiteral("verifyTable"));
    verify_table_->setHorizontalHeaderLabels(
        {tr("Pose"), tr("|a| (g)"), tr("|a| − 1 g (mg)"), tr("|ω| at rest (°/s)"), tr("Check")});
    verify_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    // The check names up to two limits on one line; the figures share what is left.
    verify_table_->horizontalHeader()->setSectionResizeMode(4, QHeaderView::ResizeToContents);
    verify_table_->verticalHeader()->hide();
    for (int i = 0; i < 6; ++i) {
        verify_table_->setItem(i, 0, new QTableWidgetItem(QString::fromUtf8(kPoseNames[i])));
        for (int c = 1; c < 4; ++c) {
            auto* item = new QTableWidgetItem(QStringLiteral("—"));
            item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            item->setFont(monospace());
            verify_table_->setItem(i, c, item);
        }
        verify_table_->setItem(i, 4, new QTableWidgetItem(QStringLiteral("—")));
    }
    verify_table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    l->addWidget(verify_table_, 1);
    progress_[kVerify] = new QProgressBar(page);
    progress_[kVerify]->setObjectName(QStringLiteral("verifyProgress"));
    l->addLayout(progressRow(kVerify, page));
    status_[kVerify] = makeStatus(page);
    l->addWidget(status_[kVerify]);
    return page;
}

QWidget* CalibrationWizard::buildSavePage() {
    auto* page = new QWidget;
    page->setObjectName(QStringLiteral("savePage"));
    auto* l = new QVBoxLayout(page);
    auto* who = new QGroupBox(tr("Calibration file"), page);
    auto* wl = new QGridLayout(who);
    wl->addWidget(new QLabel(tr("Operator"), who), 0, 0);
    operator_edit_ = new QLineEdit(who);
    operator_edit_->setObjectName(QStringLiteral("operatorEdit"));
    operator_edit_->setPlaceholderText(tr("Your name"));
    wl->addWidget(operator_edit_, 0, 1);
    save_summary_ = new QLabel(who);
    save_summary_->setWordWrap(true);
    save_summary_->setFont(monospace());
    wl->addWidget(save_summary_, 1, 0, 1, 2);
    l->addWidget(who);
    auto* actions = new QGroupBox(tr("Save"), page);
    auto* al = new QHBoxLayout(actions);
    auto* apply = new QPushButton(tr("Use this calibration"), actions);
    apply->setObjectName(QStringLiteral("applyCalibration"));
    auto* store = new QPushButton(tr("Store on the device"), actions);
    store->setObjectName(QStringLiteral("storeOnDevice"));
    auto* exp = new QPushButton(tr("Export file and report…"), actions);
    exp->setObjectName(QStringLiteral("exportCalibration"));
    exp->setToolTip(
        tr("The calibration file and a printable report beside it (as File ▸ "
           "Export Calibration)"));
    al->addWidget(apply);
    al->addWidget(store);
    al->addWidget(exp);
    start_buttons_.push_back(store);  // it stops the stream a capture needs
    connect(exp, &QPushButton::clicked, this, &CalibrationWizard::exportRequested);
    al->addStretch(1);
    saved_label_ = new QLabel(actions);
    saved_label_->setObjectName(QStringLiteral("saveRecord"));
    al->addWidget(saved_label_);
    l->addWidget(actions);
    l->addStretch(1);
    connect(apply, &QPushButton::clicked, this, &CalibrationWizard::applyCalibration);
    connect(store, &QPushButton::clicked, this, &CalibrationWizard::storeOnDevice);
    progress_[kSave] = new QProgressBar(page);
    progress_[kSave]->setObjectName(QStringLiteral("saveProgress"));
    progress_[kSave]->setFormat(QStringLiteral("%p %"));  // as the other pages write it
    progress_[kSave]->hide();                             // until a store on the device runs
    l->addWidget(progress_[kSave]);
    status_[kSave] = makeStatus(page);
    l->addWidget(status_[kSave]);
    return page;
}

// ---------------------------------------------------------------- capture control

void CalibrationWizard::sendSim(const device::SimCommandMessage& command) {
    if (!link_ || !virtual_)
        return;
    const device::SimPayload payload = device::encodeSimCommand(command);
    link_->sendFrame(device::Message{device::SimCommand{payload.span()}});
}

void CalibrationWizard::placeForJob(const Job& job) {
    if (!virtual_)
        return;
    switch (job.kind) {
        case CaptureKind::Pose:
        case CaptureKind::Verify:
            sendSim(device::SimSetPose{static_cast<device::CalibrationPose>(job.target)});
            break;
        case CaptureKind::Rest:
            sendSim(device::SimSetPose{device::CalibrationPose::ZUp});
            break;
        case CaptureKind::Rate: {
            if (job.target < 0 || job.target >= static_cast<int>(capture_.rateSteps().size()))
                break;
            const auto& step = capture_.rateSteps()[static_cast<std::size_t>(job.target)];
            sendSim(device::SimSetRateTable{static_cast<device::CalibrationPose>(step.axis),
                                            step.rate_dps});
            break;
        }
        case CaptureKind::Temperature:
            sendSim(device::SimSetPose{device::CalibrationPose::ZUp});
            sendSim(device::SimStartWarmup{settings_.sim_ambient_degc, settings_.sim_operating_degc,
                                           settings_.sim_time_constant_s});
            break;
        case CaptureKind::None:
            break;
    }
}

void CalibrationWizard::startJob(const Job& job) {
    pump();
    if (!unit_ && link_)
        unit_ = link_->deviceInfo();  // the module this session calibrates
    running_ = job;
    placeForJob(job);
    // Samples already received were taken before the module moved: skip them.
    if (link_)
        next_sample_ = link_->sampleCount();
    switch (job.kind) {
        case CaptureKind::Temperature:
            capture_.startTemperature(warmup_minutes_->value() * 60.0);
            break;
        case CaptureKind::Pose:
            capture_.startPose(static_cast<core::AxisPose>(job.target));
            break;
        case CaptureKind::Rest:
            capture_.startRest();
            break;
        case CaptureKind::Rate:
            capture_.startRate(job.target);
            break;
        case CaptureKind::Verify:
            if (solution_)
                capture_.startVerify(static_cast<core::AxisPose>(job.target),
                                     solution_->calibration);
            break;
        case CaptureKind::None:
            break;
    }
    seen_finished_ = capture_.finishedCount();
    updateButtons();
}

QString CalibrationWizard::keptNote() const {
    const bool earlier = running_.kind == CaptureKind::Pose && running_.target >= 0 &&
                         capture_.poses()[static_cast<std::size_t>(running_.target)].valid;
    const bool earlier_rate = running_.kind == CaptureKind::Rate && running_.target >= 0 &&
                              running_.target < static_cast<int>(capture_.rates().size()) &&
                              capture_.rates()[static_cast<std::size_t>(running_.target)].valid;
    if (earlier)
        return tr(" The earlier %1 capture is kept.")
            .arg(QString::fromUtf8(kPoseNames[running_.target]));
    if (earlier_rate)
        return tr(" The earlier capture of step %1 is kept.").arg(running_.target + 1);
    if (running_.kind == CaptureKind::Rest && capture_.rest().valid)
        return tr(" The earlier rest capture is kept.");
    return {};
}

bool CalibrationWizard::busy() const {
    const CaptureState s = capture_.state();
    return !queue_.empty() || s == CaptureState::Settling || s == CaptureState::Capturing ||
           s == CaptureState::Paused;
}

int CalibrationWizard::stepOf(device::CaptureKind kind) {
    switch (kind) {
        case CaptureKind::Temperature:
            return kTemperature;
        case CaptureKind::Pose:
            return kPoses;
        case CaptureKind::Verify:
            return kVerify;
        default:
            return kRateTable;
    }
}

QHBoxLayout* CalibrationWizard::progressRow(int step, QWidget* page) {
    auto* row = new QHBoxLayout;
    row->addWidget(progress_[step], 1);
    auto* b = new QPushButton(tr("Cancel"), page);
    b->setObjectName(QStringLiteral("cancelCapture%1").arg(step));
    b->setToolTip(
        tr("Stop this capture and the ones queued after it; what was captured before "
           "stays"));
    b->setEnabled(false);
    connect(b, &QPushButton::clicked, this, &CalibrationWizard::cancelRun);
    cancel_buttons_[step] = b;
    row->addWidget(b);
    return row;
}

bool CalibrationWizard::unitMismatch() const {
    return unit_ && link_ && link_->deviceInfo() &&
           link_->deviceInfo()->serial_number != unit_->serial_number;
}

void CalibrationWizard::checkUnit() {
    // The captures count their windows at the module's rate (a 3 s pose is 3 s at 200 Hz).
    if (link_ && link_->deviceInfo())
        capture_.setSampleRate(link_->deviceInfo()->sample_rate_hz);
    // Poses of one unit and rates of another make a calibration of neither, and storing one
    // unit's result in another would be worse.
    if (!unit_ && link_ && link_->deviceInfo() && (busy() || capture_.finishedCount() > 0))
        unit_ = link_->deviceInfo();  // captures began before the module said who it is
    const bool mismatch = unitMismatch();
    if (mismatch) {
        cancelRun();
        const auto hex = device::serialNumberText;
        const QString text =
            tr("<b>Another module is connected.</b> The captures so far are from module %1; "
               "this is %2. Reconnect %1 to go on, or start over to calibrate this one.")
                .arg(hex(unit_->serial_number), hex(link_->deviceInfo()->serial_number));
        if (!unit_banner_->isVisible() || unit_label_->text() != text)
            emit activity(QTextDocumentFragment::fromHtml(text).toPlainText());
        unit_label_->setText(text);
    }
    unit_banner_->setVisible(mismatch);
    updateButtons();
}

void CalibrationWizard::startOver() {
    cancelRun();
    const std::vector<device::RatePlateau> table = capture_.rateSteps();  // the operator's
    capture_ = device::CalibrationCapture(settings_.capture);
    capture_.setRateSteps(table);
    seen_finished_ = capture_.finishedCount();  // the new capture counts from 0
    running_ = {};
    plotted_blocks_ = 0;
    for (int g = 0; g < temperature_plot_->graphCount(); ++g)
        temperature_plot_->graph(g)->data()->clear();
    temperature_plot_->replot();
    temperature_warning_->hide();
    solution_.reset();
    unit_.reset();
    verdict_label_->clear();
    results_view_->clear();
    save_summary_->clear();
    saved_ = {};
    progress_[kSave]->hide();
    showSaveRecord();
    for (int i = 0; i < kStepCount; ++i)
        setStatus(i, QString());
    emit activity(tr("Calibration session started over: every capture discarded"));
    checkUnit();
    refresh();
}

void CalibrationWizard::updateButtons() {
    const bool running = busy() || unitMismatch() || storing_;
    for (QPushButton* b : start_buttons_)
        b->setEnabled(!running);
    // On the virtual module it captures the poses not yet captured: with all six done it has
    // nothing to do (a pose is redone with its own button). On a real module it captures the
    // pose the module is in, which may be a redo.
    if (capture_all_ && virtual_) {
        bool missing = false;
        for (const auto& p : capture_.poses())
            missing = missing || !p.valid;
        capture_all_->setEnabled(!running && missing);
    }
    for (QPushButton* b : rate_edit_buttons_)
        b->setEnabled(!running);
    const int step = running ? stepOf(running_.kind) : -1;
    if (stop_temperature_)
        stop_temperature_->setEnabled(step == kTemperature);
    for (int i = 0; i < kStepCount; ++i)
        if (cancel_buttons_[i])
            cancel_buttons_[i]->setEnabled(step == i);
}

void CalibrationWizard::cancelRun() {
    if (!busy())
        return;
    queue_.clear();
    capture_.cancel();  // a warm-up ends as Stop and accept does; jobEnded reports it
    if (running_.kind != CaptureKind::Temperature) {
        if (virtual_ && (running_.kind == CaptureKind::Rate || running_.kind == CaptureKind::Rest))
            sendSim(device::SimSetPose{device::CalibrationPose::ZUp});  // the table stops
        setStatus(stepOf(running_.kind), tr("Cancelled.") + keptNote());
        emit activity(statusText(stepOf(running_.kind)));
    }
    updateButtons();
}

void CalibrationWizard::startTemperature() {
    queue_.clear();
    capture_.clearTemperature();
    plotted_blocks_ = 0;
    for (int g = 0; g < 6; ++g)
        temperature_plot_->graph(g)->data()->clear();
    temperature_warning_->hide();
    startJob({CaptureKind::Temperature, -1});
}

void CalibrationWizard::stopTemperature() {
    if (capture_.kind() == CaptureKind::Temperature)
        capture_.cancel();
}

void CalibrationWizard::skipTemperature() {
    if (capture_.kind() == CaptureKind::Temperature && busy()) {
        capture_.cancel();
        // Ended by the skip: not reported as a warm-up that was captured.
        seen_finished_ = capture_.finishedCount();
        running_ = {};
        updateButtons();
    }
    capture_.setTemperatureSkipped(true);
    temperature_warning_->setText(
        tr("⚠ Temperature step skipped: only a constant bias will be calibrated, valid near "
           "the temperature of the other captures."));
    temperature_warning_->show();
    setStatus(kTemperature, tr("Skipped."));
}

void CalibrationWizard::capturePose(int pose) {
    // A redo replaces the pose only when it completes: a refused or cancelled one keeps the
    // earlier capture, as the rate steps do.
    queue_.clear();
    startJob({CaptureKind::Pose, pose});
}

void CalibrationWizard::captureAllPoses() {
    queue_.clear();
    if (virtual_) {
        for (int i = 0; i < 6; ++i)
            if (!capture_.poses()[static_cast<std::size_t>(i)].valid)
                queue_.push_back({CaptureKind::Pose, i});
    } else {
        const core::PoseEstimate est = capture_.livePose();
        if (est.valid)
            queue_.push_back({CaptureKind::Pose, static_cast<int>(est.pose)});
    }
    if (!queue_.empty()) {
        const Job j = queue_.front();
        queue_.pop_front();
        startJob(j);
    }
}

void CalibrationWizard::captureRest() {
    queue_.clear();
    startJob({CaptureKind::Rest, -1});
}

void CalibrationWizard::captureRate(int step) {
    if (!readRateTable())
        return;
    if (step < 0 || step >= static_cast<int>(capture_.rateSteps().size())) {
        setStatus(kRateTable, tr("No rate step to capture: add one to the table."), true);
        return;
    }
    queue_.clear();
    startJob({CaptureKind::Rate, step});
}

void CalibrationWizard::runRateTable() {
    if (!readRateTable())
        return;
    queue_.clear();
    for (int i = 0; i < static_cast<int>(capture_.rateSteps().size()); ++i)
        queue_.push_back({CaptureKind::Rate, i});
    startJob({CaptureKind::Rest, -1});
}

void CalibrationWizard::verifyPose(int pose) {
    if (!solution_)
        computeResults();
    queue_.clear();
    startJob({CaptureKind::Verify, pose});
}

void CalibrationWizard::verifyAllPoses() {
    if (!solution_)
        computeResults();
    queue_.clear();
    if (virtual_) {
        for (int i = 1; i < 6; ++i)
            queue_.push_back({CaptureKind::Verify, i});
        startJob({CaptureKind::Verify, 0});
    } else {
        const core::PoseEstimate est = capture_.livePose();
        startJob({CaptureKind::Verify, est.valid ? static_cast<int>(est.pose) : 4});
    }
}

void CalibrationWizard::jobEnded() {
    const CaptureState s = capture_.state();
    const int step = stepOf(running_.kind);
    const QString what = running_.kind == CaptureKind::Pose || running_.kind == CaptureKind::Verify
                             ? QString::fromUtf8(kPoseNames[running_.target])
                         : running_.kind == CaptureKind::Rate
                             ? tr("Rate step %1").arg(running_.target + 1)
                         : running_.kind == CaptureKind::Rest ? tr("Bias at rest")
                         : running_.kind == CaptureKind::Temperature
                             ? tr("Warm-up")
                             : QString::fromLatin1(device::toString(running_.kind));
    if (s == CaptureState::Refused) {
        queue_.clear();
        setStatus(step,
                  tr("%1 refused: %2.").arg(what, QString::fromStdString(capture_.message())) +
                      keptNote(),
                  true);
        if (running_.kind == CaptureKind::Pose)
            pictures_[running_.target]->setStatus(PosePicture::Status::Refused);
    } else {
        // "done" says nothing the word "captured" does not; anything more is kept.
        const QString note = QString::fromStdString(capture_.message());
        setStatus(step, note == QLatin1String("done") ? tr("%1 captured.").arg(what)
                                                      : tr("%1 captured (%2).").arg(what, note));
        if (running_.kind == CaptureKind::Verify)
            showVerifyStatus(what);
        if (running_.kind == CaptureKind::Temperature && !capture_.temperatureSpanEnough()) {
            temperature_warning_->setText(
                tr("⚠ The temperature spanned only %1 °C (needs %2 °C): only a constant bias "
                   "will be calibrated.")
                    .arg(capture_.temperatureSpan_degc(), 0, 'f', 1)
                    .arg(settings_.capture.min_temperature_span_degc, 0, 'f', 0));
            temperature_warning_->show();
        }
    }
    emit activity(statusText(step));
    if (!queue_.empty() && s == CaptureState::Done) {
        const Job j = queue_.front();
        queue_.pop_front();
        startJob(j);
    } else if (running_.kind == CaptureKind::Rate || running_.kind == CaptureKind::Rest) {
        if (virtual_)
            sendSim(device::SimSetPose{device::CalibrationPose::ZUp});  // table stops
    }
    updateButtons();
}

void CalibrationWizard::showVerifyStatus(const QString& pose) {
    const auto& readings = capture_.verification();
    const auto& v = readings[static_cast<std::size_t>(running_.target)];
    const auto& s = settings_.capture;
    const device::VerificationSummary sum = device::summarizeVerification(readings);
    const QString limits =
        tr("within %1 mg and %2 °/s").arg(s.warn_verify_accel_mg).arg(s.warn_verify_gyro_dps);
    QString text;
    if (v.verdict == device::Verdict::Pass)
        text = tr("%1 verified: %2 mg, %3 °/s.")
                   .arg(pose)
                   .arg(v.accel_error_mg, 0, 'f', 2)
                   .arg(v.gyro_norm_radps * core::kRadToDeg, 0, 'f', 3);
    else if (const core::Calibration* c = solution_ ? &solution_->calibration : nullptr;
             c && std::isfinite(v.temperature_degc) &&
             (v.temperature_degc < c->temperature_min_degc ||
              v.temperature_degc > c->temperature_max_degc))
        // Outside its range the calibration holds the bias at the edge: that, not the pose,
        // is the likely cause.
        text = tr("%1: %2 mg off 1 g, %3 °/s at rest (%4), at %5 °C: outside the %6 to %7 °C "
                  "the calibration was made over. Verify within that range, or repeat the "
                  "temperature step over the range the module works in.")
                   .arg(pose)
                   .arg(v.accel_error_mg, 0, 'f', 1)
                   .arg(v.gyro_norm_radps * core::kRadToDeg, 0, 'f', 2)
                   .arg(verifyOverText(v, s))
                   .arg(v.temperature_degc, 0, 'f', 1)
                   .arg(c->temperature_min_degc, 0, 'f', 1)
                   .arg(c->temperature_max_degc, 0, 'f', 1);
    else
        text = tr("%1: %2 mg off 1 g, %3 °/s at rest (%4). Hold the module still in the pose "
                  "and verify it again; if it stays over, repeat the calibration.")
                   .arg(pose)
                   .arg(v.accel_error_mg, 0, 'f', 1)
                   .arg(v.gyro_norm_radps * core::kRadToDeg, 0, 'f', 2)
                   .arg(verifyOverText(v, s));
    if (sum.verified == core::kAxisPoseCount && queue_.empty())
        text += QLatin1Char(' ') + (sum.verdict == device::Verdict::Pass
                                        ? tr("All 6 poses %1: the calibration holds.").arg(limits)
                                        : tr("%1 of 6 poses %2.")
                                              .arg(core::kAxisPoseCount - sum.warned - sum.failed)
                                              .arg(limits));
    setStatus(kVerify, text, v.verdict == device::Verdict::Fail);
}

void CalibrationWizard::pump() {
    if (!link_)
        return;
    const auto& samples = link_->samples();
    const std::size_t first = link_->firstSampleIndex();
    const std::size_t end = link_->sampleCount();
    if (next_sample_ > end)
        next_sample_ = end;
    if (next_sample_ < first)  // older samples already left memory: the capture sees a gap
        next_sample_ = first;
    for (; next_sample_ < end; ++next_sample_) {
        capture_.addSample(samples[next_sample_ - first]);
        if (capture_.finishedCount() != seen_finished_) {
            seen_finished_ = capture_.finishedCount();
            ++next_sample_;
            jobEnded();
            // A new job skips what came before it; stop draining this batch.
            return;
        }
    }
}

// ---------------------------------------------------------------- display

void CalibrationWizard::showIdleProgress() {
    // Between captures a bar shows how much of its page is done, not the last window's
    // fraction (which froze at whatever the final refresh saw).
    auto show = [](QProgressBar* bar, int done, int total, const QString& what) {
        if (!bar || total <= 0)
            return;
        bar->setFormat(tr("%1 of %2 %3").arg(done).arg(total).arg(what));
        bar->setValue(done * 100 / total);
    };
    int poses = 0;
    for (const auto& p : capture_.poses())
        poses += p.valid ? 1 : 0;
    show(progress_[kPoses], poses, core::kAxisPoseCount, tr("poses captured"));
    int verified = 0;
    for (const auto& v : capture_.verification())
        verified += v.valid ? 1 : 0;
    show(progress_[kVerify], verified, core::kAxisPoseCount, tr("poses verified"));
    int rates = capture_.rest().valid ? 1 : 0;
    for (const auto& r : capture_.rates())
        rates += r.valid ? 1 : 0;
    show(progress_[kRateTable], rates, static_cast<int>(capture_.rates().size()) + 1,
         tr("rest and rates captured"));
    if (progress_[kTemperature]) {
        const bool have = !capture_.temperatureBlocks().empty();
        progress_[kTemperature]->setValue(have ? 100 : 0);
        progress_[kTemperature]->setFormat(
            capture_.temperatureSkipped() ? tr("skipped")
            : have                        ? tr("%1 blocks · span %2 °C")
                         .arg(capture_.temperatureBlocks().size())
                         .arg(capture_.temperatureSpan_degc(), 0, 'f', 1)
                   : tr("not captured"));
    }
}

void CalibrationWizard::refresh() {
    const int step = currentStep();
    const CaptureState st = capture_.state();
    const bool active =
        st == CaptureState::Settling || st == CaptureState::Capturing || st == CaptureState::Paused;
    if (active) {
        const int pstep = stepOf(running_.kind);
        if (progress_[pstep]) {
            progress_[pstep]->setFormat(QStringLiteral("%p %"));
            progress_[pstep]->setValue(static_cast<int>(capture_.progress() * 100.0));
        }
        const QString msg = QString::fromStdString(capture_.message());
        status_[pstep]->setText(msg);  // a pause says so itself, in the colour below
        status_[pstep]->setStyleSheet(st == CaptureState::Paused
                                          ? QStringLiteral("QLabel { color: #9a6700; }")
                                          : QStringLiteral("QLabel { color: #1f2a36; }"));
    }
    if (!active)
        showIdleProgress();
    updateButtons();
    // The table is the run's plan: not edited while a capture or a queued run uses it.
    const bool editable = !busy();
    rate_table_->setEditTriggers(editable ? rate_edit_triggers_
                                          : QAbstractItemView::NoEditTriggers);
    for (int r = 0; r < rate_table_->rowCount(); ++r)
        if (QWidget* axis = rate_table_->cellWidget(r, 0))
            axis->setEnabled(editable);
    const auto& diag = capture_.stillness();
    const core::PoseEstimate est = capture_.livePose();
    if (step == kTemperature) {
        temperature_live_->setText(tr("%1 °C · span %2 °C")
                                       .arg(capture_.liveTemperature_degc(), 5, 'f', 2)
                                       .arg(capture_.temperatureSpan_degc(), 4, 'f', 1));
        updateTemperaturePlot();
    } else if (step == kPoses) {
        for (int i = 0; i < 6; ++i) {
            pictures_[i]->setDetected(est.in_pose && static_cast<int>(est.pose) == i);
            const auto& p = capture_.poses()[static_cast<std::size_t>(i)];
            if (active && running_.kind == CaptureKind::Pose && running_.target == i)
                pictures_[i]->setStatus(PosePicture::Status::Capturing);
            else if (p.valid)
                pictures_[i]->setStatus(PosePicture::Status::Captured);
            else if (pictures_[i]->status() != PosePicture::Status::Refused)
                pictures_[i]->setStatus(PosePicture::Status::Empty);
            pose_labels_[i]->setText(
                p.valid ? tr("raw |a| %1 g · %2 °C")
                              .arg(p.accel_mps2.norm() / core::kStandardGravity_mps2, 0, 'f', 4)
                              .arg(p.temperature_degc, 0, 'f', 1)
                        : tr("not captured"));
        }
        detected_label_->setText(
            est.valid ? tr("%1 · tilt %2° · raw |a| %3 g")
                            .arg(QString::fromUtf8(kPoseNames[static_cast<int>(est.pose)]))
                            .arg(est.angle_deg, 4, 'f', 1)
                            .arg(est.magnitude_mps2 / core::kStandardGravity_mps2, 6, 'f', 4)
                      : tr("No reading"));
        meter_->setLevels(
            diag.stillness, diag.hold_progress, diag.still,
            tr("accel spread %1 mg · gyro %2 °/s")
                .arg(1000.0 * diag.accel_spread_mps2 / core::kStandardGravity_mps2, 0, 'f', 1)
                .arg(diag.gyro_level_radps * core::kRadToDeg, 0, 'f', 2));
    } else if (step == kRateTable) {
        // A window under way says how far it is, and that it waits when the link is down.
        const QString running_text =
            st == CaptureState::Paused ? tr("paused at %1 %: the link is down")
                                             .arg(static_cast<int>(capture_.progress() * 100))
            : st == CaptureState::Settling
                ? tr("waiting for the module to be still")
                : tr("capturing %1 %").arg(static_cast<int>(capture_.progress() * 100));
        const auto& rest = capture_.rest();
        const bool rest_running = active && running_.kind == CaptureKind::Rest;
        rest_label_->setText(rest_running ? running_text
                             : rest.valid
                                 ? tr("bias %1 °/s at %2 °C")
                                       .arg(device::vectorText(rest.gyro_radps, core::kRadToDeg, 3))
                                       .arg(rest.temperature_degc, 0, 'f', 1)
                                 : tr("not captured"));
        const auto& rates = capture_.rates();
        for (int r = 0; r < rate_table_->rowCount() && r < static_cast<int>(rates.size()); ++r) {
            const auto& m = rates[static_cast<std::size_t>(r)];
            const bool running =
                active && running_.kind == CaptureKind::Rate && running_.target == r;
            rate_table_->item(r, 3)->setText(
                m.valid ? device::vectorText(m.gyro_radps, core::kRadToDeg, 2)
                        : QStringLiteral("—"));
            rate_table_->item(r, 4)->setText(running   ? running_text
                                             : m.valid ? tr("captured")
                                                       : tr("—"));
        }
    } else if (step == kVerify) {
        if (solution_) {
            const core::Calibration& c = solution_->calibration;
            const double t = capture_.liveTemperature_degc();
            const double a = c.applyAccel(capture_.liveAccel_mps2(), t).norm();
            const double w = c.applyGyro(capture_.liveGyro_radps(), t).norm();
            verify_live_->setText(
                tr("|a| %1 g (%2 mg) · |ω| %3 °/s")
                    .arg(a / core::kStandardGravity_mps2, 0, 'f', 4)
                    .arg(QString::asprintf("%+.1f", (a - core::kStandardGravity_mps2) * kMg))
                    .arg(w * core::kRadToDeg, 0, 'f', 3));
        }
        for (int i = 0; i < 6; ++i) {
            const auto& v = capture_.verification()[static_cast<std::size_t>(i)];
            if (!v.valid) {
                for (int c = 1; c < 5; ++c)
                    verify_table_->item(i, c)->setText(QStringLiteral("—"));
                verify_table_->item(i, 4)->setForeground(palette().text());
                continue;
            }
            verify_table_->item(i, 1)->setText(
                QString::number(v.accel_norm_mps2 / core::kStandardGravity_mps2, 'f', 5));
            verify_table_->item(i, 2)->setText(QString::number(v.accel_error_mg, 'f', 2));
            verify_table_->item(i, 3)->setText(
                QString::number(v.gyro_norm_radps * core::kRadToDeg, 'f', 3));
            verify_table_->item(i, 4)->setText(verifyCheckText(v, settings_.capture));
            verify_table_->item(i, 4)->setForeground(verdictColour(v.verdict));
        }
    }
}

void CalibrationWizard::updateTemperaturePlot() {
    const auto& blocks = capture_.temperatureBlocks();
    if (blocks.size() == plotted_blocks_)
        return;
    QVector<double> t, y[3];
    for (std::size_t i = plotted_blocks_; i < blocks.size(); ++i) {
        t.push_back(blocks[i].temperature_degc);
        for (int a = 0; a < 3; ++a)
            y[a].push_back(blocks[i].gyro_radps[a] * core::kRadToDeg);
    }
    for (int a = 0; a < 3; ++a)
        temperature_plot_->graph(a)->addData(t, y[a], false);
    plotted_blocks_ = blocks.size();
    // The fitted curves once enough span is there (the same fit the results use).
    if (capture_.temperatureSpanEnough()) {
        std::vector<core::TemperatureSample> samples;
        for (const auto& b : blocks)
            samples.push_back({b.temperature_degc, b.gyro_radps});
        const core::TemperatureFitResult fit = core::TemperatureFit().fit(samples);
        if (fit.ok()) {
            QVector<double> ft, fy[3];
            for (int k = 0; k <= 40; ++k) {
                const double tt = fit.min_degc + (fit.max_degc - fit.min_degc) * k / 40.0;
                ft.push_back(tt);
                const core::Vec3 b = fit.bias.at(tt - fit.reference_degc);
                for (int a = 0; a < 3; ++a)
                    fy[a].push_back(b[a] * core::kRadToDeg);
            }
            for (int a = 0; a < 3; ++a)
                temperature_plot_->graph(3 + a)->setData(ft, fy[a], true);
        }
    }
    temperature_plot_->rescaleAxes();
    temperature_plot_->xAxis->scaleRange(1.1);
    temperature_plot_->yAxis->scaleRange(1.2);
    temperature_plot_->replot(QCustomPlot::rpQueuedReplot);
}

void CalibrationWizard::fillRateTable() {
    const auto& steps = capture_.rateSteps();
    rate_table_->setRowCount(static_cast<int>(steps.size()));
    for (int r = 0; r < static_cast<int>(steps.size()); ++r) {
        const auto& s = steps[static_cast<std::size_t>(r)];
        auto* axis = new QComboBox(rate_table_);
        for (const char* n : kAxisNames)
            axis->addItem(QString::fromLatin1(n));
        axis->setCurrentIndex(static_cast<int>(s.axis));
        rate_table_->setCellWidget(r, 0, axis);
        auto set = [this, r](int c, const QString& text, bool editable) {
            auto* item = new QTableWidgetItem(text);
            item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            item->setFont(monospace());
            if (!editable)
                item->setFlags(item->flags() & ~Qt::ItemIsEditable);
            rate_table_->setItem(r, c, item);
        };
        set(1, QString::number(s.rate_dps, 'f', 1), true);
        set(2, QString::number(s.duration_s, 'f', 1), true);
        set(3, QStringLiteral("—"), false);
        set(4, QStringLiteral("—"), false);
    }
}

bool CalibrationWizard::readRateTable() {
    std::vector<device::RatePlateau> steps;
    for (int r = 0; r < rate_table_->rowCount(); ++r) {
        device::RatePlateau s;
        if (auto* axis = qobject_cast<QComboBox*>(rate_table_->cellWidget(r, 0)))
            s.axis = static_cast<core::AxisPose>(axis->currentIndex());
        bool ok1 = false, ok2 = false;
        const QTableWidgetItem* rate = rate_table_->item(r, 1);
        const QTableWidgetItem* duration = rate_table_->item(r, 2);
        s.rate_dps = rate ? rate->text().toDouble(&ok1) : 0.0;
        s.duration_s = duration ? duration->text().toDouble(&ok2) : 0.0;
        // Refused, not skipped: the plan's steps and the table's rows go one for one, and a
        // row left out would shift every later capture onto its neighbour's rate.
        if (!ok1 || !ok2 || !std::isfinite(s.rate_dps) || !(s.duration_s > 0.0)) {
            setStatus(kRateTable,
                      tr("Rate step %1 is not a plan: its rate must be a number (°/s, with a "
                         "point for decimals) and its duration a number of seconds above 0.")
                          .arg(r + 1),
                      true);
            return false;
        }
        steps.push_back(s);
    }
    capture_.setRateSteps(steps);  // keeps what was captured of the plateaus still planned
    return true;
}

void CalibrationWizard::computeResults() {
    solution_ = capture_.solve(previous_.calibration);
    computed_utc_ = QDateTime::currentDateTimeUtc();
    computed_utc_.setTime(QTime(computed_utc_.time().hour(), computed_utc_.time().minute(),
                                computed_utc_.time().second()));
    saved_ = {};  // a new result: nothing done with it yet
    progress_[kSave]->hide();
    // Readings of the calibration before say nothing of this one, nor may its report. (Compute
    // is disabled while a capture runs, so no verification is under way.)
    capture_.clearVerification();
    setStatus(kVerify, QString());
    setStatus(kSave, QString());
    showSaveRecord();
    updateResults();
}

void CalibrationWizard::showSaveRecord() {
    const auto line = [](bool done, const QString& text) {
        return (done ? QStringLiteral("✓ ") : QStringLiteral("· ")) + text;
    };
    QStringList lines;
    lines << line(saved_.applied, saved_.applied ? tr("In use in beltnav") : tr("Not in use yet"));
    lines << line(!saved_.stored.isEmpty(),
                  saved_.stored.isEmpty() ? tr("Not stored on the device") : saved_.stored);
    lines << line(!saved_.exported.isEmpty(), saved_.exported.isEmpty()
                                                  ? tr("Not exported to a file")
                                                  : tr("Exported to %1").arg(saved_.exported));
    if (!saved_.report.isEmpty())
        lines << line(true, tr("Report saved to %1").arg(saved_.report));
    saved_label_->setText(lines.join(QLatin1Char('\n')));
}

void CalibrationWizard::updateResults() {
    if (!solution_)
        return;
    const device::CalibrationSolution& s = *solution_;
    const core::Calibration& c = s.calibration;
    const QString verdict = QString::fromLatin1(device::toString(s.verdict)).toUpper();
    const QString colour = verdictColour(s.verdict).name();
    verdict_label_->setText(
        QStringLiteral("<b style='color:%1; font-size:13pt'>%2</b> — %3")
            .arg(colour, verdict, QString::fromStdString(s.verdict_reason).toHtmlEscaped()));
    QString h = QStringLiteral(
        "<style>td{padding:1px 8px} h3{margin-top:10px} table.m td{font-family:monospace}"
        "</style>");
    h += QStringLiteral(
             "<table><tr><td valign='top'><h3>Accelerometer A⁻¹</h3>%1"
             "<p>b = <tt>%2</tt> mg<br>k1 = <tt>%3</tt> mg/°C<br>k2 = <tt>%4</tt> "
             "mg/°C²</p></td>")
             .arg(device::matrixHtml(c.accel_inv_a), device::vectorText(c.accel_bias_mps2, kMg, 2),
                  device::vectorText(c.accel_temperature.k1, kMg, 3),
                  device::vectorText(c.accel_temperature.k2, kMg, 4));
    h += QStringLiteral(
             "<td valign='top'><h3>Gyroscope A⁻¹</h3>%1<p>k0 = <tt>%2</tt> °/s<br>"
             "k1 = <tt>%3</tt> °/s/°C<br>k2 = <tt>%4</tt> °/s/°C²</p></td></tr></table>")
             .arg(device::matrixHtml(c.gyro_inv_a),
                  device::vectorText(c.gyro_temperature.k0, core::kRadToDeg, 3),
                  device::vectorText(c.gyro_temperature.k1, core::kRadToDeg, 4),
                  device::vectorText(c.gyro_temperature.k2, core::kRadToDeg, 5));
    h += QStringLiteral("<p>Temperature model: %1, %2 – %3 °C, reference %4 °C</p>")
             .arg(s.temperature_calibrated ? tr("2nd order") : tr("bias only"))
             .arg(c.temperature_min_degc, 0, 'f', 1)
             .arg(c.temperature_max_degc, 0, 'f', 1)
             .arg(c.temperature_ref_degc, 0, 'f', 1);
    h += QStringLiteral(
        "<h3>Residuals</h3><table><tr><td><b>Pose</b></td><td><b>mg</b></td>"
        "<td><b>left out: others RMS (mg)</b></td><td><b>left out: miss "
        "(mg)</b></td></tr>");
    for (std::size_t i = 0; i < s.six_pose.residual_mg.size(); ++i) {
        const double loo_rms = i < s.six_pose.loo_rms_residual_mg.size()
                                   ? s.six_pose.loo_rms_residual_mg[i]
                                   : core::kNaN;
        const double loo_miss = i < s.six_pose.loo_predicted_residual_mg.size()
                                    ? s.six_pose.loo_predicted_residual_mg[i]
                                    : core::kNaN;
        h += QStringLiteral(
                 "<tr><td>%1</td><td align='right'><tt>%2</tt></td><td "
                 "align='right'><tt>%3</tt></td><td align='right'><tt>%4</tt></td></tr>")
                 .arg(i < 6 ? QString::fromUtf8(kPoseNames[i]) : QString::number(i))
                 .arg(s.six_pose.residual_mg[i], 0, 'f', 2)
                 .arg(loo_rms, 0, 'f', 2)
                 .arg(loo_miss, 0, 'f', 2);
    }
    h += QStringLiteral("</table><p>Condition number %1 · RMS %2 mg · leave-one-out: %3</p>")
             .arg(s.six_pose.condition_number, 0, 'f', 2)
             .arg(s.six_pose.rms_residual_mg, 0, 'f', 2)
             .arg(QString::fromStdString(s.leave_one_out).toHtmlEscaped());
    h += QStringLiteral("<table><tr><td><b>Rate step</b></td><td><b>°/s</b></td></tr>");
    // Numbered as the table's steps: a step not captured is not in the fit.
    for (std::size_t i = 0; i < s.rate_table.residual_dps.size(); ++i)
        h += QStringLiteral("<tr><td>%1</td><td align='right'><tt>%2</tt></td></tr>")
                 .arg(i < s.rate_steps.size() ? s.rate_steps[i] + 1 : int(i) + 1)
                 .arg(s.rate_table.residual_dps[i], 0, 'f', 3);
    h += QStringLiteral("</table><p>Condition number %1 · RMS %2 °/s</p>")
             .arg(s.rate_table.condition_number, 0, 'f', 2)
             .arg(s.rate_table.rms_residual_dps, 0, 'f', 3);
    h += QStringLiteral(
             "<h3>Difference from the calibration before</h3><p>accelerometer A⁻¹ "
             "%1 % · b %2 mg · gyroscope A⁻¹ %3 % · gyro bias %4 °/s</p>")
             .arg(s.accel_inv_a_change_rel * 100.0, 0, 'f', 3)
             .arg(s.accel_bias_change_mg, 0, 'f', 2)
             .arg(s.gyro_inv_a_change_rel * 100.0, 0, 'f', 3)
             .arg(s.gyro_bias_change_dps, 0, 'f', 3);
    results_view_->setHtml(h);
    const device::CalibrationFile f = resultFile();
    save_summary_->setText(tr("Device %1 · firmware %2 · %3 · verdict %4")
                               .arg(device::serialNumberText(f.device_serial))
                               .arg(f.firmware.isEmpty() ? tr("unknown") : f.firmware)
                               .arg(f.created_utc.toString(Qt::ISODate), verdict));
}

device::CalibrationFile CalibrationWizard::resultFile() const {
    device::CalibrationFile f;
    if (!solution_)
        return f;
    const device::CalibrationSolution& s = *solution_;
    f.calibration = s.calibration;
    // The module the captures came from, whatever is connected now.
    if (const auto unit = unit_ ? unit_ : (link_ ? link_->deviceInfo() : std::nullopt)) {
        const device::DeviceInfo info = *unit;
        f.device_serial = info.serial_number;
        f.firmware = QStringLiteral("%1.%2.%3")
                         .arg(info.firmware_major)
                         .arg(info.firmware_minor)
                         .arg(info.firmware_patch);
    }
    f.created_utc = computed_utc_;  // when the calibration was computed, not each use of it
    f.operator_name = operator_edit_->text();
    f.quality = device::qualityOf(s);
    return f;
}

bool CalibrationWizard::exportTo(const QString& path, QString* error) {
    if (!solution_) {
        if (error)
            *error = tr("compute the results first");
        return false;
    }
    const bool ok = device::writeCalibrationFile(path, resultFile(), error);
    if (ok) {
        saved_.exported = QFileInfo(path).fileName();
        showSaveRecord();
    }
    setStatus(kSave,
              ok ? tr("Exported to %1.").arg(QFileInfo(path).fileName())
                 : tr("Export failed: %1").arg(error ? *error : QString()),
              !ok);
    return ok;
}

bool CalibrationWizard::saveReport(const QString& path, QString* error) {
    if (!solution_) {
        if (error)
            *error = tr("compute the results first");
        return false;
    }
    std::vector<device::ReportFigure> figures;
    {
        updateTemperaturePlot();  // drawn only while its page shows: bring it up to date
        QBuffer buffer;
        buffer.open(QIODevice::WriteOnly);
        temperature_plot_->toPixmap(800, 400).save(&buffer, "PNG");
        figures.push_back({tr("Gyro bias against die temperature"), buffer.data()});
    }
    const bool pdf = path.endsWith(QLatin1String(".pdf"), Qt::CaseInsensitive);
    const QString html = device::calibrationReportHtml(resultFile(), *solution_, figures, !pdf,
                                                       &capture_.verification());
    bool ok = true;
    if (pdf) {
        QTextDocument doc;
        for (std::size_t i = 0; i < figures.size(); ++i) {
            QImage image;
            image.loadFromData(figures[i].png, "PNG");
            doc.addResource(QTextDocument::ImageResource, QUrl(QStringLiteral("figure%1").arg(i)),
                            QVariant::fromValue(image));
        }
        doc.setHtml(html);
        ok = savePdf(doc, path, error);
    } else {
        // As the calibration file: whole or not at all, with the reason when not.
        ok = device::saveFile(path, html.toUtf8(), error);
    }
    if (ok) {
        saved_.report = QFileInfo(path).fileName();
        showSaveRecord();
    }
    setStatus(kSave,
              ok ? tr("Report saved to %1.").arg(QFileInfo(path).fileName()) : tr("Report failed."),
              !ok);
    return ok;
}

void CalibrationWizard::storeOnDevice() {
    if (!solution_ || !link_) {
        setStatus(kSave, tr("Compute the results first."), true);
        return;
    }
    // As Use: the module would apply a failed calibration at its next start.
    if (solution_->verdict == device::Verdict::Fail) {
        setStatus(kSave, tr("A failed calibration is not stored on the device."), true);
        return;
    }
    if (storing_)
        return;
    const QByteArray blob = device::deviceBlob(resultFile());
    disconnect(link_, &device::DeviceLink::calibrationProgress, this, nullptr);
    disconnect(link_, &device::DeviceLink::calibrationStored, this, nullptr);
    progress_[kSave]->setValue(0);
    progress_[kSave]->show();
    connect(link_, &device::DeviceLink::calibrationProgress, this, [this](int sent, int total) {
        progress_[kSave]->setValue(total > 0 ? sent * 100 / total : 0);
    });
    connect(link_, &device::DeviceLink::calibrationStored, this,
            [this, bytes = blob.size()](bool ok, const QString& message) {
                storing_ = false;
                updateButtons();
                if (ok) {
                    saved_.stored = tr("Stored on the device (%1 bytes)").arg(bytes);
                    showSaveRecord();
                }
                setStatus(kSave,
                          ok ? tr("Stored on the device.")
                             : tr("Storing on the device failed: %1").arg(message),
                          !ok);
                if (ok)
                    link_->getInfo();  // the device panel then shows what the module holds
                link_->startStreaming();
            });
    // The firmware writes its flash only while it is not streaming (it nacks Busy otherwise):
    // stop, store, and stream again once the last chunk is acknowledged. The link queues the
    // commands, so they reach the module in this order.
    link_->stopStreaming();
    if (!link_->storeCalibration(blob)) {
        setStatus(kSave, tr("The calibration does not fit the device (%1 bytes).").arg(blob.size()),
                  true);
        link_->startStreaming();
    } else {
        storing_ = true;  // until the module answers: Store and the captures wait
        updateButtons();
        setStatus(kSave, tr("Storing %1 bytes on the device…").arg(blob.size()));
    }
}

void CalibrationWizard::applyCalibration() {
    if (!solution_) {
        setStatus(kSave, tr("Compute the results first."), true);
        return;
    }
    if (solution_->verdict == device::Verdict::Fail) {
        setStatus(kSave, tr("A failed calibration is not applied."), true);
        return;
    }
    const device::CalibrationFile f = resultFile();
    previous_ = f;
    emit calibrationAccepted(f);
    saved_.applied = true;
    showSaveRecord();
    setStatus(kSave, tr("This calibration is now in effect."));
}

}  // namespace beltnav::widgets
