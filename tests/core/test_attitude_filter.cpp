// Tests of the complementary roll/pitch filter against poses built from the Euler convention.
#include <Eigen/Geometry>
#include <QtTest>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "beltnav/core/attitude_filter.h"
#include "beltnav/core/mounting.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr double kG = kStandardGravity_mps2;
constexpr double kRate_hz = 100.0;

// R_nav_from_body = Rz(ψ)·Ry(θ)·Rx(φ), built with Eigen independently of the filter's formulas.
Mat3 navFromBody(double roll, double pitch, double yaw = 0.0) {
    return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
            Eigen::AngleAxisd(roll, Vec3::UnitX()))
        .toRotationMatrix();
}

// Specific force at rest seen in the body frame.
Vec3 restForce(double roll, double pitch) {
    return navFromBody(roll, pitch).transpose() * Vec3(0, 0, kG);
}

double angleDiff(double a, double b) {
    return wrapAngle_rad(a - b);
}

struct Noise {
    std::mt19937 rng{7};
    std::normal_distribution<double> accel{0.0, 0.04};             // ~1 LSB
    std::normal_distribution<double> gyro{0.0, 0.38 * kDegToRad};  // ITG3200 datasheet
    Vec3 a() { return {accel(rng), accel(rng), accel(rng)}; }
    Vec3 w() { return {gyro(rng), gyro(rng), gyro(rng)}; }
};

}  // namespace

class TestAttitudeFilter : public QObject {
    Q_OBJECT
  private slots:
    // wrapAngle_rad() returns an angle already in (−π, π] without calling remainder(); the
    // result must be bit for bit what remainder() gives, at the edges too, and in range.
    void wrappingIsExactAndInRange() {
        auto reference = [](double a) {
            const double r = std::remainder(a, 2.0 * kPi);
            return r <= -kPi ? r + 2.0 * kPi : r;
        };
        std::vector<double> angles = {0.0,        -0.0,      kPi,        -kPi,   2.0 * kPi,
                                      -2.0 * kPi, 3.0 * kPi, -3.0 * kPi, 1e6,    -1e6,
                                      7.5,        -7.5,      1e-300,     -1e-300};
        for (const double edge : {kPi, -kPi, 2.0 * kPi, -2.0 * kPi})
            for (const double to : {0.0, 10.0, -10.0}) {
                double a = edge;
                for (int i = 0; i < 3; ++i) {
                    a = std::nextafter(a, to);
                    angles.push_back(a);
                }
            }
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(-40.0, 40.0);
        for (int i = 0; i < 100000; ++i)
            angles.push_back(u(rng));
        for (const double a : angles) {
            const double got = wrapAngle_rad(a);
            const double want = reference(a);
            QVERIFY2(std::memcmp(&got, &want, sizeof got) == 0,
                     qPrintable(QStringLiteral("%1: %2 against %3")
                                    .arg(a, 0, 'g', 17)
                                    .arg(got, 0, 'g', 17)
                                    .arg(want, 0, 'g', 17)));
            QVERIFY(got > -kPi && got <= kPi);
        }
        QCOMPARE(wrapAngle_rad(kPi), kPi);
        QCOMPARE(wrapAngle_rad(-kPi), kPi);
        QVERIFY(std::isnan(wrapAngle_rad(kNaN)));
    }

    void accelAnglesOfTiltedPoses() {
        // Closed-form poses away from gimbal lock, including roll beyond ±90°.
        for (double roll_deg : {-170.0, -100.0, -30.0, 0.0, 25.0, 95.0, 179.0}) {
            for (double pitch_deg : {-80.0, -35.0, 0.0, 10.0, 60.0, 85.0}) {
                double roll = 0.0;
                double pitch = 0.0;
                const Vec3 f = restForce(roll_deg * kDegToRad, pitch_deg * kDegToRad);
                QVERIFY(AttitudeFilter::accelAngles(f, roll, pitch));
                BELTNAV_COMPARE_NEAR(angleDiff(roll, roll_deg * kDegToRad) * kRadToDeg, 0.0, 1e-9);
                BELTNAV_COMPARE_NEAR(pitch * kRadToDeg, pitch_deg, 1e-9);
            }
        }
    }

