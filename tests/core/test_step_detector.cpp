// Step detector against simulated walkers with known steps, hand-made peak sequences and the
// paper's configuration.
#include <QtTest>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "beltnav/core/moving_average.h"
#include "beltnav/core/step_detector.h"
#include "test_support.h"

using namespace beltnav;
using core::kPi;

namespace {

constexpr double kRateHz = 100.0;
constexpr double kLsb_mps2 = 0.004 * core::kStandardGravity_mps2;  // ADXL345 full resolution

// A simulated belt walker: a3D = gravity level + one oscillation per step (starting with the
// rise of heel strike) with an optional third harmonic (two humps per half cycle), 1-LSB
// Gaussian noise and 1-LSB quantisation. Each oscillation is one step (its heel strike is the
// 1 g crossing that starts it), so a bout of n oscillations holds n steps, timed at the
// oscillation starts 1 … n; the last one is confirmed by the stand after it.
struct Walker {
    double gravity_mps2 = 9.6;  // an uncalibrated sensor, as the mobgap one
    double stand_before_s = 3.0;
    double stand_after_s = 3.0;
    double frequency_hz = 1.8;
    int oscillations = 20;
    double amplitude_mps2 = 2.0;
    double third_harmonic = 0.0;   // relative amplitude of sin(3x): 0.4 gives two humps
    double alternate_scale = 1.0;  // every second step's amplitude factor (off-centre mount)
    double noise_lsb = 1.0;
    unsigned seed = 1;
    double rate_hz = kRateHz;

    double duration_s() const {
        return stand_before_s + oscillations / frequency_hz + stand_after_s;
    }
    // True step times (crossings that begin oscillations 1 … n).
    std::vector<double> stepTimes() const {
        std::vector<double> t;
        for (int k = 0; k < oscillations; ++k)
            t.push_back(stand_before_s + k / frequency_hz);
        return t;
    }
    std::vector<std::pair<double, double>> samples() const {
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, noise_lsb * kLsb_mps2);
        std::vector<std::pair<double, double>> out;
        const auto n = static_cast<int>(duration_s() * rate_hz);
        for (int i = 0; i < n; ++i) {
            const double t = i / rate_hz;
            const double phase = (t - stand_before_s) * frequency_hz;  // in steps
            double a = gravity_mps2;
            if (phase >= 0.0 && phase < oscillations) {
                const double x = 2.0 * kPi * phase;
                const int step = static_cast<int>(std::floor(phase));
                const double amp = amplitude_mps2 * (step % 2 == 1 ? alternate_scale : 1.0);
                a += amp * (std::sin(x) + third_harmonic * std::sin(3.0 * x)) /
                     (1.0 + third_harmonic);
            }
            a += noise(rng);
            a = std::round(a / kLsb_mps2) * kLsb_mps2;
            out.emplace_back(t, a);
        }
        return out;
    }
};

struct Run {
    std::vector<core::StepEvent> steps;
    core::StepDetectorDiagnostics diag;
};

Run run(const std::vector<std::pair<double, double>>& samples,
        const core::StepDetectorSettings& s = {}) {
    core::StepDetector det(s);
    Run r;
    for (const auto& [t, a] : samples)
        if (auto ev = det.updateMagnitude(t, a))
            r.steps.push_back(*ev);
    r.diag = det.diagnostics();
    return r;
}

// Every true step has exactly one detection within ±tol_s and there are no others; a step
// that another one follows within the bout ends where that one starts.
void verifySteps(const Run& r, const std::vector<double>& truth, double delay_s, double tol_s) {
    QCOMPARE(static_cast<int>(r.steps.size()), static_cast<int>(truth.size()));
    for (std::size_t i = 0; i < truth.size(); ++i) {
        const core::StepEvent& e = r.steps[i];
        // A crossing of a running oscillation is late by the filter delay; the onset out of
        // a flat stand is not delayed (the average moves at its first rising sample).
        if (i == 0 || r.steps[i - 1].flushed)
            BELTNAV_COMPARE_NEAR(e.t_s, truth[i] + 0.5 * delay_s, 0.5 * delay_s + tol_s);
        else
            BELTNAV_COMPARE_NEAR(e.t_s, truth[i] + delay_s, tol_s);
        QCOMPARE(e.index, static_cast<std::int64_t>(i));
        QVERIFY(e.t_s < e.t_max_s);
        QVERIFY(e.t_max_s < e.t_min_s);
        QVERIFY(e.t_min_s < e.t_end_s);
        QVERIFY(e.a_max_mps2 > e.a_min_mps2);
        if (!e.flushed)
            QCOMPARE(e.t_end_s, r.steps[i + 1].t_s);
    }
}

