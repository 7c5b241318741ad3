#include "slam/opencv_odometry.h"

#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/pose_optimizer.h"

namespace doe::slam {

OpencvRgbdOdometry::OpencvRgbdOdometry(const PinholeCamera& camera) {
  cv::Mat k;
  camera.CameraMatrixCv().convertTo(k, CV_32F);
  // OpenCV's defaults: depth 0..4 m, 4 pyramid levels (7, 7, 7, 10 iterations).
  odometry_ = cv::rgbd::RgbdOdometry::create(k);
}

TrackResult OpencvRgbdOdometry::Track(const cv::Mat& color, const cv::Mat1f& depth, const cv::Mat& mask) {
  TrackResult result;
  cv::Mat gray;
  cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  cv::Mat1f d = depth.clone();
  d.setTo(std::numeric_limits<float>::quiet_NaN(), depth <= 0);  // RgbdOdometry marks invalid depth as NaN
  cv::Mat m = mask.empty() ? cv::Mat(gray.size(), CV_8U, cv::Scalar(255)) : mask;
  if (previous_gray_.empty()) {
    result.status = TrackStatus::kInitialised;
  } else {
    cv::Mat rt;
    bool ok = false;
    try {
      if (previous_step_.empty())
        ok = odometry_->compute(previous_gray_, previous_depth_, previous_mask_, gray, d, m, rt);
      else
        ok = odometry_->compute(previous_gray_, previous_depth_, previous_mask_, gray, d, m, rt, previous_step_);
    } catch (const cv::Exception&) {
      ok = false;  // e.g. too few valid pixels: a lost frame, not a crash
    }
    if (ok) {
      // rt maps points of the previous frame into this one: current_from_previous.
      Eigen::Matrix4d m4;
      cv::cv2eigen(rt, m4);
      Pose step = Pose::Identity();
      step.matrix() = m4;
      world_from_camera_ = Orthonormalised(world_from_camera_ * step.inverse(Eigen::Isometry));
      previous_step_ = rt.clone();
      result.status = TrackStatus::kTracked;
    } else {
      previous_step_.release();
      result.status = TrackStatus::kLost;
    }
  }
  previous_gray_ = gray, previous_depth_ = d, previous_mask_ = m.clone();
  result.world_from_camera = world_from_camera_;
  return result;
}

}  // namespace doe::slam
