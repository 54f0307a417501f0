// Tests of the six-pose accelerometer solver: the closed-form six exact poses, recovery of a
// simulated module from quantised noisy raw poses, its uncertainties and the outlier check.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "beltnav/core/sensor_model.h"
#include "beltnav/core/six_pose_solver.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr double kG = kStandardGravity_mps2;
constexpr double kMg = kStandardGravity_mps2 / 1000.0;

struct Module {
    Mat3 a = Mat3::Identity();  // V = A·u + b
    Vec3 b = Vec3::Zero();
};

Module fixedModule() {
    Module m;
    Mat3 mis;
    mis << 1.0, 0.012, -0.006, -0.004, 1.0, 0.009, 0.007, -0.011, 1.0;
    m.a = Vec3(1.03, 0.97, 1.01).asDiagonal() * mis;
    m.b = Vec3(0.21, -0.35, 0.48);  // 21 .. 49 mg, ADXL345 zero-g offsets are up to ±150 mg
    return m;
}

// A random module inside the ADXL345's tolerances: ±5 % scale, ±1° axis errors, ±150 mg.
Module randomModule(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Module m;
    Mat3 mis = Mat3::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            if (i != j) {
                mis(i, j) = 0.0175 * unit(rng);
            }
        }
    }
    m.a = Vec3(1 + 0.05 * unit(rng), 1 + 0.05 * unit(rng), 1 + 0.05 * unit(rng)).asDiagonal() * mis;
    m.b = Vec3(unit(rng), unit(rng), unit(rng)) * 150.0 * kMg;
    return m;
}

std::vector<Vec3> sixDirections() {
    return {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
            -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
}

// The mean datasheet-scaled reading of `samples` raw ADXL345 samples with `noise_lsb` RMS
// Gaussian noise, quantised to whole LSB as the part reports them.
Vec3 rawPoseMean(const Module& m, const Vec3& true_up, int samples, double noise_lsb,
                 std::mt19937_64& rng) {
    const SensorScales scales;
    std::normal_distribution<double> noise(0.0, noise_lsb);
    const Vec3 v = m.a * (true_up.normalized() * kG) + m.b;
    Vec3 sum = Vec3::Zero();
    for (int k = 0; k < samples; ++k) {
        std::int16_t lsb[3];
        for (int i = 0; i < 3; ++i) {
            lsb[i] = static_cast<std::int16_t>(
                std::lround(v(i) / scales.accel_mps2_per_lsb + noise(rng)));
        }
        sum += scales.accelSi(lsb);
    }
    return sum / samples;
}

std::vector<StaticPose> exactPoses(const Module& m, const std::vector<Vec3>& dirs) {
    std::vector<StaticPose> poses;
    for (const Vec3& d : dirs) {
        poses.push_back({m.a * (d.normalized() * kG) + m.b, d});
    }
    return poses;
}

// The pose reading is taken with the module tilted by `tilt_rad` away from its claimed pose.
Vec3 tilted(const Vec3& up, double tilt_rad) {
    const Vec3 axis = up.unitOrthogonal();
    return Eigen::AngleAxisd(tilt_rad, axis) * up;
}

}  // namespace

class TestSixPoseSolver : public QObject {
    Q_OBJECT

  private slots:
    void closedFormSixExactPoses() {
        // Oracle: b = mean of the six readings, column k of A = (V₊ₖ − V₋ₖ)/(2g).
        const Module m = fixedModule();
        const std::vector<StaticPose> poses = exactPoses(m, sixDirections());
        Vec3 mean = Vec3::Zero();
        for (const StaticPose& p : poses) {
            mean += p.mean_reading_mps2 / 6.0;
        }
        Mat3 a_oracle;
        for (int k = 0; k < 3; ++k) {
            a_oracle.col(k) =
                (poses[2 * k].mean_reading_mps2 - poses[2 * k + 1].mean_reading_mps2) / (2 * kG);
        }
        const SixPoseResult r = SixPoseSolver().solve(poses);
        QVERIFY2(r.ok(), r.reason.c_str());
        QVERIFY(r.reason.empty());
        QVERIFY((r.bias_mps2 - mean).norm() < 1e-12);
        QVERIFY((r.inv_a.inverse() - a_oracle).norm() < 1e-12);
        QVERIFY((r.inv_a - m.a.inverse()).norm() < 1e-12);
        QCOMPARE(r.residual_mg.size(), std::size_t{6});
        for (double e : r.residual_mg) {
            QVERIFY(e < 1e-9);
        }
        QCOMPARE(r.outlier_index, -1);
        QVERIFY(!r.outlier_ambiguous);
    }

