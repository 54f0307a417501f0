// Weinberg step length and its fits, against closed forms and synthetic walks with known K.
#include <Eigen/Dense>
#include <QtTest>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "beltnav/core/step_length.h"
#include "test_support.h"

using namespace beltnav;

namespace {

core::StepEvent step(double t_s, double range_mps2) {
    core::StepEvent e;
    e.t_s = t_s;
    e.a_max_mps2 = 9.8 + range_mps2 / 2.0;
    e.a_min_mps2 = 9.8 - range_mps2 / 2.0;
    return e;
}

constexpr double kEnd = 0.8;  // StepLengthSettings::walk_end_fraction's default

// A walk of n steps at frequency f with random peak-to-peak ranges, its distance made by
// the model K(f) = k_true + slope·(f − 1.8) with p = 1/4 (first step: K at 1.8 Hz, and the
// walk-end fraction; the last step is not flushed, so it counts in full).
core::KnownDistanceWalk walkAt(double f_hz, int n, double k_true, double slope, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> range(1.5, 6.0);
    core::KnownDistanceWalk w;
    for (int i = 0; i < n; ++i) {
        const double r = range(rng);
        w.steps.push_back(step(i / f_hz, r));
        const double k = i == 0 ? kEnd * k_true : k_true + slope * (f_hz - 1.8);
        w.distance_m += k * std::pow(r, 0.25);
    }
    return w;
}

}  // namespace

class TestStepLength : public QObject {
    Q_OBJECT
  private slots:
    void weinbergClosedForm();
    void gainRules();
    void fitKClosedForm();
    void fitKRecoversTrueK();
    void adaptiveFitRecoversSlope();
    void tableThroughThreePaces();
    void tableFollowsACurvedK();
    void tableBetweenThreePaces();
    void tableFitIsTheCubics();
    void aTableNeedingANonPositiveKIsRefused();
    void tableFallsBackToTheLine();
    void oneSpeedFallsBackToFixedK();
    void exponentFitRecoversTrueExponent();
};

void TestStepLength::weinbergClosedForm() {
    const core::StepLengthModel m;  // K = 0.475, p = 1/4
    // (12 − 8)^(1/4) = √2.
    core::StepEvent e;
    e.a_max_mps2 = 12.0;
    e.a_min_mps2 = 8.0;
    BELTNAV_COMPARE_NEAR(m.length_m(e, 0.55), 0.475 * std::sqrt(2.0), 1e-12);
    BELTNAV_COMPARE_NEAR(m.length_m(e, core::kNaN), 0.475 * std::sqrt(2.0), 1e-12);
    // In a walk, its first step and its flushed last step are the walk-end fraction.
    QCOMPARE(m.settings().walk_end_fraction, kEnd);
    BELTNAV_COMPARE_NEAR(m.walkStepLength_m(e, 0.55, false), 0.475 * std::sqrt(2.0), 1e-12);
    BELTNAV_COMPARE_NEAR(m.walkStepLength_m(e, core::kNaN, true), kEnd * 0.475 * std::sqrt(2.0),
                         1e-12);
    e.flushed = true;
    BELTNAV_COMPARE_NEAR(m.walkStepLength_m(e, 0.55, false), kEnd * 0.475 * std::sqrt(2.0), 1e-12);
    e.flushed = false;
    core::StepLengthSettings paper;
    paper.walk_end_fraction = 1.0;
    BELTNAV_COMPARE_NEAR(core::StepLengthModel(paper).walkStepLength_m(e, core::kNaN, true),
                         0.475 * std::sqrt(2.0), 1e-12);
    core::StepLengthSettings s;
    s.k = 0.5;
    s.exponent = 0.5;  // the printed square root
    BELTNAV_COMPARE_NEAR(core::StepLengthModel(s).length_m(e, 0.5), 1.0, 1e-12);
    // A degenerate event (max below min) gives zero, never NaN.
    std::swap(e.a_max_mps2, e.a_min_mps2);
    QCOMPARE(m.length_m(e, 0.5), 0.0);
}