// The moving average of n samples delays a signal by (n − 1) / 2 samples.
double filterDelay_s(const core::StepDetectorSettings& s) {
    return (s.movingAverageSamples() - 1) / 2.0 / s.sample_rate_hz;
}

// Gain of an n-sample moving average at rate fs on a sinusoid of frequency f (the Dirichlet
// kernel): |sin(π f n / fs) / (n sin(π f / fs))|.
double boxGain(int n, double fs_hz, double f_hz) {
    const double x = kPi * f_hz / fs_hz;
    return std::abs(std::sin(n * x) / (n * std::sin(x)));
}

}  // namespace

class TestStepDetector : public QObject {
    Q_OBJECT
  private slots:
    void movingAverageMatchesDirectMean();
    void countsSimulatedWalks_data();
    void countsSimulatedWalks();
    void movingAverageIsATime_data();
    void movingAverageIsATime();
    void movingAverageLengthInSamples();
    void lastStepWaitsForTheTimeout();
    void alternatingAmplitudeCountedExactly();
    void noiseWithoutWalkingGivesNoSteps();
    void standingPeriodGivesNoSteps();
    void zeroLevelTracksGravity();
    void zeroLevelHoldsAcrossAGap_data();
    void zeroLevelHoldsAcrossAGap();
    void peakMergeKeepsLargerMax();
    void deepDipSplitsCloseHumps();
    void dominantHumpTimesTheStep();
    void settlingAfterTheLastStepIsNoStep();
    void lastStepSurvivesAStandAtTheThreshold();
    void stepPeriodLimits();
    void paperConfigurationCountsCalibratedWalk();
    void replayIsBitIdenticalAndResetRestarts();
    void movingAverageResizeKeepsTheNewest();
};

void TestStepDetector::movingAverageMatchesDirectMean() {
    core::MovingAverage ma(4);
    std::vector<double> xs;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (int i = 0; i < 1000; ++i) {
        const double x = u(rng);
        xs.push_back(x);
        const double got = ma.update(x);
        const std::size_t n = std::min<std::size_t>(4, xs.size());
        double sum = 0.0;
        for (std::size_t k = xs.size() - n; k < xs.size(); ++k)
            sum += xs[k];
        BELTNAV_COMPARE_NEAR(got, sum / static_cast<double>(n), 1e-9);
    }
    QCOMPARE(ma.count(), 4);
    ma.reset();
    QCOMPARE(ma.count(), 0);
    QCOMPARE(ma.update(2.0), 2.0);
}

// A module that changes rate mid-walk changes the window: the mean goes on over the newest
// inputs that fit. Oracle: the direct mean of the last c inputs, where c grows by one a sample
// up to the window and a resize cuts it to the new window.
void TestStepDetector::movingAverageResizeKeepsTheNewest() {
    core::MovingAverage ma(10);
    for (int i = 1; i <= 10; ++i)
        ma.update(i);
    ma.resize(4);
    QCOMPARE(ma.windowSamples(), 4);
    QCOMPARE(ma.value(), 8.5);  // 7, 8, 9, 10
    QCOMPARE(ma.update(11.0), 9.5);
    ma.resize(6);
    QCOMPARE(ma.value(), 9.5);  // still 8-11: nothing older is invented
    QCOMPARE(ma.update(12.0), 10.0);
    QCOMPARE(ma.update(13.0), 10.5);
    QCOMPARE(ma.update(14.0), 11.5);  // 9-14

    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    std::uniform_int_distribution<int> size(0, 13);  // 0 counts as 1
    std::vector<double> xs;
    std::size_t c = 0;
    std::size_t window = 5;
    core::MovingAverage random(static_cast<int>(window));
    for (int i = 0; i < 2000; ++i) {
        if (i % 7 == 3) {
            const int n = size(rng);
            window = static_cast<std::size_t>(std::max(n, 1));
            random.resize(n);
            c = std::min(c, window);
        }
        const double x = u(rng);
        xs.push_back(x);
        c = std::min(c + 1, window);
        double sum = 0.0;
        for (std::size_t k = xs.size() - c; k < xs.size(); ++k)
            sum += xs[k];
        BELTNAV_COMPARE_NEAR(random.update(x), sum / static_cast<double>(c), 1e-9);
        QCOMPARE(random.count(), static_cast<int>(c));
    }
}

