// Which of the six calibration poses (one axis up, ±g on it) a mean accelerometer reading is
// closest to, and how far it is tilted from it.
#pragma once

#include "beltnav/core/mounting.h"
#include "beltnav/core/types.h"

namespace beltnav::core {

/// Named by the axis that points up, i.e. reads +1 g: kPlusX reads (+g, 0, 0).
enum class AxisPose { kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ };
inline constexpr int kAxisPoseCount = 6;

/// The sensor axis that points up in `pose` (the poses are the six signed axes of mounting.h).
SensorAxis upAxis(AxisPose pose);
/// The unit specific-force direction the accelerometer reads in `pose`.
Vec3 poseDirection(AxisPose pose);
/// "+X", "−X" as ASCII ("-X"), ...
const char* poseName(AxisPose pose);

struct PoseClassifierSettings {
    double max_angle_rad = 10.0 * kDegToRad;  ///< in pose when tilted less than this
};

struct PoseEstimate {
    bool valid = false;  ///< false for a zero or non-finite reading
    AxisPose pose = AxisPose::kPlusZ;
    double angle_rad = kNaN;  ///< between the reading and poseDirection(pose)
    double angle_deg = kNaN;
    double magnitude_mps2 = kNaN;  ///< |reading|, for a caller's own "is it 1 g" check
    bool in_pose = false;          ///< valid and angle_rad <= max_angle_rad
};

class PoseClassifier {
  public:
    explicit PoseClassifier(const PoseClassifierSettings& settings = {}) : settings_(settings) {}
    PoseEstimate classify(const Vec3& mean_accel_mps2) const;
    /// Angle (rad) between `mean_accel_mps2` and the direction of `pose`.
    static double angleTo(const Vec3& mean_accel_mps2, AxisPose pose);
    const PoseClassifierSettings& settings() const { return settings_; }

  private:
    PoseClassifierSettings settings_;
};

}  // namespace beltnav::core
