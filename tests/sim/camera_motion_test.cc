#include "sim/dataset/camera_motion.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/trajectory.h"
#include "tests/core/test_util.h"

namespace doe::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kRate = 30.0;  // frames per second of the sampled sequences
// Peak of |d/du| and |d2/du2| of the xyz / rpy profile per unit amplitude, over 2 pi per segment:
// g(u) = c sin(th) (1 - cos(th)) / 2, th = 2 pi u, c = 8 / (3 sqrt 3); |dh/dth| <= 1, |d2h/dth2| <= 1.37.
const double kProfileScale = 8.0 / (3.0 * std::sqrt(3.0));

Eigen::Vector3d Log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

std::vector<Pose> Sample(const CameraMotion& motion, double duration, double rate = kRate) {
  std::vector<Pose> poses;
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int k = 0; k <= n; ++k) poses.push_back(motion.WorldFromCamera(k / rate));
  return poses;
}

// Finite-difference speeds and accelerations of sampled poses (maxima over the samples).
struct Rates {
  double speed = 0, acceleration = 0;                  // m/s, m/s^2
  double angular_speed = 0, angular_acceleration = 0;  // rad/s, rad/s^2
};

Rates Measure(const std::vector<Pose>& poses, double rate = kRate) {
  Rates r;
  Eigen::Vector3d previous_w = Eigen::Vector3d::Zero();
  for (size_t k = 0; k + 1 < poses.size(); ++k) {
    const Eigen::Vector3d v = (poses[k + 1].translation() - poses[k].translation()) * rate;
    const Eigen::Vector3d w = Log(poses[k].linear().transpose() * poses[k + 1].linear()) * rate;
    r.speed = std::max(r.speed, v.norm());
    r.angular_speed = std::max(r.angular_speed, w.norm());
    if (k > 0) {
      const Eigen::Vector3d second_difference =
          poses[k + 1].translation() - 2.0 * poses[k].translation() + poses[k - 1].translation();
      const Eigen::Vector3d a = second_difference * rate * rate;
      r.acceleration = std::max(r.acceleration, a.norm());
      r.angular_acceleration = std::max(r.angular_acceleration, (w - previous_w).norm() * rate);
    }
    previous_w = w;
  }
  return r;
}

void ExpectRigid(const Pose& pose, const std::string& where) {
  const Eigen::Matrix3d r = pose.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12) << where;
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << where;
  EXPECT_EQ(pose.matrix().row(3), Eigen::RowVector4d(0, 0, 0, 1)) << where;
}

// The pose relative to an anchor, in the anchor's camera frame.
Pose Relative(const Pose& anchor, const Pose& pose) { return Ominus(anchor, pose); }

TEST(LookAt, AxesFollowTheOpenCvConvention) {
  // Looking along +x with z up: right is -y, down is -z.
  const Pose p = LookAt({1, 2, 1.5}, {4, 2, 1.5});
  EXPECT_TRUE(p.linear().col(0).isApprox(Eigen::Vector3d(0, -1, 0), 1e-15));
  EXPECT_TRUE(p.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-15));
  EXPECT_TRUE(p.linear().col(2).isApprox(Eigen::Vector3d(1, 0, 0), 1e-15));
  EXPECT_EQ(p.translation(), Eigen::Vector3d(1, 2, 1.5));

  // An oblique view: the target lies on the optical axis at its distance, the x axis stays horizontal.
  const Eigen::Vector3d eye(0.3, -1.2, 2.0), target(2.0, 1.0, 0.4);
  const Pose q = LookAt(eye, target);
  ExpectRigid(q, "oblique");
  const Eigen::Vector3d in_camera = q.inverse(Eigen::Isometry) * target;
  EXPECT_NEAR(in_camera.x(), 0.0, 1e-12);
  EXPECT_NEAR(in_camera.y(), 0.0, 1e-12);
  EXPECT_NEAR(in_camera.z(), (target - eye).norm(), 1e-12);
  EXPECT_NEAR(q.linear().col(0).z(), 0.0, 1e-15);
  EXPECT_LT(q.linear().col(1).z(), 0.0);  // image "down" points down in the world
  // A point above the target appears above the image centre (negative y).
  EXPECT_LT((q.inverse(Eigen::Isometry) * (target + Eigen::Vector3d(0, 0, 0.1))).y(), 0.0);
}

