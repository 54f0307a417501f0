// Evaluation metrics against hand-computed cases.
#include <QtTest>

#include "beltnav/core/metrics.h"
#include "test_support.h"

using namespace beltnav;
using V2 = Eigen::Vector2d;

class TestMetrics : public QObject {
    Q_OBJECT
  private slots:
    void stepMatching();
    void stepMatchingIsOneToOne();
    void stepMatchingWithLag();
    void mutualNearestMatching();
    void distanceAndPaths();
};

void TestMetrics::stepMatching() {
    const std::vector<double> ref{1.0, 2.0, 3.0, 4.0};
    const std::vector<double> det{0.9, 2.2, 2.5, 4.5, 6.0};
    // 0.9↔1.0 (−0.1), 2.2↔2.0 (+0.2); 2.5 is 0.5 from 3.0; 4.5 is 0.5 from 4.0.
    const auto r = core::matchSteps(ref, det, 0.3);
    QCOMPARE(r.true_positives, 2);
    QCOMPARE(r.false_positives, 3);
    QCOMPARE(r.false_negatives, 2);
    BELTNAV_COMPARE_NEAR(r.precision, 2.0 / 5.0, 1e-12);
    BELTNAV_COMPARE_NEAR(r.recall, 2.0 / 4.0, 1e-12);
    BELTNAV_COMPARE_NEAR(r.f1, 2.0 * 0.4 * 0.5 / 0.9, 1e-12);
    BELTNAV_COMPARE_NEAR(r.mean_offset_s, 0.05, 1e-12);
    BELTNAV_COMPARE_NEAR(r.mean_abs_offset_s, 0.15, 1e-12);
    QCOMPARE(r.match_of_detection, (std::vector<int>{0, 1, -1, -1, -1}));
    const auto none = core::matchSteps({}, {}, 0.3);
    QVERIFY(std::isnan(none.precision) && std::isnan(none.recall) && std::isnan(none.f1));
    // Nothing found, or nothing right: F1 is 0, as precision·recall says, not NaN.
    const auto missed = core::matchSteps(ref, std::vector<double>{}, 0.3);
    QCOMPARE(missed.recall, 0.0);
    QCOMPARE(missed.f1, 0.0);
    const auto wrong = core::matchSteps(ref, std::vector<double>{1.5, 2.5, 3.5}, 0.3);
    QCOMPARE(wrong.precision, 0.0);
    QCOMPARE(wrong.f1, 0.0);
}

void TestMetrics::stepMatchingIsOneToOne() {
    // Two detections near one reference: only one counts. One detection between two close
    // references: the earlier reference takes it (greedy in time order).
    auto r = core::matchSteps(std::vector<double>{1.0}, std::vector<double>{0.95, 1.05}, 0.3);
    QCOMPARE(r.true_positives, 1);
    QCOMPARE(r.false_positives, 1);
    r = core::matchSteps(std::vector<double>{1.0, 1.2}, std::vector<double>{1.15}, 0.3);
    QCOMPARE(r.true_positives, 1);
    QCOMPARE(r.match_of_detection[0], 0);
    // Boundaries are inclusive.
    r = core::matchSteps(std::vector<double>{1.0}, std::vector<double>{1.25}, 0.25);
    QCOMPARE(r.true_positives, 1);
}

void TestMetrics::mutualNearestMatching() {
    const std::vector<double> ref{1.0, 2.0, 3.0, 4.0};
    const std::vector<double> det{0.9, 2.2, 2.5, 4.5, 6.0};
    // ±0.3 s: 0.9↔1.0 and 2.2↔2.0 are mutual nearest; 2.5 is equally far from 2.0 and 3.0, so
    // its nearest is the earlier, 2.0, whose nearest is 2.2; 4.5↔4.0 is mutual but 0.5 away.
    auto r = core::matchStepsMutualNearest(ref, det, 0.3);
    QCOMPARE(r.true_positives, 2);
    QCOMPARE(r.match_of_detection, (std::vector<int>{0, 1, -1, -1, -1}));
    BELTNAV_COMPARE_NEAR(r.mean_offset_s, 0.05, 1e-12);
    // ±0.5 s adds 4.5↔4.0 (boundary inclusive); 3.0 stays unmatched, though the greedy rule
    // gives it 2.5 and scores all four.
    r = core::matchStepsMutualNearest(ref, det, 0.5);
    QCOMPARE(r.true_positives, 3);
    QCOMPARE(r.match_of_detection, (std::vector<int>{0, 1, -1, 3, -1}));
    QCOMPARE(r.false_negatives, 1);
    QCOMPARE(r.false_positives, 2);
    BELTNAV_COMPARE_NEAR(r.mean_abs_offset_s, (0.1 + 0.2 + 0.5) / 3.0, 1e-12);
    QCOMPARE(core::matchSteps(ref, det, 0.5).true_positives, 4);
    // A detection nearer to an already matched reference is not given to the next one.
    const std::vector<double> two{1.0, 2.0};
    const std::vector<double> near{1.2, 1.45};
    QCOMPARE(core::matchStepsMutualNearest(two, near, 0.6).true_positives, 1);
    QCOMPARE(core::matchSteps(two, near, 0.6).true_positives, 2);
    // Lag is removed before pairing; empty lists score nothing.
    const std::vector<double> late{1.4, 2.4, 3.4};
    QCOMPARE(core::matchStepsMutualNearest(ref, late, 0.3).true_positives, 0);
    r = core::matchStepsMutualNearest(ref, late, 0.3, 0.4);
    QCOMPARE(r.true_positives, 3);
    BELTNAV_COMPARE_NEAR(r.mean_abs_offset_s, 0.0, 1e-12);
    r = core::matchStepsMutualNearest({}, late, 0.3);
    QCOMPARE(r.false_positives, 3);
    QVERIFY(std::isnan(r.recall));
    r = core::matchStepsMutualNearest(ref, {}, 0.3);
    QCOMPARE(r.false_negatives, 4);
    QVERIFY(std::isnan(r.precision));
}

