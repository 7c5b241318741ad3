// Where a procedural person is and which motion they do at time t, when their action changes during
// the sequence: standing at the start of their path until the walk begins (`begin`), stopping at its
// end after walking it once (`once`), and sitting until `stand_up`, then rising, turning towards the
// path and walking away. The schedule is plain kinematics (no skeleton): the person actor blends the
// sit, stand and walk motions' joint poses with the weights it gives, and a pushed object is placed
// relative to the person's floor pose, so it moves exactly while the person walks or turns.
#pragma once

#include "core/pose.h"
#include "sim/people/actors.h"
#include "sim/scene/scene.h"

namespace doe::sim {

struct PersonPhase {
  Pose world_from_person = Pose::Identity();  // on the floor (z = 0), facing +x of the person frame
  double walked = 0;  // metres walked since the walk began (the gait's time is walked / speed)
  double sit = 0;     // weight of the sitting motion, in [0, 1]
  double walk = 0;    // weight of the walking motion, in [0, 1]; standing has 1 - sit - walk
};

class PersonSchedule {
 public:
  static constexpr double kRamp = 0.5;     // seconds from standing to full walking speed, and back
  static constexpr double kStandUp = 1.2;  // seconds from sitting to standing
  static constexpr double kTurn = 0.8;     // seconds to turn from the seat's heading to the path's

  // desc.action is walk (with begin / once) or sit with stand_up (desc.path then starts at the seat).
  explicit PersonSchedule(const PersonDesc& desc);

  PersonPhase At(double t) const;
  double walk_start() const { return walk_start_; }  // time the walk begins, seconds
  // Time the person stands still again at the end of a walk walked once (infinity otherwise).
  double walk_end() const { return walk_end_; }

 private:
  double Walked(double t) const;

  PersonDesc desc_;
  FloorPath path_;
  double walk_start_ = 0;
  double walk_time_ = 0;  // seconds at full speed that the walk lasts (infinity unless once)
  double walk_end_ = 0;
};

}  // namespace doe::sim
