// The tracker's parts on planted truth: pose-only optimisation, local bundle adjustment, and whole
// sequences of synthetic points with unique descriptors and exact depth, where tracking must be exact.
#include "slam/tracker.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "slam/bundle_adjuster.h"
#include "slam/pose_optimizer.h"

namespace doe::slam {
namespace {

const PinholeCamera kCamera = PinholeCamera::TumFr3();
constexpr double kBf = 535.4 * 0.08;

Pose Perturb(const Pose& pose, std::mt19937& rng, double translation, double rotation) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Matrix<double, 6, 1> xi;
  xi << translation * n(rng), translation * n(rng), translation * n(rng), rotation * n(rng), rotation * n(rng),
      rotation * n(rng);
  return ExpSe3(xi) * pose;
}

// Random points in a 8 x 8 x 4 m room around the origin.
std::vector<Eigen::Vector3d> Room(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> x(-4, 4), z(-2, 2);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(x(rng), x(rng), z(rng));
  return points;
}

double TranslationError(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }
double RotationErrorRad(const Pose& a, const Pose& b) { return RotationAngle(a.rotation().transpose() * b.rotation()); }

TEST(PoseOptimizer, RecoversThePoseExactlyAndFlagsOutliers) {
  std::mt19937 rng(3);
  const Pose truth = PoseFromTranslationQuaternion({0.2, -0.1, 0.3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())));
  std::vector<PoseObservation> obs;
  std::uniform_real_distribution<double> u(-1.5, 1.5), d(1, 5), junk(0, 600);
  std::vector<bool> planted_outlier;
  while (obs.size() < 300) {
    const Eigen::Vector3d pc(u(rng), u(rng), d(rng));
    const auto pixel = kCamera.ProjectIfVisible(pc);
    if (!pixel) continue;
    PoseObservation o;
    o.point_world = truth.inverse(Eigen::Isometry) * pc;
    o.pixel = *pixel;
    o.right_u = pixel->x() - kBf / pc.z();
    const bool outlier = obs.size() % 5 == 0;  // 20 % gross mismatches
    if (outlier) o.pixel = {junk(rng), junk(rng) * 0.8};
    planted_outlier.push_back(outlier);
    obs.push_back(o);
  }
  Pose pose = Perturb(truth, rng, 0.03, 0.02);
  const PoseOptimizerResult r = OptimizePose(kCamera, kBf, obs, &pose);
  EXPECT_LT(TranslationError(pose, truth), 1e-9);
  EXPECT_LT(RotationErrorRad(pose, truth), 1e-9);
  int agree = 0;
  for (size_t i = 0; i < obs.size(); ++i) agree += r.inlier[i] == !planted_outlier[i] ? 1 : 0;
  EXPECT_GE(agree, 297);  // a junk pixel may land on its own projection by chance
  EXPECT_EQ(r.inliers, std::count(r.inlier.begin(), r.inlier.end(), true));
}

