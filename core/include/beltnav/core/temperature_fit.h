// Temperature bias fit, paper eq. (4): per-axis second-order polynomial of a sensor's reading at
// rest against die temperature, centred on a reference temperature, with its residuals.
#pragma once

#include <span>
#include <string>

#include "beltnav/core/calibration.h"
#include "beltnav/core/sensor_model.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// One sample at rest: die temperature and the sensor's 3-axis reading (SI).
struct TemperatureSample {
    double temperature_degc = 0.0;
    Vec3 reading = Vec3::Zero();
};

enum class TemperatureModel {
    kQuadratic,  ///< k2·τ² + k1·τ + k0, the paper's model
    kBiasOnly,   ///< k0 only: the mean, for when the temperature did not vary enough
};

struct TemperatureFitSettings {
    TemperatureModel model = TemperatureModel::kQuadratic;
    /// The quadratic is refused when max − min temperature is below this.
    double min_span_degc = 5.0;
    /// Fewer samples than this are refused (either model).
    int min_samples = 10;
    /// t_ref of τ = t − t_ref; NaN: the middle of the fitted range.
    double reference_degc = kNaN;
};

struct TemperatureFitResult {
    FitStatus status = FitStatus::kTooFewSamples;
    std::string reason;  ///< empty when status is kOk
    bool ok() const { return status == FitStatus::kOk; }

    TemperatureModel model = TemperatureModel::kQuadratic;
    TemperatureBias bias;  ///< coefficients in the reading's unit per °C^k
    double reference_degc = kNaN;
    double min_degc = kNaN;  ///< fitted range: the extremes of the samples
    double max_degc = kNaN;
    int sample_count = 0;
    Vec3 residual_rms = Vec3::Constant(kNaN);  ///< per axis, in the reading's unit
};

class TemperatureFit {
  public:
    explicit TemperatureFit(const TemperatureFitSettings& settings = {}) : settings_(settings) {}
    TemperatureFitResult fit(std::span<const TemperatureSample> samples) const;
    const TemperatureFitSettings& settings() const { return settings_; }

  private:
    TemperatureFitSettings settings_;
};

}  // namespace beltnav::core
