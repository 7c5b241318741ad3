// Camera motions: world_from_camera as a function of time, for the renderer to sample at the frame
// stamps. The generators mirror the four TUM RGB-D fr3 motion classes (static, xyz, rpy, halfsphere),
// plus key-framed waypoints and the replay of a recorded trajectory.
//
// Frames: world z up, floor at z = 0; camera frame as OpenCV (x right, y down, z forward along the
// optical axis). t is in seconds since the sequence start. Every generator is deterministic: the same
// options (and seed) give bit-identical poses on one machine. The generators are C1 or smoother in t;
// replay interpolates linearly between recorded stamps, as the recording itself does.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/pose.h"
#include "core/trajectory.h"

namespace doe::sim {

class CameraMotion {
 public:
  virtual ~CameraMotion();
  // The camera pose at t seconds since the sequence start (any t; before the start and after the end
  // of a finite motion the pose is held).
  virtual Pose WorldFromCamera(double t) const = 0;
  // The length of a motion that has one (waypoints, replay: their time span, seconds); nullopt for the
  // generators, which run for as long as they are sampled.
  virtual std::optional<double> NaturalDuration() const;
};

// world_from_camera of an OpenCV camera at `eye` looking at `target`: its rotation's columns are
// right = normalize(forward x up), down = forward x right and forward = normalize(target - eye).
// InputError if eye == target or the viewing direction is parallel to `up`.
Pose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
            const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// The anchor the static, xyz and rpy generators use by default: a camera 1.5 m above the world origin
// looking along +x at (2.5, 0, 1.0), a desk-height point 2.5 m ahead (a TUM fr3-like set-up).
Pose DefaultAnchor();

// Small smooth shake of a hand-held camera: along and about each camera axis, a sum of
// `sinusoids_per_axis` sinusoids with seeded frequencies in [min_frequency_hz, max_frequency_hz],
// phases and weights. The weights of one axis sum to 1, so the offset along (angle about) each axis
// never exceeds translation_m (rotation_deg).
struct JitterOptions {
  // Largest position offset along each camera axis, metres (>= 0; 0 = none).
  double translation_m = 0.0;
  // Largest rotation about each camera axis, degrees (>= 0; 0 = none).
  double rotation_deg = 0.0;
  // Lowest sinusoid frequency, Hz (> 0).
  double min_frequency_hz = 0.2;
  // Highest sinusoid frequency, Hz (>= min_frequency_hz).
  double max_frequency_hz = 2.0;
  // Sinusoids summed per axis (1 .. 16).
  int sinusoids_per_axis = 3;
  // Seed of the frequencies, phases and weights.
  uint64_t seed = 1;

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// "static" (TUM fr3 *_static): a hand-held camera held still at the anchor, with jitter.
struct StaticMotionOptions {
  // world_from_camera around which the camera shakes.
  Pose anchor = DefaultAnchor();
  // The shake: by default about 5 mm and 0.3 degrees per axis.
  JitterOptions jitter{.translation_m = 0.005, .rotation_deg = 0.3};

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// "xyz" (TUM fr3 *_xyz): the camera translates along its own x, then y, then z axis, each for a third
// of `period_s`, in a smooth back-and-forth (anchor -> +amplitude -> -amplitude -> anchor, zero velocity
// and acceleration at the hand-overs); orientation stays at the anchor's, up to the jitter.
struct XyzMotionOptions {
  // world_from_camera at rest (the centre of the motion).
  Pose anchor = DefaultAnchor();
  // Peak offset from the anchor along the camera's x, y, z axes, metres (>= 0, not all 0).
  Eigen::Vector3d amplitude_m{0.25, 0.15, 0.25};
  // Duration of one x-y-z cycle, seconds (> 0).
  double period_s = 12.0;
  // Shake on top of the motion: by default 0.3 degrees of rotation, no translation.
  JitterOptions jitter{.translation_m = 0.0, .rotation_deg = 0.3};

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// "rpy" (TUM fr3 *_rpy): the camera rotates about its own axes - roll (about z, the optical axis), then
// pitch (about x), then yaw (about y) - each for a third of `period_s`, with the same smooth
// back-and-forth profile as xyz; its position stays at the anchor's (unless the jitter translates).
struct RpyMotionOptions {
  // world_from_camera at rest.
  Pose anchor = DefaultAnchor();
  // Peak angle of the roll (about camera z), degrees (0 .. 90).
  double roll_deg = 15.0;
  // Peak angle of the pitch (about camera x), degrees (0 .. 90).
  double pitch_deg = 15.0;
  // Peak angle of the yaw (about camera y), degrees (0 .. 90).
  double yaw_deg = 20.0;
  // Duration of one roll-pitch-yaw cycle, seconds (> 0).
  double period_s = 9.0;
  // Shake on top of the motion: none by default, so that the position is exactly the anchor's.
  JitterOptions jitter;

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// "halfsphere" (TUM fr3 *_halfsphere): the camera moves on a sphere around `centre`, on the half that
// faces `target`, always looking at `target` (with world z as up: no roll). With a = the unit vector
// from the centre to the target, e_h = normalize(z x a) and e_v = a x e_h, the camera sits at
//   centre + radius * (cos(el) (cos(az) a + sin(az) e_h) + sin(el) e_v),
//   az(t) = azimuth_deg * sin(2 pi t / azimuth_period_s), el(t) = elevation_deg * sin(2 pi t /
//   elevation_period_s).
// Check() requires the target to be farther from the centre horizontally than the radius, which keeps
// the viewing direction away from vertical (the singular look-at) everywhere on the sphere.
struct HalfsphereMotionOptions {
  // Centre of the sphere, world frame, metres.
  Eigen::Vector3d centre{0.0, 0.0, 1.5};
  // Radius of the sphere, metres (> 0; TUM: about 1 m diameter).
  double radius_m = 0.5;
  // Point the camera looks at, world frame (horizontal distance to the centre > radius).
  Eigen::Vector3d target{2.5, 0.0, 1.0};
  // Peak azimuth (sideways) angle on the sphere, degrees (0 .. 90).
  double azimuth_deg = 60.0;
  // Period of the azimuth sweep, seconds (> 0).
  double azimuth_period_s = 15.0;
  // Peak elevation (up/down) angle on the sphere, degrees (0 .. 90).
  double elevation_deg = 35.0;
  // Period of the elevation sweep, seconds (> 0).
  double elevation_period_s = 10.0;

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// One key of a waypoint motion.
struct Waypoint {
  // Time of the key, seconds (any origin: the motion starts at the first key).
  double time = 0.0;
  // Camera pose at that time.
  Pose world_from_camera = Pose::Identity();
};

// Key-framed motion through waypoints. Positions follow a cubic Hermite spline with Catmull-Rom
// velocities ((p[i+1] - p[i-1]) / (t[i+1] - t[i-1])) and zero velocity at the first and last key;
// rotations follow the same construction on SO(3): within a segment, R(t) = R[i] Exp(phi(t)) with phi
// a cubic Hermite curve from 0 to Log(R[i]^T R[i+1]) whose end derivatives match Catmull-Rom angular
// velocities. Both are C1 in t (slerp would stop being C1 at every key); every key is met exactly.
struct WaypointMotionOptions {
  // At least 2 keys with finite, strictly increasing times and rigid poses.
  std::vector<Waypoint> keys;

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// Replay of a recorded trajectory (e.g. TUM's groundtruth.txt) re-anchored into the scene:
//   world_from_camera(t) = anchor * T(t0)^-1 * T(t0 + t),
// with t0 the first stamp and T interpolated between stamps (lerp + slerp), held before the first and
// after the last stamp.
struct ReplayMotionOptions {
  // The recording: at least 2 poses with finite, strictly increasing stamps.
  Trajectory trajectory;
  // Where the first recorded pose is placed in the world (the motion starts exactly here).
  Pose anchor = DefaultAnchor();
  // Where the recording came from, for messages (e.g. its path).
  std::string source = "trajectory";

  // Throws InputError naming the first bad field and its value.
  void Check() const;
};

// Factories: each calls options.Check() (InputError on a bad value) and returns the motion.
// The static generator (TUM *_static).
std::unique_ptr<CameraMotion> MakeStaticMotion(const StaticMotionOptions& options);
// The xyz generator (TUM *_xyz).
std::unique_ptr<CameraMotion> MakeXyzMotion(const XyzMotionOptions& options);
// The rpy generator (TUM *_rpy).
std::unique_ptr<CameraMotion> MakeRpyMotion(const RpyMotionOptions& options);
// The halfsphere generator (TUM *_halfsphere).
std::unique_ptr<CameraMotion> MakeHalfsphereMotion(const HalfsphereMotionOptions& options);
// Key-framed motion; NaturalDuration = last key time - first key time.
std::unique_ptr<CameraMotion> MakeWaypointMotion(const WaypointMotionOptions& options);
// Replay of a recording; NaturalDuration = last stamp - first stamp.
std::unique_ptr<CameraMotion> MakeReplayMotion(const ReplayMotionOptions& options);

}  // namespace doe::sim
