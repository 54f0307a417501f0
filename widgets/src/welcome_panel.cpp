// The first-run welcome panel.
#include "beltnav/widgets/welcome_panel.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>

namespace beltnav::widgets {

namespace {
constexpr auto kDontShowKey = "welcome/dontShowAgain";
}  // namespace

WelcomePanel::WelcomePanel(QWidget* parent) : QFrame(parent) {
    setObjectName(QStringLiteral("welcomePanel"));
    setFrameShape(QFrame::StyledPanel);
    // A pale tint marks it as a note, not a page; text stays in the theme's colours.
    setStyleSheet(QStringLiteral(
        "#welcomePanel { background: #eef3f8; border: 1px solid #c5d3e0; border-radius: 4px; }"
        "#welcomePanel QLabel { color: #1f2a36; }"));

    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(14, 10, 14, 10);
    layout->setSpacing(6);

    auto* title = new QLabel(tr("<b>Welcome to beltnav</b>"), this);
    where_ = new QLabel(this);
    where_->setObjectName(QStringLiteral("welcomeWhere"));
    where_->setWordWrap(true);
    auto* steps = new QLabel(
        tr("<b>Calibrate</b> on the Calibrate page: warm-up, six still poses and the rate "
           "table (the virtual module places itself).<br>"
           "<b>Walk</b> on the Walk page: <i>Start walk</i>, stand still for 5 s, then walk; "
           "<i>Run walk</i> lets the virtual module walk a 25.2 × 7 m rectangle.<br>"
           "<b>Replay</b> an example: File ▸ Open Example holds simulated walks with their "
           "true paths and a floor plan.<br>"
           "<b>Connect a real module</b>: pair it, <tt>rfcomm bind /dev/rfcomm0 "
           "&lt;address&gt;</tt>, then pick <tt>/dev/rfcomm0</tt> in the Connection dock."),
        this);
    steps->setObjectName(QStringLiteral("welcomeSteps"));
    steps->setWordWrap(true);
    steps->setTextFormat(Qt::RichText);
    layout->addWidget(title);
    layout->addWidget(where_);
    layout->addWidget(steps);

    auto* buttons = new QHBoxLayout;
    buttons->setSpacing(8);
    auto button = [this, buttons](const QString& text, const char* name) {
        auto* b = new QPushButton(text, this);
        b->setObjectName(QString::fromLatin1(name));
        buttons->addWidget(b);
        return b;
    };
    auto* calibrate = button(tr("Start calibration"), "welcomeCalibrate");
    auto* walk = button(tr("Show walk"), "welcomeWalk");
    auto* example = button(tr("Open example walk"), "welcomeExample");
    auto* connect_module = button(tr("Connect a module…"), "welcomeConnect");
    auto* guide = button(tr("User guide"), "welcomeGuide");
    buttons->addStretch(1);
    layout->addLayout(buttons);
    // On a row of their own: in one row with the actions the banner made the window wider
    // than a 1024 px screen.
    auto* closing = new QHBoxLayout;
    closing->addStretch(1);
    dont_show_ = new QCheckBox(tr("Don't show again"), this);
    dont_show_->setObjectName(QStringLiteral("welcomeDontShow"));
    dont_show_->setChecked(dontShowAgain());
    closing->addWidget(dont_show_);
    close_ = new QPushButton(tr("Close"), this);
    close_->setObjectName(QStringLiteral("welcomeClose"));
    closing->addWidget(close_);
    layout->addLayout(closing);

    connect(calibrate, &QPushButton::clicked, this, &WelcomePanel::startCalibrationRequested);
    connect(walk, &QPushButton::clicked, this, &WelcomePanel::showWalkRequested);
    connect(example, &QPushButton::clicked, this, &WelcomePanel::openExampleWalkRequested);
    connect(connect_module, &QPushButton::clicked, this, &WelcomePanel::connectModuleRequested);
    connect(guide, &QPushButton::clicked, this, &WelcomePanel::userGuideRequested);
    connect(close_, &QPushButton::clicked, this, [this] {
        setDontShowAgain(dont_show_->isChecked());
        hide();
        emit dismissed();
    });
    setConnection(true, {});
}

bool WelcomePanel::dontShowAgain() {
    return QSettings().value(QLatin1String(kDontShowKey), false).toBool();
}

void WelcomePanel::setDontShowAgain(bool on) {
    QSettings().setValue(QLatin1String(kDontShowKey), on);
}

void WelcomePanel::setConnection(bool is_virtual, const QString& description) {
    where_->setText(
        is_virtual ? tr("You are on the <b>virtual belt module</b>: no hardware is attached, so a "
                        "simulated module streams at 100 Hz and every view works now.")
                   : tr("You are connected to <b>%1</b>.").arg(description.toHtmlEscaped()));
}

}  // namespace beltnav::widgets
