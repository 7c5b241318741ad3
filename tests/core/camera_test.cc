#include "core/camera.h"

#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/text.h"

namespace doe {
namespace {

TEST(PinholeCamera, PresetsCarryTumCalibrations) {
  const PinholeCamera fr1 = *PinholeCamera::Preset("fr1");
  EXPECT_DOUBLE_EQ(fr1.fx, 517.3);
  EXPECT_DOUBLE_EQ(fr1.cy, 255.3);
  EXPECT_DOUBLE_EQ(fr1.distortion.k3, 1.1633);
  const PinholeCamera fr3 = *PinholeCamera::Preset("freiburg3");
  EXPECT_DOUBLE_EQ(fr3.fx, 535.4);
  EXPECT_DOUBLE_EQ(fr3.fy, 539.2);
  EXPECT_DOUBLE_EQ(fr3.cx, 320.1);
  EXPECT_DOUBLE_EQ(fr3.cy, 247.6);
  EXPECT_TRUE(fr3.distortion.IsZero());
  EXPECT_EQ(fr3.width, 640);
  EXPECT_EQ(fr3.height, 480);
  EXPECT_DOUBLE_EQ(PinholeCamera::TumFr2().fx, 520.9);
  EXPECT_FALSE(PinholeCamera::Preset("fr4"));
}

TEST(PinholeCamera, ProjectBackProjectRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const PinholeCamera& camera : {PinholeCamera::TumFr3(), PinholeCamera::TumFr1()}) {
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector2d pixel(u(rng) * 639, u(rng) * 479);
      const double depth = 0.3 + 5.0 * u(rng);
      const Eigen::Vector3d p = camera.BackProject(pixel, depth);
      EXPECT_NEAR(p.z(), depth, 1e-12);
      EXPECT_LT((camera.Project(p) - pixel).norm(), 1e-6);
    }
  }
}

// A strong lens far from its centre: the fr1 and fr2 lenses on a 90-degree camera (80 x 60 pixels,
// fx = 40), where the distortion factor reaches about 3.6 in the corners. The fixed-point inversion
// oscillates there; back-projection must still invert projection at every pixel (found by
// RenderProperty.StaticPixelsReprojectBetweenTwoViews: rays were cast in wrong directions).
TEST(PinholeCamera, StrongDistortionIsInvertedAtEveryPixel) {
  for (PinholeCamera camera : {PinholeCamera::TumFr1(), PinholeCamera::TumFr2()}) {
    camera.width = 80, camera.height = 60;
    camera.fx = 40, camera.fy = 38, camera.cx = 40, camera.cy = 30;
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const Eigen::Vector2d pixel(u, v);
        const Eigen::Vector3d p = camera.BackProject(pixel, 2.0);
        ASSERT_LT((camera.Project(p) - pixel).norm(), 1e-6) << "pixel " << u << ", " << v;
      }
  }
}

TEST(PinholeCamera, PrincipalPointIsOnTheAxis) {
  const PinholeCamera c = PinholeCamera::TumFr3();
  const Eigen::Vector2d px = c.Project({0, 0, 2});
  EXPECT_DOUBLE_EQ(px.x(), c.cx);
  EXPECT_DOUBLE_EQ(px.y(), c.cy);
  const Eigen::Vector2d right = c.Project({1, 0, 2});
  EXPECT_DOUBLE_EQ(right.x(), c.cx + c.fx * 0.5);
}

TEST(PinholeCamera, DistortionAgreesWithOpenCv) {
  const PinholeCamera camera = PinholeCamera::TumFr1();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(u(rng), 0.75 * u(rng), 1.0 + u(rng) + 0.5);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera.CameraMatrixCv(),
                    camera.DistortionCv(), projected);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d ours = camera.Project({points[i].x, points[i].y, points[i].z});
    EXPECT_NEAR(ours.x(), projected[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), projected[i].y, 1e-9);
  }
  // Removing the distortion inverts it (OpenCV's undistortPoints solves the same fixed point).
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(projected, undistorted, camera.CameraMatrixCv(), camera.DistortionCv());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d back = camera.BackProject({projected[i].x, projected[i].y}, points[i].z);
    EXPECT_NEAR(back.x(), points[i].x, 1e-6);
    EXPECT_NEAR(back.y(), points[i].y, 1e-6);
    EXPECT_NEAR(back.x() / back.z(), undistorted[i].x, 1e-5);
  }
}