TEST(LookAt, RejectsDegenerateViews) {
  EXPECT_THROW(LookAt({1, 1, 1}, {1, 1, 1}), InputError);
  EXPECT_THROW(LookAt({0, 0, 2}, {0, 0, 0}), InputError);  // straight down, parallel to up
  EXPECT_THROW(LookAt({0, 0, 0}, {1, 0, 0}, {2, 0, 0}), InputError);
  EXPECT_NO_THROW(LookAt({0, 0, 2}, {0, 0, 0}, {1, 0, 0}));
}

TEST(StaticMotion, StaysWithinItsJitterAndUsesIt) {
  StaticMotionOptions o;
  o.anchor = LookAt({0.5, -0.2, 1.3}, {2, 1, 0.8});
  const auto motion = MakeStaticMotion(o);
  Eigen::Vector3d max_offset = Eigen::Vector3d::Zero(), max_angle = Eigen::Vector3d::Zero();
  const std::vector<Pose> poses = Sample(*motion, 60.0);
  for (const Pose& p : poses) {
    const Pose rel = Relative(o.anchor, p);
    max_offset = max_offset.cwiseMax(rel.translation().cwiseAbs());
    max_angle = max_angle.cwiseMax(Log(rel.linear()).cwiseAbs());
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(max_offset[k], 0.005 + 1e-15) << k;
    EXPECT_GT(max_offset[k], 0.5 * 0.005) << k;  // the shake is really there
    EXPECT_LE(max_angle[k], 0.3 * kDeg + 1e-12) << k;
    EXPECT_GT(max_angle[k], 0.5 * 0.3 * kDeg) << k;
  }
  // Each axis is a sum of sinusoids of at most 2 Hz whose weights sum to 1.
  const double w = 2.0 * kPi * o.jitter.max_frequency_hz;
  const Rates r = Measure(poses);
  EXPECT_LE(r.speed, std::sqrt(3.0) * 0.005 * w);
  EXPECT_LE(r.acceleration, std::sqrt(3.0) * 0.005 * w * w);
  EXPECT_LE(r.angular_speed, 1.01 * std::sqrt(3.0) * 0.3 * kDeg * w);
  EXPECT_LE(r.angular_acceleration, 1.05 * std::sqrt(3.0) * 0.3 * kDeg * w * w);
  EXPECT_EQ(motion->NaturalDuration(), std::nullopt);
}

TEST(StaticMotion, DeterministicPerSeed) {
  StaticMotionOptions o;
  const auto a = MakeStaticMotion(o);
  const auto b = MakeStaticMotion(o);
  o.jitter.seed = 2;
  const auto c = MakeStaticMotion(o);
  double largest_difference = 0.0;
  for (double t = 0.0; t < 10.0; t += 0.37) {
    EXPECT_EQ(a->WorldFromCamera(t).matrix(), b->WorldFromCamera(t).matrix()) << t;  // bit-identical
    const Eigen::Vector3d seed1 = a->WorldFromCamera(t).translation();
    const Eigen::Vector3d seed2 = c->WorldFromCamera(t).translation();
    largest_difference = std::max(largest_difference, (seed1 - seed2).norm());
  }
  EXPECT_GT(largest_difference, 1e-3);
}

