// Tests of the sensor-to-body mountings and the up-axis detection from a stand.
#include <Eigen/Geometry>
#include <QtTest>
#include <random>
#include <set>

#include "beltnav/core/mounting.h"
#include "test_support.h"

using namespace beltnav::core;

namespace {

constexpr std::array<SensorAxis, 6> kAxes = {SensorAxis::PosX, SensorAxis::NegX, SensorAxis::PosY,
                                             SensorAxis::NegY, SensorAxis::PosZ, SensorAxis::NegZ};

// A unit vector tilted by `tilt_rad` away from `axis`, towards the next axis in x→y→z order.
Vec3 tiltedAxis(SensorAxis axis, double tilt_rad) {
    const Vec3 a = axisVector(axis);
    Eigen::Index k = 0;
    a.cwiseAbs().maxCoeff(&k);
    Vec3 other = Vec3::Zero();
    other[(k + 1) % 3] = 1.0;
    return std::cos(tilt_rad) * a + std::sin(tilt_rad) * other;
}

}  // namespace

class TestMounting : public QObject {
    Q_OBJECT
  private slots:
    void identityIsZUpXForward() {
        const Mounting m;
        QCOMPARE(QString::fromStdString(m.name()), QStringLiteral("+z-up+x-forward"));
        QVERIFY(m.bodyFromSensor().isIdentity());
    }

    void all24AreDistinctProperRotations() {
        std::set<std::string> names;
        for (const Mounting& m : Mounting::allAxisAligned()) {
            const Mat3& r = m.bodyFromSensor();
            QVERIFY((r * r.transpose()).isIdentity(1e-12));
            BELTNAV_COMPARE_NEAR(r.determinant(), 1.0, 1e-12);
            // The named axes land where the name says.
            QVERIFY(m.toBody(axisVector(m.upAxis())).isApprox(Vec3::UnitZ()));
            QVERIFY(m.toBody(axisVector(m.forwardAxis())).isApprox(Vec3::UnitX()));
            names.insert(m.name());
        }
        QCOMPARE(names.size(), std::size_t{24});
    }

    void namesRoundTrip() {
        for (const Mounting& m : Mounting::allAxisAligned()) {
            const auto parsed = Mounting::parse(m.name());
            QVERIFY2(parsed.has_value(), m.name().c_str());
            QCOMPARE(parsed->name(), m.name());
            QVERIFY(parsed->bodyFromSensor() == m.bodyFromSensor());
        }
        // Case does not matter; body left = up × forward.
        const auto m = Mounting::parse("+X-UP-Z-FORWARD");
        QVERIFY(m.has_value());
        QVERIFY(m->toBody(Vec3(0, 1, 0)).isApprox(Vec3(0, 1, 0)));  // +x × −z = +y
    }

    void rejectsBadNames() {
        for (const char* bad : {"", "x-up-y-forward", "+x-up+x-forward", "+x-up-x-forward",
                                "+w-up+y-forward", "+x-down+y-forward", "+x-up+y-forward!"}) {
            QVERIFY2(!Mounting::parse(bad).has_value(), bad);
        }
        QVERIFY(!Mounting::fromAxes(SensorAxis::PosY, SensorAxis::NegY).has_value());
    }

    void fromMatrix() {
        // An axis-aligned matrix recovers its name; a general rotation is "custom".
        const Mounting xup = *Mounting::parse("+x-up+y-forward");
        const auto same = Mounting::fromMatrix(xup.bodyFromSensor());
        QVERIFY(same.has_value());
        QCOMPARE(same->name(), std::string("+x-up+y-forward"));
        const Mat3 r = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
        const auto custom = Mounting::fromMatrix(r);
        QVERIFY(custom.has_value());
        QVERIFY(!custom->isAxisAligned());
        QCOMPARE(custom->name(), std::string("custom"));
        QVERIFY(!Mounting::fromMatrix(2.0 * r).has_value());  // not orthonormal
        QVERIFY(!Mounting::fromMatrix(-r).has_value());       // a reflection
    }

    void detectsEachUpAxisWithTilt() {
        constexpr double kTilt = 7.0 * kDegToRad;
        std::mt19937 rng(42);
        std::normal_distribution<double> noise(0.0, 0.04);  // ~1 LSB of the ADXL345
        for (SensorAxis up : kAxes) {
            const Vec3 f = kStandardGravity_mps2 * tiltedAxis(up, kTilt);
            UpAxisDetector det;
            bool done = false;
            for (int i = 0; i < 200 && !done; ++i)
                done = det.update(0.01 * i, f + Vec3(noise(rng), noise(rng), noise(rng)));
            QVERIFY(done);
            const UpAxisDetection& d = det.result();
            QVERIFY(d.valid);
            QCOMPARE(d.up, up);
            QCOMPARE(d.samples, 101);  // 0 .. 1.00 s inclusive
            QVERIFY(!axesParallel(d.forward, up));
            QCOMPARE(d.mounting.upAxis(), up);
            BELTNAV_COMPARE_NEAR(d.tilt_rad * kRadToDeg, 7.0, 0.1);
            // The levelled mounting removes the tilt: the stand's force is along body z.
            const Vec3 fb = d.levelled.toBody(f).normalized();
            BELTNAV_COMPARE_NEAR(fb.z(), 1.0, 1e-5);
            // ... and differs from the axis-aligned one by the tilt only.
            const Mat3 diff = d.levelled.bodyFromSensor() * d.mounting.bodyFromSensor().transpose();
            BELTNAV_COMPARE_NEAR(Eigen::AngleAxisd(diff).angle() * kRadToDeg, 7.0, 0.1);
        }
    }

    void forwardRuleIsConsistent() {
        QCOMPARE(UpAxisDetector::detect(Vec3(9.8, 0, 0)).forward, SensorAxis::PosY);
        QCOMPARE(UpAxisDetector::detect(Vec3(-9.8, 0, 0)).forward, SensorAxis::PosY);
        QCOMPARE(UpAxisDetector::detect(Vec3(0, 9.8, 0)).forward, SensorAxis::PosX);
        QCOMPARE(UpAxisDetector::detect(Vec3(0, 0, -9.8)).forward, SensorAxis::PosX);
        QVERIFY(!UpAxisDetector::detect(Vec3::Zero()).valid);
    }

    void mobgapStandsAreXUp() {
        const QStringList files = beltnav::test::mobgapRecordings();
        QVERIFY2(files.size() >= 7, qPrintable(beltnav::test::mobgapDir()));
        for (const QString& path : files) {
            beltnav::test::RealWalk walk;
            QString error;
            QVERIFY2(beltnav::test::loadRealWalk(path, walk, &error), qPrintable(error));
            UpAxisDetector det;
            for (const ImuSample& s : walk.samples) {
                if (det.update(s.t_s, s.accel_mps2))
                    break;
            }
            const UpAxisDetection& d = det.result();
            QVERIFY2(d.valid, qPrintable(walk.name));
            QVERIFY2(d.up == SensorAxis::PosX, qPrintable(walk.name));
            // The README: x reads about +9.5 m/s² at rest and the sensor is not level.
            QVERIFY2(d.tilt_rad < 25.0 * kDegToRad, qPrintable(walk.name));
            qInfo("%s: up %s, tilt %.1f deg, mean |a| %.2f m/s2", qPrintable(walk.name),
                  axisName(d.up).data(), d.tilt_rad * kRadToDeg, d.mean_accel_mps2.norm());
        }
    }
};

QTEST_APPLESS_MAIN(TestMounting)
#include "test_mounting.moc"
