// Mounting of the belt module: the fixed rotation from sensor axes to body axes, the 24
// axis-aligned mountings by name, and automatic up-axis detection from the initial stand.
//
// Frames used throughout beltnav::core:
//   body frame  x forward, y left, z up (right-handed);
//   nav frame   x, y horizontal, z up; heading ψ counter-clockwise from nav x.
// A Mounting maps a sensor-frame vector to the body frame: v_body = R · v_sensor.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "beltnav/core/types.h"

namespace beltnav::core {

/// One signed sensor axis.
enum class SensorAxis : std::uint8_t { PosX, NegX, PosY, NegY, PosZ, NegZ };

/// Unit vector of `axis` in sensor coordinates.
Vec3 axisVector(SensorAxis axis);
/// "+x", "-x", ... "-z".
std::string_view axisName(SensorAxis axis);
std::optional<SensorAxis> parseAxis(std::string_view name);
/// True when a and b lie on the same line (equal or opposite).
bool axesParallel(SensorAxis a, SensorAxis b);

/// A proper rotation from the sensor frame to the body frame.
class Mounting {
  public:
    /// Sensor axes are body axes (sensor x forward, z up).
    Mounting() = default;

    /// The axis-aligned mounting with sensor axis `up` along body z and `forward` along body x;
    /// nullopt when the two axes are parallel.
    static std::optional<Mounting> fromAxes(SensorAxis up, SensorAxis forward);
    /// Any rotation (rows: body x, y, z in sensor coordinates). nullopt unless R is orthonormal
    /// with det +1 to within 1e-6.
    static std::optional<Mounting> fromMatrix(const Mat3& body_from_sensor);
    /// Parses a name of the form "+x-up+y-forward" (signs required; case-insensitive).
    static std::optional<Mounting> parse(std::string_view name);
    /// All 24 axis-aligned mountings, ordered by up axis then forward axis (SensorAxis order).
    static std::array<Mounting, 24> allAxisAligned();

    /// "+x-up+y-forward" for axis-aligned mountings, "custom" otherwise.
    std::string name() const;
    bool isAxisAligned() const { return axis_aligned_; }
    /// Sensor axes along body up and forward; meaningful only when isAxisAligned().
    SensorAxis upAxis() const { return up_; }
    SensorAxis forwardAxis() const { return forward_; }

    const Mat3& bodyFromSensor() const { return r_; }
    Vec3 toBody(const Vec3& v_sensor) const { return r_ * v_sensor; }

  private:
    Mat3 r_ = Mat3::Identity();
    SensorAxis up_ = SensorAxis::PosZ;
    SensorAxis forward_ = SensorAxis::PosX;
    bool axis_aligned_ = true;
};

/// Settings of the up-axis detection.
struct UpAxisDetectorSettings {
    /// Length of the initial stand averaged (s). Default 1 s: enough to average out sway
    /// and sensor noise (σ ≈ 1 LSB = 0.04 m/s² per sample) well below the 45° decision margin.
    double duration_s = 1.0;
};

/// Result of the up-axis detection.
struct UpAxisDetection {
    bool valid = false;  ///< false until the stand has been averaged (or no sample)
    /// Sensor axis closest to up (the mean specific force at rest points up).
    SensorAxis up = SensorAxis::PosZ;
    /// Chosen forward axis. Forward cannot be observed from a stand: it is chosen by rule,
    /// the first of +x, +y, +z that is not parallel to `up`. Heading changes and the
    /// dead-reckoned path shape do not depend on this choice, only the body-frame labels of
    /// roll and pitch and the path's initial direction (set by the heading offset).
    SensorAxis forward = SensorAxis::PosX;
    /// Angle between the mean specific force and the chosen up axis (rad): the residual
    /// tilt the attitude filter will report as roll/pitch.
    double tilt_rad = kNaN;
    Vec3 mean_accel_mps2 = Vec3::Zero();  ///< sensor frame
    int samples = 0;
    /// The axis-aligned mounting (up, forward).
    Mounting mounting;
    /// The axis-aligned mounting followed by the smallest rotation that brings the mean
    /// specific force exactly onto body z (removes the residual tilt).
    Mounting levelled;
};

/// Averages the specific force over the initial stand and finds the up axis.
class UpAxisDetector {
  public:
    explicit UpAxisDetector(const UpAxisDetectorSettings& settings = {});
    void reset();
    /// Feeds one calibrated sensor-frame sample; returns true once the detection is complete
    /// (the stand duration has elapsed). Further samples are ignored.
    bool update(double t_s, const Vec3& accel_mps2);
    /// Finishes early with the samples seen so far.
    void finish();
    bool done() const { return done_; }
    const UpAxisDetection& result() const { return result_; }
    const UpAxisDetectorSettings& settings() const { return settings_; }

    /// The detection for a given mean specific force (sensor frame).
    static UpAxisDetection detect(const Vec3& mean_accel_mps2);

  private:
    UpAxisDetectorSettings settings_;
    Vec3 sum_ = Vec3::Zero();
    int n_ = 0;
    double t0_s_ = 0.0;
    bool done_ = false;
    UpAxisDetection result_;
};

}  // namespace beltnav::core
