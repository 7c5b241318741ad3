#include "filter/matcher.h"

#include <cmath>
#include <opencv2/features2d.hpp>
#include <sstream>
#include <string>

#include "core/error.h"

namespace doe::filter {
namespace {

void CheckDescriptors(const Features& f, const char* which) {
  const cv::Mat& d = f.descriptors;
  if (d.type() != CV_8UC1 || d.cols != 32 || d.rows != static_cast<int>(f.keypoints.size())) {
    throw InputError(std::string("matching: ") + which +
                     " descriptors must be CV_8U with 32 columns and one row "
                     "per keypoint, got " +
                     std::to_string(d.rows) + " x " + std::to_string(d.cols) + " " +
                     cv::typeToString(d.type()) + " for " + std::to_string(f.keypoints.size()) +
                     " keypoints");
  }
}

}  // namespace

void MatchOptions::Check() const {
  if (!(std::isfinite(ratio) && ratio > 0.0 && ratio <= 1.0)) {
    std::ostringstream value;
    value << ratio;
    throw InputError("match option ratio = " + value.str() + ": must be in (0, 1]");
  }
  if (max_distance < 0 || max_distance > 256) {
    throw InputError("match option max_distance = " + std::to_string(max_distance) + ": must be in 0..256");
  }
}

std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options) {
  options.Check();
  if (previous.keypoints.empty() || current.keypoints.empty()) return {};
  CheckDescriptors(previous, "previous");
  CheckDescriptors(current, "current");

  const cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(current.descriptors, previous.descriptors, knn, 2);
  std::vector<cv::DMatch> backward;
  if (options.mutual) matcher.match(previous.descriptors, current.descriptors, backward);

  std::vector<cv::DMatch> matches;
  for (const std::vector<cv::DMatch>& candidates : knn) {
    if (candidates.empty()) continue;
    const cv::DMatch& best = candidates[0];
    if (best.distance > static_cast<float>(options.max_distance)) continue;
    if (candidates.size() > 1 &&
        !(best.distance < static_cast<float>(options.ratio) * candidates[1].distance) &&
        options.ratio < 1.0) {
      continue;
    }
    if (options.mutual && backward[static_cast<size_t>(best.trainIdx)].trainIdx != best.queryIdx) continue;
    matches.emplace_back(best.queryIdx, best.trainIdx, 0, best.distance);
  }
  return matches;
}

}  // namespace doe::filter
