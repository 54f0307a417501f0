// In-process transport to the virtual belt module: see virtual_transport.h.
#include "beltnav/device/virtual_transport.h"

namespace beltnav::device {

VirtualTransport::VirtualTransport(const VirtualTransportSettings& settings, QObject* parent)
    : Transport(parent), settings_(settings) {
    timer_.setTimerType(Qt::PreciseTimer);
    timer_.setInterval(settings_.tick_ms > 0 ? settings_.tick_ms : 10);
    connect(&timer_, &QTimer::timeout, this, &VirtualTransport::tick);
}

VirtualTransport::~VirtualTransport() = default;

void VirtualTransport::open() {
    if (state() == State::Open || state() == State::Reconnecting) {
        return;
    }
    setState(State::Opening);
    if (!module_) {
        module_ = std::make_unique<VirtualModule>(settings_.module);
    }
    base_s_ = module_->time_s();
    elapsed_.start();
    link_up_ = true;
    resetReconnects();
    setLastError({});
    timer_.start();
    setState(State::Open);
}

void VirtualTransport::close() {
    if (state() == State::Closed) {
        return;
    }
    tick();  // what the module said up to now still arrives
    timer_.stop();
    link_up_ = false;
    setState(State::Closed);
}

bool VirtualTransport::write(const QByteArray& bytes) {
    if (state() != State::Open || !link_up_) {
        return false;
    }
    module_->receive(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                     static_cast<std::size_t>(bytes.size()));
    return true;
}

void VirtualTransport::dropLink(const QString& reason) {
    if (state() != State::Open) {
        return;
    }
    link_up_ = false;
    setLastError(reason);
    emit linkLost(reason);
    setState(State::Reconnecting);
}

void VirtualTransport::restoreLink() {
    if (state() != State::Reconnecting) {
        return;
    }
    link_up_ = true;
    countReconnect();
    setState(State::Open);
}

void VirtualTransport::tick() {
    if (!module_) {
        return;
    }
    module_->advance(base_s_ + static_cast<double>(elapsed_.nsecsElapsed()) * 1e-9);
    const std::vector<std::uint8_t>& out = module_->output();
    if (!out.empty() && link_up_) {
        const QByteArray bytes(reinterpret_cast<const char*>(out.data()),
                               static_cast<qsizetype>(out.size()));
        module_->clearOutput();
        emit bytesReceived(bytes);
        return;
    }
    module_->clearOutput();
}

}  // namespace beltnav::device
