// Codec tests for the belt-module protocol: a sample frame written out by hand with an
// independently computed CRC, round trips of every frame type, streams split at every byte
// boundary, the error counters and the sample sequence bookkeeping.
#include <QTest>
#include <cstdint>
#include <string_view>
#include <vector>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

using Bytes = std::vector<std::uint8_t>;

// Bit-serial CRC-16/CCITT-FALSE, written from the definition (not the table the codec uses).
std::uint16_t bitwiseCrc(const Bytes& data) {
    std::uint16_t crc = 0xFFFF;
    for (std::uint8_t byte : data) {
        for (int bit = 7; bit >= 0; --bit) {
            const bool in = ((byte >> bit) & 1) != 0;
            const bool top = (crc & 0x8000) != 0;
            crc = static_cast<std::uint16_t>(crc << 1);
            if (in != top) {
                crc = static_cast<std::uint16_t>(crc ^ 0x1021);
            }
        }
    }
    return crc;
}

// A decoded frame, copied out of the decoder's callback.
struct Decoded {
    std::uint8_t type = 0;
    Bytes payload;
    Bytes bytes;
    bool operator==(const Decoded&) const = default;
};

struct Collector {
    std::vector<Decoded> frames;
    FrameDecoder decoder;
    Collector()
        : decoder([this](const Frame& f) {
              frames.push_back({f.type, Bytes(f.payload.begin(), f.payload.end()),
                                Bytes(f.bytes.begin(), f.bytes.end())});
          }) {}
};

const Bytes kBlob = [] {
    Bytes b(600);
    for (std::size_t i = 0; i < b.size(); ++i) {
        b[i] = static_cast<std::uint8_t>(i * 7 + 3);
    }
    return b;
}();
const Bytes kSimPayload = {0x01, 0x02, 0xA5, 0x5A, 0x00, 0xFF};

// One message of every frame type, with non-trivial field values.
std::vector<Message> everyMessage() {
    SampleFrame s;
    s.sequence = 0xDEADBEEF;
    s.device_time_us = 0x0123456789ABCDEFull;
    s.accel_lsb[0] = -32768;
    s.accel_lsb[1] = 32767;
    s.accel_lsb[2] = 256;
    s.gyro_lsb[0] = -1;
    s.gyro_lsb[1] = 14;
    s.gyro_lsb[2] = -2875;
    s.temperature_lsb = -13200;
    DeviceInfo info;
    info.serial_number = 0x00C0FFEE;
    info.firmware_major = 1;
    info.firmware_minor = 4;
    info.firmware_patch = 27;
    info.accel_range_g = 16;
    info.flags = DeviceInfo::kFlagStreaming;
    info.gyro_range_dps = 2000;
    info.sample_rate_hz = 200;
    info.calibration_bytes = 600;
    StoreCalibrationChunk chunk;
    chunk.blob_length = static_cast<std::uint16_t>(kBlob.size());
    chunk.offset = 250;
    chunk.blob_crc = 0xBEEF;
    chunk.data = std::span<const std::uint8_t>(kBlob).subspan(250, 250);
    return {s,
            info,
            Ack{static_cast<std::uint8_t>(FrameType::SetRate), AckStatus::InvalidArgument},
            Pong{0xFEEDF00D},
            StartStreaming{},
            StopStreaming{},
            SetRate{200},
            GetInfo{},
            chunk,
            Ping{0x12345678},
            SimCommand{kSimPayload},
            SimEvent{}};
}

SampleFrame sampleWithSequence(std::uint32_t seq) {
    SampleFrame s;
    s.sequence = seq;
    s.device_time_us = 5000ull * seq;
    return s;
}

void checkByteAccounting(const FrameDecoder& d, std::uint64_t bytes_in_valid_frames) {
    const auto& g = d.diagnostics();
    QCOMPARE(g.bytes_received, bytes_in_valid_frames + g.bytes_skipped + d.bufferedBytes());
}

}  // namespace

class TestFrameCodec : public QObject {
    Q_OBJECT

