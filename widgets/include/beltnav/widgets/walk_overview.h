// The whole walk at a glance, for the walk report: the filtered a3D's envelope and one point per
// step. The live plots show only their window (at most 60 s), so a report needs its own figure.
#pragma once

#include <QPixmap>
#include <QSize>
#include <vector>

#include "beltnav/core/pipeline.h"
#include "beltnav/device/live_processor.h"

namespace beltnav::widgets {

/// What the overview draws, per step (the figure's data, also for tests).
struct WalkOverviewSeries {
    std::vector<double> t_s;          ///< step time since `t0_s`
    std::vector<double> length_m;     ///< the step-length model's length
    std::vector<double> cadence_spm;  ///< 60 / period; NaN for a walk's first step (a gap)
    std::vector<double> heading_deg;  ///< continuous through full turns
};

WalkOverviewSeries walkOverviewSeries(const std::vector<core::PdrStep>& steps, double t0_s);

/// Four stacked panels against time: the filtered a3D's envelope (the band between its lowest
/// and highest value per stretch of `envelope_bin_s`, m/s²), step length (m), cadence
/// (steps/min) and heading (°),
/// `size` logical pixels at `device_pixel_ratio` (2 gives a sharp print). A walk with no
/// steps gives an empty frame with its axes.
QPixmap walkOverviewFigure(const std::vector<core::PdrStep>& steps,
                           const std::vector<device::A3dEnvelopeBin>& envelope,
                           double envelope_bin_s, double t0_s, QSize size = QSize(1000, 600),
                           double device_pixel_ratio = 2.0);

}  // namespace beltnav::widgets
