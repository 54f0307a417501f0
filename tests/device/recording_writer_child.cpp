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
#include "recording_sample_pattern.h"

using namespace beltnav::device;
using beltnav::test::recordingSampleAt;

namespace {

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
            writer.appendMessage(recordingSampleAt(k));
        std::uint8_t frame[kMaxFrameBytes];
        FrameEncoder().encode(recordingSampleAt(n), frame);
        QFile raw(path);
        if (!raw.open(QIODevice::Append | QIODevice::Unbuffered))
            return 1;
        raw.write(reinterpret_cast<const char*>(frame), kSampleFrameBytes / 2);
        report("partial");
        for (;;)
            ::pause();
    }
    for (std::uint32_t k = 0;; ++k) {
        writer.appendMessage(recordingSampleAt(k));
        report(std::to_string(k + 1));
    }
}
