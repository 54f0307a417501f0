// Tests of the gyro heading: Euler yaw kinematics and the rate about the vertical, integration,
// ZARU bias removal, alignment.
#include <QtTest>
#include <random>

#include "beltnav/core/heading_estimator.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr double kRate_hz = 100.0;
constexpr double kDt = 1.0 / kRate_hz;

// Body rate of a body held at roll φ, pitch θ while its yaw turns at ψ̇ (inverse of eq. 9).
Vec3 bodyRateForYaw(double roll, double pitch, double yaw_rate) {
    return {-std::sin(pitch) * yaw_rate, std::sin(roll) * std::cos(pitch) * yaw_rate,
            std::cos(roll) * std::cos(pitch) * yaw_rate};
}

struct GyroNoise {
    std::mt19937 rng{11};
    std::normal_distribution<double> n{0.0, 0.38 * kDegToRad};
    Vec3 operator()() { return {n(rng), n(rng), n(rng)}; }
};

// Walking-like pelvis rates: zero-mean oscillations well above the ZARU threshold.
Vec3 swayRate(double t) {
    return {0.3 * std::sin(2 * kPi * 1.9 * t), 0.25 * std::sin(2 * kPi * 0.95 * t + 0.4),
            0.35 * std::sin(2 * kPi * 0.95 * t + 1.1)};
}

}  // namespace

class TestHeadingEstimator : public QObject {
    Q_OBJECT
  private slots:
    void pureTurnIntegratesTo90_data() {
        QTest::addColumn<double>("roll_deg");
        QTest::addColumn<double>("pitch_deg");
        QTest::addColumn<bool>("euler");
        for (const bool euler : {false, true}) {
            const char* name = euler ? "Euler" : "vertical";
            QTest::addRow("level, %s", name) << 0.0 << 0.0 << euler;
            QTest::addRow("tilted like the mobgap sensor, %s", name) << 6.0 << -9.0 << euler;
            QTest::addRow("strongly tilted, %s", name) << -35.0 << 40.0 << euler;
        }
    }

    void pureTurnIntegratesTo90() {
        QFETCH(double, roll_deg);
        QFETCH(double, pitch_deg);
        QFETCH(bool, euler);
        const double roll = roll_deg * kDegToRad;
        const double pitch = pitch_deg * kDegToRad;
        // 5 s stand (alignment), a 90° left turn at 45°/s (2 s), then 3 s still, with sensor
        // noise and a constant bias the alignment must remove. With the attitude exact both
        // rates are the turn's.
        const Vec3 bias = Vec3(0.4, -0.3, 0.6) * kDegToRad;
        HeadingEstimatorSettings settings;
        settings.yaw_rate = euler ? YawRateMode::kEuler : YawRateMode::kVertical;
        HeadingEstimator est(settings);
        GyroNoise noise;
        const double rate = 45.0 * kDegToRad;
        for (int i = 0; i < 1000; ++i) {
            const double t = i * kDt;
            const bool turning = t >= 5.0 && t < 7.0 - 1e-9;
            const Vec3 w = bodyRateForYaw(roll, pitch, turning ? rate : 0.0) + bias + noise();
            est.update(t, w, roll, pitch);
            if (t < 5.0)
                QCOMPARE(est.heading_rad(), 0.0);  // held during the initial stand
        }
        BELTNAV_COMPARE_NEAR(est.heading_rad() * kRadToDeg, 90.0, 0.5);
        QVERIFY((est.bias_radps() - bias).norm() < 0.05 * kDegToRad);
    }

    void rightTurnDecreasesHeadingAndWraps() {
        HeadingEstimatorSettings s;
        s.alignment_s = 0.0;
        s.initial_heading_rad = 170.0 * kDegToRad;
        HeadingEstimator est(s);
        // −60°/s from the second sample for 5 s: the trapezoid gives the first interval half
        // the rate, so ∫ψ̇ = −299.7° and ψ = 170° − 299.7° wraps to −129.7°.
        for (int i = 0; i <= 500; ++i)
            est.update(i * kDt, Vec3(0, 0, i == 0 ? 0.0 : -60.0 * kDegToRad), 0.0, 0.0);
        BELTNAV_COMPARE_NEAR(est.unwrappedHeading_rad() * kRadToDeg, 170.0 - 300.0 + 0.3, 1e-6);
        BELTNAV_COMPARE_NEAR(est.heading_rad() * kRadToDeg, -129.7, 1e-6);
        BELTNAV_COMPARE_NEAR(est.diagnostics().integrated_yaw_rad * kRadToDeg, -299.7, 1e-6);
    }

