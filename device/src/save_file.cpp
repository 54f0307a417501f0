// Whole-file output that leaves the old file intact on failure and device nodes as they are.
#include "beltnav/device/save_file.h"

#include <QFile>
#include <QFileInfo>
#include <QSaveFile>
#include <utility>

namespace beltnav::device {

FileSaver::FileSaver(QString path) : path_(std::move(path)) {}

FileSaver::~FileSaver() {
    // Without commit() a QSaveFile drops its temporary: the target stays as it was.
    if (save_ && save_->isOpen())
        save_->cancelWriting();
}

bool FileSaver::fail(const QString& why) {
    if (error_.isEmpty())
        error_ = QStringLiteral("cannot write %1: %2").arg(path_, why);
    if (save_ && save_->isOpen())
        save_->cancelWriting();
    return false;
}

bool FileSaver::open() {
    if (path_.isEmpty())
        return fail(QStringLiteral("no file name given"));
    const QFileInfo info(path_);  // follows symlinks
    if (info.isDir())
        return fail(QStringLiteral("it is a directory"));
    in_place_ = info.exists() && !info.isFile();
    // Unbuffered: each write reaches the file, so a full disk shows as the short write it is.
    // Buffered, a file smaller than Qt's write buffer is written out only by commit(), and
    // Qt 6.4's commit() does not check that flush: it renamed the first 4096 bytes of a
    // 6000-byte file over the old one and returned true (tests/device/test_save_file).
    if (in_place_) {
        file_ = std::make_unique<QFile>(path_);
    } else {
        auto save = std::make_unique<QSaveFile>(path_);
        save_ = save.get();
        file_ = std::move(save);
    }
    if (!file_->open(QIODevice::WriteOnly | QIODevice::Unbuffered))
        return fail(file_->errorString());
    return true;
}

bool FileSaver::write(const char* data, qint64 size) {
    if (!error_.isEmpty())
        return false;
    if (!file_ || !file_->isOpen())
        return fail(QStringLiteral("not open"));
    attempted_ += size;
    const qint64 n = size > 0 ? file_->write(data, size) : 0;
    if (n > 0)
        written_ += n;
    if (n == size)
        return true;
    // A full disk (or a file size limit) first shows as a short write, which sets no error: Qt
    // would report "Unknown error". Say what happened instead.
    if (n < 0 && file_->error() != QFileDevice::NoError)
        return fail(file_->errorString());
    return fail(QStringLiteral("only %1 of %2 bytes could be written (is the disk full?)")
                    .arg(written_)
                    .arg(attempted_));
}

bool FileSaver::commit() {
    if (!error_.isEmpty())
        return false;
    if (!file_ || !file_->isOpen())
        return fail(QStringLiteral("not open"));
    if (in_place_) {
        if (!file_->flush())
            return fail(file_->errorString());
        file_->close();
        return true;
    }
    if (!save_->commit())
        return fail(save_->errorString());
    return true;
}

bool saveFile(const QString& path, const QByteArray& bytes, QString* error) {
    FileSaver saver(path);
    if (saver.open() && saver.write(bytes) && saver.commit())
        return true;
    if (error)
        *error = saver.errorString();
    return false;
}

bool saveFiles(const std::vector<std::pair<QString, QByteArray>>& files, QString* error) {
    std::vector<std::unique_ptr<FileSaver>> savers;
    const auto failed = [&](const FileSaver& saver) {
        if (error)
            *error = saver.errorString();
        return false;  // the savers not committed drop their temporaries
    };
    for (const auto& [path, bytes] : files) {
        savers.push_back(std::make_unique<FileSaver>(path));
        FileSaver& saver = *savers.back();
        if (!(saver.open() && saver.write(bytes)))
            return failed(saver);
    }
    for (const auto& saver : savers)
        if (!saver->commit())
            return failed(*saver);
    return true;
}

}  // namespace beltnav::device
