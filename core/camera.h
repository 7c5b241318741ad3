// Pinhole camera with optional Brown-Conrady distortion, in OpenCV's conventions: the centre of
// pixel (u, v) is at integer coordinates (u, v), x right, y down, z forward (optical axis).
// Depth is z-depth in metres (distance along the optical axis, not along the ray), as in TUM RGB-D.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace doe {

// Brown-Conrady coefficients in OpenCV's order (k1, k2, p1, p2, k3).
struct Distortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  // Maps normalised undistorted coordinates (x/z, y/z) to normalised distorted ones.
  Eigen::Vector2d Apply(const Eigen::Vector2d& undistorted) const;
  // Inverse of Apply by fixed-point iteration (as OpenCV's undistortPoints does).
  Eigen::Vector2d Remove(const Eigen::Vector2d& distorted) const;
};

struct PinholeCamera {
  double fx = 535.4;  // focal length in pixels, x
  double fy = 539.2;  // focal length in pixels, y
  double cx = 320.1;  // principal point, x (pixels)
  double cy = 247.6;  // principal point, y (pixels)
  int width = 640;
  int height = 480;
  Distortion distortion;

  // TUM RGB-D calibrations (vision.in.tum.de, "File Formats" / "Intrinsic Camera Calibration").
  // fr1 and fr2 are the calibrated values of the RGB camera; fr3 images are already undistorted.
  static PinholeCamera TumFr1();
  static PinholeCamera TumFr2();
  static PinholeCamera TumFr3();
  // "fr1", "fr2", "fr3" (also "freiburg1", ...); nullopt for any other name.
  static std::optional<PinholeCamera> Preset(const std::string& name);

  // Throws InputError if a value is out of range (non-positive focal length or size, ...).
  void Check() const;

  Eigen::Matrix3d K() const;
  cv::Mat CameraMatrixCv() const;   // 3x3 CV_64F
  cv::Mat DistortionCv() const;     // 1x5 CV_64F

  // Pixel of a point in the camera frame (z must be > 0; checked by the caller).
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_camera) const;
  // Like Project, but nullopt if z <= 0 or the pixel lies outside the image.
  std::optional<Eigen::Vector2d> ProjectIfVisible(const Eigen::Vector3d& point_in_camera) const;
  // Point in the camera frame seen at `pixel` with z-depth `depth` (metres).
  Eigen::Vector3d BackProject(const Eigen::Vector2d& pixel, double depth) const;

  // True if the pixel centre lies within the image (with a margin in pixels).
  bool InImage(const Eigen::Vector2d& pixel, double margin = 0.0) const;

  // The same camera for an image resized to new_width x new_height (intrinsics scaled; the pixel
  // centre convention is kept: c' = (c + 0.5) * s - 0.5).
  PinholeCamera Resized(int new_width, int new_height) const;
};

}  // namespace doe
