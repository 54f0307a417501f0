// The whole PDR chain per calibrated sample (paper Fig. 2): mounting → ZARU/gyro bias →
// attitude → heading → step detection → step length → dead reckoning.
//
// Frames as in mounting.h: body x forward, y left, z up; nav x, y horizontal, z up; ψ
// counter-clockwise from nav x; x += SL·cos ψ, y += SL·sin ψ at each step.
//
// Which heading a step uses: the pelvis yaws several degrees back and forth within a stride, so
// the instantaneous ψ at the zero crossing that completes a step sits near one extreme of that
// oscillation. By default a step uses the time-weighted mean of ψ over the step period (since
// the previous step, or at most max_step_period_s), which cancels the oscillation; the
// instantaneous value is kept as an option. The step detector's moving average delays its
// crossing times by (its window in samples − 1)/2 samples, so the heading averaged is delayed
// by as much (heading_delay_samples), keeping each step's window on its own true period; in
// a turn at 60 °/s the 70 ms of a 15-sample filter would otherwise lag every step by 4°.
//
// Deterministic: no clock, no randomness, fixed evaluation order; the same samples give
// bit-identical outputs. No allocation per sample except one path point and one step record
// per step (both reserved up front).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "beltnav/core/attitude_filter.h"
#include "beltnav/core/dead_reckoner.h"
#include "beltnav/core/heading_estimator.h"
#include "beltnav/core/mounting.h"
#include "beltnav/core/step_detector.h"
#include "beltnav/core/step_length.h"

namespace beltnav::core {

enum class MountingMode : std::uint8_t {
    kFixed,            ///< PipelineSettings::mounting as given
    kAutoAxisAligned,  ///< the axis-aligned mounting of the initial stand's up axis
    kAutoLevelled,     ///< the same plus the rotation that removes the stand's residual tilt
};

enum class StepHeadingMode : std::uint8_t {
    kStepAverage,  ///< time-weighted mean ψ over the step period (default)
    /// ψ at the sample that completes the step, the filter delay compensated: when the next
    /// step's rise passes the max threshold (some 20 ms after the crossing that ends the step),
    /// or, for a walk's last step, when the end-of-walk timeout flushes it (about 1 s later)
    kInstantaneous,
};

struct PipelineSettings {
    MountingMode mounting_mode = MountingMode::kAutoAxisAligned;
    Mounting mounting;  ///< used by kFixed
    /// Auto modes: the stand averaged to find up. Its samples are buffered and replayed
    /// through the chain once the mounting is known, so nothing of the start is lost.
    UpAxisDetectorSettings up_axis;
    /// Highest sample rate expected (Hz); sizes the replay buffer of the auto mounting
    /// (the detection ends early if the buffer fills).
    double max_rate_hz = 1000.0;
    AttitudeFilterSettings attitude;
    HeadingEstimatorSettings heading;
    StepDetectorSettings step_detector;
    StepLengthSettings step_length;
    DeadReckonerSettings dead_reckoner;
    StepHeadingMode step_heading = StepHeadingMode::kStepAverage;
    /// Longest step period (s): the heading average spans at most this long, and a step this
    /// long after the previous one starts a new walk (step period NaN for the length model).
    double max_step_period_s = 2.0;
    /// Delay (samples) of the heading used for the steps; −1: the step detector's group
    /// delay, (StepDetectorSettings::movingAverageSamples() − 1)/2. At most
    /// kMaxHeadingDelaySamples.
    int heading_delay_samples = -1;
    /// Largest believable reading, per axis: accelerometer (m/s²) and gyro (rad/s). A sample
    /// beyond either is skipped like a non-finite one (a garbled line of an imported file):
    /// one reading of 1e20 m/s² left the step detector silent for 40 s, and one of 1e300
    /// overflowed |a|² and set the gravity level to NaN for good. Defaults 1000 m/s² (about
    /// 100 g; the ADXL345 reads up to 16 g) and 100 rad/s (5700 °/s; the ITG3200 2000 °/s),
    /// far beyond what a belt-worn sensor reads, so no real sample is lost.
    double max_accel_mps2 = 1000.0;
    double max_rate_radps = 100.0;
};

inline constexpr int kMaxHeadingDelaySamples = 63;

/// One step of the dead-reckoned walk.
struct PdrStep {
    StepEvent event;
    double period_s = kNaN;    ///< time since the previous step, NaN for a walk's first step
    double length_m = 0.0;     ///< from the step-length model
    double heading_rad = 0.0;  ///< heading the step was taken along (see the file comment)
    /// The same heading without wrapping: differences between steps are turns, however many
    /// turns and however long the steps (a wrapped difference is ambiguous near ±180°).
    double heading_unwrapped_rad = 0.0;
    /// ψ when the step was complete (as StepHeadingMode::kInstantaneous), for comparison
    double instantaneous_heading_rad = 0.0;
    double x_m = 0.0;  ///< position after the step
    double y_m = 0.0;
};

/// How far a walk turned, whichever way: the range (max − min) of its steps'
/// heading_unwrapped_rad, rad; 0 for fewer than two steps. A straight walk spans a few degrees
/// (the gait's sway and the gyro's drift), a walk round a corner at least the corner.
double headingSpread_rad(std::span<const PdrStep> steps);

/// Current pose of the body in the nav frame.
struct Pose {
    double t_s = 0.0;
    double x_m = 0.0;
    double y_m = 0.0;
    double heading_rad = 0.0;
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
};

struct PipelineDiagnostics {
    std::int64_t samples = 0;             ///< samples passed to update()
    std::int64_t non_finite_samples = 0;  ///< of those, skipped: a time or reading not finite
    /// Of those, skipped: a reading beyond max_accel_mps2 or max_rate_radps.
    std::int64_t implausible_samples = 0;
    /// Of those, skipped: a time not after the previous sample's (a repeated or backward time
    /// stamp). Every filter integrates over the time step; a step of zero or less has no meaning.
    std::int64_t out_of_order_samples = 0;
    /// Intervals between consecutive samples longer than the attitude filter's max_dt_s (a
    /// dropped link, a logger that paused): the filters restart across them, so the turns and
    /// steps made in them are missing. Their count, summed length and the longest (s).
    std::int64_t time_gaps = 0;
    double time_gap_s = 0.0;
    double longest_gap_s = 0.0;
    bool mounting_known = false;
    UpAxisDetection up_axis;  ///< auto modes: the detection (valid once done)
    AttitudeDiagnostics attitude;
    HeadingDiagnostics heading;
    StepDetectorDiagnostics step_detector;
    DeadReckonerDiagnostics dead_reckoner;
    Vec3 body_accel_mps2 = Vec3::Zero();  ///< last sample in the body frame
    Vec3 body_rate_radps = Vec3::Zero();  ///< last bias-corrected body rate
};

class Pipeline {
  public:
    explicit Pipeline(const PipelineSettings& settings = {});
    void reset();
    /// The module now streams at `rate_hz` (a new DeviceInfo): the step detector's moving
    /// average and the heading delay take their lengths at that rate, and the walk goes on
    /// (steps, path, attitude and heading are kept). Not finite or not positive: ignored.
    void setSampleRate(double rate_hz);

