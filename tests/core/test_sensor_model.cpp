// Tests of the datasheet conversions, the temperature polynomial and the Calibration value type
// against closed forms and a forward model with known parameters.
#include <Eigen/LU>
#include <QTest>
#include <cmath>
#include <limits>

#include "beltnav/core/calibration.h"
#include "beltnav/core/sensor_model.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

// A module with known imperfections: scale factors, misalignment, offsets, temperature drift.
Calibration knownModule() {
    Calibration cal;
    Mat3 s = Vec3(1.03, 0.97, 1.01).asDiagonal();
    Mat3 m;
    m << 1.0, 0.012, -0.006, -0.004, 1.0, 0.009, 0.007, -0.011, 1.0;
    cal.accel_inv_a = (s * m).inverse();
    cal.accel_bias_mps2 = Vec3(0.21, -0.35, 0.48);
    cal.accel_temperature.k1 = Vec3(0.002, -0.001, 0.003);
    cal.accel_temperature.k2 = Vec3(-1e-4, 2e-5, 5e-5);
    Mat3 sg = Vec3(0.995, 1.004, 1.012).asDiagonal();
    Mat3 mg;
    mg << 1.0, -0.008, 0.015, 0.006, 1.0, -0.003, -0.01, 0.004, 1.0;
    cal.gyro_inv_a = (sg * mg).inverse();
    cal.gyro_temperature.k0 = Vec3(0.02, -0.035, 0.011);
    cal.gyro_temperature.k1 = Vec3(4e-4, -2e-4, 1e-4);
    cal.gyro_temperature.k2 = Vec3(-6e-6, 3e-6, 8e-6);
    cal.temperature_ref_degc = 30.0;
    cal.temperature_min_degc = 10.0;
    cal.temperature_max_degc = 50.0;
    return cal;
}

}  // namespace

class TestSensorModel : public QObject {
    Q_OBJECT

  private slots:
    void datasheetAccelScale() {
        const SensorScales s;
        const std::int16_t one_g[3] = {250, -250, 0};
        const Vec3 a = s.accelSi(one_g);
        // 250 LSB × 4 mg/LSB = 1 g exactly.
        BELTNAV_COMPARE_NEAR(a.x(), kStandardGravity_mps2, 1e-12);
        BELTNAV_COMPARE_NEAR(a.y(), -kStandardGravity_mps2, 1e-12);
        QCOMPARE(a.z(), 0.0);
        const std::int16_t extremes[3] = {32767, -32768, 1};
        const Vec3 e = s.accelSi(extremes);
        BELTNAV_COMPARE_NEAR(e.x(), 32767 * 0.004 * 9.80665, 1e-9);
        BELTNAV_COMPARE_NEAR(e.y(), -32768 * 0.004 * 9.80665, 1e-9);
        BELTNAV_COMPARE_NEAR(e.z(), 0.0392266, 1e-12);
    }

    void datasheetGyroScale() {
        const SensorScales s;
        const std::int16_t lsb[3] = {14375, -1438, 0};  // 1000 °/s, about −100 °/s
        const Vec3 w = s.gyroSi(lsb);
        BELTNAV_COMPARE_NEAR(w.x(), 1000.0 * kPi / 180.0, 1e-12);
        BELTNAV_COMPARE_NEAR(w.y(), -1438.0 / 14.375 * kPi / 180.0, 1e-12);
        QCOMPARE(w.z(), 0.0);
    }

    void datasheetTemperature() {
        const SensorScales s;
        QCOMPARE(s.temperatureDegc(-13200), 35.0);
        QCOMPARE(s.temperatureDegc(-12920), 36.0);
        QCOMPARE(s.temperatureDegc(-16000), 25.0);
        BELTNAV_COMPARE_NEAR(s.temperatureDegc(0), 35.0 + 13200.0 / 280.0, 1e-12);
        for (int lsb : {-32768, -20000, -13200, -1, 0, 32767}) {
            const auto raw = static_cast<std::int16_t>(lsb);
            BELTNAV_COMPARE_NEAR(s.temperatureLsb(s.temperatureDegc(raw)), lsb, 1e-9);
        }
    }

    void temperaturePolynomial() {
        TemperatureBias b;
        b.k0 = Vec3(1.0, -2.0, 0.5);
        b.k1 = Vec3(0.1, 0.0, -0.3);
        b.k2 = Vec3(0.01, 0.02, 0.0);
        for (double tau : {-20.0, -1.5, 0.0, 3.0, 17.0}) {
            const Vec3 v = b.at(tau);
            for (int i = 0; i < 3; ++i) {
                BELTNAV_COMPARE_NEAR(v(i), b.k2(i) * tau * tau + b.k1(i) * tau + b.k0(i), 1e-12);
            }
        }
        QVERIFY(b.isFinite());
        b.k2.y() = kNaN;
        QVERIFY(!b.isFinite());
    }

