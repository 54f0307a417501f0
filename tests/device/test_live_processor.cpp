// LiveProcessor against the simulator's truth: a 25.2 m × 7 m rectangle through the live chain
// (with K fitted on a separate known-distance walk), bounded rings, the recording replayed
// through the same chain giving the same steps, and the walk session's countdown.
#include <Eigen/Geometry>
#include <QEventLoop>
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <cmath>

#include "beltnav/core/metrics.h"
#include "beltnav/core/step_length.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/recording_import.h"
#include "beltnav/device/replay_transport.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/session_clock.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

/// Feeds a scenario through `p` as the DeviceLink would time it (µs device clock, session time
/// from the first sample), returning the truth.
Truth runDirect(LiveProcessor& p, const Scenario& scenario) {
    ScenarioSimulator sim(scenario);
    core::RawSample raw;
    SessionClock clock;  // the session time line of the link and of every reader
    while (sim.next(raw)) {
        const auto us = static_cast<std::uint64_t>(std::llround(std::max(0.0, raw.t_s) * 1e6));
        raw.t_s = clock.map(us);
        p.processRaw(raw, raw.t_s);
    }
    return sim.truth();
}

/// The mean step length after `switch_t_s` over the mean before it, estimated and true, over
/// the steady steps (not the walk's first and last two); `steps` are matched to the truth's
/// one for one.
std::pair<double, double> lengthRatiosAcross(const std::vector<beltnav::core::PdrStep>& steps,
                                             const Truth& truth, double switch_t_s) {
    auto meanLength = [&](bool after, bool estimated) {
        double sum = 0.0;
        int n = 0;
        for (std::size_t i = 2; i + 2 < steps.size(); ++i) {
            if ((truth.steps[i].t_s > switch_t_s) != after)
                continue;
            sum += estimated ? steps[i].length_m : truth.steps[i].length_m;
            ++n;
        }
        return sum / n;
    };
    return {meanLength(true, true) / meanLength(false, true),
            meanLength(true, false) / meanLength(false, false)};
}

/// Body position of the truth trajectory at `t_s` (linear between its points).
Eigen::Vector2d truthAt(const Truth& truth, double t_s) {
    const auto& tr = truth.trajectory;
    if (t_s <= tr.front().t_s)
        return tr.front().position_m.head<2>();
    for (std::size_t i = 1; i < tr.size(); ++i) {
        if (tr[i].t_s >= t_s) {
            const double u = (t_s - tr[i - 1].t_s) / (tr[i].t_s - tr[i - 1].t_s);
            return ((1.0 - u) * tr[i - 1].position_m + u * tr[i].position_m).head<2>();
        }
    }
    return tr.back().position_m.head<2>();
}

/// RMS of |estimated − true| over the steps kept by `p`, each at its step time.
double independentRms_m(const LiveProcessor& p, const Truth& truth) {
    std::vector<Eigen::Vector2d> est, ref;
    for (auto s = p.steps().beginSeq(); s < p.steps().endSeq(); ++s) {
        const core::PdrStep& step = p.steps().at(s).step;
        est.emplace_back(step.x_m, step.y_m);
        ref.push_back(truthAt(truth, step.event.t_s));
    }
    return core::rmsPairedError_m(est, ref);
}

LiveProcessorSettings alignedTo(const Truth& truth) {
    LiveProcessorSettings s;
    s.pipeline.dead_reckoner.x0_m = truth.trajectory.front().position_m.x();
    s.pipeline.dead_reckoner.y0_m = truth.trajectory.front().position_m.y();
    s.pipeline.heading.initial_heading_rad = truth.trajectory.front().heading_rad;
    return s;
}

/// K from a straight known-distance walk of another seed (the "walk a known distance" fit).
double fittedK(const core::Calibration& calibration) {
    LiveProcessor p;
    p.setCalibration(calibration);
    const Truth t = runDirect(p, straightWalkScenario(30.0, 11));
    core::KnownDistanceWalk walk;
    for (const auto& s : p.pipeline().steps())
        walk.steps.push_back(s.event);
    walk.distance_m = t.distance_m;
    return core::fitK({walk});
}

/// A walk session on a processor fed a straight walk's samples one at a time, as the link
/// delivers them live; when the session began walking (the processor's elapsed_s).
struct StandRig {
    LiveProcessor p;
    WalkSession session{&p};
    ScenarioSimulator sim{straightWalkScenario(10.0, 2)};
    double walking_at_s = -1.0;

    StandRig() {
        QObject::connect(&session, &WalkSession::stateChanged, [this](WalkState s) {
            if (s == WalkState::kWalking)
                walking_at_s = p.diagnostics().elapsed_s;
        });
    }
    /// Feeds the samples before `t_s` (scenario time).
    void feedUntil(double t_s) { advance(t_s, true); }
    /// Drops the samples before `t_s`: a hole in the link.
    void skipUntil(double t_s) { advance(t_s, false); }

  private:
    void advance(double t_s, bool feed) {
        std::vector<LinkSample> batch(1);
        while (pending_ || sim.next(raw_)) {
            pending_ = false;
            if (raw_.t_s >= t_s) {
                pending_ = true;  // the next call's first sample
                return;
            }
            if (feed) {
                batch[0].raw = raw_;
                p.processBatch(batch);
            }
        }
    }
    core::RawSample raw_;
    bool pending_ = false;
};

}  // namespace

class TestLiveProcessor : public QObject {
    Q_OBJECT
  private slots:
    void ringKeepsTheNewestAndCountsAll() {
        RingBuffer<int> r(3);
        QVERIFY(r.empty());
        for (int i = 0; i < 5; ++i)
            r.push(i);
        QCOMPARE(r.size(), std::size_t(3));
        QCOMPARE(r.beginSeq(), std::uint64_t(2));
        QCOMPARE(r.endSeq(), std::uint64_t(5));
        QCOMPARE(r.at(2), 2);
        QCOMPARE(r.at(4), 4);
        QCOMPARE(r.back(), 4);
        r.clear();
        QCOMPARE(r.size(), std::size_t(0));
    }

