// Live processing of a session for the walk views: raw samples from a DeviceLink (live or a
// replayed recording) are calibrated, run through core::Pipeline, and what the plots and the
// floor plan draw is kept in bounded rings (the recording itself goes to disk, not here).
#pragma once

#include <QObject>
#include <QString>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/pipeline.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"

namespace beltnav::device {

class ReplayTransport;

/// Fixed-capacity ring: push never allocates; the oldest element is dropped when full.
/// Elements are addressed by their sequence number (0 = first ever pushed) so a view can
/// ask for what arrived since it last looked.
template <typename T>
class RingBuffer {
  public:
    explicit RingBuffer(std::size_t capacity = 1) : data_(capacity > 0 ? capacity : 1) {}
    void clear() {
        begin_ = 0;
        end_ = 0;
    }
    void push(const T& value) {
        data_[end_ % data_.size()] = value;
        ++end_;
        if (end_ - begin_ > data_.size())
            ++begin_;
    }
    std::size_t capacity() const { return data_.size(); }
    std::size_t size() const { return static_cast<std::size_t>(end_ - begin_); }
    bool empty() const { return end_ == begin_; }
    /// Sequence number of the oldest element kept, and one past the newest.
    std::uint64_t beginSeq() const { return begin_; }
    std::uint64_t endSeq() const { return end_; }
    /// Element by sequence number, beginSeq() <= seq < endSeq().
    const T& at(std::uint64_t seq) const { return data_[seq % data_.size()]; }
    const T& back() const { return at(end_ - 1); }

  private:
    std::vector<T> data_;
    std::uint64_t begin_ = 0;
    std::uint64_t end_ = 0;
};

/// What the plots draw for one sample.
struct LiveSample {
    double t_s = 0.0;        ///< session time (s)
    double arrival_s = 0.0;  ///< host time the sample was decoded (s since the link began)
    double raw_a3d_mps2 = 0.0;
    /// Step detector internals; NaN while the mounting is still being found (the detector
    /// sees the stand only when it is replayed, see core::Pipeline).
    double filtered_a3d_mps2 = core::kNaN;
    double zero_level_mps2 = core::kNaN;
    double max_threshold_mps2 = core::kNaN;
    double min_threshold_mps2 = core::kNaN;
    double rate3d_radps = 0.0;           ///< ω3D, bias-corrected
    bool stationary = false;             ///< zero-angular-rate update active
    double heading_rad = 0.0;            ///< current ψ, wrapped
    double heading_unwrapped_rad = 0.0;  ///< ψ continuous through full turns (for plots)
};

/// The filtered a3D over one stretch of the walk, its lowest and highest value: the whole
/// walk at a glance, where the sample ring holds only the last minutes.
struct A3dEnvelopeBin {
    double t_s = 0.0;  ///< start of the stretch (session time, s)
    double min_mps2 = core::kNaN;
    double max_mps2 = core::kNaN;
};

/// One step as the views show it: the pipeline's step and the zero level it crossed.
struct LiveStep {
    core::PdrStep step;
    double zero_level_mps2 = core::kNaN;
};

struct LiveProcessorSettings {
    core::PipelineSettings pipeline;
    /// Samples kept for the plots (s of history at max_rate_hz): covers the longest rolling
    /// window (60 s) twice.
    double history_s = 120.0;
    double max_rate_hz = 200.0;
    /// Steps kept for the markers and the floor plan (~90 min of walking).
    std::size_t max_steps = 10000;
    /// Steps the cadence is averaged over.
    int cadence_steps = 6;
    /// The a3D envelope's stretch (s) and how many are kept (0.5 s × 10800: 90 min, as the
    /// steps).
    double envelope_bin_s = 0.5;
    std::size_t max_envelope_bins = 10800;
};

struct LiveProcessorDiagnostics {
    std::uint64_t samples = 0;  ///< processed since reset()
    std::uint64_t steps = 0;
    double first_t_s = core::kNaN;  ///< first sample since reset()
    double last_t_s = core::kNaN;
    double elapsed_s = 0.0;  ///< last − first
    /// The rate the pipeline's step detector counts its moving average at (Hz), and that
    /// moving average's length in samples.
    double sample_rate_hz = 0.0;
    int moving_average_samples = 0;
    double distance_m = 0.0;
    double cadence_spm = 0.0;  ///< steps per minute over the last cadence_steps periods
    double last_step_length_m = core::kNaN;
    double heading_rad = 0.0;
    /// How far the walker has turned since the walk began, continuous (counter-clockwise
    /// positive): a rectangle walked round once is +360°, where heading_rad is back near its
    /// start.
    double turned_rad = 0.0;
    double x_m = 0.0;
    double y_m = 0.0;
    /// Holes in the samples where the filters restarted (core::PipelineDiagnostics): the
    /// steps and turns in them are missing from the path.
    std::int64_t time_gaps = 0;
    double time_gap_s = 0.0;
    double longest_gap_s = 0.0;
    double gap_threshold_s = 0.5;  ///< what counts as a gap: the attitude filter's max_dt_s
    bool mounting_known = false;
    bool stationary = false;
    std::size_t buffered_samples = 0;
    std::size_t sample_capacity = 0;
    bool replaying = false;
    double replay_position_s = 0.0;
    double replay_duration_s = 0.0;
    /// The walk's intake has ended (LiveProcessor::finishWalk(), hold()): the samples that
    /// arrived since are counted here and not processed.
    bool held = false;
    std::uint64_t held_samples = 0;
};

class LiveProcessor : public QObject {
    Q_OBJECT
  public:
    explicit LiveProcessor(const LiveProcessorSettings& settings = {}, QObject* parent = nullptr);
    ~LiveProcessor() override;

