// Evaluation metrics for PDR results against a reference: step detection scores, distance
// error, RMS position error and closure error. Used by tests, benches and the report view.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "beltnav/core/types.h"

namespace beltnav::core {

/// Step detection scores. Matching is one-to-one and greedy in time order: each reference
/// step, earliest first, takes the earliest still unmatched detection d with
/// |d − lag_s − r| ≤ tolerance_s. Unmatched detections are false positives, unmatched
/// references false negatives. Offsets are (d − lag_s) − r over the matched pairs.
struct StepMatchResult {
    int reference = 0;
    int detected = 0;
    int true_positives = 0;
    int false_positives = 0;
    int false_negatives = 0;
    double precision = kNaN;  ///< TP / detected (NaN when nothing was detected)
    double recall = kNaN;     ///< TP / reference (NaN when there is no reference)
    double f1 = kNaN;  ///< harmonic mean of precision and recall; 0 if nothing matched, NaN if no
                       ///< steps at all
    double mean_offset_s = kNaN;
    double mean_abs_offset_s = kNaN;
    /// For each detection, the index of its reference step or -1 (false positive).
    std::vector<int> match_of_detection;
};

/// Both lists must be sorted ascending (s). `lag_s` is a known constant detector lag removed
/// from the detections before matching (0 = none).
StepMatchResult matchSteps(std::span<const double> reference_s, std::span<const double> detected_s,
                           double tolerance_s, double lag_s = 0.0);

/// The pairing rule of the Mobilise-D evaluation (mobgap's initial-contact scorer): a
/// detection and a reference step match when each is the other's nearest (a tie goes to the
/// earlier one) and |d − lag_s − r| ≤ tolerance_s. One-to-one by construction. Unlike the
/// greedy rule above it never pairs a detection with a reference that has a closer detection,
/// so it can match fewer; Mobilise-D scores initial contacts with it at tolerance_s = 0.5.
/// Both lists must be sorted ascending (s).
StepMatchResult matchStepsMutualNearest(std::span<const double> reference_s,
                                        std::span<const double> detected_s, double tolerance_s,
                                        double lag_s = 0.0);

/// Recomputes precision, recall and F1 from the counts (for sums over several recordings).
void finishScores(StepMatchResult& r);

/// Distance error of a walk: estimated − true (m), its absolute value, and abs % of truth.
struct DistanceError {
    double error_m = kNaN;
    double abs_error_m = kNaN;
    double abs_error_percent = kNaN;  ///< NaN when the true distance is 0
};
DistanceError distanceError(double estimated_m, double true_m);

/// Length of a polyline (m).
double pathLength_m(std::span<const Eigen::Vector2d> path);

/// RMS of |est_i − ref_i| over pairs taken at the same times (the caller pairs them, e.g. the
/// estimated position after each matched step with the reference position at that contact).
/// Uses the first min(sizes) pairs; NaN when there are none.
double rmsPairedError_m(std::span<const Eigen::Vector2d> estimated,
                        std::span<const Eigen::Vector2d> reference);

/// RMS over the estimated points of their distance to the nearest point of the reference
/// polyline (cross-track error; blind to errors along the path). NaN for no points; a
/// one-point reference is treated as a point.
double rmsDistanceToPolyline_m(std::span<const Eigen::Vector2d> estimated,
                               std::span<const Eigen::Vector2d> reference_polyline);

/// Closure error of a walk that ends where it started: |last − first| (m), and that as a %
/// of the path length.
struct ClosureError {
    double error_m = kNaN;
    double percent_of_length = kNaN;
};
ClosureError closureError(std::span<const Eigen::Vector2d> path);

}  // namespace beltnav::core
