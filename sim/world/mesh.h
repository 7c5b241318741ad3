// Triangle meshes as the renderers consume them: positions in the object's own frame, per-vertex
// normals and texture coordinates, 32-bit triangle indices (counter-clockwise = front face).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace doe::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;   // object frame, metres
  std::vector<Eigen::Vector3f> normals;     // unit, one per position (may be empty: flat shading)
  std::vector<Eigen::Vector2f> uvs;         // one per position; texture repeats outside [0, 1]
  std::vector<Eigen::Vector3i> triangles;   // indices into positions

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  // Appends another mesh (indices shifted).
  void Append(const TriangleMesh& other);
  // Applies a rigid transform (and a uniform scale) to positions and normals.
  void Transform(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& translation, float scale = 1.0f);
};

}  // namespace doe::sim
