// CSV import of third-party walks (the real mobgap lower-back recordings, and synthetic files
// in other units and column orders), clear rejection of bad headers, and export -> import.
#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>
#include <QTextStream>
#include <sstream>

#include "beltnav/core/sensor_model.h"
#include "beltnav/device/csv_io.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

class TestCsvIo : public QObject {
    Q_OBJECT
  private slots:
    void readsTheMobgapWalks() {
        const QStringList files = test::mobgapRecordings();
        QVERIFY(!files.isEmpty());
        for (const QString& path : files) {
            // Independent row count: non-empty lines after the header.
            QFile f(path);
            QVERIFY(f.open(QIODevice::ReadOnly | QIODevice::Text));
            QTextStream in(&f);
            in.readLine();
            std::size_t rows = 0;
            while (!in.atEnd())
                if (!in.readLine().trimmed().isEmpty())
                    ++rows;
            std::vector<core::ImuSample> samples;
            std::string error;
            CsvImportReport report;
            QVERIFY2(importImuCsv(path.toStdString(), samples, &error, &report), error.c_str());
            QCOMPARE(samples.size(), rows);
            QCOMPARE(report.rows, rows);
            QVERIFY(!report.has_temperature);
            // Same numbers as the test-support reader (a separate parser).
            test::RealWalk walk;
            QString why;
            QVERIFY2(test::loadRealWalk(path, walk, &why), qPrintable(why));
            QCOMPARE(walk.samples.size(), rows);
            for (std::size_t i = 0; i < rows; i += 97) {
                QCOMPARE(samples[i].t_s, walk.samples[i].t_s);
                QVERIFY(samples[i].accel_mps2 == walk.samples[i].accel_mps2);
                QVERIFY(samples[i].gyro_radps == walk.samples[i].gyro_radps);
            }
            qInfo("%s: %zu rows", qPrintable(QFileInfo(path).fileName()), rows);
        }
    }

    void otherUnitsAndColumnOrder() {
        std::istringstream in(
            "gyr_z_dps,Time_ms,acc_x_g,label,acc_y_g,acc_z_g,gyr_x_degps,gyr_y_dps,temp_degc\n"
            "90,0,1,a,0,-0.5,180,-45,30.5\n"
            "\n"
            "-90,10,0,b,2,0,0,0,31\n");
        std::vector<core::ImuSample> s;
        std::string error;
        CsvImportReport report;
        QVERIFY2(readImuCsv(in, s, &error, &report), error.c_str());
        QCOMPARE(s.size(), std::size_t{2});
        QCOMPARE(report.ignored_columns.size(), std::size_t{1});
        QCOMPARE(QString::fromStdString(report.ignored_columns[0]), QStringLiteral("label"));
        QVERIFY(report.has_temperature);
        const double g = 9.80665, d = std::numbers::pi / 180.0;
        BELTNAV_COMPARE_NEAR(s[1].t_s, 0.010, 1e-15);
        BELTNAV_COMPARE_NEAR(s[0].accel_mps2.x(), g, 1e-12);
        BELTNAV_COMPARE_NEAR(s[0].accel_mps2.z(), -0.5 * g, 1e-12);
        BELTNAV_COMPARE_NEAR(s[1].accel_mps2.y(), 2 * g, 1e-12);
        BELTNAV_COMPARE_NEAR(s[0].gyro_radps.x(), std::numbers::pi, 1e-12);
        BELTNAV_COMPARE_NEAR(s[0].gyro_radps.y(), -45 * d, 1e-12);
        BELTNAV_COMPARE_NEAR(s[0].gyro_radps.z(), std::numbers::pi / 2, 1e-12);
        BELTNAV_COMPARE_NEAR(s[1].gyro_radps.z(), -std::numbers::pi / 2, 1e-12);
        BELTNAV_COMPARE_NEAR(s[0].temperature_degc, 30.5, 0.0);

        // Microseconds, as some loggers stamp their rows.
        std::istringstream us(
            "t_us,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
            "1000000,0,0,9.8,0,0,0\n1010000,0,0,9.8,0,0,0\n");
        QVERIFY2(readImuCsv(us, s, &error), error.c_str());
        QCOMPARE(s.size(), std::size_t{2});
        BELTNAV_COMPARE_NEAR(s[0].t_s, 1.0, 1e-15);
        BELTNAV_COMPARE_NEAR(s[1].t_s - s[0].t_s, 0.010, 1e-12);
    }

