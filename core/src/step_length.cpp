// Weinberg step length with speed-adaptive K, and its least-squares fits (see step_length.h).
#include "beltnav/core/step_length.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace beltnav::core {

StepLengthModel::StepLengthModel(const StepLengthSettings& settings) : settings_(settings) {}

double StepLengthModel::amplitudeTerm(const StepEvent& step) const {
    const double range = std::max(step.a_max_mps2 - step.a_min_mps2, 0.0);
    return std::pow(range, settings_.exponent);
}

namespace {

// The frequency K(f) uses for a period, shared by the model and the fit so they agree.
double effectiveFrequency(const StepLengthSettings& s, double step_period_s) {
    if (!(step_period_s > 0.0))
        return s.reference_frequency_hz;
    const double f = 1.0 / step_period_s;
    if (f < s.min_frequency_hz || f > s.max_frequency_hz)
        return s.reference_frequency_hz;
    return f;
}

// The weights of a table's points at f on the straight line between its neighbours (the end
// point beyond the table): K(f) = Σ_j weight_j·K_j. Linear in the K_j, it gives the table fit
// its first estimate.
template <typename F>
void lineWeights(const std::vector<GainPoint>& table, double f, F add) {
    if (!(f > table.front().frequency_hz)) {  // NaN included
        add(std::size_t{0}, 1.0);
        return;
    }
    if (f >= table.back().frequency_hz) {
        add(table.size() - 1, 1.0);
        return;
    }
    const auto it =
        std::upper_bound(table.begin(), table.end(), f,
                         [](double x, const GainPoint& p) { return x < p.frequency_hz; });
    const auto j = static_cast<std::size_t>(it - table.begin());  // table[j-1] <= f < table[j]
    const double u =
        (f - table[j - 1].frequency_hz) / (table[j].frequency_hz - table[j - 1].frequency_hz);
    add(j - 1, 1.0 - u);
    add(j, u);
}

double sign(double x) {
    return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

// Slope at an end of a monotone piecewise-cubic interpolant (Fritsch-Carlson, as MATLAB's
// pchip): the three-point estimate from the end interval (h0, d0) and the next (h1, d1),
// limited so that the end interval stays monotone.
double endSlope(double h0, double h1, double d0, double d1) {
    const double m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (sign(m) != sign(d0))
        return 0.0;
    if (sign(d0) != sign(d1) && std::abs(m) > 3.0 * std::abs(d0))
        return 3.0 * d0;
    return m;
}

// K(f) through the table: the monotone piecewise cubic (Fritsch-Carlson) through its points,
// the end points' K beyond them. Between two points it stays between their K (it overshoots
// nowhere), where the points lie on a line it is that line, and it follows a K that rises
// steeply and then levels off where the straight line between two paces cuts the corner.
double tableGain(const std::vector<GainPoint>& table, double f) {
    if (!(f > table.front().frequency_hz))  // NaN included
        return table.front().k;
    if (f >= table.back().frequency_hz)
        return table.back().k;
    const std::size_t n = table.size();
    const auto it =
        std::upper_bound(table.begin(), table.end(), f,
                         [](double x, const GainPoint& p) { return x < p.frequency_hz; });
    const auto j = static_cast<std::size_t>(it - table.begin()) - 1;  // in [x_j, x_j+1)
    auto h = [&](std::size_t i) { return table[i + 1].frequency_hz - table[i].frequency_hz; };
    auto d = [&](std::size_t i) { return (table[i + 1].k - table[i].k) / h(i); };
    // The slope at point i: the interval's at the ends of a two-point table, the limited
    // three-point estimate at the ends of a longer one, and inside it the weighted harmonic
    // mean of the secants on either side (0 where they differ in sign: a local extremum).
    auto slope = [&](std::size_t i) {
        if (n == 2)
            return d(0);
        if (i == 0)
            return endSlope(h(0), h(1), d(0), d(1));
        if (i == n - 1)
            return endSlope(h(n - 2), h(n - 3), d(n - 2), d(n - 3));
        const double d0 = d(i - 1), d1 = d(i);
        if (sign(d0) * sign(d1) <= 0.0)
            return 0.0;
        const double w0 = 2.0 * h(i) + h(i - 1), w1 = h(i) + 2.0 * h(i - 1);
        return (w0 + w1) / (w0 / d0 + w1 / d1);
    };
    const double hj = h(j);
    const double t = (f - table[j].frequency_hz) / hj;
    const double t2 = t * t, t3 = t2 * t;
    return (2.0 * t3 - 3.0 * t2 + 1.0) * table[j].k + (t3 - 2.0 * t2 + t) * hj * slope(j) +
           (-2.0 * t3 + 3.0 * t2) * table[j + 1].k + (t3 - t2) * hj * slope(j + 1);
}

}  // namespace

double StepLengthModel::gain(double step_period_s) const {
    const double f = effectiveFrequency(settings_, step_period_s);
    if (settings_.k_table.size() >= 2)
        return std::max(0.0, tableGain(settings_.k_table, f));
    return std::max(0.0, settings_.k + settings_.k_per_hz * (f - settings_.reference_frequency_hz));
}

double StepLengthModel::endFactor(const StepEvent& step, bool first_of_walk) const {
    return first_of_walk || step.flushed ? settings_.walk_end_fraction : 1.0;
}

double StepLengthModel::length_m(const StepEvent& step, double step_period_s) const {
    return gain(step_period_s) * amplitudeTerm(step);
}

double StepLengthModel::walkStepLength_m(const StepEvent& step, double step_period_s,
                                         bool first_of_walk) const {
    return length_m(step, step_period_s) * endFactor(step, first_of_walk);
}

namespace {

// A step's period as the pipeline gives it: none for the walk's first step, nor for one that
// comes more than max_step_period_s after the one before (a pause: a walk begins again).
double periodInWalk(const KnownDistanceWalk& w, std::size_t i) {
    if (i == 0)
        return kNaN;
    const double since = w.steps[i].t_s - w.steps[i - 1].t_s;
    return since > 0.0 && since <= w.max_step_period_s ? since : kNaN;
}
bool firstOfWalk(const KnownDistanceWalk& w, std::size_t i) {
    return std::isnan(periodInWalk(w, i));
}

// The sum and the count of a walk's in-range step frequencies (walkStepFrequency_hz()).
std::pair<double, double> inRangeFrequencies(const KnownDistanceWalk& w,
                                             const StepLengthSettings& s) {
    double sum_hz = 0.0;
    double count = 0.0;
    for (std::size_t i = 1; i < w.steps.size(); ++i) {
        const double period = w.steps[i].t_s - w.steps[i - 1].t_s;
        if (!(period > 0.0))
            continue;
        const double f = 1.0 / period;
        if (f < s.min_frequency_hz || f > s.max_frequency_hz)
            continue;
        sum_hz += f;
        count += 1.0;
    }
    return {sum_hz, count};
}

}  // namespace

double walkDistance_m(const KnownDistanceWalk& walk, const StepLengthModel& model) {
    double sum = 0.0;
    for (std::size_t i = 0; i < walk.steps.size(); ++i) {
        const double period = periodInWalk(walk, i);
        sum += model.walkStepLength_m(walk.steps[i], period, std::isnan(period));
    }
    return sum;
}

double walkStepFrequency_hz(const KnownDistanceWalk& walk, const StepLengthSettings& settings) {
    const auto [sum_hz, count] = inRangeFrequencies(walk, settings);
    return count > 0.0 ? sum_hz / count : kNaN;
}

double fitK(const std::vector<KnownDistanceWalk>& walks, double exponent) {
    StepLengthSettings s;
    s.exponent = exponent;
    return fitK(walks, s);
}

namespace {

/// S_w = Σ_i e_i·(a_max − a_min)^p over a walk's steps, e_i its walk-end factor: the walk's
/// length per unit K, as the pipeline would measure it.
double amplitudeSum(const StepLengthModel& unit, const KnownDistanceWalk& w) {
    double sum_r = 0.0;
    for (std::size_t i = 0; i < w.steps.size(); ++i)
        sum_r += unit.amplitudeTerm(w.steps[i]) * unit.endFactor(w.steps[i], firstOfWalk(w, i));
    return sum_r;
}

}  // namespace

double fitK(const std::vector<KnownDistanceWalk>& walks, const StepLengthSettings& model) {
    const StepLengthModel unit(model);
    double ss = 0.0;
    double sd = 0.0;
    for (const auto& w : walks) {
        const double sum_r = amplitudeSum(unit, w);
        ss += sum_r * sum_r;
        sd += sum_r * w.distance_m;
    }
    return ss > 0.0 ? sd / ss : kNaN;
}

namespace {

// A walk's pace: the sum of its in-range step frequencies and their count.
struct WalkPace {
    double frequency_sum_hz = 0.0;
    double steps = 0.0;
    double mean_hz() const { return frequency_sum_hz / steps; }
};

// The tabulated K(f) through three or more paces (fitStepLength()), replacing `fit`'s line
// when it can be fitted.
void fitTable(const std::vector<KnownDistanceWalk>& walks, std::vector<WalkPace> paces,
              double min_spacing_hz, StepLengthFit& fit) {
    std::sort(paces.begin(), paces.end(),
              [](const WalkPace& a, const WalkPace& b) { return a.mean_hz() < b.mean_hz(); });
    std::vector<GainPoint> table;
    WalkPace group;
    for (std::size_t i = 0; i < paces.size(); ++i) {
        if (i > 0 && paces[i].mean_hz() - paces[i - 1].mean_hz() >= min_spacing_hz) {
            table.push_back({group.mean_hz(), 0.0});
            group = {};
        }
        group.frequency_sum_hz += paces[i].frequency_sum_hz;
        group.steps += paces[i].steps;
    }
    if (group.steps > 0.0)
        table.push_back({group.mean_hz(), 0.0});
    if (table.size() < 3)
        return;

    // Each walk's steps as (frequency K(f) sees, e_i·r_i): walk w's predicted distance is
    // Σ_i e_i·r_i·K(f_i).
    StepLengthSettings model = fit.settings;
    model.k_table = table;
    const StepLengthModel unit(model);
    std::vector<std::vector<std::pair<double, double>>> terms(walks.size());
    const auto n = static_cast<Eigen::Index>(walks.size());
    const auto m = static_cast<Eigen::Index>(table.size());
    Eigen::VectorXd distance(n);
    for (std::size_t w = 0; w < walks.size(); ++w) {
        const KnownDistanceWalk& walk = walks[w];
        distance(static_cast<Eigen::Index>(w)) = walk.distance_m;
        for (std::size_t i = 0; i < walk.steps.size(); ++i) {
            const double period = periodInWalk(walk, i);
            terms[w].emplace_back(effectiveFrequency(model, period),
                                  unit.amplitudeTerm(walk.steps[i]) *
                                      unit.endFactor(walk.steps[i], std::isnan(period)));
        }
    }
    auto predict = [&](const std::vector<GainPoint>& t) {
        Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
        for (std::size_t w = 0; w < terms.size(); ++w)
            for (const auto& [f, c] : terms[w])
                out(static_cast<Eigen::Index>(w)) += c * tableGain(t, f);
        return out;
    };

    // First estimate: the straight lines between the paces, linear in the K_j, so one least
    // squares: distance_w = Σ_j K_j·M_wj with M_wj = Σ_i e_i·r_i·weight_j(f_i).
    Eigen::MatrixXd design = Eigen::MatrixXd::Zero(n, m);
    for (std::size_t w = 0; w < terms.size(); ++w)
        for (const auto& [f, c] : terms[w])
            lineWeights(table, f, [&](std::size_t j, double weight) {
                design(static_cast<Eigen::Index>(w), static_cast<Eigen::Index>(j)) += weight * c;
            });
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < m)
        return;
    Eigen::VectorXd k = qr.solve(distance);
    auto usable = [&](const Eigen::VectorXd& x) {
        for (Eigen::Index j = 0; j < m; ++j)
            if (!(std::isfinite(x(j)) && x(j) > 0.0))
                return false;
        return true;
    };
    if (!usable(k))
        return;
    auto withK = [&](const Eigen::VectorXd& x) {
        std::vector<GainPoint> t = table;
        for (Eigen::Index j = 0; j < m; ++j)
            t[static_cast<std::size_t>(j)].k = x(j);
        return t;
    };

