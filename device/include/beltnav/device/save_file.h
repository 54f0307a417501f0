// Writing a whole output file so that a failure loses nothing: the one way beltnav saves its
// calibration, profile, scenario, truth, path and result files.
#pragma once

#include <QByteArray>
#include <QString>

namespace beltnav::device {

/// Writes `bytes` to `path`. A new or regular file (also through a symlink) is written
/// beside it and renamed over it (QSaveFile), so a full disk or a crash leaves the old file
/// as it was. Anything else that exists, such as /dev/null or a FIFO, is written in place:
/// renaming over it would replace a device node with a plain file. False with `error` set to
/// "cannot write PATH: why" when a byte cannot be written.
bool saveFile(const QString& path, const QByteArray& bytes, QString* error = nullptr);

}  // namespace beltnav::device
