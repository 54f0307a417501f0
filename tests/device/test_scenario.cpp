// Tests of the simulator scenarios end to end: still poses against the true calibration, rate
// table segments, mounts, JSON round trips, and core::StepDetector on a simulated walk.
#include <Eigen/Geometry>
#include <QDir>
#include <QJsonDocument>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <numbers>
#include <vector>

#include "beltnav/core/step_detector.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

constexpr double kMg = 0.001 * core::kStandardGravity_mps2;

// Mean raw accel (nominal-scaled SI) and temperature over [begin, end] of the simulation.
struct Mean {
    Vec3 accel = Vec3::Zero();
    Vec3 gyro = Vec3::Zero();
    double temperature = 0.0;
    int n = 0;
};

std::vector<Mean> segmentMeans(const Scenario& s, std::vector<TrueSegment>* segments = nullptr,
                               ImuErrors* errors = nullptr) {
    ScenarioSimulator sim(s);
    const Truth truth = sim.truth();
    std::vector<Mean> means(truth.segments.size());
    core::RawSample raw;
    while (sim.next(raw)) {
        for (std::size_t i = 0; i < truth.segments.size(); ++i) {
            // Skip the first and last 0.5 s of each steady interval.
            if (raw.t_s > truth.segments[i].begin_s + 0.5 &&
                raw.t_s < truth.segments[i].end_s - 0.5) {
                Mean& m = means[i];
                for (int k = 0; k < 3; ++k) {
                    m.accel[k] += raw.accel_lsb[k] * kAccelScale_mps2PerLsb;
                    m.gyro[k] += raw.gyro_lsb[k] * kGyroScale_radpsPerLsb;
                }
                m.temperature += temperatureFromLsb(raw.temperature_lsb);
                ++m.n;
            }
        }
    }
    for (Mean& m : means) {
        m.accel /= m.n;
        m.gyro /= m.n;
        m.temperature /= m.n;
    }
    if (segments != nullptr) {
        *segments = truth.segments;
    }
    if (errors != nullptr) {
        *errors = sim.unitErrors();
    }
    return means;
}

struct Detection {
    int true_steps = 0;
    int detected = 0;
    int matched = 0;  ///< detections whose max peak is within 0.15 s of a distinct heel strike
    bool last_missed = false;  ///< the final heel strike has no detection
};

Detection detectSteps(const Scenario& s, const core::StepDetectorSettings& ds) {
    ScenarioSimulator sim(s);
    core::StepDetector detector(ds);
    const ImuErrors errors = sim.unitErrors();
    const std::vector<TrueStep> steps = sim.truth().steps;
    std::vector<bool> used(steps.size(), false);
    Detection d;
    d.true_steps = static_cast<int>(steps.size());
    core::RawSample raw;
    while (sim.next(raw)) {
        const core::ImuSample sample = calibrateWithTruth(raw, errors);
        const auto event = detector.update(sample.t_s, sample.accel_mps2);
        if (!event) {
            continue;
        }
        ++d.detected;
        for (std::size_t k = 0; k < steps.size(); ++k) {
            if (!used[k] && std::abs(event->t_max_s - steps[k].t_s) < 0.15) {
                used[k] = true;
                ++d.matched;
                break;
            }
        }
    }
    d.last_missed = !used.back();
    return d;
}

}  // namespace

class TestScenario : public QObject {
    Q_OBJECT

  private slots:
    void stillPosesGiveGravityThroughTrueCalibration() {
        // Six poses and an arbitrary one, typical unit: the mean reading corrected with the
        // TRUE A and b(T) has |u| = g within 1 mg, along the axis that is up.
        Scenario s;
        s.poses = sixPoses(10.0);
        Mat3 tilted = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix();
        s.poses.push_back({tilted, 10.0, "tilted"});
        std::vector<TrueSegment> segments;
        ImuErrors errors;
        const auto means = segmentMeans(s, &segments, &errors);
        QCOMPARE(means.size(), std::size_t(7));
        for (std::size_t i = 0; i < means.size(); ++i) {
            const Vec3 u = errors.accel.correct(means[i].accel, means[i].temperature,
                                                errors.reference_temperature_degc);
            const Vec3 up_sensor = s.poses[i].world_from_body.transpose() * Vec3::UnitZ();
            qInfo("%s: |u| - g = %+.3f mg, angle to up %.3f deg", segments[i].label.c_str(),
                  (u.norm() - core::kStandardGravity_mps2) / kMg,
                  std::acos(std::min(1.0, u.normalized().dot(up_sensor))) * core::kRadToDeg);
            BELTNAV_COMPARE_NEAR(u.norm(), core::kStandardGravity_mps2, 1.0 * kMg);
            QVERIFY((u / core::kStandardGravity_mps2 - up_sensor).norm() < 1e-3);
            // The truth's segment oracle says the same.
            QVERIFY(
                (segments[i].specific_force_mps2 - core::kStandardGravity_mps2 * up_sensor).norm() <
                1e-12);
            if (i < 6) {
                const int axis = int(i) / 2;
                QCOMPARE(u[axis] > 0.0, i % 2 == 0);
                QVERIFY(std::abs(u[axis]) > 0.999 * core::kStandardGravity_mps2);
            }
        }
        // Uncorrected, the errors are visible: that is what calibration is for.
        const double raw_error = std::abs(means[4].accel.norm() - core::kStandardGravity_mps2);
        qInfo("+z pose uncorrected |V| - g = %.1f mg", raw_error / kMg);
        QVERIFY2(raw_error > 5.0 * kMg, "the simulated unit has no visible error");
    }

