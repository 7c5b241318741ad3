// A built-in procedural person: a skeleton of 21 joints and a closed, skinned, textured body mesh,
// for scenes with moving people that need no model files.
//
// Model frame: z up, the feet on z = 0 in the rest pose, the person faces +x, left is +y; metres.
// Rest (bind) pose: an A-pose, standing upright with straight legs, the arms hanging 40 degrees
// out from the body. Every joint's rest rotation is the identity, so each joint's axes are the model
// axes at rest and `joint_from_model` is a pure translation.
//
// Joints (parent first): pelvis (root), spine, chest, neck, head, clavicle_l, upper_arm_l, forearm_l,
// hand_l, clavicle_r, upper_arm_r, forearm_r, hand_r, thigh_l, shin_l, foot_l, toe_l, thigh_r, shin_r,
// foot_r, toe_r. The toe joints sit on the sole (z = 0) under the ball of the foot; the foot joints
// are the ankles.
//
// The body is made of 8 closed surfaces (torso with neck, head, two arms with hands, two legs, two
// shoes), each a swept superellipse with rounded end caps, overlapping at the shoulders, hips, neck
// and ankles the way ball joints do; weights blend smoothly over a few centimetres at the spine,
// elbows, wrists, knees and balls of the feet. Each surface has one uv seam (at its back) where
// vertices are duplicated with the same position: welded by position, every edge is shared by
// exactly two triangles. Clothing (shirt, trousers, belt, socks, shoes), skin, face and hair are
// painted into one texture atlas at about 2.2 mm per texel.
#pragma once

#include <cstdint>

#include "sim/people/skinning.h"

namespace doe::sim {

struct HumanoidOptions {
  double height = 1.75;  // standing height, sole to the top of the head (m, 1.0..2.2)
  double build = 1.0;    // girth multiplier (0.7 slim .. 1.5 heavy)
  uint64_t seed = 1;     // clothing colours and patterns, skin tone, hair colour
  int detail = 2;        // tessellation level 1..4: about 5k, 20k, 45k, 80k triangles
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// The person described by `options` (Check()ed). Deterministic: the same options give identical meshes
// and textures.
SkinnedMesh MakeProceduralHumanoid(const HumanoidOptions& options);

}  // namespace doe::sim
