// The walker profile dialog driven as an operator does, offscreen: Walk ▸ Edit… opens it, the
// fields show the walker, typed values come back in the profile, and the next replay's steps
// are as long as SL = K·(a_max − a_min)^p gives with the typed K and p (computed here from each
// step's own peaks).
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <cmath>
#include <functional>
#include <memory>

#include "beltnav/device/live_processor.h"
#include "beltnav/device/scenario.h"
#include "beltnav/device/truth.h"
#include "beltnav/device/walk_session.h"
#include "beltnav/device/walker_profile.h"
#include "beltnav/widgets/known_distance_dialog.h"
#include "beltnav/widgets/replay_bar.h"
#include "beltnav/widgets/walk_page.h"
#include "beltnav/widgets/walker_profile_dialog.h"
#include "test_support.h"
#include "workstation.h"

using namespace beltnav;

namespace {
// The simulated unit's true calibration, as the walk page takes it.
device::CalibrationFile calibrationFile(const device::Truth& truth) {
    device::CalibrationFile f;
    f.calibration = device::toCoreCalibration(truth.calibration);
    return f;
}

// Records `scenario` to `path`, puts its unit's true calibration in effect and replays it on
// the page as fast as it goes, to its end; the truth in `truth`. False (and why, as a warning)
// when any of that fails.
bool replayScenario(widgets::WalkPage* page, const device::Scenario& scenario, const QString& path,
                    device::Truth* truth) {
    QString error;
    if (!device::recordScenario(scenario, path, truth, &error)) {
        qWarning("%s", qPrintable(error));
        return false;
    }
    page->setCalibrationFile(calibrationFile(*truth));
    QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
    if (!page->startReplay(path, 0.0, &error)) {
        qWarning("%s", qPrintable(error));
        return false;
    }
    return finished.wait(60000);
}

// Replaces a spin box's text as typed keys do.
void typeInto(QWidget* field, const QString& text) {
    field->setFocus();
    QTest::keyClick(field, Qt::Key_A, Qt::ControlModifier);
    QTest::keyClicks(field, text);
    QTest::keyClick(field, Qt::Key_Tab);
}
}  // namespace