void TestStepDetector::countsSimulatedWalks_data() {
    QTest::addColumn<double>("frequency_hz");
    QTest::addColumn<double>("amplitude_mps2");
    QTest::addColumn<double>("third_harmonic");
    QTest::addRow("slow 1 Hz, 1 m/s², sine") << 1.0 << 1.0 << 0.0;
    QTest::addRow("slow 1 Hz, 1 m/s², double peak") << 1.0 << 1.0 << 0.4;
    QTest::addRow("normal 1.8 Hz, 2.5 m/s², sine") << 1.8 << 2.5 << 0.0;
    QTest::addRow("normal 1.8 Hz, 2.5 m/s², double peak") << 1.8 << 2.5 << 0.4;
    QTest::addRow("fast 2.3 Hz, 4 m/s², sine") << 2.3 << 4.0 << 0.0;
    QTest::addRow("fast 2.3 Hz, 4 m/s², double peak") << 2.3 << 4.0 << 0.4;
}

void TestStepDetector::countsSimulatedWalks() {
    QFETCH(double, frequency_hz);
    QFETCH(double, amplitude_mps2);
    QFETCH(double, third_harmonic);
    Walker w;
    w.frequency_hz = frequency_hz;
    w.amplitude_mps2 = amplitude_mps2;
    w.third_harmonic = third_harmonic;
    w.oscillations = 25;
    const core::StepDetectorSettings s;
    const Run r = run(w.samples(), s);
    verifySteps(r, w.stepTimes(), filterDelay_s(s), 0.03);
    // Only the last step waits for the stand; it ends where the last oscillation does.
    QCOMPARE(r.diag.flushed, std::int64_t{1});
    QVERIFY(r.steps.back().flushed);
    const double walk_end_s = w.stand_before_s + w.oscillations / frequency_hz;
    BELTNAV_COMPARE_NEAR(r.steps.back().t_end_s, walk_end_s, 0.2);
}

// The moving average is a length of time, so the same walk sampled at 50, 100 or 200 Hz is
// smoothed alike: every step's a_max − a_min is the sinusoid's 2A times the gain of a box of
// round(0.1 s · fs) samples, 0.95 at 1.8 Hz at every rate. Ten samples at every rate would give
// 0.80 at 50 Hz and 0.99 at 200 Hz, which moves a Weinberg length by −4 % and +1 %.
void TestStepDetector::movingAverageIsATime_data() {
    QTest::addColumn<double>("rate_hz");
    QTest::addColumn<int>("window_samples");
    QTest::addRow("50 Hz") << 50.0 << 5;
    QTest::addRow("100 Hz") << 100.0 << 10;
    QTest::addRow("200 Hz") << 200.0 << 20;
}

void TestStepDetector::movingAverageIsATime() {
    QFETCH(double, rate_hz);
    QFETCH(int, window_samples);
    Walker w;
    w.rate_hz = rate_hz;
    w.noise_lsb = 0.0;  // quantisation only
    w.oscillations = 20;
    core::StepDetectorSettings s;
    s.sample_rate_hz = rate_hz;
    QCOMPARE(s.movingAverageSamples(), window_samples);
    const Run r = run(w.samples(), s);
    verifySteps(r, w.stepTimes(), filterDelay_s(s), 0.03);
    // The extremes fall between samples by up to half a period (cos(π f / fs) ≥ 0.994 at
    // 50 Hz) and are quantised to 1 LSB (0.04 m/s² of 3.8): within 2 %.
    const double expected_mps2 =
        2.0 * w.amplitude_mps2 * boxGain(window_samples, rate_hz, w.frequency_hz);
    BELTNAV_COMPARE_NEAR(expected_mps2, 2.0 * 2.0 * 0.948, 0.01);
    for (const core::StepEvent& e : r.steps)
        BELTNAV_COMPARE_NEAR(e.a_max_mps2 - e.a_min_mps2, expected_mps2, 0.02 * expected_mps2);
}

