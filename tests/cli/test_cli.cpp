// beltnav-cli end to end: simulated walks through simulate → fit-k → track → evaluate checked
// against the simulator's truth, a real CSV walk, a simulated calibration session, and the
// refusals of bad input.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <csignal>
#include <map>
#include <numbers>
#include <set>

#include "beltnav/core/metrics.h"
#include "beltnav/core/pipeline.h"
#include "beltnav/device/calibration_capture.h"
#include "beltnav/device/calibration_file.h"
#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/recording.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"
#include "beltnav/device/virtual_module.h"
#include "test_support.h"

using namespace beltnav;

namespace {

struct Run {
    int code = -1;
    QByteArray out;
    QByteArray err;
};

Run cli(const QStringList& args) {
    QProcess p;
    p.start(QStringLiteral(BELTNAV_CLI), args);
    Run r;
    if (!p.waitForFinished(60000)) {
        p.kill();
        return r;
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = p.readAllStandardOutput();
    r.err = p.readAllStandardError();
    return r;
}

/// `beltnav-cli track INPUT --json -`: the result on stdout.
Run trackJson(const QString& input) {
    return cli({QStringLiteral("track"), input, QStringLiteral("--json"), QStringLiteral("-")});
}

QJsonObject json(const QByteArray& bytes) {
    return QJsonDocument::fromJson(bytes).object();
}

QJsonObject jsonFile(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return json(f.readAll());
}

void saveJsonForTest(const QJsonObject& o, const QString& path) {
    QFile f(path);
    if (f.open(QIODevice::WriteOnly))
        f.write(QJsonDocument(o).toJson());
}

// Options (--name) per command in a synopsis: `entries` are (command, text) pairs, the text of
// one command's synopsis lines.
using OptionSets = std::map<QString, std::set<QString>>;

void addOptions(OptionSets& sets, const QString& command, const QString& text) {
    static const QRegularExpression option(QStringLiteral("--([a-z][a-z-]*)"));
    std::set<QString>& set = sets[command];
    for (auto it = option.globalMatch(text); it.hasNext();)
        set.insert(it.next().captured(1));
}

// Synopsis lines: a command's entry matches `entry` (command, then the rest of the line) and
// goes on over the lines that start with `continued`; any other line ends it.
OptionSets synopses(const QStringList& lines, const QRegularExpression& entry,
                    const QString& continued) {
    OptionSets sets;
    QString command;
    for (const QString& line : lines) {
        if (const auto m = entry.match(line); m.hasMatch()) {
            command = m.captured(1);
            addOptions(sets, command, m.captured(2));
        } else if (!command.isEmpty() && line.startsWith(continued)) {
            addOptions(sets, command, line);
        } else {
            command.clear();
        }
    }
    return sets;
}

// `beltnav-cli --help`: a command's entry is "  COMMAND ..." and its synopsis goes on over
// lines indented by eight; the description (indented by six) is not synopsis.
OptionSets helpSynopses(const QString& help) {
    return synopses(help.split(QLatin1Char('\n')),
                    QRegularExpression(QStringLiteral("^  ([a-z][a-z-]*) (.*)$")),
                    QStringLiteral("        ["));
}

// docs/cli.md: the first code block, "beltnav-cli COMMAND ..." and its indented lines.
OptionSets docSynopses(const QString& markdown) {
    const qsizetype begin = markdown.indexOf(QStringLiteral("```\n"));
    const qsizetype end = markdown.indexOf(QStringLiteral("```"), begin + 4);
    return synopses(markdown.mid(begin + 4, end - begin - 4).split(QLatin1Char('\n')),
                    QRegularExpression(QStringLiteral("^beltnav-cli ([a-z][a-z-]*) (.*)$")),
                    QStringLiteral(" "));
}

// The man page's SYNOPSIS: one ".B beltnav-cli COMMAND" entry per .br, roff escapes removed.
OptionSets manSynopses(const QString& roff) {
    OptionSets sets;
    const qsizetype begin = roff.indexOf(QStringLiteral(".SH SYNOPSIS"));
    const qsizetype end = roff.indexOf(QStringLiteral("\n.SH "), begin + 1);
    QString text = roff.mid(begin, end - begin);
    text.replace(QStringLiteral("\\-"), QStringLiteral("-"));
    text.remove(QRegularExpression(QStringLiteral("\\\\f[BIRP]")));
    static const QRegularExpression entry(QStringLiteral("^\\.B beltnav-cli ([a-z][a-z-]*)"));
    for (const QString& chunk : text.split(QStringLiteral("\n.br\n"))) {
        if (const auto m = entry.match(chunk); m.hasMatch())
            addOptions(sets, m.captured(1), chunk.mid(m.capturedEnd()));
    }
    return sets;
}

QString readText(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

}  // namespace

class TestCli : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase();
    void helpAndVersion();
    void synopsesAgree();
    void lineWalkMatchesTruth();
    void misleadingProfilesAreRefused();
    void aKFittedAtOneRateHoldsAtAnother();
    void realCsvWalk();
    void importedRealWalkTracksLikeItsCsv();
    void importStopsOnCtrlC();
    void simulateStopsOnCtrlC();
    void anImportedWalkStartsAtZero();
    void importSaysWhereItClipped();
    void aFullDiskIsNamedAsTheOutput();
    void evaluateRulesAndTurns();
    void fitExponentFromTwoPaces();
    void fitKThroughThreePaces();
    void fitKSaysWhatTrackGives();
    void calibrationSession();
    void calibrationSessionWithRateTable();
    void badInputsFailClearly_data();
    void badInputsFailClearly();
    void outputsGoWhereTheyAreSent();
    void aDoubleDashEndsTheOptions();
    void aDamagedInputIsNamedOnce();
    void aFullDiskFailsEveryOutput_data();
    void aFullDiskFailsEveryOutput();
    void moduleResetIsSpliced();
    void aRateChangeInARecordingIsFollowed();
    void aDamagedTimeIsSkipped();
    void repeatedCsvTimesAreSkipped();
    void garbledCsvReadingIsSkipped();
    void timeGapsAreReported();

  private:
    QTemporaryDir dir_;
    QString path(const char* name) const { return dir_.filePath(QLatin1String(name)); }
    /// `lines` joined into the file `name` of the test's folder; its path, empty if unwritable.
    QString writeLines(const char* name, const QList<QByteArray>& lines) const {
        QFile f(path(name));
        if (!f.open(QIODevice::WriteOnly) || f.write(lines.join('\n')) < 0)
            return {};
        return f.fileName();
    }
};

void TestCli::initTestCase() {
    QVERIFY(dir_.isValid());
}

void TestCli::helpAndVersion() {
    const Run h = cli({QStringLiteral("--help")});
    QCOMPARE(h.code, 0);
    for (const char* cmd : {"track", "fit-k", "calibrate", "simulate", "evaluate"})
        QVERIFY2(h.out.contains(cmd), cmd);
    // The exit status as docs/cli.md and the man page give it (the help once named import only).
    QVERIFY2(h.out.contains("130 for an import or simulate stopped by Ctrl-C or\nSIGTERM"),
             h.out.constData());
    const Run v = cli({QStringLiteral("--version")});
    QCOMPARE(v.code, 0);
    QCOMPARE(v.out.trimmed(), QByteArray("beltnav-cli ") + QByteArray(BELTNAV_TEST_VERSION));
    const Run none = cli({});
    QCOMPARE(none.code, 2);
    QVERIFY(none.err.contains("Usage"));
}

// The three synopses (--help, docs/cli.md, the man page) name the same options for each
// command, and the program accepts each of them (they had drifted apart once: options the code
// took were missing from some). An option no synopsis names is refused, which shows the probe
// can fail.
void TestCli::synopsesAgree() {
    const Run h = cli({QStringLiteral("--help")});
    QCOMPARE(h.code, 0);
    const QString root =
        QFileInfo(test::testDataDir() + QStringLiteral("/../..")).canonicalFilePath();
    const OptionSets help = helpSynopses(QString::fromUtf8(h.out));
    const OptionSets docs = docSynopses(readText(root + QStringLiteral("/docs/cli.md")));
    const OptionSets man = manSynopses(readText(root + QStringLiteral("/packaging/beltnav-cli.1")));
    const std::set<QString> commands{QStringLiteral("track"),     QStringLiteral("fit-k"),
                                     QStringLiteral("calibrate"), QStringLiteral("simulate"),
                                     QStringLiteral("evaluate"),  QStringLiteral("import")};
    for (const OptionSets* sets : {&help, &docs, &man}) {
        std::set<QString> seen;
        for (const auto& [command, options] : *sets)
            seen.insert(command);
        QCOMPARE(seen, commands);
    }
    for (const QString& command : commands) {
        const auto names = [](const std::set<QString>& set) {
            return QStringList(set.begin(), set.end()).join(QLatin1Char(' '));
        };
        const std::set<QString>& options = help.at(command);
        QVERIFY2(options.size() >= 2, qPrintable(command));
        QCOMPARE(names(docs.at(command)), names(options));
        QCOMPARE(names(man.at(command)), names(options));
        for (const QString& option : options) {
            const Run r = cli({command, QStringLiteral("--") + option});
            QVERIFY2(r.code != 0 && !r.err.contains("unknown option"),
                     qPrintable(command + QStringLiteral(" --") + option + QStringLiteral(": ") +
                                QString::fromUtf8(r.err)));
        }
        const Run bad = cli({command, QStringLiteral("--no-such-option")});
        QVERIFY2(bad.code == 2 && bad.err.contains("unknown option --no-such-option"),
                 bad.err.constData());
    }
}

// K is fitted on one simulated walker's walk (seed 1) and used on another walk of the same
// walker (seed 2, other sensor unit, other noise): the count must be the truth's and the
// distance within 2 % (the paper's per-person K reached 0.04-0.19 m on 14.7 m, ≤ 1.3 %).
void TestCli::lineWalkMatchesTruth() {
    for (const char* seed : {"1", "2"}) {
        const QString s = QLatin1String(seed);
        const Run r = cli(
            {QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--seed"), s,
             QStringLiteral("--out"), dir_.filePath(QStringLiteral("line%1.bnrec").arg(s)),
             QStringLiteral("--truth"), dir_.filePath(QStringLiteral("line%1.truth.json").arg(s)),
             QStringLiteral("--calibration-out"),
             dir_.filePath(QStringLiteral("line%1.cal.json").arg(s))});
        QVERIFY2(r.code == 0, r.err.constData());
    }
    // The unit's true calibration holds its temperature model, and says so.
    QString cal_error;
    const auto truth_cal = device::readCalibrationFile(path("line1.cal.json"), &cal_error);
    QVERIFY2(truth_cal, qPrintable(cal_error));
    QVERIFY(truth_cal->calibration.gyro_temperature.k1.norm() > 0.0);
    QVERIFY(truth_cal->quality.temperature_calibrated);
    const Run fit =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"),
             QStringLiteral("--calibration"), path("line1.cal.json"),
             QStringLiteral("--profile-out"), path("walker.json"), QStringLiteral("--name"),
             QStringLiteral("Ana"), path("line1.bnrec")});
    QVERIFY2(fit.code == 0, fit.err.constData());
    QCOMPARE(jsonFile(path("walker.json")).value(QStringLiteral("name")).toString(),
             QStringLiteral("Ana"));
    const double k = json(fit.out).value(QStringLiteral("k")).toDouble();
    QVERIFY2(k > 0.3 && k < 0.7, qPrintable(QString::number(k)));
    QVERIFY(!json(fit.out).value(QStringLiteral("adaptive")).toBool());  // one speed only

    const Run track =
        cli({QStringLiteral("track"), path("line2.bnrec"), QStringLiteral("--calibration"),
             path("line2.cal.json"), QStringLiteral("--profile"), path("walker.json"),
             QStringLiteral("--json"), path("line2.result.json"), QStringLiteral("--csv"),
             path("line2.steps.csv")});
    QVERIFY2(track.code == 0, track.err.constData());
    const QJsonObject res = jsonFile(path("line2.result.json"));
    device::Truth truth;
    QString err;
    // The output names the calibration it applied, from the file's own fields.
    const auto cal_file = device::readCalibrationFile(path("line2.cal.json"), &err);
    QVERIFY2(cal_file, qPrintable(err));
    const QString described = res.value(QStringLiteral("input"))
                                  .toObject()
                                  .value(QStringLiteral("calibration_description"))
                                  .toString();
    QCOMPARE(described, device::describeCalibration(*cal_file));
    // The simulator's truth names no module and no time (it used to say 1970).
    QVERIFY(!cal_file->created_utc.isValid());
    QVERIFY2(
        described.startsWith(QStringLiteral("made by simulator truth, temperature-compensated")),
        qPrintable(described));
    QVERIFY2(device::loadTruth(path("line2.truth.json"), truth, &err), qPrintable(err));
    const QJsonArray steps = res.value(QStringLiteral("steps")).toArray();
    QCOMPARE(steps.size(), static_cast<qsizetype>(truth.steps.size()));
    QCOMPARE(res.value(QStringLiteral("settings"))
                 .toObject()
                 .value(QStringLiteral("step_length"))
                 .toObject()
                 .value(QStringLiteral("k"))
                 .toDouble(),
             k);
    // The settings name the heading's rate and the bounds the samples were checked against.
    const QJsonObject settings = res.value(QStringLiteral("settings")).toObject();
    QCOMPARE(settings.value(QStringLiteral("yaw_rate")).toString(), QStringLiteral("vertical"));
    QCOMPARE(settings.value(QStringLiteral("max_accel_mps2")).toDouble(),
             core::PipelineSettings{}.max_accel_mps2);
    QCOMPARE(settings.value(QStringLiteral("max_rate_radps")).toDouble(),
             core::PipelineSettings{}.max_rate_radps);
    double sum = 0.0;
    for (const auto& v : steps)
        sum += v.toObject().value(QStringLiteral("length_m")).toDouble();
    const double distance = res.value(QStringLiteral("distance_m")).toDouble();
    BELTNAV_COMPARE_NEAR(distance, sum, 1e-9);
    qInfo("line walk: %lld steps (truth %zu), %.3f m (truth %.3f m), K %.4f", steps.size(),
          truth.steps.size(), distance, truth.distance_m, k);
    BELTNAV_COMPARE_NEAR(distance, truth.distance_m, 0.02 * truth.distance_m);
    // A straight walk: the final position lies ahead, along x, and the heading barely changes.
    const QJsonArray fin = res.value(QStringLiteral("final_position_m")).toArray();
    BELTNAV_COMPARE_NEAR(fin[0].toDouble(), truth.distance_m, 0.03 * truth.distance_m);
    BELTNAV_COMPARE_NEAR(fin[1].toDouble(), 0.0, 0.5);
    BELTNAV_COMPARE_NEAR(res.value(QStringLiteral("heading_change_rad")).toDouble(), 0.0, 0.05);
    // The CSV has a header and one row per step, nine fields each, the JSON's values; the first
    // step's period is not known: an empty field, as the JSON's null, never "nan".
    QFile csv(path("line2.steps.csv"));
    QVERIFY(csv.open(QIODevice::ReadOnly));
    const QList<QByteArray> rows = csv.readAll().trimmed().split('\n');
    QCOMPARE(rows.size(), steps.size() + 1);
    for (qsizetype i = 1; i < rows.size(); ++i) {
        const QList<QByteArray> f = rows[i].split(',');
        QCOMPARE(f.size(), 9);
        const QJsonObject st = steps[i - 1].toObject();
        BELTNAV_COMPARE_NEAR(f[1].toDouble(), st.value(QStringLiteral("t_s")).toDouble(), 1e-6);
        BELTNAV_COMPARE_NEAR(f[3].toDouble(), st.value(QStringLiteral("length_m")).toDouble(),
                             1e-6);
        for (qsizetype j = 0; j < f.size(); ++j) {
            bool ok = false;
            f[j].toDouble(&ok);
            QVERIFY2(ok == !(i == 1 && j == 2), rows[i].constData());
        }
    }

    const Run ev =
        cli({QStringLiteral("evaluate"), path("line2.result.json"), path("line2.truth.json")});
    QVERIFY2(ev.code == 0, ev.err.constData());
    const QJsonObject e = json(ev.out);
    const QJsonObject sc = e.value(QStringLiteral("steps")).toObject();
    QCOMPARE(sc.value(QStringLiteral("reference")).toInt(), static_cast<int>(truth.steps.size()));
    // Every step within ±0.3 s of its heel strike, except possibly the gait-initiation step,
    // which the detector may declare at push-off, up to ~0.35 s before its heel strike.
    QVERIFY2(sc.value(QStringLiteral("true_positives")).toInt() >=
                 static_cast<int>(truth.steps.size()) - 1,
             ev.out.constData());
    BELTNAV_COMPARE_NEAR(e.value(QStringLiteral("distance_error_m")).toDouble(),
                         distance - truth.distance_m, 1e-9);
    // Position after each step against the true foot placements: within the distance error
    // plus half the step width.
    const double rms = e.value(QStringLiteral("rms_position_error_m")).toDouble();
    QVERIFY2(rms >= 0.0 && rms < 0.3, qPrintable(QString::number(rms)));
}

