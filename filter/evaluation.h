// Per-feature evaluation of a dynamic-feature filter against the simulator's ground truth: a keypoint
// is truly moving if the moving mask is set at its pixel (also reported: against the mask of
// dynamic instances, i.e. every pixel of a person or mover, moving or not). A removed (dynamic)
// keypoint is a positive.
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "filter/dynamic_filter.h"

namespace doe::filter {

struct Confusion {
  long tp = 0;  // truly moving, removed
  long fp = 0;  // truly static, removed
  long fn = 0;  // truly moving, kept
  long tn = 0;  // truly static, kept
  double Precision() const { return tp + fp > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 0.0; }
  double Recall() const { return tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 0.0; }
  double F1() const {
    const double p = Precision(), r = Recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  void Add(const Confusion& o) { tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn; }
};

struct Evaluation {
  Confusion moving;             // truth: the moving mask
  Confusion dynamic_instance;   // truth: the pixel belongs to a dynamic object
  long static_total = 0, static_kept = 0;              // truly static (not moving) keypoints, and kept
  long static_in_box_total = 0, static_in_box_kept = 0;  // ... of them inside a detector box
  double StaticKept() const { return static_total ? static_cast<double>(static_kept) / static_total : 0.0; }
  double StaticInBoxKept() const {
    return static_in_box_total ? static_cast<double>(static_in_box_kept) / static_in_box_total : 0.0;
  }
  void Add(const Evaluation& o);
};

// Ground truth of one keypoint.
struct KeypointTruth {
  bool moving = false;
  bool dynamic_instance = false;
};

// Looks up each keypoint's pixel (rounded) in the moving mask (CV_8U, non-zero = moving) and the
// instance mask (CV_16U) with `dynamic_ids` (indexed by instance id: true for people and movers).
std::vector<KeypointTruth> TruthAt(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& moving,
                                   const cv::Mat& instance, const std::vector<bool>& dynamic_ids);

Evaluation Evaluate(const FilterReport& report, const std::vector<KeypointTruth>& truth);

}  // namespace doe::filter
