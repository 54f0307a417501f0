// Step detection on the seven real lower-back walks of ../shared/data/mobgap-lowerback,
// scored against the INDIP reference initial contacts of each walking bout.
#include <QtTest>

#include "beltnav/core/metrics.h"
#include "beltnav/core/step_detector.h"
#include "test_support.h"

using namespace beltnav;

namespace {

// A detection matches a contact within ±0.3 s: about half the shortest step period in the
// data, so one detection can never be credited to two neighbouring contacts.
constexpr double kToleranceS = 0.3;
// Detections are scored if they fall within the bout widened by the tolerance: a detection
// that could match the bout's first or last contact is counted, any other one outside the
// bout is not scored (the reference says nothing about the time between bouts).
constexpr double kBoutMarginS = kToleranceS;

}  // namespace

class TestRealWalks : public QObject {
    Q_OBJECT
  private slots:
    void stepCountsMatchReference();
};

void TestRealWalks::stepCountsMatchReference() {
    const QStringList files = test::mobgapRecordings();
    QCOMPARE(files.size(), 7);
    const core::StepDetectorSettings settings;  // the defaults, as the workstation runs them
    core::StepMatchResult total;
    double offset_sum = 0.0;
    qInfo("%-22s %5s %5s %5s %9s %7s", "recording", "ref", "det", "TP", "precision", "recall");
    for (const QString& f : files) {
        test::RealWalk walk;
        QString err;
        QVERIFY2(test::loadRealWalk(f, walk, &err), qPrintable(err));
        core::StepDetector det(settings);
        std::vector<double> steps;
        for (const auto& smp : walk.samples) {
            if (auto ev = det.update(smp.t_s, smp.accel_mps2))
                steps.push_back(ev->t_s);
        }
        core::StepMatchResult rec;
        for (const auto& b : walk.bouts) {
            std::vector<double> in;
            for (double t : steps)
                if (t >= b.start_s - kBoutMarginS && t <= b.end_s + kBoutMarginS)
                    in.push_back(t);
            const auto m = core::matchSteps(b.initial_contacts_s, in, kToleranceS);
            rec.reference += m.reference;
            rec.detected += m.detected;
            rec.true_positives += m.true_positives;
            if (m.true_positives > 0)
                offset_sum += m.mean_offset_s * m.true_positives;
        }
        core::finishScores(rec);
        qInfo("%-22s %5d %5d %5d %9.3f %7.3f", qPrintable(walk.name), rec.reference, rec.detected,
              rec.true_positives, rec.precision, rec.recall);
        total.reference += rec.reference;
        total.detected += rec.detected;
        total.true_positives += rec.true_positives;
    }
    core::finishScores(total);
    qInfo("%-22s %5d %5d %5d %9.3f %7.3f", "ALL", total.reference, total.detected,
          total.true_positives, total.precision, total.recall);
    // The zero crossing sits close to initial contact; report the lag, never fit it.
    qInfo("mean lag of the detected crossing after initial contact: %.3f s",
          offset_sum / total.true_positives);
    QVERIFY2(total.precision >= 0.90, qPrintable(QString::number(total.precision)));
    QVERIFY2(total.recall >= 0.90, qPrintable(QString::number(total.recall)));
}

QTEST_APPLESS_MAIN(TestRealWalks)
#include "test_real_walks.moc"
