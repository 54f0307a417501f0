// Live plots of a walk (QCustomPlot, one plot with three stacked axis rects sharing time):
// filtered a3D (raw on a toggle) with the max/min thresholds, the zero-crossing level, the
// max and min peaks and the crossings that made steps; ω3D with the zero-angular-rate periods
// shaded; heading. Drawn from the LiveProcessor's rings on a ~30 Hz timer, never per sample.
#pragma once

#include <QElapsedTimer>
#include <QTimer>
#include <QWidget>
#include <cstdint>

class QCustomPlot;
class QCPGraph;
class QCPAxisRect;
class QCheckBox;
class QLabel;
class QSpinBox;
class QToolButton;

namespace beltnav::device {
class LiveProcessor;
}

namespace beltnav::widgets {

/// Drawing figures for the benchmark and the status line.
struct LivePlotsStats {
    std::uint64_t frames = 0;     ///< replots done
    double last_replot_ms = 0.0;  ///< QCustomPlot's own replot time
    double mean_replot_ms = 0.0;
    double last_latency_ms = 0.0;  ///< oldest undrawn sample's batch arrival → replot done
    double max_latency_ms = 0.0;
    double mean_latency_ms = 0.0;
    std::size_t points = 0;  ///< data points held by all graphs
};

class LivePlots : public QWidget {
    Q_OBJECT
  public:
    explicit LivePlots(QWidget* parent = nullptr);
    ~LivePlots() override;

    void setProcessor(const device::LiveProcessor* processor);
    /// Rolling window (s), clamped to 5-60.
    void setWindow_s(double seconds);
    double window_s() const;
    void setPaused(bool paused);
    bool paused() const { return paused_; }
    void setRawVisible(bool visible);
    /// Redraw interval (ms); ~30 Hz by default.
    void setRefreshInterval(int ms) { timer_.setInterval(ms); }

    /// Pulls what is new from the processor and replots (what the timer calls); nothing
    /// while paused (the processor's rings keep the samples until resumed).
    void refresh();
    /// Forgets the drawn data (a new walk).
    void clear();

    /// The figure as a picture for reports: the legend line above the plots, without the
    /// window, raw and pause controls.
    QPixmap figure() const;

    const LivePlotsStats& stats() const { return stats_; }
    void resetStats();

    // The graphs, for tests (keys = sample times, s).
    QCustomPlot* plot() const { return plot_; }
    QCPGraph* filteredGraph() const { return filtered_; }
    QCPGraph* rawGraph() const { return raw_; }
    QCPGraph* maxPeakGraph() const { return max_peaks_; }
    QCPGraph* minPeakGraph() const { return min_peaks_; }
    QCPGraph* stepGraph() const { return crossings_; }
    QCPGraph* rateGraph() const { return rate_; }
    QCPGraph* stationaryGraph() const { return stationary_; }
    QCPGraph* headingGraph() const { return heading_; }

  signals:
    /// refresh() put new step markers on the plot (the step counter beside it follows at
    /// once, so it never shows fewer steps than the plot).
    void stepsDrawn();

  private:
    void onBatch();
    void applyWindow(double latest_s);

    const device::LiveProcessor* processor_ = nullptr;
    QCustomPlot* plot_ = nullptr;
    QCPAxisRect* accel_rect_ = nullptr;
    QCPAxisRect* rate_rect_ = nullptr;
    QCPAxisRect* heading_rect_ = nullptr;
    QCPGraph* raw_ = nullptr;
    QCPGraph* filtered_ = nullptr;
    QCPGraph* max_threshold_ = nullptr;
    QCPGraph* min_threshold_ = nullptr;
    QCPGraph* zero_level_ = nullptr;
    QCPGraph* max_peaks_ = nullptr;
    QCPGraph* min_peaks_ = nullptr;
    QCPGraph* crossings_ = nullptr;
    QCPGraph* rate_ = nullptr;
    QCPGraph* stationary_ = nullptr;
    QCPGraph* heading_ = nullptr;
    QSpinBox* window_spin_ = nullptr;
    QToolButton* pause_button_ = nullptr;
    QLabel* legend_ = nullptr;
    QCheckBox* raw_check_ = nullptr;
    QTimer timer_;
    QElapsedTimer clock_;

    std::uint64_t next_sample_ = 0;
    std::uint64_t next_step_ = 0;
    double latest_s_ = 0.0;
    bool paused_ = false;
    // Arrival (clock_ ms) of the oldest batch not yet drawn; < 0 when all is drawn.
    double pending_since_ms_ = -1.0;
    double drawing_since_ms_ = -1.0;  // of the batch the queued replot will draw
    LivePlotsStats stats_;
    double replot_sum_ms_ = 0.0;
    double latency_sum_ms_ = 0.0;
    std::uint64_t latency_count_ = 0;
};

}  // namespace beltnav::widgets