    void gimbalLockTurnsAboutBodyX() {
        // x up (pitch −90°): a turn about the vertical is a rate about body x.
        HeadingEstimatorSettings s;
        s.alignment_s = 0.0;
        HeadingEstimator est(s);
        const double pitch = -kPi / 2;
        for (int i = 0; i <= 200; ++i)
            est.update(i * kDt, bodyRateForYaw(0.0, pitch, 45.0 * kDegToRad), 0.0, pitch);
        BELTNAV_COMPARE_NEAR(est.heading_rad() * kRadToDeg, 90.0, 1e-6);
    }

    // The paper's ψ̇ (eq. 9's third row) is exact with an exact attitude; with the attitude
    // off by δ in pitch it errs to first order in δ·tan θ, the rate about the vertical only
    // to second order (cos δ). Closed forms for a body at roll 0 turning at r about nav z.
    void yawRateAgainstAttitudeErrors() {
        const double r = 0.8;
        for (double pitch_deg : {0.0, 30.0, -60.0, 85.0}) {
            const double pitch = pitch_deg * kDegToRad;
            const Vec3 w = bodyRateForYaw(0.0, pitch, r);
            for (double err_deg : {0.0, 3.0, -5.0}) {
                const double est = pitch + err_deg * kDegToRad;
                const AttitudeTrig c = attitudeTrig(0.0, est);
                BELTNAV_COMPARE_NEAR(HeadingEstimator::verticalRate(c, w),
                                     r * std::cos(err_deg * kDegToRad), 1e-12);
                BELTNAV_COMPARE_NEAR(HeadingEstimator::yawRate(c, w),
                                     r * std::cos(pitch) / std::cos(est), 1e-12);
            }
        }
        // On end (x up) only ω_x is about the vertical, as in the Euler rule's gimbal lock.
        const Vec3 w(0.3, -0.2, 0.1);
        BELTNAV_COMPARE_NEAR(HeadingEstimator::verticalRate(attitudeTrig(0.4, -kPi / 2), w), 0.3,
                             1e-12);
        BELTNAV_COMPARE_NEAR(HeadingEstimator::yawRate(attitudeTrig(0.4, -kPi / 2), w), 0.3, 1e-12);
    }

    void zaruRemovesConstantBias() {
        // No alignment: the walk starts at once. 20 s moving, 10 s standing, 60 s moving; the
        // truth heading never changes (zero-mean sway), so any heading change is drift.
        const Vec3 bias = Vec3(0.2, -0.3, 0.5) * kDegToRad;
        auto run = [&](double threshold_radps, double& drift_after_stand_deg,
                       HeadingDiagnostics& diag) {
            HeadingEstimatorSettings s;
            s.alignment_s = 0.0;
            s.stationary_rate_radps = threshold_radps;
            HeadingEstimator est(s);
            GyroNoise noise;
            double heading_after_stand = 0.0;
            for (int i = 0; i < 9000; ++i) {
                const double t = i * kDt;
                const bool standing = t >= 20.0 && t < 30.0;
                // The sway's yaw component has zero mean over each leg (whole periods).
                const Vec3 w = (standing ? Vec3::Zero() : swayRate(t)) + bias + noise();
                est.update(t, w, 0.0, 0.0);
                if (i == 3000)
                    heading_after_stand = est.unwrappedHeading_rad();
            }
            drift_after_stand_deg = (est.unwrappedHeading_rad() - heading_after_stand) * kRadToDeg;
            diag = est.diagnostics();
        };
        double with_zaru = 0.0;
        double without = 0.0;
        HeadingDiagnostics dz;
        HeadingDiagnostics dn;
        run(0.05, with_zaru, dz);
        run(0.0, without, dn);  // a zero threshold is never undercut: no ZARU
        qInfo("heading drift over 60 s after the stand: %.3f deg with ZARU, %.3f deg without",
              with_zaru, without);
        BELTNAV_COMPARE_NEAR(without, 0.5 * 60.0, 1.0);  // b_z·t
        // Noise bound with ZARU: the 10 s stand's mean has σ_b = σ/√1000 per axis, giving
        // σ_b·60 s of drift, plus the noise's own random walk σ·√(dt·60 s); allow 3σ (≈ 2.4°).
        const double sigma = 0.38;  // °/s
        const double sigma_drift = sigma / std::sqrt(1000.0) * 60.0 + sigma * std::sqrt(kDt * 60.0);
        QVERIFY(std::abs(with_zaru) < 3.0 * sigma_drift);
        QVERIFY(std::abs(with_zaru) < std::abs(without) / 10.0);
        QCOMPARE(dz.zaru_periods, 1);
        QVERIFY(dz.bias_valid);
        QVERIFY((dz.bias_radps - bias).norm() < 4.0 * sigma / std::sqrt(1000.0) * kDegToRad);
        QCOMPARE(dn.zaru_periods, 0);
        QVERIFY(!dn.bias_valid);
    }

