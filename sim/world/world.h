// The built world a renderer draws: objects (textured surfaces, a pose, an instance id) and lights.
// World frame: z up, floor at z = 0 (metres).
// Built from a scene description (scene.h) by the world builder; renderers never see YAML.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/pose.h"
#include "sim/world/mesh.h"
#include "sim/world/texture.h"

namespace doe::sim {

// A part of an object with one texture (a desk's wooden top and its metal legs are two surfaces of
// one object, with one instance id).
struct Surface {
  TriangleMesh mesh;                         // in the object frame
  std::shared_ptr<const Texture> texture;    // albedo; never null
};

struct Object {
  std::string name;                          // unique within the world, e.g. "desk_1"
  std::string class_name;                    // e.g. "desk", "wall", "person", "box"
  uint16_t instance_id = 0;                  // >= 1 once in a World; 0 = background / no hit
  bool dynamic = false;                      // moves during the sequence
  bool movable = false;                      // normally static furniture that moves only while pushed
  std::vector<Surface> surfaces;
  Pose world_from_object = Pose::Identity();

  size_t triangle_count() const {
    size_t n = 0;
    for (const auto& s : surfaces) n += s.mesh.triangle_count();
    return n;
  }
};

struct Light {
  enum class Type { kDirectional, kPoint };
  Type type = Type::kDirectional;
  Eigen::Vector3d direction{0, 1, 0};  // kDirectional: direction the light travels, world frame
  Eigen::Vector3d position{0, 0, 0};   // kPoint: position, world frame
  Eigen::Vector3f color{1, 1, 1};      // intensity per channel
  bool cast_shadows = false;
};

struct World {
  std::vector<Object> objects;
  std::vector<Light> lights;
  Eigen::Vector3f ambient{0.35f, 0.35f, 0.35f};   // ambient intensity per channel
  Eigen::Vector3f background{0.0f, 0.0f, 0.0f};   // colour where no surface is hit

  size_t triangle_count() const {
    size_t n = 0;
    for (const auto& o : objects) n += o.triangle_count();
    return n;
  }
};

}  // namespace doe::sim