void TestStepDetector::movingAverageLengthInSamples() {
    core::StepDetectorSettings s;
    QCOMPARE(s.movingAverageSamples(), 10);  // 0.1 s at 100 Hz, the default
    s.sample_rate_hz = 125.0;
    QCOMPARE(s.movingAverageSamples(), 13);  // 12.5 rounds up
    s.moving_average_s = 0.0;
    QCOMPARE(s.movingAverageSamples(), 1);
    s.moving_average_s = -0.1;
    QCOMPARE(s.movingAverageSamples(), 1);
    s.moving_average_s = 0.1;
    s.sample_rate_hz = core::kNaN;
    QCOMPARE(s.movingAverageSamples(), 1);
    s.sample_rate_hz = 0.0;
    QCOMPARE(s.movingAverageSamples(), 1);
}

void TestStepDetector::lastStepWaitsForTheTimeout() {
    // One oscillation of 1 s from a stand: one step, emitted end_of_walk_timeout_s after the
    // signal settled between the thresholds, not earlier.
    Walker w;
    w.frequency_hz = 1.0;
    w.oscillations = 1;
    const core::StepDetectorSettings s;
    core::StepDetector det(s);
    std::vector<std::pair<double, core::StepEvent>> got;
    for (const auto& [t, a] : w.samples())
        if (auto ev = det.updateMagnitude(t, a))
            got.emplace_back(t, *ev);
    QCOMPARE(static_cast<int>(got.size()), 1);
    const auto& [t_emit, ev] = got[0];
    QVERIFY(ev.flushed);
    BELTNAV_COMPARE_NEAR(ev.t_s, w.stand_before_s, 0.03);
    QVERIFY(ev.t_end_s > ev.t_min_s);
    BELTNAV_COMPARE_NEAR(t_emit - ev.t_end_s, s.end_of_walk_timeout_s, 0.011);
    // Without the stand after it (the recording stops) the step stays pending.
    core::StepDetector cut(s);
    int n = 0;
    for (const auto& [t, a] : w.samples())
        if (t < t_emit - 0.05 && cut.updateMagnitude(t, a))
            ++n;
    QCOMPARE(n, 0);
    QVERIFY(!std::isnan(cut.diagnostics().step_start_t_s));
}

void TestStepDetector::alternatingAmplitudeCountedExactly() {
    // Off-centre mounting (paper Table 4): every second step has half the a3D swing; the
    // paper's detector lost up to 21 % of slow steps this way.
    for (const double f : {1.0, 1.8}) {
        Walker w;
        w.frequency_hz = f;
        w.amplitude_mps2 = 1.5;
        w.alternate_scale = 0.5;
        w.oscillations = 24;
        const core::StepDetectorSettings s;
        const Run r = run(w.samples(), s);
        verifySteps(r, w.stepTimes(), filterDelay_s(s), 0.03);
    }
}

void TestStepDetector::noiseWithoutWalkingGivesNoSteps() {
    // Two minutes of a still sensor, at 1 and at 3 LSB of noise.
    for (const double lsb : {1.0, 3.0}) {
        Walker w;
        w.oscillations = 0;
        w.stand_before_s = 60.0;
        w.stand_after_s = 60.0;
        w.noise_lsb = lsb;
        const Run r = run(w.samples());
        QCOMPARE(static_cast<int>(r.steps.size()), 0);
    }
}

void TestStepDetector::standingPeriodGivesNoSteps() {
    // Walk, stand 10 s, walk again: each bout holds its own n steps, none while standing.
    Walker a;
    a.oscillations = 12;
    a.stand_after_s = 10.0;
    Walker b = a;
    b.stand_before_s = 0.0;
    b.stand_after_s = 3.0;
    b.seed = 2;
    auto samples = a.samples();
    const double offset = samples.back().first + 1.0 / kRateHz;
    for (auto [t, v] : b.samples())
        samples.emplace_back(t + offset, v);
    std::vector<double> truth = a.stepTimes();
    for (double t : b.stepTimes())
        truth.push_back(t + offset);
    const core::StepDetectorSettings s;
    const Run r = run(samples, s);
    verifySteps(r, truth, filterDelay_s(s), 0.03);
}

