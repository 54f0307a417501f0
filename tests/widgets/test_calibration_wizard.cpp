// The whole calibration wizard driven through its buttons against the virtual module with
// known true parameters (running 40× real time): the result recovers the simulator's truth,
// a capture disturbed by motion is refused, a link dropped mid-capture resumes without loss,
// a verification over its limits says why (too hot, or a table left turning), the exported
// file round-trips, the device stores it, and every page is saved as a
// screenshot. The bad-file corpus is refused through the workstation's import.
#include <qcustomplot.h>

#include <QApplication>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <algorithm>
#include <memory>
#include <optional>

#include "beltnav/device/device_link.h"
#include "beltnav/device/transport.h"
#include "beltnav/device/virtual_module.h"
#include "beltnav/widgets/calibration_wizard.h"
#include "beltnav/widgets/main_window.h"
#include "beltnav/widgets/stillness_meter.h"
#include "dialog_operator.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;
using device::CaptureState;
using widgets::CalibrationWizard;

namespace beltnav::test {

class FastVirtualTransport : public device::Transport {
  public:
    explicit FastVirtualTransport(double speed, const device::VirtualModuleSettings& s = {})
        : speed_(speed), module_(std::make_unique<device::VirtualModule>(s)) {
        timer_.setInterval(10);
        connect(&timer_, &QTimer::timeout, this, &FastVirtualTransport::tick);
    }
    QString kind() const override { return QStringLiteral("virtual"); }
    QString description() const override { return QStringLiteral("Virtual belt module (fast)"); }
    void open() override {
        setState(State::Opening);
        up_ = true;
        timer_.start();
        setState(State::Open);
    }
    void close() override {
        timer_.stop();
        setState(State::Closed);
    }
    bool write(const QByteArray& bytes) override {
        if (!up_ || state() != State::Open)
            return false;
        module_->receive(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                         static_cast<std::size_t>(bytes.size()));
        return true;
    }
    void dropLink() {
        up_ = false;
        setState(State::Reconnecting);
        emit linkLost(QStringLiteral("test: cable pulled"));
    }
    void restoreLink() {
        up_ = true;
        countReconnect();
        setState(State::Open);
    }
    device::VirtualModule* module() { return module_.get(); }
    /// Module seconds per wall second from now on.
    void setSpeed(double speed) { speed_ = speed; }

  private:
    void tick() {
        t_s_ += 0.01 * speed_;
        module_->advance(t_s_);
        std::vector<std::uint8_t> out = module_->takeOutput();
        if (up_ && !out.empty())
            emit bytesReceived(QByteArray(reinterpret_cast<const char*>(out.data()),
                                          static_cast<qsizetype>(out.size())));
    }

    double speed_;
    double t_s_ = 0.0;
    bool up_ = false;
    std::unique_ptr<device::VirtualModule> module_;
    QTimer timer_;
};

}  // namespace beltnav::test

namespace {
constexpr double kSpeed = 40.0;
// Where a test acts while a capture runs (tips the module, disconnects, cancels), a window of
// 3 s at 40x is 75 ms of wall time: the event loop can miss it under load. Those parts run at
// this speed, the window then lasting about a second.
constexpr double kActSpeed = 4.0;
constexpr int kTimeoutMs = 120000;

// Runs the fast module at `speed` for a scope, at kSpeed again after it (also when a check
// fails and returns early).
class SpeedFor {
  public:
    SpeedFor(beltnav::test::FastVirtualTransport* t, double speed) : t_(t) { t_->setSpeed(speed); }
    ~SpeedFor() { t_->setSpeed(kSpeed); }
    SpeedFor(const SpeedFor&) = delete;
    SpeedFor& operator=(const SpeedFor&) = delete;

  private:
    beltnav::test::FastVirtualTransport* t_;
};

void click(QWidget* root, const char* name) {
    auto* b = root->findChild<QPushButton*>(QString::fromLatin1(name));
    QVERIFY2(b, name);
    QTest::mouseClick(b, Qt::LeftButton);
}
}  // namespace

class TestCalibrationWizard : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase();
    void cleanupTestCase();
    void temperatureStep();
    void posesStep();
    void motionIsRefusedAndOnePoseRedone();
    void rateTableResumesAfterLinkDrop();
    void resultsRecoverTruth();
    void verifyStep();
    void saveStep();
    void verifyBeyondTheCalibratedRangeIsOver();
    void verifyOnATurningTableIsOver();
    void badFilesAreRefusedOnImport();
    void anotherModuleIsNotMixedIn();
    void backAndNextHaveKeys();
    void whatCannotBeDoneIsRefused();
    void aNewConnectionPausesTheCapture();

  private:
    void shot(int step, const QString& name);
    std::unique_ptr<app::Workstation> ws_;
    test::FastVirtualTransport* fast_ = nullptr;
    CalibrationWizard* wiz_ = nullptr;
    QTemporaryDir dir_;
};

void TestCalibrationWizard::initTestCase() {
    beltnav::test::startWithAFreshProfile();
    app::Workstation::Options options;
    options.force_virtual = true;
    options.page = QStringLiteral("calibrate");
    options.wizard.sim_time_constant_s = 30.0;  // warm-up done within the capture
    ws_ = std::make_unique<app::Workstation>(options);
    auto fast = std::make_unique<test::FastVirtualTransport>(kSpeed);
    fast_ = fast.get();
    ws_->useTransport(std::move(fast));
    ws_->show();
    wiz_ = ws_->calibrationWizard();
    QVERIFY(wiz_);
    QVERIFY(ws_->window()->pages()->currentWidget() == wiz_);
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->samples().size() > 100, 10000);
}

void TestCalibrationWizard::cleanupTestCase() {
    ws_.reset();
}

void TestCalibrationWizard::shot(int step, const QString& name) {
    wiz_->showStep(step);
    QTest::qWait(150);  // a refresh tick and a queued replot
    const QString path =
        test::testOutputDir() + QStringLiteral("/") + name + QStringLiteral(".png");
    QVERIFY(ws_->window()->grab().save(path));
}

