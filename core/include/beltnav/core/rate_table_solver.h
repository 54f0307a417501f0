// Rate-table gyroscope calibration, paper eq. (6): least squares for A⁻¹ from known table rates
// and the mean readings at those rates, after removing the bias measured at rest.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// One plateau of the rate table: the rate it turned at and the mean gyro reading.
struct RatePoint {
    Vec3 table_rate_radps = Vec3::Zero();    ///< true rate in the sensor frame
    Vec3 mean_reading_radps = Vec3::Zero();  ///< datasheet-scaled mean over the plateau
};

struct RateTableSettings {
    /// Refuse when the table rates, as a matrix of rows, are worse conditioned than this: they
    /// do not exercise all three axes. Rates about x, y and z alone give 1.
    double max_condition = 100.0;
};

struct RateTableResult {
    FitStatus status = FitStatus::kTooFewSamples;
    std::string reason;  ///< empty when status is kOk
    bool ok() const { return status == FitStatus::kOk; }

    Mat3 inv_a = Mat3::Identity();          ///< A⁻¹ with u = A⁻¹·(V − bias at rest)
    Mat3 inv_a_std = Mat3::Constant(kNaN);  ///< 1σ per entry; NaN with only three rates
    Vec3 rest_bias_radps = Vec3::Zero();    ///< the bias that was subtracted
    double condition_number = kNaN;         ///< of the compensated readings V − bias
    std::vector<double> residual_dps;       ///< per rate: |A⁻¹·(V − bias) − u| (°/s)
    double rms_residual_dps = kNaN;

    /// Copies A⁻¹ into `cal` and folds the rest bias, measured at `rest_temperature_degc`, into
    /// the gyro temperature polynomial (Calibration::foldGyroRestBias).
    void applyTo(Calibration& cal, double rest_temperature_degc) const;
};

class RateTableSolver {
  public:
    explicit RateTableSolver(const RateTableSettings& settings = {}) : settings_(settings) {}
    /// `rest_bias_radps`: mean reading at rest (or the temperature bias at the table's
    /// temperature), subtracted from every reading before the fit.
    RateTableResult solve(std::span<const RatePoint> points, const Vec3& rest_bias_radps) const;
    const RateTableSettings& settings() const { return settings_; }

  private:
    RateTableSettings settings_;
};

}  // namespace beltnav::core