void TestStepDetector::zeroLevelTracksGravity() {
    for (const double g : {9.45, 9.81, 10.1}) {
        Walker w;
        w.gravity_mps2 = g;
        w.oscillations = 20;
        core::StepDetector det;
        for (const auto& [t, a] : w.samples()) {
            det.updateMagnitude(t, a);
            if (t > 1.0) {
                // The initial-stand mean, then a slow low-pass through the walk; the worst
                // moment is the first half step, whose integral (A/πf) over τ moves it ~0.1.
                BELTNAV_COMPARE_NEAR(det.diagnostics().zero_level_mps2, g, 0.15);
            }
        }
        const auto& d = det.diagnostics();
        BELTNAV_COMPARE_NEAR(d.zero_level_mps2, g, 0.02);
        QVERIFY(d.max_threshold_mps2 >= g + det.settings().max_threshold_offset_mps2 - 0.02);
        QVERIFY(d.min_threshold_mps2 <= g - det.settings().min_threshold_offset_mps2 + 0.02);
        QCOMPARE(d.steps, static_cast<std::int64_t>(w.oscillations));
    }
}

void TestStepDetector::zeroLevelHoldsAcrossAGap_data() {
    QTest::addColumn<double>("phase");  // of the step at which the link drops
    QTest::addColumn<double>("gap_s");
    for (const double gap_s : {10.0, 1.5, 0.6}) {
        QTest::addRow("crossing, %.1f s", gap_s) << 0.0 << gap_s;
        QTest::addRow("max, %.1f s", gap_s) << 0.25 << gap_s;
        QTest::addRow("min, %.1f s", gap_s) << 0.75 << gap_s;
    }
}

// A dropped link: 10 s (or a Bluetooth hiccup of 0.6-1.5 s) without samples in the middle of
// a walk, the walker going on. The level is gravity's before and after the gap (it used to
// jump to the first sample after it, up to 2.5 m/s² off after 10 s and 1.2 after 1.5 s, the
// sample weighted by the whole gap), and every step after the gap is counted.
void TestStepDetector::zeroLevelHoldsAcrossAGap() {
    QFETCH(double, phase);
    QFETCH(double, gap_s);
    Walker w;
    w.oscillations = 40;
    const double drop_s = w.stand_before_s + (15.0 + phase) / w.frequency_hz;
    core::StepDetector det;
    std::vector<core::StepEvent> steps;
    double worst_level_error = 0.0;
    for (auto [t, a] : w.samples()) {
        if (t >= drop_s)
            t += gap_s;
        if (auto ev = det.updateMagnitude(t, a))
            steps.push_back(*ev);
        if (t > 1.0)
            worst_level_error = std::max(
                worst_level_error, std::abs(det.diagnostics().zero_level_mps2 - w.gravity_mps2));
    }
    BELTNAV_COMPARE_NEAR(worst_level_error, 0.0, 0.15);  // as without a gap
    // The steps that begin a full step period after the link is back, each found once.
    int expected = 0;
    for (double t : w.stepTimes())
        if (t >= drop_s + 1.0 / w.frequency_hz)
            ++expected;
    int found = 0;
    for (const auto& e : steps)
        if (e.t_s >= drop_s + gap_s + 1.0 / w.frequency_hz)
            ++found;
    QCOMPARE(found, expected);
}

void TestStepDetector::peakMergeKeepsLargerMax() {
    // Hand-made, unfiltered: a max of 11, a 0.1 s shallow dip below the min threshold, a max
    // of 12, a long trough to 8.5, a crossing, then the next rise. One step, from the first
    // rise to the crossing before the next one, with a_max = 12.
    core::StepDetectorSettings s;
    s.moving_average_s = 0.0;  // one sample: no smoothing
    s.track_gravity = false;
    s.fixed_zero_level_mps2 = 10.0;
    s.adaptive_threshold_fraction = 0.0;
    s.peak_merge_time_s = 0.25;
    core::StepDetector det(s);
    std::vector<core::StepEvent> events;
    auto feed = [&](double t0, double t1, double v) {
        for (double t = t0; t < t1 - 1e-9; t += 0.01)
            if (auto ev = det.updateMagnitude(std::round(t * 100.0) / 100.0, v))
                events.push_back(*ev);
    };
    feed(0.00, 0.50, 10.0);
    feed(0.50, 0.60, 11.0);  // first hump
    feed(0.60, 0.70, 9.5);   // dip below 9.7, shallower than a trough (2 × 0.3 m/s²)
    feed(0.70, 0.80, 12.0);  // second, larger hump
    feed(0.80, 1.20, 8.5);   // trough
    feed(1.20, 1.30, 10.1);  // crossing of 10 at 1.195 … 1.20
    feed(1.30, 1.40, 11.0);  // next heel strike confirms the step
    QCOMPARE(static_cast<int>(events.size()), 1);
    QCOMPARE(events[0].a_max_mps2, 12.0);
    BELTNAV_COMPARE_NEAR(events[0].t_max_s, 0.70, 1e-9);
    QCOMPARE(events[0].a_min_mps2, 8.5);
    BELTNAV_COMPARE_NEAR(events[0].t_s, 0.50, 0.011);
    BELTNAV_COMPARE_NEAR(events[0].t_end_s, 1.20, 0.011);
    QVERIFY(!events[0].flushed);
    QCOMPARE(det.diagnostics().merged_max, std::int64_t{1});

    // With the merge rule off, the dip ends a step: two steps, the first with a_max = 11
    // (the period rule is off too: the two starts are only 0.19 s apart).
    s.peak_merge_time_s = 0.0;
    s.min_step_period_s = 0.0;
    core::StepDetector det2(s);
    int n = 0;
    double first_max = 0.0;
    for (int i = 0; i < 140; ++i) {
        const double t = i / 100.0;
        const double v = t < 0.5   ? 10.0
                         : t < 0.6 ? 11.0
                         : t < 0.7 ? 9.0
                         : t < 0.8 ? 12.0
                         : t < 1.2 ? 8.5
                         : t < 1.3 ? 10.1
                                   : 11.0;
        if (auto ev = det2.updateMagnitude(t, v)) {
            if (n++ == 0)
                first_max = ev->a_max_mps2;
        }
    }
    QCOMPARE(n, 2);
    QCOMPARE(first_max, 11.0);
}

