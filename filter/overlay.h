// Overlay images in the style of the DOE paper's Figures 10-12: the frame with its detector boxes and
// keypoints coloured by outcome - with ground truth red = removed and moving (TP), orange = removed
// but static (FP), magenta = kept but moving (FN), green = kept and static (TN); without ground truth
// red = removed, green = kept. Removed keypoints are filled discs.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "core/detections.h"
#include "filter/dynamic_filter.h"
#include "filter/evaluation.h"

namespace doe::filter {

// Writes the overlay PNG to `path`; `truth` may be null.
void DrawFilterOverlay(const cv::Mat& color, const std::vector<cv::KeyPoint>& keypoints, const FilterReport& report,
                       const std::vector<KeypointTruth>* truth, const std::vector<Detection>& detections,
                       const std::filesystem::path& path);

}  // namespace doe::filter
