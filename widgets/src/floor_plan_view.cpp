// Floor plan view: a QGraphicsScene in metres (y flipped), items for the plan, the truth, the
// path, the dots and the pose; grid in drawBackground; path appended on a ~30 Hz timer.
#include "beltnav/widgets/floor_plan_view.h"

#include <QBuffer>
#include <QDir>
#include <QFileInfo>
#include <QFontMetrics>
#include <QGraphicsEllipseItem>
#include <QGraphicsLineItem>
#include <QGraphicsPathItem>
#include <QGraphicsPixmapItem>
#include <QGraphicsPolygonItem>
#include <QGraphicsScene>
#include <QImageReader>
#include <QMouseEvent>
#include <QPaintEngine>
#include <QPainter>
#include <QScrollBar>
#include <QSvgGenerator>
#include <QSvgRenderer>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/save_file.h"
#include "beltnav/widgets/image_file.h"

namespace beltnav::widgets {

namespace {
const QColor kPath(0x1f, 0x5f, 0xa8);
const QColor kTruth(0x2e, 0x7d, 0x32);
const QColor kPose(0xc6, 0x28, 0x28);
const QColor kStart(0x6a, 0x1b, 0x9a);
constexpr double kDotRadius_m = 0.09;
constexpr int kSvgPlanPixels = 2400;  // an SVG plan is rasterised this wide

QPolygonF arrow(double length_px) {
    return QPolygonF({QPointF(length_px, 0.0), QPointF(-0.45 * length_px, 0.55 * length_px),
                      QPointF(-0.15 * length_px, 0.0),
                      QPointF(-0.45 * length_px, -0.55 * length_px)});
}
}  // namespace

/// The plan image. Shown smaller than its own pixels (a 2400 px plan in a 600 px view), it is
/// drawn from a copy scaled to the screen pixels it covers, each the average of the plan pixels
/// under it: the painter's smooth transform reads only the 2 × 2 pixels nearest each screen
/// pixel, so thin walls and room names broke up and shimmered as the view zoomed. The copy is
/// made again only when the zoom changes (4 ms at a quarter size, 20 ms at 0.8 for a
/// 2400 × 1500 plan). Shown at 0.8 of its size or larger, where the painter's filter is sharp
/// enough, in a vector export, or rotated, the item draws as a plain pixmap item.
class PlanImageItem : public QGraphicsPixmapItem {
  public:
    void paint(QPainter* painter, const QStyleOptionGraphicsItem* option,
               QWidget* widget) override {
        const QPixmap& source = pixmap();
        const QTransform t = painter->worldTransform();
        const double ratio = painter->device()->devicePixelRatioF();
        const double sx = t.m11() * ratio, sy = t.m22() * ratio;  // device px per plan px
        const bool raster = painter->paintEngine() != nullptr &&
                            painter->paintEngine()->type() == QPaintEngine::Raster;
        if (source.isNull() || !raster || t.type() > QTransform::TxScale || sx <= 0.0 ||
            sy <= 0.0 || sx > kLargest || sy > kLargest) {
            QGraphicsPixmapItem::paint(painter, option, widget);
            return;
        }
        const QSize target(std::max(1, int(std::lround(source.width() * sx))),
                           std::max(1, int(std::lround(source.height() * sy))));
        if (shown_.size() != target || shown_key_ != source.cacheKey()) {
            shown_ = source.scaled(target, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
            shown_key_ = source.cacheKey();
        }
        // One device pixel of the copy on one device pixel of the screen: the corner snapped.
        const QPointF corner = t.map(offset()) * ratio;
        const QPointF snapped(std::round(corner.x()) / ratio, std::round(corner.y()) / ratio);
        painter->save();
        painter->setWorldTransform(QTransform());
        painter->drawPixmap(QRectF(snapped, QSizeF(target) / ratio), shown_, QRectF(shown_.rect()));
        painter->restore();
    }

  private:
    static constexpr double kLargest = 0.8;  // above this, the painter's own filter is sharp
    QPixmap shown_;
    qint64 shown_key_ = 0;
};

/// The key in a strip under the plan, one row, drawn as the items are: the path, the reference
/// when there is one, the start and the walker now. It sits in the view's bottom margin, so it
/// never covers the plan and the scene's scrolling never smears it; exports add it below.
class PlanKey : public QWidget {
  public:
    explicit PlanKey(QWidget* parent) : QWidget(parent) {
        setAttribute(Qt::WA_TransparentForMouseEvents);
        setObjectName(QStringLiteral("floorPlanKey"));
        QFont f = font();
        f.setPointSizeF(f.pointSizeF() * 0.85);
        setFont(f);
    }
    void setShowTruth(bool show) {
        truth_ = show;
        update();
    }
    QStringList entries() const {
        QStringList e{tr("path, a dot per step")};
        if (truth_)
            e << tr("true path");
        e << tr("start") << tr("now");
        return e;
    }
    int preferredHeight() const { return QFontMetrics(font()).height() + 8; }