// Profiles that would mislead. fit-k's result (its --json) has a "k" but not the model:
// given as --profile it is refused with a pointer to --profile-out (it was read as fixed K,
// which drops a speed-adaptive slope). A distance that the steps cannot have walked (400 m
// for a 14.7 m walk: K near 12, beyond what a profile may hold) is refused by fit-k, with no
// profile written, instead of a profile that track then refuses. And a profile list whose
// current walker cannot be read is refused rather than tracked with another walker's model.
// A module may run at 50, 100 or 200 Hz. K is fitted on a 100 Hz walk and used on the same
// walker's walks at each rate: the step detector's moving average is 0.1 s at every rate
// (5, 10, 20 samples, as the output says), so the count is the truth's and the distance within
// 2 %. With 10 samples at every rate the 50 Hz walk came out 8.8 % short.
void TestCli::aKFittedAtOneRateHoldsAtAnother() {
    auto simulate = [this](const QString& name, const QString& seed, const QString& rate) {
        const Run r =
            cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--seed"), seed,
                 QStringLiteral("--rate"), rate, QStringLiteral("--out"),
                 dir_.filePath(name + QStringLiteral(".bnrec")), QStringLiteral("--truth"),
                 dir_.filePath(name + QStringLiteral(".truth.json")),
                 QStringLiteral("--calibration-out"),
                 dir_.filePath(name + QStringLiteral(".cal.json"))});
        QVERIFY2(r.code == 0, r.err.constData());
    };
    simulate(QStringLiteral("rate_fit"), QStringLiteral("1"), QStringLiteral("100"));
    if (QTest::currentTestFailed())
        return;
    const Run fit =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"),
             QStringLiteral("--calibration"), path("rate_fit.cal.json"),
             QStringLiteral("--profile-out"), path("rate_walker.json"), path("rate_fit.bnrec")});
    QVERIFY2(fit.code == 0, fit.err.constData());
    for (const auto& [rate, window] : {std::pair{50, 5}, std::pair{100, 10}, std::pair{200, 20}}) {
        const QString name = QStringLiteral("rate%1").arg(rate);
        simulate(name, QStringLiteral("2"), QString::number(rate));
        if (QTest::currentTestFailed())
            return;
        const Run track =
            cli({QStringLiteral("track"), dir_.filePath(name + QStringLiteral(".bnrec")),
                 QStringLiteral("--calibration"), dir_.filePath(name + QStringLiteral(".cal.json")),
                 QStringLiteral("--profile"), path("rate_walker.json")});
        QVERIFY2(track.code == 0, track.err.constData());
        const QJsonObject res = json(track.out);
        const QJsonObject detector = res.value(QStringLiteral("settings"))
                                         .toObject()
                                         .value(QStringLiteral("step_detector"))
                                         .toObject();
        QCOMPARE(detector.value(QStringLiteral("sample_rate_hz")).toDouble(), double(rate));
        QCOMPARE(detector.value(QStringLiteral("moving_average_s")).toDouble(), 0.1);
        QCOMPARE(detector.value(QStringLiteral("moving_average_samples")).toInt(), window);
        device::Truth truth;
        QString err;
        QVERIFY2(
            device::loadTruth(dir_.filePath(name + QStringLiteral(".truth.json")), truth, &err),
            qPrintable(err));
        const double distance = res.value(QStringLiteral("distance_m")).toDouble();
        qInfo("%d Hz: %d steps of %d, %.3f m of %.3f m", rate,
              int(res.value(QStringLiteral("steps")).toArray().size()), int(truth.steps.size()),
              distance, truth.distance_m);
        QCOMPARE(res.value(QStringLiteral("steps")).toArray().size(),
                 static_cast<qsizetype>(truth.steps.size()));
        BELTNAV_COMPARE_NEAR(distance, truth.distance_m, 0.02 * truth.distance_m);

        // The same recording with its header's rate 0 ("unknown"): the rate is measured from
        // the device times, and the walk is tracked as with the header (it was tracked at
        // 100 Hz: 22 steps for 21 at 200 Hz).
        const QString unknown = dir_.filePath(name + QStringLiteral("-rate0.bnrec"));
        {
            device::RecordingReader reader;
            QVERIFY(reader.open(dir_.filePath(name + QStringLiteral(".bnrec"))));
            device::RecordingHeader header = reader.header();
            header.sample_rate_hz = 0;
            device::RecordingWriter writer;
            QVERIFY(writer.open(unknown, header));
            device::RecordedFrame frame;
            while (reader.next(frame))
                QVERIFY(writer.appendFrame(frame.bytes));
            writer.close();
        }
        const Run measured = cli({QStringLiteral("track"), unknown, QStringLiteral("--calibration"),
                                  dir_.filePath(name + QStringLiteral(".cal.json")),
                                  QStringLiteral("--profile"), path("rate_walker.json")});
        QVERIFY2(measured.code == 0, measured.err.constData());
        QVERIFY2(measured.err.contains("the header gives no sample rate; ") &&
                     measured.err.contains("Hz from the device times"),
                 measured.err.constData());
        const QJsonObject m = json(measured.out);
        // The simulated module's clock and jitter: within 0.5 % of its nominal rate.
        const double measured_hz = m.value(QStringLiteral("settings"))
                                       .toObject()
                                       .value(QStringLiteral("step_detector"))
                                       .toObject()
                                       .value(QStringLiteral("sample_rate_hz"))
                                       .toDouble();
        qInfo("header rate 0: %.2f Hz measured, %d steps, %.3f m", measured_hz,
              int(m.value(QStringLiteral("steps")).toArray().size()),
              m.value(QStringLiteral("distance_m")).toDouble());
        BELTNAV_COMPARE_NEAR(measured_hz, double(rate), 0.005 * rate);
        QCOMPARE(m.value(QStringLiteral("input"))
                     .toObject()
                     .value(QStringLiteral("sample_rate_source"))
                     .toString(),
                 QStringLiteral("measured"));
        QCOMPARE(m.value(QStringLiteral("settings"))
                     .toObject()
                     .value(QStringLiteral("step_detector"))
                     .toObject()
                     .value(QStringLiteral("moving_average_samples"))
                     .toInt(),
                 window);
        QCOMPARE(m.value(QStringLiteral("steps")).toArray().size(),
                 res.value(QStringLiteral("steps")).toArray().size());
        BELTNAV_COMPARE_NEAR(m.value(QStringLiteral("distance_m")).toDouble(), distance,
                             0.002 * distance);
    }
}

void TestCli::misleadingProfilesAreRefused() {
    const Run fit =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"),
             QStringLiteral("--json"), path("fit-result.json"), path("line1.bnrec")});
    QVERIFY2(fit.code == 0, fit.err.constData());
    const Run as_profile = cli({QStringLiteral("track"), path("line2.bnrec"),
                                QStringLiteral("--profile"), path("fit-result.json")});
    QCOMPARE(as_profile.code, 1);
    QVERIFY2(as_profile.err.contains("--profile-out"), as_profile.err.constData());

    // 400 m, or the walk's 14.7 m typed in centimetres, over its 21 steps: the K fitted would
    // be over 10 too, but the refusal names the mean step, the likely cause (it said only that
    // K is at most 10).
    for (const char* distance : {"400", "1470"}) {
        const Run far = cli({QStringLiteral("fit-k"), QStringLiteral("--distance"),
                             QString::fromLatin1(distance), QStringLiteral("--profile-out"),
                             path("far-walker.json"), path("line1.bnrec")});
        QCOMPARE(far.code, 1);
        QVERIFY2(far.err.contains(QByteArray("line1.bnrec: ") + distance + " m over") &&
                     far.err.contains("m a step") && far.err.contains("--distance") &&
                     !far.err.contains("at most 10"),
                 far.err.constData());
        QVERIFY(!QFileInfo::exists(path("far-walker.json")));
        QVERIFY(far.out.isEmpty());
    }
    // 1 mm over the walk's 21 steps: a K inside its bounds, and no walk. Refused with the mean
    // step and the walk it is about.
    const Run tiny =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("0.001"),
             QStringLiteral("--profile-out"), path("tiny-walker.json"), path("line1.bnrec")});
    QCOMPARE(tiny.code, 1);
    QVERIFY2(tiny.err.contains("line1.bnrec: 0.001 m over") && tiny.err.contains("m a step"),
             tiny.err.constData());
    QVERIFY(!QFileInfo::exists(path("tiny-walker.json")));

    {
        QFile list(path("walkers.json"));
        QVERIFY(list.open(QIODevice::WriteOnly));
        list.write(R"({"current": "Bob", "profiles": [{"name": "Anna", "k": 0.52},)"
                   R"({"name": "Bob", "k": 12.5}]})");
    }
    const Run bob = cli({QStringLiteral("track"), path("line2.bnrec"), QStringLiteral("--profile"),
                         path("walkers.json")});
    QCOMPARE(bob.code, 1);
    QVERIFY2(bob.err.contains("Bob") && bob.err.contains("at most 10"), bob.err.constData());

    // A current walker the list does not hold, or none named in a list of two: whose model
    // to use is unknown, so none is. A list of one with no current is that walker's.
    const auto trackWith = [this](const QByteArray& list_json) {
        QFile list(path("walkers2.json"));
        if (list.open(QIODevice::WriteOnly))
            list.write(list_json);
        list.close();
        return cli({QStringLiteral("track"), path("line2.bnrec"), QStringLiteral("--profile"),
                    path("walkers2.json")});
    };
    const Run nobody =
        trackWith(R"({"current": "Nobody", "profiles": [{"name": "Anna", "k": 0.52},)"
                  R"({"name": "Carl", "k": 0.44}]})");
    QCOMPARE(nobody.code, 1);
    QVERIFY2(
        nobody.err.contains("no profile is named \"Nobody\"") && nobody.err.contains("Anna, Carl"),
        nobody.err.constData());
    QVERIFY(nobody.out.isEmpty());
    const Run unnamed = trackWith(R"({"profiles": [{"name": "Anna", "k": 0.52},)"
                                  R"({"name": "Carl", "k": 0.44}]})");
    QCOMPARE(unnamed.code, 1);
    QVERIFY2(unnamed.err.contains("no current walker"), unnamed.err.constData());
    // One readable among two written is no list of one: Bob's unreadable K does not make
    // the list Anna's (it tracked with her K and a warning).
    const Run one_left = trackWith(R"({"profiles": [{"name": "Anna", "k": 0.4},)"
                                   R"({"name": "Bob", "k": -1}]})");
    QCOMPARE(one_left.code, 1);
    QVERIFY2(one_left.err.contains("no current walker"), one_left.err.constData());
    QVERIFY(one_left.out.isEmpty());
    const Run one = trackWith(R"({"profiles": [{"name": "Carl", "k": 0.44}]})");
    QVERIFY2(one.code == 0, one.err.constData());
    QCOMPARE(json(one.out)
                 .value(QStringLiteral("settings"))
                 .toObject()
                 .value(QStringLiteral("step_length"))
                 .toObject()
                 .value(QStringLiteral("k"))
                 .toDouble(),
             0.44);
}

