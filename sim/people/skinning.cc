#include "sim/people/skinning.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "core/text.h"

namespace doe::sim {

int Skeleton::Find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

void Skeleton::Check() const {
  const size_t n = names.size();
  if (parents.size() != n || rest_local.size() != n || joint_from_model.size() != n)
    throw InputError("skeleton: names, parents, rest poses and inverse bind matrices differ in number");
  std::set<std::string> seen;
  for (size_t i = 0; i < n; ++i) {
    if (parents[i] < -1 || parents[i] >= static_cast<int>(i))
      throw InputError("skeleton: joint '" + names[i] + "' has parent " + std::to_string(parents[i]) +
                       ", which is not an earlier joint");
    if (!seen.insert(names[i]).second) throw InputError("skeleton: joint name '" + names[i] + "' repeats");
  }
}

AffineVector ForwardKinematics(const Skeleton& skeleton, const AffineVector& local) {
  DOE_CHECK(local.size() == skeleton.size(), "one local transform per joint");
  AffineVector global(local.size());
  for (size_t i = 0; i < local.size(); ++i) {
    const int p = skeleton.parents[i];
    global[i] = p < 0 ? local[i] : global[static_cast<size_t>(p)] * local[i];
  }
  return global;
}

void SkinnedMesh::Check() const {
  const size_t n = bind.positions.size();
  if (joints.size() != n || weights.size() != n)
    throw InputError("skinned mesh: joints and weights must be given for every vertex");
  skeleton.Check();
  const int joint_count = static_cast<int>(skeleton.size());
  for (size_t v = 0; v < n; ++v) {
    float sum = 0;
    for (int k = 0; k < 4; ++k) {
      if (weights[v][k] == 0) continue;
      if (weights[v][k] < 0 || joints[v][k] < 0 || joints[v][k] >= joint_count)
        throw InputError("skinned mesh: vertex " + std::to_string(v) + " has a bad joint influence");
      sum += weights[v][k];
    }
    if (std::abs(sum - 1.0f) > 1e-3f)
      throw InputError("skinned mesh: weights of vertex " + std::to_string(v) + " sum to " + FormatNumber(sum));
  }
  if (!texture) throw InputError("skinned mesh: no texture");
}

void Skin(const SkinnedMesh& mesh, const AffineVector& model_from_joint, TriangleMesh* out) {
  const size_t joint_count = mesh.skeleton.size();
  DOE_CHECK(model_from_joint.size() == joint_count, "one joint pose per joint");
  // Skinning matrices, as 3x4 blocks for the blend.
  std::vector<Eigen::Matrix<float, 3, 4>> skin(joint_count);
  for (size_t j = 0; j < joint_count; ++j) skin[j] = (model_from_joint[j] * mesh.skeleton.joint_from_model[j]).matrix().topRows<3>();
  const size_t n = mesh.bind.positions.size();
  out->positions.resize(n);
  out->normals.resize(mesh.bind.normals.size());
  const bool has_normals = mesh.bind.normals.size() == n;
  for (size_t v = 0; v < n; ++v) {
    Eigen::Matrix<float, 3, 4> m = Eigen::Matrix<float, 3, 4>::Zero();
    for (int k = 0; k < 4; ++k) {
      const float w = mesh.weights[v][k];
      if (w != 0) m += w * skin[static_cast<size_t>(mesh.joints[v][k])];
    }
    out->positions[v] = m.leftCols<3>() * mesh.bind.positions[v] + m.col(3);
    if (has_normals) out->normals[v] = (m.leftCols<3>() * mesh.bind.normals[v]).normalized();
  }
}

}  // namespace doe::sim
