// Evaluation metrics for PDR results (see metrics.h).
#include "beltnav/core/metrics.h"

#include <algorithm>
#include <cmath>

namespace beltnav::core {

void finishScores(StepMatchResult& r) {
    r.false_positives = r.detected - r.true_positives;
    r.false_negatives = r.reference - r.true_positives;
    r.precision = r.detected > 0 ? r.true_positives / static_cast<double>(r.detected) : kNaN;
    r.recall = r.reference > 0 ? r.true_positives / static_cast<double>(r.reference) : kNaN;
    // 2TP / (2TP + FP + FN): the harmonic mean of precision and recall where both exist, and
    // 0 (not NaN) when nothing matched, e.g. a recording in which no step was found.
    const int denominator = 2 * r.true_positives + r.false_positives + r.false_negatives;
    r.f1 = denominator > 0 ? 2.0 * r.true_positives / denominator : kNaN;
}

StepMatchResult matchSteps(std::span<const double> reference_s, std::span<const double> detected_s,
                           double tolerance_s, double lag_s) {
    StepMatchResult r;
    r.reference = static_cast<int>(reference_s.size());
    r.detected = static_cast<int>(detected_s.size());
    r.match_of_detection.assign(detected_s.size(), -1);
    double sum = 0.0;
    double sum_abs = 0.0;
    // Detections before `next` are either matched or too early for every later reference.
    std::size_t next = 0;
    for (std::size_t i = 0; i < reference_s.size(); ++i) {
        const double ref = reference_s[i];
        while (next < detected_s.size() && detected_s[next] - lag_s < ref - tolerance_s)
            ++next;
        if (next < detected_s.size() && detected_s[next] - lag_s <= ref + tolerance_s) {
            const double off = detected_s[next] - lag_s - ref;
            r.match_of_detection[next] = static_cast<int>(i);
            ++r.true_positives;
            sum += off;
            sum_abs += std::abs(off);
            ++next;
        }
    }
    if (r.true_positives > 0) {
        r.mean_offset_s = sum / r.true_positives;
        r.mean_abs_offset_s = sum_abs / r.true_positives;
    }
    finishScores(r);
    return r;
}

namespace {

/// Index of the element of the sorted `values` nearest to x (the earlier one on a tie);
/// `values` must not be empty.
std::size_t nearestIndex(std::span<const double> values, double x) {
    const auto it = std::lower_bound(values.begin(), values.end(), x);
    if (it == values.begin())
        return 0;
    const auto i = static_cast<std::size_t>(it - values.begin());
    if (it == values.end())
        return i - 1;
    return x - values[i - 1] <= values[i] - x ? i - 1 : i;
}

}  // namespace

StepMatchResult matchStepsMutualNearest(std::span<const double> reference_s,
                                        std::span<const double> detected_s, double tolerance_s,
                                        double lag_s) {
    StepMatchResult r;
    r.reference = static_cast<int>(reference_s.size());
    r.detected = static_cast<int>(detected_s.size());
    r.match_of_detection.assign(detected_s.size(), -1);
    if (!reference_s.empty() && !detected_s.empty()) {
        std::vector<double> shifted(detected_s.begin(), detected_s.end());
        for (double& d : shifted)
            d -= lag_s;
        double sum = 0.0;
        double sum_abs = 0.0;
        for (std::size_t k = 0; k < shifted.size(); ++k) {
            const std::size_t i = nearestIndex(reference_s, shifted[k]);
            if (nearestIndex(shifted, reference_s[i]) != k)
                continue;
            const double off = shifted[k] - reference_s[i];
            if (std::abs(off) > tolerance_s)
                continue;
            r.match_of_detection[k] = static_cast<int>(i);
            ++r.true_positives;
            sum += off;
            sum_abs += std::abs(off);
        }
        if (r.true_positives > 0) {
            r.mean_offset_s = sum / r.true_positives;
            r.mean_abs_offset_s = sum_abs / r.true_positives;
        }
    }
    finishScores(r);
    return r;
}

DistanceError distanceError(double estimated_m, double true_m) {
    DistanceError e;
    e.error_m = estimated_m - true_m;
    e.abs_error_m = std::abs(e.error_m);
    e.abs_error_percent = true_m != 0.0 ? 100.0 * e.abs_error_m / std::abs(true_m) : kNaN;
    return e;
}

double pathLength_m(std::span<const Eigen::Vector2d> path) {
    double len = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i)
        len += (path[i] - path[i - 1]).norm();
    return len;
}

double rmsPairedError_m(std::span<const Eigen::Vector2d> estimated,
                        std::span<const Eigen::Vector2d> reference) {
    const std::size_t n = std::min(estimated.size(), reference.size());
    if (n == 0)
        return kNaN;
    double sq = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        sq += (estimated[i] - reference[i]).squaredNorm();
    return std::sqrt(sq / static_cast<double>(n));
}

namespace {

double squaredDistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + u * ab)).squaredNorm();
}

}  // namespace

double rmsDistanceToPolyline_m(std::span<const Eigen::Vector2d> estimated,
                               std::span<const Eigen::Vector2d> reference_polyline) {
    if (estimated.empty() || reference_polyline.empty())
        return kNaN;
    double sq = 0.0;
    for (const auto& p : estimated) {
        double best = (p - reference_polyline[0]).squaredNorm();
        for (std::size_t i = 1; i < reference_polyline.size(); ++i)
            best = std::min(best, squaredDistanceToSegment(p, reference_polyline[i - 1],
                                                           reference_polyline[i]));
        sq += best;
    }
    return std::sqrt(sq / static_cast<double>(estimated.size()));
}

ClosureError closureError(std::span<const Eigen::Vector2d> path) {
    ClosureError c;
    if (path.empty())
        return c;
    c.error_m = (path.back() - path.front()).norm();
    const double len = pathLength_m(path);
    c.percent_of_length = len > 0.0 ? 100.0 * c.error_m / len : kNaN;
    return c;
}

}  // namespace beltnav::core
