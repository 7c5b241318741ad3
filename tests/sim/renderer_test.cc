// Properties every renderer backend has, one suite run on each (embree, and osmesa where the build
// has it): exact depth on analytic scenes, refitting moved and deformed geometry with its displacement,
// silhouettes that ignore occlusion, Lambert shading, bad worlds. Backend-specific tests are in
// embree_renderer_test.cc and osmesa_renderer_test.cc.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/render/make_renderer.h"
#include "tests/sim/test_worlds.h"

namespace doe::sim {
namespace {

using test_worlds::Quad;
using test_worlds::Single;

class RendererTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Renderer> Make(const World& world, const RenderOptions& options = {}) const {
    return MakeRenderer(GetParam(), world, options);
  }
};

TEST_P(RendererTest, PlaneAtKnownDistanceHasExactDepthEverywhere) {
  World world;
  // The plane y = 2.5, far larger than the view.
  world.objects.push_back(Single("plane", 7, {Quad({-50, 2.5f, -50}, {100, 0, 0}, {0, 0, 100})}));
  const auto renderer = Make(world);
  const PinholeCamera camera = PinholeCamera::TumFr3();
  RenderedFrame frame;
  renderer->Render(camera, LookAt({0.3, 0.0, 1.2}, {0.3, 1.0, 1.2}), &frame);
  ASSERT_EQ(frame.depth.rows, 480);
  double worst = 0;
  for (int y = 0; y < frame.depth.rows; ++y)
    for (int x = 0; x < frame.depth.cols; ++x) {
      worst = std::max(worst, std::abs(frame.depth(y, x) - 2.5));
      ASSERT_EQ(frame.instance(y, x), 7);
    }
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(cv::norm(frame.displacement, cv::NORM_INF), 0.0);
}

// A closed box room x in [-1, 1], y in [-3, 4], z in [0, 3]; the camera at (0, 0, 1.5) looks along +y.
World BoxRoom() {
  World world;
  world.objects.push_back(Single("floor", 1, {Quad({-1, -3, 0}, {2, 0, 0}, {0, 7, 0})}));
  world.objects.push_back(Single("ceiling", 2, {Quad({-1, -3, 3}, {0, 7, 0}, {2, 0, 0})}));
  world.objects.push_back(Single("west", 3, {Quad({-1, -3, 0}, {0, 7, 0}, {0, 0, 3})}));
  world.objects.push_back(Single("east", 4, {Quad({1, -3, 0}, {0, 0, 3}, {0, 7, 0})}));
  world.objects.push_back(Single("north", 5, {Quad({-1, 4, 0}, {0, 0, 3}, {2, 0, 0})}));
  world.objects.push_back(Single("south", 6, {Quad({-1, -3, 0}, {2, 0, 0}, {0, 0, 3})}));
  return world;
}

// z-depth of the box room seen through pixel (u, v): the nearest plane along (x, 1, -y) in world terms.
double RoomDepth(const PinholeCamera& c, double u, double v) {
  const double x = (u - c.cx) / c.fx, y = (v - c.cy) / c.fy;
  double t = 4.0;                                   // north wall y = 4
  if (x != 0) t = std::min(t, 1.0 / std::abs(x));   // side walls x = +-1
  if (y > 0) t = std::min(t, 1.5 / y);              // floor (world dz = -y)
  if (y < 0) t = std::min(t, 1.5 / -y);             // ceiling
  return t;
}

TEST_P(RendererTest, BoxRoomHasAnalyticDepthAndBackProjectsOntoItsWalls) {
  const World world = BoxRoom();
  const auto renderer = Make(world);
  const PinholeCamera camera = PinholeCamera::TumFr3();
  const Pose world_from_camera = LookAt({0, 0, 1.5}, {0, 1, 1.5});
  RenderedFrame frame;
  renderer->Render(camera, world_from_camera, &frame);
  // Chosen pixels: the centre (north wall, 4 m), the left edge (west wall), bottom row (floor).
  EXPECT_NEAR(frame.depth(240, 320), 4.0, 1e-4);
  EXPECT_EQ(frame.instance(240, 320), 5);
  EXPECT_NEAR(frame.depth(240, 0), RoomDepth(camera, 0, 240), 1e-4);
  EXPECT_EQ(frame.instance(240, 0), 3);
  EXPECT_NEAR(frame.depth(479, 320), RoomDepth(camera, 320, 479), 1e-4);
  EXPECT_EQ(frame.instance(479, 320), 1);
  double worst_depth = 0, worst_surface = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double z = frame.depth(v, u);
      worst_depth = std::max(worst_depth, std::abs(z - RoomDepth(camera, u, v)));
      // Back-projected with the intrinsics and the pose, the point lies on a wall of the room.
      const Eigen::Vector3d p = world_from_camera * camera.BackProject({u, v}, z);
      const double to_wall = std::min({std::abs(p.x() - 1), std::abs(p.x() + 1), std::abs(p.y() - 4),
                                       std::abs(p.z()), std::abs(p.z() - 3)});
      worst_surface = std::max(worst_surface, to_wall);
    }
  }
  EXPECT_LT(worst_depth, 1e-4);
  EXPECT_LT(worst_surface, 1e-4);
}