TEST(PoseOptimizer, NoObservationsLeavesThePose) {
  Pose pose = PoseFromTranslationQuaternion({1, 2, 3}, Eigen::Quaterniond::Identity());
  const PoseOptimizerResult r = OptimizePose(kCamera, kBf, {}, &pose);
  EXPECT_EQ(r.inliers, 0);
  EXPECT_EQ(pose.translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(BundleAdjuster, LowersReprojectionErrorOfAPerturbedWindow) {
  std::mt19937 rng(5);
  BaProblem problem;
  std::vector<Pose, Eigen::aligned_allocator<Pose>> truth;
  for (int c = 0; c < 5; ++c) {
    truth.push_back(PoseFromTranslationQuaternion({0.1 * c, 0.02 * c, 0},
                                                  Eigen::Quaterniond(Eigen::AngleAxisd(0.03 * c, Eigen::Vector3d::UnitY()))));
    problem.camera_from_world.push_back(c == 0 ? truth.back() : Perturb(truth.back(), rng, 0.01, 0.005));
    problem.fixed.push_back(c == 0);
  }
  std::uniform_real_distribution<double> u(-1.2, 1.2), d(1.5, 4);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Eigen::Vector3d> true_points;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), d(rng));
    true_points.push_back(p);
    problem.points.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    for (int c = 0; c < 5; ++c) {
      const Eigen::Vector3d pc = truth[static_cast<size_t>(c)] * p;
      const auto pixel = kCamera.ProjectIfVisible(pc);
      if (!pixel) continue;
      BaObservation o;
      o.camera = c;
      o.point = i;
      o.pixel = *pixel;
      o.right_u = pixel->x() - kBf / pc.z();
      problem.observations.push_back(o);
    }
  }
  const Pose fixed_before = problem.camera_from_world[0];
  const BaReport report = BundleAdjust(kCamera, kBf, &problem);
  EXPECT_GT(report.initial_rms_px, 1.0);
  EXPECT_LT(report.final_rms_px, 1e-3);
  EXPECT_LT(report.final_rms_px, report.initial_rms_px);
  EXPECT_TRUE(problem.camera_from_world[0].matrix() == fixed_before.matrix());
  for (int c = 1; c < 5; ++c) EXPECT_LT(TranslationError(problem.camera_from_world[c], truth[c]), 1e-4) << c;
  EXPECT_EQ(std::count(report.outlier.begin(), report.outlier.end(), true), 0);
}

// A synthetic sequence: points with unique random descriptors, projected exactly, exact depth.
struct Synthetic {
  std::vector<Eigen::Vector3d> points;
  cv::Mat descriptors;  // one row per point
  std::vector<Pose, Eigen::aligned_allocator<Pose>> world_from_camera;
};

Synthetic MakeSequence(int frames, uint32_t seed) {
  std::mt19937 rng(seed);
  Synthetic s;
  s.points = Room(rng, 4000);
  s.descriptors.create(static_cast<int>(s.points.size()), 32, CV_8U);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int r = 0; r < s.descriptors.rows; ++r)
    for (int c = 0; c < 32; ++c) s.descriptors.at<uint8_t>(r, c) = static_cast<uint8_t>(byte(rng));
  for (int k = 0; k < frames; ++k) {
    const double t = k / 30.0;
    // Looking along +x from near the origin, moving and turning slowly (TUM-like speeds).
    const Eigen::Matrix3d look = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3 * std::sin(0.5 * t), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Pose p = Pose::Identity();
    p.linear() = turn * look;
    p.translation() = Eigen::Vector3d(0.2 * std::sin(t), 0.3 * t - 1.0, 0.1 * std::cos(0.7 * t));
    s.world_from_camera.push_back(p);
  }
  return s;
}

TrackerFrame Observe(const Synthetic& s, int k) {
  TrackerFrame f;
  f.stamp = k / 30.0;
  const Pose camera_from_world = s.world_from_camera[static_cast<size_t>(k)].inverse(Eigen::Isometry);
  std::vector<int> rows;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const Eigen::Vector3d pc = camera_from_world * s.points[i];
    if (pc.z() < 0.3 || pc.z() > 6) continue;
    const auto pixel = kCamera.ProjectIfVisible(pc);
    if (!pixel) continue;
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(pixel->x()), static_cast<float>(pixel->y())), 31.f);
    f.depth.push_back(static_cast<float>(pc.z()));
    rows.push_back(static_cast<int>(i));
  }
  f.descriptors.create(static_cast<int>(rows.size()), 32, CV_8U);
  for (size_t r = 0; r < rows.size(); ++r) s.descriptors.row(rows[r]).copyTo(f.descriptors.row(static_cast<int>(r)));
  return f;
}

// The tracker's world is the first camera's frame: compare relative to it.
Pose Relative(const Synthetic& s, int k) {
  return s.world_from_camera[0].inverse(Eigen::Isometry) * s.world_from_camera[static_cast<size_t>(k)];
}

