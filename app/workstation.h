// Workstation: builds the main window and its views and wires them to the device link, the
// virtual module and the PDR pipeline. The only place that knows every part of the program.
#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "beltnav/core/calibration.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/widgets/calibration_wizard.h"

namespace beltnav::widgets {
class MainWindow;
class ConnectionPanel;
}  // namespace beltnav::widgets
namespace beltnav::device {
class DeviceLink;
class Transport;
}  // namespace beltnav::device

namespace beltnav::app {

class Workstation : public QObject {
    Q_OBJECT
  public:
    struct Options {
        QString port;  ///< serial path to open at start; empty: auto
        bool force_virtual = false;
        QString replay;                             ///< recording to replay at start
        QString page;                               ///< "calibrate" or "walk"
        widgets::CalibrationWizardSettings wizard;  ///< capture durations (tests shorten them)
    };

    explicit Workstation(const Options& options, QObject* parent = nullptr);
    ~Workstation() override;

    void show();
    widgets::MainWindow* window() const { return window_.get(); }
    /// Grabs the main window into a PNG; false when the file cannot be written.
    bool saveScreenshot(const QString& path) const;

    device::DeviceLink* link() const { return link_.get(); }
    device::Transport* transport() const { return transport_.get(); }
    const core::Calibration& calibration() const { return calibration_; }
    void setCalibration(const core::Calibration& calibration);
    /// The calibration file in effect (parameters plus device, operator and quality).
    const device::CalibrationFile& calibrationFile() const { return calibration_file_; }
    void setCalibrationFile(const device::CalibrationFile& file);

    /// Replaces the transport (the link keeps its session) and opens it. Tests hand in their
    /// own transports (e.g. a virtual module running faster than real time).
    void useTransport(std::unique_ptr<device::Transport> transport);
    /// Connects to `port`: widgets::ConnectionPanel::virtualPort() or a serial path. Keeps
    /// the choice in QSettings for the next start.
    void connectTo(const QString& port);
    void disconnectLink();
    /// Imports a calibration file; on any problem the calibration in effect is kept and
    /// false returned with the reason.
    bool importCalibrationFrom(const QString& path, QString* error = nullptr);

    widgets::ConnectionPanel* connectionPanel() const { return connection_panel_; }
    widgets::CalibrationWizard* calibrationWizard() const { return wizard_; }
    int calibrationPageIndex() const { return calibrate_page_; }

  signals:
    void calibrationChanged(const beltnav::core::Calibration& calibration);
    void transportChanged(beltnav::device::Transport* transport);

  private:
    void updateLinkStatus();
    void refreshPorts();
    void importCalibration();
    void exportCalibration();

    Options options_;
    std::unique_ptr<widgets::MainWindow> window_;
    std::unique_ptr<device::DeviceLink> link_;
    std::unique_ptr<device::Transport> transport_;
    core::Calibration calibration_;
    device::CalibrationFile calibration_file_;
    widgets::ConnectionPanel* connection_panel_ = nullptr;
    widgets::CalibrationWizard* wizard_ = nullptr;
    int calibrate_page_ = -1;
};

}  // namespace beltnav::app
