// Walker profile dialog.
#include "beltnav/widgets/walker_profile_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QStringList>
#include <QVBoxLayout>
#include <cmath>

#include "beltnav/core/step_length.h"
#include "beltnav/device/walker_profile.h"

namespace beltnav::widgets {

namespace {
QDoubleSpinBox* spin(QWidget* parent, double lo, double hi, int decimals, const QString& suffix) {
    auto* s = new QDoubleSpinBox(parent);
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setSingleStep(std::pow(10.0, 1 - decimals));
    s->setSuffix(suffix);
    return s;
}
}  // namespace

WalkerProfileDialog::WalkerProfileDialog(const device::WalkerProfile& profile, QWidget* parent)
    : QDialog(parent), base_(profile) {
    setWindowTitle(tr("Walker profile"));
    setObjectName(QStringLiteral("walkerProfileDialog"));
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    name_ = new QLineEdit(profile.name, this);
    name_->setObjectName(QStringLiteral("profileName"));
    model_ = new QComboBox(this);
    model_->setObjectName(QStringLiteral("profileModel"));
    model_->addItem(tr("Fixed K (Weinberg)"));
    model_->addItem(tr("Speed-adaptive K(f)"));
    model_->setCurrentIndex(profile.speed_adaptive ? 1 : 0);
    k_ = spin(this, 0.0001, device::kMaxStepLengthK, 4, QString());
    k_->setObjectName(QStringLiteral("profileK"));
    k_->setValue(profile.step_length.k);
    k_->setToolTip(tr("SL = K·(a_max − a_min)^p, K in m per (m/s²)^p"));
    exponent_ = spin(this, 0.05, 2.0, 3, QString());
    exponent_->setObjectName(QStringLiteral("profileExponent"));
    exponent_->setValue(profile.step_length.exponent);
    exponent_->setToolTip(
        tr("p of SL = K·(a_max − a_min)^p: 0.25 is Weinberg's; beltnav-cli fit-k "
           "--fit-exponent measures it from walks at two paces"));
    slope_ = spin(this, -device::kMaxStepLengthK, device::kMaxStepLengthK, 4, tr(" per Hz"));
    slope_->setObjectName(QStringLiteral("profileSlope"));
    slope_->setValue(profile.step_length.k_per_hz);
    f_ref_ = spin(this, 0.1, 10.0, 2, tr(" Hz"));
    f_ref_->setObjectName(QStringLiteral("profileReferenceCadence"));
    f_ref_->setValue(profile.step_length.reference_frequency_hz);
    leg_ = spin(this, 0.4, 1.3, 2, tr(" m"));
    leg_->setObjectName(QStringLiteral("profileLeg"));
    leg_->setValue(profile.leg_length_m);
    note_ = new QLabel(profile.fit_note.isEmpty() ? tr("Not fitted yet") : profile.fit_note, this);
    note_->setWordWrap(true);
    if (profile.step_length.k_table.size() >= 2) {
        QStringList points;
        for (const core::GainPoint& g : profile.step_length.k_table)
            points << tr("%1 at %2 Hz")
                          .arg(QLocale().toString(g.k, 'f', 4),
                               QLocale().toString(g.frequency_hz, 'f', 2));
        table_ = new QLabel(
            tr("%1 (K at each calibration pace, and between two paces a smooth curve that "
               "stays between their K; K and dK/df are not used)")
                .arg(points.join(QStringLiteral(", "))),
            this);
        table_->setObjectName(QStringLiteral("profileKTable"));
        table_->setWordWrap(true);
    }
    form->addRow(tr("Name"), name_);
    form->addRow(tr("Model"), model_);
    form->addRow(tr("K"), k_);
    form->addRow(tr("Exponent p"), exponent_);
    form->addRow(tr("dK/df"), slope_);
    if (table_)
        form->addRow(tr("K(f)"), table_);
    form->addRow(tr("Reference step frequency"), f_ref_);
    form->addRow(tr("Leg length"), leg_);
    form->addRow(tr("Fit"), note_);
    layout->addLayout(form);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons);
    connect(model_, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int) { updateEnabled(); });
    if (table_) {
        // With a table, K is shown as what it is: the table's K at the reference frequency
        // (the K a step without a usable period gets), as fit-k writes it.
        const auto showTableK = [this] {
            core::StepLengthSettings s = base_.step_length;
            s.reference_frequency_hz = f_ref_->value();
            k_->setValue(core::StepLengthModel(s).gain(core::kNaN));
        };
        connect(f_ref_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, showTableK);
        showTableK();
    }
    updateEnabled();
}

void WalkerProfileDialog::updateEnabled() {
    const bool adaptive = model_->currentIndex() == 1;
    // With a table, the speed-adaptive model is the table: K and the slope are the line's.
    k_->setEnabled(!(adaptive && table_));
    slope_->setEnabled(adaptive && !table_);
    f_ref_->setEnabled(adaptive);
    if (table_)
        table_->setEnabled(adaptive);
}

device::WalkerProfile WalkerProfileDialog::profile() const {
    // A spin box shows a fitted value rounded to its decimals: a field left as shown keeps
    // the exact value (a fitted p of 1.1834 must not become 1.183 by pressing OK).
    const auto kept = [](const QDoubleSpinBox* box, double exact) {
        return box->value() == box->valueFromText(box->textFromValue(exact)) ? exact : box->value();
    };
    device::WalkerProfile p = base_;
    p.name = name_->text().trimmed().isEmpty() ? base_.name : name_->text().trimmed();
    p.speed_adaptive = model_->currentIndex() == 1;
    p.step_length.k = kept(k_, base_.step_length.k);
    p.step_length.exponent = kept(exponent_, base_.step_length.exponent);
    p.step_length.k_per_hz = kept(slope_, base_.step_length.k_per_hz);
    p.step_length.reference_frequency_hz = kept(f_ref_, base_.step_length.reference_frequency_hz);
    p.leg_length_m = kept(leg_, base_.leg_length_m);
    return p;
}

}  // namespace beltnav::widgets