    // Then Gauss-Newton on the monotone cubic the model follows between the paces. It is not
    // linear in the K_j (its slopes are not), but a walk at one pace depends almost only on
    // that pace's K, so a few steps from the lines' estimate converge. Each step is taken only if
    // it lowers the squared residual (halved up to 20 times otherwise). Unconstrained: a table
    // whose best K is not positive somewhere (a mistyped distance) is refused below, as the
    // lines' is above, rather than kept with a K crept to the bound.
    Eigen::VectorXd residual = predict(withK(k)) - distance;
    double cost = residual.squaredNorm();
    for (int iteration = 0; iteration < 30; ++iteration) {
        Eigen::MatrixXd jacobian(n, m);
        for (Eigen::Index j = 0; j < m; ++j) {  // central differences
            const double delta = 1e-6 * std::max(std::abs(k(j)), 1e-3);
            Eigen::VectorXd up = k, down = k;
            up(j) += delta;
            down(j) -= delta;
            jacobian.col(j) = (predict(withK(up)) - predict(withK(down))) / (2.0 * delta);
        }
        const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> step_qr(jacobian);
        if (step_qr.rank() < m)
            break;
        Eigen::VectorXd step = -step_qr.solve(residual);
        double taken = 0.0;  // the length of the step taken; 0 when none lowered the cost
        for (int halving = 0; halving < 20 && taken == 0.0; ++halving) {
            const Eigen::VectorXd next = k + step;
            if (!next.allFinite()) {
                step *= 0.5;
                continue;
            }
            const Eigen::VectorXd next_residual = predict(withK(next)) - distance;
            const double next_cost = next_residual.squaredNorm();
            if (next_cost < cost) {
                k = next;
                residual = next_residual;
                cost = next_cost;
                taken = step.norm();
            }
            step *= 0.5;
        }
        if (taken <= 1e-12 * k.norm())
            break;
    }
    if (!usable(k))
        return;
    fit.settings.k_table = withK(k);
    fit.settings.k_per_hz = 0.0;
    fit.settings.k = StepLengthModel(fit.settings).gain(kNaN);  // K at the reference frequency
    fit.tabulated = true;
    fit.rms_residual_m = std::sqrt(cost / static_cast<double>(n));
}

}  // namespace

