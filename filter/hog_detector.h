// A person detector for real data that has no detections file: OpenCV's HOG + linear SVM people
// detector (Dalal-Triggs, the model OpenCV ships), run over an image pyramid. Much weaker than
// YOLO-Tiny; it exists so that real TUM sequences can be filtered with no external detector.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/detections.h"

namespace doe::filter {

struct HogOptions {
  double hit_threshold = 0.0;  // SVM margin a window needs
  double scale = 1.05;         // pyramid step
  double min_confidence = 0.3; // detections below it are dropped (confidence = logistic of the margin)
  void Check() const;
};

// People in an 8-bit BGR or grey image, class "person", confidence in (0, 1], instance -1.
std::vector<Detection> DetectPeopleHog(const cv::Mat& image, const HogOptions& options = {});

}  // namespace doe::filter