    void poseTransitionsAreRotationsWithExactRates() {
        // Integrating the true rate through a transition lands on the next pose.
        Scenario s;
        s.poses = {{Mat3::Identity(), 2.0, "a"}, {poseWithAxisUp(0, 1), 2.0, "b"}};
        s.pose_transition_s = 1.5;
        ScenarioSimulator sim(s);
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        const double dt = 0.001;
        for (double t = 2.0; t < 3.5; t += dt) {
            const Vec3 w = sim.truthAt(t + 0.5 * dt).body.rate_body_radps;
            if (w.norm() > 0) {
                q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
            }
        }
        QVERIFY((q.toRotationMatrix() - poseWithAxisUp(0, 1)).norm() < 1e-6);
        QVERIFY((sim.truthAt(4.0).body.world_from_body - poseWithAxisUp(0, 1)).norm() < 1e-12);
    }

    void rateTableSegmentsHoldTheTableRate() {
        Scenario s;
        s.kind = ScenarioKind::RateTable;
        s.error_preset = "perfect";
        s.errors = SensorErrorSettings::perfect();
        s.rate_axis_body = Vec3::UnitY();
        s.rate_steps = {{100.0, 10.0}, {-300.0, 10.0}};
        s.mount_offset_m = Vec3(0.05, 0.0, 0.0);  // off the axis: centripetal acceleration
        std::vector<TrueSegment> segments;
        ImuErrors errors;
        const auto means = segmentMeans(s, &segments, &errors);
        QCOMPARE(segments.size(), std::size_t(2));
        const double rates[] = {100.0, -300.0};
        for (int i = 0; i < 2; ++i) {
            const double w = rates[i] * core::kDegToRad;
            QVERIFY((segments[i].rate_radps - Vec3(0, w, 0)).norm() < 1e-12);
            // ω×(ω×r) = −ω²·r for r ⟂ ω; gravity along +y, which points up.
            const Vec3 f = Vec3(-w * w * 0.05, core::kStandardGravity_mps2, 0.0);
            QVERIFY((segments[i].specific_force_mps2 - f).norm() < 1e-9);
            // The quantised perfect sensor agrees in the mean to quantisation.
            QVERIFY((means[i].gyro - segments[i].rate_radps).norm() < kGyroScale_radpsPerLsb);
            QVERIFY((means[i].accel - f).norm() < 2.0 * kAccelScale_mps2PerLsb);
        }
    }

    void mountRotationRotatesTheReadings() {
        // A sensor mounted with its x axis up (body z) reads gravity on x at a level stand.
        Scenario s = straightWalkScenario(5.0);
        s.errors = SensorErrorSettings::perfect();
        s.body_from_sensor = poseWithAxisUp(0, 1);  // sensor x along body z
        ScenarioSimulator sim(s);
        const SensorTruth t = sim.truthAt(1.0);
        QVERIFY((t.specific_force_mps2 - Vec3(core::kStandardGravity_mps2, 0, 0)).norm() < 1e-12);
        // While walking the sensor-frame rate is the body rate expressed in sensor axes.
        const SensorTruth w = sim.truthAt(7.0);
        QVERIFY((s.body_from_sensor * w.rate_radps - w.body.rate_body_radps).norm() < 1e-12);
    }