    void identityModuleConditionNumber() {
        // H = [±e_k, 1]: HᵀH = diag(2, 2, 2, 6), so cond(H) = √(6/2).
        const SixPoseResult r = SixPoseSolver().solve(exactPoses(Module{}, sixDirections()));
        QVERIFY(r.ok());
        BELTNAV_COMPARE_NEAR(r.condition_number, std::sqrt(3.0), 1e-12);
        QVERIFY((r.inv_a - Mat3::Identity()).norm() < 1e-14);
        QVERIFY(r.bias_mps2.norm() < 1e-14);
    }

    void arbitraryPoseDirections() {
        // Repeats and tilted poses are allowed: any directions spanning 3-D determine A⁻¹, b.
        const Module m = fixedModule();
        std::vector<Vec3> dirs = {{1, 0.2, 0.1},  {-1, 0.3, 0}, {0.1, 1, -0.4}, {0, -1, 0.2},
                                  {0.3, 0.3, 1},  {0.2, 0, -1}, {1, 1, 1},      {-1, 1, -1},
                                  {0.5, -1, 0.5}, {1, 0.2, 0.1}};
        const SixPoseResult r = SixPoseSolver().solve(exactPoses(m, dirs));
        QVERIFY2(r.ok(), r.reason.c_str());
        QVERIFY((r.inv_a - m.a.inverse()).norm() < 1e-12);
        QVERIFY((r.bias_mps2 - m.b).norm() < 1e-12);
    }

    void gravitySetting() {
        // Poses taken where g = 9.81: with the right setting exact, with the default the gain
        // comes out short by 9.80665/9.81, as it must.
        const Module m = fixedModule();
        std::vector<StaticPose> poses;
        for (const Vec3& d : sixDirections()) {
            poses.push_back({m.a * (d * 9.81) + m.b, d});
        }
        SixPoseSettings s;
        s.gravity_mps2 = 9.81;
        const SixPoseResult right = SixPoseSolver(s).solve(poses);
        QVERIFY((right.inv_a - m.a.inverse()).norm() < 1e-12);
        const SixPoseResult dflt = SixPoseSolver().solve(poses);
        QVERIFY((dflt.inv_a - m.a.inverse() * (kG / 9.81)).norm() < 1e-12);
        QVERIFY((dflt.bias_mps2 - m.b).norm() < 1e-12);
    }

    void recoversSimulatedModulesFromRawPoses() {
        // The wizard's target: 1 LSB RMS noise, 2 s at 100 Hz per pose, six poses, give A⁻¹
        // within 1e-3 relative (Frobenius) and b within 2 mg. Expected b error per axis is
        // 4 mg/√200/√2 ≈ 0.2 mg, so the goal holds with a wide margin; checked over modules.
        std::mt19937_64 rng(20131);
        double worst_rel = 0.0;
        double worst_b_mg = 0.0;
        for (int trial = 0; trial < 20; ++trial) {
            const Module m = randomModule(rng);
            std::vector<StaticPose> poses;
            for (const Vec3& d : sixDirections()) {
                poses.push_back({rawPoseMean(m, d, 200, 1.0, rng), d});
            }
            const SixPoseResult r = SixPoseSolver().solve(poses);
            QVERIFY2(r.ok(), r.reason.c_str());
            const Mat3 truth = m.a.inverse();
            worst_rel = std::max(worst_rel, (r.inv_a - truth).norm() / truth.norm());
            worst_b_mg = std::max(worst_b_mg, (r.bias_mps2 - m.b).norm() / kMg);
            QCOMPARE(r.outlier_index, -1);
            // Residuals are at the averaged noise level, far below a mis-set pose.
            QVERIFY(r.rms_residual_mg < 1.0);
        }
        std::printf("six-pose, 20 modules: worst |ΔA⁻¹|/|A⁻¹| = %.3g, worst |Δb| = %.3g mg\n",
                    worst_rel, worst_b_mg);
        QVERIFY(worst_rel < 1e-3);
        QVERIFY(worst_b_mg < 2.0);
    }