    /// One calibrated sensor-frame sample; returns how many steps it completed (the auto
    /// mounting's replay can complete several at once), available through newSteps().
    int update(const ImuSample& sample);
    int update(double t_s, const Vec3& accel_mps2, const Vec3& gyro_radps);

    /// Steps completed by the last update().
    std::span<const PdrStep> newSteps() const;
    const std::vector<PdrStep>& steps() const { return steps_; }
    const std::vector<PathPoint>& path() const { return dead_reckoner_.path(); }
    const Pose& pose() const { return pose_; }
    const Mounting& mounting() const { return mounting_; }
    bool mountingKnown() const { return mounting_known_; }
    /// Assembled on demand (a UI polls it, the hot path does not pay for it).
    PipelineDiagnostics diagnostics() const;
    const PipelineSettings& settings() const { return settings_; }

    const AttitudeFilter& attitude() const { return attitude_; }
    const HeadingEstimator& heading() const { return heading_; }
    const StepDetector& stepDetector() const { return step_detector_; }
    const StepLengthModel& stepLength() const { return step_length_; }
    const DeadReckoner& deadReckoner() const { return dead_reckoner_; }

  private:
    void process(double t_s, const Vec3& accel_sensor, const Vec3& gyro_sensor);
    void startMounting(const Mounting& m);
    static int headingDelaySamples(const PipelineSettings& settings);

    PipelineSettings settings_;
    Mounting mounting_;
    bool mounting_known_ = false;
    UpAxisDetector up_axis_;
    std::vector<ImuSample> pending_;  // the stand, until the mounting is known

    AttitudeFilter attitude_;
    HeadingEstimator heading_;
    StepDetector step_detector_;
    StepLengthModel step_length_;
    DeadReckoner dead_reckoner_;

    std::vector<PdrStep> steps_;
    std::size_t new_steps_begin_ = 0;
    Pose pose_;
    std::int64_t samples_ = 0;
    std::int64_t non_finite_ = 0;
    std::int64_t implausible_ = 0;
    std::int64_t out_of_order_ = 0;
    std::int64_t time_gaps_ = 0;
    double time_gap_s_ = 0.0;
    double longest_gap_s_ = 0.0;
    double last_t_s_ = -std::numeric_limits<double>::infinity();  // last sample processed
    Vec3 body_accel_ = Vec3::Zero();
    Vec3 body_rate_ = Vec3::Zero();

    // Delay line of unwrapped ψ (a ring of heading_delay_ + 1 values).
    std::array<double, kMaxHeadingDelaySamples + 1> psi_ring_{};
    int heading_delay_ = 0;
    int ring_pos_ = 0;
    std::int64_t processed_ = 0;
    // Heading average over the current step period: ∫(ψ − ψ0) dt, unwrapped ψ.
    double window_start_heading_ = 0.0;  // ψ0
    double heading_sum_ = 0.0;
    double heading_time_s_ = 0.0;
    double t_prev_s_ = kNaN;
    double last_step_t_s_ = kNaN;
};

}  // namespace beltnav::core
