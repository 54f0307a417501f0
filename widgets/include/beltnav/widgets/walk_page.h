// The Walk page: session controls and live figures on the left; the live plots above the floor
// plan on the right. It owns the LiveProcessor and WalkSession (device/) and only arranges and
// connects views; on the virtual module it can run a walking scenario as a demo.
#pragma once

#include <QDateTime>
#include <QString>
#include <QTimer>
#include <QWidget>
#include <map>
#include <optional>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/step_length.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/truth.h"
#include "beltnav/device/walker_profile.h"
#include "beltnav/widgets/floor_plan_view.h"

class QCheckBox;
class QComboBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QSplitter;

namespace beltnav::device {
class DeviceLink;
class LiveProcessor;
class Transport;
class WalkSession;
struct StandCheck;
class VirtualTransport;
struct ImuImportReport;
}  // namespace beltnav::device

namespace beltnav::widgets {

class FloorPlanView;
class LivePlots;
class ReplayBar;
class WalkFigures;

class WalkPage : public QWidget {
    Q_OBJECT
  public:
    explicit WalkPage(device::DeviceLink* link, QWidget* parent = nullptr);
    ~WalkPage() override;

    device::LiveProcessor* processor() const { return processor_; }
    device::WalkSession* session() const { return session_; }
    LivePlots* plots() const { return plots_; }
    FloorPlanView* floorPlan() const { return floor_plan_; }
    WalkFigures* figures() const { return figures_; }
    ReplayBar* replayBar() const { return replay_bar_; }

  public slots:
    /// The calibration in effect for the live link. A recording made on the page stores it
    /// in its header, so a replay or `beltnav-cli track` of the file uses what was in effect.
    void setCalibrationFile(const beltnav::device::CalibrationFile& file);
    /// The link's transport changed: the demo needs a virtual module.
    void setTransport(beltnav::device::Transport* transport);

  public:
    /// Starts a live walk (a finished replay ends first). Refused while a walk or a replay
    /// runs: F5 in the middle of a walk would have thrown it away and split its recording.
    void startWalk();
    /// Stops the live walk. Refused during a replay, which its own bar stops.
    void stopWalk();
    /// Records the link to `path` while walking (plan alignment saved beside it).
    bool startRecording(const QString& path, QString* error = nullptr);
    void stopRecording();
    /// The "Record to disk while walking" box (and Ctrl+R): on during a live walk starts a
    /// recording at once, off stops the one running.
    void setRecordWhileWalking(bool on);
    /// What a replay borrows for itself: a bundled example's unit calibration, walker and
    /// plan. The operator's own come back when the replay stops, and none of it is saved.
    struct ReplayOverrides {
        std::optional<device::CalibrationFile> calibration;  ///< for a recording without one
        std::optional<device::WalkerProfile> walker;         ///< step length during the replay
        std::optional<PlanAlignment> plan;  ///< plan under it (else NAME.plan.json)
    };
    /// Replays a recording through the pipeline; a NAME.truth.json beside it becomes the
    /// true-path overlay, a NAME.plan.json the plan alignment for the replay. A .csv walk of
    /// another IMU is imported into the cache first (device::importCsvAsRecording; a long
    /// import shows a progress dialog that can cancel it; what crashed imports left in the
    /// cache an hour or more ago is removed first). False with a message, and nothing
    /// changed, when the import fails or is cancelled; past the import, a live walk is
    /// stopped (its recording closed) before the replay starts or its file is refused.
    bool startReplay(const QString& path, double speed, QString* error = nullptr,
                     const ReplayOverrides& overrides = {});
    /// Ends a replay: back to the live link, the operator's plan, walker and calibration.
    void stopReplay();
    /// Runs a walking scenario on the virtual module (after a fresh walk start).
    bool runDemo(QString* error = nullptr);

    void setTruth(const std::optional<device::Truth>& truth);
    const std::optional<device::Truth>& truth() const { return truth_; }
    /// RMS position error of the drawn steps against the truth (NaN without one).
    double rmsErrorAgainstTruth() const;

    /// A walk is on screen: one under way, one ended by Stop (its figures kept), or a replay.
    /// Otherwise (before the first walk, after a replay's Stop) the processor runs on the live
    /// samples for the plots only, and the Walk box, the path CSV and the report have no walk.
    bool hasWalk() const;
    /// The path CSV of the walk on screen; false with `error` when there is none (hasWalk()).
    bool exportPath(const QString& path, QString* error = nullptr) const;
    /// The walk report (HTML) and its three figures beside it (PATH-plan.png, -steps.png,
    /// -signals.png), each saved whole. False with `error` set when there is no walk
    /// (hasWalk()) or any of them cannot be written; the report is then not written either.
    bool exportReport(const QString& path, QString* error = nullptr);
    /// The report's Calibration row: the calibration in effect and where it came from.
    QString calibrationText() const;

    const device::WalkerProfile& profile() const { return profile_; }
    void setProfile(const device::WalkerProfile& profile);