    /// New settings; resets.
    void setSettings(const LiveProcessorSettings& settings);
    const LiveProcessorSettings& settings() const { return settings_; }
    /// The calibration for the live link, applied to every raw sample from now on; during a
    /// replay that brought its own, from the replay's end on. The file's other fields (module,
    /// date, operator) are kept so that reports and recordings can name it.
    void setCalibrationFile(const CalibrationFile& file);
    /// setCalibrationFile() with nothing known about the calibration but its parameters.
    void setCalibration(const core::Calibration& calibration);
    /// The calibration in effect (a replay's own while it runs).
    const core::Calibration& calibration() const { return calibration_.calibration; }
    /// It, with what is known about it.
    const CalibrationFile& calibrationFile() const { return calibration_; }
    /// Where the calibration in effect came from.
    enum class CalibrationSource {
        kLive,       ///< setCalibrationFile(): the live link's (also during a replay without one)
        kRecording,  ///< stored in the replayed recording's header
        kFallback,   ///< the `fallback` startReplay() was given for a recording without one
    };
    CalibrationSource calibrationSource() const { return calibration_source_; }
    /// The live link's calibration, the one in effect again once a replay ends: what a
    /// recording of the live link is corrected with.
    const CalibrationFile& liveCalibrationFile() const {
        return live_calibration_ ? *live_calibration_ : calibration_;
    }
    /// Start point and initial heading in the nav frame (the floor plan's alignment);
    /// takes effect at the next reset().
    void setStart(double x0_m, double y0_m, double heading_rad);
    void setStepLength(const core::StepLengthSettings& step_length);

    /// Processes the samples of `link` (not owned; null detaches). Ends a replay.
    void attach(DeviceLink* link);
    DeviceLink* attachedLink() const { return link_; }
    /// A new walk: fresh pipeline, empty rings. The pipeline's step detector is set to the
    /// source's rate (sampleRate_hz()).
    void reset();
    /// The rate the samples come at (Hz): the last DeviceInfo's (the live link's, or during a
    /// replay the last one read from the recording), else a replay's rate (its header's, or
    /// measured from its device times where the header gives none), else the
    /// settings' step-detector rate (100 Hz by default). When a DeviceInfo names another rate
    /// than the pipeline's (a module set to 200 Hz, live or recorded), the pipeline takes it
    /// (core::Pipeline::setSampleRate) and the walk goes on: its samples, steps and path are
    /// kept.
    double sampleRate_hz() const;

    /// Ends the walk (Stop): the step open at the last sample (its heel strike before now) is
    /// still finished, by the next rise or the end-of-walk timeout, so the walker's last step
    /// counts; then the intake holds (walkEnded). A step that begins after now never joins,
    /// nor does a sample after the hold: the steps, path, plots and figures stay as they were
    /// until reset(). At most the step detector's max_step_period_s + end_of_walk_timeout_s of
    /// sample time is taken after now; without a step open, or before the mounting is known,
    /// it holds at once.
    void finishWalk();
    /// Holds at once (walkEnded), the open step dropped: another module's samples are coming.
    void hold();
    /// finishWalk() is taking its last samples.
    bool finishing() const { return intake_ == Intake::kFinishing; }
    /// The intake holds: samples are counted, not processed, until reset().
    bool held() const { return intake_ == Intake::kHeld; }
    /// The serial number of the module whose samples the walk holds: the attached link's
    /// DeviceInfo at reset(), or the first one after it. 0: not known yet.
    std::uint32_t moduleSerial() const { return module_serial_; }

