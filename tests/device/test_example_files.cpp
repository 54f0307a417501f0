// Example lookup: the installed folder beside the program comes first, missing folders are
// dropped, an earlier folder hides a file of the same name, only recordings and plans are
// listed (sidecars, notes and CSV walks are not); the build tree's generated examples are there,
// walk the paper's paths on one unit whose true calibration is bundled beside them; the user guide
// is found installed or in the source tree.
#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/example_files.h"
#include "beltnav/device/truth.h"
#include "test_support.h"

using namespace beltnav;
using device::ExampleFile;

namespace {
void touch(const QString& path) {
    QDir().mkpath(QFileInfo(path).absolutePath());
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("x");
}
QStringList names(const std::vector<ExampleFile>& list) {
    QStringList n;
    for (const auto& e : list)
        n << QFileInfo(e.path).fileName();
    return n;
}
}  // namespace

class TestExampleFiles : public QObject {
    Q_OBJECT
  private slots:
    void installedFolderComesFirst() {
        QTemporaryDir root;
        const QString ex = root.filePath("share/beltnav/examples");
        QDir().mkpath(root.filePath("bin"));
        touch(ex + "/walk-a.bnrec");
        const QStringList dirs = device::exampleDirectories(root.filePath("bin"));
        QVERIFY(!dirs.isEmpty());
        QCOMPARE(dirs.front(), QDir::cleanPath(ex));
        // Without an installed folder it is not listed at all.
        QTemporaryDir bare;
        QVERIFY(!device::exampleDirectories(bare.path())
                     .contains(QDir::cleanPath(bare.filePath("../share/beltnav/examples"))));
        for (const QString& d : device::exampleDirectories(bare.path()))
            QVERIFY2(QFileInfo(d).isDir(), qPrintable(d));
    }

    void listsRecordingsThenPlans() {
        QTemporaryDir a, b;
        touch(a.filePath("walk-b.bnrec"));
        touch(a.filePath("walk-b.truth.json"));
        touch(a.filePath("walk-b.plan.json"));
        touch(a.filePath("real-walk.csv"));
        touch(a.filePath("floor-plan.svg"));
        touch(a.filePath("README.md"));
        touch(a.filePath("example-calibration.json"));
        touch(b.filePath("walk-b.bnrec"));  // hidden by a's
        touch(b.filePath("walk-a.bnrec"));
        touch(b.filePath("hall.png"));
        touch(b.filePath("floor-plan-north-wing.png"));
        const auto list = device::listExamples({a.path(), b.path()});
        QCOMPARE(names(list),
                 (QStringList{"walk-a.bnrec", "walk-b.bnrec", "floor-plan-north-wing.png",
                              "floor-plan.svg", "hall.png"}));
        QCOMPARE(list[1].path, a.filePath("walk-b.bnrec"));
        QCOMPARE(list[1].truth_path, a.filePath("walk-b.truth.json"));
        QCOMPARE(list[1].title, QStringLiteral("Walk b"));
        // A plan's title says which plan, not that it is one (the menu adds "(floor plan)").
        QCOMPARE(list[2].title, QStringLiteral("North wing"));
        QCOMPARE(list[3].title, QStringLiteral("Floor plan"));
        QVERIFY(list[0].truth_path.isEmpty());  // b has no truth for walk-a
        // A truth in another folder is found (a recording made at build time keeps the committed
        // truth of its source); the recording's own folder comes first.
        touch(a.filePath("walk-a.truth.json"));
        touch(b.filePath("walk-b.truth.json"));
        const auto again = device::listExamples({b.path(), a.path()});
        QCOMPARE(again[0].truth_path, a.filePath("walk-a.truth.json"));
        QCOMPARE(again[1].truth_path, b.filePath("walk-b.truth.json"));
        QCOMPARE(list[0].kind, ExampleFile::Kind::Recording);
        QCOMPARE(list[2].kind, ExampleFile::Kind::FloorPlan);
        QCOMPARE(device::findExample({a.path(), b.path()}, "walk-a.bnrec"),
                 b.filePath("walk-a.bnrec"));
        QVERIFY(device::findExample({a.path(), b.path()}, "nothing.bnrec").isEmpty());
    }

    // The examples resources/CMakeLists.examples.cmake generates, found from the test's own
    // folder (the build tree).
    void buildTreeHoldsTheGeneratedExamples() {
        const QStringList dirs = device::exampleDirectories();
        const auto list = device::listExamples(dirs);
        const QStringList n = names(list);
        for (const char* want : {"walk-rectangle.bnrec", "walk-line.bnrec",
                                 "calibration-six-poses.bnrec", "calibration-rate-table-z.bnrec",
                                 "real-walk-ha001-test5.bnrec", "floor-plan-courtyard.svg"})
            QVERIFY2(n.contains(QString::fromLatin1(want)), qPrintable(n.join(", ")));
        // The imported real walk lies in the build tree; its truth is the committed one beside
        // the CSV in the source tree, found in the other example folder.
        for (const auto& e : list)
            if (QFileInfo(e.path).fileName() == QLatin1String("real-walk-ha001-test5.bnrec"))
                QVERIFY2(QFileInfo(e.truth_path).fileName() ==
                                 QLatin1String("real-walk-ha001-test5.truth.json") &&
                             QFileInfo::exists(e.truth_path),
                         qPrintable(e.truth_path));

        device::Truth rect, line;
        const QString rect_path = device::findExample(dirs, "walk-rectangle.truth.json");
        QVERIFY(device::loadTruth(rect_path, rect));
        QVERIFY(device::loadTruth(device::findExample(dirs, "walk-line.truth.json"), line));
        // The paper's paths: a 25.2 m × 7 m rectangle (corners rounded, so a little shorter than
        // its 64.4 m perimeter) and a 14.7 m line.
        qInfo("rectangle %.2f m, %d steps; line %.2f m, %d steps", rect.distance_m,
              int(rect.steps.size()), line.distance_m, int(line.steps.size()));
        QVERIFY(rect.distance_m > 60.0 && rect.distance_m < 64.4);
        BELTNAV_COMPARE_NEAR(line.distance_m, 14.7, 1e-6);
        const auto& end = rect.trajectory.back().position_m;
        QVERIFY(std::hypot(end.x(), end.y()) < 0.05);  // back where it started

        // The bundled calibration is the walks' unit's true one.
        QString error;
        const auto cal = device::readCalibrationFile(
            device::findExample(dirs, "example-calibration.json"), &error);
        QVERIFY2(cal, qPrintable(error));
        QVERIFY(cal->calibration == device::toCoreCalibration(rect.calibration));
        QVERIFY(cal->calibration == device::toCoreCalibration(line.calibration));
    }

    void userGuideInstalledOrInTheSourceTree() {
        QTemporaryDir root;
        QDir().mkpath(root.filePath("bin"));
        touch(root.filePath("share/doc/beltnav/user-guide.md"));
        QCOMPARE(device::userGuidePath(root.filePath("bin")),
                 QDir::cleanPath(root.filePath("share/doc/beltnav/user-guide.md")));
        QTemporaryDir bare;
        const QString source = device::userGuidePath(bare.path());
        QVERIFY2(source.endsWith("docs/user-guide.md"), qPrintable(source));
        QVERIFY(QFileInfo::exists(source));
    }
};

QTEST_GUILESS_MAIN(TestExampleFiles)
#include "test_example_files.moc"