    void reportedStdMatchesScatter() {
        // Monte Carlo: the RMS error over many noisy solves must match the reported 1σ.
        const Module m = fixedModule();
        const double sigma = 0.003;  // m/s² per axis on each pose mean
        std::mt19937_64 rng(7);
        std::normal_distribution<double> noise(0.0, sigma);
        std::vector<Vec3> dirs = sixDirections();
        dirs.insert(dirs.end(), dirs.begin(), dirs.end());  // each pose twice
        const int trials = 2000;
        Vec3 err2_b = Vec3::Zero();
        Vec3 var_b = Vec3::Zero();
        Vec3 err2_diag = Vec3::Zero();
        Vec3 var_diag = Vec3::Zero();
        const Mat3 truth = m.a.inverse();
        for (int t = 0; t < trials; ++t) {
            std::vector<StaticPose> poses = exactPoses(m, dirs);
            for (StaticPose& p : poses) {
                p.mean_reading_mps2 += Vec3(noise(rng), noise(rng), noise(rng));
            }
            const SixPoseResult r = SixPoseSolver().solve(poses);
            QVERIFY(r.ok());
            err2_b += (r.bias_mps2 - m.b).cwiseAbs2();
            var_b += r.bias_std_mps2.cwiseAbs2();
            err2_diag += (r.inv_a - truth).diagonal().cwiseAbs2();
            var_diag += r.inv_a_std.diagonal().cwiseAbs2();
        }
        for (int i = 0; i < 3; ++i) {
            const double ratio_b = std::sqrt(err2_b(i) / var_b(i));
            const double ratio_a = std::sqrt(err2_diag(i) / var_diag(i));
            std::printf("axis %d: actual/reported σ  b %.3f  A⁻¹ diag %.3f\n", i, ratio_b, ratio_a);
            // 2000 trials estimate an RMS to ~2 %; allow 15 %.
            QVERIFY(std::abs(ratio_b - 1.0) < 0.15);
            QVERIFY(std::abs(ratio_a - 1.0) < 0.15);
        }
    }

    void leaveOneOutNamesTheWrongPose() {
        // Twelve poses (each twice), 1 LSB noise averaged; one taken 3° off its claimed pose.
        const Module m = fixedModule();
        std::vector<Vec3> dirs = sixDirections();
        dirs.insert(dirs.end(), dirs.begin(), dirs.end());
        for (int wrong = 0; wrong < static_cast<int>(dirs.size()); ++wrong) {
            std::mt19937_64 rng(100 + static_cast<unsigned>(wrong));
            std::vector<StaticPose> poses;
            for (int k = 0; k < static_cast<int>(dirs.size()); ++k) {
                const Vec3 d = dirs[static_cast<std::size_t>(k)];
                const Vec3 actual = k == wrong ? tilted(d, 3.0 * kDegToRad) : d;
                poses.push_back({rawPoseMean(m, actual, 200, 1.0, rng), d});
            }
            const SixPoseResult r = SixPoseSolver().solve(poses);
            QVERIFY(r.ok());
            QCOMPARE(r.outlier_index, wrong);
            QVERIFY(!r.outlier_ambiguous);
            QCOMPARE(r.outlier_candidates, std::vector<int>{wrong});
            // 3° of 1 g is 52 mg; the fit of the other eleven misses it by about that.
            const double predicted = r.loo_predicted_residual_mg[static_cast<std::size_t>(wrong)];
            QVERIFY2(predicted > 40.0 && predicted < 65.0, qPrintable(QString::number(predicted)));
        }
    }

    void noOutlierInCleanNoisyPoses() {
        const Module m = fixedModule();
        std::vector<Vec3> dirs = sixDirections();
        dirs.insert(dirs.end(), dirs.begin(), dirs.end());
        for (unsigned seed = 0; seed < 10; ++seed) {
            std::mt19937_64 rng(seed);
            std::vector<StaticPose> poses;
            for (const Vec3& d : dirs) {
                poses.push_back({rawPoseMean(m, d, 200, 1.0, rng), d});
            }
            const SixPoseResult r = SixPoseSolver().solve(poses);
            QVERIFY(r.ok());
            QCOMPARE(r.outlier_index, -1);
        }
    }

