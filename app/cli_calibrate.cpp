// beltnav-cli calibrate: the calibration from a recorded calibration session, the same file the
// workstation's wizard exports. The recording is cut into stretches (still, or turning at a
// constant rate) and each stretch the wizard would capture (warm-up, the six poses, rest, the
// rate-table plateaus) is fed to the wizard's own device::CalibrationCapture, which solves and
// judges it. A session of still poses only (no rate table) falls back to the six-pose solve with
// the gyro bias at rest and an identity gyro A⁻¹, as the file's reason says.
#include <QDateTime>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTime>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "beltnav/core/six_pose_solver.h"
#include "beltnav/device/calibration_capture.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/session_clock.h"
#include "cli_commands.h"

namespace beltnav::cli {

namespace {

// Quiet: over a block of kBlockS, every accel axis varies by less than kMaxAccelStd (the
// noise is ~0.04 m/s²) and every gyro axis by less than kMaxGyroStd (noise 0.0066 rad/s).
// A quiet block is still below kStillRate (a low-cost gyro's bias is up to ~3 °/s) and on a
// rate-table plateau above kMinTableRate.
constexpr double kBlockS = 0.5;
constexpr double kMaxAccelStd_mps2 = 0.08;
constexpr double kMaxGyroStd_radps = 0.015;
constexpr double kStillRate_radps = 8.0 * core::kDegToRad;
constexpr double kMinTableRate_radps = 20.0 * core::kDegToRad;
// Blocks of one plateau agree on the mean rate to this.
constexpr double kPlateauRateTolerance_radps = 3.0 * core::kDegToRad;
// A pose needs this much stillness; the first and last block of a stretch are dropped
// (they hold the end of the turn into the pose).
constexpr double kMinPoseS = 3.0;

struct Moments {
    int n = 0;
    std::size_t begin = 0, end = 0;  // sample indices [begin, end)
    core::Vec3 a = core::Vec3::Zero(), a2 = core::Vec3::Zero();
    core::Vec3 g = core::Vec3::Zero(), g2 = core::Vec3::Zero();
    double temp = 0.0;
    int temp_n = 0;
    double temp_first = core::kNaN, temp_last = core::kNaN;
    void add(const core::Vec3& acc, const core::Vec3& gyr, double t_degc) {
        ++n;
        a += acc;
        a2 += acc.cwiseProduct(acc);
        g += gyr;
        g2 += gyr.cwiseProduct(gyr);
        if (std::isfinite(t_degc)) {
            temp += t_degc;
            ++temp_n;
        }
    }
    void add(const Moments& o) {
        if (n == 0) {
            begin = o.begin;
            temp_first = o.meanTemp();
        }
        end = o.end;
        temp_last = o.meanTemp();
        n += o.n;
        a += o.a;
        a2 += o.a2;
        g += o.g;
        g2 += o.g2;
        temp += o.temp;
        temp_n += o.temp_n;
    }
    double meanTemp() const { return temp_n > 0 ? temp / temp_n : core::kNaN; }
    core::Vec3 meanGyro() const { return g / std::max(n, 1); }
    core::Vec3 meanAccel() const { return a / std::max(n, 1); }
    bool quiet() const {
        if (n < 2)
            return false;
        const double dn = n;
        const core::Vec3 va = a2 / dn - (a / dn).cwiseProduct(a / dn);
        const core::Vec3 vg = g2 / dn - (g / dn).cwiseProduct(g / dn);
        return va.maxCoeff() < kMaxAccelStd_mps2 * kMaxAccelStd_mps2 &&
               vg.maxCoeff() < kMaxGyroStd_radps * kMaxGyroStd_radps;
    }
    bool still() const { return quiet() && meanGyro().norm() < kStillRate_radps; }
    bool turning() const { return quiet() && meanGyro().norm() > kMinTableRate_radps; }
    double span_degc() const { return std::abs(temp_last - temp_first); }
};

// The pose whose up direction is closest to the mean specific force (+x, −x, ... as AxisPose).
core::AxisPose poseOf(const core::Vec3& accel) {
    int axis = 0;
    accel.cwiseAbs().maxCoeff(&axis);
    return static_cast<core::AxisPose>(2 * axis + (accel[axis] > 0 ? 0 : 1));
}

struct Session {
    device::RecordingHeader header;
    std::vector<device::LinkSample> samples;
    double rate_hz = 100.0;
};

Session readSession(const QString& path) {
    Session s;
    device::RecordingReader reader;
    QString err;
    if (!reader.open(path, &err))
        throw CliError(kExitInput, aboutFile(path, err).toStdString());
    s.header = reader.header();
    device::RecordedFrame frame;
    device::SessionClock clock(nominalPeriod_s(s.header));
    while (reader.next(frame)) {
        if (frame.type != static_cast<std::uint8_t>(device::FrameType::Sample))
            continue;
        const auto f = device::parseSample(frame.frame());
        if (!f)
            continue;
        const std::optional<double> t_s = clock.place(f->sequence, f->device_time_us);
        if (!t_s)
            continue;  // a time its sequence number rules out (warned below)
        device::LinkSample ls;
        ls.sequence = f->sequence;
        ls.device_time_us = f->device_time_us;
        ls.raw.t_s = *t_s;
        for (int i = 0; i < 3; ++i) {
            ls.raw.accel_lsb[i] = f->accel_lsb[i];
            ls.raw.gyro_lsb[i] = f->gyro_lsb[i];
        }
        ls.raw.temperature_lsb = f->temperature_lsb;
        s.samples.push_back(ls);
    }
    warnReading(path, clock, reader);
    if (s.samples.size() < 2)
        throw CliError(
            kExitInput,
            QStringLiteral("%1: the recording holds no samples").arg(path).toStdString());
    const double span = s.samples.back().raw.t_s - s.samples.front().raw.t_s;
    s.rate_hz = span > 0.0 ? static_cast<double>(s.samples.size() - 1) / span
                           : (s.header.sample_rate_hz > 0.0 ? s.header.sample_rate_hz : 100.0);
    return s;
}

// Runs of consecutive still blocks and of consecutive blocks turning at one rate, without the
// first and last block of each (the settling of the move into it).
struct Stretches {
    std::vector<Moments> still;
    std::vector<Moments> turning;
    Moments all_still;  // every still block, for the fallback's gyro bias
};

Stretches findStretches(const Session& s, const core::SensorScales& scales) {
    std::vector<Moments> blocks;
    Moments cur;
    double block_start = s.samples.front().raw.t_s;
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
        const core::RawSample& r = s.samples[i].raw;
        if (r.t_s - block_start >= kBlockS) {
            cur.end = i;
            blocks.push_back(cur);
            cur = {};
            cur.begin = i;
            block_start = r.t_s;
        }
        cur.add(scales.accelSi(r.accel_lsb), scales.gyroSi(r.gyro_lsb),
                scales.temperatureDegc(r.temperature_lsb));
    }
    cur.end = s.samples.size();
    blocks.push_back(cur);