void TestCalibrationWizard::temperatureStep() {
    wiz_->showStep(CalibrationWizard::kTemperature);
    wiz_->warmupMinutes()->setValue(4.0);
    click(wiz_, "startTemperature");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing, 10000);
    // While it runs, a second click on Start cannot throw the warm-up away; Stop can end it.
    auto* start = wiz_->findChild<QPushButton*>(QStringLiteral("startTemperature"));
    auto* stop = wiz_->findChild<QPushButton*>(QStringLiteral("stopTemperature"));
    QVERIFY(start && stop);
    QVERIFY(!start->isEnabled());
    QVERIFY(stop->isEnabled());
    QTest::qWait(2000);
    shot(CalibrationWizard::kTemperature, QStringLiteral("calibration-1-temperature-running"));
    // The operator looks at the next page while the warm-up runs on. Its plot is drawn only
    // while its own page shows, so it now lags the capture; saveStep's report must not.
    wiz_->showStep(CalibrationWizard::kPoses);
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Done, kTimeoutMs);
    QVERIFY(start->isEnabled());
    QVERIFY(!stop->isEnabled());
    qInfo("warm-up span %.2f degC over %zu blocks", wiz_->capture().temperatureSpan_degc(),
          wiz_->capture().temperatureBlocks().size());
    QVERIFY(wiz_->capture().temperatureSpanEnough());
    QVERIFY(wiz_->capture().temperatureSpan_degc() > 10.0);
    auto* plot = wiz_->findChild<QCustomPlot*>(QStringLiteral("temperaturePlot"));
    QVERIFY(plot);
    QVERIFY(static_cast<std::size_t>(plot->graph(0)->dataCount()) <
            wiz_->capture().temperatureBlocks().size());
}

void TestCalibrationWizard::posesStep() {
    wiz_->showStep(CalibrationWizard::kPoses);
    click(wiz_, "captureAllPoses");
    QTest::qWait(1500);
    shot(CalibrationWizard::kPoses, QStringLiteral("calibration-2-poses-running"));
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    for (int i = 0; i < 6; ++i)
        QVERIFY2(wiz_->capture().poses()[static_cast<std::size_t>(i)].valid,
                 qPrintable(wiz_->statusText(CalibrationWizard::kPoses)));
    // Once idle the bar shows the page's progress, all six poses, not the last window's.
    auto* bar = wiz_->findChild<QProgressBar*>(QStringLiteral("posesProgress"));
    QVERIFY(bar);
    QTRY_COMPARE_WITH_TIMEOUT(bar->value(), 100, 2000);
    QVERIFY2(bar->text().startsWith(QStringLiteral("6 of 6")), qPrintable(bar->text()));
    // Nothing remains for "Capture remaining poses"; each pose can still be redone.
    QVERIFY(!wiz_->findChild<QPushButton*>(QStringLiteral("captureAllPoses"))->isEnabled());
    QVERIFY(wiz_->findChild<QPushButton*>(QStringLiteral("capturePose1"))->isEnabled());
    // The module rests in its last pose: the meter says so in words.
    auto* meter = wiz_->findChild<widgets::StillnessMeter*>(QStringLiteral("stillnessMeter"));
    QVERIFY(meter);
    QTRY_COMPARE_WITH_TIMEOUT(meter->stateText(), QStringLiteral("still"), 5000);
    shot(CalibrationWizard::kPoses, QStringLiteral("calibration-2-poses"));
}

void TestCalibrationWizard::motionIsRefusedAndOnePoseRedone() {
    const SpeedFor slow(fast_, kActSpeed);
    const auto before = wiz_->capture().poses();
    click(wiz_, "capturePose4");  // +Z: the wizard places the module
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing, 20000);
    // Someone tips the module onto its side mid-window.
    fast_->module()->setPose(device::CalibrationPose::XUp);
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Refused, 20000);
    QVERIFY2(
        wiz_->statusText(CalibrationWizard::kPoses).contains(QStringLiteral("refused: motion")),
        qPrintable(wiz_->statusText(CalibrationWizard::kPoses)));
    QVERIFY2(wiz_->statusText(CalibrationWizard::kPoses)
                 .endsWith(QStringLiteral("The earlier +Z up capture is kept.")),
             qPrintable(wiz_->statusText(CalibrationWizard::kPoses)));
    shot(CalibrationWizard::kPoses, QStringLiteral("calibration-2-poses-refused"));
    // The refused redo replaced nothing: +Z is still the earlier capture, the others are
    // untouched; redo +Z alone.
    for (int i = 0; i < 6; ++i) {
        const auto& p = wiz_->capture().poses()[static_cast<std::size_t>(i)];
        QVERIFY(p.valid);
        QVERIFY(p.accel_mps2 == before[static_cast<std::size_t>(i)].accel_mps2);
        QCOMPARE(p.samples, before[static_cast<std::size_t>(i)].samples);
    }
    click(wiz_, "capturePose4");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Done, kTimeoutMs);
    QVERIFY(wiz_->capture().poses()[4].valid);
    QVERIFY(wiz_->capture().poses()[4].accel_mps2 != before[4].accel_mps2);  // a new window

    // Disconnect mid-window (no link loss is reported for it) pauses the capture as a lost
    // link does, and Connect resumes it; it used to go on capturing across the gap.
    click(wiz_, "capturePose4");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing, 20000);
    fast_->close();
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Paused, 5000);
    fast_->open();
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Done, kTimeoutMs);
    QVERIFY(wiz_->capture().poses()[4].valid);

    // Cancel: while a capture runs the buttons that would start another are off and Cancel is
    // on; Cancel stops it, leaves the other poses, and gives the buttons back.
    auto* other = wiz_->findChild<QPushButton*>(QStringLiteral("capturePose0"));
    auto* cancel = wiz_->findChild<QPushButton*>(QStringLiteral("cancelCapture1"));
    QVERIFY(other && cancel);
    QVERIFY(other->isEnabled());
    QVERIFY(!cancel->isEnabled());
    const auto kept = wiz_->capture().poses();
    click(wiz_, "capturePose4");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing, 20000);
    QVERIFY(!other->isEnabled());
    QVERIFY(cancel->isEnabled());
    click(wiz_, "cancelCapture1");
    QVERIFY(!wiz_->busy());
    QVERIFY(other->isEnabled());
    QVERIFY(!cancel->isEnabled());
    QCOMPARE(wiz_->statusText(CalibrationWizard::kPoses),
             QStringLiteral("Cancelled. The earlier +Z up capture is kept."));
    for (int i = 0; i < 6; ++i)  // the cancelled redo replaced nothing
        QVERIFY(wiz_->capture().poses()[static_cast<std::size_t>(i)].accel_mps2 ==
                kept[static_cast<std::size_t>(i)].accel_mps2);
    click(wiz_, "capturePose4");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Done, kTimeoutMs);
    QVERIFY(wiz_->capture().poses()[4].valid);
}

