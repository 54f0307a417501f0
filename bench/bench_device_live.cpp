// The live chain per sample: LiveProcessor::processRaw on the simulator's 25.2 m × 7 m
// rectangle (calibration applied, the pipeline, the plot rings and the whole-walk a3D
// envelope), beside the bare pipeline of bench_pipeline, so what the workstation adds to
// core/ is a measured figure. Printed, never asserted.
#include <benchmark/benchmark.h>

#include <vector>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/scenario.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

const std::vector<core::RawSample>& rectangle() {
    static const std::vector<core::RawSample> samples = [] {
        ScenarioSimulator sim(rectangleWalkScenario(25.2, 7.0, 3));
        std::vector<core::RawSample> out;
        core::RawSample raw;
        while (sim.next(raw))
            out.push_back(raw);
        return out;
    }();
    return samples;
}

void BM_LiveProcessor(benchmark::State& state) {
    const auto& samples = rectangle();
    LiveProcessor p;
    for (auto _ : state) {
        p.reset();
        for (const core::RawSample& s : samples)
            p.processRaw(s, s.t_s);
        benchmark::DoNotOptimize(p.diagnostics().steps);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
    state.counters["steps"] = static_cast<double>(p.diagnostics().steps);
    state.counters["envelope_bins"] = static_cast<double>(p.envelope().size());
}
BENCHMARK(BM_LiveProcessor)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