namespace {

// Unfiltered hand-made signals around a fixed 10 m/s² level (thresholds 10.5 and 9.7, no
// adaptation) at 100 Hz: a feeder that records every emitted step.
struct HandMade {
    core::StepDetector det;
    std::vector<core::StepEvent> events;
    double t = 0.0;
    explicit HandMade(const core::StepDetectorSettings& s) : det(s) {}
    static core::StepDetectorSettings settings() {
        core::StepDetectorSettings s;
        s.moving_average_s = 0.0;  // one sample: no smoothing
        s.track_gravity = false;
        s.fixed_zero_level_mps2 = 10.0;
        s.adaptive_threshold_fraction = 0.0;
        return s;
    }
    void hold(double duration_s, double v) {
        const double end = t + duration_s - 1e-9;
        for (; t < end; t = std::round(t * 100.0 + 1.0) / 100.0)
            if (auto ev = det.updateMagnitude(t, v))
                events.push_back(*ev);
    }
    // A regular step of period_s from the level 9.9 (between the thresholds, below the
    // level, so the rise is the crossing): 0.15 s at 11.5, 0.3 s of trough at 8.5, the rest
    // back at 9.9.
    void step(double period_s, double trough_s = 0.3) {
        hold(0.15, 11.5);
        hold(trough_s, 8.5);
        hold(period_s - 0.15 - trough_s, 9.9);
    }
};

}  // namespace

void TestStepDetector::deepDipSplitsCloseHumps() {
    // Two humps 0.2 s apart (inside the 0.25 s merge window) with a dip between them as deep
    // as a trough (8.5, 1.5 m/s² under the level, ≥ 2 × the 0.3 m/s² floor): quick turning
    // steps, two steps. With the dip rule off the time rule merges them into one.
    for (const bool rule : {true, false}) {
        auto s = HandMade::settings();
        if (!rule)
            s.merge_max_dip_ratio = std::numeric_limits<double>::infinity();
        s.min_step_period_s = 0.0;
        HandMade h(s);
        h.hold(0.5, 9.9);
        h.hold(0.1, 11.0);  // first hump, rise at 0.50
        h.hold(0.1, 8.5);   // deep dip
        h.hold(0.1, 12.0);  // second hump, rise at 0.70
        h.hold(0.4, 8.5);   // trough
        h.hold(0.1, 10.1);  // next rise confirms
        h.hold(0.1, 11.0);
        if (rule) {
            QCOMPARE(static_cast<int>(h.events.size()), 2);
            BELTNAV_COMPARE_NEAR(h.events[0].t_s, 0.50, 0.011);
            QCOMPARE(h.events[0].a_max_mps2, 11.0);
            BELTNAV_COMPARE_NEAR(h.events[1].t_s, 0.70, 0.011);
            QCOMPARE(h.events[1].a_max_mps2, 12.0);
            QCOMPARE(h.det.diagnostics().split_deep_dip, std::int64_t{1});
            QCOMPARE(h.det.diagnostics().merged_max, std::int64_t{0});
        } else {
            QCOMPARE(static_cast<int>(h.events.size()), 1);
            QCOMPARE(h.events[0].a_max_mps2, 12.0);
            QCOMPARE(h.det.diagnostics().merged_max, std::int64_t{1});
        }
    }
}

