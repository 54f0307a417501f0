// The floor plan on a long walk: how the cost of drawing it grows with the steps drawn. A
// simulated walker laps the 25.2 m × 7 m rectangle for hours; the walk page's FloorPlanView
// (offscreen) draws its steps as the view's timer would, and every so many steps the bench
// times a repaint of the small region the pose arrow dirties at up to 30 Hz, a whole-view
// repaint, and the refresh that adds the newest steps. Figures are printed, never asserted.
//
// Needs beltnav::app (bench/CMakeLists.txt links it to bench_gui*); built against core only
// it compiles to a note saying so.
#include <benchmark/benchmark.h>

#if !__has_include(<QApplication>) || !__has_include("beltnav/widgets/floor_plan_view.h")
#include <cstdio>
int main() {
    std::puts("bench_gui_floor_plan: built without beltnav::app");
    return 0;
}
#else
#include <QApplication>
#include <QElapsedTimer>
#include <cstdio>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/scenario.h"
#include "beltnav/widgets/floor_plan_view.h"

using namespace beltnav;

namespace {

double msOf(const std::function<void()>& f, int repeats) {
    QElapsedTimer t;
    t.start();
    for (int i = 0; i < repeats; ++i)
        f();
    return static_cast<double>(t.nsecsElapsed()) * 1e-6 / repeats;
}

void BM_FloorPlanLongWalk(benchmark::State& state) {
    const int laps = static_cast<int>(state.range(0));
    device::Scenario s = device::rectangleWalkScenario(25.2, 7.0, 7);
    std::vector<device::Vec2> lap(s.path_m.begin() + 1, s.path_m.end());
    for (int i = 1; i < laps; ++i)
        s.path_m.insert(s.path_m.end(), lap.begin(), lap.end());
    device::ScenarioSimulator sim(s);
    device::LiveProcessorSettings ls;
    ls.max_steps = 100000;
    device::LiveProcessor processor(ls);
    processor.setCalibration(device::toCoreCalibration(sim.truth().calibration));
    widgets::FloorPlanView view;
    view.resize(620, 220);
    view.setProcessor(&processor);
    view.show();
    QCoreApplication::processEvents();

    core::RawSample raw;
    std::size_t next_report = 1000;
    double pose_ms = 0, full_ms = 0, refresh_ms = 0;
    for (auto _ : state) {
        while (sim.next(raw)) {
            processor.processRaw(raw, raw.t_s);
            const std::size_t steps = processor.diagnostics().steps;
            if (steps % 25 == 0) {  // the view's timer sees a few steps at a time
                QElapsedTimer t;
                t.start();
                view.refresh();
                refresh_ms = static_cast<double>(t.nsecsElapsed()) * 1e-6;
            }
            if (steps >= next_report) {
                view.refresh();
                pose_ms = msOf([&] { view.viewport()->repaint(QRect(300, 100, 40, 40)); }, 20);
                full_ms = msOf([&] { view.viewport()->repaint(); }, 5);
                std::printf(
                    "%6zu steps: pose-arrow repaint %7.2f ms, whole view %7.2f ms, "
                    "refresh %6.2f ms\n",
                    steps, pose_ms, full_ms, refresh_ms);
                next_report = next_report < 10000 ? next_report * 10 : next_report + 10000;
            }
        }
    }
    state.counters["steps"] = static_cast<double>(processor.diagnostics().steps);
    state.counters["pose_repaint_ms"] = pose_ms;
    state.counters["full_repaint_ms"] = full_ms;
}
BENCHMARK(BM_FloorPlanLongWalk)->Arg(460)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

int main(int argc, char** argv) {
    qputenv("QT_QPA_PLATFORM", "offscreen");
    QApplication app(argc, argv);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
#endif
