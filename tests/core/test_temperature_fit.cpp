// Tests of the temperature bias fit: a synthetic quadratic plus noise recovered within the
// tolerance the noise allows, the bias-only fallback and the refusals.
#include <QTest>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "beltnav/core/sensor_model.h"
#include "beltnav/core/temperature_fit.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

// Truth as an uncentred quadratic in t (°C), so the fit's centring is checked too.
struct Truth {
    Vec3 c0, c1, c2;
    Vec3 at(double t) const { return c0 + c1 * t + c2 * t * t; }
};

Truth gyroTruth() {
    // ITG3200-like drift, rad/s: a few °/s over tens of °C, visibly curved.
    return {Vec3(-0.020, 0.035, 0.010), Vec3(1.2e-3, -0.9e-3, 0.4e-3),
            Vec3(-1.5e-5, 2.0e-5, 0.8e-5)};
}

std::vector<TemperatureSample> samples(const Truth& truth, double t0, double t1, int n,
                                       double sigma, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> temp(t0, t1);
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<TemperatureSample> out;
    for (int k = 0; k < n; ++k) {
        const double t = temp(rng);
        out.push_back({t, truth.at(t) + Vec3(noise(rng), noise(rng), noise(rng))});
    }
    return out;
}

double maxCurveError(const TemperatureFitResult& r, const Truth& truth, int axis) {
    double worst = 0.0;
    for (double t = r.min_degc; t <= r.max_degc; t += 0.25) {
        const double fit = r.bias.at(t - r.reference_degc)(axis);
        worst = std::max(worst, std::abs(fit - truth.at(t)(axis)));
    }
    return worst;
}

}  // namespace

class TestTemperatureFit : public QObject {
    Q_OBJECT

  private slots:
    void exactQuadraticRecovered() {
        const Truth truth = gyroTruth();
        const auto data = samples(truth, 12.0, 44.0, 50, 0.0, 1);
        const TemperatureFitResult r = TemperatureFit().fit(data);
        QVERIFY2(r.ok(), r.reason.c_str());
        // Centred coefficients of the same curve: k2 = c2, k1 = c1 + 2·c2·t_ref, k0 = b(t_ref).
        const double tr = r.reference_degc;
        BELTNAV_COMPARE_NEAR(tr, 0.5 * (r.min_degc + r.max_degc), 1e-12);
        for (int i = 0; i < 3; ++i) {
            BELTNAV_COMPARE_NEAR(r.bias.k2(i), truth.c2(i), 1e-13);
            BELTNAV_COMPARE_NEAR(r.bias.k1(i), truth.c1(i) + 2 * truth.c2(i) * tr, 1e-12);
            BELTNAV_COMPARE_NEAR(r.bias.k0(i), truth.at(tr)(i), 1e-12);
            QVERIFY(r.residual_rms(i) < 1e-12);
        }
    }

    void noisyQuadraticRecovered() {
        // σ = 0.38 °/s per sample (ITG3200 datasheet). For a quadratic LS on uniformly spread
        // temperatures the fitted curve's 1σ is at most 3σ/√N (at the range ends), so 5× that
        // bounds the curve error; the residual RMS estimates σ to 1/√(2N).
        const Truth truth = gyroTruth();
        const double sigma = 0.38 * kDegToRad;
        const int n = 3000;
        const auto data = samples(truth, 15.0, 40.0, n, sigma, 2);
        const TemperatureFitResult r = TemperatureFit().fit(data);
        QVERIFY2(r.ok(), r.reason.c_str());
        QCOMPARE(r.sample_count, n);
        const double bound = 5.0 * 3.0 * sigma / std::sqrt(double(n));
        for (int i = 0; i < 3; ++i) {
            const double err = maxCurveError(r, truth, i);
            std::printf("axis %d: max curve error %.4f °/s (bound %.4f), residual %.4f °/s\n", i,
                        err * kRadToDeg, bound * kRadToDeg, r.residual_rms(i) * kRadToDeg);
            QVERIFY(err < bound);
            QVERIFY(std::abs(r.residual_rms(i) / sigma - 1.0) < 5.0 / std::sqrt(2.0 * n));
        }
    }

    void warmUpRecordingMeetsWizardTarget() {
        // Ten minutes at 100 Hz of raw, quantised ITG3200 output while the die warms from 22 to
        // 38 °C: the temperature bias must come out within 0.05 °/s over the range.
        const Truth truth = gyroTruth();
        const SensorScales scales;
        std::mt19937_64 rng(3);
        std::normal_distribution<double> noise(0.0, 0.38 * scales.gyro_lsb_per_dps);
        std::vector<TemperatureSample> data;
        const int n = 60000;
        for (int k = 0; k < n; ++k) {
            // Exponential warm-up, read back through the temperature register.
            const double t_true = 38.0 - 16.0 * std::exp(-k / 15000.0);
            const auto t_lsb =
                static_cast<std::int16_t>(std::lround(scales.temperatureLsb(t_true)));
            const Vec3 v = truth.at(t_true);
            std::int16_t lsb[3];
            for (int i = 0; i < 3; ++i) {
                lsb[i] = static_cast<std::int16_t>(
                    std::lround(v(i) * kRadToDeg * scales.gyro_lsb_per_dps + noise(rng)));
            }
            data.push_back({scales.temperatureDegc(t_lsb), scales.gyroSi(lsb)});
        }
        const TemperatureFitResult r = TemperatureFit().fit(data);
        QVERIFY2(r.ok(), r.reason.c_str());
        double worst = 0.0;
        for (int i = 0; i < 3; ++i) {
            worst = std::max(worst, maxCurveError(r, truth, i));
        }
        std::printf("warm-up fit: worst bias error %.4f °/s over %.2f..%.2f °C\n",
                    worst * kRadToDeg, r.min_degc, r.max_degc);
        QVERIFY(worst * kRadToDeg < 0.05);
        QVERIFY(r.min_degc < 22.01 && r.max_degc > 37.0);
    }