void TestCalibrationWizard::rateTableResumesAfterLinkDrop() {
    wiz_->showStep(CalibrationWizard::kRateTable);
    std::optional<SpeedFor> slow(std::in_place, fast_, kActSpeed);  // until the link is back
    click(wiz_, "runRateTable");                                    // rest first, then the table
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().kind() == device::CaptureKind::Rest &&
                                 wiz_->capture().capturedSamples() > 150,
                             20000);
    fast_->dropLink();
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Paused, 5000);
    const int kept = wiz_->capture().capturedSamples();
    QVERIFY(kept > 150 && kept < wiz_->capture().requiredSamples());
    // The table is the running plan: it cannot be edited until the run ends.
    auto* add = wiz_->findChild<QPushButton*>(QStringLiteral("addRateStep"));
    auto* remove = wiz_->findChild<QPushButton*>(QStringLiteral("removeRateStep"));
    QVERIFY(add && remove);
    QTRY_VERIFY_WITH_TIMEOUT(!add->isEnabled() && !remove->isEnabled(), 2000);
    // The rest window says it waits, and how far it got; it used to read "not captured".
    auto* rest = wiz_->findChild<QLabel*>(QStringLiteral("restStatus"));
    QVERIFY(rest);
    QTRY_VERIFY2_WITH_TIMEOUT(rest->text().startsWith(QStringLiteral("paused at ")),
                              qPrintable(rest->text()), 2000);
    const int shown = rest->text().section(QLatin1Char(' '), 2, 2).toInt();
    const double got = 100.0 * kept / wiz_->capture().requiredSamples();
    QVERIFY2(shown >= 1 && std::abs(shown - got) <= 1.0, qPrintable(rest->text()));
    shot(CalibrationWizard::kRateTable, QStringLiteral("calibration-3-rate-table-paused"));
    QTest::qWait(300);
    QCOMPARE(wiz_->capture().capturedSamples(), kept);  // nothing lost, nothing invented
    fast_->restoreLink();
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().capturedSamples() > kept, 20000);
    slow.reset();
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    QTRY_VERIFY_WITH_TIMEOUT(add->isEnabled() && remove->isEnabled(), 2000);
    QCOMPARE(wiz_->capture().rest().samples, 500);
    for (const auto& r : wiz_->capture().rates())
        QVERIFY2(r.valid, qPrintable(wiz_->statusText(CalibrationWizard::kRateTable)));
    // The last capture of the run, named as the table names it.
    QCOMPARE(wiz_->statusText(CalibrationWizard::kRateTable),
             QStringLiteral("Rate step %1 captured.").arg(wiz_->capture().rates().size()));
    shot(CalibrationWizard::kRateTable, QStringLiteral("calibration-3-rate-table"));
}

void TestCalibrationWizard::resultsRecoverTruth() {
    wiz_->showStep(CalibrationWizard::kResults);
    click(wiz_, "computeResults");
    QVERIFY(wiz_->solution());
    const device::CalibrationSolution& sol = *wiz_->solution();
    QVERIFY2(sol.verdict == device::Verdict::Pass, sol.verdict_reason.c_str());
    const core::Calibration truth = fast_->module()->trueCalibration();
    const core::Calibration& c = sol.calibration;
    const double t_op = wiz_->capture().poses()[0].temperature_degc;
    const test::CalibrationErrors e = test::calibrationErrors(c, truth, t_op);
    qInfo(
        "A^-1 %.2e rel, b %.3f mg, gyro scale %.4f %%, temperature bias %.4f deg/s over "
        "%.1f..%.1f degC",
        e.accel_inv_a_rel, e.accel_bias_mg, e.gyro_scale_rel * 100.0, e.gyro_temperature_bias_dps,
        c.temperature_min_degc, c.temperature_max_degc);
    QVERIFY(e.accel_inv_a_rel < 1e-3);
    QVERIFY(e.accel_bias_mg < 2.0);
    QVERIFY(e.gyro_scale_rel < 0.002);
    // The warm-up runs on the virtual module in real time, so which samples land in its 240
    // one-second blocks varies from run to run: 0.009-0.028 °/s on a quiet machine, 0.050 °/s
    // once under a loaded parallel CI run (the worst of the range ends, 3 axes). The bound
    // leaves room for that spread; the fit's own accuracy is asserted exactly, on known data,
    // in core_temperature_fit.
    QVERIFY2(e.gyro_temperature_bias_dps < 0.08,
             qPrintable(QString::number(e.gyro_temperature_bias_dps)));
    shot(CalibrationWizard::kResults, QStringLiteral("calibration-4-results"));
}

