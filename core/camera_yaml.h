// camera.yaml: the camera of a dataset as an ORB-SLAM3 RGB-D settings file (File.version "1.0",
// Camera1.fx ..., RGBD.DepthMapFactor), so ORB-SLAM3's rgbd_tum example reads a doe dataset as it
// is, and doe reads it back (e.g. for real TUM data with a hand-written camera.yaml).
#pragma once

#include <filesystem>
#include <string>

#include "core/camera.h"

namespace doe {

struct CameraSettings {
  PinholeCamera camera;
  double fps = 30.0;
  double depth_scale = 5000.0;  // RGBD.DepthMapFactor: PNG value per metre
};

// Every value ORB-SLAM3 v1.0 reads as a float is written as a real ("0.0", "5000.0"), every one it reads
// as an integer as an integer; Camera.fps is an integer there: CameraYamlFps(settings.fps).
std::string FormatCameraYaml(const CameraSettings& settings);
// The frame rate as camera.yaml writes it: rounded, within [1, 1000000].
long CameraYamlFps(double fps);
void WriteCameraYaml(const std::filesystem::path& path, const CameraSettings& settings);
// Reads Camera1.* (or the older Camera.fx ...), Camera.width/height, Camera.fps and
// RGBD.DepthMapFactor; InputError naming the file for anything missing or out of range.
CameraSettings ReadCameraYaml(const std::filesystem::path& path);
// Parses the text of such a file; `name` is used in messages in place of a path.
CameraSettings ParseCameraYaml(const std::string& text, const std::string& name);

}  // namespace doe
