// The floor plan: a PNG/JPEG/SVG plan (or a metric grid when there is none) in metres that stay
// square on screen, scaled by clicking two points and typing their distance, the start point
// and initial heading set by dragging, and the walk drawn live (step dots, current position
// and heading, the true path when known). Exports PNG and SVG.
#pragma once

#include <QGraphicsView>
#include <QImage>
#include <QJsonObject>
#include <QPen>
#include <QPointF>
#include <QRectF>
#include <QStringList>
#include <QTimer>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

class QGraphicsPathItem;
class QGraphicsPixmapItem;
class QGraphicsPolygonItem;
class QGraphicsEllipseItem;
class QGraphicsLineItem;

namespace beltnav::device {
class LiveProcessor;
}

namespace beltnav::widgets {

class PlanKey;

/// How the plan sits in the nav frame; saved with the session.
struct PlanAlignment {
    QString image_path;              ///< empty: no plan (grid only)
    double metres_per_pixel = 0.05;  ///< plan scale
    /// Nav-frame position (m) of the plan image's top-left corner (image y points to −nav y).
    QPointF origin_m{0.0, 0.0};
    QPointF start_m{0.0, 0.0};  ///< where the walk starts (nav frame, m)
    double start_heading_rad = 0.0;
};
/// With `sidecar_dir` (the folder of the NAME.plan.json being written) the image is also
/// stored relative to it ("image_relative"), so a recording folder copied to another machine
/// with its plan keeps the plan.
QJsonObject toJson(const PlanAlignment& alignment, const QString& sidecar_dir = {});
/// With `sidecar_dir`, "image_relative" is tried first when that file exists there; else the
/// absolute "image".
PlanAlignment planAlignmentFromJson(const QJsonObject& object, const QString& sidecar_dir = {});

class FloorPlanView : public QGraphicsView {
    Q_OBJECT
  public:
    enum class Mode {
        kNavigate,  ///< drag pans, wheel zooms
        kScale,     ///< click two points of the plan, then type their distance
        kStart,     ///< press at the start point, drag toward the initial heading
    };

    explicit FloorPlanView(QWidget* parent = nullptr);
    ~FloorPlanView() override;

    void setProcessor(const device::LiveProcessor* processor);

    /// Loads a PNG, JPEG or SVG plan; false with a message when it cannot be read.
    bool loadPlan(const QString& path, QString* error = nullptr);
    void clearPlan();
    bool hasPlan() const;
    const PlanAlignment& alignment() const { return alignment_; }
    void setAlignment(const PlanAlignment& alignment);
    /// The scale from two plan points (scene coordinates, m) `distance_m` apart in reality.
    void setScaleFromPoints(QPointF a_m, QPointF b_m, double distance_m);
    void setStart(QPointF start_m, double heading_rad);

    void setMode(Mode mode);
    Mode mode() const { return mode_; }

    /// The true path to overlay (nav frame, m); empty hides it.
    void setTruthPath(const std::vector<QPointF>& path_m);
    /// Scales the view so the plan, the path and the truth fit.
    void fitAll();
    void refresh();
    void clearPath();

    /// The view as shown, with its key, at `scale` times the on-screen pixels (2 by default:
    /// a print of the plan keeps its room names legible).
    bool exportPng(const QString& path, QString* error = nullptr, double scale = 2.0);
    QImage renderImage(double scale) const;
    /// The key's lines as drawn (the reference only when there is one), for tests.
    QStringList keyEntries() const;
    void setKeyVisible(bool visible);
    bool exportSvg(const QString& path, QString* error = nullptr);

    /// Drawn step positions (nav frame), for tests.
    const std::vector<QPointF>& drawnSteps() const { return steps_m_; }

    /// Scene point of a nav position: metres, y flipped so nav y points up on screen.
    static QPointF toScene(QPointF nav_m) { return {nav_m.x(), -nav_m.y()}; }
    static QPointF toNav(QPointF scene) { return {scene.x(), -scene.y()}; }

  signals:
    void startChanged(QPointF start_m, double heading_rad);
    void alignmentChanged();
    /// In kScale mode after the second click; the page asks for the distance.
    void scalePointsPicked(QPointF a_m, QPointF b_m);

  protected:
    void drawBackground(QPainter* painter, const QRectF& rect) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;

  private:
    void placePlan();
    void placeKey();
    PlanKey* key_ = nullptr;
    void updateStartMarker();
    QRectF contentRect() const;

    const device::LiveProcessor* processor_ = nullptr;
    PlanAlignment alignment_;
    QPixmap plan_;
    Mode mode_ = Mode::kNavigate;
    QGraphicsPixmapItem* plan_item_ = nullptr;
    QGraphicsPathItem* truth_item_ = nullptr;
    /// The drawn path in square tiles of the plan (kTileM), a line and a dot item each, every
    /// step in the tile of its point: a repaint paints only the tiles in its region, each
    /// from its cache until a step lands in it, so hours of laps over one corridor stay cheap
    /// (one QPainterPath took 0.1 s to repaint the pose arrow's small region at 40,000 steps
    /// and 1 s for the view; bench_gui_floor_plan).
    struct PathTile {
        QGraphicsPathItem* line = nullptr;
        QGraphicsPathItem* dots = nullptr;
    };
    static constexpr double kTileM = 4.0;
    std::map<std::pair<int, int>, PathTile> tiles_;
    QPointF last_point_;  ///< scene point of the last step drawn (or the start)
    QRectF path_bounds_;  ///< scene rectangle of the whole path (contentRect())
    QPen path_pen_;
    PathTile& tileAt(const QPointF& scene_point);
    QGraphicsPolygonItem* pose_item_ = nullptr;
    QGraphicsPolygonItem* start_item_ = nullptr;
    QGraphicsLineItem* scale_item_ = nullptr;
    std::vector<QPointF> steps_m_;
    std::vector<QPointF> truth_m_;
    std::uint64_t next_step_ = 0;
    QTimer timer_;
    bool user_zoomed_ = false;
    bool dragging_start_ = false;
    QPointF press_scene_;
    std::vector<QPointF> scale_points_;
};

}  // namespace beltnav::widgets