TEST(Tracker, TracksAKnownMotionExactly) {
  const Synthetic s = MakeSequence(90, 11);
  Tracker tracker(kCamera);
  double worst_t = 0, worst_r = 0;
  int keyframes = 0;
  for (int k = 0; k < 90; ++k) {
    const TrackResult r = tracker.Track(Observe(s, k));
    ASSERT_EQ(r.status, k == 0 ? TrackStatus::kInitialised : TrackStatus::kTracked) << k;
    worst_t = std::max(worst_t, TranslationError(r.world_from_camera, Relative(s, k)));
    worst_r = std::max(worst_r, RotationErrorRad(r.world_from_camera, Relative(s, k)));
    keyframes += r.keyframe ? 1 : 0;
  }
  EXPECT_LT(worst_t, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
  EXPECT_GT(keyframes, 2);  // the camera moves 0.9 m: keyframes were made, BA ran
}

TEST(Tracker, ReportsLostOnABlackFrameAndRecovers) {
  const Synthetic s = MakeSequence(60, 12);
  Tracker tracker(kCamera);
  for (int k = 0; k < 60; ++k) {
    TrackerFrame f = Observe(s, k);
    const bool black = k == 30 || k == 31;
    if (black) f = TrackerFrame{};  // nothing detected
    const TrackResult r = tracker.Track(f);
    if (black) {
      EXPECT_EQ(r.status, TrackStatus::kLost) << k;
    } else if (k > 0) {
      EXPECT_TRUE(r.status == TrackStatus::kTracked || r.status == TrackStatus::kRelocalised) << k;
      EXPECT_LT(TranslationError(r.world_from_camera, Relative(s, k)), 1e-5) << k;
    }
  }
}

TEST(Tracker, RelocalisesAfterAJumpTheMotionModelCannotExplain) {
  const Synthetic s = MakeSequence(80, 13);
  Tracker tracker(kCamera);
  std::vector<TrackStatus> status;
  for (int k : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 40, 41, 42}) status.push_back(tracker.Track(Observe(s, k)).status);
  // Frames 10 -> 40 jump 0.3 m and several degrees: the projection search fails, PnP finds it.
  EXPECT_EQ(status[11], TrackStatus::kRelocalised);
  EXPECT_EQ(status[12], TrackStatus::kTracked);
}

TEST(Tracker, DeterministicAndUsableFlagsRespected) {
  const Synthetic s = MakeSequence(40, 14);
  Tracker a(kCamera), b(kCamera);
  for (int k = 0; k < 40; ++k) {
    TrackerFrame f = Observe(s, k);
    f.usable.assign(f.keypoints.size(), 1);
    for (size_t i = 0; i < f.usable.size(); i += 2) f.usable[i] = 0;  // half of them filtered out
    const TrackResult ra = a.Track(f), rb = b.Track(f);
    EXPECT_TRUE(ra.world_from_camera.matrix() == rb.world_from_camera.matrix()) << k;
    EXPECT_EQ(ra.candidates, static_cast<int>(f.keypoints.size() - (f.keypoints.size() + 1) / 2));
  }
}

TEST(Tracker, MapStaysBounded) {
  const Synthetic s = MakeSequence(150, 15);
  TrackerOptions options;
  options.max_keyframes = 12;
  options.keyframe_max_frames = 3;
  Tracker tracker(kCamera, options);
  for (int k = 0; k < 150; ++k) ASSERT_NE(tracker.Track(Observe(s, k)).status, TrackStatus::kLost) << k;
  EXPECT_LE(tracker.map().keyframes().size(), 12u);
}

TEST(Tracker, RejectsBadOptionsAndInputs) {
  TrackerOptions options;
  options.baseline = 0;
  EXPECT_THROW(Tracker(kCamera, options), InputError);
  options = {};
  options.min_inliers = 2;
  EXPECT_THROW(Tracker(kCamera, options), InputError);
  Tracker tracker(kCamera);
  TrackerFrame f;
  f.keypoints.resize(3);
  EXPECT_THROW(tracker.Track(f), InputError);  // no descriptors, no depth
}

}  // namespace
}  // namespace doe::slam
