// The peer baseline: OpenCV contrib's dense RgbdOdometry (Steinbruecker et al. 2011, photometric and
// depth residuals over image pyramids), frame to frame, behind the same per-frame result as doe's
// tracker. A mask restricts which pixels it may use (the filter's view of the dynamic regions).
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/rgbd.hpp>

#include "core/camera.h"
#include "slam/tracker.h"

namespace doe::slam {

class OpencvRgbdOdometry {
 public:
  explicit OpencvRgbdOdometry(const PinholeCamera& camera);
  // color: BGR 8-bit; depth: metres (0 = none); mask: CV_8U, non-zero = usable (empty = all).
  // The first frame defines the world; a failed step is reported lost and keeps the last pose.
  TrackResult Track(const cv::Mat& color, const cv::Mat1f& depth, const cv::Mat& mask);

 private:
  cv::Ptr<cv::rgbd::RgbdOdometry> odometry_;
  cv::Mat previous_gray_, previous_mask_;
  cv::Mat1f previous_depth_;
  Pose world_from_camera_ = Pose::Identity();
  cv::Mat previous_step_;  // the last successful step, the initial guess of the next
};

}  // namespace doe::slam
