#include "filter/overlay.h"

#include <opencv2/imgproc.hpp>

#include "core/image.h"

namespace doe::filter {

void DrawFilterOverlay(const cv::Mat& color, const std::vector<cv::KeyPoint>& keypoints, const FilterReport& report,
                       const std::vector<KeypointTruth>* truth, const std::vector<Detection>& detections,
                       const std::filesystem::path& path) {
  cv::Mat canvas = color.clone();
  for (const Detection& d : detections)
    cv::rectangle(canvas, cv::Rect(cv::Point(static_cast<int>(d.box.x + 0.5), static_cast<int>(d.box.y + 0.5)),
                                   cv::Size(static_cast<int>(d.box.width), static_cast<int>(d.box.height))),
                  cv::Scalar(255, 160, 0), 2);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const bool removed = report.keypoints[i].label == Label::kDynamic;
    cv::Scalar colour = removed ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);  // BGR: red removed, green kept
    if (truth) {
      const bool moving = (*truth)[i].moving;
      if (removed && moving) colour = cv::Scalar(0, 0, 255);         // TP: red
      else if (removed && !moving) colour = cv::Scalar(0, 165, 255); // FP: orange
      else if (!removed && moving) colour = cv::Scalar(255, 0, 255); // FN: magenta
      else colour = cv::Scalar(0, 200, 0);                           // TN: green
    }
    cv::circle(canvas, keypoints[i].pt, 3, colour, removed ? cv::FILLED : 1, cv::LINE_AA);
  }
  WriteImage(path, canvas);
}

}  // namespace doe::filter
