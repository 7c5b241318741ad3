#include "core/camera_yaml.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/text.h"

namespace doe {

namespace {

// A value ORB-SLAM3 v1.0 reads as a float: its settings reader (Settings::readParameter<float>) stops on
// a node that cv::FileStorage does not type as real, so "0" or "5000" must be written "0.0", "5000.0".
std::string Real(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  std::string text = buffer;
  if (text.find_first_of(".na") != std::string::npos) return text;  // has a point, or nan / inf
  const size_t exponent = text.find('e');
  text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  return text;
}

}  // namespace

long CameraYamlFps(double fps) { return std::lround(std::clamp(fps, 1.0, 1e6)); }

std::string FormatCameraYaml(const CameraSettings& s) {
  const PinholeCamera& c = s.camera;
  // Camera.fps is an integer for ORB-SLAM3 (readParameter<int>); a fractional rate is kept in a comment.
  const long fps = CameraYamlFps(s.fps);
  std::string text =
      "%YAML:1.0\n"
      "# Camera of a doe dataset, in ORB-SLAM3's RGB-D settings format (File.version 1.0, ORB-SLAM3 v1.0):\n"
      "# every value ORB-SLAM3 reads as a float is written as a real, every integer as an integer.\n"
      "File.version: \"1.0\"\n"
      "Camera.type: \"PinHole\"\n";
  auto real = [&text](const char* key, double v) { text += std::string(key) + ": " + Real(v) + "\n"; };
  auto integer = [&text](const char* key, long v) { text += std::string(key) + ": " + std::to_string(v) + "\n"; };
  real("Camera1.fx", c.fx);
  real("Camera1.fy", c.fy);
  real("Camera1.cx", c.cx);
  real("Camera1.cy", c.cy);
  real("Camera1.k1", c.distortion.k1);
  real("Camera1.k2", c.distortion.k2);
  real("Camera1.p1", c.distortion.p1);
  real("Camera1.p2", c.distortion.p2);
  real("Camera1.k3", c.distortion.k3);
  integer("Camera.width", c.width);
  integer("Camera.height", c.height);
  if (static_cast<double>(fps) != s.fps) text += "# the frame rate is " + Real(s.fps) + " frames/s; ORB-SLAM3 reads an integer\n";
  integer("Camera.fps", fps);
  integer("Camera.RGB", 1);
  real("Stereo.ThDepth", 40.0);
  real("Stereo.b", 0.07732);
  real("RGBD.DepthMapFactor", s.depth_scale);
  integer("ORBextractor.nFeatures", 1000);
  real("ORBextractor.scaleFactor", 1.2);
  integer("ORBextractor.nLevels", 8);
  integer("ORBextractor.iniThFAST", 20);
  integer("ORBextractor.minThFAST", 7);
  real("Viewer.KeyFrameSize", 0.05);
  real("Viewer.KeyFrameLineWidth", 1.0);
  real("Viewer.GraphLineWidth", 0.9);
  real("Viewer.PointSize", 2.0);
  real("Viewer.CameraSize", 0.08);
  real("Viewer.CameraLineWidth", 3.0);
  real("Viewer.ViewpointX", 0.0);
  real("Viewer.ViewpointY", -0.7);
  real("Viewer.ViewpointZ", -1.8);
  real("Viewer.ViewpointF", 500.0);
  return text;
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