    void sixStaticPoses_data() {
        QTest::addColumn<Vec3>("up");  // the sensor axis pointing up (= specific force direction)
        QTest::addColumn<double>("roll_deg");
        QTest::addColumn<double>("pitch_deg");
        QTest::addColumn<bool>("gimbal");
        QTest::newRow("z up") << Vec3(0, 0, 1) << 0.0 << 0.0 << false;
        QTest::newRow("z down") << Vec3(0, 0, -1) << 180.0 << 0.0 << false;
        QTest::newRow("y up") << Vec3(0, 1, 0) << 90.0 << 0.0 << false;
        QTest::newRow("y down") << Vec3(0, -1, 0) << -90.0 << 0.0 << false;
        // Gimbal lock: roll is not observable and is held at 0 after the alignment.
        QTest::newRow("x up") << Vec3(1, 0, 0) << 0.0 << -90.0 << true;
        QTest::newRow("x down") << Vec3(-1, 0, 0) << 0.0 << 90.0 << true;
    }

    void sixStaticPoses() {
        QFETCH(Vec3, up);
        QFETCH(double, roll_deg);
        QFETCH(double, pitch_deg);
        QFETCH(bool, gimbal);
        // The oracle: the pose's Euler angles reproduce the force through the convention.
        if (!gimbal)
            QVERIFY(restForce(roll_deg * kDegToRad, pitch_deg * kDegToRad).isApprox(kG * up));
        else
            BELTNAV_COMPARE_NEAR(restForce(0.0, pitch_deg * kDegToRad).dot(up), kG, 1e-9);

        AttitudeFilter filter;
        Noise noise;
        for (int i = 0; i < 1000; ++i)
            filter.update(i / kRate_hz, kG * up + noise.a(), noise.w());
        const AttitudeDiagnostics& d = filter.diagnostics();
        QVERIFY(d.aligned);
        QCOMPARE(d.gimbal_lock, gimbal);
        QVERIFY(!d.accel_gated);
        BELTNAV_COMPARE_NEAR(filter.pitch_rad() * kRadToDeg, pitch_deg, 0.5);
        BELTNAV_COMPARE_NEAR(angleDiff(filter.roll_rad(), roll_deg * kDegToRad) * kRadToDeg, 0.0,
                             gimbal ? 1e-12 : 0.5);
        if (!gimbal) {
            QVERIFY(d.accel_roll_defined);
            BELTNAV_COMPARE_NEAR(angleDiff(d.accel_roll_rad, roll_deg * kDegToRad) * kRadToDeg, 0.0,
                                 1.0);
        } else {
            // Exactly ±1 g along x: the y, z components are pure noise.
            QVERIFY(!d.accel_roll_defined);
        }
    }

    void sixPosesLevelAfterAutoMounting() {
        // Each up axis, tilted 4°: the detected axis-aligned mounting leaves only the 4° tilt,
        // which the filter reports as roll/pitch; the levelled mounting leaves none.
        for (const Vec3& up : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                               Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
            const Vec3 side = up.x() != 0.0 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
            const Vec3 f = kG * (std::cos(4.0 * kDegToRad) * up + std::sin(4.0 * kDegToRad) * side);
            const UpAxisDetection det = UpAxisDetector::detect(f);
            QVERIFY(axisVector(det.up).isApprox(up));
            for (int levelled = 0; levelled < 2; ++levelled) {
                const Mounting& m = levelled ? det.levelled : det.mounting;
                AttitudeFilter filter;
                for (int i = 0; i < 300; ++i)
                    filter.update(i / kRate_hz, m.toBody(f), Vec3::Zero());
                const double tilt =
                    std::acos(std::cos(filter.roll_rad()) * std::cos(filter.pitch_rad()));
                BELTNAV_COMPARE_NEAR(tilt * kRadToDeg, levelled ? 0.0 : 4.0, 1e-6);
            }
        }
    }