void TestStepDetector::dominantHumpTimesTheStep() {
    // A hesitant start: a small bump (0.6 above the level, just over the 0.5 threshold) at
    // 0.50 s that falls back to 10.1 without reaching the min threshold, then the real heel
    // strike rising from that foot at 0.90 s to 2.5 above the level (> 3 × 0.6). The step is
    // timed at the foot of the big hump (the last sample before the rise, 0.89 s), not at
    // the bump; with the rule off, at the bump.
    for (const bool rule : {true, false}) {
        auto s = HandMade::settings();
        if (!rule)
            s.dominant_hump_ratio = 0.0;
        HandMade h(s);
        h.hold(0.5, 9.9);
        h.hold(0.1, 10.6);  // the bump
        h.hold(0.3, 10.1);  // back near the level, still in the max phase
        h.hold(0.1, 12.5);  // heel strike
        h.hold(0.4, 8.5);   // trough
        h.hold(0.1, 9.9);
        h.hold(0.1, 11.5);  // next step confirms
        QCOMPARE(static_cast<int>(h.events.size()), 1);
        QCOMPARE(h.events[0].a_max_mps2, 12.5);
        if (rule) {
            BELTNAV_COMPARE_NEAR(h.events[0].t_s, 0.89, 0.011);
            QCOMPARE(h.det.diagnostics().retimed, std::int64_t{1});
        } else {
            BELTNAV_COMPARE_NEAR(h.events[0].t_s, 0.50, 0.011);
            QCOMPARE(h.det.diagnostics().retimed, std::int64_t{0});
        }
    }
}

void TestStepDetector::settlingAfterTheLastStepIsNoStep() {
    // Six steps of 0.8 s; the last one's trough is short and a small bump (10.8) follows
    // 0.35 s after its heel strike, then the walker stands at 9.9 and never dips through the
    // min threshold again. That bump is the body settling onto both feet (the simulator's
    // slow off-centre walks end this way): six steps, the bump refused. With the rule off
    // it is a seventh, flushed "step".
    for (const bool rule : {true, false}) {
        auto s = HandMade::settings();
        if (!rule)
            s.settle_period_fraction = 0.0;
        HandMade h(s);
        h.hold(1.0, 9.9);
        for (int k = 0; k < 5; ++k)
            h.step(0.8);
        h.hold(0.15, 11.5);  // the last heel strike at 5.0 s
        h.hold(0.2, 8.5);
        // The settle bump at 5.35 s: later than the merge window (0.4 × 0.8 s after the max
        // peak), sooner than half a period after the heel strike.
        h.hold(0.1, 10.8);
        h.hold(3.0, 9.9);
        if (rule) {
            QCOMPARE(static_cast<int>(h.events.size()), 6);
            BELTNAV_COMPARE_NEAR(h.events.back().t_s, 5.0, 0.011);
            QCOMPARE(h.det.diagnostics().rejected_settle, std::int64_t{1});
        } else {
            QCOMPARE(static_cast<int>(h.events.size()), 7);
            QVERIFY(h.events.back().flushed);
            QCOMPARE(h.det.diagnostics().rejected_settle, std::int64_t{0});
        }
    }
}

void TestStepDetector::lastStepSurvivesAStandAtTheThreshold() {
    // After the last step the standing signal hovers right at the min threshold (9.65 and
    // 9.75 in turn around 9.7: the level is still biased by the walk after a fast walk). A
    // dip of 0.05 under the threshold does not break the calm spell, so the last step is
    // flushed one timeout after the signal settled. Without the margin every dip restarts the
    // spell, the step's max peak grows older than max_step_period_s and the step is lost.
    for (const bool margin : {true, false}) {
        auto s = HandMade::settings();
        if (!margin)
            s.calm_margin_fraction = 0.0;
        HandMade h(s);
        h.hold(1.0, 9.9);
        for (int k = 0; k < 6; ++k)
            h.step(0.8);
        h.hold(0.15, 11.5);  // the last heel strike at 5.8 s
        h.hold(0.3, 8.5);
        for (int k = 0; k < 30; ++k) {
            h.hold(0.05, 9.75);
            h.hold(0.05, 9.65);
        }
        h.hold(3.0, 9.9);
        if (margin) {
            QCOMPARE(static_cast<int>(h.events.size()), 7);
            QVERIFY(h.events.back().flushed);
            BELTNAV_COMPARE_NEAR(h.events.back().t_s, 5.8, 0.011);
            BELTNAV_COMPARE_NEAR(h.events.back().t_end_s, 6.25, 0.011);
        } else {
            QCOMPARE(static_cast<int>(h.events.size()), 6);
            QCOMPARE(h.det.diagnostics().rejected_stale, std::int64_t{1});
        }
    }
}