  protected:
    void paintEvent(QPaintEvent*) override {
        QPainter p(this);
        p.setRenderHint(QPainter::Antialiasing);
        p.fillRect(rect(), QColor(0xfb, 0xfb, 0xfa));
        p.setPen(QColor(0xd6, 0xd6, 0xd2));
        p.drawLine(QPointF(0, 0.5), QPointF(width(), 0.5));
        const QFontMetrics m(font());
        const double y = height() / 2.0;
        double x = 8.0;
        const QStringList text = entries();
        for (int i = 0; i < text.size(); ++i) {
            const int kind = i == 0 ? 0 : (truth_ ? i : i + 1);  // 0 path, 1 truth, 2 start, 3 now
            const QPointF a(x, y), b(x + kSymbol, y);
            if (kind <= 1) {
                p.setPen(QPen(kind == 0 ? kPath : kTruth, 2.0,
                              kind == 0 ? Qt::SolidLine : Qt::DashLine));
                p.drawLine(a, b);
                if (kind == 0) {
                    p.setPen(Qt::NoPen);
                    p.setBrush(kPath);
                    p.drawEllipse((a + b) / 2.0, 2.5, 2.5);
                }
            } else {
                p.save();
                p.translate((a + b) / 2.0);
                p.setPen(kind == 2 ? QPen(kStart, 1.5) : QPen(Qt::white, 1.0));
                p.setBrush(kind == 2 ? QBrush(Qt::white) : QBrush(kPose));
                p.drawPolygon(arrow(11.0));
                p.restore();
            }
            x += kSymbol + 5;
            p.setPen(QColor(0x44, 0x44, 0x44));
            p.drawText(QPointF(x, y + (m.ascent() - m.descent()) / 2.0), text[i]);
            x += m.horizontalAdvance(text[i]) + 16;
        }
    }

