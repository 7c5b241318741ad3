// Sensor realism (sim/dataset/sensor.h) against its models: depth noise on fronto-parallel planes at 1, 2
// and 3 m, Kinect v1 quantisation levels, dropouts against incidence, colour noise variance, motion
// blur and rolling shutter against plain renders, lens distortion against OpenCV, seeding, the scene
// file's sensor section and a small dataset written with a profile.
#include "sim/dataset/sensor.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/text.h"
#include "sim/dataset/camera_motion.h"
#include "sim/dataset/render_dataset.h"
#include "sim/render/embree_renderer.h"
#include "sim/scene/scene.h"
#include "tests/sim/test_worlds.h"

namespace doe::sim {
namespace {

using ::testing::HasSubstr;

// Quads tile their texture 4 times along each side, so blur and shifts show.
Surface Quad(const Eigen::Vector3f& origin, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
             std::shared_ptr<const Texture> texture = Texture::Constant({0.5f, 0.5f, 0.5f})) {
  return test_worlds::Quad(origin, a, b, std::move(texture), 4.0f);
}
using test_worlds::Single;

// A textured random pattern (seeded), so blur and shifts show.
std::shared_ptr<const Texture> Pattern() {
  cv::Mat image(64, 64, CV_8UC3);
  cv::RNG rng(12345);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return Texture::FromImage(image);
}

// The plane y = distance facing a camera at the origin looking along +y (world z up).
World PlaneAt(double distance) {
  World world;
  const float d = static_cast<float>(distance);
  world.objects.push_back(Single("plane", 1, {Quad({-50, d, -50}, {100, 0, 0}, {0, 0, 100})}));
  return world;
}

const Pose kLookAlongY = LookAt({0, 0, 0}, {0, 1, 0});

RenderedFrame RenderWith(const World& world, const Pose& pose, bool normals, const PinholeCamera& camera = {}) {
  RenderOptions options;
  options.normals = normals;
  const auto renderer = MakeEmbreeRenderer(world, options);
  RenderedFrame frame;
  renderer->Render(camera, pose, &frame);
  return frame;
}

struct Stats {
  double mean = 0, std = 0;
  int count = 0;
};
Stats StatsOf(const cv::Mat1f& depth) {
  Stats s;
  double sum = 0, sum_sq = 0;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const double z = depth(y, x);
      if (z <= 0) continue;
      sum += z, sum_sq += z * z, ++s.count;
    }
  s.mean = sum / s.count;
  s.std = std::sqrt(std::max(0.0, sum_sq / s.count - s.mean * s.mean));
  return s;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::absdiff(a.reshape(1), b.reshape(1), diff);
  return cv::countNonZero(diff) == 0;
}

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The Kinect v1 model's output distribution at z, analytically: level k = round(35130 / round(100 z)
// + sigma n + 0.5), depth 351.3 / k.
Stats KinectPredicted(double z, double sigma) {
  const double d = kKinectDisparityConstant / std::round(100 * z) + 0.5;
  double mean = 0, mean_sq = 0;
  for (int k = static_cast<int>(d) - 8; k <= static_cast<int>(d) + 8; ++k) {
    const double p = Phi((k + 0.5 - d) / sigma) - Phi((k - 0.5 - d) / sigma);
    const double level = kKinectDisparityConstant / k / 100.0;
    mean += p * level, mean_sq += p * level * level;
  }
  Stats s;
  s.mean = mean;
  s.std = std::sqrt(mean_sq - mean * mean);
  return s;
}

TEST(SensorDepth, KinectV1StdOnPlanesAt1To3MetresMatchesTheModel) {
  SensorDesc desc = SensorProfile("depth_noise", 3);
  const PinholeCamera camera;
  const DepthNoise noise(desc, camera);
  for (const double distance : {1.0, 2.0, 3.0}) {
    const RenderedFrame clean = RenderWith(PlaneAt(distance), kLookAlongY, false);
    cv::Mat1f sensor;
    noise.Apply(0, clean.depth, clean.normal, clean.color, &sensor);
    const Stats measured = StatsOf(sensor), predicted = KinectPredicted(distance, desc.disparity_sigma);
    EXPECT_EQ(measured.count, camera.width * camera.height);
    EXPECT_NEAR(measured.std, predicted.std, 0.1 * predicted.std) << "at " << distance << " m";
    EXPECT_NEAR(measured.mean, predicted.mean, 1e-4) << "at " << distance << " m";
    std::printf("kinect_v1 at %.0f m: std %.5f m measured, %.5f m model\n", distance, measured.std, predicted.std);
  }
}

TEST(SensorDepth, NguyenAxialStdOnPlanesAt1To3MetresMatchesTheModel) {
  const SensorDesc desc = SensorProfile("nguyen", 3);
  SensorDesc depth_only = desc;
  depth_only.dropouts = false;
  const PinholeCamera camera;
  const DepthNoise noise(depth_only, camera);
  for (const double distance : {1.0, 2.0, 3.0}) {
    const RenderedFrame clean = RenderWith(PlaneAt(distance), kLookAlongY, true);
    cv::Mat1f sensor;
    noise.Apply(0, clean.depth, clean.normal, clean.color, &sensor);
    const Stats measured = StatsOf(sensor);
    const double model = NguyenAxialSigma(distance, 0.0);  // below 60 degrees the angle term is off
    EXPECT_NEAR(measured.std, model, 0.1 * model) << "at " << distance << " m";
    EXPECT_NEAR(measured.mean, distance, 3 * model / std::sqrt(measured.count) + 1e-5);
    std::printf("nguyen at %.0f m: std %.5f m measured, %.5f m model\n", distance, measured.std, model);
  }
  // The formula's shape: the angle term only beyond 60 degrees, lateral sigma growing with theta.
  EXPECT_DOUBLE_EQ(NguyenAxialSigma(2.0, 0.5), NguyenAxialSigma(2.0, 0.0));
  EXPECT_GT(NguyenAxialSigma(2.0, 1.3), NguyenAxialSigma(2.0, 1.0));
  EXPECT_DOUBLE_EQ(NguyenLateralSigma(0.0), 0.8);
  EXPECT_GT(NguyenLateralSigma(1.2), NguyenLateralSigma(0.6));
}

// A plane turned 45 degrees about the vertical through (0, 1.55, 0): z-depth from 0.97 m (left) to
// 3.87 m (right).
World SlantedPlane(double angle_deg, double y) {
  const double a = angle_deg * M_PI / 180.0;
  const Eigen::Vector3f along(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0);
  World world;
  world.objects.push_back(
      Single("plane", 1, {Quad(Eigen::Vector3f(0, static_cast<float>(y), -20) - 30 * along, 60 * along, {0, 0, 40})}));
  return world;
}

TEST(SensorDepth, NguyenLateralSpreadAtAStepEdgeMatchesTheModel) {
  // A vertical step (1 m left of column 320, 2 m from it on): a pixel takes the depth of the pixel
  // nearest to its position jittered by N(0, sigma_L^2), so near the edge some pixels show the other
  // side. Their count, summed over each row, against the model's sigma_L(theta) per pixel.
  SensorDesc desc = SensorProfile("nguyen", 2);
  desc.dropouts = false;
  const PinholeCamera camera;
  const DepthNoise noise(desc, camera);
  cv::Mat1f depth(480, 640, 1.0f);
  depth.colRange(320, 640).setTo(2.0f);
  const cv::Mat3f normal(480, 640, cv::Vec3f(0, 0, -1));
  double crossed = 0, expected = 0;
  cv::Mat1f sensor;
  for (uint64_t frame = 0; frame < 10; ++frame) {  // ten frames: about 3000 pixels across
    noise.Apply(frame, depth, normal, cv::Mat(), &sensor);
    for (int y = 0; y < 480; ++y)
      for (int x = 300; x < 340; ++x) {
        const bool left = x < 320;
        const double z = sensor(y, x);
        crossed += left ? z > 1.5 : z < 1.5;
        const Eigen::Vector3d ray = camera.BackProject(Eigen::Vector2d(x, y), 1.0).normalized();
        const double sigma = NguyenLateralSigma(std::acos(ray.z()));
        // Nearest of x + sigma n lies across the edge at 319.5.
        expected += left ? 1.0 - Phi((319.5 - x) / sigma) : Phi((319.5 - x) / sigma);
      }
  }
  EXPECT_NEAR(crossed, expected, 0.1 * expected);
  std::printf("nguyen lateral: %.0f pixels across the edge, model %.0f\n", crossed, expected);
}

TEST(SensorDepth, KinectV1LevelsAreTheDisparityQuantisationSteps) {
  // Without the random parts every output lies on a level 351.3 / k m. Where one disparity level is
  // wider than the formula's 1 cm rounding of z (beyond about 1.9 m) every level appears and adjacent
  // depths differ by z^2 / 351.3 m; nearer, the 1 cm rounding sets the step.
  const RenderedFrame clean = RenderWith(SlantedPlane(45, 1.55), kLookAlongY, false);
  SensorDesc desc = SensorProfile("depth_noise", 5);
  desc.lateral_jitter_px = 0;
  desc.disparity_sigma = 0;
  const DepthNoise noise(desc, PinholeCamera());
  cv::Mat1f sensor;
  noise.Apply(0, clean.depth, clean.normal, clean.color, &sensor);
  std::set<int> levels;
  for (int y = 0; y < sensor.rows; ++y)
    for (int x = 0; x < sensor.cols; ++x) {
      const double z = sensor(y, x);
      if (z <= 0) continue;
      const double k = kKinectDisparityConstant / (100.0 * z);
      ASSERT_NEAR(k, std::round(k), 1e-3) << "depth " << z << " is not a disparity level";
      levels.insert(static_cast<int>(std::lround(k)));
    }
  ASSERT_GT(levels.size(), 100u);
  auto depth_of = [](int k) { return kKinectDisparityConstant / k / 100.0; };
  for (const double z : {2.0, 3.0}) {
    const int k = static_cast<int>(std::lround(kKinectDisparityConstant / (100.0 * z)));
    for (int j = k - 5; j <= k + 5; ++j) EXPECT_TRUE(levels.count(j)) << "level " << j << " missing near " << z << " m";
    const double spacing = depth_of(k) - depth_of(k + 1);
    EXPECT_NEAR(spacing, z * z / (kKinectDisparityConstant / 100.0), 0.01 * spacing) << "at " << z << " m";
  }
  // Near 1 m: steps of about 1 cm (the round(z_cm)), not the 2.8 mm of one disparity level.
  std::vector<double> near;
  for (int k : levels)
    if (depth_of(k) > 1.0 && depth_of(k) < 1.1) near.push_back(depth_of(k));
  std::sort(near.begin(), near.end());
  ASSERT_GT(near.size(), 5u);
  for (size_t i = 1; i < near.size(); ++i) {
    EXPECT_GT(near[i] - near[i - 1], 0.007);
    EXPECT_LT(near[i] - near[i - 1], 0.015);
  }
  // Without noise the quantiser is a step function of z.
  EXPECT_FLOAT_EQ(KinectV1Depth(1.0f, 0.0f), static_cast<float>(kKinectDisparityConstant / 352 / 100));
  EXPECT_FLOAT_EQ(KinectV1Depth(2.0f, 0.0f), static_cast<float>(kKinectDisparityConstant / 176 / 100));
  EXPECT_EQ(KinectV1Depth(0.0f, 0.0f), 0.0f);
}

TEST(SensorDepth, DropoutRateGrowsWithIncidenceAngle) {
  SensorDesc desc = SensorProfile("dropouts", 9);
  desc.dark_threshold = 0;
  desc.edge_jump = 0;
  const PinholeCamera camera;
  const DepthNoise noise(desc, camera);
  std::vector<double> rates;
  for (const double angle_deg : {0.0, 40.0, 65.0, 72.0, 78.0, 86.0}) {
    // The plane through (0, 2, 0) turned about the vertical by `angle_deg`.
    const RenderedFrame clean = RenderWith(SlantedPlane(angle_deg, 2.0), kLookAlongY, true);
    cv::Mat1f sensor;
    noise.Apply(0, clean.depth, clean.normal, clean.color, &sensor);
    // The rate in a 40x40 window at the image centre, where the incidence is the plane's angle.
    const cv::Mat1f centre = sensor(cv::Rect(300, 220, 40, 40));
    rates.push_back(1.0 - cv::countNonZero(centre) / 1600.0);
    // Over the whole image, against the model's own probability per pixel within the working range.
    int seen = 0, dropped = 0;
    double expected = 0;
    for (int y = 0; y < sensor.rows; ++y)
      for (int x = 0; x < sensor.cols; ++x) {
        const float z = clean.depth(y, x);
        if (z < desc.min_range || z > desc.max_range) continue;
        const cv::Vec3f n = clean.normal(y, x);
        const Eigen::Vector3d ray = camera.BackProject(Eigen::Vector2d(x, y), 1.0).normalized();
        const double theta = std::acos(std::min(1.0, std::abs(n[0] * ray.x() + n[1] * ray.y() + n[2] * ray.z())));
        expected += GrazingDropProbability(desc, theta);
        ++seen;
        dropped += sensor(y, x) == 0;
      }
    ASSERT_GT(seen, 10000);
    const double rate = static_cast<double>(dropped) / seen;
    EXPECT_NEAR(rate, expected / seen, 0.01 + 0.05 * expected / seen) << "at " << angle_deg << " deg";
    std::printf("dropouts at %.0f deg: %.3f at the centre (model %.3f), %.3f over the image (model %.3f)\n",
                angle_deg, rates.back(), GrazingDropProbability(desc, angle_deg * M_PI / 180.0), rate,
                expected / seen);
  }
  EXPECT_EQ(rates.front(), 0.0);
  for (size_t i = 1; i < rates.size(); ++i) EXPECT_GE(rates[i], rates[i - 1]);
  EXPECT_GT(rates[3], rates[2]);
  EXPECT_GT(rates.back(), 0.95);
}

TEST(SensorDepth, DropoutsOutsideTheRangeOnDarkSurfacesAndAtDiscontinuities) {
  SensorDesc desc = SensorProfile("dropouts", 1);
  desc.grazing_start_deg = desc.grazing_deg = 90;  // no normals needed
  const DepthNoise noise(desc, PinholeCamera());
  cv::Mat1f depth(480, 640, 2.0f);
  depth.colRange(0, 100).setTo(0.3f);    // too near
  depth.colRange(100, 200).setTo(5.0f);  // too far
  depth.colRange(400, 640).setTo(3.0f);  // a step at x = 400
  cv::Mat color(480, 640, CV_8UC3, cv::Scalar(120, 120, 120));
  color.rowRange(0, 50).setTo(cv::Scalar(2, 2, 2));  // a black surface
  cv::Mat1f sensor;
  noise.Apply(0, depth, cv::Mat3f(), color, &sensor);
  EXPECT_EQ(cv::countNonZero(sensor.colRange(0, 200)), 0);
  EXPECT_EQ(cv::countNonZero(sensor.rowRange(0, 50)), 0);
  // The step 199|200 is to "out of range" only; the 399|400 step of 1 m makes holes on both sides.
  EXPECT_EQ(cv::countNonZero(sensor.rowRange(50, 480).colRange(399, 401)), 0);
  EXPECT_EQ(cv::countNonZero(sensor.rowRange(50, 480).colRange(201, 399)), 430 * 198);
  EXPECT_EQ(cv::countNonZero(sensor.rowRange(50, 480).colRange(401, 640)), 430 * 239);
  desc.edge_radius = 3;
  cv::Mat1f wider;
  DepthNoise(desc, PinholeCamera()).Apply(0, depth, cv::Mat3f(), color, &wider);
  EXPECT_EQ(cv::countNonZero(wider.rowRange(50, 480).colRange(397, 403)), 0);
  EXPECT_EQ(cv::countNonZero(wider.rowRange(50, 480).colRange(403, 640)), 430 * 237);
}

TEST(SensorColor, NoiseVarianceMatchesTheCcdModel) {
  const SensorDesc desc = SensorProfile("color_noise", 4);
  const ColorNoise noise(desc, 30.0);
  for (const float level : {40.0f, 128.0f, 220.0f}) {
    const cv::Mat3f clean(480, 640, cv::Vec3f(level, level, level));
    cv::Mat sensor;
    noise.Apply(0, clean, &sensor);
    ASSERT_EQ(sensor.type(), CV_8UC3);
    cv::Scalar mean, stddev;
    cv::meanStdDev(sensor, mean, stddev);
    for (int c = 0; c < 3; ++c) {
      const int rgb = 2 - c;
      const double i = level / 255.0;
      // The model's variance in [0, 1] units, plus the 8-bit rounding's 1/12 LSB^2.
      const double model = desc.sigma_signal[rgb] * desc.sigma_signal[rgb] * i +
                           desc.sigma_constant[rgb] * desc.sigma_constant[rgb] + 1.0 / 12.0 / (255.0 * 255.0);
      const double measured = stddev[c] * stddev[c] / (255.0 * 255.0);
      EXPECT_NEAR(measured, model, 0.1 * model) << "channel " << c << " at " << level;
      EXPECT_NEAR(mean[c], level, 0.05);
    }
    // From 8 bits: the same values give the same bytes.
    cv::Mat clean8, sensor8;
    clean.convertTo(clean8, CV_8UC3);
    noise.Apply(0, clean8, &sensor8);
    EXPECT_TRUE(Same(sensor8, sensor));
  }
}

TEST(SensorColor, GainDriftIsASeededRandomWalk) {
  SensorDesc desc = SensorProfile("clean", 4);
  desc.gain_drift = 0.2;
  const ColorNoise a(desc, 30.0), b(desc, 30.0);
  EXPECT_DOUBLE_EQ(a.Gain(0), 1.0);
  EXPECT_DOUBLE_EQ(a.Gain(50), b.Gain(50));
  EXPECT_NE(a.Gain(50), 1.0);
  const cv::Mat3f clean(10, 10, cv::Vec3f(100, 100, 100));
  cv::Mat sensor;
  a.Apply(50, clean, &sensor);
  EXPECT_NEAR(cv::mean(sensor)[0], std::min(255.0, 100 * a.Gain(50)), 0.5);
}

// A textured box room with one rigid dynamic object (a block that slides along x).
World RoomWithBlock() {
  World world;
  const auto tex = Pattern();
  world.objects.push_back(Single("floor", 1, {Quad({-2, -1, 0}, {4, 0, 0}, {0, 6, 0}, tex)}));
  world.objects.push_back(Single("north", 2, {Quad({-2, 5, 0}, {0, 0, 3}, {4, 0, 0}, tex)}));
  world.objects.push_back(Single("west", 3, {Quad({-2, -1, 0}, {0, 6, 0}, {0, 0, 3}, tex)}));
  world.objects.push_back(Single("east", 4, {Quad({2, -1, 0}, {0, 0, 3}, {0, 6, 0}, tex)}));
  world.objects.push_back(Single("ceiling", 5, {Quad({-2, -1, 3}, {0, 6, 0}, {4, 0, 0}, tex)}));
  Object block = Single("block", 6, {Quad({-0.3f, 0, 0.5f}, {0.6f, 0, 0}, {0, 0, 0.8f}, tex)});
  block.dynamic = true;
  world.objects.push_back(block);
  return world;
}

struct Rig {
  World world = RoomWithBlock();
  std::unique_ptr<Renderer> renderer;
  bool moving_camera = false, moving_block = false;
  explicit Rig(bool normals = false) {
    RenderOptions o;
    o.normals = normals;
    renderer = MakeEmbreeRenderer(world, o);
  }
  Pose PoseAt(double t) const {
    const double dx = moving_camera ? 0.8 * t : 0.0;
    return LookAt({dx, 0, 1.4}, {dx + 0.3, 4, 1.2});
  }
  Pose BlockAt(double t) const {
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(moving_block ? 2.0 * t - 0.5 : 0.0, 2.0, 0.0);
    return p;
  }
  void StageAt(double t) {
    renderer->SetObjectPose(5, BlockAt(t));
    renderer->AdvanceFrame();
  }
  SensorCapture::StageFn Stage() {
    return [this](double previous, double current) {
      if (!std::isnan(previous)) StageAt(previous);
      StageAt(current);
    };
  }
  SensorCapture::PoseFn Poses() const {
    return [this](double t) { return PoseAt(t); };
  }
  // A plain global-shutter render at time t.
  RenderedFrame Global(double t, double previous, const PinholeCamera& camera = {}) {
    StageAt(previous);
    StageAt(t);
    RenderedFrame f;
    renderer->Render(camera, PoseAt(t), &f);
    return f;
  }
};

TEST(SensorTemporal, MotionBlurOfAStaticSceneWithAStaticCameraIsTheIdentity) {
  Rig rig;
  const RenderedFrame global = rig.Global(0.5, 0.5 - 1.0 / 30);
  SensorCapture capture(SensorProfile("motion_blur"), PinholeCamera(), 30.0);
  SensorFrame f;
  capture.Capture(*rig.renderer, 15, 0.5, 0.5 - 1.0 / 30, rig.Poses(), rig.Stage(), &f);
  EXPECT_TRUE(Same(f.color, global.color));
  EXPECT_TRUE(Same(f.depth, global.depth));
  EXPECT_TRUE(Same(f.truth.instance, global.instance));

  // A moving camera and block: the colour is the mean of the k renders, the geometry the middle one's.
  rig.moving_camera = rig.moving_block = true;
  SensorDesc desc = SensorProfile("motion_blur");
  desc.blur_samples = 3;
  desc.exposure = 0.03;
  SensorCapture blurred(desc, PinholeCamera(), 30.0);
  blurred.Capture(*rig.renderer, 15, 0.5, 0.5 - 1.0 / 30, rig.Poses(), rig.Stage(), &f);
  cv::Mat3f sum = cv::Mat3f::zeros(480, 640);
  for (int s = 0; s < 3; ++s) {
    const double o = desc.exposure * ((s + 0.5) / 3 - 0.5);
    cv::Mat3f c;
    rig.Global(0.5 + o, 0.5 + o - 1.0 / 30).color.convertTo(c, CV_32FC3);
    sum += c;
  }
  cv::Mat expected;
  cv::Mat(sum / 3.0f).convertTo(expected, CV_8UC3);
  cv::Mat diff;
  cv::absdiff(f.color, expected, diff);
  double worst = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
  EXPECT_LE(worst, 1.0);  // rounding of the float mean only
  const RenderedFrame middle = rig.Global(0.5, 0.5 - 1.0 / 30);
  EXPECT_TRUE(Same(f.truth.depth, middle.depth));
  EXPECT_TRUE(Same(f.truth.instance, middle.instance));
  EXPECT_FALSE(Same(f.color, middle.color));
}

TEST(SensorTemporal, RollingShutterWithZeroReadoutIsTheGlobalShutterRender) {
  Rig rig;
  rig.moving_camera = rig.moving_block = true;
  SensorDesc desc = SensorProfile("rolling_shutter");
  desc.readout = 0;
  SensorCapture zero(desc, PinholeCamera(), 30.0);
  SensorFrame f;
  zero.Capture(*rig.renderer, 9, 0.3, 0.3 - 1.0 / 30, rig.Poses(), rig.Stage(), &f);
  const RenderedFrame global = rig.Global(0.3, 0.3 - 1.0 / 30);
  EXPECT_TRUE(Same(f.color, global.color));
  EXPECT_TRUE(Same(f.depth, global.depth));
  EXPECT_TRUE(Same(f.truth.instance, global.instance));
  EXPECT_TRUE(Same(f.truth.displacement, global.displacement));

  // Readout > 0 on a still scene: the bands assemble into the global render exactly.
  rig.moving_camera = rig.moving_block = false;
  SensorCapture rolling(SensorProfile("rolling_shutter"), PinholeCamera(), 30.0);
  rolling.Capture(*rig.renderer, 9, 0.3, 0.3 - 1.0 / 30, rig.Poses(), rig.Stage(), &f);
  const RenderedFrame still = rig.Global(0.3, 0.3 - 1.0 / 30);
  EXPECT_TRUE(Same(f.color, still.color));
  EXPECT_TRUE(Same(f.depth, still.depth));

  // Moving: each band is the global render at its own time (camera and object), rows differ from t's.
  rig.moving_camera = rig.moving_block = true;
  const SensorDesc rs = SensorProfile("rolling_shutter");
  rolling.Capture(*rig.renderer, 9, 0.3, 0.3 - 1.0 / 30, rig.Poses(), rig.Stage(), &f);
  for (const int band : {0, 7, 29}) {
    const int y0 = band * rs.band_rows, y1 = y0 + rs.band_rows;
    const double o = rs.readout * (0.5 * (y0 + y1) / 480 - 0.5);
    const RenderedFrame at = rig.Global(0.3 + o, 0.3 - 1.0 / 30 + o);
    EXPECT_TRUE(Same(f.color.rowRange(y0, y1), at.color.rowRange(y0, y1))) << "band " << band;
    EXPECT_TRUE(Same(f.truth.instance.rowRange(y0, y1), at.instance.rowRange(y0, y1))) << "band " << band;
    EXPECT_TRUE(Same(f.truth.displacement.rowRange(y0, y1), at.displacement.rowRange(y0, y1))) << "band " << band;
  }
  EXPECT_FALSE(Same(f.color.rowRange(0, 16), rig.Global(0.3, 0.3 - 1.0 / 30).color.rowRange(0, 16)));
}

TEST(SensorLens, DistortionThenOpenCvUndistortionReturnsTheOriginalPixels) {
  const PinholeCamera fr1 = PinholeCamera::TumFr1();
  const LensDistortion lens(fr1);
  const cv::Point2i offset = lens.canvas_offset();
  // Every 7th distorted pixel: OpenCV's undistortion lands on the ideal pixel the map samples.
  std::vector<cv::Point2f> distorted, ideal;
  for (int v = 0; v < fr1.height; v += 7)
    for (int u = 0; u < fr1.width; u += 7) {
      distorted.emplace_back(static_cast<float>(u), static_cast<float>(v));
      const cv::Vec2f m = lens.map()(v, u);
      ideal.emplace_back(m[0] + static_cast<float>(offset.x), m[1] + static_cast<float>(offset.y));
    }
  std::vector<cv::Point2f> undistorted;
  cv::undistortPoints(distorted, undistorted, fr1.CameraMatrixCv(), fr1.DistortionCv(), cv::noArray(),
                      fr1.CameraMatrixCv(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
  double worst = 0;
  for (size_t i = 0; i < ideal.size(); ++i) worst = std::max(worst, cv::norm(undistorted[i] - ideal[i]));
  EXPECT_LT(worst, 0.1);
  std::printf("map vs cv::undistortPoints: worst %.2e px\n", worst);

  // Images: blobs drawn at known ideal pixels, distorted, found again and undistorted by OpenCV.
  const PinholeCamera& canvas = lens.ideal_camera();
  cv::Mat3f image = cv::Mat3f::zeros(canvas.height, canvas.width);
  std::vector<cv::Point2d> centres;
  for (double y = 40; y < 440; y += 80)
    for (double x = 40; x < 600; x += 80) centres.emplace_back(x + 0.37, y + 0.21);
  for (const cv::Point2d& c : centres)
    for (int y = static_cast<int>(c.y) - 8; y <= static_cast<int>(c.y) + 8; ++y)
      for (int x = static_cast<int>(c.x) - 8; x <= static_cast<int>(c.x) + 8; ++x) {
        const double cx = c.x - offset.x, cy = c.y - offset.y;  // canvas pixel of the pinhole pixel c
        const int px = x - offset.x, py = y - offset.y;
        if (px < 0 || py < 0 || px >= canvas.width || py >= canvas.height) continue;
        const float g = static_cast<float>(200 * std::exp(-((px - cx) * (px - cx) + (py - cy) * (py - cy)) / 4.5));
        image(py, px) += cv::Vec3f(g, g, g);
      }
  cv::Mat3f out;
  lens.ApplyColor(image, &out);
  int found = 0;
  double worst_blob = 0;
  for (const cv::Point2d& c : centres) {
    // Where the ideal pixel c appears through the lens.
    const Eigen::Vector2d d = fr1.Project(Eigen::Vector3d((c.x - fr1.cx) / fr1.fx, (c.y - fr1.cy) / fr1.fy, 1.0));
    // Centroid of the blob around its predicted distorted position.
    double sum = 0, sx = 0, sy = 0;
    for (int y = static_cast<int>(d.y()) - 9; y <= static_cast<int>(d.y()) + 9; ++y)
      for (int x = static_cast<int>(d.x()) - 9; x <= static_cast<int>(d.x()) + 9; ++x) {
        if (x < 0 || y < 0 || x >= fr1.width || y >= fr1.height) continue;
        const double w = out(y, x)[0];
        sum += w, sx += w * x, sy += w * y;
      }
    if (sum < 100) continue;
    ++found;
    std::vector<cv::Point2f> p = {cv::Point2f(static_cast<float>(sx / sum), static_cast<float>(sy / sum))}, q;
    cv::undistortPoints(p, q, fr1.CameraMatrixCv(), fr1.DistortionCv(), cv::noArray(), fr1.CameraMatrixCv(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
    worst_blob = std::max(worst_blob, std::hypot(q[0].x - c.x, q[0].y - c.y));
  }
  EXPECT_EQ(found, static_cast<int>(centres.size()));
  EXPECT_LT(worst_blob, 0.1);
  std::printf("blob centroids after distortion and cv::undistortPoints: worst %.4f px\n", worst_blob);
}

TEST(SensorLens, BarrelDistortionGrowsTheIdealCanvas) {
  PinholeCamera camera;
  camera.distortion = {-0.3, 0.05, 0, 0, 0};  // barrel: the corners see beyond the pinhole image
  const LensDistortion lens(camera);
  EXPECT_GT(lens.ideal_camera().width, camera.width);
  EXPECT_GT(lens.ideal_camera().height, camera.height);
  EXPECT_TRUE(lens.ideal_camera().distortion.IsZero());
  const cv::Vec2f corner = lens.map()(0, 0);
  EXPECT_GE(corner[0], 0.0f);
  EXPECT_GE(corner[1], 0.0f);
  // Depth and ids are sampled, never blended: every output id exists in the input.
  Rig rig;
  SensorDesc desc = SensorProfile("distortion");
  desc.coefficients = camera.distortion;
  SensorCapture capture(desc, camera, 30.0);
  SensorFrame f;
  capture.Capture(*rig.renderer, 0, 0.0, -1.0 / 30, rig.Poses(), rig.Stage(), &f);
  EXPECT_EQ(f.color.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::countNonZero(f.truth.instance == 0), 0);  // the grown canvas covers every pixel
  for (int y = 0; y < 480; y += 5)
    for (int x = 0; x < 640; x += 5) ASSERT_LE(f.truth.instance(y, x), 6);
}

SensorFrame CaptureFull(uint64_t seed, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  Rig rig(true);
  rig.moving_camera = rig.moving_block = true;
  SensorDesc desc = SensorProfile("full", seed);
  desc.blur_samples = 3;
  desc.band_rows = 48;
  SensorCapture capture(desc, PinholeCamera(), 30.0);
  SensorFrame f;
  capture.Capture(*rig.renderer, 4, 4 / 30.0, 3 / 30.0, rig.Poses(), rig.Stage(), &f);
  return f;
}

TEST(SensorSeeds, SameSeedSameBytesWhateverTheThreadsDifferentSeedDifferent) {
  const SensorFrame a = CaptureFull(7, 2), b = CaptureFull(7, 1), c = CaptureFull(8, 2);
  EXPECT_TRUE(Same(a.color, b.color));
  EXPECT_TRUE(Same(a.depth, b.depth));
  EXPECT_TRUE(Same(a.truth.depth, b.truth.depth));
  EXPECT_FALSE(Same(a.color, c.color));
  EXPECT_FALSE(Same(a.depth, c.depth));
  EXPECT_TRUE(Same(a.truth.depth, c.truth.depth));  // the ground truth does not depend on the seed
  EXPECT_FALSE(Same(a.depth, a.truth.depth));
  // Frames draw from their own streams.
  const SensorDesc desc = SensorProfile("kinect_v1", 7);
  const DepthNoise noise(desc, PinholeCamera());
  cv::Mat1f plane(480, 640, 2.0f), f0, f1, f0again;
  const cv::Mat color(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  SensorDesc no_normals = desc;
  no_normals.grazing_start_deg = no_normals.grazing_deg = 90;
  const DepthNoise flat(no_normals, PinholeCamera());
  flat.Apply(0, plane, cv::Mat3f(), color, &f0);
  flat.Apply(1, plane, cv::Mat3f(), color, &f1);
  flat.Apply(0, plane, cv::Mat3f(), color, &f0again);
  EXPECT_TRUE(Same(f0, f0again));
  EXPECT_FALSE(Same(f0, f1));
  EXPECT_TRUE(noise.NeedsNormals());
  EXPECT_FALSE(flat.NeedsNormals());
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseSceneText(text, "scene.yaml", "/base");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SensorScene, ProfilesAndOverridesFromTheSceneFile) {
  EXPECT_TRUE(ParseSceneText("name: x\n", "scene.yaml", "/base").sensor.IsClean());
  const SceneDescription shorthand = ParseSceneText("seed: 5\nsensor: kinect_v1\n", "scene.yaml", "/base");
  EXPECT_EQ(shorthand.sensor.profile, "kinect_v1");
  EXPECT_EQ(shorthand.sensor.depth_model, DepthModel::kKinectV1);
  EXPECT_EQ(shorthand.sensor.seed, 5u);
  EXPECT_TRUE(shorthand.sensor.dropouts);
  const SceneDescription s = ParseSceneText(R"(
sensor:
  profile: kinect_v1
  seed: 11
  depth: {model: nguyen}
  dropouts: {range: [0.4, 6], grazing_deg: 85, edge_jump: 0.2, edge_radius: 2}
  color: {noise: false, gain_drift: 0.1}
  motion_blur: {samples: 7, exposure: 0.01}
  rolling_shutter: true
  distortion: [0.1, -0.2, 0.001, 0.002, 0.05]
)",
                                            "scene.yaml", "/base");
  const SensorDesc& d = s.sensor;
  EXPECT_EQ(d.seed, 11u);
  EXPECT_EQ(DepthModelName(d.depth_model), "nguyen");
  EXPECT_DOUBLE_EQ(d.min_range, 0.4);
  EXPECT_DOUBLE_EQ(d.max_range, 6.0);
  EXPECT_DOUBLE_EQ(d.grazing_deg, 85.0);
  EXPECT_EQ(d.edge_radius, 2);
  EXPECT_FALSE(d.color_noise);
  EXPECT_DOUBLE_EQ(d.gain_drift, 0.1);
  EXPECT_EQ(d.blur_samples, 7);
  EXPECT_DOUBLE_EQ(d.exposure, 0.01);
  EXPECT_DOUBLE_EQ(d.readout, 0.03);
  EXPECT_TRUE(d.distortion);
  EXPECT_DOUBLE_EQ(d.coefficients.k3, 0.05);
  const SceneDescription off = ParseSceneText("sensor: {profile: full, motion_blur: false, distortion: false}\n",
                                              "scene.yaml", "/base");
  EXPECT_EQ(off.sensor.blur_samples, 1);
  EXPECT_FALSE(off.sensor.distortion);
  EXPECT_GT(off.sensor.readout, 0);
  for (const std::string& name : kSensorProfiles) EXPECT_EQ(SensorProfile(name).profile, name);
  EXPECT_TRUE(SensorProfile("clean").IsClean());
}

TEST(SensorScene, BadSensorOptionsNameTheirLine) {
  EXPECT_THAT(ErrorOf("name: x\nsensor: kinekt\n"), HasSubstr("scene.yaml:2:9: sensor.profile: unknown sensor profile 'kinekt'"));
  EXPECT_THAT(ErrorOf("sensor:\n  profile: nguyen\n  motion_blur: {samplse: 3}\n"),
              HasSubstr("scene.yaml:3:17: unknown key 'samplse' in sensor.motion_blur (did you mean 'samples'?)"));
  EXPECT_THAT(ErrorOf("sensor:\n  dropout: true\n"),
              HasSubstr("scene.yaml:2:3: unknown key 'dropout' in sensor (did you mean 'dropouts'?)"));
  EXPECT_THAT(ErrorOf("sensor:\n  depth: {model: kinect}\n"), HasSubstr("scene.yaml:2:18: sensor.depth.model"));
  EXPECT_THAT(ErrorOf("sensor:\n  depth: {model: kinect}\n"), HasSubstr("expected one of none, kinect_v1, nguyen"));
  EXPECT_THAT(ErrorOf("sensor:\n  dropouts: {range: [3, 1]}\n"), HasSubstr("scene.yaml:2:21: sensor.dropouts.range: min must be below max"));
  EXPECT_THAT(ErrorOf("sensor:\n  motion_blur: {samples: 0}\n"), HasSubstr("scene.yaml:2:26: sensor.motion_blur.samples"));
  EXPECT_THAT(ErrorOf("sensor:\n  rolling_shutter: sometimes\n"),
              HasSubstr("scene.yaml:2:20: sensor.rolling_shutter: expected true, false or a mapping"));
  EXPECT_THAT(ErrorOf("sensor:\n  distortion: [1, 2]\n"), HasSubstr("scene.yaml:2:15: sensor.distortion: expected a list"));
  EXPECT_THAT(ErrorOf("sensor:\n  color: {sigma_signal: [0.1, 0.1]}\n"), HasSubstr("scene.yaml:2:"));
  EXPECT_THROW(SensorProfile("nope"), InputError);
}

// A small dataset with a profile: sensor and clean depth side by side, the settings in the manifest,
// the lens in camera.yaml.
TEST(SensorDataset, WritesSensorAndCleanDepthAndRecordsTheSettings) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("doe_sensor_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const SceneDescription scene = ParseSceneText(R"(
name: sensor_small
frames: 3
camera: {width: 160, height: 120}
world:
  office: false
  objects:
    - {shape: box, size: [4, 0.2, 3], position: [0, 2.5, 1.5], texture: wood}
    - {shape: box, size: [0.5, 0.5, 1], position: [0.3, 1.5, 0.5], texture: checker}
motion: {type: xyz, eye: [0, -0.5, 1.2], look_at: [0, 2, 1.0]}
sensor: {profile: full, motion_blur: {samples: 2}}
)",
                                                "scene.yaml", "/base");
  RenderDatasetOptions options;
  options.output = dir / "out";
  RenderDataset(scene, options);
  const std::filesystem::path out = dir / "out";
  for (const char* f : {"depth_gt.txt", "depth.txt", "rgb.txt", "manifest.json", "camera.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::istringstream list(ReadTextFile(out / "depth_gt.txt"));
  std::string line, last;
  int entries = 0;
  while (std::getline(list, line))
    if (!line.empty() && line[0] != '#') ++entries, last = line;
  EXPECT_EQ(entries, 3);
  const std::string name = last.substr(last.find("depth_gt/") + 9);
  const cv::Mat gt = cv::imread((out / "depth_gt" / name).string(), cv::IMREAD_UNCHANGED);
  const cv::Mat sensor = cv::imread((out / "depth" / name).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(gt.type(), CV_16UC1);
  ASSERT_EQ(sensor.size(), gt.size());
  EXPECT_GT(cv::countNonZero(gt != sensor), 0);
  EXPECT_GT(cv::countNonZero(gt), cv::countNonZero(sensor));  // dropouts
  const nlohmann::json manifest = nlohmann::json::parse(ReadTextFile(out / "manifest.json"));
  EXPECT_EQ(manifest["sensor"]["profile"], "full");
  EXPECT_EQ(manifest["sensor"]["motion_blur"]["samples"], 2);
  EXPECT_EQ(manifest["sensor"]["depth"]["model"], "kinect_v1");
  const CameraSettings camera = ReadCameraYaml(out / "camera.yaml");
  EXPECT_DOUBLE_EQ(camera.camera.distortion.k1, PinholeCamera::TumFr1().distortion.k1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace doe::sim
