// Floor plan view: the metric grid, scale from two points of a plan, start point and heading by
// mouse drag, square metres, alignment JSON, PNG/SVG export, and the path from a processor.
#include <QDir>
#include <QFile>
#include <QImage>
#include <QJsonObject>
#include <QPainter>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <random>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/scenario.h"
#include "beltnav/widgets/floor_plan_view.h"
#include "test_support.h"

using namespace beltnav;
using widgets::FloorPlanView;

class TestFloorPlanView : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        beltnav::test::startWithAFreshProfile();
        QVERIFY(dir_.isValid());
    }

    void gridAndSquareMetres() {
        FloorPlanView view;
        view.resize(800, 400);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        QVERIFY(!view.hasPlan());
        view.fitAll();
        // One metre is as long across as it is up.
        QCOMPARE(std::abs(view.transform().m11()), std::abs(view.transform().m22()));
        QVERIFY(view.grab().save(beltnav::test::testOutputDir() + "/floor_plan_grid.png"));
        // The grid, read back from the pixels along a line half a metre off the horizontal
        // ones: a line at every whole metre, the stronger one every 5 m, nothing in between.
        QVERIFY(view.transform().m11() > 12.0);  // 1 m lines at this size
        const QImage image = view.viewport()->grab().toImage();
        const QRectF seen = view.mapToScene(view.viewport()->rect()).boundingRect();
        const double y_m = std::floor(seen.top()) + 1.5;
        auto darkest = [&](double x_m) {  // within a pixel of where x_m lands
            const QPoint at = view.mapFromScene(QPointF(x_m, y_m));
            int lightness = 255;
            for (int dx = -1; dx <= 1; ++dx)
                lightness = std::min(lightness, image.pixelColor(at.x() + dx, at.y()).lightness());
            return lightness;
        };
        // (A line may fall between two pixels and be drawn half as dark in both.)
        const int background = QColor(0xfb, 0xfb, 0xfa).lightness();
        int lightest_major = 0;
        int darkest_minor = 255;
        int lines = 0;
        for (double x = std::ceil(seen.left()) + 1.0; x < seen.right() - 1.0; x += 1.0) {
            const int line = darkest(x);
            const bool fifth = std::fmod(std::abs(x), 5.0) < 1e-9;
            QVERIFY2(line <= background - 8,
                     qPrintable(QStringLiteral("x %1 m: %2").arg(x).arg(line)));
            if (fifth)
                lightest_major = std::max(lightest_major, line);
            else
                darkest_minor = std::min(darkest_minor, line);
            QVERIFY2(std::abs(darkest(x + 0.5) - background) <= 2,
                     qPrintable(QStringLiteral("x %1 m: %2").arg(x + 0.5).arg(darkest(x + 0.5))));
            ++lines;
        }
        qInfo("grid lightness: background %d, minor lines down to %d, major up to %d", background,
              darkest_minor, lightest_major);
        QVERIFY(lines >= 10);
        QVERIFY(lightest_major > 0 && lightest_major < darkest_minor);
    }

    void scaleFromTwoPoints() {
        QImage image(400, 200, QImage::Format_RGB32);
        image.fill(Qt::white);
        QPainter(&image).drawRect(10, 10, 380, 180);
        const QString path = dir_.filePath("plan.png");
        QVERIFY(image.save(path));
        FloorPlanView view;
        QString error;
        QVERIFY2(view.loadPlan(path, &error), qPrintable(error));
        QVERIFY(view.hasPlan());
        const double mpp = view.alignment().metres_per_pixel;
        // Two plan points 100 px apart are 10 m apart in reality: 0.1 m per pixel.
        const QPointF a(view.alignment().origin_m.x() + 50 * mpp,
                        view.alignment().origin_m.y() - 20 * mpp);
        const QPointF b(a.x() + 100 * mpp, a.y());
        view.setScaleFromPoints(a, b, 10.0);
        BELTNAV_COMPARE_NEAR(view.alignment().metres_per_pixel, 0.1, 1e-12);
        // The first point stays on the same plan pixel (50, 20).
        const auto& al = view.alignment();
        BELTNAV_COMPARE_NEAR((a.x() - al.origin_m.x()) / al.metres_per_pixel, 50.0, 1e-9);
        BELTNAV_COMPARE_NEAR((al.origin_m.y() - a.y()) / al.metres_per_pixel, 20.0, 1e-9);

        QVERIFY(!view.loadPlan(dir_.filePath("missing.png"), &error));
        QVERIFY(!error.isEmpty());
    }

    // A recording folder (recording, NAME.plan.json, the plan image in plans/) copied to
    // another machine, where the old absolute path does not exist: the sidecar's relative
    // image path finds the copy and the view shows it. Where the relative file is missing,
    // the absolute path is used as before.
    void planSidecarTravelsWithItsFolder() {
        QTemporaryDir field;
        QVERIFY(QDir().mkpath(field.filePath("plans")));
        const QString image_path = field.filePath("plans/floor.png");
        QImage image(300, 120, QImage::Format_RGB32);
        image.fill(Qt::white);
        QVERIFY(image.save(image_path));
        widgets::PlanAlignment a;
        a.image_path = image_path;
        a.metres_per_pixel = 0.04;
        a.start_m = QPointF(2.0, -1.5);
        const QJsonObject o = widgets::toJson(a, field.path());
        QCOMPARE(o.value("image_relative").toString(), QStringLiteral("plans/floor.png"));

        QTemporaryDir office;  // the copy
        QVERIFY(QDir().mkpath(office.filePath("plans")));
        QVERIFY(QFile::copy(image_path, office.filePath("plans/floor.png")));
        QVERIFY(QFile::remove(image_path));
        const widgets::PlanAlignment back = widgets::planAlignmentFromJson(o, office.path());
        QCOMPARE(back.image_path, office.filePath("plans/floor.png"));
        QCOMPARE(back.metres_per_pixel, a.metres_per_pixel);
        QCOMPARE(back.start_m, a.start_m);
        FloorPlanView view;
        view.setAlignment(back);
        QVERIFY(view.hasPlan());
        QCOMPARE(view.alignment().image_path, office.filePath("plans/floor.png"));

        // Nothing at the relative place: the absolute path as written.
        QTemporaryDir elsewhere;
        QCOMPARE(widgets::planAlignmentFromJson(o, elsewhere.path()).image_path, image_path);
        QCOMPARE(widgets::planAlignmentFromJson(o).image_path, image_path);
    }

    // A plan shown at about an eighth of its pixels. Its pixels are black or white at random,
    // so a screen pixel showing the average of the 8 × 8 plan pixels under it has a spread of
    // 127.5 / 8 ≈ 16 grey levels about mid-grey (the mean of n fair coins scaled to 255 has a
    // standard deviation of 127.5 / √n). A painter that samples the 2 × 2 plan pixels nearest
    // each screen pixel, as the plain smooth transform does, leaves at least 127.5 / 2 ≈ 64:
    // that is the shimmer that broke up thin walls and room names.
    void smallPlanShowsAveragedPixels() {
        QImage noise(3200, 1600, QImage::Format_Grayscale8);
        std::mt19937 rng(20261213);
        for (int y = 0; y < noise.height(); ++y) {
            uchar* row = noise.scanLine(y);
            for (int x = 0; x < noise.width(); ++x)
                row[x] = (rng() & 1U) != 0 ? 255 : 0;
        }
        const QString path = dir_.filePath("noise.png");
        QVERIFY(noise.save(path));
        FloorPlanView view;
        view.resize(420, 300);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        QString error;
        QVERIFY2(view.loadPlan(path, &error), qPrintable(error));
        view.fitAll();
        const QImage shown =
            view.viewport()->grab().toImage().convertToFormat(QImage::Format_RGB32);
        // Screen pixels, not widget units: on a 2× screen each unit is 2 × 2 pixels.
        const double dpr = shown.devicePixelRatio();
        const double px_per_plan_px =
            view.transform().m11() * view.alignment().metres_per_pixel * dpr;
        QVERIFY2(px_per_plan_px > 0.08 && px_per_plan_px < 0.32,
                 qPrintable(QString::number(px_per_plan_px)));
        // The middle half of the plan on screen, away from the start marker at its corner.
        const QPointF c =
            dpr * view.mapFromScene(QPointF(
                      view.alignment().origin_m.x() + 1600 * view.alignment().metres_per_pixel,
                      -view.alignment().origin_m.y() + 800 * view.alignment().metres_per_pixel));
        const int half_w = int(800 * px_per_plan_px), half_h = int(400 * px_per_plan_px);
        double sum = 0.0, sum2 = 0.0;
        int n = 0;
        for (int y = int(c.y()) - half_h; y < int(c.y()) + half_h; ++y)
            for (int x = int(c.x()) - half_w; x < int(c.x()) + half_w; ++x) {
                const double g = qGray(shown.pixel(x, y));
                sum += g;
                sum2 += g * g;
                ++n;
            }
        QVERIFY(n > 5000);
        const double mean = sum / n;
        const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
        const double averaged_sd = 127.5 * px_per_plan_px;  // 127.5 / √(1 / s²)
        qInfo("plan at %.3f px per plan px: mean %.1f, spread %.1f grey levels (averaged %.1f)",
              px_per_plan_px, mean, sd, averaged_sd);
        BELTNAV_COMPARE_NEAR(mean, 127.5, 12.0);  // the plan is drawn, not the background
        QVERIFY2(sd < 1.5 * averaged_sd, qPrintable(QString::number(sd)));
        QVERIFY(view.grab().save(beltnav::test::testOutputDir() + "/floor_plan_noise.png"));
    }

    void startByDragging() {
        FloorPlanView view;
        view.resize(600, 400);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        view.fitAll();
        view.setMode(FloorPlanView::Mode::kStart);
        QPointF start;
        double heading = 99.0;
        connect(&view, &FloorPlanView::startChanged, this, [&](QPointF s, double h) {
            start = s;
            heading = h;
        });
        const QPoint p0(200, 250), p1(300, 150);  // right and up on screen: 45° left of x
        QTest::mousePress(view.viewport(), Qt::LeftButton, {}, p0);
        QTest::mouseMove(view.viewport(), QPoint(250, 200));
        QTest::mouseMove(view.viewport(), p1);
        QTest::mouseRelease(view.viewport(), Qt::LeftButton, {}, p1);
        const QPointF expected = FloorPlanView::toNav(view.mapToScene(p0));
        BELTNAV_COMPARE_NEAR(start.x(), expected.x(), 1e-9);
        BELTNAV_COMPARE_NEAR(start.y(), expected.y(), 1e-9);
        BELTNAV_COMPARE_NEAR(heading, core::kPi / 4.0, 1e-9);
        BELTNAV_COMPARE_NEAR(view.alignment().start_heading_rad, core::kPi / 4.0, 1e-9);

        // The alignment survives JSON.
        const widgets::PlanAlignment back =
            widgets::planAlignmentFromJson(widgets::toJson(view.alignment()));
        QCOMPARE(back.start_m, view.alignment().start_m);
        QCOMPARE(back.start_heading_rad, view.alignment().start_heading_rad);
        QCOMPARE(back.metres_per_pixel, view.alignment().metres_per_pixel);
    }

    void pathFromProcessorAndExport() {
        device::LiveProcessor p;
        FloorPlanView view;
        view.resize(800, 360);
        view.setProcessor(&p);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        const device::Scenario s = device::rectangleWalkScenario(10.0, 4.0, 2);
        device::ScenarioSimulator sim(s);
        p.setCalibration(device::toCoreCalibration(sim.unitErrors()));
        core::RawSample raw;
        while (sim.next(raw))
            p.processRaw(raw, raw.t_s);
        std::vector<QPointF> truth;
        for (const auto& pose : sim.truth().trajectory)
            truth.emplace_back(pose.position_m.x(), pose.position_m.y());
        // The key names what is drawn: the reference only once there is one.
        QCOMPARE(view.keyEntries(), QStringList({"path, a dot per step", "start", "now"}));
        view.setTruthPath(truth);
        QCOMPARE(view.keyEntries(),
                 QStringList({"path, a dot per step", "true path", "start", "now"}));
        view.refresh();
        const auto& steps = p.pipeline().steps();
        QCOMPARE(view.drawnSteps().size(), steps.size());
        for (std::size_t i = 0; i < steps.size(); ++i) {
            QCOMPARE(view.drawnSteps()[i].x(), steps[i].x_m);
            QCOMPARE(view.drawnSteps()[i].y(), steps[i].y_m);
        }
        const QString out = beltnav::test::testOutputDir();
        QString error;
        QVERIFY(view.exportPng(out + "/floor_plan_path.png", &error));
        // The export has twice the view's pixels, and the key in a strip below the plan: the
        // path's blue is there (the key's line) and nowhere in the plan's last rows.
        const QImage png(out + "/floor_plan_path.png");
        auto* key = view.findChild<QWidget*>(QStringLiteral("floorPlanKey"));
        QVERIFY(key && key->isVisible());
        QCOMPARE(png.size(),
                 2 * QSize(view.viewport()->width(), view.viewport()->height() + key->height()));
        const auto blue_in_rows = [&png](int from, int to) {
            int n = 0;
            for (int y = from; y < to; ++y)
                for (int x = 0; x < png.width(); ++x)
                    n += png.pixelColor(x, y) == QColor(0x1f, 0x5f, 0xa8) ? 1 : 0;
            return n;
        };
        const int plan_rows = 2 * view.viewport()->height();
        QVERIFY(blue_in_rows(plan_rows, png.height()) > 20);
        QCOMPARE(blue_in_rows(plan_rows - 20, plan_rows), 0);
        QVERIFY(view.exportSvg(dir_.filePath("plan.svg"), &error));
        QFile svg(dir_.filePath("plan.svg"));
        QVERIFY(svg.open(QIODevice::ReadOnly));
        QVERIFY(svg.readAll().contains("<svg"));
        // A new walk clears the drawing.
        p.reset();
        QCOMPARE(view.drawnSteps().size(), std::size_t(0));
    }

    // An export the disk cannot hold fails with the reason and leaves the last one as it was:
    // QImage::save() and QSvgGenerator wrote into the target as they went, and a full disk
    // left a truncated picture in place of the old one.
    void aFullDiskKeepsTheLastExport_data() {
        QTest::addColumn<QString>("format");
        QTest::newRow("png") << QStringLiteral("png");
        QTest::newRow("svg") << QStringLiteral("svg");
    }

    void aFullDiskKeepsTheLastExport() {
        QFETCH(QString, format);
        FloorPlanView view;
        view.resize(600, 400);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        view.fitAll();
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("plan.") + format);
        const auto exportTo = [&](QString* error) {
            return format == QLatin1String("png") ? view.exportPng(path, error)
                                                  : view.exportSvg(path, error);
        };
        const auto read = [&path] {
            QFile f(path);
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        };
        QString error;
        QVERIFY2(exportTo(&error), qPrintable(error));
        const QByteArray old = read();
        QVERIFY2(old.size() > 2048, qPrintable(QString::number(old.size())));
        QVERIFY(!beltnav::test::underFileSizeLimit(1024, [&] { return exportTo(&error); }));
        QVERIFY2(error.startsWith(QStringLiteral("cannot write ") + path + QStringLiteral(": ")),
                 qPrintable(error));
        QCOMPARE(read(), old);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden),
                 QStringList{QStringLiteral("plan.") + format});
    }

  private:
    QTemporaryDir dir_;
};

QTEST_MAIN(TestFloorPlanView)
#include "test_floor_plan_view.moc"
