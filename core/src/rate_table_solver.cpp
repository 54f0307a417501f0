// Rate-table gyroscope least squares: u = A⁻¹·(V − b_rest), nine unknowns, three per output axis.
#include "beltnav/core/rate_table_solver.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>

namespace beltnav::core {

namespace {

using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

double conditionOf(const MatX3& m) {
    const Eigen::JacobiSVD<MatX3> svd(m);
    const Vec3 sv = svd.singularValues();
    return sv(2) > 0.0 ? sv(0) / sv(2) : std::numeric_limits<double>::infinity();
}

RateTableResult refuse(FitStatus status, std::string reason) {
    RateTableResult r;
    r.status = status;
    r.reason = std::move(reason);
    return r;
}

}  // namespace

void RateTableResult::applyTo(Calibration& cal, double rest_temperature_degc) const {
    cal.gyro_inv_a = inv_a;
    cal.foldGyroRestBias(rest_bias_radps, rest_temperature_degc);
}

RateTableResult RateTableSolver::solve(std::span<const RatePoint> points,
                                       const Vec3& rest_bias_radps) const {
    const Eigen::Index n = static_cast<Eigen::Index>(points.size());
    if (n < 3) {
        std::ostringstream why;
        why << n << " table rates given, at least 3 needed";
        return refuse(FitStatus::kTooFewSamples, why.str());
    }
    if (!rest_bias_radps.allFinite()) {
        return refuse(FitStatus::kNonFiniteInput, "rest bias is not finite");
    }
    MatX3 u(n, 3);
    MatX3 v(n, 3);
    for (Eigen::Index k = 0; k < n; ++k) {
        const RatePoint& p = points[static_cast<std::size_t>(k)];
        if (!p.table_rate_radps.allFinite() || !p.mean_reading_radps.allFinite()) {
            std::ostringstream why;
            why << "rate " << k << " is not finite";
            return refuse(FitStatus::kNonFiniteInput, why.str());
        }
        u.row(k) = p.table_rate_radps.transpose();
        v.row(k) = (p.mean_reading_radps - rest_bias_radps).transpose();
    }
    // Judge the span on the true rates: the readings could look three-dimensional from noise
    // and misalignment alone.
    const double rate_condition = conditionOf(u);
    if (!(rate_condition <= settings_.max_condition)) {
        std::ostringstream why;
        why << "table rates do not span three axes (condition number " << rate_condition << " > "
            << settings_.max_condition << ")";
        return refuse(FitStatus::kDegenerate, why.str());
    }

    // Thin U and V need a dynamic column count.
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(v, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Vec3 sv = svd.singularValues();
    RateTableResult r;
    r.condition_number = sv(2) > 0.0 ? sv(0) / sv(2) : std::numeric_limits<double>::infinity();
    if (!(r.condition_number <= settings_.max_condition)) {
        std::ostringstream why;
        why << "readings do not span three axes (condition number " << r.condition_number << ")";
        return refuse(FitStatus::kDegenerate, why.str());
    }
    // Rows of V·X = U give X = (A⁻¹)ᵀ.
    const Mat3 x = svd.solve(u);
    r.status = FitStatus::kOk;
    r.inv_a = x.transpose();
    r.rest_bias_radps = rest_bias_radps;

    const MatX3 e = v * x - u;
    r.residual_dps.resize(static_cast<std::size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) {
        r.residual_dps[static_cast<std::size_t>(k)] = e.row(k).norm() * kRadToDeg;
    }
    r.rms_residual_dps = std::sqrt(e.squaredNorm() / static_cast<double>(n)) * kRadToDeg;

    if (n > 3) {
        const Mat3 vv = svd.matrixV();
        const Mat3 p = vv * sv.cwiseInverse().cwiseAbs2().asDiagonal() * vv.transpose();
        const Vec3 sigma2 = e.colwise().squaredNorm().transpose() / static_cast<double>(n - 3);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                r.inv_a_std(i, j) = std::sqrt(sigma2(i) * p(j, j));
            }
        }
    }
    return r;
}

}  // namespace beltnav::core
