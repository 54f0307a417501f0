// Per-axis quadratic temperature fit by normal equations in a normalised temperature.
#include "beltnav/core/temperature_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace beltnav::core {

namespace {

TemperatureFitResult refuse(TemperatureFitResult r, FitStatus status, std::string reason) {
    r.status = status;
    r.reason = std::move(reason);
    return r;
}

}  // namespace

TemperatureFitResult TemperatureFit::fit(std::span<const TemperatureSample> samples) const {
    TemperatureFitResult r;
    r.model = settings_.model;
    r.sample_count = static_cast<int>(samples.size());
    if (r.sample_count < std::max(settings_.min_samples, 1) ||
        (settings_.model == TemperatureModel::kQuadratic && r.sample_count < 3)) {
        std::ostringstream why;
        why << r.sample_count << " samples, at least " << std::max(settings_.min_samples, 3)
            << " needed";
        return refuse(r, FitStatus::kTooFewSamples, why.str());
    }
    double lo = samples.front().temperature_degc;
    double hi = lo;
    for (const TemperatureSample& s : samples) {
        if (!std::isfinite(s.temperature_degc) || !s.reading.allFinite()) {
            return refuse(r, FitStatus::kNonFiniteInput, "a sample is not finite");
        }
        lo = std::min(lo, s.temperature_degc);
        hi = std::max(hi, s.temperature_degc);
    }
    r.min_degc = lo;
    r.max_degc = hi;
    r.reference_degc =
        std::isnan(settings_.reference_degc) ? 0.5 * (lo + hi) : settings_.reference_degc;
    if (!std::isfinite(r.reference_degc)) {
        return refuse(r, FitStatus::kNonFiniteInput, "reference temperature is not finite");
    }
    const double t_ref = r.reference_degc;

    if (settings_.model == TemperatureModel::kBiasOnly) {
        Vec3 sum = Vec3::Zero();
        for (const TemperatureSample& s : samples) {
            sum += s.reading;
        }
        r.bias.k0 = sum / r.sample_count;
    } else {
        if (!(hi - lo >= settings_.min_span_degc)) {
            std::ostringstream why;
            why << "temperature span " << hi - lo << " °C is below " << settings_.min_span_degc
                << " °C; heat or cool the module, or fit the bias only";
            return refuse(r, FitStatus::kTooNarrowSpan, why.str());
        }
        if (!(hi > lo)) {  // whatever min_span_degc says: x below would be 0/0
            return refuse(r, FitStatus::kDegenerate,
                          "every sample is at the same temperature; fit the bias only");
        }
        // Normal equations in x = (t − t_ref)/s with s the half span: powers of x stay O(1), so
        // forming HᵀH costs no precision even for long warm-up recordings.
        const double s = 0.5 * (hi - lo);
        Eigen::Matrix3d hth = Eigen::Matrix3d::Zero();
        Eigen::Matrix3d hty = Eigen::Matrix3d::Zero();  // column per axis
        for (const TemperatureSample& smp : samples) {
            const double x = (smp.temperature_degc - t_ref) / s;
            const Eigen::Vector3d h(1.0, x, x * x);
            hth.noalias() += h * h.transpose();
            hty.noalias() += h * smp.reading.transpose();
        }
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(hth, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Vec3 sv = svd.singularValues();
        // The condition of HᵀH is the square of H's; 1e-10 still leaves ~5 good digits.
        if (svd.info() != Eigen::Success || !(sv(2) > 1e-10 * sv(0))) {
            return refuse(r, FitStatus::kDegenerate,
                          "samples sit at fewer than three distinct temperatures, or far from "
                          "the reference temperature");
        }
        const Eigen::Matrix3d c = svd.solve(hty);  // rows: k0, k1·s, k2·s²
        r.bias.k0 = c.row(0).transpose();
        r.bias.k1 = c.row(1).transpose() / s;
        r.bias.k2 = c.row(2).transpose() / (s * s);
    }

    Vec3 sum2 = Vec3::Zero();
    for (const TemperatureSample& smp : samples) {
        const Vec3 e = smp.reading - r.bias.at(smp.temperature_degc - t_ref);
        sum2 += e.cwiseAbs2();
    }
    r.residual_rms = (sum2 / r.sample_count).cwiseSqrt();
    r.status = FitStatus::kOk;
    return r;
}

}  // namespace beltnav::core
