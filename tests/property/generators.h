// RapidCheck generators for the project's own types. Every generator shrinks towards a simple value
// (zero offsets, identity rotations, short trajectories), so that a failing case comes out small.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <rapidcheck.h>

#include "core/pose.h"
#include "core/trajectory.h"

namespace doe::property {

// A double in [lo, hi] on a grid of `steps` values; shrinks towards lo.
inline rc::Gen<double> Real(double lo, double hi, int steps = 100000) {
  return rc::gen::map(rc::gen::inRange(0, steps + 1), [=](int i) { return lo + (hi - lo) * i / steps; });
}

// A double in [-a, a]; shrinks towards 0 (a magnitude and a sign: RapidCheck's ranges shrink towards
// their lower end).
inline rc::Gen<double> Symmetric(double a, int steps = 100000) {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange(0, steps + 1), rc::gen::arbitrary<bool>()),
                      [=](const std::pair<int, bool>& p) { return (p.second ? -a : a) * p.first / steps; });
}

inline rc::Gen<Eigen::Vector3d> Vector(double a) {
  return rc::gen::apply([](double x, double y, double z) { return Eigen::Vector3d(x, y, z); }, Symmetric(a),
                        Symmetric(a), Symmetric(a));
}

// A rotation from roll, pitch, yaw (degrees, each within +-max_deg); shrinks towards the identity.
inline rc::Gen<Eigen::Matrix3d> Rotation(double max_deg = 180.0) {
  return rc::gen::apply(
      [](double r, double p, double y) {
        const double k = M_PI / 180.0;
        return Eigen::Matrix3d((Eigen::AngleAxisd(y * k, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(p * k, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(r * k, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix());
      },
      Symmetric(max_deg), Symmetric(max_deg), Symmetric(max_deg));
}

// A rigid motion: rotation anywhere, translation within +-max_m per axis.
inline rc::Gen<Pose> RigidMotion(double max_m = 100.0) {
  return rc::gen::apply(
      [](const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
        Pose p = Pose::Identity();
        p.linear() = r;
        p.translation() = t;
        return p;
      },
      Rotation(), Vector(max_m));
}

// What a generated trajectory is made of (kept, so that a counterexample can be described).
struct MotionSpec {
  int poses = 10;            // before dropping
  double start = 0;          // first stamp, seconds
  double dt = 0.033;         // seconds between poses
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();       // m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();        // rad/s (about world axes)
  Eigen::Vector3d wobble = Eigen::Vector3d::Zero();         // m, amplitude of a sine on each axis
  double noise = 0;          // m and rad, per pose
  int drop_every = 0;        // 0 = no gaps; else (3..6) every k-th pose is dropped
  unsigned noise_seed = 1;
};

inline std::ostream& operator<<(std::ostream& os, const MotionSpec& m) {
  return os << "{poses " << m.poses << ", start " << m.start << ", dt " << m.dt << ", velocity "
            << m.velocity.transpose() << ", angular " << m.angular.transpose() << ", wobble " << m.wobble.transpose()
            << ", noise " << m.noise << ", drop every " << m.drop_every << "}";
}

// A smooth camera trajectory with optional noise and gaps (dropped poses), TUM-like stamps.
inline rc::Gen<MotionSpec> Motion() {
  return rc::gen::build<MotionSpec>(
      rc::gen::set(&MotionSpec::poses, rc::gen::inRange(6, 150)),
      rc::gen::set(&MotionSpec::start, rc::gen::map(rc::gen::inRange(0, 2000000), [](int s) { return 1.3e9 + s; })),
      rc::gen::set(&MotionSpec::dt, Real(0.01, 0.1, 900)), rc::gen::set(&MotionSpec::velocity, Vector(1.0)),
      rc::gen::set(&MotionSpec::angular, Vector(1.0)), rc::gen::set(&MotionSpec::wobble, Vector(0.3)),
      rc::gen::set(&MotionSpec::noise, Real(0.0, 0.02, 200)),
      rc::gen::set(&MotionSpec::drop_every, rc::gen::map(rc::gen::inRange(0, 5), [](int k) { return k == 0 ? 0 : k + 2; })),
      rc::gen::set(&MotionSpec::noise_seed, rc::gen::inRange(1u, 1000u)));
}

// The trajectory a spec describes. Stamps are start + i dt for the poses kept.
inline Trajectory MakeTrajectory(const MotionSpec& m) {
  Trajectory t;
  uint64_t state = m.noise_seed;
  const auto uniform = [&] {  // [-1, 1), a 64-bit LCG: deterministic and independent of the library
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 4503599627370496.0 - 1.0;
  };
  for (int i = 0; i < m.poses; ++i) {
    const double s = i * m.dt;
    Eigen::Vector3d p = m.velocity * s;
    for (int a = 0; a < 3; ++a) p[a] += m.wobble[a] * std::sin(1.3 * (a + 1) * s);
    const Eigen::Vector3d w = m.angular * s;
    Pose pose = Pose::Identity();
    pose.linear() = (Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
    pose.translation() = p;
    if (m.noise > 0) {
      const Eigen::Vector3d dn(uniform(), uniform(), uniform()), dr(uniform(), uniform(), uniform());
      pose.translation() += m.noise * dn;
      pose.linear() = pose.linear() * Eigen::AngleAxisd(m.noise * dr.norm(), dr.norm() > 0 ? Eigen::Vector3d(dr.normalized())
                                                                                               : Eigen::Vector3d::UnitZ())
                                          .toRotationMatrix();
    }
    if (m.drop_every > 0 && i % m.drop_every == m.drop_every - 1 && i > 0 && i + 1 < m.poses) continue;
    t.Add(m.start + s, pose);
  }
  return t;
}

// Every pose of `t` moved by world motion `w` (w * pose), stamps shifted by `shift` seconds.
inline Trajectory Transformed(const Trajectory& t, const Pose& w, double shift = 0.0) {
  Trajectory out;
  for (size_t i = 0; i < t.size(); ++i) out.Add(t.stamps[i] + shift, w * t.poses[i]);
  return out;
}

}  // namespace doe::property
