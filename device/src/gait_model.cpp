// Physical walking model of the virtual belt module: see gait_model.h and docs/simulator.md.
#include "beltnav/device/gait_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace beltnav::device {

namespace {

using core::kPi;
using core::kStandardGravity_mps2;

// 10-point Gauss–Legendre rule on [-1, 1]: the turn integrand cos/sin(ψ(σ)) is smooth, so
// positions inside a corner are exact to ~1e-12 m without storing a table.
constexpr double kGlNodes[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244,
                                0.8650633666889845, 0.9739065285171717};
constexpr double kGlWeights[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820,
                                  0.1494513491505806, 0.0666713443086881};

// Smootherstep S(σ) = 6σ⁵ − 15σ⁴ + 10σ³ and its derivatives: zero rate and acceleration at
// both ends, so heading and envelopes start and stop without jerks in the angular rate.
double smooth(double x) {
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}
double smoothD(double x) {
    return 30.0 * x * x * (x - 1.0) * (x - 1.0);
}
double smoothDd(double x) {
    return 60.0 * x * (2.0 * x - 1.0) * (x - 1.0);
}

template <typename F>
Vec2 integrateHeading(double sigma, F heading) {
    // ∫₀^σ (cos ψ, sin ψ) dσ' with the Gauss–Legendre rule mapped to [0, σ].
    Vec2 sum = Vec2::Zero();
    const double half = 0.5 * sigma;
    for (int i = 0; i < 5; ++i) {
        for (const double sign : {-1.0, 1.0}) {
            const double psi = heading(half * (1.0 + sign * kGlNodes[i]));
            sum += kGlWeights[i] * Vec2(std::cos(psi), std::sin(psi));
        }
    }
    return half * sum;
}

double evalPoly(const double c[6], double x, int derivative) {
    switch (derivative) {
        case 0:
            return c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
        case 1:
            return c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
        default:
            return 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
    }
}

}  // namespace

double loadingDipDepth_m(double speed_mps) {
    constexpr double kDepth_m = 0.0055;
    constexpr double kFullBelow_mps = 0.5;
    constexpr double kGoneAbove_mps = 1.3;
    const double x =
        std::clamp((speed_mps - kFullBelow_mps) / (kGoneAbove_mps - kFullBelow_mps), 0.0, 1.0);
    return kDepth_m * (1.0 - smooth(x));
}

void quinticHermite(double p0, double v0, double a0, double p1, double v1, double a1,
                    double duration, double c[6]) {
    // In normalised time x = t/duration; c holds the coefficients in x.
    const double d = duration;
    c[0] = p0;
    c[1] = v0 * d;
    c[2] = 0.5 * a0 * d * d;
    const double dp = p1 - c[0] - c[1] - c[2];
    const double dv = v1 * d - c[1] - 2.0 * c[2];
    const double da = a1 * d * d - 2.0 * c[2];
    c[3] = 10.0 * dp - 4.0 * dv + 0.5 * da;
    c[4] = -15.0 * dp + 7.0 * dv - da;
    c[5] = 6.0 * dp - 3.0 * dv + 0.5 * da;
}

GaitModel::GaitModel(const WalkerSettings& walker, const std::vector<Vec2>& path_m, double start_s)
    : walker_(walker) {
    const double L = walker.leg_length_m;
    const double v = walker.speed_mps;
    if (!(L > 0.3 && L < 2.0) || !(v > 0.05 && v < 4.0)) {
        throw std::invalid_argument("walker: leg length or speed out of range");
    }
    if (!(walker.transition_fraction > 0.0 && walker.transition_fraction <= 0.8)) {
        throw std::invalid_argument("walker: transition_fraction must be in (0, 0.8]");
    }
    if (!(walker.loading_dip_m < 0.05) ||
        !(walker.loading_dip_width_s >= 0.01 && walker.loading_dip_width_s <= 0.2) ||
        !(std::abs(walker.loading_dip_delay_s) <= 0.2)) {
        throw std::invalid_argument(
            "walker: loading dip below 5 cm, its width 0.01-0.2 s and its delay within 0.2 s");
    }
    diagnostics_.loading_dip_m =
        walker.loading_dip_m < 0.0 ? loadingDipDepth_m(v) : walker.loading_dip_m;
    const double natural_step =
        walker.step_length_m > 0.0
            ? walker.step_length_m
            : walker.step_length_coeff * L *
                  std::pow(v / std::sqrt(kStandardGravity_mps2 * L), walker.step_length_exponent);
    buildPath(path_m, natural_step);
    buildGait(natural_step, start_s);
}

