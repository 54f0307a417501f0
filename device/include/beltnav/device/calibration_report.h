// The printable calibration report as HTML: device, operator, verdict, every parameter, the
// residuals and the figures (PNG images handed in by the UI). QtCore only; the UI prints it
// to PDF through QTextDocument.
#pragma once

#include <QByteArray>
#include <QString>
#include <array>
#include <utility>
#include <vector>

#include "beltnav/device/calibration_capture.h"
#include "beltnav/device/calibration_file.h"

namespace beltnav::device {

/// A figure for the report: caption and PNG bytes (embedded as a data URI).
struct ReportFigure {
    QString caption;
    QByteArray png;
};

/// With `embed_images`, figures are data URIs (a standalone HTML file); otherwise they refer
/// to "figure0", "figure1"... for a QTextDocument to resolve as added resources. With
/// `verification`, the Verify page's readings get a section of their own (poses not verified
/// are listed as such); without, the report says the calibration was not verified.
QString calibrationReportHtml(
    const CalibrationFile& file, const CalibrationSolution& solution,
    const std::vector<ReportFigure>& figures, bool embed_images = true,
    const std::array<VerifyReading, core::kAxisPoseCount>* verification = nullptr);
/// A 3×3 matrix as an HTML table with `decimals` digits.
QString matrixHtml(const core::Mat3& m, int decimals = 6);
/// A vector as "[a, b, c]" scaled by `scale`.
QString vectorText(const core::Vec3& v, double scale = 1.0, int decimals = 4);

}  // namespace beltnav::device