void TestStepLength::gainRules() {
    core::StepLengthSettings s;
    s.k = 0.5;
    s.k_per_hz = -0.1;
    s.reference_frequency_hz = 1.8;
    const core::StepLengthModel m(s);
    BELTNAV_COMPARE_NEAR(m.gain(1.0), 0.5 - 0.1 * (1.0 - 1.8), 1e-12);  // 1 Hz
    BELTNAV_COMPARE_NEAR(m.gain(1.0 / 2.3), 0.5 - 0.1 * (2.3 - 1.8), 1e-12);
    QCOMPARE(m.gain(core::kNaN), 0.5);  // first step of a walk
    QCOMPARE(m.gain(5.0), 0.5);         // 0.2 Hz: a pause, not a step period
    QCOMPARE(m.gain(0.1), 0.5);         // 10 Hz
    s.k_per_hz = -10.0;
    QCOMPARE(core::StepLengthModel(s).gain(1.0 / 3.0), 0.0);  // never negative

    // A table: the monotone cubic through its points, the end points' K beyond them; the
    // reference frequency for a step without a usable period; k and k_per_hz unused.
    // By hand (Fritsch-Carlson): spacing h = 0.6 Hz, secants 0.2 and 0.05 per Hz; slope at
    // 1.6 Hz the harmonic mean 2 / (1/0.2 + 1/0.05) = 0.08, at 1.0 Hz the three-point
    // (3·0.2 − 0.05) / 2 = 0.275, at 2.2 Hz (3·0.05 − 0.2) / 2 < 0, of the wrong sign, so 0.
    // The cubic Hermite basis at t = 1/2 is (1/2, 1/8, 1/2, −1/8), at t = 2/3 (7, 2, 20, −4)/27
    // and at t = 1/3 (20, 4, 7, −2)/27.
    s.k_table = {{1.0, 0.30}, {1.6, 0.42}, {2.2, 0.45}};
    const core::StepLengthModel t(s);
    BELTNAV_COMPARE_NEAR(t.gain(1.0 / 1.3), 0.30 / 2 + 0.6 * 0.275 / 8 + 0.42 / 2 - 0.6 * 0.08 / 8,
                         1e-12);
    BELTNAV_COMPARE_NEAR(t.gain(1.0 / 2.0), (7 * 0.42 + 2 * 0.6 * 0.08 + 20 * 0.45) / 27, 1e-12);
    BELTNAV_COMPARE_NEAR(t.gain(1.0 / 1.6), 0.42, 1e-12);
    QCOMPARE(t.gain(1.0 / 0.8), 0.30);  // below the table
    QCOMPARE(t.gain(1.0 / 3.0), 0.45);  // above it
    BELTNAV_COMPARE_NEAR(t.gain(core::kNaN), (20 * 0.42 + 4 * 0.6 * 0.08 + 7 * 0.45) / 27,
                         1e-12);  // 1.8 Hz
    // It overshoots nowhere: between two points K stays between theirs, and it rises with f
    // as the points do.
    double before = 0.0;
    for (double f = 1.0; f <= 2.2; f += 0.01) {
        const double k = t.gain(1.0 / f);
        QVERIFY2(k >= before && k >= 0.30 && k <= 0.45, qPrintable(QString::number(f)));
        before = k;
    }
    // Where K turns (a pace that needs less than both neighbours), the cubic has its minimum
    // at that point and goes no lower.
    s.k_table = {{1.0, 0.40}, {1.6, 0.36}, {2.2, 0.44}};
    const core::StepLengthModel dip(s);
    for (double f = 1.0; f <= 2.2; f += 0.01)
        QVERIFY2(dip.gain(1.0 / f) >= 0.36 - 1e-15, qPrintable(QString::number(f)));
    // Two points: the straight line.
    s.k_table = {{1.0, 0.30}, {2.0, 0.50}};
    BELTNAV_COMPARE_NEAR(core::StepLengthModel(s).gain(1.0 / 1.25), 0.35, 1e-12);
    s.k_table.resize(1);  // one point is no table: the line again
    QCOMPARE(core::StepLengthModel(s).gain(1.0 / 3.0), 0.0);
}