void TestCalibrationWizard::verifyStep() {
    wiz_->showStep(CalibrationWizard::kVerify);
    click(wiz_, "verifyAllPoses");
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    for (int i = 0; i < 6; ++i) {
        const auto& v = wiz_->capture().verification()[static_cast<std::size_t>(i)];
        QVERIFY(v.valid);
        BELTNAV_COMPARE_NEAR((v.accel_norm_mps2 - core::kStandardGravity_mps2) /
                                 core::kStandardGravity_mps2 * 1000.0,
                             0.0, 3.0);                                       // mg
        BELTNAV_COMPARE_NEAR(v.gyro_norm_radps * core::kRadToDeg, 0.0, 0.2);  // °/s
        // Within 3 mg and 0.2 °/s is within the 5 mg and 0.5 °/s limits: each row says so.
        QVERIFY(v.verdict == device::Verdict::Pass);
        QCOMPARE(wiz_->findChild<QTableWidget*>(QStringLiteral("verifyTable"))->item(i, 4)->text(),
                 QStringLiteral("✓ within limits"));
    }
    QVERIFY2(wiz_->statusText(CalibrationWizard::kVerify)
                 .endsWith(QStringLiteral("All 6 poses within 5 mg and 0.5 °/s: the calibration "
                                          "holds.")),
             qPrintable(wiz_->statusText(CalibrationWizard::kVerify)));
    // The live line reads the module at rest through the new calibration: 1 g within the same
    // 3 mg, its offset in mg signed and consistent with it, |ω| under 0.2 °/s.
    const QString live = wiz_->findChild<QLabel*>(QStringLiteral("verifyLive"))->text();
    static const QRegularExpression kLive(
        QStringLiteral(R"(^\|a\| (\d\.\d{4}) g \(([+-]\d+\.\d) mg\) · \|ω\| (\d+\.\d{3}) °/s$)"));
    const QRegularExpressionMatch m = kLive.match(live);
    QVERIFY2(m.hasMatch(), qPrintable(live));
    const double live_g = m.captured(1).toDouble(), live_mg = m.captured(2).toDouble();
    BELTNAV_COMPARE_NEAR(live_mg, 0.0, 3.0);
    BELTNAV_COMPARE_NEAR(live_mg, (live_g - 1.0) * 1000.0, 0.11);  // both rounded
    BELTNAV_COMPARE_NEAR(m.captured(3).toDouble(), 0.0, 0.2);
    shot(CalibrationWizard::kVerify, QStringLiteral("calibration-5-verify"));
}

// A pose over a limit, as the Verify page words it. The module is verified 25 °C above the
// calibrated range: there the calibration holds the bias at the range's edge, while the
// unit's own bias goes on moving. The oracle is the simulator's true bias polynomial: the
// reading at rest should be A⁻¹·(b(hot) − b(edge)), whatever the wizard makes of it.
void TestCalibrationWizard::verifyBeyondTheCalibratedRangeIsOver() {
    QVERIFY(wiz_->solution());
    const core::Calibration cal = wiz_->solution()->calibration;
    const double edge_degc = cal.temperature_max_degc;
    const double hot_degc = edge_degc + 25.0;
    const device::ImuErrors& unit = fast_->module()->trueErrors();
    const core::Vec3 drift_radps = unit.gyro.biasAt(hot_degc, unit.reference_temperature_degc) -
                                   unit.gyro.biasAt(edge_degc, unit.reference_temperature_degc);
    const double expected_dps = (cal.gyro_inv_a * drift_radps).norm() * core::kRadToDeg;
    qInfo("verify at %.1f degC, %.1f above the range: expected %.3f deg/s at rest", hot_degc,
          hot_degc - edge_degc, expected_dps);
    // The unit is drawn from a seed; this test needs one whose gyro bias moves clearly.
    QVERIFY2(expected_dps > 0.7 && std::abs(expected_dps - 2.0) > 0.2,
             qPrintable(QString::number(expected_dps)));

    fast_->module()->setTemperature(hot_degc);
    wiz_->showStep(CalibrationWizard::kVerify);
    click(wiz_, "verifyAllPoses");
    // Under way at once; it may be over before a poll would see it capture (a loaded machine
    // lets the fast module run a whole pose between two polls).
    QVERIFY(wiz_->busy());
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    fast_->module()->setTemperature(edge_degc);

    const QString limit =
        expected_dps > 2.0 ? QStringLiteral("over 2 °/s") : QStringLiteral("over 0.5 °/s");
    auto* table = wiz_->findChild<QTableWidget*>(QStringLiteral("verifyTable"));
    double mean_dps = 0.0;
    for (int i = 0; i < 6; ++i) {
        const auto& v = wiz_->capture().verification()[static_cast<std::size_t>(i)];
        QVERIFY(v.valid);
        // Each short window is a few hundredths of a °/s off (the ITG3200's 0.07 °/s LSB is
        // barely dithered by its noise); their mean is closer.
        BELTNAV_COMPARE_NEAR(v.gyro_norm_radps * core::kRadToDeg, expected_dps, 0.25);
        mean_dps += v.gyro_norm_radps * core::kRadToDeg / 6.0;
        const QString check = table->item(i, 4)->text();
        QVERIFY2(
            check.startsWith(expected_dps > 2.0 ? QStringLiteral("✗ ") : QStringLiteral("⚠ ")) &&
                check.contains(limit),
            qPrintable(check));
    }
    qInfo("measured %.3f deg/s on average over the six poses", mean_dps);
    BELTNAV_COMPARE_NEAR(mean_dps, expected_dps, 0.08);
    // The status names the last pose's limit and the likely cause, the temperature outside
    // the calibrated range, and that the calibration holds in none of the six.
    const QString status = wiz_->statusText(CalibrationWizard::kVerify);
    const QString outside = QStringLiteral(
                                "°C: outside the %1 to %2 °C the calibration was made "
                                "over. Verify within that range")
                                .arg(cal.temperature_min_degc, 0, 'f', 1)
                                .arg(cal.temperature_max_degc, 0, 'f', 1);
    QVERIFY2(status.startsWith(QStringLiteral("−Z up: ")) && status.contains(limit) &&
                 status.contains(outside) &&
                 status.endsWith(QStringLiteral("0 of 6 poses within 5 mg and 0.5 °/s.")),
             qPrintable(status));
    // One line per check: the column is as wide as its widest needs (it used to share the
    // width with the figures and wrap "over 5 mg, over 2 °/s").
    int needed_px = 0;
    for (int i = 0; i < 6; ++i)
        needed_px =
            std::max(needed_px, table->sizeHintForIndex(table->model()->index(i, 4)).width());
    QVERIFY2(
        table->columnWidth(4) >= needed_px,
        qPrintable(
            QStringLiteral("%1 px for %2 px of text").arg(table->columnWidth(4)).arg(needed_px)));
    shot(CalibrationWizard::kVerify, QStringLiteral("calibration-5-verify-over"));
}

