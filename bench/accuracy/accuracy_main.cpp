// beltnav-accuracy: the paper's experiments (Tables 2-5) on virtual walkers, the speed-adaptive
// step length, and the real mobgap walkers, written as docs/accuracy.md. Seeds are fixed, so
// `tools/accuracy.sh` regenerates the same document on the same platform.
//   beltnav-accuracy [OUT.md]                       the document
//   beltnav-accuracy --steps line|rectangle [SEED]  per-step estimated vs true lengths
//   beltnav-accuracy replay-scale RECORDING [TRUTH] the workstation's replay chain at full
//                                                   speed: memory and counters every 30 min
#include <Eigen/Geometry>
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "beltnav/core/metrics.h"
#include "beltnav/core/pipeline.h"
#include "beltnav/core/step_length.h"
#include "beltnav/device/csv_io.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/replay_transport.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"

using namespace beltnav;

namespace {

constexpr double kLineM = 14.7;
constexpr double kToleranceS = 0.3;           // step match window, as beltnav-cli evaluate
constexpr double kMobilisedToleranceS = 0.5;  // evaluate --rule mobilise-d

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
    // Measured first: a fixed buffer cut the longer table captions off mid-word.
    va_list ap;
    va_start(ap, f);
    va_list again;
    va_copy(again, ap);
    const int n = std::vsnprintf(nullptr, 0, f, ap);
    va_end(ap);
    std::string out(n > 0 ? std::size_t(n) : 0, '\0');
    if (n > 0)
        std::vsnprintf(out.data(), out.size() + 1, f, again);
    va_end(again);
    return out;
}

// A speed-adaptive K(f) as the tables state it: the line, or the table through the paces.
std::string adaptiveText(const core::StepLengthSettings& s) {
    if (s.k_table.size() < 2)
        return fmt("= %.4f %+.4f·(f − %.2f Hz)", s.k, s.k_per_hz, s.reference_frequency_hz);
    std::string out = "through the paces (K at f):";
    for (std::size_t j = 0; j < s.k_table.size(); ++j)
        out +=
            fmt("%s %.4f at %.2f Hz", j == 0 ? "" : ",", s.k_table[j].k, s.k_table[j].frequency_hz);
    return out;
}

struct Sim {
    std::vector<core::ImuSample> samples;  // calibrated with the unit's true calibration
    device::Truth truth;
};

// One simulated walk. The unit is a typical low-cost one (errors drawn from the seed); its
// samples are calibrated with its true calibration, i.e. a perfect calibration session.
Sim simulate(const device::Scenario& s) {
    device::ScenarioSimulator sim(s);
    Sim out;
    core::RawSample raw;
    while (sim.next(raw))
        out.samples.push_back(device::calibrateWithTruth(raw, sim.unitErrors()));
    out.truth = sim.truth();
    return out;
}

device::Scenario walk(double leg_m, double speed_mps, double offset_y_m, std::uint64_t seed,
                      const std::vector<device::Vec2>& path) {
    device::Scenario s = device::straightWalkScenario(kLineM, seed);
    s.walker.leg_length_m = leg_m;
    s.walker.speed_mps = speed_mps;
    s.mount_offset_m = core::Vec3(-0.08, offset_y_m, 0.0);  // on the belt, behind the pelvis centre
    s.path_m = path;
    return s;
}
const std::vector<device::Vec2> kLine{{0.0, 0.0}, {kLineM, 0.0}};
const std::vector<device::Vec2> kRectangle{{0, 0}, {25.2, 0}, {25.2, 7}, {0, 7}, {0, 0}};

/// The pipeline's continuous heading after each sample, for turns between two instants.
struct HeadingTrace {
    std::vector<double> t_s;
    std::vector<double> heading_rad;  ///< unwrapped
    /// Heading at the last sample at or before t (the first sample's before it).
    double at(double t) const {
        const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
        const auto i = it == t_s.begin() ? 0 : static_cast<std::size_t>(it - t_s.begin()) - 1;
        return heading_rad.empty() ? 0.0 : heading_rad[i];
    }
};

std::vector<core::PdrStep> track(
    const std::vector<core::ImuSample>& samples, const core::StepLengthSettings& sl,
    const core::StepDetectorSettings& sd = {}, HeadingTrace* trace = nullptr,
    core::YawRateMode yaw_rate = core::HeadingEstimatorSettings{}.yaw_rate) {
    core::PipelineSettings ps;
    ps.step_length = sl;
    ps.step_detector = sd;
    ps.heading.yaw_rate = yaw_rate;
    core::Pipeline p(ps);
    for (const auto& s : samples) {
        p.update(s);
        if (trace) {
            trace->t_s.push_back(s.t_s);
            trace->heading_rad.push_back(p.heading().unwrappedHeading_rad());
        }
    }
    return p.steps();
}

core::KnownDistanceWalk known(const std::vector<core::PdrStep>& steps, double distance_m) {
    core::KnownDistanceWalk w;
    w.distance_m = distance_m;
    for (const auto& s : steps)
        w.steps.push_back(s.event);
    return w;
}

double distanceOf(const std::vector<core::PdrStep>& steps) {
    double d = 0.0;
    for (const auto& s : steps)
        d += s.length_m;
    return d;
}

// The estimated steps paired with the simulator's true steps (±kToleranceS, greedy).
core::StepMatchResult matchToTruth(const std::vector<core::PdrStep>& est,
                                   const device::Truth& truth) {
    std::vector<double> r, d;
    for (const auto& t : truth.steps)
        r.push_back(t.t_s);
    for (const auto& e : est)
        d.push_back(e.event.t_s);
    return core::matchSteps(r, d, kToleranceS);
}

// RMS of the position after each matched step against the true foot placement (turned into
// the PDR frame: origin at the start, x along the initial direction of travel).
struct Score {
    int steps = 0;
    int true_steps = 0;
    double distance_m = 0.0;
    double true_distance_m = 0.0;
    double rms_m = core::kNaN;
    double closure_m = core::kNaN;
    double mean_sl_m = 0.0;
};
Score score(const std::vector<core::PdrStep>& est, const device::Truth& truth) {
    Score sc;
    sc.steps = static_cast<int>(est.size());
    sc.true_steps = static_cast<int>(truth.steps.size());
    sc.distance_m = distanceOf(est);
    sc.true_distance_m = truth.distance_m;
    sc.mean_sl_m = est.empty() ? 0.0 : sc.distance_m / static_cast<double>(est.size());
    const auto m = matchToTruth(est, truth);
    const Eigen::Vector2d o = truth.trajectory.front().position_m.head<2>();
    const Eigen::Rotation2Dd rot(-truth.trajectory.front().heading_rad);
    std::vector<Eigen::Vector2d> ep, rp;
    for (std::size_t i = 0; i < est.size(); ++i) {
        if (m.match_of_detection[i] < 0)
            continue;
        const auto& t = truth.steps[static_cast<std::size_t>(m.match_of_detection[i])];
        ep.emplace_back(est[i].x_m, est[i].y_m);
        rp.push_back(rot * (Eigen::Vector2d(t.x_m, t.y_m) - o));
    }
    sc.rms_m = core::rmsPairedError_m(ep, rp);
    if (!est.empty())
        sc.closure_m = std::hypot(est.back().x_m, est.back().y_m);
    return sc;
}

