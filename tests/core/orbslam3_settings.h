// The keys ORB-SLAM3 v1.0 reads from an RGB-D settings file with a pinhole camera, and the type each
// must have, so a test can check that a camera.yaml loads there unchanged.
//
// Source: ORB-SLAM3 v1.0 (github.com/UZ-SLAMLab/ORB_SLAM3, tag v1.0, December 2021), src/Settings.cc:
// Settings::readCamera1, readImageInfo, readRGBD, readORB, readViewer, readLoadAndSave and
// readOtherParameters, read through Settings::readParameter<T>; and src/System.cc, which uses that
// reader only when File.version is the string "1.0". readParameter<float> stops with "... parameter must
// be a real number, aborting..." unless cv::FileNode::isReal(); readParameter<int> stops unless isInt();
// readParameter<string> unless isString(). A required key that is absent stops it as well.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace doe::testing {

enum class OrbSlam3Type { kReal, kInt, kString };

struct OrbSlam3Key {
  const char* key;
  OrbSlam3Type type;
  bool required;
};

inline const std::vector<OrbSlam3Key>& OrbSlam3RgbdKeys() {
  using T = OrbSlam3Type;
  static const std::vector<OrbSlam3Key> keys = {
      {"File.version", T::kString, true},  // System.cc
      // readCamera1, Camera.type "PinHole"; the distortion is optional (k1 present: k2, p1, p2 required, k3 optional)
      {"Camera.type", T::kString, true},
      {"Camera1.fx", T::kReal, true},
      {"Camera1.fy", T::kReal, true},
      {"Camera1.cx", T::kReal, true},
      {"Camera1.cy", T::kReal, true},
      {"Camera1.k1", T::kReal, false},
      {"Camera1.k2", T::kReal, false},
      {"Camera1.p1", T::kReal, false},
      {"Camera1.p2", T::kReal, false},
      {"Camera1.k3", T::kReal, false},
      // readImageInfo
      {"Camera.height", T::kInt, true},
      {"Camera.width", T::kInt, true},
      {"Camera.newHeight", T::kInt, false},
      {"Camera.newWidth", T::kInt, false},
      {"Camera.fps", T::kInt, true},
      {"Camera.RGB", T::kInt, true},
      // readRGBD
      {"RGBD.DepthMapFactor", T::kReal, true},
      {"Stereo.ThDepth", T::kReal, true},
      {"Stereo.b", T::kReal, true},
      // readORB
      {"ORBextractor.nFeatures", T::kInt, true},
      {"ORBextractor.scaleFactor", T::kReal, true},
      {"ORBextractor.nLevels", T::kInt, true},
      {"ORBextractor.iniThFAST", T::kInt, true},
      {"ORBextractor.minThFAST", T::kInt, true},
      // readViewer (all required in v1.0 but the last)
      {"Viewer.KeyFrameSize", T::kReal, true},
      {"Viewer.KeyFrameLineWidth", T::kReal, true},
      {"Viewer.GraphLineWidth", T::kReal, true},
      {"Viewer.PointSize", T::kReal, true},
      {"Viewer.CameraSize", T::kReal, true},
      {"Viewer.CameraLineWidth", T::kReal, true},
      {"Viewer.ViewpointX", T::kReal, true},
      {"Viewer.ViewpointY", T::kReal, true},
      {"Viewer.ViewpointZ", T::kReal, true},
      {"Viewer.ViewpointF", T::kReal, true},
      {"Viewer.imageViewScale", T::kReal, false},
      // readLoadAndSave, readOtherParameters
      {"System.LoadAtlasFromFile", T::kString, false},
      {"System.SaveAtlasToFile", T::kString, false},
      {"System.thFarPoints", T::kReal, false},
  };
  return keys;
}

// Opens the settings file as ORB-SLAM3 v1.0 does (cv::FileStorage(path, READ)) and checks every key of
// OrbSlam3RgbdKeys(): present if required, and of its type where present.
inline void ExpectOrbSlam3Loads(const std::filesystem::path& path) {
  const std::string name = path.string();
  cv::FileStorage fs(name, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened()) << name;
  for (const OrbSlam3Key& k : OrbSlam3RgbdKeys()) {
    const cv::FileNode node = fs[k.key];
    if (node.empty()) {
      EXPECT_FALSE(k.required) << name << ": required key " << k.key << " is missing";
      continue;
    }
    switch (k.type) {
      case OrbSlam3Type::kReal: EXPECT_TRUE(node.isReal()) << name << ": " << k.key << " must be a real"; break;
      case OrbSlam3Type::kInt: EXPECT_TRUE(node.isInt()) << name << ": " << k.key << " must be an integer"; break;
      case OrbSlam3Type::kString: EXPECT_TRUE(node.isString()) << name << ": " << k.key << " must be a string"; break;
    }
  }
  EXPECT_EQ(static_cast<std::string>(fs["File.version"]), "1.0") << name;
  EXPECT_EQ(static_cast<std::string>(fs["Camera.type"]), "PinHole") << name;
  // Distortion: with k1, ORB-SLAM3 requires k2, p1 and p2.
  if (!fs["Camera1.k1"].empty()) {
    for (const char* key : {"Camera1.k2", "Camera1.p1", "Camera1.p2"}) {
      EXPECT_FALSE(fs[key].empty()) << name << ": " << key;
    }
  }
}

}  // namespace doe::testing
