// Per-feature evaluation of a dynamic-feature filter against the simulator's ground truth: a keypoint
// is truly moving if the moving mask is set at its pixel (also reported: against the mask of
// dynamic instances, i.e. every pixel of a person or mover, moving or not). A removed (dynamic)
// keypoint is a positive. A static keypoint within kSilhouettePx of a moving pixel sits on a moving
// silhouette: its corner may be formed by the moving body's outline against the background, so
// the false positives among them are counted apart as well.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "filter/dynamic_filter.h"

namespace doe::filter {

// The ratios below are NaN when undefined (0/0: no keypoint removed for precision, no moving keypoint
// for recall, no static keypoint in a box for StaticInBoxKept): reports print them as "-", JSON as null,
// rather than a 0 that would read as a measured failure.
inline double Ratio(long num, long den) { return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : NAN; }

struct Confusion {
  long tp = 0;  // truly moving, removed
  long fp = 0;  // truly static, removed
  long fn = 0;  // truly moving, kept
  long tn = 0;  // truly static, kept
  double Precision() const { return Ratio(tp, tp + fp); }
  double Recall() const { return Ratio(tp, tp + fn); }
  double F1() const {
    const double p = Precision(), r = Recall();
    if (!std::isfinite(p) || !std::isfinite(r)) return NAN;
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  void Add(const Confusion& o) { tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn; }
};

struct Evaluation {
  Confusion moving;             // truth: the moving mask
  Confusion dynamic_instance;   // truth: the pixel belongs to a dynamic object
  long static_total = 0, static_kept = 0;              // truly static (not moving) keypoints, and kept
  long static_in_box_total = 0, static_in_box_kept = 0;  // ... of them inside a detector box
  long static_at_silhouette = 0, fp_at_silhouette = 0;   // ... of them on a moving silhouette, and removed
  double StaticKept() const { return Ratio(static_kept, static_total); }
  double StaticInBoxKept() const { return Ratio(static_in_box_kept, static_in_box_total); }
  // Precision with the false positives on moving silhouettes left out (neither right nor wrong).
  double PrecisionOffSilhouettes() const { return Ratio(moving.tp, moving.tp + moving.fp - fp_at_silhouette); }
  void Add(const Evaluation& o);
};

// Ground truth of one keypoint.
struct KeypointTruth {
  bool moving = false;
  bool dynamic_instance = false;
  bool at_silhouette = false;  // not moving, but a moving pixel lies within kSilhouettePx (FAST's circle)
};

inline constexpr int kSilhouettePx = 3;

// Looks up each keypoint's pixel (rounded) in the moving mask (CV_8U, non-zero = moving) and the
// instance mask (CV_16U) with `dynamic_ids` (indexed by instance id: true for people and movers).
std::vector<KeypointTruth> TruthAt(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& moving,
                                   const cv::Mat& instance, const std::vector<bool>& dynamic_ids);

Evaluation Evaluate(const FilterReport& report, const std::vector<KeypointTruth>& truth);

}  // namespace doe::filter