    void identityAppliesOnlyDatasheetScales() {
        const Calibration cal;
        QVERIFY(cal.validate().empty());
        QVERIFY(cal.isFinite());
        RawSample raw;
        raw.t_s = 12.5;
        raw.accel_lsb[0] = 12;
        raw.accel_lsb[1] = -240;
        raw.accel_lsb[2] = 31;
        raw.gyro_lsb[0] = -700;
        raw.gyro_lsb[1] = 5;
        raw.gyro_lsb[2] = 1500;
        raw.temperature_lsb = -15000;
        const ImuSample out = cal.apply(raw);
        QCOMPARE(out.t_s, 12.5);
        for (int i = 0; i < 3; ++i) {
            QCOMPARE(out.accel_mps2(i), raw.accel_lsb[i] * 0.004 * kStandardGravity_mps2);
            BELTNAV_COMPARE_NEAR(out.gyro_radps(i), raw.gyro_lsb[i] / 14.375 * kDegToRad, 1e-15);
        }
        BELTNAV_COMPARE_NEAR(out.temperature_degc, 35.0 + (-15000 + 13200) / 280.0, 1e-12);
    }

    void applyInvertsTheForwardModel() {
        // V = A·u + b + b_T(τ) (accel), V = A·u + b_T(τ) (gyro): apply() must return u.
        const Calibration cal = knownModule();
        const Mat3 a_acc = cal.accel_inv_a.inverse();
        const Mat3 a_gyr = cal.gyro_inv_a.inverse();
        const Vec3 u_acc(1.3, -9.1, 3.7);
        const Vec3 u_gyr(0.8, -1.9, 2.6);
        for (double t : {12.0, 25.0, 30.0, 41.5, 49.9}) {
            const double tau = t - 30.0;
            const Vec3 v_acc = a_acc * u_acc + cal.accel_bias_mps2 + cal.accel_temperature.at(tau);
            const Vec3 v_gyr = a_gyr * u_gyr + cal.gyro_temperature.at(tau);
            const ImuSample out = cal.apply(7.0, v_acc, v_gyr, t);
            QVERIFY((out.accel_mps2 - u_acc).norm() < 1e-12);
            QVERIFY((out.gyro_radps - u_gyr).norm() < 1e-12);
            QCOMPARE(out.temperature_degc, t);
        }
    }

    void temperatureClampedToValidRange() {
        const Calibration cal = knownModule();
        const Vec3 v(0.3, 9.5, -1.0);
        QCOMPARE(cal.tauDegc(70.0), 20.0);
        QCOMPARE(cal.tauDegc(-5.0), -20.0);
        QCOMPARE(cal.tauDegc(kNaN), 0.0);
        QCOMPARE(cal.applyAccel(v, 70.0), cal.applyAccel(v, 50.0));
        QCOMPARE(cal.applyGyro(v, -5.0), cal.applyGyro(v, 10.0));
        QCOMPARE(cal.applyGyro(v, kNaN), cal.applyGyro(v, 30.0));
        // Inside the range the temperature matters: the clamp is not always on.
        QVERIFY(cal.applyGyro(v, 45.0) != cal.applyGyro(v, 50.0));
    }

    void rawAndSiPathsAgree() {
        const Calibration cal = knownModule();
        RawSample raw;
        raw.t_s = 3.0;
        raw.accel_lsb[0] = -30;
        raw.accel_lsb[1] = 251;
        raw.accel_lsb[2] = 8;
        raw.gyro_lsb[0] = 100;
        raw.gyro_lsb[1] = -2000;
        raw.gyro_lsb[2] = 33;
        raw.temperature_lsb = -14000;
        const ImuSample a = cal.apply(raw);
        const ImuSample b =
            cal.apply(3.0, cal.scales.accelSi(raw.accel_lsb), cal.scales.gyroSi(raw.gyro_lsb),
                      cal.scales.temperatureDegc(raw.temperature_lsb));
        QCOMPARE(a.accel_mps2, b.accel_mps2);
        QCOMPARE(a.gyro_radps, b.gyro_radps);
        QCOMPARE(a.temperature_degc, b.temperature_degc);
    }