    Stretches out;
    std::size_t i = 0;
    while (i < blocks.size()) {
        const bool still = blocks[i].still();
        if (!still && !blocks[i].turning()) {
            ++i;
            continue;
        }
        const core::Vec3 rate0 = blocks[i].meanGyro();
        std::size_t j = i;
        while (j < blocks.size() &&
               (still ? blocks[j].still()
                      : blocks[j].turning() &&
                            (blocks[j].meanGyro() - rate0).norm() < kPlateauRateTolerance_radps))
            ++j;
        Moments run;
        for (std::size_t k = i + 1; k + 1 < j; ++k)
            run.add(blocks[k]);
        i = j;
        if (run.n < 2)
            continue;
        if (still) {
            out.all_still.add(run);
            out.still.push_back(run);
        } else {
            out.turning.push_back(run);
        }
    }
    return out;
}

double lengthS(const Moments& m, double rate_hz) {
    return static_cast<double>(m.n) / rate_hz;
}

[[noreturn]] void missingPoses(const QString& path, const QStringList& missing) {
    throw CliError(kExitInput, QStringLiteral("%1: no still stretch of %2 s or more with %3 up; "
                                              "a calibration session holds each of the six "
                                              "poses still")
                                   .arg(path)
                                   .arg(kMinPoseS)
                                   .arg(missing.join(QStringLiteral(", ")))
                                   .toStdString());
}

// The longest still stretch per pose, or nullopt (`skip`: a stretch to use only when no other
// holds that pose, the warm-up).
std::array<std::optional<Moments>, core::kAxisPoseCount> posesOf(const Stretches& st,
                                                                 double rate_hz,
                                                                 const Moments* skip) {
    std::array<std::optional<Moments>, core::kAxisPoseCount> best{};
    for (int pass = 0; pass < 2; ++pass) {
        for (const Moments& m : st.still) {
            const bool is_skip = skip && m.begin == skip->begin;
            if ((pass == 0) == is_skip || lengthS(m, rate_hz) < kMinPoseS)
                continue;
            auto& slot = best[static_cast<std::size_t>(poseOf(m.meanAccel()))];
            if (!slot || m.n > slot->n)
                slot = m;
        }
    }
    return best;
}

// Six poses and the gyro bias at rest, no rate table, no temperature model.
device::CalibrationFile solveStillOnly(const QString& path, const Stretches& st, double rate_hz,
                                       const core::SensorScales& scales) {
    const auto best = posesOf(st, rate_hz, nullptr);
    std::vector<core::StaticPose> poses;
    QStringList missing;
    for (int p = 0; p < core::kAxisPoseCount; ++p) {
        const auto pose = static_cast<core::AxisPose>(p);
        if (!best[static_cast<std::size_t>(p)]) {
            missing << QLatin1String(core::poseName(pose));
            continue;
        }
        core::StaticPose sp;
        sp.mean_reading_mps2 = best[static_cast<std::size_t>(p)]->meanAccel();
        sp.up_direction = core::poseDirection(pose);
        poses.push_back(sp);
    }
    if (!missing.isEmpty())
        missingPoses(path, missing);
    const core::SixPoseResult fit = core::SixPoseSolver().solve(poses);
    if (!fit.ok())
        throw CliError(kExitInput, QStringLiteral("%1: six-pose fit failed: %2")
                                       .arg(path, QString::fromStdString(fit.reason))
                                       .toStdString());
    device::CalibrationFile file;
    file.calibration.scales = scales;
    fit.applyTo(file.calibration);
    file.calibration.foldGyroRestBias(st.all_still.meanGyro(), st.all_still.meanTemp());
    file.quality.temperature_calibrated = false;
    file.quality.accel_rms_residual_mg = fit.rms_residual_mg;
    file.quality.accel_condition = fit.condition_number;
    file.quality.pose_residual_mg = fit.residual_mg;
    file.quality.verdict =
        fit.rms_residual_mg < 5.0 ? QStringLiteral("pass") : QStringLiteral("warn");
    file.quality.reason = QStringLiteral(
        "six poses and gyro bias at rest; no rate table (gyro A^-1 = identity), no "
        "temperature fit");
    return file;
}

// Feeds samples [m.begin, m.end) to a capture just started; true when it completed.
bool feed(device::CalibrationCapture& c, const Session& s, const Moments& m) {
    for (std::size_t i = m.begin; i < m.end; ++i) {
        c.addSample(s.samples[i]);
        if (c.state() == device::CaptureState::Done || c.state() == device::CaptureState::Refused)
            break;
    }
    return c.state() == device::CaptureState::Done;
}

// The wizard's captures on the session's stretches, solved by the wizard's solver.
device::CalibrationFile solveSession(const QString& path, const Session& s, const Stretches& st,
                                     double table_rate_dps, QStringList& log) {
    device::CalibrationCaptureSettings cs;
    cs.sample_rate_hz = s.rate_hz;
    // Each window must fit in its stretch after the settling.
    const double margin_s = cs.settle_s + cs.stillness_window_s + 0.2;
    device::CalibrationCapture capture(cs);

    // Warm-up: the still stretch over which the temperature changes most.
    const Moments* warm = nullptr;
    for (const Moments& m : st.still)
        if (!warm || m.span_degc() > warm->span_degc())
            warm = &m;
    if (warm && warm->span_degc() >= cs.min_temperature_span_degc &&
        lengthS(*warm, s.rate_hz) > margin_s + 10.0) {
        capture.startTemperature(lengthS(*warm, s.rate_hz) - margin_s);
        feed(capture, s, *warm);
        if (capture.state() != device::CaptureState::Done)
            capture.cancel();  // keeps the blocks captured
        log << QStringLiteral("warm-up: %1 blocks over %2 degC")
                   .arg(capture.temperatureBlocks().size())
                   .arg(capture.temperatureSpan_degc(), 0, 'f', 1);
    } else {
        capture.setTemperatureSkipped(true);
        warm = nullptr;
        log << QStringLiteral("warm-up: none (no still stretch spans %1 degC)")
                   .arg(cs.min_temperature_span_degc);
    }

    const auto best = posesOf(st, s.rate_hz, warm);
    QStringList missing;
    for (int p = 0; p < core::kAxisPoseCount; ++p) {
        const auto pose = static_cast<core::AxisPose>(p);
        const auto& m = best[static_cast<std::size_t>(p)];
        capture.startPose(pose);
        if (!m || !feed(capture, s, *m))
            missing << QLatin1String(core::poseName(pose));
    }
    if (!missing.isEmpty())
        missingPoses(path, missing);

    // Rest: the longest still stretch that is not the warm-up (the gyro bias the rate table
    // is referred to).
    const Moments* rest = nullptr;
    for (const Moments& m : st.still)
        if ((!warm || m.begin != warm->begin) && (!rest || m.n > rest->n))
            rest = &m;
    if (!rest)
        rest = warm;
    capture.startRest();
    if (!rest || !feed(capture, s, *rest))
        throw CliError(kExitInput, QStringLiteral("%1: no still stretch of %2 s for the gyro "
                                                  "bias at rest")
                                       .arg(path)
                                       .arg(cs.rest_duration_s + margin_s)
                                       .toStdString());

    // Rate plateaus: the table's known rate ±table_rate_dps about the axis that points up.
    std::vector<device::RatePlateau> plan;
    std::vector<const Moments*> plateau_of;
    for (const Moments& m : st.turning) {
        const core::AxisPose up = poseOf(m.meanAccel());
        const double measured = m.meanGyro().dot(core::poseDirection(up));
        const double window = std::min(5.0, lengthS(m, s.rate_hz) - margin_s);
        if (window < 1.0)
            continue;
        plan.push_back({up, std::copysign(table_rate_dps, measured), window});
        plateau_of.push_back(&m);
        log << QStringLiteral("rate plateau: %1 up, measured %2 deg/s, table %3 deg/s")
                   .arg(QLatin1String(core::poseName(up)))
                   .arg(measured * core::kRadToDeg, 0, 'f', 2)
                   .arg(plan.back().rate_dps, 0, 'f', 1);
    }
    capture.setRateSteps(plan);
    for (std::size_t i = 0; i < plan.size(); ++i) {
        capture.startRate(static_cast<int>(i));
        if (!feed(capture, s, *plateau_of[i]))
            log << QStringLiteral("rate plateau %1 refused: %2")
                       .arg(i)
                       .arg(QString::fromStdString(capture.message()));
    }

    const device::CalibrationSolution sol = capture.solve(core::Calibration{});
    // The fields the wizard's export fills (CalibrationWizard::resultFile).
    device::CalibrationFile f;
    f.calibration = sol.calibration;
    f.quality = device::qualityOf(sol);
    return f;
}

}  // namespace

