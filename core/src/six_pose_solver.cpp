// Six-pose accelerometer least squares, its uncertainties and the leave-one-pose-out check.
#include "beltnav/core/six_pose_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace beltnav::core {

namespace {

constexpr double kMgPerMps2 = 1000.0 / kStandardGravity_mps2;
// Leave-one-out fits worse conditioned than this are not solvable (rank lost with the pose).
constexpr double kLooMaxCondition = 1e8;

using MatX4 = Eigen::Matrix<double, Eigen::Dynamic, 4>;
using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using Mat4 = Eigen::Matrix4d;

struct LinearFit {
    bool ok = false;
    double condition = kNaN;
    Mat3 m = Mat3::Identity();  // A⁻¹
    Vec3 c = Vec3::Zero();      // −A⁻¹·b
    Mat4 p = Mat4::Zero();      // (HᵀH)⁻¹ of the normalised H
    Vec3 rss = Vec3::Zero();    // per output axis, m²/s⁴
};

Vec3 truth(const StaticPose& pose, double g) {
    return pose.up_direction.normalized() * g;
}

// Least squares over every pose except `skip` (-1: none). H rows are [V/g, 1] so that both
// parameter blocks have the same scale and the condition number means something.
LinearFit fitPoses(std::span<const StaticPose> poses, double g, int skip) {
    const Eigen::Index n = static_cast<Eigen::Index>(poses.size()) - (skip >= 0 ? 1 : 0);
    LinearFit fit;
    if (n < 4) {
        return fit;
    }
    MatX4 h(n, 4);
    MatX3 y(n, 3);
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
        if (static_cast<int>(k) == skip) {
            continue;
        }
        h.row(row) << poses[k].mean_reading_mps2.transpose() / g, 1.0;
        y.row(row) = truth(poses[k], g).transpose();
        ++row;
    }
    // Thin U and V need a dynamic column count.
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(h, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::Vector4d sv = svd.singularValues();
    fit.condition = sv(3) > 0.0 ? sv(0) / sv(3) : std::numeric_limits<double>::infinity();
    if (!(fit.condition < kLooMaxCondition)) {
        return fit;
    }
    const Eigen::Matrix<double, 4, 3> x = svd.solve(y);
    fit.m = x.topRows<3>().transpose() / g;
    fit.c = x.row(3).transpose();
    const Mat4 v = svd.matrixV();
    fit.p = v * sv.cwiseInverse().cwiseAbs2().asDiagonal() * v.transpose();
    fit.rss = (h * x - y).colwise().squaredNorm().transpose();
    fit.ok = true;
    return fit;
}

double residualMg(const LinearFit& fit, const StaticPose& pose, double g) {
    return (fit.m * pose.mean_reading_mps2 + fit.c - truth(pose, g)).norm() * kMgPerMps2;
}

SixPoseResult refuse(FitStatus status, std::string reason) {
    SixPoseResult r;
    r.status = status;
    r.reason = std::move(reason);
    return r;
}

}  // namespace

void SixPoseResult::applyTo(Calibration& cal) const {
    cal.accel_inv_a = inv_a;
    cal.accel_bias_mps2 = bias_mps2;
}

