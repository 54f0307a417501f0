// Tests of the virtual module's sensor error model: datasheet noise, quantisation, saturation,
// determinism, temperature, jitter and sample loss, against closed forms and the model's truth.
#include <QTest>
#include <cmath>
#include <vector>

#include "beltnav/device/scenario.h"
#include "beltnav/device/sensor_error_model.h"
#include "beltnav/device/truth.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

Scenario stillScenario(double duration_s, const std::string& preset = "typical") {
    Scenario s;
    s.name = "still";
    s.kind = ScenarioKind::Poses;
    s.poses = {{Mat3::Identity(), duration_s, "+z"}};
    s.error_preset = preset;
    s.errors = preset == "perfect" ? SensorErrorSettings::perfect()
                                   : SensorErrorSettings::typicalLowCost();
    return s;
}

std::vector<core::RawSample> play(const Scenario& s) {
    ScenarioSimulator sim(s);
    std::vector<core::RawSample> out;
    core::RawSample raw;
    while (sim.next(raw)) {
        out.push_back(raw);
    }
    return out;
}

bool sameSamples(const std::vector<core::RawSample>& a, const std::vector<core::RawSample>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].t_s != b[i].t_s || a[i].temperature_lsb != b[i].temperature_lsb) {
            return false;
        }
        for (int k = 0; k < 3; ++k) {
            if (a[i].accel_lsb[k] != b[i].accel_lsb[k] || a[i].gyro_lsb[k] != b[i].gyro_lsb[k]) {
                return false;
            }
        }
    }
    return true;
}

}  // namespace

class TestSensorErrorModel : public QObject {
    Q_OBJECT

  private slots:
    void gyroAndAccelNoiseMatchDatasheet() {
        // 60 s at rest, warmed up: the bias is constant, so the spread is the noise alone.
        const auto samples = play(stillScenario(60.0));
        QVERIFY(samples.size() > 5900);
        for (int axis = 0; axis < 3; ++axis) {
            double sg = 0.0, sgg = 0.0, sa = 0.0, saa = 0.0;
            for (const auto& r : samples) {
                sg += r.gyro_lsb[axis];
                sgg += double(r.gyro_lsb[axis]) * r.gyro_lsb[axis];
                sa += r.accel_lsb[axis];
                saa += double(r.accel_lsb[axis]) * r.accel_lsb[axis];
            }
            const double n = double(samples.size());
            const double gyro_std_dps =
                std::sqrt(sgg / n - (sg / n) * (sg / n)) * kGyroScale_radpsPerLsb * core::kRadToDeg;
            const double accel_std_lsb = std::sqrt(saa / n - (sa / n) * (sa / n));
            qInfo("axis %d: gyro noise %.4f deg/s (datasheet 0.38), accel noise %.3f LSB", axis,
                  gyro_std_dps, accel_std_lsb);
            BELTNAV_COMPARE_NEAR(gyro_std_dps, 0.38, 0.038);
            // 1 LSB of noise plus the uniform quantisation error (1/12 LSB²).
            BELTNAV_COMPARE_NEAR(accel_std_lsb, std::sqrt(1.0 + 1.0 / 12.0), 0.1);
        }
    }