struct Stats {
    std::vector<double> v;
    void add(double x) { v.push_back(x); }
    double mean() const {
        return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    }
    double meanAbs() const {
        double s = 0.0;
        for (double x : v)
            s += std::abs(x);
        return s / static_cast<double>(v.size());
    }
    double maxAbs() const {
        double s = 0.0;
        for (double x : v)
            s = std::max(s, std::abs(x));
        return s;
    }
};

// ---- real walkers --------------------------------------------------------------------------

struct Bout {
    double start_s, end_s, length_m, speed_mps;
    std::vector<double> contacts_s;  ///< duplicates < 0.1 s merged (our rule)
    double ref_turn_deg = 0.0;
    int turns = 0;
    std::vector<double> raw_contacts_s;  ///< as given (the Mobilise-D rule)
};
struct RealWalk {
    std::string name;
    std::vector<core::ImuSample> samples;
    std::vector<Bout> bouts;
};

std::vector<RealWalk> loadMobgap(const QString& dir) {
    std::vector<RealWalk> out;
    const QStringList csvs =
        QDir(dir).entryList({QStringLiteral("*.csv")}, QDir::Files, QDir::Name);
    for (const QString& c : csvs) {
        RealWalk w;
        w.name = QFileInfo(c).completeBaseName().toStdString();
        std::string err;
        if (!device::importImuCsv((dir + u'/' + c).toStdString(), w.samples, &err)) {
            std::fprintf(stderr, "%s: %s\n", qPrintable(c), err.c_str());
            continue;
        }
        QFile f(dir + u'/' + QFileInfo(c).completeBaseName() + QStringLiteral(".truth.json"));
        if (!f.open(QIODevice::ReadOnly))
            continue;
        const QJsonObject t = QJsonDocument::fromJson(f.readAll()).object();
        for (const auto& bv : t[QStringLiteral("walking_bouts")].toArray()) {
            const QJsonObject b = bv.toObject();
            Bout bout{b[QStringLiteral("start_s")].toDouble(),
                      b[QStringLiteral("end_s")].toDouble(),
                      b[QStringLiteral("length_m")].toDouble(),
                      b[QStringLiteral("walking_speed_mps")].toDouble(),
                      {},
                      0.0,
                      0,
                      {}};
            for (const auto& cv : b[QStringLiteral("initial_contacts_s")].toArray()) {
                bout.raw_contacts_s.push_back(cv.toDouble());
                if (bout.contacts_s.empty() || cv.toDouble() - bout.contacts_s.back() >= 0.1)
                    bout.contacts_s.push_back(cv.toDouble());  // duplicates < 0.1 s merged
            }
            for (const auto& a : b[QStringLiteral("turn_angles_deg")].toArray()) {
                bout.ref_turn_deg += a.toDouble();
                ++bout.turns;
            }
            w.bouts.push_back(bout);
        }
        out.push_back(std::move(w));
    }
    return out;
}

// Steps of a bout: detections within the bout widened by the match tolerance; the one matched
// to the first contact is not part of the bout's length (which runs first to last contact).
struct BoutSteps {
    core::StepMatchResult match;
    std::vector<core::PdrStep> in;       // all detections in the window
    std::vector<core::PdrStep> lengths;  // those that add to the bout's length
};
BoutSteps boutSteps(const std::vector<core::PdrStep>& steps, const Bout& b) {
    BoutSteps bs;
    std::vector<double> d;
    for (const auto& s : steps)
        if (s.event.t_s >= b.start_s - kToleranceS && s.event.t_s <= b.end_s + kToleranceS) {
            bs.in.push_back(s);
            d.push_back(s.event.t_s);
        }
    bs.match = core::matchSteps(b.contacts_s, d, kToleranceS);
    for (std::size_t i = 0; i < bs.in.size(); ++i)
        if (bs.match.match_of_detection[i] != 0)
            bs.lengths.push_back(bs.in[i]);
    return bs;
}

// Per-step breakdown of one walk: where the estimated distance departs from the truth.
int dumpSteps(const device::Scenario& sc, const core::StepLengthSettings& sl) {
    const Sim s = simulate(sc);
    const auto est = track(s.samples, sl);
    const auto m = matchToTruth(est, s.truth);
    std::printf("i true_t est_t true_len est_len ratio amax amin range dpsi_deg kind\n");
    for (std::size_t i = 0; i < est.size(); ++i) {
        const int j = m.match_of_detection[i];
        if (j < 0) {
            std::printf("%zu unmatched %.3f %.4f %.3f %.3f %d\n", i, est[i].event.t_s,
                        est[i].length_m, est[i].event.a_max_mps2, est[i].event.a_min_mps2,
                        est[i].event.flushed ? 1 : 0);
            continue;
        }
        const auto& t = s.truth.steps[static_cast<std::size_t>(j)];
        const double prev_h =
            j > 0 ? s.truth.steps[static_cast<std::size_t>(j - 1)].heading_rad : t.heading_rad;
        const double dpsi = core::wrapAngle_rad(t.heading_rad - prev_h) * core::kRadToDeg;
        const char* kind = j == 0                                            ? "first"
                           : j + 1 == static_cast<int>(s.truth.steps.size()) ? "last"
                           : std::abs(dpsi) > 1.0                            ? "turn"
                                                                             : "straight";
        std::printf("%zu %.3f %.3f %.4f %.4f %.4f %.3f %.3f %.3f %.1f %s\n", i, t.t_s,
                    est[i].event.t_s, t.length_m, est[i].length_m, est[i].length_m / t.length_m,
                    est[i].event.a_max_mps2, est[i].event.a_min_mps2,
                    est[i].event.a_max_mps2 - est[i].event.a_min_mps2, dpsi, kind);
    }
    for (const auto& t : s.truth.steps)
        if (t.index < 2 || t.index + 2 > static_cast<int>(s.truth.steps.size()))
            std::printf("true %d %.3f %.4f\n", t.index, t.t_s, t.length_m);
    std::printf("distance est %.4f true %.4f\n", distanceOf(est), s.truth.distance_m);
    return 0;
}

// Estimated minus true step length summed by kind of step (see the Table 5 note).
struct Breakdown {
    double ends = 0.0, near_ends = 0.0, turns = 0.0, straight = 0.0, unmatched = 0.0;
    int n_ends = 0, n_near = 0, n_turns = 0, n_straight = 0;
    double total() const { return ends + near_ends + turns + straight + unmatched; }
};
Breakdown breakdown(const std::vector<core::PdrStep>& est, const device::Truth& truth) {
    Breakdown b;
    const auto m = matchToTruth(est, truth);
    const int n = static_cast<int>(truth.steps.size());
    std::vector<bool> matched(truth.steps.size(), false);
    for (std::size_t i = 0; i < est.size(); ++i) {
        const int j = m.match_of_detection[i];
        if (j < 0) {
            b.unmatched += est[i].length_m;
            continue;
        }
        matched[static_cast<std::size_t>(j)] = true;
        const auto& t = truth.steps[static_cast<std::size_t>(j)];
        const double e = est[i].length_m - t.length_m;
        const auto heading = [&](int k) {
            return truth.steps[static_cast<std::size_t>(std::clamp(k, 0, n - 1))].heading_rad;
        };
        const bool turn =
            std::abs(core::wrapAngle_rad(heading(j) - heading(j - 1))) > core::kDegToRad ||
            std::abs(core::wrapAngle_rad(heading(j + 1) - heading(j))) > core::kDegToRad;
        if (j == 0 || j == n - 1) {
            b.ends += e;
            ++b.n_ends;
        } else if (j == 1 || j == n - 2) {
            b.near_ends += e;
            ++b.n_near;
        } else if (turn) {
            b.turns += e;
            ++b.n_turns;
        } else {
            b.straight += e;
            ++b.n_straight;
        }
    }
    for (std::size_t j = 0; j < matched.size(); ++j)
        if (!matched[j])
            b.unmatched -= truth.steps[j].length_m;
    return b;
}

