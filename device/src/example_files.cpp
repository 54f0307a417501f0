// Example and user-guide lookup.
#include "beltnav/device/example_files.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QSet>
#include <algorithm>

namespace beltnav::device {

namespace {

QString applicationDir(const QString& given) {
    return given.isEmpty() ? QCoreApplication::applicationDirPath() : given;
}

// Build-tree locations, compiled in by resources/CMakeLists.examples.cmake; harmless when the
// program runs from an installed package on another machine (the folders do not exist there).
QStringList buildTreeExampleDirs() {
    QStringList dirs;
#ifdef BELTNAV_BUILD_EXAMPLES_DIR
    dirs << QStringLiteral(BELTNAV_BUILD_EXAMPLES_DIR);
#endif
#ifdef BELTNAV_SOURCE_EXAMPLES_DIR
    dirs << QStringLiteral(BELTNAV_SOURCE_EXAMPLES_DIR);
#endif
    return dirs;
}

QString titleFor(const QString& file_name, ExampleFile::Kind kind) {
    QString base = QFileInfo(file_name).completeBaseName();
    // A plan's menu entry says it is a plan: "floor-plan-courtyard.svg" is "Courtyard".
    if (kind == ExampleFile::Kind::FloorPlan &&
        base.startsWith(QLatin1String("floor-plan-"), Qt::CaseInsensitive) && base.size() > 11)
        base.remove(0, 11);
    base.replace(QLatin1Char('-'), QLatin1Char(' '));
    if (!base.isEmpty())
        base[0] = base[0].toUpper();
    return base;
}

}  // namespace

QStringList exampleDirectories(const QString& application_dir) {
    QStringList candidates;
    candidates << QDir(applicationDir(application_dir))
                      .absoluteFilePath(QStringLiteral("../share/beltnav/examples"));
    candidates << buildTreeExampleDirs();
    QStringList dirs;
    for (const QString& c : candidates) {
        const QFileInfo info(c);
        if (info.isDir()) {
            const QString clean = QDir::cleanPath(info.absoluteFilePath());
            if (!dirs.contains(clean))
                dirs << clean;
        }
    }
    return dirs;
}

std::vector<ExampleFile> listExamples(const QStringList& dirs) {
    const QStringList recordings{QStringLiteral("*.bnrec")};
    const QStringList plans{QStringLiteral("*.svg"), QStringLiteral("*.png"),
                            QStringLiteral("*.jpg"), QStringLiteral("*.jpeg")};
    std::vector<ExampleFile> found;
    QSet<QString> seen;
    for (const QString& d : dirs) {
        const QDir dir(d);
        auto add = [&](const QStringList& patterns, ExampleFile::Kind kind) {
            for (const QFileInfo& f : dir.entryInfoList(patterns, QDir::Files, QDir::Name)) {
                if (seen.contains(f.fileName()))
                    continue;
                seen.insert(f.fileName());
                ExampleFile e;
                e.kind = kind;
                e.path = f.absoluteFilePath();
                e.title = titleFor(f.fileName(), kind);
                // Its own folder first, then the others: an example made at build time
                // (an imported real walk) keeps the committed truth of its source.
                if (kind == ExampleFile::Kind::Recording) {
                    const QString truth = f.completeBaseName() + QStringLiteral(".truth.json");
                    QStringList order{d};
                    for (const QString& other : dirs)
                        if (other != d)
                            order << other;
                    e.truth_path = findExample(order, truth);
                }
                found.push_back(e);
            }
        };
        add(recordings, ExampleFile::Kind::Recording);
        add(plans, ExampleFile::Kind::FloorPlan);
    }
    std::stable_sort(found.begin(), found.end(), [](const ExampleFile& a, const ExampleFile& b) {
        if (a.kind != b.kind)
            return a.kind == ExampleFile::Kind::Recording;
        return QFileInfo(a.path).fileName() < QFileInfo(b.path).fileName();
    });
    return found;
}

QString findExample(const QStringList& dirs, const QString& file_name) {
    for (const QString& d : dirs) {
        const QString p = QDir(d).absoluteFilePath(file_name);
        if (QFileInfo::exists(p))
            return p;
    }
    return {};
}

QString userGuidePath(const QString& application_dir) {
    QStringList candidates;
    candidates << QDir(applicationDir(application_dir))
                      .absoluteFilePath(QStringLiteral("../share/doc/beltnav/user-guide.md"));
#ifdef BELTNAV_SOURCE_USER_GUIDE
    candidates << QStringLiteral(BELTNAV_SOURCE_USER_GUIDE);
#endif
    for (const QString& c : candidates)
        if (QFileInfo::exists(c))
            return QDir::cleanPath(QFileInfo(c).absoluteFilePath());
    return {};
}

}  // namespace beltnav::device
