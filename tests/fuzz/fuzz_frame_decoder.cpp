// libFuzzer target for the frame decoder: arbitrary bytes, fed in pieces whose sizes come
// from the input itself, must never crash, and must respect the decoder's invariants.
// With BELTNAV_FUZZ_WRITE_SEEDS=<dir> it writes a seed corpus built by the encoder and exits.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"

using namespace beltnav::device;

namespace {

void check(bool ok) {
    if (!ok) {
        std::abort();
    }
}

using Bytes = std::vector<std::uint8_t>;

void writeSeed(const std::string& dir, int index, const Bytes& bytes) {
    std::ofstream out(dir + "/seed-" + std::to_string(index) + ".bin", std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    check(out.good());
}

void writeSeeds(const std::string& dir) {
    const FrameEncoder enc;
    static const Bytes blob(700, 0x3C);
    static const Bytes sim = {1, 2, 3, 0xA5, 0x5A};
    SampleFrame sample;
    sample.device_time_us = 5000;
    sample.accel_lsb[2] = 256;
    sample.temperature_lsb = -13200;
    const std::vector<Message> one = {
        sample,       DeviceInfo{},     Ack{0x12, AckStatus::InvalidArgument},
        Pong{42},     StartStreaming{}, StopStreaming{},
        SetRate{200}, GetInfo{},        splitCalibrationBlob(blob)[0],
        Ping{42},     SimCommand{sim},  SimEvent{sim}};
    int index = 0;
    Bytes all;
    for (const Message& m : one) {
        writeSeed(dir, index++, enc.frame(m));
        enc.append(m, all);
    }
    writeSeed(dir, index++, all);
    Bytes stream;
    for (std::uint32_t i = 0; i < 24; ++i) {
        sample.sequence = i == 12 ? 20 : i;
        sample.device_time_us += 5000;
        enc.append(Message{sample}, stream);
    }
    writeSeed(dir, index++, stream);
    Bytes corrupt = stream;
    corrupt[40] ^= 0x10;
    corrupt.erase(corrupt.begin() + 100);
    corrupt.insert(corrupt.begin() + 200, {0xA5, 0x5A, 0x01, 0x01, 0xF0, 0x00});
    writeSeed(dir, index++, corrupt);
    Bytes calibration;
    for (const auto& chunk : splitCalibrationBlob(blob)) {
        enc.append(Message{chunk}, calibration);
    }
    writeSeed(dir, index++, calibration);
    Bytes odd;
    FrameEncoder(2).append(Message{Ping{1}}, odd);
    enc.appendRaw(0x42, sim, odd);
    enc.appendRaw(0x01, sim, odd);
    odd.insert(odd.end(), {0xA5, 0x5A, 0x01, 0x01, 0x01, 0x01});
    writeSeed(dir, index++, odd);
    std::printf("wrote %d seeds to %s\n", index, dir.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    if (const char* dir = std::getenv("BELTNAV_FUZZ_WRITE_SEEDS")) {
        writeSeeds(dir);
        std::exit(0);
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::uint64_t frame_bytes = 0;
    std::vector<std::uint8_t> reencoded;
    const FrameEncoder encoder;
    FrameDecoder decoder([&](const Frame& f) {
        frame_bytes += f.bytes.size();
        check(f.bytes.size() == kHeaderBytes + f.payload.size() + kCrcBytes);
        check(f.bytes[0] == kSync0 && f.bytes[1] == kSync1 && f.version == kProtocolVersion);
        // A delivered frame parses, and re-encoding the message reproduces its bytes.
        const auto message = parseMessage(f);
        check(message.has_value());
        reencoded.clear();
        check(encoder.append(*message, reencoded) == f.bytes.size());
        for (std::size_t i = 0; i < reencoded.size(); ++i) {
            check(reencoded[i] == f.bytes[i]);
        }
    });
    // The first byte picks the piece size, so the split paths are explored too.
    const std::size_t piece = size > 0 ? 1 + data[0] % 97 : 1;
    for (std::size_t pos = 0; pos < size; pos += piece) {
        decoder.feed(data + pos, size - pos < piece ? size - pos : piece);
        check(decoder.bufferedBytes() < kMaxFrameBytes);
    }
    const auto& g = decoder.diagnostics();
    check(g.bytes_received == size);
    // Dropped-but-valid frames are consumed too, so <= rather than ==.
    check(frame_bytes + g.bytes_skipped + decoder.bufferedBytes() <= size);
    // The end of the stream releases what a false sync held, and still accounts every byte.
    const std::size_t held = decoder.bufferedBytes();
    const std::uint64_t before = frame_bytes;
    decoder.finish();
    check(decoder.bufferedBytes() <= held);
    check(frame_bytes - before <= held);
    check(frame_bytes + g.bytes_skipped + decoder.bufferedBytes() <= size);
    return 0;
}
