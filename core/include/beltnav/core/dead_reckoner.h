// Dead reckoning in the navigation frame: at each step x += SL·cos ψ, y += SL·sin ψ
// (nav x, y horizontal; ψ counter-clockwise from nav x), keeping the path one point per step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "beltnav/core/types.h"

namespace beltnav::core {

struct DeadReckonerSettings {
    double x0_m = 0.0;  ///< start position
    double y0_m = 0.0;
    /// Path points reserved at construction and reset (one per step; 4096 ≈ 45 min of walking).
    std::size_t reserve_steps = 4096;
    /// 0: keep every step. Otherwise the path stops growing at this many points (the position
    /// still advances), so a long session cannot grow without bound.
    std::size_t max_path_points = 0;
};

/// One point of the path: the position after a step.
struct PathPoint {
    double t_s = 0.0;
    double x_m = 0.0;
    double y_m = 0.0;
    double heading_rad = 0.0;  ///< heading the step was taken along
    double length_m = 0.0;     ///< step length
};

struct DeadReckonerDiagnostics {
    std::int64_t steps = 0;
    double distance_m = 0.0;  ///< sum of step lengths
    bool path_full = false;   ///< max_path_points reached
};

class DeadReckoner {
  public:
    explicit DeadReckoner(const DeadReckonerSettings& settings = {});
    void reset();

    /// Advances by one step of `length_m` along `heading_rad`; returns the new path point.
    PathPoint update(double t_s, double length_m, double heading_rad);

    double x_m() const { return x_m_; }
    double y_m() const { return y_m_; }
    const std::vector<PathPoint>& path() const { return path_; }
    const DeadReckonerDiagnostics& diagnostics() const { return diag_; }
    const DeadReckonerSettings& settings() const { return settings_; }

  private:
    DeadReckonerSettings settings_;
    DeadReckonerDiagnostics diag_;
    double x_m_ = 0.0;
    double y_m_ = 0.0;
    std::vector<PathPoint> path_;
};

}  // namespace beltnav::core
