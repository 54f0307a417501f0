// Tests of the rate-table gyroscope solver: the closed form of ± rate pairs, recovery of
// simulated modules from quantised noisy raw plateaus, uncertainties and refusals.
#include <Eigen/LU>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/rate_table_solver.h"
#include "beltnav/core/sensor_model.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

struct Gyro {
    Mat3 a = Mat3::Identity();  // V = A·u + b
    Vec3 b = Vec3::Zero();
};

Gyro fixedGyro() {
    Gyro g;
    Mat3 mis;
    mis << 1.0, -0.008, 0.015, 0.006, 1.0, -0.003, -0.01, 0.004, 1.0;
    g.a = Vec3(0.995, 1.004, 1.012).asDiagonal() * mis;
    g.b = Vec3(1.5, -2.2, 0.7) * kDegToRad;
    return g;
}

// Inside the ITG3200's tolerances: ±6 % sensitivity, ±1° axis errors, ±40 °/s offset.
Gyro randomGyro(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Gyro g;
    Mat3 mis = Mat3::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            if (i != j) {
                mis(i, j) = 0.0175 * unit(rng);
            }
        }
    }
    g.a = Vec3(1 + 0.06 * unit(rng), 1 + 0.06 * unit(rng), 1 + 0.06 * unit(rng)).asDiagonal() * mis;
    g.b = Vec3(unit(rng), unit(rng), unit(rng)) * 40.0 * kDegToRad;
    return g;
}

// Mean datasheet-scaled reading of `samples` raw ITG3200 samples at true rate `u`, with the
// datasheet's 0.38 °/s RMS noise, quantised to whole LSB.
Vec3 rawPlateauMean(const Gyro& g, const Vec3& u, int samples, std::mt19937_64& rng) {
    const SensorScales scales;
    const double lsb_per_radps = scales.gyro_lsb_per_dps * kRadToDeg;
    std::normal_distribution<double> noise(0.0, 0.38 * scales.gyro_lsb_per_dps);
    const Vec3 v = g.a * u + g.b;
    Vec3 sum = Vec3::Zero();
    for (int k = 0; k < samples; ++k) {
        std::int16_t lsb[3];
        for (int i = 0; i < 3; ++i) {
            lsb[i] = static_cast<std::int16_t>(std::lround(v(i) * lsb_per_radps + noise(rng)));
        }
        sum += scales.gyroSi(lsb);
    }
    return sum / samples;
}

std::vector<Vec3> axisPairRates(double rate_radps) {
    return {Vec3::UnitX() * rate_radps,  -Vec3::UnitX() * rate_radps, Vec3::UnitY() * rate_radps,
            -Vec3::UnitY() * rate_radps, Vec3::UnitZ() * rate_radps,  -Vec3::UnitZ() * rate_radps};
}

std::vector<RatePoint> exactPoints(const Gyro& g, const std::vector<Vec3>& rates) {
    std::vector<RatePoint> points;
    for (const Vec3& u : rates) {
        points.push_back({u, g.a * u + g.b});
    }
    return points;
}

}  // namespace

class TestRateTableSolver : public QObject {
    Q_OBJECT

  private slots:
    void closedFormRatePairs() {
        // Oracle: column k of A = (V₊ₖ − V₋ₖ)/(2r), whatever the bias.
        const Gyro g = fixedGyro();
        const double r = 90.0 * kDegToRad;
        const std::vector<RatePoint> points = exactPoints(g, axisPairRates(r));
        Mat3 a_oracle;
        for (int k = 0; k < 3; ++k) {
            a_oracle.col(k) = (points[static_cast<std::size_t>(2 * k)].mean_reading_radps -
                               points[static_cast<std::size_t>(2 * k + 1)].mean_reading_radps) /
                              (2 * r);
        }
        const RateTableResult res = RateTableSolver().solve(points, g.b);
        QVERIFY2(res.ok(), res.reason.c_str());
        QVERIFY((res.inv_a.inverse() - a_oracle).norm() < 1e-12);
        QVERIFY((res.inv_a - g.a.inverse()).norm() < 1e-12);
        QCOMPARE(res.residual_dps.size(), std::size_t{6});
        QVERIFY(res.rms_residual_dps < 1e-10);
        QCOMPARE(res.rest_bias_radps, g.b);
    }

    void identityConditionNumber() {
        // V − b = ±r·e_k: all three singular values are r·√2.
        const RateTableResult res =
            RateTableSolver().solve(exactPoints(Gyro{}, axisPairRates(1.0)), Vec3::Zero());
        QVERIFY(res.ok());
        BELTNAV_COMPARE_NEAR(res.condition_number, 1.0, 1e-12);
    }

    void wrongRestBiasShowsInResiduals() {
        // Subtracting the wrong bias cannot be absorbed by A⁻¹ with ± pairs: residuals appear.
        const Gyro g = fixedGyro();
        const Vec3 bias_error = Vec3(0.5, 0.0, 0.0) * kDegToRad;
        const RateTableResult res =
            RateTableSolver().solve(exactPoints(g, axisPairRates(1.0)), g.b + bias_error);
        QVERIFY(res.ok());
        // LS splits it evenly over the six points: each misses by about the bias error.
        BELTNAV_COMPARE_NEAR(res.rms_residual_dps, 0.5, 0.05);
    }

