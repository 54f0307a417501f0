// The connection dock: the virtual module preselected with no hardware, serial ports listed
// with their descriptions, a typed path honoured, a bad path shown as failed and remembered,
// and the live link health following the virtual module (rate, frames, last frame age); a
// command the module refuses is announced.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTimeZone>
#include <QTimer>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"
#include "beltnav/device/serial_number.h"
#include "beltnav/device/virtual_transport.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/connection_panel.h"
#include "beltnav/widgets/link_health_view.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/walk_page.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;
using widgets::ConnectionPanel;

class TestConnectionPanel : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { beltnav::test::startWithAFreshProfile(); }
    void listsVirtualFirstThenPorts();
    void typedPathIsTaken();
    void healthFollowsTheLink();
    void badPathFailsAndIsRemembered();
    void calibrationIsCheckedAgainstTheModule();
    void connectButtonSaysWhatItWillDo();
    void aRefusedCommandIsAnnounced();
    void theSampleRateIsChosenInTheDock();
    void leavingTheModuleDuringAWalkAsks();
    void anotherNameOfThePortInUseAsksNothing();
    void anotherModuleOnTheLinkEndsTheWalk();
};

// Connect stays useful while a link is open, and says what it does then: "Reconnect" on the
// open port, "Switch" when another port is selected, "Connect" once no link is open.
void TestConnectionPanel::connectButtonSaysWhatItWillDo() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    ConnectionPanel* panel = ws.connectionPanel();
    QPushButton* button = panel->connectButton();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 5000);
    QTRY_COMPARE_WITH_TIMEOUT(button->text(), QStringLiteral("Reconnect"), 2000);
    panel->setSelectedPort(QStringLiteral("/nonexistent/ttyBELT"));
    QCOMPARE(button->text(), QStringLiteral("Switch"));
    panel->setSelectedPort(ConnectionPanel::virtualPort());
    QCOMPARE(button->text(), QStringLiteral("Reconnect"));
    panel->setSelectedPort(QStringLiteral("/nonexistent/ttyBELT"));
    QTest::mouseClick(button, Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Failed, 3000);
    QTRY_COMPARE_WITH_TIMEOUT(button->text(), QStringLiteral("Connect"), 2000);
    auto* problem = panel->findChild<QLabel*>(QStringLiteral("connectionProblem"));
    QVERIFY(problem);
    QTRY_VERIFY_WITH_TIMEOUT(problem->isVisible(), 2000);  // why it failed (badPath… checks what)
    panel->setSelectedPort(ConnectionPanel::virtualPort());
    QCOMPARE(button->text(), QStringLiteral("Connect"));
    QTest::mouseClick(button, Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(button->text(), QStringLiteral("Reconnect"), 5000);
    QTRY_VERIFY_WITH_TIMEOUT(!problem->isVisible(), 2000);  // open again: the line goes
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(button->text(), QStringLiteral("Connect"), 2000);
    QSettings().clear();
}

void TestConnectionPanel::listsVirtualFirstThenPorts() {
    ConnectionPanel panel;
    panel.setPorts({{QStringLiteral("/dev/rfcomm0"), QStringLiteral("Bluetooth rfcomm"), false},
                    {QStringLiteral("/dev/ttyUSB0"), QStringLiteral("CP2102 USB to UART"), true}});
    QCOMPARE(panel.portCombo()->count(), 3);
    QCOMPARE(panel.selectedPort(), ConnectionPanel::virtualPort());
    QVERIFY(panel.portCombo()->itemText(1).contains(QStringLiteral("Bluetooth rfcomm")));
    panel.portCombo()->setCurrentIndex(2);
    QCOMPARE(panel.selectedPort(), QStringLiteral("/dev/ttyUSB0"));
    // A rescan keeps the choice.
    panel.setPorts({{QStringLiteral("/dev/ttyUSB0"), QStringLiteral("CP2102"), true}});
    QCOMPARE(panel.selectedPort(), QStringLiteral("/dev/ttyUSB0"));
}

