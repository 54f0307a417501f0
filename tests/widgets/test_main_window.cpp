// The workstation's main window: the calibrate page and the connection dock are there, the
// menu actions carry their shortcuts, the status bar follows the virtual link, the window
// opens at 1280×800 and keeps its state; a screenshot of the whole window is saved. Export
// Calibration, driven through its file dialog, asks before it writes a calibration that failed
// its checks; Import Calibration of a bad file warns and keeps the calibration; Help opens the
// user guide; a long status message ends in "…".
#include <QAction>
#include <QApplication>
#include <QDesktopServices>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHelpEvent>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolTip>
#include <QUrl>
#include <utility>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/eliding_label.h"
#include "beltnav/widgets/main_window.h"
#include "dialog_operator.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;

class TestMainWindow : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { beltnav::test::startWithAFreshProfile(); }
    void opensOnTheVirtualModule();
    void actionsHaveShortcuts();
    void keepsWindowState();
    void exportingAFailedCalibrationAsks();
    void aLongMessageEndsInAnEllipsis();
    void importingABadFileThroughTheMenuKeepsTheCalibration();
    void helpOpensTheUserGuide();
    void aCalibrationThatCannotBeKeptSaysSo();

  public slots:
    /// Stands in for the desktop's file opener (QDesktopServices), for helpOpensTheUserGuide.
    void openFileUrl(const QUrl& url) { opened_ << url; }

  private:
    QList<QUrl> opened_;
};

void TestMainWindow::opensOnTheVirtualModule() {
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    QCOMPARE(ws.window()->size(), QSize(1280, 800));
    QCOMPARE(ws.transport()->kind(), QStringLiteral("virtual"));
    QVERIFY(ws.calibrationWizard());
    QCOMPARE(ws.window()->pages()->tabText(ws.calibrationPageIndex()), QStringLiteral("Calibrate"));
    auto* dock = ws.window()->findChild<QDockWidget*>(QStringLiteral("connectionDock"));
    QVERIFY(dock);
    QVERIFY(dock->widget() == ws.connectionPanel());
    // The status bar reports the open link and its measured rate (the module runs at 100 Hz).
    auto* status = ws.window()->findChild<QLabel*>(QStringLiteral("linkStatus"));
    QVERIFY(status);
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->health().rate_arrival_hz > 80.0, 10000);
    QTRY_VERIFY_WITH_TIMEOUT(status->text().contains(QStringLiteral("Hz")), 5000);
    QVERIFY(status->text().startsWith(QStringLiteral("Virtual belt module")));
    QVERIFY(ws.link()->deviceInfo().has_value());
    QVERIFY(ws.saveScreenshot(test::testOutputDir() + QStringLiteral("/main-window.png")));
    // The window can be made as small as a small laptop's screen is wide.
    const QSize smallest = ws.window()->minimumSizeHint().expandedTo(ws.window()->minimumSize());
    qInfo("smallest window: %d x %d", smallest.width(), smallest.height());

    QVERIFY2(smallest.width() <= 1024, qPrintable(QString::number(smallest.width())));
    // And as short as a 1366 x 768 screen with a title bar and a panel, the first run's
    // welcome banner included.
    ws.showWelcome();
    const QSize first_run = ws.window()->minimumSizeHint().expandedTo(ws.window()->minimumSize());
    qInfo("smallest window with the welcome: %d x %d", first_run.width(), first_run.height());
    QVERIFY2(first_run.height() <= 700, qPrintable(QString::number(first_run.height())));
    QVERIFY2(first_run.width() <= 1024, qPrintable(QString::number(first_run.width())));
}

void TestMainWindow::actionsHaveShortcuts() {
    app::Workstation ws(app::Workstation::Options{});
    const auto& a = ws.window()->actions();
    for (QAction* action : {a.open_recording, a.import_calibration, a.export_calibration, a.connect,
                            a.disconnect, a.use_virtual, a.quit})
        QVERIFY2(!action->shortcut().isEmpty(), qPrintable(action->objectName()));
    // Disconnect through the menu action closes the link; Use Virtual Module opens it again.
    QVERIFY(a.disconnect->isEnabled());
    a.disconnect->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Closed, 2000);
    // Nothing is left to disconnect: the menu says so as the panel's button does.
    QVERIFY(!a.disconnect->isEnabled());
    QVERIFY(!ws.connectionPanel()->disconnectButton()->isEnabled());
    a.use_virtual->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 2000);
    QVERIFY(a.disconnect->isEnabled());
}

void TestMainWindow::keepsWindowState() {
    {
        app::Workstation ws(app::Workstation::Options{});
        ws.show();
        ws.window()->resize(1300, 760);
        ws.window()->close();
    }
    app::Workstation again(app::Workstation::Options{});
    again.show();
    QCOMPARE(again.window()->size(), QSize(1300, 760));
    QSettings().clear();
}

