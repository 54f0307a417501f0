// The connection dock: choose the virtual module, a serial port found on the system (rfcomm,
// USB) or type any path; connect and disconnect; live link health and device information.
#pragma once

#include <QWidget>
#include <cstdint>
#include <optional>
#include <vector>

#include "beltnav/device/device_link.h"
#include "beltnav/device/serial_ports.h"

class QComboBox;
class QLabel;
class QPushButton;

namespace beltnav::widgets {

class LinkHealthView;

class ConnectionPanel : public QWidget {
    Q_OBJECT
  public:
    /// The port value meaning "the virtual belt module".
    static QString virtualPort() { return QStringLiteral("virtual"); }

    explicit ConnectionPanel(QWidget* parent = nullptr);

    /// Lists the virtual module first, then `ports`; keeps a typed path.
    void setPorts(const std::vector<device::SerialPortEntry>& ports);
    /// Selects `port` (virtualPort() or a path; an unknown path is typed in).
    void setSelectedPort(const QString& port);
    /// The chosen port: virtualPort() or the path shown or typed.
    QString selectedPort() const;

    /// What the link is connected to now ("Virtual belt module", a path), whether open, and
    /// its port (virtualPort() or a path; empty when not known). The Connect button follows:
    /// "Connect" with no link, "Reconnect" when the selected port is the open one (it closes
    /// and opens it again), "Switch" when another port is selected. `problem` is why the link
    /// failed or is reconnecting (the transport's last error, with what to do about it),
    /// shown in red under the state until it is empty again.
    void setConnection(const QString& description, device::Transport::State state,
                       const QString& port = {}, const QString& problem = {});
    void setHealth(const device::LinkHealth& health);
    /// Also selects the module's sample rate in the rate box (what it says it runs at).
    void setDeviceInfo(const std::optional<device::DeviceInfo>& info);
    /// Why the sample rate cannot be changed now ("A walk is running"), shown as the rate
    /// box's tooltip while it is disabled; empty: it can, once the link is open and the module
    /// has said its rate.
    void setRateLock(const QString& reason);
    /// See LinkHealthView::setCalibrationMatch.
    void setCalibrationMatch(const QString& text, const QString& tooltip, bool warn);

    QComboBox* portCombo() const { return port_combo_; }
    QPushButton* connectButton() const { return connect_button_; }
    QPushButton* disconnectButton() const { return disconnect_button_; }
    QPushButton* refreshButton() const { return refresh_button_; }
    /// The sample rates the module supports (item data: the rate in Hz).
    QComboBox* rateCombo() const { return rate_combo_; }
    LinkHealthView* healthView() const { return health_view_; }

  signals:
    void connectRequested(const QString& port);
    void disconnectRequested();
    void refreshRequested();
    /// The operator chose another sample rate than the module's (50, 100 or 200 Hz).
    void rateRequested(std::uint16_t rate_hz);

  private:
    void updateConnectButton();
    void updateRateCombo();
    bool active_ = false;
    bool open_ = false;
    std::optional<std::uint16_t> module_rate_hz_;
    QString rate_lock_;
    QComboBox* rate_combo_ = nullptr;
    QString active_port_;
    QComboBox* port_combo_ = nullptr;
    QPushButton* refresh_button_ = nullptr;
    QPushButton* connect_button_ = nullptr;
    QPushButton* disconnect_button_ = nullptr;
    QLabel* connection_label_ = nullptr;
    QLabel* problem_label_ = nullptr;
    LinkHealthView* health_view_ = nullptr;
};

}  // namespace beltnav::widgets