void GaitModel::buildPath(const std::vector<Vec2>& path_m, double natural_step_m) {
    std::vector<Vec2> points;
    for (const Vec2& p : path_m) {
        if (points.empty() || (p - points.back()).norm() > 1e-9) {
            points.push_back(p);
        }
    }
    if (points.size() < 2) {
        throw std::invalid_argument("path: needs at least two distinct points");
    }
    const std::size_t legs = points.size() - 1;
    std::vector<double> length(legs), heading(legs), turn(legs + 1, 0.0), turn_len(legs + 1, 0.0),
        cut(legs + 1, 0.0);
    for (std::size_t i = 0; i < legs; ++i) {
        const Vec2 d = points[i + 1] - points[i];
        length[i] = d.norm();
        heading[i] = std::atan2(d.y(), d.x());
    }
    const double max_rate = walker_.max_turn_rate_dps * core::kDegToRad;
    for (std::size_t j = 1; j < legs; ++j) {
        const double dpsi = core::wrapAngle_rad(heading[j] - heading[j - 1]);
        if (std::abs(dpsi) < 1e-9) {
            continue;
        }
        if (std::abs(dpsi) > 170.0 * core::kDegToRad) {
            throw std::invalid_argument("path: corners sharper than 170 degrees are not walkable");
        }
        // Long enough for `turn_steps` steps and for the smootherstep's peak rate
        // (1.875·Δψ·v/Δ) to stay under the limit.
        double span = std::max(walker_.turn_steps * natural_step_m,
                               1.875 * std::abs(dpsi) * walker_.speed_mps / max_rate);
        // The rounded corner starts and ends `cut` from the vertex along the two legs, so the
        // walked path rejoins the polyline: cut = Δ·J / (2 cos(Δψ/2)),
        // J = ∫₀¹ cos(Δψ·(S(σ) − ½)) dσ.
        const Vec2 chord =
            integrateHeading(1.0, [&](double x) { return dpsi * (smooth(x) - 0.5); });
        double c = span * chord.x() / (2.0 * std::cos(0.5 * dpsi));
        const double room = std::min(length[j - 1] * (j - 1 == 0 ? 1.0 : 0.5),
                                     length[j] * (j + 1 == legs ? 1.0 : 0.5));
        if (c > room) {
            span *= room / c;
            c = room;
        }
        turn[j] = dpsi;
        turn_len[j] = span;
        cut[j] = c;
        ++diagnostics_.corner_count;
    }
    double s = 0.0;
    for (std::size_t i = 0; i < legs; ++i) {
        const Vec2 dir(std::cos(heading[i]), std::sin(heading[i]));
        const double straight = length[i] - cut[i] - cut[i + 1];
        if (straight > 1e-12) {
            pieces_.push_back({s, straight, points[i] + cut[i] * dir, heading[i], 0.0});
            s += straight;
        }
        if (i + 1 < legs && turn[i + 1] != 0.0) {
            pieces_.push_back(
                {s, turn_len[i + 1], points[i + 1] - cut[i + 1] * dir, heading[i], turn[i + 1]});
            s += turn_len[i + 1];
        }
    }
    diagnostics_.distance_m = s;
}

GaitModel::PathPoint GaitModel::pathAt(double s_m) const {
    const double total = diagnostics_.distance_m;
    if (s_m < 0.0 || s_m > total) {
        // Beyond either end (only by rounding): continue along the end tangent.
        const double end = s_m < 0.0 ? 0.0 : total;
        PathPoint out = pathAt(end);
        out.position += (s_m - end) * Vec2(std::cos(out.heading_rad), std::sin(out.heading_rad));
        out.curvature_per_m = 0.0;
        out.curvature_rate_per_m2 = 0.0;
        return out;
    }
    auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s_m,
                               [](double s, const Piece& p) { return s < p.s0; });
    const Piece& piece = it == pieces_.begin() ? pieces_.front() : *(it - 1);
    const double local = s_m - piece.s0;
    PathPoint out;
    if (piece.turn == 0.0) {
        out.position =
            piece.start + local * Vec2(std::cos(piece.heading0), std::sin(piece.heading0));
        out.heading_rad = piece.heading0;
        return out;
    }
    const double sigma = std::min(1.0, local / piece.length);
    out.heading_rad = piece.heading0 + piece.turn * smooth(sigma);
    out.curvature_per_m = piece.turn * smoothD(sigma) / piece.length;
    out.curvature_rate_per_m2 = piece.turn * smoothDd(sigma) / (piece.length * piece.length);
    out.position = piece.start + piece.length * integrateHeading(sigma, [&](double x) {
                                     return piece.heading0 + piece.turn * smooth(x);
                                 });
    return out;
}

