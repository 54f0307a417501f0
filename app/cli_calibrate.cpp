// beltnav-cli calibrate: the calibration from a recorded session of still poses. Finds the
// still stretches, takes the longest one per pose (±x, ±y, ±z up), solves A⁻¹ and b with the
// six-pose solver and takes the gyro bias as the mean rate over all still stretches.
#include <QDateTime>
#include <QTimeZone>
#include <array>
#include <cmath>
#include <cstdio>

#include "beltnav/core/six_pose_solver.h"
#include "beltnav/device/calibration_file.h"
#include "cli_commands.h"

namespace beltnav::cli {

namespace {

// Still: over a block of kBlockS, every accel axis varies by less than kMaxAccelStd (the
// noise is ~0.04 m/s²) and every gyro axis by less than kMaxGyroStd (noise 0.0066 rad/s).
constexpr double kBlockS = 0.5;
constexpr double kMaxAccelStd_mps2 = 0.08;
constexpr double kMaxGyroStd_radps = 0.015;
// A pose needs this much stillness; the first and last block of a stretch are dropped
// (they hold the end of the turn into the pose).
constexpr double kMinPoseS = 3.0;

struct Moments {
    int n = 0;
    core::Vec3 a = core::Vec3::Zero(), a2 = core::Vec3::Zero();
    core::Vec3 g = core::Vec3::Zero(), g2 = core::Vec3::Zero();
    double temp = 0.0;
    int temp_n = 0;
    void add(const core::ImuSample& s) {
        ++n;
        a += s.accel_mps2;
        a2 += s.accel_mps2.cwiseProduct(s.accel_mps2);
        g += s.gyro_radps;
        g2 += s.gyro_radps.cwiseProduct(s.gyro_radps);
        if (std::isfinite(s.temperature_degc)) {
            temp += s.temperature_degc;
            ++temp_n;
        }
    }
    void add(const Moments& o) {
        n += o.n;
        a += o.a;
        a2 += o.a2;
        g += o.g;
        g2 += o.g2;
        temp += o.temp;
        temp_n += o.temp_n;
    }
    bool still() const {
        if (n < 2)
            return false;
        const double dn = n;
        const core::Vec3 va = a2 / dn - (a / dn).cwiseProduct(a / dn);
        const core::Vec3 vg = g2 / dn - (g / dn).cwiseProduct(g / dn);
        return va.maxCoeff() < kMaxAccelStd_mps2 * kMaxAccelStd_mps2 &&
               vg.maxCoeff() < kMaxGyroStd_radps * kMaxGyroStd_radps;
    }
};

}  // namespace

int runCalibrate(const QStringList& argv) {
    const Args args(argv, {QStringLiteral("out")}, {});
    if (args.positional().size() != 1)
        throw CliError(kExitUsage, "calibrate needs exactly one RECORDING");
    const auto out = args.value(QStringLiteral("out"));
    if (!out)
        throw CliError(kExitUsage, "calibrate needs --out FILE");
    const QString path = args.positional().front();
    if (!isRecording(path))
        throw CliError(kExitInput,
                       QStringLiteral("%1: not a beltnav recording (calibration needs the raw "
                                      "counts of the module)")
                           .arg(path)
                           .toStdString());

    // Blocks of kBlockS, then runs of still blocks: O(duration/kBlockS) memory.
    std::vector<Moments> blocks;
    std::vector<bool> still;
    Moments cur;
    double block_start = core::kNaN;
    const core::Calibration datasheet;  // identity: datasheet scales only
    forEachSample(path, datasheet, [&](const core::ImuSample& s) {
        if (!std::isfinite(block_start))
            block_start = s.t_s;
        if (s.t_s - block_start >= kBlockS) {
            blocks.push_back(cur);
            cur = {};
            block_start = s.t_s;
        }
        cur.add(s);
    });
    blocks.push_back(cur);
    // Best (longest) still run per pose; all still blocks for the gyro bias.
    std::array<Moments, 6> pose{};
    Moments rest;
    std::size_t i = 0;
    while (i < blocks.size()) {
        if (!blocks[i].still()) {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < blocks.size() && blocks[j].still())
            ++j;
        Moments run;
        for (std::size_t k = i + 1; k + 1 < j; ++k)
            run.add(blocks[k]);
        i = j;
        if (run.n < 2)
            continue;
        rest.add(run);
        const core::Vec3 m = run.a / run.n;
        int axis = 0;
        m.cwiseAbs().maxCoeff(&axis);
        const int index = 2 * axis + (m[axis] > 0 ? 0 : 1);  // +x, -x, +y, -y, +z, -z
        if (run.n > pose[static_cast<std::size_t>(index)].n)
            pose[static_cast<std::size_t>(index)] = run;
    }
    std::vector<core::StaticPose> poses;
    static const char* kNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    QStringList missing;
    const double rate =
        blocks.empty() || blocks.front().n == 0 ? 100.0 : blocks.front().n / kBlockS;
    for (int p = 0; p < 6; ++p) {
        const Moments& m = pose[static_cast<std::size_t>(p)];
        if (m.n < kMinPoseS * rate * 0.5) {
            missing << QLatin1String(kNames[p]);
            continue;
        }
        core::StaticPose sp;
        sp.mean_reading_mps2 = m.a / m.n;
        sp.up_direction = core::Vec3::Zero();
        sp.up_direction[p / 2] = p % 2 == 0 ? 1.0 : -1.0;
        poses.push_back(sp);
    }
    if (!missing.isEmpty())
        throw CliError(kExitInput,
                       QStringLiteral("%1: no still stretch of %2 s or more with %3 up; "
                                      "a calibration session holds each of the six "
                                      "poses still")
                           .arg(path)
                           .arg(kMinPoseS)
                           .arg(missing.join(QStringLiteral(", ")))
                           .toStdString());
    const core::SixPoseResult fit = core::SixPoseSolver().solve(poses);
    if (!fit.ok())
        throw CliError(kExitInput, QStringLiteral("%1: six-pose fit failed: %2")
                                       .arg(path, QString::fromStdString(fit.reason))
                                       .toStdString());
    device::CalibrationFile file;
    fit.applyTo(file.calibration);
    const double rest_temp = rest.temp_n > 0 ? rest.temp / rest.temp_n : core::kNaN;
    file.calibration.foldGyroRestBias(rest.g / rest.n, rest_temp);
    file.created_utc = QDateTime::currentDateTimeUtc();
    file.operator_name = QStringLiteral("beltnav-cli calibrate");
    file.quality.temperature_calibrated = false;
    file.quality.accel_rms_residual_mg = fit.rms_residual_mg;
    file.quality.accel_condition = fit.condition_number;
    file.quality.pose_residual_mg = fit.residual_mg;
    file.quality.verdict =
        fit.rms_residual_mg < 5.0 ? QStringLiteral("pass") : QStringLiteral("warn");
    file.quality.reason = QStringLiteral(
        "six poses and gyro bias at rest; no rate table (gyro "
        "A^-1 = identity), no temperature fit");
    QString err;
    if (!device::writeCalibrationFile(*out, file, &err))
        throw CliError(kExitInput, QStringLiteral("%1: %2").arg(*out, err).toStdString());
    std::printf(
        "{\"out\": \"%s\", \"accel_rms_residual_mg\": %.3f, \"gyro_bias_dps\": [%.4f, "
        "%.4f, %.4f], \"still_s\": %.1f}\n",
        qPrintable(*out), fit.rms_residual_mg, rest.g.x() / rest.n * core::kRadToDeg,
        rest.g.y() / rest.n * core::kRadToDeg, rest.g.z() / rest.n * core::kRadToDeg,
        rest.n / rate);
    return 0;
}

}  // namespace beltnav::cli
