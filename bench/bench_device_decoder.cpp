// Frame decoder throughput (bytes processed per second) on a long valid sample stream and on
// the same stream with 1 % of its bytes flipped, inserted or deleted. Printed, never asserted.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"

using namespace beltnav::device;

namespace {

using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kFrames = 200'000;  // 6.8 MB, about 17 min at 200 Hz

Bytes validStream() {
    std::mt19937_64 rng(11);
    FrameEncoder enc;
    Bytes out(kFrames * kSampleFrameBytes);
    for (std::size_t i = 0; i < kFrames; ++i) {
        SampleFrame s;
        s.sequence = static_cast<std::uint32_t>(i);
        s.device_time_us = 5000ull * i;
        for (int a = 0; a < 3; ++a) {
            s.accel_lsb[a] = static_cast<std::int16_t>(rng() % 512);
            s.gyro_lsb[a] = static_cast<std::int16_t>(rng() % 4096) - 2048;
        }
        s.temperature_lsb = -13200;
        enc.encode(s, std::span<std::uint8_t>(out).subspan(i * kSampleFrameBytes));
    }
    return out;
}

Bytes corruptedStream(const Bytes& in) {
    std::mt19937_64 rng(12);
    Bytes out;
    out.reserve(in.size() + in.size() / 100);
    for (std::uint8_t b : in) {
        if (rng() % 100 != 0) {
            out.push_back(b);
            continue;
        }
        switch (rng() % 3) {
            case 0:
                out.push_back(static_cast<std::uint8_t>(b ^ (1 + rng() % 255)));
                break;
            case 1:
                out.push_back(static_cast<std::uint8_t>(rng()));
                out.push_back(b);
                break;
            default:
                break;
        }
    }
    return out;
}

// Feeds the stream in `chunk`-byte reads, as a transport would, and parses every sample.
void decodeStream(benchmark::State& state, const Bytes& stream) {
    const auto chunk = static_cast<std::size_t>(state.range(0));
    std::int64_t checksum = 0;
    FrameDecoder decoder([&checksum](const Frame& f) {
        if (const auto s = parseSample(f)) {
            checksum += s->accel_lsb[2];
        }
    });
    std::uint64_t frames = 0;
    for (auto _ : state) {
        decoder.reset();
        for (std::size_t pos = 0; pos < stream.size(); pos += chunk) {
            decoder.feed(stream.data() + pos, std::min(chunk, stream.size() - pos));
        }
        frames += decoder.diagnostics().frames_ok;
        benchmark::DoNotOptimize(checksum);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(stream.size()));
    state.counters["frames/s"] =
        benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
    state.counters["crc_errors"] = static_cast<double>(decoder.diagnostics().crc_errors);
}

void BM_DecodeValid(benchmark::State& state) {
    static const Bytes stream = validStream();
    decodeStream(state, stream);
}

void BM_DecodeCorrupted1Percent(benchmark::State& state) {
    static const Bytes stream = corruptedStream(validStream());
    decodeStream(state, stream);
}

}  // namespace

BENCHMARK(BM_DecodeValid)->Arg(1)->Arg(64)->Arg(4096)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeCorrupted1Percent)->Arg(64)->Arg(4096)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
