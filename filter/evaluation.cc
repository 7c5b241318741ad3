#include "filter/evaluation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace doe::filter {

void Evaluation::Add(const Evaluation& o) {
  moving.Add(o.moving);
  dynamic_instance.Add(o.dynamic_instance);
  static_total += o.static_total, static_kept += o.static_kept;
  static_in_box_total += o.static_in_box_total, static_in_box_kept += o.static_in_box_kept;
  static_at_silhouette += o.static_at_silhouette, fp_at_silhouette += o.fp_at_silhouette;
}

std::vector<KeypointTruth> TruthAt(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& moving,
                                   const cv::Mat& instance, const std::vector<bool>& dynamic_ids) {
  DOE_CHECK(moving.type() == CV_8UC1, "moving mask must be CV_8UC1");
  DOE_CHECK(instance.empty() || (instance.type() == CV_16UC1 && instance.size() == moving.size()),
            "instance mask must be CV_16UC1 of the moving mask's size");
  std::vector<KeypointTruth> truth(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const int x = std::clamp(static_cast<int>(std::lround(keypoints[i].pt.x)), 0, moving.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(keypoints[i].pt.y)), 0, moving.rows - 1);
    truth[i].moving = moving.at<uint8_t>(y, x) != 0;
    if (!truth[i].moving) {
      const cv::Rect around = cv::Rect(x - kSilhouettePx, y - kSilhouettePx, 2 * kSilhouettePx + 1, 2 * kSilhouettePx + 1) &
                              cv::Rect(0, 0, moving.cols, moving.rows);
      truth[i].at_silhouette = cv::countNonZero(moving(around)) > 0;
    }
    if (!instance.empty()) {
      const uint16_t id = instance.at<uint16_t>(y, x);
      truth[i].dynamic_instance = id < dynamic_ids.size() && dynamic_ids[id];
    }
  }
  return truth;
}

Evaluation Evaluate(const FilterReport& report, const std::vector<KeypointTruth>& truth) {
  DOE_CHECK(truth.size() == report.keypoints.size(), "one truth per keypoint");
  Evaluation e;
  for (size_t i = 0; i < truth.size(); ++i) {
    const bool removed = report.keypoints[i].label == Label::kDynamic;
    auto count = [removed](Confusion& c, bool positive) {
      if (positive) (removed ? c.tp : c.fn) += 1;
      else (removed ? c.fp : c.tn) += 1;
    };
    count(e.moving, truth[i].moving);
    count(e.dynamic_instance, truth[i].dynamic_instance);
    if (!truth[i].moving) {
      ++e.static_total;
      e.static_kept += !removed;
      if (report.keypoints[i].in_box) ++e.static_in_box_total, e.static_in_box_kept += !removed;
      if (truth[i].at_silhouette) ++e.static_at_silhouette, e.fp_at_silhouette += removed;
    }
  }
  return e;
}

}  // namespace doe::filter