class TestWalkerProfile : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { beltnav::test::startWithAFreshProfile(); }
    // Each test drives a fresh workstation on its walk page, on the virtual module.
    void init() {
        app::Workstation::Options options;
        options.force_virtual = true;
        options.page = QStringLiteral("walk");
        ws_ = std::make_unique<app::Workstation>(options);
        ws_->show();
    }
    void cleanup() { ws_.reset(); }

    // A walker fitted at three paces holds a K(f) table: the dialog shows it and, while the
    // model is speed-adaptive, does not offer K and dK/df, which the table replaces; OK keeps
    // it. Fixed K makes K editable again.
    void tabulatedProfileShowsItsTable() {
        auto* page = ws_->walkPage();
        device::WalkerProfile start;
        start.name = QStringLiteral("Three paces");
        start.speed_adaptive = true;
        start.step_length.k_table = {{1.151, 0.3236}, {1.831, 0.4416}, {2.169, 0.4403}};
        page->setProfile(start);
        QVERIFY(editProfile([](widgets::WalkerProfileDialog* dialog) {
            QVERIFY(dialog);
            auto* table = dialog->findChild<QLabel*>("profileKTable");
            auto* k = dialog->findChild<QDoubleSpinBox*>("profileK");
            auto* slope = dialog->findChild<QDoubleSpinBox*>("profileSlope");
            auto* model = dialog->findChild<QComboBox*>("profileModel");
            QVERIFY(table && k && slope && model);
            QVERIFY2(table->text().startsWith(
                         QStringLiteral("0.3236 at 1.15 Hz, 0.4416 at 1.83 Hz, 0.4403 at 2.17 Hz")),
                     qPrintable(table->text()));
            QVERIFY(table->isEnabled() && !k->isEnabled() && !slope->isEnabled());
            // K shows the table's K at the reference frequency, and follows it: at a pace of
            // the table, that pace's K.
            auto* f_ref = dialog->findChild<QDoubleSpinBox*>("profileReferenceCadence");
            QVERIFY(f_ref);
            QCOMPARE(f_ref->value(), 1.80);
            QVERIFY2(k->value() > 0.4403 && k->value() < 0.4416, qPrintable(k->text()));
            f_ref->setValue(2.17);
            QCOMPARE(k->value(), 0.4403);
            f_ref->setValue(1.15);
            QCOMPARE(k->value(), 0.3236);
            f_ref->setValue(1.80);
            dialog->grab().save(test::testOutputDir() + "/walker_profile_table.png");
            model->setCurrentIndex(0);
            QVERIFY(!table->isEnabled() && k->isEnabled() && !slope->isEnabled());
            model->setCurrentIndex(1);
            dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        }));
        QCOMPARE(page->profile().step_length.k_table.size(), std::size_t(3));
        QCOMPARE(page->profile().step_length.k_table[1].k, 0.4416);
        QVERIFY(page->profile().speed_adaptive);

        // A walker without one has no such row.
        page->setProfile(device::WalkerProfile{});
        QVERIFY(editProfile([](widgets::WalkerProfileDialog* dialog) {
            QVERIFY(dialog);
            QVERIFY(!dialog->findChild<QLabel*>("profileKTable"));
            dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Cancel)->click();
        }));
    }

    void editedExponentDrivesTheNextWalk() {
        auto* page = ws_->walkPage();
        QVERIFY(page);
        device::WalkerProfile start;
        start.name = QStringLiteral("Tester");
        page->setProfile(start);

        QVERIFY(editProfile([&](widgets::WalkerProfileDialog* dialog) {
            QVERIFY(dialog);
            auto* k = dialog->findChild<QDoubleSpinBox*>("profileK");
            auto* p = dialog->findChild<QDoubleSpinBox*>("profileExponent");
            auto* name = dialog->findChild<QLineEdit*>("profileName");
            QVERIFY(k && p && name);
            // The fields show the walker being edited.
            BELTNAV_COMPARE_NEAR(k->value(), start.step_length.k, 1e-9);
            BELTNAV_COMPARE_NEAR(p->value(), 0.25, 1e-9);
            typeInto(k, QStringLiteral("0.3100"));
            typeInto(p, QStringLiteral("1.40"));
            name->setFocus();
            QTest::keyClick(name, Qt::Key_A, Qt::ControlModifier);
            QTest::keyClicks(name, QStringLiteral("Shuffler"));
            dialog->grab().save(test::testOutputDir() + "/walker_profile_dialog.png");
            dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        }));
        QCOMPARE(page->profile().name, QStringLiteral("Shuffler"));
        BELTNAV_COMPARE_NEAR(page->profile().step_length.k, 0.31, 1e-9);
        BELTNAV_COMPARE_NEAR(page->profile().step_length.exponent, 1.4, 1e-9);
        // Renamed, not copied: the walker list holds Shuffler and no Tester any more.
        auto* walkers = page->findChild<QComboBox*>(QStringLiteral("walkerProfile"));
        QVERIFY(walkers);
        QCOMPARE(walkers->findText(QStringLiteral("Tester")), -1);
        QVERIFY(walkers->findText(QStringLiteral("Shuffler")) >= 0);

        // OK on a fitted walker changes nothing, though the fields show rounded values.
        device::WalkerProfile fitted = page->profile();
        fitted.step_length.k = 0.123456789;
        fitted.step_length.exponent = 1.18347;
        page->setProfile(fitted);
        QVERIFY(editProfile([](widgets::WalkerProfileDialog* dialog) {
            QVERIFY(dialog);
            dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        }));
        QCOMPARE(page->profile().step_length.k, 0.123456789);
        QCOMPARE(page->profile().step_length.exponent, 1.18347);
        fitted.step_length.k = 0.31;  // back to the edited values the walk below checks
        fitted.step_length.exponent = 1.4;
        page->setProfile(fitted);

        // The next walk uses them: replay a simulated line walk and recompute every step.
        QTemporaryDir dir;
        const QString rec = dir.filePath("line.bnrec");
        device::Truth truth;
        QString error;
        QVERIFY2(device::recordScenario(device::straightWalkScenario(10.0, 5), rec, &truth, &error),
                 qPrintable(error));
        page->setCalibrationFile(calibrationFile(truth));
        page->replayBar()->setSpeed(0.0);
        QSignalSpy finished(page->processor(), &device::LiveProcessor::replayFinished);
        QVERIFY2(page->startReplay(rec, 0.0, &error), qPrintable(error));
        QVERIFY(finished.wait(60000));
        const auto& steps = page->processor()->pipeline().steps();
        QVERIFY(steps.size() >= 10);
        const double end = core::StepLengthSettings{}.walk_end_fraction;
        for (std::size_t i = 0; i < steps.size(); ++i) {
            const auto& s = steps[i];
            const double factor = (std::isnan(s.period_s) || s.event.flushed) ? end : 1.0;
            const double want =
                factor * 0.31 * std::pow(s.event.a_max_mps2 - s.event.a_min_mps2, 1.4);
            BELTNAV_COMPARE_NEAR(s.length_m, want, 1e-9);
        }
    }

    // Walk ▸ Known distance… twice, as an operator calibrates a walker at two paces: a slow
    // 14.7 m walk fits K, then a brisk one with "Fit the exponent p too". The simulator's
    // pendulum walkers (loading dip off) give Weinberg's 1/4 (as `fit-k --fit-exponent` finds,
    // test cli, which also fits the default walker), and the fitted profile must walk both
    // distances to 1 %.
    void knownDistanceFitsTheExponentFromTwoPaces() {
        auto* page = ws_->walkPage();
        device::WalkerProfile start;
        start.name = QStringLiteral("Two paces");
        page->setProfile(start);
        page->replayBar()->setSpeed(0.0);
        QTemporaryDir dir;
        int dialogs = 0;
        for (const double speed : {0.7, 1.5}) {
            device::Scenario sc = device::straightWalkScenario(14.7, 3);
            sc.walker.speed_mps = speed;
            sc.walker.loading_dip_m = 0.0;
            device::Truth truth;
            QVERIFY(replayScenario(
                page, sc, dir.filePath(QStringLiteral("walk-%1.bnrec").arg(speed)), &truth));
            const bool second = speed > 1.0;
            QTimer::singleShot(0, this, [&, second] {
                auto* dialog = QApplication::activeModalWidget();
                QVERIFY(dialog);
                auto* distance = dialog->findChild<QLineEdit*>("knownDistance");
                auto* exponent = dialog->findChild<QCheckBox*>("fitExponent");
                QVERIFY(distance && exponent);
                // A straight walk: no word of turning.
                QVERIFY(dialog->findChild<QLabel*>("knownDistanceNotStraight")->isHidden());
                typeInto(distance, QStringLiteral("14.70"));
                if (second) {
                    QTest::mouseClick(exponent, Qt::LeftButton);
                    QVERIFY(exponent->isChecked());
                    QTest::qWait(50);  // the relayout the new result line asks for
                    dialog->grab().save(test::testOutputDir() + "/known_distance_exponent.png");
                }
                dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
                ++dialogs;
            });
            QTest::mouseClick(page->findChild<QPushButton*>("knownDistance"), Qt::LeftButton);
        }
        QCOMPARE(dialogs, 2);
        const device::WalkerProfile fitted = page->profile();
        qInfo("two paces: K %.4f, p %.2f (%s)", fitted.step_length.k, fitted.step_length.exponent,
              qPrintable(fitted.fit_note));
        QVERIFY2(fitted.fit_note.contains("exponent"), qPrintable(fitted.fit_note));
        QVERIFY(std::abs(fitted.step_length.exponent - 0.25) <= 0.05);
        QVERIFY(!fitted.speed_adaptive);
        // Both walks reproduced: the note's RMS of the relative distance errors.
        const QRegularExpressionMatch rms =
            QRegularExpression(QStringLiteral("RMS ([0-9.]+) %")).match(fitted.fit_note);
        QVERIFY2(rms.hasMatch(), qPrintable(fitted.fit_note));
        QVERIFY(rms.captured(1).toDouble() < 1.0);
        QVERIFY2(fitted.fit_note.contains("on 2 walk"), qPrintable(fitted.fit_note));

        // Known distance again on the walk still shown: given again, not added a third time;
        // and another walker starts from its own walks, none of Two paces'.
        auto fitOnce = [&](bool exponent_too) {
            QTimer::singleShot(0, this, [&, exponent_too] {
                auto* dialog = QApplication::activeModalWidget();
                QVERIFY(dialog);
                typeInto(dialog->findChild<QLineEdit*>("knownDistance"), QStringLiteral("14.70"));
                if (exponent_too)
                    QTest::mouseClick(dialog->findChild<QCheckBox*>("fitExponent"), Qt::LeftButton);
                dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
            });
            QTest::mouseClick(page->findChild<QPushButton*>("knownDistance"), Qt::LeftButton);
        };
        fitOnce(true);
        QVERIFY2(page->profile().fit_note.contains("on 2 walk"),
                 qPrintable(page->profile().fit_note));
        device::WalkerProfile other;
        other.name = QStringLiteral("Other");
        page->setProfile(other);
        fitOnce(false);
        QCOMPARE(page->profile().name, QStringLiteral("Other"));
        QVERIFY2(page->profile().fit_note.contains("1 walk"), qPrintable(page->profile().fit_note));
    }

    // A walk round corners is not the straight walk the fit assumes. The dialog says how far
    // it turned, against the simulator's true path, and still takes a distance measured
    // along the path.
    void knownDistanceWarnsOfAWalkThatTurned() {
        auto* page = ws_->walkPage();
        page->replayBar()->setSpeed(0.0);
        QTemporaryDir dir;
        device::Truth truth;
        QVERIFY(replayScenario(page, device::rectangleWalkScenario(10.0, 4.0, 5),
                               dir.filePath(QStringLiteral("corners.bnrec")), &truth));
        // The true turn: the range of the true steps' headings, unwrapped.
        QVERIFY(truth.steps.size() > 10);
        double heading = truth.steps.front().heading_rad;
        double lo = heading;
        double hi = heading;
        for (std::size_t i = 1; i < truth.steps.size(); ++i) {
            heading += std::remainder(truth.steps[i].heading_rad - truth.steps[i - 1].heading_rad,
                                      2.0 * core::kPi);
            lo = std::min(lo, heading);
            hi = std::max(hi, heading);
        }
        const double true_deg = (hi - lo) * core::kRadToDeg;
        QVERIFY2(true_deg > 180.0, qPrintable(QString::number(true_deg)));  // three corners
        QString said;
        bool shown = false;
        bool ok_enabled = false;
        QTimer::singleShot(0, this, [&] {
            auto* dialog = QApplication::activeModalWidget();
            QVERIFY(dialog);
            const auto* warning = dialog->findChild<QLabel*>("knownDistanceNotStraight");
            QVERIFY(warning);
            shown = warning->isVisibleTo(dialog);
            said = warning->text();
            typeInto(dialog->findChild<QLineEdit*>("knownDistance"), QStringLiteral("26.0"));
            auto* ok = dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok);
            ok_enabled = ok->isEnabled();
            dialog->grab().save(test::testOutputDir() + "/known_distance_not_straight.png");
            dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Cancel)->click();
        });
        QTest::mouseClick(page->findChild<QPushButton*>("knownDistance"), Qt::LeftButton);
        QVERIFY(shown);
        QVERIFY(ok_enabled);  // a warning, not a refusal
        const QRegularExpressionMatch m =
            QRegularExpression(QStringLiteral("turned through (\\d+)°")).match(said);
        QVERIFY2(m.hasMatch(), qPrintable(said));
        qInfo("turned %s° on the dead-reckoned steps, %.1f° true", qPrintable(m.captured(1)),
              true_deg);
        QVERIFY2(std::abs(m.captured(1).toDouble() - true_deg) < 10.0, qPrintable(said));
        page->stopReplay();
    }

    // Profiles on disk that cannot all be read. One with K 12.5 (beyond what a profile may
    // hold) is left out of the walk page's list, named on the activity line, and kept in the
    // file when the page saves; the others load as before. A file that is no JSON at all is
    // put aside under a new name instead of being saved over. Both used to end with the
    // default walker written over every profile.
    void unreadableProfilesAreNotSavedOver() {
        ws_.reset();
        const QString path = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) +
                             QStringLiteral("/walkers.json");
        const QByteArray file =
            R"({"format": "beltnav-walkers", "version": 1, "current": "Bob", "profiles": [)"
            R"({"name": "Anna", "model": "fixed-k", "k": 0.52},)"
            R"({"name": "Bob", "model": "fixed-k", "k": 12.5}]})";
        auto write = [&](const QByteArray& bytes) {
            QFile f(path);
            return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
        };
        auto read = [&] {
            QFile f(path);
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        };
        QVERIFY(write(file));
        init();
        auto* page = ws_->walkPage();
        QSignalSpy activity(page, &widgets::WalkPage::activity);
        QTRY_VERIFY(!activity.isEmpty());
        QVERIFY2(activity.front().at(0).toString().contains(QStringLiteral("Bob")),
                 qPrintable(activity.front().at(0).toString()));
        auto* combo = page->findChild<QComboBox*>(QStringLiteral("walkerProfile"));
        QVERIFY(combo);
        QCOMPARE(combo->count(), 1);
        QCOMPARE(combo->itemText(0), QStringLiteral("Anna"));
        QCOMPARE(page->profile().step_length.k, 0.52);
        QString error;
        const auto saved = device::loadWalkerProfiles(path, &error);
        QVERIFY(saved && saved->find(QStringLiteral("Anna")));
        QVERIFY2(read().contains(R"("k": 12.5)"), read().constData());  // Bob is still there

        const QByteArray garbage = "{\"profiles\": [ cut off here";
        QVERIFY(write(garbage));
        ws_.reset();
        init();
        page = ws_->walkPage();
        QSignalSpy activity2(page, &widgets::WalkPage::activity);
        QTRY_VERIFY(!activity2.isEmpty());
        const QString said = activity2.front().at(0).toString();
        const QRegularExpression aside(QStringLiteral("walkers\\.json\\.unreadable-\\d{8}-\\d{6}"));
        const QRegularExpressionMatch m = aside.match(said);
        QVERIFY2(m.hasMatch(), qPrintable(said));
        QFile kept(QFileInfo(path).dir().filePath(m.captured(0)));
        QVERIFY(kept.open(QIODevice::ReadOnly));
        QCOMPARE(kept.readAll(), garbage);
        QVERIFY(kept.remove());
        QCOMPARE(page->profile().name, device::WalkerProfile{}.name);
    }

    // The known-distance dialog with a walk of two detected steps: 50 m typed gives a K no
    // profile may hold, so the result line says why and OK is disabled; 1 m fits.
    void knownDistanceRefusesAnImpossibleK() {
        std::vector<core::StepEvent> steps(2);
        for (int i = 0; i < 2; ++i) {
            steps[i].index = i;
            steps[i].t_s = 0.5 * (i + 1);
            steps[i].a_max_mps2 = 12.0;
            steps[i].a_min_mps2 = 8.0;
        }
        device::WalkerProfile walker;
        widgets::KnownDistanceDialog dialog(walker, steps, {});
        auto* ok = dialog.findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok);
        auto* result = dialog.findChild<QLabel*>(QStringLiteral("knownDistanceResult"));
        QVERIFY(ok && result);
        // Nothing typed yet: Enter must not fit K to a distance nobody measured.
        QVERIFY(!ok->isEnabled());
        QVERIFY2(result->text().startsWith(QStringLiteral("Type the distance walked")),
                 qPrintable(result->text()));
        dialog.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dialog));
        QTest::keyClick(&dialog, Qt::Key_Return);
        QVERIFY(dialog.isVisible());  // not accepted
        // A click into the box and a number typed: the box takes it as it is (a spin box with
        // an "empty" text refused every digit until that text was selected away).
        auto* distance = dialog.findChild<QLineEdit*>(QStringLiteral("knownDistance"));
        QVERIFY(distance);
        QTest::mouseClick(distance, Qt::LeftButton, {}, QPoint(distance->width() - 8, 6));
        QTest::keyClicks(distance, QStringLiteral("1"));
        QCOMPARE(distance->text(), QStringLiteral("1"));
        QVERIFY(ok->isEnabled());
        QTest::keyClick(distance, Qt::Key_Return);  // typed: Enter takes it
        QVERIFY(!dialog.isVisible());
        QCOMPARE(dialog.result(), int(QDialog::Accepted));
        // K · 4^(1/4) per step, the first a walk end at walk_end_fraction: a closed form.
        const double per_k = std::pow(4.0, 0.25) * (1.0 + walker.step_length.walk_end_fraction);
        dialog.setDistance_m(50.0);
        QVERIFY(50.0 / per_k > device::kMaxStepLengthK);
        QVERIFY(!ok->isEnabled());
        QVERIFY2(result->text().contains(QStringLiteral("at most 10")), qPrintable(result->text()));
        dialog.setDistance_m(1.0);
        QVERIFY(ok->isEnabled());
        QVERIFY2(result->text().contains(QString::number(1.0 / per_k, 'f', 4)),
                 qPrintable(result->text()));
    }

    // The result line says how far one miscounted step moves K: refit with one step fewer
    // and one more, and the mean change matches what the dialog said.
    void knownDistanceSaysWhatOneStepCosts() {
        const auto walk = [](int n) {
            std::vector<core::StepEvent> steps(static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i) {
                steps[i].index = i;
                steps[i].t_s = 0.55 * (i + 1);
                steps[i].a_max_mps2 = 12.0;
                steps[i].a_min_mps2 = 8.0;
            }
            return steps;
        };
        const device::WalkerProfile walker;
        const auto k_for = [&](int n) {
            widgets::KnownDistanceDialog dialog(walker, walk(n), {});
            dialog.setDistance_m(14.7);  // shorter than advised, accepted
            const auto p = dialog.fitted();
            return p ? p->step_length.k : core::kNaN;
        };
        const int n = 24;
        widgets::KnownDistanceDialog dialog(walker, walk(n), {});
        dialog.setDistance_m(14.7);
        QVERIFY(dialog.findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->isEnabled());
        const QString text =
            dialog.findChild<QLabel*>(QStringLiteral("knownDistanceResult"))->text();
        const QRegularExpression said(
            QStringLiteral("(\\d+) steps: one more or less would move K by "
                           "about (\\d+\\.\\d) %"));
        const QRegularExpressionMatch m = said.match(text);
        QVERIFY2(m.hasMatch(), qPrintable(text));
        QCOMPARE(m.captured(1).toInt(), n);
        const double k = k_for(n);
        const double change_pct =
            50.0 * (std::abs(k_for(n - 1) / k - 1.0) + std::abs(k_for(n + 1) / k - 1.0));
        qInfo("one step: said %s %%, refit %.3f %%", qPrintable(m.captured(2)), change_pct);
        QVERIFY2(std::abs(m.captured(2).toDouble() - change_pct) < 0.06,  // 0.05 of rounding
                 qPrintable(QStringLiteral("%1 against %2").arg(text).arg(change_pct)));
    }

  private:
    /// Opens Walker ▸ Edit… on the walk page and hands the modal dialog to `handle`, which
    /// closes it; true when it ran.
    bool editProfile(std::function<void(widgets::WalkerProfileDialog*)> handle) {
        // Shared, not on this stack: if no dialog opens, the timer fires after we return.
        auto ran = std::make_shared<bool>(false);
        QTimer::singleShot(0, this, [ran, handle = std::move(handle)] {
            handle(qobject_cast<widgets::WalkerProfileDialog*>(QApplication::activeModalWidget()));
            *ran = true;
        });
        QTest::mouseClick(ws_->walkPage()->findChild<QPushButton*>("editProfile"), Qt::LeftButton);
        return *ran;
    }

    std::unique_ptr<app::Workstation> ws_;
};

QTEST_MAIN(TestWalkerProfile)
#include "test_walker_profile.moc"
