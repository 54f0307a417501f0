// The workstation's cost while streaming: the whole GUI (offscreen) on the virtual module at
// 200 Hz walking a looping rectangle, with the walk page's plots, floor plan and figures live
// and the recording going to disk. Prints the process CPU (getrusage, % of one core), the
// time from a batch's arrival to the replot that draws it, QCustomPlot's replot time, and the
// resident memory over the session (bounded rings). Figures are printed, never asserted.
//
// BELTNAV_BENCH_SECONDS sets the session length (default 120 s of wall time).
//
// Needs beltnav::app (bench/CMakeLists.txt links it to bench_gui*); built against core only
// it compiles to a note saying so, so the bench glob never breaks the build.
#include <benchmark/benchmark.h>

#if !__has_include("workstation.h") || !__has_include(<QApplication>)
#include <cstdio>
int main() {
    std::puts("bench_gui_stream: built without beltnav::app; link it to run the GUI benchmark");
    return 0;
}
#else
#include <sys/resource.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <memory>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/widgets/live_plots.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/walk_page.h"
#include "workstation.h"

using namespace beltnav;

namespace {

double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) +
           double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

double rssMiB() {
    QFile f(QStringLiteral("/proc/self/status"));
    if (!f.open(QIODevice::ReadOnly))
        return 0.0;
    for (const QByteArray& line : f.readAll().split('\n'))
        if (line.startsWith("VmRSS:"))
            return line.mid(6).trimmed().split(' ').front().toDouble() / 1024.0;
    return 0.0;
}

double sessionSeconds() {
    const QByteArray env = qgetenv("BELTNAV_BENCH_SECONDS");
    const double s = env.isEmpty() ? 120.0 : env.toDouble();
    return s > 1.0 ? s : 120.0;
}

void BM_GuiStream200Hz(benchmark::State& state) {
    for (auto _ : state) {
        QStandardPaths::setTestModeEnabled(true);
        app::Workstation::Options options;
        options.force_virtual = true;
        options.page = QStringLiteral("walk");
        app::Workstation ws(options);
        ws.window()->resize(1280, 800);
        ws.show();
        device::VirtualTransportSettings vts;
        vts.module.rate_hz = 200;
        ws.useTransport(std::make_unique<device::VirtualTransport>(vts));
        auto* page = ws.window()->findChild<widgets::WalkPage*>();
        auto* vt = static_cast<device::VirtualTransport*>(ws.transport());
        QTemporaryDir dir;
        page->setTransport(vt);
        page->startWalk();
        QString error;
        page->startRecording(dir.filePath("bench.bnrec"), &error);
        vt->module()->runScenario(device::SimScenario::WalkRectangle, true, 25.2);

        const double seconds = sessionSeconds();
        const double rss_start = rssMiB();
        std::printf("%8s %9s %9s %10s %10s %10s %9s\n", "t_s", "cpu_%", "rss_MiB", "lat_ms",
                    "lat_max", "replot_ms", "samples");
        // Warm-up of 5 s (window state, first allocations) before the counters start.
        // A real event loop (blocking in poll like the program's), run in slices.
        auto runFor = [](int ms) {
            QEventLoop loop;
            QTimer::singleShot(ms, &loop, &QEventLoop::quit);
            loop.exec();
        };
        // Warm-up of 5 s (window state, first allocations) before the counters start.
        runFor(5000);
        QElapsedTimer wall;
        page->plots()->resetStats();
        const double cpu0 = cpuSeconds();
        wall.start();
        double last_print = 0.0, cpu_last = cpu0;
        while (wall.elapsed() < qint64(seconds * 1000.0)) {
            runFor(int(std::min(10000.0, seconds * 1000.0 - double(wall.elapsed()))) + 1);
            const double t = double(wall.elapsed()) * 1e-3;
            {
                const double cpu = cpuSeconds();
                const auto& s = page->plots()->stats();
                std::printf("%8.0f %9.1f %9.1f %10.1f %10.1f %10.2f %9zu\n", t,
                            100.0 * (cpu - cpu_last) / (t - last_print), rssMiB(),
                            s.mean_latency_ms, s.max_latency_ms, s.mean_replot_ms,
                            page->processor()->diagnostics().buffered_samples);
                std::fflush(stdout);
                cpu_last = cpu;
                last_print = t;
            }
        }
        const double wall_s = double(wall.elapsed()) * 1e-3;
        const double cpu_pct = 100.0 * (cpuSeconds() - cpu0) / wall_s;
        const auto& s = page->plots()->stats();
        const auto d = page->processor()->diagnostics();
        const auto h = ws.link()->health();
        state.counters["cpu_pct_one_core"] = cpu_pct;
        state.counters["latency_mean_ms"] = s.mean_latency_ms;
        state.counters["latency_max_ms"] = s.max_latency_ms;
        state.counters["replot_mean_ms"] = s.mean_replot_ms;
        state.counters["replots_per_s"] = double(s.frames) / wall_s;
        state.counters["rss_start_MiB"] = rss_start;
        state.counters["rss_end_MiB"] = rssMiB();
        state.counters["rate_hz"] = h.rate_arrival_hz;
        state.counters["steps"] = double(d.steps);
        state.counters["plot_points"] = double(s.points);
        state.counters["recorded_MiB"] =
            page->session()->writer()
                ? double(page->session()->writer()->diagnostics().bytes_written) / 1048576.0
                : 0.0;
        page->stopWalk();
    }
}
BENCHMARK(BM_GuiStream200Hz)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    QApplication app(argc, argv);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
#endif
