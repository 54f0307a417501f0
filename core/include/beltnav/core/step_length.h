// Step length, eq. (8): Weinberg's model SL = K·(a_max − a_min)^p, p = 1/4 by default, with
// K fitted from walks of known distance, and a speed-adaptive K(step frequency).
#pragma once

#include "beltnav/core/step_detector.h"

namespace beltnav::core {

// Contract the rest of core relies on (declared by the step-length implementation):
//   struct StepLengthSettings { ... };   // K, exponent, adaptive model coefficients
//   class StepLengthModel {
//     explicit StepLengthModel(const StepLengthSettings& = {});
//     /// Length (m) of `step`; `step_period_s` is the time since the previous step
//     /// (NaN for the first step of a walk).
//     double length_m(const StepEvent& step, double step_period_s) const;
//   };

}  // namespace beltnav::core
