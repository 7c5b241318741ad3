#include "sim/world_builder.h"

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/trajectory.h"

namespace doe::sim {

namespace {

// Rethrows an InputError with the scene file's position of the entity in front.
template <typename F>
auto At(const SourceLocation& location, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(location.where + ": " + e.what());
  }
}

}  // namespace

std::unique_ptr<CameraMotion> BuildCameraMotion(const SceneDescription& scene) {
  const MotionDesc& m = scene.motion;
  return At(m.location, [&]() -> std::unique_ptr<CameraMotion> {
    const std::string& type = m.type;
    if (type == "halfsphere") {
      HalfsphereMotionOptions o;
      o.centre = m.center;
      o.radius_m = m.radius;
      o.target = m.target;
      o.azimuth_deg = m.azimuth_deg;
      o.elevation_deg = m.elevation_deg;
      o.azimuth_period_s = m.period;
      o.elevation_period_s = m.period * 2.0 / 3.0;
      return MakeHalfsphereMotion(o);
    }
    if (type == "waypoints") {
      WaypointMotionOptions o;
      for (const auto& w : m.waypoints) o.keys.push_back({w.time, LookAt(w.eye, w.look_at)});
      return MakeWaypointMotion(o);
    }
    const Pose anchor = LookAt(m.eye, m.look_at);
    if (type == "static") {
      StaticMotionOptions o;
      o.anchor = anchor;
      o.jitter.translation_m = m.jitter_m;
      o.jitter.rotation_deg = m.jitter_deg;
      o.jitter.seed = m.seed;
      return MakeStaticMotion(o);
    }
    if (type == "xyz") {
      XyzMotionOptions o;
      o.anchor = anchor;
      o.amplitude_m = m.amplitude_m;
      o.period_s = m.period;
      o.jitter.seed = m.seed;
      return MakeXyzMotion(o);
    }
    if (type == "rpy") {
      RpyMotionOptions o;
      o.anchor = anchor;
      o.roll_deg = m.amplitude_deg.x();
      o.pitch_deg = m.amplitude_deg.y();
      o.yaw_deg = m.amplitude_deg.z();
      o.period_s = m.period;
      o.jitter.seed = m.seed;
      return MakeRpyMotion(o);
    }
    if (type == "replay") {
      ReplayMotionOptions o;
      TrajectoryFile file = ReadTumTrajectory(m.replay_file);
      o.trajectory = std::move(file.trajectory);
      o.anchor = anchor;
      o.source = m.replay_file.string();
      return MakeReplayMotion(o);
    }
    throw InputError("unknown motion type '" + type + "'");
  });
}

}  // namespace doe::sim
