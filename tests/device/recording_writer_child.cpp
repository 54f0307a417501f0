// Child process of the recording crash test: writes a recording frame by frame and reports
// each frame count on stdout until it is killed (mode "free"), or writes N frames, then half
// of the next one straight to the file, reports "partial" and waits to be killed.
#include <unistd.h>

#include <QFile>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/recording.h"

using namespace beltnav::device;

namespace {

// Must match sampleAt() in test_recording.cpp.
SampleFrame sampleAt(std::uint32_t k) {
    SampleFrame s;
    s.sequence = k;
    s.device_time_us = 1'000'000ull + 10'000ull * k;
    for (int a = 0; a < 3; ++a) {
        s.accel_lsb[a] = static_cast<std::int16_t>((k * 7 + static_cast<unsigned>(a) * 13) % 500);
        s.gyro_lsb[a] = static_cast<std::int16_t>(static_cast<int>(k % 300) - 150 + a);
    }
    s.temperature_lsb = static_cast<std::int16_t>(-13200 + static_cast<int>(k % 50));
    return s;
}

void report(const std::string& line) {
    const std::string s = line + "\n";
    if (::write(1, s.data(), s.size()) < 0)
        std::_Exit(3);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3)
        return 2;
    const QString path = QString::fromLocal8Bit(argv[1]);
    const std::string mode = argv[2];
    RecordingHeader header;
    header.software = QStringLiteral("recording_writer_child");
    header.sample_rate_hz = 100.0;
    RecordingWriter writer;
    if (!writer.open(path, header))
        return 1;
    if (mode == "partial") {
        const auto n = static_cast<std::uint32_t>(std::atoi(argv[3]));
        for (std::uint32_t k = 0; k < n; ++k)
            writer.appendMessage(sampleAt(k));
        std::uint8_t frame[kMaxFrameBytes];
        FrameEncoder().encode(sampleAt(n), frame);
        QFile raw(path);
        if (!raw.open(QIODevice::Append | QIODevice::Unbuffered))
            return 1;
        raw.write(reinterpret_cast<const char*>(frame), kSampleFrameBytes / 2);
        report("partial");
        for (;;)
            ::pause();
    }
    for (std::uint32_t k = 0;; ++k) {
        writer.appendMessage(sampleAt(k));
        report(std::to_string(k + 1));
    }
}