void TestConnectionPanel::typedPathIsTaken() {
    ConnectionPanel panel;
    QSignalSpy spy(&panel, &ConnectionPanel::connectRequested);
    panel.portCombo()->lineEdit()->clear();
    QTest::keyClicks(panel.portCombo()->lineEdit(), QStringLiteral("/tmp/beltnav-pty"));
    QTest::mouseClick(panel.connectButton(), Qt::LeftButton);
    QCOMPARE(spy.count(), 1);
    QCOMPARE(spy.at(0).at(0).toString(), QStringLiteral("/tmp/beltnav-pty"));
}

void TestConnectionPanel::healthFollowsTheLink() {
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    ConnectionPanel* panel = ws.connectionPanel();
    QCOMPARE(panel->selectedPort(), ConnectionPanel::virtualPort());
    auto* health = panel->healthView();
    QTRY_VERIFY_WITH_TIMEOUT(health->fieldText(QStringLiteral("state")) == QStringLiteral("Open"),
                             5000);
    // 100 Hz module: the measured rate settles near it and the frame count grows.
    auto hz_now = [health] {
        return health->fieldText(QStringLiteral("rate")).section(QLatin1Char(' '), 0, 0).toDouble();
    };
    QTRY_VERIFY_WITH_TIMEOUT(hz_now() > 80.0, 10000);
    const QString rate = health->fieldText(QStringLiteral("rate"));
    const double hz = rate.section(QLatin1Char(' '), 0, 0).toDouble();
    QVERIFY2(hz > 80.0 && hz < 120.0, qPrintable(rate));
    const quint64 frames = health->fieldText(QStringLiteral("frames")).toULongLong();
    QTRY_VERIFY_WITH_TIMEOUT(
        health->fieldText(QStringLiteral("frames")).toULongLong() > frames + 20, 5000);
    QCOMPARE(health->fieldText(QStringLiteral("crc")), QStringLiteral("0"));
    QTRY_VERIFY_WITH_TIMEOUT(
        health->fieldText(QStringLiteral("serial")) == QStringLiteral("5EB17000"), 5000);
    QVERIFY(health->fieldText(QStringLiteral("age")).endsWith(QStringLiteral("s ago")));
    QVERIFY(panel->grab().save(test::testOutputDir() + QStringLiteral("/connection-panel.png")));
}

