// Calibration capture: windows, refusals, pause/resume and the solve.
#include "beltnav/device/calibration_capture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace beltnav::device {

namespace {

core::StillnessSettings stillnessSettings(const CalibrationCaptureSettings& s) {
    core::StillnessSettings st;
    st.sample_rate_hz = s.sample_rate_hz;
    st.window_s = s.stillness_window_s;
    st.accel_spread = core::AccelSpread::kPerAxis;
    // The gyro is not calibrated yet (and turns on the rate table): judge its spread.
    st.gyro_level = core::GyroLevel::kSpread;
    st.accel_threshold_mps2 = s.motion_accel_mps2;
    st.gyro_threshold_radps = s.motion_gyro_radps;
    st.min_still_s = s.settle_s;
    st.leave_factor = 1.0;
    return st;
}

std::string format(const char* fmt, double a, double b = 0.0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, fmt, a, b);
    return buf;
}

double relativeFrobenius(const core::Mat3& a, const core::Mat3& reference) {
    return (a - reference).norm() / reference.norm();
}

}  // namespace

std::vector<RatePlateau> defaultRateSteps() {
    using P = core::AxisPose;
    return {{P::kPlusX, 90.0, 5.0},  {P::kPlusX, -90.0, 5.0}, {P::kPlusY, 90.0, 5.0},
            {P::kPlusY, -90.0, 5.0}, {P::kPlusZ, 90.0, 5.0},  {P::kPlusZ, -90.0, 5.0}};
}

const char* toString(CaptureKind kind) {
    switch (kind) {
        case CaptureKind::None:
            return "none";
        case CaptureKind::Temperature:
            return "temperature";
        case CaptureKind::Pose:
            return "pose";
        case CaptureKind::Rest:
            return "rest";
        case CaptureKind::Rate:
            return "rate";
        case CaptureKind::Verify:
            return "verify";
    }
    return "";
}

const char* toString(CaptureState state) {
    switch (state) {
        case CaptureState::Idle:
            return "idle";
        case CaptureState::Settling:
            return "settling";
        case CaptureState::Capturing:
            return "capturing";
        case CaptureState::Paused:
            return "paused";
        case CaptureState::Done:
            return "done";
        case CaptureState::Refused:
            return "refused";
    }
    return "";
}

CalibrationQuality qualityOf(const CalibrationSolution& s) {
    CalibrationQuality q;
    q.verdict = QString::fromLatin1(toString(s.verdict));
    q.reason = QString::fromStdString(s.verdict_reason);
    q.temperature_calibrated = s.temperature_calibrated;
    q.accel_rms_residual_mg = s.six_pose.rms_residual_mg;
    q.accel_condition = s.six_pose.condition_number;
    q.pose_residual_mg = s.six_pose.residual_mg;
    q.leave_one_out = QString::fromStdString(s.leave_one_out);
    q.gyro_rms_residual_dps = s.rate_table.rms_residual_dps;
    q.gyro_condition = s.rate_table.condition_number;
    q.rate_residual_dps = s.rate_table.residual_dps;
    return q;
}

Verdict judgeVerification(double accel_error_mg, double gyro_norm_dps,
                          const CalibrationCaptureSettings& settings) {
    const double a = std::abs(accel_error_mg);
    // NaN (nothing measured) fails: !(x <= limit) is true for NaN.
    if (!(a <= settings.fail_verify_accel_mg) || !(gyro_norm_dps <= settings.fail_verify_gyro_dps))
        return Verdict::Fail;
    if (a > settings.warn_verify_accel_mg || gyro_norm_dps > settings.warn_verify_gyro_dps)
        return Verdict::Warn;
    return Verdict::Pass;
}

VerificationSummary summarizeVerification(
    const std::array<VerifyReading, core::kAxisPoseCount>& readings) {
    VerificationSummary s;
    for (const auto& r : readings) {
        if (!r.valid)
            continue;
        ++s.verified;
        s.warned += r.verdict == Verdict::Warn ? 1 : 0;
        s.failed += r.verdict == Verdict::Fail ? 1 : 0;
    }
    s.verdict = s.failed > 0 ? Verdict::Fail : s.warned > 0 ? Verdict::Warn : Verdict::Pass;
    return s;
}

