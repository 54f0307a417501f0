// Tests of the stillness detector: windowed statistics against a direct two-pass computation,
// entry after the hold time, immediate exit on motion, hysteresis and the gyro/accel modes.
#include <Eigen/Geometry>
#include <QTest>
#include <cmath>
#include <deque>
#include <random>

#include "beltnav/core/stillness_detector.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr double kRate = 100.0;
const Vec3 kGravity(0.0, 0.0, kStandardGravity_mps2);

struct Noise {
    std::mt19937_64 rng;
    std::normal_distribution<double> n{0.0, 1.0};
    explicit Noise(unsigned seed) : rng(seed) {}
    Vec3 vec(double sigma) { return Vec3(n(rng), n(rng), n(rng)) * sigma; }
};

// ADXL345 and ITG3200 noise at rest.
constexpr double kAccelNoise = 0.04;
constexpr double kGyroNoise = 0.38 * kDegToRad;

}  // namespace

class TestStillnessDetector : public QObject {
    Q_OBJECT

  private slots:
    void windowStatisticsMatchDirectComputation() {
        StillnessSettings s;
        s.window_s = 0.37;  // 37 samples
        StillnessDetector det(s);
        QCOMPARE(det.windowSamples(), 37);
        Noise noise(1);
        std::deque<std::pair<Vec3, Vec3>> window;
        for (int k = 0; k < 6000; ++k) {
            // Jumps between large means (other poses) stress the sliding update numerically.
            const Vec3 mean_a =
                Vec3(0, 0, 1).cross(Vec3(static_cast<double>(k / 500), 1.0, 0.0)) * 9.8 + kGravity;
            const Vec3 a = mean_a + noise.vec(k % 1000 < 500 ? 0.03 : 2.0);
            const Vec3 w = Vec3(0.1, -0.2, 0.05) * static_cast<double>(k / 700) + noise.vec(0.02);
            det.update(k / kRate, a, w);
            window.emplace_back(a, w);
            if (window.size() > 37) {
                window.pop_front();
            }
            if (window.size() < 37) {
                continue;
            }
            Vec3 ma = Vec3::Zero();
            Vec3 mw = Vec3::Zero();
            double mean_w3d = 0.0;
            for (const auto& [wa, ww] : window) {
                ma += wa / 37.0;
                mw += ww / 37.0;
                mean_w3d += ww.norm() / 37.0;
            }
            double var = 0.0;
            for (const auto& [wa, ww] : window) {
                var += (wa - ma).squaredNorm() / 36.0;
            }
            const StillnessDiagnostics& d = det.diagnostics();
            BELTNAV_COMPARE_NEAR(d.accel_spread_mps2, std::sqrt(var), 1e-9);
            BELTNAV_COMPARE_NEAR(d.gyro_level_radps, mean_w3d, 1e-12);
            QVERIFY((det.meanAccel_mps2() - ma).norm() < 1e-11);
            QVERIFY((det.meanGyro_radps() - mw).norm() < 1e-12);
        }
    }

    void entersAfterHoldTimeAndLeavesAtOnce() {
        StillnessSettings s;  // 0.5 s window, 1 s hold
        StillnessDetector det(s);
        Noise noise(2);
        double t = 0.0;
        // 3 s of walking-like motion.
        for (; t < 3.0; t += 1.0 / kRate) {
            const Vec3 a = kGravity + Vec3(1.5 * std::sin(12 * t), 0, 3 * std::sin(6 * t));
            QVERIFY(!det.update(t, a, Vec3(0.5, 0.2, 1.0) * std::sin(6 * t)));
        }
        const double t_rest = t;
        double t_still = kNaN;
        for (; t < 8.0; t += 1.0 / kRate) {
            if (det.update(t, kGravity + noise.vec(kAccelNoise), noise.vec(kGyroNoise)) &&
                std::isnan(t_still)) {
                t_still = t;
            }
        }
        QVERIFY(!std::isnan(t_still));
        // Quiet once the motion has left the window (≤ 0.5 s), still 1 s after that.
        QVERIFY2(t_still >= t_rest + s.min_still_s - 1e-9 &&
                     t_still <= t_rest + s.window_s + s.min_still_s + 2.0 / kRate,
                 qPrintable(QString::number(t_still - t_rest)));
        const StillnessDiagnostics& d = det.diagnostics();
        QVERIFY(d.still);
        QCOMPARE(d.hold_progress, 1.0);
        BELTNAV_COMPARE_NEAR(d.still_s, t - 1.0 / kRate - t_still, 1e-9);
        QVERIFY(d.stillness > 0.3 && d.stillness <= 1.0);
        QCOMPARE(d.transitions, 1LL);
        // One jolt: out on that very sample.
        QVERIFY(!det.update(t, kGravity + Vec3(4.0, 0, 0), Vec3::Zero()));
        QCOMPARE(det.diagnostics().still_s, 0.0);
        QCOMPARE(det.diagnostics().transitions, 2LL);
    }