    void quantisesToNearestLsb() {
        // Perfect unit: the register is the nearest integer to f / scale, independently computed.
        SensorErrorModel model(drawImuErrors(SensorErrorSettings::perfect(), 7), 7);
        NormalGenerator rng(99);
        for (int i = 0; i < 2000; ++i) {
            const Vec3 f(30.0 * rng.normal(), 30.0 * rng.normal(), 30.0 * rng.normal());
            const Vec3 w(3.0 * rng.normal(), 3.0 * rng.normal(), 3.0 * rng.normal());
            const core::RawSample r = model.measure(0.0, f, w, 30.0);
            for (int k = 0; k < 3; ++k) {
                const double expect_a = std::clamp(std::round(f[k] / kAccelScale_mps2PerLsb),
                                                   double(kAccelMin_lsb), double(kAccelMax_lsb));
                const double expect_g = std::clamp(std::round(w[k] / kGyroScale_radpsPerLsb),
                                                   double(kGyroMin_lsb), double(kGyroMax_lsb));
                QCOMPARE(double(r.accel_lsb[k]), expect_a);
                QCOMPARE(double(r.gyro_lsb[k]), expect_g);
                QVERIFY(std::abs(r.accel_lsb[k] * kAccelScale_mps2PerLsb - f[k]) <=
                            0.5 * kAccelScale_mps2PerLsb + 1e-12 ||
                        r.accel_lsb[k] == kAccelMin_lsb || r.accel_lsb[k] == kAccelMax_lsb);
            }
            BELTNAV_COMPARE_NEAR(temperatureFromLsb(r.temperature_lsb), 30.0, 0.5 / 280.0);
        }
        // At rest level, 1 g reads exactly 250 LSB at 4 mg/LSB.
        const core::RawSample r =
            model.measure(0.0, Vec3(0, 0, core::kStandardGravity_mps2), Vec3::Zero(), 35.0);
        QCOMPARE(int(r.accel_lsb[2]), 250);
        QCOMPARE(int(r.temperature_lsb), -13200);
    }

    void saturationClamps() {
        const ImuErrors e = drawImuErrors(SensorErrorSettings::typicalLowCost(), 3);
        SensorErrorModel model(e, 3);
        const double g = core::kStandardGravity_mps2;
        const Vec3 f(20.0 * g, -20.0 * g, g);
        const Vec3 w = Vec3(3000.0, -3000.0, 10.0) * core::kDegToRad;
        const core::RawSample r = model.measure(0.0, f, w, 25.0);
        QCOMPARE(int(r.accel_lsb[0]), kAccelMax_lsb);
        QCOMPARE(int(r.accel_lsb[1]), kAccelMin_lsb);
        QCOMPARE(int(r.gyro_lsb[0]), kGyroMax_lsb);
        QCOMPARE(int(r.gyro_lsb[1]), kGyroMin_lsb);
        // The in-range axis is not clamped: it reads (A·f + b)_z, cross-coupling included,
        // within the noise (1 LSB accel, 5.5 LSB gyro RMS).
        const Vec3 va = e.accel.A() * f + e.accel.biasAt(25.0, e.reference_temperature_degc);
        const Vec3 vg = e.gyro.A() * w + e.gyro.biasAt(25.0, e.reference_temperature_degc);
        BELTNAV_COMPARE_NEAR(r.accel_lsb[2], va.z() / kAccelScale_mps2PerLsb, 6.0);
        BELTNAV_COMPARE_NEAR(r.gyro_lsb[2], vg.z() / kGyroScale_radpsPerLsb, 30.0);
        QCOMPARE(model.diagnostics().accel_saturated, 1);
        QCOMPARE(model.diagnostics().gyro_saturated, 1);

        // A rate table above the gyro's range pegs the register during the steady spin.
        Scenario s;
        s.kind = ScenarioKind::RateTable;
        s.rate_steps = {{2500.0, 5.0}};
        s.rate_accel_dps2 = 2000.0;
        s.rate_rest_s = 1.0;
        ScenarioSimulator sim(s);
        const TrueSegment seg = sim.truth().segments.at(0);
        core::RawSample raw;
        int pegged = 0, in_segment = 0;
        while (sim.next(raw)) {
            if (raw.t_s > seg.begin_s && raw.t_s < seg.end_s) {
                ++in_segment;
                pegged += raw.gyro_lsb[2] == kGyroMax_lsb ? 1 : 0;
            }
        }
        QVERIFY(in_segment > 300);
        QCOMPARE(pegged, in_segment);
        QVERIFY(sim.diagnostics().gyro_saturated >= in_segment);
    }

