// Calibration report HTML.
#include "beltnav/device/calibration_report.h"

#include "beltnav/core/pose_classifier.h"
#include "beltnav/device/serial_number.h"

namespace beltnav::device {

QString matrixHtml(const core::Mat3& m, int decimals) {
    QString s = QStringLiteral("<table class='m'>");
    for (int r = 0; r < 3; ++r) {
        s += QStringLiteral("<tr>");
        for (int c = 0; c < 3; ++c)
            s += QStringLiteral("<td align='right'>%1</td>").arg(m(r, c), 0, 'f', decimals);
        s += QStringLiteral("</tr>");
    }
    return s + QStringLiteral("</table>");
}

QString vectorText(const core::Vec3& v, double scale, int decimals) {
    return QStringLiteral("[%1, %2, %3]")
        .arg(v.x() * scale, 0, 'f', decimals)
        .arg(v.y() * scale, 0, 'f', decimals)
        .arg(v.z() * scale, 0, 'f', decimals);
}

QString calibrationReportHtml(const CalibrationFile& file, const CalibrationSolution& sol,
                              const std::vector<ReportFigure>& figures, bool embed_images,
                              const std::array<VerifyReading, core::kAxisPoseCount>* verification) {
    const core::Calibration& c = file.calibration;
    constexpr double kMg = 1000.0 / core::kStandardGravity_mps2;
    QString h;
    h += QStringLiteral(
        "<html><head><meta charset='utf-8'><title>beltnav calibration report</title>"
        "<style>body{font-family:sans-serif;font-size:10pt} h1{font-size:16pt} "
        "h2{font-size:12pt;margin-top:14pt} td{padding:1pt 6pt} "
        "table.m td{font-family:monospace} .pass{color:#1b7a3a} .warn{color:#9a6700} "
        ".fail{color:#b3261e}</style></head><body>");
    h += QStringLiteral("<h1>Belt module calibration</h1><table>");
    auto row = [&h](const QString& k, const QString& v) {
        h += QStringLiteral("<tr><td><b>%1</b></td><td>%2</td></tr>").arg(k, v);
    };
    row(QStringLiteral("Device serial"), serialNumberText(file.device_serial));
    row(QStringLiteral("Firmware"), file.firmware.toHtmlEscaped());
    row(QStringLiteral("Created (UTC)"), file.created_utc.isValid()
                                             ? file.created_utc.toUTC().toString(Qt::ISODate)
                                             : QStringLiteral("unknown"));
    row(QStringLiteral("Operator"), file.operator_name.toHtmlEscaped());
    row(QStringLiteral("Valid temperature"),
        QStringLiteral("%1 – %2 °C (reference %3 °C)%4")
            .arg(c.temperature_min_degc, 0, 'f', 1)
            .arg(c.temperature_max_degc, 0, 'f', 1)
            .arg(c.temperature_ref_degc, 0, 'f', 1)
            .arg(sol.temperature_calibrated ? QString() : QStringLiteral(", bias only")));
    const QString verdict = QString::fromLatin1(toString(sol.verdict));
    row(QStringLiteral("Verdict"),
        QStringLiteral("<span class='%1'><b>%2</b></span> — %3")
            .arg(verdict, verdict.toUpper(),
                 QString::fromStdString(sol.verdict_reason).toHtmlEscaped()));
    h += QStringLiteral("</table>");

    h += QStringLiteral("<h2>Accelerometer</h2><p>A⁻¹:</p>") + matrixHtml(c.accel_inv_a);
    h += QStringLiteral("<p>b = %1 mg at %2 °C</p>")
             .arg(vectorText(c.accel_bias_mps2, kMg, 2))
             .arg(c.temperature_ref_degc, 0, 'f', 1);
    h += QStringLiteral("<p>Temperature shape k1 = %1 mg/°C, k2 = %2 mg/°C²</p>")
             .arg(vectorText(c.accel_temperature.k1, kMg, 3),
                  vectorText(c.accel_temperature.k2, kMg, 4));
    h += QStringLiteral("<p>Condition number %1, RMS residual %2 mg. Leave-one-out: %3.</p>")
             .arg(sol.six_pose.condition_number, 0, 'f', 2)
             .arg(sol.six_pose.rms_residual_mg, 0, 'f', 2)
             .arg(QString::fromStdString(sol.leave_one_out).toHtmlEscaped());
    if (!sol.six_pose.residual_mg.empty()) {
        h += QStringLiteral("<table><tr><td><b>Pose</b></td><td><b>Residual (mg)</b></td></tr>");
        for (std::size_t i = 0; i < sol.six_pose.residual_mg.size(); ++i)
            h += QStringLiteral("<tr><td>%1</td><td align='right'>%2</td></tr>")
                     .arg(QString::number(static_cast<int>(i) + 1))
                     .arg(sol.six_pose.residual_mg[i], 0, 'f', 2);
        h += QStringLiteral("</table>");
    }

    h += QStringLiteral("<h2>Gyroscope</h2><p>A⁻¹:</p>") + matrixHtml(c.gyro_inv_a);
    h += QStringLiteral("<p>Bias k0 = %1 °/s, k1 = %2 °/s/°C, k2 = %3 °/s/°C²</p>")
             .arg(vectorText(c.gyro_temperature.k0, core::kRadToDeg, 3),
                  vectorText(c.gyro_temperature.k1, core::kRadToDeg, 4),
                  vectorText(c.gyro_temperature.k2, core::kRadToDeg, 5));
    h += QStringLiteral("<p>Condition number %1, RMS residual %2 °/s.</p>")
             .arg(sol.rate_table.condition_number, 0, 'f', 2)
             .arg(sol.rate_table.rms_residual_dps, 0, 'f', 3);

    h += QStringLiteral(
             "<h2>Change from the previous calibration</h2><p>A⁻¹ accelerometer "
             "%1 %, b %2 mg; A⁻¹ gyroscope %3 %, bias %4 °/s.</p>")
             .arg(sol.accel_inv_a_change_rel * 100.0, 0, 'f', 3)
             .arg(sol.accel_bias_change_mg, 0, 'f', 2)
             .arg(sol.gyro_inv_a_change_rel * 100.0, 0, 'f', 3)
             .arg(sol.gyro_bias_change_dps, 0, 'f', 3);

    h += QStringLiteral("<h2>Verification</h2>");
    const VerificationSummary checked =
        verification ? summarizeVerification(*verification) : VerificationSummary{};
    if (checked.verified == 0) {
        h += QStringLiteral("<p>Not verified: no pose was read back with this calibration.</p>");
    } else {
        const QString worst = QString::fromLatin1(toString(checked.verdict));
        h += QStringLiteral(
                 "<p><span class='%1'><b>%2</b></span> — %3 of %4 poses verified, "
                 "%5 over a warn limit, %6 over a fail limit.</p>")
                 .arg(worst, worst.toUpper())
                 .arg(checked.verified)
                 .arg(core::kAxisPoseCount)
                 .arg(checked.warned)
                 .arg(checked.failed);
        h += QStringLiteral(
            "<table><tr><td><b>Pose</b></td><td><b>|a| − 1 g (mg)</b></td>"
            "<td><b>|ω| at rest (°/s)</b></td><td><b>Check</b></td></tr>");
        for (int i = 0; i < core::kAxisPoseCount; ++i) {
            const VerifyReading& v = (*verification)[static_cast<std::size_t>(i)];
            const QString pose = QString::fromLatin1(core::poseName(static_cast<core::AxisPose>(i)))
                                     .replace(QLatin1Char('-'), QChar(0x2212)) +
                                 QStringLiteral(" up");
            if (!v.valid) {
                h += QStringLiteral(
                         "<tr><td>%1</td><td align='right'>—</td>"
                         "<td align='right'>—</td><td>not verified</td></tr>")
                         .arg(pose);
                continue;
            }
            const QString result = QString::fromLatin1(toString(v.verdict));
            h += QStringLiteral(
                     "<tr><td>%1</td><td align='right'>%2</td><td align='right'>%3</td>"
                     "<td class='%4'>%4</td></tr>")
                     .arg(pose)
                     .arg(v.accel_error_mg, 0, 'f', 2)
                     .arg(v.gyro_norm_radps * core::kRadToDeg, 0, 'f', 3)
                     .arg(result);
        }
        h += QStringLiteral("</table>");
    }
    for (std::size_t i = 0; i < figures.size(); ++i) {
        const QString src = embed_images ? QStringLiteral("data:image/png;base64,") +
                                               QString::fromLatin1(figures[i].png.toBase64())
                                         : QStringLiteral("figure%1").arg(i);
        h += QStringLiteral("<h2>%1</h2><p><img src='%2' width='560'></p>")
                 .arg(figures[i].caption.toHtmlEscaped(), src);
    }
    h += QStringLiteral("</body></html>");
    return h;
}

}  // namespace beltnav::device