    // A belt module sits as the belt does, often pitched on a belly or a hip. The auto mounting
    // keeps such a tilt (it turns the nearest axis up, no more), so the heading must hold at it:
    // the rectangle's path and its closure as with the level module.
    void pitchedModuleFollowsTheTruth_data() {
        QTest::addColumn<double>("roll_deg");
        QTest::addColumn<double>("pitch_deg");
        QTest::newRow("level") << 0.0 << 0.0;
        QTest::newRow("pitched 30 deg") << 0.0 << 30.0;
        QTest::newRow("pitched -40 deg, rolled 15 deg") << 15.0 << -40.0;
    }

    void pitchedModuleFollowsTheTruth() {
        QFETCH(double, roll_deg);
        QFETCH(double, pitch_deg);
        Scenario scenario = rectangleWalkScenario(25.2, 7.0, 3);
        scenario.body_from_sensor = (Eigen::AngleAxisd(pitch_deg * core::kDegToRad, Vec3::UnitY()) *
                                     Eigen::AngleAxisd(roll_deg * core::kDegToRad, Vec3::UnitX()))
                                        .toRotationMatrix();
        ScenarioSimulator probe(scenario);
        const core::Calibration cal = toCoreCalibration(probe.unitErrors());
        Truth truth = probe.truth();
        LiveProcessorSettings settings = alignedTo(truth);
        settings.pipeline.step_length.k = fittedK(cal);
        LiveProcessor p(settings);
        p.setCalibration(cal);
        truth = runDirect(p, scenario);
        const LiveProcessorDiagnostics d = p.diagnostics();
        const double rms = independentRms_m(p, truth);
        const double closure = std::hypot(d.x_m - truth.trajectory.back().position_m.x(),
                                          d.y_m - truth.trajectory.back().position_m.y());
        const double turned_deg =
            p.pipeline().diagnostics().heading.integrated_yaw_rad * core::kRadToDeg;
        qInfo("%d of %zu steps, RMS %.3f m, end error %.3f m, turned %.1f deg (path: 270)",
              int(d.steps), truth.steps.size(), rms, closure, turned_deg);
        QCOMPARE(int(d.steps), int(truth.steps.size()));
        // The level module's figures (end 0.27 m, turned 269.2°) with room for the noise; at
        // 30° and −40° the paper's Euler rate ended 1.33 and 1.35 m off, having turned 265.1°
        // and 273.9°. The RMS is mostly the fitted K's 2 % short walk, as for the level one.
        BELTNAV_COMPARE_NEAR(turned_deg, 270.0, 2.0);
        QVERIFY2(closure <= 0.6, qPrintable(QString::number(closure)));
        QVERIFY2(rms <= 0.02 * truth.distance_m, qPrintable(QString::number(rms)));
    }

    void rectangleWalkFollowsTheTruth() {
        const Scenario scenario = rectangleWalkScenario(25.2, 7.0, 3);
        ScenarioSimulator probe(scenario);
        const core::Calibration cal = toCoreCalibration(probe.unitErrors());
        const double k = fittedK(cal);
        QVERIFY(std::isfinite(k));
        Truth truth = probe.truth();

        LiveProcessorSettings settings = alignedTo(truth);
        settings.pipeline.step_length.k = k;
        LiveProcessor p(settings);
        p.setCalibration(cal);
        truth = runDirect(p, scenario);

        const LiveProcessorDiagnostics d = p.diagnostics();
        const double rms = independentRms_m(p, truth);
        // The workstation's own RMS (the walk page's and the report's) agrees with it.
        BELTNAV_COMPARE_NEAR(rmsPositionError_m(p, truth), rms, 1e-12);
        const double closure = std::hypot(d.x_m - truth.trajectory.back().position_m.x(),
                                          d.y_m - truth.trajectory.back().position_m.y());
        qInfo(
            "rectangle: K %.4f, %d of %zu true steps, distance %.2f m (true %.2f), RMS %.3f m "
            "(%.2f %%), end error %.3f m, cadence %.1f /min (true %.1f)",
            k, int(d.steps), truth.steps.size(), d.distance_m, truth.distance_m, rms,
            100.0 * rms / truth.distance_m, closure, d.cadence_spm, 60.0 * truth.step_frequency_hz);
        QVERIFY(d.mounting_known);
        QVERIFY(std::abs(double(d.steps) - double(truth.steps.size())) <= 2.0);
        QVERIFY2(rms <= 0.02 * truth.distance_m, qPrintable(QString::number(rms)));
        BELTNAV_COMPARE_NEAR(d.distance_m, truth.distance_m, 0.03 * truth.distance_m);
        BELTNAV_COMPARE_NEAR(d.cadence_spm, 60.0 * truth.step_frequency_hz,
                             0.05 * 60.0 * truth.step_frequency_hz);
        // The rings hold what the plots need, each sample with its detector internals.
        QCOMPARE(p.steps().size(), p.pipeline().steps().size());
        const LiveSample& last = p.samples().back();
        QVERIFY(std::isfinite(last.filtered_a3d_mps2));
        QVERIFY(last.max_threshold_mps2 > last.zero_level_mps2);
        QVERIFY(last.min_threshold_mps2 < last.zero_level_mps2);
        BELTNAV_COMPARE_NEAR(last.zero_level_mps2, core::kStandardGravity_mps2, 0.3);
        QVERIFY(last.stationary);  // the closing stand
    }