void TestConnectionPanel::badPathFailsAndIsRemembered() {
    {
        app::Workstation ws(app::Workstation::Options{});
        ConnectionPanel* panel = ws.connectionPanel();
        QTRY_VERIFY_WITH_TIMEOUT(ws.link()->deviceInfo(), 5000);  // the virtual module's
        // The wizard places the virtual module in every pose; a real one is held in each.
        auto* capture = ws.calibrationWizard()->findChild<QPushButton*>("captureAllPoses");
        auto* verify = ws.calibrationWizard()->findChild<QPushButton*>("verifyAllPoses");
        QVERIFY(capture && verify);
        QCOMPARE(capture->text(), QStringLiteral("Capture remaining poses"));
        QCOMPARE(verify->text(), QStringLiteral("Verify all poses"));
        panel->setSelectedPort(QStringLiteral("/nonexistent/ttyBELT"));
        // A command the virtual module has not answered yet when the operator leaves it (as
        // StartStreaming was on a slow machine): its failure is no news about any module.
        ws.link()->getInfo();
        QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
        QCOMPARE(ws.transport()->kind(), QStringLiteral("serial"));
        QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Failed, 3000);
        QTRY_VERIFY_WITH_TIMEOUT(
            panel->healthView()->fieldText(QStringLiteral("state")) == QStringLiteral("Failed"),
            3000);
        QCOMPARE(QSettings().value(QStringLiteral("connection/lastPort")).toString(),
                 QStringLiteral("/nonexistent/ttyBELT"));
        // The dock says why, and what to do: the transport's own error, hint included.
        auto* problem = panel->findChild<QLabel*>(QStringLiteral("connectionProblem"));
        QVERIFY(problem);
        QTRY_VERIFY_WITH_TIMEOUT(!problem->isHidden(), 2000);
        QCOMPARE(problem->text(), ws.transport()->lastError());
        QVERIFY2(problem->text().startsWith(QStringLiteral("/nonexistent/ttyBELT: ")) &&
                     problem->text().contains(QStringLiteral("rfcomm bind")),
                 qPrintable(problem->text()));
        // No module there: the Device box does not show the virtual one, and the status line
        // does not blame a module for commands that never left.
        QCOMPARE(panel->healthView()->fieldText(QStringLiteral("serial")), QStringLiteral("—"));
        // Nor the virtual module's link figures: this port has delivered nothing.
        QCOMPARE(panel->healthView()->fieldText(QStringLiteral("frames")), QStringLiteral("0"));
        QCOMPARE(panel->healthView()->fieldText(QStringLiteral("age")), QStringLiteral("never"));
        QCOMPARE(panel->healthView()->fieldText(QStringLiteral("device_rate")),
                 QStringLiteral("0.0 Hz"));
        QVERIFY(ws.link()->health().frames_ok > 0);  // the session's own count keeps them
        QCOMPARE(capture->text(), QStringLiteral("Capture this pose"));
        QCOMPARE(verify->text(), QStringLiteral("Verify this pose"));
        QTest::qWait(1500);  // past the command retries
        const auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
        QVERIFY(activity);
        QVERIFY2(!activity->text().contains(QStringLiteral("did not take")),
                 qPrintable(activity->text()));
        ws.show();
        QVERIFY(QTest::qWaitForWindowExposed(ws.window()));
        QVERIFY(panel->grab().save(test::testOutputDir() +
                                   QStringLiteral("/connection-panel-failed.png")));
    }
    // The remembered port is not present at the next start: the virtual module stands in,
    // and says so, but the port stays remembered (it used to be forgotten, so every later
    // start came up on the virtual module even with the belt there).
    {
        app::Workstation again(app::Workstation::Options{});
        QCOMPARE(again.transport()->kind(), QStringLiteral("virtual"));
        const auto* activity = again.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
        QVERIFY(activity);
        QVERIFY2(activity->text().startsWith(QStringLiteral("/nonexistent/ttyBELT is not present")),
                 qPrintable(activity->text()));
    }
    QCOMPARE(QSettings().value(QStringLiteral("connection/lastPort")).toString(),
             QStringLiteral("/nonexistent/ttyBELT"));
    // The operator's choice of the virtual module is remembered as such.
    {
        app::Workstation chosen(app::Workstation::Options{});
        chosen.connectTo(ConnectionPanel::virtualPort());
    }
    QVERIFY(!QSettings().contains(QStringLiteral("connection/lastPort")));
    QSettings().clear();
}

// Calibrations belong to one unit. The Device box says whom the calibration in use belongs
// to: the datasheet at first; "this module" for one made with the connected module's serial
// (the virtual module is 5EB17000); another module's serial in red, with the reason in the
// tooltip, said again on the activity line when that module connects; "no serial" for a
// calibration that names none.
void TestConnectionPanel::calibrationIsCheckedAgainstTheModule() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    auto* health = ws.connectionPanel()->healthView();
    QTRY_VERIFY_WITH_TIMEOUT(
        health->fieldText(QStringLiteral("serial")) == QStringLiteral("5EB17000"), 5000);
    QCOMPARE(health->fieldText(QStringLiteral("calibration")), QStringLiteral("datasheet"));
    auto* field = health->findChild<QLabel*>(QStringLiteral("health_calibration"));
    QVERIFY(field);

    device::CalibrationFile file;
    file.calibration.accel_bias_mps2 = core::Vec3(0.05, -0.02, 0.11);
    file.created_utc = QDateTime(QDate(2026, 11, 2), QTime(10, 0), QTimeZone::utc());
    file.device_serial = 0x5EB17000;
    ws.setCalibrationFile(file);
    QCOMPARE(health->fieldText(QStringLiteral("calibration")), QStringLiteral("this module"));
    QVERIFY(field->toolTip().contains(QStringLiteral("2026-11-02")));
    QVERIFY(field->styleSheet().isEmpty());

    file.device_serial = 0x12AB34CD;
    ws.setCalibrationFile(file);
    QCOMPARE(health->fieldText(QStringLiteral("calibration")), QStringLiteral("for 12AB34CD"));
    QVERIFY(field->styleSheet().contains(QStringLiteral("#b3261e")));
    QVERIFY2(field->toolTip().contains(QStringLiteral("12AB34CD")) &&
                 field->toolTip().contains(QStringLiteral("5EB17000")),
             qPrintable(field->toolTip()));
    auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
    QVERIFY(activity);
    ws.disconnectLink();
    ws.connectTo(ConnectionPanel::virtualPort());
    QTRY_VERIFY_WITH_TIMEOUT(activity->text().contains(QStringLiteral("made for module 12AB34CD")),
                             5000);
    QTest::qWait(100);
    QVERIFY(ws.connectionPanel()->grab().save(test::testOutputDir() +
                                              QStringLiteral("/connection-panel-other-unit.png")));

    file.device_serial = 0;
    ws.setCalibrationFile(file);
    QCOMPARE(health->fieldText(QStringLiteral("calibration")), QStringLiteral("no serial"));
    QVERIFY(field->styleSheet().isEmpty());
    QSettings().clear();
}

