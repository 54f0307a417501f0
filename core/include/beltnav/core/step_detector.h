// Step detection on the acceleration magnitude a3D, eq. (7) and section IV.1 of the paper:
// moving-average filter, max/min peak thresholds with the peak-merge time rule, and a step
// declared at the zero crossing (around 1 g) that follows a max and a min peak.
#pragma once

#include <cstdint>
#include <optional>

#include "beltnav/core/types.h"

namespace beltnav::core {

/// One detected step. Times are sample times (s) as passed to StepDetector::update().
struct StepEvent {
    std::int64_t index = 0;   ///< 0-based count of steps since reset
    double t_s = 0.0;         ///< time of the zero crossing that completed the step
    double a_max_mps2 = 0.0;  ///< filtered a3D at the step's max peak
    double t_max_s = 0.0;
    double a_min_mps2 = 0.0;  ///< filtered a3D at the step's min peak
    double t_min_s = 0.0;
};

// StepDetectorSettings, StepDetectorDiagnostics and class StepDetector are declared below by
// the step-detection implementation. Contract the rest of core relies on:
//   explicit StepDetector(const StepDetectorSettings& = {});
//   void reset();
//   std::optional<StepEvent> update(double t_s, const Vec3& accel_mps2);  // calibrated accel
//   double filteredA3d_mps2() const;  // last filtered a3D
//   const StepDetectorDiagnostics& diagnostics() const;
//   const StepDetectorSettings& settings() const;

}  // namespace beltnav::core