StepLengthFit fitStepLength(const std::vector<KnownDistanceWalk>& walks,
                            const StepLengthSettings& base, double min_frequency_spread_hz) {
    StepLengthFit fit;
    fit.settings = base;
    fit.settings.k_per_hz = 0.0;
    fit.settings.k_table.clear();

    // Reference frequency: step-weighted mean of the in-range step frequencies.
    std::vector<WalkPace> walk_paces;
    double f_sum = 0.0;
    double f_count = 0.0;
    double walk_f_min = 0.0;
    double walk_f_max = 0.0;
    bool first_walk = true;
    for (const auto& w : walks) {
        const auto [wf, wn] = inRangeFrequencies(w, base);
        if (wn == 0.0)
            continue;
        f_sum += wf;
        f_count += wn;
        const double mean = wf / wn;
        walk_paces.push_back({wf, wn});
        walk_f_min = first_walk ? mean : std::min(walk_f_min, mean);
        walk_f_max = first_walk ? mean : std::max(walk_f_max, mean);
        first_walk = false;
    }
    if (f_count > 0.0)
        fit.settings.reference_frequency_hz = f_sum / f_count;
    // Paces less than a millihertz apart are one pace whatever the caller allows: the slope's
    // term would be rounding noise, fitted into an absurd K(f), and a table would hold two
    // points at one frequency.
    constexpr double kSmallestSpread_hz = 1e-3;
    const double spread_hz = std::max(min_frequency_spread_hz, kSmallestSpread_hz);
    const bool adaptive = f_count > 0.0 && walk_f_max - walk_f_min >= spread_hz;

    // Predicted distance of walk w: k·A_w + k_per_hz·B_w with A_w = Σ r_i and
    // B_w = Σ (f_i − f_ref)·r_i; solve the 2×2 (or 1×1) normal equations.
    const StepLengthModel unit(fit.settings);
    double aa = 0.0, ab = 0.0, bb = 0.0, ad = 0.0, bd = 0.0;
    std::vector<double> a_w;
    std::vector<double> b_w;
    for (const auto& w : walks) {
        double a = 0.0;
        double b = 0.0;
        for (std::size_t i = 0; i < w.steps.size(); ++i) {
            const double period = periodInWalk(w, i);
            const double r =
                unit.amplitudeTerm(w.steps[i]) * unit.endFactor(w.steps[i], std::isnan(period));
            const double f = effectiveFrequency(fit.settings, period);
            a += r;
            b += (f - fit.settings.reference_frequency_hz) * r;
        }
        aa += a * a;
        ab += a * b;
        bb += b * b;
        ad += a * w.distance_m;
        bd += b * w.distance_m;
        a_w.push_back(a);
        b_w.push_back(b);
        if (!w.steps.empty())
            ++fit.walks_used;
    }
    if (aa <= 0.0) {
        fit.settings.k = kNaN;
        return fit;
    }
    const double det = aa * bb - ab * ab;
    if (adaptive && det > 1e-12 * aa * bb) {
        fit.settings.k = (ad * bb - bd * ab) / det;
        fit.settings.k_per_hz = (aa * bd - ab * ad) / det;
        fit.adaptive = true;
    } else {
        fit.settings.k = ad / aa;
    }
    double sq = 0.0;
    for (std::size_t i = 0; i < walks.size(); ++i) {
        const double e =
            fit.settings.k * a_w[i] + fit.settings.k_per_hz * b_w[i] - walks[i].distance_m;
        sq += e * e;
    }
    fit.rms_residual_m = walks.empty() ? kNaN : std::sqrt(sq / static_cast<double>(walks.size()));
    if (fit.adaptive)
        fitTable(walks, walk_paces, spread_hz, fit);
    return fit;
}