    void rollRateIntegratesThroughEq9() {
        // A rigid rotation about body x at 30°/s for 3 s from level, gravity turning with it;
        // a huge tau leaves the gyro path alone.
        AttitudeFilterSettings s;
        s.tau_s = 1e9;
        s.alignment_s = 0.0;
        AttitudeFilter filter(s);
        const double w = 30.0 * kDegToRad;
        for (int i = 0; i <= 300; ++i) {
            const double t = i / kRate_hz;
            filter.update(t, restForce(w * t, 0.0), Vec3(w, 0, 0));
        }
        BELTNAV_COMPARE_NEAR(filter.roll_rad() * kRadToDeg, 90.0, 1e-6);
        BELTNAV_COMPARE_NEAR(filter.diagnostics().gyro_roll_rad * kRadToDeg, 90.0, 1e-6);
        BELTNAV_COMPARE_NEAR(filter.pitch_rad(), 0.0, 1e-9);
    }

    void pitchAtRollCouplesThroughC() {
        // Rolled 90° (y up), a rate about body z is a pitch change: θ̇ = cosφ·ωy − sinφ·ωz.
        AttitudeFilterSettings s;
        s.tau_s = 1e9;
        s.alignment_s = 0.0;
        AttitudeFilter filter(s);
        const double w = -20.0 * kDegToRad;
        for (int i = 0; i <= 100; ++i) {
            const double t = i / kRate_hz;
            filter.update(t, restForce(kPi / 2, -w * t), Vec3(0, 0, w));
        }
        BELTNAV_COMPARE_NEAR(filter.pitch_rad() * kRadToDeg, 20.0, 0.01);
        BELTNAV_COMPARE_NEAR(filter.roll_rad() * kRadToDeg, 90.0, 0.5);
    }

    void gyroBiasSteadyStateIsBiasTimesTau() {
        // First-order complementary filter: a constant rate error b settles at b·tau, while the
        // gyro-only angle grows as b·t.
        const double b = 0.5 * kDegToRad;
        for (double tau : {1.0, 2.0, 4.0}) {
            AttitudeFilterSettings s;
            s.tau_s = tau;
            AttitudeFilter filter(s);
            const double t_end = 1.0 + 20.0 * tau;
            for (int i = 0; i / kRate_hz <= t_end; ++i)
                filter.update(i / kRate_hz, Vec3(0, 0, kG), Vec3(b, 0, 0));
            BELTNAV_COMPARE_NEAR(filter.roll_rad(), b * tau, 0.02 * b * tau);
            BELTNAV_COMPARE_NEAR(filter.diagnostics().gyro_roll_rad, b * (t_end - 1.0), 1e-3);
        }
    }

    void convergesToAccelWithTimeConstant() {
        // Start aligned level; the body is then at 10° roll (gyro silent): the error decays as
        // exp(−t/tau).
        AttitudeFilterSettings s;
        s.tau_s = 2.0;
        s.alignment_s = 0.0;
        AttitudeFilter filter(s);
        filter.update(0.0, Vec3(0, 0, kG), Vec3::Zero());
        const Vec3 f = restForce(10.0 * kDegToRad, 0.0);
        int i = 1;
        for (; i / kRate_hz <= 2.0; ++i)
            filter.update(i / kRate_hz, f, Vec3::Zero());
        const double expected = 10.0 * (1.0 - std::exp(-(i - 1) / kRate_hz / s.tau_s));
        BELTNAV_COMPARE_NEAR(filter.roll_rad() * kRadToDeg, expected, 0.05);
    }

