// Tests of the pose classifier: the six exact poses, known tilts, a brute-force nearest-pose
// oracle on random readings and invalid inputs.
#include <Eigen/Geometry>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <random>

#include "beltnav/core/pose_classifier.h"
#include "test_support.h"

using namespace beltnav::core;

class TestPoseClassifier : public QObject {
    Q_OBJECT

  private slots:
    void sixExactPoses() {
        const PoseClassifier c;
        for (int k = 0; k < kAxisPoseCount; ++k) {
            const auto pose = static_cast<AxisPose>(k);
            const PoseEstimate e = c.classify(poseDirection(pose) * kStandardGravity_mps2);
            QVERIFY(e.valid);
            QCOMPARE(e.pose, pose);
            QCOMPARE(e.angle_rad, 0.0);
            QVERIFY(e.in_pose);
            BELTNAV_COMPARE_NEAR(e.magnitude_mps2, kStandardGravity_mps2, 1e-12);
        }
        QCOMPARE(poseDirection(AxisPose::kMinusY), Vec3(0, -1, 0));
        // Each pose's up axis is the mounting's axis of the same name ("+X" and "+x").
        for (int k = 0; k < kAxisPoseCount; ++k) {
            const auto pose = static_cast<AxisPose>(k);
            QCOMPARE(QString::fromLatin1(poseName(pose)).toLower(),
                     QString::fromLatin1(axisName(upAxis(pose)).data(), 2));
            QCOMPARE(axisVector(upAxis(pose)), poseDirection(pose));
        }
        QCOMPARE(QString(poseName(AxisPose::kPlusX)), QString("+X"));
        QCOMPARE(QString(poseName(AxisPose::kMinusZ)), QString("-Z"));
    }

    void knownTilts() {
        // Rotating a pose's direction by θ about a perpendicular axis tilts it by exactly θ.
        PoseClassifierSettings s;
        s.max_angle_rad = 10.0 * kDegToRad;
        const PoseClassifier c(s);
        for (int k = 0; k < kAxisPoseCount; ++k) {
            const auto pose = static_cast<AxisPose>(k);
            const Vec3 d = poseDirection(pose);
            const Vec3 axis = d.cross(Vec3(0.3, -0.5, 0.8)).normalized();
            for (double deg : {0.001, 3.0, 9.9, 10.1, 30.0, 44.0}) {
                const Vec3 a = Eigen::AngleAxisd(deg * kDegToRad, axis) * d * 9.7;
                const PoseEstimate e = c.classify(a);
                QCOMPARE(e.pose, pose);
                BELTNAV_COMPARE_NEAR(e.angle_deg, deg, 1e-9);
                BELTNAV_COMPARE_NEAR(e.angle_rad, deg * kDegToRad, 1e-11);
                QCOMPARE(e.in_pose, deg <= 10.0);
            }
        }
    }

    void nearestPoseMatchesBruteForce() {
        std::mt19937_64 rng(9);
        std::normal_distribution<double> n(0.0, 1.0);
        const PoseClassifier c;
        for (int trial = 0; trial < 5000; ++trial) {
            const Vec3 a(n(rng), n(rng), n(rng));
            int best = 0;
            double best_angle = 10.0;
            for (int k = 0; k < kAxisPoseCount; ++k) {
                const double ang = std::acos(std::clamp(
                    a.normalized().dot(poseDirection(static_cast<AxisPose>(k))), -1.0, 1.0));
                if (ang < best_angle) {
                    best_angle = ang;
                    best = k;
                }
            }
            const PoseEstimate e = c.classify(a);
            QCOMPARE(static_cast<int>(e.pose), best);
            BELTNAV_COMPARE_NEAR(e.angle_rad, best_angle, 1e-7);
            // The nearest of six axes is never more than the cube's corner angle away.
            QVERIFY(e.angle_rad <= std::acos(1.0 / std::sqrt(3.0)) + 1e-12);
        }
    }

    void invalidReadings() {
        const PoseClassifier c;
        PoseEstimate e = c.classify(Vec3::Zero());
        QVERIFY(!e.valid);
        QVERIFY(!e.in_pose);
        e = c.classify(Vec3(kNaN, 0, 9.8));
        QVERIFY(!e.valid);
        QVERIFY(!e.in_pose);
    }
};

QTEST_APPLESS_MAIN(TestPoseClassifier)
#include "test_pose_classifier.moc"
