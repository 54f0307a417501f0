// Writing a whole output file so that a failure loses nothing: the one way beltnav saves its
// calibration, profile, scenario, truth, path, result, picture and CSV files.
#pragma once

#include <QByteArray>
#include <QString>
#include <memory>
#include <utility>
#include <vector>

class QFileDevice;
class QSaveFile;

namespace beltnav::device {

/// Writes `bytes` to `path`. A new or regular file (also through a symlink) is written
/// beside it and renamed over it (QSaveFile), so a full disk or a crash leaves the old file
/// as it was. Anything else that exists, such as /dev/null or a FIFO, is written in place:
/// renaming over it would replace a device node with a plain file. False with `error` set to
/// "cannot write PATH: why" when a byte cannot be written.
bool saveFile(const QString& path, const QByteArray& bytes, QString* error = nullptr);

/// Files that belong together (a report and its figures), each saved as saveFile() saves
/// one, and replaced together: every file is written out beside its target first, and the
/// targets are replaced only once all of them were. A full disk leaves the old set as it was
/// and no new file of it (a report whose figures were another walk's, or a figure without
/// its report). What can still fail after that is the renames (and a special file, written
/// in place). False with `error` as saveFile()'s, naming the file that failed.
bool saveFiles(const std::vector<std::pair<QString, QByteArray>>& files, QString* error = nullptr);

/// saveFile() for an output made piece by piece, too large to hold at once (a CSV of a long
/// walk): open(), write() as often as needed, commit(). The same guarantees: a regular target
/// is replaced only by commit(), and left as it was when the saver goes without one (or a
/// write failed); a special file is written in place. Each call returns false once anything
/// failed, and errorString() says what, as saveFile()'s error does.
class FileSaver {
  public:
    explicit FileSaver(QString path);
    ~FileSaver();
    FileSaver(const FileSaver&) = delete;
    FileSaver& operator=(const FileSaver&) = delete;

    bool open();
    bool write(const char* data, qint64 size);
    bool write(const QByteArray& bytes) { return write(bytes.constData(), bytes.size()); }
    bool commit();
    const QString& errorString() const { return error_; }

  private:
    bool fail(const QString& why);

    QString path_;
    std::unique_ptr<QFileDevice> file_;
    QSaveFile* save_ = nullptr;  ///< file_, when it replaces its target (not in place)
    bool in_place_ = false;      ///< a special file: written into, not replaced
    qint64 attempted_ = 0;       ///< bytes handed to write()
    qint64 written_ = 0;         ///< of them, bytes the file took
    QString error_;
};

}  // namespace beltnav::device