    void offCentreMountMakesLeftAndRightStepsDiffer() {
        // Paper Table 4: a module left of centre sees different a3D on left and right steps.
        auto asymmetry = [](double lateral_m) {
            Scenario s = straightWalkScenario(20.0);
            s.errors = SensorErrorSettings::perfect();
            s.mount_offset_m = Vec3(-0.08, lateral_m, 0.0);
            ScenarioSimulator sim(s);
            const auto steps = sim.truth().steps;
            double left = 0.0, right = 0.0;
            int nl = 0, nr = 0;
            for (std::size_t i = 2; i + 2 < steps.size(); ++i) {
                double peak = 0.0;  // largest a3D within ±0.15 s of the heel strike
                for (double t = steps[i].t_s - 0.15; t < steps[i].t_s + 0.15; t += 0.005) {
                    peak = std::max(peak, sim.truthAt(t).specific_force_mps2.norm());
                }
                (steps[i].foot == Foot::Left ? left : right) += peak;
                (steps[i].foot == Foot::Left ? nl : nr) += 1;
            }
            return left / nl - right / nr;
        };
        const double centre = asymmetry(0.0);
        const double offset = asymmetry(0.15);
        qInfo("left - right heel-strike a3D peak: centre %.3f m/s2, 15 cm off centre %.3f m/s2",
              centre, offset);
        QVERIFY(std::abs(centre) < 0.05);
        QVERIFY(std::abs(offset) > 0.2);
    }

    void stepDetectorCountsTheTrueSteps() {
        // Perfect sensor, true calibration, core::StepDetector with its defaults: each detection
        // belongs to its own true heel strike (max peak within 0.15 s of it), none is extra.
        auto check = [](const Scenario& s, const char* what) {
            const Detection d = detectSteps(s, core::StepDetectorSettings{});
            qInfo("%s: %d true steps, %d detected, %d matched, last %s", what, d.true_steps,
                  d.detected, d.matched, d.last_missed ? "missed" : "found");
            QCOMPARE(d.matched, d.detected);
            // Every true heel strike is a step, the stopping one included (flushed when the
            // walker stands).
            QCOMPARE(d.detected, d.true_steps);
        };
        // 0.3 and 0.5 m/s: the slow walks whose steps the loading dip makes visible (before it,
        // none of the 0.3 m/s steps stood out of the floors).
        for (const double speed : {0.3, 0.5, 0.9, 1.3, 1.7}) {
            Scenario s = straightWalkScenario(14.7);
            s.errors = SensorErrorSettings::perfect();
            s.walker.speed_mps = speed;
            check(s, qPrintable(QStringLiteral("straight 14.7 m at %1 m/s").arg(speed)));
        }
        // The typical unit through its true calibration, around a rectangle with corners.
        check(rectangleWalkScenario(25.2, 7.0, 3), "rectangle, typical unit");
    }

