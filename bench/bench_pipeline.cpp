// Throughput of the whole PDR pipeline per sample on a precomputed synthetic walk (printed,
// never asserted). Also the attitude + heading stages alone, to see where the time goes.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "beltnav/core/pipeline.h"
#include "beltnav/core/step_detector.h"
#include "beltnav/core/stillness_detector.h"

using namespace beltnav::core;

namespace {

// 5 s stand, then walking at 2 steps/s with a gentle left-right meander, x-up sensor, noise.
std::vector<ImuSample> syntheticWalk(double duration_s, double rate_hz) {
    std::mt19937 rng(1);
    std::normal_distribution<double> na(0.0, 0.04);
    std::normal_distribution<double> ng(0.0, 0.38 * kDegToRad);
    const Mat3 sensor_from_body = Mounting::parse("+x-up+y-forward")->bodyFromSensor().transpose();
    std::vector<ImuSample> out;
    const int n = static_cast<int>(duration_s * rate_hz);
    out.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double t = i / rate_hz;
        const double tau = t - 5.0;
        const bool walking = tau > 0.0;
        const double w = 2.0 * kPi * 2.0;
        // Yaw: a slow meander plus the pelvis oscillation at stride frequency.
        const double yaw = walking ? 0.8 * std::sin(0.1 * tau) + 0.08 * std::sin(0.5 * w * tau) : 0;
        const double yaw_rate =
            walking ? 0.08 * std::cos(0.1 * tau) + 0.04 * w * std::cos(0.5 * w * tau) : 0;
        const Vec3 a_nav(walking ? std::cos(w * tau) : 0.0, 0.0,
                         walking ? -2.5 * std::sin(w * tau) : 0.0);
        const Mat3 r_nb = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
        ImuSample s;
        s.t_s = t;
        s.accel_mps2 = sensor_from_body * (r_nb.transpose() * (a_nav + Vec3(0, 0, 9.80665))) +
                       Vec3(na(rng), na(rng), na(rng));
        s.gyro_radps = sensor_from_body * Vec3(0, 0, yaw_rate) + Vec3(ng(rng), ng(rng), ng(rng));
        out.push_back(s);
    }
    return out;
}

const std::vector<ImuSample>& walk() {
    static const std::vector<ImuSample> w = syntheticWalk(120.0, 100.0);
    return w;
}

void runPipeline(benchmark::State& state, const PipelineSettings& settings) {
    const auto& samples = walk();
    Pipeline p(settings);
    std::size_t steps = 0;
    for (auto _ : state) {
        p.reset();
        for (const ImuSample& s : samples)
            p.update(s);
        steps = p.steps().size();
        benchmark::DoNotOptimize(p.pose());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(samples.size()));
    state.counters["steps"] = static_cast<double>(steps);
}

void BM_Pipeline(benchmark::State& state) {
    runPipeline(state, PipelineSettings{});
}
BENCHMARK(BM_Pipeline)->Unit(benchmark::kMicrosecond);

void BM_PipelineNoGyroOnlyDiagnostic(benchmark::State& state) {
    PipelineSettings s;
    s.attitude.track_gyro_only = false;
    runPipeline(state, s);
}
BENCHMARK(BM_PipelineNoGyroOnlyDiagnostic)->Unit(benchmark::kMicrosecond);

void BM_AttitudeAndHeading(benchmark::State& state) {
    const auto& samples = walk();
    AttitudeFilter att;
    HeadingEstimator head;
    for (auto _ : state) {
        att.reset();
        head.reset();
        for (const ImuSample& s : samples) {
            const Vec3& w = head.updateRate(s.t_s, s.gyro_radps);
            att.update(s.t_s, s.accel_mps2, w);
            head.integrate(att.trig());
        }
        benchmark::DoNotOptimize(head.heading_rad());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(samples.size()));
}
BENCHMARK(BM_AttitudeAndHeading)->Unit(benchmark::kMicrosecond);

// The calibration capture's stillness detector (windowed variance of 8 channels), per sample:
// it runs on every sample of a calibration session, beside the pipeline.
void BM_StillnessDetector(benchmark::State& state) {
    const auto& samples = walk();
    StillnessDetector still;
    std::int64_t still_samples = 0;
    for (auto _ : state) {
        still.reset();
        still_samples = 0;
        for (const ImuSample& s : samples)
            still_samples += still.update(s.t_s, s.accel_mps2, s.gyro_radps) ? 1 : 0;
        benchmark::DoNotOptimize(still.meanAccel_mps2());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(samples.size()));
    state.counters["still_samples"] = static_cast<double>(still_samples);
}
BENCHMARK(BM_StillnessDetector)->Unit(benchmark::kMicrosecond);

// The step detector alone on the walk's accelerometer samples.
void BM_StepDetector(benchmark::State& state) {
    const auto& samples = walk();
    StepDetector det;
    for (auto _ : state) {
        det.reset();
        for (const ImuSample& s : samples)
            benchmark::DoNotOptimize(det.update(s.t_s, s.accel_mps2));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(samples.size()));
    state.counters["steps"] = static_cast<double>(det.diagnostics().steps);
}
BENCHMARK(BM_StepDetector)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
