#include "filter/hog_detector.h"

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "core/error.h"

namespace doe::filter {

void HogOptions::Check() const {
  if (!(scale > 1.0 && scale < 2.0)) throw InputError("hog: scale must be in (1, 2)");
  if (!(min_confidence >= 0 && min_confidence <= 1)) throw InputError("hog: min_confidence must be in [0, 1]");
}

std::vector<Detection> DetectPeopleHog(const cv::Mat& image, const HogOptions& options) {
  options.Check();
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  static const cv::HOGDescriptor hog = [] {
    cv::HOGDescriptor h;
    h.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
    return h;
  }();
  std::vector<cv::Rect> boxes;
  std::vector<double> weights;
  hog.detectMultiScale(grey, boxes, weights, options.hit_threshold, cv::Size(8, 8), cv::Size(0, 0), options.scale);
  std::vector<Detection> out;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const double confidence = 1.0 / (1.0 + std::exp(-weights[i]));
    if (confidence < options.min_confidence) continue;
    const cv::Rect r = boxes[i] & cv::Rect(0, 0, grey.cols, grey.rows);
    out.push_back({"person", cv::Rect2d(r.x - 0.5, r.y - 0.5, r.width, r.height), confidence, -1});
  }
  return out;
}

}  // namespace doe::filter