namespace {

/// K and the squared relative errors' sum of the walks at one exponent (relative least
/// squares); NaN K when no walk has steps and a distance.
std::pair<double, double> relativeFit(const std::vector<KnownDistanceWalk>& walks,
                                      const StepLengthSettings& model) {
    const StepLengthModel unit(model);
    std::vector<double> q;
    for (const auto& w : walks) {
        if (w.steps.empty() || !(w.distance_m > 0.0))
            continue;
        q.push_back(amplitudeSum(unit, w) / w.distance_m);
    }
    double sq = 0.0;
    double sqq = 0.0;
    for (double x : q) {
        sq += x;
        sqq += x * x;
    }
    if (!(sqq > 0.0))
        return {kNaN, kNaN};
    const double k = sq / sqq;
    double cost = 0.0;
    for (double x : q)
        cost += (k * x - 1.0) * (k * x - 1.0);
    return {k, cost};
}

}  // namespace

ExponentFit fitExponent(const std::vector<KnownDistanceWalk>& walks, const StepLengthSettings& base,
                        double min_amplitude_spread, double p_min, double p_max) {
    ExponentFit fit;
    fit.settings = base;
    fit.settings.k_per_hz = 0.0;
    fit.settings.k_table.clear();
    // A grid that is empty or reaches p <= 0 (where (a_max − a_min)^p no longer grows with the
    // amplitude) fits nothing, as no walks would.
    if (!(std::isfinite(p_min) && std::isfinite(p_max) && p_min > 0.0 && p_max >= p_min)) {
        fit.settings.k = kNaN;
        return fit;
    }
    double lo = std::numeric_limits<double>::infinity();
    double hi = 0.0;
    for (const auto& w : walks) {
        if (w.steps.empty() || !(w.distance_m > 0.0))
            continue;
        double sum = 0.0;
        for (const auto& st : w.steps)
            sum += st.a_max_mps2 - st.a_min_mps2;
        const double mean = sum / static_cast<double>(w.steps.size());
        lo = std::min(lo, mean);
        hi = std::max(hi, mean);
        ++fit.walks_used;
    }
    if (fit.walks_used == 0) {
        fit.settings.k = kNaN;
        return fit;
    }
    fit.amplitude_spread = lo > 0.0 ? hi / lo : kNaN;
    const bool identifiable = fit.walks_used >= 2 && fit.amplitude_spread >= min_amplitude_spread;
    double best_p = base.exponent;
    double best_k = kNaN;
    double best_cost = std::numeric_limits<double>::infinity();
    if (!identifiable) {
        std::tie(best_k, best_cost) = relativeFit(walks, fit.settings);
    } else {
        const int n = static_cast<int>(std::floor((p_max - p_min) / 0.01 + 1e-9));
        for (int i = 0; i <= n; ++i) {
            StepLengthSettings trial = fit.settings;
            trial.exponent = p_min + 0.01 * i;
            const auto [k, cost] = relativeFit(walks, trial);
            if (cost < best_cost) {
                best_cost = cost;
                best_k = k;
                best_p = trial.exponent;
            }
        }
        fit.fitted = true;
    }
    fit.settings.exponent = best_p;
    fit.settings.k = best_k;
    fit.rms_relative_error = std::sqrt(best_cost / fit.walks_used);
    return fit;
}

}  // namespace beltnav::core
