// Tests of the whole PDR chain on a synthetic walk built from closed-form kinematics, and on
// the real mobgap recordings.
#include <Eigen/Geometry>
#include <QtTest>
#include <cmath>
#include <cstring>
#include <random>

#include "beltnav/core/pipeline.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr double kG = kStandardGravity_mps2;

// A stand, N steps straight along nav x, a 90° left turn with a raised-cosine rate, straight
// again, a stand. The body is held at a constant tilt, its yaw oscillates about the walking
// direction at stride frequency (extremes at the step crossings), a3D oscillates at step
// frequency. Step k (k = 1..N) completes at the k-th upward 1 g crossing of the vertical
// oscillation, when the body has walked exactly k·L along the path (see walkTruth()).
struct SyntheticWalk {
    double rate_hz = 100.0;
    double stand_s = 5.0;  // before the walk (the initial alignment)
    double end_stand_s = 3.0;
    double step_hz = 2.0;
    double step_length_m = 0.7;
    int steps_before_turn = 16;
    int steps = 36;
    double turn_s = 3.0;
    double turn_rad = kPi / 2;  // left turn after steps_before_turn steps
    double vertical_amplitude_mps2 = 2.5;
    double forward_amplitude_mps2 = 1.0;
    double pelvis_yaw_rad = 5.0 * kDegToRad;
    double roll_rad = 2.0 * kDegToRad;
    double pitch_rad = 4.0 * kDegToRad;
    Vec3 gyro_bias_radps = Vec3(0.3, -0.2, 0.4) * kDegToRad;  // sensor frame
    double accel_noise_mps2 = 0.04;
    double gyro_noise_radps = 0.38 * kDegToRad;
    Mounting mounting = *Mounting::parse("+x-up+y-forward");  // like the mobgap sensor
    unsigned seed = 3;

    double period() const { return 1.0 / step_hz; }
    double speed() const { return step_length_m * step_hz; }
    // Walk time τ from the walk start; the body moves for τ ∈ [T/2, (N + 1/2)·T].
    double moveStart() const { return 0.5 * period(); }
    double moveEnd() const { return (steps + 0.5) * period(); }
    double turnStart() const { return moveStart() + steps_before_turn * period(); }
    double duration() const { return stand_s + (steps + 1) * period() + end_stand_s; }
    double stepTime(int k) const { return stand_s + (k + 0.5) * period(); }

    // Path heading and its rate at walk time τ.
    void pathHeading(double tau, double& psi, double& rate) const {
        const double u = (tau - turnStart()) / turn_s;
        if (u <= 0.0) {
            psi = 0.0;
            rate = 0.0;
        } else if (u >= 1.0) {
            psi = turn_rad;
            rate = 0.0;
        } else {
            psi = turn_rad * (u - std::sin(2 * kPi * u) / (2 * kPi));
            rate = turn_rad / turn_s * (1.0 - std::cos(2 * kPi * u));
        }
    }
    bool moving(double tau) const { return tau >= moveStart() && tau < moveEnd(); }
    double pathSpeed(double tau) const {
        return moving(tau) ? speed() + forward_amplitude_mps2 / (2 * kPi * step_hz) *
                                           std::sin(2 * kPi * step_hz * tau)
                           : 0.0;
    }