    void sixPosesCannotSeparateAnAxisPair() {
        // With exactly six poses, dropping either pose of one axis leaves a consistent fit:
        // the check must say so instead of guessing.
        const Module m = fixedModule();
        std::mt19937_64 rng(3);
        const std::vector<Vec3> dirs = sixDirections();
        std::vector<StaticPose> poses;
        for (int k = 0; k < 6; ++k) {
            const Vec3 d = dirs[static_cast<std::size_t>(k)];
            poses.push_back(
                {rawPoseMean(m, k == 2 ? tilted(d, 3.0 * kDegToRad) : d, 200, 1.0, rng), d});
        }
        const SixPoseResult r = SixPoseSolver().solve(poses);
        QVERIFY(r.ok());
        QVERIFY(r.outlier_ambiguous);
        const int lo = std::min(r.outlier_index, r.outlier_alternative_index);
        const int hi = std::max(r.outlier_index, r.outlier_alternative_index);
        QCOMPARE(lo, 2);
        QCOMPARE(hi, 3);
    }

    void aMissingPoseLeavesEveryUniquePoseSuspect() {
        // −z forgotten and +z taken twice: each of ±x and ±y is then the only pose of its
        // direction, and leaving out any one of them fits the other five exactly. A wrong +x
        // reading must name all four, not two picked by rounding at 1e-13 (it named +y and −x,
        // never +x).
        const Module m = fixedModule();
        std::mt19937_64 rng(7);
        const std::vector<Vec3> six = sixDirections();
        const std::vector<Vec3> dirs{six[0], six[1], six[2], six[3], six[4], six[4]};
        std::vector<StaticPose> poses;
        for (std::size_t k = 0; k < dirs.size(); ++k)
            poses.push_back(
                {rawPoseMean(m, k == 0 ? tilted(dirs[k], 3.0 * kDegToRad) : dirs[k], 200, 1.0, rng),
                 dirs[k]});
        const SixPoseResult r = SixPoseSolver().solve(poses);
        QVERIFY(r.ok());
        QVERIFY(r.outlier_ambiguous);
        std::vector<int> named = r.outlier_candidates;
        std::sort(named.begin(), named.end());
        QCOMPARE(named, (std::vector<int>{0, 1, 2, 3}));
        QCOMPARE(r.outlier_index, r.outlier_candidates[0]);
        QCOMPARE(r.outlier_alternative_index, r.outlier_candidates[1]);

        // Noise-free, leaving any of the four out fits the rest to rounding (1e-13 mg): they
        // tie, and come in the poses' order, not in the order rounding put them.
        std::vector<StaticPose> exact = exactPoses(m, dirs);
        exact[0].mean_reading_mps2.x() += 0.2;
        const SixPoseResult e = SixPoseSolver().solve(exact);
        QVERIFY(e.ok() && e.outlier_ambiguous);
        QCOMPARE(e.outlier_candidates, (std::vector<int>{0, 1, 2, 3}));
        QCOMPARE(e.outlier_index, 0);
        QCOMPARE(e.outlier_alternative_index, 1);
    }

    void refusals() {
        const Module m = fixedModule();
        std::vector<StaticPose> poses = exactPoses(m, sixDirections());
        const SixPoseSolver solver;

        std::vector<StaticPose> five(poses.begin(), poses.begin() + 5);
        SixPoseResult r = solver.solve(five);
        QCOMPARE(r.status, FitStatus::kTooFewSamples);
        QVERIFY(!r.reason.empty());

        // Six poses that never move z off the horizontal plane cannot give A⁻¹'s third column.
        const std::vector<Vec3> planar = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                          -Vec3::UnitY(), Vec3(1, 1, 0),  Vec3(-1, 1, 0)};
        r = solver.solve(exactPoses(m, planar));
        QCOMPARE(r.status, FitStatus::kDegenerate);
        QVERIFY(QString::fromStdString(r.reason).contains("span"));

        std::vector<StaticPose> bad = poses;
        bad[3].mean_reading_mps2.y() = kNaN;
        QCOMPARE(solver.solve(bad).status, FitStatus::kNonFiniteInput);
        bad = poses;
        bad[1].up_direction = Vec3::Zero();
        QCOMPARE(solver.solve(bad).status, FitStatus::kNonFiniteInput);
    }

    void applyToCalibration() {
        const Module m = fixedModule();
        const SixPoseResult r = SixPoseSolver().solve(exactPoses(m, sixDirections()));
        Calibration cal;
        r.applyTo(cal);
        // The calibrated reading of every pose is the gravity it saw.
        for (const Vec3& d : sixDirections()) {
            const Vec3 u = cal.applyAccel(m.a * (d * kG) + m.b, kNaN);
            QVERIFY((u - d * kG).norm() < 1e-12);
        }
        QVERIFY(cal.validate().empty());
    }
};

QTEST_APPLESS_MAIN(TestSixPoseSolver)
#include "test_six_pose_solver.moc"
