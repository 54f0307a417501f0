// The guided calibration page: one page per step (temperature, six poses, rate table,
// results, verify, save), any step can be redone. The capture logic is
// device::CalibrationCapture; this view feeds it the link's samples on a ~30 Hz timer, shows
// its state, and on the virtual module places the module for the operator (SimCommands).
#pragma once

#include <QAbstractItemView>
#include <QDateTime>
#include <QWidget>
#include <deque>
#include <optional>
#include <vector>

#include "beltnav/device/calibration_capture.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/sim_commands.h"

class QCustomPlot;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QHBoxLayout;
class QPushButton;
class QDoubleSpinBox;
class QStackedWidget;
class QTableWidget;
class QTextBrowser;
class QTimer;

namespace beltnav::widgets {

class PosePicture;
class StillnessMeter;

struct CalibrationWizardSettings {
    device::CalibrationCaptureSettings capture;
    double warmup_duration_s = 1200.0;  ///< default of the temperature step
    // What the wizard asks of the virtual module's warm-up.
    double sim_ambient_degc = 22.0;
    double sim_operating_degc = 35.0;
    double sim_time_constant_s = 600.0;
    int refresh_ms = 33;  ///< UI and capture pump period
};

class CalibrationWizard : public QWidget {
    Q_OBJECT
  public:
    enum Step { kTemperature, kPoses, kRateTable, kResults, kVerify, kSave, kStepCount };

    explicit CalibrationWizard(const CalibrationWizardSettings& settings = {},
                               QWidget* parent = nullptr);
    ~CalibrationWizard() override;

    /// The link observed (not owned). `is_virtual`: the wizard places the module itself.
    void setLink(device::DeviceLink* link, bool is_virtual);
    /// The calibration in effect before this session (for the difference).
    void setPreviousCalibration(const device::CalibrationFile& file);

    void showStep(int step);
    int currentStep() const;
    QWidget* page(int step) const;

    // Operator actions (the buttons call these; tests may too). A capture started here replaces
    // a running one; the buttons that start one are disabled while another runs, and each
    // capture page has a Cancel button instead.
    void startTemperature();
    void stopTemperature();
    void skipTemperature();
    void capturePose(int pose);
    /// Virtual module: every pose not captured yet, in turn. Hardware: the detected pose.
    void captureAllPoses();
    void captureRest();
    void captureRate(int step);
    /// Rest, then every step of the table, in turn.
    void runRateTable();
    void computeResults();
    void verifyPose(int pose);
    void verifyAllPoses();
    /// Stops the running capture and its queue, keeping what earlier captures took (a warm-up
    /// keeps its blocks so far, as Stop and accept does).
    void cancelRun();
    bool exportTo(const QString& path, QString* error);
    bool saveReport(const QString& path, QString* error);
    void storeOnDevice();
    /// Makes the new calibration the one in effect (calibrationAccepted).
    void applyCalibration();

    device::CalibrationCapture& capture() { return capture_; }
    const std::optional<device::CalibrationSolution>& solution() const { return solution_; }
    /// The file the Save step writes (valid once results exist).
    device::CalibrationFile resultFile() const;
    /// True while a capture or a queue of them runs.
    bool busy() const;
    /// The module the captures so far came from (its DeviceInfo, kept when the first capture
    /// starts); nullopt before any, and after startOver().
    const std::optional<device::DeviceInfo>& unit() const { return unit_; }
    /// True while the connected module is another than unit(): a running capture is
    /// cancelled, nothing can be captured or stored, and a banner offers startOver().
    bool unitMismatch() const;
    /// Discards every capture and result of this session (to calibrate the module now
    /// connected instead).
    void startOver();
    /// The status line of a step's page ("refused: motion ..."), for tests.
    QString statusText(int step) const;
    QTableWidget* rateTable() const { return rate_table_; }
    QLineEdit* operatorEdit() const { return operator_edit_; }
    QDoubleSpinBox* warmupMinutes() const { return warmup_minutes_; }

  signals:
    void calibrationAccepted(const beltnav::device::CalibrationFile& file);
    void activity(const QString& text);
    /// The Save page's "Export file and report…": the owner asks where (File ▸ Export
    /// Calibration does the same) and calls exportTo() and saveReport().
    void exportRequested();

