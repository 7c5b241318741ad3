// doe+ (filter/depth_motion.h) on planted geometry: a textured wall 3 m away seen by a camera that
// moves sideways, and a 0.4 m square patch (a body) 1.5 m away that moves in ways the paper's epipolar
// test cannot see. Each test fails when its mechanism is switched off.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

constexpr double kWall = 3.0, kPatch = 1.5, kHalf = 0.2, kShelf = 1.0;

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

FilterOptions Options(Variant variant, const PinholeCamera& cam) {
  FilterOptions options;
  options.variant = variant;
  options.camera = cam;
  return options;
}

// The filter on planted matches and depth (no image pyramids), with the patch's box if `with_box`.
FilterReport Filter(const Planted& p, const FilterOptions& options, bool with_box) {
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

FilterReport Filter(const Planted& p, Variant variant, const PinholeCamera& cam, bool with_box) {
  return Filter(p, Options(variant, cam), with_box);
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

// Images for the tracking path: a blurred-noise wall 3 m away, the camera moving `camera_x` sideways,
// and a 60 x 60 px hand (its own texture) 1.5 m away at the image centre that moves `hand_x` metres
// sideways on its own. Keypoints on a grid; the wall's are matched, the hand's are not (as ORB often
// fails to match a small, slowly moving, blurred part).
struct Imaged {
  cv::Mat previous_image, current_image;
  Planted planted;
};

cv::Mat Texture(int seed, cv::Size size) {
  cv::Mat noise(size, CV_8U);
  cv::RNG rng(static_cast<uint64>(seed));
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

cv::Mat Shifted(const cv::Mat& image, double dx, int interpolation = cv::INTER_LINEAR) {
  cv::Mat out;
  const cv::Matx23d shift(1, 0, dx, 0, 1, 0);
  cv::warpAffine(image, out, shift, image.size(), interpolation, cv::BORDER_REPLICATE);
  return out;
}

Imaged PlantImages(const PinholeCamera& cam, double camera_x, double hand_x) {
  Imaged im;
  const cv::Size size(cam.width, cam.height);
  const cv::Mat wall = Texture(1, size), hand = Texture(2, size);
  const cv::Rect hand_rect(290, 210, 60, 60);
  cv::Mat hand_mask = cv::Mat::zeros(size, CV_8U);
  hand_mask(hand_rect).setTo(255);
  const double wall_dx = -cam.fx * camera_x / kWall, hand_dx = cam.fx * (hand_x - camera_x) / kPatch;
  im.previous_image = wall.clone();
  hand.copyTo(im.previous_image, hand_mask);
  im.current_image = Shifted(wall, wall_dx);
  const cv::Mat moved_mask = Shifted(hand_mask, hand_dx, cv::INTER_NEAREST);
  Shifted(hand, hand_dx).copyTo(im.current_image, moved_mask);
  Planted& p = im.planted;
  p.previous_depth = cv::Mat1f(size, static_cast<float>(kWall));
  p.previous_depth.setTo(static_cast<float>(kPatch), hand_mask);
  p.current_depth = cv::Mat1f(size, static_cast<float>(kWall));
  p.current_depth.setTo(static_cast<float>(kPatch), moved_mask);
  const cv::Rect2d moved(hand_rect.x + hand_dx, hand_rect.y, hand_rect.width, hand_rect.height);
  p.patch_box = moved;
  for (int y = 40; y < cam.height - 40; y += 20)
    for (int x = 40; x < cam.width - 40; x += 20) {
      const cv::Point2f b(static_cast<float>(x), static_cast<float>(y));
      const cv::Rect2d margin(moved.x - 12, moved.y - 12, moved.width + 24, moved.height + 24);
      if (margin.contains(b) || cv::Rect2d(hand_rect.x - 12, hand_rect.y - 12, 84, 84).contains(b - cv::Point2f(static_cast<float>(wall_dx), 0)))
        continue;  // wall points clear of the hand in both frames
      p.matches.emplace_back(static_cast<int>(p.current.size()), static_cast<int>(p.previous.size()), 0.f);
      p.previous.emplace_back(b - cv::Point2f(static_cast<float>(wall_dx), 0), 31.f);
      p.current.emplace_back(b, 31.f);
      p.on_patch.push_back(false);
    }
  for (double y = moved.y + 10; y <= moved.y + moved.height - 10; y += 10)
    for (double x = moved.x + 10; x <= moved.x + moved.width - 10; x += 10) {
      p.current.emplace_back(cv::Point2f(static_cast<float>(x), static_cast<float>(y)), 31.f);
      p.on_patch.push_back(true);
    }
  return im;
}

FilterReport FilterTracked(const Imaged& im, const PinholeCamera& cam, bool with_images) {
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  options.camera = cam;
  const std::vector<cv::Mat> previous = LkPyramid(im.previous_image), current = LkPyramid(im.current_image);
  FilterInput input;
  input.current = &im.planted.current;
  input.previous = &im.planted.previous;
  input.matches = &im.planted.matches;
  input.current_depth = &im.planted.current_depth;
  input.previous_depth = &im.planted.previous_depth;
  if (with_images) input.current_pyramid = &current, input.previous_pyramid = &previous;
  return DynamicFilter(options).Run(input);
}

TEST(DepthMotion, SlowUnmatchedHandIsTrackedInTheImages) {
  const PinholeCamera cam;
  // The hand moves 6 mm on its own (0.18 m/s at 30 Hz): 2.1 px beyond where the camera's motion puts
  // it, and none of its keypoints has an ORB match.
  const Imaged im = PlantImages(cam, 0.03, 0.006);
  const int hand = PatchCount(im.planted);
  ASSERT_EQ(hand, 25);
  const FilterReport tracked = FilterTracked(im, cam, true);
  const auto [hand_removed, wall_removed] = Removed(im.planted, tracked);
  EXPECT_EQ(hand_removed, hand);
  EXPECT_EQ(wall_removed, 0);
  for (size_t i = 0; i < im.planted.current.size(); ++i)
    if (im.planted.on_patch[i]) {
      EXPECT_NEAR(tracked.keypoints[i].distance, cam.fx * 0.006 / kPatch, 0.3) << "the residual is the hand's own motion";
      EXPECT_EQ(tracked.keypoints[i].reason, Reason::kImageMotion);
    }
  // Without the images the hand's keypoints cannot be tested, and nothing flags them.
  EXPECT_EQ(Removed(im.planted, FilterTracked(im, cam, false)).first, 0);
  // A hand that does not move on its own is kept.
  const Imaged still = PlantImages(cam, 0.03, 0.0);
  EXPECT_EQ(Removed(still.planted, FilterTracked(still, cam, true)).first, 0);
}

// A mover that is most of the view: `movers` keypoints on a panel 1.5 m away (|x| < mover_half_x,
// |y| < 0.4 m) that comes 10 cm closer while the camera moves 5 cm sideways, and `walls` keypoints on
// the wall 3 m away beside it (wall_x_min <= |x| < wall_x_max, alternately left and right, |y| <
// wall_half_y), drawn from cv::RNG(seed). Depths from the geometry: each keypoint's own depth at its
// pixel in both frames. (Sideways motion of a fronto-parallel mover would not do: two frames cannot
// tell it from a rotation of the camera.)
Planted PlantApproachingMajority(const PinholeCamera& cam, int movers, double mover_half_x, int walls, double wall_x_min,
                                 double wall_x_max, double wall_half_y, uint64_t seed) {
  Planted p;
  p.previous_depth = cv::Mat1f(cam.height, cam.width, static_cast<float>(kWall));
  p.current_depth = p.previous_depth.clone();
  auto project = [&](const cv::Vec3d& x) {
    return cv::Point2f(static_cast<float>(cam.fx * x[0] / x[2] + cam.cx), static_cast<float>(cam.fy * x[1] / x[2] + cam.cy));
  };
  const cv::Vec3d camera(-0.05, 0, 0), mover(0, 0, -0.10);
  auto add = [&](const cv::Vec3d& x, const cv::Vec3d& motion, bool on_mover) {
    p.matches.emplace_back(static_cast<int>(p.current.size()), static_cast<int>(p.previous.size()), 0.f);
    p.previous.emplace_back(project(x), 31.f);
    p.current.emplace_back(project(x + motion + camera), 31.f);
    p.on_patch.push_back(on_mover);
  };
  cv::RNG rng(seed);
  for (int n = 0; n < movers; ++n) add({rng.uniform(-mover_half_x, mover_half_x), rng.uniform(-0.4, 0.4), kPatch}, mover, true);
  for (int n = 0; n < walls; ++n)
    add({rng.uniform(wall_x_min, wall_x_max) * (n % 2 ? 1 : -1), rng.uniform(-wall_half_y, wall_half_y), kWall}, {0, 0, 0}, false);
  for (size_t i = 0; i < p.current.size(); ++i) {
    const cv::Point prev(cvRound(p.previous[i].pt.x), cvRound(p.previous[i].pt.y)), cur(cvRound(p.current[i].pt.x), cvRound(p.current[i].pt.y));
    cv::rectangle(p.previous_depth, cv::Rect(prev - cv::Point(1, 1), cv::Size(3, 3)),
                  cv::Scalar(p.on_patch[i] ? kPatch : kWall), cv::FILLED);
    cv::rectangle(p.current_depth, cv::Rect(cur - cv::Point(1, 1), cv::Size(3, 3)),
                  cv::Scalar(p.on_patch[i] ? kPatch - 0.10 : kWall), cv::FILLED);
  }
  return p;
}

TEST(DepthMotion, PreviousLabelsKeepThePoseOnTheBackgroundWhenAMoverIsTheMajority) {
  const PinholeCamera cam;
  // A large mover (a panel 1.5 m away covering most of the view, 200 keypoints) comes 10 cm closer
  // while the camera moves 5 cm sideways; only 80 keypoints lie on the wall beside it. No detector box.
  const Planted p = PlantApproachingMajority(cam, 200, 0.5, 80, 1.4, 1.9, 1.2, 7);
  std::vector<Label> previous_labels;
  for (bool on_mover : p.on_patch) previous_labels.push_back(on_mover ? Label::kDynamic : Label::kStatic);
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  options.camera = cam;
  FilterInput input;
  input.current = &p.current;
  input.previous = &p.previous;
  input.matches = &p.matches;
  input.current_depth = &p.current_depth;
  input.previous_depth = &p.previous_depth;
  const auto [mover_without, wall_without] = Removed(p, DynamicFilter(options).Run(input));
  EXPECT_LE(mover_without, 5) << "without the history the pose follows the majority, the mover";
  EXPECT_GE(wall_without, 40) << "... and flags much of the wall";
  input.previous_labels = &previous_labels;
  const auto [mover_with, wall_with] = Removed(p, DynamicFilter(options).Run(input));
  EXPECT_EQ(mover_with, 200);
  EXPECT_EQ(wall_with, 0);
}

// Two textured planes rendered by ray casting: the wall z = kWall and a panel (its own texture,
// `panel_half` metres half-wide and half-high, centred on the optical axis at z = kPatch before it
// moves by `panel_offset`), seen by a camera at `camera` without rotation. 200 texture pixels per metre.
struct PlaneScene {
  cv::Mat wall = Texture(3, cv::Size(1600, 1200)), panel = Texture(4, cv::Size(1600, 1200));
  cv::Vec2d panel_half;
  // Optionally a static shelf: the plane z = kShelf for world x < shelf_edge (in front of the wall,
  // beside the panel in the image; textured like the wall). A background at two depths.
  double shelf_edge = -1e9;
  void Render(const PinholeCamera& cam, const cv::Vec3d& camera, const cv::Vec3d& panel_offset, cv::Mat* image, cv::Mat1f* depth,
              cv::Mat1b* on_panel) const {
    cv::Mat1f wall_x(cam.height, cam.width), wall_y(cam.height, cam.width), panel_x(cam.height, cam.width), panel_y(cam.height, cam.width);
    *depth = cv::Mat1f(cam.height, cam.width);
    *on_panel = cv::Mat1b(cam.height, cam.width);
    const double panel_z = kPatch + panel_offset[2] - camera[2];
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const double rx = (u - cam.cx) / cam.fx, ry = (v - cam.cy) / cam.fy;
        const double px = camera[0] + rx * panel_z - panel_offset[0], py = camera[1] + ry * panel_z - panel_offset[1];
        const double wz = kWall - camera[2];
        const bool hit = std::abs(px) <= panel_half[0] && std::abs(py) <= panel_half[1];
        wall_x(v, u) = static_cast<float>((camera[0] + rx * wz) * 200 + wall.cols / 2);
        wall_y(v, u) = static_cast<float>((camera[1] + ry * wz) * 200 + wall.rows / 2);
        panel_x(v, u) = static_cast<float>(px * 200 + panel.cols / 2);
        panel_y(v, u) = static_cast<float>(py * 200 + panel.rows / 2);
        const double sz = kShelf - camera[2], sx = camera[0] + rx * sz;
        const bool shelf = !hit && sx < shelf_edge;
        if (shelf) {
          wall_x(v, u) = static_cast<float>(sx * 200 + wall.cols / 4);
          wall_y(v, u) = static_cast<float>((camera[1] + ry * sz) * 200 + wall.rows / 4);
        }
        (*depth)(v, u) = static_cast<float>(hit ? panel_z : shelf ? sz : wz);
        (*on_panel)(v, u) = hit ? 255 : 0;
      }
    cv::Mat from_wall, from_panel;
    cv::remap(wall, from_wall, wall_x, wall_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::remap(panel, from_panel, panel_x, panel_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    *image = from_wall;
    from_panel.copyTo(*image, *on_panel);
  }
};

// A mover that is most of the view, while the previous frame's labels still call it static (it has
// just started) - the history alone cannot keep the pose on the background; the previous frame's
// motion can. The camera moves 1 cm per frame sideways, at constant velocity; the panel comes 3 cm
// closer (0.9 m/s).
struct PriorCase {
  Planted planted;
  cv::Mat previous_image, current_image;
  std::vector<Label> previous_labels;
  cv::Matx44d camera_motion = cv::Matx44d::eye();  // current_from_previous
};

PriorCase PlantPrior(const PinholeCamera& cam, const cv::Vec2d& panel_half) {
  PriorCase c;
  PlaneScene scene;
  scene.panel_half = panel_half;
  const cv::Vec3d camera0(0, 0, 0), camera1(0.01, 0, 0), panel0(0, 0, 0), panel1(0, 0, -0.03);
  cv::Mat1b on0, on1;
  Planted& p = c.planted;
  scene.Render(cam, camera0, panel0, &c.previous_image, &p.previous_depth, &on0);
  scene.Render(cam, camera1, panel1, &c.current_image, &p.current_depth, &on1);
  c.camera_motion(0, 3) = camera0[0] - camera1[0];
  for (int y = 30; y < cam.height - 30; y += 16)
    for (int x = 30; x < cam.width - 30; x += 16) {
      const cv::Point2f a(static_cast<float>(x), static_cast<float>(y));
      const bool panel = on0(y, x) != 0;
      const double z = p.previous_depth(y, x);
      const cv::Vec3d world(camera0[0] + (x - cam.cx) / cam.fx * z, camera0[1] + (y - cam.cy) / cam.fy * z, z + camera0[2]);
      const cv::Vec3d moved = world + (panel ? panel1 - panel0 : cv::Vec3d(0, 0, 0)) - camera1;
      const cv::Point2f b(static_cast<float>(cam.fx * moved[0] / moved[2] + cam.cx), static_cast<float>(cam.fy * moved[1] / moved[2] + cam.cy));
      if (b.x < 30 || b.y < 30 || b.x >= cam.width - 30 || b.y >= cam.height - 30) continue;
      // Clear of the panel's edge in both frames (a keypoint there sees both planes).
      const cv::Rect around_a(x - 6, y - 6, 13, 13), around_b(cvRound(b.x) - 6, cvRound(b.y) - 6, 13, 13);
      const double share_a = cv::mean(on0(around_a))[0] / 255, share_b = cv::mean(on1(around_b))[0] / 255;
      if ((share_a > 0 && share_a < 1) || (share_b > 0 && share_b < 1) || (share_b == 1) != panel) continue;
      p.matches.emplace_back(static_cast<int>(p.current.size()), static_cast<int>(p.previous.size()), 0.f);
      p.previous.emplace_back(a, 31.f);
      p.current.emplace_back(b, 31.f);
      p.on_patch.push_back(panel);
      c.previous_labels.push_back(Label::kStatic);
    }
  return c;
}

FilterReport FilterPrior(const PriorCase& c, const PinholeCamera& cam, bool with_prior, bool with_matches = true) {
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  options.camera = cam;
  options.plus_prior = with_prior;
  const std::vector<cv::Mat> previous = LkPyramid(c.previous_image), current = LkPyramid(c.current_image);
  FilterInput input;
  input.current = &c.planted.current;
  input.previous = &c.planted.previous;
  const std::vector<cv::DMatch> none;
  input.matches = with_matches ? &c.planted.matches : &none;
  input.current_depth = &c.planted.current_depth;
  input.previous_depth = &c.planted.previous_depth;
  input.current_pyramid = &current;
  input.previous_pyramid = &previous;
  input.previous_labels = &c.previous_labels;
  input.previous_motion = &c.camera_motion;
  return DynamicFilter(options).Run(input);
}

TEST(DepthMotion, PreviousMotionKeepsThePoseOnTheBackgroundWhenAMoverTakesTheFit) {
  const PinholeCamera cam;
  // The panel covers about two thirds of the view: 1.5 m x 1.1 m at 1.5 m.
  const PriorCase c = PlantPrior(cam, {0.75, 0.55});
  const int panel = PatchCount(c.planted), wall = static_cast<int>(c.planted.current.size()) - panel;
  ASSERT_GT(panel, 3 * wall / 2) << "the mover is the majority";
  ASSERT_GE(wall, 60);
  const auto [panel_without, wall_without] = Removed(c.planted, FilterPrior(c, cam, false));
  EXPECT_LE(panel_without, panel / 10) << "without the prior the fit follows the majority, the mover";
  EXPECT_GE(wall_without, wall / 2) << "... and flags the wall";
  const FilterReport with = FilterPrior(c, cam, true);
  const auto [panel_with, wall_with] = Removed(c.planted, with);
  EXPECT_EQ(panel_with, panel);
  EXPECT_EQ(wall_with, 0);
  EXPECT_EQ(with.coasting, 0) << "the background is seen: the prior is refined on it";
  EXPECT_NEAR(with.motion(0, 3), c.camera_motion(0, 3), 1e-3);
  EXPECT_NEAR(with.motion(2, 3), 0.0, 1e-3);
}

TEST(DepthMotion, PreviousMotionStandsInWhileAMoverFillsTheView) {
  const PinholeCamera cam;
  // The panel covers the whole view: no background to fit the pose on.
  const PriorCase c = PlantPrior(cam, {2.0, 2.0});
  ASSERT_EQ(PatchCount(c.planted), static_cast<int>(c.planted.current.size()));
  ASSERT_GE(PatchCount(c.planted), 300);
  EXPECT_EQ(Removed(c.planted, FilterPrior(c, cam, false)).first, 0) << "without the prior the mover is the camera";
  const FilterReport with = FilterPrior(c, cam, true);
  EXPECT_EQ(Removed(c.planted, with).first, PatchCount(c.planted));
  EXPECT_EQ(with.coasting, 1);
  EXPECT_NEAR(with.motion(0, 3), c.camera_motion(0, 3), 1e-9) << "the previous motion itself";
  // Without any match no pose is fitted at all: the prior stands in, and the tracks (all on the
  // mover) do not carry it off to the mover's motion.
  const FilterReport unmatched = FilterPrior(c, cam, true, false);
  EXPECT_EQ(Removed(c.planted, unmatched).first, PatchCount(c.planted));
  EXPECT_EQ(unmatched.coasting, 1);
  EXPECT_NEAR(unmatched.motion(2, 3), 0.0, 1e-9);
  EXPECT_FALSE(FilterPrior(c, cam, false, false).has_geometry) << "without the prior there is no pose";
}

// The pose (RANSAC on P3P, seeded): with 45 % of the wall's matches gross outliers and the patch
// moving, the fit is the camera's motion, its inliers are exactly the clean matches, everything else
// is removed, and a second run gives the same pose bit for bit.
TEST(DepthMotion, ThePoseIsFittedOnTheMatchesThatAgree) {
  const PinholeCamera cam;
  Planted p = Plant(cam, 0.03, {0.1, 0, 0});
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> offset(8.f, 40.f);
  std::vector<bool> outlier(p.current.size(), false);
  int clean = 0;
  for (size_t i = 0; i < p.current.size(); ++i) {
    if (p.on_patch[i]) continue;
    if (i % 20 < 9) {
      cv::Point2f& pt = p.current[i].pt;  // towards the centre: stays in the image
      pt.x += (pt.x > cam.cx ? -1.f : 1.f) * offset(rng);
      pt.y += (pt.y > cam.cy ? -1.f : 1.f) * offset(rng);
      outlier[i] = true;
    } else {
      ++clean;
    }
  }
  ASSERT_GE(clean, 200);
  ASSERT_GE(static_cast<int>(std::count(outlier.begin(), outlier.end(), true)), 150);
  FilterOptions options = Options(Variant::kDoePlus, cam);
  options.plus_vote = false;  // the test alone: neighbours of random outliers would vote
  const FilterReport r = Filter(p, options, false);
  ASSERT_TRUE(r.has_geometry);
  // The pose is fitted on an even subsample of at most 200 matches: its clean share are the inliers.
  const size_t stride = (p.current.size() + 199) / 200;
  int clean_sampled = 0;
  for (size_t i = 0; i < p.current.size(); i += stride) clean_sampled += !p.on_patch[i] && !outlier[i];
  EXPECT_EQ(r.inliers, clean_sampled);
  EXPECT_NEAR(r.motion(0, 3), -0.03, 1e-6);  // current_from_previous: the wall shifts by -0.03 m
  EXPECT_NEAR(r.motion(1, 3), 0.0, 1e-6);
  EXPECT_NEAR(r.motion(2, 3), 0.0, 1e-6);
  EXPECT_NEAR(r.motion(0, 0) + r.motion(1, 1) + r.motion(2, 2), 3.0, 1e-9);
  for (size_t i = 0; i < p.current.size(); ++i)
    EXPECT_EQ(r.keypoints[i].label, p.on_patch[i] || outlier[i] ? Label::kDynamic : Label::kStatic) << "keypoint " << i;
  const FilterReport again = Filter(p, options, false);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_EQ(again.motion(a, b), r.motion(a, b));
}

// A still camera looking at a PlaneScene whose panel slides sideways, frame after frame through one
// DepthMotionHistory: keypoints on fixed wall points and a 5 x 5 grid on the panel (the last 25), each
// matched to the same keypoint of the previous frame.
class SlidingPanel {
 public:
  SlidingPanel(const PlaneScene& scene, const PinholeCamera& cam, const std::vector<cv::Point2f>& wall_points,
               const FilterOptions& options)
      : scene_(scene), cam_(cam), wall_points_(wall_points), filter_(options), history_(options) {}
  // The next frame, with the panel dx_px pixels (at its depth) right of where it started and dz_m
  // metres nearer; its grid keypoints follow it (they spread as it comes closer).
  const FilterReport& Next(double dx_px, const std::vector<Detection>* detections = nullptr, double dz_m = 0) {
    cv::Mat image;
    cv::Mat1f depth;
    cv::Mat1b on_panel;
    scene_.Render(cam_, {0, 0, 0}, {dx_px * kPatch / cam_.fx, 0, -dz_m}, &image, &depth, &on_panel);
    std::vector<cv::KeyPoint> current;
    for (const cv::Point2f& p : wall_points_) current.emplace_back(p, 31.f);
    const double spread = kPatch / (kPatch - dz_m);
    for (int y = -50; y <= 50; y += 25)
      for (int x = -50; x <= 50; x += 25)
        current.emplace_back(cv::Point2f(static_cast<float>(cam_.cx + (x + dx_px) * spread), static_cast<float>(cam_.cy + y * spread)),
                             31.f);
    const bool first = previous_.empty();
    std::vector<cv::DMatch> matches;
    if (!first)
      for (size_t i = 0; i < current.size(); ++i)
        if (match_panel_ || !OnPanel(i)) matches.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.f);
    FilterInput input;
    input.current = &current;
    input.previous = first ? nullptr : &previous_;
    input.matches = &matches;
    input.detections = detections;
    history_.Prepare(image, depth, !first, input);
    report_ = filter_.Run(input);
    history_.Keep(report_);
    previous_ = std::move(current);
    return report_;
  }
  bool OnPanel(size_t i) const { return i >= wall_points_.size(); }
  // Without matches for the panel's keypoints (ORB found no match: no chain to sum residuals along).
  void UnmatchPanel() { match_panel_ = false; }

 private:
  bool match_panel_ = true;
  const PlaneScene& scene_;
  const PinholeCamera& cam_;
  std::vector<cv::Point2f> wall_points_;
  DynamicFilter filter_;
  DepthMotionHistory history_;
  std::vector<cv::KeyPoint> previous_;
  FilterReport report_;
};

// A mover outside any box that is too slow for one frame's test: a panel 1.5 m away moving sideways by
// 1.1 px per frame (3 mm, 0.09 m/s) in front of the wall and a shelf 1 m away (two depths: against one
// fronto-parallel plane - or two close ones - a sideways translation with a matching turn explains the
// panel's motion, and the pose refined on the tracks takes it),
// still camera, eight frames with the history carried by DepthMotionHistory. Each frame's residual stays below track_px (1.6 px); summed along the
// matches it passes drift_px by the fourth frame, and from then on the panel is removed (reason
// drift) while the wall is kept. Without the drift the panel is never removed.
TEST(DepthMotion, SlowMoverOutsideTheBoxesIsCaughtByItsDrift) {
  const PinholeCamera cam;
  PlaneScene scene;
  scene.panel_half = {0.2, 0.2};
  scene.shelf_edge = -0.3;  // the shelf: the left quarter of the view, 1 m away
  const double shelf_u = cam.cx - 0.3 * cam.fx / kShelf;  // the shelf's edge in the image
  // Keypoints: a background grid clear of the panel and the shelf's edge, and a grid on the panel.
  std::vector<cv::Point2f> wall_points;
  for (int y = 40; y < cam.height - 40; y += 20)
    for (int x = 40; x < cam.width - 40; x += 20)
      if ((std::abs(x - cam.cx) > 0.2 * cam.fx / kPatch + 30 || std::abs(y - cam.cy) > 0.2 * cam.fy / kPatch + 30) &&
          std::abs(x - shelf_u) > 12)
        wall_points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  auto run = [&](bool drift, std::vector<std::pair<int, int>>* removed, std::vector<int>* drifted) {
    FilterOptions options;
    options.variant = Variant::kDoePlus;
    options.camera = cam;
    options.plus_drift = drift;
    SlidingPanel frames(scene, cam, wall_points, options);
    for (int k = 0; k < 8; ++k) {
      const FilterReport& report = frames.Next(1.1 * k);
      int panel = 0, wall = 0, by_drift = 0;
      for (size_t i = 0; i < report.keypoints.size(); ++i) {
        if (report.keypoints[i].label == Label::kDynamic) (frames.OnPanel(i) ? panel : wall) += 1;
        by_drift += report.keypoints[i].reason == Reason::kDrift;
      }
      removed->emplace_back(panel, wall);
      drifted->push_back(by_drift);
    }
  };
  std::vector<std::pair<int, int>> with, without;
  std::vector<int> drifted, drifted_without;
  run(true, &with, &drifted);
  run(false, &without, &drifted_without);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(without[static_cast<size_t>(k)].first, 0) << "frame " << k << ": one frame's residual is below track_px";
    EXPECT_EQ(without[static_cast<size_t>(k)].second, 0) << "frame " << k;
    EXPECT_EQ(with[static_cast<size_t>(k)].second, 0) << "frame " << k << ": the wall does not drift";
    EXPECT_EQ(drifted_without[static_cast<size_t>(k)], 0);
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(with[static_cast<size_t>(k)].first, 0) << "frame " << k << ": not yet";
  for (int k = 4; k < 8; ++k) {
    EXPECT_EQ(with[static_cast<size_t>(k)].first, 25) << "frame " << k << ": the whole panel";
    EXPECT_EQ(drifted[static_cast<size_t>(k)], 25) << "frame " << k;
  }
}

// A person who stops: a panel 1.5 m away in a detector box moves sideways by 4 px per frame for three
// frames, then stands, swaying by 0.3 px from frame to frame (a standing person breathes and shifts
// their weight: below track_px, and the drift does not look inside boxes). Still camera, a wall and a
// shelf behind. With the persistence the box keeps the depth layer of its last moving evidence: the
// panel stays removed (reason persistent) while the wall inside the box is kept, also after a frame in
// which the detector missed the box. Without it, the standing panel is kept from the fourth frame on.
// The box is the panel and 40 px around it, so the panel is more than half of the box's keypoints
// (persist_share): a body that moved as a whole. In a box 60 px wider on each side the wall is the
// majority - a moving hand in a box of a sitting person - and the box remembers nothing.
TEST(DepthMotion, PersonWhoStopsStaysRemovedWhileTheBoxIsSeen) {
  const PinholeCamera cam;
  PlaneScene scene;
  scene.panel_half = {0.2, 0.2};
  scene.shelf_edge = -0.3;
  const double half_px = 0.2 * cam.fx / kPatch;
  auto offset_px = [](int k) { return k <= 3 ? 4.0 * k : 12.0 + (k % 2 ? 0.3 : 0.0); };
  constexpr int kFrames = 12, kMissed = 8;  // the detector misses the box in frame kMissed
  const double shelf_u = cam.cx - 0.3 * cam.fx / kShelf;
  std::vector<cv::Point2f> wall_points;  // clear of the panel's edges wherever it is, and of the shelf's
  for (int y = 40; y < cam.height - 40; y += 20)
    for (int x = 40; x < cam.width - 40; x += 20)
      if ((std::abs(x - cam.cx - 6) > half_px + 36 || std::abs(y - cam.cy) > half_px + 30) && std::abs(x - shelf_u) > 12)
        wall_points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  struct Frame {
    int panel = 0, wall = 0, wall_in_box = 0, persistent = 0;
  };
  auto run = [&](bool persistence, double margin) {
    FilterOptions options;
    options.variant = Variant::kDoePlus;
    options.camera = cam;
    options.plus_persistence = persistence;
    SlidingPanel sliding(scene, cam, wall_points, options);
    std::vector<Frame> frames;
    for (int k = 0; k < kFrames; ++k) {
      const double dx = offset_px(k);
      const cv::Rect2d box(cam.cx + dx - half_px - margin, cam.cy - half_px - margin, 2 * (half_px + margin),
                           2 * (half_px + margin));
      const std::vector<Detection> boxes = {{"person", box, 0.9, -1}};
      const FilterReport& report = sliding.Next(dx, k == kMissed ? nullptr : &boxes);
      Frame f;
      for (size_t i = 0; i < report.keypoints.size(); ++i) {
        const bool removed = report.keypoints[i].label == Label::kDynamic;
        if (sliding.OnPanel(i)) f.panel += removed;
        else f.wall += removed, f.wall_in_box += report.keypoints[i].in_box;
        f.persistent += report.keypoints[i].reason == Reason::kPersistent;
      }
      frames.push_back(f);
    }
    return frames;
  };
  const std::vector<Frame> with = run(true, 40), without = run(false, 40), wide = run(true, 60);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(with[static_cast<size_t>(k)].panel, 25) << "frame " << k << ": moving";
    EXPECT_EQ(without[static_cast<size_t>(k)].panel, 25) << "frame " << k << ": moving";
  }
  for (int k = 0; k < kFrames; ++k) {
    const Frame& w = with[static_cast<size_t>(k)];
    EXPECT_EQ(w.wall, 0) << "frame " << k << ": the wall is kept, inside the box as well";
    EXPECT_EQ(without[static_cast<size_t>(k)].wall, 0) << "frame " << k;
    EXPECT_EQ(without[static_cast<size_t>(k)].persistent, 0) << "frame " << k;
    if (k == kMissed) {
      EXPECT_EQ(w.wall_in_box, 0) << "no box in this frame";
      EXPECT_EQ(w.persistent, 0) << "frame " << k << ": no box, nothing to persist";
    } else {
      EXPECT_GE(w.wall_in_box, 10) << "frame " << k << ": the box holds wall keypoints too";
    }
    EXPECT_EQ(wide[static_cast<size_t>(k)].wall, 0) << "frame " << k;
    EXPECT_EQ(wide[static_cast<size_t>(k)].persistent, 0) << "frame " << k << ": the panel was a minority of the wide box";
    if (k < 4) continue;
    EXPECT_EQ(without[static_cast<size_t>(k)].panel, 0) << "frame " << k << ": standing, each frame's test finds it still";
    EXPECT_EQ(wide[static_cast<size_t>(k)].panel, 0) << "frame " << k;
    if (k == kMissed) continue;
    EXPECT_EQ(w.panel, 25) << "frame " << k << ": the box remembers its moving layer";
    EXPECT_EQ(w.persistent, 25) << "frame " << k;
  }
}

// The slow approach of the next two tests: a panel 1.5 m away inside its box (the box grows with it)
// comes 1.3 cm closer per frame (0.39 m/s) in front of the wall and a shelf 1 m away, still camera;
// keypoints on wall points clear of the panel's edges at any of its distances and of the shelf's,
// and the panel's 5 x 5 grid, matched to the previous frame's unless `panel_matched` is false. Per
// frame: the panel's and the wall's keypoints removed, the wall's inside the box, and the keypoints
// whose reason is `counted`.
struct ApproachFrame {
  int panel = 0, wall = 0, wall_in_box = 0, counted = 0;
};
std::vector<ApproachFrame> SlowApproach(const PinholeCamera& cam, const FilterOptions& options, bool panel_matched, int frames,
                                        Reason counted) {
  PlaneScene scene;
  scene.panel_half = {0.2, 0.2};
  scene.shelf_edge = -0.3;
  const double half_px = 0.2 * cam.fx / kPatch, step_m = 0.013;
  const double shelf_u = cam.cx - 0.3 * cam.fx / kShelf;
  std::vector<cv::Point2f> wall_points;
  for (int y = 40; y < cam.height - 40; y += 20)
    for (int x = 40; x < cam.width - 40; x += 20)
      if ((std::abs(x - cam.cx) > half_px + 30 || std::abs(y - cam.cy) > half_px + 30) && std::abs(x - shelf_u) > 12)
        wall_points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  SlidingPanel panel(scene, cam, wall_points, options);
  if (!panel_matched) panel.UnmatchPanel();
  std::vector<ApproachFrame> result;
  for (int k = 0; k < frames; ++k) {
    const double dz = step_m * k, h = half_px * kPatch / (kPatch - dz) + 40;
    const std::vector<Detection> boxes = {{"person", cv::Rect2d(cam.cx - h, cam.cy - h, 2 * h, 2 * h), 0.9, -1}};
    const FilterReport& report = panel.Next(0, &boxes, dz);
    ApproachFrame f;
    for (size_t i = 0; i < report.keypoints.size(); ++i) {
      const bool removed = report.keypoints[i].label == Label::kDynamic;
      if (panel.OnPanel(i)) f.panel += removed;
      else f.wall += removed, f.wall_in_box += report.keypoints[i].in_box;
      f.counted += report.keypoints[i].reason == counted;
    }
    result.push_back(f);
  }
  return result;
}

// A person far off walking at the camera inside their box, too slowly for one frame's test (the
// slow approach above, eight frames). Each frame's depth residual (1.3 cm) is below the depth
// tolerance (1.65 cm at 1.48 m) and the panel's looming moves its keypoints by less than 0.5 px;
// summed along the matches the depth residuals pass depth_drift times the tolerance in the second
// frame, and from the third on the panel is removed (reason depth_drift) while the wall, inside the
// box as well, is kept. Without the depth drift the panel is never removed.
TEST(DepthMotion, SlowApproachInsideABoxIsCaughtByItsDepthDrift) {
  const PinholeCamera cam;
  auto run = [&](bool depth_drift) {
    FilterOptions options = Options(Variant::kDoePlus, cam);
    options.plus_depth_drift = depth_drift;
    options.plus_baseline = false;  // it would catch the panel from frame 5 on (the next test)
    return SlowApproach(cam, options, true, 8, Reason::kDepthDrift);
  };
  const std::vector<ApproachFrame> with = run(true), without = run(false);
  // Frame 0 has no previous frame: nothing is tested, and the box's near layer is removed as untested.
  for (int k = 1; k < 8; ++k) {
    const ApproachFrame &w = with[static_cast<size_t>(k)], &wo = without[static_cast<size_t>(k)];
    EXPECT_EQ(wo.panel, 0) << "frame " << k << ": one frame's depth residual is below the tolerance";
    EXPECT_EQ(wo.wall, 0) << "frame " << k;
    EXPECT_EQ(wo.counted, 0) << "frame " << k;
    EXPECT_EQ(w.wall, 0) << "frame " << k << ": the wall does not drift";
    EXPECT_GE(w.wall_in_box, 10) << "frame " << k << ": the box holds wall keypoints too";
    if (k < 2) {
      EXPECT_EQ(w.panel, 0) << "frame " << k << ": not yet";
    } else {
      EXPECT_EQ(w.panel, 25) << "frame " << k << ": the whole panel";
      EXPECT_EQ(w.counted, 25) << "frame " << k;
    }
  }
}

// The same slow approach (13 mm per frame, under the depth tolerance of 16.8 mm at 1.5 m), but the
// panel's keypoints are never matched by ORB: the depth drift has no chain to sum along, so only the
// long baseline sees them. From frame baseline_frames (5) on, the panel's depth 5 frames back is
// 65 mm farther than its static hypothesis there: all 25 keypoints are removed (reason
// long_baseline), the wall inside and outside the box is kept. Without the long baseline the panel is
// kept in every frame.
TEST(DepthMotion, SlowUnmatchedApproachIsCaughtByTheLongBaseline) {
  const PinholeCamera cam;
  constexpr int kFrames = 10;
  auto run = [&](bool baseline) {
    FilterOptions options = Options(Variant::kDoePlus, cam);
    options.plus_baseline = baseline;
    return SlowApproach(cam, options, false, kFrames, Reason::kLongBaseline);
  };
  const std::vector<ApproachFrame> with = run(true), without = run(false);
  const int k_baseline = FilterOptions{}.baseline_frames;
  ASSERT_EQ(k_baseline, 5);
  // Frame 0 has no previous frame: nothing is tested, and the box's near layer is removed as untested.
  for (int k = 1; k < kFrames; ++k) {
    const ApproachFrame &w = with[static_cast<size_t>(k)], &wo = without[static_cast<size_t>(k)];
    EXPECT_EQ(wo.panel, 0) << "frame " << k << ": one frame's depth residual is below the tolerance";
    EXPECT_EQ(wo.wall, 0) << "frame " << k;
    EXPECT_EQ(wo.counted, 0) << "frame " << k;
    EXPECT_EQ(w.wall, 0) << "frame " << k << ": the wall has not moved in 5 frames either";
    EXPECT_GE(w.wall_in_box, 10) << "frame " << k << ": the box holds wall keypoints too";
    if (k < k_baseline) {
      EXPECT_EQ(w.panel, 0) << "frame " << k << ": no frame 5 back yet";
    } else {
      EXPECT_EQ(w.panel, 25) << "frame " << k << ": the whole panel";
      EXPECT_EQ(w.counted, 25) << "frame " << k;
    }
  }
}

// A person who sat still gets up: their keypoints were static a frame ago, so the fit on what was
// static holds them - and they are the majority (220 keypoints on a panel 1.5 m away that comes 10 cm
// closer, against 120 on the wall 3 m away beside it; the camera moves 5 cm sideways). With the
// person's box, the fit leaves out the box's near layer (120 static matches outside the boxes, at
// least fit_outside_min): the pose is the camera's, the person is removed and the wall kept. Without
// it the pose follows the person, who is kept, and much of the wall is removed.
TEST(DepthMotion, APersonWhoGetsUpDoesNotTakeTheFitWithThem) {
  const PinholeCamera cam;
  const Planted p = PlantApproachingMajority(cam, 220, 0.35, 120, 1.0, 1.4, 1.0, 11);
  const std::vector<Label> previous_labels(p.current.size(), Label::kStatic);  // the person sat still
  // The person's box: their keypoints' extent in the current frame, and 10 px around it.
  cv::Rect2d box;
  for (size_t i = 0; i < p.current.size(); ++i)
    if (p.on_patch[i]) box = box.area() > 0 ? box | cv::Rect2d(p.current[i].pt, cv::Size2d(1, 1)) : cv::Rect2d(p.current[i].pt, cv::Size2d(1, 1));
  box = cv::Rect2d(box.x - 10, box.y - 10, box.width + 20, box.height + 20);
  const std::vector<Detection> boxes = {{"person", box, 0.9, -1}};
  int wall_in_box = 0;
  for (size_t i = 0; i < p.current.size(); ++i) wall_in_box += !p.on_patch[i] && box.contains(p.current[i].pt);
  ASSERT_EQ(wall_in_box, 0) << "the wall lies beside the box";
  auto run = [&](bool near_layer) {
    FilterOptions options;
    options.variant = Variant::kDoePlus;
    options.camera = cam;
    options.plus_near_layer = near_layer;
    FilterInput input;
    input.current = &p.current;
    input.previous = &p.previous;
    input.matches = &p.matches;
    input.detections = &boxes;
    input.current_depth = &p.current_depth;
    input.previous_depth = &p.previous_depth;
    input.previous_labels = &previous_labels;
    return Removed(p, DynamicFilter(options).Run(input));
  };
  const auto [person_without, wall_without] = run(false);
  EXPECT_LE(person_without, 5) << "without it the pose follows the majority, the person";
  EXPECT_GE(wall_without, 60) << "... and flags much of the wall";
  const auto [person_with, wall_with] = run(true);
  EXPECT_EQ(person_with, 220);
  EXPECT_EQ(wall_with, 0);
}

// A static step in depth: a panel 15 cm in front of the wall (at 2.85 m; the depth tolerance there is
// 3.4 cm, and the step is within what a reliable 3 x 3 depth may hold, 19 cm), seen by a camera that
// moves 1 cm per frame sideways. Keypoints sit on the panel's left and right edges at sub-pixel
// offsets (-1.1 to 1.1 px), beside grids on the wall and on the panel away from the edges; each
// keypoint follows its surface point from frame to frame and is matched to itself. No boxes (inside
// them the median's residual decides, as without the rule). Nothing moves, so nothing may be
// removed; without the rule, a prediction a fraction of a pixel off takes the previous
// depth from the other side of the step, and edge keypoints are flagged by their depth.
TEST(DepthMotion, AStaticDepthStepIsNotMovingByItsDepth) {
  const PinholeCamera cam;
  PlaneScene scene;
  scene.panel_half = {0.3, 0.3};
  const double panel_z = 2.85, step_m = 0.01;
  const int frames = 6;
  const cv::Vec3d panel_offset(0, 0, panel_z - kPatch);
  auto pixel = [&](const cv::Vec3d& x, double camera_x) {
    return cv::Point2f(static_cast<float>(cam.cx + cam.fx * (x[0] - camera_x) / x[2]), static_cast<float>(cam.cy + cam.fy * x[1] / x[2]));
  };
  // Surface points: on the wall where no camera position sees the panel in front of them or its edge
  // within 10 px, and on the panel 6 cm or more inside its edges.
  std::vector<cv::Vec3d> points;
  for (double y = -1.0; y <= 1.0; y += 0.1)
    for (double x = -1.5; x <= 1.5; x += 0.1) {
      bool clear = true;
      for (int k = 0; k < frames; ++k) {
        const double c = step_m * k, xp = c + (x - c) * panel_z / kWall, yp = y * panel_z / kWall;
        const double edge_px = cam.fx * (std::abs(xp) - 0.3) / panel_z;
        clear = clear && !(std::abs(xp) < 0.3 + 10 * panel_z / cam.fx && std::abs(yp) < 0.3 + 10 * panel_z / cam.fy) && std::abs(edge_px) > 10;
      }
      if (clear) points.emplace_back(x, y, kWall);
    }
  for (double y = -0.24; y <= 0.241; y += 0.06)
    for (double x = -0.24; x <= 0.241; x += 0.06) points.emplace_back(x, y, panel_z);
  struct Count {
    int edge = 0, edge_removed = 0, other_removed = 0, by_depth = 0;
  };
  auto run = [&](bool depth_edges) {
    FilterOptions options = Options(Variant::kDoePlus, cam);
    options.plus_depth_edges = depth_edges;
    DynamicFilter filter(options);
    DepthMotionHistory history(options);
    std::vector<cv::KeyPoint> previous;
    Count count;
    for (int k = 0; k < frames; ++k) {
      const double camera_x = step_m * k;
      cv::Mat image;
      cv::Mat1f depth;
      cv::Mat1b on_panel;
      scene.Render(cam, {camera_x, 0, 0}, panel_offset, &image, &depth, &on_panel);
      std::vector<cv::KeyPoint> current;
      for (const cv::Vec3d& x : points) current.emplace_back(pixel(x, camera_x), 31.f);
      const size_t surface = current.size();
      for (double y = -0.2; y <= 0.201; y += 0.02)
        for (double d = -1.1; d <= 1.11; d += 0.2)
          for (double edge : {-0.3, 0.3})
            current.emplace_back(pixel({edge, y, panel_z}, camera_x) + cv::Point2f(static_cast<float>(d), 0), 31.f);
      std::vector<cv::DMatch> matches;
      if (k > 0)
        for (size_t i = 0; i < current.size(); ++i) matches.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.f);
      FilterInput input;
      input.current = &current;
      input.previous = k > 0 ? &previous : nullptr;
      input.matches = &matches;
      history.Prepare(image, depth, k > 0, input);
      const FilterReport report = filter.Run(input);
      history.Keep(report);
      previous = std::move(current);
      if (k == 0) continue;
      for (size_t i = 0; i < report.keypoints.size(); ++i) {
        const bool removed = report.keypoints[i].label == Label::kDynamic;
        count.by_depth += removed && report.keypoints[i].reason == Reason::kDepthMotion;
        if (i >= surface) count.edge += 1, count.edge_removed += removed;
        else count.other_removed += removed;
      }
    }
    return count;
  };
  const Count with = run(true), without = run(false);
  ASSERT_EQ(with.edge, (frames - 1) * 21 * 12 * 2);
  EXPECT_EQ(with.edge_removed, 0);
  EXPECT_EQ(with.other_removed, 0);
  EXPECT_GE(without.edge_removed, 50) << "without the rule, the step's sides are mistaken for motion";
  EXPECT_EQ(without.by_depth, without.edge_removed) << "... by their depth";
  EXPECT_EQ(without.other_removed, 0);
}

TEST(DepthMotion, NeedsTheCamera) {
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  EXPECT_THROW(DynamicFilter{options}, InputError);
}

TEST(DepthMotion, PersistenceDriftAndFitOptionsAreChecked) {
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  options.camera = PinholeCamera();
  EXPECT_NO_THROW(DynamicFilter{options});
  for (auto bad : {+[](FilterOptions& o) { o.persist_frames = -1; }, +[](FilterOptions& o) { o.persist_missed = -1; },
                   +[](FilterOptions& o) { o.persist_iou = 0; }, +[](FilterOptions& o) { o.persist_iou = 1.5; },
                   +[](FilterOptions& o) { o.persist_share = -0.1; }, +[](FilterOptions& o) { o.persist_share = 1.1; },
                   +[](FilterOptions& o) { o.depth_drift = 0; }, +[](FilterOptions& o) { o.depth_drift_now = -0.1; },
                   +[](FilterOptions& o) { o.fit_outside_min = -1; }, +[](FilterOptions& o) { o.baseline_frames = 1; },
                   +[](FilterOptions& o) { o.baseline_frames = 31; }}) {
    FilterOptions o = options;
    bad(o);
    EXPECT_THROW(DynamicFilter{o}, InputError);
  }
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
