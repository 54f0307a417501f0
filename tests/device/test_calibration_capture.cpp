// CalibrationCapture against the virtual module driven directly (faster than real time):
// the full capture and solve recover the simulator's true calibration; motion, sequence gaps
// and a wrong pose are refused or waited out with a reason; a lost link pauses and resumes.
#include <QTest>
#include <cmath>

#include "beltnav/device/calibration_capture.h"
#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/virtual_module.h"
#include "test_support.h"

using namespace beltnav;
using core::AxisPose;
using device::CaptureState;

namespace {

device::CalibrationPose simPose(AxisPose p) {
    return static_cast<device::CalibrationPose>(static_cast<int>(p));  // same order
}

// The module, a decoder and the capture: advance() moves module time and feeds every sample.
struct Bench {
    device::VirtualModule module;
    device::CalibrationCapture capture;
    device::FrameDecoder decoder;
    bool link_up = true;
    double t_s = 0.0;
    int samples = 0;

    explicit Bench(const device::CalibrationCaptureSettings& s = fastSettings())
        : capture(s), decoder([this](const device::Frame& f) { onFrame(f); }) {
        std::uint8_t buf[device::kMaxFrameBytes];
        const std::size_t n =
            device::FrameEncoder().encode(device::Message{device::StartStreaming{}}, buf);
        module.receive(buf, n);
        module.takeOutput();
    }
    void send(const device::Message& m) {
        std::uint8_t buf[device::kMaxFrameBytes];
        module.receive(buf, device::FrameEncoder().encode(m, buf));
        module.takeOutput();  // its ack
    }
    static device::CalibrationCaptureSettings fastSettings() {
        device::CalibrationCaptureSettings s;
        s.pose_duration_s = 3.0;
        s.rest_duration_s = 5.0;
        return s;
    }
    void onFrame(const device::Frame& f) {
        const auto s = device::parseSample(f);
        if (!s)
            return;
        device::LinkSample ls;
        ls.sequence = s->sequence;
        ls.device_time_us = s->device_time_us;
        ls.raw.t_s = static_cast<double>(s->device_time_us) * 1e-6;
        for (int i = 0; i < 3; ++i) {
            ls.raw.accel_lsb[i] = s->accel_lsb[i];
            ls.raw.gyro_lsb[i] = s->gyro_lsb[i];
        }
        ls.raw.temperature_lsb = s->temperature_lsb;
        ++samples;
        capture.addSample(ls);
    }
    void advance(double seconds) {
        const double end = t_s + seconds;
        while (t_s < end - 1e-9) {
            t_s += 0.01;
            module.advance(t_s);
            auto bytes = module.takeOutput();
            if (link_up)
                decoder.feed(bytes.data(), bytes.size());
        }
    }
    // Runs until the capture ends (done or refused) or `limit_s` passes.
    bool runCapture(double limit_s) {
        const double end = t_s + limit_s;
        while (t_s < end) {
            advance(0.1);
            if (capture.state() == CaptureState::Done || capture.state() == CaptureState::Refused)
                return capture.state() == CaptureState::Done;
        }
        return false;
    }
};

double relFrob(const core::Mat3& a, const core::Mat3& b) {
    return (a - b).norm() / b.norm();
}

}  // namespace

class TestCalibrationCapture : public QObject {
    Q_OBJECT
  private slots:
    void fullCaptureRecoversTruth();
    void motionIsRefused();
    void aChangedPlanKeepsTheCapturedPlateaus();
    void aTurnWithoutATiltIsRefusedByTheGyro();
    void aPoseLastsItsTimeAtTheModulesRate();
    void sequenceGapIsRefused();
    void wrongPoseWaitsAndNamesIt();
    void lostLinkPausesAndResumes();
    void tooNarrowWarmupIsBiasOnly();
    void verifyJudgesEachPose();
};