    // tau ≤ 0 is the accelerometer alone: the angles follow the pose's closed form at once,
    // a repeated time stamp included (with tau 0 it used to make k = 0/0, NaN for good).
    void zeroOrNegativeTauIsAccelerometerOnly() {
        for (const double tau : {0.0, -0.01}) {
            AttitudeFilterSettings s;
            s.tau_s = tau;
            s.alignment_s = 0.0;
            AttitudeFilter filter(s);
            filter.update(0.0, Vec3(0, 0, kG), Vec3::Zero());
            const double roll = 20.0 * kDegToRad;
            const double pitch = -15.0 * kDegToRad;
            const Vec3 f = restForce(roll, pitch);
            filter.update(0.01, f, Vec3(0.3, -0.2, 0.1));  // the gyro is overruled
            filter.update(0.01, f, Vec3(0.3, -0.2, 0.1));  // the same time again
            QVERIFY(std::isfinite(filter.roll_rad()) && std::isfinite(filter.pitch_rad()));
            BELTNAV_COMPARE_NEAR(filter.roll_rad(), roll, 1e-9);
            BELTNAV_COMPARE_NEAR(filter.pitch_rad(), pitch, 1e-9);
        }
    }

    void gatesLinearAcceleration() {
        AttitudeFilterSettings gated;  // no gate by default (see the next test)
        gated.accel_gate_mps2 = 2.0;
        AttitudeFilter filter(gated);
        for (int i = 0; i < 200; ++i)
            filter.update(i / kRate_hz, Vec3(0, 0, kG), Vec3::Zero());
        // 0.5 s of an 8 m/s² sideways push: |f| = 12.7 m/s², beyond the 2 m/s² gate.
        for (int i = 200; i < 250; ++i) {
            filter.update(i / kRate_hz, Vec3(0, 8.0, kG), Vec3::Zero());
            QVERIFY(filter.diagnostics().accel_gated);
        }
        BELTNAV_COMPARE_NEAR(filter.roll_rad(), 0.0, 1e-12);
        // Ungated, the same push would have rolled the estimate towards atan(8/9.8) = 39°.
        AttitudeFilterSettings open;
        open.accel_gate_mps2 = 1e9;
        AttitudeFilter ungated(open);
        for (int i = 0; i < 250; ++i)
            ungated.update(i / kRate_hz, Vec3(0, i < 200 ? 0.0 : 8.0, kG), Vec3::Zero());
        QVERIFY(ungated.roll_rad() > 3.0 * kDegToRad);
    }

    // A gait swings |f| past g ± 2 m/s² at fixed points of each step. Here the forward
    // acceleration averages zero but is positive where the vertical one peaks (a_x = −1.5·cos 2ωt,
    // a_z = 3·sin ωt): a gate on ||f| − g| skips those samples and biases pitch by degrees; the
    // default filter (no gate) sees every sample and settles on the true level.
    void noStrideLockedBiasByDefault() {
        const auto meanPitch_deg = [](const AttitudeFilterSettings& settings) {
            AttitudeFilter filter(settings);
            const double w = 2.0 * kPi * 2.0;
            double sum = 0.0;
            int n = 0;
            for (int i = 0; i < 3000; ++i) {
                const double t = i / kRate_hz;
                const Vec3 f(-1.5 * std::cos(2.0 * w * t), 0.0, kG + 3.0 * std::sin(w * t));
                filter.update(t, f, Vec3::Zero());
                if (t >= 20.0) {
                    sum += filter.pitch_rad();
                    ++n;
                }
            }
            return sum / n * kRadToDeg;
        };
        const double open = meanPitch_deg(AttitudeFilterSettings{});
        AttitudeFilterSettings gated;
        gated.accel_gate_mps2 = 2.0;
        const double with_gate = meanPitch_deg(gated);
        qInfo("mean pitch over the last 10 s: %.2f deg without a gate, %.2f deg with 2 m/s^2", open,
              with_gate);
        BELTNAV_COMPARE_NEAR(open, 0.0, 0.3);
        QVERIFY(std::abs(with_gate) > 2.0);
    }