    void referenceSettingOnlyMovesTheCentre() {
        const Truth truth = gyroTruth();
        const auto data = samples(truth, 12.0, 44.0, 200, 0.001, 4);
        TemperatureFitSettings s;
        s.reference_degc = 25.0;
        const TemperatureFitResult a = TemperatureFit(s).fit(data);
        const TemperatureFitResult b = TemperatureFit().fit(data);
        QVERIFY(a.ok() && b.ok());
        QCOMPARE(a.reference_degc, 25.0);
        for (double t : {12.0, 20.0, 33.3, 44.0}) {
            QVERIFY((a.bias.at(t - 25.0) - b.bias.at(t - b.reference_degc)).norm() < 1e-12);
        }
    }

    void fittedRangeIsTheSampleExtremes() {
        std::vector<TemperatureSample> data;
        for (int k = 0; k < 20; ++k) {
            data.push_back({30.0 + 0.5 * std::sin(k) * 10.0, Vec3::Zero()});
        }
        data[7].temperature_degc = 18.25;
        data[13].temperature_degc = 41.5;
        const TemperatureFitResult r = TemperatureFit().fit(data);
        QVERIFY(r.ok());
        QCOMPARE(r.min_degc, 18.25);
        QCOMPARE(r.max_degc, 41.5);
    }

    void narrowSpanRefusedThenBiasOnly() {
        const Truth truth = gyroTruth();
        const auto data = samples(truth, 30.0, 33.0, 500, 0.002, 5);
        const TemperatureFitResult q = TemperatureFit().fit(data);
        QCOMPARE(q.status, FitStatus::kTooNarrowSpan);
        QVERIFY(QString::fromStdString(q.reason).contains("span"));
        QVERIFY(!q.ok());

        TemperatureFitSettings s;
        s.model = TemperatureModel::kBiasOnly;
        const TemperatureFitResult b = TemperatureFit(s).fit(data);
        QVERIFY2(b.ok(), b.reason.c_str());
        QCOMPARE(b.model, TemperatureModel::kBiasOnly);
        Vec3 mean = Vec3::Zero();
        for (const TemperatureSample& smp : data) {
            mean += smp.reading;
        }
        mean /= static_cast<double>(data.size());
        QVERIFY((b.bias.k0 - mean).norm() < 1e-12);
        QCOMPARE(b.bias.k1, Vec3::Zero());
        QCOMPARE(b.bias.k2, Vec3::Zero());
    }

    void tooFewSamplesRefused() {
        const auto data = samples(gyroTruth(), 10.0, 40.0, 9, 0.0, 6);
        const TemperatureFitResult r = TemperatureFit().fit(data);
        QCOMPARE(r.status, FitStatus::kTooFewSamples);
        QVERIFY(!r.reason.empty());
        TemperatureFitSettings s;
        s.min_samples = 5;
        QVERIFY(TemperatureFit(s).fit(data).ok());
    }

    void twoTemperaturesAreDegenerate() {
        std::vector<TemperatureSample> data;
        for (int k = 0; k < 40; ++k) {
            data.push_back({k % 2 == 0 ? 20.0 : 35.0, Vec3(1.0, 2.0, 3.0)});
        }
        QCOMPARE(TemperatureFit().fit(data).status, FitStatus::kDegenerate);
    }

    // With the span check switched off (0 °C), one temperature for every sample is still
    // refused, and not by way of 0/0 (x = (t − t_ref)/0 used to reach the SVD as NaN).
    void oneTemperatureIsRefusedWithoutTheSpanCheck() {
        std::vector<TemperatureSample> data;
        for (int k = 0; k < 20; ++k) {
            data.push_back({31.25, Vec3(0.01 * k, 2.0, 3.0)});
        }
        TemperatureFitSettings s;
        s.min_span_degc = 0.0;
        const TemperatureFitResult r = TemperatureFit(s).fit(data);
        QCOMPARE(r.status, FitStatus::kDegenerate);
        QVERIFY2(r.reason.find("same temperature") != std::string::npos, r.reason.c_str());
        s.model = TemperatureModel::kBiasOnly;  // what the refusal suggests
        const TemperatureFitResult b = TemperatureFit(s).fit(data);
        QVERIFY(b.ok());
        QVERIFY((b.bias.k0 - Vec3(0.095, 2.0, 3.0)).norm() < 1e-12);  // the mean reading
    }

    void nonFiniteRefused() {
        auto data = samples(gyroTruth(), 10.0, 40.0, 50, 0.0, 7);
        data[10].reading.x() = kNaN;
        QCOMPARE(TemperatureFit().fit(data).status, FitStatus::kNonFiniteInput);
        data[10].reading.x() = 0.0;
        data[20].temperature_degc = kNaN;
        QCOMPARE(TemperatureFit().fit(data).status, FitStatus::kNonFiniteInput);
    }
};

QTEST_APPLESS_MAIN(TestTemperatureFit)
#include "test_temperature_fit.moc"
