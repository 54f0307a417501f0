// Six-pose accelerometer calibration (paper III.3): least squares for A⁻¹ and b from static
// poses whose gravity direction is known, with residuals, uncertainties and an outlier check.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// One static pose: the mean accelerometer reading over the pose and what it should read.
struct StaticPose {
    Vec3 mean_reading_mps2 = Vec3::Zero();  ///< datasheet-scaled, temperature-compensated mean
    /// Direction of the true specific force in the sensor frame, i.e. the axis pointing up:
    /// (1, 0, 0) when +X is up. Normalised by the solver and scaled by the reference gravity.
    Vec3 up_direction = Vec3::UnitZ();
};

struct SixPoseSettings {
    double gravity_mps2 = kStandardGravity_mps2;  ///< magnitude of the reference gravity
    int min_poses = 6;
    /// Refuse when the design matrix [V/g, 1] is worse conditioned than this (poses that do
    /// not span 3 axes). Six ±1 g poses give √3.
    double max_condition = 100.0;
    /// A pose is named an outlier when leaving it out divides the RMS pose residual by more
    /// than this ...
    double outlier_ratio = 3.0;
    /// ... and the fit without it misses that pose by at least this much (mg). Keeps noise
    /// from being called an outlier.
    double outlier_min_residual_mg = 5.0;
};

struct SixPoseResult {
    FitStatus status = FitStatus::kTooFewSamples;
    std::string reason;  ///< empty when status is kOk
    bool ok() const { return status == FitStatus::kOk; }

    Mat3 inv_a = Mat3::Identity();  ///< A⁻¹
    Vec3 bias_mps2 = Vec3::Zero();  ///< b
    /// 1σ of the entries of A⁻¹ and of b, from the residual variance and (HᵀH)⁻¹; NaN with
    /// no redundancy (fewer than 5 poses' worth of equations per axis).
    Mat3 inv_a_std = Mat3::Constant(kNaN);
    Vec3 bias_std_mps2 = Vec3::Constant(kNaN);
    double condition_number = kNaN;   ///< of the normalised design matrix [V/g, 1]
    std::vector<double> residual_mg;  ///< per pose: |A⁻¹(V − b) − g_true| (mg)
    double rms_residual_mg = kNaN;

    /// Leave-one-pose-out, per pose: RMS residual of the fit without the pose (over the other
    /// poses) and how far that fit misses the left-out pose (mg). NaN when the other poses
    /// alone do not determine the fit.
    std::vector<double> loo_rms_residual_mg;
    std::vector<double> loo_predicted_residual_mg;
    int outlier_index = -1;  ///< the pose whose removal most reduces the residual, or -1
    /// Another single removal explains the data just as well (with exactly six poses, the two
    /// poses of one axis cannot be told apart); then outlier_alternative_index names it.
    bool outlier_ambiguous = false;
    int outlier_alternative_index = -1;
    /// Every pose whose removal passes the outlier test, best first (outlier_index and
    /// outlier_alternative_index are its first two; those tying with the best, within a
    /// millionth, in the poses' order). More than two when the poses leave no
    /// redundancy to tell them apart: with +z twice and no −z, leaving out any one of ±x and
    /// ±y fits the rest exactly, so a wrong +x reading names all four.
    std::vector<int> outlier_candidates;

    /// Copies A⁻¹ and b into `cal`.
    void applyTo(Calibration& cal) const;
};

/// Solves u = A⁻¹·V − A⁻¹·b as a linear least-squares problem in the 12 unknowns of
/// [A⁻¹ | −A⁻¹b]: each pose gives u_i = A⁻¹_i·V + c_i for the three output axes i, which share
/// one design matrix H = [Vᵀ 1].
class SixPoseSolver {
  public:
    explicit SixPoseSolver(const SixPoseSettings& settings = {}) : settings_(settings) {}
    SixPoseResult solve(std::span<const StaticPose> poses) const;
    const SixPoseSettings& settings() const { return settings_; }

  private:
    SixPoseSettings settings_;
};

}  // namespace beltnav::core
