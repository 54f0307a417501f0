// Step-wise dead reckoning along the estimated heading.
#include "beltnav/core/dead_reckoner.h"

#include <algorithm>

namespace beltnav::core {

DeadReckoner::DeadReckoner(const DeadReckonerSettings& settings) : settings_(settings) {
    reset();
}

void DeadReckoner::reset() {
    diag_ = DeadReckonerDiagnostics{};
    x_m_ = settings_.x0_m;
    y_m_ = settings_.y0_m;
    path_.clear();
    path_.reserve(settings_.max_path_points > 0
                      ? std::min(settings_.reserve_steps, settings_.max_path_points)
                      : settings_.reserve_steps);
}

PathPoint DeadReckoner::update(double t_s, double length_m, double heading_rad) {
    x_m_ += length_m * std::cos(heading_rad);
    y_m_ += length_m * std::sin(heading_rad);
    ++diag_.steps;
    diag_.distance_m += length_m;
    const PathPoint p{t_s, x_m_, y_m_, heading_rad, length_m};
    if (settings_.max_path_points == 0 || path_.size() < settings_.max_path_points)
        path_.push_back(p);
    else
        diag_.path_full = true;
    return p;
}

}  // namespace beltnav::core