TEST(XyzMotion, TranslatesAlongEachCameraAxisInTurn) {
  XyzMotionOptions o;
  o.anchor = LookAt({0, 0, 1.4}, {3, 1, 0.9});
  const auto motion = MakeXyzMotion(o);
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  const double third = o.period_s / 3.0;
  for (const double t : {0.0, o.period_s}) {
    for (int k = 0; k <= 360; ++k) {
      const double s = t + k * o.period_s / 360.0;
      const Pose rel = Relative(o.anchor, motion->WorldFromCamera(s));
      const Eigen::Vector3d d = rel.translation();
      lo = lo.cwiseMin(d);
      hi = hi.cwiseMax(d);
      // Only the axis of the current third moves.
      const int axis = std::min(2, static_cast<int>(std::fmod(s, o.period_s) / third));
      for (int j = 0; j < 3; ++j) {
        if (j != axis) {
          EXPECT_NEAR(d[j], 0.0, 1e-12) << "t " << s << " axis " << j;
        }
      }
      // Orientation: the anchor's, up to the 0.3 degree jitter per axis.
      EXPECT_LE(Log(rel.linear()).cwiseAbs().maxCoeff(), 0.3 * kDeg + 1e-12) << s;
    }
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(hi[k], o.amplitude_m[k], 0.1 * o.amplitude_m[k]) << k;
    EXPECT_NEAR(lo[k], -o.amplitude_m[k], 0.1 * o.amplitude_m[k]) << k;
    EXPECT_LE(hi[k], o.amplitude_m[k] + 1e-12);
  }
  // Periodic in position.
  for (double t = 0.1; t < 5; t += 0.7) {
    const Pose now = motion->WorldFromCamera(t), later = motion->WorldFromCamera(t + o.period_s);
    EXPECT_LT((now.translation() - later.translation()).norm(), 1e-12) << t;
  }
}

TEST(XyzMotion, SpeedAndAccelerationBoundedByTheParameters) {
  XyzMotionOptions o;
  o.amplitude_m = {0.3, 0.1, 0.2};
  o.period_s = 6.0;
  const auto motion = MakeXyzMotion(o);
  const Rates r = Measure(Sample(*motion, 2 * o.period_s));
  const double w = 2.0 * kPi / (o.period_s / 3.0);  // per segment
  const double peak = o.amplitude_m.maxCoeff() * kProfileScale;
  EXPECT_LE(r.speed, peak * w);
  EXPECT_GT(r.speed, 0.9 * peak * w);  // the bound is tight: the profile reaches it
  EXPECT_LE(r.acceleration, peak * 1.37 * w * w);
  // Rotation: jitter only.
  const double jw = 2.0 * kPi * o.jitter.max_frequency_hz;
  EXPECT_LE(r.angular_speed, 1.01 * std::sqrt(3.0) * 0.3 * kDeg * jw);
}

TEST(RpyMotion, RotatesAboutEachCameraAxisInTurnAtAFixedPosition) {
  RpyMotionOptions o;
  o.anchor = LookAt({0.2, 0.1, 1.6}, {2, -1, 1});
  const auto motion = MakeRpyMotion(o);
  const double third = o.period_s / 3.0;
  const int axes[3] = {2, 0, 1};  // roll about z, pitch about x, yaw about y
  const double peaks[3] = {o.roll_deg, o.pitch_deg, o.yaw_deg};
  for (int segment = 0; segment < 3; ++segment) {
    double lo = 0, hi = 0;
    for (int k = 0; k <= 90; ++k) {
      const double t = o.period_s + segment * third + k * third / 90.0;
      const Pose pose = motion->WorldFromCamera(t);
      EXPECT_LT((pose.translation() - o.anchor.translation()).norm(), 1e-15) << t;
      const Eigen::Vector3d phi = Log(Relative(o.anchor, pose).linear());
      for (int j = 0; j < 3; ++j) {
        if (j != axes[segment]) {
          EXPECT_NEAR(phi[j], 0.0, 1e-9) << "t " << t << " axis " << j;
        }
      }
      lo = std::min(lo, phi[axes[segment]]);
      hi = std::max(hi, phi[axes[segment]]);
    }
    EXPECT_NEAR(hi, peaks[segment] * kDeg, 0.01 * peaks[segment] * kDeg) << segment;
    EXPECT_NEAR(lo, -peaks[segment] * kDeg, 0.01 * peaks[segment] * kDeg) << segment;
  }
  const Rates r = Measure(Sample(*motion, 2 * o.period_s));
  const double w = 2.0 * kPi / third;
  const double peak = 20.0 * kDeg * kProfileScale;
  EXPECT_EQ(r.speed, 0.0);
  EXPECT_LE(r.angular_speed, peak * w * (1 + 1e-9));
  EXPECT_GT(r.angular_speed, 0.9 * peak * w);
  EXPECT_LE(r.angular_acceleration, 1.01 * peak * 1.37 * w * w);
}

