#include "sim/dataset/camera_motion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"
#include "core/random.h"
#include "core/text.h"

namespace doe::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;

std::string Vec(const Eigen::Vector3d& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + ")";
}

[[noreturn]] void Fail(const std::string& what, const std::string& message) {
  throw InputError(what + ": " + message);
}

void CheckFinite(const std::string& what, const char* field, double value) {
  if (!std::isfinite(value)) Fail(what, std::string(field) + " must be finite, got " + FormatNumber(value));
}

void CheckPositive(const std::string& what, const char* field, double value) {
  if (!(std::isfinite(value) && value > 0.0))
    Fail(what, std::string(field) + " must be > 0, got " + FormatNumber(value));
}

void CheckRange(const std::string& what, const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))  // also rejects NaN
    Fail(what, std::string(field) + " must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "], got " + FormatNumber(value));
}

// A rigid pose: finite, orthonormal rotation with determinant +1, bottom row (0 0 0 1).
void CheckRigid(const std::string& what, const char* field, const Pose& pose) {
  const Eigen::Matrix4d& m = pose.matrix();
  if (!m.allFinite()) Fail(what, std::string(field) + " is not finite");
  const Eigen::Matrix3d r = pose.linear();
  const double orthonormality = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (orthonormality > 1e-6 || r.determinant() < 0.0 || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    Fail(what, std::string(field) + " is not a rigid pose (rotation off orthonormal by " +
                   FormatNumber(orthonormality) + ", determinant " + FormatNumber(r.determinant()) + ")");
}

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

Eigen::Vector3d LogSo3(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

// Inverse of the right Jacobian of SO(3): maps a body angular velocity at Exp(phi) to d(phi)/dt.
Eigen::Matrix3d InverseRightJacobian(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d hat = Hat(phi);
  double c = 1.0 / 12.0;  // limit for small angles
  if (angle > 1e-5) {
    const double half = 0.5 * angle;
    c = 1.0 / (angle * angle) - std::cos(half) / (2.0 * angle * std::sin(half));
  }
  return Eigen::Matrix3d::Identity() + 0.5 * hat + c * hat * hat;
}

Pose FromRotationTranslation(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Pose pose = Pose::Identity();
  pose.linear() = rotation;
  pose.translation() = translation;
  return pose;
}

// The xyz / rpy profile over one segment, u in [0, 1]: 0 -> +1 -> -1 -> 0, with zero first and second
// derivatives at both ends. g(u) = c sin(th) (1 - cos(th)) / 2, th = 2 pi u; its extremes are at
// th = 2 pi / 3 and 4 pi / 3 with |sin(th) (1 - cos(th)) / 2| = 3 sqrt(3) / 8, hence c.
double BackAndForth(double u) {
  const double c = 8.0 / (3.0 * std::sqrt(3.0));
  const double th = 2.0 * kPi * u;
  return c * std::sin(th) * (1.0 - std::cos(th)) * 0.5;
}

// Splits t into one of three equal segments of a period: (segment index, position u in [0, 1)).
std::pair<int, double> SegmentOf(double t, double period) {
  const double cycles = t / period;
  const double phase = 3.0 * (cycles - std::floor(cycles));  // [0, 3]
  const int segment = std::clamp(static_cast<int>(std::floor(phase)), 0, 2);
  return {segment, std::clamp(phase - segment, 0.0, 1.0)};
}

// The seeded shake of JitterOptions, as a camera_from_shaken pose.
class Jitter {
 public:
  explicit Jitter(const JitterOptions& options)
      : translation_m_(options.translation_m), rotation_rad_(options.rotation_deg * kDegToRad) {
    SplitMix64 rng(options.seed);
    const double span = options.max_frequency_hz - options.min_frequency_hz;
    for (auto& axis : waves_) {
      double total = 0.0;
      for (int i = 0; i < options.sinusoids_per_axis; ++i) {
        Wave w;
        w.weight = 0.5 + 0.5 * rng.Uniform();
        w.omega = 2.0 * kPi * (options.min_frequency_hz + span * rng.Uniform());
        w.phase = 2.0 * kPi * rng.Uniform();
        total += w.weight;
        axis.push_back(w);
      }
      for (Wave& w : axis) w.weight /= total;
    }
  }

  Pose At(double t) const {
    if (translation_m_ == 0.0 && rotation_rad_ == 0.0) return Pose::Identity();
    Eigen::Vector3d offset = Eigen::Vector3d::Zero(), angles = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      if (translation_m_ != 0.0) offset[k] = translation_m_ * Sum(waves_[k], t);
      if (rotation_rad_ != 0.0) angles[k] = rotation_rad_ * Sum(waves_[3 + k], t);
    }
    return FromRotationTranslation(ExpSo3(angles), offset);
  }

 private:
  struct Wave {
    double weight = 0, omega = 0, phase = 0;
  };
  static double Sum(const std::vector<Wave>& waves, double t) {
    double s = 0.0;
    for (const Wave& w : waves) s += w.weight * std::sin(w.omega * t + w.phase);
    return s;
  }

  double translation_m_;
  double rotation_rad_;
  std::array<std::vector<Wave>, 6> waves_;  // x, y, z translation; x, y, z rotation
};

class StaticMotion final : public CameraMotion {
 public:
  explicit StaticMotion(const StaticMotionOptions& o) : anchor_(o.anchor), jitter_(o.jitter) {}
  Pose WorldFromCamera(double t) const override { return anchor_ * jitter_.At(t); }

 private:
  Pose anchor_;
  Jitter jitter_;
};

class XyzMotion final : public CameraMotion {
 public:
  explicit XyzMotion(const XyzMotionOptions& o) : options_(o), jitter_(o.jitter) {}
  Pose WorldFromCamera(double t) const override {
    const auto [axis, u] = SegmentOf(t, options_.period_s);
    Pose offset = Pose::Identity();
    offset.translation()[axis] = options_.amplitude_m[axis] * BackAndForth(u);
    return options_.anchor * offset * jitter_.At(t);
  }

 private:
  XyzMotionOptions options_;
  Jitter jitter_;
};

class RpyMotion final : public CameraMotion {
 public:
  explicit RpyMotion(const RpyMotionOptions& o) : options_(o), jitter_(o.jitter) {}
  Pose WorldFromCamera(double t) const override {
    const auto [segment, u] = SegmentOf(t, options_.period_s);
    // Roll about the optical axis z, pitch about x, yaw about y.
    static constexpr int kAxis[3] = {2, 0, 1};
    const double peak_deg[3] = {options_.roll_deg, options_.pitch_deg, options_.yaw_deg};
    Eigen::Vector3d phi = Eigen::Vector3d::Zero();
    phi[kAxis[segment]] = peak_deg[segment] * kDegToRad * BackAndForth(u);
    return options_.anchor * FromRotationTranslation(ExpSo3(phi), Eigen::Vector3d::Zero()) * jitter_.At(t);
  }

 private:
  RpyMotionOptions options_;
  Jitter jitter_;
};

class HalfsphereMotion final : public CameraMotion {
 public:
  explicit HalfsphereMotion(const HalfsphereMotionOptions& o) : options_(o) {
    pole_ = (o.target - o.centre).normalized();
    side_ = Eigen::Vector3d::UnitZ().cross(pole_).normalized();
    up_ = pole_.cross(side_);
  }
  Pose WorldFromCamera(double t) const override {
    const double az = options_.azimuth_deg * kDegToRad * std::sin(2.0 * kPi * t / options_.azimuth_period_s);
    const double el =
        options_.elevation_deg * kDegToRad * std::sin(2.0 * kPi * t / options_.elevation_period_s);
    const Eigen::Vector3d direction =
        std::cos(el) * (std::cos(az) * pole_ + std::sin(az) * side_) + std::sin(el) * up_;
    return LookAt(options_.centre + options_.radius_m * direction, options_.target);
  }

 private:
  HalfsphereMotionOptions options_;
  Eigen::Vector3d pole_, side_, up_;  // a, e_h, e_v of the header
};

class WaypointMotion final : public CameraMotion {
 public:
  explicit WaypointMotion(const WaypointMotionOptions& o) {
    const size_t n = o.keys.size();
    for (const Waypoint& k : o.keys) {
      times_.push_back(k.time - o.keys.front().time);
      positions_.push_back(k.world_from_camera.translation());
      rotations_.push_back(k.world_from_camera.linear());
    }
    // Segment rotation vectors (body frame of the segment's start key).
    for (size_t i = 0; i + 1 < n; ++i)
      steps_.push_back(LogSo3(rotations_[i].transpose() * rotations_[i + 1]));
    // Catmull-Rom velocities; zero at the ends.
    velocities_.assign(n, Eigen::Vector3d::Zero());
    angular_velocities_.assign(n, Eigen::Vector3d::Zero());
    for (size_t i = 1; i + 1 < n; ++i) {
      const double span = times_[i + 1] - times_[i - 1];
      velocities_[i] = (positions_[i + 1] - positions_[i - 1]) / span;
      angular_velocities_[i] = (steps_[i - 1] + steps_[i]) / span;
    }
    // d(phi)/dt at the end of each segment that gives the next key's angular velocity.
    for (size_t i = 0; i + 1 < n; ++i)
      end_rates_.push_back(InverseRightJacobian(steps_[i]) * angular_velocities_[i + 1]);
  }

  Pose WorldFromCamera(double t) const override {
    if (!(t > 0.0)) return FromRotationTranslation(rotations_.front(), positions_.front());
    if (t >= times_.back()) return FromRotationTranslation(rotations_.back(), positions_.back());
    const size_t i =
        static_cast<size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    const double dt = times_[i + 1] - times_[i];
    const double s = (t - times_[i]) / dt;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    const Eigen::Vector3d p = h00 * positions_[i] + h10 * dt * velocities_[i] + h01 * positions_[i + 1] +
                              h11 * dt * velocities_[i + 1];
    const Eigen::Vector3d phi =
        h10 * dt * angular_velocities_[i] + h01 * steps_[i] + h11 * dt * end_rates_[i];
    return FromRotationTranslation(rotations_[i] * ExpSo3(phi), p);
  }

  std::optional<double> NaturalDuration() const override { return times_.back(); }

 private:
  std::vector<double> times_;  // relative to the first key
  std::vector<Eigen::Vector3d> positions_, velocities_, steps_, angular_velocities_, end_rates_;
  std::vector<Eigen::Matrix3d> rotations_;
};

class ReplayMotion final : public CameraMotion {
 public:
  explicit ReplayMotion(const ReplayMotionOptions& o) : anchor_(o.anchor) {
    const Trajectory& tr = o.trajectory;
    const Pose first_inverse = tr.poses.front().inverse(Eigen::Isometry);
    for (size_t i = 0; i < tr.size(); ++i) {
      times_.push_back(tr.stamps[i] - tr.stamps.front());
      relative_.push_back(i == 0 ? Pose::Identity() : Pose(first_inverse * tr.poses[i]));
    }
  }

  Pose WorldFromCamera(double t) const override {
    if (!(t > 0.0)) return anchor_;
    if (t >= times_.back()) return anchor_ * relative_.back();
    const size_t i =
        static_cast<size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    if (t == times_[i]) return anchor_ * relative_[i];
    const double alpha = (t - times_[i]) / (times_[i + 1] - times_[i]);
    return anchor_ * InterpolatePose(relative_[i], relative_[i + 1], alpha);
  }

  std::optional<double> NaturalDuration() const override { return times_.back(); }

 private:
  Pose anchor_;
  std::vector<double> times_;  // relative to the first stamp
  std::vector<Pose, Eigen::aligned_allocator<Pose>> relative_;  // first_from_camera at times_[i]
};

}  // namespace