    void rejectsBadFilesClearly_data() {
        QTest::addColumn<QString>("csv");
        QTest::addColumn<QString>("message");
        const QString good = QStringLiteral("0,1,2,3,4,5,6\n");
        QTest::newRow("unknown accel unit")
            << QStringLiteral(
                   "t_s,acc_x_ftps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n") +
                   good
            << QStringLiteral("column 'acc_x_ftps2': unknown acceleration unit 'ftps2'");
        QTest::newRow("unknown time unit")
            << QStringLiteral(
                   "t_min,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n") +
                   good
            << QStringLiteral("unknown time unit 'min'");
        QTest::newRow("unknown gyro unit")
            << QStringLiteral(
                   "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rpm,gyr_y_radps,gyr_z_radps\n") +
                   good
            << QStringLiteral("unknown angular rate unit 'rpm'");
        QTest::newRow("missing column")
            << QStringLiteral(
                   "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps\n0,1,2,3,4,5\n")
            << QStringLiteral("missing column(s): gyr_z");
        QTest::newRow("no time") << QStringLiteral(
                                        "acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,"
                                        "gyr_z_radps\n0,1,2,3,4,5\n")
                                 << QStringLiteral("missing column(s): time");
        QTest::newRow("twice") << QStringLiteral(
                                      "t_s,t_ms,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_"
                                      "radps,gyr_z_radps\n")
                               << QStringLiteral("given twice");
        QTest::newRow("bad number")
            << QStringLiteral(
                   "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n") +
                   good + QStringLiteral("0.01,1,2,x3,4,5,6\n")
            << QStringLiteral("line 3: 'x3' is not a number (acc_z)");
        QTest::newRow("short row") << QStringLiteral(
                                          "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_"
                                          "radps,gyr_z_radps\n0,1,2,3,4,5\n")
                                   << QStringLiteral("line 2: 6 fields, the header has 7");
        QTest::newRow("time goes back") << QStringLiteral(
                                               "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,"
                                               "gyr_y_radps,gyr_z_radps\n1,1,2,3,4,5,6\n") +
                                               good
                                        << QStringLiteral("line 3: time goes back");
        const QString header = QStringLiteral(
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n");
        // from_chars reads these as numbers; a NaN time would also switch off the time check.
        QTest::newRow("nan time") << header + good + QStringLiteral("nan,1,2,3,4,5,6\n")
                                  << QStringLiteral("line 3: 'nan' is not a finite number (time");
        QTest::newRow("inf accel") << header + QStringLiteral("0,1,-inf,3,4,5,6\n")
                                   << QStringLiteral("line 2: '-inf' is not a finite number");
        QTest::newRow("beyond double in SI")
            << QStringLiteral(
                   "t_s,acc_x_g,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
                   "0,1e308,2,3,4,5,6\n")
            << QStringLiteral("'1e308' is not a finite number (acc_x)");
        QTest::newRow("plus minus") << header + QStringLiteral("0,+-1,2,3,4,5,6\n")
                                    << QStringLiteral("'+-1' is not a number");
        QTest::newRow("empty") << QString() << QStringLiteral("no header line");
        QTest::newRow("long row") << header + good + QStringLiteral("0.01,1,2,3,4,5,6,7\n")
                                  << QStringLiteral("line 3: more fields than the header's 7");
        QTest::newRow("temperature in fahrenheit")
            << QStringLiteral(
                   "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,"
                   "gyr_z_radps,temp_degf\n0,1,2,3,4,5,6,86\n")
            << QStringLiteral(
                   "column 'temp_degf': unknown temperature unit 'degf' (expected "
                   "degc)");
    }

    // What spreadsheets write: a byte order mark, CRLF line ends and '+' before positives.
    void readsSpreadsheetExports() {
        std::istringstream in(
            "\xEF\xBB\xBFt_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,"
            "gyr_z_radps\r\n"
            "+0.00,+9.81,-0.5,+1e-1,0,0,+0.25\r\n"
            "+0.01,9.80,0.5,0,0,0,-0.25\r\n");
        std::vector<core::ImuSample> s;
        std::string error;
        QVERIFY2(readImuCsv(in, s, &error), error.c_str());
        QCOMPARE(s.size(), std::size_t{2});
        QCOMPARE(s[0].accel_mps2.x(), 9.81);
        QCOMPARE(s[0].accel_mps2.y(), -0.5);
        QCOMPARE(s[0].accel_mps2.z(), 0.1);
        QCOMPARE(s[0].gyro_radps.z(), 0.25);
        QCOMPARE(s[1].t_s, 0.01);
        QCOMPARE(s[1].gyro_radps.z(), -0.25);
    }
    void rejectsBadFilesClearly() {
        QFETCH(QString, csv);
        QFETCH(QString, message);
        std::istringstream in(csv.toStdString());
        std::vector<core::ImuSample> s;
        std::string error;
        QVERIFY(!readImuCsv(in, s, &error));
        QVERIFY2(QString::fromStdString(error).contains(message), error.c_str());
    }

    void exportThenImport() {
        std::vector<core::RawSample> raw(50);
        for (std::size_t i = 0; i < raw.size(); ++i) {
            raw[i].t_s = 1234.5 + 0.005 * static_cast<double>(i);
            for (int a = 0; a < 3; ++a) {
                raw[i].accel_lsb[a] = static_cast<std::int16_t>(static_cast<int>(i) * 9 - 200 + a);
                raw[i].gyro_lsb[a] = static_cast<std::int16_t>(static_cast<int>(i) * -31 + 7 * a);
            }
            raw[i].temperature_lsb = static_cast<std::int16_t>(-13200 + static_cast<int>(i) * 28);
        }
        CsvExportSettings settings;
        settings.raw_columns = true;
        std::stringstream csv;
        writeSamplesCsv(csv, raw, settings);
        QVERIFY(csv.str().starts_with(
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps,temp_degc,"
            "acc_x_lsb,"));
        std::vector<core::ImuSample> back;
        std::string error;
        CsvImportReport report;
        QVERIFY2(readImuCsv(csv, back, &error, &report), error.c_str());
        QCOMPARE(back.size(), raw.size());
        QCOMPARE(report.ignored_columns.size(), std::size_t{7});  // the *_lsb columns
        // Oracle: the datasheet scales written out here, not SensorScales.
        const double acc = 0.004 * 9.80665, gyr = std::numbers::pi / 180.0 / 14.375;
        for (std::size_t i = 0; i < raw.size(); ++i) {
            BELTNAV_COMPARE_NEAR(back[i].t_s, raw[i].t_s, 1e-9);
            for (int a = 0; a < 3; ++a) {
                BELTNAV_COMPARE_NEAR(back[i].accel_mps2[a], raw[i].accel_lsb[a] * acc, 1e-8);
                BELTNAV_COMPARE_NEAR(back[i].gyro_radps[a], raw[i].gyro_lsb[a] * gyr, 1e-8);
            }
            BELTNAV_COMPARE_NEAR(back[i].temperature_degc,
                                 35.0 + (raw[i].temperature_lsb + 13200) / 280.0, 1e-6);
        }

        // To a file, saved whole: a disk that fills while the next export is written leaves
        // this one as it was (a plain stream wrote into it and left it truncated).
        QTemporaryDir dir;
        const std::string path = dir.filePath(QStringLiteral("samples.csv")).toStdString();
        QVERIFY2(exportSamplesCsv(path, raw, settings, &error), error.c_str());
        const auto read = [&path] {
            QFile f(QString::fromStdString(path));
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        };
        const QByteArray first = read();
        QCOMPARE(first, QByteArray::fromStdString(csv.str()));
        std::vector<core::RawSample> longer(raw);
        longer.insert(longer.end(), raw.begin(), raw.end());
        QVERIFY(!test::underFileSizeLimit(
            2048, [&] { return exportSamplesCsv(path, longer, settings, &error); }));
        QVERIFY2(error.starts_with("cannot write " + path + ": "), error.c_str());
        QCOMPARE(read(), first);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden),
                 QStringList{QStringLiteral("samples.csv")});
    }
};

QTEST_GUILESS_MAIN(TestCsvIo)
#include "test_csv_io.moc"