// With no wizard result the calibration in effect is exported, no question asked. A wizard
// result that failed its checks (here: computed with nothing captured, so no six-pose fit)
// is exported only after a question that names the failure: No writes nothing, Yes writes the
// file, marked "fail", and its report beside it.
void TestMainWindow::exportingAFailedCalibrationAsks() {
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    QTemporaryDir dir;
    QAction* export_action = ws.window()->actions().export_calibration;
    QString error;
    {
        const QString path = dir.filePath(QStringLiteral("in-effect.json"));
        test::DialogOperator op(path, QMessageBox::No);
        export_action->trigger();
        QCOMPARE(op.file_dialogs, 1);
        QVERIFY2(op.asked.isEmpty(), qPrintable(op.asked.join(u'|')));
        const auto back = device::readCalibrationFile(path, &error);
        QVERIFY2(back, qPrintable(error));
        QVERIFY(back->calibration == ws.calibration());
    }

    widgets::CalibrationWizard* wizard = ws.calibrationWizard();
    wizard->computeResults();
    QVERIFY(wizard->solution());
    QVERIFY(wizard->solution()->verdict == device::Verdict::Fail);
    const QString reason = QString::fromStdString(wizard->solution()->verdict_reason);
    QVERIFY(!reason.isEmpty());
    const QString path = dir.filePath(QStringLiteral("failed.json"));
    const QString report = dir.filePath(QStringLiteral("failed-report.pdf"));
    {
        test::DialogOperator op(path, QMessageBox::No);
        export_action->trigger();
        QCOMPARE(op.file_dialogs, 1);
        QCOMPARE(op.asked.size(), 1);
        QVERIFY2(op.asked.front().contains(QStringLiteral("FAILED")) &&
                     op.asked.front().contains(reason),
                 qPrintable(op.asked.front()));
        QVERIFY(!QFileInfo::exists(path));
        QVERIFY(!QFileInfo::exists(report));
    }
    {
        test::DialogOperator op(path, QMessageBox::Yes);
        export_action->trigger();
        QCOMPARE(op.asked.size(), 1);
        const auto back = device::readCalibrationFile(path, &error);
        QVERIFY2(back, qPrintable(error));
        QCOMPARE(back->quality.verdict, QStringLiteral("fail"));
        QVERIFY(back->calibration == wizard->solution()->calibration);
        QVERIFY(QFileInfo(report).size() > 0);
    }
}

// The status bar's message is often longer than the room beside the link status. It is cut at
// the right with "…" (not mid-glyph under the link status), the whole message stays its text
// and is its tooltip; a short message is shown whole, with no tooltip.
void TestMainWindow::aLongMessageEndsInAnEllipsis() {
    widgets::MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.setLinkStatus(QStringLiteral("Virtual belt module (fast) · 2920 Hz · lost 192 (192 in "
                                        "the last 10 s)"),
                         device::LinkQuality::kDegraded);
    const QString message = QStringLiteral(
        "−Z up: 1.7 mg off 1 g, 3.38 °/s at rest (over 2 °/s), at 60.0 °C: outside the 22.4 to "
        "35.0 °C the calibration was made over. Verify within that range, or repeat the "
        "temperature step over the range the module works in.");
    QApplication::processEvents();
    const int min_width = window.minimumSizeHint().width();
    window.setActivity(message);
    QApplication::processEvents();
    // However long the message, it does not make the window wider at its smallest.
    QCOMPARE(window.minimumSizeHint().width(), min_width);
    auto* activity = window.findChild<widgets::ElidingLabel*>(QStringLiteral("activityStatus"));
    const auto* link = window.findChild<QLabel*>(QStringLiteral("linkStatus"));
    QVERIFY(activity && link);
    QCOMPARE(activity->text(), message);
    // The link status keeps its whole width, and the message ends before it.
    QVERIFY2(
        link->width() >= link->sizeHint().width(),
        qPrintable(QStringLiteral("%1 < %2").arg(link->width()).arg(link->sizeHint().width())));
    QVERIFY(activity->geometry().right() < link->geometry().left());
    QVERIFY(activity->isElided());
    const QString shown = activity->shownText();
    QVERIFY2(shown.endsWith(QStringLiteral("…")), qPrintable(shown));
    QVERIFY2(message.startsWith(shown.chopped(1)), qPrintable(shown));
    QVERIFY(shown.size() > 20);
    QVERIFY(activity->fontMetrics().horizontalAdvance(shown) <= activity->contentsRect().width());
    {
        QHelpEvent tip(QEvent::ToolTip, QPoint(5, 5), activity->mapToGlobal(QPoint(5, 5)));
        QApplication::sendEvent(activity, &tip);
        QCOMPARE(QToolTip::text(), message);
        QToolTip::hideText();
    }
    window.grab().save(test::testOutputDir() + QStringLiteral("/status_bar_long_message.png"));
    const QString brief = QStringLiteral("Rate step 6 captured.");
    window.setActivity(brief);
    QApplication::processEvents();
    QVERIFY(!activity->isElided());
    QCOMPARE(activity->shownText(), brief);
}

