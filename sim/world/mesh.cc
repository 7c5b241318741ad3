#include "sim/world/mesh.h"

namespace doe::sim {

void TriangleMesh::Append(const TriangleMesh& other) {
  const int base = static_cast<int>(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

void TriangleMesh::Transform(const Eigen::Matrix3f& rotation, const Eigen::Vector3f& translation, float scale) {
  for (Eigen::Vector3f& p : positions) p = rotation * (scale * p) + translation;
  for (Eigen::Vector3f& n : normals) n = (rotation * n).normalized();
}

}  // namespace doe::sim
