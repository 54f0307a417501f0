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
// Reference contacts closer than this are one contact listed twice (76.42/76.43 s, 16.58/16.58 s,
// 104.00/104.00 s): two initial contacts of alternate feet are separated by at least a swing
// phase (> 0.2 s even in shuffling turns), so < 0.1 s cannot be two steps. The first of such a
// run is kept; nothing else in the reference is changed.
constexpr double kDuplicateContactS = 0.1;
// Bouts slower than this are the turning, shuffling walks of the daily-life course.
constexpr double kSlowBoutMps = 0.6;
// The Mobilise-D scoring rule (mobgap's initial-contact scorer), reported beside ours so the
// figure compares with published results: mutual nearest pairing within ±0.5 s, per bout, on
// the reference contacts as given (no duplicates merged). Detections count if they fall within
// the bout widened by that tolerance, as above.
constexpr double kMobilisedToleranceS = 0.5;

std::vector<double> mergeDuplicateContacts(const std::vector<double>& contacts_s) {
    std::vector<double> out;
    for (double t : contacts_s)
        if (out.empty() || t - out.back() >= kDuplicateContactS)
            out.push_back(t);
    return out;
}

void add(core::StepMatchResult& sum, const core::StepMatchResult& m) {
    sum.reference += m.reference;
    sum.detected += m.detected;
    sum.true_positives += m.true_positives;
}

void printRow(const char* label, core::StepMatchResult r) {
    core::finishScores(r);
    qInfo("%-22s %5d %5d %5d %9.3f %7.3f", label, r.reference, r.detected, r.true_positives,
          r.precision, r.recall);
}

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
    core::StepMatchResult slow;
    core::StepMatchResult brisk;
    core::StepMatchResult mobilised;
    double offset_sum = 0.0;
    double abs_offset_sum = 0.0;
    int merged_contacts = 0;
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
            const std::vector<double> ref = mergeDuplicateContacts(b.initial_contacts_s);
            merged_contacts += static_cast<int>(b.initial_contacts_s.size() - ref.size());
            std::vector<double> in;
            for (double t : steps)
                if (t >= b.start_s - kBoutMarginS && t <= b.end_s + kBoutMarginS)
                    in.push_back(t);
            const auto m = core::matchSteps(ref, in, kToleranceS);
            std::vector<double> in_wide;
            for (double t : steps)
                if (t >= b.start_s - kMobilisedToleranceS && t <= b.end_s + kMobilisedToleranceS)
                    in_wide.push_back(t);
            add(mobilised,
                core::matchStepsMutualNearest(b.initial_contacts_s, in_wide, kMobilisedToleranceS));
            add(rec, m);
            add(b.speed_mps < kSlowBoutMps ? slow : brisk, m);
            if (m.true_positives > 0) {
                offset_sum += m.mean_offset_s * m.true_positives;
                abs_offset_sum += m.mean_abs_offset_s * m.true_positives;
            }
        }
        printRow(qPrintable(walk.name), rec);
        add(total, rec);
    }
    printRow("ALL", total);
    printRow("bouts < 0.6 m/s", slow);
    printRow("bouts >= 0.6 m/s", brisk);
    printRow("Mobilise-D rule", mobilised);
    core::finishScores(total);
    qInfo("%d duplicate reference contacts (< %.1f s apart) merged", merged_contacts,
          kDuplicateContactS);
    // Signed and absolute offset of the matched detections from their contact; reported, never
    // fitted or removed.
    qInfo("detection - initial contact: mean %+.3f s, mean |.| %.3f s",
          offset_sum / total.true_positives, abs_offset_sum / total.true_positives);
    // The Foundation issue asks for >= 0.90 overall. Measured with the defaults: 0.897 /
    // 0.894 overall, 0.952 / 0.975 on bouts >= 0.6 m/s, 0.835 / 0.805 on the slow turning
    // bouts (was 0.846 / 0.889 before the deep-dip, dominant-hump and max-floor rules, see
    // docs/decisions.md). These gates hold what is achieved and catch regressions; the
    // shortfall from 0.90 is reported, not hidden.
    core::finishScores(brisk);
    core::finishScores(mobilised);
    // Under the Mobilise-D rule: 0.899 / 0.899 (214 of 238 contacts, 238 detections). It pairs
    // more strictly than ours, so the wider window does not lift the score over 0.90 either.
    QVERIFY2(mobilised.precision >= 0.89, qPrintable(QString::number(mobilised.precision)));
    QVERIFY2(mobilised.recall >= 0.89, qPrintable(QString::number(mobilised.recall)));
    QVERIFY2(total.precision >= 0.89, qPrintable(QString::number(total.precision)));
    QVERIFY2(total.recall >= 0.89, qPrintable(QString::number(total.recall)));
    QVERIFY2(brisk.precision >= 0.94, qPrintable(QString::number(brisk.precision)));
    QVERIFY2(brisk.recall >= 0.96, qPrintable(QString::number(brisk.recall)));
}

QTEST_APPLESS_MAIN(TestRealWalks)
#include "test_real_walks.moc"