void GaitModel::buildGait(double natural_step_m, double start_s) {
    const WalkerSettings& w = walker_;
    const double L = w.leg_length_m;
    const double v = w.speed_mps;
    const double distance = diagnostics_.distance_m;
    const long n_long = std::lround(distance / natural_step_m + 2.0 - w.initiation_step_fraction -
                                    w.stopping_step_fraction);
    const int n = static_cast<int>(std::max(2L, n_long));

    foot0_side_ = w.first_step_right ? 1.0 : -1.0;  // the stance foot of the initiation step
    // Foot k (k ≥ 1) is placed at heel strike k; odd k are the initiation step's side.
    auto sideOf = [&](int k) { return (k % 2 == 0) ? foot0_side_ : -foot0_side_; };
    std::vector<double> weight(static_cast<std::size_t>(n) + 1, 0.0);
    double weight_sum = 0.0;
    for (int k = 1; k <= n; ++k) {
        double c = k == 1 ? w.initiation_step_fraction : (k == n ? w.stopping_step_fraction : 1.0);
        c *= 1.0 + 0.5 * w.step_asymmetry * sideOf(k);
        weight[static_cast<std::size_t>(k)] = c;
        weight_sum += c;
    }
    const double unit = distance / weight_sum;
    std::vector<double> step(static_cast<std::size_t>(n) + 2, 0.0), foot(step.size(), 0.0);
    for (int k = 1; k <= n; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        step[ku] = weight[ku] * unit;
        if (!(step[ku] < 1.6 * L)) {
            throw std::invalid_argument("walker: step longer than the legs allow");
        }
        foot[ku] = foot[ku - 1] + step[ku];
    }

    // Phases 0..n: stance on foot k between heel strikes k and k+1.
    phases_.resize(static_cast<std::size_t>(n) + 1);
    std::vector<double> period(phases_.size(), 0.0);
    for (int k = 0; k <= n; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        Phase& p = phases_[ku];
        p.foot_s = foot[ku];
        p.type = k == 0 ? 0 : (k == n ? 2 : 1);
        p.theta_in = k == 0 ? 0.0 : -std::asin(step[ku] / (2.0 * L));
        p.theta_out = k == n ? 0.0 : std::asin(step[ku + 1] / (2.0 * L));
        if (p.type == 1) {
            // The hip travels midpoint to midpoint, (SL_k + SL_k+1)/2, at the walking speed.
            period[ku] = 0.5 * (step[ku] + step[ku + 1]) / v;
            const double omega = (p.theta_out - p.theta_in) / period[ku];
            const double h = L * (2.0 - std::cos(p.theta_in) - std::cos(p.theta_out)) / 2.0;
            // Passive vaulting trades speed for height, L²(ω_end² − ω_mid²) = 2·g·h; with the
            // profile ω(u) = ω̄(1 + κ·cos 2πu) that is κ = g·h / (2·L²·ω̄²). A walker too slow
            // for a passive vault (κ → 1 would stall on top) pushes actively: cap it.
            p.kappa = std::min(0.9, kStandardGravity_mps2 * h / (2.0 * L * L * omega * omega));
        }
    }
    auto edgeRate = [&](std::size_t k) {
        return (phases_[k].theta_out - phases_[k].theta_in) * (1.0 + phases_[k].kappa) / period[k];
    };
    // Initiation and stopping: θ = Δ(2u³ − u⁴) from rest (mirrored at the stop) reaches the
    // steady rate 2Δ/T at the heel strike, so T follows from the neighbouring steady phase.
    const auto nu = static_cast<std::size_t>(n);
    period[0] = 2.0 * phases_[0].theta_out / edgeRate(1);
    period[nu] = 2.0 * (-phases_[nu].theta_in) / edgeRate(nu - 1);

    t_.assign(phases_.size() + 1, start_s);
    for (std::size_t k = 0; k < phases_.size(); ++k) {
        t_[k + 1] = t_[k] + period[k];
    }

    // Step-to-step transitions: around heel strike k the pendulum arcs of the two legs are
    // joined by a quintic matching position, velocity and acceleration at both window edges.
    window_half_.assign(phases_.size(), 0.0);
    window_x_.assign(phases_.size(), Quintic{});
    window_z_.assign(phases_.size(), Quintic{});
    for (std::size_t k = 1; k <= nu; ++k) {
        const double half = 0.5 * w.transition_fraction * std::min(period[k - 1], period[k]);
        const Sagittal a = pendulum(k - 1, t_[k] - half);
        const Sagittal b = pendulum(k, t_[k] + half);
        window_half_[k] = half;
        for (auto* q : {&window_x_[k], &window_z_[k]}) {
            q->t0 = t_[k] - half;
            q->duration = 2.0 * half;
        }
        quinticHermite(a.x.v, a.x.d, a.x.dd, b.x.v, b.x.d, b.x.dd, 2.0 * half, window_x_[k].c);
        quinticHermite(a.z.v, a.z.d, a.z.dd, b.z.v, b.z.d, b.z.dd, 2.0 * half, window_z_[k].c);
    }

    // Gait clock φ: k at heel strike k (phase 0 starts at 0), smooth (C²) in between.
    std::vector<double> slope(phases_.size() + 1, 0.0);
    slope[0] = 1.0 / period[0];
    slope[phases_.size()] = 1.0 / period[nu];
    for (std::size_t k = 1; k < phases_.size(); ++k) {
        slope[k] = 2.0 / (period[k - 1] + period[k]);
    }
    phase_clock_.assign(phases_.size(), Quintic{});
    for (std::size_t k = 0; k < phases_.size(); ++k) {
        phase_clock_[k].t0 = t_[k];
        phase_clock_[k].duration = period[k];
        quinticHermite(static_cast<double>(k), slope[k], 0.0, static_cast<double>(k + 1),
                       slope[k + 1], 0.0, period[k], phase_clock_[k].c);
    }

    steps_.clear();
    for (int k = 1; k <= n; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        const PathPoint p = pathAt(foot[ku]);
        const Vec2 normal(-std::sin(p.heading_rad), std::cos(p.heading_rad));
        const Vec2 at = p.position + 0.5 * w.step_width_m * sideOf(k) * normal;
        steps_.push_back({k - 1, t_[ku], sideOf(k) > 0 ? Foot::Left : Foot::Right, step[ku], at.x(),
                          at.y(), p.heading_rad});
    }

    diagnostics_.step_count = n;
    diagnostics_.step_length_m = unit;
    diagnostics_.step_period_s = unit / v;
    diagnostics_.step_frequency_hz = v / unit;
    diagnostics_.vertical_excursion_m = L - std::sqrt(L * L - 0.25 * unit * unit);
    diagnostics_.pendulum_kappa = phases_[nu / 2].kappa;
}

