// Live plots: pull from the processor's rings on a timer, append, trim, queue one replot.
#include "beltnav/widgets/live_plots.h"

#include <qcustomplot.h>

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPixmap>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "beltnav/device/live_processor.h"
#include "plot_style.h"

namespace beltnav::widgets {

namespace {
/// Heading ticks in eighth, quarter, half or whole turns, two to four on the short strip, so
/// that a rectangle's 90° corners read off the axis (a plain ticker put them at 0 and 100).
class TurnTicker : public QCPAxisTicker {
  protected:
    double getTickStep(const QCPRange& range) override {
        const double span_deg = range.size();
        if (span_deg <= 150.0)
            return 45.0;
        if (span_deg <= 300.0)
            return 90.0;
        if (span_deg <= 600.0)
            return 180.0;
        return 360.0 * std::ceil(span_deg / 1080.0);
    }
};

constexpr double kMinWindow_s = 5.0;
constexpr double kMaxWindow_s = 60.0;
// Data this far before the window is kept (a little pan room); replot time grows with the
// points held, so the plots keep only what the window shows. While paused nothing is
// appended or dropped; the processor's rings hold the rest until resumed.
constexpr double kMargin_s = 2.0;
constexpr double kStationaryBand = 1e3;  // shading height, far above any axis range

const QColor kFiltered(0x1f, 0x5f, 0xa8);
const QColor kRaw(0x9a, 0xa5, 0xb1);
const QColor kThreshold(0xc0, 0x6a, 0x1e);
const QColor kZero(0x55, 0x55, 0x55);
const QColor kMaxPeak(0xc6, 0x28, 0x28);
const QColor kMinPeak(0x2e, 0x7d, 0x32);
const QColor kStep(0x6a, 0x1b, 0x9a);
const QColor kRate(0x00, 0x79, 0x6b);
const QColor kHeading(0x37, 0x47, 0x4f);

QCPGraph* line(QCPAxisRect* rect, const QColor& c, double width, Qt::PenStyle style,
               const QString& name) {
    auto* g =
        rect->parentPlot()->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    QPen pen(c, width, style);
    g->setPen(pen);
    g->setName(name);
    g->setAdaptiveSampling(true);
    return g;
}

QCPGraph* markers(QCPAxisRect* rect, const QColor& c, QCPScatterStyle::ScatterShape shape,
                  const QString& name) {
    auto* g = line(rect, c, 1.5, Qt::SolidLine, name);
    g->setLineStyle(QCPGraph::lsNone);
    g->setScatterStyle(QCPScatterStyle(shape, c, Qt::white, 8));
    g->setLayer(QStringLiteral("markers"));
    return g;
}

void styleRect(QCPAxisRect* rect, const QString& label) {
    styleAxes(rect);
    rect->axis(QCPAxis::atLeft)->setLabel(label);
    QFont small = rect->axis(QCPAxis::atLeft)->labelFont();
    small.setPointSizeF(small.pointSizeF() * 0.85);
    rect->axis(QCPAxis::atLeft)->setLabelFont(small);
    rect->axis(QCPAxis::atLeft)->setLabelPadding(2);
    rect->setAutoMargins(QCP::msLeft | QCP::msBottom | QCP::msTop);
    rect->setMinimumMargins(QMargins(0, 4, 0, 0));
}
}  // namespace

LivePlots::LivePlots(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(4);

    auto* bar = new QHBoxLayout;
    bar->setContentsMargins(4, 0, 4, 0);
    bar->addWidget(new QLabel(tr("Window"), this));
    window_spin_ = new QSpinBox(this);
    window_spin_->setObjectName(QStringLiteral("plotWindow"));
    window_spin_->setRange(int(kMinWindow_s), int(kMaxWindow_s));
    window_spin_->setValue(20);
    window_spin_->setSuffix(tr(" s"));
    bar->addWidget(window_spin_);
    raw_check_ = new QCheckBox(tr("Raw a3D"), this);
    raw_check_->setObjectName(QStringLiteral("plotRaw"));
    bar->addWidget(raw_check_);
    bar->addStretch(1);
    auto* legend = new QLabel(this);
    legend_ = legend;
    legend->setWordWrap(true);
    legend->setText(tr("<span style='color:%1'>━ filtered a3D</span>&nbsp;&nbsp;"
                       "<span style='color:%2'>┅ thresholds</span>&nbsp;&nbsp;"
                       "<span style='color:%3'>┄ zero level</span>&nbsp;&nbsp;"
                       "<span style='color:%4'>▲ max peak</span>&nbsp;&nbsp;"
                       "<span style='color:%5'>▼ min peak</span>&nbsp;&nbsp;"
                       "<span style='color:%6'>● step (zero crossing)</span>")
                        .arg(kFiltered.name(), kThreshold.name(), kZero.name(), kMaxPeak.name(),
                             kMinPeak.name(), kStep.name()));
    pause_button_ = new QToolButton(this);
    pause_button_->setObjectName(QStringLiteral("plotPause"));
    pause_button_->setText(tr("Pause"));
    pause_button_->setCheckable(true);
    pause_button_->setToolTip(tr("Freeze the plots; drag to pan and wheel to zoom while paused"));
    bar->addWidget(pause_button_);
    layout->addLayout(bar);
    legend->setContentsMargins(4, 0, 4, 0);
    layout->addWidget(legend);

    plot_ = new QCustomPlot(this);
    plot_->setObjectName(QStringLiteral("livePlot"));
    // Tall enough for the three strips at a glance, short enough that the walk page fits a
    // 768 px screen with the welcome panel above it; the splitter gives it more by default.
    plot_->setMinimumHeight(150);
    plot_->setNoAntialiasingOnDrag(true);
    plot_->setPlottingHint(QCP::phCacheLabels, true);
    // Dense live lines: no antialiasing and fast polylines (the replot dominates the CPU).
    plot_->setPlottingHint(QCP::phFastPolylines, true);
    plot_->setNotAntialiasedElements(QCP::aePlottables | QCP::aeGrid | QCP::aeSubGrid |
                                     QCP::aeAxes | QCP::aeFills | QCP::aeZeroLine);
    plot_->plotLayout()->clear();
    plot_->addLayer(QStringLiteral("markers"), plot_->layer(QStringLiteral("main")),
                    QCustomPlot::limAbove);
    plot_->layer(QStringLiteral("markers"))->setMode(QCPLayer::lmBuffered);

    accel_rect_ = new QCPAxisRect(plot_);
    rate_rect_ = new QCPAxisRect(plot_);
    heading_rect_ = new QCPAxisRect(plot_);
    plot_->plotLayout()->addElement(0, 0, accel_rect_);
    plot_->plotLayout()->addElement(1, 0, rate_rect_);
    plot_->plotLayout()->addElement(2, 0, heading_rect_);
    plot_->plotLayout()->setRowStretchFactors({2.0, 1.0, 1.0});
    plot_->plotLayout()->setRowSpacing(2);
    styleRect(accel_rect_, tr("a3D (m/s²)"));
    styleRect(rate_rect_, tr("ω3D (rad/s)"));
    // The two short strips keep to two to four ticks whatever their range: QCustomPlot's
    // default strategy favours round steps and drew five labels into 45 px, over the title.
    rate_rect_->axis(QCPAxis::atLeft)->ticker()->setTickCount(2);
    rate_rect_->axis(QCPAxis::atLeft)
        ->ticker()
        ->setTickStepStrategy(QCPAxisTicker::tssMeetTickCount);
    styleRect(heading_rect_, tr("ψ (°)"));
    heading_rect_->axis(QCPAxis::atBottom)->setLabel(tr("time (s)"));
    // Shared time axis, the left axes lined up.
    auto* group = new QCPMarginGroup(plot_);
    for (QCPAxisRect* r : {accel_rect_, rate_rect_, heading_rect_}) {
        r->setMarginGroup(QCP::msLeft, group);
        connect(r->axis(QCPAxis::atBottom), qOverload<const QCPRange&>(&QCPAxis::rangeChanged),
                this, [this](const QCPRange& range) {
                    for (QCPAxisRect* o : {accel_rect_, rate_rect_, heading_rect_})
                        if (o->axis(QCPAxis::atBottom)->range() != range)
                            o->axis(QCPAxis::atBottom)->setRange(range);
                });
    }
    accel_rect_->axis(QCPAxis::atBottom)->setTickLabels(false);
    rate_rect_->axis(QCPAxis::atBottom)->setTickLabels(false);

    raw_ = line(accel_rect_, kRaw, 1.0, Qt::SolidLine, tr("raw a3D"));
    raw_->setVisible(false);
    filtered_ = line(accel_rect_, kFiltered, 1.6, Qt::SolidLine, tr("filtered a3D"));
    max_threshold_ = line(accel_rect_, kThreshold, 1.0, Qt::DashLine, tr("max threshold"));
    min_threshold_ = line(accel_rect_, kThreshold, 1.0, Qt::DashLine, tr("min threshold"));
    zero_level_ = line(accel_rect_, kZero, 1.0, Qt::DotLine, tr("zero level"));
    max_peaks_ = markers(accel_rect_, kMaxPeak, QCPScatterStyle::ssTriangle, tr("max peaks"));
    min_peaks_ =
        markers(accel_rect_, kMinPeak, QCPScatterStyle::ssTriangleInverted, tr("min peaks"));
    crossings_ = markers(accel_rect_, kStep, QCPScatterStyle::ssDisc, tr("steps"));
    crossings_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, kStep, kStep, 7));
    accel_rect_->axis(QCPAxis::atLeft)->setRange(6.0, 14.0);

    stationary_ = line(rate_rect_, QColor(0, 0, 0, 0), 0.0, Qt::NoPen, tr("stationary"));
    stationary_->setLineStyle(QCPGraph::lsStepLeft);
    stationary_->setBrush(QColor(0x00, 0x79, 0x6b, 0x28));
    stationary_->setAdaptiveSampling(false);
    rate_ = line(rate_rect_, kRate, 1.3, Qt::SolidLine, tr("ω3D"));
    rate_rect_->axis(QCPAxis::atLeft)->setRange(0.0, 2.0);

    heading_ = line(heading_rect_, kHeading, 1.4, Qt::SolidLine, tr("heading"));
    heading_rect_->axis(QCPAxis::atLeft)->setRange(-180.0, 180.0);
    heading_rect_->axis(QCPAxis::atLeft)->setTicker(QSharedPointer<TurnTicker>::create());
    layout->addWidget(plot_, 1);

    connect(window_spin_, qOverload<int>(&QSpinBox::valueChanged), this, [this](int) {
        // A wider window needs samples already trimmed: pull them again from the rings.
        for (int i = 0; i < plot_->graphCount(); ++i)
            plot_->graph(i)->data()->clear();
        next_sample_ = processor_ ? processor_->samples().beginSeq() : 0;
        next_step_ = processor_ ? processor_->steps().beginSeq() : 0;
        if (!paused_)
            applyWindow(latest_s_);
        refresh();
        plot_->replot(QCustomPlot::rpQueuedReplot);
    });
    connect(pause_button_, &QToolButton::toggled, this, &LivePlots::setPaused);
    connect(raw_check_, &QCheckBox::toggled, this, &LivePlots::setRawVisible);
    connect(plot_, &QCustomPlot::afterReplot, this, [this] {
        ++stats_.frames;
        stats_.last_replot_ms = plot_->replotTime();
        replot_sum_ms_ += stats_.last_replot_ms;
        stats_.mean_replot_ms = replot_sum_ms_ / double(stats_.frames);
        if (drawing_since_ms_ >= 0.0) {
            const double now_ms = double(clock_.nsecsElapsed()) * 1e-6;
            stats_.last_latency_ms = now_ms - drawing_since_ms_;
            stats_.max_latency_ms = std::max(stats_.max_latency_ms, stats_.last_latency_ms);
            latency_sum_ms_ += stats_.last_latency_ms;
            ++latency_count_;
            stats_.mean_latency_ms = latency_sum_ms_ / double(latency_count_);
            drawing_since_ms_ = -1.0;
        }
    });

    clock_.start();
    timer_.setInterval(33);
    connect(&timer_, &QTimer::timeout, this, &LivePlots::refresh);
    timer_.start();
    applyWindow(0.0);
}

