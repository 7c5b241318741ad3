// Ground truth of moving people on a rendered walking scene: outside the moving mask the world is
// static (consecutive frames reproject consistently under the ground-truth poses); inside it, each
// pixel's displacement takes its surface point back to where the previous frame saw it.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/dataset/world_builder.h"
#include "sim/render/embree_renderer.h"
#include "sim/scene/scene.h"

namespace doe::sim {
namespace {

TEST(PeopleGroundTruth, MovingMaskExplainsEveryInconsistencyBetweenFrames) {
  SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml");
  scene.camera = scene.camera.Resized(320, 240);
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  ASSERT_EQ(actors.size(), 2u);
  const auto renderer = MakeEmbreeRenderer(world);
  const auto motion = BuildCameraMotion(scene);
  auto stage = [&](double t) {
    for (const auto& a : actors) a->Stage(t, renderer.get());
    renderer->AdvanceFrame();
  };
  const double dt = 1.0 / scene.fps;
  const PinholeCamera& camera = scene.camera;
  long static_visible = 0, static_agree = 0, moving_visible = 0, moving_agree = 0, moving_pixels = 0;
  for (double t0 : {1.0, 2.0, 5.5}) {  // walker_1 passes in front of the camera at about 2 s
    stage(t0 - dt);
    RenderedFrame previous, current;
    const Pose a = motion->WorldFromCamera(t0 - dt), b = motion->WorldFromCamera(t0);
    renderer->Render(camera, a, &previous);
    stage(t0);
    renderer->Render(camera, b, &current);
    const Pose camera_a_from_world = a.inverse();
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const double z = current.depth(v, u);
        if (z <= 0) continue;
        const cv::Vec3f d = current.displacement(v, u);
        const bool moving = std::sqrt(d.dot(d)) > scene.ground_truth.moving_threshold;
        Eigen::Vector3d p = b * camera.BackProject({u, v}, z);
        if (moving) p -= Eigen::Vector3d(d[0], d[1], d[2]), ++moving_pixels;
        const auto px = camera.ProjectIfVisible(camera_a_from_world * p);
        if (!px) continue;
        const double za = (camera_a_from_world * p).z();
        const float seen = previous.depth(static_cast<int>(std::lround(px->y())), static_cast<int>(std::lround(px->x())));
        const double tolerance = 0.01 + 0.01 * za;
        if (seen <= 0 || za > seen + tolerance) continue;  // hidden in the previous frame
        const bool agree = std::abs(za - seen) <= tolerance;
        (moving ? moving_visible : static_visible) += 1;
        (moving ? moving_agree : static_agree) += agree;
      }
    }
  }
  ASSERT_GT(moving_pixels, 5000);  // people were in view
  EXPECT_GE(static_agree, 0.98 * static_visible) << static_agree << " of " << static_visible;
  EXPECT_GE(moving_agree, 0.90 * moving_visible) << moving_agree << " of " << moving_visible;
  RecordProperty("static_agree_permille", static_cast<int>(1000 * static_agree / std::max(1L, static_visible)));
  RecordProperty("moving_agree_permille", static_cast<int>(1000 * moving_agree / std::max(1L, moving_visible)));
}

}  // namespace
}  // namespace doe::sim
