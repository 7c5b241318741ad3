// Local bundle adjustment (Ceres): keyframe poses and map points refined together by minimising the
// reprojection error of every observation - (u, v) and, with depth, the virtual right coordinate
// ur = u - bf / z, as in ORB-SLAM's RGB-D local mapping - under a Huber kernel. Poses flagged fixed
// anchor the window (keyframes outside it that see its points, or the map's first keyframe).
// Single-threaded, so that results are deterministic.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/StdVector>

#include "core/camera.h"
#include "core/pose.h"

namespace doe::slam {

struct BaObservation {
  int camera = 0;               // index into BaProblem::camera_from_world
  int point = 0;                // index into BaProblem::points
  Eigen::Vector2d pixel;        // undistorted keypoint
  double right_u = -1.0;        // < 0: no depth
  double sigma = 1.0;           // pixels
};

struct BaProblem {
  std::vector<Pose, Eigen::aligned_allocator<Pose>> camera_from_world;
  std::vector<bool> fixed;      // one per camera
  std::vector<Eigen::Vector3d> points;
  std::vector<BaObservation> observations;
};

struct BaOptions {
  int iterations = 10;
  double huber_rgbd = 2.796;    // sqrt(7.815)
  double huber_mono = 2.448;    // sqrt(5.991)
  double chi2_rgbd = 7.815;     // outlier classification after the solve
  double chi2_mono = 5.991;
};

struct BaReport {
  double initial_rms_px = 0, final_rms_px = 0;  // RMS reprojection error over all observations
  std::vector<bool> outlier;    // one per observation, by chi-square after the solve
  int iterations = 0;
  bool converged = false;
};

// Solves in place. An empty problem returns an empty report.
BaReport BundleAdjust(const PinholeCamera& camera, double bf, BaProblem* problem, const BaOptions& options = {});

// RMS of the (u, v, ur) reprojection residuals in pixels, over all observations.
double ReprojectionRms(const PinholeCamera& camera, double bf, const BaProblem& problem);

}  // namespace doe::slam
