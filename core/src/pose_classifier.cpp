// Nearest of the six ±g poses by angle.
#include "beltnav/core/pose_classifier.h"

#include <Eigen/Geometry>
#include <cmath>

#include "beltnav/core/mounting.h"

namespace beltnav::core {

// A pose is named by its up axis, in the same order as the mounting's SensorAxis, so both
// share one axis table.
static_assert(static_cast<int>(AxisPose::kPlusX) == static_cast<int>(SensorAxis::PosX) &&
              static_cast<int>(AxisPose::kMinusX) == static_cast<int>(SensorAxis::NegX) &&
              static_cast<int>(AxisPose::kPlusY) == static_cast<int>(SensorAxis::PosY) &&
              static_cast<int>(AxisPose::kMinusY) == static_cast<int>(SensorAxis::NegY) &&
              static_cast<int>(AxisPose::kPlusZ) == static_cast<int>(SensorAxis::PosZ) &&
              static_cast<int>(AxisPose::kMinusZ) == static_cast<int>(SensorAxis::NegZ));

SensorAxis upAxis(AxisPose pose) {
    return static_cast<SensorAxis>(pose);
}

Vec3 poseDirection(AxisPose pose) {
    return axisVector(upAxis(pose));
}

const char* poseName(AxisPose pose) {
    switch (pose) {
        case AxisPose::kPlusX:
            return "+X";
        case AxisPose::kMinusX:
            return "-X";
        case AxisPose::kPlusY:
            return "+Y";
        case AxisPose::kMinusY:
            return "-Y";
        case AxisPose::kPlusZ:
            return "+Z";
        case AxisPose::kMinusZ:
            return "-Z";
    }
    return "?";
}

double PoseClassifier::angleTo(const Vec3& mean_accel_mps2, AxisPose pose) {
    // atan2 of |a×e| and a·e keeps full precision near 0 and π, where acos does not.
    const Vec3 e = poseDirection(pose);
    return std::atan2(mean_accel_mps2.cross(e).norm(), mean_accel_mps2.dot(e));
}

PoseEstimate PoseClassifier::classify(const Vec3& mean_accel_mps2) const {
    PoseEstimate out;
    out.magnitude_mps2 = mean_accel_mps2.norm();
    if (!mean_accel_mps2.allFinite() || !(out.magnitude_mps2 > 0.0)) {
        return out;
    }
    // The nearest pose is the axis with the largest |component|, its sign giving ±.
    Eigen::Index axis = 0;
    mean_accel_mps2.cwiseAbs().maxCoeff(&axis);
    const bool negative = mean_accel_mps2(axis) < 0.0;
    out.pose = static_cast<AxisPose>(2 * axis + (negative ? 1 : 0));
    out.valid = true;
    out.angle_rad = angleTo(mean_accel_mps2, out.pose);
    out.angle_deg = out.angle_rad * kRadToDeg;
    out.in_pose = out.angle_rad <= settings_.max_angle_rad;
    return out;
}

}  // namespace beltnav::core
