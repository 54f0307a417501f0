// The capture logic of the guided calibration, without widgets: windows of samples taken in
// still poses, on rate-table plateaus, at rest and while the module warms up; stillness,
// pose and sequence-gap checks that refuse a capture and say why; pause on a lost link and
// resume after reconnection; and the solve that calls the core solvers and judges the result.
// Fed sample by sample with the link's samples (no clock of its own), so a test replays it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/pose_classifier.h"
#include "beltnav/core/rate_table_solver.h"
#include "beltnav/core/six_pose_solver.h"
#include "beltnav/core/stillness_detector.h"
#include "beltnav/core/temperature_fit.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"

namespace beltnav::device {

struct CalibrationCaptureSettings {
    core::SensorScales scales;
    double sample_rate_hz = 100.0;  ///< nominal; sizes the windows in samples
    double pose_duration_s = 3.0;   ///< window averaged per pose
    double rest_duration_s = 5.0;   ///< gyro bias at rest before the rate table
    double verify_duration_s = 1.0;
    double temperature_duration_s = 1200.0;  ///< default warm-up capture
    double temperature_block_s = 1.0;        ///< warm-up samples are averaged in blocks
    double min_temperature_span_degc = 5.0;  ///< a narrower warm-up is bias only
    /// Motion refusal: the stillness window's per-axis accel spread (m/s²) and gyro spread
    /// (rad/s) above these during a capture refuse it. Noise is ~0.04 m/s² and ~0.007 rad/s.
    double motion_accel_mps2 = 0.12;
    double motion_gyro_radps = 1.5 * core::kDegToRad;
    double max_pose_angle_deg = 10.0;  ///< a pose capture needs the module this close
    double stillness_window_s = 0.5;
    double settle_s = 0.5;  ///< quiet time before a capture starts
    /// Verdict limits.
    double warn_pose_residual_mg = 5.0;
    double fail_pose_residual_mg = 20.0;
    double warn_rate_residual_dps = 0.5;
    double fail_rate_residual_dps = 2.0;
    /// Verify-page limits: the calibrated |a| off 1 g (mg) and |ω| at rest (°/s) of a pose.
    /// A good calibration reads under 1 mg and 0.1 °/s on the datasheet noise averaged over
    /// verify_duration_s; a pose over the warn limit is worth repeating, one over the fail
    /// limit means the calibration (or the pose) is wrong.
    double warn_verify_accel_mg = 5.0;
    double fail_verify_accel_mg = 20.0;
    double warn_verify_gyro_dps = 0.5;
    double fail_verify_gyro_dps = 2.0;
};

/// One rate-table plateau the operator runs: axis pointing up, table rate, duration.
struct RatePlateau {
    core::AxisPose axis = core::AxisPose::kPlusZ;
    double rate_dps = 90.0;
    double duration_s = 5.0;
};
/// ±90 °/s about each axis, 5 s each.
std::vector<RatePlateau> defaultRateSteps();

enum class CaptureKind { None, Temperature, Pose, Rest, Rate, Verify };
enum class CaptureState {
    Idle,      ///< nothing running
    Settling,  ///< waiting for the module to be still (and in the pose) before the window
    Capturing,
    Paused,  ///< the link dropped; what was captured is kept
    Done,
    Refused,  ///< see message()
};
const char* toString(CaptureKind kind);
const char* toString(CaptureState state);

/// Means over one captured window (datasheet-scaled SI, not calibrated).
struct WindowMean {
    bool valid = false;
    core::Vec3 accel_mps2 = core::Vec3::Zero();
    core::Vec3 gyro_radps = core::Vec3::Zero();
    double temperature_degc = core::kNaN;
    int samples = 0;
};

enum class Verdict { Pass, Warn, Fail };
const char* toString(Verdict verdict);

/// A verification reading in one pose, with the calibration under test applied.
struct VerifyReading {
    bool valid = false;
    double accel_norm_mps2 = core::kNaN;
    double gyro_norm_radps = core::kNaN;
    double temperature_degc = core::kNaN;
    double accel_error_mg = core::kNaN;  ///< |a| − 1 g
    Verdict verdict = Verdict::Fail;     ///< against the settings' verify limits
};

/// The verdict of one reading: the worse of its |a| and |ω| against the verify limits.
Verdict judgeVerification(double accel_error_mg, double gyro_norm_dps,
                          const CalibrationCaptureSettings& settings);

/// The Verify page's count: poses verified, how many of them over each limit, and the worst
/// verdict among them (Pass when none is verified yet).
struct VerificationSummary {
    int verified = 0;
    int warned = 0;  ///< over a warn limit, within the fail limits
    int failed = 0;
    Verdict verdict = Verdict::Pass;
};
VerificationSummary summarizeVerification(
    const std::array<VerifyReading, core::kAxisPoseCount>& readings);

/// Everything the results page shows.
struct CalibrationSolution {
    core::Calibration calibration;
    bool temperature_calibrated = false;
    core::TemperatureFitResult accel_temperature;
    core::TemperatureFitResult gyro_temperature;
    core::SixPoseResult six_pose;
    core::RateTableResult rate_table;
    /// The plan step (0-based) of each rate_table.residual_dps: only captured steps are fitted.
    std::vector<int> rate_steps;
    std::string leave_one_out;  ///< the leave-one-out finding in words
    Verdict verdict = Verdict::Fail;
    std::string verdict_reason;
    // Difference from the calibration in effect before.
    double accel_inv_a_change_rel = core::kNaN;  ///< ‖ΔA⁻¹‖F / ‖A⁻¹‖F
    double accel_bias_change_mg = core::kNaN;    ///< |Δb| at the reference temperature
    double gyro_inv_a_change_rel = core::kNaN;
    double gyro_bias_change_dps = core::kNaN;  ///< |Δ k0| (°/s)
};

/// The calibration file's quality block (verdict, residuals, condition numbers) for a
/// solution: what the wizard's export and `beltnav-cli calibrate` both write.
CalibrationQuality qualityOf(const CalibrationSolution& solution);

class CalibrationCapture {
  public:
    explicit CalibrationCapture(const CalibrationCaptureSettings& settings = {});