    // A NaN reading would stay in the window's sums: still for good, or moving for good. It
    // restarts the window instead; motion after it is seen, and so is rest.
    void nonFiniteSampleRestartsTheWindow() {
        StillnessSettings s;
        Noise noise(5);
        for (const bool still_before : {true, false}) {
            StillnessDetector det(s);
            double t = 0.0;
            for (; t < 3.0; t += 1.0 / kRate) {
                const Vec3 shake = still_before ? Vec3::Zero() : Vec3(2.0 * std::sin(9 * t), 0, 0);
                det.update(t, kGravity + shake + noise.vec(kAccelNoise), noise.vec(kGyroNoise));
            }
            QCOMPARE(det.diagnostics().still, still_before);
            QVERIFY(!det.update(t, Vec3(kNaN, 0, 0), Vec3::Zero()));
            QCOMPARE(det.diagnostics().non_finite_samples, 1LL);
            bool seen_still = false;
            bool seen_moving = false;
            for (double end = t + 3.0; t < end; t += 1.0 / kRate) {
                const Vec3 shake = still_before ? Vec3(2.0 * std::sin(9 * t), 0, 0) : Vec3::Zero();
                const bool still =
                    det.update(t, kGravity + shake + noise.vec(kAccelNoise), noise.vec(kGyroNoise));
                seen_still |= still;
                seen_moving |= !still;
            }
            QVERIFY(std::isfinite(det.diagnostics().accel_spread_mps2));
            // After it the opposite of before: shaking is moving, rest is still again.
            QCOMPARE(det.diagnostics().still, !still_before);
            QVERIFY(seen_moving);
            QCOMPARE(seen_still, !still_before);
            QCOMPARE(det.diagnostics().non_finite_samples, 1LL);
        }
    }

    void hysteresisBand() {
        // Noise with a spread between threshold and threshold × leave_factor keeps a still
        // detector still but never lets a moving one in.
        // A 1 s window estimates the spread to ~4 %, well inside the band's ±0.25.
        StillnessSettings s;
        s.window_s = 1.0;
        const double band_sigma = 1.25 * s.accel_threshold_mps2 / std::sqrt(3.0);
        StillnessDetector det(s);
        Noise noise(3);
        double t = 0.0;
        for (; t < 3.0; t += 1.0 / kRate) {
            det.update(t, kGravity + noise.vec(kAccelNoise), noise.vec(kGyroNoise));
        }
        QVERIFY(det.isStill());
        for (; t < 13.0; t += 1.0 / kRate) {
            QVERIFY(det.update(t, kGravity + noise.vec(band_sigma), noise.vec(kGyroNoise)));
        }
        StillnessDetector fresh(s);
        for (t = 0.0; t < 10.0; t += 1.0 / kRate) {
            QVERIFY(!fresh.update(t, kGravity + noise.vec(band_sigma), noise.vec(kGyroNoise)));
        }
        QVERIFY(fresh.diagnostics().stillness == 0.0);
        QVERIFY(fresh.diagnostics().hold_progress < 1.0);
    }

    void gyroBiasModes() {
        // An uncalibrated gyro with 3 °/s bias: ω3D says "turning", the spread says "still".
        const Vec3 bias = Vec3(3.0, 0.0, 0.0) * kDegToRad;
        StillnessSettings s;
        StillnessDetector paper(s);
        s.gyro_level = GyroLevel::kSpread;
        StillnessDetector spread(s);
        Noise noise(4);
        for (double t = 0.0; t < 5.0; t += 1.0 / kRate) {
            const Vec3 a = kGravity + noise.vec(kAccelNoise);
            const Vec3 w = bias + noise.vec(kGyroNoise);
            paper.update(t, a, w);
            spread.update(t, a, w);
        }
        QVERIFY(!paper.isStill());
        QVERIFY(spread.isStill());
        BELTNAV_COMPARE_NEAR(paper.diagnostics().gyro_level_radps, bias.norm(), 0.3 * kDegToRad);
    }

    void accelSpreadModes() {
        // Slowly tipping the module (|a| = 1 g throughout): per-axis spread sees it, |a| not.
        StillnessSettings s;
        s.gyro_threshold_radps = 1.0;  // isolate the accelerometer criterion
        StillnessDetector per_axis(s);
        s.accel_spread = AccelSpread::kMagnitude;
        StillnessDetector magnitude(s);
        for (double t = 0.0; t < 5.0; t += 1.0 / kRate) {
            const double angle = 0.6 * t;  // rad
            const Vec3 a = Vec3(std::sin(angle), 0.0, std::cos(angle)) * kStandardGravity_mps2;
            const Vec3 w(0.0, 0.6, 0.0);
            per_axis.update(t, a, w);
            magnitude.update(t, a, w);
        }
        QVERIFY(!per_axis.isStill());
        QVERIFY(magnitude.isStill());
    }

    void resetForgets() {
        StillnessDetector det;
        Noise noise(5);
        for (double t = 0.0; t < 3.0; t += 1.0 / kRate) {
            det.update(t, kGravity + noise.vec(kAccelNoise), noise.vec(kGyroNoise));
        }
        QVERIFY(det.isStill());
        det.reset();
        QVERIFY(!det.isStill());
        QVERIFY(!det.diagnostics().window_full);
        QVERIFY(std::isnan(det.diagnostics().accel_spread_mps2));
        // The first full window after a reset still has to wait for the hold time.
        double t = 10.0;
        for (int k = 0; k < 100; ++k, t += 1.0 / kRate) {
            QVERIFY(!det.update(t, kGravity + noise.vec(kAccelNoise), noise.vec(kGyroNoise)));
        }
    }
};

QTEST_APPLESS_MAIN(TestStillnessDetector)
#include "test_stillness_detector.moc"