void TestStepLength::fitKClosedForm() {
    // Walk 1: Σr = 2 (two steps of range 1), 1.1 m; walk 2: Σr = 4, 1.9 m.
    // K = (2·1.1 + 4·1.9) / (2² + 4²) = 9.8 / 20.
    // The paper's model (every step alike).
    core::KnownDistanceWalk a{{step(0.0, 1.0), step(0.5, 1.0)}, 1.1};
    core::KnownDistanceWalk b{{step(0.0, 1.0), step(0.5, 1.0), step(1.0, 1.0), step(1.5, 1.0)},
                              1.9};
    core::StepLengthSettings paper;
    paper.walk_end_fraction = 1.0;
    BELTNAV_COMPARE_NEAR(core::fitK({a, b}, paper), 0.49, 1e-12);
    QVERIFY(std::isnan(core::fitK({}, paper)));
    // With walk ends: each walk's first step and its flushed last step count 0.8, so
    // Σr = 1.6 and 3.6: K = (1.6·1.1 + 3.6·1.9) / (1.6² + 3.6²) = 8.6 / 15.52.
    a.steps.back().flushed = true;
    b.steps.back().flushed = true;
    BELTNAV_COMPARE_NEAR(core::fitK({a, b}), 8.6 / 15.52, 1e-12);
    // A flushed step in the middle of a fit's walk (a stop and a restart) is a walk end too.
    b.steps[1].flushed = true;
    BELTNAV_COMPARE_NEAR(core::fitK({b}), 1.9 * 3.4 / (3.4 * 3.4), 1e-12);
    // And the step after the stop, when the stop is longer than the pipeline's
    // max_step_period_s (2 s): the pipeline starts a walk there (no period, walk-end factor),
    // so the fit does too. Σr = 4 × 0.8 = 3.2; counted in full it was 3.4, and the K fitted
    // on such a walk made it 6 % short at run time.
    core::KnownDistanceWalk c{{step(0.0, 1.0), step(0.5, 1.0), step(3.5, 1.0), step(4.0, 1.0)},
                              1.9};
    c.steps[1].flushed = true;
    c.steps[3].flushed = true;
    BELTNAV_COMPARE_NEAR(core::fitK({c}), 1.9 / 3.2, 1e-12);
    c.max_step_period_s = 3.5;  // a pipeline that waits longer keeps the walk going
    BELTNAV_COMPARE_NEAR(core::fitK({c}), 1.9 / 3.4, 1e-12);
}

void TestStepLength::fitKRecoversTrueK() {
    const auto w = walkAt(1.8, 21, 0.47, 0.0, 3);
    BELTNAV_COMPARE_NEAR(core::fitK({w}), 0.47, 1e-12);
    // The fitted model reproduces the known distance.
    core::StepLengthSettings s;
    s.k = core::fitK({w});
    const core::StepLengthModel m(s);
    double d = 0.0;
    for (std::size_t i = 0; i < w.steps.size(); ++i)
        d += m.walkStepLength_m(w.steps[i],
                                i == 0 ? core::kNaN : w.steps[i].t_s - w.steps[i - 1].t_s, i == 0);
    BELTNAV_COMPARE_NEAR(d, w.distance_m, 1e-9);
}

void TestStepLength::adaptiveFitRecoversSlope() {
    // The paper's centre-mount optima: 0.54 slow, 0.425 fast; a slope of −0.1 per Hz.
    const double k18 = 0.47;
    const double slope = -0.1;
    std::vector<core::KnownDistanceWalk> walks;
    unsigned seed = 10;
    // Two paces: the line (three make a table, tableThroughThreePaces).
    for (const double f : {1.0, 2.3})
        for (int rep = 0; rep < 3; ++rep)
            walks.push_back(walkAt(f, 21, k18, slope, seed++));
    // Each walk's first step has no period, so the model gives it K(f_ref), not the K the
    // walk was made with: replace it by a zero-range step, which has no length either way.
    for (auto& w : walks) {
        const auto& s0 = w.steps[0];
        w.distance_m -= kEnd * k18 * std::pow(s0.a_max_mps2 - s0.a_min_mps2, 0.25);
        w.steps[0] = step(s0.t_s, 0.0);
    }
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(fit.adaptive);
    QVERIFY(!fit.tabulated);
    QVERIFY(fit.settings.k_table.empty());
    QCOMPARE(fit.walks_used, 6);
    const double f_ref = fit.settings.reference_frequency_hz;
    BELTNAV_COMPARE_NEAR(f_ref, (1.0 + 2.3) / 2.0, 1e-9);
    BELTNAV_COMPARE_NEAR(fit.settings.k_per_hz, slope, 1e-9);
    BELTNAV_COMPARE_NEAR(fit.settings.k, k18 + slope * (f_ref - 1.8), 1e-9);
    BELTNAV_COMPARE_NEAR(fit.rms_residual_m, 0.0, 1e-9);
    // A fixed K cannot fit these walks: its residual is clearly larger.
    const double k_fixed = core::fitK(walks);
    double sq = 0.0;
    for (const auto& w : walks) {
        double s = 0.0;
        for (const auto& st : w.steps)
            s += std::pow(st.a_max_mps2 - st.a_min_mps2, 0.25);
        sq += std::pow(k_fixed * s - w.distance_m, 2);
    }
    QVERIFY(std::sqrt(sq / 6.0) > 0.1);
}