const char* toString(Verdict verdict) {
    switch (verdict) {
        case Verdict::Pass:
            return "pass";
        case Verdict::Warn:
            return "warn";
        case Verdict::Fail:
            return "fail";
    }
    return "";
}

CalibrationCapture::CalibrationCapture(const CalibrationCaptureSettings& settings)
    : settings_(settings),
      stillness_(stillnessSettings(settings)),
      classifier_(core::PoseClassifierSettings{settings.max_pose_angle_deg * core::kDegToRad}),
      rate_steps_(defaultRateSteps()) {
    rates_.resize(rate_steps_.size());
    applySampleRate();
}

void CalibrationCapture::setSampleRate(double rate_hz) {
    if (!(std::isfinite(rate_hz) && rate_hz > 0.0) || rate_hz == settings_.sample_rate_hz)
        return;
    settings_.sample_rate_hz = rate_hz;
    const bool running = state_ == CaptureState::Settling || state_ == CaptureState::Capturing ||
                         state_ == CaptureState::Paused;
    if (running)
        rate_pending_ = true;  // its windows keep their length; start() applies the rate
    else
        applySampleRate();
}

void CalibrationCapture::applySampleRate() {
    block_required_ = std::max(
        1, static_cast<int>(std::lround(settings_.temperature_block_s * settings_.sample_rate_hz)));
    stillness_ = core::StillnessDetector(stillnessSettings(settings_));
    rate_pending_ = false;
}

void CalibrationCapture::setRateSteps(const std::vector<RatePlateau>& steps) {
    // A plateau captured before keeps its capture when the new plan still has it (a step
    // added, removed or moved); one whose axis, rate or duration changed is to be captured
    // again. Equal plateaus are matched in their order.
    std::vector<WindowMean> rates(steps.size());
    std::vector<bool> taken(rate_steps_.size(), false);
    for (std::size_t i = 0; i < steps.size(); ++i) {
        for (std::size_t j = 0; j < rate_steps_.size(); ++j) {
            const RatePlateau& a = steps[i];
            const RatePlateau& b = rate_steps_[j];
            if (!taken[j] && a.axis == b.axis && a.rate_dps == b.rate_dps &&
                a.duration_s == b.duration_s) {
                taken[j] = true;
                if (j < rates_.size())
                    rates[i] = rates_[j];
                break;
            }
        }
    }
    rate_steps_ = steps;
    rates_ = std::move(rates);
}

core::PoseEstimate CalibrationCapture::livePose() const {
    return classifier_.classify(stillness_.meanAccel_mps2());
}

bool CalibrationCapture::moving() const {
    const auto& d = stillness_.diagnostics();
    return d.window_full && (d.accel_spread_mps2 > settings_.motion_accel_mps2 ||
                             d.gyro_level_radps > settings_.motion_gyro_radps);
}

bool CalibrationCapture::motionNow(std::string* why) const {
    const auto& d = stillness_.diagnostics();
    if (!d.window_full)
        return false;
    if (d.accel_spread_mps2 > settings_.motion_accel_mps2) {
        *why = format("motion: accelerometer spread %.3f m/s² over the window (limit %.3f m/s²)",
                      d.accel_spread_mps2, settings_.motion_accel_mps2);
        return true;
    }
    if (d.gyro_level_radps > settings_.motion_gyro_radps) {
        *why = format("motion: gyroscope spread %.2f °/s over the window (limit %.2f °/s)",
                      d.gyro_level_radps * core::kRadToDeg,
                      settings_.motion_gyro_radps * core::kRadToDeg);
        return true;
    }
    return false;
}

double CalibrationCapture::progress() const {
    if (state_ == CaptureState::Done)
        return 1.0;
    return required_ > 0 ? std::min(1.0, static_cast<double>(count_) / required_) : 0.0;
}

void CalibrationCapture::start(CaptureKind kind, int target, double duration_s) {
    kind_ = kind;
    target_ = target;
    state_ = CaptureState::Settling;
    required_ = std::max(2, static_cast<int>(std::lround(duration_s * settings_.sample_rate_hz)));
    count_ = 0;
    sum_a_.setZero();
    sum_g_.setZero();
    sum_t_ = 0.0;
    message_ = "waiting for the module to be still";
    // Whatever came before belongs to the previous position.
    if (rate_pending_)
        applySampleRate();
    else
        stillness_.reset();
    gap_expected_ = true;
}