CameraMotion::~CameraMotion() = default;

std::optional<double> CameraMotion::NaturalDuration() const { return std::nullopt; }

Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  if (!eye.allFinite() || !target.allFinite() || !up.allFinite())
    Fail("LookAt", "eye " + Vec(eye) + ", target " + Vec(target) + " and up " + Vec(up) + " must be finite");
  if (eye == target) Fail("LookAt", "eye and target are the same point " + Vec(eye));
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d side = forward.cross(up);
  if (!(side.norm() > 1e-9 * up.norm()))
    Fail("LookAt", "the viewing direction " + Vec(forward) + " is parallel to up " + Vec(up));
  const Eigen::Vector3d right = side.normalized();
  Eigen::Matrix3d rotation;
  rotation.col(0) = right;
  rotation.col(1) = forward.cross(right);
  rotation.col(2) = forward;
  return FromRotationTranslation(rotation, eye);
}

Pose DefaultAnchor() { return LookAt({0.0, 0.0, 1.5}, {2.5, 0.0, 1.0}); }

void JitterOptions::Check() const {
  const std::string what = "camera jitter";
  CheckRange(what, "translation_m", translation_m, 0.0, 1.0);
  CheckRange(what, "rotation_deg", rotation_deg, 0.0, 45.0);
  CheckPositive(what, "min_frequency_hz", min_frequency_hz);
  CheckFinite(what, "max_frequency_hz", max_frequency_hz);
  if (!(max_frequency_hz >= min_frequency_hz))
    Fail(what, "max_frequency_hz must be >= min_frequency_hz (" + FormatNumber(min_frequency_hz) + "), got " +
                   FormatNumber(max_frequency_hz));
  if (sinusoids_per_axis < 1 || sinusoids_per_axis > 16)
    Fail(what, "sinusoids_per_axis must be in [1, 16], got " + std::to_string(sinusoids_per_axis));
}