namespace {
// Walks of 21 steps at each pace whose distances follow K(f) (p = 1/4); the first step is
// made zero-range, as the model gives it K at the reference frequency.
std::vector<core::KnownDistanceWalk> walksWithGain(const std::vector<double>& paces_hz,
                                                   const std::function<double(double)>& k_of_f) {
    std::vector<core::KnownDistanceWalk> walks;
    unsigned seed = 40;
    for (const double f : paces_hz) {
        std::mt19937 rng(seed++);
        std::uniform_real_distribution<double> range(1.5, 6.0);
        core::KnownDistanceWalk w;
        w.steps.push_back(step(0.0, 0.0));
        for (int i = 1; i < 21; ++i) {
            const double r = range(rng);
            w.steps.push_back(step(i / f, r));
            w.distance_m += k_of_f(f) * std::pow(r, 0.25);
        }
        walks.push_back(w);
    }
    return walks;
}
}  // namespace

void TestStepLength::tableThroughThreePaces() {
    // The line of adaptiveFitRecoversSlope at three paces, two walks each: the table holds K
    // at each pace exactly, and between the paces the line it was made with.
    auto line = [](double f) { return 0.47 - 0.1 * (f - 1.8); };
    std::vector<core::KnownDistanceWalk> walks = walksWithGain({1.0, 1.8, 2.3}, line);
    const auto more = walksWithGain({1.0, 1.8, 2.3}, line);
    walks.insert(walks.end(), more.begin(), more.end());
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(fit.adaptive && fit.tabulated);
    const auto& table = fit.settings.k_table;
    QCOMPARE(table.size(), std::size_t(3));
    for (std::size_t j = 0; j < 3; ++j) {
        BELTNAV_COMPARE_NEAR(table[j].frequency_hz, (std::array{1.0, 1.8, 2.3})[j], 1e-9);
        BELTNAV_COMPARE_NEAR(table[j].k, line(table[j].frequency_hz), 1e-9);
    }
    BELTNAV_COMPARE_NEAR(fit.rms_residual_m, 0.0, 1e-9);
    const core::StepLengthModel m(fit.settings);
    BELTNAV_COMPARE_NEAR(m.gain(1.0 / 1.4), line(1.4), 1e-9);
    BELTNAV_COMPARE_NEAR(m.gain(1.0 / 2.0), line(2.0), 1e-9);
    // Beyond the paces it keeps the end's K, where the line would go on.
    BELTNAV_COMPARE_NEAR(m.gain(1.0 / 2.8), line(2.3), 1e-9);
    // The K shown for the table is its K at the reference frequency.
    BELTNAV_COMPARE_NEAR(fit.settings.k, m.gain(core::kNaN), 1e-12);
    // Walks less than 0.2 Hz apart are one pace, at their steps' mean frequency.
    const core::StepLengthFit two = core::fitStepLength(walksWithGain({1.0, 1.1, 2.3}, line));
    QVERIFY(two.adaptive && !two.tabulated);
}

