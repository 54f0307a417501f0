// Whole-file output that leaves the old file intact on failure and device nodes as they are.
#include "beltnav/device/save_file.h"

#include <QFile>
#include <QFileInfo>
#include <QSaveFile>
#include <algorithm>

namespace beltnav::device {

namespace {

bool failed(const QString& path, const QString& why, QString* error) {
    if (error)
        *error = QStringLiteral("cannot write %1: %2").arg(path, why);
    return false;
}

// A full disk (or a file size limit) first shows as a short write, which sets no error: Qt
// would report "Unknown error". Say what happened instead.
QString writeFailure(const QFileDevice& file, qint64 written, qint64 size) {
    if (written < 0 && file.error() != QFileDevice::NoError)
        return file.errorString();
    return QStringLiteral("only %1 of %2 bytes could be written (is the disk full?)")
        .arg(std::max<qint64>(written, 0))
        .arg(size);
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
        if (!device.open(QIODevice::WriteOnly | QIODevice::Unbuffered))
            return failed(path, device.errorString(), error);
        if (const qint64 written = device.write(bytes); written != bytes.size())
            return failed(path, writeFailure(device, written, bytes.size()), error);
        if (!device.flush())
            return failed(path, device.errorString(), error);
        return true;
    }
    // Unbuffered: each write reaches the file, so a full disk shows as the short write it is.
    // Buffered, a file smaller than Qt's write buffer is written out only by commit(), and
    // Qt 6.4's commit() does not check that flush: it renamed the first 4096 bytes of a
    // 6000-byte file over the old one and returned true (tests/device/test_save_file).
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly | QIODevice::Unbuffered))
        return failed(path, file.errorString(), error);
    if (const qint64 written = file.write(bytes); written != bytes.size()) {
        const QString why = writeFailure(file, written, bytes.size());
        file.cancelWriting();
        return failed(path, why, error);
    }
    if (!file.commit())
        return failed(path, file.errorString(), error);
    return true;
}

}  // namespace beltnav::device