GaitModel::Sagittal GaitModel::pendulum(std::size_t k, double t) const {
    const Phase& p = phases_[k];
    const double period = t_[k + 1] - t_[k];
    const double u = (t - t_[k]) / period;
    const double span = p.theta_out - p.theta_in;
    double th = 0.0, thd = 0.0, thdd = 0.0;
    if (p.type == 0) {
        th = span * u * u * u * (2.0 - u);
        thd = span * u * u * (6.0 - 4.0 * u) / period;
        thdd = span * 12.0 * u * (1.0 - u) / (period * period);
    } else if (p.type == 2) {
        const double r = 1.0 - u;
        th = p.theta_out - span * r * r * r * (2.0 - r);
        thd = span * r * r * (6.0 - 4.0 * r) / period;
        thdd = -span * 12.0 * r * (1.0 - r) / (period * period);
    } else {
        const double a = 2.0 * kPi * u;
        th = p.theta_in + span * (u + p.kappa * std::sin(a) / (2.0 * kPi));
        thd = span * (1.0 + p.kappa * std::cos(a)) / period;
        thdd = -span * p.kappa * 2.0 * kPi * std::sin(a) / (period * period);
    }
    const double L = walker_.leg_length_m;
    const double s = std::sin(th), c = std::cos(th);
    Sagittal out;
    out.x = {p.foot_s + L * s, L * c * thd, L * (c * thdd - s * thd * thd)};
    out.z = {L * c, -L * s * thd, -L * (s * thdd + c * thd * thd)};
    return out;
}

