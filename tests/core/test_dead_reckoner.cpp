// Tests of step-wise dead reckoning: closed-form polygons and the bounded path.
#include <QtTest>

#include "beltnav/core/dead_reckoner.h"
#include "test_support.h"

using namespace beltnav::core;

class TestDeadReckoner : public QObject {
    Q_OBJECT
  private slots:
    void squareClosesOnItself() {
        // 4 legs of 10 × 0.7 m, turning left 90° each: corners at (7,0), (7,7), (0,7), (0,0).
        DeadReckonerSettings s;
        s.x0_m = 2.0;
        s.y0_m = -1.0;
        DeadReckoner dr(s);
        const double corners[4][2] = {{7, 0}, {7, 7}, {0, 7}, {0, 0}};
        int k = 0;
        for (int leg = 0; leg < 4; ++leg) {
            for (int i = 0; i < 10; ++i, ++k)
                dr.update(0.5 * k, 0.7, leg * kPi / 2);
            BELTNAV_COMPARE_NEAR(dr.x_m(), 2.0 + corners[leg][0], 1e-12);
            BELTNAV_COMPARE_NEAR(dr.y_m(), -1.0 + corners[leg][1], 1e-12);
        }
        QCOMPARE(dr.path().size(), std::size_t{40});
        QCOMPARE(dr.diagnostics().steps, std::int64_t{40});
        BELTNAV_COMPARE_NEAR(dr.diagnostics().distance_m, 28.0, 1e-12);
        // A point per step, in order, with the step's own heading and length.
        const PathPoint& p = dr.path()[14];
        BELTNAV_COMPARE_NEAR(p.x_m, 2.0 + 7.0, 1e-12);
        BELTNAV_COMPARE_NEAR(p.y_m, -1.0 + 3.5, 1e-12);
        BELTNAV_COMPARE_NEAR(p.heading_rad, kPi / 2, 0.0);
        BELTNAV_COMPARE_NEAR(p.t_s, 7.0, 0.0);
    }

    void headingIsCounterClockwiseFromX() {
        DeadReckoner dr;
        dr.update(0.0, 2.0, 30.0 * kDegToRad);
        BELTNAV_COMPARE_NEAR(dr.x_m(), std::sqrt(3.0), 1e-12);
        BELTNAV_COMPARE_NEAR(dr.y_m(), 1.0, 1e-12);  // left of x is +y
        dr.update(1.0, 1.0, -kPi + 2 * kPi);         // +π ≡ −π: wrapping does not matter
        BELTNAV_COMPARE_NEAR(dr.x_m(), std::sqrt(3.0) - 1.0, 1e-12);
    }

    void boundedPathKeepsIntegrating() {
        DeadReckonerSettings s;
        s.max_path_points = 5;
        DeadReckoner dr(s);
        for (int i = 0; i < 8; ++i)
            dr.update(i, 1.0, 0.0);
        QCOMPARE(dr.path().size(), std::size_t{5});
        QVERIFY(dr.diagnostics().path_full);
        BELTNAV_COMPARE_NEAR(dr.x_m(), 8.0, 1e-12);
        dr.reset();
        QVERIFY(dr.path().empty());
        QCOMPARE(dr.x_m(), 0.0);
        QCOMPARE(dr.diagnostics().steps, std::int64_t{0});
    }
};

QTEST_APPLESS_MAIN(TestDeadReckoner)
#include "test_dead_reckoner.moc"