    void scenarioJsonRoundTrip() {
        Scenario s = rectangleWalkScenario(10.0, 4.0, 0xFFFFFFFFFFFFFFF1ULL);
        s.walker.leg_length_m = 1.02;
        s.walker.step_asymmetry = 0.05;
        s.walker.first_step_right = false;
        s.walker.loading_dip_m = 0.003;
        s.errors.sample_loss_probability = 0.002;
        s.mount_offset_m = Vec3(-0.1, 0.12, 0.0);
        s.body_from_sensor = poseWithAxisUp(1, -1);
        QTemporaryDir dir;
        const QString path = dir.filePath("walk.json");
        QString error;
        QVERIFY(saveScenario(s, path, &error));
        Scenario back;
        QVERIFY2(loadScenario(path, back, &error), qPrintable(error));
        QCOMPARE(back.seed, s.seed);
        QCOMPARE(back.walker.leg_length_m, 1.02);
        QCOMPARE(back.walker.first_step_right, false);
        QCOMPARE(back.walker.loading_dip_m, 0.003);
        QCOMPARE(back.errors.sample_loss_probability, 0.002);
        QCOMPARE(back.path_m.size(), s.path_m.size());
        QVERIFY((back.body_from_sensor - s.body_from_sensor).norm() < 1e-15);
        // Same scenario, same samples.
        ScenarioSimulator a(s), b(back);
        core::RawSample ra, rb;
        for (int i = 0; i < 3000; ++i) {
            QCOMPARE(a.next(ra), b.next(rb));
            QCOMPARE(ra.t_s, rb.t_s);
            QCOMPARE(ra.accel_lsb[2], rb.accel_lsb[2]);
            QCOMPARE(ra.gyro_lsb[0], rb.gyro_lsb[0]);
        }
        // A hand-written file: named poses, a preset by name with an override.
        const QByteArray text = R"({"kind": "poses", "rate_hz": 50, "seed": 9,
            "errors": {"preset": "perfect", "gyro_noise_radps": 0.01},
            "temperature": {"ambient_degc": 18, "operating_degc": 33, "time_constant_s": 300,
                            "power_on_s": 0},
            "poses": [{"up": "-y", "duration_s": 4}, {"rotation": {"euler_deg": [10, 20, 30]},
                       "duration_s": 3}]})";
        Scenario hand;
        QVERIFY2(fromJson(QJsonDocument::fromJson(text).object(), hand, &error), qPrintable(error));
        QCOMPARE(hand.poses.size(), std::size_t(2));
        QCOMPARE(hand.errors.gyro_noise_radps, 0.01);
        QCOMPARE(hand.errors.accel_noise_mps2, 0.0);
        QVERIFY((hand.poses[0].world_from_body - poseWithAxisUp(1, -1)).norm() < 1e-15);
        ScenarioSimulator sim(hand);
        BELTNAV_COMPARE_NEAR(sim.duration_s(), 4.0 + 2.0 + 3.0, 1e-12);
        QVERIFY(!fromJson(QJsonObject{{"kind", "dance"}}, hand, &error));
        QVERIFY(!fromJson(QJsonDocument::fromJson(R"({"kind":"walk","errors":"fancy"})").object(),
                          hand, &error));
        // What would run for ever, fill a disk or lose every sample is refused with its field.
        for (const auto& [json, says] :
             {std::pair{R"({"kind":"walk","path_m":[[0,0],[10,0]],"stand_start_s":1e308})",
                        "stand times"},
              std::pair{R"({"kind":"walk","path_m":[[0,0],[10,0]],"stand_end_s":-5})",
                        "stand times"},
              std::pair{R"({"kind":"walk","path_m":[[0,0],[1e6,0]]})", "at most 24 h"},
              std::pair{R"({"kind":"walk","path_m":[["a","b"],[10,0]]})", "numbers"},
              std::pair{R"({"kind":"walk","errors":{"sample_loss_probability":1}})",
                        "sample_loss_probability"},
              std::pair{R"({"kind":"walk","walker":{"loading_dip_m":0.2}})", "loading_dip_m"},
              std::pair{R"({"kind":"walk","walker":{"loading_dip_width_s":0}})",
                        "loading_dip_width_s"},
              std::pair{R"({"kind":"walk","seed":-1})", "seed"},
              std::pair{R"({"kind":"walk","seed":1.5})", "seed"},
              std::pair{R"({"kind":"poses","poses":[{"up":"+z","duration_s":1e308}]})",
                        "duration_s"}}) {
            error.clear();
            QVERIFY2(!fromJson(QJsonDocument::fromJson(json).object(), hand, &error), json);
            QVERIFY2(error.contains(QLatin1String(says)), qPrintable(error));
        }
        QVERIFY(validateScenario(rectangleWalkScenario(25.2, 7.0)).isEmpty());
    }

    // The calibration scenarios through a file and back: six poses with a transition, a rate
    // table with its ramp and rests, each with one unit's own errors kept. The simulator's
    // samples from the file are the original's, sample for sample; a pose given as a
    // quaternion is that rotation, and a matrix that is not a rotation is refused.
    void calibrationScenariosRoundTrip() {
        for (const ScenarioKind kind : {ScenarioKind::Poses, ScenarioKind::RateTable}) {
            Scenario s;
            s.kind = kind;
            s.seed = 77;
            s.rate_hz = 200.0;
            s.unit_errors = drawImuErrors(SensorErrorSettings::typicalLowCost(), 5);
            if (kind == ScenarioKind::Poses) {
                s.poses = sixPoses(3.0);
                s.poses[2].label = "third";
                s.pose_transition_s = 1.25;
            } else {
                s.rate_axis_body = Vec3(0.0, 0.6, 0.8);
                s.rate_accel_dps2 = 250.0;
                s.rate_rest_s = 2.5;
                s.rate_steps = {{90.0, 3.0}, {-180.0, 2.0}};
            }
            QTemporaryDir dir;
            const QString path = dir.filePath(QStringLiteral("calibration.json"));
            QString error;
            QVERIFY2(saveScenario(s, path, &error), qPrintable(error));
            Scenario back;
            QVERIFY2(loadScenario(path, back, &error), qPrintable(error));
            QVERIFY(back.kind == kind);
            QVERIFY(back.unit_errors.has_value());
            QCOMPARE(back.poses.size(), s.poses.size());
            QCOMPARE(back.rate_steps.size(), s.rate_steps.size());
            if (kind == ScenarioKind::Poses)
                QCOMPARE(back.poses[2].label, std::string("third"));
            ScenarioSimulator a(s), b(back);
            BELTNAV_COMPARE_NEAR(b.duration_s(), a.duration_s(), 1e-12);
            core::RawSample ra, rb;
            int n = 0;
            while (a.next(ra)) {
                QVERIFY(b.next(rb));
                QCOMPARE(rb.t_s, ra.t_s);
                for (int i = 0; i < 3; ++i) {
                    QCOMPARE(rb.accel_lsb[i], ra.accel_lsb[i]);
                    QCOMPARE(rb.gyro_lsb[i], ra.gyro_lsb[i]);
                }
                QCOMPARE(rb.temperature_lsb, ra.temperature_lsb);
                ++n;
            }
            QVERIFY(!b.next(rb));
            QVERIFY(n > 1000);
        }

        // A quarter turn about x as a quaternion [w, x, y, z], and as a matrix that is not one.
        Scenario q;
        QString error;
        const QByteArray quarter = R"({"kind": "poses", "poses": [{"rotation": {"quaternion":
            [0.7071067811865476, 0.7071067811865476, 0, 0]}, "duration_s": 1}]})";
        QVERIFY2(fromJson(QJsonDocument::fromJson(quarter).object(), q, &error), qPrintable(error));
        const Mat3 expected = Eigen::AngleAxisd(0.5 * std::numbers::pi, Vec3::UnitX()).matrix();
        QVERIFY((q.poses[0].world_from_body - expected).norm() < 1e-12);
        for (const auto& [json, says] :
             {std::pair{R"({"kind": "poses", "poses": [{"rotation": {"matrix":
                 [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "duration_s": 1}]})",
                        "not a proper rotation"},
              std::pair{R"({"kind": "poses", "poses": [{"rotation": {"quaternion":
                 [0, 0, 0, 0]}, "duration_s": 1}]})",
                        "zero length"},
              std::pair{R"({"kind": "poses", "poses": [{"rotation": {}, "duration_s": 1}]})",
                        "rotation needs matrix, euler_deg, quaternion or up"},
              std::pair{R"({"kind": "rate_table", "rate_table": {"axis": [0, 1]}})",
                        "rate_table axis must be [x, y, z]"}}) {
            error.clear();
            QVERIFY2(!fromJson(QJsonDocument::fromJson(json).object(), q, &error), json);
            QVERIFY2(error.contains(QLatin1String(says)), qPrintable(error));
        }
    }

    void truthJsonRoundTrip() {
        Scenario s = rectangleWalkScenario(6.0, 3.0, 5);
        ScenarioSimulator sim(s);
        const Truth t = sim.truth();
        QVERIFY(!t.steps.empty());
        QVERIFY(t.trajectory.size() > 100);
        QTemporaryDir dir;
        const QString path = dir.filePath("truth.json");
        QString error;
        QVERIFY(saveTruth(t, path, &error));
        Truth back;
        QVERIFY2(loadTruth(path, back, &error), qPrintable(error));
        QCOMPARE(back.seed, t.seed);
        QCOMPARE(back.steps.size(), t.steps.size());
        QCOMPARE(back.steps.back().t_s, t.steps.back().t_s);
        QCOMPARE(back.steps[3].foot, t.steps[3].foot);
        QCOMPARE(back.trajectory.size(), t.trajectory.size());
        QCOMPARE(back.trajectory[57].position_m, t.trajectory[57].position_m);
        QCOMPARE(back.distance_m, t.distance_m);
        QCOMPARE(back.calibration.gyro.A(), t.calibration.gyro.A());
        // Overwriting goes through a temporary beside it; a failed write says why and leaves
        // the directory as it was.
        QVERIFY(saveTruth(t, path, &error));
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files),
                 QStringList{QStringLiteral("truth.json")});
        error.clear();
        QVERIFY(!saveTruth(t, dir.filePath("missing/truth.json"), &error));
        QVERIFY(!error.isEmpty());
        // The trajectory closes on the rectangle's start.
        QVERIFY((t.trajectory.back().position_m - t.trajectory.front().position_m).norm() < 1e-6);
    }
};

QTEST_APPLESS_MAIN(TestScenario)
#include "test_scenario.moc"
