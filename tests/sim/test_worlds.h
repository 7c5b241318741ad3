// Small analytic worlds for the renderer tests: quads and single-surface objects.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sim/world/world.h"

namespace doe::sim::test_worlds {

// Two triangles spanning origin, origin + a, origin + a + b, origin + b, with normals and uvs from 0
// to `uv_extent` (the texture repeats that often along each side); grey unless a texture is given.
inline Surface Quad(const Eigen::Vector3f& origin, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                    std::shared_ptr<const Texture> texture = Texture::Constant({0.5f, 0.5f, 0.5f}),
                    float uv_extent = 1.0f) {
  Surface s;
  s.mesh.positions = {origin, origin + a, origin + a + b, origin + b};
  const Eigen::Vector3f n = a.cross(b).normalized();
  s.mesh.normals = {n, n, n, n};
  s.mesh.uvs = {{0, 0}, {uv_extent, 0}, {uv_extent, uv_extent}, {0, uv_extent}};
  s.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.texture = std::move(texture);
  return s;
}

inline Object Single(const std::string& name, uint16_t id, std::vector<Surface> surfaces) {
  Object o;
  o.name = name;
  o.class_name = name;
  o.instance_id = id;
  o.surfaces = std::move(surfaces);
  return o;
}

// A static wall at y = 4 and, in front of it at y = 2, a dynamic 1 x 1 m square (object 1, instance 2;
// x in [-0.5, 0.5], z in [0.5, 1.5]) whose left half is hidden behind a static pillar x in [-0.5, 0]
// at y = 1, for a camera at (0, 0, 1) looking along +y.
inline World SquareBehindPillar() {
  World world;
  world.objects.push_back(Single("wall", 1, {Quad({-50, 4, -50}, {100, 0, 0}, {0, 0, 100})}));
  Object square = Single("square", 2, {Quad({-0.5f, 2, 0.5f}, {1, 0, 0}, {0, 0, 1})});
  square.dynamic = true;
  world.objects.push_back(square);
  world.objects.push_back(Single("pillar", 3, {Quad({-0.5f, 1, -10}, {0.5f, 0, 0}, {0, 0, 20})}));
  return world;
}

}  // namespace doe::sim::test_worlds
