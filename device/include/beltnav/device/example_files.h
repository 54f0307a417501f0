// Where the bundled examples (simulated recordings, the real walk, the floor plan) and the user
// guide are found: installed beside the program, or in the build and source trees.
#pragma once

#include <QString>
#include <QStringList>
#include <vector>

namespace beltnav::device {

/// One bundled example file.
struct ExampleFile {
    enum class Kind { Recording, FloorPlan };
    Kind kind = Kind::Recording;
    QString path;  ///< absolute path
    /// For menus: "Walk rectangle" from "walk-rectangle.bnrec"; a plan's without its
    /// "floor-plan-" prefix ("Courtyard" from "floor-plan-courtyard.svg").
    QString title;
    QString truth_path;  ///< NAME.truth.json beside a recording; empty when there is none
};

/// The folders that hold examples, searched in this order and kept only when they exist:
/// `<application_dir>/../share/beltnav/examples` (installed), then the build tree's generated
/// examples and the source tree's resources/examples (compiled in; absent when installed
/// elsewhere). An empty `application_dir` means QCoreApplication::applicationDirPath().
QStringList exampleDirectories(const QString& application_dir = {});

/// The recordings (`.bnrec`, which the workstation replays) and floor plans (`.svg`, `.png`,
/// `.jpg`) in `dirs`, recordings first, each group sorted by file name. A file name found in an
/// earlier folder hides the same name in later ones. Truth and plan sidecars, scenarios and notes
/// are not listed, nor CSV walks (beltnav-cli track reads those; the replay does not).
std::vector<ExampleFile> listExamples(const QStringList& dirs);

/// The first `file_name` in `dirs`; empty when none has it.
QString findExample(const QStringList& dirs, const QString& file_name);

/// The user guide (Markdown): `<application_dir>/../share/doc/beltnav/user-guide.md` when
/// installed, else the source tree's docs/user-guide.md; empty when neither exists.
QString userGuidePath(const QString& application_dir = {});

}  // namespace beltnav::device