TEST(HalfsphereMotion, OnTheSphereFacingAndLookingAtTheTarget) {
  HalfsphereMotionOptions o;
  o.centre = {0.3, -0.4, 1.2};
  o.target = {2.0, 1.5, 0.9};
  const auto motion = MakeHalfsphereMotion(o);
  const Eigen::Vector3d pole = (o.target - o.centre).normalized();
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(pole).normalized(), up = pole.cross(side);
  double min_azimuth = 0, max_azimuth = 0, min_elevation = 0, max_elevation = 0;
  const std::vector<Pose> poses = Sample(*motion, 60.0);
  for (size_t k = 0; k < poses.size(); ++k) {
    const Pose& p = poses[k];
    const Eigen::Vector3d offset = p.translation() - o.centre;
    EXPECT_NEAR(offset.norm(), o.radius_m, 1e-9) << k;
    EXPECT_GE(offset.dot(pole), 0.0) << k;  // the half that faces the target
    EXPECT_LT((p.linear().col(2) - (o.target - p.translation()).normalized()).norm(), 1e-9) << k;
    EXPECT_NEAR(p.linear().col(0).z(), 0.0, 1e-12) << k;  // no roll
    ExpectRigid(p, "halfsphere");
    EXPECT_GT(up.z(), 0.0);
    const double azimuth = std::atan2(offset.dot(side), offset.dot(pole));
    const double elevation = std::asin(std::clamp(offset.dot(up) / o.radius_m, -1.0, 1.0));
    min_azimuth = std::min(min_azimuth, azimuth), max_azimuth = std::max(max_azimuth, azimuth);
    min_elevation = std::min(min_elevation, elevation), max_elevation = std::max(max_elevation, elevation);
  }
  // It sweeps the half sphere: azimuth +-60 deg, elevation +-35 deg.
  EXPECT_NEAR(max_azimuth, o.azimuth_deg * kDeg, 0.01);
  EXPECT_NEAR(min_azimuth, -o.azimuth_deg * kDeg, 0.01);
  EXPECT_NEAR(max_elevation, o.elevation_deg * kDeg, 0.01);
  EXPECT_NEAR(min_elevation, -o.elevation_deg * kDeg, 0.01);

  // Speed on the sphere <= r (|az'| + |el'|); acceleration <= r (|az''| + |el''| + (|az'| + |el'|)^2).
  const double waz = 2 * kPi / o.azimuth_period_s, wel = 2 * kPi / o.elevation_period_s;
  const double rate1 = o.azimuth_deg * kDeg * waz + o.elevation_deg * kDeg * wel;
  const double rate2 = o.azimuth_deg * kDeg * waz * waz + o.elevation_deg * kDeg * wel * wel;
  const Rates r = Measure(poses);
  EXPECT_LE(r.speed, o.radius_m * rate1);
  EXPECT_LE(r.acceleration, o.radius_m * (rate2 + rate1 * rate1));
  // The view turns at most |p'| / (distance to the target), plus the turn of the horizontal x axis,
  // |f'| / |f horizontal|.
  const double distance = (o.target - o.centre).norm(), horizontal = (o.target - o.centre).head<2>().norm();
  const double view_rate = o.radius_m * rate1 / (distance - o.radius_m);
  EXPECT_LE(r.angular_speed, view_rate * (1 + (distance + o.radius_m) / (horizontal - o.radius_m)));
}

TEST(HalfsphereMotion, RejectsATargetThatWouldMakeTheViewVertical) {
  HalfsphereMotionOptions o;
  o.target = o.centre + Eigen::Vector3d(0.4, 0, -1.0);  // 0.4 m away horizontally, radius 0.5
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("radius_m"));
    EXPECT_THAT(e.what(), HasSubstr("0.4"));
  }
  o.target = o.centre + Eigen::Vector3d(0.6, 0, -1.0);
  EXPECT_NO_THROW(MakeHalfsphereMotion(o));
}

TEST(Generators, DeterministicAndOrthonormal) {
  std::vector<std::unique_ptr<CameraMotion>> first, second;
  for (auto* list : {&first, &second}) {
    list->push_back(MakeStaticMotion({}));
    list->push_back(MakeXyzMotion({}));
    list->push_back(MakeRpyMotion({}));
    list->push_back(MakeHalfsphereMotion({}));
  }
  for (size_t m = 0; m < first.size(); ++m) {
    for (double t = -3.0; t < 200.0; t += 0.913) {
      const Pose a = first[m]->WorldFromCamera(t);
      EXPECT_EQ(a.matrix(), second[m]->WorldFromCamera(t).matrix()) << m << " " << t;
      ExpectRigid(a, "motion " + std::to_string(m) + " t " + std::to_string(t));
    }
    EXPECT_EQ(first[m]->NaturalDuration(), std::nullopt);
  }
}