TEST(PinholeCamera, VisibilityAndImageBounds) {
  const PinholeCamera c = PinholeCamera::TumFr3();
  EXPECT_FALSE(c.ProjectIfVisible({0, 0, -1}));
  EXPECT_FALSE(c.ProjectIfVisible({10, 0, 1}));
  EXPECT_TRUE(c.ProjectIfVisible({0, 0, 1}));
  EXPECT_TRUE(c.InImage({-0.49, 0}));
  EXPECT_FALSE(c.InImage({-0.51, 0}));
  EXPECT_TRUE(c.InImage({639.49, 479.49}));
  EXPECT_FALSE(c.InImage({639.5, 0}));
}

TEST(PinholeCamera, ResizedKeepsThePixelCentreConvention) {
  const PinholeCamera c = PinholeCamera::TumFr3();
  const PinholeCamera half = c.Resized(320, 240);
  // The ray through the centre of full-size pixel (0.5, 0.5)'s corner region: the image corner
  // (-0.5, -0.5) maps to the half-size corner (-0.5, -0.5).
  const Eigen::Vector3d ray = c.BackProject({-0.5, -0.5}, 1.0);
  const Eigen::Vector2d corner = half.Project(ray);
  EXPECT_NEAR(corner.x(), -0.5, 1e-12);
  EXPECT_NEAR(corner.y(), -0.5, 1e-12);
  EXPECT_DOUBLE_EQ(half.fx, c.fx / 2);
}

TEST(PinholeCamera, CheckRejectsBadValues) {
  PinholeCamera c;
  EXPECT_NO_THROW(c.Check());
  c.fx = 0;
  EXPECT_THROW(c.Check(), InputError);
  c = PinholeCamera{};
  c.width = -640;
  EXPECT_THROW(c.Check(), InputError);
  c = PinholeCamera{};
  c.height = 100000;
  EXPECT_THROW(c.Check(), InputError);
}

}  // namespace
}  // namespace doe

#include <fstream>

#include "core/camera_yaml.h"
#include "tests/core/orbslam3_settings.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

TEST(CameraYaml, RoundTripAndOrbSlam3Keys) {
  testing::TempDir dir;
  CameraSettings s;
  s.camera = PinholeCamera::TumFr1().Resized(320, 240);
  s.fps = 15;
  WriteCameraYaml(dir.path() / "camera.yaml", s);
  const std::string text = ReadTextFile(dir.path() / "camera.yaml");
  EXPECT_THAT(text, ::testing::HasSubstr("%YAML:1.0"));
  EXPECT_THAT(text, ::testing::HasSubstr("Camera1.fx: "));
  EXPECT_THAT(text, ::testing::HasSubstr("RGBD.DepthMapFactor: 5000"));
  const CameraSettings back = ReadCameraYaml(dir.path() / "camera.yaml");
  EXPECT_NEAR(back.camera.fx, s.camera.fx, 1e-6);
  EXPECT_NEAR(back.camera.cy, s.camera.cy, 1e-6);
  EXPECT_NEAR(back.camera.distortion.k3, 1.1633, 1e-9);
  EXPECT_EQ(back.camera.width, 320);
  EXPECT_DOUBLE_EQ(back.fps, 15.0);
  EXPECT_DOUBLE_EQ(back.depth_scale, 5000.0);
}