void TestMetrics::stepMatchingWithLag() {
    // A constant detector lag of 0.4 s fails a 0.3 s window until it is removed.
    const std::vector<double> ref{1.0, 2.0, 3.0};
    const std::vector<double> det{1.4, 2.4, 3.4};
    QCOMPARE(core::matchSteps(ref, det, 0.3).true_positives, 0);
    const auto r = core::matchSteps(ref, det, 0.3, 0.4);
    QCOMPARE(r.true_positives, 3);
    BELTNAV_COMPARE_NEAR(r.mean_abs_offset_s, 0.0, 1e-12);
    // Summed counts.
    core::StepMatchResult sum;
    sum.reference = 10;
    sum.detected = 8;
    sum.true_positives = 6;
    core::finishScores(sum);
    QCOMPARE(sum.false_positives, 2);
    QCOMPARE(sum.false_negatives, 4);
    BELTNAV_COMPARE_NEAR(sum.precision, 0.75, 1e-12);
    BELTNAV_COMPARE_NEAR(sum.recall, 0.6, 1e-12);
}

void TestMetrics::distanceAndPaths() {
    const auto d = core::distanceError(14.0, 14.7);
    BELTNAV_COMPARE_NEAR(d.error_m, -0.7, 1e-12);
    BELTNAV_COMPARE_NEAR(d.abs_error_m, 0.7, 1e-12);
    BELTNAV_COMPARE_NEAR(d.abs_error_percent, 100.0 * 0.7 / 14.7, 1e-12);
    QVERIFY(std::isnan(core::distanceError(1.0, 0.0).abs_error_percent));

    // The paper's rectangle, 25.2 × 7 m.
    const std::vector<V2> rect{V2(0, 0), V2(25.2, 0), V2(25.2, 7), V2(0, 7), V2(0, 0)};
    BELTNAV_COMPARE_NEAR(core::pathLength_m(rect), 64.4, 1e-12);
    const auto closed = core::closureError(rect);
    BELTNAV_COMPARE_NEAR(closed.error_m, 0.0, 1e-12);
    std::vector<V2> est = rect;
    est.back() = V2(0.3, -0.4);  // ends 0.5 m from the start
    const auto c = core::closureError(est);
    BELTNAV_COMPARE_NEAR(c.error_m, 0.5, 1e-12);
    BELTNAV_COMPARE_NEAR(c.percent_of_length, 100.0 * 0.5 / core::pathLength_m(est), 1e-12);

    // Paired RMS: errors 0, 3, 4 → sqrt((0 + 9 + 16) / 3).
    const std::vector<V2> ref{V2(0, 0), V2(1, 0), V2(2, 0)};
    const std::vector<V2> e{V2(0, 0), V2(1, 3), V2(2, -4)};
    BELTNAV_COMPARE_NEAR(core::rmsPairedError_m(e, ref), std::sqrt(25.0 / 3.0), 1e-12);
    QVERIFY(std::isnan(core::rmsPairedError_m({}, ref)));

    // Cross-track RMS to the rectangle: (12, 1) is 1 m off the bottom side, (26.2, 3) 1 m
    // outside the right side, (12.6, 3.5) 3.5 m from the two long sides.
    const std::vector<V2> pts{V2(12, 1), V2(26.2, 3), V2(12.6, 3.5)};
    BELTNAV_COMPARE_NEAR(core::rmsDistanceToPolyline_m(pts, rect),
                         std::sqrt((1.0 + 1.0 + 12.25) / 3.0), 1e-12);
    // Beyond an end of an open polyline the distance is to the end point: (−3, 4) → 5.
    const std::vector<V2> seg{V2(0, 0), V2(10, 0)};
    BELTNAV_COMPARE_NEAR(core::rmsDistanceToPolyline_m(std::vector<V2>{V2(-3, 4)}, seg), 5.0,
                         1e-12);
}

QTEST_APPLESS_MAIN(TestMetrics)
#include "test_metrics.moc"