void CalibrationCapture::startTemperature(double duration_s) {
    start(CaptureKind::Temperature, -1, duration_s);
    block_ = WindowMean{};
    temperature_moving_blocks_ = 0;
    temperature_skipped_ = false;
}
void CalibrationCapture::startPose(core::AxisPose pose) {
    start(CaptureKind::Pose, static_cast<int>(pose), settings_.pose_duration_s);
}
void CalibrationCapture::startRest() {
    start(CaptureKind::Rest, -1, settings_.rest_duration_s);
}
void CalibrationCapture::startRate(int step) {
    if (step < 0 || step >= static_cast<int>(rate_steps_.size()))
        return;
    start(CaptureKind::Rate, step, rate_steps_[static_cast<std::size_t>(step)].duration_s);
}
void CalibrationCapture::startVerify(core::AxisPose pose, const core::Calibration& calibration) {
    verify_calibration_ = calibration;
    start(CaptureKind::Verify, static_cast<int>(pose), settings_.verify_duration_s);
}

void CalibrationCapture::cancel() {
    if (state_ == CaptureState::Idle || state_ == CaptureState::Done ||
        state_ == CaptureState::Refused)
        return;
    if (kind_ == CaptureKind::Temperature) {
        finish();  // a warm-up is usable as far as it went
        return;
    }
    state_ = CaptureState::Idle;
    message_ = "cancelled";
}

void CalibrationCapture::linkLost() {
    if (state_ == CaptureState::Settling || state_ == CaptureState::Capturing) {
        state_ = CaptureState::Paused;
        message_ = "link lost: paused, the window so far is kept";
    }
    gap_expected_ = true;
}

void CalibrationCapture::linkRestored() {
    gap_expected_ = true;
    if (state_ == CaptureState::Paused) {
        // Resume only once the module is known still again.
        stillness_.reset();
        state_ = CaptureState::Settling;
        message_ = "link restored: waiting for stillness to resume";
    }
}

void CalibrationCapture::refuse(const std::string& why) {
    state_ = CaptureState::Refused;
    message_ = why;
    ++finished_;
}

void CalibrationCapture::finish() {
    WindowMean m;
    m.valid = count_ > 0;
    m.samples = count_;
    if (count_ > 0) {
        m.accel_mps2 = sum_a_ / static_cast<double>(count_);
        m.gyro_radps = sum_g_ / static_cast<double>(count_);
        m.temperature_degc = sum_t_ / static_cast<double>(count_);
    }
    switch (kind_) {
        case CaptureKind::Pose:
            poses_[static_cast<std::size_t>(target_)] = m;
            break;
        case CaptureKind::Rest:
            rest_ = m;
            break;
        case CaptureKind::Rate:
            rates_[static_cast<std::size_t>(target_)] = m;
            break;
        case CaptureKind::Verify: {
            VerifyReading v;
            v.valid = m.valid;
            v.temperature_degc = m.temperature_degc;
            v.accel_norm_mps2 =
                verify_calibration_.applyAccel(m.accel_mps2, m.temperature_degc).norm();
            v.gyro_norm_radps =
                verify_calibration_.applyGyro(m.gyro_radps, m.temperature_degc).norm();
            v.accel_error_mg = (v.accel_norm_mps2 - core::kStandardGravity_mps2) /
                               core::kStandardGravity_mps2 * 1000.0;
            v.verdict =
                judgeVerification(v.accel_error_mg, v.gyro_norm_radps * core::kRadToDeg, settings_);
            verify_[static_cast<std::size_t>(target_)] = v;
            break;
        }
        case CaptureKind::Temperature:
            flushBlock();
            break;
        case CaptureKind::None:
            break;
    }
    state_ = CaptureState::Done;
    message_ = kind_ == CaptureKind::Temperature && temperature_moving_blocks_ > 0
                   ? format("done; %.0f s with motion left out",
                            temperature_moving_blocks_ * settings_.temperature_block_s)
                   : "done";
    ++finished_;
}