// A pose over a limit inside the calibrated range: the operator left the rate table turning
// slowly under the module. A steady turn passes the stillness check (the gyro does not vary),
// so the pose is measured, and the oracle is the table's rate: |ω| at rest reads it, over the
// 0.5 °/s limit, and the status says to hold the module still, not to blame the temperature.
void TestCalibrationWizard::verifyOnATurningTableIsOver() {
    QVERIFY(wiz_->solution());
    const core::Calibration cal = wiz_->solution()->calibration;
    fast_->module()->setTemperature(0.5 * (cal.temperature_min_degc + cal.temperature_max_degc));
    constexpr double kTableDps = 1.2;
    constexpr int kZUp = 4;  // the table's rows: +X, −X, +Y, −Y, +Z, −Z
    wiz_->showStep(CalibrationWizard::kVerify);
    wiz_->verifyPose(kZUp);  // places the module (its command is delivered synchronously)
    fast_->module()->setRateTable(device::CalibrationPose::ZUp, kTableDps);
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    fast_->module()->setPose(device::CalibrationPose::ZUp);

    const auto& v = wiz_->capture().verification()[kZUp];
    QVERIFY(v.valid);
    qInfo("on a table turning at %.2f deg/s: %.3f deg/s at rest, %.2f mg off 1 g", kTableDps,
          v.gyro_norm_radps * core::kRadToDeg, v.accel_error_mg);
    BELTNAV_COMPARE_NEAR(v.gyro_norm_radps * core::kRadToDeg, kTableDps, 0.15);
    BELTNAV_COMPARE_NEAR(v.accel_error_mg, 0.0, 3.0);
    QVERIFY(v.verdict == device::Verdict::Warn);
    const QString check =
        wiz_->findChild<QTableWidget*>(QStringLiteral("verifyTable"))->item(kZUp, 4)->text();
    QCOMPARE(check, QStringLiteral("⚠ over 0.5 °/s"));
    const QString status = wiz_->statusText(CalibrationWizard::kVerify);
    QVERIFY2(status.startsWith(QStringLiteral("+Z up: ")) &&
                 status.contains(QStringLiteral("°/s at rest (over 0.5 °/s). Hold the module "
                                                "still in the pose and verify it again")) &&
                 !status.contains(QStringLiteral("outside the")),
             qPrintable(status));
}

