// Workstation wiring.
#include "workstation.h"

#include <QDir>
#include <QFileInfo>
#include <QPixmap>

#include "beltnav/device/device_link.h"
#include "beltnav/device/serial_transport.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/widgets/main_window.h"

namespace beltnav::app {

Workstation::Workstation(const Options& options, QObject* parent)
    : QObject(parent),
      options_(options),
      window_(std::make_unique<widgets::MainWindow>()),
      link_(std::make_unique<device::DeviceLink>()) {
    connect(link_.get(), &device::DeviceLink::healthUpdated, this,
            [this](const device::LinkHealth&) { updateLinkStatus(); });

    // BEGIN walk page
    // END walk page

    window_->restoreWindowState();

    if (!options_.port.isEmpty() && !options_.force_virtual) {
        device::SerialTransportSettings serial;
        serial.path = options_.port;
        useTransport(std::make_unique<device::SerialTransport>(serial));
    } else {
        useTransport(std::make_unique<device::VirtualTransport>());
    }
}

Workstation::~Workstation() {
    link_->setTransport(nullptr);
}

void Workstation::show() {
    window_->show();
}

bool Workstation::saveScreenshot(const QString& path) const {
    const QFileInfo info(path);
    QDir().mkpath(info.absolutePath());
    return window_->grab().save(path, "PNG");
}

void Workstation::setCalibration(const core::Calibration& calibration) {
    calibration_ = calibration;
    emit calibrationChanged(calibration_);
}

void Workstation::useTransport(std::unique_ptr<device::Transport> transport) {
    link_->setTransport(nullptr);
    transport_ = std::move(transport);
    link_->setTransport(transport_.get());
    emit transportChanged(transport_.get());
    transport_->open();
    link_->getInfo();
    link_->startStreaming();
    updateLinkStatus();
}

void Workstation::updateLinkStatus() {
    const device::LinkHealth h = link_->health();
    const bool open = h.state == device::Transport::State::Open;
    QString text = transport_ ? transport_->description() : tr("No link");
    if (open)
        text += tr(" · %1 Hz · lost %2").arg(h.rate_arrival_hz, 0, 'f', 0).arg(h.samples_lost);
    else
        text += tr(" · not connected");
    window_->setLinkStatus(text, open);
}

}  // namespace beltnav::app
