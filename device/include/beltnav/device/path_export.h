// Export of a walk: the dead-reckoned path as CSV (units in the header) and a session report
// as a self-contained HTML page (figures, settings, optional images of the views).
#pragma once

#include <QString>
#include <QStringList>
#include <span>
#include <vector>

#include "beltnav/core/pipeline.h"

namespace beltnav::device {

/// Header: t_s,x_m,y_m,heading_rad,step_length_m; one row per step, 9 significant digits.
/// t_s is written as the step's time − `t0_s`: the workstation passes the walk's first sample,
/// so that a live walk and the replay of its recording give the same times (the live link's
/// clock runs from the connection, a replay's from the recording's first sample).
QString pathCsv(std::span<const core::PdrStep> steps, double t0_s = 0.0);
bool exportPathCsv(const QString& path, std::span<const core::PdrStep> steps,
                   QString* error = nullptr, double t0_s = 0.0);

/// What the report shows.
struct SessionReport {
    QString title = QStringLiteral("beltnav walk");
    QString walker;
    QString source;  ///< "virtual module", a serial port or a recording's name
    /// The calibration the samples were corrected with (describeCalibration()); no row when
    /// empty.
    QString calibration;
    QString started;
    double duration_s = 0.0;
    int steps = 0;
    double distance_m = 0.0;
    double cadence_spm = 0.0;
    double mean_step_length_m = 0.0;
    double final_heading_rad = 0.0;
    /// Continuous heading change since the start (not wrapped: three corners are +270°).
    double turned_rad = core::kNaN;
    double end_x_m = 0.0;
    double end_y_m = 0.0;
    core::StepLengthSettings step_length;
    /// Holes in the samples longer than gap_threshold_s (see core::PipelineDiagnostics).
    std::int64_t time_gaps = 0;
    double time_gap_s = 0.0;
    double longest_gap_s = 0.0;
    double gap_threshold_s = 0.5;
    /// The link over the walk (its counters then less those at its start); no row when
    /// samples_lost is negative (not known).
    std::int64_t samples_lost = -1;
    std::int64_t crc_errors = 0;
    std::int64_t reconnects = 0;
    /// Against a known truth (NaN when there is none).
    double rms_error_m = core::kNaN;
    double true_distance_m = core::kNaN;
    /// A PNG written beside the report, shown inline (file name relative to it) with its
    /// caption below.
    struct Figure {
        QString file;
        QString caption;
    };
    std::vector<Figure> figures;
    QString notes;
};

QString sessionReportHtml(const SessionReport& report);

}  // namespace beltnav::device
