// The OSMesa backend: the pixel-centre convention, displacement and silhouettes against Embree's on an
// analytic scene, agreement with the Embree backend on the default office and on a walking scene
// (depth, instance ids, colour PSNR, moving masks), determinism and bad input.
#include "sim/render/osmesa_renderer.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/dataset/world_builder.h"
#include "sim/render/embree_renderer.h"
#include "sim/render/make_renderer.h"
#include "sim/scene/scene.h"
#include "tests/sim/test_worlds.h"

namespace doe::sim {
namespace {

using test_worlds::Quad;
using test_worlds::Single;

TEST(OsmesaRenderer, FactoryListsBothBackendsAndRejectsUnknownOnes) {
  const std::vector<std::string> available = AvailableRendererBackends();
  EXPECT_NE(std::find(available.begin(), available.end(), "osmesa"), available.end());
  World world;
  world.objects.push_back(Single("plane", 1, {Quad({-5, 2, -5}, {10, 0, 0}, {0, 0, 10})}));
  EXPECT_EQ(MakeRenderer("osmesa", world)->name(), "osmesa");
  EXPECT_EQ(MakeRenderer("embree", world)->name(), "embree");
  try {
    MakeRenderer("vulkan", world);
    FAIL() << "no error for an unknown backend";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: embree, osmesa"), std::string::npos) << e.what();
  }
}

// A wall edge seen at a known pixel column: the plane x >= 0.5 at y = 2 m covers exactly the pixel
// centres u >= cx + fx 0.5 / 2 (pixel centres at integer coordinates), and the image is not flipped.
TEST(OsmesaRenderer, PixelCentresAreAtIntegerCoordinates) {
  World world;
  world.objects.push_back(Single("right", 1, {Quad({0.5f, 2, -50}, {0, 0, 100}, {50, 0, 0})}));
  world.objects.push_back(Single("top", 2, {Quad({-50, 3, 1.5f}, {100, 0, 0}, {0, 0, 50})}));
  PinholeCamera camera = PinholeCamera::TumFr3();
  camera.cx = 300.0, camera.cy = 200.0, camera.fx = 500.3, camera.fy = 500.3;
  const auto renderer = MakeOsmesaRenderer(world);
  RenderedFrame frame;
  renderer->Render(camera, LookAt({0, 0, 1}, {0, 1, 1}), &frame);
  // Right wall: u >= 300 + 500.3 * 0.25 = 425.075 -> the first covered column is 426.
  EXPECT_EQ(frame.instance(300, 425), 0);
  EXPECT_EQ(frame.instance(300, 426), 1);
  // Upper plane z >= 1.5 at y = 3: image rows v <= 200 - 500.3 * 0.5 / 3 = 116.62 -> rows 0..116.
  EXPECT_EQ(frame.instance(116, 100), 2);
  EXPECT_EQ(frame.instance(117, 100), 0);
}

TEST(OsmesaRenderer, DisplacementAndSilhouetteMatchEmbreeOnAnAnalyticScene) {
  const World world = test_worlds::SquareBehindPillar();
  const auto gl = MakeOsmesaRenderer(world);
  const auto rt = MakeEmbreeRenderer(world);
  const PinholeCamera camera = PinholeCamera::TumFr3();
  const Pose pose = LookAt({0, 0, 1}, {0, 1, 1});
  const Silhouette a = gl->ObjectSilhouette(1, camera, pose), b = rt->ObjectSilhouette(1, camera, pose);
  EXPECT_NEAR(a.pixels, b.pixels, 0.002 * b.pixels);
  EXPECT_LE(std::abs(a.full_box.x - b.full_box.x), 1);
  EXPECT_LE(std::abs(a.full_box.width - b.full_box.width), 1);
  EXPECT_LE(std::abs(a.full_box.height - b.full_box.height), 1);
  // Lift the square's top edge by 10 cm and move the whole square 5 cm along +x.
  std::vector<Eigen::Vector3f> positions = world.objects[1].surfaces[0].mesh.positions;
  positions[2].z() += 0.1f, positions[3].z() += 0.1f;
  Pose moved = Pose::Identity();
  moved.translation() = Eigen::Vector3d(0.05, 0, 0);
  for (Renderer* r : {gl.get(), rt.get()}) {
    r->SetSurfaceVertices(1, 0, positions, {});
    r->SetObjectPose(1, moved);
    r->AdvanceFrame();
  }
  RenderedFrame fa, fb;
  gl->Render(camera, pose, &fa);
  rt->Render(camera, pose, &fb);
  for (int v : {108, 200, 300, 368}) {
    ASSERT_EQ(fa.instance(v, 400), 2) << v;
    const double z = 1.0 - 2.0 * (v - camera.cy) / camera.fy;
    EXPECT_NEAR(fa.displacement(v, 400)[2], 0.1 * (z - 0.5) / 1.1, 1e-4) << v;
    EXPECT_NEAR(fa.displacement(v, 400)[0], 0.05, 1e-5) << v;
    EXPECT_NEAR(fa.displacement(v, 400)[2], fb.displacement(v, 400)[2], 1e-5) << v;
  }
  EXPECT_EQ(fa.displacement(20, 20)[2], 0.0f);
  // Nothing staged: no motion in the next frame.
  gl->AdvanceFrame();
  gl->Render(camera, pose, &fa);
  EXPECT_EQ(cv::norm(fa.displacement, cv::NORM_INF), 0.0);
}

// Per-pixel agreement of two renders of the same state.
struct Agreement {
  double depth = 0;     // fraction of pixels away from depth edges with |dz| <= 1 mm + 0.1 % z
  double instance = 0;  // fraction of pixels with the same instance id
  double psnr = 0;      // colour, dB
  double moving = 0;    // fraction of pixels with the same moving-mask value
  double moving_iou = 1;  // intersection over union of the two moving masks (1 if both are empty)
  long moving_pixels = 0;  // in the reference
};

cv::Mat MovingMask(const cv::Mat3f& displacement, double threshold) {
  cv::Mat mask(displacement.size(), CV_8UC1);
  const float squared = static_cast<float>(threshold * threshold);
  for (int y = 0; y < displacement.rows; ++y)
    for (int x = 0; x < displacement.cols; ++x) {
      const cv::Vec3f d = displacement(y, x);
      mask.at<uint8_t>(y, x) = d.dot(d) > squared ? 255 : 0;
    }
  return mask;
}

// Pixels within 2 px of a depth edge (a jump of more than 1 cm + 1 % between 4-neighbours, or the
// border of "no surface") in either frame.
cv::Mat DepthEdges(const cv::Mat1f& a, const cv::Mat1f& b) {
  cv::Mat edges = cv::Mat::zeros(a.size(), CV_8UC1);
  for (const cv::Mat1f* d : {&a, &b})
    for (int y = 0; y < d->rows; ++y)
      for (int x = 0; x < d->cols; ++x) {
        const float z = (*d)(y, x);
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
          if (x + dx >= d->cols || y + dy >= d->rows) continue;
          const float n = (*d)(y + dy, x + dx);
          if ((z <= 0) != (n <= 0) || std::abs(z - n) > 0.01f + 0.01f * std::max(z, n))
            edges.at<uint8_t>(y, x) = edges.at<uint8_t>(y + dy, x + dx) = 255;
        }
      }
  cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  return edges;
}

Agreement Compare(const RenderedFrame& test, const RenderedFrame& reference, double moving_threshold) {
  Agreement a;
  const cv::Mat edges = DepthEdges(test.depth, reference.depth);
  long depth_total = 0, depth_ok = 0, id_ok = 0;
  for (int y = 0; y < test.depth.rows; ++y)
    for (int x = 0; x < test.depth.cols; ++x) {
      id_ok += test.instance(y, x) == reference.instance(y, x);
      if (edges.at<uint8_t>(y, x)) continue;
      const double z = reference.depth(y, x), dz = std::abs(test.depth(y, x) - z);
      ++depth_total;
      depth_ok += dz <= 0.001 + 0.001 * z;
    }
  const double pixels = static_cast<double>(test.depth.total());
  a.depth = depth_total > 0 ? static_cast<double>(depth_ok) / static_cast<double>(depth_total) : 0.0;
  a.instance = static_cast<double>(id_ok) / pixels;
  a.psnr = cv::PSNR(test.color, reference.color);
  const cv::Mat ma = MovingMask(test.displacement, moving_threshold);
  const cv::Mat mb = MovingMask(reference.displacement, moving_threshold);
  a.moving = 1.0 - static_cast<double>(cv::countNonZero(ma != mb)) / pixels;
  const int both = cv::countNonZero(ma & mb), either = cv::countNonZero(ma | mb);
  a.moving_iou = either > 0 ? static_cast<double>(both) / either : 1.0;
  a.moving_pixels = cv::countNonZero(mb);
  return a;
}

void ExpectAgreement(const Agreement& a, const std::string& what) {
  EXPECT_GE(a.depth, 0.99) << what;
  EXPECT_GE(a.instance, 0.99) << what;
  EXPECT_GE(a.psnr, 30.0) << what;
  EXPECT_GE(a.moving, 0.98) << what;
  std::printf("%s: depth %.5f, ids %.5f, PSNR %.2f dB, moving %.5f (IoU %.4f of %ld pixels)\n", what.c_str(),
              a.depth, a.instance, a.psnr, a.moving, a.moving_iou, a.moving_pixels);
}

void Record(const Agreement& a, const std::string& prefix) {
  ::testing::Test::RecordProperty(prefix + "_depth_permille", static_cast<int>(std::floor(1000 * a.depth)));
  ::testing::Test::RecordProperty(prefix + "_instance_permille", static_cast<int>(std::floor(1000 * a.instance)));
  ::testing::Test::RecordProperty(prefix + "_psnr_centi_db", static_cast<int>(std::floor(100 * a.psnr)));
  ::testing::Test::RecordProperty(prefix + "_moving_permille", static_cast<int>(std::floor(1000 * a.moving)));
}

TEST(OsmesaRenderer, AgreesWithEmbreeOnTheOffice) {
  const SceneDescription scene =
      ParseSceneText("name: office\nmotion: {type: halfsphere}\nlighting:\n  lights:\n    - {type: directional, "
                     "direction: [0.3, 0.5, -1]}\n    - {type: point, position: [0.5, 0.5, 2.6], color: [0.3, 0.3, 0.3]}\n",
                     "office.yaml", ".");
  const World world = BuildWorld(scene);
  const auto gl = MakeOsmesaRenderer(world);
  const auto rt = MakeEmbreeRenderer(world);
  const auto motion = BuildCameraMotion(scene);
  for (const auto& [size, t] : {std::pair{cv::Size(640, 480), 0.0}, std::pair{cv::Size(320, 240), 7.0},
                                std::pair{cv::Size(320, 240), 15.0}}) {
    const PinholeCamera camera = scene.camera.Resized(size.width, size.height);
    RenderedFrame a, b;
    gl->Render(camera, motion->WorldFromCamera(t), &a);
    rt->Render(camera, motion->WorldFromCamera(t), &b);
    const Agreement agreement = Compare(a, b, scene.ground_truth.moving_threshold);
    ExpectAgreement(agreement, "office " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                                   " t=" + std::to_string(t));
    if (t == 0.0) Record(agreement, "office");
  }
}

TEST(OsmesaRenderer, AgreesWithEmbreeOnAWalkingScene) {
  const SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml");
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  ASSERT_EQ(actors.size(), 2u);
  const auto gl = MakeOsmesaRenderer(world);
  const auto rt = MakeEmbreeRenderer(world);
  const auto motion = BuildCameraMotion(scene);
  const double dt = 1.0 / scene.fps;
  long moving = 0;
  for (double t : {1.0, 2.0, 9.0}) {  // walker_1 passes in front of the camera at about 2 s
    for (Renderer* r : {gl.get(), rt.get()}) {
      for (double s : {t - dt, t}) {
        for (const auto& actor : actors) actor->Stage(s, r);
        r->AdvanceFrame();
      }
    }
    // Full size when walker_1 is close, quarter size otherwise.
    const PinholeCamera camera = t == 2.0 ? scene.camera : scene.camera.Resized(320, 240);
    RenderedFrame a, b;
    gl->Render(camera, motion->WorldFromCamera(t), &a);
    rt->Render(camera, motion->WorldFromCamera(t), &b);
    const Agreement agreement = Compare(a, b, scene.ground_truth.moving_threshold);
    ExpectAgreement(agreement, "walking_xyz " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                   " t=" + std::to_string(t));
    moving += agreement.moving_pixels;
    if (t == 2.0) Record(agreement, "walking");
    // Silhouettes (ground-truth full boxes) agree too.
    for (const auto& actor : actors) {
      const Silhouette sa = gl->ObjectSilhouette(actor->object(), camera, motion->WorldFromCamera(t));
      const Silhouette sb = rt->ObjectSilhouette(actor->object(), camera, motion->WorldFromCamera(t));
      EXPECT_NEAR(sa.pixels, sb.pixels, 0.02 * sb.pixels + 20) << "t=" << t;
      if (sb.pixels > 0) {
        EXPECT_GE((sa.full_box & sb.full_box).area(), 0.95 * sb.full_box.area()) << "t=" << t;
      }
    }
  }
  EXPECT_GT(moving, 3000);  // people were in view and moving
}

TEST(OsmesaRenderer, SupersampledColourAgreesWithEmbree) {
  const SceneDescription scene = ParseSceneText("name: office\nmotion: {type: xyz}\n", "office.yaml", ".");
  const World world = BuildWorld(scene);
  RenderOptions options;
  options.supersample = 2;
  options.normals = true;
  const auto gl = MakeOsmesaRenderer(world, options);
  const auto rt = MakeEmbreeRenderer(world, options);
  const PinholeCamera camera = scene.camera.Resized(320, 240);
  const Pose pose = BuildCameraMotion(scene)->WorldFromCamera(3.0);
  RenderedFrame a, b;
  gl->Render(camera, pose, &a);
  rt->Render(camera, pose, &b);
  EXPECT_GE(cv::PSNR(a.color, b.color), 30.0);
  std::printf("office 320x240 2x2 supersampled: PSNR %.2f dB\n", cv::PSNR(a.color, b.color));
  // Normals: unit, camera frame, facing the camera; the same as Embree's away from edges.
  const cv::Mat edges = DepthEdges(a.depth, b.depth);
  long total = 0, close = 0;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      if (edges.at<uint8_t>(y, x) || b.depth(y, x) <= 0) continue;
      ++total;
      close += a.normal(y, x).dot(b.normal(y, x)) > 0.999f;
    }
  EXPECT_GE(close, 0.99 * total) << close << " of " << total;
  std::printf("normals within 2.6 degrees of Embree's: %ld of %ld pixels away from edges\n", close, total);
}

