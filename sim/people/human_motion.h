// Procedural motions for the skeleton of MakeProceduralHumanoid (sim/people/humanoid.h): walking in place,
// standing idle (optionally turning), and sitting while talking. Each is an Animation: deterministic
// (seeded), smooth in t, and cheap (LocalPose only writes into the output vector).
//
// The motions need the joints by their humanoid names (pelvis, spine, chest, neck, head, clavicle_*,
// upper_arm_*, forearm_*, hand_*, thigh_*, shin_*, foot_*, toe_*; * = l, r), rest rotations equal to the
// identity, straight vertical legs at rest and the toe joints on the sole (z = 0); a skeleton without
// them is an InputError. Legs are placed by inverse kinematics, so feet stay where they are planted.
#pragma once

#include <cstdint>
#include <memory>

#include "sim/people/skinning.h"

namespace doe::sim {

struct WalkOptions {
  double speed = 1.2;   // walking speed the caller moves the person at along +x (m/s, 0.2..3)
  double stride = 1.4;  // distance covered per full cycle of two steps (m, 0.3..2.5; limited by the legs)
  double arm_swing_deg = 25;     // arm swing forward and back from hanging (degrees, 0..60)
  double stance_fraction = 0.6;  // part of the cycle each foot is on the ground (0.5..0.75)
  double foot_lift = 0.05;       // extra ankle lift at mid-swing (m, 0..0.2)
  double bob = 1.0;  // scale of the pelvis sway and rotations (0..2; the height bob follows the legs)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// Walking in place facing +x: the root does not advance; in the frame that moves at `speed` along +x
// the stance foot is still (heel strike, foot flat, push off about the ball of the foot). Cycle
// duration = stride / speed; the left heel strikes at t = 0 (mod the cycle), the right one half a cycle
// later. Throws InputError when the skeleton lacks a joint or the stride is too long for its legs.
std::unique_ptr<Animation> MakeWalkAnimation(const Skeleton& skeleton, const WalkOptions& options = {});

struct StandOptions {
  double turn_deg_per_s = 0;    // turning in place, counter-clockwise seen from above (deg/s, |.| <= 180)
  double idle_amplitude = 1.0;  // scale of breathing, weight shift, head and arm idling (0..3)
  uint64_t seed = 1;            // phases and rates of the idle motion
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// Standing upright with the arms hanging: breathing, a slow weight shift between the feet (feet stay
// planted), the head looking around. Turning pivots the whole person about the model z axis (the feet
// turn on the spot, no stepping). Duration() is 0 (no natural length).
std::unique_ptr<Animation> MakeStandAnimation(const Skeleton& skeleton, const StandOptions& options = {});

struct SitOptions {
  double seat_height = 0.46;  // height of the seat surface above the floor (m, 0.3..0.7)
  double thigh_clearance =
      0.08;  // height of the hip joints above the seat surface (m, 0..0.2), ~ thigh radius
  double gesture_amplitude = 1.0;  // scale of the hand, forearm and upper-arm gestures (0..3)
  double head_amplitude = 1.0;     // scale of the head's nods and turns (0..3)
  double talk_rate_hz = 0.7;       // typical rate of gestures and nods (Hz, 0.05..5)
  uint64_t seed = 1;               // phases and rates of the gestures
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// Seated on a chair, talking and gesturing; the torso stays almost still (like TUM fr3 sitting_*).
// Placement: the model origin is on the floor; the midpoint of the hip joints is at
// (0, 0, seat_height + thigh_clearance) and the pelvis joint above it (leaning back 5 degrees); the thighs
// point along +x (splayed 6 degrees), horizontal when the lower legs reach the floor, else sloping down
// just enough (up to 30 degrees) for the feet to rest flat on z = 0; on a low seat the feet sit in front
// of the knees. For the default humanoid (1.75 m) the knees are at x = 0.41 m and the buttocks reach
// back to about x = -0.15 m. So: put the model origin on the floor under the seat, 0.15 m in front of
// the seat's back edge, facing the chair's front. Duration() is 0.
std::unique_ptr<Animation> MakeSitAnimation(const Skeleton& skeleton, const SitOptions& options = {});

}  // namespace doe::sim