void TestStepDetector::stepPeriodLimits() {
    // 5 Hz "steps" are faster than any walk: with min_step_period_s = 0.25 s at most every
    // second crossing can be a step.
    Walker w;
    w.frequency_hz = 5.0;
    w.amplitude_mps2 = 3.0;
    w.oscillations = 30;
    core::StepDetectorSettings s;
    s.moving_average_s = 0.03;  // 3 samples: keep the 5 Hz swing above the thresholds
    s.peak_merge_time_s = 0.0;  // else the merge rule takes these first
    const Run r = run(w.samples(), s);
    QVERIFY(r.diag.rejected_too_soon > 0);
    // 30 swings 0.2 s apart, every other one too soon: about 15 steps, less the start.
    QVERIFY2(r.steps.size() >= 10, qPrintable(QString::number(r.steps.size())));
    for (std::size_t i = 1; i < r.steps.size(); ++i)
        QVERIFY(r.steps[i].t_s - r.steps[i - 1].t_s >= s.min_step_period_s);
    // A max peak followed by a trough lasting longer than max_step_period_s is no step.
    Walker slow;
    slow.frequency_hz = 0.3;
    slow.oscillations = 6;
    const Run rs = run(slow.samples());
    QCOMPARE(static_cast<int>(rs.steps.size()), 0);
    QVERIFY(rs.diag.rejected_stale > 0);
}

void TestStepDetector::paperConfigurationCountsCalibratedWalk() {
    const core::StepDetectorSettings paper = core::paperStepDetectorSettings();
    QCOMPARE(paper.track_gravity, false);
    QCOMPARE(paper.fixed_zero_level_mps2, core::kPaperGravity_mps2);
    Walker w;
    w.gravity_mps2 = core::kPaperGravity_mps2;
    w.amplitude_mps2 = 2.5;
    const Run r = run(w.samples(), paper);
    verifySteps(r, w.stepTimes(), filterDelay_s(paper), 0.03);
    QCOMPARE(r.diag.zero_level_mps2, core::kPaperGravity_mps2);
    // The same walk on a sensor reading 9.5 m/s² at rest, slow and small, defeats the fixed
    // level and thresholds; the default configuration counts it.
    w.gravity_mps2 = 9.5;
    w.frequency_hz = 1.0;
    w.amplitude_mps2 = 1.0;
    QVERIFY(run(w.samples(), paper).steps.size() != w.stepTimes().size());
    QCOMPARE(run(w.samples()).steps.size(), w.stepTimes().size());
}

void TestStepDetector::replayIsBitIdenticalAndResetRestarts() {
    Walker w;
    w.third_harmonic = 0.4;
    const auto samples = w.samples();
    core::StepDetector det;
    std::vector<core::StepEvent> first;
    for (const auto& [t, a] : samples)
        if (auto ev = det.updateMagnitude(t, a))
            first.push_back(*ev);
    QCOMPARE(first.size(), static_cast<std::size_t>(w.oscillations));  // not two empty runs
    det.reset();
    QCOMPARE(det.diagnostics().steps, std::int64_t{0});
    std::vector<core::StepEvent> second;
    for (const auto& [t, a] : samples)
        if (auto ev = det.update(t, core::Vec3(0.0, 0.0, a)))
            second.push_back(*ev);
    QCOMPARE(second.size(), first.size());
    for (std::size_t i = 0; i < first.size(); ++i) {
        QCOMPARE(second[i].t_s, first[i].t_s);
        QCOMPARE(second[i].a_max_mps2, first[i].a_max_mps2);
        QCOMPARE(second[i].a_min_mps2, first[i].a_min_mps2);
        QCOMPARE(second[i].index, first[i].index);
    }
}

QTEST_APPLESS_MAIN(TestStepDetector)
#include "test_step_detector.moc"
