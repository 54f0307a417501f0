// Tests of the simulator's walking model: step schedule, pendulum geometry, kinematic
// consistency (finite differences as the oracle), path closure, corner heading, asymmetry, the
// loading dip (closed form) and the step amplitude against the real walks.
#include <Eigen/Geometry>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <vector>

#include "beltnav/device/gait_model.h"
#include "beltnav/device/scenario.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

double polylineDistance(const std::vector<Vec2>& path, const Vec2& p) {
    double best = 1e9;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        const Vec2 d = path[i + 1] - path[i];
        const double u = std::clamp((p - path[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (path[i] + u * d - p).norm());
    }
    return best;
}

// Integrates body rates (midpoint rule on the quaternion) over [t0, t1] at `rate_hz`.
Mat3 integrateRates(const GaitModel& gait, double t0, double t1, double rate_hz) {
    Eigen::Quaterniond q(gait.at(t0).world_from_body);
    const double dt = 1.0 / rate_hz;
    for (double t = t0; t < t1 - 0.5 * dt; t += dt) {
        const Vec3 w = gait.at(t + 0.5 * dt).rate_body_radps;
        const double angle = w.norm() * dt;
        if (angle > 0.0) {
            q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
        }
    }
    return q.normalized().toRotationMatrix();
}

// The step detector's view of a step's size: |a| smoothed by a 0.1 s trailing moving average
// (100 Hz samples), its peak-to-peak between two consecutive heel strikes; the median over the
// steps. `a3d` holds the unsmoothed norms at times t0 + i/100 s.
void addStepSwings(const std::vector<double>& a3d, double t0, const std::vector<double>& strikes_s,
                   std::vector<double>& swings) {
    std::vector<double> smooth(a3d.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < a3d.size(); ++i) {
        sum += a3d[i] - (i >= 10 ? a3d[i - 10] : 0.0);
        smooth[i] = sum / static_cast<double>(std::min<std::size_t>(i + 1, 10));
    }
    for (std::size_t k = 1; k < strikes_s.size(); ++k) {
        const auto i0 = static_cast<long>(std::lround((strikes_s[k - 1] - t0) * 100.0));
        const auto i1 = static_cast<long>(std::lround((strikes_s[k] - t0) * 100.0));
        if (i0 < 0 || i1 >= static_cast<long>(smooth.size()) || i1 - i0 < 3)
            continue;
        const auto [lo, hi] = std::minmax_element(smooth.begin() + i0, smooth.begin() + i1 + 1);
        swings.push_back(*hi - *lo);
    }
}

double median(std::vector<double> v) {
    if (v.empty())
        return std::nan("");
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// The same figure for the model's walker on a straight 14.7 m line, perfect sensor at the
// pelvis centre (specific force a + g·ẑ).
void addSimulatedSwings(double speed_mps, std::vector<double>& swings) {
    WalkerSettings w;
    w.speed_mps = speed_mps;
    const GaitModel gait(w, {Vec2(0, 0), Vec2(14.7, 0)}, 1.0);
    std::vector<double> a3d;
    for (int i = 0; i * 0.01 < gait.end_s() + 1.0; ++i)
        a3d.push_back(
            (gait.at(i * 0.01).acceleration_mps2 + Vec3(0, 0, core::kStandardGravity_mps2)).norm());
    std::vector<double> strikes;
    for (const TrueStep& s : gait.steps())
        strikes.push_back(s.t_s);
    addStepSwings(a3d, 0.0, strikes, swings);
}

}  // namespace

class TestGaitModel : public QObject {
    Q_OBJECT

  private slots:
    void stepLengthFollowsWalkRatioModel() {
        // Closed form of the documented model SL = 1.19·L·(v/√(gL))^0.5, f = v/SL.
        for (const double v : {0.8, 1.3, 1.8}) {
            WalkerSettings w;
            w.speed_mps = v;
            const GaitModel gait(w, {Vec2(0, 0), Vec2(200.0, 0)}, 0.0);
            const double expect = 1.19 * 0.9 * std::sqrt(v / std::sqrt(9.80665 * 0.9));
            // The steady length is fitted to the path: within half a step over 200 m.
            BELTNAV_COMPARE_NEAR(gait.diagnostics().step_length_m, expect,
                                 0.5 * expect * expect / 200.0);
            BELTNAV_COMPARE_NEAR(gait.diagnostics().step_frequency_hz,
                                 v / gait.diagnostics().step_length_m, 1e-12);
            qInfo("v %.1f m/s: SL %.3f m, %.2f steps/s, h %.3f m, kappa %.2f", v,
                  gait.diagnostics().step_length_m, gait.diagnostics().step_frequency_hz,
                  gait.diagnostics().vertical_excursion_m, gait.diagnostics().pendulum_kappa);
        }
    }

    void straightWalkStepsAreRegularAndCountMatchesDistance() {
        WalkerSettings w;
        const double length = 14.7;
        const GaitModel gait(w, {Vec2(0, 0), Vec2(length, 0)}, 5.0);
        const auto& steps = gait.steps();
        const double sl = gait.diagnostics().step_length_m;
        qInfo("14.7 m: %d steps of %.3f m, distance %.3f m", int(steps.size()), sl,
              gait.diagnostics().distance_m);
        QVERIFY(std::abs(double(steps.size()) - length / sl) <= 1.0);
        BELTNAV_COMPARE_NEAR(gait.diagnostics().distance_m, length, 1e-12);
        double sum = 0.0;
        for (std::size_t i = 0; i < steps.size(); ++i) {
            sum += steps[i].length_m;
            QCOMPARE(steps[i].foot, i % 2 == 0 ? Foot::Right : Foot::Left);
            BELTNAV_COMPARE_NEAR(steps[i].x_m, sum, 1e-9);
            BELTNAV_COMPARE_NEAR(std::abs(steps[i].y_m), 0.05, 1e-9);
        }
        BELTNAV_COMPARE_NEAR(sum, length, 1e-9);
        // Interior heel strikes are exactly one step period apart; the hip covers half of
        // each adjacent step between two strikes, so the first and last intervals follow the
        // shorter initiation and stopping steps.
        const double period = gait.diagnostics().step_period_s;
        for (std::size_t i = 1; i + 2 < steps.size(); ++i) {
            BELTNAV_COMPARE_NEAR(steps[i + 1].t_s - steps[i].t_s, period, 1e-9);
        }
        const std::size_t n = steps.size();
        BELTNAV_COMPARE_NEAR(steps[1].t_s - steps[0].t_s,
                             0.5 * (steps[0].length_m + steps[1].length_m) / w.speed_mps, 1e-9);
        BELTNAV_COMPARE_NEAR(steps[n - 1].t_s - steps[n - 2].t_s,
                             0.5 * (steps[n - 2].length_m + steps[n - 1].length_m) / w.speed_mps,
                             1e-9);
        BELTNAV_COMPARE_NEAR(steps[0].length_m, 0.75 * sl, 1e-9);
        BELTNAV_COMPARE_NEAR(steps[n - 1].length_m, 0.75 * sl, 1e-9);
        QVERIFY(steps.front().t_s > 5.0);
        QVERIFY(gait.end_s() > steps.back().t_s);
    }

    void pelvisVaultsAndReturnsToItsHeight() {
        WalkerSettings w;
        const GaitModel gait(w, {Vec2(0, 0), Vec2(20.0, 0)}, 2.0);
        const double L = w.leg_length_m;
        const double h = gait.diagnostics().vertical_excursion_m;
        const double sl = gait.diagnostics().step_length_m;
        BELTNAV_COMPARE_NEAR(h, L - std::sqrt(L * L - 0.25 * sl * sl), 1e-12);
        double zmax = -1.0, zmin = 10.0, sum_az = 0.0, sum_ax = 0.0;
        int n = 0;
        const auto& steps = gait.steps();
        for (double t = 0.0; t <= gait.end_s() + 2.0; t += 0.001) {
            const BodyState b = gait.at(t);
            sum_az += b.acceleration_mps2.z();
            sum_ax += b.acceleration_mps2.x();
            ++n;
            if (t > steps[2].t_s && t < steps[steps.size() - 3].t_s) {
                zmax = std::max(zmax, b.position_m.z());
                zmin = std::min(zmin, b.position_m.z());
            }
        }
        qInfo("pelvis z in [%.4f, %.4f] m, compass-gait h = %.4f m, mean a_z %.2e, mean a_x %.2e",
              zmin, zmax, h, sum_az / n, sum_ax / n);
        // Mid-stance over a straight leg: z = L exactly; the smoothed transition keeps the low
        // point above the compass gait's L − h.
        BELTNAV_COMPARE_NEAR(zmax, L, 1e-6);
        QVERIFY(zmin > L - h);
        QVERIFY(zmin < L - 0.5 * h);
        // At rest at both ends: the mean accelerations over the whole record vanish.
        BELTNAV_COMPARE_NEAR(sum_az / n, 0.0, 1e-3);
        BELTNAV_COMPARE_NEAR(sum_ax / n, 0.0, 1e-3);
        BELTNAV_COMPARE_NEAR(gait.at(gait.end_s() + 1.0).position_m.z(), L, 1e-12);
        BELTNAV_COMPARE_NEAR(gait.at(gait.end_s() + 1.0).position_m.x(), 20.0, 1e-9);
    }

    void kinematicsAreConsistentWithFiniteDifferences_data() {
        QTest::addColumn<double>("speed_mps");
        QTest::newRow("1.3 m/s") << 1.3;
        QTest::newRow("0.4 m/s, loading dip") << 0.4;
    }
    void kinematicsAreConsistentWithFiniteDifferences() {
        // Oracle: central differences of the position, velocity, attitude and rate.
        QFETCH(double, speed_mps);
        WalkerSettings w;
        w.step_asymmetry = 0.1;
        w.speed_mps = speed_mps;
        const GaitModel gait(w, {Vec2(0, 0), Vec2(6, 0), Vec2(6, 5), Vec2(1, 8)}, 1.0);
        const double hstep = 1e-5;
        double worst_v = 0, worst_a = 0, worst_w = 0, worst_al = 0;
        for (double t = 0.5; t < gait.end_s() + 0.5; t += 0.0137) {
            const BodyState b = gait.at(t), bp = gait.at(t + hstep), bm = gait.at(t - hstep);
            worst_v = std::max(
                worst_v, ((bp.position_m - bm.position_m) / (2 * hstep) - b.velocity_mps).norm());
            worst_a = std::max(
                worst_a,
                ((bp.velocity_mps - bm.velocity_mps) / (2 * hstep) - b.acceleration_mps2).norm());
            // Ṙ = R·[ω]×  →  [ω]× ≈ Rᵀ(R₊ − R₋)/2h.
            const Mat3 skew = b.world_from_body.transpose() *
                              (bp.world_from_body - bm.world_from_body) / (2 * hstep);
            const Vec3 w_fd(skew(2, 1), skew(0, 2), skew(1, 0));
            worst_w = std::max(worst_w, (w_fd - b.rate_body_radps).norm());
            worst_al = std::max(worst_al, ((bp.rate_body_radps - bm.rate_body_radps) / (2 * hstep) -
                                           b.angular_accel_body_radps2)
                                              .norm());
        }
        qInfo("finite-difference mismatch: v %.2e m/s, a %.2e m/s2, w %.2e rad/s, alpha %.2e",
              worst_v, worst_a, worst_w, worst_al);
        QVERIFY(worst_v < 1e-6);
        QVERIFY(worst_a < 1e-4);
        QVERIFY(worst_w < 1e-6);
        QVERIFY(worst_al < 1e-4);
    }

    void accelerationIsContinuous() {
        // The double-support transition and the initiation/stop steps leave no jumps: the
        // largest change between consecutive samples shrinks with the sampling step (a jump
        // would not).
        const GaitModel gait(WalkerSettings{}, {Vec2(0, 0), Vec2(10, 0), Vec2(10, 6)}, 1.0);
        auto worstChange = [&](double dt, double* up, double* down) {
            double worst = 0.0;
            Vec3 prev = gait.at(0.0).acceleration_mps2;
            for (double t = dt; t < gait.end_s() + 1.0; t += dt) {
                const Vec3 a = gait.at(t).acceleration_mps2;
                worst = std::max(worst, (a - prev).norm());
                *up = std::max(*up, a.z());
                *down = std::min(*down, a.z());
                prev = a;
            }
            return worst;
        };
        double peak_up = 0.0, peak_down = 0.0;
        const double coarse = worstChange(0.001, &peak_up, &peak_down);
        const double fine = worstChange(0.00025, &peak_up, &peak_down);
        qInfo(
            "largest change of acceleration: %.3f m/s2 per 1 ms, %.3f per 0.25 ms; vertical in "
            "[%.2f, %.2f] m/s2",
            coarse, fine, peak_down, peak_up);
        QVERIFY(fine < 0.35 * coarse);
        // Plausible waist vertical accelerations for normal walking: a few m/s² each way.
        QVERIFY(peak_up > 2.0 && peak_up < 12.0);
        QVERIFY(peak_down < -1.0 && peak_down > -6.0);
    }

    void loadingDipIsAGaussianUnderThePendulum() {
        // Oracle: the closed form. With the dip the pelvis height differs from the dip-free
        // walker's by −d·Σ exp(−x²/2), x = (t − t_k − delay)/σ, over the true heel strikes; the
        // horizontal motion and the attitude do not change.
        WalkerSettings w;
        w.speed_mps = 0.4;
        WalkerSettings flat = w;
        flat.loading_dip_m = 0.0;
        const std::vector<Vec2> path = {Vec2(0, 0), Vec2(5, 0), Vec2(5, 3)};
        const GaitModel gait(w, path, 1.0), pendulum(flat, path, 1.0);
        const double d = gait.diagnostics().loading_dip_m;
        const double sigma = w.loading_dip_width_s;
        BELTNAV_COMPARE_NEAR(d, 0.0055, 1e-15);  // the law's full depth below 0.5 m/s
        QCOMPARE(pendulum.diagnostics().loading_dip_m, 0.0);
        QCOMPARE(gait.steps().size(), pendulum.steps().size());
        double worst_z = 0.0, worst_az = 0.0, worst_xy = 0.0;
        for (double t = 0.0; t < gait.end_s() + 1.0; t += 0.0031) {
            double z = 0.0, az = 0.0;
            for (const TrueStep& s : gait.steps()) {
                const double x = (t - s.t_s - w.loading_dip_delay_s) / sigma;
                z -= d * std::exp(-0.5 * x * x);
                az -= d * (x * x - 1.0) * std::exp(-0.5 * x * x) / (sigma * sigma);
            }
            const BodyState a = gait.at(t), b = pendulum.at(t);
            worst_z = std::max(worst_z, std::abs(a.position_m.z() - b.position_m.z() - z));
            worst_az = std::max(worst_az,
                                std::abs(a.acceleration_mps2.z() - b.acceleration_mps2.z() - az));
            worst_xy = std::max(worst_xy, (a.position_m.head<2>() - b.position_m.head<2>()).norm() +
                                              (a.world_from_body - b.world_from_body).norm());
        }
        qInfo("dip %.4f m: z off the closed form by %.1e m, a_z by %.1e m/s2; x, y, R by %.1e", d,
              worst_z, worst_az, worst_xy);
        QVERIFY(worst_z < 1e-12);
        QVERIFY(worst_az < 1e-9);
        QCOMPARE(worst_xy, 0.0);
        // The law: full below 0.5 m/s, half way at 0.9, none from 1.3 (the default 1.3 m/s walker
        // is the pendulum alone).
        BELTNAV_COMPARE_NEAR(loadingDipDepth_m(0.2), 0.0055, 1e-15);
        BELTNAV_COMPARE_NEAR(loadingDipDepth_m(0.9), 0.5 * 0.0055, 1e-15);
        QCOMPARE(loadingDipDepth_m(1.3), 0.0);
        QCOMPARE(GaitModel(WalkerSettings{}, path, 0.0).diagnostics().loading_dip_m, 0.0);
    }

    void slowGaitAmplitudeMatchesTheRealWalks() {
        // Oracle: the real lower-back walks of ../shared/data/mobgap-lowerback. The detector sees
        // a step as the swing of the smoothed |a|; slow walkers (below 0.45 m/s) swing about
        // 2.5 m/s² per step, and the pendulum alone gave a fifth of that (0.4 m/s² at 0.3 m/s).
        // The simulated 0.3 and 0.4 m/s walkers must swing like the slow real bouts, the 1.0 m/s
        // one like the 0.9-1.1 m/s real bouts, each within a third.
        std::vector<double> real_slow, real_brisk;
        for (const QString& f : test::mobgapRecordings()) {
            test::RealWalk walk;
            QString err;
            QVERIFY2(test::loadRealWalk(f, walk, &err), qPrintable(err));
            QVERIFY(std::abs(walk.rate_hz - 100.0) < 1e-9);
            std::vector<double> a3d;
            for (const auto& smp : walk.samples)
                a3d.push_back(smp.accel_mps2.norm());
            for (const test::RealBout& b : walk.bouts) {
                if (b.speed_mps < 0.45)
                    addStepSwings(a3d, walk.samples.front().t_s, b.initial_contacts_s, real_slow);
                else if (b.speed_mps >= 0.9 && b.speed_mps < 1.1)
                    addStepSwings(a3d, walk.samples.front().t_s, b.initial_contacts_s, real_brisk);
            }
        }
        QVERIFY(real_slow.size() > 30 && real_brisk.size() > 30);
        std::vector<double> sim_slow, sim_brisk;
        addSimulatedSwings(0.3, sim_slow);
        addSimulatedSwings(0.4, sim_slow);
        addSimulatedSwings(1.0, sim_brisk);
        const double slow = median(sim_slow) / median(real_slow);
        const double brisk = median(sim_brisk) / median(real_brisk);
        qInfo(
            "median step swing of |a|: real slow %.2f (%zu steps), simulated 0.3-0.4 m/s %.2f; "
            "real 0.9-1.1 m/s %.2f (%zu), simulated 1.0 m/s %.2f m/s2",
            median(real_slow), real_slow.size(), median(sim_slow), median(real_brisk),
            real_brisk.size(), median(sim_brisk));
        QVERIFY(slow > 0.75 && slow < 1.33);
        QVERIFY(brisk > 0.75 && brisk < 1.33);
    }

    void rectangleClosesAndStaysOnThePolyline() {
        const std::vector<Vec2> path = {Vec2(0, 0), Vec2(25.2, 0), Vec2(25.2, 7), Vec2(0, 7),
                                        Vec2(0, 0)};
        WalkerSettings w;
        const GaitModel gait(w, path, 5.0);
        const BodyState start = gait.at(0.0), end = gait.at(gait.end_s() + 5.0);
        qInfo("rectangle: %d steps, walked %.3f m (polyline 64.4 m), closure %.2e m",
              gait.diagnostics().step_count, gait.diagnostics().distance_m,
              (end.position_m - start.position_m).head<2>().norm());
        QVERIFY((end.position_m - start.position_m).head<2>().norm() < 1e-6);
        QCOMPARE(gait.diagnostics().corner_count, 3);
        QVERIFY(gait.diagnostics().distance_m < 64.4 && gait.diagnostics().distance_m > 63.0);
        double worst = 0.0;
        for (double t = 0.0; t < gait.end_s(); t += 0.05) {
            const Vec3 p = gait.at(t).position_m;
            worst = std::max(worst, polylineDistance(path, p.head<2>()));
        }
        // Lateral sway (2 cm) plus the rounded corners' inset.
        qInfo("largest distance from the polyline %.3f m", worst);
        QVERIFY(worst < 0.5);
        double sum = 0.0;
        for (const TrueStep& s : gait.steps()) {
            sum += s.length_m;
        }
        BELTNAV_COMPARE_NEAR(sum, gait.diagnostics().distance_m, 1e-9);
    }

    void integratedBodyRateGivesTheCornerHeading() {
        // An L-shaped walk with a 90° left corner: integrating the body rate from stand to stand
        // reproduces the true heading change (pelvis oscillations return to zero at rest).
        const GaitModel gait(WalkerSettings{}, {Vec2(0, 0), Vec2(8, 0), Vec2(8, 8)}, 2.0);
        const Mat3 r0 = gait.at(1.0).world_from_body;
        const Mat3 r1 = integrateRates(gait, 1.0, gait.end_s() + 1.0, 100.0);
        const double yaw0 = std::atan2(r0(1, 0), r0(0, 0));
        const double yaw1 = std::atan2(r1(1, 0), r1(0, 0));
        const double truth_change =
            gait.at(gait.end_s() + 1.0).heading_rad - gait.at(1.0).heading_rad;
        qInfo("integrated yaw change %.3f deg, true %.3f deg", (yaw1 - yaw0) * core::kRadToDeg,
              truth_change * core::kRadToDeg);
        BELTNAV_COMPARE_NEAR(truth_change * core::kRadToDeg, 90.0, 1e-9);
        BELTNAV_COMPARE_NEAR(core::wrapAngle_rad(yaw1 - yaw0) * core::kRadToDeg, 90.0, 0.2);
        // And the peak yaw rate during the corner is a realistic one.
        double peak = 0.0;
        for (double t = 1.0; t < gait.end_s(); t += 0.01) {
            peak = std::max(peak, gait.at(t).rate_body_radps.z());
        }
        qInfo("peak yaw rate %.1f deg/s", peak * core::kRadToDeg);
        QVERIFY(peak * core::kRadToDeg > 40.0 && peak * core::kRadToDeg < 200.0);
    }

    void asymmetryShowsOnLeftAndRightSteps() {
        // Limp-like asymmetry: left steps longer than right ones by the set fraction.
        WalkerSettings w;
        w.step_asymmetry = 0.2;
        const GaitModel gait(w, {Vec2(0, 0), Vec2(20, 0)}, 1.0);
        const auto& steps = gait.steps();
        const TrueStep& a = steps[3];
        const TrueStep& b = steps[4];
        const double left = a.foot == Foot::Left ? a.length_m : b.length_m;
        const double right = a.foot == Foot::Left ? b.length_m : a.length_m;
        BELTNAV_COMPARE_NEAR((left - right) / gait.diagnostics().step_length_m, 0.2, 1e-9);
    }

    void rejectsUnwalkableInput() {
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 GaitModel(WalkerSettings{}, {Vec2(0, 0)}, 0.0));
        QVERIFY_THROWS_EXCEPTION(
            std::invalid_argument,
            GaitModel(WalkerSettings{}, {Vec2(0, 0), Vec2(5, 0), Vec2(0, 0)}, 0.0));
        WalkerSettings w;
        w.leg_length_m = 0.0;
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 GaitModel(w, {Vec2(0, 0), Vec2(5, 0)}, 0.0));
        for (const auto& [depth, width] :
             {std::pair{0.06, 0.04}, std::pair{std::nan(""), 0.04}, std::pair{0.005, 0.0}}) {
            WalkerSettings dip;
            dip.loading_dip_m = depth;
            dip.loading_dip_width_s = width;
            QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                     GaitModel(dip, {Vec2(0, 0), Vec2(5, 0)}, 0.0));
        }
    }
};

QTEST_APPLESS_MAIN(TestGaitModel)
#include "test_gait_model.moc"
