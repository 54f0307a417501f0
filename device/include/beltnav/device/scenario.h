// Simulator scenarios and the sample generator: still poses, rate table, warm-up and walks
// described by a Scenario (JSON file format in docs/simulator.md), played one raw sample at a
// time with its exact truth. No QObject: the virtual module and beltnav-sim wrap this.
#pragma once

#include <QJsonObject>
#include <QString>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beltnav/device/gait_model.h"
#include "beltnav/device/sensor_error_model.h"
#include "beltnav/device/truth.h"

namespace beltnav::device {

enum class ScenarioKind { Poses, RateTable, Walk };

/// One still pose: the body's attitude in the z-up world, held for `duration_s`.
struct PoseStep {
    Mat3 world_from_body = Mat3::Identity();
    double duration_s = 10.0;
    std::string label;
};

/// One rate-table step: constant rate about the table axis after a ramp.
struct RateStep {
    double rate_dps = 0.0;
    double duration_s = 10.0;  ///< including the ramp from the previous rate
};

/// A complete simulator run. Defaults: 100 Hz, seed 1, the typical low-cost unit, warmed up.
struct Scenario {
    std::string name = "unnamed";
    ScenarioKind kind = ScenarioKind::Poses;
    double rate_hz = 100.0;
    std::uint64_t seed = 1;
    std::string error_preset = "typical";  ///< "typical" or "perfect"
    SensorErrorSettings errors = SensorErrorSettings::typicalLowCost();
    /// Exact unit errors; when absent they are drawn from `errors` with the seed.
    std::optional<ImuErrors> unit_errors;
    TemperatureProfile temperature;
    Mat3 body_from_sensor = Mat3::Identity();  ///< sensor axes in the body frame
    Vec3 mount_offset_m = Vec3::Zero();        ///< sensor position from the pelvis centre (body)
    double truth_rate_hz = 10.0;               ///< decimation of the truth trajectory

    // kind == Poses (also the warm-up at rest: one long pose with power_on_s = 0)
    std::vector<PoseStep> poses;
    double pose_transition_s = 2.0;  ///< smooth single-axis rotation between poses

    // kind == RateTable: the body axis `rate_axis_body` is turned to the vertical table axis
    Vec3 rate_axis_body = Vec3::UnitZ();
    std::vector<RateStep> rate_steps;
    double rate_accel_dps2 = 200.0;
    double rate_rest_s = 5.0;  ///< at rest before the first and after the last step

    // kind == Walk
    WalkerSettings walker;
    std::vector<Vec2> path_m;
    double stand_start_s = 5.0;
    double stand_end_s = 5.0;
};

/// The body attitude with body axis `axis` (0 x, 1 y, 2 z) pointing up (+1) or down (−1).
Mat3 poseWithAxisUp(int axis, int sign);
/// The six calibration poses +x, −x, +y, −y, +z, −z up, each `duration_s` long.
std::vector<PoseStep> sixPoses(double duration_s);

/// Scenario presets for tests and the UI.
Scenario straightWalkScenario(double length_m, std::uint64_t seed = 1);
Scenario rectangleWalkScenario(double width_m, double height_m, std::uint64_t seed = 1);

QJsonObject toJson(const Scenario& scenario);
/// Missing fields keep their defaults; an "errors" object may name a "preset" and override
/// any of its fields. Returns false with a message on malformed input.
/// Longest scenario the simulator runs (s): a day, some 8.6 million samples at 100 Hz.
inline constexpr double kMaxScenarioDurationS = 24.0 * 3600.0;
/// Highest sample (and truth) rate a scenario may ask for, Hz.
inline constexpr double kMaxScenarioRateHz = 10000.0;
/// Empty when `scenario` can be simulated; otherwise why not (a non-finite or negative
/// setting, a sample-loss probability beyond 0.5, a walk speed outside 0.05-5 m/s, or a run
/// longer than kMaxScenarioDurationS). fromJson() refuses what this refuses.
QString validateScenario(const Scenario& scenario);
bool fromJson(const QJsonObject& object, Scenario& scenario, QString* error = nullptr);
bool loadScenario(const QString& path, Scenario& scenario, QString* error = nullptr);
bool saveScenario(const Scenario& scenario, const QString& path, QString* error = nullptr);

/// Motion of the body reference point over time (poses, rate table or gait).
class Motion {
  public:
    virtual ~Motion() = default;
    virtual BodyState at(double t_s) const = 0;
    virtual double duration_s() const = 0;
};

struct SimulatorDiagnostics {
    std::int64_t samples_emitted = 0;
    std::int64_t samples_dropped = 0;
    std::int64_t accel_saturated = 0;
    std::int64_t gyro_saturated = 0;
    double t_s = 0.0;  ///< time of the last sample
};

/// Plays a scenario: next() yields one raw sample at a time at the scenario rate (jittered,
/// with losses) and lastTruth() the exact inputs behind it. Construction builds the motion
/// (may allocate, throws std::invalid_argument on a bad scenario); next() does not allocate.
class ScenarioSimulator {
  public:
    explicit ScenarioSimulator(const Scenario& scenario);
    ~ScenarioSimulator();
    ScenarioSimulator(const ScenarioSimulator&) = delete;
    ScenarioSimulator& operator=(const ScenarioSimulator&) = delete;

    void reset();
    /// The next delivered sample; false once the scenario is over.
    bool next(core::RawSample& out);
    /// The truth of the sample last returned by next().
    const SensorTruth& lastTruth() const { return last_truth_; }
    /// The exact truth at any time (deterministic, no noise).
    SensorTruth truthAt(double t_s) const;

    double duration_s() const;
    const Scenario& scenario() const { return scenario_; }
    const ImuErrors& unitErrors() const { return errors_.errors(); }
    /// The recording's ground truth: steps, decimated trajectory, segments, calibration.
    Truth truth() const;
    /// The gait model when walking, else nullptr.
    const GaitModel* gait() const { return gait_; }
    const SimulatorDiagnostics& diagnostics() const { return diagnostics_; }

  private:
    Scenario scenario_;
    std::unique_ptr<Motion> motion_;
    const GaitModel* gait_ = nullptr;
    SensorErrorModel errors_;
    SampleClock clock_;
    SensorTruth last_truth_;
    SimulatorDiagnostics diagnostics_;
    std::vector<TrueSegment> segments_;
};

}  // namespace beltnav::device
