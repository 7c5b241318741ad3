// Pose-only optimisation of one RGB-D frame against known 3D points, as ORB-SLAM's tracking does it:
// each observation is a keypoint (u, v) and, where the depth is valid, a virtual right-image
// coordinate ur = u - bf / z (bf = fx x baseline), so that depth constrains the pose like a stereo
// pair. The camera pose is refined by Gauss-Newton with a Huber kernel in four rounds; after each
// round observations whose chi-square exceeds the 95 % bound (5.991 for 2 DoF, 7.815 for 3 DoF) are
// set aside as outliers and may come back in the next round; the last round has no robust kernel.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/pose.h"

namespace doe::slam {

struct PoseObservation {
  Eigen::Vector3d point_world;  // the map point
  Eigen::Vector2d pixel;        // the keypoint (undistorted pixel coordinates)
  double right_u = -1.0;        // u - bf / depth; < 0 when the keypoint has no valid depth
  double sigma = 1.0;           // keypoint scale uncertainty in pixels (1.2^octave)
};

struct PoseOptimizerOptions {
  int rounds = 4;           // outlier-classification rounds
  int iterations = 10;      // Gauss-Newton steps per round
  double chi2_mono = 5.991; // 95 % of chi-square, 2 DoF
  double chi2_rgbd = 7.815; // 95 % of chi-square, 3 DoF
};

struct PoseOptimizerResult {
  int inliers = 0;
  std::vector<bool> inlier;     // one per observation
  double final_cost = 0.0;      // sum of chi-square over the inliers
};

// Refines *camera_from_world in place. Observations behind the camera count as outliers. With no
// observations the pose is left unchanged and inliers = 0.
PoseOptimizerResult OptimizePose(const PinholeCamera& camera, double bf, const std::vector<PoseObservation>& observations,
                                 Pose* camera_from_world, const PoseOptimizerOptions& options = {});

// The nearest rigid motion (rotation re-orthonormalised through its quaternion): composing poses
// frame after frame otherwise lets rounding errors grow.
Pose Orthonormalised(const Pose& pose);

// Exponential map of se(3) with the translation part first: exp([rho; phi]).
Pose ExpSe3(const Eigen::Matrix<double, 6, 1>& xi);

}  // namespace doe::slam