// A real lower-back walk (CSV with units in the header): the sensor's x axis points up
// (README), and the 5 m bout has 9 reference contacts.
void TestCli::realCsvWalk() {
    const QString csv = test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv");
    const Run r = cli({QStringLiteral("track"), csv, QStringLiteral("--json"), path("real.json")});
    QVERIFY2(r.code == 0, r.err.constData());
    const QJsonObject res = jsonFile(path("real.json"));
    QCOMPARE(
        res.value(QStringLiteral("input")).toObject().value(QStringLiteral("format")).toString(),
        QStringLiteral("csv"));
    QCOMPARE(res.value(QStringLiteral("diagnostics"))
                 .toObject()
                 .value(QStringLiteral("up_axis"))
                 .toObject()
                 .value(QStringLiteral("up"))
                 .toString(),
             QStringLiteral("+x"));
    // The settings say the mounting found, not the one auto started from.
    const QString mounting = res.value(QStringLiteral("settings"))
                                 .toObject()
                                 .value(QStringLiteral("mounting"))
                                 .toString();
    QVERIFY2(mounting.startsWith(QStringLiteral("+x-up")), qPrintable(mounting));
    const Run ev = cli({QStringLiteral("evaluate"), path("real.json"),
                        test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.truth.json")});
    QVERIFY2(ev.code == 0, ev.err.constData());
    const QJsonObject sc = json(ev.out).value(QStringLiteral("steps")).toObject();
    QCOMPARE(sc.value(QStringLiteral("reference")).toInt(), 9);
    QVERIFY2(sc.value(QStringLiteral("recall")).toDouble() >= 8.0 / 9.0, ev.out.constData());
    QVERIFY2(sc.value(QStringLiteral("precision")).toDouble() >= 8.0 / 9.0, ev.out.constData());
}

// Ctrl-C during a long import: beltnav-cli stops at its next progress call, says so, exits
// 130 (as a shell reports Ctrl-C) and leaves no recording. The CSV comes through a FIFO, so
// the SIGINT lands mid-file however fast the machine: 50,000 rows are written, then the
// signal, then the rest would follow but the import has stopped reading by then. (The removal
// of a half-written recording is device_recording_import's test.)
void TestCli::importStopsOnCtrlC() {
    const QString fifo = path("walk.csv");
    QVERIFY(::mkfifo(QFile::encodeName(fifo).constData(), 0600) == 0);
    const QString out = path("walk.bnrec");
    QProcess p;
    p.start(QStringLiteral(BELTNAV_CLI),
            {QStringLiteral("import"), fifo, QStringLiteral("--out"), out});
    QVERIFY(p.waitForStarted());
    // Opening the write end without blocking fails until the import has opened the read end.
    int fd = -1;
    QElapsedTimer clock;
    clock.start();
    while (fd < 0 && p.state() == QProcess::Running && clock.elapsed() < 60000) {
        fd = ::open(QFile::encodeName(fifo).constData(), O_WRONLY | O_NONBLOCK);
        if (fd < 0)
            QTest::qWait(5);
    }
    QVERIFY2(fd >= 0, "the import never opened its input");
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    std::signal(SIGPIPE, SIG_IGN);  // the import may close its end first
    auto send = [fd](const QByteArray& bytes) {
        for (qsizetype done = 0; done < bytes.size();) {
            const ssize_t n = ::write(fd, bytes.constData() + done,
                                      static_cast<std::size_t>(bytes.size() - done));
            if (n <= 0)
                return false;
            done += n;
        }
        return true;
    };
    QByteArray rows = "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
    for (int i = 0; i < 50'000; ++i)
        rows += QByteArray::number(0.01 * i, 'f', 2) + ",9.81,0.12,-0.31,0.002,-0.001,0.004\n";
    QVERIFY(send(rows));
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    // More rows: the import's next progress call (within 8192 lines) sees the request.
    rows.clear();
    for (int i = 50'000; i < 70'000; ++i)
        rows += QByteArray::number(0.01 * i, 'f', 2) + ",9.81,0.12,-0.31,0.002,-0.001,0.004\n";
    send(rows);
    ::close(fd);
    QVERIFY(p.waitForFinished(60000));
    const QByteArray err = p.readAllStandardError();
    qInfo("interrupted: %s", err.trimmed().constData());
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 130);
    QVERIFY2(err.contains("interrupted"), err.constData());
    QVERIFY(!QFileInfo::exists(out));
}

// A real walk imported as a recording: the belt's quantisation (4 mg, 1/14.375 °/s) is all
// that differs from the CSV, so track must find the same steps, at the same times, and the
// same distance to the quantisation's effect (well under 1 %); the header's identity
// calibration is what the recording is tracked with.
void TestCli::importedRealWalkTracksLikeItsCsv() {
    const QString csv = test::mobgapDir() + QStringLiteral("/HA001_Test11_Trial1.csv");
    const Run imp = cli({QStringLiteral("import"), csv, QStringLiteral("--out"),
                         path("imported.bnrec"), QStringLiteral("--json"), path("import.json")});
    QVERIFY2(imp.code == 0, imp.err.constData());
    const QJsonObject rep = jsonFile(path("import.json"));
    QCOMPARE(rep.value(QStringLiteral("out")).toString(), path("imported.bnrec"));
    QCOMPARE(rep.value(QStringLiteral("input")).toString(), csv);
    QCOMPARE(rep.value(QStringLiteral("samples")).toInt(), 13759);  // the truth file's count
    QCOMPARE(rep.value(QStringLiteral("clipped_accel_readings")).toInt(), 0);
    QCOMPARE(rep.value(QStringLiteral("clipped_gyro_readings")).toInt(), 0);
    const double half_accel_lsb = 0.5 * 0.004 * 9.80665;
    const double half_gyro_lsb = 0.5 / 14.375 * std::numbers::pi / 180.0;
    QVERIFY(rep.value(QStringLiteral("max_accel_quantisation_error_mps2")).toDouble() <=
            half_accel_lsb * (1 + 1e-9));
    QVERIFY(rep.value(QStringLiteral("max_gyro_quantisation_error_radps")).toDouble() <=
            half_gyro_lsb * (1 + 1e-9));
    BELTNAV_COMPARE_NEAR(rep.value(QStringLiteral("sample_rate_hz")).toDouble(), 100.0, 1e-6);

    const Run a = cli({QStringLiteral("track"), csv, QStringLiteral("--json"), path("a.json")});
    const Run b = cli({QStringLiteral("track"), path("imported.bnrec"), QStringLiteral("--json"),
                       path("b.json")});
    QVERIFY2(a.code == 0 && b.code == 0, (a.err + b.err).constData());
    const QJsonObject ra = jsonFile(path("a.json"));
    const QJsonObject rb = jsonFile(path("b.json"));
    QCOMPARE(rb.value(QStringLiteral("input")).toObject().value(QStringLiteral("calibration")),
             QJsonValue(QStringLiteral("recording-header")));
    // The import's header holds the identity: datasheet scales undo its own conversion.
    QCOMPARE(rb.value(QStringLiteral("input"))
                 .toObject()
                 .value(QStringLiteral("calibration_description"))
                 .toString(),
             QStringLiteral("none: datasheet scales, no bias correction"));
    QCOMPARE(ra.value(QStringLiteral("input"))
                 .toObject()
                 .value(QStringLiteral("calibration_description"))
                 .toString(),
             QStringLiteral("none: the CSV is in SI units already"));
    const QJsonArray sa = ra.value(QStringLiteral("steps")).toArray();
    const QJsonArray sb = rb.value(QStringLiteral("steps")).toArray();
    qInfo("csv %d steps %.3f m; recording %d steps %.3f m", int(sa.size()),
          ra.value(QStringLiteral("distance_m")).toDouble(), int(sb.size()),
          rb.value(QStringLiteral("distance_m")).toDouble());
    QVERIFY(sa.size() > 50);
    // Pair the two step lists one-to-one within 15 ms (a step's time is interpolated between
    // samples, so quantisation moves it by a few ms at most).
    std::vector<double> ta, tb;
    for (const auto& v : sa)
        ta.push_back(v.toObject().value(QStringLiteral("t_s")).toDouble());
    for (const auto& v : sb)
        tb.push_back(v.toObject().value(QStringLiteral("t_s")).toDouble());
    const core::StepMatchResult m = core::matchSteps(ta, tb, 0.015);
    int same_length = 0;
    double worst_length_m = 0.0;
    for (std::size_t k = 0; k < tb.size(); ++k) {
        if (m.match_of_detection[k] < 0)
            continue;
        const double d = std::abs(
            sb[qsizetype(k)].toObject().value(QStringLiteral("length_m")).toDouble() -
            sa[m.match_of_detection[k]].toObject().value(QStringLiteral("length_m")).toDouble());
        worst_length_m = std::max(worst_length_m, d);
        same_length += d <= 0.005 ? 1 : 0;
    }
    qInfo(
        "%d of %d / %d steps paired within 15 ms; %d of them within 5 mm in length (worst "
        "%.4f m)",
        m.true_positives, int(ta.size()), int(tb.size()), same_length, worst_length_m);
    // A step on the edge of a threshold may go either way (one here, outside every walking
    // bout): at most 2 % unpaired, and 95 % of the paired steps as long to 5 mm.
    QVERIFY(m.true_positives >= 0.98 * double(std::max(ta.size(), tb.size())));
    QVERIFY(same_length >= 0.95 * m.true_positives);

    // A calibration file on top of the import corrects the calibrated samples a second time:
    // track does what it is told and says so; without one, and on a CSV, nothing is said.
    QVERIFY2(!b.err.contains("calibrated already"), b.err.constData());
    const QString cal = test::testDataDir() + QStringLiteral("/calibration/good.json");
    const Run twice =
        cli({QStringLiteral("track"), path("imported.bnrec"), QStringLiteral("--calibration"), cal,
             QStringLiteral("--json"), path("twice.json")});
    QVERIFY2(twice.code == 0, twice.err.constData());
    QVERIFY2(twice.err.contains("imported.bnrec was imported from SI samples, which are "
                                "calibrated already: --calibration corrects them a second time"),
             twice.err.constData());
    QCOMPARE(jsonFile(path("twice.json"))
                 .value(QStringLiteral("input"))
                 .toObject()
                 .value(QStringLiteral("calibration")),
             QJsonValue(QStringLiteral("file")));
    const Run csv_cal = cli({QStringLiteral("track"), csv, QStringLiteral("--calibration"), cal,
                             QStringLiteral("--json"), path("csv-cal.json")});
    QVERIFY2(csv_cal.code == 0, csv_cal.err.constData());
    QVERIFY2(!csv_cal.err.contains("calibrated already"), csv_cal.err.constData());
}

// Ctrl-C during a long simulate: exit 130, the recording already there kept, and no part
// file left (a 10 MB TARGET.part stayed behind). A 20 km walk at 10 kHz takes minutes, so
// the signal comes while it is written, once the part file has grown past 1 MB.
void TestCli::simulateStopsOnCtrlC() {
    const QString scenario = path("long-walk.json");
    saveJsonForTest(QJsonObject{{"kind", "walk"},
                                {"rate_hz", 10000},
                                {"path_m", QJsonArray{QJsonArray{0, 0}, QJsonArray{20000, 0}}}},
                    scenario);
    const QString out = path("long-walk.bnrec");
    {
        QFile old(out);
        QVERIFY(old.open(QIODevice::WriteOnly));
        old.write("an earlier walk");
    }
    QProcess p;
    p.start(QStringLiteral(BELTNAV_CLI),
            {QStringLiteral("simulate"), scenario, QStringLiteral("--out"), out});
    QVERIFY(p.waitForStarted());
    const QString part = out + QStringLiteral(".part");
    QTRY_VERIFY_WITH_TIMEOUT(
        QFileInfo(part).size() > 1'000'000 || p.state() == QProcess::NotRunning, 60000);
    QVERIFY2(p.state() == QProcess::Running, p.readAllStandardError().constData());
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 130);
    QVERIFY2(p.readAllStandardError().contains("interrupted"), "no word of the interruption");
    QVERIFY(!QFileInfo::exists(part));
    QFile kept(out);
    QVERIFY(kept.open(QIODevice::ReadOnly));
    QCOMPARE(kept.readAll(), QByteArray("an earlier walk"));
}

// Readings beyond the registers are clipped and the warning gives the registers' limits:
// ±16.4 g (13 bits at 4 mg) and ±2279 °/s (16 bits at 14.375 LSB per °/s). It said ±2000 °/s,
// the datasheet's range, while 2000-2279 °/s went through unclipped and unreported.
// A disk that fills while import or simulate writes its recording (a 64 KiB file-size limit,
// inherited by the command, stands in for it): the error names the output as given, not its
// .part file nor the CSV, says what most likely happened (not Qt's "Unknown error"), and the
// earlier output is left byte for byte, with no part file beside it.
void TestCli::aFullDiskIsNamedAsTheOutput() {
    const QString csv = test::mobgapDir() + QStringLiteral("/HA001_Test11_Trial1.csv");
    const QString out = path("full-disk.bnrec");
    const Run good = cli({QStringLiteral("import"), csv, QStringLiteral("--out"), out});
    QVERIFY2(good.code == 0, good.err.constData());
    QFile f(out);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QByteArray before = f.readAll();
    f.close();
    QVERIFY(before.size() > 64 * 1024);
    const QList<QStringList> commands{
        {QStringLiteral("import"), csv, QStringLiteral("--out"), out},
        {QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"), out}};
    for (const QStringList& command : commands) {
        Run r;
        test::underFileSizeLimit(64 * 1024, [&] {
            r = cli(command);
            return r.code == 0;
        });
        const QString err = QString::fromUtf8(r.err);
        QVERIFY2(r.code == 1, r.err.constData());
        QVERIFY2(
            err.startsWith(
                QStringLiteral("beltnav-cli %1: write to %2 failed: ").arg(command.first(), out)) &&
                !err.contains(QStringLiteral(".part")) &&
                !err.contains(QStringLiteral("Unknown error")) && !err.contains(csv),
            r.err.constData());
        QVERIFY(f.open(QIODevice::ReadOnly));
        QVERIFY(f.readAll() == before);
        f.close();
        QVERIFY(!QFileInfo::exists(out + QStringLiteral(".part")));
    }
}

void TestCli::importSaysWhereItClipped() {
    const QString csv = path("spin.csv");
    {
        QFile f(csv);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps\n");
        for (int i = 0; i < 100; ++i) {
            // 2200 °/s (under the register's limit) for the first half, 2300 °/s after.
            const double w = (i < 50 ? 2200.0 : 2300.0) * std::numbers::pi / 180.0;
            f.write(QByteArray::number(0.01 * i, 'f', 2) + ",0,0,9.81,0,0," +
                    QByteArray::number(w, 'f', 6) + "\n");
        }
    }
    const Run r = cli({QStringLiteral("import"), csv, QStringLiteral("--out"), path("spin.bnrec"),
                       QStringLiteral("--json"), QStringLiteral("-")});
    QVERIFY2(r.code == 0, r.err.constData());
    QCOMPARE(json(r.out).value(QStringLiteral("clipped_gyro_readings")).toInt(), 50);
    QVERIFY2(r.err.contains("0 accelerometer and 50 gyro readings were beyond what the belt "
                            "module's registers hold (±16.4 g, ±2279 °/s)"),
             r.err.constData());
}

// A CSV whose times start at 100 s: its recording's time line starts at 0, as a live one's
// does, so the steps tracked in it are 100 s earlier than in the CSV. The import says so and
// reports the offset (the docs promised the CSV's times, and the reference went unmatched).
void TestCli::anImportedWalkStartsAtZero() {
    QFile in(test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    const QString shifted = path("shifted.csv");
    {
        QFile out(shifted);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(in.readLine());  // the header
        while (!in.atEnd()) {
            const QByteArray line = in.readLine();
            const qsizetype comma = line.indexOf(',');
            out.write(QByteArray::number(line.left(comma).toDouble() + 100.0, 'f', 2) +
                      line.mid(comma));
        }
    }
    const QString rec = path("shifted.bnrec");
    const Run imported = cli({QStringLiteral("import"), shifted, QStringLiteral("--out"), rec,
                              QStringLiteral("--json"), QStringLiteral("-")});
    QVERIFY2(imported.code == 0, imported.err.constData());
    BELTNAV_COMPARE_NEAR(json(imported.out).value(QStringLiteral("first_t_s")).toDouble(), 100.0,
                         1e-9);
    QVERIFY2(imported.err.contains("its times start at 100 s and the recording's at 0"),
             imported.err.constData());
    const auto firstStep = [this](const QString& input) {
        const Run r = cli({QStringLiteral("track"), input});
        const QJsonArray steps = json(r.out).value(QStringLiteral("steps")).toArray();
        return steps.isEmpty() ? core::kNaN : steps.first().toObject().value("t_s").toDouble();
    };
    const double from_csv = firstStep(shifted);
    const double from_recording = firstStep(rec);
    qInfo("first step: %.3f s in the CSV, %.3f s in its recording", from_csv, from_recording);
    BELTNAV_COMPARE_NEAR(from_csv - from_recording, 100.0, 0.015);
}

// evaluate on a hand-made result and mobgap reference where the two pairing rules differ
// (closed form), and a bout that turns one and a half times, which only the continuous
// heading tells apart from a half turn.
void TestCli::evaluateRulesAndTurns() {
    const double pi = std::numbers::pi;
    // Steps at 1.2, 1.45 and 3.0 s; the heading turns 3π (540°) over the first two and back
    // by nothing over the third. Wrapped, 0 -> 3π reads as 0 -> π: a half turn.
    const double unwrapped[] = {0.0, 1.5 * pi, 3.0 * pi};
    const double times[] = {1.2, 1.45, 3.0};
    QJsonArray steps;
    for (int i = 0; i < 3; ++i)
        steps.append(QJsonObject{{"t_s", times[i]},
                                 {"length_m", 0.5},
                                 {"heading_rad", std::remainder(unwrapped[i], 2.0 * pi)},
                                 {"heading_unwrapped_rad", unwrapped[i]},
                                 {"x_m", 0.0},
                                 {"y_m", 0.0}});
    saveJsonForTest(QJsonObject{{"format", "beltnav-track"}, {"steps", steps}},
                    path("rules.result.json"));
    // One bout, contacts at 1.0, 2.0 and 3.0 s.
    const QJsonObject bout{{"start_s", 1.0},
                           {"end_s", 3.0},
                           {"length_m", 1.0},
                           {"walking_speed_mps", 0.5},
                           {"initial_contacts_s", QJsonArray{1.0, 2.0, 3.0}},
                           {"turn_angles_deg", QJsonArray{540.0}}};
    saveJsonForTest(QJsonObject{{"walking_bouts", QJsonArray{bout}}}, path("rules.truth.json"));

    auto evaluate = [&](const QStringList& extra) {
        const Run r = cli(QStringList{QStringLiteral("evaluate"), path("rules.result.json"),
                                      path("rules.truth.json")} +
                          extra);
        if (r.code != 0)
            qWarning("%s", r.err.constData());
        return json(r.out);
    };
    auto tp = [](const QJsonObject& o) {
        return o.value("steps").toObject().value("true_positives").toInt();
    };
    // Ours, ±0.6 s: 1.0 takes 1.2, 2.0 takes 1.45, 3.0 takes 3.0. Mutual nearest: 1.45's nearest
    // contact is 1.0, whose nearest step is 1.2, so 2.0 goes unmatched.
    const QJsonObject greedy = evaluate({"--tolerance", "0.6"});
    const QJsonObject mutual = evaluate({"--rule", "mobilise-d", "--tolerance", "0.6"});
    QCOMPARE(greedy.value("rule").toString(), QStringLiteral("beltnav"));
    QCOMPARE(mutual.value("rule").toString(), QStringLiteral("mobilise-d"));
    QCOMPARE(tp(greedy), 3);
    QCOMPARE(tp(mutual), 2);
    // The Mobilise-D rule's own window is ±0.5 s: 1.45 is then no match for anything either.
    const QJsonObject own = evaluate({"--rule", "mobilise-d"});
    BELTNAV_COMPARE_NEAR(own.value("tolerance_s").toDouble(), 0.5, 1e-12);
    QCOMPARE(tp(own), 2);
    const QJsonObject b0 = greedy.value("bouts").toArray().first().toObject();
    BELTNAV_COMPARE_NEAR(b0.value("net_turn_deg").toDouble(), 540.0, 1e-9);
    BELTNAV_COMPARE_NEAR(b0.value("reference_net_turn_deg").toDouble(), 540.0, 1e-9);
    const Run bad =
        cli({QStringLiteral("evaluate"), path("rules.result.json"), path("rules.truth.json"),
             QStringLiteral("--rule"), QStringLiteral("strict")});
    QCOMPARE(bad.code, 2);
    QVERIFY(bad.err.contains("--rule"));
    // The files the wrong way round, or a truth as both: refused, each with what it is. A
    // truth given as the result scored precision and recall 1.
    saveJsonForTest(QJsonObject{{"steps", steps}}, path("rules.unmarked.json"));
    const struct {
        const char* result;
        const char* truth;
        const char* said;
    } swapped[] = {{"rules.truth.json", "rules.result.json", "not a track result"},
                   {"rules.truth.json", "rules.truth.json", "not a track result"},
                   {"rules.unmarked.json", "rules.truth.json", "is missing, not \"beltnav-track\""},
                   {"rules.result.json", "rules.result.json", "a track result, not a truth"}};
    for (const auto& c : swapped) {
        const Run r = cli({QStringLiteral("evaluate"), path(c.result), path(c.truth)});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(c.said) && r.out.isEmpty(), r.err.constData());
    }

    // The totals' mean offset is that of every matched pair: greedy ±0.6 s pairs 1.0/1.2,
    // 2.0/1.45 and 3.0/3.0, so (0.2 − 0.55 + 0) / 3.
    BELTNAV_COMPARE_NEAR(greedy.value("steps").toObject().value("mean_offset_s").toDouble(),
                         (0.2 - 0.55) / 3.0, 1e-12);

    // A reference that is not one is refused, naming what is wrong, instead of scored as a
    // bout of 0 s and 0 m.
    const std::pair<QJsonObject, const char*> broken[] = {
        {QJsonObject{{"walking_bouts", 5}}, "walking_bouts is not an array"},
        {QJsonObject{{"walking_bouts", QJsonArray{QJsonObject{{"foo", 1}}}}},
         "walking bout 0: start_s is missing"},
        {QJsonObject{{"walking_bouts",
                      QJsonArray{bout, QJsonObject{{"start_s", 1.0},
                                                   {"end_s", 3.0},
                                                   {"length_m", 1.0},
                                                   {"initial_contacts_s", QJsonArray{2.0, 1.0}}}}}},
         "walking bout 1: initial_contacts_s must be numbers in order"},
    };
    for (const auto& [truth, message] : broken) {
        saveJsonForTest(truth, path("broken.truth.json"));
        const Run r =
            cli({QStringLiteral("evaluate"), path("rules.result.json"), path("broken.truth.json")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(message), r.err.constData());
        QVERIFY(r.out.isEmpty());
    }
}

// fit-k --fit-exponent on the simulator's slow and brisk 14.7 m walks. With the loading dip
// off its walkers are pure inverted pendulums, not Weinberg's formula, so finding Weinberg's
// empirical 1/4 there (to a few hundredths) is a check of the fit against the literature. The
// default walker's dip (fitted to the real walks' slow-gait amplitude) raises the 0.7 m/s
// walk's a3D swing from about 2.1 to 3.7 m/s² and leaves the 1.5 m/s one alone, so the same
// lengths then need a steeper p, as on the real walks, where slow steps are short for their
// swing. Either way both walks must come out at their length. One pace alone cannot tell p: K
// only, with a warning.
void TestCli::fitExponentFromTwoPaces() {
    auto fitTwo = [&](bool dip) {
        QStringList walks;
        for (const double v : {0.7, 1.5}) {
            device::Scenario sc = device::straightWalkScenario(14.7, 3);
            sc.walker.speed_mps = v;
            if (!dip)
                sc.walker.loading_dip_m = 0.0;
            const QString name = QStringLiteral("%1-%2").arg(v).arg(dip ? "dip" : "pendulum");
            QString error;
            if (!device::saveScenario(sc, path(qPrintable(name)) + QStringLiteral(".json"), &error))
                return QJsonObject{{"error", error}};
            const Run r =
                cli({QStringLiteral("simulate"), path(qPrintable(name)) + QStringLiteral(".json"),
                     QStringLiteral("--errors"), QStringLiteral("perfect"), QStringLiteral("--out"),
                     path(qPrintable(name)) + QStringLiteral(".bnrec")});
            if (r.code != 0)
                return QJsonObject{{"error", QString::fromUtf8(r.err)}};
            walks << path(qPrintable(name)) + QStringLiteral(".bnrec");
        }
        const Run two = cli(QStringList{QStringLiteral("fit-k"), QStringLiteral("--distance"),
                                        QStringLiteral("14.7")}
                            << walks << QStringLiteral("--fit-exponent"));
        if (two.code != 0)
            return QJsonObject{{"error", QString::fromUtf8(two.err)}};
        const QJsonObject f = json(two.out);
        qInfo("fit-exponent on two paces (%s): p %.2f, K %.4f, amplitude spread %.2f, rms %.4f",
              dip ? "default walker" : "no loading dip", f.value("exponent").toDouble(),
              f.value("k").toDouble(), f.value("amplitude_spread").toDouble(),
              f.value("rms_relative_error").toDouble());
        return f;
    };
    const QJsonObject pendulum = fitTwo(false);
    const QJsonObject walker = fitTwo(true);
    for (const QJsonObject& f : {pendulum, walker}) {
        QVERIFY2(!f.contains("error"), qPrintable(f.value("error").toString()));
        QVERIFY(f.value("exponent_fitted").toBool());
        for (const auto& w : f.value("walks").toArray())
            BELTNAV_COMPARE_NEAR(w.toObject().value("fitted_distance_m").toDouble(), 14.7,
                                 0.005 * 14.7);
    }
    QVERIFY(std::abs(pendulum.value("exponent").toDouble() - 0.25) <= 0.05);
    QVERIFY(walker.value("amplitude_spread").toDouble() <
            pendulum.value("amplitude_spread").toDouble());
    QVERIFY(walker.value("exponent").toDouble() > pendulum.value("exponent").toDouble() + 0.05);
    const Run one =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"),
             path("1.5-pendulum") + QStringLiteral(".bnrec"), QStringLiteral("--fit-exponent")});
    QVERIFY2(one.code == 0, one.err.constData());
    QVERIFY(!json(one.out).value("exponent_fitted").toBool());
    BELTNAV_COMPARE_NEAR(json(one.out).value("exponent").toDouble(), 0.25, 0.0);
    QVERIFY2(one.err.startsWith("beltnav-cli fit-k: the walks' step amplitudes") &&
                 one.err.contains("too alike to tell the exponent"),
             one.err.constData());
}

// fit-k on walks at three paces: K(f) becomes the table through them (core::fitStepLength),
// written to the profile, and the same walker's other walks at those paces (seed 2; the
// oracle is the simulator's 14.7 m line) come out within 1 %. The straight line K(f) erred
// 5 % at 1.3 m/s on these walkers (docs/accuracy.md, Speed).
void TestCli::fitKThroughThreePaces() {
    auto simulate = [&](const char* v, const char* seed) {
        const QString out = path(qPrintable(QStringLiteral("pace-%1-%2.bnrec").arg(v, seed)));
        const Run r = cli({QStringLiteral("simulate"), QStringLiteral("line"),
                           QStringLiteral("--speed"), QLatin1String(v), QStringLiteral("--seed"),
                           QLatin1String(seed), QStringLiteral("--out"), out});
        return r.code == 0 ? out : QString();
    };
    QStringList calibration, later;
    for (const char* v : {"0.5", "1.3", "1.8"}) {
        calibration << simulate(v, "1");
        later << simulate(v, "2");
    }
    QVERIFY(!calibration.contains(QString()) && !later.contains(QString()));
    const Run fit = cli(
        QStringList{QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7")}
        << calibration << QStringLiteral("--profile-out") << path("paces.json"));
    QVERIFY2(fit.code == 0, fit.err.constData());
    const QJsonObject f = json(fit.out);
    QVERIFY(f.value("adaptive").toBool());
    const QJsonArray table = f.value("k_table").toArray();
    QCOMPARE(table.size(), 3);
    for (qsizetype j = 1; j < table.size(); ++j)
        QVERIFY(table[j].toArray()[0].toDouble() > table[j - 1].toArray()[0].toDouble() + 0.2);
    for (const auto& w : f.value("walks").toArray())
        BELTNAV_COMPARE_NEAR(w.toObject().value("fitted_distance_m").toDouble(), 14.7, 1e-6);
    const QJsonObject profile = jsonFile(path("paces.json"));
    QCOMPARE(profile.value("k_table").toArray(), table);
    QVERIFY2(profile.value("fit_note").toString().contains("through 3 paces"),
             qPrintable(profile.value("fit_note").toString()));
    for (const QString& walk : later) {
        const Run t = cli({QStringLiteral("track"), walk, QStringLiteral("--profile"),
                           path("paces.json"), QStringLiteral("--json"), path("paced.json")});
        QVERIFY2(t.code == 0, t.err.constData());
        const QJsonObject r = jsonFile(path("paced.json"));
        const double d = r.value("distance_m").toDouble();
        qInfo("%s with K(f) through 3 paces: %.3f m (%+.1f %%)",
              qPrintable(QFileInfo(walk).fileName()), d, 100.0 * (d - 14.7) / 14.7);
        BELTNAV_COMPARE_NEAR(d, 14.7, 0.01 * 14.7);
        QCOMPARE(r.value("settings").toObject().value("step_length").toObject().value("k_table"),
                 QJsonValue(table));
    }
    // Two paces: the straight line, no table.
    const Run two = cli({QStringLiteral("fit-k"), QStringLiteral("--distance"),
                         QStringLiteral("14.7"), calibration[0], calibration[2]});
    QVERIFY2(two.code == 0, two.err.constData());
    QVERIFY(json(two.out).value("adaptive").toBool());
    QVERIFY(!json(two.out).contains("k_table"));
}

// A calibration walk with a 10 s stop in the middle (one recording holding the same 1.3 m/s
// walk twice): the pipeline begins a walk again after the stop, and so must fit-k's report of
// it. Each walk's fitted_distance_m is what track then gives it with the profile, to the
// micrometre, and its step_frequency_hz is its pace, which the stop does not halve. (The
// report counted only the first step as a walk's start and the stop in the cadence: 0.3 %
// long, and a pace of 1.2 Hz that the fit itself did not use.)
void TestCli::fitKSaysWhatTrackGives() {
    QStringList walks;
    for (const char* v : {"0.5", "1.3", "1.8"}) {
        const QString out = path(qPrintable(QStringLiteral("stop-%1.bnrec").arg(v)));
        const Run r = cli({QStringLiteral("simulate"), QStringLiteral("line"),
                           QStringLiteral("--speed"), QLatin1String(v), QStringLiteral("--seed"),
                           QStringLiteral("3"), QStringLiteral("--out"), out});
        QVERIFY2(r.code == 0, r.err.constData());
        walks << out;
    }
    QString err;
    device::RecordingReader reader;
    QVERIFY2(reader.open(walks[1], &err), qPrintable(err));
    const std::vector<device::RecordedFrame> frames = reader.readAll();
    std::vector<device::SampleFrame> samples;
    for (const auto& f : frames)
        if (f.type == static_cast<std::uint8_t>(device::FrameType::Sample))
            if (const auto s = device::parseSample(f.frame()))
                samples.push_back(*s);
    QVERIFY(samples.size() > 1000);
    const QString twice = path("stop-twice.bnrec");
    device::RecordingWriter writer({.sync_to_disk = false});
    QVERIFY2(writer.open(twice, reader.header(), &err), qPrintable(err));
    const std::uint64_t shift_us =
        samples.back().device_time_us - samples.front().device_time_us + 10'000'000;
    const auto shift_seq = static_cast<std::uint32_t>(samples.size() + 1000);  // 10 s at 100 Hz
    for (int copy = 0; copy < 2; ++copy)
        for (device::SampleFrame s : samples) {
            s.device_time_us += copy * shift_us;
            s.sequence += static_cast<std::uint32_t>(copy) * shift_seq;
            QVERIFY(writer.appendMessage(s));
        }
    writer.close();

    const Run fit =
        cli({QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"),
             QStringLiteral("--distance"), QStringLiteral("29.4"), QStringLiteral("--distance"),
             QStringLiteral("14.7"), walks[0], twice, walks[2], QStringLiteral("--profile-out"),
             path("stop-walker.json")});
    QVERIFY2(fit.code == 0, fit.err.constData());
    const QJsonArray reported = json(fit.out).value("walks").toArray();
    QCOMPARE(reported.size(), 3);
    const QStringList inputs{walks[0], twice, walks[2]};
    std::vector<double> pace_hz;
    for (qsizetype i = 0; i < 3; ++i) {
        const Run t =
            cli({QStringLiteral("track"), inputs[i], QStringLiteral("--profile"),
                 path("stop-walker.json"), QStringLiteral("--json"), QStringLiteral("-")});
        QVERIFY2(t.code == 0, t.err.constData());
        const QJsonObject w = reported[i].toObject();
        BELTNAV_COMPARE_NEAR(w.value("fitted_distance_m").toDouble(),
                             json(t.out).value("distance_m").toDouble(), 1e-6);
        pace_hz.push_back(w.value("step_frequency_hz").toDouble());
    }
    // The walk once, alone: the same pace as twice with a stop between.
    const Run once = cli(
        {QStringLiteral("fit-k"), QStringLiteral("--distance"), QStringLiteral("14.7"), walks[1]});
    QVERIFY2(once.code == 0, once.err.constData());
    const double once_hz =
        json(once.out).value("walks").toArray()[0].toObject().value("step_frequency_hz").toDouble();
    QVERIFY(once_hz > 1.5);
    BELTNAV_COMPARE_NEAR(pace_hz[1], once_hz, 0.01);
    QVERIFY(pace_hz[0] < pace_hz[1] && pace_hz[1] < pace_hz[2]);
}

// Six still poses of a simulated unit with typical errors: the calibration file must hold
// the unit's true A⁻¹ and b (to the noise of 10 s poses) and its true gyro bias.
void TestCli::calibrationSession() {
    const Run s = cli({QStringLiteral("simulate"), QStringLiteral("six-poses"),
                       QStringLiteral("--seed"), QStringLiteral("7"), QStringLiteral("--out"),
                       path("poses.bnrec"), QStringLiteral("--truth"), path("poses.truth.json")});
    QVERIFY2(s.code == 0, s.err.constData());
    const Run c = cli({QStringLiteral("calibrate"), path("poses.bnrec"), QStringLiteral("--out"),
                       path("poses.cal.json")});
    QVERIFY2(c.code == 0, c.err.constData());
    QString err;
    const auto file = device::readCalibrationFile(path("poses.cal.json"), &err);
    QVERIFY2(file, qPrintable(err));
    device::Truth truth;
    QVERIFY2(device::loadTruth(path("poses.truth.json"), truth, &err), qPrintable(err));
    const core::Calibration want = device::toCoreCalibration(truth.calibration);
    const core::Calibration& got = file->calibration;
    const double inv_a_err = (got.accel_inv_a - want.accel_inv_a).cwiseAbs().maxCoeff();
    // No warm-up in the session, so the file holds the bias at the session's (operating)
    // temperature: compare with the true bias there, b + b_T(τ).
    const double t = truth.temperature.operating_degc;
    const core::Vec3 want_b = want.accel_bias_mps2 + want.accel_temperature.at(want.tauDegc(t));
    const double bias_err_mg =
        (got.accel_bias_mps2 - want_b).cwiseAbs().maxCoeff() / 9.80665 * 1000.0;
    qInfo("calibrate: |ΔA⁻¹|max %.2e, |Δb|max %.2f mg", inv_a_err, bias_err_mg);
    QVERIFY2(inv_a_err < 2e-3, qPrintable(QString::number(inv_a_err)));
    QVERIFY2(bias_err_mg < 3.0, qPrintable(QString::number(bias_err_mg)));
    // Gyro bias at the session's temperature.
    const core::Vec3 gb_got = got.gyro_temperature.at(got.tauDegc(t));
    const core::Vec3 gb_want = want.gyro_temperature.at(want.tauDegc(t));
    BELTNAV_COMPARE_NEAR((gb_got - gb_want).norm() * core::kRadToDeg, 0.0, 0.05);
}

// A whole calibration session of the virtual module, recorded as the workstation records it:
// a 5-minute warm-up (22 -> 35 degC) still, the six poses, a rest and the wizard's rate-table
// plateaus (+-90 deg/s about each axis pointing up). calibrate must recover the module's true
// calibration to the GUI wizard's tolerances (tests/device/test_calibration_capture.cpp).
void TestCli::calibrationSessionWithRateTable() {
    device::VirtualModule module;
    const core::Calibration truth = module.trueCalibration();
    device::RecordingWriterSettings ws;
    ws.sync_to_disk = false;
    device::RecordingWriter writer(ws);
    device::RecordingHeader header;
    header.software = QStringLiteral("test_cli");
    header.sample_rate_hz = 100.0;
    header.device = module.deviceInfo();
    QString err;
    QVERIFY2(writer.open(path("session.bnrec"), header, &err), qPrintable(err));
    int samples = 0;
    device::FrameDecoder decoder([&](const device::Frame& f) {
        if (const auto sf = device::parseSample(f)) {
            writer.appendMessage(device::Message{*sf});
            ++samples;
        }
    });
    std::uint8_t buf[device::kMaxFrameBytes];
    module.receive(buf,
                   device::FrameEncoder().encode(device::Message{device::StartStreaming{}}, buf));
    module.takeOutput();
    double t_s = 0.0;
    const auto hold = [&](double seconds) {
        const double end = t_s + seconds;
        while (t_s < end - 1e-9) {
            t_s += 0.01;
            module.advance(t_s);
            const auto bytes = module.takeOutput();
            decoder.feed(bytes.data(), bytes.size());
        }
    };
    using P = device::CalibrationPose;
    module.setPose(P::ZUp);
    module.startWarmup(22.0, 35.0, 30.0);
    hold(300.0);
    for (const P p : {P::XUp, P::XDown, P::YUp, P::YDown, P::ZUp, P::ZDown}) {
        module.setPose(p);
        hold(8.0);
    }
    module.setPose(P::ZUp);
    hold(10.0);
    for (const auto& step : device::defaultRateSteps()) {
        module.setRateTable(static_cast<P>(static_cast<int>(step.axis)), step.rate_dps);
        hold(8.0);
    }
    module.setPose(P::ZUp);
    hold(3.0);
    writer.close();
    QVERIFY(samples > 40000);

    const Run c = cli({QStringLiteral("calibrate"), path("session.bnrec"), QStringLiteral("--out"),
                       path("session.cal.json")});
    QVERIFY2(c.code == 0, c.err.constData());
    const QJsonObject summary = json(c.out);
    QVERIFY2(summary.value(QStringLiteral("rate_table")).toBool(), c.out.constData());
    QCOMPARE(summary.value(QStringLiteral("plateaus")).toInt(), 6);
    const auto file = device::readCalibrationFile(path("session.cal.json"), &err);
    QVERIFY2(file, qPrintable(err));
    QVERIFY2(file->quality.verdict == QStringLiteral("pass"), qPrintable(file->quality.reason));
    QVERIFY(file->quality.temperature_calibrated);
    QCOMPARE(file->device_serial, module.deviceInfo().serial_number);
    const core::Calibration& got = file->calibration;

    // Total accelerometer bias at the operating temperature the poses saw (warmed up).
    const test::CalibrationErrors e = test::calibrationErrors(got, truth, 35.0);
    qInfo(
        "calibrate session: A^-1 rel %.2e, b %.3f mg, gyro scale %.4f %%, temperature bias "
        "%.4f deg/s over %.1f..%.1f degC",
        e.accel_inv_a_rel, e.accel_bias_mg, e.gyro_scale_rel * 100.0, e.gyro_temperature_bias_dps,
        got.temperature_min_degc, got.temperature_max_degc);
    QVERIFY2(got.temperature_max_degc - got.temperature_min_degc > 10.0,
             qPrintable(QString::number(got.temperature_max_degc - got.temperature_min_degc)));
    QVERIFY(e.accel_inv_a_rel < 1e-3);
    QVERIFY(e.accel_bias_mg < 2.0);
    QVERIFY(e.gyro_scale_rel < 0.002);
    QVERIFY(e.gyro_temperature_bias_dps < 0.05);
}

void TestCli::badInputsFailClearly_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("code");
    QTest::addColumn<QString>("message");
    const QString missing = QStringLiteral("/nonexistent/walk.bnrec");
    QTest::newRow("unknown command")
        << QStringList{QStringLiteral("walk")} << 2 << "unknown command";
    QTest::newRow("no input") << QStringList{QStringLiteral("track")} << 2 << "exactly one INPUT";
    QTest::newRow("missing file") << QStringList{QStringLiteral("track"), missing} << 1
                                  << "no such file";
    QTest::newRow("unknown option")
        << QStringList{QStringLiteral("track"), missing, QStringLiteral("--fast")} << 2
        << "unknown option --fast";
    QTest::newRow("bad k") << QStringList{QStringLiteral("track"), missing, QStringLiteral("--k"),
                                          QStringLiteral("abc")}
                           << 2 << "'abc' is not a number";
    QTest::newRow("bad mount") << QStringList{QStringLiteral("track"), missing,
                                              QStringLiteral("--mount"), QStringLiteral("sideways")}
                               << 2 << "--mount";
    QTest::newRow("option without value")
        << QStringList{QStringLiteral("track"), missing, QStringLiteral("--json")} << 2
        << "needs a value";
    QTest::newRow("garbage input")
        << QStringList{QStringLiteral("track"), QStringLiteral("@GARBAGE@")} << 1
        << "not a beltnav recording";
    QTest::newRow("fit-k without distance")
        << QStringList{QStringLiteral("fit-k"), missing} << 2 << "--distance";
    QTest::newRow("unknown scenario")
        << QStringList{QStringLiteral("simulate"), QStringLiteral("moonwalk"),
                       QStringLiteral("--out"), QStringLiteral("x.bnrec")}
        << 1 << "not a built-in scenario";
    QTest::newRow("evaluate non-json")
        << QStringList{QStringLiteral("evaluate"), QStringLiteral("@GARBAGE@"),
                       QStringLiteral("@GARBAGE@")}
        << 1 << "invalid JSON";
    QTest::newRow("import without --out")
        << QStringList{QStringLiteral("import"), QStringLiteral("@GARBAGE@")} << 2 << "--out";
    QTest::newRow("import garbage")
        << QStringList{QStringLiteral("import"), QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"), QStringLiteral("@OUT@")}
        << 1 << "garbage.bin";
    // The register holds down to about -34.886 degC: -36 was stored as that without a word.
    QTest::newRow("import too cold")
        << QStringList{QStringLiteral("import"),        QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"),         QStringLiteral("@OUT@"),
                       QStringLiteral("--temperature"), QStringLiteral("-36")}
        << 2 << "--temperature must lie in -34.88 to 85 degC";
    // The limit as printed is taken (the message said -34.9, which is refused).
    QTest::newRow("import coldest printed, in range")
        << QStringList{QStringLiteral("import"),        QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"),         QStringLiteral("@OUT@"),
                       QStringLiteral("--temperature"), QStringLiteral("-34.88")}
        << 1 << "garbage.bin";
    QTest::newRow("import just too cold")
        << QStringList{QStringLiteral("import"),        QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"),         QStringLiteral("@OUT@"),
                       QStringLiteral("--temperature"), QStringLiteral("-34.9")}
        << 2 << "--temperature must lie in -34.88 to 85 degC";
    QTest::newRow("import cold, in range")
        << QStringList{QStringLiteral("import"),        QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"),         QStringLiteral("@OUT@"),
                       QStringLiteral("--temperature"), QStringLiteral("-34.8")}
        << 1 << "garbage.bin";
    QTest::newRow("output over the input")
        << QStringList{QStringLiteral("import"), QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"), QStringLiteral("@GARBAGE@")}
        << 2 << "is the input";
    QTest::newRow("two outputs, one file")
        << QStringList{QStringLiteral("track"),  QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--json"), QStringLiteral("@OUT@"),
                       QStringLiteral("--csv"),  QStringLiteral("@OUT@")}
        << 2 << "--csv @OUT@ is the file of --json";
    QTest::newRow("output directory missing")
        << QStringList{QStringLiteral("track"),  QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--csv"),  QStringLiteral("@OUT@"),
                       QStringLiteral("--json"), QStringLiteral("/nonexistent/result.json")}
        << 1 << "no directory /nonexistent";
    QTest::newRow("temperature beyond the sensor")
        << QStringList{QStringLiteral("import"),        QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--out"),         QStringLiteral("@OUT@"),
                       QStringLiteral("--temperature"), QStringLiteral("200")}
        << 2 << "operating range";
    QTest::newRow("rate beyond any")
        << QStringList{QStringLiteral("simulate"), QStringLiteral("line"),
                       QStringLiteral("--out"),    QStringLiteral("@OUT@"),
                       QStringLiteral("--rate"),   QStringLiteral("1e308")}
        << 2 << "rate_hz must be 1 to 10000 Hz";
    QTest::newRow("leg beyond the gait model")
        << QStringList{QStringLiteral("simulate"), QStringLiteral("line"),  QStringLiteral("--out"),
                       QStringLiteral("@OUT@"),    QStringLiteral("--leg"), QStringLiteral("-1")}
        << 2 << "walker.leg_length_m must be above 0.3";
    QTest::newRow("speed beyond the gait model")
        << QStringList{QStringLiteral("simulate"), QStringLiteral("line"),
                       QStringLiteral("--out"),    QStringLiteral("@OUT@"),
                       QStringLiteral("--speed"),  QStringLiteral("4.5")}
        << 2 << "walker.speed_mps must be above 0.05 and below 4";
    QTest::newRow("fixed and fitted exponent")
        << QStringList{QStringLiteral("fit-k"),      QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--distance"), QStringLiteral("10"),
                       QStringLiteral("--fixed"),    QStringLiteral("--fit-exponent")}
        << 2 << "exclude each other";
    QTest::newRow("track garbage")
        << QStringList{QStringLiteral("track"), QStringLiteral("@GARBAGE@")} << 1
        << "garbage.bin: not a beltnav recording, and as CSV: header: missing column(s)";
    QTest::newRow("fit-k garbage")
        << QStringList{QStringLiteral("fit-k"), QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--distance"), QStringLiteral("10")}
        << 1 << "garbage.bin: not a beltnav recording, and as CSV: header: missing column(s)";
    QTest::newRow("calibrate a csv")
        << QStringList{QStringLiteral("calibrate"),
                       test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv"),
                       QStringLiteral("--out"), QStringLiteral("x.json")}
        << 1 << "not a beltnav recording";
    // Usage mistakes, each refused before anything is read or written.
    const QString sim = QStringLiteral("simulate"), out = QStringLiteral("--out");
    QTest::newRow("simulate nothing")
        << QStringList{sim, out, QStringLiteral("@OUT@")} << 2
        << "simulate needs exactly one SCENARIO (a scenario JSON file or one of: line, "
           "rectangle, six-poses)";
    QTest::newRow("simulate nowhere")
        << QStringList{sim, QStringLiteral("line")} << 2 << "simulate needs --out RECORDING";
    QTest::newRow("simulate unknown errors") << QStringList{sim,
                                                            QStringLiteral("line"),
                                                            out,
                                                            QStringLiteral("@OUT@"),
                                                            QStringLiteral("--errors"),
                                                            QStringLiteral("awful")}
                                             << 2 << "--errors must be perfect or typical";
    QTest::newRow("simulate bad seed") << QStringList{sim,
                                                      QStringLiteral("line"),
                                                      out,
                                                      QStringLiteral("@OUT@"),
                                                      QStringLiteral("--seed"),
                                                      QStringLiteral("abc")}
                                       << 2 << "--seed: 'abc' is not an unsigned integer";
    QTest::newRow("calibrate nothing")
        << QStringList{QStringLiteral("calibrate"), out, QStringLiteral("@OUT@")} << 2
        << "calibrate needs exactly one RECORDING";
    QTest::newRow("calibrate nowhere")
        << QStringList{QStringLiteral("calibrate"), missing} << 2 << "calibrate needs --out FILE";
    QTest::newRow("calibrate a table turning backwards")
        << QStringList{QStringLiteral("calibrate"),
                       missing,
                       out,
                       QStringLiteral("@OUT@"),
                       QStringLiteral("--table-rate"),
                       QStringLiteral("-90")}
        << 2 << "--table-rate must be positive (deg/s)";
    QTest::newRow("a flag given a value")
        << QStringList{QStringLiteral("fit-k"), missing, QStringLiteral("--distance"),
                       QStringLiteral("10"), QStringLiteral("--fixed=yes")}
        << 2 << "option --fixed takes no value";
    QTest::newRow("k and a profile")
        << QStringList{QStringLiteral("track"),     missing,
                       QStringLiteral("--k"),       QStringLiteral("0.45"),
                       QStringLiteral("--profile"), QStringLiteral("walker.json")}
        << 2 << "--k and --profile exclude each other";
    QTest::newRow("k zero") << QStringList{QStringLiteral("track"), missing, QStringLiteral("--k"),
                                           QStringLiteral("0")}
                            << 2 << "--k must be positive and at most";
    QTest::newRow("an empty output name")
        << QStringList{QStringLiteral("track"), QStringLiteral("@GARBAGE@"),
                       QStringLiteral("--json="), QStringLiteral("--csv"), QStringLiteral("@OUT@")}
        << 2 << "--json needs a file name";
}

void TestCli::badInputsFailClearly() {
    QFETCH(QStringList, args);
    QFETCH(int, code);
    QFETCH(QString, message);
    const QString garbage = path("garbage.bin");
    {
        QFile g(garbage);
        QVERIFY(g.open(QIODevice::WriteOnly));
        g.write("this is neither a recording\nnor,a,csv\n1,2\n");
    }
    args.replaceInStrings(QStringLiteral("@GARBAGE@"), garbage);
    const QString out = path("never-written.bnrec");
    args.replaceInStrings(QStringLiteral("@OUT@"), out);
    message.replace(QStringLiteral("@OUT@"), out);  // the expected message names it too
    const Run r = cli(args);
    QVERIFY2(!QFileInfo::exists(out), "a failed command left its output behind");
    QCOMPARE(r.code, code);
    QVERIFY2(r.err.contains(message.toUtf8()), r.err.constData());
    QVERIFY2(r.err.startsWith("beltnav-cli"), r.err.constData());
    QVERIFY(r.out.isEmpty());
    // An input that cannot be used is named once ("garbage.bin: garbage.bin: header" before).
    if (code == 1)
        QVERIFY2(r.err.count("garbage.bin") <= 1, r.err.constData());
}

// Results written to a full stdout fail the command, and a special file named as an output
// (a FIFO here, like /dev/null or /dev/stdout) is written into, not replaced by a plain file.
void TestCli::outputsGoWhereTheyAreSent() {
    const QString walk = path("outputs.bnrec");
    const Run sim =
        cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"), walk,
             QStringLiteral("--truth"), path("outputs.truth.json")});
    QCOMPARE(sim.code, 0);

    QProcess p;
    p.setStandardOutputFile(QStringLiteral("/dev/full"));
    p.start(QStringLiteral(BELTNAV_CLI), {QStringLiteral("track"), walk});
    QVERIFY(p.waitForFinished(60000));
    const QByteArray err = p.readAllStandardError();
    QCOMPARE(p.exitCode(), 1);
    QVERIFY2(err.contains("cannot write to standard output (No space left on device)"),
             err.constData());

    const QString fifo = path("result.pipe");
    const QByteArray native = QFile::encodeName(fifo);
    QCOMPARE(::mkfifo(native.constData(), 0600), 0);
    const int reader = ::open(native.constData(), O_RDONLY | O_NONBLOCK);
    QVERIFY(reader >= 0);
    const Run r = cli({QStringLiteral("track"), walk, QStringLiteral("--json"), fifo});
    QCOMPARE(r.code, 0);
    QByteArray got;
    char buffer[4096];
    for (ssize_t n; (n = ::read(reader, buffer, sizeof buffer)) > 0;)
        got.append(buffer, n);
    ::close(reader);
    struct stat st {};
    QCOMPARE(::stat(native.constData(), &st), 0);
    QVERIFY2(S_ISFIFO(st.st_mode), "the FIFO was replaced by a file");
    QCOMPARE(json(got).value(QStringLiteral("steps")).toArray().size(),
             jsonFile(path("outputs.truth.json")).value(QStringLiteral("steps")).toArray().size());

    // A directory named as one output is refused before any output is written: the recording
    // already there is not replaced by the new one.
    const QByteArray before = [&] {
        QFile f(walk);
        return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
    }();
    QVERIFY(!before.isEmpty());
    const Run dir = cli({QStringLiteral("simulate"), QStringLiteral("rectangle"),
                         QStringLiteral("--out"), walk, QStringLiteral("--truth"), dir_.path()});
    QCOMPARE(dir.code, 1);
    QVERIFY2(dir.err.contains("it is a directory"), dir.err.constData());
    QFile after(walk);
    QVERIFY(after.open(QIODevice::ReadOnly));
    QVERIFY(after.readAll() == before);

    // A recording that fails while it is written (here: a file size limit, as a full disk)
    // leaves the one already there as it was, and no part file.
    QProcess limited;
    limited.setProgram(QStringLiteral("/bin/sh"));
    limited.setArguments({QStringLiteral("-c"),
                          QStringLiteral("ulimit -f 64; trap '' XFSZ; "
                                         "exec \"$0\" \"$@\""),
                          QStringLiteral(BELTNAV_CLI), QStringLiteral("simulate"),
                          QStringLiteral("rectangle"), QStringLiteral("--out"), walk});
    limited.start();
    QVERIFY(limited.waitForFinished(60000));
    QCOMPARE(limited.exitCode(), 1);
    QFile kept(walk);
    QVERIFY(kept.open(QIODevice::ReadOnly));
    QVERIFY(kept.readAll() == before);
    QVERIFY(!QFileInfo::exists(walk + QStringLiteral(".part")));
    // A JSON result that fails the same way is named as the operator named it, not by the
    // part file it was written to first.
    const QString result = path("limited.json");
    limited.setArguments({QStringLiteral("-c"),
                          QStringLiteral("ulimit -f 1; trap '' XFSZ; exec \"$0\" \"$@\""),
                          QStringLiteral(BELTNAV_CLI), QStringLiteral("track"), walk,
                          QStringLiteral("--json"), result});
    limited.start();
    QVERIFY(limited.waitForFinished(60000));
    QCOMPARE(limited.exitCode(), 1);
    const QByteArray said = limited.readAllStandardError();
    QVERIFY2(said.contains(QFile::encodeName(result) + ": ") && !said.contains(".part"),
             said.constData());
    QVERIFY(!QFileInfo::exists(result));
    QVERIFY(!QFileInfo::exists(result + QStringLiteral(".part")));

    // An output named through a symlink is written through it, recording and JSON alike: the
    // link stays a link and the file it names is the new one (the recording replaced the link
    // with a plain file and left its target as it was).
    const QString real = path("real-walk.bnrec");
    const QString link = path("walk-link.bnrec");
    {
        QFile old(real);
        QVERIFY(old.open(QIODevice::WriteOnly));
        old.write("an older walk");
    }
    QVERIFY(QFile::link(real, link));
    const QString real_truth = path("real-walk.truth.json");
    const QString truth_link = path("walk-link.truth.json");
    QVERIFY(QFile::link(real_truth, truth_link));  // dangling until written
    const Run through = cli({QStringLiteral("simulate"), QStringLiteral("line"),
                             QStringLiteral("--out"), link, QStringLiteral("--truth"), truth_link});
    QVERIFY2(through.code == 0, through.err.constData());
    for (const QString& l : {link, truth_link})
        QVERIFY2(QFileInfo(l).isSymLink(), qPrintable(l));
    QFile now_real(real);
    QVERIFY(now_real.open(QIODevice::ReadOnly));
    QVERIFY(now_real.read(8) ==
            QByteArray(reinterpret_cast<const char*>(device::kRecordingMagic), 8));
    QVERIFY(QFileInfo(real_truth).isFile());
    QVERIFY(!QFileInfo::exists(link + QStringLiteral(".part")));
    QVERIFY(!QFileInfo::exists(real + QStringLiteral(".part")));
}

// A recording cut inside its header, or a calibration file that is not there: the one line
// names the file once ("x.bnrec: x.bnrec: truncated header" before), for track and calibrate.
// A file named like an option is reached after "--" (it used to be taken as an unknown option, and
// "--" itself as a file).
void TestCli::aDoubleDashEndsTheOptions() {
    QTemporaryDir here;
    QProcess p;
    p.setWorkingDirectory(here.path());
    p.start(QStringLiteral(BELTNAV_CLI),
            {QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"),
             QStringLiteral("--walk.bnrec"), QStringLiteral("--truth"), QStringLiteral("t.json")});
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(p.exitCode(), 0);
    QVERIFY(QFileInfo::exists(here.filePath(QStringLiteral("--walk.bnrec"))));

    p.start(QStringLiteral(BELTNAV_CLI),
            {QStringLiteral("track"), QStringLiteral("--json"), QStringLiteral("-"),
             QStringLiteral("--"), QStringLiteral("--walk.bnrec")});
    QVERIFY(p.waitForFinished(60000));
    const QByteArray err = p.readAllStandardError();
    QVERIFY2(p.exitCode() == 0, err.constData());
    const QJsonArray steps =
        json(p.readAllStandardOutput()).value(QStringLiteral("steps")).toArray();
    QVERIFY(!steps.isEmpty());
    QCOMPARE(steps.size(), jsonFile(here.filePath(QStringLiteral("t.json")))
                               .value(QStringLiteral("steps"))
                               .toArray()
                               .size());
    // Without "--" the name is an option, and unknown.
    p.start(QStringLiteral(BELTNAV_CLI), {QStringLiteral("track"), QStringLiteral("--walk.bnrec")});
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(p.exitCode(), 2);
    QVERIFY(p.readAllStandardError().contains("unknown option --walk.bnrec"));
}

void TestCli::aDamagedInputIsNamedOnce() {
    const QString walk = path("named-once.bnrec");
    const Run sim =
        cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"), walk});
    QVERIFY2(sim.code == 0, sim.err.constData());
    const QString cut = path("cut-header.bnrec");
    {
        QFile in(walk);
        QFile out(cut);
        QVERIFY(in.open(QIODevice::ReadOnly) && out.open(QIODevice::WriteOnly));
        out.write(in.read(100));
    }
    for (const QString& command : {QStringLiteral("track"), QStringLiteral("calibrate")}) {
        QStringList args{command, cut};
        if (command == QLatin1String("calibrate"))
            args << QStringLiteral("--out") << path("never.json");
        const Run r = cli(args);
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("truncated header") && r.err.count("cut-header.bnrec") == 1,
                 r.err.constData());
    }
    const QString missing = path("nothere.json");
    const Run r = cli({QStringLiteral("track"), walk, QStringLiteral("--calibration"), missing});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.startsWith("beltnav-cli track: calibration") && r.err.count("nothere.json") == 1,
             r.err.constData());
}

// Every file output given /dev/full (a disk with no room left) fails the command with status 1
// and one line that names the output once and says why. The CSV of samples was written by a
// plain stream that could leave a truncated file, and simulate and calibrate named the
// file twice ("/dev/full: cannot write /dev/full: ...").
void TestCli::aFullDiskFailsEveryOutput_data() {
    QTest::addColumn<QStringList>("args");
    const QString out = QStringLiteral("--out");
    const QString full = QStringLiteral("/dev/full");
    const QString walk = QStringLiteral("@WALK@");
    const QString sim = QStringLiteral("simulate");
    const QString line = QStringLiteral("line");
    const QString fresh = QStringLiteral("@FRESH@");
    QTest::newRow("simulate --out") << QStringList{sim, line, out, full};
    for (const char* option : {"--truth", "--calibration-out", "--samples-csv"})
        QTest::newRow(qPrintable(QStringLiteral("simulate ") + QLatin1String(option)))
            << QStringList{sim, line, out, fresh, QLatin1String(option), full};
    for (const char* option : {"--json", "--csv"})
        QTest::newRow(qPrintable(QStringLiteral("track ") + QLatin1String(option)))
            << QStringList{QStringLiteral("track"), walk, QLatin1String(option), full};
    QTest::newRow("track --csv, then --json")
        << QStringList{QStringLiteral("track"),  walk, QStringLiteral("--csv"), fresh,
                       QStringLiteral("--json"), full};
    QTest::newRow("fit-k --profile-out, then --json")
        << QStringList{QStringLiteral("fit-k"),         QStringLiteral("--distance"),
                       QStringLiteral("14.7"),          walk,
                       QStringLiteral("--profile-out"), fresh,
                       QStringLiteral("--json"),        full};
    for (const char* option : {"--json", "--profile-out"})
        QTest::newRow(qPrintable(QStringLiteral("fit-k ") + QLatin1String(option)))
            << QStringList{QStringLiteral("fit-k"), QStringLiteral("--distance"),
                           QStringLiteral("14.7"),  walk,
                           QLatin1String(option),   full};
    QTest::newRow("calibrate --out")
        << QStringList{QStringLiteral("calibrate"), QStringLiteral("@POSES@"), out, full};
    QTest::newRow("evaluate --json")
        << QStringList{QStringLiteral("evaluate"), QStringLiteral("@RESULT@"),
                       QStringLiteral("@TRUTH@"), QStringLiteral("--json"), full};
    QTest::newRow("import --out") << QStringList{QStringLiteral("import"), QStringLiteral("@CSV@"),
                                                 out, full};
    QTest::newRow("import --json") << QStringList{QStringLiteral("import"),
                                                  QStringLiteral("@CSV@"),
                                                  out,
                                                  fresh,
                                                  QStringLiteral("--json"),
                                                  full};
}

void TestCli::aFullDiskFailsEveryOutput() {
    QFETCH(QStringList, args);
    if (!QFileInfo(QStringLiteral("/dev/full")).exists())
        QSKIP("no /dev/full on this machine");
    // The inputs, made once for all rows.
    const QString walk = path("full-disk.bnrec");
    const QString truth = path("full-disk.truth.json");
    const QString csv = path("full-disk.csv");
    const QString result = path("full-disk.result.json");
    const QString poses = path("full-disk-poses.bnrec");
    if (!QFileInfo::exists(poses)) {
        const Run w =
            cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"), walk,
                 QStringLiteral("--truth"), truth, QStringLiteral("--samples-csv"), csv});
        QVERIFY2(w.code == 0, w.err.constData());
        const Run t = cli({QStringLiteral("track"), walk, QStringLiteral("--json"), result});
        QVERIFY2(t.code == 0, t.err.constData());
        const Run p = cli({QStringLiteral("simulate"), QStringLiteral("six-poses"),
                           QStringLiteral("--out"), poses});
        QVERIFY2(p.code == 0, p.err.constData());
    }
    args.replaceInStrings(QStringLiteral("@WALK@"), walk);
    args.replaceInStrings(QStringLiteral("@TRUTH@"), truth);
    args.replaceInStrings(QStringLiteral("@CSV@"), csv);
    args.replaceInStrings(QStringLiteral("@RESULT@"), result);
    args.replaceInStrings(QStringLiteral("@POSES@"), poses);
    // An output the command would write beside the full one: it fails as a whole, so the
    // file there before is kept as it was (it was replaced when its output came first).
    const QString fresh = path("full-disk-fresh.bnrec");
    {
        QFile f(fresh);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("kept");
    }
    args.replaceInStrings(QStringLiteral("@FRESH@"), fresh);
    const Run r = cli(args);
    QFile kept(fresh);
    QVERIFY(kept.open(QIODevice::ReadOnly));
    QCOMPARE(kept.readAll(), QByteArray("kept"));
    QVERIFY(!QFileInfo::exists(fresh + QStringLiteral(".part")));
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.startsWith("beltnav-cli " + args.front().toUtf8() + ": "), r.err.constData());
    QVERIFY2(r.err.contains("No space left on device"), r.err.constData());
    QVERIFY2(r.err.count("/dev/full") == 1, r.err.constData());
    QVERIFY(r.out.isEmpty());
}

