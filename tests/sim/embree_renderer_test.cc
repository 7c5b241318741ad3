// The Embree backend: multi-view consistency and ORB features on the office, determinism over thread
// counts with shadows and supersampling. What both backends share is in renderer_test.cc.
#include "sim/render/embree_renderer.h"

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include "core/camera.h"
#include "core/error.h"
#include "sim/render/channel_byte.h"
#include "sim/dataset/camera_motion.h"
#include "sim/world/office.h"
#include "tests/sim/test_worlds.h"

namespace doe::sim {
namespace {

// ChannelByte is std::lround on every float near a rounding boundary (within 4096 ulps of each
// half-integer and integer in [0, 256)) and on every 61st float of [0, 256) besides; outside [0, 256)
// it falls back to std::lround.
TEST(ChannelByte, IsStdLroundBitForBit) {
  const auto check = [](float v) {
    ASSERT_EQ(ChannelByte(v), static_cast<uint8_t>(std::lround(v))) << v;
  };
  const auto bits = [](float v) {
    uint32_t b;
    std::memcpy(&b, &v, sizeof(b));
    return b;
  };
  const auto value = [](uint32_t b) {
    float v;
    std::memcpy(&v, &b, sizeof(v));
    return v;
  };
  for (int h = 0; h < 512; ++h) {
    const uint32_t centre = bits(0.5f * static_cast<float>(h));
    for (uint32_t d = 0; d < 4096; ++d) {
      check(value(centre + d));
      if (centre >= d) check(value(centre - d));
    }
  }
  for (uint32_t b = 0; b < bits(256.0f); b += 61) check(value(b));
  for (float v : {-0.5f, -0.49999997f, 256.0f, 300.4f, 1e9f}) check(v);
}

TEST(EmbreeRenderer, OfficeIsMultiViewConsistent) {
  World world;
  world.objects = BuildOffice(OfficeOptions{});
  for (size_t i = 0; i < world.objects.size(); ++i) world.objects[i].instance_id = static_cast<uint16_t>(i + 1);
  const auto renderer = MakeEmbreeRenderer(world);
  const PinholeCamera camera = PinholeCamera::TumFr3();
  const Pose a = LookAt({0.0, -1.8, 1.3}, {0.0, 1.0, 0.9});
  const Pose b = LookAt({0.25, -1.6, 1.4}, {-0.2, 1.0, 0.85});
  RenderedFrame fa, fb;
  renderer->Render(camera, a, &fa);
  renderer->Render(camera, b, &fb);
  const Pose b_from_a = b.inverse() * a;
  long visible = 0, agree = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double z = fa.depth(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d p = b_from_a * camera.BackProject({u, v}, z);
      const auto px = camera.ProjectIfVisible(p);
      if (!px) continue;
      const int ub = static_cast<int>(std::lround(px->x())), vb = static_cast<int>(std::lround(px->y()));
      const double zb = fb.depth(vb, ub);
      const double tolerance = 0.01 + 0.01 * p.z();
      if (zb <= 0 || p.z() > zb + tolerance) continue;  // occluded in b: not mutually visible
      ++visible;
      if (std::abs(p.z() - zb) <= tolerance) ++agree;
    }
  }
  ASSERT_GT(visible, 200000);
  EXPECT_GE(static_cast<double>(agree) / static_cast<double>(visible), 0.99) << agree << " of " << visible;
}

TEST(EmbreeRenderer, OfficeHasEnoughOrbFeatures) {
  World world;
  world.objects = BuildOffice(OfficeOptions{});
  for (size_t i = 0; i < world.objects.size(); ++i) world.objects[i].instance_id = static_cast<uint16_t>(i + 1);
  world.lights.push_back(Light{});
  const auto renderer = MakeEmbreeRenderer(world);
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(2000);
  for (const Pose& pose : {LookAt({0.0, -1.8, 1.3}, {0.0, 1.0, 0.9}), LookAt({1.5, -1.5, 1.4}, {-1.0, 1.0, 1.0}),
                           LookAt({-1.5, -1.0, 1.3}, {1.0, 1.5, 0.9})}) {
    RenderedFrame frame;
    renderer->Render(PinholeCamera::TumFr3(), pose, &frame);
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat grey;
    cv::cvtColor(frame.color, grey, cv::COLOR_BGR2GRAY);
    orb->detect(grey, keypoints);
    EXPECT_GE(keypoints.size(), 800u) << "camera at " << pose.translation().transpose();
    RecordProperty("orb_features", static_cast<int>(keypoints.size()));
  }
}

TEST(EmbreeRenderer, OutputDoesNotDependOnTheThreadCount) {
  World world;
  world.objects = BuildOffice(OfficeOptions{});
  for (size_t i = 0; i < world.objects.size(); ++i) world.objects[i].instance_id = static_cast<uint16_t>(i + 1);
  RenderOptions options;
  options.supersample = 2;
  options.shadows = true;
  const Pose pose = LookAt({0.2, -1.7, 1.35}, {0.0, 1.0, 0.9});
  RenderedFrame one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    MakeEmbreeRenderer(world, options)->Render(PinholeCamera::TumFr3(), pose, &one);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    MakeEmbreeRenderer(world, options)->Render(PinholeCamera::TumFr3(), pose, &two);
  }
  EXPECT_EQ(cv::norm(one.color, two.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(one.depth, two.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(one.instance != two.instance), 0);
}

// A dynamic plane filling the view 0.5 m in front of a camera with the fr1 lens: its far vertices
// project to ~1e16 pixels through the lens polynomial, which the silhouette's search region used to
// convert to int (undefined; it gave an empty region, so a person filling the view had no
// silhouette and a visible fraction of 0 in boxes.json; found by
// RenderProperty.BoxesAgreeWithTheMasksAndTheSilhouettes). The silhouette covers every pixel.
TEST(EmbreeRenderer, SilhouetteOfAnObjectFillingTheViewThroughAStrongLens) {
  World world;
  Object plane = test_worlds::Single("plane", 1, {test_worlds::Quad({-50, 0.5f, -50}, {100, 0, 0}, {0, 0, 100})});
  plane.dynamic = true;
  world.objects.push_back(plane);
  const auto renderer = MakeEmbreeRenderer(world);
  PinholeCamera camera = PinholeCamera::TumFr1();
  camera.width = 160, camera.height = 120, camera.fx = 129.3, camera.fy = 129.1, camera.cx = 79.6, camera.cy = 63.8;
  const Pose pose = LookAt({0, 0, 0}, {0, 1, 0});
  const Silhouette s = renderer->ObjectSilhouette(0, camera, pose);
  EXPECT_EQ(s.pixels, camera.width * camera.height);
  EXPECT_EQ(s.full_box, cv::Rect(0, 0, camera.width, camera.height));
}

}  // namespace
}  // namespace doe::sim