// A calibration set while its settings file cannot be written (a file-size limit of one byte
// stands in for the full disk) is in effect, and the status line says it was not kept: the
// file still holds the one before, which a start would take. Once the disk has room again it
// is written, and nothing is said.
void TestMainWindow::aCalibrationThatCannotBeKeptSaysSo() {
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    const auto stored = [] {
        return QSettings().value(QStringLiteral("calibration/current")).toByteArray();
    };
    device::CalibrationFile before;
    before.calibration.accel_bias_mps2 = core::Vec3(0.01, 0.02, 0.03);
    ws.setCalibrationFile(before);
    QVERIFY(stored().contains("0.03"));
    const QString settings_file = QSettings().fileName();
    const auto on_disk = [&settings_file] {
        QFile f(settings_file);
        return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
    };
    auto* activity =
        ws.window()->findChild<widgets::ElidingLabel*>(QStringLiteral("activityStatus"));
    QVERIFY(activity);
    QVERIFY2(!activity->text().contains(QStringLiteral("could not be kept")),
             qPrintable(activity->text()));

    device::CalibrationFile next = before;
    next.calibration.accel_bias_mps2 = core::Vec3(0.07, 0.08, 0.09);
    test::underFileSizeLimit(1, [&] {
        ws.setCalibrationFile(next);
        return true;
    });
    QCOMPARE(ws.calibrationFile().calibration.accel_bias_mps2, next.calibration.accel_bias_mps2);
    QVERIFY2(activity->text().startsWith(QStringLiteral(
                 "The calibration is in effect, but it could not be kept for the next start: ")),
             qPrintable(activity->text()));
    QVERIFY2(activity->text().contains(settings_file), qPrintable(activity->text()));
    // The file, as a start now would read it, still holds the one before (read directly: a
    // QSettings would write what is pending as it goes).
    QVERIFY(on_disk().contains("0.03") && !on_disk().contains("0.09"));

    // Qt keeps what it could not write and writes it at the next chance: the next
    // calibration set, or any setting saved (the window's state when it closes).
    ws.window()->setActivity(QString());
    ws.setCalibrationFile(next);
    QVERIFY(stored().contains("0.09") && on_disk().contains("0.09"));
    QVERIFY2(!activity->text().contains(QStringLiteral("could not be kept")),
             qPrintable(activity->text()));
}

// Import Calibration from the menu, driven through its file dialog, with a file from the
// bad-file corpus: a warning names the file and the reason and says the calibration is
// unchanged, and it is; the good file of the corpus then imports.
void TestMainWindow::importingABadFileThroughTheMenuKeepsTheCalibration() {
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    device::CalibrationFile mine;
    mine.calibration.accel_bias_mps2 = core::Vec3(0.05, -0.02, 0.11);
    mine.device_serial = 0x5EB17000;
    ws.setCalibrationFile(mine);
    const QString corpus = test::testDataDir() + QStringLiteral("/calibration/");
    QAction* import_action = ws.window()->actions().import_calibration;
    {
        test::DialogOperator op(corpus + QStringLiteral("malformed_truncated.json"),
                                QMessageBox::Ok);
        import_action->trigger();
        QCOMPARE(op.file_dialogs, 1);
        QCOMPARE(op.asked.size(), 1);
        QVERIFY2(op.asked.front().startsWith(QStringLiteral("malformed_truncated.json was not "
                                                            "imported: ")) &&
                     op.asked.front().contains(QStringLiteral("invalid JSON at byte")) &&
                     op.asked.front().endsWith(QStringLiteral("The current calibration is "
                                                              "unchanged.")),
                 qPrintable(op.asked.front()));
    }
    QVERIFY(ws.calibration() == mine.calibration);
    {
        test::DialogOperator op(corpus + QStringLiteral("good.json"), QMessageBox::Ok);
        import_action->trigger();
        QVERIFY2(op.asked.isEmpty(), qPrintable(op.asked.join(u'|')));
    }
    QString error;
    const auto good = device::readCalibrationFile(corpus + QStringLiteral("good.json"), &error);
    QVERIFY2(good, qPrintable(error));
    QVERIFY(ws.calibration() == good->calibration);
}

// Help ▸ User Guide hands the guide (the source tree's here, the installed one in a package)
// to the desktop's opener and says which file it opened.
void TestMainWindow::helpOpensTheUserGuide() {
    QDesktopServices::setUrlHandler(QStringLiteral("file"), this, "openFileUrl");
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    opened_.clear();
    ws.window()->actions().user_guide->trigger();
    QDesktopServices::unsetUrlHandler(QStringLiteral("file"));
    QCOMPARE(opened_.size(), 1);
    const QString path = opened_.front().toLocalFile();
    QVERIFY2(path.endsWith(QStringLiteral("/user-guide.md")) && QFileInfo::exists(path),
             qPrintable(path));
    QFile guide(path);
    QVERIFY(guide.open(QIODevice::ReadOnly));
    QVERIFY(guide.readLine().startsWith("# beltnav user guide"));
    auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
    QCOMPARE(activity->text(), QStringLiteral("User guide: ") + QDir::toNativeSeparators(path));
}

QTEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