    void sameSeedSameSamplesDifferentSeedDifferent() {
        Scenario s = straightWalkScenario(10.0, 42);
        s.errors.sample_loss_probability = 0.01;
        const auto a = play(s);
        const auto b = play(s);
        QVERIFY(a.size() > 1000);
        QVERIFY(sameSamples(a, b));
        s.seed = 43;
        const auto c = play(s);
        QVERIFY(!sameSamples(a, c));
        // reset() replays the same stream.
        s.seed = 42;
        ScenarioSimulator sim(s);
        core::RawSample raw;
        std::vector<core::RawSample> first, second;
        while (sim.next(raw)) {
            first.push_back(raw);
        }
        sim.reset();
        while (sim.next(raw)) {
            second.push_back(raw);
        }
        QVERIFY(sameSamples(first, a));
        QVERIFY(sameSamples(second, a));
    }

    void perfectPresetHasNoErrors() {
        const ImuErrors e = drawImuErrors(SensorErrorSettings::perfect(), 5);
        QCOMPARE(e.accel.A(), Mat3::Identity());
        QCOMPARE(e.gyro.A(), Mat3::Identity());
        QCOMPARE(e.accel.biasAt(40.0, 25.0), Vec3::Zero());
        QCOMPARE(e.gyro.biasAt(10.0, 25.0), Vec3::Zero());
        QCOMPARE(e.gyro.noise_std, 0.0);
    }

    void typicalPresetStaysWithinDocumentedMagnitudes() {
        const SensorErrorSettings s = SensorErrorSettings::typicalLowCost();
        for (std::uint64_t seed = 1; seed <= 50; ++seed) {
            const ImuErrors e = drawImuErrors(s, seed);
            for (int i = 0; i < 3; ++i) {
                QVERIFY(std::abs(e.accel.scale[i] - 1.0) <= 0.03);
                QVERIFY(std::abs(e.gyro.scale[i] - 1.0) <= 0.03);
                QVERIFY(std::abs(e.accel.bias.k0[i]) <= 0.050 * core::kStandardGravity_mps2);
                const double gb = std::abs(e.gyro.bias.k0[i]) * core::kRadToDeg;
                QVERIFY(gb >= 1.0 && gb <= 3.0);
                for (int j = 0; j < 3; ++j) {
                    if (i != j) {
                        QVERIFY(std::abs(e.accel.misalignment(i, j)) <=
                                std::sin(1.5 * core::kDegToRad));
                    }
                }
            }
        }
        // Different seeds give different units.
        QVERIFY(drawImuErrors(s, 1).accel.scale != drawImuErrors(s, 2).accel.scale);
    }

    void warmUpFollowsExponentialAndBiasPolynomial() {
        Scenario s = stillScenario(600.0);
        s.temperature = {20.0, 38.0, 150.0, 0.0};
        ScenarioSimulator sim(s);
        const ImuErrors& e = sim.unitErrors();
        core::RawSample raw;
        // Per 10 s window: the mean gyro reading (SI) against A·0 + b(T) at the mean true T.
        double sum_t = 0.0;
        Vec3 sum_g = Vec3::Zero();
        int n = 0, windows = 0;
        double worst_bias_error = 0.0;
        while (sim.next(raw)) {
            const double expect_t = 38.0 + (20.0 - 38.0) * std::exp(-raw.t_s / 150.0);
            BELTNAV_COMPARE_NEAR(sim.lastTruth().temperature_degc, expect_t, 1e-9);
            BELTNAV_COMPARE_NEAR(temperatureFromLsb(raw.temperature_lsb), expect_t, 0.3);
            sum_t += expect_t;
            sum_g +=
                Vec3(raw.gyro_lsb[0], raw.gyro_lsb[1], raw.gyro_lsb[2]) * kGyroScale_radpsPerLsb;
            if (++n == 1000) {
                const Vec3 expect = e.gyro.biasAt(sum_t / n, e.reference_temperature_degc);
                worst_bias_error =
                    std::max(worst_bias_error, (sum_g / n - expect).cwiseAbs().maxCoeff());
                sum_t = 0.0;
                sum_g.setZero();
                n = 0;
                ++windows;
            }
        }
        QCOMPARE(windows, 60);
        qInfo("worst 10 s gyro bias error over warm-up: %.4f deg/s",
              worst_bias_error * core::kRadToDeg);
        // Noise over 1000 samples: 0.38/√1000 = 0.012 °/s; the curvature within a window is less.
        QVERIFY(worst_bias_error * core::kRadToDeg < 0.05);
        // The drift is real: the bias moved by k1·18 °C + k2·(...) between start and end.
        const Vec3 drift = e.gyro.biasAt(38.0, 25.0) - e.gyro.biasAt(20.0, 25.0);
        QVERIFY(drift.cwiseAbs().maxCoeff() * core::kRadToDeg > 0.1);
    }