int runCalibrate(const QStringList& argv) {
    const Args args(argv, {QStringLiteral("out"), QStringLiteral("table-rate")}, {});
    if (args.positional().size() != 1)
        throw CliError(kExitUsage, "calibrate needs exactly one RECORDING");
    const auto out = args.value(QStringLiteral("out"));
    if (!out)
        throw CliError(kExitUsage, "calibrate needs --out FILE");
    checkOutputs(args, {QStringLiteral("out")});
    const double table_rate_dps = args.number(QStringLiteral("table-rate"), 90.0);
    if (!(table_rate_dps > 0.0))
        throw CliError(kExitUsage, "--table-rate must be positive (deg/s)");
    const QString path = args.positional().front();
    if (!QFile::exists(path))
        throw CliError(kExitInput, QStringLiteral("%1: no such file").arg(path).toStdString());
    if (!isRecording(path))
        throw CliError(kExitInput,
                       QStringLiteral("%1: not a beltnav recording (calibration needs the raw "
                                      "counts of the module)")
                           .arg(path)
                           .toStdString());

    const Session s = readSession(path);
    const core::SensorScales scales;  // datasheet scales, as the wizard captures
    const Stretches st = findStretches(s, scales);
    QStringList log;
    const bool rate_table = !st.turning.empty();
    device::CalibrationFile file = rate_table ? solveSession(path, s, st, table_rate_dps, log)
                                              : solveStillOnly(path, st, s.rate_hz, scales);
    if (s.header.device) {
        file.device_serial = s.header.device->serial_number;
        file.firmware = QStringLiteral("%1.%2.%3")
                            .arg(s.header.device->firmware_major)
                            .arg(s.header.device->firmware_minor)
                            .arg(s.header.device->firmware_patch);
    }
    file.created_utc = QDateTime::currentDateTimeUtc();
    file.created_utc.setTime(QTime(file.created_utc.time().hour(), file.created_utc.time().minute(),
                                   file.created_utc.time().second()));
    file.operator_name = QStringLiteral("beltnav-cli calibrate");
    QString err;
    if (!device::writeCalibrationFile(*out, file, &err))
        throw CliError(kExitInput, aboutFile(*out, err).toStdString());
    for (const QString& l : log)
        warn(l);
    const core::Calibration& c = file.calibration;
    const double t_rest = st.all_still.meanTemp();
    const core::Vec3 gb = c.gyro_temperature.at(c.tauDegc(t_rest)) * core::kRadToDeg;
    // Rounded as a person reads them; QJsonDocument escapes the path.
    const auto rounded = [](double v, int decimals) {
        const double f = std::pow(10.0, decimals);
        return std::round(v * f) / f;
    };
    const QJsonObject summary{
        {QStringLiteral("out"), *out},
        {QStringLiteral("verdict"), file.quality.verdict},
        {QStringLiteral("rate_table"), rate_table},
        {QStringLiteral("temperature_calibrated"), file.quality.temperature_calibrated},
        {QStringLiteral("accel_rms_residual_mg"), rounded(file.quality.accel_rms_residual_mg, 3)},
        {QStringLiteral("gyro_rms_residual_dps"),
         rate_table ? rounded(file.quality.gyro_rms_residual_dps, 4) : 0.0},
        {QStringLiteral("gyro_scale"),
         QJsonArray{rounded(c.gyro_inv_a(0, 0), 5), rounded(c.gyro_inv_a(1, 1), 5),
                    rounded(c.gyro_inv_a(2, 2), 5)}},
        {QStringLiteral("gyro_bias_dps"),
         QJsonArray{rounded(gb.x(), 4), rounded(gb.y(), 4), rounded(gb.z(), 4)}},
        {QStringLiteral("still_s"), rounded(lengthS(st.all_still, s.rate_hz), 1)},
        {QStringLiteral("plateaus"), static_cast<double>(st.turning.size())},
    };
    std::fputs(QJsonDocument(summary).toJson(QJsonDocument::Compact).constData(), stdout);
    std::fputc('\n', stdout);
    return 0;
}

}  // namespace beltnav::cli
