#include "sim/people/person_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace doe::sim {

namespace {

constexpr double kDegrees = std::numbers::pi / 180.0;

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Distance covered after x seconds by a walker who accelerates uniformly to speed 1 over `ramp`
// seconds: the integral of min(x / ramp, 1).
double Ramped(double x, double ramp) {
  if (x <= 0) return 0;
  if (x < ramp) return x * x / (2.0 * ramp);
  return x - 0.5 * ramp;
}

double WrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

PersonSchedule::PersonSchedule(const PersonDesc& desc) : desc_(desc), path_(desc.path) {
  DOE_CHECK(desc.action == PersonAction::kWalk || (desc.action == PersonAction::kSit && desc.stand_up),
            "a person schedule is for a walk or a sit with stand_up");
  walk_start_ = desc.action == PersonAction::kWalk ? desc.begin : *desc.stand_up + kStandUp + kTurn;
  walk_time_ = std::numeric_limits<double>::infinity();
  if (desc.once) {
    // One lap of a loop, or to the far end of a back-and-forth path.
    const double remaining = desc.path.loop ? path_.length() : std::max(0.0, path_.length() - desc.path.start);
    walk_time_ = remaining / desc.path.speed;
  }
  walk_end_ = walk_start_ + walk_time_ + kRamp;
}

double PersonSchedule::Walked(double t) const {
  const double tau = t - walk_start_;
  const double ramped = Ramped(tau, kRamp) - (std::isinf(walk_time_) ? 0.0 : Ramped(tau - walk_time_, kRamp));
  return desc_.path.speed * ramped;
}

PersonPhase PersonSchedule::At(double t) const {
  PersonPhase phase;
  phase.walked = Walked(t);
  const double tau = t - walk_start_;
  phase.walk = std::clamp(tau / kRamp, 0.0, 1.0);
  if (!std::isinf(walk_time_)) phase.walk -= std::clamp((tau - walk_time_) / kRamp, 0.0, 1.0);

  double distance = desc_.path.start + phase.walked;
  // At the far end of a path walked once, the heading is the last stretch's (FloorPath::Heading
  // would look back along the way the walk would return).
  if (desc_.once && !desc_.path.loop) distance = std::min(distance, path_.length() - 0.3);
  double heading = path_.Heading(distance);
  if (desc_.action == PersonAction::kSit) {
    const double stand_up = *desc_.stand_up;
    phase.sit = 1.0 - Smoothstep((t - stand_up) / kStandUp);
    const double seat = desc_.yaw_deg * kDegrees;
    const double turned = Smoothstep((t - stand_up - kStandUp) / kTurn);
    if (t < walk_start_) heading = seat + turned * WrapAngle(heading - seat);
  }
  const Eigen::Vector2d at = path_.Position(desc_.path.start + phase.walked);
  phase.world_from_person.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  phase.world_from_person.translation() = Eigen::Vector3d(at.x(), at.y(), 0.0);
  return phase;
}

}  // namespace doe::sim
