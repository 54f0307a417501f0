// Ground truth of a simulated recording: the exact body motion, every true step, the true
// trajectory and the unit's true calibration, with a JSON form (QJsonDocument) that reads back.
#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <QJsonValue>
#include <QString>
#include <cstdint>
#include <string>
#include <vector>

#include "beltnav/core/calibration.h"
#include "beltnav/device/sensor_error_model.h"

namespace beltnav::device {

/// Exact kinematic state of the body reference point (pelvis centre) at one instant, in a z-up
/// world frame (x, y horizontal, z up; metres, seconds, radians).
struct BodyState {
    double t_s = 0.0;
    Vec3 position_m = Vec3::Zero();
    Vec3 velocity_mps = Vec3::Zero();
    Vec3 acceleration_mps2 = Vec3::Zero();  ///< kinematic, gravity not included
    Mat3 world_from_body = Mat3::Identity();
    Vec3 rate_body_radps = Vec3::Zero();  ///< angular rate in the body frame
    Vec3 angular_accel_body_radps2 = Vec3::Zero();
    double heading_rad = 0.0;  ///< direction of travel (path tangent), not the pelvis yaw
};

/// What the sensor itself experiences at one sample: the inputs of the error model.
struct SensorTruth {
    double t_s = 0.0;
    Vec3 specific_force_mps2 = Vec3::Zero();  ///< sensor frame, f = Rᵀ(a − g)
    Vec3 rate_radps = Vec3::Zero();           ///< sensor frame
    double temperature_degc = 0.0;
    BodyState body;
};

enum class Foot { Left, Right };

/// One true step: the heel strike of `foot`.
struct TrueStep {
    int index = 0;     ///< 0-based
    double t_s = 0.0;  ///< heel-strike time
    Foot foot = Foot::Left;
    double length_m = 0.0;  ///< along-path distance from the previous foot placement
    double x_m = 0.0;       ///< world position of the foot placement
    double y_m = 0.0;
    double heading_rad = 0.0;  ///< path heading at the foot placement
};

/// One decimated trajectory point of the body reference point.
struct TruePose {
    double t_s = 0.0;
    Vec3 position_m = Vec3::Zero();
    double heading_rad = 0.0;  ///< direction of travel
    double yaw_rad = 0.0;      ///< pelvis yaw (heading plus the gait's yaw oscillation)
};

/// A steady interval of a calibration scenario (a still pose or a constant table rate), with
/// the exact sensor-frame inputs over it: the oracle for six-pose and rate-table solvers.
struct TrueSegment {
    std::string label;
    double begin_s = 0.0;
    double end_s = 0.0;
    Vec3 specific_force_mps2 = Vec3::Zero();  ///< sensor frame
    Vec3 rate_radps = Vec3::Zero();           ///< sensor frame
};

/// Everything a test or the UI needs to judge beltnav's output against.
struct Truth {
    std::string scenario_name;
    std::string kind;
    double rate_hz = 0.0;
    std::uint64_t seed = 0;
    double duration_s = 0.0;
    double distance_m = 0.0;     ///< length walked along the (corner-rounded) path
    double step_length_m = 0.0;  ///< the walker's steady step length (0 when not walking)
    double step_frequency_hz = 0.0;
    ImuErrors calibration;
    TemperatureProfile temperature;
    Mat3 body_from_sensor = Mat3::Identity();  ///< mounting rotation
    Vec3 mount_offset_m = Vec3::Zero();        ///< sensor position in the body frame
    std::vector<TrueStep> steps;
    std::vector<TruePose> trajectory;
    std::vector<TrueSegment> segments;
};

QJsonObject toJson(const ImuErrors& errors);
bool fromJson(const QJsonObject& object, ImuErrors& errors, QString* error = nullptr);
QJsonObject toJson(const TemperatureProfile& profile);
bool fromJson(const QJsonObject& object, TemperatureProfile& profile, QString* error = nullptr);
QJsonObject toJson(const Truth& truth);
bool fromJson(const QJsonObject& object, Truth& truth, QString* error = nullptr);

/// Writes / reads a truth file (indented JSON).
bool saveTruth(const Truth& truth, const QString& path, QString* error = nullptr);
bool loadTruth(const QString& path, Truth& truth, QString* error = nullptr);

/// JSON helpers shared by the simulator's file formats: a Vec3 is [x, y, z], a Mat3 is an
/// array of three rows. The readers return false on a wrong shape and leave `out` unchanged.
QJsonArray vec3ToJson(const Vec3& v);
bool vec3FromJson(const QJsonValue& value, Vec3& out);
QJsonArray mat3ToJson(const Mat3& m);
bool mat3FromJson(const QJsonValue& value, Mat3& out);

/// Converts a raw sample with the unit's TRUE calibration: u = A⁻¹·(V − b(T)), T from the
/// sample's temperature register. What a perfect calibration would give.
core::ImuSample calibrateWithTruth(const core::RawSample& raw, const ImuErrors& errors);

/// The unit's true errors as beltnav's core::Calibration (accel b = k0, temperature shape
/// k1, k2 with k0 = 0; gyro k0..k2 all in the temperature bias), so a solved calibration can be
/// compared with the truth field by field.
core::Calibration toCoreCalibration(const ImuErrors& errors);

}  // namespace beltnav::device
