// What the rendering properties share: a generated world parsed from its scene text, built with its
// actors (people, movers) and camera motion, staged at a time on a renderer, and the way a failing
// world is left behind (its scene file and the `doe render` command that renders it).
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <rapidcheck.h>

#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/dataset/world_builder.h"
#include "sim/people/person_schedule.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene.h"
#include "tests/property/property.h"
#include "tests/property/scene_generator.h"

namespace doe::property {

// Fails with `message`, leaving the world as a scene file and how to render it.
[[noreturn]] inline void FailWith(const GeneratedScene& scene, const std::string& message,
                                  const std::string& extra = "") {
  const auto file = WriteCounterexample("scene.yaml", scene.Yaml());
  WriteCounterexample("reproduce.sh", std::string(DOE_BINARY) + " render " + file.string() + " -o " +
                                          (file.parent_path() / "dataset").string() + " --force\n" + extra);
  RC_FAIL(message + " (world: " + file.string() + ")");
}

inline sim::SceneDescription Parse(const GeneratedScene& g) {
  return sim::ParseSceneText(g.Yaml(), "generated.yaml", std::filesystem::temp_directory_path());
}

// The world of a generated scene with the actors that move it and its camera motion.
struct StagedWorld {
  sim::SceneDescription scene;
  sim::World world;
  std::vector<std::unique_ptr<sim::Actor>> actors;
  std::unique_ptr<sim::CameraMotion> motion;
};

inline StagedWorld Build(const GeneratedScene& g) {
  StagedWorld w;
  w.scene = Parse(g);
  w.world = sim::BuildWorld(w.scene, &w.actors);
  w.motion = sim::BuildCameraMotion(w.scene);
  return w;
}

// Aims the camera of a generated world at its first person (chest height; else its first mover's
// centre) where it is at time t, so that something moving is in view, stepping the camera back when
// it stands within 0.8 m of it (horizontally); false when the world has neither.
inline bool AimAtFirstActor(GeneratedScene* g, double t) {
  Eigen::Vector3d target;
  if (!g->people.empty()) {
    const sim::SceneDescription scene = Parse(*g);
    const sim::PersonDesc& person = scene.people[0];
    Eigen::Vector2d at = person.position.head<2>();
    if (person.action == sim::PersonAction::kWalk)
      at = sim::PersonSchedule(person).At(t).world_from_person.translation().head<2>();
    target = Eigen::Vector3d(at.x(), at.y(), 0.6 * g->people[0].height);
  } else if (!g->movers.empty()) {
    const GeneratedMover& m = g->movers[0];
    const Eigen::Vector2d along = m.to - m.from;
    const Eigen::Vector2d at = m.from + along.normalized() * std::min(m.speed * t, along.norm());
    target = Eigen::Vector3d(at.x(), at.y(), m.size.z() / 2);
  } else {
    return false;
  }
  if ((target.head<2>() - g->eye.head<2>()).norm() < 0.8) {
    // Too close (small generated inputs put everything at the room's centre): step back 1.2 m from
    // the target towards the room's centre, or along -y from the centre itself, inside the walls.
    Eigen::Vector2d away = -target.head<2>();
    away = away.norm() > 1e-6 ? away.normalized() : Eigen::Vector2d(0, -1);
    Eigen::Vector2d eye = target.head<2>() + 1.2 * away;
    eye.x() = std::clamp(eye.x(), -g->width / 2 + 0.3, g->width / 2 - 0.3);
    eye.y() = std::clamp(eye.y(), -g->depth / 2 + 0.3, g->depth / 2 - 0.3);
    g->eye.head<2>() = eye;
  }
  g->look_at = target;
  return (target.head<2>() - g->eye.head<2>()).norm() >= 0.3;  // LookAt needs a horizontal direction
}

// Stages every actor at time t and makes that state current (the state before becomes "previous").
inline void Stage(StagedWorld& w, sim::Renderer& renderer, double t) {
  for (auto& actor : w.actors) actor->Stage(t, &renderer);
  renderer.AdvanceFrame();
}

}  // namespace doe::property