// ORB-SLAM3 v1.0 stops on "Camera1.k1: 0" ("parameter must be a real number"): every float it reads is
// written as a real, every integer as an integer (tests/core/orbslam3_settings.h lists them and says where
// the list comes from).
TEST(CameraYaml, EveryKeyHasTheTypeOrbSlam3Reads) {
  PinholeCamera distorted = PinholeCamera::TumFr3();
  distorted.distortion = {-0.25, 1e-7, 0.0, -3e-12, 2.0};
  const std::vector<std::pair<std::string, PinholeCamera>> cameras = {
      {"fr1", PinholeCamera::TumFr1()},
      {"fr2", PinholeCamera::TumFr2()},
      {"fr3", PinholeCamera::TumFr3()},
      {"distorted", distorted},
      {"fr3 320x240", PinholeCamera::TumFr3().Resized(320, 240)},
      {"fr1 320x240", PinholeCamera::TumFr1().Resized(320, 240)},
  };
  testing::TempDir dir;
  // Written as a dataset's camera.yaml is, read back as ORB-SLAM3 reads it.
  auto written = [&](const CameraSettings& s, const std::string& name) {
    const std::filesystem::path path = dir.path() / (name + ".yaml");
    WriteCameraYaml(path, s);
    testing::ExpectOrbSlam3Loads(path);
    return ReadTextFile(path);
  };
  for (const auto& [name, camera] : cameras) {
    CameraSettings s;
    s.camera = camera;
    const std::string text = written(s, name);
    EXPECT_THAT(text, HasSubstr("RGBD.DepthMapFactor: 5000.0\n")) << name;
    EXPECT_THAT(text, HasSubstr("Camera.fps: 30\n")) << name;
    const CameraSettings back = ParseCameraYaml(text, name);
    EXPECT_NEAR(back.camera.fx, camera.fx, 1e-6 * camera.fx) << name;
    EXPECT_NEAR(back.camera.distortion.k2, camera.distortion.k2, 1e-15) << name;
    EXPECT_NEAR(back.camera.distortion.p2, camera.distortion.p2, 1e-20) << name;
    EXPECT_EQ(back.camera.width, camera.width) << name;
  }
  // The zeros of an undistorted camera, integral intrinsics, exponents.
  CameraSettings s;
  s.camera = PinholeCamera::TumFr3();
  s.camera.fx = 500;
  s.camera.distortion = {0.0, 0.0, 0.0, 0.0, 1e-5};
  s.depth_scale = 1000;
  const std::string text = written(s, "integral values");
  EXPECT_THAT(text, HasSubstr("Camera1.fx: 500.0\n"));
  EXPECT_THAT(text, HasSubstr("Camera1.k1: 0.0\n"));
  EXPECT_THAT(text, HasSubstr("Camera1.k3: 1.0e-05\n"));
  EXPECT_THAT(text, HasSubstr("RGBD.DepthMapFactor: 1000.0\n"));
  EXPECT_NEAR(ParseCameraYaml(text, "x").camera.distortion.k3, 1e-5, 1e-20);
  // ORB-SLAM3 reads the frame rate as an integer: a fractional one is rounded, and said in a comment.
  s.fps = 29.97;
  const std::string fractional = written(s, "29.97 fps");
  EXPECT_THAT(fractional, HasSubstr("Camera.fps: 30\n"));
  EXPECT_THAT(fractional, HasSubstr("# the frame rate is 29.97 frames/s"));
  s.fps = 0.2;
  EXPECT_THAT(FormatCameraYaml(s), HasSubstr("Camera.fps: 1\n"));
  EXPECT_EQ(CameraYamlFps(0.2), 1);
  EXPECT_EQ(CameraYamlFps(1e300), 1000000);
}

TEST(CameraYaml, OldStyleKeysAndErrors) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "old.yaml") << "%YAML:1.0\nCamera.fx: 517.3\nCamera.fy: 516.5\nCamera.cx: 318.6\n"
                                            "Camera.cy: 255.3\nDepthMapFactor: 5000.0\n";
  EXPECT_DOUBLE_EQ(ReadCameraYaml(dir.path() / "old.yaml").camera.fx, 517.3);
  std::ofstream(dir.path() / "bad.yaml") << "%YAML:1.0\nCamera1.fx: 500\n";
  EXPECT_THROW(ReadCameraYaml(dir.path() / "bad.yaml"), InputError);
  std::ofstream(dir.path() / "neg.yaml") << "%YAML:1.0\nCamera1.fx: -1\nCamera1.fy: 1\nCamera1.cx: 1\nCamera1.cy: 1\n";
  EXPECT_THROW(ReadCameraYaml(dir.path() / "neg.yaml"), InputError);
  EXPECT_THROW(ReadCameraYaml(dir.path() / "absent.yaml"), InputError);
}

// Found by tests/fuzz (camera_yaml): the image size was cast to int before any check.
TEST(CameraYaml, SizeFpsAndDepthFactorAreRangeChecked) {
  const std::string head = "%YAML:1.0\nCamera.fx: 1\nCamera.fy: 1\nCamera.cx: 1\nCamera.cy: 1\n";
  auto error_of = [&](const std::string& tail) {
    try {
      ParseCameraYaml(head + tail, "camera.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error_of("Camera.width: .nan\n"), HasSubstr("camera.yaml: 'Camera.width' must be an integer in [1, 16384], got"));
  EXPECT_THAT(error_of("Camera.height: 1e300\n"), HasSubstr("'Camera.height' must be an integer in [1, 16384], got 1e+300"));
  EXPECT_THAT(error_of("Camera.width: 640.5\n"), HasSubstr("got 640.5"));
  EXPECT_THAT(error_of("Camera.fps: -30\n"), HasSubstr("'Camera.fps' must be a positive number, got -30"));
  EXPECT_THAT(error_of("RGBD.DepthMapFactor: .inf\n"), HasSubstr("RGBD.DepthMapFactor must be a positive number"));
  EXPECT_EQ(error_of("Camera.width: 320\nCamera.height: 240\n"), "");
  try {
    ParseCameraYaml("%YAML:1.0\n- 1\n", "list.yaml");  // OpenCV asserted in operator[] (tests/fuzz)
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("list.yaml: not a camera settings file"));
  }
}

}  // namespace
}  // namespace doe