void StaticMotionOptions::Check() const {
  CheckRigid("static motion", "anchor", anchor);
  jitter.Check();
}

void XyzMotionOptions::Check() const {
  const std::string what = "xyz motion";
  CheckRigid(what, "anchor", anchor);
  for (int k = 0; k < 3; ++k)
    if (!(std::isfinite(amplitude_m[k]) && amplitude_m[k] >= 0.0))
      Fail(what, "amplitude_m must be finite and >= 0 on every axis, got " + Vec(amplitude_m));
  if (amplitude_m == Eigen::Vector3d::Zero()) Fail(what, "amplitude_m is zero on every axis");
  CheckPositive(what, "period_s", period_s);
  jitter.Check();
}

void RpyMotionOptions::Check() const {
  const std::string what = "rpy motion";
  CheckRigid(what, "anchor", anchor);
  CheckRange(what, "roll_deg", roll_deg, 0.0, 90.0);
  CheckRange(what, "pitch_deg", pitch_deg, 0.0, 90.0);
  CheckRange(what, "yaw_deg", yaw_deg, 0.0, 90.0);
  if (roll_deg == 0.0 && pitch_deg == 0.0 && yaw_deg == 0.0)
    Fail(what, "roll_deg, pitch_deg and yaw_deg are all 0");
  CheckPositive(what, "period_s", period_s);
  jitter.Check();
}