    /// Every link sample, in order. Cheap: O(1) per sample, no allocation except the
    /// warm-up's one block per temperature_block_s.
    void addSample(const LinkSample& sample);
    /// The link dropped: a running capture pauses and keeps its window so far.
    void linkLost();
    /// The link is back: a paused capture waits for stillness again, then continues.
    void linkRestored();

    void startTemperature(double duration_s);
    void startPose(core::AxisPose pose);
    void startRest();
    void startRate(int step);
    void startVerify(core::AxisPose pose, const core::Calibration& calibration);
    /// Stops a running capture; a warm-up keeps its blocks (finishTemperature() then).
    void cancel();

    /// The module's sample rate (its DeviceInfo; Hz), which the stillness window, the capture
    /// windows and the warm-up blocks are counted at, so a 3 s pose is 3 s at 50 or 200 Hz.
    /// A running capture keeps the window it started with; the new rate counts from the next
    /// one. A rate that is not finite or not positive is ignored.
    void setSampleRate(double rate_hz);
    double sampleRate_hz() const { return settings_.sample_rate_hz; }

    // Step contents; each can be redone without touching the others.
    /// The rate-table plan. A plateau of the plan before (the same axis, rate and duration)
    /// keeps its capture in its new place; the others have none yet.
    void setRateSteps(const std::vector<RatePlateau>& steps);
    const std::vector<RatePlateau>& rateSteps() const { return rate_steps_; }
    const std::array<WindowMean, core::kAxisPoseCount>& poses() const { return poses_; }
    const WindowMean& rest() const { return rest_; }
    const std::vector<WindowMean>& rates() const { return rates_; }
    const std::array<VerifyReading, core::kAxisPoseCount>& verification() const { return verify_; }
    /// Forgets the verification readings: they were of a calibration now replaced.
    void clearVerification() { verify_ = {}; }
    /// Warm-up blocks: one mean per temperature_block_s of still samples.
    const std::vector<WindowMean>& temperatureBlocks() const { return blocks_; }
    /// Adds blocks of an earlier warm-up capture (merge).
    void mergeTemperatureBlocks(const std::vector<WindowMean>& blocks);
    void clearTemperature();
    void setTemperatureSkipped(bool skipped) { temperature_skipped_ = skipped; }
    bool temperatureSkipped() const { return temperature_skipped_; }
    double temperatureSpan_degc() const;
    bool temperatureSpanEnough() const {
        return temperatureSpan_degc() >= settings_.min_temperature_span_degc;
    }