void TestStepLength::tableFollowsACurvedK() {
    // A K that rises steeply below normal pace and levels off (the shape the simulator's
    // walkers need, docs/accuracy.md): the table through four paces meets each, and between
    // them errs less than half as much as the line through the end paces.
    auto curved = [](double f) { return 0.46 - 0.12 * std::exp(-3.0 * (f - 1.1)); };
    const auto walks = walksWithGain({1.1, 1.6, 1.9, 2.2}, curved);
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(fit.tabulated);
    BELTNAV_COMPARE_NEAR(fit.rms_residual_m, 0.0, 1e-9);
    const core::StepLengthFit line =
        core::fitStepLength({walks[0], walks[3]}, core::StepLengthSettings{});
    QVERIFY(line.adaptive && !line.tabulated);
    const core::StepLengthModel table_model(fit.settings), line_model(line.settings);
    double worst_table = 0.0, worst_line = 0.0;
    for (double f = 1.1; f <= 2.2; f += 0.05) {
        worst_table = std::max(worst_table, std::abs(table_model.gain(1.0 / f) / curved(f) - 1));
        worst_line = std::max(worst_line, std::abs(line_model.gain(1.0 / f) / curved(f) - 1));
    }
    qInfo("curved K over 1.1-2.2 Hz: table within %.1f %%, line through the ends within %.1f %%",
          100 * worst_table, 100 * worst_line);
    QVERIFY(worst_table < 0.5 * worst_line);
}

void TestStepLength::tableBetweenThreePaces() {
    // The three calibration paces of docs/accuracy.md (0.5, 1.3 and 1.8 m/s on the simulator's
    // walkers), and a K that rises steeply to normal pace and levels off after it: between the
    // paces the cubic errs less than straight lines between the same points, on average less
    // than half as much. (Its worst, 4.4 % against 8.4 %, is just above the slowest pace, where
    // this K is steepest.)
    auto curved = [](double f) { return 0.45 - 0.12 * std::exp(-4.0 * (f - 1.14)); };
    const core::StepLengthFit fit = core::fitStepLength(walksWithGain({1.14, 1.81, 2.15}, curved));
    QVERIFY(fit.tabulated);
    const auto& p = fit.settings.k_table;
    QCOMPARE(p.size(), std::size_t(3));
    const core::StepLengthModel model(fit.settings);
    double worst_cubic = 0.0, worst_lines = 0.0, sum_cubic = 0.0, sum_lines = 0.0;
    for (double f = 1.14; f <= 2.15; f += 0.01) {
        const std::size_t j = f < p[1].frequency_hz ? 0 : 1;
        const double u = (f - p[j].frequency_hz) / (p[j + 1].frequency_hz - p[j].frequency_hz);
        const double lines = p[j].k + u * (p[j + 1].k - p[j].k);
        const double cubic_error = std::abs(model.gain(1.0 / f) / curved(f) - 1);
        const double lines_error = std::abs(lines / curved(f) - 1);
        worst_cubic = std::max(worst_cubic, cubic_error);
        worst_lines = std::max(worst_lines, lines_error);
        sum_cubic += cubic_error;
        sum_lines += lines_error;
    }
    qInfo(
        "three paces, K over 1.14-2.15 Hz: cubic within %.1f %% (sum %.2f), lines within "
        "%.1f %% (sum %.2f)",
        100 * worst_cubic, sum_cubic, 100 * worst_lines, sum_lines);
    QVERIFY(worst_cubic < worst_lines);
    QVERIFY(sum_cubic < 0.5 * sum_lines);
}