// A module that resets mid-walk restarts its clock. Copy a simulated walk and restamp the
// second half as a module restarted from 0 µs would; spliced one period on, its time line is
// the original's, so `track` must find the same steps at the same times (the oracle is the
// untouched recording), and say that it spliced.
void TestCli::moduleResetIsSpliced() {
    const QString original = path("reset-original.bnrec");
    const Run sim =
        cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--out"), original,
             QStringLiteral("--truth"), path("reset.truth.json")});
    QVERIFY2(sim.code == 0, sim.err.constData());

    device::RecordingReader reader;
    QString err;
    QVERIFY2(reader.open(original, &err), qPrintable(err));
    const std::vector<device::RecordedFrame> frames = reader.readAll();
    const std::size_t samples = reader.diagnostics().sample_frames;
    QVERIFY(samples > 1000);
    const QString reset = path("reset-spliced.bnrec");
    device::RecordingWriter writer({.sync_to_disk = false});
    QVERIFY2(writer.open(reset, reader.header(), &err), qPrintable(err));
    std::size_t k = 0;
    std::uint64_t first_us = 0, before_us = 0, restart_us = 0;
    for (const auto& f : frames) {
        auto s = f.type == static_cast<std::uint8_t>(device::FrameType::Sample)
                     ? device::parseSample(f.frame())
                     : std::nullopt;
        if (!s) {
            QVERIFY(writer.appendFrame(f.bytes));
            continue;
        }
        if (k == 0)
            first_us = s->device_time_us;
        if (k + 1 == samples / 2)
            before_us = s->device_time_us;
        if (k == samples / 2)
            restart_us = s->device_time_us;  // this sample is the reset module's first, at 0
        if (k >= samples / 2) {
            s->device_time_us -= restart_us;
            s->sequence -= static_cast<std::uint32_t>(samples / 2);
        }
        QVERIFY(writer.appendMessage(*s));
        ++k;
    }
    writer.close();
    QVERIFY(restart_us > 1'000'000);
    // The splice puts the first sample after the reset one nominal period after the last one
    // before it; the simulated clock's own interval there may differ by a few microseconds,
    // and every later time by as much.
    const double reset_s = static_cast<double>(restart_us - first_us) * 1e-6;
    const double shift_s =
        1.0 / reader.header().sample_rate_hz - static_cast<double>(restart_us - before_us) * 1e-6;
    QVERIFY(std::abs(shift_s) < 1e-4);

    const Run a = trackJson(original);
    const Run b = trackJson(reset);
    QVERIFY2(a.code == 0, a.err.constData());
    QVERIFY2(b.code == 0, b.err.constData());
    QVERIFY2(!a.err.contains("clock went back"), a.err.constData());
    QVERIFY2(b.err.contains("clock went back 1 time(s)"), b.err.constData());
    const QJsonObject ja = json(a.out), jb = json(b.out);
    QCOMPARE(jb.value(QStringLiteral("input"))
                 .toObject()
                 .value(QStringLiteral("reader"))
                 .toObject()
                 .value(QStringLiteral("clock_splices"))
                 .toInt(),
             1);
    const QJsonArray sa = ja.value(QStringLiteral("steps")).toArray();
    const QJsonArray sb = jb.value(QStringLiteral("steps")).toArray();
    QVERIFY(sa.size() > 10);
    QCOMPARE(sb.size(), sa.size());
    for (qsizetype i = 0; i < sa.size(); ++i) {
        const double t = sa[i].toObject().value(QStringLiteral("t_s")).toDouble();
        BELTNAV_COMPARE_NEAR(sb[i].toObject().value(QStringLiteral("t_s")).toDouble(),
                             t >= reset_s ? t + shift_s : t, 1e-6);
    }
    BELTNAV_COMPARE_NEAR(jb.value(QStringLiteral("distance_m")).toDouble(),
                         ja.value(QStringLiteral("distance_m")).toDouble(), 1e-6);
}

