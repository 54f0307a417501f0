// saveFile(): whole-file output that keeps the old file on failure and never replaces a
// special file (a FIFO here; /dev/null is one too) with a plain one.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QTest>

#include "beltnav/device/save_file.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

class TestSaveFile : public QObject {
    Q_OBJECT

  private slots:
    void writesAndReplacesWholeFiles() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("out.json"));
        QString error;
        QVERIFY2(saveFile(path, "first\n", &error), qPrintable(error));
        QVERIFY2(saveFile(path, "second, longer\n", &error), qPrintable(error));
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), QByteArray("second, longer\n"));
        // No temporary is left beside it.
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden | QDir::System),
                 QStringList{QStringLiteral("out.json")});
    }

    void refusesWhatCannotBeWritten() {
        QTemporaryDir dir;
        QString error;
        QVERIFY(!saveFile(dir.filePath(QStringLiteral("missing/out.json")), "x", &error));
        QVERIFY2(error.startsWith(QStringLiteral("cannot write ")), qPrintable(error));
        QVERIFY(!saveFile(dir.path(), "x", &error));
        QVERIFY2(error.contains(QStringLiteral("is a directory")), qPrintable(error));
        QVERIFY(!saveFile(QString(), "x", &error));
        QVERIFY2(error.contains(QStringLiteral("no file name")), qPrintable(error));
    }

    // The disk fills while the new file is written (a size limit stands in for the full
    // disk: the write fails with EFBIG as it would with ENOSPC). The error names the file and
    // the reason, the old file is as it was, and no temporary is left beside it. A file
    // smaller than Qt's write buffer is the case that lost data: buffered, it was written out
    // only at QSaveFile::commit(), which did not check that flush and renamed a truncated
    // file (its first 4096 bytes) over the old one.
    void aFullDiskKeepsTheOldFile_data() {
        QTest::addColumn<int>("size");
        QTest::newRow("beyond the write buffer") << 256 * 1024;
        QTest::newRow("within the write buffer") << 6000;
    }

    void aFullDiskKeepsTheOldFile() {
        QFETCH(int, size);
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("calibration.json"));
        const QByteArray old_bytes("{\"format\": \"old\"}\n");
        QString error;
        QVERIFY2(saveFile(path, old_bytes, &error), qPrintable(error));
        const QByteArray bytes(size, 'x');
        QVERIFY(!test::underFileSizeLimit(4096, [&] { return saveFile(path, bytes, &error); }));
        QVERIFY2(error.startsWith(QStringLiteral("cannot write ") + path + QStringLiteral(": ")),
                 qPrintable(error));
        // The reason, not Qt's "Unknown error" for a short write.
        QVERIFY2(error.endsWith(
                     QStringLiteral(": only 4096 of %1 bytes could be written (is the disk full?)")
                         .arg(size)),
                 qPrintable(error));
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), old_bytes);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden | QDir::System),
                 QStringList{QStringLiteral("calibration.json")});
    }

    // A set of files that belong together (a report and its figures) is replaced whole or not
    // at all. The disk filling at the set's last file used to leave the first ones replaced:
    // the old report showed the new walk's plan, and an empty folder got a stray figure.
    void aSetIsReplacedTogether() {
        QTemporaryDir dir;
        const QStringList names{QStringLiteral("walk-plan.png"), QStringLiteral("walk-steps.png"),
                                QStringLiteral("walk.html")};
        const auto set = [&](const QByteArray& tag, int last_size) {
            std::vector<std::pair<QString, QByteArray>> files;
            for (const QString& name : names)
                files.emplace_back(dir.filePath(name), tag + name.toUtf8());
            files.back().second.append(QByteArray(last_size, 'x'));
            return files;
        };
        const auto read = [&](const QString& name) {
            QFile f(dir.filePath(name));
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray("(none)");
        };
        const auto listing = [&] {
            return QDir(dir.path()).entryList(QDir::Files | QDir::Hidden | QDir::System);
        };
        QString error;
        // Into an empty folder, failing at the last file: no file of the set appears.
        QVERIFY(
            !test::underFileSizeLimit(4096, [&] { return saveFiles(set("new ", 8000), &error); }));
        QVERIFY2(error.startsWith(QStringLiteral("cannot write ") + dir.filePath(names.last())),
                 qPrintable(error));
        QCOMPARE(listing(), QStringList{});
        // A whole set is written, then a newer one fails at its last file: the old set stays.
        QVERIFY2(saveFiles(set("old ", 0), &error), qPrintable(error));
        for (const QString& name : names)
            QCOMPARE(read(name), QByteArray("old ") + name.toUtf8());
        QVERIFY(
            !test::underFileSizeLimit(4096, [&] { return saveFiles(set("new ", 8000), &error); }));
        for (const QString& name : names)
            QCOMPARE(read(name), QByteArray("old ") + name.toUtf8());
        QStringList sorted = names;
        sorted.sort();
        QCOMPARE(listing(), sorted);
        // And a set that fits replaces every file.
        QVERIFY2(saveFiles(set("new ", 100), &error), qPrintable(error));
        QCOMPARE(read(names[0]), QByteArray("new ") + names[0].toUtf8());
        QCOMPARE(read(names[2]), QByteArray("new ") + names[2].toUtf8() + QByteArray(100, 'x'));
        QCOMPARE(listing(), sorted);
    }

    // Made in pieces: nothing reaches the target before commit(), a saver dropped without one
    // leaves the old file, and a disk that fills in a later piece says how far it got.
    void aFileSaverReplacesOnlyOnCommit() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("walk.csv"));
        const QByteArray old_bytes("t_s\n0\n");
        QString error;
        QVERIFY2(saveFile(path, old_bytes, &error), qPrintable(error));
        const auto read = [&path] {
            QFile f(path);
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        };
        const QByteArray piece(3000, 'y');
        {
            FileSaver saver(path);
            QVERIFY(saver.open());
            QVERIFY(saver.write(piece) && saver.write(piece));
            QCOMPARE(read(), old_bytes);  // not yet
        }                                 // no commit
        QCOMPARE(read(), old_bytes);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden),
                 QStringList{QStringLiteral("walk.csv")});
        {
            FileSaver saver(path);
            QVERIFY(saver.open() && saver.write(piece) && saver.write(piece) && saver.commit());
        }
        QCOMPARE(read(), piece + piece);
        // The second of three pieces crosses a 4096-byte limit.
        const bool saved = test::underFileSizeLimit(4096, [&] {
            FileSaver saver(path);
            const bool ok = saver.open() && saver.write(piece) && saver.write(piece) &&
                            saver.write(piece) && saver.commit();
            error = saver.errorString();
            return ok;
        });
        QVERIFY(!saved);
        QCOMPARE(error, QStringLiteral("cannot write %1: only 4096 of 6000 bytes could be written "
                                       "(is the disk full?)")
                            .arg(path));
        QCOMPARE(read(), piece + piece);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden),
                 QStringList{QStringLiteral("walk.csv")});
    }

    // A FIFO given as the output (as /dev/null or /dev/stdout would be) is written into, and
    // is still a FIFO afterwards: renaming a temporary over it would have made it a file.
    void writesIntoASpecialFileInPlace() {
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("pipe"));
        const QByteArray native = QFile::encodeName(path);
        QCOMPARE(::mkfifo(native.constData(), 0600), 0);
        const int reader = ::open(native.constData(), O_RDONLY | O_NONBLOCK);
        QVERIFY(reader >= 0);
        QString error;
        const QByteArray bytes("{\"steps\": 21}\n");
        QVERIFY2(saveFile(path, bytes, &error), qPrintable(error));
        struct stat st {};
        QCOMPARE(::stat(native.constData(), &st), 0);
        QVERIFY(S_ISFIFO(st.st_mode));
        char got[64] = {};
        QCOMPARE(::read(reader, got, sizeof got), static_cast<ssize_t>(bytes.size()));
        QCOMPARE(QByteArray(got), bytes);
        ::close(reader);
    }
};

QTEST_APPLESS_MAIN(TestSaveFile)
#include "test_save_file.moc"