void TestStepLength::tableFitIsTheCubics() {
    // Walks whose steps spread ±20 % around their pace, two at each of three paces, with
    // distances from the cubic through a known table at the paces' mean step frequencies
    // (where the fit puts its points): the fit gives that table back, and every distance. The
    // lines' least squares alone (the fit's first estimate) does not: the steps off the pace
    // see another K on the lines than on the cubic.
    const std::array paces_hz{1.2, 1.8, 2.2};
    const std::array k_true{0.33, 0.44, 0.45};
    std::vector<std::vector<double>> frequencies(6);
    std::array<double, 3> sum_hz{}, count{};
    for (int w = 0; w < 6; ++w) {
        const auto j = static_cast<std::size_t>(w % 3);
        for (int i = 1; i < 25; ++i) {
            frequencies[static_cast<std::size_t>(w)].push_back(paces_hz[j] *
                                                               (1.0 + 0.2 * std::sin(1.7 * i + w)));
            sum_hz[j] += frequencies[static_cast<std::size_t>(w)].back();
            count[j] += 1.0;
        }
    }
    core::StepLengthSettings model;
    for (std::size_t j = 0; j < 3; ++j)
        model.k_table.push_back({sum_hz[j] / count[j], k_true[j]});
    const core::StepLengthModel cubic(model);
    std::vector<core::KnownDistanceWalk> walks;
    for (int w = 0; w < 6; ++w) {
        core::KnownDistanceWalk walk;
        walk.steps.push_back(step(0.0, 0.0));
        double t = 0.0;
        int i = 0;
        for (const double f : frequencies[static_cast<std::size_t>(w)]) {
            t += 1.0 / f;
            const double r = 2.0 + 3.0 * std::abs(std::cos(0.9 * ++i + w));
            walk.steps.push_back(step(t, r));
            walk.distance_m += cubic.gain(1.0 / f) * std::pow(r, 0.25);
        }
        walks.push_back(walk);
    }
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(fit.tabulated);
    QCOMPARE(fit.settings.k_table.size(), std::size_t(3));
    for (std::size_t j = 0; j < 3; ++j) {
        BELTNAV_COMPARE_NEAR(fit.settings.k_table[j].frequency_hz, model.k_table[j].frequency_hz,
                             1e-12);
        BELTNAV_COMPARE_NEAR(fit.settings.k_table[j].k, k_true[j], 1e-9);
    }
    BELTNAV_COMPARE_NEAR(fit.rms_residual_m, 0.0, 1e-9);
    // The first estimate alone is off: K on the lines between the same points, fitted to the
    // same distances, leaves a residual.
    Eigen::MatrixXd design = Eigen::MatrixXd::Zero(6, 3);
    Eigen::VectorXd distance(6);
    const auto& p = model.k_table;
    for (int w = 0; w < 6; ++w) {
        distance(w) = walks[static_cast<std::size_t>(w)].distance_m;
        for (std::size_t i = 1; i < walks[static_cast<std::size_t>(w)].steps.size(); ++i) {
            const auto& st = walks[static_cast<std::size_t>(w)].steps;
            const double f = 1.0 / (st[i].t_s - st[i - 1].t_s);
            const double r = std::pow(st[i].a_max_mps2 - st[i].a_min_mps2, 0.25);
            const double fc = std::clamp(f, p.front().frequency_hz, p.back().frequency_hz);
            const int j = fc < p[1].frequency_hz ? 0 : 1;
            const double u = (fc - p[static_cast<std::size_t>(j)].frequency_hz) /
                             (p[static_cast<std::size_t>(j) + 1].frequency_hz -
                              p[static_cast<std::size_t>(j)].frequency_hz);
            design(w, j) += (1.0 - u) * r;
            design(w, j + 1) += u * r;
        }
    }
    const Eigen::VectorXd k_lines = design.colPivHouseholderQr().solve(distance);
    const double rms_lines = std::sqrt((design * k_lines - distance).squaredNorm() / 6.0);
    qInfo("cubic fit rms %.2g m; the lines' first estimate: rms %.2g m, K %.4f %.4f %.4f",
          fit.rms_residual_m, rms_lines, k_lines(0), k_lines(1), k_lines(2));
    QVERIFY(rms_lines > 1e-4);
}