void CalibrationCapture::flushBlock() {
    if (block_.samples >= block_required_ / 2) {
        WindowMean b = block_;
        b.valid = true;
        b.accel_mps2 /= static_cast<double>(b.samples);
        b.gyro_radps /= static_cast<double>(b.samples);
        b.temperature_degc /= static_cast<double>(b.samples);
        blocks_.push_back(b);
    }
    block_ = WindowMean{};
}

void CalibrationCapture::accumulate(const core::Vec3& a, const core::Vec3& g, double t_degc) {
    ++count_;
    sum_a_ += a;
    sum_g_ += g;
    sum_t_ += t_degc;
    if (kind_ == CaptureKind::Temperature) {
        if (block_.samples == 0) {
            block_.accel_mps2.setZero();
            block_.gyro_radps.setZero();
            block_.temperature_degc = 0.0;
        }
        ++block_.samples;
        block_.accel_mps2 += a;
        block_.gyro_radps += g;
        block_.temperature_degc += t_degc;
        if (block_.samples >= block_required_)
            flushBlock();
    }
}

void CalibrationCapture::addSample(const LinkSample& s) {
    const core::Vec3 a = settings_.scales.accelSi(s.raw.accel_lsb);
    const core::Vec3 g = settings_.scales.gyroSi(s.raw.gyro_lsb);
    const double t_degc = settings_.scales.temperatureDegc(s.raw.temperature_lsb);
    live_temperature_degc_ = t_degc;

    // Samples missing without a link loss inside a window make the mean suspect.
    std::uint32_t missing = 0;
    if (has_sequence_ && !gap_expected_)
        missing = s.sequence - last_sequence_ - 1;
    has_sequence_ = true;
    last_sequence_ = s.sequence;
    const bool was_gap_expected = gap_expected_;
    gap_expected_ = false;
    if (was_gap_expected)
        stillness_.reset();  // the window must not bridge a gap
    stillness_.update(s.raw.t_s, a, g);

    if (state_ == CaptureState::Paused || state_ == CaptureState::Idle ||
        state_ == CaptureState::Done || state_ == CaptureState::Refused)
        return;

    if (missing != 0 && missing < 0x8000'0000u) {
        if (state_ == CaptureState::Settling) {
            stillness_.reset();  // nothing captured yet: just settle again
            return;
        }
        if (kind_ == CaptureKind::Temperature) {
            flushBlock();  // a warm-up just starts a new block
        } else {
            refuse(format("sequence gap: %.0f samples missing inside the window", missing));
            return;
        }
    }

    std::string why;
    if (state_ == CaptureState::Settling) {
        if (!stillness_.isStill())
            return;
        if (kind_ == CaptureKind::Pose || kind_ == CaptureKind::Verify) {
            const core::PoseEstimate est = livePose();
            const auto want = static_cast<core::AxisPose>(target_);
            if (!est.valid || est.pose != want || !est.in_pose) {
                message_ = std::string("waiting for the module in pose ") + core::poseName(want) +
                           (est.valid ? std::string(" (now ") + core::poseName(est.pose) + ")"
                                      : std::string());
                return;
            }
        }
        state_ = CaptureState::Capturing;
        message_ = "capturing";
    }

    // Capturing.
    if (motionNow(&why)) {
        if (kind_ == CaptureKind::Temperature) {
            // A bump during a long warm-up costs its block, not the capture.
            ++temperature_moving_blocks_;
            block_ = WindowMean{};
            return;
        }
        refuse(why);
        return;
    }
    if (kind_ == CaptureKind::Pose || kind_ == CaptureKind::Verify) {
        const double angle = core::PoseClassifier::angleTo(stillness_.meanAccel_mps2(),
                                                           static_cast<core::AxisPose>(target_));
        if (angle > settings_.max_pose_angle_deg * core::kDegToRad) {
            refuse(format("tilted %.1f° from the pose (limit %.1f°)", angle * core::kRadToDeg,
                          settings_.max_pose_angle_deg));
            return;
        }
    }
    accumulate(a, g, t_degc);
    if (count_ >= required_)
        finish();
}

void CalibrationCapture::mergeTemperatureBlocks(const std::vector<WindowMean>& blocks) {
    blocks_.insert(blocks_.end(), blocks.begin(), blocks.end());
}

void CalibrationCapture::clearTemperature() {
    blocks_.clear();
    temperature_skipped_ = false;
}