// A recording whose module was set from 100 to 50 Hz between two walks (StopStreaming, SetRate,
// GetInfo, StartStreaming: the DeviceInfo that answers is recorded where it came). track follows
// the DeviceInfo: the second walk's steps are those of the same 50 Hz walk tracked alone, the
// oracle, and the change is listed in the input. Counted at the header's 100 Hz the 50 Hz
// walk's moving average is 0.2 s long, and its steps come out several percent short.
void TestCli::aRateChangeInARecordingIsFollowed() {
    auto simulate = [this](const QString& rate) {
        const QString name = QStringLiteral("setrate") + rate;
        return cli({QStringLiteral("simulate"), QStringLiteral("line"), QStringLiteral("--seed"),
                    QStringLiteral("2"), QStringLiteral("--rate"), rate, QStringLiteral("--out"),
                    dir_.filePath(name + QStringLiteral(".bnrec")),
                    QStringLiteral("--calibration-out"),
                    dir_.filePath(name + QStringLiteral(".cal.json"))});
    };
    for (const char* rate : {"100", "50"}) {
        const Run r = simulate(QLatin1String(rate));
        QVERIFY2(r.code == 0, r.err.constData());
    }
    QString err;
    device::RecordingReader fast, slow;
    QVERIFY2(fast.open(path("setrate100.bnrec"), &err), qPrintable(err));
    QVERIFY2(slow.open(path("setrate50.bnrec"), &err), qPrintable(err));
    QCOMPARE(fast.header().sample_rate_hz, 100.0);
    QCOMPARE(slow.header().sample_rate_hz, 50.0);

    const QString joined = path("setrate-joined.bnrec");
    device::RecordingWriter writer({.sync_to_disk = false});
    QVERIFY2(writer.open(joined, fast.header(), &err), qPrintable(err));
    std::uint32_t next_sequence = 0;
    std::uint64_t next_us = 0;
    double last_fast_s = 0.0;
    std::optional<std::uint64_t> first_us;
    const std::vector<device::RecordedFrame> fast_frames = fast.readAll();
    for (const auto& f : fast_frames) {
        QVERIFY(writer.appendFrame(f.bytes));
        if (const auto s = f.type == static_cast<std::uint8_t>(device::FrameType::Sample)
                               ? device::parseSample(f.frame())
                               : std::nullopt) {
            if (!first_us)
                first_us = s->device_time_us;
            last_fast_s = static_cast<double>(s->device_time_us - *first_us) * 1e-6;
            next_sequence = s->sequence + 1;
            next_us = s->device_time_us + 20'000;  // one period at the new rate
        }
    }
    device::DeviceInfo info;  // the module's answer to the GetInfo after SetRate 50
    info.sample_rate_hz = 50;
    QVERIFY(writer.appendMessage(info));
    std::optional<device::SampleFrame> first_slow;
    for (const auto& f : slow.readAll()) {
        auto s = f.type == static_cast<std::uint8_t>(device::FrameType::Sample)
                     ? device::parseSample(f.frame())
                     : std::nullopt;
        if (!s)
            continue;
        if (!first_slow)
            first_slow = s;
        s->sequence = next_sequence + (s->sequence - first_slow->sequence);
        s->device_time_us = next_us + (s->device_time_us - first_slow->device_time_us);
        QVERIFY(writer.appendMessage(*s));
    }
    writer.close();
    QVERIFY(last_fast_s > 10.0);

    auto track = [this](const QString& input) {
        return cli({QStringLiteral("track"), input, QStringLiteral("--calibration"),
                    path("setrate100.cal.json"), QStringLiteral("--json"), QStringLiteral("-")});
    };
    const Run alone = track(path("setrate50.bnrec"));
    const Run both = track(joined);
    QVERIFY2(alone.code == 0, alone.err.constData());
    QVERIFY2(both.code == 0, both.err.constData());
    const QJsonObject ja = json(alone.out), jb = json(both.out);
    const QJsonArray changes = jb.value(QStringLiteral("input"))
                                   .toObject()
                                   .value(QStringLiteral("sample_rate_changes"))
                                   .toArray();
    QCOMPARE(changes.size(), 1);
    BELTNAV_COMPARE_NEAR(changes[0].toObject().value(QStringLiteral("t_s")).toDouble(), last_fast_s,
                         1e-6);
    QCOMPARE(changes[0].toObject().value(QStringLiteral("sample_rate_hz")).toDouble(), 50.0);
    QVERIFY(ja.value(QStringLiteral("input"))
                .toObject()
                .value(QStringLiteral("sample_rate_changes"))
                .toArray()
                .isEmpty());

    // A header that gives no rate (a recording begun before the module's DeviceInfo came):
    // the DeviceInfo then read makes the measured rate known, and is no change.
    device::RecordingHeader unknown = fast.header();
    unknown.sample_rate_hz = 0.0;
    const QString late = path("setrate-late-info.bnrec");
    device::RecordingWriter late_writer({.sync_to_disk = false});
    QVERIFY2(late_writer.open(late, unknown, &err), qPrintable(err));
    device::DeviceInfo at_100;
    at_100.sample_rate_hz = 100;
    QVERIFY(late_writer.appendMessage(at_100));
    for (const auto& f : fast_frames)
        QVERIFY(late_writer.appendFrame(f.bytes));
    late_writer.close();
    const Run known = track(late);
    QVERIFY2(known.code == 0, known.err.constData());
    const QJsonObject jk = json(known.out).value(QStringLiteral("input")).toObject();
    QCOMPARE(jk.value(QStringLiteral("sample_rate_source")).toString(), QStringLiteral("measured"));
    QVERIFY(jk.value(QStringLiteral("sample_rate_changes")).toArray().isEmpty());

    const QJsonArray slow_steps = ja.value(QStringLiteral("steps")).toArray();
    double slow_m = 0.0;
    for (const auto& s : slow_steps)
        slow_m += s.toObject().value(QStringLiteral("length_m")).toDouble();
    QVERIFY(slow_steps.size() > 10);
    int after = 0;
    double after_m = 0.0;
    for (const auto& s : jb.value(QStringLiteral("steps")).toArray()) {
        if (s.toObject().value(QStringLiteral("t_s")).toDouble() <= last_fast_s)
            continue;
        ++after;
        after_m += s.toObject().value(QStringLiteral("length_m")).toDouble();
    }
    QCOMPARE(after, static_cast<int>(slow_steps.size()));
    QVERIFY2(
        std::abs(after_m - slow_m) < 0.005 * slow_m,
        qPrintable(QStringLiteral("%1 m after the change, %2 m alone").arg(after_m).arg(slow_m)));
}