void TestCalibrationCapture::fullCaptureRecoversTruth() {
    Bench b;
    const core::Calibration truth = b.module.trueCalibration();
    b.module.setPose(device::CalibrationPose::ZUp);
    b.module.startWarmup(22.0, 35.0, 30.0);
    b.capture.startTemperature(240.0);
    QVERIFY(b.runCapture(300.0));
    QVERIFY2(b.capture.temperatureSpan_degc() > 10.0,
             qPrintable(QString::number(b.capture.temperatureSpan_degc())));

    for (int i = 0; i < core::kAxisPoseCount; ++i) {
        const auto pose = static_cast<AxisPose>(i);
        b.module.setPose(simPose(pose));
        b.capture.startPose(pose);
        QVERIFY2(b.runCapture(20.0), b.capture.message().c_str());
        QCOMPARE(b.capture.poses()[static_cast<std::size_t>(i)].samples, 300);
    }
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startRest();
    QVERIFY(b.runCapture(20.0));
    const int steps = static_cast<int>(b.capture.rateSteps().size());
    QVERIFY(steps >= 5);
    const auto captureStep = [&](int i) {
        const auto& step = b.capture.rateSteps()[static_cast<std::size_t>(i)];
        b.module.setRateTable(simPose(step.axis), step.rate_dps);
        b.capture.startRate(i);
        return b.runCapture(20.0);
    };
    for (int i = 0; i < steps; ++i)
        if (i != 1)
            QVERIFY2(captureStep(i), b.capture.message().c_str());
    // Step 2 of the table left out: each residual names the table step it belongs to.
    const device::CalibrationSolution partial = b.capture.solve(core::Calibration{});
    std::vector<int> used;
    for (int i = 0; i < steps; ++i)
        if (i != 1)
            used.push_back(i);
    QCOMPARE(partial.rate_steps, used);
    QCOMPARE(partial.rate_table.residual_dps.size(), used.size());
    QVERIFY2(captureStep(1), b.capture.message().c_str());

    const device::CalibrationSolution sol = b.capture.solve(core::Calibration{});
    QCOMPARE(sol.rate_steps.size(), static_cast<std::size_t>(steps));
    QVERIFY2(sol.verdict == device::Verdict::Pass, sol.verdict_reason.c_str());
    QVERIFY(sol.temperature_calibrated);
    // The file's quality block carries the solution's figures unchanged (the wizard's export
    // and beltnav-cli calibrate both write it).
    const device::CalibrationQuality q = device::qualityOf(sol);
    QCOMPARE(q.verdict, QStringLiteral("pass"));
    QCOMPARE(q.reason, QString::fromStdString(sol.verdict_reason));
    QVERIFY(q.temperature_calibrated);
    QCOMPARE(q.accel_rms_residual_mg, sol.six_pose.rms_residual_mg);
    QCOMPARE(q.accel_condition, sol.six_pose.condition_number);
    QCOMPARE(q.pose_residual_mg, sol.six_pose.residual_mg);
    QCOMPARE(q.leave_one_out, QString::fromStdString(sol.leave_one_out));
    QCOMPARE(q.gyro_rms_residual_dps, sol.rate_table.rms_residual_dps);
    QCOMPARE(q.gyro_condition, sol.rate_table.condition_number);
    QCOMPARE(q.rate_residual_dps, sol.rate_table.residual_dps);
    QVERIFY(q.pose_residual_mg.size() >= 6);
    const core::Calibration& c = sol.calibration;
    // Total accelerometer bias at the operating temperature the poses saw.
    const double t_op = b.capture.poses()[0].temperature_degc;
    const test::CalibrationErrors e = test::calibrationErrors(c, truth, t_op);
    qInfo("accel A^-1 rel Frobenius error %.2e", e.accel_inv_a_rel);
    QVERIFY(e.accel_inv_a_rel < 1e-3);
    qInfo("accel bias error %.3f mg at %.2f degC", e.accel_bias_mg, t_op);
    QVERIFY(e.accel_bias_mg < 2.0);
    // Gyro scale: the diagonal of A⁻¹.
    qInfo("gyro scale worst error %.4f %%, A^-1 rel Frobenius %.2e", e.gyro_scale_rel * 100.0,
          relFrob(c.gyro_inv_a, truth.gyro_inv_a));
    QVERIFY(e.gyro_scale_rel < 0.002);
    // Gyro temperature bias over the captured range.
    qInfo("gyro temperature bias worst error %.4f deg/s over %.1f..%.1f degC",
          e.gyro_temperature_bias_dps, c.temperature_min_degc, c.temperature_max_degc);
    QVERIFY(e.gyro_temperature_bias_dps < 0.05);
}

// Someone turns the module flat on the table, about the vertical: gravity stays on z, so the
// accelerometer sees nothing; the gyroscope's spread over the window refuses the capture, and
// the message says it was the gyroscope.
void TestCalibrationCapture::aTurnWithoutATiltIsRefusedByTheGyro() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kPlusZ);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    b.module.setRateTable(device::CalibrationPose::ZUp, 10.0);
    QVERIFY(!b.runCapture(10.0));
    QVERIFY(b.capture.state() == CaptureState::Refused);
    QVERIFY2(b.capture.message().rfind("motion: gyroscope spread", 0) == 0,
             b.capture.message().c_str());
    QVERIFY(!b.capture.poses()[static_cast<int>(AxisPose::kPlusZ)].valid);
}