void TestCalibrationWizard::saveStep() {
    wiz_->showStep(CalibrationWizard::kSave);
    wiz_->operatorEdit()->setText(QStringLiteral("Test Operator"));
    const QString path = dir_.filePath(QStringLiteral("cal.json"));
    QString error;
    QVERIFY2(wiz_->exportTo(path, &error), qPrintable(error));
    const auto back = device::readCalibrationFile(path, &error);
    QVERIFY2(back, qPrintable(error));
    QVERIFY(back->calibration == wiz_->solution()->calibration);
    QCOMPARE(back->operator_name, QStringLiteral("Test Operator"));
    QCOMPARE(back->device_serial, fast_->module()->deviceInfo().serial_number);
    QCOMPARE(back->quality.verdict, QStringLiteral("pass"));
    const QString pdf = test::testOutputDir() + QStringLiteral("/calibration-report.pdf");
    const QString html = test::testOutputDir() + QStringLiteral("/calibration-report.html");
    // The warm-up plot has not been shown since the warm-up's first seconds (temperatureStep):
    // the report draws it whole, every block of the warm-up and the fitted curves.
    auto* plot = wiz_->findChild<QCustomPlot*>(QStringLiteral("temperaturePlot"));
    QVERIFY(plot);
    const auto blocks = static_cast<int>(wiz_->capture().temperatureBlocks().size());
    QVERIFY(plot->graph(0)->dataCount() < blocks);
    QVERIFY2(wiz_->saveReport(pdf, &error), qPrintable(error));
    QVERIFY2(wiz_->saveReport(html, &error), qPrintable(error));
    QVERIFY(QFileInfo(pdf).size() > 10000);  // holds the plot
    QVERIFY(QFileInfo(html).size() > 10000);
    for (int axis = 0; axis < 3; ++axis) {
        QCOMPARE(plot->graph(axis)->dataCount(), blocks);
        QCOMPARE(plot->graph(3 + axis)->dataCount(), 41);  // the fit, over the range
    }
    {
        QFile f(html);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QRegularExpressionMatch m =
            QRegularExpression(QStringLiteral("data:image/png;base64,([A-Za-z0-9+/=]+)"))
                .match(QString::fromUtf8(f.readAll()));
        QVERIFY(m.hasMatch());
        QImage figure;
        QVERIFY(figure.loadFromData(QByteArray::fromBase64(m.captured(1).toLatin1()), "PNG"));
        // The figure is the whole plot as drawn now, pixel for pixel.
        QCOMPARE(figure.convertToFormat(QImage::Format_ARGB32),
                 plot->toPixmap(800, 400).toImage().convertToFormat(QImage::Format_ARGB32));
    }
    shot(CalibrationWizard::kTemperature, QStringLiteral("calibration-1-temperature"));
    wiz_->showStep(CalibrationWizard::kSave);
    // A whole PDF, and a disk that fills while the next one is saved keeps it: the printer
    // wrote into the file as it went, and a truncated PDF was reported saved.
    const auto read_bytes = [](const QString& file) {
        QFile f(file);
        return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
    };
    const QByteArray pdf_bytes = read_bytes(pdf);
    QVERIFY(pdf_bytes.startsWith("%PDF-") && pdf_bytes.trimmed().endsWith("%%EOF"));
    QVERIFY(!test::underFileSizeLimit(4096, [&] { return wiz_->saveReport(pdf, &error); }));
    QVERIFY2(error.startsWith(QStringLiteral("cannot write %1: ").arg(pdf)), qPrintable(error));
    QCOMPARE(read_bytes(pdf), pdf_bytes);
    const auto read_html = [](const QString& file) {
        QFile f(file);
        return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
    };
    // The report carries the Verify page's readings.
    QVERIFY(read_html(html).contains(QStringLiteral("6 of 6 poses verified, 0 over a warn limit")));

    auto* store_progress = wiz_->findChild<QProgressBar*>(QStringLiteral("saveProgress"));
    QVERIFY(store_progress && store_progress->isHidden());  // no store yet: no empty bar
    click(wiz_, "storeOnDevice");
    QVERIFY(!store_progress->isHidden());
    // One store at a time: a second press would queue the blob again.
    auto* store = wiz_->findChild<QPushButton*>(QStringLiteral("storeOnDevice"));
    QVERIFY(!store->isEnabled());
    const QByteArray blob = device::deviceBlob(wiz_->resultFile());
    QTRY_VERIFY_WITH_TIMEOUT(!fast_->module()->storedCalibration().empty(), 20000);
    const auto& stored = fast_->module()->storedCalibration();
    const auto parsed =
        device::parseCalibrationFile(QByteArray(reinterpret_cast<const char*>(stored.data()),
                                                static_cast<qsizetype>(stored.size())),
                                     &error);
    QVERIFY2(parsed, qPrintable(error));
    QVERIFY(parsed->calibration == wiz_->solution()->calibration);
    QTRY_VERIFY_WITH_TIMEOUT(
        wiz_->statusText(CalibrationWizard::kSave).contains(QStringLiteral("Stored on the device")),
        10000);
    QVERIFY(store->isEnabled());
    // The device panel learns what the module now holds (it said "none" until a reconnect).
    QTRY_VERIFY_WITH_TIMEOUT(
        ws_->link()->deviceInfo() &&
            ws_->link()->deviceInfo()->calibration_bytes == static_cast<std::uint16_t>(blob.size()),
        10000);

    QSignalSpy changed(ws_.get(), &app::Workstation::calibrationChanged);
    click(wiz_, "applyCalibration");
    QCOMPARE(changed.count(), 1);
    QVERIFY(ws_->calibration() == wiz_->solution()->calibration);
    // Each thing done with this result stays listed: the status line shows only the last.
    auto* record = wiz_->findChild<QLabel*>(QStringLiteral("saveRecord"));
    QVERIFY(record);
    const QStringList lines = record->text().split(QLatin1Char('\n'));
    const QStringList expected{QStringLiteral("✓ In use in beltnav"),
                               QStringLiteral("✓ Stored on the device (%1 bytes)").arg(blob.size()),
                               QStringLiteral("✓ Exported to %1").arg(QFileInfo(path).fileName()),
                               QStringLiteral("✓ Report saved to calibration-report.html")};
    QCOMPARE(lines, expected);
    // The page's own export button asks where, as File ▸ Export Calibration does, and writes
    // the file with its report beside it.
    const QString again = dir_.filePath(QStringLiteral("from-save-page.json"));
    {
        test::DialogOperator op(again, QMessageBox::No);
        click(wiz_, "exportCalibration");
        QCOMPARE(op.file_dialogs, 1);
    }
    const auto written = device::readCalibrationFile(again, &error);
    QVERIFY2(written, qPrintable(error));
    QVERIFY(written->calibration == wiz_->solution()->calibration);
    // Made when it was computed, not at each use: the earlier export says the same time.
    const auto first_export = device::readCalibrationFile(path, &error);
    QVERIFY2(first_export, qPrintable(error));
    QVERIFY(written->created_utc.isValid());
    QCOMPARE(written->created_utc, first_export->created_utc);
    QCOMPARE(ws_->calibrationFile().created_utc, first_export->created_utc);
    QVERIFY(QFileInfo(dir_.filePath(QStringLiteral("from-save-page-report.pdf"))).size() > 10000);
    QCOMPARE(record->text().split(QLatin1Char('\n')).mid(2),
             QStringList({QStringLiteral("✓ Exported to from-save-page.json"),
                          QStringLiteral("✓ Report saved to from-save-page-report.pdf")}));
    shot(CalibrationWizard::kSave, QStringLiteral("calibration-6-save"));

    // Computed again, the result is a new calibration: the readings of the one before are
    // dropped from the Verify table and from the report, not shown as this one's.
    QTest::qWait(1100);  // a new result is made a second later
    click(wiz_, "computeResults");
    QCOMPARE(device::summarizeVerification(wiz_->capture().verification()).verified, 0);
    QVERIFY(wiz_->resultFile().created_utc > first_export->created_utc);
    // Nor do the Verify and Save pages still speak of the one before.
    QCOMPARE(wiz_->statusText(CalibrationWizard::kVerify), QString());
    QCOMPARE(wiz_->statusText(CalibrationWizard::kSave), QString());
    QCOMPARE(record->text().split(QLatin1Char('\n')),
             QStringList({QStringLiteral("· Not in use yet"),
                          QStringLiteral("· Not stored on the device"),
                          QStringLiteral("· Not exported to a file")}));
    QVERIFY(store_progress->isHidden());
    wiz_->showStep(CalibrationWizard::kVerify);
    QTest::qWait(150);  // a refresh tick
    auto* table = wiz_->findChild<QTableWidget*>(QStringLiteral("verifyTable"));
    for (int i = 0; i < 6; ++i)
        for (int c = 1; c < 5; ++c)
            QCOMPARE(table->item(i, c)->text(), QStringLiteral("—"));
    const QString fresh = dir_.filePath(QStringLiteral("unverified-report.html"));
    QVERIFY2(wiz_->saveReport(fresh, &error), qPrintable(error));
    QVERIFY(read_html(fresh).contains(QStringLiteral("Not verified")));
}

void TestCalibrationWizard::badFilesAreRefusedOnImport() {
    const core::Calibration before = ws_->calibration();
    const QString corpus = test::testDataDir() + QStringLiteral("/calibration");
    QFile list(corpus + QStringLiteral("/expected-messages.json"));
    QVERIFY(list.open(QIODevice::ReadOnly));
    const QJsonObject expected = QJsonDocument::fromJson(list.readAll()).object();
    QVERIFY(expected.size() >= 15);
    for (auto it = expected.begin(); it != expected.end(); ++it) {
        QString error;
        QVERIFY(!ws_->importCalibrationFrom(corpus + QLatin1Char('/') + it.key(), &error));
        QVERIFY2(error.contains(it.value().toString()),
                 qPrintable(it.key() + QStringLiteral(": ") + error));
        QVERIFY(ws_->calibration() == before);
    }
    QString error;
    QVERIFY2(ws_->importCalibrationFrom(corpus + QStringLiteral("/good.json"), &error),
             qPrintable(error));
    BELTNAV_COMPARE_NEAR(ws_->calibration().gyro_inv_a(0, 0), 1.0183, 0.0);
}