LivePlots::~LivePlots() = default;

void LivePlots::setProcessor(const device::LiveProcessor* processor) {
    if (processor_)
        disconnect(processor_, nullptr, this, nullptr);
    processor_ = processor;
    clear();
    if (processor_) {
        connect(processor_, &device::LiveProcessor::processed, this, &LivePlots::onBatch);
        connect(processor_, &device::LiveProcessor::resetDone, this, &LivePlots::clear);
    }
}

void LivePlots::setWindow_s(double seconds) {
    window_spin_->setValue(int(std::lround(std::clamp(seconds, kMinWindow_s, kMaxWindow_s))));
}

double LivePlots::window_s() const {
    return window_spin_->value();
}

void LivePlots::setPaused(bool paused) {
    paused_ = paused;
    if (pause_button_->isChecked() != paused)
        pause_button_->setChecked(paused);
    pause_button_->setText(paused ? tr("Resume") : tr("Pause"));
    // Zoom and pan only while paused: a live window would snap back at once.
    plot_->setInteractions(paused ? QCP::Interactions(QCP::iRangeDrag | QCP::iRangeZoom)
                                  : QCP::Interactions());
    for (QCPAxisRect* r : {accel_rect_, rate_rect_, heading_rect_}) {
        r->setRangeDrag(Qt::Horizontal | Qt::Vertical);
        r->setRangeZoom(Qt::Horizontal | Qt::Vertical);
    }
    if (!paused)
        refresh();
}