std::vector<Waypoint> SomeWaypoints() {
  const double times[] = {10.0, 10.5, 12.0, 12.4, 14.0};
  const Eigen::Vector3d eyes[] = {
      {0, 0, 1.5}, {0.3, 0.1, 1.5}, {0.8, -0.4, 1.2}, {1.0, -0.5, 1.3}, {1.5, 0, 1.6}};
  const Eigen::Vector3d targets[] = {{3, 0, 1}, {3, 1, 1}, {2, 2, 0.5}, {0, 3, 1}, {-1, 1, 1}};
  std::vector<Waypoint> keys;
  for (int i = 0; i < 5; ++i) keys.push_back({times[i], LookAt(eyes[i], targets[i])});
  return keys;
}

TEST(WaypointMotion, PassesThroughItsKeysExactlyAndHoldsOutside) {
  WaypointMotionOptions o;
  o.keys = SomeWaypoints();
  const auto motion = MakeWaypointMotion(o);
  for (const Waypoint& k : o.keys)
    EXPECT_EQ(motion->WorldFromCamera(k.time - o.keys.front().time).matrix(), k.world_from_camera.matrix())
        << k.time;
  EXPECT_EQ(motion->WorldFromCamera(-1.0).matrix(), o.keys.front().world_from_camera.matrix());
  EXPECT_EQ(motion->WorldFromCamera(100.0).matrix(), o.keys.back().world_from_camera.matrix());
  ASSERT_TRUE(motion->NaturalDuration().has_value());
  EXPECT_DOUBLE_EQ(*motion->NaturalDuration(), 4.0);
  for (double t = 0; t < 4.0; t += 0.01) ExpectRigid(motion->WorldFromCamera(t), std::to_string(t));
}

TEST(WaypointMotion, IsC1IncludingAtTheKeys) {
  WaypointMotionOptions o;
  o.keys = SomeWaypoints();
  const auto motion = MakeWaypointMotion(o);
  const double h = 1e-5;
  for (size_t i = 0; i < o.keys.size(); ++i) {
    const double t = o.keys[i].time - o.keys.front().time;
    const Pose before = motion->WorldFromCamera(t - h), at = motion->WorldFromCamera(t),
               after = motion->WorldFromCamera(t + h);
    const Eigen::Vector3d v_in = (at.translation() - before.translation()) / h;
    const Eigen::Vector3d v_out = (after.translation() - at.translation()) / h;
    const Eigen::Vector3d w_in = Log(before.linear().transpose() * at.linear()) / h;
    const Eigen::Vector3d w_out = Log(at.linear().transpose() * after.linear()) / h;
    // One-sided differences of a C1 curve agree to O(h) (accelerations here are below 100).
    EXPECT_LT((v_in - v_out).norm(), 1e-3) << "key " << i;
    EXPECT_LT((w_in - w_out).norm(), 1e-3) << "key " << i;
    if (i == 0 || i + 1 == o.keys.size()) {
      EXPECT_LT(v_out.norm() + v_in.norm(), 1e-3) << "end key " << i;
      EXPECT_LT(w_out.norm() + w_in.norm(), 1e-3) << "end key " << i;
    } else {
      // Catmull-Rom velocities.
      const Waypoint &p = o.keys[i - 1], &n = o.keys[i + 1];
      const Eigen::Vector3d v =
          (n.world_from_camera.translation() - p.world_from_camera.translation()) / (n.time - p.time);
      EXPECT_LT((v_out - v).norm(), 1e-3) << "key " << i;
      const Eigen::Vector3d w = (Log(p.world_from_camera.linear().transpose() * at.linear()) +
                                 Log(at.linear().transpose() * n.world_from_camera.linear())) /
                                (n.time - p.time);
      EXPECT_LT((w_out - w).norm(), 1e-3) << "key " << i;
    }
  }
  // Between keys the speed stays within the cubic Hermite bound 1.5 |dp| / dt + |m0| + |m1|.
  const Rates r = Measure(Sample(*motion, 4.0, 1000.0), 1000.0);
  double bound = 0.0;
  for (size_t i = 0; i + 1 < o.keys.size(); ++i) {
    auto velocity = [&](size_t j) -> Eigen::Vector3d {
      if (j == 0 || j + 1 == o.keys.size()) return Eigen::Vector3d::Zero();
      return (o.keys[j + 1].world_from_camera.translation() - o.keys[j - 1].world_from_camera.translation()) /
             (o.keys[j + 1].time - o.keys[j - 1].time);
    };
    const double dp =
        (o.keys[i + 1].world_from_camera.translation() - o.keys[i].world_from_camera.translation()).norm();
    bound = std::max(bound, 1.5 * dp / (o.keys[i + 1].time - o.keys[i].time) + velocity(i).norm() +
                                velocity(i + 1).norm());
  }
  EXPECT_LE(r.speed, bound);
  EXPECT_GT(r.speed, 0.2);
}