// A command the module refuses is said on the status line, with the module's reason: asking
// the streaming virtual module for another rate is refused as busy (its own rule), and the
// link keeps streaming at its rate.
void TestConnectionPanel::aRefusedCommandIsAnnounced() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 5000);
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 20, 5000);
    auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
    QVERIFY(activity);
    ws.link()->setRate(200);
    QTRY_COMPARE_WITH_TIMEOUT(
        activity->text(),
        QStringLiteral("The module did not take SetRate: refused by the module (busy, status 4)."),
        5000);
    const std::size_t before = ws.link()->sampleCount();
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > before + 20, 5000);
    QCOMPARE(ws.link()->deviceInfo()->sample_rate_hz, std::uint16_t{100});
    QSettings().clear();
}

// The operator picks 200 Hz in the dock: the stream pauses, the module is set and goes on at
// 200 samples a second by its own clock, and what counts in samples follows (the walk
// pipeline's 0.1 s moving average is 20 samples, the calibration captures count at 200 Hz).
// While a walk runs the box is locked and says why; a request then changes nothing.
void TestConnectionPanel::theSampleRateIsChosenInTheDock() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    ConnectionPanel* panel = ws.connectionPanel();
    QComboBox* rate = panel->rateCombo();
    QVERIFY(rate);
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 5000);
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->deviceInfo().has_value(), 5000);
    QTRY_VERIFY_WITH_TIMEOUT(rate->isEnabled(), 2000);
    QCOMPARE(rate->currentText(), QStringLiteral("100 Hz"));
    QCOMPARE(rate->count(), 3);
    auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
    QVERIFY(activity);

    rate->setFocus();
    QTest::keyClick(rate, Qt::Key_Down);  // 200 Hz, as the operator picks it
    QCOMPARE(rate->currentText(), QStringLiteral("200 Hz"));
    QTRY_COMPARE_WITH_TIMEOUT(ws.link()->deviceInfo()->sample_rate_hz, std::uint16_t{200}, 5000);
    QTRY_COMPARE_WITH_TIMEOUT(activity->text(),
                              QStringLiteral("The module now sends 200 samples a second."), 2000);
    const std::size_t before = ws.link()->sampleCount();
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > before + 300, 10000);
    BELTNAV_COMPARE_NEAR(ws.link()->health().rate_device_hz, 200.0, 4.0);
    QCOMPARE(ws.calibrationWizard()->capture().sampleRate_hz(), 200.0);
    QCOMPARE(ws.walkPage()->processor()->diagnostics().moving_average_samples, 20);
    QCOMPARE(rate->currentText(), QStringLiteral("200 Hz"));

    auto* start = ws.window()->findChild<QPushButton*>(QStringLiteral("startWalk"));
    QVERIFY(start);
    QTest::mouseClick(start, Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(!rate->isEnabled(), 2000);
    QVERIFY2(rate->toolTip().startsWith(QStringLiteral("A walk is running")),
             qPrintable(rate->toolTip()));
    emit panel->rateRequested(50);
    QCOMPARE(activity->text(),
             QStringLiteral("The sample rate stays as it is: A walk is running."));
    QCOMPARE(rate->currentText(), QStringLiteral("200 Hz"));
    QTest::qWait(300);
    QCOMPARE(ws.link()->deviceInfo()->sample_rate_hz, std::uint16_t{200});
    ws.walkPage()->stopWalk();
    QTRY_VERIFY_WITH_TIMEOUT(rate->isEnabled(), 2000);
    QSettings().clear();
}