// The module set to 200 Hz: told the rate, a 3 s pose holds 600 samples and takes 3 s of the
// module's clock (at the 100 Hz default it would stop after 300 samples, in 1.5 s). A rate
// given during a capture waits for the next one.
void TestCalibrationCapture::aPoseLastsItsTimeAtTheModulesRate() {
    Bench b;
    b.send(device::StopStreaming{});
    b.send(device::SetRate{200});
    b.send(device::StartStreaming{});
    b.capture.setSampleRate(200.0);
    QCOMPARE(b.capture.sampleRate_hz(), 200.0);
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kPlusZ);
    double capturing_from_s = -1.0;
    while (b.capture.state() != CaptureState::Done && b.t_s < 20.0) {
        b.advance(0.01);
        if (capturing_from_s < 0.0 && b.capture.state() == CaptureState::Capturing)
            capturing_from_s = b.t_s;
        QVERIFY2(b.capture.state() != CaptureState::Refused, b.capture.message().c_str());
    }
    QVERIFY(b.capture.state() == CaptureState::Done);
    const auto& z = b.capture.poses()[static_cast<int>(AxisPose::kPlusZ)];
    QCOMPARE(z.samples, 600);
    BELTNAV_COMPARE_NEAR(b.t_s - capturing_from_s, 3.0, 0.02);

    b.module.setPose(device::CalibrationPose::ZDown);
    b.capture.startPose(AxisPose::kMinusZ);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    b.capture.setSampleRate(50.0);  // a capture runs: it keeps its 600 samples
    // and its motion watch: the stillness window is not emptied under it.
    QVERIFY(b.capture.stillness().window_full);
    b.advance(0.01);
    QVERIFY(b.capture.stillness().window_full);
    QVERIFY(b.runCapture(20.0));
    QCOMPARE(b.capture.poses()[static_cast<int>(AxisPose::kMinusZ)].samples, 600);
    b.capture.startPose(AxisPose::kMinusZ);  // the next one counts at 50 Hz
    QVERIFY(b.runCapture(20.0));
    QCOMPARE(b.capture.poses()[static_cast<int>(AxisPose::kMinusZ)].samples, 150);
}

// Editing the rate-table plan (Add step, Remove step, a rate typed over) keeps what was
// captured of the plateaus still in it, each in its new row: Add step used to discard every
// capture. A plateau whose rate changed is to be captured again. The oracle is the table's
// rate: each kept mean still reads the rate of the row it is in.
void TestCalibrationCapture::aChangedPlanKeepsTheCapturedPlateaus() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    const device::RatePlateau up{AxisPose::kPlusZ, 90.0, 2.0};
    const device::RatePlateau down{AxisPose::kPlusZ, -90.0, 2.0};
    b.capture.setRateSteps({up, down});
    b.capture.startRest();  // the bias the rate table's plateaus are solved against
    QVERIFY2(b.runCapture(20.0), b.capture.message().c_str());
    for (int i = 0; i < 2; ++i) {
        b.module.setRateTable(device::CalibrationPose::ZUp, b.capture.rateSteps()[i].rate_dps);
        b.capture.startRate(i);
        QVERIFY2(b.runCapture(20.0), b.capture.message().c_str());
    }
    b.module.setRateTable(device::CalibrationPose::ZUp, 0.0);
    const auto rateOf = [&](std::size_t row) {
        return b.capture.rates()[row].gyro_radps.z() * core::kRadToDeg;
    };
    const std::vector<device::WindowMean> captured = b.capture.rates();
    QVERIFY(captured[0].valid && captured[1].valid);
    BELTNAV_COMPARE_NEAR(rateOf(0), 90.0, 10.0);  // the unit's scale error: a few %
    BELTNAV_COMPARE_NEAR(rateOf(1), -90.0, 10.0);

    // Add step: a new plateau first; the two captured ones move down a row with theirs.
    const device::RatePlateau x{AxisPose::kPlusX, 90.0, 2.0};
    b.capture.setRateSteps({x, up, down});
    QCOMPARE(b.capture.rates().size(), std::size_t{3});
    QVERIFY(!b.capture.rates()[0].valid);
    QVERIFY(b.capture.rates()[1].valid && b.capture.rates()[2].valid);
    BELTNAV_COMPARE_NEAR(rateOf(1), 90.0, 10.0);
    BELTNAV_COMPARE_NEAR(rateOf(2), -90.0, 10.0);
    QCOMPARE(b.capture.rates()[2].samples, captured[1].samples);
    // The solution is the one of the two captured plateaus: the new step is not captured.
    QCOMPARE(b.capture.solve(core::Calibration{}).rate_steps, (std::vector<int>{1, 2}));

    // Remove step (the first of the plan): the rest keep theirs.
    b.capture.setRateSteps({x, down});
    QVERIFY(!b.capture.rates()[0].valid);
    QVERIFY(b.capture.rates()[1].valid);
    BELTNAV_COMPARE_NEAR(rateOf(1), -90.0, 10.0);

    // A rate typed over: that plateau's capture was at the old rate, so it is gone.
    device::RatePlateau slower = down;
    slower.rate_dps = -60.0;
    b.capture.setRateSteps({x, slower});
    QVERIFY(!b.capture.rates()[0].valid && !b.capture.rates()[1].valid);
}

