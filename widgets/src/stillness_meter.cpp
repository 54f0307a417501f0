// Stillness meter.
#include "beltnav/widgets/stillness_meter.h"

#include <QPainter>
#include <algorithm>

namespace beltnav::widgets {

StillnessMeter::StillnessMeter(QWidget* parent) : QWidget(parent) {
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setToolTip(
        tr("Stillness: the bar fills as the module steadies and turns green when it is "
           "still. The blue line under it is the hold time before a capture starts."));
}

QString StillnessMeter::stateText() const {
    return still_ ? tr("still") : stillness_ > 0.0 ? tr("steadying") : tr("moving");
}

void StillnessMeter::setLevels(double stillness, double hold, bool still, const QString& detail) {
    stillness_ = std::clamp(stillness, 0.0, 1.0);
    hold_ = std::clamp(hold, 0.0, 1.0);
    still_ = still;
    detail_ = detail;
    update();
}

void StillnessMeter::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QRectF bar(1, 4, width() - 2, 14);
    p.setPen(QColor(0xb0, 0xba, 0xc4));
    p.setBrush(QColor(0xee, 0xf1, 0xf4));
    p.drawRoundedRect(bar, 4, 4);
    const QColor fill = still_             ? QColor(0x1b, 0x7a, 0x3a)
                        : stillness_ > 0.0 ? QColor(0xf0, 0x9c, 0x00)
                                           : QColor(0xb3, 0x26, 0x1e);
    QRectF level = bar.adjusted(1, 1, -1, -1);
    level.setWidth(std::max(3.0, level.width() * (still_ ? 1.0 : std::max(stillness_, 0.02))));
    p.setPen(Qt::NoPen);
    p.setBrush(fill);
    p.drawRoundedRect(level, 3, 3);
    // The hold time still to go, as a thin line under the bar.
    p.setBrush(QColor(0x15, 0x65, 0xc0));
    p.drawRect(QRectF(bar.left(), bar.bottom() + 2, bar.width() * hold_, 2));
    p.setPen(palette().text().color());
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.9);
    p.setFont(f);
    p.drawText(QRectF(0, bar.bottom() + 3, width(), height() - bar.bottom() - 3),
               Qt::AlignLeft | Qt::AlignVCenter,
               detail_.isEmpty() ? stateText() : stateText() + QStringLiteral(" · ") + detail_);
}

}  // namespace beltnav::widgets
