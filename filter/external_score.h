// Scoring a dynamic-feature filter that is not doe's (`doe score`): its decisions, read from files,
// measured against a rendered dataset's ground truth exactly as `doe filter` measures its own.
//  - Keypoints: a CSV with one row per keypoint the filter judged (timestamp, x, y, label); each is
//    looked up in the moving and instance masks (filter/evaluation.h: TruthAt) and in the dataset's
//    detector boxes (for "static kept in boxes"), so doe filter's own features.csv scores to its
//    metrics.json figures exactly.
//  - Masks: one 8-bit PNG per frame, non-zero = dynamic; pixel precision, recall and IoU against the
//    moving mask and against the mask of dynamic instances, strict and with the pixels within
//    kBoundaryBandPx of the truth's boundary left out (the "void" band segmentation benchmarks use).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/tum_dataset.h"
#include "filter/evaluation.h"

namespace doe::filter {

// One keypoint an external filter judged.
struct JudgedKeypoint {
  float x = 0, y = 0;
  bool dynamic = false;
};

// The judged keypoints of a dataset, by frame (index into dataset.frames()).
struct JudgedKeypoints {
  std::vector<std::vector<JudgedKeypoint>> frames;
  long rows = 0;
  long frames_listed = 0;  // frames with at least one row
};

// Reads FILE.csv: an optional header line naming the columns (timestamp, x, y and label are found by
// name, other columns ignored; without a header the first four are taken in that order), '#' comments
// and blank lines skipped, ',' separated. label: dynamic | static (also 1 | 0, removed | kept). A
// timestamp matches the dataset frame within 0.5 ms. InputError naming file and line for a stamp not
// in the dataset, a coordinate outside [-0.5, size - 0.5] or not a number, an unknown label, a short row.
JudgedKeypoints ReadJudgedKeypoints(const std::filesystem::path& file, const TumDataset& dataset, cv::Size image);

// Evaluates one frame's judged keypoints (boxes: the dynamic-class detector boxes, as doe filter's).
Evaluation EvaluateJudged(const std::vector<JudgedKeypoint>& keypoints, const cv::Mat& moving, const cv::Mat& instance,
                          const std::vector<bool>& dynamic_ids, const std::vector<cv::Rect2d>& boxes);

// Pixel counts of a predicted mask against a truth mask.
struct PixelConfusion {
  long tp = 0, fp = 0, fn = 0, tn = 0;
  double Precision() const { return Ratio(tp, tp + fp); }
  double Recall() const { return Ratio(tp, tp + fn); }
  double Iou() const { return Ratio(tp, tp + fp + fn); }
  void Add(const PixelConfusion& o) { tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn; }
};

inline constexpr int kBoundaryBandPx = 2;

// One frame's mask scores: against the moving mask and the dynamic-instance mask, each strict and
// boundary-tolerant (pixels whose (2 band + 1)^2 neighbourhood holds both truth values are left out).
struct MaskScore {
  PixelConfusion moving, moving_tolerant, instance, instance_tolerant;
  void Add(const MaskScore& o);
};

// predicted, moving, dynamic_instance: CV_8UC1, non-zero = positive, all of one size.
MaskScore ScoreMask(const cv::Mat& predicted, const cv::Mat& moving, const cv::Mat& dynamic_instance,
                    int band = kBoundaryBandPx);

// The masks of a folder by frame: DIR/<timestamp>.png (the name's stem a stamp of the dataset, within
// 0.5 ms). InputError naming the file for a stem that is no stamp or matches no frame, or two files
// for one frame. Frames without a file are left empty.
std::vector<std::filesystem::path> ListFrameMasks(const std::filesystem::path& folder, const TumDataset& dataset);

// Reads a predicted mask: an 8-bit PNG (grey, or colour / palette: non-zero in any colour channel; alpha
// ignored) of `size`,
// as CV_8UC1 0 / 255. InputError naming the file if it is missing, corrupt, not 8-bit or of another size.
cv::Mat ReadPredictedMask(const std::filesystem::path& file, cv::Size size);

// The frame of `dataset` whose stamp lies within 0.5 ms of `stamp`, or -1.
long FrameAtStamp(const TumDataset& dataset, double stamp);

}  // namespace doe::filter