void TestCalibrationCapture::motionIsRefused() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kPlusZ);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    // Someone tips the module over onto its side mid-window.
    b.module.setPose(device::CalibrationPose::XUp);
    QVERIFY(!b.runCapture(10.0));
    QVERIFY(b.capture.state() == CaptureState::Refused);
    QVERIFY2(b.capture.message().find("motion") == 0, b.capture.message().c_str());
    const int plus_z = static_cast<int>(AxisPose::kPlusZ);
    QVERIFY(!b.capture.poses()[plus_z].valid);

    // A good capture, then a redo that is refused and one that is cancelled: both leave the
    // good one in place, sample for sample.
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kPlusZ);
    QVERIFY(b.runCapture(20.0));
    const device::WindowMean good = b.capture.poses()[plus_z];
    QVERIFY(good.valid && good.accel_mps2.z() > 9.0);
    b.capture.startPose(AxisPose::kPlusZ);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    b.module.setPose(device::CalibrationPose::XUp);
    QVERIFY(!b.runCapture(10.0));
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kPlusZ);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    b.capture.cancel();
    QVERIFY(b.capture.state() == CaptureState::Idle);
    const device::WindowMean& after = b.capture.poses()[plus_z];
    QVERIFY(after.valid);
    QVERIFY(after.accel_mps2 == good.accel_mps2);
    QCOMPARE(after.samples, good.samples);
}

void TestCalibrationCapture::sequenceGapIsRefused() {
    Bench b;
    b.module.setPose(device::CalibrationPose::XUp);
    b.capture.startPose(AxisPose::kPlusX);
    b.advance(2.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    b.module.setLinkFaults(0.0, 0.0, 0.2);
    QVERIFY(!b.runCapture(10.0));
    QVERIFY2(b.capture.message().find("sequence gap") == 0, b.capture.message().c_str());
}

void TestCalibrationCapture::wrongPoseWaitsAndNamesIt() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startPose(AxisPose::kMinusY);
    b.advance(3.0);
    QVERIFY(b.capture.state() == CaptureState::Settling);
    QVERIFY2(b.capture.message().find("-Y (now +Z)") != std::string::npos,
             b.capture.message().c_str());
    b.module.setPose(device::CalibrationPose::YDown);
    QVERIFY(b.runCapture(10.0));
    // −Y up: the mean reads about −1 g on y.
    QVERIFY(b.capture.poses()[static_cast<int>(AxisPose::kMinusY)].accel_mps2.y() < -9.0);
}

void TestCalibrationCapture::lostLinkPausesAndResumes() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startRest();  // 5 s = 500 samples
    b.advance(3.0);
    QVERIFY(b.capture.state() == CaptureState::Capturing);
    const int before = b.capture.capturedSamples();
    QVERIFY(before > 100 && before < 500);
    b.capture.linkLost();
    b.link_up = false;
    b.advance(2.0);  // the module runs on, its output is lost
    QVERIFY(b.capture.state() == CaptureState::Paused);
    QCOMPARE(b.capture.capturedSamples(), before);
    b.link_up = true;
    b.decoder.reset();
    b.capture.linkRestored();
    QVERIFY2(b.runCapture(10.0), b.capture.message().c_str());
    QCOMPARE(b.capture.rest().samples, 500);
    // The mean is that of a still module: the true gyro bias (within noise).
    const core::Calibration truth = b.module.trueCalibration();
    const double t = b.capture.rest().temperature_degc;
    const core::Vec3 tru = truth.gyro_temperature.at(t - truth.temperature_ref_degc);
    const core::Vec3 est = b.capture.rest().gyro_radps;
    BELTNAV_COMPARE_NEAR((est - tru).norm() * core::kRadToDeg, 0.0, 0.08);
}