SixPoseResult SixPoseSolver::solve(std::span<const StaticPose> poses) const {
    const double g = settings_.gravity_mps2;
    if (!(std::isfinite(g) && g > 0.0)) {
        return refuse(FitStatus::kNonFiniteInput, "reference gravity must be positive");
    }
    const int n = static_cast<int>(poses.size());
    if (n < settings_.min_poses || n < 4) {
        std::ostringstream why;
        why << n << " poses given, at least " << std::max(settings_.min_poses, 4) << " needed";
        return refuse(FitStatus::kTooFewSamples, why.str());
    }
    for (int k = 0; k < n; ++k) {
        const StaticPose& pose = poses[static_cast<std::size_t>(k)];
        if (!pose.mean_reading_mps2.allFinite() || !pose.up_direction.allFinite() ||
            !(pose.up_direction.norm() > 0.0)) {
            std::ostringstream why;
            why << "pose " << k << " has a non-finite reading or no up direction";
            return refuse(FitStatus::kNonFiniteInput, why.str());
        }
    }

    const LinearFit fit = fitPoses(poses, g, -1);
    if (!fit.ok || fit.condition > settings_.max_condition) {
        std::ostringstream why;
        why << "poses do not span three axes (condition number " << fit.condition << " > "
            << settings_.max_condition << ")";
        SixPoseResult r = refuse(FitStatus::kDegenerate, why.str());
        r.condition_number = fit.condition;
        return r;
    }
    const Eigen::FullPivLU<Mat3> lu(fit.m);
    if (!lu.isInvertible()) {
        return refuse(FitStatus::kDegenerate, "fitted A⁻¹ is singular");
    }

    SixPoseResult r;
    r.status = FitStatus::kOk;
    r.condition_number = fit.condition;
    r.inv_a = fit.m;
    const Mat3 a = lu.inverse();
    r.bias_mps2 = -a * fit.c;

    const int dof = n - 4;
    if (dof > 0) {
        // θ_i = [g·A⁻¹_i, c_i] has covariance σ_i²·P. To first order b = −A·c moves by
        // δb = −A·(δA⁻¹·b + δc), whose i-th inner term is [b/g; 1]ᵀ·δθ_i.
        const Vec3 sigma2 = fit.rss / dof;
        Eigen::Vector4d z;
        z << r.bias_mps2 / g, 1.0;
        const double zpz = z.dot(fit.p * z);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                r.inv_a_std(i, j) = std::sqrt(sigma2(i) * fit.p(j, j)) / g;
            }
        }
        const Mat3 cov_b = a * (sigma2 * zpz).asDiagonal() * a.transpose();
        r.bias_std_mps2 = cov_b.diagonal().cwiseSqrt();
    }

    r.residual_mg.resize(static_cast<std::size_t>(n));
    double sum2 = 0.0;
    for (int k = 0; k < n; ++k) {
        const double e = residualMg(fit, poses[static_cast<std::size_t>(k)], g);
        r.residual_mg[static_cast<std::size_t>(k)] = e;
        sum2 += e * e;
    }
    r.rms_residual_mg = std::sqrt(sum2 / n);

    r.loo_rms_residual_mg.assign(static_cast<std::size_t>(n), kNaN);
    r.loo_predicted_residual_mg.assign(static_cast<std::size_t>(n), kNaN);
    std::vector<int>& candidates = r.outlier_candidates;
    for (int j = 0; j < n; ++j) {
        const LinearFit loo = fitPoses(poses, g, j);
        if (!loo.ok) {
            continue;
        }
        double loo_sum2 = 0.0;
        for (int k = 0; k < n; ++k) {
            if (k != j) {
                const double e = residualMg(loo, poses[static_cast<std::size_t>(k)], g);
                loo_sum2 += e * e;
            }
        }
        const double loo_rms = std::sqrt(loo_sum2 / (n - 1));
        const double predicted = residualMg(loo, poses[static_cast<std::size_t>(j)], g);
        r.loo_rms_residual_mg[static_cast<std::size_t>(j)] = loo_rms;
        r.loo_predicted_residual_mg[static_cast<std::size_t>(j)] = predicted;
        const bool candidate = r.rms_residual_mg > settings_.outlier_ratio * loo_rms &&
                               predicted >= settings_.outlier_min_residual_mg;
        if (candidate) {
            candidates.push_back(j);
        }
    }
    // Best first. Those that tie with the best (leaving them out fits the rest exactly, to
    // rounding at 1e-13 mg, or as well within a millionth) come in the poses' order, so that
    // rounding does not pick which is named.
    const auto loo = [&](int k) { return r.loo_rms_residual_mg[static_cast<std::size_t>(k)]; };
    std::sort(candidates.begin(), candidates.end(),
              [&](int x, int y) { return loo(x) < loo(y) || (loo(x) == loo(y) && x < y); });
    if (!candidates.empty()) {
        const double best = loo(candidates.front());
        const auto tied_end = std::find_if(candidates.begin(), candidates.end(), [&](int k) {
            return loo(k) > best + 1e-6 * (1.0 + best);
        });
        std::sort(candidates.begin(), tied_end);
    }
    r.outlier_index = candidates.empty() ? -1 : candidates[0];
    r.outlier_alternative_index = candidates.size() < 2 ? -1 : candidates[1];
    r.outlier_ambiguous = candidates.size() >= 2;
    return r;
}

}  // namespace beltnav::core
