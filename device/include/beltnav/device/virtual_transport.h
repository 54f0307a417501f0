// In-process transport to a VirtualModule: the app's link when no hardware is attached. A
// timer advances the module by the elapsed monotonic time and hands its bytes on as
// bytesReceived; write() feeds the module. Test hooks drop and restore the link.
#pragma once

#include <QElapsedTimer>
#include <QTimer>
#include <memory>

#include "beltnav/device/transport.h"
#include "beltnav/device/virtual_module.h"

namespace beltnav::device {

struct VirtualTransportSettings {
    VirtualModuleSettings module;
    int tick_ms = 10;  ///< how often the module is advanced and its bytes delivered
};

class VirtualTransport : public Transport {
    Q_OBJECT
  public:
    explicit VirtualTransport(const VirtualTransportSettings& settings = {},
                              QObject* parent = nullptr);
    ~VirtualTransport() override;

    QString kind() const override { return QStringLiteral("virtual"); }
    QString description() const override { return QStringLiteral("Virtual belt module"); }
    /// Powers the module on (first time) and starts its clock; state Opening, then Open.
    void open() override;
    /// Stops the clock: module time stands still until the next open(), so no backlog of
    /// samples builds up while nobody listens.
    void close() override;
    /// Feeds the module at once; answers arrive with the next tick. False unless Open.
    bool write(const QByteArray& bytes) override;

    /// Test hook: the cable is pulled. linkLost is emitted, the state becomes Reconnecting,
    /// writes fail and the module's output is discarded while it keeps running.
    void dropLink(const QString& reason = QStringLiteral("virtual link dropped"));
    /// Test hook: the cable is back; state Open, reconnects() + 1.
    void restoreLink();

    /// The module behind the link (commands, truth). Created by the first open().
    VirtualModule* module() { return module_.get(); }
    const VirtualModule* module() const { return module_.get(); }
    const VirtualTransportSettings& settings() const { return settings_; }

  private:
    void tick();

    VirtualTransportSettings settings_;
    std::unique_ptr<VirtualModule> module_;
    QTimer timer_;
    QElapsedTimer elapsed_;
    double base_s_ = 0.0;  // module time when elapsed_ was started
    bool link_up_ = false;
};

}  // namespace beltnav::device