TEST(OsmesaRenderer, RendersAreByteIdentical) {
  SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml");
  scene.camera = scene.camera.Resized(320, 240);
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  const auto motion = BuildCameraMotion(scene);
  RenderedFrame frames[3];
  const auto first = MakeOsmesaRenderer(world);
  const auto second = MakeOsmesaRenderer(world);
  for (int k = 0; k < 3; ++k) {
    Renderer* r = k < 2 ? first.get() : second.get();
    for (double s : {1.9, 2.0}) {
      for (const auto& actor : actors) actor->Stage(s, r);
      r->AdvanceFrame();
    }
    r->Render(scene.camera, motion->WorldFromCamera(2.0), &frames[k]);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(cv::norm(frames[0].color, frames[k].color, cv::NORM_INF), 0.0) << k;
    EXPECT_EQ(cv::norm(frames[0].depth, frames[k].depth, cv::NORM_INF), 0.0) << k;
    EXPECT_EQ(cv::countNonZero(frames[0].instance != frames[k].instance), 0) << k;
    EXPECT_EQ(cv::norm(frames[0].displacement, frames[k].displacement, cv::NORM_INF), 0.0) << k;
  }
}

// Refused by this backend only (the input errors of every backend are in renderer_test.cc).
TEST(OsmesaRenderer, ShadowsAndLensDistortionAreInputErrors) {
  World world;
  world.objects.push_back(Single("plane", 1, {Quad({-5, 2, -5}, {10, 0, 0}, {0, 0, 10})}));
  RenderOptions shadows;
  shadows.shadows = true;
  try {
    MakeOsmesaRenderer(world, shadows);
    FAIL() << "shadows were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shadows"), std::string::npos) << e.what();
  }
  const auto renderer = MakeOsmesaRenderer(world);
  RenderedFrame frame;
  EXPECT_THROW(renderer->Render(PinholeCamera::TumFr1(), LookAt({0, 0, 1}, {0, 1, 1}), &frame), InputError);
}

}  // namespace
}  // namespace doe::sim