GaitModel::Sagittal GaitModel::sagittal(double t) const {
    const double L = walker_.leg_length_m;
    if (t <= t_.front()) {
        return {{0.0, 0.0, 0.0}, {L, 0.0, 0.0}};
    }
    if (t >= t_.back()) {
        return {{diagnostics_.distance_m, 0.0, 0.0}, {L, 0.0, 0.0}};
    }
    const auto k =
        static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    std::size_t window = 0;
    if (k >= 1 && t < t_[k] + window_half_[k]) {
        window = k;
    } else if (k + 1 < phases_.size() && t >= t_[k + 1] - window_half_[k + 1]) {
        window = k + 1;
    }
    if (window == 0) {
        return pendulum(k, t);
    }
    auto eval = [t](const Quintic& q) {
        const double x = (t - q.t0) / q.duration;
        return Jet{evalPoly(q.c, x, 0), evalPoly(q.c, x, 1) / q.duration,
                   evalPoly(q.c, x, 2) / (q.duration * q.duration)};
    };
    return {eval(window_x_[window]), eval(window_z_[window])};
}

GaitModel::Jet GaitModel::gaitPhase(double t) const {
    if (t <= t_.front()) {
        return {0.0, 0.0, 0.0};
    }
    if (t >= t_.back()) {
        return {static_cast<double>(phases_.size()), 0.0, 0.0};
    }
    const auto k =
        static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const Quintic& q = phase_clock_[k];
    const double x = (t - q.t0) / q.duration;
    return {evalPoly(q.c, x, 0), evalPoly(q.c, x, 1) / q.duration,
            evalPoly(q.c, x, 2) / (q.duration * q.duration)};
}

GaitModel::Jet GaitModel::envelope(double t) const {
    const double t_first = t_[1];
    const double t_last = t_[t_.size() - 2];
    if (t <= t_.front() || t >= t_.back()) {
        return {0.0, 0.0, 0.0};
    }
    if (t < t_first) {
        const double d = t_first - t_.front();
        const double x = (t - t_.front()) / d;
        return {smooth(x), smoothD(x) / d, smoothDd(x) / (d * d)};
    }
    if (t > t_last) {
        const double d = t_.back() - t_last;
        const double x = (t - t_last) / d;
        return {1.0 - smooth(x), -smoothD(x) / d, -smoothDd(x) / (d * d)};
    }
    return {1.0, 0.0, 0.0};
}

GaitModel::Jet GaitModel::loadingDip(double t) const {
    // z = −d·Σ_k exp(−x²/2), x = (t − t_k − delay)/σ over the heel strikes k = 1..n; beyond 8σ
    // a term is below 1e-14 of the depth and is left out.
    Jet out;
    const double d = diagnostics_.loading_dip_m;
    if (d == 0.0) {
        return out;
    }
    const double sigma = walker_.loading_dip_width_s;
    const double centre = t - walker_.loading_dip_delay_s;
    const std::size_t last = t_.size() - 2;  // heel strikes are t_[1] .. t_[n]
    auto it = std::lower_bound(t_.begin() + 1, t_.begin() + static_cast<long>(last) + 1,
                               centre - 8.0 * sigma);
    for (; it != t_.begin() + static_cast<long>(last) + 1 && *it < centre + 8.0 * sigma; ++it) {
        const double x = (centre - *it) / sigma;
        const double g = std::exp(-0.5 * x * x);
        out.v -= d * g;
        out.d += d * x * g / sigma;
        out.dd -= d * (x * x - 1.0) * g / (sigma * sigma);
    }
    return out;
}

