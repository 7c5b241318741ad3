#include "core/camera_yaml.h"

#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/text.h"

namespace doe {

std::string FormatCameraYaml(const CameraSettings& s) {
  const PinholeCamera& c = s.camera;
  char buffer[2048];
  std::snprintf(buffer, sizeof(buffer),
                "%%YAML:1.0\n"
                "# Camera of a doe dataset, in ORB-SLAM3's RGB-D settings format.\n"
                "File.version: \"1.0\"\n"
                "Camera.type: \"PinHole\"\n"
                "Camera1.fx: %.9g\nCamera1.fy: %.9g\nCamera1.cx: %.9g\nCamera1.cy: %.9g\n"
                "Camera1.k1: %.9g\nCamera1.k2: %.9g\nCamera1.p1: %.9g\nCamera1.p2: %.9g\nCamera1.k3: %.9g\n"
                "Camera.width: %d\nCamera.height: %d\n"
                "Camera.fps: %.9g\n"
                "Camera.RGB: 1\n"
                "Stereo.ThDepth: 40.0\n"
                "Stereo.b: 0.07732\n"
                "RGBD.DepthMapFactor: %.9g\n"
                "ORBextractor.nFeatures: 1000\nORBextractor.scaleFactor: 1.2\nORBextractor.nLevels: 8\n"
                "ORBextractor.iniThFAST: 20\nORBextractor.minThFAST: 7\n"
                "Viewer.KeyFrameSize: 0.05\nViewer.KeyFrameLineWidth: 1.0\nViewer.GraphLineWidth: 0.9\n"
                "Viewer.PointSize: 2.0\nViewer.CameraSize: 0.08\nViewer.CameraLineWidth: 3.0\n"
                "Viewer.ViewpointX: 0.0\nViewer.ViewpointY: -0.7\nViewer.ViewpointZ: -1.8\nViewer.ViewpointF: 500.0\n",
                c.fx, c.fy, c.cx, c.cy, c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2,
                c.distortion.k3, c.width, c.height, s.fps, s.depth_scale);
  return buffer;
}

void WriteCameraYaml(const std::filesystem::path& path, const CameraSettings& settings) {
  WriteTextFileAtomic(path, FormatCameraYaml(settings));
}

CameraSettings ReadCameraYaml(const std::filesystem::path& path) {
  return ParseCameraYaml(ReadTextFile(path), path.string());  // ReadTextFile names the path if missing
}

CameraSettings ParseCameraYaml(const std::string& text, const std::string& name) {
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw InputError(name + ": not a readable camera settings file: " + e.what());
  }
  if (!fs.isOpened()) throw InputError(name + ": not a readable camera settings file");
  // fs[key] asserts (cv::Exception) unless the top level is a mapping (found by tests/fuzz).
  cv::FileNode root;
  try {
    root = fs.root();
  } catch (const cv::Exception& e) {
    throw InputError(name + ": not a readable camera settings file: " + e.what());
  }
  if (!root.isMap()) throw InputError(name + ": not a camera settings file (the top level is not a mapping of keys)");
  auto number = [&](const std::string& key, const std::string& old_key, bool required, double fallback) {
    cv::FileNode n = root[key];
    if (n.empty() && !old_key.empty()) n = root[old_key];
    if (n.empty()) {
      if (required) throw InputError(name + ": missing '" + key + "'");
      return fallback;
    }
    if (!n.isReal() && !n.isInt()) throw InputError(name + ": '" + key + "' is not a number");
    return static_cast<double>(n);
  };
  CameraSettings s;
  PinholeCamera& c = s.camera;
  c.fx = number("Camera1.fx", "Camera.fx", true, 0);
  c.fy = number("Camera1.fy", "Camera.fy", true, 0);
  c.cx = number("Camera1.cx", "Camera.cx", true, 0);
  c.cy = number("Camera1.cy", "Camera.cy", true, 0);
  c.distortion.k1 = number("Camera1.k1", "Camera.k1", false, 0);
  c.distortion.k2 = number("Camera1.k2", "Camera.k2", false, 0);
  c.distortion.p1 = number("Camera1.p1", "Camera.p1", false, 0);
  c.distortion.p2 = number("Camera1.p2", "Camera.p2", false, 0);
  c.distortion.k3 = number("Camera1.k3", "Camera.k3", false, 0);
  auto text_of = [](double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%g", v);
    return std::string(buffer);
  };
  // Checked before the cast to int: NaN or 1e300 cast to int is undefined (found by tests/fuzz).
  auto side = [&](const std::string& key, double fallback) {
    const double v = number(key, "", false, fallback);
    if (!(v >= 1 && v <= 16384 && v == std::floor(v)))
      throw InputError(name + ": '" + key + "' must be an integer in [1, 16384], got " + text_of(v));
    return static_cast<int>(v);
  };
  c.width = side("Camera.width", 640);
  c.height = side("Camera.height", 480);
  s.fps = number("Camera.fps", "", false, 30.0);
  if (!(std::isfinite(s.fps) && s.fps > 0))
    throw InputError(name + ": 'Camera.fps' must be a positive number, got " + text_of(s.fps));
  s.depth_scale = number("RGBD.DepthMapFactor", "DepthMapFactor", false, 5000.0);
  try {
    c.Check();
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
  if (!(std::isfinite(s.depth_scale) && s.depth_scale > 0))
    throw InputError(name + ": RGBD.DepthMapFactor must be a positive number, got " + text_of(s.depth_scale));
  return s;
}

}  // namespace doe
