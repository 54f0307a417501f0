// The walk report's whole-walk figure.
#include "beltnav/widgets/walk_overview.h"

#include <qcustomplot.h>

#include <QPainter>
#include <algorithm>
#include <cmath>

#include "plot_style.h"

namespace beltnav::widgets {

WalkOverviewSeries walkOverviewSeries(const std::vector<core::PdrStep>& steps, double t0_s) {
    WalkOverviewSeries s;
    s.t_s.reserve(steps.size());
    s.length_m.reserve(steps.size());
    s.cadence_spm.reserve(steps.size());
    s.heading_deg.reserve(steps.size());
    for (const core::PdrStep& step : steps) {
        s.t_s.push_back(step.event.t_s - t0_s);
        s.length_m.push_back(step.length_m);
        s.cadence_spm.push_back(std::isfinite(step.period_s) && step.period_s > 0.0
                                    ? 60.0 / step.period_s
                                    : core::kNaN);
        s.heading_deg.push_back(step.heading_unwrapped_rad * core::kRadToDeg);
    }
    return s;
}

namespace {

QCPAxisRect* panel(QCustomPlot& plot, int row, const QString& label) {
    auto* rect = new QCPAxisRect(&plot);
    plot.plotLayout()->addElement(row, 0, rect);
    styleAxes(rect);
    rect->axis(QCPAxis::atLeft)->setLabel(label);
    rect->axis(QCPAxis::atLeft)->ticker()->setTickCount(3);
    return rect;
}

void series(QCustomPlot& plot, QCPAxisRect* rect, const std::vector<double>& t,
            const std::vector<double>& v, const QColor& colour) {
    auto* g = plot.addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    g->setPen(QPen(colour, 1.2));
    g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, colour, colour, 3));
    g->setData(QVector<double>(t.begin(), t.end()), QVector<double>(v.begin(), v.end()), true);
    bool found = false;
    const QCPRange r = g->getValueRange(found);
    if (!found) {
        rect->axis(QCPAxis::atLeft)->setRange(0.0, 1.0);
        return;
    }
    const double pad = std::max(0.1 * r.size(), 0.05 * std::max(1.0, std::abs(r.center())));
    rect->axis(QCPAxis::atLeft)->setRange(r.lower - pad, r.upper + pad);
}

}  // namespace

QPixmap walkOverviewFigure(const std::vector<core::PdrStep>& steps,
                           const std::vector<device::A3dEnvelopeBin>& envelope,
                           double envelope_bin_s, double t0_s, QSize size,
                           double device_pixel_ratio) {
    const WalkOverviewSeries s = walkOverviewSeries(steps, t0_s);
    QCustomPlot plot;
    plot.resize(size);
    plot.setBackground(Qt::white);
    plot.plotLayout()->clear();
    const QString count =
        steps.size() == 1 ? QObject::tr("1 step") : QObject::tr("%1 steps").arg(steps.size());
    auto* title = new QCPTextElement(&plot, QObject::tr("The whole walk (%1)").arg(count),
                                     QFont(plot.font().family(), 10, QFont::Bold));
    plot.plotLayout()->addElement(0, 0, title);
    QCPAxisRect* a3d = panel(plot, 1, QObject::tr("a3D (m/s²)"));
    QCPAxisRect* length = panel(plot, 2, QObject::tr("step (m)"));
    QCPAxisRect* cadence = panel(plot, 3, QObject::tr("steps/min"));
    QCPAxisRect* heading = panel(plot, 4, QObject::tr("ψ (°)"));
    {
        // The band between each stretch's lowest and highest filtered a3D; a gap where a
        // stretch has no bin (the stand before the mounting was known).
        QVector<double> t, lo, hi;
        for (std::size_t i = 0; i < envelope.size(); ++i) {
            if (i > 0 && envelope[i].t_s - envelope[i - 1].t_s > 1.5 * envelope_bin_s) {
                // A NaN point after the last stretch: QCustomPlot breaks the band there.
                t << envelope[i - 1].t_s - t0_s + envelope_bin_s;
                lo << core::kNaN;
                hi << core::kNaN;
            }
            t << envelope[i].t_s - t0_s;
            lo << envelope[i].min_mps2;
            hi << envelope[i].max_mps2;
        }
        const QColor blue(0x1f, 0x5f, 0xa8);
        auto* low = plot.addGraph(a3d->axis(QCPAxis::atBottom), a3d->axis(QCPAxis::atLeft));
        auto* high = plot.addGraph(a3d->axis(QCPAxis::atBottom), a3d->axis(QCPAxis::atLeft));
        low->setPen(QPen(blue, 0.8));
        high->setPen(QPen(blue, 0.8));
        high->setBrush(QColor(0x1f, 0x5f, 0xa8, 0x50));
        high->setChannelFillGraph(low);
        low->setData(t, lo, true);
        high->setData(t, hi, true);
        bool found_lo = false, found_hi = false;
        const QCPRange rl = low->getValueRange(found_lo);
        const QCPRange rh = high->getValueRange(found_hi);
        if (found_lo && found_hi)
            a3d->axis(QCPAxis::atLeft)
                ->setRange(std::floor(rl.lower) - 0.5, std::ceil(rh.upper) + 0.5);
        else
            a3d->axis(QCPAxis::atLeft)->setRange(6.0, 14.0);
    }
    series(plot, length, s.t_s, s.length_m, QColor(0x6a, 0x1b, 0x9a));
    series(plot, cadence, s.t_s, s.cadence_spm, QColor(0x1f, 0x5f, 0xa8));
    series(plot, heading, s.t_s, s.heading_deg, QColor(0x37, 0x47, 0x4f));
    // One time axis: the same range and left margin in every panel, labelled once.
    double end = s.t_s.empty() ? 1.0 : std::max(1.0, s.t_s.back());
    if (!envelope.empty())
        end = std::max(end, envelope.back().t_s - t0_s + envelope_bin_s);
    auto* group = new QCPMarginGroup(&plot);
    for (QCPAxisRect* rect : {a3d, length, cadence, heading}) {
        rect->axis(QCPAxis::atBottom)->setRange(0.0, end * 1.02);
        rect->setMarginGroup(QCP::msLeft | QCP::msRight, group);
        if (rect != heading)
            rect->axis(QCPAxis::atBottom)->setTickLabels(false);
    }
    heading->axis(QCPAxis::atBottom)->setLabel(QObject::tr("time since the walk began (s)"));
    return plot.toPixmap(size.width(), size.height(), device_pixel_ratio);
}

}  // namespace beltnav::widgets