// Both backends have the same near plane, 1 mm in front of the camera: a surface 0.5 mm in front of it
// is not seen, the one 2 m behind it is (a camera inside an object sees the object's far side).
TEST_P(RendererTest, SurfacesNearerThanTheNearPlaneAreNotSeen) {
  World world;
  world.objects.push_back(test_worlds::Single("near", 1, {test_worlds::Quad({-5, 0.0005f, -5}, {10, 0, 0}, {0, 0, 10})}));
  world.objects.push_back(test_worlds::Single("far", 2, {test_worlds::Quad({-50, 2, -50}, {100, 0, 0}, {0, 0, 100})}));
  const auto renderer = Make(world);
  RenderedFrame frame;
  renderer->Render(PinholeCamera::TumFr3(), LookAt({0, 0, 0}, {0, 1, 0}), &frame);
  EXPECT_EQ(frame.instance(240, 320), 2);
  EXPECT_NEAR(frame.depth(240, 320), 2.0, 1e-4);
  EXPECT_EQ(cv::countNonZero(frame.instance == 1), 0);
}

TEST_P(RendererTest, MovingAnObjectRefitsIt) {
  World world;
  Object plane = Single("plane", 1, {Quad({-50, 0, -50}, {100, 0, 0}, {0, 0, 100})});
  plane.dynamic = true;
  plane.world_from_object.translation() = Eigen::Vector3d(0, 2, 0);
  world.objects.push_back(plane);
  const auto renderer = Make(world);
  RenderedFrame frame;
  const Pose camera_pose = LookAt({0, 0, 1}, {0, 1, 1});
  renderer->Render(PinholeCamera::TumFr3(), camera_pose, &frame);
  EXPECT_NEAR(frame.depth(100, 100), 2.0, 1e-4);
  Pose moved = Pose::Identity();
  moved.translation() = Eigen::Vector3d(0, 3.25, 0);
  renderer->SetObjectPose(0, moved);
  renderer->AdvanceFrame();
  renderer->Render(PinholeCamera::TumFr3(), camera_pose, &frame);
  EXPECT_NEAR(frame.depth(100, 100), 3.25, 1e-4);
  // Every pixel of the plane carries the plane's motion since the previous state: 1.25 m along +y.
  EXPECT_NEAR(frame.displacement(100, 100)[1], 1.25f, 1e-5);
  EXPECT_NEAR(frame.displacement(400, 600)[1], 1.25f, 1e-5);
  EXPECT_NEAR(frame.displacement(400, 600)[0], 0.0f, 1e-6);
  // Nothing staged: the next frame has not moved.
  renderer->AdvanceFrame();
  renderer->Render(PinholeCamera::TumFr3(), camera_pose, &frame);
  EXPECT_EQ(frame.displacement(100, 100)[1], 0.0f);
}