  private slots:
    void crcMatchesStandardCheckValue() {
        const std::string_view check = "123456789";
        const Bytes b(check.begin(), check.end());
        QCOMPARE(bitwiseCrc(b), std::uint16_t{0x29B1});
        QCOMPARE(crc16CcittFalse(b), std::uint16_t{0x29B1});
        // Continuing a CRC over a second span equals one pass over both.
        const std::uint16_t part = crc16CcittFalse(std::span(b).first(4));
        QCOMPARE(crc16CcittFalse(std::span(b).subspan(4), part), std::uint16_t{0x29B1});
    }

    void sampleFrameMatchesHandWrittenBytes() {
        // docs/protocol.md section 5, byte by byte.
        Bytes expected = {
            0xA5, 0x5A, 0x01, 0x01, 0x1A, 0x00,              // sync, v1, Sample, length 26
            0x01, 0x00, 0x00, 0x00,                          // sequence 1
            0x88, 0x13, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 5000 us
            0x00, 0x00, 0x00, 0x00, 0x00, 0x01,              // accel 0, 0, 256
            0x01, 0x00, 0xFE, 0xFF, 0x03, 0x00,              // gyro 1, -2, 3
            0x70, 0xCC,                                      // temperature -13200
        };
        const std::uint16_t crc = bitwiseCrc(Bytes(expected.begin() + 2, expected.end()));
        expected.push_back(static_cast<std::uint8_t>(crc & 0xFF));
        expected.push_back(static_cast<std::uint8_t>(crc >> 8));
        QCOMPARE(expected.size(), kSampleFrameBytes);

        SampleFrame s;
        s.sequence = 1;
        s.device_time_us = 5000;
        s.accel_lsb[2] = 256;
        s.gyro_lsb[0] = 1;
        s.gyro_lsb[1] = -2;
        s.gyro_lsb[2] = 3;
        s.temperature_lsb = -13200;
        FrameEncoder enc;
        Bytes fast(kSampleFrameBytes);
        QCOMPARE(enc.encode(s, fast), kSampleFrameBytes);
        QCOMPARE(fast, expected);
        QCOMPARE(enc.frame(Message{s}), expected);

        Collector c;
        QCOMPARE(c.decoder.feed(expected), std::size_t{1});
        QCOMPARE(c.frames.size(), std::size_t{1});
        QCOMPARE(c.frames[0].bytes, expected);
        Frame f;
        f.type = c.frames[0].type;
        f.payload = c.frames[0].payload;
        const auto parsed = parseSample(f);
        QVERIFY(parsed.has_value());
        QVERIFY(*parsed == s);
    }

    void everyFrameTypeRoundTrips() {
        const std::vector<Message> messages = everyMessage();
        QCOMPARE(messages.size(), std::size_t{12});
        FrameEncoder enc;
        for (const Message& m : messages) {
            const Bytes frame = enc.frame(m);
            QVERIFY(!frame.empty());
            QCOMPARE(frame.size(), FrameEncoder::frameSize(m));
            // The encoder's CRC agrees with the bitwise oracle for every type.
            const std::uint16_t crc = bitwiseCrc(Bytes(frame.begin() + 2, frame.end() - 2));
            QCOMPARE(wire::getU16(frame.data() + frame.size() - 2), crc);
            QCOMPARE(frame[3], static_cast<std::uint8_t>(frameTypeOf(m)));

            Collector c;
            c.decoder.feed(frame);
            QCOMPARE(c.frames.size(), std::size_t{1});
            const auto back = parseMessage(c.frames[0].type, c.frames[0].payload);
            QVERIFY2(back.has_value(), frameTypeName(frame[3]));
            QVERIFY2(*back == m, frameTypeName(frame[3]));
            QCOMPARE(c.frames[0].bytes, frame);
        }
    }

