// What the rendering properties share: a generated world parsed from its scene text, built with its
// actors (people, movers) and camera motion, staged at a time on a renderer, and the way a failing
// world is left behind (its scene file and the `doe render` command that renders it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <rapidcheck.h>

#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/dataset/world_builder.h"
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

// Stages every actor at time t and makes that state current (the state before becomes "previous").
inline void Stage(StagedWorld& w, sim::Renderer& renderer, double t) {
  for (auto& actor : w.actors) actor->Stage(t, &renderer);
  renderer.AdvanceFrame();
}

}  // namespace doe::property