    // The running capture.
    CaptureKind kind() const { return kind_; }
    CaptureState state() const { return state_; }
    int target() const { return target_; }  ///< pose index or rate step, -1 otherwise
    double progress() const;                ///< 0..1 of the window
    int capturedSamples() const { return count_; }
    int requiredSamples() const { return required_; }
    /// Why a capture was refused, or what it waits for.
    const std::string& message() const { return message_; }
    /// Increments whenever a capture ends (done or refused), for observers.
    int finishedCount() const { return finished_; }

    // Live readings for the meters (over the stillness window).
    const core::StillnessDiagnostics& stillness() const { return stillness_.diagnostics(); }
    core::PoseEstimate livePose() const;
    core::Vec3 liveAccel_mps2() const { return stillness_.meanAccel_mps2(); }
    core::Vec3 liveGyro_radps() const { return stillness_.meanGyro_radps(); }
    double liveTemperature_degc() const { return live_temperature_degc_; }
    bool moving() const;

    /// Fits the captured steps with the core solvers and judges the result.
    CalibrationSolution solve(const core::Calibration& previous) const;

    const CalibrationCaptureSettings& settings() const { return settings_; }

  private:
    void start(CaptureKind kind, int target, double duration_s);
    void finish();
    void refuse(const std::string& why);
    void accumulate(const core::Vec3& a, const core::Vec3& g, double temperature_degc);
    bool motionNow(std::string* why) const;
    void flushBlock();
    void applySampleRate();  ///< sizes the stillness window and the warm-up blocks

    CalibrationCaptureSettings settings_;
    core::StillnessDetector stillness_;
    core::PoseClassifier classifier_;
    std::vector<RatePlateau> rate_steps_;

    CaptureKind kind_ = CaptureKind::None;
    CaptureState state_ = CaptureState::Idle;
    int target_ = -1;
    int required_ = 0;
    int count_ = 0;
    core::Vec3 sum_a_ = core::Vec3::Zero();
    core::Vec3 sum_g_ = core::Vec3::Zero();
    double sum_t_ = 0.0;
    std::string message_;
    int finished_ = 0;
    core::Calibration verify_calibration_;
    // Sequence tracking: a gap inside a window refuses it, except across a link loss.
    bool has_sequence_ = false;
    std::uint32_t last_sequence_ = 0;
    bool gap_expected_ = false;
    bool rate_pending_ = false;  ///< setSampleRate() during a capture, applied at the next
    double live_temperature_degc_ = core::kNaN;
    double settle_since_s_ = core::kNaN;

    // Warm-up block in progress.
    WindowMean block_;
    int block_required_ = 100;
    int temperature_moving_blocks_ = 0;

    std::array<WindowMean, core::kAxisPoseCount> poses_{};
    WindowMean rest_;
    std::vector<WindowMean> rates_;
    std::array<VerifyReading, core::kAxisPoseCount> verify_{};
    std::vector<WindowMean> blocks_;
    bool temperature_skipped_ = false;
};

}  // namespace beltnav::device
