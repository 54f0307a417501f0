// Known-distance fit dialog.
#include "beltnav/widgets/known_distance_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QDoubleValidator>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QPushButton>
#include <QVBoxLayout>
#include <limits>

namespace beltnav::widgets {

KnownDistanceDialog::KnownDistanceDialog(const device::WalkerProfile& profile,
                                         const std::vector<core::StepEvent>& steps,
                                         const std::vector<core::KnownDistanceWalk>& earlier,
                                         QWidget* parent)
    : QDialog(parent), profile_(profile), steps_(steps), earlier_(earlier) {
    setWindowTitle(tr("Walk a known distance"));
    setObjectName(QStringLiteral("knownDistanceDialog"));
    auto* layout = new QVBoxLayout(this);
    auto* intro = new QLabel(
        tr("Walk a measured straight distance (20 m or more is best) with a 5 s stand at the "
           "start, "
           "stop the walk, then type the distance. Walks at different speeds fit K(f), or K "
           "with the walker's own exponent p."),
        this);
    intro->setWordWrap(true);
    layout->addWidget(intro);
    auto* form = new QFormLayout;
    form->addRow(tr("Steps detected"), new QLabel(QString::number(steps_.size()), this));
    not_straight_ = new QLabel(this);
    not_straight_->setObjectName(QStringLiteral("knownDistanceNotStraight"));
    not_straight_->setWordWrap(true);
    not_straight_->setStyleSheet(QStringLiteral("QLabel { color: #b26a00; font-weight: bold; }"));
    not_straight_->hide();
    form->addRow(not_straight_);
    // Empty until typed: a distance nobody measured must not become K with one Enter. A line
    // edit, not a spin box: a spin box's "empty" text has to be selected away before a digit
    // can be typed, and a click into it leaves the cursor in that text.
    distance_ = new QLineEdit(this);
    distance_->setObjectName(QStringLiteral("knownDistance"));
    distance_->setPlaceholderText(tr("type it, in metres"));
    auto* validator = new QDoubleValidator(0.0, 1000.0, 2, distance_);
    validator->setNotation(QDoubleValidator::StandardNotation);
    distance_->setValidator(validator);
    form->addRow(tr("Distance walked (m)"), distance_);
    adaptive_ = new QCheckBox(tr("Speed-adaptive K(f) (needs walks at several speeds)"), this);
    adaptive_->setObjectName(QStringLiteral("fitAdaptive"));
    adaptive_->setChecked(profile.speed_adaptive);
    form->addRow(QString(), adaptive_);
    exponent_ = new QCheckBox(tr("Fit the exponent p too (needs a slow and a brisk walk)"), this);
    exponent_->setObjectName(QStringLiteral("fitExponent"));
    form->addRow(QString(), exponent_);
    result_ = new QLabel(this);
    result_->setObjectName(QStringLiteral("knownDistanceResult"));
    result_->setWordWrap(true);
    // Room for three wrapped lines: a form row does not grow with its label's wrapped height.
    result_->setMinimumHeight(3 * result_->fontMetrics().lineSpacing());
    result_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    form->addRow(tr("Result"), result_);
    layout->addLayout(form);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Use for %1").arg(profile.name));
    ok_ = buttons->button(QDialogButtonBox::Ok);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons);
    connect(distance_, &QLineEdit::textChanged, this, [this] { update(); });
    // One model or the other: K(f) at Weinberg's p, or a fixed K with the walker's own p.
    connect(adaptive_, &QCheckBox::toggled, this, [this](bool on) {
        if (on)
            exponent_->setChecked(false);
        update();
    });
    connect(exponent_, &QCheckBox::toggled, this, [this](bool on) {
        if (on)
            adaptive_->setChecked(false);
        update();
    });
    update();
}

void KnownDistanceDialog::setDistance_m(double distance_m) {
    distance_->setText(QLocale().toString(distance_m, 'f', 2));
}

void KnownDistanceDialog::setTurned_rad(double turned_rad) {
    const double turned_deg = turned_rad * core::kRadToDeg;
    // Still allowed: a tape along a corridor with a bend measures the path walked.
    not_straight_->setText(tr("This walk turned through %1°: it was not straight. Type the "
                              "length of the path as walked, measured along it, or walk a "
                              "straight line again.")
                               .arg(turned_deg, 0, 'f', 0));
    not_straight_->setVisible(turned_deg > kMaxStraightTurn_deg);
}

double KnownDistanceDialog::distance_m() const {
    bool ok = false;
    const double d = QLocale().toDouble(distance_->text().trimmed(), &ok);
    return ok ? d : std::numeric_limits<double>::quiet_NaN();
}

std::vector<core::KnownDistanceWalk> KnownDistanceDialog::walks() const {
    std::vector<core::KnownDistanceWalk> w = earlier_;
    w.push_back(core::KnownDistanceWalk{steps_, distance_m()});
    return w;
}

std::optional<device::WalkerProfile> KnownDistanceDialog::fitted(QString* why) const {
    if (steps_.empty()) {
        if (why)
            *why = tr("No steps in the last walk: walk first.");
        return std::nullopt;
    }
    if (!(distance_m() >= 1.0)) {
        if (why)
            *why = tr("Type the distance walked, as measured (1 m or more).");
        return std::nullopt;
    }
    return device::fitWalkerProfile(profile_, walks(), adaptive_->isChecked(),
                                    exponent_->isChecked(), why);
}

void KnownDistanceDialog::update() {
    QString why;
    const auto p = fitted(&why);
    // Nothing to use: OK stays disabled rather than keeping a model the profile cannot hold.
    ok_->setEnabled(p.has_value());
    if (!p) {
        result_->setText(why.left(1).toUpper() + why.mid(1));  // fitted() always says why
        return;
    }
    // How much the walk's length protects K from a miscount: one step more or less changes
    // the sum of step lengths, and so K, by about one part in the walk's steps.
    const int n = static_cast<int>(steps_.size());
    result_->setText(tr("K %1 (was %2) · %3\n%4 steps: one more or less would move K by about "
                        "%5 %.")
                         .arg(p->step_length.k, 0, 'f', 4)
                         .arg(profile_.step_length.k, 0, 'f', 4)
                         .arg(p->fit_note)
                         .arg(n)
                         .arg(100.0 / n, 0, 'f', 1));
    // The walks so far, for the exponent's need of two paces.
    result_->setToolTip(tr("%n walk(s) of known distance in this fit", "", int(walks().size())));
}

}  // namespace beltnav::widgets