// The session's captures came from the first module (5EB17000). Another module connected
// in the middle of a capture (a second belt, a wrong Bluetooth address) cancels that
// capture, shows the banner naming both serials and blocks every capture and Store; the
// result file still names the first module. The first module back: the session goes on with
// everything kept. The other again and Start over: every capture and the result are
// discarded, the rate table is kept, and the next capture belongs to the module now connected.
void TestCalibrationWizard::anotherModuleIsNotMixedIn() {
    QVERIFY(wiz_->unit());
    const std::uint32_t first = fast_->module()->deviceInfo().serial_number;
    QCOMPARE(wiz_->unit()->serial_number, first);
    QVERIFY(wiz_->solution());
    auto captured = [this] {
        int n = 0;
        for (const auto& p : wiz_->capture().poses())
            n += p.valid ? 1 : 0;
        return n;
    };
    QCOMPARE(captured(), 6);
    const auto table = wiz_->capture().rateSteps();
    auto* banner = wiz_->findChild<QWidget*>(QStringLiteral("unitMismatch"));
    auto* store = wiz_->findChild<QPushButton*>(QStringLiteral("storeOnDevice"));
    auto* all = wiz_->findChild<QPushButton*>(QStringLiteral("captureAllPoses"));
    auto* one = wiz_->findChild<QPushButton*>(QStringLiteral("capturePose1"));
    QVERIFY(banner && store && all && one);
    QVERIFY(!banner->isVisible());
    wiz_->showStep(CalibrationWizard::kPoses);

    device::VirtualModuleSettings other_unit;
    other_unit.serial_number = 0x0BE1'7001;
    auto connect = [this](const device::VirtualModuleSettings& s) {
        auto t = std::make_unique<test::FastVirtualTransport>(kSpeed, s);
        fast_ = t.get();
        ws_->useTransport(std::move(t));
    };
    {
        SpeedFor slow(fast_, kActSpeed);
        wiz_->verifyPose(0);
        QVERIFY(wiz_->busy());
    }
    connect(other_unit);
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->unitMismatch(), 10000);
    QVERIFY(!wiz_->busy());
    QVERIFY(banner->isVisible());
    const QString text = banner->findChild<QLabel*>()->text();
    QVERIFY2(text.contains(QStringLiteral("5EB17000")) && text.contains(QStringLiteral("0BE17001")),
             qPrintable(text));
    QVERIFY(!store->isEnabled());
    QVERIFY(!one->isEnabled());
    QCOMPARE(wiz_->resultFile().device_serial, first);
    QCOMPARE(captured(), 6);
    // The banner fits above the page in the default 1280×800 window: the poses page does not
    // scroll, so its status line stays in view.
    auto* scroll = qobject_cast<QScrollArea*>(
        wiz_->page(CalibrationWizard::kPoses)->parentWidget()->parentWidget());
    QVERIFY(scroll);
    QCOMPARE(wiz_->window()->size(), QSize(1280, 800));
    QTRY_COMPARE_WITH_TIMEOUT(scroll->verticalScrollBar()->maximum(), 0, 2000);
    shot(CalibrationWizard::kPoses, QStringLiteral("calibration-other-module"));

    connect(device::VirtualModuleSettings{});  // the first module again
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->unitMismatch() && !banner->isVisible(), 10000);
    QVERIFY(store->isEnabled() && one->isEnabled());
    QCOMPARE(captured(), 6);
    QVERIFY(wiz_->solution());

    connect(other_unit);
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->unitMismatch(), 10000);
    click(banner, "startOver");
    // The warm-up plot (which a report prints) is the new session's: empty.
    auto* plot = wiz_->findChild<QCustomPlot*>(QStringLiteral("temperaturePlot"));
    QVERIFY(plot);
    for (int g = 0; g < plot->graphCount(); ++g)
        QCOMPARE(plot->graph(g)->dataCount(), 0);
    QTest::qWait(300);  // refresh ticks: the discarded session's last job is not reported
    for (int step = 0; step < CalibrationWizard::kStepCount; ++step)
        QCOMPARE(wiz_->statusText(step), QString());
    QVERIFY(!wiz_->unitMismatch());
    QVERIFY(!banner->isVisible());
    QVERIFY(!wiz_->unit());
    QVERIFY(!wiz_->solution());
    QCOMPARE(captured(), 0);
    QCOMPARE(wiz_->capture().rateSteps().size(), table.size());
    QVERIFY(all->isEnabled());
    wiz_->capturePose(0);
    QVERIFY(wiz_->unit());
    QCOMPARE(wiz_->unit()->serial_number, other_unit.serial_number);
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), kTimeoutMs);
    QCOMPARE(captured(), 1);
    // Reported as itself: the discarded session's last job is not announced again.
    QCOMPARE(wiz_->statusText(CalibrationWizard::kPoses), QStringLiteral("+X up captured."));
}

// Alt+N and Alt+B step through the wizard as its buttons do, and stop at either end. (A
// mnemonic clicks its button as a click is animated: 100 ms later.)
void TestCalibrationWizard::backAndNextHaveKeys() {
    ws_->window()->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(ws_->window()));
    wiz_->showStep(CalibrationWizard::kTemperature);
    const auto press = [&](Qt::Key key) { QTest::keyClick(ws_->window(), key, Qt::AltModifier); };
    for (int step = 1; step < CalibrationWizard::kStepCount; ++step) {
        press(Qt::Key_N);
        QTRY_COMPARE_WITH_TIMEOUT(wiz_->currentStep(), step, 2000);
    }
    press(Qt::Key_N);  // the last step: no further
    QTest::qWait(300);
    QCOMPARE(wiz_->currentStep(), CalibrationWizard::kStepCount - 1);
    for (int step = CalibrationWizard::kStepCount - 2; step >= 0; --step) {
        press(Qt::Key_B);
        QTRY_COMPARE_WITH_TIMEOUT(wiz_->currentStep(), step, 2000);
    }
    press(Qt::Key_B);
    QTest::qWait(300);
    QCOMPARE(wiz_->currentStep(), 0);
}

