// Skeletons, skinned meshes and linear blend skinning on the CPU.
//
// A skeleton is a list of joints in topological order (every parent before its children). Each joint
// has a local transform parent_from_joint; forward kinematics composes them into model_from_joint.
// A skinned mesh stores its vertices in the bind pose (the model frame) with up to 4 joint influences
// per vertex; skinning a vertex v gives sum_k w_k * model_from_joint[j_k] * joint_from_model_bind[j_k] * v.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/world/mesh.h"
#include "sim/world/texture.h"

namespace doe::sim {

using Affine = Eigen::Affine3f;
using AffineVector = std::vector<Affine, Eigen::aligned_allocator<Affine>>;

struct Skeleton {
  std::vector<std::string> names;   // unique joint names
  std::vector<int> parents;         // parent index, -1 for a root; parents[i] < i
  AffineVector rest_local;          // parent_from_joint in the rest (bind) pose
  AffineVector joint_from_model;    // inverse bind matrices: joint frame from model frame at bind time

  size_t size() const { return names.size(); }
  int Find(const std::string& name) const;  // index or -1
  // Throws InputError if the arrays disagree in size, a parent is out of order, or names repeat.
  void Check() const;
};

// model_from_joint for every joint from parent_from_joint (`local`, one per joint).
AffineVector ForwardKinematics(const Skeleton& skeleton, const AffineVector& local);

struct SkinnedMesh {
  TriangleMesh bind;                       // vertices, normals, uvs in the model frame, bind pose
  std::vector<Eigen::Vector4i> joints;     // per vertex: up to 4 joint indices (unused slots: weight 0)
  std::vector<Eigen::Vector4f> weights;    // per vertex: weights summing to 1
  Skeleton skeleton;
  std::shared_ptr<const Texture> texture;  // albedo
  // Throws InputError if per-vertex arrays disagree, an index is out of range or weights do not sum to 1.
  void Check() const;
};

// A source of joint poses over time: an animation clip of a model file, or a procedural motion.
class Animation {
 public:
  virtual ~Animation() = default;
  // parent_from_joint for every joint of the skeleton it was made for, at t seconds.
  virtual void LocalPose(double t, AffineVector* local) const = 0;
  // Length of one cycle or of the clip, seconds (0 for a motion without a natural length).
  virtual double Duration() const = 0;
};

// Linear blend skinning (normals blended with the same matrices, then normalised): writes the deformed positions and normals (model frame) for the joint
// poses `model_from_joint` into `out` (positions/normals resized; uvs and triangles untouched).
void Skin(const SkinnedMesh& mesh, const AffineVector& model_from_joint, TriangleMesh* out);

}  // namespace doe::sim