TEST(WaypointMotion, RejectsBadKeys) {
  WaypointMotionOptions o;
  o.keys = {{1.0, Pose::Identity()}};
  EXPECT_THROW(MakeWaypointMotion(o), InputError);
  o.keys = {{1.0, Pose::Identity()}, {1.0, Pose::Identity()}};
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("keys[1].time"));
  }
  o.keys = {{1.0, Pose::Identity()}, {std::nan(""), Pose::Identity()}};
  EXPECT_THROW(o.Check(), InputError);
  Pose scaled = Pose::Identity();
  scaled.linear() *= 2.0;
  o.keys = {{1.0, Pose::Identity()}, {2.0, scaled}};
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("keys[1].world_from_camera"));
  }
}

TEST(ReplayMotion, StartsAtTheAnchorAndReproducesTheRelativeMotion) {
  ReplayMotionOptions o;
  o.trajectory = testing::SmoothTrajectory(300, 30.0, 1.3e9);
  o.anchor = LookAt({1, 2, 1.4}, {3, 2, 1});
  const auto motion = MakeReplayMotion(o);
  const Trajectory& tr = o.trajectory;
  EXPECT_EQ(motion->WorldFromCamera(0.0).matrix(), o.anchor.matrix());
  EXPECT_EQ(motion->WorldFromCamera(-5.0).matrix(), o.anchor.matrix());
  ASSERT_TRUE(motion->NaturalDuration().has_value());
  EXPECT_DOUBLE_EQ(*motion->NaturalDuration(), tr.stamps.back() - tr.stamps.front());
  for (size_t i = 0; i < tr.size(); i += 7) {
    for (size_t j = i + 1; j < tr.size(); j += 29) {
      const Pose a = motion->WorldFromCamera(tr.stamps[i] - tr.stamps[0]);
      const Pose b = motion->WorldFromCamera(tr.stamps[j] - tr.stamps[0]);
      EXPECT_TRUE(Ominus(a, b).isApprox(Ominus(tr.poses[i], tr.poses[j]), 1e-9)) << i << " " << j;
    }
  }
  // Between stamps: lerp + slerp of the recording, placed at the anchor.
  const Pose first_inverse = tr.poses[0].inverse(Eigen::Isometry);
  for (size_t i = 0; i + 1 < tr.size(); i += 13) {
    const double t = (tr.stamps[i] - tr.stamps[0]) + 0.75 * (tr.stamps[i + 1] - tr.stamps[i]);
    const double alpha = (t - (tr.stamps[i] - tr.stamps[0])) / (tr.stamps[i + 1] - tr.stamps[i]);
    const Pose expected = o.anchor * first_inverse * InterpolatePose(tr.poses[i], tr.poses[i + 1], alpha);
    EXPECT_TRUE(motion->WorldFromCamera(t).isApprox(expected, 1e-9)) << i;
  }
  const Pose last = o.anchor * first_inverse * tr.poses.back();
  EXPECT_TRUE(motion->WorldFromCamera(1e3).isApprox(last, 1e-12));
}

