// What moves in a scene: people (skinned, animated meshes placed on floor paths or at fixed places)
// and movers (rigid objects pushed along floor paths). Each actor owns one dynamic object of the
// World and stages its state for a time t on the renderer.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/pose.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene.h"
#include "sim/world/world.h"

namespace doe::sim {

// A floor path walked at constant speed: a closed loop, or back and forth along the polyline.
class FloorPath {
 public:
  explicit FloorPath(const FloorPathDesc& desc);
  double length() const { return total_; }  // one lap (loop) or one way (back and forth), metres
  // Floor position after walking `distance` metres from the start of the path.
  Eigen::Vector2d Position(double distance) const;
  // Heading (radians, 0 = +x) at that distance: the direction of a centred difference over 0.6 m,
  // which rounds the corners off instead of turning on the spot.
  double Heading(double distance) const;
  // world_from_object at time t for an object walking the path (z = 0 at the floor).
  Pose PoseAt(double t, double height = 0.0) const;

 private:
  Eigen::Vector2d AlongPolyline(double d) const;
  FloorPathDesc desc_;
  std::vector<Eigen::Vector2d> points_;  // closed with the first point again for a loop
  std::vector<double> cumulative_;
  double total_ = 0;
};

class Actor {
 public:
  virtual ~Actor() = default;
  size_t object() const { return object_; }
  // Stages the actor's pose (and deformed vertices) at time t (seconds) on the renderer.
  virtual void Stage(double t, Renderer* renderer) = 0;

 protected:
  size_t object_ = 0;  // index into World::objects
};

// Appends the person's dynamic object (class "person", its bind-pose mesh) to `world` and returns the
// actor that animates it. InputError (with the scene position) for a missing or unskinned model
// file or an unknown clip.
std::unique_ptr<Actor> AddPerson(const PersonDesc& person, World* world);

// The actor that places World::objects[object] (built from pusher.push) ahead of the walking person.
std::unique_ptr<Actor> MakePushedActor(size_t object, const PersonDesc& pusher);

// The actor that pushes World::objects[object] (already built from mover.object) along its path.
std::unique_ptr<Actor> MakeMoverActor(size_t object, const MoverDesc& mover);

}  // namespace doe::sim