    // Noise-free sensor sample at time t.
    ImuSample sample(double t) const {
        const double tau = t - stand_s;
        const double w = 2 * kPi * step_hz;
        const bool bobbing = tau >= 0.0 && tau < (steps + 1) * period();
        double psi = 0.0;
        double psi_rate = 0.0;
        pathHeading(tau, psi, psi_rate);
        // Nav acceleration: vertical bob, speed oscillation along the path, centripetal part.
        Vec3 a_nav = Vec3::Zero();
        // N full bobs (trough then crest, one crest per heel strike) and the closing trough:
        // the vertical oscillation ends with the walk at the (N + 1/2)-th period.
        if (tau >= 0.0 && tau < (steps + 0.5) * period())
            a_nav.z() = -vertical_amplitude_mps2 * std::sin(w * tau);
        if (moving(tau)) {
            const double ds = forward_amplitude_mps2 * std::cos(w * tau);
            const double s = pathSpeed(tau);
            a_nav.x() = ds * std::cos(psi) - s * psi_rate * std::sin(psi);
            a_nav.y() = ds * std::sin(psi) + s * psi_rate * std::cos(psi);
        }
        // Body yaw = path heading + pelvis oscillation (one period per stride = two steps).
        double yaw = psi;
        double yaw_rate = psi_rate;
        if (bobbing) {
            yaw += pelvis_yaw_rad * std::sin(0.5 * w * tau);
            yaw_rate += pelvis_yaw_rad * 0.5 * w * std::cos(0.5 * w * tau);
        }
        const Mat3 r_nb =
            (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
             Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
                .toRotationMatrix();
        const Vec3 f_body = r_nb.transpose() * (a_nav + Vec3(0, 0, kG));
        // Constant roll and pitch: the body rate is the yaw rate about nav z, seen in body.
        const Vec3 w_body = r_nb.transpose() * Vec3(0, 0, yaw_rate);
        const Mat3 sensor_from_body = mounting.bodyFromSensor().transpose();
        ImuSample s;
        s.t_s = t;
        s.accel_mps2 = sensor_from_body * f_body;
        s.gyro_radps = sensor_from_body * w_body + gyro_bias_radps;
        return s;
    }

    std::vector<ImuSample> samples() const {
        std::mt19937 rng(seed);
        std::normal_distribution<double> na(0.0, accel_noise_mps2);
        std::normal_distribution<double> ng(0.0, gyro_noise_radps);
        std::vector<ImuSample> out;
        const int n = static_cast<int>(std::lround(duration() * rate_hz));
        out.reserve(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            ImuSample s = sample(i / rate_hz);
            if (accel_noise_mps2 > 0.0)
                s.accel_mps2 += Vec3(na(rng), na(rng), na(rng));
            if (gyro_noise_radps > 0.0)
                s.gyro_radps += Vec3(ng(rng), ng(rng), ng(rng));
            out.push_back(s);
        }
        return out;
    }

    // True position at walk time τ: ∫ speed·(cos ψ, sin ψ) dτ by Simpson's rule (the integrand
    // is smooth on the moving interval; 2000 panels per second is exact to ~1e-9 m).
    Eigen::Vector2d position(double tau) const {
        const double a = moveStart();
        const double b = std::min(tau, moveEnd());
        if (b <= a)
            return Eigen::Vector2d::Zero();
        const int n = 2 * static_cast<int>(std::ceil((b - a) * 1000.0));
        const double h = (b - a) / n;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (int i = 0; i <= n; ++i) {
            const double x = a + i * h;
            double psi = 0.0;
            double rate = 0.0;
            pathHeading(x, psi, rate);
            const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
            sum += wgt * pathSpeed(x) * Eigen::Vector2d(std::cos(psi), std::sin(psi));
        }
        return sum * h / 3.0;
    }
};

// The step length is the oracle's own: exponent 0 makes Weinberg's model the constant K.
PipelineSettings settingsFor(const SyntheticWalk& walk) {
    PipelineSettings s;
    s.step_length.k = walk.step_length_m;
    s.step_length.exponent = 0.0;
    // The synthetic walk's first and last steps are as long as the others (no gait
    // initiation or stopping step): the paper's model, every step alike.
    s.step_length.walk_end_fraction = 1.0;
    return s;
}

struct RunResult {
    std::vector<PdrStep> steps;
    Pose pose;
};

RunResult runPipeline(const PipelineSettings& settings, const std::vector<ImuSample>& samples) {
    Pipeline p(settings);
    RunResult r;
    for (const ImuSample& s : samples) {
        p.update(s);
        for (const PdrStep& st : p.newSteps())
            r.steps.push_back(st);
    }
    r.pose = p.pose();
    return r;
}

// Feeds `samples` to `p` and tells whether its steps (time, length, position) and final pose
// are bit for bit those of `clean`, which has steps.
bool sameRunAs(Pipeline& p, const std::vector<ImuSample>& samples, const RunResult& clean) {
    std::vector<PdrStep> steps;
    for (const ImuSample& s : samples) {
        p.update(s);
        for (const PdrStep& st : p.newSteps())
            steps.push_back(st);
    }
    if (clean.steps.empty() || steps.size() != clean.steps.size())
        return false;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const double xv[] = {steps[i].event.t_s, steps[i].length_m, steps[i].x_m, steps[i].y_m};
        const double yv[] = {clean.steps[i].event.t_s, clean.steps[i].length_m, clean.steps[i].x_m,
                             clean.steps[i].y_m};
        if (std::memcmp(xv, yv, sizeof xv) != 0)
            return false;
    }
    return std::memcmp(&p.pose(), &clean.pose, sizeof clean.pose) == 0;
}

}  // namespace

class TestPipeline : public QObject {
    Q_OBJECT
  private slots:
    void oracleIsConsistent() {
        // The generator's own closed forms: the path turns by 90°, a step covers L, and a
        // noise-free stand reads 1 g along the sensor's x.
        const SyntheticWalk walk;
        const Eigen::Vector2d p16 = walk.position(walk.stepTime(16) - walk.stand_s);
        BELTNAV_COMPARE_NEAR(p16.x(), 16 * 0.7, 1e-6);
        BELTNAV_COMPARE_NEAR(p16.y(), 0.0, 1e-9);
        double psi = 0.0;
        double rate = 0.0;
        walk.pathHeading(walk.moveEnd(), psi, rate);
        BELTNAV_COMPARE_NEAR(psi, kPi / 2, 1e-12);
        const ImuSample s = walk.sample(1.0);
        QVERIFY(s.accel_mps2.normalized().x() > std::cos(5.0 * kDegToRad));
    }