    /// One raw sample; what attach() does for every sample of a batch.
    void processRaw(const core::RawSample& raw, double arrival_s);
    void processBatch(const std::vector<LinkSample>& batch);

    /// Replays a recording through the same chain at `speed` (1, 4, ..., 0 = as fast as the
    /// event loop goes), detached from the live link meanwhile. Uses the calibration stored in
    /// the recording's header when it has one, else `fallback` when given (e.g. the bundled
    /// examples' unit), else the one in effect. False with a message
    /// when the file cannot be read; what was running (the live walk, a replay) then goes on
    /// untouched. Stopping it (or attach()) goes back to the live link with the live
    /// calibration and a fresh pipeline: the replay's walk does not go on with live samples.
    bool startReplay(const QString& path, double speed, QString* error = nullptr,
                     const std::optional<CalibrationFile>& fallback = std::nullopt);
    /// The first half of startReplay(): reads `path` into a paused replay, touching nothing
    /// else. Null with a message when the file cannot be replayed (not a recording, no
    /// frames), so a caller can check the file before it ends what is running.
    static std::unique_ptr<ReplayTransport> openReplay(const QString& path, double speed,
                                                       QString* error = nullptr);
    /// The second half: replays what openReplay() opened (not null), ending a replay that
    /// runs.
    void startReplay(std::unique_ptr<ReplayTransport> replay,
                     const std::optional<CalibrationFile>& fallback = std::nullopt);
    void setReplaySpeed(double speed);
    void stopReplay();
    bool replaying() const { return replay_ != nullptr; }
    ReplayTransport* replayTransport() const { return replay_.get(); }
    /// The link a replay decodes through (null when not replaying): its counters and memory.
    const DeviceLink* replayLink() const { return replay_link_.get(); }

    const RingBuffer<LiveSample>& samples() const { return samples_; }
    const RingBuffer<LiveStep>& steps() const { return steps_; }
    /// The filtered a3D since reset(), one bin per envelope_bin_s (the last one still
    /// filling); stretches with no filtered value (the stand before the mounting is known)
    /// have no bin.
    std::vector<A3dEnvelopeBin> envelope() const;
    const core::Pipeline& pipeline() const { return *pipeline_; }
    LiveProcessorDiagnostics diagnostics() const;
    /// Time of the first sample since reset() (NaN before it): the walk's own time origin,
    /// which the live plots and the path export count from (cheap, unlike diagnostics()).
    double firstSampleTime_s() const { return first_t_s_; }

  signals:
    /// After each batch (views still redraw on their own timer).
    void processed();
    void stepsDetected(int count);
    void replayProgress(double position_s, double duration_s);
    void replayFinished();
    void resetDone();
    /// The intake holds (finishWalk() or hold()); emitted once per walk.
    void walkEnded();
    /// The attached link's DeviceInfo names another module than the one the samples since
    /// reset() came from (a module swapped behind the same port): its samples and the walk's
    /// would be one walk with two units' calibrations and mountings. Nothing is held or reset
    /// here; the WalkSession decides.
    void moduleChanged(std::uint32_t from_serial, std::uint32_t to_serial);

  private:
    enum class Intake { kOpen, kFinishing, kHeld };
    void endIntake();
    void connectLink(DeviceLink* link);
    void endReplay();

    LiveProcessorSettings settings_;
    CalibrationFile calibration_;
    CalibrationSource calibration_source_ = CalibrationSource::kLive;
    /// The live calibration, kept while a replay applies its own.
    std::optional<CalibrationFile> live_calibration_;
    std::unique_ptr<core::Pipeline> pipeline_;
    RingBuffer<LiveSample> samples_;
    RingBuffer<LiveStep> steps_;
    RingBuffer<A3dEnvelopeBin> envelope_;
    A3dEnvelopeBin open_bin_;       ///< the stretch being filled
    std::int64_t open_index_ = -1;  ///< its index from the first sample; -1: none yet
    DeviceLink* link_ = nullptr;
    QMetaObject::Connection link_connection_;
    QMetaObject::Connection info_connection_;
    std::unique_ptr<DeviceLink> replay_link_;
    std::unique_ptr<ReplayTransport> replay_;
    DeviceLink* live_link_before_replay_ = nullptr;
    std::uint64_t processed_ = 0;
    double first_t_s_ = core::kNaN;
    double last_t_s_ = core::kNaN;
    Intake intake_ = Intake::kOpen;
    double finish_at_t_s_ = core::kNaN;  ///< the last sample time when finishWalk() was called
    std::uint64_t held_samples_ = 0;
    std::uint32_t module_serial_ = 0;
};

}  // namespace beltnav::device
