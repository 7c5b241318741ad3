// The Embree backend against analytic scenes, multi-view consistency on the office, determinism.
#include "sim/render/embree_renderer.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include "core/camera.h"
#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/world/office.h"

namespace doe::sim {
namespace {

// Two triangles spanning origin, origin + a, origin + a + b, origin + b.
Surface Quad(const Eigen::Vector3f& origin, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  Surface s;
  s.mesh.positions = {origin, origin + a, origin + a + b, origin + b};
  const Eigen::Vector3f n = a.cross(b).normalized();
  s.mesh.normals = {n, n, n, n};
  s.mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  s.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.texture = Texture::Constant({0.5f, 0.5f, 0.5f});
  return s;
}

Object Single(const std::string& name, uint16_t id, std::vector<Surface> surfaces) {
  Object o;
  o.name = name;
  o.class_name = name;
  o.instance_id = id;
  o.surfaces = std::move(surfaces);
  return o;
}

TEST(EmbreeRenderer, PlaneAtKnownDistanceHasExactDepthEverywhere) {
  World world;
  // The plane y = 2.5, far larger than the view.
  world.objects.push_back(Single("plane", 7, {Quad({-50, 2.5f, -50}, {100, 0, 0}, {0, 0, 100})}));
  const auto renderer = MakeEmbreeRenderer(world);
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

TEST(EmbreeRenderer, BoxRoomHasAnalyticDepthAndBackProjectsOntoItsWalls) {
  const World world = BoxRoom();
  const auto renderer = MakeEmbreeRenderer(world);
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

TEST(EmbreeRenderer, MovingAnObjectRefitsIt) {
  World world;
  Object plane = Single("plane", 1, {Quad({-50, 0, -50}, {100, 0, 0}, {0, 0, 100})});
  plane.dynamic = true;
  plane.world_from_object.translation() = Eigen::Vector3d(0, 2, 0);
  world.objects.push_back(plane);
  const auto renderer = MakeEmbreeRenderer(world);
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

TEST(EmbreeRenderer, DeformedVerticesMoveOnlyTheirPartAndSilhouettesIgnoreOcclusion) {
  World world;
  // A static wall at y = 4 and, in front of it at y = 2, a dynamic 1 x 1 m square (x in [-0.5, 0.5],
  // z in [0.5, 1.5]) that is half hidden behind a static pillar x in [-0.5, 0] at y = 1.
  world.objects.push_back(Single("wall", 1, {Quad({-50, 4, -50}, {100, 0, 0}, {0, 0, 100})}));
  Object square = Single("square", 2, {Quad({-0.5f, 2, 0.5f}, {1, 0, 0}, {0, 0, 1})});
  square.dynamic = true;
  world.objects.push_back(square);
  world.objects.push_back(Single("pillar", 3, {Quad({-0.5f, 1, -10}, {0.5f, 0, 0}, {0, 0, 20})}));
  const auto renderer = MakeEmbreeRenderer(world);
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
}

TEST(EmbreeRenderer, LambertShadingOfAPlaneFacingTheLight) {
  World world;
  world.objects.push_back(Single("plane", 1, {Quad({-50, 2, -50}, {100, 0, 0}, {0, 0, 100})}));
  world.ambient = {0.2f, 0.2f, 0.2f};
  Light light;
  light.direction = {0, 1, 0};  // travelling along +y: straight onto the plane's camera-facing side
  light.color = {0.6f, 0.6f, 0.6f};
  world.lights = {light};
  const auto renderer = MakeEmbreeRenderer(world);
  RenderedFrame frame;
  renderer->Render(PinholeCamera::TumFr3(), LookAt({0, 0, 1}, {0, 1, 1}), &frame);
  // albedo 0.5 x (0.2 + 0.6 x 1) = 0.4 -> 102 of 255.
  const cv::Vec3b c = frame.color.at<cv::Vec3b>(240, 320);
  EXPECT_NEAR(c[0], 102, 1);
  EXPECT_NEAR(c[2], 102, 1);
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

TEST(EmbreeRenderer, BadWorldsAreInputErrors) {
  EXPECT_THROW(MakeEmbreeRenderer(World{}), InputError);
  RenderOptions bad;
  bad.supersample = 0;
  World world = BoxRoom();
  EXPECT_THROW(MakeEmbreeRenderer(world, bad), InputError);
  world.objects[0].surfaces[0].texture.reset();
  EXPECT_THROW(MakeEmbreeRenderer(world), InputError);
}

}  // namespace
}  // namespace doe::sim