    // The a3D envelope covers the whole walk, where the sample ring keeps only its end: each
    // bin is the lowest and highest filtered a3D of the samples in its 0.5 s, from the first
    // filtered sample on. Checked against a second processor with a ring long enough to keep
    // every sample, then against the short-ring run (the same bins).
    void envelopeCoversTheWholeWalk() {
        const Scenario scenario = straightWalkScenario(30.0, 5);
        LiveProcessorSettings whole;
        whole.history_s = 600.0;
        LiveProcessor all(whole);
        runDirect(all, scenario);
        const auto& ring = all.samples();
        QCOMPARE(ring.size(), static_cast<std::size_t>(all.diagnostics().samples));
        const std::vector<A3dEnvelopeBin> bins = all.envelope();
        std::vector<A3dEnvelopeBin> expected;
        const double t0 = all.diagnostics().first_t_s;
        std::int64_t open = -1;
        for (auto q = ring.beginSeq(); q < ring.endSeq(); ++q) {
            const LiveSample& x = ring.at(q);
            if (!std::isfinite(x.filtered_a3d_mps2))
                continue;
            const auto index = static_cast<std::int64_t>(std::floor((x.t_s - t0) / 0.5));
            if (index != open) {
                expected.push_back({t0 + 0.5 * static_cast<double>(index), x.filtered_a3d_mps2,
                                    x.filtered_a3d_mps2});
                open = index;
            }
            expected.back().min_mps2 = std::min(expected.back().min_mps2, x.filtered_a3d_mps2);
            expected.back().max_mps2 = std::max(expected.back().max_mps2, x.filtered_a3d_mps2);
        }
        QVERIFY(expected.size() > 40);  // the walk, not only the last stretch
        QCOMPARE(bins.size(), expected.size());
        for (std::size_t i = 0; i < bins.size(); ++i) {
            QCOMPARE(bins[i].t_s, expected[i].t_s);
            QCOMPARE(bins[i].min_mps2, expected[i].min_mps2);
            QCOMPARE(bins[i].max_mps2, expected[i].max_mps2);
        }
        LiveProcessorSettings short_ring;
        short_ring.history_s = 2.0;
        LiveProcessor last(short_ring);
        runDirect(last, scenario);
        const std::vector<A3dEnvelopeBin> same = last.envelope();
        QCOMPARE(same.size(), bins.size());
        for (std::size_t i = 0; i < same.size(); ++i)
            QCOMPARE(same[i].max_mps2, bins[i].max_mps2);
        last.reset();
        QVERIFY(last.envelope().empty());
    }

    // "Turned" counts from the walk's own start heading: a straight walk started at 57°
    // (the floor plan's start arrow) has turned about 0°, its heading staying near 57°, also
    // when a new start is set before the walk ends.
    void turnedCountsFromTheStartHeading() {
        LiveProcessor p;
        p.setStart(0.0, 0.0, 1.0);
        p.reset();
        runDirect(p, straightWalkScenario(30.0, 5));
        const LiveProcessorDiagnostics d = p.diagnostics();
        QVERIFY(d.steps > 20);
        BELTNAV_COMPARE_NEAR(d.turned_rad * core::kRadToDeg, 0.0, 3.0);
        BELTNAV_COMPARE_NEAR(d.heading_rad, 1.0, 3.0 / core::kRadToDeg);
        // A start set during the walk is the next walk's: this one keeps the start it began
        // with, and so its Turned (it moved by the new start's 40° with no turn walked).
        p.setStart(0.0, 0.0, 1.7);
        BELTNAV_COMPARE_NEAR(p.diagnostics().turned_rad, d.turned_rad, 1e-12);
        BELTNAV_COMPARE_NEAR(p.diagnostics().heading_rad, d.heading_rad, 1e-12);
        p.reset();
        BELTNAV_COMPARE_NEAR(p.diagnostics().heading_rad, 1.7, 1e-12);
        BELTNAV_COMPARE_NEAR(p.diagnostics().turned_rad, 0.0, 1e-12);
    }

    // A dropped link leaves a hole in the times the processor is fed: the pipeline's count of
    // it reaches the diagnostics the Walk box shows, with its length from the times.
    void gapsReachTheDiagnostics() {
        LiveProcessor p;
        core::RawSample raw;
        raw.accel_lsb[2] = 256;  // 1 g on z at 4 mg/LSB, the module at rest
        const auto feed = [&](double t_s) {
            raw.t_s = t_s;
            p.processRaw(raw, t_s);
        };
        for (int i = 0; i < 300; ++i)
            feed(0.01 * i);
        QCOMPARE(p.diagnostics().time_gaps, std::int64_t{0});
        for (int i = 0; i < 100; ++i)
            feed(5.0 + 0.01 * i);  // 2.99 → 5.00 s: 2.01 s missing
        QCOMPARE(p.diagnostics().time_gaps, std::int64_t{1});
        BELTNAV_COMPARE_NEAR(p.diagnostics().time_gap_s, 5.0 - 2.99, 1e-12);
        QCOMPARE(p.diagnostics().longest_gap_s, p.diagnostics().time_gap_s);  // the only one
        QCOMPARE(p.diagnostics().gap_threshold_s, p.settings().pipeline.attitude.max_dt_s);
        p.reset();
        QCOMPARE(p.diagnostics().time_gaps, std::int64_t{0});
    }

    void ringsStayBounded() {
        LiveProcessorSettings s;
        s.history_s = 2.0;
        s.max_rate_hz = 100.0;
        s.max_steps = 10;
        LiveProcessor p(s);
        runDirect(p, straightWalkScenario(30.0, 5));
        QCOMPARE(p.samples().size(), std::size_t(200));
        QCOMPARE(p.steps().size(), std::size_t(10));
        QVERIFY(p.diagnostics().samples > 3000);
        // The newest step kept is the pipeline's last.
        QCOMPARE(p.steps().back().step.event.t_s, p.pipeline().steps().back().event.t_s);
    }

