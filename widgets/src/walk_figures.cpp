// Walk figures form.
#include "beltnav/widgets/walk_figures.h"

#include <QFormLayout>
#include <QLabel>
#include <cmath>

#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/widgets/eliding_label.h"
#include "beltnav/widgets/figure_row.h"
#include "beltnav/widgets/main_window.h"

namespace beltnav::widgets {

namespace {
QString fixedOrDash(double v, int decimals, const QString& unit) {
    return std::isfinite(v) ? QStringLiteral("%1 %2").arg(v, 0, 'f', decimals).arg(unit)
                            : QStringLiteral("–");
}
}  // namespace

WalkFigures::WalkFigures(QWidget* parent) : QGroupBox(tr("Walk"), parent) {
    setObjectName(QStringLiteral("walkFigures"));
    auto* form = new QFormLayout(this);
    form->setLabelAlignment(Qt::AlignLeft);
    form->setHorizontalSpacing(14);
    add(form, QStringLiteral("state"), tr("Session"));
    add(form, QStringLiteral("steps"), tr("Steps"));
    add(form, QStringLiteral("distance"), tr("Distance"));
    add(form, QStringLiteral("cadence"), tr("Cadence"));
    add(form, QStringLiteral("step"), tr("Last step"));
    add(form, QStringLiteral("heading"), tr("Heading"));
    add(form, QStringLiteral("turned"), tr("Turned"));
    add(form, QStringLiteral("elapsed"), tr("Elapsed"));
    add(form, QStringLiteral("gaps"), tr("Gaps"));
    // A link summary can outgrow the column ("100 Hz · lost 12 (12 in the last 10 s)"): it is
    // cut with "…", and the whole of it is the tooltip and the status bar's.
    add(form, QStringLiteral("link"), tr("Link"), new ElidingLabel(this));
    setFigures({});
    setState(device::WalkState::kIdle, 0.0);
}

QLabel* WalkFigures::add(QFormLayout* form, const QString& key, const QString& label,
                         QLabel* made) {
    const QString name = QStringLiteral("figure_") + key;
    QLabel* value =
        made ? addFigureRow(form, made, name, label) : addFigureRow(form, this, name, label);
    value->setMinimumWidth(value->fontMetrics().horizontalAdvance(QStringLiteral("0000.00 m/min")));
    return value;
}

QString WalkFigures::text(const QString& key) const {
    const auto* l = findChild<QLabel*>(QStringLiteral("figure_") + key);
    return l ? l->text() : QString();
}

void WalkFigures::setFigures(const device::LiveProcessorDiagnostics& d) {
    auto set = [this](const char* key, const QString& t) {
        if (auto* l = findChild<QLabel*>(QStringLiteral("figure_") + QLatin1String(key)))
            l->setText(t);
    };
    set("steps", QString::number(d.steps));
    set("distance", fixedOrDash(d.distance_m, 2, QStringLiteral("m")));
    // Two steps make a cadence: before them there is none, not a cadence of 0.
    set("cadence", d.cadence_spm > 0.0 ? fixedOrDash(d.cadence_spm, 1, QStringLiteral("/min"))
                                       : QStringLiteral("—"));
    set("step", fixedOrDash(d.last_step_length_m, 2, QStringLiteral("m")));
    set("heading", fixedOrDash(d.heading_rad * core::kRadToDeg, 1, QStringLiteral("°")));
    // The heading within ±180° above; the turn since the start continuous, as the ψ plot.
    double turned_deg = d.turned_rad * core::kRadToDeg;
    if (std::abs(turned_deg) < 0.05)
        turned_deg = 0.0;  // no "-0.0"
    set("turned", (turned_deg > 0.0 ? QStringLiteral("+") : QString()) +
                      fixedOrDash(turned_deg, 1, QStringLiteral("°")));
    set("gaps", d.time_gaps == 0
                    ? tr("none")
                    : tr("%1 · %2 s missing").arg(d.time_gaps).arg(d.time_gap_s, 0, 'f', 1));
    if (auto* gaps = findChild<QLabel*>(QStringLiteral("figure_gaps"))) {
        // Set only on a change: this runs ten times a second, and a style sheet re-polishes.
        const QString style =
            d.time_gaps == 0 ? QString() : QStringLiteral("QLabel { color: #b26a00; }");
        if (gaps->styleSheet() != style)
            gaps->setStyleSheet(style);
        gaps->setToolTip(tr("Holes in the samples longer than %1 s (a dropped link): the steps "
                            "and turns made in them are missing from the path")
                             .arg(d.gap_threshold_s));
    }
    const int total = int(std::floor(d.elapsed_s));
    set("elapsed", QStringLiteral("%1:%2.%3")
                       .arg(total / 60, 2, 10, QLatin1Char('0'))
                       .arg(total % 60, 2, 10, QLatin1Char('0'))
                       .arg(int(std::floor((d.elapsed_s - total) * 10.0))));
}

void WalkFigures::setState(device::WalkState state, double countdown_s, bool replaying) {
    QString t;
    switch (state) {
        case device::WalkState::kIdle:
            t = tr("ready");
            break;
        case device::WalkState::kCountdown:
            t = replaying ? tr("replaying")
                          : tr("stand still %1 s").arg(std::ceil(countdown_s), 0, 'f', 0);
            break;
        case device::WalkState::kWalking:
            t = replaying ? tr("replaying") : tr("walking");
            break;
        case device::WalkState::kStopped:
            t = tr("stopped");
            break;
    }
    if (auto* l = findChild<QLabel*>(QStringLiteral("figure_state"))) {
        l->setText(t);
        l->setStyleSheet(state == device::WalkState::kCountdown && !replaying
                             ? QStringLiteral("QLabel { color: #b26a00; font-weight: bold; }")
                             : QString());
    }
}

void WalkFigures::setLinkHealth(const device::LinkHealth& h) {
    if (auto* l = findChild<QLabel*>(QStringLiteral("figure_link"))) {
        device::LinkQuality quality = device::LinkQuality::kDown;
        l->setText(device::linkSummary(h, &quality));
        l->setStyleSheet(linkQualityStyle(quality));
    }
}

void WalkFigures::setRecordedLink(const device::LinkHealth& h) {
    auto* l = findChild<QLabel*>(QStringLiteral("figure_link"));
    if (!l)
        return;
    QString text = tr("recorded · lost %1").arg(h.samples_lost);
    if (h.crc_errors > 0)
        text += tr(" · %n corrupt frame(s) in the file", nullptr, int(h.crc_errors));
    l->setText(text);
    // The live link's colours would say the replay is healthy or failing now; it is neither.
    // Amber still marks a recording with holes.
    l->setStyleSheet(h.samples_lost + h.crc_errors > 0
                         ? linkQualityStyle(device::LinkQuality::kDegraded)
                         : QString());
}

}  // namespace beltnav::widgets
