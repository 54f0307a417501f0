// A walking session around a LiveProcessor: start (fresh pipeline and the initial stand's
// countdown, timed by sample time so replays count down the same), stop, and recording the
// link's frames to disk while walking. Also simulates a scenario straight into a recording,
// for demos and tests that must run faster than real time.
#pragma once

#include <QObject>
#include <QString>
#include <QTimer>
#include <cstdint>
#include <memory>

#include "beltnav/device/recording.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"

namespace beltnav::device {

class DeviceLink;
class LiveProcessor;

enum class WalkState {
    kIdle,       ///< no walk yet (the processor still shows the live signals)
    kCountdown,  ///< standing still for the heading alignment
    kWalking,
    kStopped,
};
const char* toString(WalkState state);

struct WalkSessionSettings {
    /// The initial stand (s): the heading estimator's alignment (paper: 5 s).
    double stand_s = 5.0;
    /// Wall time (ms) stop() waits for the samples that finish the walk's last step before it
    /// holds without it: longer than the most sample time finishing takes (3 s by default).
    int finish_timeout_ms = 5000;
    /// A gyro bias larger than this (°/s) measured at the stand is reported (StandCheck). A
    /// calibrated ITG3200 keeps well under 1 °/s and the simulator's uncalibrated units 1-3 °/s,
    /// so more is most likely a steady turn during the stand (a swivel chair, a turntable):
    /// the alignment cannot tell it from bias, and the heading would drift at that rate all walk.
    double max_stand_bias_dps = 5.0;
};

/// What the initial stand gave the heading, judged when the countdown ends.
struct StandCheck {
    bool judged = false;         ///< the countdown of this walk has ended
    bool bias_measured = false;  ///< a still spell of the ZARU's stationary time set the bias
    double bias_dps = 0.0;       ///< |b| (°/s) as measured, 0 when not
    bool bias_large = false;     ///< bias_dps above WalkSessionSettings::max_stand_bias_dps
};

class WalkSession : public QObject {
    Q_OBJECT
  public:
    WalkSession(LiveProcessor* processor, const WalkSessionSettings& settings = {},
                QObject* parent = nullptr);
    ~WalkSession() override;

    /// Resets the processor and starts the countdown (a recording still open is closed).
    void start();
    /// Ends the walk: the processor finishes the step under way and then holds
    /// (LiveProcessor::finishWalk()), so the walk keeps its last step and takes nothing of
    /// what the walker does after Stop. A recording goes on until then, so that its replay
    /// ends as the walk did; if no sample comes to finish it (the link went down), the hold
    /// comes after finish_timeout_ms of wall time without the open step.
    void stop();
    /// Ends the walk at once and closes the recording, the step under way dropped (also one
    /// Stop left finishing): what switching to another port asks for, where that step's end
    /// would come from another module.
    void endNow();
    WalkState state() const { return state_; }
    /// A walk is under way: counting down or walking (what Stop can end).
    bool running() const {
        return state_ == WalkState::kCountdown || state_ == WalkState::kWalking;
    }
    /// Seconds of the stand still to go (0 once walking). The stand is counted in sample time
    /// since the last hole in the samples (a dropped link, see LiveProcessorDiagnostics::
    /// time_gaps): the filters restart across a hole, so a stand broken by one starts again
    /// once samples come back (standRestarted).
    double countdown_s() const;
    /// The whole stand (s), as the operator is told to stand (WalkSessionSettings::stand_s).
    double stand_s() const { return settings_.stand_s; }
    /// Sample time since start() (s).
    double elapsed_s() const;
    /// The stand of the walk under way or last walked; judged once it is walking.
    const StandCheck& standCheck() const { return stand_check_; }

    /// Records every good frame of `link` to `path` until stopRecording() or stop(), or a
    /// write fails (recordingFailed; the file keeps what was written).
    bool startRecording(DeviceLink* link, const QString& path, const RecordingHeader& header,
                        QString* error = nullptr);
    void stopRecording();
    bool recording() const { return writer_ != nullptr && writer_->isOpen(); }
    QString recordingPath() const { return recording_path_; }
    const RecordingWriter* writer() const { return writer_.get(); }

  signals:
    void stateChanged(beltnav::device::WalkState state);
    /// The recording to `path` stopped because a write failed; the walk goes on.
    void recordingFailed(const QString& path, const QString& reason);
    /// Another module's DeviceInfo came in during the walk (LiveProcessor::moduleChanged):
    /// the walk ended at once (state Stopped, the processor held, the recording closed), with
    /// the first module's steps and path kept; `recording_closed`: it was being recorded.
    /// Outside a walk the processor starts afresh on the new module instead, with no signal.
    void walkEndedByModuleChange(std::uint32_t from_serial, std::uint32_t to_serial,
                                 bool recording_closed);
    /// The samples came back after a hole of `gap_s` (s) during the countdown: the stand
    /// starts again from their return.
    void standRestarted(double gap_s);

  private:
    void onModuleChanged(std::uint32_t from_serial, std::uint32_t to_serial);
    void onProcessed();
    void setState(WalkState state);

    LiveProcessor* processor_;
    WalkSessionSettings settings_;
    WalkState state_ = WalkState::kIdle;
    /// Sample time since start() (s) at which the stand began: 0, or the end of the last hole.
    double stand_from_s_ = 0.0;
    std::int64_t gaps_seen_ = 0;  ///< the processor's time_gaps when the stand began
    StandCheck stand_check_;
    double gap_s_seen_ = 0.0;  ///< and its time_gap_s (s)
    std::unique_ptr<RecordingWriter> writer_;
    DeviceLink* recorded_link_ = nullptr;
    QString recording_path_;
    QMetaObject::Connection recording_failed_;
    QTimer* finish_timer_ = nullptr;
};

/// Simulates `scenario` into a recording at `path` (DeviceInfo, then every sample frame, the
/// device clock = scenario time), returning its truth. False with a message on failure.
/// Body position of a truth trajectory at `t_s` (truth time), linear between its points.
Eigen::Vector2d truthPositionAt(const Truth& truth, double t_s);
/// RMS of |estimated − true| over the steps the processor keeps, each at its step time
/// (session time + `truth_offset_s` = truth time). NaN without steps or trajectory.
double rmsPositionError_m(const LiveProcessor& processor, const Truth& truth,
                          double truth_offset_s = 0.0);

bool recordScenario(const Scenario& scenario, const QString& path, Truth* truth = nullptr,
                    QString* error = nullptr, const RecordingHeader& header = {});

}  // namespace beltnav::device
