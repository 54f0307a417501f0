// The workstation's main window: the calibrate page and the connection dock are there, the
// menu actions carry their shortcuts, the status bar follows the virtual link, the window
// opens at 1280×800 and keeps its state; a screenshot of the whole window is saved.
#include <QAction>
#include <QDockWidget>
#include <QLabel>
#include <QSettings>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTest>

#include "beltnav/device/device_link.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/main_window.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;

class TestMainWindow : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
    }
    void opensOnTheVirtualModule();
    void actionsHaveShortcuts();
    void keepsWindowState();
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
}

void TestMainWindow::actionsHaveShortcuts() {
    app::Workstation ws(app::Workstation::Options{});
    const auto& a = ws.window()->actions();
    for (QAction* action : {a.open_recording, a.import_calibration, a.export_calibration, a.connect,
                            a.disconnect, a.use_virtual, a.quit})
        QVERIFY2(!action->shortcut().isEmpty(), qPrintable(action->objectName()));
    // Disconnect through the menu action closes the link; Use Virtual Module opens it again.
    a.disconnect->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Closed, 2000);
    a.use_virtual->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 2000);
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

QTEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