void HalfsphereMotionOptions::Check() const {
  const std::string what = "halfsphere motion";
  if (!centre.allFinite()) Fail(what, "centre must be finite, got " + Vec(centre));
  if (!target.allFinite()) Fail(what, "target must be finite, got " + Vec(target));
  CheckPositive(what, "radius_m", radius_m);
  CheckRange(what, "azimuth_deg", azimuth_deg, 0.0, 90.0);
  CheckPositive(what, "azimuth_period_s", azimuth_period_s);
  CheckRange(what, "elevation_deg", elevation_deg, 0.0, 90.0);
  CheckPositive(what, "elevation_period_s", elevation_period_s);
  // Every viewing direction then has a horizontal component of at least horizontal - radius_m.
  const double horizontal = (target - centre).head<2>().norm();
  if (!(horizontal > radius_m))
    Fail(what, "target " + Vec(target) + " must be farther than radius_m (" + FormatNumber(radius_m) +
                   ") from centre " + Vec(centre) + " horizontally, got " + FormatNumber(horizontal) +
                   " (the camera would look straight up or down)");
}

void WaypointMotionOptions::Check() const {
  const std::string what = "waypoint motion";
  if (keys.size() < 2) Fail(what, "keys must hold at least 2 waypoints, got " + std::to_string(keys.size()));
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string field = "keys[" + std::to_string(i) + "]";
    CheckFinite(what, (field + ".time").c_str(), keys[i].time);
    if (i > 0 && !(keys[i].time > keys[i - 1].time))
      Fail(what, field + ".time must be after the previous key's " + FormatNumber(keys[i - 1].time) + ", got " +
                     FormatNumber(keys[i].time));
    CheckRigid(what, (field + ".world_from_camera").c_str(), keys[i].world_from_camera);
  }
}

void ReplayMotionOptions::Check() const {
  const std::string what = "replay of " + source;
  CheckRigid(what, "anchor", anchor);
  if (trajectory.stamps.size() != trajectory.poses.size())
    Fail(what, "trajectory has " + std::to_string(trajectory.stamps.size()) + " stamps but " +
                   std::to_string(trajectory.poses.size()) + " poses");
  if (trajectory.size() < 2)
    Fail(what, "trajectory must hold at least 2 poses, got " + std::to_string(trajectory.size()));
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const std::string field = "trajectory pose " + std::to_string(i);
    CheckFinite(what, (field + " stamp").c_str(), trajectory.stamps[i]);
    if (i > 0 && !(trajectory.stamps[i] > trajectory.stamps[i - 1]))
      Fail(what, field + ": stamp " + FormatNumber(trajectory.stamps[i]) + " is not after the previous stamp " +
                     FormatNumber(trajectory.stamps[i - 1]));
    CheckRigid(what, field.c_str(), trajectory.poses[i]);
  }
}

std::unique_ptr<CameraMotion> MakeStaticMotion(const StaticMotionOptions& options) {
  options.Check();
  return std::make_unique<StaticMotion>(options);
}

std::unique_ptr<CameraMotion> MakeXyzMotion(const XyzMotionOptions& options) {
  options.Check();
  return std::make_unique<XyzMotion>(options);
}

std::unique_ptr<CameraMotion> MakeRpyMotion(const RpyMotionOptions& options) {
  options.Check();
  return std::make_unique<RpyMotion>(options);
}

std::unique_ptr<CameraMotion> MakeHalfsphereMotion(const HalfsphereMotionOptions& options) {
  options.Check();
  return std::make_unique<HalfsphereMotion>(options);
}

std::unique_ptr<CameraMotion> MakeWaypointMotion(const WaypointMotionOptions& options) {
  options.Check();
  return std::make_unique<WaypointMotion>(options);
}

std::unique_ptr<CameraMotion> MakeReplayMotion(const ReplayMotionOptions& options) {
  options.Check();
  return std::make_unique<ReplayMotion>(options);
}

}  // namespace doe::sim
