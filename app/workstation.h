// Workstation: builds the main window and its views and wires them to the device link, the
// virtual module and the PDR pipeline. The only place that knows every part of the program.
#pragma once

#include <QObject>
#include <QString>
#include <QStringList>
#include <memory>

#include "beltnav/core/calibration.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/floor_plan_view.h"

namespace beltnav::widgets {
class MainWindow;
class ConnectionPanel;
class WalkPage;
class WelcomePanel;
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
        /// Show the welcome panel, unless the operator ticked "Don't show again". The program
        /// sets it (not under --screenshot); tests and other embedders get no panel.
        bool welcome = false;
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
    /// the choice in QSettings for the next start. Another port than the one in use while
    /// work runs (runningWork()) asks first, and ends that work when the operator goes on: a
    /// walk must not carry on recording from another module. The same port again (Reconnect)
    /// keeps the walk.
    void connectTo(const QString& port) { connectTo(port, true); }
    /// Closes the link; asks first while work runs, as connectTo() does.
    void disconnectLink();
    /// Imports a calibration file; on any problem the calibration in effect is kept and
    /// false returned with the reason.
    bool importCalibrationFrom(const QString& path, QString* error = nullptr);

    widgets::ConnectionPanel* connectionPanel() const { return connection_panel_; }
    widgets::CalibrationWizard* calibrationWizard() const { return wizard_; }
    int calibrationPageIndex() const { return calibrate_page_; }
    widgets::WalkPage* walkPage() const { return walk_page_; }

    /// Shows the welcome panel (Help > Welcome), whatever "Don't show again" says.
    void showWelcome();
    /// The welcome panel once shown, else nullptr.
    widgets::WelcomePanel* welcomePanel() const { return welcome_; }

    /// The folders searched for bundled examples (device::exampleDirectories()).
    const QStringList& exampleDirectories() const { return example_dirs_; }
    /// Opens a bundled example on the walk page: a recording is replayed (the simulated walks
    /// on the example floor plan, aligned), a floor plan is loaded. False with the reason.
    bool openExample(const QString& path, QString* error = nullptr);
    /// Opens docs/user-guide.md (installed or in the source tree) with the desktop's viewer.
    void openUserGuide();
    /// What would end if the window closed, the stream paused or the link went now ("A walk
    /// is running"): a recording, a live walk, a calibration capture. Empty when nothing runs.
    QStringList runningWork() const;

  signals:
    void calibrationChanged(const beltnav::core::Calibration& calibration);
    /// The same change with the file's provenance (created, operator, device, quality); it
    /// comes first.
    void calibrationFileChanged(const beltnav::device::CalibrationFile& file);
    void transportChanged(beltnav::device::Transport* transport);

  private:
    /// connectTo(); `remember`: the port is the operator's choice, kept for the next start.
    /// False for the virtual module standing in at start for a remembered port that is not
    /// present (an adapter unplugged, rfcomm not bound yet): the next start tries it again.
    void connectTo(const QString& port, bool remember);
    void updateLinkStatus();
    /// Whether the operator lets `action` ("Disconnecting") end the running work: true at
    /// once when nothing runs; after a Yes the walk is stopped (its recording closed) and a
    /// calibration capture cancelled.
    bool mayEndRunningWork(const QString& action);
    /// The operator chose another sample rate: the stream pauses, the module is set, and the
    /// stream goes on (the module refuses a rate while streaming). Refused while work runs.
    void setModuleRate(std::uint16_t rate_hz);
    /// Shows whether the calibration in effect was made for the connected module; with
    /// `announce`, a mismatch is also said on the activity line (a module just connected).
    void updateCalibrationMatch(bool announce);
    void refreshPorts();
    void importCalibration();
    void exportCalibration();
    void populateExampleMenu();
    void loadExamplePlan();
    widgets::PlanAlignment examplePlan() const;

    Options options_;
    std::unique_ptr<widgets::MainWindow> window_;
    std::unique_ptr<device::DeviceLink> link_;
    std::unique_ptr<device::Transport> transport_;
    QString linked_port_;  ///< the port of transport_ (ConnectionPanel::virtualPort() or a path)
    core::Calibration calibration_;
    device::CalibrationFile calibration_file_;
    widgets::ConnectionPanel* connection_panel_ = nullptr;
    widgets::CalibrationWizard* wizard_ = nullptr;
    int calibrate_page_ = -1;
    widgets::WalkPage* walk_page_ = nullptr;
    widgets::WelcomePanel* welcome_ = nullptr;
    QStringList example_dirs_;
    std::optional<std::uint16_t> requested_rate_hz_;  ///< asked for, not yet confirmed
    /// While useTransport() detaches the last port: what its module had not answered fails
    /// then, and is no news (the operator left it).
    bool leaving_port_ = false;
};

}  // namespace beltnav::app