// One sample of a walk recorded with a time its sequence number rules out (a damaged frame
// that passed its CRC, written to the recording as it came): track skips it, says so, and finds
// the walk's steps at their times, the untouched recording being the oracle.
void TestCli::aDamagedTimeIsSkipped() {
    const QString original = path("reset-original.bnrec");  // from moduleResetIsSpliced
    device::RecordingReader reader;
    QString err;
    QVERIFY2(reader.open(original, &err), qPrintable(err));
    const std::vector<device::RecordedFrame> frames = reader.readAll();
    const QString damaged = path("damaged-time.bnrec");
    device::RecordingWriter writer({.sync_to_disk = false});
    QVERIFY2(writer.open(damaged, reader.header(), &err), qPrintable(err));
    std::size_t k = 0;
    for (const auto& f : frames) {
        auto s = f.type == static_cast<std::uint8_t>(device::FrameType::Sample)
                     ? device::parseSample(f.frame())
                     : std::nullopt;
        if (s && k++ == 1000)
            s->device_time_us = 430'000'000'000'000'000ull;
        QVERIFY(s ? writer.appendMessage(*s) : writer.appendFrame(f.bytes));
    }
    writer.close();
    const Run a = trackJson(original);
    const Run b = trackJson(damaged);
    QVERIFY2(a.code == 0 && b.code == 0, b.err.constData());
    QVERIFY2(b.err.contains("1 sample(s) skipped"), b.err.constData());
    const QJsonObject ja = json(a.out), jb = json(b.out);
    const QJsonObject reader_b =
        jb.value(QStringLiteral("input")).toObject().value(QStringLiteral("reader")).toObject();
    QCOMPARE(reader_b.value(QStringLiteral("implausible_samples")).toInt(), 1);
    QCOMPARE(reader_b.value(QStringLiteral("clock_splices")).toInt(), 0);
    const QJsonArray sa = ja.value(QStringLiteral("steps")).toArray();
    const QJsonArray sb = jb.value(QStringLiteral("steps")).toArray();
    QVERIFY(sa.size() > 10);
    QCOMPARE(sb.size(), sa.size());
    for (qsizetype i = 0; i < sa.size(); ++i)
        BELTNAV_COMPARE_NEAR(sb[i].toObject().value(QStringLiteral("t_s")).toDouble(),
                             sa[i].toObject().value(QStringLiteral("t_s")).toDouble(), 0.02);
    QVERIFY2(!a.err.contains("damaged"), a.err.constData());

    // The same walk cut mid-frame (a full disk, a pulled stick): tracked as far as it goes,
    // and stderr says what was lost, not only the JSON.
    QFile whole(original);
    QVERIFY(whole.open(QIODevice::ReadOnly));
    const QByteArray bytes = whole.readAll();
    const QString cut = path("cut.bnrec");
    {
        QFile f(cut);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(bytes.left(bytes.size() * 2 / 3 + 7));
    }
    const Run c = trackJson(cut);
    QVERIFY2(c.code == 0, c.err.constData());
    // A warning names its command, as an error line does.
    QVERIFY2(c.err.startsWith("beltnav-cli track: cut.bnrec: damaged recording:") &&
                 c.err.contains("truncated tail"),
             c.err.constData());
    const qsizetype found = json(c.out).value(QStringLiteral("steps")).toArray().size();
    QVERIFY2(found > 0 && found < sa.size(), qPrintable(QString::number(found)));
}