  private:
    static constexpr int kSymbol = 22;
    bool truth_ = false;
};

QJsonObject toJson(const PlanAlignment& a, const QString& sidecar_dir) {
    QJsonObject o{{"image", a.image_path},
                  {"metres_per_pixel", a.metres_per_pixel},
                  {"origin_x_m", a.origin_m.x()},
                  {"origin_y_m", a.origin_m.y()},
                  {"start_x_m", a.start_m.x()},
                  {"start_y_m", a.start_m.y()},
                  {"start_heading_rad", a.start_heading_rad}};
    if (!sidecar_dir.isEmpty() && !a.image_path.isEmpty())
        o["image_relative"] = QDir(sidecar_dir).relativeFilePath(a.image_path);
    return o;
}

PlanAlignment planAlignmentFromJson(const QJsonObject& o, const QString& sidecar_dir) {
    PlanAlignment a;
    a.image_path = o.value("image").toString();
    if (const QString rel = o.value("image_relative").toString();
        !sidecar_dir.isEmpty() && !rel.isEmpty()) {
        const QString beside = QDir::cleanPath(QDir(sidecar_dir).absoluteFilePath(rel));
        if (QFileInfo::exists(beside))
            a.image_path = beside;
    }
    a.metres_per_pixel = o.value("metres_per_pixel").toDouble(a.metres_per_pixel);
    if (!(a.metres_per_pixel > 0.0))
        a.metres_per_pixel = 0.05;
    a.origin_m = QPointF(o.value("origin_x_m").toDouble(), o.value("origin_y_m").toDouble());
    a.start_m = QPointF(o.value("start_x_m").toDouble(), o.value("start_y_m").toDouble());
    a.start_heading_rad = o.value("start_heading_rad").toDouble();
    return a;
}

FloorPlanView::FloorPlanView(QWidget* parent) : QGraphicsView(parent) {
    setObjectName(QStringLiteral("floorPlan"));
    auto* scene = new QGraphicsScene(this);
    scene->setSceneRect(-500.0, -500.0, 1000.0, 1000.0);
    setScene(scene);
    setRenderHint(QPainter::Antialiasing);
    setRenderHint(QPainter::SmoothPixmapTransform);
    setViewportUpdateMode(QGraphicsView::MinimalViewportUpdate);
    setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
    setDragMode(QGraphicsView::ScrollHandDrag);
    setBackgroundBrush(QColor(0xfb, 0xfb, 0xfa));
    setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setMinimumSize(240, 120);

    plan_item_ = new PlanImageItem;
    scene->addItem(plan_item_);
    plan_item_->setZValue(0);
    plan_item_->setTransformationMode(Qt::SmoothTransformation);

    truth_item_ = scene->addPath(QPainterPath(), QPen(kTruth, 0, Qt::DashLine));
    QPen truth_pen(kTruth, 2.0, Qt::DashLine);
    truth_pen.setCosmetic(true);
    truth_item_->setPen(truth_pen);
    truth_item_->setZValue(1);

    path_pen_ = QPen(kPath, 2.0);
    path_pen_.setCosmetic(true);

    start_item_ = scene->addPolygon(arrow(14.0), QPen(kStart, 1.5), QBrush(Qt::white));
    start_item_->setFlag(QGraphicsItem::ItemIgnoresTransformations);
    start_item_->setZValue(4);
    start_item_->setToolTip(tr("Start point and initial heading"));
    pose_item_ = scene->addPolygon(arrow(16.0), QPen(Qt::white, 1.5), QBrush(kPose));
    pose_item_->setFlag(QGraphicsItem::ItemIgnoresTransformations);
    pose_item_->setZValue(5);
    pose_item_->setVisible(false);

    QPen scale_pen(kStart, 2.0, Qt::DashDotLine);
    scale_pen.setCosmetic(true);
    scale_item_ = scene->addLine(QLineF(), scale_pen);
    scale_item_->setZValue(6);
    scale_item_->setVisible(false);

    key_ = new PlanKey(this);
    setViewportMargins(0, 0, 0, key_->preferredHeight());
    placeKey();

    updateStartMarker();
    timer_.setInterval(33);
    connect(&timer_, &QTimer::timeout, this, &FloorPlanView::refresh);
    timer_.start();
}

FloorPlanView::~FloorPlanView() = default;

void FloorPlanView::setProcessor(const device::LiveProcessor* processor) {
    if (processor_)
        disconnect(processor_, nullptr, this, nullptr);
    processor_ = processor;
    clearPath();
    if (processor_)
        connect(processor_, &device::LiveProcessor::resetDone, this, &FloorPlanView::clearPath);
}

bool FloorPlanView::loadPlan(const QString& path, QString* error) {
    QPixmap pixmap;
    if (path.endsWith(QLatin1String(".svg"), Qt::CaseInsensitive)) {
        QSvgRenderer svg(path);
        if (!svg.isValid()) {
            if (error)
                *error = tr("%1 is not a readable SVG file").arg(QFileInfo(path).fileName());
            return false;
        }
        const QSizeF size = svg.defaultSize();
        const double scale = double(kSvgPlanPixels) / std::max(1.0, size.width());
        QImage image(QSize(kSvgPlanPixels, int(std::ceil(size.height() * scale))),
                     QImage::Format_ARGB32_Premultiplied);
        image.fill(Qt::white);
        QPainter p(&image);
        p.setRenderHint(QPainter::Antialiasing);
        svg.render(&p);
        p.end();
        pixmap = QPixmap::fromImage(image);
        // An SVG drawn in user units of 1 cm per unit keeps its scale: the plan's own units are
        // unknown, so the page asks for the two-point scale unless an alignment says otherwise.
        if (alignment_.image_path != path)
            alignment_.metres_per_pixel = 0.01 / scale;
    } else {
        QImageReader reader(path);
        const QImage image = reader.read();
        if (image.isNull()) {
            if (error)
                *error = tr("%1: %2").arg(QFileInfo(path).fileName(), reader.errorString());
            return false;
        }
        pixmap = QPixmap::fromImage(image);
    }
    plan_ = pixmap;
    alignment_.image_path = path;
    placePlan();
    emit alignmentChanged();
    fitAll();
    return true;
}

void FloorPlanView::clearPlan() {
    plan_ = QPixmap();
    alignment_.image_path.clear();
    placePlan();
    emit alignmentChanged();
}

bool FloorPlanView::hasPlan() const {
    return !plan_.isNull();
}

void FloorPlanView::setAlignment(const PlanAlignment& alignment) {
    const QString previous = alignment_.image_path;
    alignment_ = alignment;
    if (!alignment_.image_path.isEmpty() && alignment_.image_path != previous) {
        const PlanAlignment keep = alignment_;
        QString ignored;
        if (!loadPlan(keep.image_path, &ignored))
            alignment_.image_path.clear();
        alignment_.metres_per_pixel = keep.metres_per_pixel;
        alignment_.origin_m = keep.origin_m;
    } else if (alignment_.image_path.isEmpty()) {
        plan_ = QPixmap();
    }
    placePlan();
    updateStartMarker();
    emit alignmentChanged();
}

void FloorPlanView::placePlan() {
    plan_item_->setPixmap(plan_);
    plan_item_->setVisible(!plan_.isNull());
    // Image pixels → scene metres: uniform scale, top-left at the origin (scene y = −nav y).
    QTransform t;
    t.translate(alignment_.origin_m.x(), -alignment_.origin_m.y());
    t.scale(alignment_.metres_per_pixel, alignment_.metres_per_pixel);
    plan_item_->setTransform(t);
    viewport()->update();
}

void FloorPlanView::setScaleFromPoints(QPointF a_m, QPointF b_m, double distance_m) {
    const double d_scene = std::hypot(b_m.x() - a_m.x(), b_m.y() - a_m.y());
    if (!(distance_m > 0.0) || !(d_scene > 0.0))
        return;
    // Keep the first point where it is on the plan while the scale changes.
    const double px = (a_m.x() - alignment_.origin_m.x()) / alignment_.metres_per_pixel;
    const double py = (alignment_.origin_m.y() - a_m.y()) / alignment_.metres_per_pixel;
    alignment_.metres_per_pixel *= distance_m / d_scene;
    alignment_.origin_m = QPointF(a_m.x() - px * alignment_.metres_per_pixel,
                                  a_m.y() + py * alignment_.metres_per_pixel);
    placePlan();
    scale_item_->setVisible(false);
    emit alignmentChanged();
    fitAll();
}

void FloorPlanView::setStart(QPointF start_m, double heading_rad) {
    alignment_.start_m = start_m;
    alignment_.start_heading_rad = heading_rad;
    updateStartMarker();
    emit startChanged(start_m, heading_rad);
    emit alignmentChanged();
}

void FloorPlanView::updateStartMarker() {
    start_item_->setPos(toScene(alignment_.start_m));
    start_item_->setRotation(-alignment_.start_heading_rad * core::kRadToDeg);
}

void FloorPlanView::setMode(Mode mode) {
    mode_ = mode;
    scale_points_.clear();
    scale_item_->setVisible(false);
    setDragMode(mode == Mode::kNavigate ? QGraphicsView::ScrollHandDrag : QGraphicsView::NoDrag);
    viewport()->setCursor(mode == Mode::kNavigate ? Qt::OpenHandCursor : Qt::CrossCursor);
}

void FloorPlanView::setTruthPath(const std::vector<QPointF>& path_m) {
    truth_m_ = path_m;
    QPainterPath p;
    if (!path_m.empty()) {
        p.moveTo(toScene(path_m.front()));
        for (std::size_t i = 1; i < path_m.size(); ++i)
            p.lineTo(toScene(path_m[i]));
    }
    truth_item_->setPath(p);
    key_->setShowTruth(!path_m.empty());
    placeKey();
    if (!user_zoomed_)
        fitAll();
}

void FloorPlanView::placeKey() {
    // In the bottom margin, under the viewport (inside the frame).
    const QRect v = viewport()->geometry();
    key_->setGeometry(v.left(), v.bottom() + 1, v.width(), key_->preferredHeight());
}

QStringList FloorPlanView::keyEntries() const {
    return key_->entries();
}

void FloorPlanView::setKeyVisible(bool visible) {
    key_->setVisible(visible);
    setViewportMargins(0, 0, 0, visible ? key_->preferredHeight() : 0);
    placeKey();
}

void FloorPlanView::clearPath() {
    steps_m_.clear();
    next_step_ = processor_ ? processor_->steps().beginSeq() : 0;
    for (const auto& [cell, tile] : tiles_) {
        delete tile.line;
        delete tile.dots;
    }
    tiles_.clear();
    path_bounds_ = QRectF();
    pose_item_->setVisible(false);
}

FloorPlanView::PathTile& FloorPlanView::tileAt(const QPointF& p) {
    const std::pair<int, int> cell(static_cast<int>(std::floor(p.x() / kTileM)),
                                   static_cast<int>(std::floor(p.y() / kTileM)));
    PathTile& tile = tiles_[cell];
    if (tile.line == nullptr) {
        tile.line = scene()->addPath(QPainterPath(), path_pen_);
        tile.line->setZValue(2);
        QPainterPath dots;
        dots.setFillRule(Qt::WindingFill);  // overlapping dots stay filled
        tile.dots = scene()->addPath(dots, QPen(Qt::NoPen), QBrush(kPath));
        tile.dots->setZValue(3);
        // Painted once into a pixmap per view transform, again only when a step lands here.
        tile.line->setCacheMode(QGraphicsItem::DeviceCoordinateCache);
        tile.dots->setCacheMode(QGraphicsItem::DeviceCoordinateCache);
    }
    return tile;
}

void FloorPlanView::refresh() {
    if (!processor_)
        return;
    const auto& steps = processor_->steps();
    if (next_step_ < steps.beginSeq())
        next_step_ = steps.beginSeq();
    const auto d = processor_->diagnostics();
    const bool moved = next_step_ < steps.endSeq();
    if (moved) {
        if (steps_m_.empty()) {
            const auto& s = processor_->settings().pipeline.dead_reckoner;
            last_point_ = toScene(QPointF(s.x0_m, s.y0_m));
            path_bounds_ = QRectF(last_point_, last_point_);
        }
        // Edited copies of the tiles this batch touches, set once each at the end.
        std::map<PathTile*, std::pair<QPainterPath, QPainterPath>> edits;
        for (; next_step_ < steps.endSeq(); ++next_step_) {
            const core::PdrStep& s = steps.at(next_step_).step;
            const QPointF p = toScene(QPointF(s.x_m, s.y_m));
            steps_m_.push_back(QPointF(s.x_m, s.y_m));
            PathTile* tile = &tileAt(p);
            auto [it, added] = edits.try_emplace(tile);
            if (added)
                it->second = {tile->line->path(), tile->dots->path()};
            it->second.first.moveTo(last_point_);
            it->second.first.lineTo(p);
            it->second.second.addEllipse(p, kDotRadius_m, kDotRadius_m);
            last_point_ = p;
            path_bounds_ |= QRectF(p - QPointF(kDotRadius_m, kDotRadius_m),
                                   p + QPointF(kDotRadius_m, kDotRadius_m));
        }
        for (auto& [tile, paths] : edits) {
            tile->line->setPath(paths.first);
            tile->dots->setPath(paths.second);
        }
    }
    // The pose changes every sample (heading); redraw it when it moved visibly.
    const double rotation = -d.heading_rad * core::kRadToDeg;
    if (d.samples > 0 &&
        (moved || !pose_item_->isVisible() || std::abs(rotation - pose_item_->rotation()) > 1.0)) {
        pose_item_->setVisible(true);
        pose_item_->setPos(toScene(QPointF(d.x_m, d.y_m)));
        pose_item_->setRotation(-d.heading_rad * core::kRadToDeg);
    }
    if (moved && !user_zoomed_) {
        const QRectF r = contentRect();
        if (!mapToScene(viewport()->rect()).boundingRect().contains(r))
            fitAll();
    }
}

QRectF FloorPlanView::contentRect() const {
    QRectF r = path_bounds_ | truth_item_->path().boundingRect();
    if (plan_item_->isVisible())
        r |= plan_item_->sceneBoundingRect();
    const QPointF s = toScene(alignment_.start_m);
    r |= QRectF(s - QPointF(1.0, 1.0), s + QPointF(1.0, 1.0));
    if (r.width() < 10.0)
        r.adjust(-(10.0 - r.width()) / 2, 0, (10.0 - r.width()) / 2, 0);
    if (r.height() < 6.0)
        r.adjust(0, -(6.0 - r.height()) / 2, 0, (6.0 - r.height()) / 2);
    return r.adjusted(-1.5, -1.5, 1.5, 1.5);
}

void FloorPlanView::fitAll() {
    fitInView(contentRect(), Qt::KeepAspectRatio);  // uniform: metres stay square
    user_zoomed_ = false;
}

void FloorPlanView::resizeEvent(QResizeEvent* event) {
    QGraphicsView::resizeEvent(event);
    placeKey();
    if (!user_zoomed_)
        fitAll();
}

void FloorPlanView::wheelEvent(QWheelEvent* event) {
    const double factor = std::pow(1.0015, event->angleDelta().y());
    scale(factor, factor);
    user_zoomed_ = true;
    event->accept();
}

void FloorPlanView::drawBackground(QPainter* painter, const QRectF& rect) {
    QGraphicsView::drawBackground(painter, rect);
    if (hasPlan())
        return;
    // Metric grid: 1 m lines, 5 m lines stronger, labels along the edges in metres.
    const double pixels_per_m = transform().m11();
    const double step = pixels_per_m > 12.0 ? 1.0 : (pixels_per_m > 3.0 ? 5.0 : 10.0);
    QPen minor(QColor(0xe6, 0xe6, 0xe3), 0);
    QPen major(QColor(0xc9, 0xc9, 0xc4), 0);
    const double x0 = std::floor(rect.left() / step) * step;
    const double y0 = std::floor(rect.top() / step) * step;
    for (double x = x0; x <= rect.right(); x += step) {
        const bool is_major = std::fmod(std::abs(x) + 1e-9, 5.0 * step) < 1e-6;
        painter->setPen(is_major ? major : minor);
        painter->drawLine(QPointF(x, rect.top()), QPointF(x, rect.bottom()));
    }
    for (double y = y0; y <= rect.bottom(); y += step) {
        const bool is_major = std::fmod(std::abs(y) + 1e-9, 5.0 * step) < 1e-6;
        painter->setPen(is_major ? major : minor);
        painter->drawLine(QPointF(rect.left(), y), QPointF(rect.right(), y));
    }
    // Axis labels in device pixels so the text keeps its size.
    painter->save();
    painter->resetTransform();
    painter->setPen(QColor(0x80, 0x80, 0x7a));
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    painter->setFont(f);
    const double label_step = step * 5.0;
    const QRectF vis = mapToScene(viewport()->rect()).boundingRect();
    for (double x = std::ceil(vis.left() / label_step) * label_step; x <= vis.right();
         x += label_step) {
        const QPoint p = mapFromScene(QPointF(x, vis.bottom()));
        painter->drawText(p + QPoint(3, -4), QStringLiteral("%1 m").arg(x, 0, 'f', 0));
    }
    for (double y = std::ceil(vis.top() / label_step) * label_step; y <= vis.bottom();
         y += label_step) {
        const QPoint p = mapFromScene(QPointF(vis.left(), y));
        painter->drawText(p + QPoint(4, -3), QStringLiteral("%1 m").arg(-y + 0.0, 0, 'f', 0));
    }
    painter->restore();
}

void FloorPlanView::mousePressEvent(QMouseEvent* event) {
    const QPointF scene = mapToScene(event->position().toPoint());
    if (event->button() == Qt::LeftButton && mode_ == Mode::kStart) {
        dragging_start_ = true;
        press_scene_ = scene;
        alignment_.start_m = toNav(scene);
        updateStartMarker();
        event->accept();
        return;
    }
    if (event->button() == Qt::LeftButton && mode_ == Mode::kScale) {
        scale_points_.push_back(scene);
        if (scale_points_.size() == 1) {
            scale_item_->setLine(QLineF(scene, scene));
            scale_item_->setVisible(true);
        } else {
            scale_item_->setLine(QLineF(scale_points_[0], scene));
            const QPointF a = scale_points_[0];
            scale_points_.clear();
            emit scalePointsPicked(a, scene);
        }
        event->accept();
        return;
    }
    if (mode_ == Mode::kNavigate)
        user_zoomed_ = true;
    QGraphicsView::mousePressEvent(event);
}

void FloorPlanView::mouseMoveEvent(QMouseEvent* event) {
    const QPointF scene = mapToScene(event->position().toPoint());
    if (dragging_start_) {
        const QPointF d = scene - press_scene_;
        if (std::hypot(d.x(), d.y()) > 0.05)
            alignment_.start_heading_rad = std::atan2(-d.y(), d.x());
        updateStartMarker();
        event->accept();
        return;
    }
    if (mode_ == Mode::kScale && scale_points_.size() == 1) {
        scale_item_->setLine(QLineF(scale_points_[0], scene));
        event->accept();
        return;
    }
    QGraphicsView::mouseMoveEvent(event);
}

void FloorPlanView::mouseReleaseEvent(QMouseEvent* event) {
    if (dragging_start_ && event->button() == Qt::LeftButton) {
        dragging_start_ = false;
        setStart(alignment_.start_m, alignment_.start_heading_rad);
        event->accept();
        return;
    }
    QGraphicsView::mouseReleaseEvent(event);
}

QImage FloorPlanView::renderImage(double scale) const {
    // The view as shown, at `scale` times its pixels: the plan's own pixels and the text come
    // out sharp (a screen grab blurred the room names), lines and markers keep their look.
    const QSize logical = viewport()->size();
    const int key_h = key_->isVisible() ? key_->height() : 0;
    QImage image(QSize(logical.width(), logical.height() + key_h) * scale,
                 QImage::Format_ARGB32_Premultiplied);
    image.setDevicePixelRatio(scale);
    image.fill(backgroundBrush().color());
    QPainter painter(&image);
    painter.setRenderHints(renderHints());
    const_cast<FloorPlanView*>(this)->render(&painter, QRectF(QPointF(0, 0), QSizeF(logical)),
                                             viewport()->rect());
    if (key_h > 0)
        key_->render(&painter, QPoint(0, logical.height()), QRegion(), QWidget::DrawChildren);
    painter.end();
    return image;
}

bool FloorPlanView::exportPng(const QString& path, QString* error, double scale) {
    return savePng(renderImage(scale), path, error);
}

bool FloorPlanView::exportSvg(const QString& path, QString* error) {
    // Drawn in memory and saved whole, as the PNG is.
    QBuffer buffer;
    buffer.open(QIODevice::WriteOnly);
    QSvgGenerator svg;
    svg.setOutputDevice(&buffer);
    const QSize size = viewport()->size();
    const int key_h = key_->isVisible() ? key_->height() : 0;
    const QSize whole(size.width(), size.height() + key_h);
    svg.setSize(whole);
    svg.setViewBox(QRect(QPoint(0, 0), whole));
    svg.setTitle(tr("beltnav floor plan"));
    QPainter painter;
    if (!painter.begin(&svg)) {
        if (error)
            *error = tr("cannot write %1: the plan could not be drawn").arg(path);
        return false;
    }
    painter.setRenderHint(QPainter::Antialiasing);
    render(&painter, QRectF(QPointF(0, 0), QSizeF(size)), viewport()->rect());
    if (key_h > 0)
        key_->render(&painter, QPoint(0, size.height()), QRegion(), QWidget::DrawChildren);
    painter.end();
    return device::saveFile(path, buffer.data(), error);
}

}  // namespace beltnav::widgets