    /// How long a CSV import runs before its progress dialog shows, in ms (default 400: an
    /// hour of 100 Hz data imports in about 0.3 s, and a dialog that flashes is noise).
    void setImportDialogDelay(int delay_ms) { import_dialog_delay_ms_ = delay_ms; }

  signals:
    void activity(const QString& text);
    /// The calibration the live link is corrected with changed: set from outside, or
    /// borrowed by the demo (processor()->liveCalibrationFile()).
    void liveCalibrationChanged();
    void recordWhileWalkingChanged(bool on);
    /// Whether Start walk and Stop can act now (the buttons' state, for the menu's actions).
    void walkControlsChanged(bool can_start, bool can_stop);

  private:
    QString noWalkText() const;
    /// "Walk stopped: N steps, D m" on the status line.
    void announceStop();
    QGroupBox* buildSessionBox();
    QString standText(const device::StandCheck& check) const;
    QGroupBox* buildWalkerBox();
    QGroupBox* buildDemoBox();
    QGroupBox* buildExportBox();
    QWidget* buildPlanBar();
    void updateFigures();
    void loadProfiles();
    void saveProfiles();
    void applyStart();
    void openRecordingDialog();
    void recordLiveWalk();  ///< starts a recording named by the time (recordings folder)
    void beginWalk();       ///< startWalk() without its refusal (the demo restarts the walk)
    void onRecordToggled(bool on);
    void restoreLivePlan();  ///< gives back the plan a replay borrowed (if any); applyStart()
    /// device::importCsvAsRecording on a worker thread, this thread's events still served
    /// (the window repaints, the link keeps delivering); after setImportDialogDelay() (0.4 s) a
    /// progress dialog that
    /// can cancel it (`cancelled` says so, and nothing is left at `recording_path`).
    bool importCsv(const QString& csv_path, const QString& recording_path,
                   device::ImuImportReport* report, QString* error, bool* cancelled);
    /// Removes the `*.bnrec.part` in `dir` unchanged for kStaleImportAge_s: imports that a
    /// crash cut short (an import still running writes its file continuously).
    void sweepStaleImports(const QString& dir);
    static constexpr qint64 kStaleImportAge_s = 3600;
    void knownDistance();
    void editProfile();
    void pickScale(QPointF a, QPointF b);

    device::DeviceLink* link_;
    device::LiveProcessor* processor_ = nullptr;
    device::WalkSession* session_ = nullptr;
    device::VirtualTransport* virtual_ = nullptr;
    LivePlots* plots_ = nullptr;
    FloorPlanView* floor_plan_ = nullptr;
    WalkFigures* figures_ = nullptr;
    ReplayBar* replay_bar_ = nullptr;
    QPushButton* start_button_ = nullptr;
    QPushButton* stop_button_ = nullptr;
    QCheckBox* record_check_ = nullptr;
    QComboBox* profile_combo_ = nullptr;
    QLabel* replay_walker_ = nullptr;  ///< the walker a replay brought, while it plays
    QComboBox* demo_combo_ = nullptr;
    QPushButton* demo_button_ = nullptr;
    QGroupBox* demo_box_ = nullptr;
    QTimer figures_timer_;
    std::optional<device::Truth> truth_;
    QString walk_walker_;                 ///< the walker whose model the walk on screen uses
    bool truth_from_walk_start_ = false;  ///< truth time 0 = the walk's first sample (demo)
    device::WalkerProfileList profiles_;
    device::WalkerProfile profile_;
    /// Known-distance walks fitted this session, per walker (by profile name).
    std::map<QString, std::vector<core::KnownDistanceWalk>> known_walks_;
    QString source_;
    QDateTime session_started_;               ///< the last Start walk or replay, for the report
    QString live_source_;                     ///< the link's transport, for reports of live walks
    std::optional<PlanAlignment> live_plan_;  ///< the operator's plan while a replay borrows one
    /// The live calibration before the demo borrowed the virtual unit's: back when the link
    /// goes to a module that is not the virtual one.
    std::optional<device::CalibrationFile> before_demo_;
    /// The live link's counters when the walk started (none before a live walk): the report
    /// counts the walk's losses from them.
    std::optional<device::LinkHealth> link_at_start_;
    std::optional<device::LinkHealth> link_at_stop_;  ///< and when it stopped
    bool announce_stop_ = false;     ///< Stop was pressed; announceStop() once the intake holds
    bool replay_cancelled_ = false;  ///< the last startReplay() ended in a cancelled import
    int import_dialog_delay_ms_ = 400;
};

}  // namespace beltnav::widgets

namespace beltnav::widgets {
class MainWindow;
}
namespace beltnav::app {
/// Creates the walk page, adds it to `window` and wires it to the workstation (its
/// calibrationFileChanged and transportChanged signals) and the window's walk menu actions.
/// `replay`: a recording to replay at start. Called from Workstation's walk page block.
QWidget* installWalkPage(widgets::MainWindow* window, device::DeviceLink* link,
                         QObject* workstation, const device::CalibrationFile& calibration,
                         const QString& replay);
}  // namespace beltnav::app