void TestStepLength::aTableNeedingANonPositiveKIsRefused() {
    // One walk at each of three paces, steps spread ±20 % around the pace: three distances,
    // three K, so a table with every K positive meets each distance exactly. Each walk's
    // distance in turn typed ever smaller (a slip of the keyboard): while the cubic's K stays
    // positive the table is kept and exact; once it would need a K of 0 or less, the fit is
    // the line instead. A table whose K crept to the bound (kept positive by the search, as
    // it once was, and so no longer exact: 2 mm RMS with the slow walk's 2.9 m) is neither.
    const std::array paces_hz{1.2, 1.8, 2.05};
    std::vector<core::KnownDistanceWalk> walks;
    for (int w = 0; w < 3; ++w) {
        core::KnownDistanceWalk walk;
        walk.steps.push_back(step(0.0, 0.0));
        double t = 0.0;
        for (int i = 1; i < 25; ++i) {
            t +=
                1.0 / (paces_hz[static_cast<std::size_t>(w)] * (1.0 + 0.2 * std::sin(1.7 * i + w)));
            walk.steps.push_back(step(t, 2.0 + 3.0 * std::abs(std::cos(0.9 * i + w))));
        }
        walk.distance_m = 10.0;
        walks.push_back(walk);
    }
    int kept = 0, refused = 0;
    for (std::size_t typo = 0; typo < 3; ++typo) {
        for (double typed_m = 10.0; typed_m > 0.2; typed_m *= 0.98) {
            for (std::size_t w = 0; w < 3; ++w)
                walks[w].distance_m = w == typo ? typed_m : 10.0;
            const core::StepLengthFit fit = core::fitStepLength(walks);
            QVERIFY(fit.adaptive);
            if (fit.tabulated) {
                ++kept;
                for (const auto& g : fit.settings.k_table)
                    QVERIFY(g.k > 0.0);
                QVERIFY2(fit.rms_residual_m < 1e-9,
                         qPrintable(QStringLiteral("walk %1, %2 m typed: rms %3 m")
                                        .arg(typo)
                                        .arg(typed_m)
                                        .arg(fit.rms_residual_m)));
            } else {
                ++refused;
                QVERIFY(fit.settings.k_table.empty());
            }
        }
    }
    qInfo("%d fits kept the table, %d fell back to the line", kept, refused);
    QVERIFY(kept > 0 && refused > 0);
}

void TestStepLength::tableFallsBackToTheLine() {
    // A middle walk whose distance no positive K gives (a distance mistyped): no table, the
    // line as before.
    auto line = [](double f) { return 0.47 - 0.1 * (f - 1.8); };
    auto walks = walksWithGain({1.0, 1.8, 2.3}, line);
    walks[1].distance_m = -5.0;
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(fit.adaptive);
    QVERIFY(!fit.tabulated);
    QVERIFY(fit.settings.k_table.empty());
}

// Walks of different gaits whose distances follow SL = K·(a_max − a_min)^p with p = 0.75:
// the fit must find that p and K, and refuse to tell p from walks of one gait.
void TestStepLength::exponentFitRecoversTrueExponent() {
    const double k_true = 0.31;
    const double p_true = 0.75;
    auto walk = [&](double lo, double hi, int n, unsigned seed) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> range(lo, hi);
        core::KnownDistanceWalk w;
        for (int i = 0; i < n; ++i) {
            const double r = range(rng);
            w.steps.push_back(step(0.6 * i, r));
            w.distance_m += (i == 0 ? kEnd : 1.0) * k_true * std::pow(r, p_true);
        }
        return w;
    };
    // A brisk walk, a slow one and one in between: mean ranges about 5, 1.5 and 3 m/s².
    const std::vector<core::KnownDistanceWalk> walks{walk(4.0, 6.0, 20, 1), walk(1.0, 2.0, 15, 2),
                                                     walk(2.5, 3.5, 12, 3)};
    const core::ExponentFit fit = core::fitExponent(walks);
    QVERIFY(fit.fitted);
    QCOMPARE(fit.walks_used, 3);
    QVERIFY(fit.amplitude_spread > 2.5);
    BELTNAV_COMPARE_NEAR(fit.settings.exponent, p_true, 1e-9);
    BELTNAV_COMPARE_NEAR(fit.settings.k, k_true, 1e-9);
    QVERIFY(fit.rms_relative_error < 1e-9);
    // Two brisk walks cannot tell p: only K is fitted, at 1/4, which misfits them by ~1 %.
    core::StepLengthSettings quarter;
    const core::ExponentFit one_gait = core::fitExponent({walks[0], walk(4.2, 5.8, 18, 4)});
    QVERIFY(!one_gait.fitted);  // both brisk: spread ~1.0
    BELTNAV_COMPARE_NEAR(one_gait.settings.exponent, quarter.exponent, 0.0);
    qInfo("exponent fit: p %.2f, K %.4f; one gait at p = 1/4: K %.4f, rms %.4f",
          fit.settings.exponent, fit.settings.k, one_gait.settings.k, one_gait.rms_relative_error);
    QVERIFY(one_gait.rms_relative_error > 1e-3);
    // Nothing to fit.
    const core::ExponentFit none = core::fitExponent({});
    QVERIFY(!none.fitted && std::isnan(none.settings.k) && none.walks_used == 0);
    // A grid that is empty or reaches p <= 0 fits nothing either (an empty grid used to report
    // "fitted" with K NaN and an infinite error). A one-point grid at p_true is the fit above.
    const core::StepLengthSettings base;
    for (const auto& [lo, hi] : {std::pair{0.8, 0.7}, std::pair{-0.5, 1.0}, std::pair{0.0, 1.0},
                                 std::pair{core::kNaN, 1.0}, std::pair{0.1, core::kNaN}}) {
        const core::ExponentFit bad = core::fitExponent(walks, base, 1.3, lo, hi);
        QVERIFY2(!bad.fitted && std::isnan(bad.settings.k) && bad.walks_used == 0,
                 qPrintable(QStringLiteral("[%1, %2]").arg(lo).arg(hi)));
    }
    const core::ExponentFit point = core::fitExponent(walks, base, 1.3, p_true, p_true);
    QVERIFY(point.fitted);
    BELTNAV_COMPARE_NEAR(point.settings.exponent, p_true, 1e-12);
    BELTNAV_COMPARE_NEAR(point.settings.k, k_true, 1e-9);
}

