// doe+ (filter/depth_motion.h) on planted geometry: a textured wall 3 m away seen by a camera that
// moves sideways, and a 0.4 m square patch (a body) 1.5 m away that moves in ways the paper's epipolar
// test cannot see. Each test fails when its mechanism is switched off.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "filter/depth_motion.h"
#include "filter/dynamic_filter.h"
#include "core/error.h"

namespace doe::filter {
namespace {

struct Planted {
  std::vector<cv::KeyPoint> previous, current;
  std::vector<cv::DMatch> matches;
  cv::Mat1f previous_depth, current_depth;
  std::vector<bool> on_patch;  // per current keypoint
  cv::Rect2d patch_box;        // the patch's image box in the current frame
};

constexpr double kWall = 3.0, kPatch = 1.5, kHalf = 0.2;

// The camera moves by `camera_x` metres along its x axis; the patch moves by `patch_motion` (metres,
// previous camera frame) on top of being seen from the moved camera.
Planted Plant(const PinholeCamera& cam, double camera_x, const cv::Vec3d& patch_motion) {
  Planted p;
  p.previous_depth = cv::Mat1f(cam.height, cam.width, static_cast<float>(kWall));
  p.current_depth = cv::Mat1f(cam.height, cam.width, static_cast<float>(kWall));
  auto project = [&](const cv::Vec3d& x) {
    return cv::Point2f(static_cast<float>(cam.fx * x[0] / x[2] + cam.cx), static_cast<float>(cam.fy * x[1] / x[2] + cam.cy));
  };
  const cv::Vec3d to_current(-camera_x, 0, 0);
  auto patch_rect = [&](const cv::Vec3d& offset) {
    const cv::Point2f a = project(cv::Vec3d(-kHalf, -kHalf, kPatch) + offset);
    const cv::Point2f b = project(cv::Vec3d(kHalf, kHalf, kPatch) + offset);
    return cv::Rect2d(a.x, a.y, b.x - a.x, b.y - a.y);
  };
  const cv::Rect2d before = patch_rect(cv::Vec3d(0, 0, 0)), after = patch_rect(patch_motion + to_current);
  p.previous_depth(cv::Rect(before)).setTo(static_cast<float>(kPatch));
  p.current_depth(cv::Rect(after)).setTo(static_cast<float>(kPatch + patch_motion[2]));
  p.patch_box = after;
  auto add = [&](const cv::Vec3d& x_previous, const cv::Vec3d& x_current, bool patch) {
    const cv::Point2f a = project(x_previous), b = project(x_current);
    if (a.x < 4 || a.y < 4 || b.x < 4 || b.y < 4 || a.x > cam.width - 5 || b.x > cam.width - 5 ||
        a.y > cam.height - 5 || b.y > cam.height - 5)
      return;
    if (!patch && ((before + cv::Size2d(0, 0)).contains(a) || after.contains(b))) return;  // hidden by the patch
    p.matches.emplace_back(static_cast<int>(p.current.size()), static_cast<int>(p.previous.size()), 0.f);
    p.previous.emplace_back(a, 31.f);
    p.current.emplace_back(b, 31.f);
    p.on_patch.push_back(patch);
  };
  for (double y = -1.3; y <= 1.3; y += 0.13)
    for (double x = -1.9; x <= 1.9; x += 0.13) add({x, y, kWall}, cv::Vec3d(x, y, kWall) + to_current, false);
  for (double y = -0.14; y <= 0.141; y += 0.07)
    for (double x = -0.14; x <= 0.141; x += 0.07)
      add({x, y, kPatch}, cv::Vec3d(x, y, kPatch) + patch_motion + to_current, true);
  return p;
}

FilterReport Filter(const Planted& p, Variant variant, const PinholeCamera& cam, bool with_box) {
  FilterOptions options;
  options.variant = variant;
  options.camera = cam;
  const std::vector<Detection> boxes = {{"person", p.patch_box, 1.0, -1}};
  FilterInput input;
  input.current = &p.current;
  input.previous = &p.previous;
  input.matches = &p.matches;
  input.detections = with_box ? &boxes : nullptr;
  input.current_depth = &p.current_depth;
  input.previous_depth = &p.previous_depth;
  return DynamicFilter(options).Run(input);
}

// Removed (dynamic) keypoints on the patch and on the wall.
std::pair<int, int> Removed(const Planted& p, const FilterReport& r) {
  int patch = 0, wall = 0;
  for (size_t i = 0; i < p.current.size(); ++i)
    if (r.keypoints[i].label == Label::kDynamic) (p.on_patch[i] ? patch : wall) += 1;
  return {patch, wall};
}

int PatchCount(const Planted& p) { return static_cast<int>(std::count(p.on_patch.begin(), p.on_patch.end(), true)); }

TEST(DepthMotion, MotionAlongTheEpipolarLinesIsSeenIn3d) {
  const PinholeCamera cam;
  // The camera moves 5 cm sideways and the patch 3 cm further the same way: every displacement lies
  // on its epipolar line (horizontal), so the epipolar distance is zero; the 3-D reprojection is ~11 px off.
  const Planted p = Plant(cam, 0.05, {0.03, 0, 0});
  ASSERT_EQ(PatchCount(p), 25);
  const auto [patch, wall] = Removed(p, Filter(p, Variant::kDoePlus, cam, false));
  EXPECT_EQ(patch, 25);
  EXPECT_EQ(wall, 0);
  // Under the true geometry (a sideways translation: horizontal epipolar lines) Eq. 2's D is zero.
  for (size_t i = 0; i < p.current.size(); ++i)
    if (p.on_patch[i]) {
      EXPECT_NEAR(p.current[i].pt.y, p.previous[p.matches[i].trainIdx].pt.y, 1e-3);
    }
}

TEST(DepthMotion, MotionTowardsTheCameraIsSeenInTheDepth) {
  const PinholeCamera cam;
  // The patch comes 6 cm closer at the image centre: under 2 px of image motion, 6 cm of depth.
  const Planted p = Plant(cam, 0.05, {0, 0, -0.06});
  const FilterReport r = Filter(p, Variant::kDoePlus, cam, false);
  const auto [patch, wall] = Removed(p, r);
  EXPECT_EQ(patch, 25);
  EXPECT_EQ(wall, 0);
  // Near the centre the image motion stays under the reprojection threshold: the depth decides.
  int central = 0;
  for (size_t i = 0; i < p.current.size(); ++i) {
    if (!p.on_patch[i] || std::hypot(p.current[i].pt.x - p.patch_box.x - p.patch_box.width / 2,
                                     p.current[i].pt.y - p.patch_box.y - p.patch_box.height / 2) > 30)
      continue;
    ++central;
    EXPECT_LT(r.keypoints[i].distance, 2.5) << "reprojection alone would keep it";
    EXPECT_EQ(r.keypoints[i].label, Label::kDynamic);
  }
  EXPECT_GE(central, 5);
}

TEST(DepthMotion, StaticWallInsideAMovingPersonsBoxIsKept) {
  const PinholeCamera cam;
  const Planted p = Plant(cam, 0.05, {0.03, 0, 0});
  // A loose box: twice the patch, so it holds wall keypoints behind the body.
  Planted loose = p;
  loose.patch_box = cv::Rect2d(p.patch_box.x - p.patch_box.width / 2, p.patch_box.y - p.patch_box.height / 2,
                               2 * p.patch_box.width, 2 * p.patch_box.height);
  const FilterReport r = Filter(loose, Variant::kDoePlus, cam, true);
  int wall_in_box = 0, wall_kept = 0;
  for (size_t i = 0; i < p.current.size(); ++i) {
    if (p.on_patch[i] || !r.keypoints[i].in_box) continue;
    ++wall_in_box;
    wall_kept += r.keypoints[i].label == Label::kStatic;
  }
  ASSERT_GT(wall_in_box, 10);
  EXPECT_EQ(wall_kept, wall_in_box);
  EXPECT_EQ(Removed(p, r).first, 25);
  // Semantic removal would have thrown the wall in the box away with the body.
  EXPECT_EQ(Removed(p, Filter(loose, Variant::kSemantic, cam, true)).second, wall_in_box);
}

TEST(DepthMotion, NeedsTheCamera) {
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  EXPECT_THROW(DynamicFilter{options}, InputError);
}

TEST(DepthMotion, ReliableDepthRejectsDiscontinuities) {
  cv::Mat1f depth(10, 10, 2.0f);
  depth(cv::Rect(5, 0, 5, 10)).setTo(1.0f);
  EXPECT_FLOAT_EQ(ReliableDepth(depth, {2, 5}), 2.0f);
  EXPECT_FLOAT_EQ(ReliableDepth(depth, {5, 5}), 0.0f);  // on the edge
  depth.setTo(0.0f);
  EXPECT_FLOAT_EQ(ReliableDepth(depth, {2, 5}), 0.0f);  // no measurement
}

}  // namespace
}  // namespace doe::filter