double CalibrationCapture::temperatureSpan_degc() const {
    if (blocks_.empty())
        return 0.0;
    double lo = blocks_.front().temperature_degc, hi = lo;
    for (const auto& b : blocks_) {
        lo = std::min(lo, b.temperature_degc);
        hi = std::max(hi, b.temperature_degc);
    }
    return hi - lo;
}

CalibrationSolution CalibrationCapture::solve(const core::Calibration& previous) const {
    CalibrationSolution out;
    core::Calibration& cal = out.calibration;
    cal.scales = settings_.scales;
    std::vector<std::string> warnings;
    std::vector<std::string> failures;

    // 1. Temperature: the quadratic when the warm-up spans enough, else the mean (bias only).
    std::vector<core::TemperatureSample> accel_t, gyro_t;
    for (const auto& b : blocks_) {
        accel_t.push_back({b.temperature_degc, b.accel_mps2});
        gyro_t.push_back({b.temperature_degc, b.gyro_radps});
    }
    core::TemperatureFitSettings tfs;
    tfs.min_span_degc = settings_.min_temperature_span_degc;
    tfs.min_samples = 10;
    out.temperature_calibrated =
        !temperature_skipped_ && temperatureSpanEnough() && blocks_.size() >= 10;
    if (out.temperature_calibrated) {
        out.accel_temperature = core::TemperatureFit(tfs).fit(accel_t);
        out.gyro_temperature = core::TemperatureFit(tfs).fit(gyro_t);
        if (!out.accel_temperature.ok() || !out.gyro_temperature.ok()) {
            out.temperature_calibrated = false;
            warnings.push_back("temperature fit refused (" + out.gyro_temperature.reason +
                               out.accel_temperature.reason + "); bias only");
        }
    } else {
        warnings.push_back(temperature_skipped_ || blocks_.empty()
                               ? "temperature step skipped: bias only, no temperature model"
                               : "temperature span too narrow: bias only");
    }
    if (out.temperature_calibrated) {
        cal.temperature_ref_degc = out.gyro_temperature.reference_degc;
        cal.temperature_min_degc = out.gyro_temperature.min_degc;
        cal.temperature_max_degc = out.gyro_temperature.max_degc;
        // The accel fit holds gravity in its constant term: keep only its shape.
        cal.accel_temperature = out.accel_temperature.bias;
        cal.accel_temperature.k0.setZero();
        cal.gyro_temperature = out.gyro_temperature.bias;
    } else {
        // Centre on what the captures saw, so the reference is a real operating point.
        double sum = 0.0;
        int n = 0;
        for (const auto& p : poses_)
            if (p.valid)
                sum += p.temperature_degc, ++n;
        if (n > 0)
            cal.temperature_ref_degc = sum / n;
    }

    // 2. Six poses on temperature-compensated means.
    std::vector<core::StaticPose> poses;
    for (int i = 0; i < core::kAxisPoseCount; ++i) {
        const WindowMean& p = poses_[static_cast<std::size_t>(i)];
        if (!p.valid)
            continue;
        core::StaticPose sp;
        sp.mean_reading_mps2 =
            p.accel_mps2 - cal.accel_temperature.at(cal.tauDegc(p.temperature_degc));
        sp.up_direction = core::poseDirection(static_cast<core::AxisPose>(i));
        poses.push_back(sp);
    }
    out.six_pose = core::SixPoseSolver().solve(poses);
    if (out.six_pose.ok()) {
        out.six_pose.applyTo(cal);
        if (out.six_pose.outlier_index >= 0) {
            out.leave_one_out =
                std::string("pose ") +
                core::poseName(static_cast<core::AxisPose>(out.six_pose.outlier_index)) +
                " stands out: leaving it out divides the residual";
            if (out.six_pose.outlier_ambiguous)
                out.leave_one_out += std::string(" (or pose ") +
                                     core::poseName(static_cast<core::AxisPose>(
                                         out.six_pose.outlier_alternative_index)) +
                                     ", the same axis)";
            warnings.push_back(out.leave_one_out);
        } else {
            out.leave_one_out = "no pose stands out when left out";
        }
        if (out.six_pose.rms_residual_mg > settings_.fail_pose_residual_mg)
            failures.push_back(format("pose residual %.1f mg RMS (fail above %.0f mg)",
                                      out.six_pose.rms_residual_mg,
                                      settings_.fail_pose_residual_mg));
        else if (out.six_pose.rms_residual_mg > settings_.warn_pose_residual_mg)
            warnings.push_back(format("pose residual %.1f mg RMS (warn above %.0f mg)",
                                      out.six_pose.rms_residual_mg,
                                      settings_.warn_pose_residual_mg));
    } else {
        failures.push_back("six-pose fit: " + out.six_pose.reason);
    }

    // 3. Rate table: each plateau compensated to the rest temperature by the fitted shape.
    if (rest_.valid) {
        const double tau_rest = cal.tauDegc(rest_.temperature_degc);
        std::vector<core::RatePoint> points;
        for (std::size_t i = 0; i < rates_.size() && i < rate_steps_.size(); ++i) {
            if (!rates_[i].valid)
                continue;
            core::RatePoint rp;
            rp.table_rate_radps = core::poseDirection(rate_steps_[i].axis) *
                                  (rate_steps_[i].rate_dps * core::kDegToRad);
            const double tau = cal.tauDegc(rates_[i].temperature_degc);
            rp.mean_reading_radps = rates_[i].gyro_radps - (cal.gyro_temperature.at(tau) -
                                                            cal.gyro_temperature.at(tau_rest));
            points.push_back(rp);
            out.rate_steps.push_back(static_cast<int>(i));
        }
        out.rate_table = core::RateTableSolver().solve(points, rest_.gyro_radps);
        if (out.rate_table.ok()) {
            out.rate_table.applyTo(cal, rest_.temperature_degc);
            if (out.rate_table.rms_residual_dps > settings_.fail_rate_residual_dps)
                failures.push_back(format("rate residual %.2f °/s RMS (fail above %.1f °/s)",
                                          out.rate_table.rms_residual_dps,
                                          settings_.fail_rate_residual_dps));
            else if (out.rate_table.rms_residual_dps > settings_.warn_rate_residual_dps)
                warnings.push_back(format("rate residual %.2f °/s RMS (warn above %.1f °/s)",
                                          out.rate_table.rms_residual_dps,
                                          settings_.warn_rate_residual_dps));
        } else {
            failures.push_back("rate-table fit: " + out.rate_table.reason);
        }
    } else {
        failures.push_back("rate table: no bias at rest captured");
    }

    const std::string invalid = cal.validate();
    if (!invalid.empty())
        failures.push_back("calibration unusable: " + invalid);

    auto join = [](const std::vector<std::string>& parts) {
        std::string s;
        for (const auto& p : parts)
            s += (s.empty() ? "" : "; ") + p;
        return s;
    };
    if (!failures.empty()) {
        out.verdict = Verdict::Fail;
        out.verdict_reason = join(failures);
    } else if (!warnings.empty()) {
        out.verdict = Verdict::Warn;
        out.verdict_reason = join(warnings);
    } else {
        out.verdict = Verdict::Pass;
        // format() takes two numbers: one call per pair, never a conversion without its value.
        out.verdict_reason = format("poses fit to %.2f mg RMS, rates to %.3f °/s RMS",
                                    out.six_pose.rms_residual_mg, out.rate_table.rms_residual_dps);
        out.verdict_reason += format(", temperature model over %.1f °C",
                                     cal.temperature_max_degc - cal.temperature_min_degc);
        out.verdict_reason +=
            format(" (%.1f–%.1f °C)", cal.temperature_min_degc, cal.temperature_max_degc);
    }

    out.accel_inv_a_change_rel = relativeFrobenius(cal.accel_inv_a, previous.accel_inv_a);
    out.accel_bias_change_mg = (cal.accel_bias_mps2 - previous.accel_bias_mps2).norm() /
                               core::kStandardGravity_mps2 * 1000.0;
    out.gyro_inv_a_change_rel = relativeFrobenius(cal.gyro_inv_a, previous.gyro_inv_a);
    out.gyro_bias_change_dps =
        (cal.gyro_temperature.at(cal.tauDegc(rest_.temperature_degc)) -
         previous.gyro_temperature.at(previous.tauDegc(rest_.temperature_degc)))
            .norm() *
        core::kRadToDeg;
    return out;
}

}  // namespace beltnav::device