    void syntheticWalkTurnsLeft() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        Pipeline p(settingsFor(walk));
        for (const ImuSample& s : samples)
            p.update(s);
        // The x-up mounting was found from the stand.
        QVERIFY(p.mountingKnown());
        QCOMPARE(QString::fromStdString(p.mounting().name()), QStringLiteral("+x-up+y-forward"));
        // The body's constant tilt (2° roll, 4° pitch) comes out of the attitude filter.
        BELTNAV_COMPARE_NEAR(p.pose().roll_rad * kRadToDeg, 2.0, 0.3);
        BELTNAV_COMPARE_NEAR(p.pose().pitch_rad * kRadToDeg, 4.0, 0.3);

        // Every step is counted: N complete bobs, the last one flushed when the walker stands.
        const auto& steps = p.steps();
        QCOMPARE(static_cast<int>(steps.size()), walk.steps);
        for (int k = 1; k <= walk.steps; ++k) {
            // Step k is stamped with the crossing that starts its own bob (its heel strike),
            // late by at most the filter delay.
            const double late = steps[k - 1].event.t_s - walk.stepTime(k - 1);
            QVERIFY2(late > -0.02 && late < 0.12, qPrintable(QString::number(late)));
        }

        // Tolerances: gyro noise integrates to σ·√(dt·T) ≈ 0.2° over the 26 s and the
        // 5 s alignment leaves a bias error σ/√500 ≈ 0.017 °/s (≈ 0.35° by the end), so the
        // heading is within ~0.5° (1σ) and the lateral error ≤ 20 m · 0.5° ≈ 0.17 m; the
        // chord-for-arc error in the turn is ≤ L·Δψ²/24 ≈ 8 mm per step. Allow 3σ.
        const Eigen::Vector2d corner = walk.position(walk.stepTime(16) - walk.stand_s);
        const PdrStep& at_corner = steps[15];
        qInfo("corner: DR (%.3f, %.3f) m, truth (%.3f, %.3f) m", at_corner.x_m, at_corner.y_m,
              corner.x(), corner.y());
        BELTNAV_COMPARE_NEAR(at_corner.x_m, corner.x(), 0.1);
        BELTNAV_COMPARE_NEAR(at_corner.y_m, corner.y(), 0.15);
        const Eigen::Vector2d end = walk.position(walk.moveEnd());
        qInfo("end: DR (%.3f, %.3f) m, truth (%.3f, %.3f) m, heading %.2f deg", p.pose().x_m,
              p.pose().y_m, end.x(), end.y(), p.pose().heading_rad * kRadToDeg);
        BELTNAV_COMPARE_NEAR(p.pose().x_m, end.x(), 0.5);
        BELTNAV_COMPARE_NEAR(p.pose().y_m, end.y(), 0.3);
        BELTNAV_COMPARE_NEAR(p.pose().heading_rad * kRadToDeg, 90.0, 1.5);
        // Every intermediate step too (the whole path, not only its ends).
        double worst = 0.0;
        for (int k = 1; k <= walk.steps; ++k) {
            const Eigen::Vector2d truth = walk.position(walk.stepTime(k) - walk.stand_s);
            worst = std::max(
                worst, std::hypot(steps[k - 1].x_m - truth.x(), steps[k - 1].y_m - truth.y()));
        }
        qInfo("worst step position error %.3f m", worst);
        QVERIFY(worst < 0.5);
        // The ZARU saw the stand and estimated the bias (in the body frame).
        const PipelineDiagnostics d = p.diagnostics();
        const Vec3 bias_body = p.mounting().toBody(walk.gyro_bias_radps);
        QVERIFY((d.heading.bias_radps - bias_body).norm() < 0.1 * kDegToRad);
        QVERIFY(d.heading.zaru_periods >= 2);  // the initial and the final stand
        QVERIFY(d.heading.stationary);
    }

    // A belt module is seldom level: a pitched module is how a belt sits on a belly, and a
    // fixed mounting that leaves it on end is an operator's slip (the real walks' sensor
    // tracked with +z up). The turn and the path do not depend on how the module sits.
    void tiltedBodyWalksTheSamePath_data() {
        QTest::addColumn<double>("roll_deg");
        QTest::addColumn<double>("pitch_deg");
        QTest::addColumn<bool>("fixed");
        QTest::newRow("pitch 30 deg") << 0.0 << 30.0 << false;
        QTest::newRow("pitch -40 deg, roll 20 deg") << 20.0 << -40.0 << false;
        QTest::newRow("on end (pitch 89.5 deg), fixed mounting") << 0.0 << 89.5 << true;
    }

    void tiltedBodyWalksTheSamePath() {
        QFETCH(double, roll_deg);
        QFETCH(double, pitch_deg);
        QFETCH(bool, fixed);
        SyntheticWalk walk;
        walk.roll_rad = roll_deg * kDegToRad;
        walk.pitch_rad = pitch_deg * kDegToRad;
        PipelineSettings settings = settingsFor(walk);
        if (fixed) {
            // Auto would turn the module's nearest axis up; this keeps the body on end.
            settings.mounting_mode = MountingMode::kFixed;
            settings.mounting = walk.mounting;
        }
        Pipeline p(settings);
        for (const ImuSample& s : walk.samples())
            p.update(s);
        const auto& steps = p.steps();
        QCOMPARE(static_cast<int>(steps.size()), walk.steps);
        // Tolerances as for the nearly level walk above (noise and bias alone: 0.5° of
        // heading, 1σ), which the rate about the vertical keeps at any tilt.
        const Eigen::Vector2d end = walk.position(walk.moveEnd());
        qInfo("end: DR (%.3f, %.3f) m, truth (%.3f, %.3f) m, heading %.2f deg, turned %.2f deg",
              p.pose().x_m, p.pose().y_m, end.x(), end.y(), p.pose().heading_rad * kRadToDeg,
              p.diagnostics().heading.integrated_yaw_rad * kRadToDeg);
        BELTNAV_COMPARE_NEAR(p.pose().heading_rad * kRadToDeg, 90.0, 1.5);
        BELTNAV_COMPARE_NEAR(p.pose().x_m, end.x(), 0.5);
        BELTNAV_COMPARE_NEAR(p.pose().y_m, end.y(), 0.3);
    }

    // A recording that starts with a turn, the module pitched 30°: the heading has the
    // module's tilt from the first sample, not a level attitude until the attitude's 1 s
    // alignment ends (the turn read 84.4°).
    void aTurnInTheFirstSecondSeesTheTilt() {
        const double pitch = 30.0 * kDegToRad;
        const double rate = 60.0 * kDegToRad;
        PipelineSettings settings;
        settings.mounting_mode = MountingMode::kFixed;  // sensor axes are body axes
        Pipeline p(settings);
        const Mat3 nav_from_body = Eigen::AngleAxisd(pitch, Vec3::UnitY()).toRotationMatrix();
        // 0.3 s still (too short for a bias: the turn is motion, not a steady rate), 1.5 s at
        // 60 °/s about the vertical, then 3 s still.
        for (int i = 0; i <= 480; ++i) {
            const double t = i / 100.0;
            const double r = t > 0.3 - 1e-9 && t < 1.8 - 1e-9 ? rate : 0.0;
            p.update(t, nav_from_body.transpose() * Vec3(0, 0, kG),
                     nav_from_body.transpose() * Vec3(0, 0, r));
        }
        QVERIFY(!p.diagnostics().heading.bias_valid ||
                p.diagnostics().heading.bias_radps.norm() < 1e-12);
        // Noise-free and exact: the trapezoid's half rates at the turn's two ends add up.
        const double turned = p.diagnostics().heading.integrated_yaw_rad * kRadToDeg;
        qInfo("turned %.3f deg", turned);
        BELTNAV_COMPARE_NEAR(turned, 90.0, 0.01);
    }

    void unwrappedStepHeadingCountsWholeTurns() {
        // One and a half turns to the left (540° over 8 s, about 68°/s, as a walker circling
        // a table): the unwrapped step headings differ by the whole turn, while the wrapped
        // ones only say "half a turn" and their step-to-step differences wrap at ±180°.
        SyntheticWalk walk;
        walk.turn_rad = 3.0 * kPi;
        walk.turn_s = 8.0;
        walk.steps = 40;
        walk.steps_before_turn = 8;
        const auto samples = walk.samples();
        Pipeline p(settingsFor(walk));
        for (const ImuSample& s : samples)
            p.update(s);
        const auto& steps = p.steps();
        QCOMPARE(static_cast<int>(steps.size()), walk.steps);
        for (const PdrStep& st : steps)
            BELTNAV_COMPARE_NEAR(st.heading_rad, wrapAngle_rad(st.heading_unwrapped_rad), 1e-12);
        const double turn_deg =
            (steps.back().heading_unwrapped_rad - steps.front().heading_unwrapped_rad) * kRadToDeg;
        qInfo("net turn from unwrapped step headings: %.1f deg (truth 540)", turn_deg);
        BELTNAV_COMPARE_NEAR(turn_deg, 540.0, 3.0);
        // How far the walk turned, for the known-distance check: the whole turn again.
        BELTNAV_COMPARE_NEAR(headingSpread_rad(steps) * kRadToDeg, 540.0, 3.0);
        // The wrapped end headings alone cannot tell 540° from 180°.
        BELTNAV_COMPARE_NEAR(
            std::abs(wrapAngle_rad(steps.back().heading_rad - steps.front().heading_rad)) *
                kRadToDeg,
            180.0, 3.0);
    }

    // The spread is the range of the unwrapped headings, whichever way the walk turned (a
    // turn and back spans the turn), and none for a walk too short to have turned.
    void headingSpreadIsTheRangeTurned() {
        std::vector<PdrStep> steps(4);
        const double unwrapped[] = {0.3, -0.4, 4.1, 3.9};  // past 180°: wrapped, it spans less
        for (std::size_t i = 0; i < steps.size(); ++i) {
            steps[i].heading_unwrapped_rad = unwrapped[i];
            steps[i].heading_rad = wrapAngle_rad(unwrapped[i]);
        }
        BELTNAV_COMPARE_NEAR(headingSpread_rad(steps), 4.5, 1e-15);
        QCOMPARE(headingSpread_rad(std::span(steps).first(1)), 0.0);
        QCOMPARE(headingSpread_rad({}), 0.0);
        // A straight synthetic walk spans only its heading noise.
        SyntheticWalk walk;
        walk.turn_rad = 0.0;
        Pipeline p(settingsFor(walk));
        for (const ImuSample& s : walk.samples())
            p.update(s);
        QCOMPARE(static_cast<int>(p.steps().size()), walk.steps);
        qInfo("straight walk spans %.2f deg", headingSpread_rad(p.steps()) * kRadToDeg);
        QVERIFY(headingSpread_rad(p.steps()) * kRadToDeg < 2.0);
    }

    void stepAverageHeadingBeatsInstantaneous() {
        // The pelvis yaws ±5° within a stride, at its extremes at the step crossings. The
        // average over the step period recovers the walking direction; the instantaneous ψ is
        // off by about the oscillation amplitude.
        SyntheticWalk walk;
        walk.accel_noise_mps2 = 0.0;
        walk.gyro_noise_radps = 0.0;
        const auto samples = walk.samples();
        const RunResult avg = runPipeline(settingsFor(walk), samples);
        PipelineSettings inst_settings = settingsFor(walk);
        inst_settings.step_heading = StepHeadingMode::kInstantaneous;
        const RunResult inst = runPipeline(inst_settings, samples);
        QCOMPARE(avg.steps.size(), inst.steps.size());
        QCOMPARE(static_cast<int>(avg.steps.size()), walk.steps);
        double worst_avg = 0.0;
        double mean_inst = 0.0;
        int n = 0;
        // Straight legs, away from the first step (its window starts with the walk) and the
        // last (flushed: its window ends when the signal has settled, after the walk).
        for (int k = 2; k < walk.steps; ++k) {
            if (k > walk.steps_before_turn && k <= walk.steps_before_turn + 7)
                continue;
            const double truth = k <= walk.steps_before_turn ? 0.0 : kPi / 2;
            worst_avg =
                std::max(worst_avg, std::abs(wrapAngle_rad(avg.steps[k - 1].heading_rad - truth)));
            mean_inst += std::abs(wrapAngle_rad(inst.steps[k - 1].heading_rad - truth));
            ++n;
        }
        mean_inst /= n;
        qInfo(
            "straight-leg step heading error: step average worst %.2f deg, instantaneous "
            "mean %.2f deg",
            worst_avg * kRadToDeg, mean_inst * kRadToDeg);
        QVERIFY(worst_avg < 0.5 * kDegToRad);
        QVERIFY(mean_inst > 3.0 * kDegToRad);
        // The step average also keeps the walk straight: less lateral wander along leg one.
        double wander_avg = 0.0;
        double wander_inst = 0.0;
        for (int k = 1; k <= walk.steps_before_turn; ++k) {
            wander_avg = std::max(wander_avg, std::abs(avg.steps[k - 1].y_m));
            wander_inst = std::max(wander_inst, std::abs(inst.steps[k - 1].y_m));
        }
        qInfo("leg-one lateral wander: %.3f m average, %.3f m instantaneous", wander_avg,
              wander_inst);
        QVERIFY(wander_avg < wander_inst);
    }

    void replaysBitForBit() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        const RunResult a = runPipeline(settingsFor(walk), samples);
        const RunResult b = runPipeline(settingsFor(walk), samples);
        QCOMPARE(a.steps.size(), b.steps.size());
        QVERIFY(!a.steps.empty());
        for (std::size_t i = 0; i < a.steps.size(); ++i) {
            const PdrStep& x = a.steps[i];
            const PdrStep& y = b.steps[i];
            const double xv[] = {x.event.t_s, x.length_m, x.heading_rad, x.x_m, x.y_m};
            const double yv[] = {y.event.t_s, y.length_m, y.heading_rad, y.x_m, y.y_m};
            QVERIFY(std::memcmp(xv, yv, sizeof xv) == 0);
        }
        QVERIFY(std::memcmp(&a.pose, &b.pose, sizeof a.pose) == 0);
        // reset() gives the same run again from one object.
        Pipeline p(settingsFor(walk));
        for (int round = 0; round < 2; ++round) {
            p.reset();
            for (const ImuSample& s : samples)
                p.update(s);
            QVERIFY(std::memcmp(&p.pose(), &a.pose, sizeof a.pose) == 0);
        }
    }

    // The module changes rate twice in one walk (100 -> 200 -> 50 Hz; setSampleRate at each
    // switch). The walk goes on: every step is counted, and each step's instantaneous heading is
    // the heading of exactly (window - 1)/2 samples before, at the rate in force: 4, then 9,
    // then 2. Oracle: the pipeline's own undelayed heading, recorded sample by sample. Right
    // after the switch to a longer delay line the oldest kept value is held until the line
    // has filled (s1 - 5: the five values the 100 Hz line held). Each switch comes a few
    // samples before a step is emitted, so the rebuilt delay line itself is read.
    void aRateChangeKeepsTheWalkAndTheHeadingDelay() {
        SyntheticWalk walk;
        walk.rate_hz = 200.0;
        const auto all = walk.samples();
        PipelineSettings settings = settingsFor(walk);
        settings.mounting_mode = MountingMode::kFixed;
        settings.mounting = walk.mounting;
        settings.step_heading = StepHeadingMode::kInstantaneous;
        settings.step_detector.sample_rate_hz = 100.0;
        std::vector<double> emitted_t;  // when steps are emitted at 100 Hz throughout
        Pipeline reference(settings);
        for (std::size_t i = 0; i < all.size(); i += 2)
            if (reference.update(all[i]) > 0)
                emitted_t.push_back(all[i].t_s);
        QCOMPARE(static_cast<int>(emitted_t.size()), walk.steps);
        const double t1 = emitted_t[8] - 0.022;
        const double t2 = emitted_t[24] - 0.022;
        Pipeline p(settings);
        std::vector<double> heading;  // wrapped ψ after each processed sample
        std::vector<std::pair<std::size_t, double>> emitted;  // sample index, step heading
        std::size_t s1 = 0;
        std::size_t s2 = 0;
        for (std::size_t i = 0; i < all.size(); ++i) {
            const double t = all[i].t_s;
            if (t < t1 ? i % 2 != 0 : t >= t2 && i % 4 != 0)
                continue;
            if (t >= t1 && s1 == 0) {
                s1 = heading.size();
                p.setSampleRate(200.0);
            }
            if (t >= t2 && s2 == 0) {
                s2 = heading.size();
                p.setSampleRate(50.0);
                QCOMPARE(p.settings().step_detector.movingAverageSamples(), 5);
            }
            p.update(all[i]);
            heading.push_back(p.pose().heading_rad);
            for (const PdrStep& st : p.newSteps())
                emitted.emplace_back(heading.size() - 1, st.instantaneous_heading_rad);
        }
        QCOMPARE(static_cast<int>(p.steps().size()), walk.steps);
        int in_b = 0;
        int just_after_switch = 0;  // emitted before the delay line refilled
        for (const auto& [j, psi] : emitted) {
            std::size_t source = j - 4;
            if (j >= s2)
                source = j - 2;
            else if (j >= s1)
                source = std::max(j - 9, s1 - 5);
            in_b += j >= s1 && j < s2;
            just_after_switch += (j >= s1 && j < s1 + 9) + (j >= s2 && j < s2 + 2);
            QCOMPARE(psi, heading[source]);
        }
        QVERIFY(in_b > 5);
        QCOMPARE(just_after_switch, 2);
    }

    // A non-finite sample (a NaN from a bad source, an Inf) would stay in the filters' state
    // for the rest of the walk. Skipped, it is as if it had not come: the run equals, bit for
    // bit, the run on the samples without it; one during the stand too.
    void nonFiniteSamplesAreSkipped() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        std::vector<ImuSample> damaged = samples;
        std::vector<ImuSample> without;
        const std::size_t bad[] = {150, samples.size() / 2, samples.size() / 2 + 37};
        damaged[bad[0]].gyro_radps.z() = kNaN;  // in the initial stand
        damaged[bad[1]].accel_mps2.x() = kNaN;
        damaged[bad[2]].accel_mps2.z() = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < samples.size(); ++i)
            if (i != bad[0] && i != bad[1] && i != bad[2])
                without.push_back(samples[i]);
        Pipeline p(settingsFor(walk));
        QVERIFY(sameRunAs(p, damaged, runPipeline(settingsFor(walk), without)));
        QVERIFY(std::isfinite(p.pose().heading_rad));
        QCOMPARE(p.diagnostics().non_finite_samples, std::int64_t{3});
        QCOMPARE(p.diagnostics().samples, static_cast<std::int64_t>(damaged.size()));
    }

    // A finite reading far beyond any belt-worn sensor's (a garbled line of an imported file)
    // did the same harm: 1e300 m/s² overflowed |a|² and set the gravity level to NaN for
    // good, 1e20 m/s² silenced the step detector for 40 s, and a rate of 1e300 rad/s left a
    // heading no later increment could move. Skipped, the run equals, bit for bit, the run on
    // the samples without them, while a reading just inside the bounds is used.
    void implausibleSamplesAreSkipped() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        const PipelineSettings settings = settingsFor(walk);
        std::vector<ImuSample> damaged = samples;
        std::vector<ImuSample> without;
        const std::size_t bad[] = {150, samples.size() / 2, samples.size() / 2 + 37};
        damaged[bad[0]].accel_mps2.z() = 1e200;  // in the initial stand
        damaged[bad[1]].accel_mps2.x() = -1e20;
        damaged[bad[2]].gyro_radps.y() = 1e300;
        for (std::size_t i = 0; i < samples.size(); ++i)
            if (i != bad[0] && i != bad[1] && i != bad[2])
                without.push_back(samples[i]);
        Pipeline p(settings);
        QVERIFY(sameRunAs(p, damaged, runPipeline(settings, without)));
        QCOMPARE(p.diagnostics().implausible_samples, std::int64_t{3});
        QCOMPARE(p.diagnostics().non_finite_samples, std::int64_t{0});
        QCOMPARE(p.diagnostics().samples, static_cast<std::int64_t>(damaged.size()));

        // At the bounds a reading is still a reading.
        Pipeline edge(settings);
        edge.update(0.0, Vec3(settings.max_accel_mps2, 0.0, 0.0),
                    Vec3(0.0, 0.0, -settings.max_rate_radps));
        QCOMPARE(edge.diagnostics().implausible_samples, std::int64_t{0});
        edge.update(0.01, Vec3(0.0, std::nextafter(settings.max_accel_mps2, 2e3), 0.0),
                    Vec3::Zero());
        edge.update(0.02, Vec3::Zero(),
                    Vec3(std::nextafter(-settings.max_rate_radps, -2e2), 0.0, 0.0));
        QCOMPARE(edge.diagnostics().implausible_samples, std::int64_t{2});
        edge.reset();
        QCOMPARE(edge.diagnostics().implausible_samples, std::int64_t{0});
    }

    // A repeated time stamp (a logger writing one line twice) or one that goes back (a spliced
    // file) would give the filters a time step of zero or less: the step detector refused
    // every step until time caught up. Skipped, the run equals, bit for bit, the run on the
    // samples without them; one during the stand too.
    void outOfOrderSamplesAreSkipped() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        const std::size_t mid = samples.size() / 2;
        std::vector<ImuSample> damaged;
        for (std::size_t i = 0; i < samples.size(); ++i) {
            damaged.push_back(samples[i]);
            if (i == 120 || i == mid)
                damaged.push_back(samples[i]);  // the same time again, the same values
            if (i == mid + 40) {
                ImuSample back = samples[i - 30];  // 0.3 s back, with other values
                back.accel_mps2 += Vec3(1.0, -2.0, 3.0);
                damaged.push_back(back);
            }
        }
        const RunResult clean = runPipeline(settingsFor(walk), samples);
        Pipeline p(settingsFor(walk));
        QVERIFY(sameRunAs(p, damaged, clean));
        QCOMPARE(p.diagnostics().out_of_order_samples, std::int64_t{3});
        QCOMPARE(p.diagnostics().non_finite_samples, std::int64_t{0});
        QCOMPARE(p.diagnostics().samples, static_cast<std::int64_t>(damaged.size()));
        // reset() forgets the last time: the same walk again is taken whole.
        p.reset();
        QVERIFY(sameRunAs(p, samples, clean));
        QCOMPARE(p.diagnostics().out_of_order_samples, std::int64_t{0});
    }

    // A dropped link leaves a hole in the samples. One longer than the attitude filter's
    // max_dt_s (0.5 s) restarts the filters, so it is counted, with its length taken from the
    // samples on either side; a shorter one is integrated across and is not a gap.
    void gapsAreCounted() {
        const SyntheticWalk walk;
        const auto samples = walk.samples();
        const std::size_t mid = samples.size() / 2;
        const auto cut = [&](std::size_t i) {
            return (i >= mid && i < mid + 150) ||        // 1.5 s gone: a gap
                   (i >= mid + 400 && i < mid + 440) ||  // 0.4 s: integrated across
                   (i >= mid + 600 && i < mid + 660);    // 0.6 s: a gap
        };
        std::vector<ImuSample> holed;
        for (std::size_t i = 0; i < samples.size(); ++i)
            if (!cut(i))
                holed.push_back(samples[i]);
        const double first = samples[mid + 150].t_s - samples[mid - 1].t_s;
        const double second = samples[mid + 660].t_s - samples[mid + 599].t_s;
        const double short_one = samples[mid + 440].t_s - samples[mid + 399].t_s;
        const PipelineSettings settings = settingsFor(walk);
        QVERIFY(short_one < settings.attitude.max_dt_s && second > settings.attitude.max_dt_s);

        Pipeline p(settings);
        for (const ImuSample& sample : holed)
            p.update(sample);
        QCOMPARE(p.diagnostics().time_gaps, std::int64_t{2});
        QCOMPARE(p.diagnostics().time_gap_s, first + second);
        QCOMPARE(p.diagnostics().longest_gap_s, first);

        Pipeline whole(settings);
        for (const ImuSample& sample : samples)
            whole.update(sample);
        QCOMPARE(whole.diagnostics().time_gaps, std::int64_t{0});
        QCOMPARE(whole.diagnostics().time_gap_s, 0.0);
        p.reset();
        QCOMPARE(p.diagnostics().time_gaps, std::int64_t{0});
        QCOMPARE(p.diagnostics().longest_gap_s, 0.0);
    }

    void fixedMountingSkipsDetection() {
        SyntheticWalk walk;
        PipelineSettings s = settingsFor(walk);
        s.mounting_mode = MountingMode::kFixed;
        s.mounting = walk.mounting;
        const auto samples = walk.samples();
        Pipeline fixed(s);
        fixed.update(samples.front());
        QVERIFY(fixed.mountingKnown());
        for (std::size_t i = 1; i < samples.size(); ++i)
            fixed.update(samples[i]);
        // The auto mode finds the same mounting and replays the stand: identical results.
        const RunResult autod = runPipeline(settingsFor(walk), samples);
        QVERIFY(std::memcmp(&fixed.pose(), &autod.pose, sizeof autod.pose) == 0);
        QCOMPARE(fixed.steps().size(), autod.steps.size());
    }

    void levelledMountingRemovesTilt() {
        SyntheticWalk walk;
        PipelineSettings s = settingsFor(walk);
        s.mounting_mode = MountingMode::kAutoLevelled;
        Pipeline p(s);
        for (const ImuSample& x : walk.samples())
            p.update(x);
        BELTNAV_COMPARE_NEAR(p.pose().roll_rad * kRadToDeg, 0.0, 0.3);
        BELTNAV_COMPARE_NEAR(p.pose().pitch_rad * kRadToDeg, 0.0, 0.3);
        QCOMPARE(static_cast<int>(p.steps().size()), walk.steps);
        BELTNAV_COMPARE_NEAR(p.pose().heading_rad * kRadToDeg, 90.0, 1.5);
    }

    void mobgapStandsAndStraightWalks() {
        // Real lower-back walks: the stand gives x up; over a straight Test5 bout the steps
        // are the reference's contacts (±1) and the heading barely changes.
        const QStringList files = beltnav::test::mobgapRecordings();
        QVERIFY(!files.isEmpty());
        for (const QString& path : files) {
            beltnav::test::RealWalk walk;
            QString error;
            QVERIFY2(beltnav::test::loadRealWalk(path, walk, &error), qPrintable(error));
            Pipeline p;
            for (const ImuSample& s : walk.samples)
                p.update(s);
            QVERIFY2(p.mountingKnown(), qPrintable(walk.name));
            QCOMPARE(p.mounting().upAxis(), SensorAxis::PosX);
            QVERIFY(std::isfinite(p.pose().x_m) && std::isfinite(p.pose().heading_rad));
            if (!walk.name.contains(QStringLiteral("Test5")))
                continue;
            const auto& bout = walk.bouts.front();
            int in_bout = 0;
            double first = kNaN;
            double last = kNaN;
            for (const PdrStep& st : p.steps()) {
                if (st.event.t_s < bout.start_s - 0.5 || st.event.t_s > bout.end_s + 0.5)
                    continue;
                if (std::isnan(first))
                    first = st.heading_rad;
                last = st.heading_rad;
                ++in_bout;
            }
            const double turn_deg = wrapAngle_rad(last - first) * kRadToDeg;
            qInfo("%s: %d steps in the bout (reference %zu), heading change %.1f deg",
                  qPrintable(walk.name), in_bout, bout.initial_contacts_s.size(), turn_deg);
            QVERIFY2(std::abs(in_bout - static_cast<int>(bout.initial_contacts_s.size())) <= 1,
                     qPrintable(walk.name));
            // A straight 5 m walk: within ±10° (pelvis yaw and a real walker's drift; 4-7°
            // measured).
            QVERIFY2(std::abs(turn_deg) < 10.0, qPrintable(walk.name));
        }
    }
};

QTEST_APPLESS_MAIN(TestPipeline)
#include "test_pipeline.moc"