    void foldGyroRestBiasKeepsShape() {
        Calibration cal = knownModule();
        const Vec3 k1 = cal.gyro_temperature.k1;
        const Vec3 k2 = cal.gyro_temperature.k2;
        const Vec3 rest_bias(0.05, -0.01, 0.02);
        cal.foldGyroRestBias(rest_bias, 37.0);
        QCOMPARE(cal.gyro_temperature.k1, k1);
        QCOMPARE(cal.gyro_temperature.k2, k2);
        // The rest reading at the rest temperature now calibrates to zero rate ...
        QVERIFY(cal.applyGyro(rest_bias, 37.0).norm() < 1e-15);
        // ... and k0 is the bias at t_ref, shifted along the fitted curve.
        const Vec3 expected_k0 = rest_bias - k1 * 7.0 - k2 * 49.0;
        QVERIFY((cal.gyro_temperature.k0 - expected_k0).norm() < 1e-15);
    }

    void validateAcceptsKnownModule() {
        const Calibration cal = knownModule();
        QVERIFY2(cal.validate().empty(), cal.validate().c_str());
    }

    void validateRefuses_data() {
        QTest::addColumn<int>("defect");
        QTest::addColumn<QString>("keyword");
        QTest::newRow("nan bias") << 0 << "non-finite";
        QTest::newRow("inf temperature coefficient") << 1 << "non-finite";
        QTest::newRow("singular accel") << 2 << "singular";
        QTest::newRow("singular gyro") << 3 << "singular";
        QTest::newRow("reflection") << 4 << "reflection";
        QTest::newRow("implausible gain") << 5 << "outside";
        QTest::newRow("inverted range") << 6 << "inverted";
        QTest::newRow("zero scale") << 7 << "positive";
        QTest::newRow("nan reference") << 8 << "non-finite";
    }

    void validateRefuses() {
        QFETCH(int, defect);
        QFETCH(QString, keyword);
        Calibration cal = knownModule();
        switch (defect) {
            case 0:
                cal.accel_bias_mps2.y() = kNaN;
                break;
            case 1:
                cal.gyro_temperature.k2.z() = std::numeric_limits<double>::infinity();
                break;
            case 2:
                cal.accel_inv_a.row(2) = cal.accel_inv_a.row(0) + cal.accel_inv_a.row(1);
                break;
            case 3:
                cal.gyro_inv_a.col(1).setZero();
                break;
            case 4:
                cal.accel_inv_a.row(0) *= -1.0;
                break;
            case 5:
                cal.gyro_inv_a *= 3.0;
                break;
            case 6:
                cal.temperature_min_degc = 60.0;
                break;
            case 7:
                cal.scales.gyro_lsb_per_dps = 0.0;
                break;
            case 8:
                cal.temperature_ref_degc = kNaN;
                break;
            default:
                QFAIL("unknown defect");
        }
        const std::string why = cal.validate();
        QVERIFY2(!why.empty(), "validate() accepted a malformed calibration");
        QVERIFY2(QString::fromStdString(why).contains(keyword), why.c_str());
    }

    void equality() {
        const Calibration a = knownModule();
        Calibration b = a;
        QVERIFY(a == b);
        const auto differs = [&](auto mutate) {
            Calibration c = a;
            mutate(c);
            return !(a == c);
        };
        QVERIFY(differs([](Calibration& c) { c.scales.accel_mps2_per_lsb *= 1.0001; }));
        QVERIFY(differs([](Calibration& c) { c.accel_inv_a(1, 2) += 1e-9; }));
        QVERIFY(differs([](Calibration& c) { c.accel_bias_mps2.x() += 1e-9; }));
        QVERIFY(differs([](Calibration& c) { c.accel_temperature.k1.z() += 1e-9; }));
        QVERIFY(differs([](Calibration& c) { c.gyro_inv_a(0, 0) += 1e-9; }));
        QVERIFY(differs([](Calibration& c) { c.gyro_temperature.k0.y() += 1e-9; }));
        QVERIFY(differs([](Calibration& c) { c.gyro_temperature.k2.x() += 1e-12; }));
        QVERIFY(differs([](Calibration& c) { c.temperature_ref_degc += 0.5; }));
        QVERIFY(differs([](Calibration& c) { c.temperature_min_degc += 0.5; }));
        QVERIFY(differs([](Calibration& c) { c.temperature_max_degc += 0.5; }));
        QVERIFY(!(Calibration{} == a));
    }
};

QTEST_APPLESS_MAIN(TestSensorModel)
#include "test_sensor_model.moc"
