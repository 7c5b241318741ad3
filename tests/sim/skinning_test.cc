#include "sim/people/skinning.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace doe::sim {
namespace {

// A bar along x from 0 to 2 with two joints: the root at 0 and an "elbow" at 1. Vertices left of the
// elbow follow the root, right of it the elbow; the one at the elbow is split half and half.
SkinnedMesh Bar() {
  SkinnedMesh m;
  for (int i = 0; i <= 4; ++i) {
    m.bind.positions.emplace_back(0.5f * i, 0.0f, 0.0f);
    m.bind.normals.emplace_back(0.0f, 0.0f, 1.0f);
    m.bind.uvs.emplace_back(0.0f, 0.0f);
    const bool right = i > 2;
    m.joints.emplace_back(right ? 1 : 0, 1, 0, 0);
    m.weights.emplace_back(i == 2 ? Eigen::Vector4f(0.5f, 0.5f, 0, 0)
                                  : (right ? Eigen::Vector4f(1, 0, 0, 0) : Eigen::Vector4f(1, 0, 0, 0)));
  }
  m.bind.triangles = {{0, 1, 2}, {2, 3, 4}};
  m.skeleton.names = {"root", "elbow"};
  m.skeleton.parents = {-1, 0};
  Affine elbow = Affine::Identity();
  elbow.translation() = Eigen::Vector3f(1, 0, 0);
  m.skeleton.rest_local = {Affine::Identity(), elbow};
  m.skeleton.joint_from_model = {Affine::Identity(), elbow.inverse()};
  m.texture = Texture::Constant({1, 1, 1});
  return m;
}

TEST(Skinning, BindPoseReproducesTheRestMesh) {
  const SkinnedMesh m = Bar();
  ASSERT_NO_THROW(m.Check());
  TriangleMesh out;
  Skin(m, ForwardKinematics(m.skeleton, m.skeleton.rest_local), &out);
  for (size_t v = 0; v < m.bind.positions.size(); ++v)
    EXPECT_LT((out.positions[v] - m.bind.positions[v]).norm(), 1e-6f) << v;
}

TEST(Skinning, RotatingOneJointMovesOnlyItsVertices) {
  const SkinnedMesh m = Bar();
  AffineVector local = m.skeleton.rest_local;
  local[1].rotate(Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()));
  TriangleMesh out;
  Skin(m, ForwardKinematics(m.skeleton, local), &out);
  EXPECT_LT((out.positions[0] - m.bind.positions[0]).norm(), 1e-6f);
  EXPECT_LT((out.positions[1] - m.bind.positions[1]).norm(), 1e-6f);
  // The elbow vertex itself sits on the joint: it does not move.
  EXPECT_LT((out.positions[2] - m.bind.positions[2]).norm(), 1e-6f);
  // Vertices right of the elbow turn 90 degrees about it: (1.5, 0) -> (1, 0.5), (2, 0) -> (1, 1).
  EXPECT_LT((out.positions[3] - Eigen::Vector3f(1, 0.5f, 0)).norm(), 1e-6f);
  EXPECT_LT((out.positions[4] - Eigen::Vector3f(1, 1, 0)).norm(), 1e-6f);
  EXPECT_LT((out.normals[4] - Eigen::Vector3f(0, 0, 1)).norm(), 1e-6f);
}

TEST(Skinning, BadSkinsAreInputErrors) {
  SkinnedMesh m = Bar();
  m.weights[1] = Eigen::Vector4f(0.5f, 0, 0, 0);
  EXPECT_THROW(m.Check(), InputError);
  m = Bar();
  m.joints[0] = Eigen::Vector4i(5, 0, 0, 0);
  EXPECT_THROW(m.Check(), InputError);
  m = Bar();
  m.skeleton.parents = {-1, 1};
  EXPECT_THROW(m.Check(), InputError);
}

}  // namespace
}  // namespace doe::sim