    void stationaryNeedsOmegaTime() {
        HeadingEstimatorSettings s;
        s.alignment_s = 0.0;
        s.stationary_time_s = 1.0;
        HeadingEstimator est(s);
        for (int i = 0; i < 300; ++i) {
            const double t = i * kDt;
            const bool still = t >= 1.0;
            est.updateRate(t, still ? Vec3(0.001, 0, 0) : swayRate(t));
            est.integrate(AttitudeTrig{});
            // Still from t = 1.0; stationary once Δt_ω ≥ Ω_ω, i.e. from t = 2.0.
            QCOMPARE(est.stationary(), t >= 2.0 - 1e-9);
            if (est.stationary())
                QCOMPARE(est.diagnostics().yaw_rate_radps, 0.0);
        }
        QCOMPARE(est.diagnostics().zaru_periods, 1);
        // The bias is the mean of the whole still period, qualification time included.
        BELTNAV_COMPARE_NEAR(est.bias_radps().x(), 0.001, 1e-12);
    }

    void alignmentEndsAtFirstMotion() {
        // The person starts walking 2 s in: the alignment stops there, the 2 s stand still
        // gives the bias, and the heading starts integrating.
        const Vec3 bias = Vec3(0.1, 0.2, -0.4) * kDegToRad;
        HeadingEstimator est;
        GyroNoise noise;
        bool was_aligning_at_1s = false;
        for (int i = 0; i < 400; ++i) {
            const double t = i * kDt;
            est.updateRate(t, (t < 2.0 ? Vec3::Zero() : swayRate(t)) + bias + noise());
            est.integrate(AttitudeTrig{});
            if (i == 100)
                was_aligning_at_1s = est.diagnostics().aligning && est.stationary();
        }
        QVERIFY(was_aligning_at_1s);
        QVERIFY(!est.diagnostics().aligning);
        QVERIFY(!est.stationary());
        QVERIFY(est.diagnostics().bias_valid);
        QVERIFY((est.bias_radps() - bias).norm() < 0.1 * kDegToRad);
    }

    // A dropped link: one quiet sample (a walker's sway can be under the threshold), 10 s
    // without samples, then another. The gap is no evidence of rest, so neither a still run
    // nor a bias comes of it; real rest after the gap still qualifies in Ω_ω.
    void aGapIsNoStillRun() {
        HeadingEstimatorSettings s;
        s.alignment_s = 0.0;
        HeadingEstimator est(s);
        const Vec3 quiet(0.02, 0.02, 0.04);  // |ω| 0.049 rad/s, under 0.05
        est.updateRate(0.0, quiet);
        est.updateRate(10.0, quiet);
        QVERIFY(!est.stationary());
        QVERIFY(!est.diagnostics().bias_valid);
        QCOMPARE(est.diagnostics().zaru_periods, 0);
        const Vec3 bias(0.002, -0.001, 0.003);
        for (int i = 1; i <= 150; ++i) {
            est.updateRate(10.0 + i * kDt, bias);
            QCOMPARE(est.stationary(), i * kDt >= s.stationary_time_s - 1e-9);
        }
        QVERIFY(est.diagnostics().bias_valid);
        // The quiet sample before the gap is no part of it either: the mean holds only the
        // samples after it (the one at 10.0 s opened the run).
        const Vec3 expected = (quiet + 150.0 * bias) / 151.0;
        QVERIFY((est.bias_radps() - expected).norm() < 1e-15);
    }

    void shortStandGivesNoBias() {
        // Moving after 0.5 s: shorter than Ω_ω, so the stand's mean is not trusted.
        HeadingEstimator est;
        for (int i = 0; i < 200; ++i) {
            const double t = i * kDt;
            est.updateRate(t, t < 0.5 ? Vec3(0.01, 0, 0) : swayRate(t));
        }
        QVERIFY(!est.diagnostics().bias_valid);
        QVERIFY(est.bias_radps().isZero());
    }
};

QTEST_APPLESS_MAIN(TestHeadingEstimator)
#include "test_heading_estimator.moc"