BodyState GaitModel::at(double t_s) const {
    const WalkerSettings& w = walker_;
    Sagittal sg = sagittal(t_s);
    const Jet dip = loadingDip(t_s);
    sg.z.v += dip.v;
    sg.z.d += dip.d;
    sg.z.dd += dip.dd;
    const Jet phi = gaitPhase(t_s);
    const Jet env = envelope(t_s);

    // f(t) = E(t)·g(φ(t)) for an oscillation g with derivatives g1, g2 in φ.
    auto modulate = [&](double amplitude, double g, double g1, double g2) {
        return Jet{amplitude * env.v * g, amplitude * (env.d * g + env.v * g1 * phi.d),
                   amplitude * (env.dd * g + 2.0 * env.d * g1 * phi.d +
                                env.v * (g2 * phi.d * phi.d + g1 * phi.dd))};
    };
    const double a1 = kPi * phi.v;
    const double a2 = kPi * (phi.v + 0.2);
    const double a3 = 2.0 * kPi * phi.v;
    const Jet lateral = modulate(foot0_side_ * w.lateral_sway_m, std::sin(a1), kPi * std::cos(a1),
                                 -kPi * kPi * std::sin(a1));
    const Jet roll = modulate(foot0_side_ * w.pelvis_roll_deg * core::kDegToRad, std::sin(a2),
                              kPi * std::cos(a2), -kPi * kPi * std::sin(a2));
    const Jet yaw_osc = modulate(-foot0_side_ * w.pelvis_yaw_deg * core::kDegToRad, std::cos(a1),
                                 -kPi * std::sin(a1), -kPi * kPi * std::cos(a1));
    const Jet pitch = modulate(w.pelvis_pitch_deg * core::kDegToRad, std::sin(a3),
                               2.0 * kPi * std::cos(a3), -4.0 * kPi * kPi * std::sin(a3));

    const PathPoint path = pathAt(sg.x.v);
    const double psi = path.heading_rad;
    const double psid = path.curvature_per_m * sg.x.d;
    const double psidd =
        path.curvature_rate_per_m2 * sg.x.d * sg.x.d + path.curvature_per_m * sg.x.dd;
    const Vec2 tang(std::cos(psi), std::sin(psi));
    const Vec2 norm(-std::sin(psi), std::cos(psi));
    const double y = lateral.v, yd = lateral.d, ydd = lateral.dd;

    BodyState b;
    b.t_s = t_s;
    b.heading_rad = psi;
    const Vec2 ph = path.position + y * norm;
    const Vec2 vh = (sg.x.d - y * psid) * tang + yd * norm;
    const Vec2 ah = (sg.x.dd - 2.0 * yd * psid - y * psidd) * tang +
                    (sg.x.d * psid + ydd - y * psid * psid) * norm;
    b.position_m = Vec3(ph.x(), ph.y(), sg.z.v);
    b.velocity_mps = Vec3(vh.x(), vh.y(), sg.z.d);
    b.acceleration_mps2 = Vec3(ah.x(), ah.y(), sg.z.dd);

    // Pelvis attitude R = Rz(ψ + yaw)·Ry(pitch)·Rx(roll); body rates from the ZYX Euler rates.
    const double yw = psi + yaw_osc.v, ywd = psid + yaw_osc.d, ywdd = psidd + yaw_osc.dd;
    const double th = pitch.v, thd = pitch.d, thdd = pitch.dd;
    const double ph_ = roll.v, phd = roll.d, phdd = roll.dd;
    const double sf = std::sin(ph_), cf = std::cos(ph_), st = std::sin(th), ct = std::cos(th);
    b.world_from_body =
        (Eigen::AngleAxisd(yw, Vec3::UnitZ()) * Eigen::AngleAxisd(th, Vec3::UnitY()) *
         Eigen::AngleAxisd(ph_, Vec3::UnitX()))
            .toRotationMatrix();
    b.rate_body_radps = Vec3(phd - ywd * st, thd * cf + ywd * ct * sf, -thd * sf + ywd * ct * cf);
    b.angular_accel_body_radps2 = Vec3(
        phdd - ywdd * st - ywd * thd * ct,
        thdd * cf - thd * phd * sf + ywdd * ct * sf - ywd * thd * st * sf + ywd * phd * ct * cf,
        -thdd * sf - thd * phd * cf + ywdd * ct * cf - ywd * thd * st * cf - ywd * phd * ct * sf);
    return b;
}

}  // namespace beltnav::device
