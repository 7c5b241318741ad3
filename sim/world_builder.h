// Turns a parsed scene (scene.h) into what the renderer and the sequence loop use: the World
// (procedural office, extra objects, textures, lights) and the camera motion.
#pragma once

#include <memory>

#include "sim/actors.h"
#include "sim/camera_motion.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace doe::sim {

// Builds the world; instance ids are assigned 1, 2, ... in order (office first, then objects, people,
// movers). People and movers are dynamic objects; when `actors` is given it receives the actors that
// move them (see actors.h). InputError naming the scene file's line for a missing mesh or texture.
World BuildWorld(const SceneDescription& scene, std::vector<std::unique_ptr<Actor>>* actors = nullptr);

// Warnings about a scene that is allowed but probably not meant: a person or mover whose path or place
// lies outside the office's floor (inside or beyond a wall). One message per entity, with its position.
std::vector<std::string> SceneWarnings(const SceneDescription& scene);

// The camera motion the scene asks for (InputError for a replay file with fewer than 2 poses).
std::unique_ptr<CameraMotion> BuildCameraMotion(const SceneDescription& scene);

}  // namespace doe::sim