TEST(ReplayMotion, ReplaysTumFr1XyzGroundTruth) {
  const std::filesystem::path path = std::string(DOE_SHARED_DIR) + "/data/tum_fr1_xyz/groundtruth.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  ReplayMotionOptions o;
  o.trajectory = ReadTumTrajectory(path).trajectory;
  o.source = path.string();
  const Trajectory& tr = o.trajectory;
  ASSERT_GT(tr.size(), 1000u);
  const auto motion = MakeReplayMotion(o);
  EXPECT_NEAR(*motion->NaturalDuration(), tr.stamps.back() - tr.stamps.front(), 1e-9);
  EXPECT_EQ(motion->WorldFromCamera(0.0).matrix(), o.anchor.matrix());
  double travelled = 0.0;
  Pose previous = motion->WorldFromCamera(0.0);
  for (size_t i = 1; i < tr.size(); ++i) {
    const Pose current = motion->WorldFromCamera(tr.stamps[i] - tr.stamps[0]);
    const Pose expected = Ominus(tr.poses[i - 1], tr.poses[i]);
    const Pose got = Ominus(previous, current);
    EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-9) << i;
    EXPECT_LT(RotationAngle(got.linear().transpose() * expected.linear()), 1e-7) << i;
    EXPECT_TRUE(Ominus(o.anchor, current).isApprox(Ominus(tr.poses[0], tr.poses[i]), 1e-9)) << i;
    travelled += got.translation().norm();
    previous = current;
  }
  EXPECT_GT(travelled, 1.0);  // fr1/xyz moves the camera several tens of cm back and forth
}

TEST(ReplayMotion, RejectsTooShortOrUnsortedRecordings) {
  ReplayMotionOptions o;
  o.source = "walk.txt";
  o.trajectory.Add(1.0, Pose::Identity());
  try {
    MakeReplayMotion(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("walk.txt"));
    EXPECT_THAT(e.what(), HasSubstr("at least 2 poses, got 1"));
  }
  o.trajectory.Add(0.5, Pose::Identity());
  EXPECT_THROW(MakeReplayMotion(o), InputError);
}

// Each options struct names the bad field and its value.
template <typename Options>
void ExpectRejected(const Options& options, const std::string& field, const std::string& value) {
  try {
    options.Check();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(field));
    EXPECT_THAT(e.what(), HasSubstr(value));
  }
}

TEST(MotionOptions, AreValidated) {
  {
    StaticMotionOptions o;
    o.jitter.translation_m = -0.01;
    ExpectRejected(o, "translation_m", "-0.01");
    o = {};
    o.jitter.sinusoids_per_axis = 0;
    ExpectRejected(o, "sinusoids_per_axis", "0");
    o = {};
    o.jitter.min_frequency_hz = 3.0;
    ExpectRejected(o, "max_frequency_hz", "2");
    o = {};
    o.anchor.linear() *= 1.1;
    ExpectRejected(o, "anchor", "rigid");
    EXPECT_THROW(MakeStaticMotion(o), InputError);
  }
  {
    XyzMotionOptions o;
    o.period_s = -1.5;
    ExpectRejected(o, "period_s", "-1.5");
    o = {};
    o.amplitude_m = Eigen::Vector3d(0.1, -0.2, 0.1);
    ExpectRejected(o, "amplitude_m", "-0.2");
    o = {};
    o.amplitude_m.setZero();
    ExpectRejected(o, "amplitude_m", "zero");
  }
  {
    RpyMotionOptions o;
    o.yaw_deg = 120;
    ExpectRejected(o, "yaw_deg", "120");
    o = {};
    o.roll_deg = std::nan("");
    ExpectRejected(o, "roll_deg", "nan");
  }
  {
    HalfsphereMotionOptions o;
    o.radius_m = 0;
    ExpectRejected(o, "radius_m", "0");
    o = {};
    o.elevation_deg = 95;
    ExpectRejected(o, "elevation_deg", "95");
    o = {};
    o.azimuth_period_s = 0;
    ExpectRejected(o, "azimuth_period_s", "0");
  }
  EXPECT_NO_THROW(StaticMotionOptions().Check());
  EXPECT_NO_THROW(XyzMotionOptions().Check());
  EXPECT_NO_THROW(RpyMotionOptions().Check());
  EXPECT_NO_THROW(HalfsphereMotionOptions().Check());
}

}  // namespace
}  // namespace doe::sim