void TestCalibrationCapture::tooNarrowWarmupIsBiasOnly() {
    Bench b;
    b.module.setPose(device::CalibrationPose::ZUp);
    b.capture.startTemperature(30.0);  // warmed up: flat temperature
    QVERIFY(b.runCapture(40.0));
    QVERIFY(!b.capture.temperatureSpanEnough());
    const auto sol = b.capture.solve(core::Calibration{});
    QVERIFY(!sol.temperature_calibrated);
    QVERIFY(sol.verdict == device::Verdict::Fail);  // no poses, no rate table
    QVERIFY(sol.verdict_reason.find("six-pose") != std::string::npos);
}

// The Verify verdict against calibrations whose error is known by construction. The unit's
// true calibration reads 1 g and 0 °/s within noise. A bias wrong by δ along z, in the +Z up
// pose, shortens |a| by (A⁻¹ δ)_z: 10 mg is over the 5 mg warn limit, 30 mg over the 20 mg fail
// limit. A gyro bias wrong by 1 °/s reads 1 °/s at rest: over 0.5, within 2.
void TestCalibrationCapture::verifyJudgesEachPose() {
    device::CalibrationCaptureSettings settings = Bench::fastSettings();
    settings.verify_duration_s = 4.0;  // two readings' noise differs by ~0.3 mg, not ~0.6
    Bench b(settings);
    const core::Calibration truth = b.module.trueCalibration();
    const double g = core::kStandardGravity_mps2;
    b.module.setPose(device::CalibrationPose::ZUp);
    const auto verify = [&b](const core::Calibration& c) {
        b.capture.startVerify(AxisPose::kPlusZ, c);
        if (!b.runCapture(20.0))
            return device::VerifyReading{};
        return b.capture.verification()[static_cast<std::size_t>(AxisPose::kPlusZ)];
    };
    QCOMPARE(device::summarizeVerification(b.capture.verification()).verified, 0);

    const device::VerifyReading right = verify(truth);
    QVERIFY(right.valid);
    qInfo("true calibration: %.2f mg, %.3f deg/s", right.accel_error_mg,
          right.gyro_norm_radps * core::kRadToDeg);
    QVERIFY(std::abs(right.accel_error_mg) < 2.0);
    QVERIFY(right.verdict == device::Verdict::Pass);
    device::VerificationSummary sum = device::summarizeVerification(b.capture.verification());
    QCOMPARE(sum.verified, 1);
    QVERIFY(sum.verdict == device::Verdict::Pass);

    for (const double delta_mg : {10.0, 30.0}) {
        core::Calibration wrong = truth;
        wrong.accel_bias_mps2.z() += delta_mg / 1000.0 * g;
        const device::VerifyReading r = verify(wrong);
        QVERIFY(r.valid);
        const double expected_mg = right.accel_error_mg - delta_mg * truth.accel_inv_a(2, 2);
        qInfo("bias %.0f mg off: %.2f mg (expected %.2f)", delta_mg, r.accel_error_mg, expected_mg);
        BELTNAV_COMPARE_NEAR(r.accel_error_mg, expected_mg, 1.0);
        QVERIFY(r.verdict == (delta_mg < 20.0 ? device::Verdict::Warn : device::Verdict::Fail));
    }
    sum = device::summarizeVerification(b.capture.verification());
    QCOMPARE(sum.verified, 1);  // the same pose, verified again: the last reading counts
    QCOMPARE(sum.failed, 1);
    QVERIFY(sum.verdict == device::Verdict::Fail);

    core::Calibration drifting = truth;
    drifting.gyro_temperature.k0.x() += 1.0 * core::kDegToRad;
    const device::VerifyReading r = verify(drifting);
    BELTNAV_COMPARE_NEAR(r.gyro_norm_radps * core::kRadToDeg, 1.0, 0.15);
    QVERIFY(r.verdict == device::Verdict::Warn);
    sum = device::summarizeVerification(b.capture.verification());
    QCOMPARE(sum.warned, 1);
    QCOMPARE(sum.failed, 0);
    QVERIFY(sum.verdict == device::Verdict::Warn);
}

QTEST_GUILESS_MAIN(TestCalibrationCapture)
#include "test_calibration_capture.moc"