    void recoversSimulatedGyrosFromRawPlateaus() {
        // The wizard's target: gyro scale within 0.2 % from 2 s plateaus at 100 Hz.
        std::mt19937_64 rng(2013);
        double worst_scale = 0.0;
        double worst_rel = 0.0;
        for (int trial = 0; trial < 20; ++trial) {
            const Gyro g = randomGyro(rng);
            const Vec3 rest = rawPlateauMean(g, Vec3::Zero(), 200, rng);
            std::vector<RatePoint> points;
            for (const Vec3& u : axisPairRates(90.0 * kDegToRad)) {
                points.push_back({u, rawPlateauMean(g, u, 200, rng)});
            }
            const RateTableResult res = RateTableSolver().solve(points, rest);
            QVERIFY2(res.ok(), res.reason.c_str());
            const Mat3 truth = g.a.inverse();
            for (int i = 0; i < 3; ++i) {
                worst_scale = std::max(worst_scale, std::abs(res.inv_a(i, i) / truth(i, i) - 1));
            }
            worst_rel = std::max(worst_rel, (res.inv_a - truth).norm() / truth.norm());
            // Noise averaged over 200 samples is 0.38/√200 ≈ 0.027 °/s per axis.
            QVERIFY(res.rms_residual_dps < 0.15);
        }
        std::printf("rate table, 20 gyros: worst scale error %.3g %%, worst |ΔA⁻¹|/|A⁻¹| %.3g\n",
                    100 * worst_scale, worst_rel);
        QVERIFY(worst_scale < 0.002);
    }

    void reportedStdMatchesScatter() {
        const Gyro g = fixedGyro();
        const double sigma = 0.05 * kDegToRad;
        std::mt19937_64 rng(11);
        std::normal_distribution<double> noise(0.0, sigma);
        std::vector<Vec3> rates = axisPairRates(1.5);
        for (const Vec3& u : axisPairRates(0.5)) {
            rates.push_back(u);
        }
        const Mat3 truth = g.a.inverse();
        Mat3 err2 = Mat3::Zero();
        Mat3 var = Mat3::Zero();
        const int trials = 2000;
        for (int t = 0; t < trials; ++t) {
            std::vector<RatePoint> points = exactPoints(g, rates);
            for (RatePoint& p : points) {
                p.mean_reading_radps += Vec3(noise(rng), noise(rng), noise(rng));
            }
            const RateTableResult res = RateTableSolver().solve(points, g.b);
            QVERIFY(res.ok());
            err2 += (res.inv_a - truth).cwiseAbs2();
            var += res.inv_a_std.cwiseAbs2();
        }
        for (int i = 0; i < 3; ++i) {
            const double ratio = std::sqrt(err2(i, i) / var(i, i));
            std::printf("axis %d: actual/reported σ of A⁻¹ diag %.3f\n", i, ratio);
            // 2000 trials estimate an RMS to ~2 %; allow 15 %.
            QVERIFY(std::abs(ratio - 1.0) < 0.15);
        }
    }

    void mislabelledRateHasLargestResidual() {
        const Gyro g = fixedGyro();
        std::vector<Vec3> rates = axisPairRates(1.5);
        for (const Vec3& u : axisPairRates(0.5)) {
            rates.push_back(u);
        }
        std::vector<RatePoint> points = exactPoints(g, rates);
        std::mt19937_64 rng(5);
        std::normal_distribution<double> noise(0.0, 0.03 * kDegToRad);
        for (RatePoint& p : points) {
            p.mean_reading_radps += Vec3(noise(rng), noise(rng), noise(rng));
        }
        points[8].table_rate_radps *= 1.1;  // the table ran 10 % slower than logged
        const RateTableResult res = RateTableSolver().solve(points, g.b);
        QVERIFY(res.ok());
        const auto worst = std::max_element(res.residual_dps.begin(), res.residual_dps.end());
        QCOMPARE(static_cast<int>(worst - res.residual_dps.begin()), 8);
    }

    void refusals() {
        const Gyro g = fixedGyro();
        const RateTableSolver solver;
        // Turning only about x and y (and their diagonal) says nothing about z.
        const std::vector<Vec3> planar = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                                          Vec3(0, -1, 0), Vec3(1, 1, 0)};
        RateTableResult res = solver.solve(exactPoints(g, planar), g.b);
        QCOMPARE(res.status, FitStatus::kDegenerate);
        QVERIFY(QString::fromStdString(res.reason).contains("span"));

        std::vector<RatePoint> two = exactPoints(g, {Vec3(1, 0, 0), Vec3(0, 1, 0)});
        QCOMPARE(solver.solve(two, g.b).status, FitStatus::kTooFewSamples);

        std::vector<RatePoint> bad = exactPoints(g, axisPairRates(1.0));
        bad[2].mean_reading_radps.z() = kNaN;
        QCOMPARE(solver.solve(bad, g.b).status, FitStatus::kNonFiniteInput);
        QCOMPARE(solver.solve(exactPoints(g, axisPairRates(1.0)), Vec3::Constant(kNaN)).status,
                 FitStatus::kNonFiniteInput);
    }

    void applyToCalibration() {
        const Gyro g = fixedGyro();
        const RateTableResult res =
            RateTableSolver().solve(exactPoints(g, axisPairRates(1.0)), g.b);
        Calibration cal;
        cal.gyro_temperature.k1 = Vec3(1e-4, -2e-4, 3e-4);
        res.applyTo(cal, 31.0);
        QVERIFY(cal.applyGyro(g.b, 31.0).norm() < 1e-15);
        const Vec3 u(0.3, -1.2, 2.0);
        QVERIFY((cal.applyGyro(g.a * u + g.b, 31.0) - u).norm() < 1e-12);
        QVERIFY(cal.validate().empty());
    }
};

QTEST_APPLESS_MAIN(TestRateTableSolver)
#include "test_rate_table_solver.moc"
