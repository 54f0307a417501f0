// Link health form.
#include "beltnav/widgets/link_health_view.h"

#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QVBoxLayout>

#include "beltnav/device/serial_number.h"
#include "beltnav/widgets/figure_row.h"

namespace beltnav::widgets {

QString transportStateName(device::Transport::State state) {
    using S = device::Transport::State;
    switch (state) {
        case S::Closed:
            return QObject::tr("Closed");
        case S::Opening:
            return QObject::tr("Opening");
        case S::Open:
            return QObject::tr("Open");
        case S::Reconnecting:
            return QObject::tr("Reconnecting");
        case S::Failed:
            return QObject::tr("Failed");
    }
    return {};
}

LinkHealthView::LinkHealthView(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    auto* health_box = new QGroupBox(tr("Link health"), this);
    auto* health = new QFormLayout(health_box);
    health->setLabelAlignment(Qt::AlignLeft);
    addField(health, QStringLiteral("state"), tr("State"));
    addField(health, QStringLiteral("rate"), tr("Sample rate"));
    addField(health, QStringLiteral("device_rate"), tr("Device clock rate"));
    addField(health, QStringLiteral("frames"), tr("Frames"));
    addField(health, QStringLiteral("crc"), tr("CRC errors"));
    addField(health, QStringLiteral("lost"), tr("Samples lost"));
    addField(health, QStringLiteral("gaps"), tr("Sequence gaps"));
    addField(health, QStringLiteral("reconnects"), tr("Reconnects"));
    addField(health, QStringLiteral("age"), tr("Last frame"));
    layout->addWidget(health_box);

    auto* info_box = new QGroupBox(tr("Device"), this);
    auto* info = new QFormLayout(info_box);
    addField(info, QStringLiteral("serial"), tr("Serial"));
    addField(info, QStringLiteral("firmware"), tr("Firmware"));
    addField(info, QStringLiteral("ranges"), tr("Ranges"));
    addField(info, QStringLiteral("stored"), tr("Stored calibration"));
    addField(info, QStringLiteral("calibration"), tr("Calibration in use"));
    layout->addWidget(info_box);
    setHealth({});
    setDeviceInfo(std::nullopt);
    setCalibrationMatch(QStringLiteral("—"), QString(), false);
}

void LinkHealthView::setCalibrationMatch(const QString& text, const QString& tooltip, bool warn) {
    QLabel* field = fields_[QStringLiteral("calibration")];
    field->setText(text);
    field->setToolTip(tooltip);
    field->setStyleSheet(warn ? QStringLiteral("QLabel { color: #b3261e; font-weight: bold; }")
                              : QString());
}

QLabel* LinkHealthView::addField(QFormLayout* form, const QString& key, const QString& label) {
    QLabel* value = addFigureRow(form, this, QStringLiteral("health_") + key, label);
    fields_.insert(key, value);
    return value;
}

void LinkHealthView::setHealth(const device::LinkHealth& h) {
    fields_[QStringLiteral("state")]->setText(transportStateName(h.state));
    fields_[QStringLiteral("rate")]->setText(tr("%1 Hz").arg(h.rate_arrival_hz, 0, 'f', 1));
    fields_[QStringLiteral("device_rate")]->setText(tr("%1 Hz").arg(h.rate_device_hz, 0, 'f', 1));
    fields_[QStringLiteral("frames")]->setText(QString::number(h.frames_ok));
    fields_[QStringLiteral("crc")]->setText(QString::number(h.crc_errors));
    fields_[QStringLiteral("lost")]->setText(QString::number(h.samples_lost));
    fields_[QStringLiteral("gaps")]->setText(QString::number(h.sequence_gaps));
    fields_[QStringLiteral("reconnects")]->setText(QString::number(h.reconnects));
    fields_[QStringLiteral("age")]->setText(
        h.last_frame_age_s < 0.0 ? tr("never") : tr("%1 s ago").arg(h.last_frame_age_s, 0, 'f', 2));
}

void LinkHealthView::setDeviceInfo(const std::optional<device::DeviceInfo>& info) {
    if (!info) {
        for (const char* k : {"serial", "firmware", "ranges", "stored"})
            fields_[QString::fromLatin1(k)]->setText(QStringLiteral("—"));
        return;
    }
    fields_[QStringLiteral("serial")]->setText(device::serialNumberText(info->serial_number));
    fields_[QStringLiteral("firmware")]->setText(QStringLiteral("%1.%2.%3 · protocol %4")
                                                     .arg(info->firmware_major)
                                                     .arg(info->firmware_minor)
                                                     .arg(info->firmware_patch)
                                                     .arg(info->protocol_version));
    fields_[QStringLiteral("ranges")]->setText(
        tr("±%1 g · ±%2 °/s").arg(info->accel_range_g).arg(info->gyro_range_dps));
    fields_[QStringLiteral("stored")]->setText(
        info->calibration_bytes == 0 ? tr("none") : tr("%1 bytes").arg(info->calibration_bytes));
}

QString LinkHealthView::fieldText(const QString& key) const {
    const auto it = fields_.constFind(key);
    return it == fields_.constEnd() ? QString() : (*it)->text();
}

}  // namespace beltnav::widgets
