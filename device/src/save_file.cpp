// Whole-file output that leaves the old file intact on failure and device nodes as they are.
#include "beltnav/device/save_file.h"

#include <QFile>
#include <QFileInfo>
#include <QSaveFile>

namespace beltnav::device {

namespace {

bool failed(const QString& path, const QString& why, QString* error) {
    if (error)
        *error = QStringLiteral("cannot write %1: %2").arg(path, why);
    return false;
}

}  // namespace

bool saveFile(const QString& path, const QByteArray& bytes, QString* error) {
    if (path.isEmpty())
        return failed(path, QStringLiteral("no file name given"), error);
    const QFileInfo info(path);  // follows symlinks
    if (info.isDir())
        return failed(path, QStringLiteral("it is a directory"), error);
    if (info.exists() && !info.isFile()) {
        QFile device(path);
        if (!device.open(QIODevice::WriteOnly))
            return failed(path, device.errorString(), error);
        if (device.write(bytes) != bytes.size() || !device.flush())
            return failed(path, device.errorString(), error);
        return true;
    }
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly))
        return failed(path, file.errorString(), error);
    if (file.write(bytes) != bytes.size()) {
        const QString why = file.errorString();
        file.cancelWriting();
        return failed(path, why, error);
    }
    if (!file.commit())
        return failed(path, file.errorString(), error);
    return true;
}

}  // namespace beltnav::device