// ---- replay at scale ---------------------------------------------------------------------

// A field of /proc/self/status ("VmRSS:   12345 kB") in KiB; 0 where there is no procfs.
long procStatusKib(const char* field) {
    QFile f(QStringLiteral("/proc/self/status"));
    if (!f.open(QIODevice::ReadOnly))
        return 0;
    const QByteArray key = QByteArray(field) + ':';
    for (const QByteArray& l : f.readAll().split('\n'))
        if (l.startsWith(key))
            return l.mid(key.size()).trimmed().split(' ').front().toLong();
    return 0;
}
long vmRssKib() {
    return procStatusKib("VmRSS");
}

// A recording replayed as the workstation replays it (LiveProcessor::startReplay: a
// ReplayTransport at full speed into a DeviceLink into the live pipeline), with the process's
// resident memory and the link's counters every `every_s` of replay time, as Markdown.
int replayScale(const QString& path, const QString& truth_path, double every_s) {
    int argc = 1;
    char name[] = "beltnav-accuracy";
    char* argv[] = {name, nullptr};
    QCoreApplication app(argc, argv);
    const long rss_start = vmRssKib();
    device::LiveProcessor lp;
    QElapsedTimer wall;
    wall.start();
    QString error;
    if (!lp.startReplay(path, 0.0, &error)) {
        std::fprintf(stderr, "beltnav-accuracy: %s\n", qPrintable(error));
        return 1;
    }
    const double open_s = static_cast<double>(wall.nsecsElapsed()) * 1e-9;
    const long rss_open = vmRssKib();
    const device::ReplayTransport* rt = lp.replayTransport();
    // A large file is scanned for its length in the background while it plays: its frame
    // counts are read once that scan is done.
    double scan_s = rt->durationKnown() ? open_s : -1.0;
    QObject::connect(rt, &device::ReplayTransport::scanned,
                     [&] { scan_s = static_cast<double>(wall.nsecsElapsed()) * 1e-9; });
    std::string rows;
    double next_mark = 0.0;
    const auto row = [&](double position_s) {
        const device::LinkHealth h = lp.replayLink()->health();
        const device::LiveProcessorDiagnostics d = lp.diagnostics();
        rows += fmt(
            "| %.1f | %.1f | %.1f | %llu | %llu | %llu | %llu | %llu | %zu | %llu | %llu "
            "|\n",
            position_s / 3600.0, static_cast<double>(wall.nsecsElapsed()) * 1e-9,
            static_cast<double>(vmRssKib()) / 1024.0, static_cast<unsigned long long>(h.samples),
            static_cast<unsigned long long>(h.frames_ok),
            static_cast<unsigned long long>(h.crc_errors),
            static_cast<unsigned long long>(h.sequence_gaps),
            static_cast<unsigned long long>(h.samples_lost), lp.replayLink()->samples().size(),
            static_cast<unsigned long long>(d.samples), static_cast<unsigned long long>(d.steps));
    };
    // Sampled after the batch is processed: the link decodes and the processor runs
    // synchronously inside the transport's bytesReceived, before progress is emitted.
    QObject::connect(&lp, &device::LiveProcessor::replayProgress, [&](double pos, double) {
        if (pos >= next_mark) {
            row(pos);
            next_mark += every_s;
        }
    });
    bool done = false;
    QObject::connect(&lp, &device::LiveProcessor::replayFinished, [&] {
        done = true;
        app.quit();
    });
    app.exec();
    const double total_s = static_cast<double>(wall.nsecsElapsed()) * 1e-9;
    if (!done) {
        std::fprintf(stderr, "beltnav-accuracy: the replay did not finish\n");
        return 1;
    }
    if (!rt->durationKnown()) {
        QEventLoop wait;
        QObject::connect(rt, &device::ReplayTransport::scanned, &wait, &QEventLoop::quit);
        wait.exec();
    }
    const std::size_t frames = rt->frameCount();
    const std::uint64_t sample_frames = rt->readDiagnostics().sample_frames;
    const double duration = rt->duration_s();
    row(duration);
    const long hwm = procStatusKib("VmHWM");
    const device::LinkHealth h = lp.replayLink()->health();
    const device::LiveProcessorDiagnostics d = lp.diagnostics();
    int true_steps = -1;
    if (!truth_path.isEmpty()) {
        device::Truth t;
        if (device::loadTruth(truth_path, t))
            true_steps = static_cast<int>(t.steps.size());
    }
    std::string md;
    md +=
        fmt("| replay time (h) | wall (s) | VmRSS (MiB) | link samples | frames ok | CRC "
            "errors | sequence gaps | samples lost | retained by the link | processed | "
            "steps |\n");
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n" + rows;
    md += fmt(
        "\nRecording: %zu frames, %llu of them samples, %.2f h of device time. VmRSS %.0f "
        "MiB before the replay, %.0f MiB once the recording is open (%.2f s; the scan for "
        "its length, in the background while it plays, was done after %.2f s). The whole "
        "replay took %.1f s (%.0f samples/s). At the end: %llu samples delivered by the "
        "link of %llu sample frames in the file, %llu processed, %llu CRC errors, %llu "
        "sequence gaps (%llu samples lost), %llu restarts; %llu steps",
        frames, static_cast<unsigned long long>(sample_frames), duration / 3600.0,
        static_cast<double>(rss_start) / 1024.0, static_cast<double>(rss_open) / 1024.0, open_s,
        scan_s, total_s, static_cast<double>(h.samples) / total_s,
        static_cast<unsigned long long>(h.samples), static_cast<unsigned long long>(sample_frames),
        static_cast<unsigned long long>(d.samples), static_cast<unsigned long long>(h.crc_errors),
        static_cast<unsigned long long>(h.sequence_gaps),
        static_cast<unsigned long long>(h.samples_lost),
        static_cast<unsigned long long>(h.sequence_restarts),
        static_cast<unsigned long long>(d.steps));
    md += true_steps >= 0 ? fmt(" of %d true", true_steps) : std::string();
    md +=
        fmt(". Peak VmRSS of the process (VmHWM) %.0f MiB. What the chain keeps per step "
            "for the whole session (the pipeline's step record and path point, %zu + %zu "
            "bytes; the walk page exports them) is the only growth once the link holds its "
            "%zu samples.\n",
            static_cast<double>(hwm) / 1024.0, sizeof(core::PdrStep), sizeof(core::PathPoint),
            device::DeviceLinkSettings{}.max_retained_samples);
    std::fputs(md.c_str(), stdout);
    const bool ok = h.samples == sample_frames && d.samples == sample_frames &&
                    h.sequence_gaps == 0 && h.crc_errors == 0;
    return ok ? 0 : 2;
}

}  // namespace

constexpr const char* kUsage =
    "Usage: beltnav-accuracy [OUT.md]                regenerate the accuracy tables\n"
    "       beltnav-accuracy --steps line|rectangle [SEED]   per-step lengths\n"
    "       beltnav-accuracy replay-scale RECORDING [TRUTH]  replay chain at full speed\n"
    "tools/accuracy.sh runs the first and appends the findings and speed figures.\n";

int usageError(const std::string& why) {
    std::fprintf(stderr, "beltnav-accuracy: %s\n%s", why.c_str(), kUsage);
    return 2;
}

