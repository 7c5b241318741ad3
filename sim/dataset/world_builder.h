// Turns a parsed scene (scene.h) into what the renderer and the sequence loop use: the World
// (procedural office, extra objects, textures, lights) and the camera motion.
#pragma once

#include <memory>

#include "sim/dataset/camera_motion.h"
#include "sim/people/actors.h"
#include "sim/scene/scene.h"
#include "sim/world/world.h"

namespace doe::sim {

// Builds the world; instance ids are assigned 1, 2, ... in order (office first, then objects, people,
// movers). People and movers are dynamic objects; when `actors` is given it receives the actors that
// move them (see actors.h). InputError naming the scene file's line for a missing mesh or texture.
World BuildWorld(const SceneDescription& scene, std::vector<std::unique_ptr<Actor>>* actors = nullptr);

// The camera motion the scene asks for (InputError for a replay file with fewer than 2 poses).
std::unique_ptr<CameraMotion> BuildCameraMotion(const SceneDescription& scene);

}  // namespace doe::sim