    void alignmentUsesTheMeanOfTheStand() {
        // Noisy stand at a known tilt: the alignment averages it, and the gyro is ignored
        // meanwhile (a large rate during the stand leaves no trace).
        Noise noise;
        noise.accel = std::normal_distribution<double>(0.0, 0.5);
        AttitudeFilter filter;
        const Vec3 f = restForce(-12.0 * kDegToRad, 6.0 * kDegToRad);
        for (int i = 0; i <= 100; ++i) {
            QVERIFY(!filter.diagnostics().aligned);
            filter.update(i / kRate_hz, f + noise.a(), Vec3(1.0, 1.0, 1.0));
        }
        QVERIFY(filter.diagnostics().aligned);
        QCOMPARE(filter.diagnostics().alignment_samples, 101);
        BELTNAV_COMPARE_NEAR(filter.roll_rad() * kRadToDeg, -12.0, 0.5);
        BELTNAV_COMPARE_NEAR(filter.pitch_rad() * kRadToDeg, 6.0, 0.5);
    }

    // Until the alignment ends, the angles are the mean so far (the heading integrates with
    // them), not level.
    void anglesBeforeTheAlignmentAreTheMeanSoFar() {
        AttitudeFilter filter;
        const Vec3 f = restForce(8.0 * kDegToRad, -30.0 * kDegToRad);
        filter.update(0.0, f, Vec3::Zero());
        QVERIFY(!filter.diagnostics().aligned);
        BELTNAV_COMPARE_NEAR(filter.roll_rad() * kRadToDeg, 8.0, 1e-9);
        BELTNAV_COMPARE_NEAR(filter.pitch_rad() * kRadToDeg, -30.0, 1e-9);
        BELTNAV_COMPARE_NEAR(filter.trig().sin_pitch, std::sin(-30.0 * kDegToRad), 1e-12);
    }

    // After a gap (a dropped link) the filter aligns again on the mean of the next second,
    // not on the first sample: a walk's samples carry the gait's accelerations.
    void aGapAlignsAgainOnTheMean() {
        AttitudeFilter filter;
        const double roll = 10.0 * kDegToRad;
        const double pitch = 20.0 * kDegToRad;
        const Vec3 f = restForce(roll, pitch);
        for (int i = 0; i < 300; ++i)
            filter.update(i / kRate_hz, f, Vec3::Zero());
        QVERIFY(filter.diagnostics().aligned);
        // After a 1 s gap, a 2 Hz forward sway of ±3 m/s² in the body frame (whole periods
        // average to zero); the first sample after the gap is at its crest.
        const double t_back = 4.0;
        for (int i = 0; i <= 100; ++i) {
            const double t = t_back + i / kRate_hz;
            const Vec3 sway(3.0 * std::cos(2.0 * kPi * 2.0 * (t - t_back)), 0.0, 0.0);
            filter.update(t, f + sway, Vec3::Zero());
            if (i == 0) {
                QVERIFY(!filter.diagnostics().aligned);
                QCOMPARE(filter.diagnostics().realignments, 1);
            }
        }
        QVERIFY(filter.diagnostics().aligned);
        QCOMPARE(filter.diagnostics().alignment_samples, 101);
        // The mean of 101 samples of two whole periods (and one more crest) is off by at most
        // 3/101 m/s² forward: under 0.2°. Snapping to the first sample was 18° off in pitch.
        BELTNAV_COMPARE_NEAR(angleDiff(filter.roll_rad(), roll) * kRadToDeg, 0.0, 0.2);
        BELTNAV_COMPARE_NEAR(angleDiff(filter.pitch_rad(), pitch) * kRadToDeg, 0.0, 0.2);
    }

    void replaysBitForBit() {
        auto run = [] {
            AttitudeFilter filter;
            Noise noise;
            double acc = 0.0;
            for (int i = 0; i < 2000; ++i) {
                const double t = i / kRate_hz;
                filter.update(t, restForce(0.3 * std::sin(t), 0.2 * std::cos(2 * t)) + noise.a(),
                              Vec3(0.3 * std::cos(t), -0.4 * std::sin(2 * t), 0.0) + noise.w());
                acc += filter.roll_rad() * 1e3 + filter.pitch_rad();
            }
            return acc;
        };
        QCOMPARE(run(), run());
    }
};

QTEST_APPLESS_MAIN(TestAttitudeFilter)
#include "test_attitude_filter.moc"
