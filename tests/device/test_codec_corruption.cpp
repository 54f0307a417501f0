// Corruption test for the frame decoder: a long sample stream with a fraction of its bytes
// flipped, inserted or deleted (seeded, replayable) must yield only frames that were sent, in
// order, and every frame whose bytes were left untouched.
#include <QTest>
#include <cstdint>
#include <random>
#include <vector>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/protocol.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

using Bytes = std::vector<std::uint8_t>;

struct Sent {
    std::vector<SampleFrame> samples;
    Bytes stream;  // frames back to back, frame i at i * kSampleFrameBytes
};

// Walking-like raw values: about 1 g on z with noise, small gyro rates, warm die.
Sent makeStream(std::size_t frames, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    auto noise = [&rng](int spread) {
        return static_cast<int>(rng() % static_cast<std::uint64_t>(2 * spread + 1)) - spread;
    };
    Sent sent;
    sent.samples.reserve(frames);
    sent.stream.resize(frames * kSampleFrameBytes);
    FrameEncoder enc;
    for (std::size_t i = 0; i < frames; ++i) {
        SampleFrame s;
        s.sequence = static_cast<std::uint32_t>(i);
        s.device_time_us = 10'000'000ull + 5000ull * i;
        s.accel_lsb[0] = static_cast<std::int16_t>(noise(120));
        s.accel_lsb[1] = static_cast<std::int16_t>(noise(120));
        s.accel_lsb[2] = static_cast<std::int16_t>(256 + noise(200));
        for (auto& g : s.gyro_lsb) {
            g = static_cast<std::int16_t>(noise(3000));
        }
        s.temperature_lsb = static_cast<std::int16_t>(-13200 + noise(500));
        sent.samples.push_back(s);
        enc.encode(s, std::span<std::uint8_t>(sent.stream).subspan(i * kSampleFrameBytes));
    }
    return sent;
}

struct Corrupted {
    Bytes stream;
    std::vector<bool> touched;  // per sent frame
    std::size_t flips = 0, inserts = 0, deletes = 0;
};

// Each original byte is hit with probability rate_per_10000 / 10000, by a flip (XOR with a
// non-zero value), an insertion of a random byte before it, or its deletion. An insertion
// before a frame's first byte lands between frames and leaves both neighbours untouched.
Corrupted corrupt(const Bytes& in, std::uint64_t rate_per_10000, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Corrupted out;
    out.stream.reserve(in.size() + in.size() / 50);
    out.touched.assign(in.size() / kSampleFrameBytes, false);
    for (std::size_t i = 0; i < in.size(); ++i) {
        const std::size_t frame = i / kSampleFrameBytes;
        if (rng() % 10000 >= rate_per_10000) {
            out.stream.push_back(in[i]);
            continue;
        }
        switch (rng() % 3) {
            case 0:
                out.stream.push_back(static_cast<std::uint8_t>(in[i] ^ (1 + rng() % 255)));
                out.touched[frame] = true;
                ++out.flips;
                break;
            case 1:
                out.stream.push_back(static_cast<std::uint8_t>(rng()));
                out.stream.push_back(in[i]);
                if (i % kSampleFrameBytes != 0) {
                    out.touched[frame] = true;
                }
                ++out.inserts;
                break;
            default:
                out.touched[frame] = true;
                ++out.deletes;
                break;
        }
    }
    return out;
}

struct Outcome {
    std::size_t decoded = 0;
    std::size_t invalid = 0;       // not equal to the sent frame of that sequence number
    std::size_t out_of_order = 0;  // sequence not after the previous decoded one
    std::size_t untouched_lost = 0;
    std::size_t touched = 0;
    std::size_t touched_recovered = 0;  // corruption fell between frames' bytes that matter
    std::uint64_t missing_in_span = 0;  // sent frames absent between first and last decoded
    std::uint64_t missing_runs = 0;
    FrameDecoderDiagnostics diag;
    std::size_t buffered = 0;
};