// Disconnecting or connecting to another port during a recorded walk asks first: the walk
// used to carry on recording from whatever module the new port had, under the old one's
// header. No keeps the link and the walk; Yes ends the walk (its file closed) and then
// switches. Reconnecting to the port in use asks nothing and keeps the walk.
void TestConnectionPanel::leavingTheModuleDuringAWalkAsks() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    QTRY_COMPARE_WITH_TIMEOUT(ws.transport()->state(), device::Transport::State::Open, 5000);
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->sampleCount() > 0, 5000);
    widgets::WalkPage* page = ws.walkPage();
    page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
    page->startWalk();
    QVERIFY(page->session()->recording());
    const QString path = page->session()->recordingPath();
    QStringList asked;
    auto answer = [&](QMessageBox::StandardButton button) {
        QTimer::singleShot(0, this, [&asked, button] {
            auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
            QVERIFY(box);
            QCOMPARE(box->objectName(), QStringLiteral("confirmEndWork"));
            if (asked.isEmpty())  // for people to look at
                box->grab().save(test::testOutputDir() + QStringLiteral("/confirm_end_work.png"));
            asked << box->text();
            box->button(button)->click();
        });
    };
    auto* disconnect =
        ws.connectionPanel()->findChild<QPushButton*>(QStringLiteral("disconnectButton"));
    QVERIFY(disconnect);
    answer(QMessageBox::No);
    QTest::mouseClick(disconnect, Qt::LeftButton);
    QCOMPARE(asked.size(), 1);
    QVERIFY2(asked[0].startsWith(QStringLiteral("A walk is being recorded to %1. Disconnecting "
                                                "ends it.")
                                     .arg(QFileInfo(path).fileName())),
             qPrintable(asked[0]));
    QCOMPARE(ws.transport()->state(), device::Transport::State::Open);
    QVERIFY(page->session()->recording());

    answer(QMessageBox::No);
    ws.connectTo(QStringLiteral("/dev/rfcomm7"));
    QCOMPARE(asked.size(), 2);
    QVERIFY2(asked[1].contains(QStringLiteral("Connecting to /dev/rfcomm7 ends it")),
             qPrintable(asked[1]));
    QCOMPARE(ws.transport()->kind(), QStringLiteral("virtual"));
    QCOMPARE(ws.connectionPanel()->selectedPort(), ConnectionPanel::virtualPort());
    QVERIFY(page->session()->recording());

    ws.connectTo(ConnectionPanel::virtualPort());  // Reconnect: the same module, no question
    QCOMPARE(asked.size(), 2);
    QVERIFY(page->session()->recording());
    QCOMPARE(page->session()->recordingPath(), path);

    answer(QMessageBox::Yes);
    QTest::mouseClick(disconnect, Qt::LeftButton);
    QCOMPARE(asked.size(), 3);
    QVERIFY(!page->session()->recording());
    QCOMPARE(page->session()->state(), device::WalkState::kStopped);
    QVERIFY(ws.transport()->state() != device::Transport::State::Open);
    QVERIFY(ws.runningWork().isEmpty());
    QSettings().clear();
}

