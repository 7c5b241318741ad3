// ORB features extracted the way ORB-SLAM extracts them (Mur-Artal et al.): a scale pyramid, FAST in
// cells with a fallback threshold, a per-level quadtree that spreads the keypoints over the image,
// orientation by the intensity centroid, and rotated BRIEF (256-bit) descriptors.
//
// Output is deterministic (the same image gives identical keypoints and descriptors) and does not
// depend on OpenCV's thread count.
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

namespace doe::filter {

struct OrbOptions {
  // Total feature budget over all levels (the result has at most this many keypoints).
  int features = 1000;
  // Number of pyramid levels; level l is the image scaled by 1 / scale_factor^l.
  int levels = 8;
  // Scale ratio between consecutive pyramid levels, > 1.
  double scale_factor = 1.2;
  // FAST threshold tried first in every cell (intensity difference, 1..254).
  int ini_fast = 20;
  // FAST threshold used in cells where ini_fast found no corner (1..ini_fast).
  int min_fast = 7;
  // Keypoints keep this distance (pixels of their level) from the level's border, so that the
  // orientation patch and the descriptor pattern fit. At least patch_size / 2.
  int edge_threshold = 19;
  // Diameter of the orientation patch and of the BRIEF pattern at level 0, pixels (odd, 7..63).
  int patch_size = 31;
  // FAST cell size in pixels of each level (the cell grid over which the fallback threshold works).
  int cell = 30;

  // Throws InputError naming the field and its value when an option is out of range.
  void Check() const;
};

struct Features {
  // Level-0 pixel coordinates, pixel-centred: a corner at pixel x of level l (scale s = scale_factor^l)
  // is at (x + 0.5) s - 0.5, where the pyramid's resizing puts it (ORB-SLAM's x * s is up to 1.3 px off
  // at level 7). octave = pyramid level; size = patch_size * scale_factor^octave;
  // angle in degrees in [0, 360); response = FAST score on its level. Sorted by level.
  std::vector<cv::KeyPoint> keypoints;
  // CV_8U, keypoints.size() x 32: row i is the 256-bit rotated BRIEF descriptor of keypoint i.
  cv::Mat descriptors;
  // The keypoints' positions without lens distortion (filter/pipeline.h's Undistort); empty when the
  // camera has none, and then the keypoints' own positions are the pinhole ones.
  std::vector<cv::Point2f> undistorted;
};

class OrbExtractor {
 public:
  // Throws InputError if the options are out of range (OrbOptions::Check).
  explicit OrbExtractor(const OrbOptions& options = {});

  // `image` is 8-bit grey (CV_8UC1) or BGR (CV_8UC3); anything else is an InputError. An empty or
  // uniform image, or one too small for a patch, gives zero features.
  Features Extract(const cv::Mat& image) const;

  const OrbOptions& options() const { return options_; }

  // The per-level feature budgets: a geometric series with ratio 1 / scale_factor summing to
  // `features` (finer levels get more).
  const std::vector<int>& level_budgets() const { return level_budgets_; }

 private:
  OrbOptions options_;
  std::vector<int> level_budgets_;
  std::vector<double> level_scales_;  // scale_factor^l
};

}  // namespace doe::filter