    void replayGivesTheSameSteps() {
        QTemporaryDir dir;
        const QString path = dir.filePath("rect.bnrec");
        const Scenario scenario = rectangleWalkScenario(25.2, 7.0, 3);
        Truth truth;
        QString error;
        QVERIFY2(recordScenario(scenario, path, &truth, &error), qPrintable(error));

        LiveProcessor direct(alignedTo(truth));
        direct.setCalibration(toCoreCalibration(truth.calibration));
        runDirect(direct, scenario);

        LiveProcessor p(alignedTo(truth));
        p.setCalibration(toCoreCalibration(truth.calibration));
        QSignalSpy finished(&p, &LiveProcessor::replayFinished);
        QSignalSpy progress(&p, &LiveProcessor::replayProgress);
        QVERIFY2(p.startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(p.replaying());
        QVERIFY(finished.wait(20000));
        QVERIFY(progress.count() >= 2);
        QCOMPARE(progress.last().at(0).toDouble(), progress.last().at(1).toDouble());

        const auto& a = direct.pipeline().steps();
        const auto& b = p.pipeline().steps();
        qInfo("replay: %zu steps (direct %zu), %llu samples", b.size(), a.size(),
              static_cast<unsigned long long>(p.diagnostics().samples));
        QCOMPARE(b.size(), a.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            QCOMPARE(b[i].event.t_s, a[i].event.t_s);
            QCOMPARE(b[i].x_m, a[i].x_m);
            QCOMPARE(b[i].y_m, a[i].y_m);
        }
        QVERIFY(!p.startReplay(dir.filePath("missing.bnrec"), 0.0, &error));
        QVERIFY(!error.isEmpty());
    }

    // An imported CSV carries its own (identity) calibration in the header. It applies to
    // the replay only: a calibration set meanwhile waits, and stopping the replay goes back
    // to the live calibration with a fresh pipeline.
    void replayKeepsItsCalibrationToItself() {
        QTemporaryDir dir;
        const QString csv = dir.filePath("walk.csv");
        const QString recording = dir.filePath("walk.bnrec");
        QVERIFY(test::writeLongImuCsv(csv, 500));
        QString error;
        QVERIFY2(importCsvAsRecording(csv, recording, {}, nullptr, &error), qPrintable(error));

        core::RawSample raw;
        raw.accel_lsb[0] = 240;
        raw.gyro_lsb[2] = 1000;
        raw.temperature_lsb = -13200;
        auto applied = [&](const core::Calibration& c) {
            const core::ImuSample u = c.apply(raw);
            return std::pair(u.accel_mps2, u.gyro_radps);
        };
        const Scenario scenario = rectangleWalkScenario(10.0, 4.0, 1);
        const core::Calibration live =
            toCoreCalibration(ScenarioSimulator(scenario).truth().calibration);
        core::Calibration newer = live;
        newer.scales.gyro_lsb_per_dps *= 1.01;
        QVERIFY(applied(newer) != applied(live));

        LiveProcessor p;
        p.setCalibration(live);
        QSignalSpy finished(&p, &LiveProcessor::replayFinished);
        QVERIFY2(p.startReplay(recording, 0.0, &error), qPrintable(error));
        const auto during = applied(p.calibration());
        QVERIFY(during != applied(live));                 // the header's, not the live one:
        QVERIFY(during == applied(core::Calibration{}));  // the import's identity
        QVERIFY(finished.wait(20000));
        QVERIFY(p.diagnostics().samples > 0);
        p.setCalibration(newer);  // e.g. a calibration file imported while looking at it
        QVERIFY(applied(p.calibration()) == during);
        p.stopReplay();
        QVERIFY(applied(p.calibration()) == applied(newer));
        QCOMPARE(p.diagnostics().samples, std::uint64_t{0});
        QVERIFY(p.pipeline().steps().empty());
    }

    // Which calibration is in effect, and where it came from, is what reports and recordings
    // name: the live one (with its provenance) when a recording stores none, the fallback
    // when one is given, the header's over both; a file set during a replay waits as the
    // live one, and the end of the replay brings it in.
    void calibrationSourceFollowsTheReplay() {
        QTemporaryDir dir;
        const QString bare = dir.filePath("bare.bnrec");
        const Scenario scenario = rectangleWalkScenario(10.0, 4.0, 1);
        Truth truth;
        QString error;
        QVERIFY2(recordScenario(scenario, bare, &truth, &error), qPrintable(error));
        const QString csv = dir.filePath("walk.csv");
        const QString imported = dir.filePath("walk.bnrec");
        QVERIFY(test::writeLongImuCsv(csv, 500));
        QVERIFY2(importCsvAsRecording(csv, imported, {}, nullptr, &error), qPrintable(error));

        using Source = LiveProcessor::CalibrationSource;
        CalibrationFile live;
        live.calibration = toCoreCalibration(truth.calibration);
        live.device_serial = 0x5EB17001;
        live.operator_name = QStringLiteral("live operator");
        CalibrationFile fallback = live;
        fallback.calibration.accel_bias_mps2 += core::Vec3(0.05, 0.0, 0.0);
        fallback.operator_name = QStringLiteral("example unit");

        LiveProcessor p;
        p.setCalibrationFile(live);
        QCOMPARE(p.calibrationSource(), Source::kLive);
        QVERIFY2(p.startReplay(bare, 0.0, &error), qPrintable(error));
        QCOMPARE(p.calibrationSource(), Source::kLive);  // the recording stores none
        QCOMPARE(p.calibrationFile().operator_name, live.operator_name);
        QVERIFY(p.calibration() == live.calibration);
        p.stopReplay();

        QVERIFY2(p.startReplay(bare, 0.0, &error, fallback), qPrintable(error));
        QCOMPARE(p.calibrationSource(), Source::kFallback);
        QCOMPARE(p.calibrationFile().operator_name, fallback.operator_name);
        QVERIFY(p.calibration() == fallback.calibration);
        QCOMPARE(p.liveCalibrationFile().operator_name, live.operator_name);
        p.stopReplay();
        QCOMPARE(p.calibrationSource(), Source::kLive);
        QVERIFY(p.calibration() == live.calibration);

        // The header's wins over a fallback; its provenance is the import's, not ours.
        QVERIFY2(p.startReplay(imported, 0.0, &error, fallback), qPrintable(error));
        QCOMPARE(p.calibrationSource(), Source::kRecording);
        QVERIFY(p.calibration() == core::Calibration{});
        QVERIFY(p.calibrationFile().operator_name != fallback.operator_name);
        CalibrationFile newer = live;
        newer.operator_name = QStringLiteral("recalibrated");
        p.setCalibrationFile(newer);
        QCOMPARE(p.calibrationSource(), Source::kRecording);
        QCOMPARE(p.liveCalibrationFile().operator_name, newer.operator_name);
        p.stopReplay();
        QCOMPARE(p.calibrationSource(), Source::kLive);
        QCOMPARE(p.calibrationFile().operator_name, newer.operator_name);
        QCOMPARE(p.liveCalibrationFile().operator_name, newer.operator_name);
    }

    // Opening a bad file during a replay leaves the running replay as it was (it used to end
    // it before the file was read). The walk page then shows a message box, whose nested
    // event loop holds back deferred deletes; the replay plays on through it to its end, with
    // its progress and one finish, and its samples all arrive. (When the bad file ended it, the
    // old transport played on there and its end dereferenced the replay it no longer had.)
    void aFailedReplayKeepsTheOneBefore() {
        QTemporaryDir dir;
        const QString csv = dir.filePath("walk.csv");
        const QString good = dir.filePath("walk.bnrec");
        const QString bad = dir.filePath("bad.bnrec");
        QVERIFY(test::writeLongImuCsv(csv, 100));  // 1 s at 100 Hz
        QString error;
        QVERIFY2(importCsvAsRecording(csv, good, {}, nullptr, &error), qPrintable(error));
        {
            QFile f(bad);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("not a recording\n");
        }
        LiveProcessor p;
        int progress_after = 0;
        int finished_after = 0;
        bool ended = false;
        connect(&p, &LiveProcessor::replayProgress, this, [&] { progress_after += ended; });
        connect(&p, &LiveProcessor::replayFinished, this, [&] { finished_after += ended; });
        bool started = false;
        bool refused = false;
        std::uint64_t samples_then = 0;
        QEventLoop outer;
        QTimer::singleShot(0, this, [&] {
            started = p.startReplay(good, 1.0, &error);  // real time: still playing below
            QTimer::singleShot(200, this, [&] {
                ended = true;
                QString why;
                refused = !p.startReplay(bad, 1.0, &why) && !why.isEmpty();
                samples_then = p.diagnostics().samples;
                QEventLoop box;  // what QMessageBox::warning runs
                QTimer::singleShot(1500, &box, &QEventLoop::quit);
                box.exec();
                outer.quit();
            });
        });
        outer.exec();
        QVERIFY2(started, qPrintable(error));
        QVERIFY(refused);
        QVERIFY(p.replaying());
        QVERIFY(progress_after > 0);
        QCOMPARE(finished_after, 1);
        QVERIFY(p.diagnostics().samples > samples_then);
        QCOMPARE(p.diagnostics().samples, std::uint64_t{100});  // the whole second of it
        p.stopReplay();
        QVERIFY(!p.replaying());
    }

    // A 200 Hz recording whose module reset halfway (clock and sequence back to 0): the
    // replay splices it one 5 ms period on, so the time line runs on evenly, as beltnav-cli's
    // does (it was spliced at 100 Hz's 10 ms).
    void replaySplicesAtTheRecordingsRate() {
        QTemporaryDir dir;
        const QString path = dir.filePath("reset200.bnrec");
        RecordingWriter writer({.sync_to_disk = false});
        RecordingHeader header;
        header.sample_rate_hz = 200.0;
        QString error;
        QVERIFY2(writer.open(path, header, &error), qPrintable(error));
        constexpr std::uint32_t kHalf = 300;
        for (std::uint32_t i = 0; i < 2 * kHalf; ++i) {
            SampleFrame f;
            const std::uint32_t k = i < kHalf ? i : i - kHalf;  // the reset
            f.sequence = k;
            f.device_time_us = (i < kHalf ? 4'000'000ull : 0ull) + 5'000ull * k;
            f.accel_lsb[2] = 256;
            QVERIFY(writer.appendMessage(f));
        }
        writer.close();

        LiveProcessor p;
        QSignalSpy finished(&p, &LiveProcessor::replayFinished);
        QVERIFY2(p.startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(finished.wait(20000));
        const auto& samples = p.samples();
        QCOMPARE(samples.size(), std::size_t{2 * kHalf});
        for (std::uint64_t i = samples.beginSeq() + 1; i < samples.endSeq(); ++i)
            BELTNAV_COMPARE_NEAR(samples.at(i).t_s - samples.at(i - 1).t_s, 0.005, 1e-9);
        QVERIFY(p.replayLink());
        QCOMPARE(p.replayLink()->health().clock_splices, std::uint64_t{1});
        // The step detector counts its 0.1 s moving average at the recording's rate.
        QCOMPARE(p.sampleRate_hz(), 200.0);
        QCOMPARE(p.diagnostics().sample_rate_hz, 200.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 20);
        p.stopReplay();  // back to no link: the default rate
        QCOMPARE(p.diagnostics().sample_rate_hz, 100.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 10);
    }

    // A recording whose header gives no rate (begun before the module's DeviceInfo came) and
    // that holds no DeviceInfo: the replay counts at the rate of its device times, as
    // beltnav-cli track does (device::measuredSampleRate_hz), not at the default 100 Hz.
    void aReplayWithoutARateMeasuresIt() {
        QTemporaryDir dir;
        const QString path = dir.filePath("unknown-rate.bnrec");
        RecordingWriter writer({.sync_to_disk = false});
        RecordingHeader header;  // sample_rate_hz 0: unknown
        QString error;
        QVERIFY2(writer.open(path, header, &error), qPrintable(error));
        for (std::uint32_t k = 0; k < 400; ++k) {
            SampleFrame f;
            f.sequence = k;
            f.device_time_us = 1'000'000ull + 5'000ull * k;  // 200 Hz
            f.accel_lsb[2] = 256;
            QVERIFY(writer.appendMessage(f));
        }
        writer.close();
        QCOMPARE(measuredSampleRate_hz(path), 200.0);

        LiveProcessor p;
        QSignalSpy finished(&p, &LiveProcessor::replayFinished);
        QVERIFY2(p.startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(p.replayTransport());
        QCOMPARE(p.replayTransport()->sampleRate_hz(), 200.0);
        QCOMPARE(p.sampleRate_hz(), 200.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 20);
        QVERIFY(finished.wait(20000));
    }

    // The live pipeline follows the module's rate (its DeviceInfo is the oracle): set to
    // 200 Hz before the walk, the pipeline takes a 20-sample average without a restart; once
    // the walk has steps, a DeviceInfo with another rate keeps them, and the pipeline counts at
    // that rate from then on, as the next walk does.
    void thePipelineFollowsTheModulesRate() {
        VirtualTransport t;
        DeviceLink link;
        link.setTransport(&t);
        LiveProcessor p;
        p.attach(&link);
        QSignalSpy resets(&p, &LiveProcessor::resetDone);
        t.open();
        link.getInfo();
        QTRY_VERIFY_WITH_TIMEOUT(link.deviceInfo().has_value(), 5000);
        QCOMPARE(link.deviceInfo()->sample_rate_hz, std::uint16_t{100});
        QCOMPARE(p.diagnostics().moving_average_samples, 10);
        QCOMPARE(resets.count(), 0);  // the rate it already had

        link.setRate(200);
        QTRY_COMPARE_WITH_TIMEOUT(link.deviceInfo()->sample_rate_hz, std::uint16_t{200}, 5000);
        QCOMPARE(resets.count(), 0);  // the pipeline takes the rate, nothing is thrown away
        QCOMPARE(p.diagnostics().sample_rate_hz, 200.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 20);

        // A walk with steps (fed directly), then the module is set to 50 Hz.
        ScenarioSimulator sim(straightWalkScenario(10.0, 2));
        core::RawSample raw;
        while (sim.next(raw))
            p.processRaw(raw, raw.t_s);
        const std::size_t steps = p.pipeline().steps().size();
        QVERIFY(steps > 5);
        link.setRate(50);
        QTRY_COMPARE_WITH_TIMEOUT(link.deviceInfo()->sample_rate_hz, std::uint16_t{50}, 5000);
        QCOMPARE(resets.count(), 0);
        QCOMPARE(p.pipeline().steps().size(), steps);
        QCOMPARE(p.diagnostics().sample_rate_hz, 50.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 5);
        p.reset();  // the next walk
        QCOMPARE(p.diagnostics().sample_rate_hz, 50.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 5);
    }

    // A module found at another rate in the middle of a walk (a reconnect to a module set to
    // 50 Hz by another tool): the walk goes on and its steps keep their length. Oracle: the
    // simulator's true steps. With the old window (20 samples: 0.4 s at 50 Hz) the heel-strike
    // swings are smoothed away.
    void aRateChangeInTheMiddleOfAWalkKeepsIt() {
        VirtualTransport t;
        DeviceLink link;
        link.setTransport(&t);
        LiveProcessor p;
        p.attach(&link);
        t.open();
        link.setRate(200);
        QTRY_VERIFY_WITH_TIMEOUT(link.deviceInfo().has_value(), 5000);
        QTRY_COMPARE_WITH_TIMEOUT(link.deviceInfo()->sample_rate_hz, std::uint16_t{200}, 5000);
        p.reset();
        QCOMPARE(p.diagnostics().moving_average_samples, 20);
        QSignalSpy resets(&p, &LiveProcessor::resetDone);

        Scenario scenario = straightWalkScenario(20.0, 3);
        scenario.rate_hz = 200.0;
        ScenarioSimulator sim(scenario);
        const Truth truth = sim.truth();
        QVERIFY(truth.steps.size() > 20);
        const double switch_t_s = truth.steps[truth.steps.size() / 2].t_s - 0.25;
        core::RawSample raw;
        while (sim.next(raw) && raw.t_s < switch_t_s)
            p.processRaw(raw, raw.t_s);
        const std::size_t samples_before = p.samples().size();
        const std::size_t steps_before = p.pipeline().steps().size();
        QVERIFY(steps_before > 8);

        link.setRate(50);
        QTRY_COMPARE_WITH_TIMEOUT(link.deviceInfo()->sample_rate_hz, std::uint16_t{50}, 5000);
        QCOMPARE(resets.count(), 0);
        QCOMPARE(p.samples().size(), samples_before);
        QCOMPARE(p.pipeline().steps().size(), steps_before);
        QCOMPARE(p.diagnostics().sample_rate_hz, 50.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 5);

        for (int i = 1; sim.next(raw); ++i)  // the rest at 50 Hz: every fourth sample
            if (i % 4 == 0)
                p.processRaw(raw, raw.t_s);
        const auto& steps = p.pipeline().steps();
        QCOMPARE(steps.size(), truth.steps.size());

        // Steady steps before and after the switch: the estimated lengths keep the true ratio.
        const auto [estimated_ratio, true_ratio] = lengthRatiosAcross(steps, truth, switch_t_s);
        qInfo("step length after / before the switch: estimated %.4f, true %.4f", estimated_ratio,
              true_ratio);
        BELTNAV_COMPARE_NEAR(estimated_ratio, true_ratio, 0.01);
    }

    // The walk of aRateChangeInTheMiddleOfAWalkKeepsIt, recorded: 200 Hz, then the module's
    // DeviceInfo at 50 Hz (a reconnect to a module another tool set), then 50 Hz. The replay
    // follows the DeviceInfo in the file as the live pipeline follows the link's: the truth's
    // steps, their lengths in the true ratio across the switch, the detector at 50 Hz at the
    // end. It kept the header's 200 Hz, and lost a step after the switch.
    void aReplayFollowsTheRecordedRate() {
        QTemporaryDir dir;
        const QString path = dir.filePath("switch.bnrec");
        Scenario scenario = straightWalkScenario(20.0, 3);
        scenario.rate_hz = 200.0;
        ScenarioSimulator sim(scenario);
        const Truth truth = sim.truth();
        const double switch_t_s = truth.steps[truth.steps.size() / 2].t_s - 0.25;
        RecordingWriter writer({.sync_to_disk = false});
        RecordingHeader header;
        header.sample_rate_hz = 200.0;
        QString error;
        QVERIFY2(writer.open(path, header, &error), qPrintable(error));
        core::RawSample raw;
        std::uint32_t sequence = 0;
        bool switched = false;
        for (int i = 0; sim.next(raw); ++i) {
            if (raw.t_s >= switch_t_s && !switched) {
                DeviceInfo info;
                info.sample_rate_hz = 50;
                QVERIFY(writer.appendMessage(info));
                switched = true;
            }
            if (switched && i % 4 != 0)
                continue;
            SampleFrame f;
            f.sequence = sequence++;
            f.device_time_us =
                static_cast<std::uint64_t>(std::llround(std::max(0.0, raw.t_s) * 1e6));
            for (int a = 0; a < 3; ++a) {
                f.accel_lsb[a] = raw.accel_lsb[a];
                f.gyro_lsb[a] = raw.gyro_lsb[a];
            }
            f.temperature_lsb = raw.temperature_lsb;
            QVERIFY(writer.appendMessage(f));
        }
        writer.close();
        QVERIFY(switched);

        LiveProcessor p;
        p.setCalibration(toCoreCalibration(truth.calibration));
        QSignalSpy finished(&p, &LiveProcessor::replayFinished);
        QVERIFY2(p.startReplay(path, 0.0, &error), qPrintable(error));
        QVERIFY(finished.wait(20000));
        QCOMPARE(p.diagnostics().sample_rate_hz, 50.0);
        QCOMPARE(p.diagnostics().moving_average_samples, 5);
        const auto& steps = p.pipeline().steps();
        QCOMPARE(steps.size(), truth.steps.size());
        const auto [estimated_ratio, true_ratio] = lengthRatiosAcross(steps, truth, switch_t_s);
        qInfo("replay, step length after / before the switch: estimated %.4f, true %.4f",
              estimated_ratio, true_ratio);
        BELTNAV_COMPARE_NEAR(estimated_ratio, true_ratio, 0.01);
    }

    // Stop ends the walk, and the walker may go on walking (back to the desk): nothing of it
    // joins the walk. The step under way at Stop still does, finished by the next rise or by
    // the end-of-walk timeout, so the walk holds exactly the true heel strikes before Stop,
    // whether the walker stopped with it or walks on. Start begins a new walk that takes
    // samples again.
    void aStoppedWalkKeepsItsLastStepAndNoMore_data() {
        QTest::addColumn<int>("stop_after_step");  // counted from the end when negative
        QTest::addColumn<double>("stop_delay_s");  // after that step's true heel strike
        QTest::newRow("mid-walk, the walker walks on") << 12 << 0.15;
        QTest::newRow("just after the last step") << -1 << 0.3;
    }
    void aStoppedWalkKeepsItsLastStepAndNoMore() {
        QFETCH(int, stop_after_step);
        QFETCH(double, stop_delay_s);
        LiveProcessor p;
        WalkSession session(&p);
        session.start();
        const Scenario scenario = straightWalkScenario(20.0, 5);
        ScenarioSimulator sim(scenario);
        const Truth truth = sim.truth();
        const auto n_true = static_cast<int>(truth.steps.size());
        QVERIFY(n_true > 20);
        const int last = stop_after_step >= 0 ? stop_after_step : n_true + stop_after_step;
        const double stop_t_s = truth.steps[static_cast<std::size_t>(last)].t_s + stop_delay_s;
        QVERIFY(last + 1 == n_true || truth.steps[static_cast<std::size_t>(last) + 1].t_s >
                                          stop_t_s + 0.2);  // the next heel strike is after it
        std::vector<LinkSample> batch(1);
        core::RawSample raw;
        std::uint64_t after_stop = 0;
        std::uint64_t fed = 0;
        while (sim.next(raw)) {
            if (raw.t_s > stop_t_s && session.running()) {
                session.stop();
                QCOMPARE(session.state(), WalkState::kStopped);
            }
            after_stop += session.running() ? 0 : 1;
            ++fed;
            batch[0].raw = raw;
            p.processBatch(batch);
        }
        QVERIFY(p.held());
        const auto& steps = p.pipeline().steps();
        qInfo("stopped %.2f s after true step %d of %d: %zu steps, %llu samples held", stop_delay_s,
              last + 1, n_true, steps.size(),
              static_cast<unsigned long long>(p.diagnostics().held_samples));
        QCOMPARE(static_cast<int>(steps.size()), last + 1);
        for (std::size_t i = 0; i < steps.size(); ++i)
            BELTNAV_COMPARE_NEAR(steps[i].event.t_s, truth.steps[i].t_s, 0.1);
        // The samples taken after Stop finished that step: at most a step period and the
        // end-of-walk timeout of them, the rest held.
        const core::StepDetectorSettings& sd = p.pipeline().stepDetector().settings();
        QVERIFY(p.diagnostics().last_t_s - stop_t_s <=
                sd.max_step_period_s + sd.end_of_walk_timeout_s + 0.02);
        QCOMPARE(p.diagnostics().held_samples + p.diagnostics().samples, fed);
        QVERIFY(p.diagnostics().held_samples > 0 && p.diagnostics().held_samples < after_stop);
        QCOMPARE(p.samples().back().t_s, p.diagnostics().last_t_s);

        session.start();  // a new walk takes samples again
        QVERIFY(!p.held());
        ScenarioSimulator again(straightWalkScenario(10.0, 6));
        while (again.next(raw)) {
            batch[0].raw = raw;
            p.processBatch(batch);
        }
        QCOMPARE(p.pipeline().steps().size(), again.truth().steps.size());
    }

    void sessionCountsDownTheStand() {
        StandRig rig;
        QCOMPARE(rig.session.state(), WalkState::kIdle);
        rig.session.start();
        QCOMPARE(rig.session.state(), WalkState::kCountdown);
        rig.feedUntil(4.0);
        QCOMPARE(rig.session.state(), WalkState::kCountdown);
        BELTNAV_COMPARE_NEAR(rig.session.countdown_s(), 1.0, 0.05);
        rig.feedUntil(6.0);
        QCOMPARE(rig.session.state(), WalkState::kWalking);
        BELTNAV_COMPARE_NEAR(rig.walking_at_s, 5.0, 0.02);
        rig.session.stop();
        QCOMPARE(rig.session.state(), WalkState::kStopped);
    }

    // A hole in the samples during the stand (a dropped link) is no standing: the filters
    // restart across it, so the 5 s are counted again from the samples' return.
    void aHoleInTheStandStartsItAgain() {
        StandRig rig;
        rig.session.start();
        QSignalSpy restarted(&rig.session, &WalkSession::standRestarted);
        rig.feedUntil(1.0);
        rig.skipUntil(4.0);  // 3 s with no samples
        rig.feedUntil(12.0);
        QCOMPARE(restarted.count(), 1);
        BELTNAV_COMPARE_NEAR(restarted.at(0).at(0).toDouble(), 3.0, 0.02);
        QCOMPARE(rig.p.diagnostics().time_gaps, std::int64_t{1});
        // Walking 5 s after the samples came back at 4 s, not 5 s after the start.
        BELTNAV_COMPARE_NEAR(rig.walking_at_s, 9.0, 0.02);
    }

    // When the countdown ends, the session judges what the stand gave the heading, against
    // the motion behind the samples: a still stand measures the bias (none left with the
    // unit's true calibration applied), a walker who moves off at once leaves none measured,
    // and a steady turn from power-on (a swivel chair) is taken as a bias too large to believe.
    void theStandIsJudged() {
        const auto feed = [](LiveProcessor& p, const Scenario& scenario) {
            ScenarioSimulator sim(scenario);
            std::vector<LinkSample> batch(1);
            while (sim.next(batch[0].raw))
                p.processBatch(batch);  // as the link delivers: `processed` each time
        };
        {
            LiveProcessor p;
            const Scenario scenario = straightWalkScenario(10.0, 2);
            p.setCalibration(toCoreCalibration(ScenarioSimulator(scenario).truth().calibration));
            WalkSession session(&p);
            session.start();
            QVERIFY(!session.standCheck().judged);
            feed(p, scenario);
            const StandCheck& c = session.standCheck();
            QVERIFY(c.judged && c.bias_measured && !c.bias_large);
            QVERIFY2(c.bias_dps < 0.2, qPrintable(QString::number(c.bias_dps)));
        }
        {
            LiveProcessor p;
            Scenario scenario = straightWalkScenario(10.0, 2);
            scenario.stand_start_s = 0.3;  // off before the ZARU's 1 s
            WalkSession session(&p);
            session.start();
            feed(p, scenario);
            QCOMPARE(session.state(), WalkState::kWalking);
            const StandCheck& c = session.standCheck();
            QVERIFY(c.judged && !c.bias_measured && !c.bias_large);
        }
        {
            // A level module turning at 247 LSB = 17.2 °/s about its up axis from the first
            // sample, ITG3200 scale, no calibration: the datasheet scales.
            LiveProcessor p;
            WalkSession session(&p);
            session.start();
            std::vector<LinkSample> batch(1);
            for (int i = 0; i < 700; ++i) {
                core::RawSample& raw = batch[0].raw;
                raw.t_s = i * 0.01;
                raw.accel_lsb[2] = 256;  // 1 g at 3.9 mg/LSB
                raw.gyro_lsb[2] = 247;
                p.processBatch(batch);
            }
            QCOMPARE(session.state(), WalkState::kWalking);
            const StandCheck& c = session.standCheck();
            QVERIFY(c.judged && c.bias_measured && c.bias_large);
            BELTNAV_COMPARE_NEAR(c.bias_dps, 247.0 / 14.375, 1e-6);
            session.start();  // a new walk is judged anew
            QVERIFY(!session.standCheck().judged && !session.standCheck().bias_large);
        }
    }
};

QTEST_GUILESS_MAIN(TestLiveProcessor)
#include "test_live_processor.moc"