// A port has several names (/dev/serial/by-id/... and /dev/ttyUSB0, beltnav-sim's --link and
// its pty): connecting by another name of the port in use is a reconnection, so a running
// walk is not asked about; a port that is another device is. (The port here is a plain file:
// it fails to open, which does not matter to the question.)
void TestConnectionPanel::anotherNameOfThePortInUseAsksNothing() {
    QSettings().clear();
    QTemporaryDir dir;
    const QString tty = dir.filePath(QStringLiteral("ttyUSB7"));
    const QString other = dir.filePath(QStringLiteral("ttyUSB8"));
    for (const QString& p : {tty, other}) {
        QFile f(p);
        QVERIFY(f.open(QIODevice::WriteOnly));
    }
    const QString by_id = dir.filePath(QStringLiteral("usb-FTDI_FT232R-if00-port0"));
    QVERIFY(QFile::link(tty, by_id));
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    ws.connectTo(tty);
    widgets::WalkPage* page = ws.walkPage();
    page->startWalk();
    QVERIFY(page->session()->running());
    QStringList asked;
    QTimer watch;  // any question is answered No, and noted
    connect(&watch, &QTimer::timeout, this, [&asked] {
        if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
            asked << box->text();
            box->button(QMessageBox::No)->click();
        }
    });
    watch.start(20);
    ws.connectTo(by_id);
    QVERIFY2(asked.isEmpty(), qPrintable(asked.join(u'|')));
    QCOMPARE(ws.transport()->description(), by_id);  // reconnected, by the name chosen
    QVERIFY(page->session()->running());
    ws.connectTo(other);
    QCOMPARE(asked.size(), 1);
    QVERIFY2(asked[0].contains(QStringLiteral("Connecting to %1 ends it").arg(other)),
             qPrintable(asked[0]));
    QCOMPARE(ws.transport()->description(), by_id);
    QVERIFY(page->session()->running());
    watch.stop();
    page->stopWalk();
    QSettings().clear();
}

QTEST_MAIN(TestConnectionPanel)
// The link comes back with another module during a recorded walk (two belts paired to one
// rfcomm path): the walk ends at once with its steps, a warning names both modules, the
// recording is closed, and nothing of the new module joins the walk.
void TestConnectionPanel::anotherModuleOnTheLinkEndsTheWalk() {
    QSettings().clear();
    app::Workstation ws(app::Workstation::Options{});
    ws.show();
    QTRY_VERIFY_WITH_TIMEOUT(ws.link()->deviceInfo() && ws.link()->sampleCount() > 0, 5000);
    const std::uint32_t first = ws.link()->deviceInfo()->serial_number;
    widgets::WalkPage* page = ws.walkPage();
    page->findChild<QCheckBox*>(QStringLiteral("recordWalk"))->setChecked(true);
    page->startWalk();
    QVERIFY(page->session()->recording());
    QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().samples > 100, 5000);

    device::VirtualTransportSettings other;
    other.module.serial_number = 0x0BE1'7001;
    QVERIFY(other.module.serial_number != first);
    ws.useTransport(std::make_unique<device::VirtualTransport>(other));
    QMessageBox* box = nullptr;
    QTRY_VERIFY_WITH_TIMEOUT(
        (box = ws.window()->findChild<QMessageBox*>(QStringLiteral("moduleChanged"))), 5000);
    const QString text = box->text();
    QVERIFY2(text.startsWith(QStringLiteral("Module %1 was replaced by 0BE17001: the walk ended")
                                 .arg(device::serialNumberText(first))) &&
                 text.contains(QStringLiteral("its recording is closed")),
             qPrintable(text));
    QCOMPARE(page->session()->state(), device::WalkState::kStopped);
    QVERIFY(!page->session()->recording());
    QVERIFY(ws.runningWork().isEmpty());
    const auto* activity = ws.window()->findChild<QLabel*>(QStringLiteral("activityStatus"));
    QVERIFY(activity);
    QCOMPARE(activity->text(), text);
    const std::uint64_t kept = page->processor()->diagnostics().samples;
    QTRY_VERIFY_WITH_TIMEOUT(page->processor()->diagnostics().held_samples > 20, 5000);
    QCOMPARE(page->processor()->diagnostics().samples, kept);
    QVERIFY(box->grab().save(test::testOutputDir() + "/module_changed.png"));
    box->button(QMessageBox::Ok)->click();
    QSettings().clear();
}

#include "test_connection_panel.moc"
