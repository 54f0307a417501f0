// Path CSV and session report HTML.
#include "beltnav/device/path_export.h"

#include <QStringList>
#include <cmath>

#include "beltnav/device/save_file.h"

namespace beltnav::device {

namespace {
bool writeText(const QString& path, const QString& text, QString* error) {
    return saveFile(path, text.toUtf8(), error);
}
QString num(double v, int precision = 9) {
    return QString::number(v, 'g', precision);
}
QString fixed(double v, int decimals) {
    return std::isfinite(v) ? QString::number(v, 'f', decimals) : QStringLiteral("–");
}
/// "+1.5", "-1.5", and "0.0" for what rounds to zero (never "+0.0" or "-0.0").
QString signedFixed(double v, int decimals) {
    const QString text = fixed(v, decimals);
    if (text == fixed(0.0, decimals) || text == QStringLiteral("-") + fixed(0.0, decimals))
        return fixed(0.0, decimals);
    return (v > 0.0 ? QStringLiteral("+") : QString()) + text;
}
}  // namespace

QString pathCsv(std::span<const core::PdrStep> steps, double t0_s) {
    QString out = QStringLiteral("t_s,x_m,y_m,heading_rad,step_length_m\n");
    for (const auto& s : steps) {
        out += num(s.event.t_s - t0_s) + ',' + num(s.x_m) + ',' + num(s.y_m) + ',' +
               num(s.heading_rad) + ',' + num(s.length_m) + '\n';
    }
    return out;
}

bool exportPathCsv(const QString& path, std::span<const core::PdrStep> steps, QString* error,
                   double t0_s) {
    return writeText(path, pathCsv(steps, t0_s), error);
}

QString sessionReportHtml(const SessionReport& r) {
    auto row = [](const QString& k, const QString& v) {
        return QStringLiteral("<tr><th>%1</th><td>%2</td></tr>\n").arg(k.toHtmlEscaped(), v);
    };
    QString h;
    h += QStringLiteral(
             "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>%1</title>\n"
             "<style>body{font-family:sans-serif;margin:2em;color:#222}"
             "table{border-collapse:collapse}th{text-align:left;padding:3px 12px 3px 0;"
             "font-weight:normal;color:#555}td{font-variant-numeric:tabular-nums;padding:3px 0}"
             "img{max-width:100%;border:1px solid #ccc}figure{margin:16px 0}"
             "figcaption{color:#555;font-size:90%}</style></head><body>\n"
             "<h1>%1</h1>\n<table>\n")
             .arg(r.title.toHtmlEscaped());
    h += row(QStringLiteral("Walker"), r.walker.toHtmlEscaped());
    h += row(QStringLiteral("Source"), r.source.toHtmlEscaped());
    if (!r.calibration.isEmpty())
        h += row(QStringLiteral("Calibration"), r.calibration.toHtmlEscaped());
    h += row(QStringLiteral("Started"), r.started.toHtmlEscaped());
    h += row(QStringLiteral("Duration"), fixed(r.duration_s, 1) + QStringLiteral(" s"));
    h += row(QStringLiteral("Steps"), QString::number(r.steps));
    h += row(QStringLiteral("Distance"), fixed(r.distance_m, 2) + QStringLiteral(" m"));
    h += row(QStringLiteral("Cadence"), fixed(r.cadence_spm, 1) + QStringLiteral(" steps/min"));
    h += row(QStringLiteral("Mean step length"),
             fixed(r.mean_step_length_m, 3) + QStringLiteral(" m"));
    h += row(QStringLiteral("Final heading"),
             fixed(r.final_heading_rad * core::kRadToDeg, 1) + QStringLiteral(" °"));
    if (std::isfinite(r.turned_rad))
        h += row(QStringLiteral("Turned"),
                 signedFixed(r.turned_rad * core::kRadToDeg, 1) + QStringLiteral(" °"));
    h += row(QStringLiteral("End position"),
             QStringLiteral("x %1 m, y %2 m").arg(fixed(r.end_x_m, 2), fixed(r.end_y_m, 2)));
    if (r.step_length.k_table.size() >= 2) {
        QStringList points;
        for (const core::GainPoint& g : r.step_length.k_table)
            points << QStringLiteral("%1 at %2 Hz").arg(fixed(g.k, 4), fixed(g.frequency_hz, 2));
        h += row(QStringLiteral("Step-length model"),
                 QStringLiteral("p %1, K(f) through %2")
                     .arg(fixed(r.step_length.exponent, 3), points.join(QStringLiteral(", "))));
    } else {
        h += row(QStringLiteral("Step-length model"),
                 QStringLiteral("K %1, p %2, dK/df %3 per Hz")
                     .arg(fixed(r.step_length.k, 4), fixed(r.step_length.exponent, 3),
                          fixed(r.step_length.k_per_hz, 4)));
    }
    h += row(QStringLiteral("Gaps in the samples"),
             r.time_gaps == 0
                 ? QStringLiteral("none longer than %1 s").arg(r.gap_threshold_s)
                 : QStringLiteral("%1 longer than %2 s, %3 s in all (the longest %4 s): steps "
                                  "and turns in them are missing")
                       .arg(r.time_gaps)
                       .arg(r.gap_threshold_s)
                       .arg(fixed(r.time_gap_s, 2), fixed(r.longest_gap_s, 2)));
    if (r.samples_lost >= 0)
        h += row(QStringLiteral("Link"), QStringLiteral("%1 samples lost, %2 CRC errors, %3 "
                                                        "reconnects")
                                             .arg(r.samples_lost)
                                             .arg(r.crc_errors)
                                             .arg(r.reconnects));
    if (std::isfinite(r.true_distance_m)) {
        h += row(QStringLiteral("True distance"), fixed(r.true_distance_m, 2) + " m");
        if (r.true_distance_m > 0.0) {
            const double e = r.distance_m - r.true_distance_m;
            h += row(QStringLiteral("Distance error"),
                     QStringLiteral("%1 m (%2 %)")
                         .arg(signedFixed(e, 2), signedFixed(100.0 * e / r.true_distance_m, 2)));
        }
    }
    if (std::isfinite(r.rms_error_m)) {
        QString v = fixed(r.rms_error_m, 3) + QStringLiteral(" m");
        if (std::isfinite(r.true_distance_m) && r.true_distance_m > 0.0)
            v += QStringLiteral(" (%1 % of the distance)")
                     .arg(fixed(100.0 * r.rms_error_m / r.true_distance_m, 2));
        h += row(QStringLiteral("RMS position error"), v);
    }
    h += QStringLiteral("</table>\n");
    if (!r.notes.isEmpty())
        h += QStringLiteral("<p>%1</p>\n").arg(r.notes.toHtmlEscaped());
    for (const SessionReport::Figure& f : r.figures)
        h += QStringLiteral(
                 "<figure><img src=\"%1\" alt=\"%2\"><figcaption>%2</figcaption>"
                 "</figure>\n")
                 .arg(f.file.toHtmlEscaped(), f.caption.toHtmlEscaped());
    h += QStringLiteral("</body></html>\n");
    return h;
}

}  // namespace beltnav::device
