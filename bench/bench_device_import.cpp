// Importing a third-party IMU walk: parsing an hour of 100 Hz CSV (readImuCsv) and writing it
// as a recording (writeImportedRecording), with and without a progress callback, so the
// workstation's progress split (reading 80 %, writing the rest), the callback's cost and the
// recording writer's two write policies are measured figures. Printed, never asserted.
#include <benchmark/benchmark.h>

#include <QFile>
#include <QTemporaryDir>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "beltnav/device/csv_io.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/recording_import.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {

constexpr int kRows = 360'000;  // an hour at 100 Hz

// The same shape as the real walks' CSVs: 7 columns, 5-6 significant digits.
const std::string& hourCsv() {
    static const std::string text = [] {
        std::string s =
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
        s.reserve(static_cast<std::size_t>(kRows) * 64);
        char line[160];
        for (int i = 0; i < kRows; ++i) {
            const double ph = 0.07 * i;
            const int n = std::snprintf(line, sizeof line, "%.2f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f\n",
                                        0.01 * i, 9.5 + 0.8 * std::sin(ph), 0.3 * std::cos(ph),
                                        -1.2 + 0.2 * std::sin(2 * ph), 0.1 * std::cos(ph),
                                        0.05 * std::sin(ph), 0.02 * std::cos(0.5 * ph));
            s.append(line, static_cast<std::size_t>(n));
        }
        return s;
    }();
    return text;
}

const std::vector<core::ImuSample>& hourSamples() {
    static const std::vector<core::ImuSample> samples = [] {
        std::vector<core::ImuSample> out;
        std::istringstream in(hourCsv());
        std::string err;
        if (!readImuCsv(in, out, &err))
            std::fprintf(stderr, "bench_device_import: %s\n", err.c_str());
        return out;
    }();
    return samples;
}

void readCsv(benchmark::State& state, bool with_progress) {
    const std::string& text = hourCsv();
    int calls = 0;
    const ProgressCallback progress = [&calls](double) {
        ++calls;
        return true;
    };
    for (auto _ : state) {
        std::istringstream in(text);
        std::vector<core::ImuSample> out;
        std::string err;
        benchmark::DoNotOptimize(
            readImuCsv(in, out, &err, nullptr, with_progress ? progress : ProgressCallback{}));
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * kRows);
    state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
    state.counters["progress_calls"] =
        static_cast<double>(calls) / static_cast<double>(state.iterations());
}

void writeRecording(benchmark::State& state, bool with_progress) {
    const auto& samples = hourSamples();
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("hour.bnrec"));
    int calls = 0;
    const ProgressCallback progress = [&calls](double) {
        ++calls;
        return true;
    };
    for (auto _ : state) {
        QString err;
        if (!writeImportedRecording(path, samples, {}, nullptr, &err,
                                    with_progress ? progress : ProgressCallback{}))
            state.SkipWithError(qPrintable(err));
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
    state.SetBytesProcessed(state.iterations() * QFile(path).size());
    state.counters["progress_calls"] =
        static_cast<double>(calls) / static_cast<double>(state.iterations());
}

// The recording writer alone, an hour of sample frames, with its two write policies.
void writeFrames(benchmark::State& state, bool write_through) {
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("frames.bnrec"));
    RecordingHeader header;
    header.software = QStringLiteral("bench");
    header.sample_rate_hz = 100.0;
    for (auto _ : state) {
        RecordingWriterSettings ws;
        ws.sync_to_disk = false;
        ws.write_through = write_through;
        RecordingWriter w(ws);
        QString err;
        if (!w.open(path, header, &err)) {
            state.SkipWithError(qPrintable(err));
            break;
        }
        SampleFrame f;
        for (int i = 0; i < kRows; ++i) {
            f.sequence = static_cast<std::uint32_t>(i);
            f.device_time_us = 10'000ull * static_cast<std::uint64_t>(i);
            f.accel_lsb[2] = static_cast<std::int16_t>(250 + i % 7);
            w.appendMessage(f);
        }
        w.close();
    }
    state.SetItemsProcessed(state.iterations() * kRows);
}

}  // namespace

BENCHMARK_CAPTURE(writeFrames, hour_write_through, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(writeFrames, hour_buffered, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readCsv, hour, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readCsv, hour_with_progress, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(writeRecording, hour, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(writeRecording, hour_with_progress, true)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