// What the wizard cannot do is refused with the reason, and changes nothing: a rate table whose
// row is not a step (a decimal comma), a capture of a step the table does not have, a failed
// result stored on the module, and Skip pressed during a warm-up.
void TestCalibrationWizard::whatCannotBeDoneIsRefused() {
    // The session holds one pose of the other module (anotherModuleIsNotMixedIn).
    wiz_->showStep(CalibrationWizard::kRateTable);
    QTableWidget* table = wiz_->rateTable();
    QVERIFY(table->rowCount() >= 3);
    const auto plan = wiz_->capture().rateSteps();
    table->item(1, 1)->setText(QStringLiteral("-90,0"));
    table->setCurrentCell(2, 1);
    click(wiz_, "captureRateStep");
    QVERIFY(!wiz_->busy());
    QVERIFY2(
        wiz_->statusText(CalibrationWizard::kRateTable).startsWith(QStringLiteral("Rate step 2 ")),
        qPrintable(wiz_->statusText(CalibrationWizard::kRateTable)));
    QCOMPARE(wiz_->capture().rateSteps().size(), plan.size());  // no row dropped
    click(wiz_, "addRateStep");  // refused as well: the typed row stays as typed
    QCOMPARE(table->rowCount(), static_cast<int>(plan.size()));
    QCOMPARE(table->item(1, 1)->text(), QStringLiteral("-90,0"));
    // Typed right, Add step keeps what was typed in the other rows.
    table->item(1, 1)->setText(QStringLiteral("-45.0"));
    click(wiz_, "addRateStep");
    QCOMPARE(table->rowCount(), static_cast<int>(plan.size()) + 1);
    QCOMPARE(wiz_->capture().rateSteps()[1].rate_dps, -45.0);
    QCOMPARE(table->item(1, 1)->text(), QStringLiteral("-45.0"));
    // Every step removed: Capture selected has nothing to capture (it read past the plan).
    while (table->rowCount() > 0) {
        table->setCurrentCell(0, 1);
        click(wiz_, "removeRateStep");
    }
    QVERIFY(wiz_->capture().rateSteps().empty());
    click(wiz_, "captureRateStep");
    QVERIFY(!wiz_->busy());
    QCOMPARE(wiz_->statusText(CalibrationWizard::kRateTable),
             QStringLiteral("No rate step to capture: add one to the table."));

    // One pose is no calibration: Store refuses it, as Use does.
    wiz_->showStep(CalibrationWizard::kResults);
    click(wiz_, "computeResults");
    QVERIFY(wiz_->solution() && wiz_->solution()->verdict == device::Verdict::Fail);
    const std::size_t stored = fast_->module()->storedCalibration().size();
    wiz_->showStep(CalibrationWizard::kSave);
    click(wiz_, "storeOnDevice");
    QCOMPARE(wiz_->statusText(CalibrationWizard::kSave),
             QStringLiteral("A failed calibration is not stored on the device."));
    QTest::qWait(300);
    QCOMPARE(fast_->module()->storedCalibration().size(), stored);

    // Skip during a warm-up: the step says skipped, not that the warm-up was captured.
    wiz_->showStep(CalibrationWizard::kTemperature);
    click(wiz_, "startTemperature");
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing, 10000);
    click(wiz_, "skipTemperature");
    QTRY_VERIFY_WITH_TIMEOUT(!wiz_->busy(), 5000);
    QTest::qWait(300);  // refresh ticks: a late report of the warm-up would show now
    QVERIFY(wiz_->capture().temperatureSkipped());
    QCOMPARE(wiz_->statusText(CalibrationWizard::kTemperature), QStringLiteral("Skipped."));
}

// Connect pressed again during a window (the same port, which asks nothing, or another one):
// the capture pauses as for a lost link and resumes once the module is still again, rather
// than going on across the change and averaging the knock of a re-seated cable into the pose.
void TestCalibrationWizard::aNewConnectionPausesTheCapture() {
    auto reconnect = [this] {
        auto t = std::make_unique<test::FastVirtualTransport>(kActSpeed);
        t->module()->setPose(device::CalibrationPose::ZUp);
        fast_ = t.get();
        ws_->useTransport(std::move(t));
    };
    reconnect();  // the first module again, after the other one of the tests before
    wiz_->startOver();
    QTRY_VERIFY_WITH_TIMEOUT(ws_->link()->deviceInfo() && !wiz_->unitMismatch(), 10000);
    wiz_->showStep(CalibrationWizard::kPoses);
    QSignalSpy said(wiz_, &CalibrationWizard::activity);
    wiz_->capturePose(4);  // +Z up
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Capturing &&
                                 wiz_->capture().capturedSamples() > 20,
                             20000);
    reconnect();
    const int kept = wiz_->capture().capturedSamples();
    QVERIFY(kept > 20);
    QVERIFY2(wiz_->capture().state() == CaptureState::Settling ||
                 wiz_->capture().state() == CaptureState::Paused,
             device::toString(wiz_->capture().state()));
    QVERIFY(std::any_of(said.begin(), said.end(), [](const QList<QVariant>& args) {
        return args.at(0).toString().contains(QStringLiteral("capture paused"));
    }));
    fast_->setSpeed(kSpeed);
    QTRY_VERIFY_WITH_TIMEOUT(wiz_->capture().state() == CaptureState::Done, kTimeoutMs);
    QVERIFY(wiz_->capture().poses()[4].valid);
    QCOMPARE(wiz_->capture().poses()[4].samples, wiz_->capture().requiredSamples());
}

QTEST_MAIN(TestCalibrationWizard)
#include "test_calibration_wizard.moc"