int main(int argc, char** argv) {
    const std::string first = argc > 1 ? argv[1] : "";
    if (first == "--help" || first == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (first == "--steps") {
        const std::string mode = argc > 2 ? argv[2] : "";
        if (mode != "line" && mode != "rectangle")
            return usageError("--steps needs line or rectangle");
        if (argc > 4)
            return usageError("--steps takes at most a SEED after the walk");
        if (argc > 3) {
            const std::string text = argv[3];
            std::uint64_t seed = 0;
            const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
            if (ec != std::errc() || end != text.data() + text.size() || text.empty())
                return usageError("'" + text + "' is not a seed (a whole number 0 to 2^64 - 1)");
        }
    } else if (first == "replay-scale") {
        if (argc < 3 || argc > 4)
            return usageError("replay-scale needs a RECORDING and at most a TRUTH");
        if (argc > 3 && !QFileInfo(QString::fromLocal8Bit(argv[3])).isFile())
            return usageError(std::string(argv[3]) + ": no such truth file");
    } else if (!first.empty() && first[0] == '-') {
        return usageError("unknown option " + first);
    } else if (argc > 2) {
        return usageError("one OUT.md at most");
    }
    const QString out_path =
        argc > 1 ? QString::fromLocal8Bit(argv[1]) : QStringLiteral("accuracy.md");
    std::string md;
    const auto line = [&](const std::string& s) { md += s + "\n"; };
    if (argc > 2 && std::string(argv[1]) == "replay-scale")
        return replayScale(QString::fromLocal8Bit(argv[2]),
                           argc > 3 ? QString::fromLocal8Bit(argv[3]) : QString(), 1800.0);
    const core::StepLengthSettings base;
    if (argc > 2 && std::string(argv[1]) == "--steps") {
        core::StepLengthSettings k_normal = base;
        const Sim cal = simulate(walk(0.90, 1.3, 0.0, 2001, kLine));
        k_normal.k = core::fitK({known(track(cal.samples, base), kLineM)});
        std::printf("K %.4f\n", k_normal.k);
        const bool rect = std::string(argv[2]) == "rectangle";
        std::uint64_t seed = 5000;  // checked above
        if (argc > 3)
            std::from_chars(argv[3], argv[3] + std::strlen(argv[3]), seed);
        return dumpSteps(walk(0.90, 1.3, 0.0, seed, rect ? kRectangle : kLine), k_normal);
    }

    line("# Accuracy: the paper's experiments on virtual walkers, and real walkers");
    line("");
    line(
        "Generated by `tools/accuracy.sh` (program `bench/accuracy/accuracy_main.cpp`, target "
        "`beltnav-accuracy`); every seed is fixed, so the same build regenerates the same "
        "numbers. Do not edit by hand.");
    line("");
    line(
        "**Virtual walkers** are the simulator's inverted-pendulum gait (docs/simulator.md): "
        "step length from leg length and speed by a walk-ratio law, pelvic sway, roll, yaw and "
        "tilt, a loading dip after each heel strike below 1.3 m/s (its depth fitted to the real "
        "walks' slow-gait a3D swing), the sensor 8 cm behind the pelvis centre (plus the lateral "
        "offset of Table 4), a typical low-cost unit drawn from the seed (scale ±3 %, "
        "misalignment ±1.5°, gyro bias "
        "1-3 °/s, datasheet noise, 0.2 ms jitter). Each unit's samples are calibrated with its "
        "true calibration (a perfect calibration session), so the tables measure the PDR "
        "algorithms, not the calibration. The pipeline runs with its defaults (auto mounting, "
        "adaptive step detector, step-averaged heading); only the step-length model changes. "
        "A step counts as detected when it lies within ±0.3 s of a true heel strike "
        "(one-to-one matching). Trials of one walker differ in seed: unit, noise and jitter.");
    line("");

    // ---- Tables 2 and 3 --------------------------------------------------------------------
    const double legs[10] = {0.80, 0.83, 0.86, 0.89, 0.92, 0.95, 0.98, 1.01, 1.04, 1.08};
    const double kNormal = 1.3;
    std::vector<core::StepLengthSettings> per_walker(10);
    std::vector<core::KnownDistanceWalk> population;
    std::vector<std::vector<Sim>> trials(10);
    for (int w = 0; w < 10; ++w) {
        // One calibration walk per walker (its own seed), as a user's fit-k walk.
        const Sim cal =
            simulate(walk(legs[w], kNormal, 0.0, 1000 + static_cast<std::uint64_t>(w), kLine));
        const auto steps = track(cal.samples, base);
        per_walker[static_cast<std::size_t>(w)] = base;
        per_walker[static_cast<std::size_t>(w)].k = core::fitK({known(steps, kLineM)});
        population.push_back(known(steps, kLineM));
        for (int t = 0; t < 10; ++t)
            trials[static_cast<std::size_t>(w)].push_back(simulate(
                walk(legs[w], kNormal, 0.0, static_cast<std::uint64_t>(100 * w + t + 1), kLine)));
    }
    core::StepLengthSettings fixed = base;
    fixed.k = core::fitK(population);

    line("## Tables 2 and 3: ten walkers × ten trials on the 14.7 m line");
    line("");
    line(
        fmt("Walkers differ in leg length (0.80-1.08 m, the paper's person 4 had 1.08 m) and walk "
            "at %.1f m/s; step lengths follow from the gait law. **Per-walker K**: fitted "
            "(`fit-k`) on one separate 14.7 m calibration walk of that walker, then used on ten "
            "other trials (not fitted on the trials themselves). **Fixed K** = %.4f: one K "
            "fitted over all ten walkers' calibration walks (the paper's fixed 0.475 was its "
            "population mean likewise).",
            kNormal, fixed.k));
    line("");
    line(
        "| walker | leg (m) | true step (m) | true steps | detected (mean, min-max) | K | "
        "per-walker K: distance (m), mean \\|error\\| (m) | fixed K: distance (m), error (m) |");
    line("|---|---|---|---|---|---|---|---|");
    Stats t2_abs, t3_err, t3_abs;
    int exact = 0, total_trials = 0;
    for (int w = 0; w < 10; ++w) {
        Stats dist_w, err_w, dist_f, err_f;
        int mn = 1 << 30, mx = 0;
        double det = 0.0;
        int true_steps = 0;
        double true_sl = 0.0;
        for (const Sim& s : trials[static_cast<std::size_t>(w)]) {
            const auto a = track(s.samples, per_walker[static_cast<std::size_t>(w)]);
            const auto b = track(s.samples, fixed);
            const Score sa = score(a, s.truth);
            dist_w.add(sa.distance_m);
            err_w.add(sa.distance_m - s.truth.distance_m);
            dist_f.add(distanceOf(b));
            err_f.add(distanceOf(b) - s.truth.distance_m);
            mn = std::min(mn, sa.steps);
            mx = std::max(mx, sa.steps);
            det += sa.steps;
            true_steps = sa.true_steps;
            true_sl = s.truth.step_length_m;
            exact += sa.steps == sa.true_steps ? 1 : 0;
            ++total_trials;
            t2_abs.add(sa.distance_m - s.truth.distance_m);
            t3_err.add(distanceOf(b) - s.truth.distance_m);
        }
        line(fmt("| %d | %.2f | %.3f | %d | %.1f (%d-%d) | %.4f | %.3f, %.3f | %.3f, %+.3f |",
                 w + 1, legs[w], true_sl, true_steps, det / 10.0, mn, mx,
                 per_walker[static_cast<std::size_t>(w)].k, dist_w.mean(), err_w.meanAbs(),
                 dist_f.mean(), err_f.mean()));
    }
    line("");
    line(
        fmt("Step counts exact in %d of %d trials. Per-walker K: mean |distance error| %.3f m "
            "(%.2f %%), worst %.3f m; paper Table 2: 0.04-0.19 m per person, all 21 steps "
            "counted. Fixed K: mean |error| %.3f m, worst %.3f m (%.1f %%); paper Table 3 "
            "(K = 0.475): up to +1.34 m (9 %%, person 4) and -0.62 m.",
            exact, total_trials, t2_abs.meanAbs(), 100.0 * t2_abs.meanAbs() / kLineM,
            t2_abs.maxAbs(), t3_err.meanAbs(), t3_err.maxAbs(), 100.0 * t3_err.maxAbs() / kLineM));
    line("");

    // ---- Table 4 and the speed-adaptive model ----------------------------------------------
    const double speeds[3] = {0.5, kNormal, 1.8};
    const char* speed_names[3] = {"slow", "normal", "fast"};
    const double offsets[3] = {0.15, 0.0, -0.15};
    const char* mount_names[3] = {"left", "centre", "right"};
    const double leg = 0.90;
    // Calibration walks of this walker (centre mount, own seeds): one at normal speed for
    // the fixed K, and one at each speed for the speed-adaptive fit.
    std::vector<core::KnownDistanceWalk> cal_walks;
    core::StepLengthSettings k_normal = base;
    Sim cal_normal;
    for (int v = 0; v < 3; ++v) {
        Sim cal = simulate(walk(leg, speeds[v], 0.0, 2000 + static_cast<std::uint64_t>(v), kLine));
        cal_walks.push_back(known(track(cal.samples, base), kLineM));
        if (v == 1) {
            k_normal.k = core::fitK({cal_walks.back()});
            cal_normal = std::move(cal);
        }
    }
    const core::StepLengthFit adaptive_fit = core::fitStepLength(cal_walks, base);
    const core::StepLengthSettings adaptive = adaptive_fit.settings;

    line("## Table 4: mounting × speed, 14.7 m line, ten trials each");
    line("");
    line(
        fmt("One walker (leg 0.90 m); slow %.1f m/s, normal %.1f m/s, fast %.1f m/s (the gait "
            "law gives about 1.1, 1.8 and 2.2 steps/s; the paper's slow was 1 step/s, fast a "
            "race walk). Left/right: the module 15 cm off the spine on the belt. Two "
            "step-length models, both calibrated once on centre-mount walks of this walker "
            "(own seeds): **K at normal** = %.4f, fitted on one normal-speed walk (the paper's "
            "procedure, K = 0.473); **speed-adaptive** K(f) %s, fitted on three calibration "
            "walks, one at each speed (`fit-k` with the three walks).",
            speeds[0], speeds[1], speeds[2], k_normal.k, adaptiveText(adaptive).c_str()));
    line("");
    line(
        "| mount | speed | true steps | steps (mean) | exact | mean SL (m) | distance (m) | error "
        "(m) | adaptive: distance (m), error (m), % | paper: steps, distance, error (m) |");
    line("|---|---|---|---|---|---|---|---|---|---|");
    const char* paper4[9] = {
        "20, 11.5866, −3.1134", "21, 15.1373, +0.4373", "21.5, 15.9929, +1.2929",
        "21, 12.8156, −1.8844", "21, 14.8114, +0.1114", "21, 16.1953, +1.4953",
        "20, 11.8234, −2.8766", "21, 15.4049, +0.7049", "21, 15.9008, +1.2008"};
    int t4_exact = 0, t4_total = 0;
    Stats t4_adapt_pct_slow_fast, t4_fixed_pct_slow_fast;
    for (int m = 0; m < 3; ++m) {
        for (int v = 0; v < 3; ++v) {
            Stats steps, sl, dist, err, adist, aerr;
            int true_steps = 0, ex = 0;
            for (int t = 0; t < 10; ++t) {
                const Sim s =
                    simulate(walk(leg, speeds[v], offsets[m],
                                  static_cast<std::uint64_t>(3000 + 100 * m + 10 * v + t), kLine));
                const auto a = track(s.samples, k_normal);
                const auto b = track(s.samples, adaptive);
                const Score sa = score(a, s.truth);
                true_steps = sa.true_steps;
                steps.add(sa.steps);
                ex += sa.steps == sa.true_steps ? 1 : 0;
                sl.add(sa.mean_sl_m);
                dist.add(sa.distance_m);
                err.add(sa.distance_m - s.truth.distance_m);
                adist.add(distanceOf(b));
                aerr.add(distanceOf(b) - s.truth.distance_m);
                if (v != 1) {
                    t4_adapt_pct_slow_fast.add(100.0 * (distanceOf(b) - s.truth.distance_m) /
                                               s.truth.distance_m);
                    t4_fixed_pct_slow_fast.add(100.0 * (sa.distance_m - s.truth.distance_m) /
                                               s.truth.distance_m);
                }
            }
            t4_exact += ex;
            t4_total += 10;
            line(
                fmt("| %s | %s | %d | %.1f | %d/10 | %.4f | %.3f | %+.3f | %.3f, %+.3f, %+.1f %% | "
                    "%s |",
                    mount_names[m], speed_names[v], true_steps, steps.mean(), ex, sl.mean(),
                    dist.mean(), err.mean(), adist.mean(), aerr.mean(),
                    100.0 * aerr.mean() / kLineM, paper4[3 * m + v]));
        }
    }
    line("");
    line(
        fmt("Step counts exact in %d of %d trials (paper: lost a step on slow off-centre walks, "
            "gained half a step on fast left). Slow and fast walks, all mounts: with K from the "
            "normal walk the distance error is up to %.1f %% (mean |.| %.1f %%; paper −13 %% "
            "slow, +10 %% fast); with the speed-adaptive model up to %.1f %% (mean |.| %.1f %%).",
            t4_exact, t4_total, t4_fixed_pct_slow_fast.maxAbs(), t4_fixed_pct_slow_fast.meanAbs(),
            t4_adapt_pct_slow_fast.maxAbs(), t4_adapt_pct_slow_fast.meanAbs()));
    line("");

    // ---- Between the calibration paces ----------------------------------------------------
    // The same walker and both models at paces no calibration walk had: what a walker who
    // calibrated at three paces gets at the others.
    line("### Between the calibration paces");
    line("");
    line(
        "The walker of Table 4, centre mount, at speeds between the three calibration walks', "
        "ten 14.7 m trials each (own seeds), with the same two models. The speed-adaptive K(f) "
        "is the monotone cubic through its three paces (`core::StepLengthSettings::k_table`); "
        "it meets the paces exactly and interpolates between them.");
    line("");
    line("| speed (m/s) | steps/s | K at normal: error % | speed-adaptive: error % |");
    line("|---|---|---|---|");
    Stats between_fixed, between_adaptive;
    const double between[6] = {0.6, 0.7, 0.85, 1.0, 1.15, 1.5};
    for (int v = 0; v < 6; ++v) {
        Stats fixed_pct, adaptive_pct, cadence;
        for (int t = 0; t < 10; ++t) {
            const Sim s = simulate(
                walk(leg, between[v], 0.0, static_cast<std::uint64_t>(3500 + 10 * v + t), kLine));
            const auto a = track(s.samples, k_normal);
            const auto b = track(s.samples, adaptive);
            const Score sa = score(a, s.truth);
            fixed_pct.add(100.0 * (sa.distance_m - s.truth.distance_m) / s.truth.distance_m);
            adaptive_pct.add(100.0 * (distanceOf(b) - s.truth.distance_m) / s.truth.distance_m);
            if (a.size() >= 2)
                cadence.add(static_cast<double>(a.size() - 1) /
                            (a.back().event.t_s - a.front().event.t_s));
        }
        between_fixed.add(fixed_pct.mean());
        between_adaptive.add(adaptive_pct.mean());
        line(fmt("| %.2f | %.2f | %+.1f | %+.1f |", between[v], cadence.mean(), fixed_pct.mean(),
                 adaptive_pct.mean()));
    }
    line("");
    line(
        fmt("Mean |error| over these paces: K at normal %.1f %%, speed-adaptive %.1f %% (worst "
            "%.1f %%).",
            between_fixed.meanAbs(), between_adaptive.meanAbs(), between_adaptive.maxAbs()));
    line("");

    // ---- Table 5 ---------------------------------------------------------------------------
    line("## Table 5: the 25.2 m × 7 m rectangle, ten trials");
    line("");
    line(
        fmt("Centre mount, normal speed, the walker of Table 4 with its K at normal speed "
            "(%.4f, fitted on a 14.7 m line walk, not on the rectangle). Corners are rounded "
            "over two steps (the walked path is %.2f m). RMS position error: after each "
            "detected step, against the true foot placement (includes the ±5 cm half step "
            "width). Closure: distance of the last position from the start.",
            k_normal.k, 0.0));
    const std::size_t table5_note = md.rfind("walked path is ");
    line("");
    line(
        "| trial | steps / true | distance (m) | error (m) | error % | RMS position (m) | RMS % | "
        "closure (m) |");
    line("|---|---|---|---|---|---|---|---|");
    Stats r_err, r_rms, r_clo;
    double rect_len = 0.0;
    std::vector<Sim> rect_sims;
    for (int t = 0; t < 10; ++t) {
        rect_sims.push_back(
            simulate(walk(leg, kNormal, 0.0, static_cast<std::uint64_t>(5000 + t), kRectangle)));
        const Sim& s = rect_sims.back();
        const Score sc = score(track(s.samples, k_normal), s.truth);
        rect_len = s.truth.distance_m;
        r_err.add(sc.distance_m - sc.true_distance_m);
        r_rms.add(sc.rms_m);
        r_clo.add(sc.closure_m);
        line(fmt("| %d | %d / %d | %.3f | %+.3f | %+.2f | %.3f | %.2f | %.3f |", t + 1, sc.steps,
                 sc.true_steps, sc.distance_m, sc.distance_m - sc.true_distance_m,
                 100.0 * (sc.distance_m - sc.true_distance_m) / sc.true_distance_m, sc.rms_m,
                 100.0 * sc.rms_m / sc.true_distance_m, sc.closure_m));
    }
    md.replace(table5_note + 15, 4, fmt("%.2f", rect_len));
    line(fmt("| **mean** | | | %.3f (\\|.\\|) | %.2f | %.3f | %.2f | %.3f |", r_err.meanAbs(),
             100.0 * r_err.meanAbs() / rect_len, r_rms.mean(), 100.0 * r_rms.mean() / rect_len,
             r_clo.mean()));
    line(fmt("| **paper** | | | 0.59 | 0.95 | 1.16 | 1.87 | |"));
    line("");

    // Where the distance error goes: the paper's model (every step alike) against the
    // walk-end model, each with its K from the same line walk.
    core::StepLengthSettings paper_model = base;
    paper_model.walk_end_fraction = 1.0;
    paper_model.k =
        core::fitK({known(track(cal_normal.samples, paper_model), kLineM)}, paper_model);
    const Breakdown bd_line_paper =
        breakdown(track(cal_normal.samples, paper_model), cal_normal.truth);
    const Breakdown bd_paper =
        breakdown(track(rect_sims[0].samples, paper_model), rect_sims[0].truth);
    const Breakdown bd_line_end = breakdown(track(cal_normal.samples, k_normal), cal_normal.truth);
    const Breakdown bd_end = breakdown(track(rect_sims[0].samples, k_normal), rect_sims[0].truth);
    line(
        "**Where the distance error goes** (trial 1 and the calibration line walk; estimated "
        "minus true length summed over the steps of each kind, matched one to one to the true "
        "heel strikes; ends: a walk's first and last step; next to ends: the second and the "
        "last but one; turn: a true step whose heading differs from its neighbour's by more "
        "than 1°). The paper's model applies Weinberg's steady-gait relation to every step; "
        "the walk-end model (the default) scales a walk's first and last step by "
        "`walk_end_fraction`, in the K fit as at run time.");
    line("");
    line(
        "| model | walk | K | ends (m) | next to ends (m) | turns (m) | straight (m) | "
        "unmatched (m) | total (m) |");
    line("|---|---|---|---|---|---|---|---|---|");
    const auto bdRow = [&](const char* model, const char* walk_name, double k, const Breakdown& b) {
        line(
            fmt("| %s | %s | %.4f | %+.3f (%d) | %+.3f (%d) | %+.3f (%d) | %+.3f (%d) | %+.3f | "
                "%+.3f |",
                model, walk_name, k, b.ends, b.n_ends, b.near_ends, b.n_near, b.turns, b.n_turns,
                b.straight, b.n_straight, b.unmatched, b.total()));
    };
    bdRow("paper (every step alike)", "line (K fit)", paper_model.k, bd_line_paper);
    bdRow("paper (every step alike)", "rectangle", paper_model.k, bd_paper);
    bdRow(fmt("walk ends × %.2f", base.walk_end_fraction).c_str(), "line (K fit)", k_normal.k,
          bd_line_end);
    bdRow(fmt("walk ends × %.2f", base.walk_end_fraction).c_str(), "rectangle", k_normal.k, bd_end);
    line("");
    // Sensitivity to the walk-end fraction (K refitted on the line walk for each).
    std::string sens;
    for (const double f : {1.0, 0.75, 0.8, 0.85, 0.9}) {
        core::StepLengthSettings m = base;
        m.walk_end_fraction = f;
        m.k = core::fitK({known(track(cal_normal.samples, m), kLineM)}, m);
        Stats e;
        for (const Sim& r : rect_sims)
            e.add(100.0 * (distanceOf(track(r.samples, m)) - r.truth.distance_m) /
                  r.truth.distance_m);
        sens += fmt("%s%.2f: %+.2f %%", sens.empty() ? "" : "; ", f, e.mean());
    }
    line(
        fmt("Rectangle mean distance error by walk-end fraction (K refitted on the line walk "
            "each time): %s. The simulator's walkers make their first and last step %.2f of "
            "a steady one.",
            sens.c_str(), device::WalkerSettings{}.initiation_step_fraction));
    line("");

    // The module's tilt on the belt: the auto mounting turns its nearest axis up and keeps the
    // rest of the tilt, which the heading has to hold through.
    line(
        "**A tilted module** (the ten trials again, the module turned on the belt by the "
        "roll and pitch given; the auto mounting keeps any tilt under 45°): mean RMS position "
        "and closure error (m), the heading integrating the rate about the vertical (the "
        "default) or the paper's Euler yaw rate (eq. 9, third row).");
    line("");
    line("| roll, pitch | RMS, vertical | closure, vertical | RMS, Euler | closure, Euler |");
    line("|---|---|---|---|---|");
    for (const auto& [roll_deg, pitch_deg] :
         {std::pair{0.0, 0.0}, std::pair{0.0, 15.0}, std::pair{0.0, 30.0}, std::pair{0.0, -30.0},
          std::pair{15.0, 30.0}, std::pair{30.0, 0.0}}) {
        Stats rms[2], clo[2];
        for (int t = 0; t < 10; ++t) {
            device::Scenario sc =
                walk(leg, kNormal, 0.0, static_cast<std::uint64_t>(5000 + t), kRectangle);
            sc.body_from_sensor =
                (Eigen::AngleAxisd(pitch_deg * core::kDegToRad, core::Vec3::UnitY()) *
                 Eigen::AngleAxisd(roll_deg * core::kDegToRad, core::Vec3::UnitX()))
                    .toRotationMatrix();
            const Sim s = simulate(sc);
            int i = 0;
            for (const auto mode : {core::YawRateMode::kVertical, core::YawRateMode::kEuler}) {
                const Score sc_mode = score(track(s.samples, k_normal, {}, nullptr, mode), s.truth);
                rms[i].add(sc_mode.rms_m);
                clo[i].add(sc_mode.closure_m);
                ++i;
            }
        }
        line(fmt("| %.0f°, %.0f° | %.3f | %.3f | %.3f | %.3f |", roll_deg, pitch_deg, rms[0].mean(),
                 clo[0].mean(), rms[1].mean(), clo[1].mean()));
    }
    line("");

    // ---- Real walkers ----------------------------------------------------------------------
    const QString mobgap =
        QStringLiteral(BELTNAV_SHARED_DATA_DIR) + QStringLiteral("/mobgap-lowerback");
    std::vector<RealWalk> real = loadMobgap(mobgap);
    line("## Real walkers: mobgap lower-back recordings");
    line("");
    line(
        fmt("%zu recordings of `../shared/data/mobgap-lowerback` (INDIP reference; a McRoberts "
            "sensor at L5, not the belt module: this tests the algorithms, not the hardware), "
            "run with `track` defaults (auto mounting from the initial stand, CSV already SI, no "
            "calibration). Steps are scored per bout against the reference initial contacts "
            "(duplicates < 0.1 s merged, ±0.3 s). **K** for a recording is fitted on the bouts "
            "of the other %zu recordings (leave-one-recording-out); a bout's estimated length "
            "is the sum of its detected steps except the one on its first contact. **Turn**: "
            "the net change of the pipeline's continuous heading from the bout's start to its end "
            "against the sum of the reference turn angles.",
            real.size(), real.empty() ? 0 : real.size() - 1));
    line("");
    std::vector<std::vector<core::PdrStep>> real_steps(real.size());
    std::vector<std::vector<core::PdrStep>> paper_steps(real.size());
    for (std::size_t i = 0; i < real.size(); ++i) {
        real_steps[i] = track(real[i].samples, base);
        paper_steps[i] = track(real[i].samples, base, core::paperStepDetectorSettings());
    }
    line(
        "| recording | bout | speed (m/s) | contacts | detected | TP | precision | recall | K "
        "(LORO) | length (m) | estimated (m) | error % | adaptive K(f): error % | turn ref (°) | "
        "turn est (°) |");
    line("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    core::StepMatchResult all, slow, brisk, plain, mobilised;
    Stats err_fixed[3], err_adapt[3];  // all, slow, brisk
    Stats turn_err;
    int tabulated_folds = 0;
    for (std::size_t i = 0; i < real.size(); ++i) {
        std::vector<core::KnownDistanceWalk> others;
        for (std::size_t j = 0; j < real.size(); ++j) {
            if (j == i)
                continue;
            for (const Bout& b : real[j].bouts)
                others.push_back(known(boutSteps(real_steps[j], b).lengths, b.length_m));
        }
        core::StepLengthSettings sl = base;
        sl.k = core::fitK(others);
        HeadingTrace heading;
        const auto steps = track(real[i].samples, sl, {}, &heading);
        const core::StepLengthFit afit = core::fitStepLength(others, base);
        const core::StepLengthSettings asl = afit.settings;
        tabulated_folds += afit.tabulated ? 1 : 0;
        const auto asteps = track(real[i].samples, asl);
        for (std::size_t bi = 0; bi < real[i].bouts.size(); ++bi) {
            const Bout& b = real[i].bouts[bi];
            const BoutSteps bs = boutSteps(steps, b);
            const auto& m = bs.match;
            for (core::StepMatchResult* acc : {&all, b.speed_mps < 0.6 ? &slow : &brisk}) {
                acc->reference += m.reference;
                acc->detected += m.detected;
                acc->true_positives += m.true_positives;
            }
            // The Mobilise-D rule: mutual nearest within ±0.5 s, contacts as given,
            // detections within the bout widened by that window.
            std::vector<double> wide;
            for (const auto& st : steps)
                if (st.event.t_s >= b.start_s - kMobilisedToleranceS &&
                    st.event.t_s <= b.end_s + kMobilisedToleranceS)
                    wide.push_back(st.event.t_s);
            const auto mm =
                core::matchStepsMutualNearest(b.raw_contacts_s, wide, kMobilisedToleranceS);
            mobilised.reference += mm.reference;
            mobilised.detected += mm.detected;
            mobilised.true_positives += mm.true_positives;
            const auto pm = boutSteps(paper_steps[i], b).match;
            plain.reference += pm.reference;
            plain.detected += pm.detected;
            plain.true_positives += pm.true_positives;
            const double est = distanceOf(bs.lengths);
            const double pct = 100.0 * (est - b.length_m) / b.length_m;
            const double apct =
                100.0 * (distanceOf(boutSteps(asteps, b).lengths) - b.length_m) / b.length_m;
            const int cls = b.speed_mps < 0.6 ? 1 : 2;
            for (int c : {0, cls}) {
                err_fixed[c].add(pct);
                err_adapt[c].add(apct);
            }
            // Net turn over the bout: the continuous heading from its start to its end (the
            // instants the reference's turns lie between). Step headings are averages over
            // each step's period, so the first one reaches back before the bout.
            const double turn = (heading.at(b.end_s) - heading.at(b.start_s)) * core::kRadToDeg;
            std::string turn_ref = b.turns ? fmt("%+.0f", b.ref_turn_deg) : std::string("none");
            if (b.turns)
                turn_err.add(turn - b.ref_turn_deg);
            line(
                fmt("| %s | %zu | %.2f | %d | %d | %d | %.3f | %.3f | %.4f | %.2f | %.2f | %+.1f | "
                    "%+.1f | %s | %+.0f |",
                    real[i].name.c_str(), bi + 1, b.speed_mps, m.reference, m.detected,
                    m.true_positives, m.precision, m.recall, sl.k, b.length_m, est, pct, apct,
                    turn_ref.c_str(), turn));
        }
    }
    for (auto* r : {&all, &slow, &brisk, &plain, &mobilised})
        core::finishScores(*r);
    line("");
    line(
        "| bouts | contacts | detected | TP | precision | recall | mean \\|bout distance "
        "error\\|, fixed K | same, adaptive K(f) |");
    line("|---|---|---|---|---|---|---|---|");
    const core::StepMatchResult* rows[3] = {&all, &slow, &brisk};
    const char* names[3] = {"all", "speed < 0.6 m/s", "speed ≥ 0.6 m/s"};
    for (int c = 0; c < 3; ++c)
        line(fmt("| %s | %d | %d | %d | %.3f | %.3f | %.1f %% | %.1f %% |", names[c],
                 rows[c]->reference, rows[c]->detected, rows[c]->true_positives, rows[c]->precision,
                 rows[c]->recall, err_fixed[c].meanAbs(), err_adapt[c].meanAbs()));
    line(
        fmt("| all, the paper's detector (fixed 9.81 m/s², fixed thresholds) | %d | %d | %d | "
            "%.3f | %.3f | | |",
            plain.reference, plain.detected, plain.true_positives, plain.precision, plain.recall));
    line(
        fmt("| all, scored by the Mobilise-D rule (mutual nearest, ±0.5 s, contacts as given) | "
            "%d | %d | %d | %.3f | %.3f | | |",
            mobilised.reference, mobilised.detected, mobilised.true_positives, mobilised.precision,
            mobilised.recall));
    line("");
    line(fmt(
        "Adaptive K(f) of each fold: the table through the bouts' paces in %d of %zu folds, "
        "the line in the others (fewer than three paces 0.2 Hz apart, or a pace whose K came out "
        "not positive).",
        tabulated_folds, real.size()));
    line("");
    if (!turn_err.v.empty())
        line(
            fmt("Turns: over the %zu bouts with reference turns, estimated net turn minus "
                "reference: mean %+.0f°, mean |.| %.0f°.",
                turn_err.v.size(), turn_err.mean(), turn_err.meanAbs()));

    // Per-walker K, the paper's and the workstation's procedure: K fitted on one straight walk
    // of the person (their Test5_Trial1 bout, known length), then used on their other walks.
    line("");
    line("### Per-walker K on real walkers");
    line("");
    line(
        "K fitted with `fit-k`'s least squares on one straight walk of the person (the bout of "
        "`<person>_Test5_Trial1`, its reference length), as an operator calibrates a walker, "
        "then used on that person's other recordings. HA002 has no straight walk and is left "
        "out. Bout length as above.");
    line("");
    line("| person | K | recording | bout | speed (m/s) | length (m) | estimated (m) | error % |");
    line("|---|---|---|---|---|---|---|---|");
    struct PerWalker {
        Stats repeat, brisk, slow;
    };
    // The protocol for one exponent p of the model; prints the bouts when `rows`.
    auto perWalker = [&](double exponent, bool print_rows) {
        PerWalker r;
        for (const RealWalk& cal : real) {
            const std::string suffix = "_Test5_Trial1";
            if (cal.name.size() <= suffix.size() ||
                cal.name.compare(cal.name.size() - suffix.size(), suffix.size(), suffix) != 0)
                continue;
            const std::string person = cal.name.substr(0, cal.name.size() - suffix.size());
            core::StepLengthSettings sl = base;
            sl.exponent = exponent;
            const auto cal_steps = track(cal.samples, sl);
            std::vector<core::KnownDistanceWalk> walks;
            for (const Bout& b : cal.bouts)
                walks.push_back(known(boutSteps(cal_steps, b).lengths, b.length_m));
            sl.k = core::fitK(walks, exponent);
            for (const RealWalk& w : real) {
                if (w.name == cal.name || w.name.rfind(person + "_", 0) != 0)
                    continue;
                const auto steps = track(w.samples, sl);
                const bool repeat = w.name.find("_Test5_") != std::string::npos;
                for (std::size_t bi = 0; bi < w.bouts.size(); ++bi) {
                    const Bout& b = w.bouts[bi];
                    const double est = distanceOf(boutSteps(steps, b).lengths);
                    const double pct = 100.0 * (est - b.length_m) / b.length_m;
                    (repeat ? r.repeat : b.speed_mps < 0.6 ? r.slow : r.brisk).add(pct);
                    if (print_rows)
                        line(fmt("| %s | %.4f | %s | %zu | %.2f | %.2f | %.2f | %+.1f |",
                                 person.c_str(), sl.k, w.name.c_str(), bi + 1, b.speed_mps,
                                 b.length_m, est, pct));
                }
            }
        }
        return r;
    };
    const PerWalker pw = perWalker(base.exponent, true);
    line("");
    if (!pw.repeat.v.empty() && !pw.brisk.v.empty() && !pw.slow.v.empty())
        line(
            fmt("Mean |error|: the repeat straight walk %.1f %% (%zu walks); daily-life bouts "
                "≥ 0.6 m/s %.1f %% (%zu), < 0.6 m/s %.1f %% (%zu).",
                pw.repeat.meanAbs(), pw.repeat.v.size(), pw.brisk.meanAbs(), pw.brisk.v.size(),
                pw.slow.meanAbs(), pw.slow.v.size()));
    line("");
    line(
        "The same protocol with other exponents p of SL = K·(a_max − a_min)^p, K refitted on "
        "the straight walk each time (mean |error|):");
    line("");
    line("| p | repeat straight walk | daily-life bouts ≥ 0.6 m/s | < 0.6 m/s |");
    line("|---|---|---|---|");
    for (double p : {0.25, 0.5, 1.0, 1.5}) {
        const PerWalker e = perWalker(p, false);
        if (!e.repeat.v.empty() && !e.brisk.v.empty() && !e.slow.v.empty())
            line(fmt("| %.2f | %.1f %% | %.1f %% | %.1f %% |", p, e.repeat.meanAbs(),
                     e.brisk.meanAbs(), e.slow.meanAbs()));
    }

    // The exponent fitted with K (fit-k --fit-exponent) on the other recordings' bouts, as the
    // one-K-for-everyone table above fits K alone.
    Stats fx_brisk, fx_slow;
    std::vector<double> fx_p;
    for (std::size_t i = 0; i < real.size(); ++i) {
        std::vector<core::KnownDistanceWalk> others;
        for (std::size_t j = 0; j < real.size(); ++j)
            if (j != i)
                for (const Bout& b : real[j].bouts)
                    others.push_back(known(boutSteps(real_steps[j], b).lengths, b.length_m));
        const core::ExponentFit ef = core::fitExponent(others, base);
        fx_p.push_back(ef.settings.exponent);
        const auto steps = track(real[i].samples, ef.settings);
        for (const Bout& b : real[i].bouts) {
            const double est = distanceOf(boutSteps(steps, b).lengths);
            (b.speed_mps < 0.6 ? fx_slow : fx_brisk).add(100.0 * (est - b.length_m) / b.length_m);
        }
    }
    if (!fx_p.empty() && !fx_brisk.v.empty() && !fx_slow.v.empty()) {
        const auto [pmin, pmax] = std::minmax_element(fx_p.begin(), fx_p.end());
        line("");
        line(
            fmt("With the exponent fitted together with K on the other recordings' bouts "
                "(`fit-k --fit-exponent`, leave-one-recording-out; p = %.2f-%.2f over the "
                "folds), the mean |bout distance error| is %.1f %% on bouts ≥ 0.6 m/s and "
                "%.1f %% on slower ones, against %.1f %% and %.1f %% with K alone at p = 1/4 "
                "(the table above).",
                *pmin, *pmax, fx_brisk.meanAbs(), fx_slow.meanAbs(), err_fixed[2].meanAbs(),
                err_fixed[1].meanAbs()));
    }

    QFile f(out_path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate) ||
        f.write(md.data(), static_cast<qint64>(md.size())) != static_cast<qint64>(md.size())) {
        std::fprintf(stderr, "beltnav-accuracy: cannot write %s\n", qPrintable(out_path));
        return 1;
    }
    std::fputs(md.c_str(), stdout);
    return 0;
}