  private:
    struct Job {
        device::CaptureKind kind = device::CaptureKind::None;
        int target = -1;
    };

    QWidget* buildTemperaturePage();
    QWidget* buildPosesPage();
    QWidget* buildRatePage();
    QWidget* buildResultsPage();
    QWidget* buildVerifyPage();
    QWidget* buildSavePage();
    void pump();
    void showIdleProgress();
    void refresh();
    /// Enables what applies now: starters while idle, Stop and Cancel while their capture runs.
    void updateButtons();
    void checkUnit();
    static int stepOf(device::CaptureKind kind);
    /// The step's progress bar with its Cancel button beside it.
    QHBoxLayout* progressRow(int step, QWidget* page);
    void startJob(const Job& job);
    void jobEnded();
    /// The Verify page's status after a pose: its figures, or which limit it is over and what
    /// to do; once all six are in, how many hold.
    void showVerifyStatus(const QString& pose);
    /// " The earlier … capture is kept." when the job that just ended replaced nothing.
    QString keptNote() const;
    /// The table into the capture's plan; false (with the row named on the page) when a row
    /// is not a usable step.
    bool readRateTable();
    void fillRateTable();
    void sendSim(const device::SimCommandMessage& command);
    void placeForJob(const Job& job);
    void updateTemperaturePlot();
    void updateResults();
    void setStatus(int step, const QString& text, bool error = false);

    CalibrationWizardSettings settings_;
    device::CalibrationCapture capture_;
    device::DeviceLink* link_ = nullptr;
    bool virtual_ = false;
    std::size_t next_sample_ = 0;
    int seen_finished_ = 0;
    std::deque<Job> queue_;
    Job running_;
    std::optional<device::CalibrationSolution> solution_;
    QDateTime computed_utc_;  ///< when solution_ was computed (whole seconds)
    bool storing_ = false;    ///< a Store on the device awaits the module's answer
    std::optional<device::DeviceInfo> unit_;
    QWidget* unit_banner_ = nullptr;
    QLabel* unit_label_ = nullptr;
    device::CalibrationFile previous_;
    QTimer* timer_ = nullptr;

    QListWidget* steps_ = nullptr;
    QStackedWidget* stack_ = nullptr;
    QPushButton* back_ = nullptr;
    QPushButton* next_ = nullptr;
    QLabel* status_[kStepCount] = {};
    QProgressBar* progress_[kStepCount] = {};

    // Temperature.
    QDoubleSpinBox* warmup_minutes_ = nullptr;
    QLabel* temperature_live_ = nullptr;
    QLabel* temperature_warning_ = nullptr;
    QCustomPlot* temperature_plot_ = nullptr;
    std::size_t plotted_blocks_ = 0;
    // Poses.
    PosePicture* pictures_[6] = {};
    QLabel* pose_labels_[6] = {};
    StillnessMeter* meter_ = nullptr;
    QLabel* detected_label_ = nullptr;
    // Rate table.
    QTableWidget* rate_table_ = nullptr;
    std::vector<QPushButton*> rate_edit_buttons_;  ///< add, remove, defaults
    QPushButton* capture_all_ = nullptr;           ///< "Capture remaining poses"
    std::vector<QPushButton*> start_buttons_;      ///< start a capture, compute, store
    QPushButton* stop_temperature_ = nullptr;
    QPushButton* cancel_buttons_[kStepCount] = {};  ///< per step; null where there is none
    QAbstractItemView::EditTriggers rate_edit_triggers_;
    QLabel* rest_label_ = nullptr;
    // Results.
    QTextBrowser* results_view_ = nullptr;
    QLabel* verdict_label_ = nullptr;
    // Verify.
    QTableWidget* verify_table_ = nullptr;
    QLabel* verify_live_ = nullptr;
    // Save.
    QLineEdit* operator_edit_ = nullptr;
    QLabel* save_summary_ = nullptr;
    /// What has been done with this result, one line each, so a later action does not hide
    /// an earlier one (the status line shows only the last).
    struct SaveRecord {
        bool applied = false;
        QString stored;    ///< what the module confirmed, empty until it did
        QString exported;  ///< file names, in order
        QString report;
    };
    SaveRecord saved_;
    QLabel* saved_label_ = nullptr;
    void showSaveRecord();
};

}  // namespace beltnav::widgets
