// Workstation: builds the main window and its views and wires them to the device link, the
// virtual module and the PDR pipeline. The only place that knows every part of the program.
#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "beltnav/core/calibration.h"

namespace beltnav::widgets {
class MainWindow;
}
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
        QString replay;  ///< recording to replay at start
        QString page;    ///< "calibrate" or "walk"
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

  signals:
    void calibrationChanged(const beltnav::core::Calibration& calibration);
    void transportChanged(beltnav::device::Transport* transport);

  private:
    /// Replaces the transport (the link keeps its session) and opens it.
    void useTransport(std::unique_ptr<device::Transport> transport);
    void updateLinkStatus();

    Options options_;
    std::unique_ptr<widgets::MainWindow> window_;
    std::unique_ptr<device::DeviceLink> link_;
    std::unique_ptr<device::Transport> transport_;
    core::Calibration calibration_;
};

}  // namespace beltnav::app