void TestStepLength::oneSpeedFallsBackToFixedK() {
    std::vector<core::KnownDistanceWalk> walks{walkAt(1.8, 21, 0.5, 0.0, 1),
                                               walkAt(1.85, 15, 0.5, 0.0, 2)};
    const core::StepLengthFit fit = core::fitStepLength(walks);
    QVERIFY(!fit.adaptive);
    QCOMPARE(fit.settings.k_per_hz, 0.0);
    BELTNAV_COMPARE_NEAR(fit.settings.k, core::fitK(walks), 1e-12);
    BELTNAV_COMPARE_NEAR(fit.settings.k, 0.5, 1e-12);

    // Walks at one exact pace have no slope to find, even when the caller allows any spread
    // (min_frequency_spread_hz = 0): the frequency term is then rounding noise, and fitting it
    // gave K(1.2 Hz) = 7.8e11 and K(2.4 Hz) = 0. A fixed K it is.
    const std::vector<core::KnownDistanceWalk> one_pace{walkAt(1.8, 20, 0.48, 0.0, 3),
                                                        walkAt(1.8, 20, 0.50, 0.0, 4),
                                                        walkAt(1.8, 20, 0.52, 0.0, 5)};
    const core::StepLengthFit any = core::fitStepLength(one_pace, core::StepLengthSettings{}, 0.0);
    QVERIFY(!any.adaptive && !any.tabulated);
    QCOMPARE(any.settings.k_per_hz, 0.0);
    BELTNAV_COMPARE_NEAR(any.settings.k, core::fitK(one_pace), 1e-12);
    const core::StepLengthModel model(any.settings);
    BELTNAV_COMPARE_NEAR(model.gain(1.2), model.gain(2.4), 1e-12);

    // Nor do two walks at one pace make two points of a table (a division by a zero spacing).
    const std::vector<core::KnownDistanceWalk> four{
        walkAt(1.6, 20, 0.5, 0.0, 6), walkAt(1.8, 20, 0.5, 0.0, 7), walkAt(1.8, 20, 0.5, 0.0, 8),
        walkAt(2.0, 20, 0.5, 0.0, 9)};
    const core::StepLengthFit table = core::fitStepLength(four, core::StepLengthSettings{}, 0.0);
    QVERIFY(table.tabulated);
    QCOMPARE(table.settings.k_table.size(), std::size_t{3});
    for (const double f : {1.5, 1.7, 1.8, 1.9, 2.1})
        BELTNAV_COMPARE_NEAR(core::StepLengthModel(table.settings).gain(f), 0.5, 1e-9);
}

QTEST_APPLESS_MAIN(TestStepLength)
#include "test_step_length.moc"
