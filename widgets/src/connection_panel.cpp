// Connection dock.
#include "beltnav/widgets/connection_panel.h"

#include <QComboBox>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

#include "beltnav/widgets/link_health_view.h"

namespace beltnav::widgets {

ConnectionPanel::ConnectionPanel(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("connectionPanel"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(8, 8, 8, 8);
    layout->setSpacing(8);

    auto* box = new QGroupBox(tr("Belt module"), this);
    auto* box_layout = new QVBoxLayout(box);
    auto* row = new QHBoxLayout;
    port_combo_ = new QComboBox(box);
    port_combo_->setObjectName(QStringLiteral("portCombo"));
    port_combo_->setEditable(true);
    port_combo_->setInsertPolicy(QComboBox::NoInsert);
    port_combo_->setMinimumContentsLength(18);
    port_combo_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    port_combo_->lineEdit()->setPlaceholderText(tr("/dev/rfcomm0"));
    port_combo_->setToolTip(
        tr("The virtual module, a port found on this computer, or any "
           "serial path typed in (pty, symlink)"));
    row->addWidget(port_combo_, 1);
    refresh_button_ = new QPushButton(tr("Rescan"), box);
    refresh_button_->setObjectName(QStringLiteral("refreshPorts"));
    refresh_button_->setToolTip(tr("Look for serial ports again"));
    row->addWidget(refresh_button_);
    box_layout->addLayout(row);

    auto* buttons = new QHBoxLayout;
    connect_button_ = new QPushButton(tr("Connect"), box);
    connect_button_->setObjectName(QStringLiteral("connectButton"));
    disconnect_button_ = new QPushButton(tr("Disconnect"), box);
    disconnect_button_->setObjectName(QStringLiteral("disconnectButton"));
    buttons->addWidget(connect_button_);
    buttons->addWidget(disconnect_button_);
    box_layout->addLayout(buttons);
    auto* rate_row = new QHBoxLayout;
    auto* rate_label = new QLabel(tr("Stream &at"), box);
    rate_combo_ = new QComboBox(box);
    rate_combo_->setObjectName(QStringLiteral("rateCombo"));
    for (const std::uint16_t rate : device::kSupportedRates_hz)
        rate_combo_->addItem(tr("%1 Hz").arg(rate), static_cast<int>(rate));
    rate_label->setBuddy(rate_combo_);
    rate_row->addWidget(rate_label);
    rate_row->addWidget(rate_combo_);
    rate_row->addStretch(1);
    box_layout->addLayout(rate_row);
    connection_label_ = new QLabel(tr("Not connected"), box);
    connection_label_->setObjectName(QStringLiteral("connectionLabel"));
    connection_label_->setWordWrap(true);
    box_layout->addWidget(connection_label_);
    problem_label_ = new QLabel(box);
    problem_label_->setObjectName(QStringLiteral("connectionProblem"));
    problem_label_->setWordWrap(true);
    problem_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);  // to paste in a report
    problem_label_->setStyleSheet(QStringLiteral("QLabel { color: #b3261e; }"));
    problem_label_->hide();
    box_layout->addWidget(problem_label_);
    layout->addWidget(box);

    health_view_ = new LinkHealthView(this);
    layout->addWidget(health_view_);
    layout->addStretch(1);

    connect(connect_button_, &QPushButton::clicked, this,
            [this] { emit connectRequested(selectedPort()); });
    connect(disconnect_button_, &QPushButton::clicked, this, &ConnectionPanel::disconnectRequested);
    connect(refresh_button_, &QPushButton::clicked, this, &ConnectionPanel::refreshRequested);
    connect(port_combo_, &QComboBox::currentTextChanged, this, [this] { updateConnectButton(); });
    // Only the operator's choice asks (activated); following the module's DeviceInfo does not.
    connect(rate_combo_, &QComboBox::activated, this, [this](int index) {
        const auto rate = static_cast<std::uint16_t>(rate_combo_->itemData(index).toInt());
        if (module_rate_hz_ && rate != *module_rate_hz_)
            emit rateRequested(rate);
    });
    setPorts({});
    updateConnectButton();
    updateRateCombo();
}

void ConnectionPanel::updateRateCombo() {
    const int index =
        module_rate_hz_ ? rate_combo_->findData(static_cast<int>(*module_rate_hz_)) : -1;
    rate_combo_->setCurrentIndex(index);
    QString why;
    if (!open_)
        why = tr("Connect to a module to set its sample rate");
    else if (!module_rate_hz_)
        why = tr("Waiting for the module to say its sample rate");
    else if (index < 0)
        why = tr("The module runs at %1 Hz, which beltnav cannot set").arg(*module_rate_hz_);
    else
        why = rate_lock_;
    rate_combo_->setEnabled(why.isEmpty());
    rate_combo_->setToolTip(
        why.isEmpty()
            ? tr("Samples per second the module sends: 100 Hz suits walking; 200 Hz for fast "
                 "motion, 50 Hz for a slow Bluetooth link. Streaming pauses while it changes.")
            : why);
}

void ConnectionPanel::setRateLock(const QString& reason) {
    if (reason == rate_lock_)
        return;
    rate_lock_ = reason;
    updateRateCombo();
}

void ConnectionPanel::updateConnectButton() {
    if (!active_) {
        connect_button_->setText(tr("Connect"));
        connect_button_->setToolTip(tr("Open the selected port"));
    } else if (active_port_.isEmpty() || selectedPort() == active_port_) {
        connect_button_->setText(tr("Reconnect"));
        connect_button_->setToolTip(tr("Close this link and open it again"));
    } else {
        connect_button_->setText(tr("Switch"));
        connect_button_->setToolTip(tr("Close this link and connect to the selected port"));
    }
}

void ConnectionPanel::setPorts(const std::vector<device::SerialPortEntry>& ports) {
    const QString keep = port_combo_->count() > 0 ? selectedPort() : virtualPort();
    port_combo_->clear();
    port_combo_->addItem(tr("Virtual belt module"), virtualPort());
    for (const auto& p : ports) {
        const QString text =
            p.description.isEmpty() ? p.path : QStringLiteral("%1 — %2").arg(p.path, p.description);
        port_combo_->addItem(text, p.path);
    }
    setSelectedPort(keep);
}

void ConnectionPanel::setSelectedPort(const QString& port) {
    const int index = port_combo_->findData(port);
    if (index >= 0) {
        port_combo_->setCurrentIndex(index);
    } else {
        port_combo_->setCurrentIndex(-1);
        port_combo_->setEditText(port);
    }
}

QString ConnectionPanel::selectedPort() const {
    const QString text = port_combo_->currentText().trimmed();
    const int index = port_combo_->currentIndex();
    // An item's label differs from its data; a typed path is taken as written.
    if (index >= 0 && port_combo_->itemText(index) == port_combo_->currentText())
        return port_combo_->itemData(index).toString();
    const int typed = port_combo_->findText(text);
    if (typed >= 0)
        return port_combo_->itemData(typed).toString();
    return text;
}

void ConnectionPanel::setConnection(const QString& description, device::Transport::State state,
                                    const QString& port, const QString& problem) {
    using S = device::Transport::State;
    const bool active = state == S::Open || state == S::Opening || state == S::Reconnecting;
    active_ = active;
    active_port_ = port;
    updateConnectButton();
    connection_label_->setText(active ? tr("%1 — %2").arg(description, transportStateName(state))
                                      : tr("Not connected (%1)").arg(transportStateName(state)));
    disconnect_button_->setEnabled(active);
    if (open_ != (state == S::Open)) {
        open_ = state == S::Open;
        updateRateCombo();
    }
    if (problem_label_->text() != problem)
        problem_label_->setText(problem);
    problem_label_->setVisible(!problem.isEmpty());
}

void ConnectionPanel::setHealth(const device::LinkHealth& health) {
    health_view_->setHealth(health);
}

void ConnectionPanel::setDeviceInfo(const std::optional<device::DeviceInfo>& info) {
    health_view_->setDeviceInfo(info);
    module_rate_hz_ = info ? std::optional<std::uint16_t>(info->sample_rate_hz) : std::nullopt;
    updateRateCombo();
}

void ConnectionPanel::setCalibrationMatch(const QString& text, const QString& tooltip, bool warn) {
    health_view_->setCalibrationMatch(text, tooltip, warn);
}

}  // namespace beltnav::widgets