// A CSV whose logger wrote two lines twice (a time that goes back is refused by the CSV reader;
// a repeated one is read): track skips the samples whose time is not after the one before, says
// so on stderr and in the JSON, and finds the same steps as on the untouched file, the oracle.
void TestCli::repeatedCsvTimesAreSkipped() {
    QFile in(test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    QList<QByteArray> lines = in.readAll().split('\n');
    QVERIFY(lines.size() > 1200);
    lines.insert(801, lines[800]);    // a repeated line
    lines.insert(1001, lines[1000]);  // and another, during the walk
    const QString damaged = writeLines("repeated-times.csv", lines);
    QVERIFY(!damaged.isEmpty());
    const Run a = trackJson(in.fileName());
    const Run b = trackJson(damaged);
    QVERIFY2(a.code == 0 && b.code == 0, b.err.constData());
    QVERIFY2(b.err.startsWith("beltnav-cli track: repeated-times.csv: 2 sample(s) skipped"),
             b.err.constData());
    QVERIFY2(!a.err.contains("skipped"), a.err.constData());
    const QJsonObject ja = json(a.out), jb = json(b.out);
    const QJsonObject skipped = jb.value(QStringLiteral("diagnostics"))
                                    .toObject()
                                    .value(QStringLiteral("skipped_samples"))
                                    .toObject();
    QCOMPARE(skipped.value(QStringLiteral("out_of_order")).toInt(), 2);
    QCOMPARE(skipped.value(QStringLiteral("non_finite")).toInt(), 0);
    const QJsonArray sa = ja.value(QStringLiteral("steps")).toArray();
    const QJsonArray sb = jb.value(QStringLiteral("steps")).toArray();
    QVERIFY(sa.size() >= 8);
    QCOMPARE(sb, sa);
}

// A CSV line garbled into a finite but impossible reading (1e20 m/s² in the middle of the
// walk): track skips it, says so on stderr and in the JSON, and finds the steps of the
// untouched file, the oracle. Before, the step detector stayed silent for 40 s after it.
void TestCli::garbledCsvReadingIsSkipped() {
    QFile in(test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    QList<QByteArray> lines = in.readAll().split('\n');
    QVERIFY(lines.size() > 1200);
    QList<QByteArray> fields = lines[1000].split(',');
    QCOMPARE(fields.size(), 7);
    fields[1] = "1e20";
    lines[1000] = fields.join(',');
    const QString damaged = writeLines("garbled.csv", lines);
    QVERIFY(!damaged.isEmpty());
    const Run a = trackJson(in.fileName());
    const Run b = trackJson(damaged);
    QVERIFY2(a.code == 0 && b.code == 0, b.err.constData());
    QVERIFY2(b.err.startsWith("beltnav-cli track: garbled.csv: 1 sample(s) skipped: 0 not "
                              "finite, 1 beyond 1000 m/s² or 100 rad/s"),
             b.err.constData());
    const QJsonObject jb = json(b.out);
    const QJsonObject skipped = jb.value(QStringLiteral("diagnostics"))
                                    .toObject()
                                    .value(QStringLiteral("skipped_samples"))
                                    .toObject();
    QCOMPARE(skipped.value(QStringLiteral("implausible")).toInt(), 1);
    QCOMPARE(skipped.value(QStringLiteral("non_finite")).toInt(), 0);
    const QJsonArray sa = json(a.out).value(QStringLiteral("steps")).toArray();
    const QJsonArray sb = jb.value(QStringLiteral("steps")).toArray();
    QVERIFY(sa.size() >= 8);
    QCOMPARE(sb.size(), sa.size());
    for (qsizetype i = 0; i < sa.size(); ++i) {
        const double ta = sa[i].toObject().value(QStringLiteral("t_s")).toDouble();
        const double tb = sb[i].toObject().value(QStringLiteral("t_s")).toDouble();
        QVERIFY2(std::abs(ta - tb) < 0.02, qPrintable(QString::number(i)));
    }
}

// A CSV with 1.2 s of the walk missing (lines 700-819: 6.99-8.18 s), as a dropped link leaves
// it: track says so on stderr and in the JSON, with the hole's length from the times on either
// side (6.98 s and 8.19 s); the untouched file has none.
void TestCli::timeGapsAreReported() {
    QFile in(test::mobgapDir() + QStringLiteral("/HA001_Test5_Trial1.csv"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    QList<QByteArray> lines = in.readAll().split('\n');
    QVERIFY(lines[699].startsWith("6.98,") && lines[820].startsWith("8.19,"));
    lines.erase(lines.begin() + 700, lines.begin() + 820);
    const QString holed = writeLines("holed.csv", lines);
    QVERIFY(!holed.isEmpty());
    const Run a = trackJson(in.fileName());
    const Run b = trackJson(holed);
    QVERIFY2(a.code == 0 && b.code == 0, b.err.constData());
    QVERIFY2(b.err.startsWith("beltnav-cli track: holed.csv: 1 gap(s) in the samples longer than "
                              "0.5 s (1.21 s in all, the longest 1.21 s)"),
             b.err.constData());
    QVERIFY2(!a.err.contains("gap"), a.err.constData());
    const auto gaps = [](const Run& r) {
        return json(r.out)
            .value(QStringLiteral("diagnostics"))
            .toObject()
            .value(QStringLiteral("time_gaps"))
            .toObject();
    };
    QCOMPARE(gaps(a).value(QStringLiteral("count")).toInt(), 0);
    QCOMPARE(gaps(b).value(QStringLiteral("count")).toInt(), 1);
    QCOMPARE(gaps(b).value(QStringLiteral("total_s")).toDouble(), 8.19 - 6.98);
    QCOMPARE(gaps(b).value(QStringLiteral("longest_s")).toDouble(), 8.19 - 6.98);
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