void LivePlots::setRawVisible(bool visible) {
    if (raw_check_->isChecked() != visible)
        raw_check_->setChecked(visible);
    raw_->setVisible(visible);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

QPixmap LivePlots::figure() const {
    // The legend and the plot as drawn now, on the plot's white; the control bar is for the
    // operator, not for a report. The legend is rendered without its window background.
    const QPixmap plot = plot_->grab();
    const qreal dpr = plot.devicePixelRatio();
    const int gap = 4;
    const QSize size(std::max(legend_->width(), plot_->width()),
                     legend_->height() + gap + plot_->height());
    QPixmap out(size * dpr);
    out.setDevicePixelRatio(dpr);
    out.fill(Qt::white);
    QPainter p(&out);
    legend_->render(&p, QPoint(0, 0), QRegion(), QWidget::DrawChildren);
    p.drawPixmap(QPointF(0, legend_->height() + gap), plot);
    return out;
}

void LivePlots::clear() {
    for (int i = 0; i < plot_->graphCount(); ++i)
        plot_->graph(i)->data()->clear();
    next_sample_ = processor_ ? processor_->samples().beginSeq() : 0;
    next_step_ = processor_ ? processor_->steps().beginSeq() : 0;
    latest_s_ = 0.0;
    pending_since_ms_ = -1.0;
    drawing_since_ms_ = -1.0;
    applyWindow(0.0);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

void LivePlots::resetStats() {
    stats_ = {};
    replot_sum_ms_ = 0.0;
    latency_sum_ms_ = 0.0;
    latency_count_ = 0;
}

void LivePlots::onBatch() {
    if (pending_since_ms_ < 0.0)
        pending_since_ms_ = double(clock_.nsecsElapsed()) * 1e-6;
}

void LivePlots::applyWindow(double latest_s) {
    const double w = window_s();
    const double right = std::max(latest_s, w);
    accel_rect_->axis(QCPAxis::atBottom)->setRange(right - w, right);
}

void LivePlots::refresh() {
    if (!processor_ || paused_)
        return;
    const auto& ring = processor_->samples();
    const auto& steps = processor_->steps();
    if (next_sample_ < ring.beginSeq())
        next_sample_ = ring.beginSeq();
    if (next_step_ < steps.beginSeq())
        next_step_ = steps.beginSeq();
    const bool new_samples = next_sample_ < ring.endSeq();
    const bool new_steps = next_step_ < steps.endSeq();
    if (!new_samples && !new_steps)
        return;

    // The walk's own time, from its first sample: the live link's clock runs from the
    // connection, a replay's from the recording's start, and the walk box's Elapsed from
    // the walk's start.
    const double t0_s =
        std::isfinite(processor_->firstSampleTime_s()) ? processor_->firstSampleTime_s() : 0.0;
    if (new_samples) {
        const auto n = static_cast<qsizetype>(ring.endSeq() - next_sample_);
        QVector<double> t(n), raw(n), filt(n), hi(n), lo(n), zero(n), rate(n), still(n), head(n);
        qsizetype i = 0;
        for (auto s = next_sample_; s < ring.endSeq(); ++s, ++i) {
            const device::LiveSample& x = ring.at(s);
            t[i] = x.t_s - t0_s;
            raw[i] = x.raw_a3d_mps2;
            filt[i] = x.filtered_a3d_mps2;
            hi[i] = x.max_threshold_mps2;
            lo[i] = x.min_threshold_mps2;
            zero[i] = x.zero_level_mps2;
            rate[i] = x.rate3d_radps;
            still[i] = x.stationary ? kStationaryBand : 0.0;
            head[i] = x.heading_unwrapped_rad * core::kRadToDeg;
        }
        next_sample_ = ring.endSeq();
        raw_->addData(t, raw, true);
        filtered_->addData(t, filt, true);
        max_threshold_->addData(t, hi, true);
        min_threshold_->addData(t, lo, true);
        zero_level_->addData(t, zero, true);
        rate_->addData(t, rate, true);
        stationary_->addData(t, still, true);
        heading_->addData(t, head, true);
        latest_s_ = t.back();
    }
    for (; next_step_ < steps.endSeq(); ++next_step_) {
        const device::LiveStep& s = steps.at(next_step_);
        max_peaks_->addData(s.step.event.t_max_s - t0_s, s.step.event.a_max_mps2);
        min_peaks_->addData(s.step.event.t_min_s - t0_s, s.step.event.a_min_mps2);
        crossings_->addData(s.step.event.t_s - t0_s, s.zero_level_mps2);
    }

    const double cut = latest_s_ - window_s() - kMargin_s;
    std::size_t points = 0;
    for (int g = 0; g < plot_->graphCount(); ++g) {
        plot_->graph(g)->data()->removeBefore(cut);
        points += std::size_t(plot_->graph(g)->data()->size());
    }
    stats_.points = points;
    {
        applyWindow(latest_s_);
        // a3D: at least 6-14 m/s², widened to show every peak in the window.
        bool have_a = false;
        const QCPRange win = accel_rect_->axis(QCPAxis::atBottom)->range();
        const QCPRange a = filtered_->data()->valueRange(have_a, QCP::sdBoth, win);
        if (have_a)
            accel_rect_->axis(QCPAxis::atLeft)
                ->setRange(std::min(6.0, std::floor(a.lower) - 0.5),
                           std::max(14.0, std::ceil(a.upper) + 0.5));
        // ω3D: at least 0-2 rad/s (a walk's sway), widened in 1 rad/s steps so a turn's spike
        // is drawn whole instead of clipped at the top.
        bool have_w = false;
        const QCPRange wr = rate_->data()->valueRange(have_w, QCP::sdBoth, win);
        if (have_w)
            rate_rect_->axis(QCPAxis::atLeft)
                ->setRange(0.0, std::max(2.0, std::ceil(wr.upper * 1.05)));
        // Unwrapped heading: follow its range (whole turns stay continuous).
        bool found = false;
        const QCPRange r = heading_->data()->valueRange(found);
        if (found) {
            // At least 90° tall, on 45° steps, so a straight walk does not zoom into wiggles.
            double lo = std::floor(r.lower / 45.0) * 45.0;
            double hi = std::ceil(r.upper / 45.0) * 45.0;
            if (hi - lo < 90.0) {
                const double mid = 0.5 * (lo + hi);
                lo = mid - 45.0;
                hi = mid + 45.0;
            }
            heading_rect_->axis(QCPAxis::atLeft)->setRange(lo - 10.0, hi + 10.0);
        }
    }

    // The batch waiting longest is drawn by this replot; afterReplot closes its latency.
    if (pending_since_ms_ >= 0.0 && drawing_since_ms_ < 0.0)
        drawing_since_ms_ = pending_since_ms_;
    pending_since_ms_ = -1.0;
    plot_->replot(QCustomPlot::rpQueuedReplot);
    if (new_steps)
        emit stepsDrawn();
}

}  // namespace beltnav::widgets