// Feeds `stream` in chunks of random size (1..4096) and checks every decoded frame.
Outcome decode(const Sent& sent, const Corrupted& c, std::uint64_t seed) {
    Outcome o;
    std::vector<bool> recovered(sent.samples.size(), false);
    std::int64_t previous = -1;
    FrameDecoder decoder([&](const Frame& f) {
        ++o.decoded;
        const auto s = parseSample(f);
        if (!s || s->sequence >= sent.samples.size() || !(*s == sent.samples[s->sequence])) {
            ++o.invalid;
            return;
        }
        if (static_cast<std::int64_t>(s->sequence) <= previous) {
            ++o.out_of_order;
        }
        previous = s->sequence;
        recovered[s->sequence] = true;
    });
    std::mt19937_64 rng(seed);
    for (std::size_t pos = 0; pos < c.stream.size();) {
        const std::size_t n = std::min<std::size_t>(1 + rng() % 4096, c.stream.size() - pos);
        decoder.feed(c.stream.data() + pos, n);
        pos += n;
    }
    std::int64_t first = -1, last = -1;
    for (std::size_t i = 0; i < recovered.size(); ++i) {
        if (c.touched[i]) {
            ++o.touched;
            o.touched_recovered += recovered[i] ? 1 : 0;
        } else if (!recovered[i]) {
            ++o.untouched_lost;
        }
        if (recovered[i]) {
            first = first < 0 ? static_cast<std::int64_t>(i) : first;
            last = static_cast<std::int64_t>(i);
        }
    }
    for (std::int64_t i = first; i >= 0 && i <= last; ++i) {
        if (!recovered[static_cast<std::size_t>(i)]) {
            ++o.missing_in_span;
            if (recovered[static_cast<std::size_t>(i - 1)]) {
                ++o.missing_runs;
            }
        }
    }
    o.diag = decoder.diagnostics();
    o.buffered = decoder.bufferedBytes();
    return o;
}

}  // namespace

class TestCodecCorruption : public QObject {
    Q_OBJECT

  private slots:
    void onePercentOfBytesCorrupted_data() {
        QTest::addColumn<int>("frames");
        QTest::addColumn<int>("ratePer10000");
        QTest::addColumn<int>("seed");
        QTest::newRow("100k frames, 1 %") << 100000 << 100 << 1;
        QTest::newRow("100k frames, 1 %, other seed") << 100000 << 100 << 2;
        QTest::newRow("20k frames, 5 %") << 20000 << 500 << 3;
        QTest::newRow("clean") << 5000 << 0 << 4;
    }

    void onePercentOfBytesCorrupted() {
        QFETCH(int, frames);
        QFETCH(int, ratePer10000);
        QFETCH(int, seed);
        const auto useed = static_cast<std::uint64_t>(seed);
        const Sent sent = makeStream(static_cast<std::size_t>(frames), useed);
        const Corrupted c =
            corrupt(sent.stream, static_cast<std::uint64_t>(ratePer10000), useed * 7919);
        const Outcome o = decode(sent, c, useed * 104729);
        const FrameDecoderDiagnostics& g = o.diag;

        qInfo(
            "%d frames, %zu flips, %zu inserts, %zu deletes: %zu touched frames "
            "(%zu of them still decoded), %zu decoded; decoder: crc_errors %llu, "
            "oversize %llu, bytes_skipped %llu, gaps %llu, samples_lost %llu",
            frames, c.flips, c.inserts, c.deletes, o.touched, o.touched_recovered, o.decoded,
            static_cast<unsigned long long>(g.crc_errors),
            static_cast<unsigned long long>(g.oversize_frames),
            static_cast<unsigned long long>(g.bytes_skipped),
            static_cast<unsigned long long>(g.sequence_gaps),
            static_cast<unsigned long long>(g.samples_lost));

        // No invalid frame, in order, nothing untouched lost.
        QCOMPARE(o.invalid, std::size_t{0});
        QCOMPARE(o.out_of_order, std::size_t{0});
        QCOMPARE(o.untouched_lost, std::size_t{0});
        // Each decoded frame is one sent frame whose bytes arrived intact.
        QCOMPARE(o.decoded, static_cast<std::size_t>(frames) - o.touched + o.touched_recovered);
        // The decoder's own bookkeeping agrees with what the test knows was lost.
        QCOMPARE(g.frames_ok, std::uint64_t{o.decoded});
        QCOMPARE(g.samples_lost, o.missing_in_span);
        QCOMPARE(g.sequence_gaps, o.missing_runs);
        QCOMPARE(g.sequence_restarts, std::uint64_t{0});
        QCOMPARE(g.unknown_types + g.version_mismatches + g.malformed_payloads, std::uint64_t{0});
        QCOMPARE(g.bytes_received, std::uint64_t{c.stream.size()});
        QCOMPARE(g.bytes_received, o.decoded * kSampleFrameBytes + g.bytes_skipped + o.buffered);
        if (ratePer10000 > 0) {
            QVERIFY(o.touched > 0);
            QVERIFY(g.crc_errors > 0);
        } else {
            QCOMPARE(o.decoded, static_cast<std::size_t>(frames));
            QCOMPARE(g.bytes_skipped, std::uint64_t{0});
        }
    }
};

QTEST_APPLESS_MAIN(TestCodecCorruption)
#include "test_codec_corruption.moc"