    void jitterAndSampleLoss() {
        const double rate = 100.0, jitter = 0.0005, loss = 0.1;
        SampleClock clock(rate, jitter, loss, 11);
        double sum2 = 0.0, prev = -1.0;
        int dropped = 0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            const SampleClock::Tick t = clock.next();
            QCOMPARE(t.index, std::int64_t(i));
            QVERIFY(t.t_s > prev);
            prev = t.t_s;
            const double dev = t.t_s - i / rate;
            QVERIFY(std::abs(dev) <= 0.45 / rate);
            sum2 += dev * dev;
            dropped += t.dropped ? 1 : 0;
        }
        BELTNAV_COMPARE_NEAR(std::sqrt(sum2 / n), jitter, 0.05 * jitter);
        BELTNAV_COMPARE_NEAR(double(dropped) / n, loss, 0.01);

        // Through the simulator: the emitted count plus the dropped count is every tick.
        Scenario s = stillScenario(50.0, "perfect");
        s.errors.sample_loss_probability = 0.05;
        ScenarioSimulator sim(s);
        core::RawSample raw;
        double last = -1.0;
        while (sim.next(raw)) {
            QVERIFY(raw.t_s > last);
            last = raw.t_s;
        }
        const auto& d = sim.diagnostics();
        QCOMPARE(d.samples_emitted + d.samples_dropped, std::int64_t(5001));
        QVERIFY(d.samples_dropped > 150 && d.samples_dropped < 350);
    }

    void trueCalibrationMatchesCoreCalibration() {
        // The truth expressed as beltnav's core::Calibration converts raw samples identically.
        const ImuErrors e = drawImuErrors(SensorErrorSettings::typicalLowCost(), 21);
        const core::Calibration cal = toCoreCalibration(e);
        QVERIFY(cal.validate().empty());
        SensorErrorModel model(e, 4);
        NormalGenerator rng(5);
        for (int i = 0; i < 200; ++i) {
            const Vec3 f(5.0 * rng.normal(), 5.0 * rng.normal(), 9.8 + rng.normal());
            const Vec3 w(rng.normal(), rng.normal(), rng.normal());
            const double temp = 25.0 + 10.0 * rng.normal();
            const core::RawSample raw = model.measure(0.01 * i, f, w, temp);
            const core::ImuSample a = calibrateWithTruth(raw, e);
            const core::ImuSample b = cal.apply(raw);
            QVERIFY((a.accel_mps2 - b.accel_mps2).norm() < 1e-9);
            QVERIFY((a.gyro_radps - b.gyro_radps).norm() < 1e-9);
            // And undoes the errors up to noise and quantisation.
            QVERIFY((a.accel_mps2 - f).norm() < 0.25);
            QVERIFY((a.gyro_radps - w).norm() < 0.05);
        }
    }

    void imuErrorsJsonRoundTrip() {
        const ImuErrors e = drawImuErrors(SensorErrorSettings::typicalLowCost(), 8);
        ImuErrors back;
        QString error;
        QVERIFY2(fromJson(toJson(e), back, &error), qPrintable(error));
        QCOMPARE(back.accel.A(), e.accel.A());
        QCOMPARE(back.gyro.bias.k1, e.gyro.bias.k1);
        QCOMPARE(back.accel.bias.k2, e.accel.bias.k2);
        QCOMPARE(back.reference_temperature_degc, e.reference_temperature_degc);
        QVERIFY(!fromJson(QJsonObject{}, back, &error));
    }
};

QTEST_APPLESS_MAIN(TestSensorErrorModel)
#include "test_sensor_error_model.moc"