    void streamSplitAtEveryBoundaryDecodesIdentically() {
        // All types, with garbage, a false sync and a corrupt frame in between.
        FrameEncoder enc;
        Bytes stream = {0x00, 0xA5, 0x13, 0xA5};
        const std::vector<Message> messages = everyMessage();
        for (std::size_t i = 0; i < messages.size(); ++i) {
            enc.append(messages[i], stream);
            if (i == 3) {
                Bytes bad = enc.frame(Message{Ping{7}});
                bad[7] ^= 0x40;
                stream.insert(stream.end(), bad.begin(), bad.end());
            }
            if (i == 6) {
                stream.insert(stream.end(), {0xA5, 0x5A, 0x01});
            }
        }
        stream.insert(stream.end(), {0xA5, 0x5A});

        Collector whole;
        whole.decoder.feed(stream);
        QCOMPARE(whole.frames.size(), messages.size());
        for (std::size_t i = 0; i < messages.size(); ++i) {
            QCOMPARE(whole.frames[i].bytes, enc.frame(messages[i]));
        }
        const FrameDecoderDiagnostics ref = whole.decoder.diagnostics();
        QCOMPARE(ref.crc_errors, std::uint64_t{1});       // the corrupt Ping
        QCOMPARE(ref.oversize_frames, std::uint64_t{1});  // the false sync reads length 0x15A
        QCOMPARE(whole.decoder.bufferedBytes(), std::size_t{2});

        for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
            Collector c;
            c.decoder.feed(stream.data(), cut);
            c.decoder.feed(stream.data() + cut, stream.size() - cut);
            QVERIFY2(c.frames == whole.frames, qPrintable(QString("cut at %1").arg(cut)));
            QCOMPARE(c.decoder.diagnostics().crc_errors, ref.crc_errors);
            QCOMPARE(c.decoder.diagnostics().oversize_frames, ref.oversize_frames);
            QCOMPARE(c.decoder.diagnostics().bytes_skipped, ref.bytes_skipped);
            QCOMPARE(c.decoder.bufferedBytes(), whole.decoder.bufferedBytes());
        }
        // Two cuts: every pair, in a smaller stream (all pairs of the full one is ~1.5 M runs).
        const Bytes small(stream.begin(), stream.begin() + 120);
        Collector smallWhole;
        smallWhole.decoder.feed(small);
        for (std::size_t a = 0; a <= small.size(); ++a) {
            for (std::size_t b = a; b <= small.size(); ++b) {
                Collector c;
                c.decoder.feed(small.data(), a);
                c.decoder.feed(small.data() + a, b - a);
                c.decoder.feed(small.data() + b, small.size() - b);
                QVERIFY(c.frames == smallWhole.frames);
            }
        }
        // One byte at a time.
        Collector bytewise;
        for (std::uint8_t byte : stream) {
            bytewise.decoder.feed(&byte, 1);
        }
        QVERIFY(bytewise.frames == whole.frames);
        QCOMPARE(bytewise.decoder.diagnostics().bytes_skipped, ref.bytes_skipped);
    }

    void goodFrameInsideBogusFrameIsRecovered() {
        // A false sync claiming 200 payload bytes; real frames begin inside its span.
        FrameEncoder enc;
        Bytes stream = {0xA5, 0x5A, 0x01, 0x01, 200, 0x00};
        std::vector<Bytes> sent;
        for (std::uint32_t i = 0; i < 8; ++i) {
            sent.push_back(enc.frame(Message{sampleWithSequence(i)}));
            stream.insert(stream.end(), sent.back().begin(), sent.back().end());
        }
        Collector c;
        c.decoder.feed(stream);
        QCOMPARE(c.frames.size(), sent.size());
        for (std::size_t i = 0; i < sent.size(); ++i) {
            QCOMPARE(c.frames[i].bytes, sent[i]);
        }
        const auto& g = c.decoder.diagnostics();
        QCOMPARE(g.crc_errors, std::uint64_t{1});
        QCOMPARE(g.bytes_skipped, std::uint64_t{6});
        QCOMPARE(g.samples_lost, std::uint64_t{0});
        checkByteAccounting(c.decoder, 8 * kSampleFrameBytes);
    }

    void endOfStreamReleasesFramesBehindAFalseSync() {
        // The stream ends before the false sync's 240 bytes have come: without finish() the
        // five frames behind it stay held, and a dropped link or a file's end loses them.
        FrameEncoder enc;
        const std::size_t cut = 10;  // bytes of a sixth frame that the end cuts off
        Bytes stream;
        std::vector<Bytes> sent;
        for (std::uint32_t i = 0; i < 9; ++i) {
            if (i == 3) {
                const Bytes false_sync = {0xA5, 0x5A, 0x01, 0x01, 240, 0x00};
                stream.insert(stream.end(), false_sync.begin(), false_sync.end());
            }
            sent.push_back(enc.frame(Message{sampleWithSequence(i)}));
            stream.insert(stream.end(), sent.back().begin(), sent.back().end());
        }
        const Bytes last = enc.frame(Message{sampleWithSequence(9)});
        stream.insert(stream.end(), last.begin(), last.begin() + cut);
        QVERIFY(stream.size() - 3 * kSampleFrameBytes < 6 + 240 + 2);  // still held at the end

        Collector c;
        c.decoder.feed(stream);
        QCOMPARE(c.frames.size(), std::size_t{3});
        QCOMPARE(c.decoder.finish(), std::size_t{6});
        QCOMPARE(c.frames.size(), sent.size());
        for (std::size_t i = 0; i < sent.size(); ++i)
            QCOMPARE(c.frames[i].bytes, sent[i]);
        const auto& g = c.decoder.diagnostics();
        QCOMPARE(g.bytes_skipped, std::uint64_t{6});  // the false sync's header, no more
        QCOMPARE(g.samples_lost, std::uint64_t{0});
        QCOMPARE(c.decoder.bufferedBytes(), cut);  // the cut-off frame, not counted as skipped
        checkByteAccounting(c.decoder, sent.size() * kSampleFrameBytes);

        // A stream that ends on a clean frame boundary holds nothing and finish() is a no-op.
        Collector clean;
        clean.decoder.feed(sent[0]);
        QCOMPARE(clean.decoder.finish(), std::size_t{0});
        QCOMPARE(clean.decoder.bufferedBytes(), std::size_t{0});
        QCOMPARE(clean.decoder.diagnostics().bytes_skipped, std::uint64_t{0});
    }

    void countersForEachKindOfBadFrame() {
        FrameEncoder enc;
        FrameEncoder v2(2);
        Bytes stream;
        enc.append(Message{Ping{1}}, stream);
        v2.append(Message{Ping{2}}, stream);          // version mismatch
        enc.appendRaw(0x42, Bytes{1, 2, 3}, stream);  // unknown type
        enc.appendRaw(0x01, Bytes(25, 0), stream);    // Sample, 25 bytes
        enc.appendRaw(0x10, Bytes{0}, stream);        // StartStreaming with payload
        enc.appendRaw(0x14, Bytes(6, 0), stream);     // chunk without data
        stream.insert(stream.end(), {0xA5, 0x5A, 0x01, 0x01, 0x01, 0x01});  // length 257
        Bytes bad = enc.frame(Message{Pong{3}});
        bad.back() ^= 0x01;  // CRC error
        stream.insert(stream.end(), bad.begin(), bad.end());
        enc.append(Message{Pong{4}}, stream);

        Collector c;
        c.decoder.feed(stream);
        const auto& g = c.decoder.diagnostics();
        QCOMPARE(c.frames.size(), std::size_t{2});
        QCOMPARE(g.frames_ok, std::uint64_t{2});
        QCOMPARE(g.version_mismatches, std::uint64_t{1});
        QCOMPARE(g.last_mismatched_version, std::uint8_t{2});
        QCOMPARE(g.unknown_types, std::uint64_t{1});
        QCOMPARE(g.malformed_payloads, std::uint64_t{3});
        QCOMPARE(g.oversize_frames, std::uint64_t{1});
        QCOMPARE(g.crc_errors, std::uint64_t{1});
        // Dropped CRC-valid frames are consumed whole; the oversize header (6) and the corrupt
        // Pong (12) are skipped byte by byte.
        QCOMPARE(g.bytes_skipped, std::uint64_t{6 + 12});
        QCOMPARE(g.bytes_received, std::uint64_t{stream.size()});
        QCOMPARE(c.decoder.bufferedBytes(), std::size_t{0});

        c.decoder.reset();
        QCOMPARE(c.decoder.diagnostics().bytes_received, std::uint64_t{0});
        QCOMPARE(c.decoder.diagnostics().crc_errors, std::uint64_t{0});
        c.decoder.feed(stream.data(), 5);
        QCOMPARE(c.decoder.bufferedBytes(), std::size_t{5});
        c.decoder.reset();
        QCOMPARE(c.decoder.bufferedBytes(), std::size_t{0});
    }

    void sequenceGapsAndWrapAround() {
        const std::uint32_t seqs[] = {0xFFFFFFFD, 0xFFFFFFFE, 0xFFFFFFFF, 0, 1,  // wrap, no gap
                                      4,                                         // gap, 2 lost
                                      0xFFFFFFFF,                                // goes back
                                      2,     // 0xFFFFFFFF -> 2 across the wrap: gap, 2 lost
                                      2,     // repeat: restart
                                      1000,  // gap, 997 lost
                                      1001};
        FrameEncoder enc;
        Bytes stream;
        for (std::uint32_t s : seqs) {
            enc.append(Message{sampleWithSequence(s)}, stream);
        }
        Collector c;
        c.decoder.feed(stream);
        const auto& g = c.decoder.diagnostics();
        QCOMPARE(g.sample_frames, std::uint64_t{std::size(seqs)});
        QCOMPARE(g.sequence_gaps, std::uint64_t{3});
        QCOMPARE(g.samples_lost, std::uint64_t{2 + 2 + 997});
        QCOMPARE(g.sequence_restarts, std::uint64_t{2});
        QVERIFY(g.has_sequence);
        QCOMPARE(g.last_sequence, std::uint32_t{1001});
    }

    void calibrationBlobTravelsInChunks() {
        const auto chunks = splitCalibrationBlob(kBlob);
        QCOMPARE(chunks.size(), std::size_t{3});
        QCOMPARE(chunks[0].data.size(), kMaxCalibrationChunkBytes);
        QCOMPARE(chunks[2].data.size(), kBlob.size() - 2 * kMaxCalibrationChunkBytes);
        FrameEncoder enc;
        Bytes stream;
        for (const auto& chunk : chunks) {
            QCOMPARE(enc.append(Message{chunk}, stream),
                     kHeaderBytes + kCalibrationChunkHeaderBytes + chunk.data.size() + kCrcBytes);
        }
        // Reassemble from decoded frames as the module would.
        Bytes blob;
        std::uint16_t blob_crc = 0;
        FrameDecoder d([&](const Frame& f) {
            const auto m = parseMessage(f);
            QVERIFY(m && std::holds_alternative<StoreCalibrationChunk>(*m));
            const auto& c = std::get<StoreCalibrationChunk>(*m);
            QCOMPARE(std::size_t{c.offset}, blob.size());
            QCOMPARE(std::size_t{c.blob_length}, kBlob.size());
            blob.insert(blob.end(), c.data.begin(), c.data.end());
            blob_crc = c.blob_crc;
        });
        d.feed(stream);
        QCOMPARE(blob, kBlob);
        QCOMPARE(blob_crc, bitwiseCrc(kBlob));

        QVERIFY(splitCalibrationBlob({}).empty());
        QVERIFY(splitCalibrationBlob(Bytes(kMaxCalibrationBytes + 1)).empty());
        QCOMPARE(splitCalibrationBlob(Bytes(kMaxCalibrationBytes)).size(), std::size_t{17});
    }

    void encoderRefusesWhatCannotBeSent() {
        FrameEncoder enc;
        Bytes small(kSampleFrameBytes - 1, 0xEE);
        QCOMPARE(enc.encode(SampleFrame{}, small), std::size_t{0});
        QCOMPARE(enc.encode(Message{SampleFrame{}}, small), std::size_t{0});
        QVERIFY(small == Bytes(kSampleFrameBytes - 1, 0xEE));

        const Bytes big(kMaxPayloadBytes + 1, 0);
        Bytes out;
        QCOMPARE(enc.append(Message{SimCommand{big}}, out), std::size_t{0});
        QCOMPARE(enc.appendRaw(0x70, big, out), std::size_t{0});
        StoreCalibrationChunk chunk;
        chunk.data = std::span<const std::uint8_t>(big).first(kMaxCalibrationChunkBytes + 1);
        QCOMPARE(enc.append(Message{chunk}, out), std::size_t{0});
        chunk.data = {};
        QCOMPARE(enc.append(Message{chunk}, out), std::size_t{0});
        QVERIFY(out.empty());
        // The largest legal frame.
        QCOMPARE(enc.append(Message{SimEvent{std::span(big).first(kMaxPayloadBytes)}}, out),
                 kMaxFrameBytes);
        Collector c;
        c.decoder.feed(out);
        QCOMPARE(c.frames.size(), std::size_t{1});
    }
};

QTEST_APPLESS_MAIN(TestFrameCodec)
#include "test_frame_codec.moc"
