// Pose picture.
#include "beltnav/widgets/pose_picture.h"

#include <QPainter>
#include <QSvgRenderer>
#include <algorithm>

namespace beltnav::widgets {

QString posePictureResource(int index) {
    static const char* const kNames[] = {"x-up", "x-down", "y-up", "y-down", "z-up", "z-down"};
    return QStringLiteral(":/beltnav/poses/%1.svg")
        .arg(QLatin1String(kNames[index < 0 || index > 5 ? 4 : index]));
}

PosePicture::PosePicture(int index, QWidget* parent)
    : QWidget(parent), renderer_(new QSvgRenderer(posePictureResource(index), this)) {
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void PosePicture::setDetected(bool detected) {
    if (detected == detected_)
        return;
    detected_ = detected;
    update();
}

void PosePicture::setStatus(Status status) {
    if (status == status_)
        return;
    status_ = status;
    update();
}

void PosePicture::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QRectF frame = QRectF(rect()).adjusted(2, 2, -2, -2);
    // The detected pose is the one to act on: a strong blue frame on a light fill.
    p.setPen(QPen(detected_ ? QColor(0x15, 0x65, 0xc0) : QColor(0xc8, 0xd0, 0xd8),
                  detected_ ? 3.0 : 1.0));
    p.setBrush(detected_ ? QColor(0xe8, 0xf1, 0xfb) : palette().base().color());
    p.drawRoundedRect(frame, 8, 8);
    const double side = std::min(frame.width(), frame.height()) - 12.0;
    const QRectF art(frame.center().x() - side / 2, frame.center().y() - side / 2, side, side);
    renderer_->render(&p, art);

    // Capture state badge, top right.
    QColor badge;
    QString mark;
    switch (status_) {
        case Status::Empty:
            return;
        case Status::Capturing:
            badge = QColor(0xf0, 0x9c, 0x00);
            mark = QStringLiteral("…");
            break;
        case Status::Captured:
            badge = QColor(0x1b, 0x7a, 0x3a);
            mark = QStringLiteral("✓");
            break;
        case Status::Refused:
            badge = QColor(0xb3, 0x26, 0x1e);
            mark = QStringLiteral("✕");
            break;
    }
    const QRectF dot(frame.right() - 26, frame.top() + 6, 20, 20);
    p.setPen(Qt::NoPen);
    p.setBrush(badge);
    p.drawEllipse(dot);
    p.setPen(Qt::white);
    QFont f = font();
    f.setBold(true);
    p.setFont(f);
    p.drawText(dot, Qt::AlignCenter, mark);
}

}  // namespace beltnav::widgets