TEST_P(RendererTest, DeformedVerticesMoveOnlyTheirPartAndSilhouettesIgnoreOcclusion) {
  const World world = test_worlds::SquareBehindPillar();
  const auto renderer = Make(world);
  const PinholeCamera camera = PinholeCamera::TumFr3();
  const Pose camera_pose = LookAt({0, 0, 1}, {0, 1, 1});
  const Silhouette s = renderer->ObjectSilhouette(1, camera, camera_pose);
  // The square spans 0.5 m = 0.5 * f / 2 px each way around the principal point at 2 m.
  EXPECT_NEAR(s.full_box.width, 535.4 * 0.5, 2.0);
  EXPECT_NEAR(s.full_box.height, 539.2 * 0.5, 2.0);
  EXPECT_NEAR(s.pixels, 535.4 * 0.5 * 539.2 * 0.5, 600.0);
  RenderedFrame frame;
  renderer->Render(camera, camera_pose, &frame);
  const int visible = cv::countNonZero(frame.instance == 2);
  EXPECT_NEAR(static_cast<double>(visible) / s.pixels, 0.5, 0.01);  // the pillar hides the left half
  // Given the render's instance image (whose object pixels need no second test), the same silhouette.
  const Silhouette given = renderer->ObjectSilhouette(1, camera, camera_pose, &frame.instance);
  EXPECT_EQ(given.pixels, s.pixels);
  EXPECT_EQ(given.full_box, s.full_box);
  // Lift the square's top edge by 10 cm: vertices 2 and 3 move, 0 and 1 stay.
  std::vector<Eigen::Vector3f> positions = world.objects[1].surfaces[0].mesh.positions;
  positions[2].z() += 0.1f, positions[3].z() += 0.1f;
  renderer->SetSurfaceVertices(1, 0, positions, {});
  renderer->AdvanceFrame();
  renderer->Render(camera, camera_pose, &frame);
  // The displacement of a point of the stretched square grows linearly from 0 at its bottom edge
  // (z = 0.5) to 0.1 m at its new top edge (z = 1.6): d = 0.1 (z - 0.5) / 1.1, with z = 1 - 2 (v - cy) / fy
  // the height seen at row v on the square 2 m away.
  for (int v : {108, 200, 300, 368}) {
    ASSERT_EQ(frame.instance(v, 400), 2) << v;
    const double z = 1.0 - 2.0 * (v - camera.cy) / camera.fy;
    EXPECT_NEAR(frame.displacement(v, 400)[2], 0.1 * (z - 0.5) / 1.1, 1e-4) << v;
    EXPECT_EQ(frame.displacement(v, 400)[0], 0.0f);
  }
  EXPECT_EQ(frame.displacement(20, 20)[2], 0.0f);  // the static wall did not move
  const Silhouette stretched = renderer->ObjectSilhouette(1, camera, camera_pose);
  const Silhouette stretched_given = renderer->ObjectSilhouette(1, camera, camera_pose, &frame.instance);
  EXPECT_GT(stretched.pixels, s.pixels);
  EXPECT_EQ(stretched_given.pixels, stretched.pixels);
  EXPECT_EQ(stretched_given.full_box, stretched.full_box);
}

TEST_P(RendererTest, LambertShadingOfAPlaneFacingTheLight) {
  World world;
  world.objects.push_back(Single("plane", 1, {Quad({-50, 2, -50}, {100, 0, 0}, {0, 0, 100})}));
  world.ambient = {0.2f, 0.2f, 0.2f};
  Light light;
  light.direction = {0, 1, 0};  // travelling along +y: straight onto the plane's camera-facing side
  light.color = {0.6f, 0.6f, 0.6f};
  world.lights = {light};
  const auto renderer = Make(world);
  RenderedFrame frame;
  renderer->Render(PinholeCamera::TumFr3(), LookAt({0, 0, 1}, {0, 1, 1}), &frame);
  // albedo 0.5 x (0.2 + 0.6 x 1) = 0.4 -> 102 of 255.
  const cv::Vec3b c = frame.color.at<cv::Vec3b>(240, 320);
  EXPECT_NEAR(c[0], 102, 1);
  EXPECT_NEAR(c[2], 102, 1);
}

TEST_P(RendererTest, BadWorldsAreInputErrors) {
  EXPECT_THROW(Make(World{}), InputError);
  RenderOptions bad;
  bad.supersample = 0;
  World world = BoxRoom();
  EXPECT_THROW(Make(world, bad), InputError);
  world.objects[0].surfaces[0].texture.reset();
  EXPECT_THROW(Make(world), InputError);
}

// Every backend this build has (OSMesa only where it was found at configure time).
INSTANTIATE_TEST_SUITE_P(Backends, RendererTest, ::testing::ValuesIn(AvailableRendererBackends()),
                         [](const ::testing::TestParamInfo<std::string>& backend) { return backend.param; });

}  // namespace
}  // namespace doe::sim
