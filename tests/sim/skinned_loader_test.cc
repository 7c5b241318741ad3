#include "sim/people/skinned_loader.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"

namespace doe::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// Builds a glTF 2.0 file (.gltf + .bin beside it): every Add() is one buffer view with one accessor.
class GltfWriter {
 public:
  template <typename T>
  int Add(const std::vector<T>& values, int component_type, size_t count, const std::string& type,
          const std::string& extra = "") {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    const size_t offset = bin_.size();
    const size_t bytes = values.size() * sizeof(T);
    bin_.resize(offset + bytes);
    std::memcpy(bin_.data() + offset, values.data(), bytes);
    views_ += (views_.empty() ? "" : ",") + std::string("{\"buffer\":0,\"byteOffset\":") +
              std::to_string(offset) + ",\"byteLength\":" + std::to_string(bytes) + "}";
    accessors_ += (accessors_.empty() ? "" : ",") + std::string("{\"bufferView\":") + std::to_string(count_) +
                  ",\"componentType\":" + std::to_string(component_type) + ",\"count\":" +
                  std::to_string(count) + ",\"type\":\"" + type + "\"" + extra + "}";
    return count_++;
  }
  void Write(const fs::path& gltf, const std::string& body) const {
    const fs::path bin = fs::path(gltf).replace_extension(".bin");
    WriteFile(bin, bin_);
    WriteFile(gltf, "{\"asset\":{\"version\":\"2.0\"}," + body + ",\"buffers\":[{\"uri\":\"" +
                        bin.filename().string() + "\",\"byteLength\":" + std::to_string(bin_.size()) +
                        "}],\"bufferViews\":[" + views_ + "],\"accessors\":[" + accessors_ + "]}");
  }

 private:
  std::string bin_, views_, accessors_;
  int count_ = 0;
};

constexpr int kFloat = 5126, kUShort = 5123;

// A bar along x: joint "root" at the origin, joint "arm" at x = 1 (its child). Vertices 0, 1 follow the
// root, 2, 3 the arm, 4 has weights 0.3 + 0.3 (renormalised to 0.5 + 0.5), 5 has no weight (rigid on
// the mesh node). Clip "walk": the root translates (0,0,0) -> (0,0,2) over keys at 0 and 2 s; the arm
// rotates about z by 0, 90, 180 degrees at 0, 1, 2 s. Clip "wave": the arm turns 90 degrees about x in
// 0.5 s. `arm_bind_x` is where the arm was at bind time (its inverse bind matrix); 1 = its rest place.
fs::path WriteBar(const fs::path& folder, float arm_bind_x = 1.0f) {
  GltfWriter w;
  const int positions = w.Add<float>({0, 0, 0, 0, 0.1f, 0, 2, 0, 0, 2, 0.1f, 0, 1, 0.05f, 0, 0, -1, 0},
                                     kFloat, 6, "VEC3", ",\"min\":[0,-1,0],\"max\":[2,0.1,0]");
  const int uvs = w.Add<float>({0.25f, 0.1f, 0, 0, 1, 0, 1, 0, 0.5f, 0, 0, 1}, kFloat, 6, "VEC2");
  const int joints = w.Add<uint16_t>({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0},
                                     kUShort, 6, "VEC4");
  const int weights = w.Add<float>(
      {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.3f, 0.3f, 0, 0, 0, 0, 0, 0}, kFloat, 6, "VEC4");
  const int indices = w.Add<uint16_t>({0, 2, 1, 1, 2, 3, 0, 4, 1, 0, 5, 2}, kUShort, 12, "SCALAR");
  const int inverse_bind = w.Add<float>({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,  // column-major
                                         1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -arm_bind_x, 0, 0, 1},
                                        kFloat, 2, "MAT4");
  const float h = std::sqrt(0.5f);
  const int rot_times = w.Add<float>({0, 1, 2}, kFloat, 3, "SCALAR", ",\"min\":[0],\"max\":[2]");
  const int rot_values = w.Add<float>({0, 0, 0, 1, 0, 0, h, h, 0, 0, 1, 0}, kFloat, 3, "VEC4");  // x y z w
  const int move_times = w.Add<float>({0, 2}, kFloat, 2, "SCALAR", ",\"min\":[0],\"max\":[2]");
  const int move_values = w.Add<float>({0, 0, 0, 0, 0, 2}, kFloat, 2, "VEC3");
  const int wave_times = w.Add<float>({0, 0.5f}, kFloat, 2, "SCALAR", ",\"min\":[0],\"max\":[0.5]");
  const int wave_values = w.Add<float>({0, 0, 0, 1, h, 0, 0, h}, kFloat, 2, "VEC4");
  const auto n = [](int i) { return std::to_string(i); };
  const std::string body =
      "\"scene\":0,\"scenes\":[{\"nodes\":[0,2]}],"
      "\"nodes\":[{\"name\":\"root\",\"children\":[1]},{\"name\":\"arm\",\"translation\":[1,0,0]},"
      "{\"name\":\"bar\",\"mesh\":0,\"skin\":0}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + n(positions) +
      ",\"TEXCOORD_0\":" + n(uvs) + ",\"JOINTS_0\":" +
      n(joints) + ",\"WEIGHTS_0\":" + n(weights) + "},\"indices\":" + n(indices) + "}]}],"
      "\"skins\":[{\"joints\":[0,1],\"skeleton\":0,\"inverseBindMatrices\":" + n(inverse_bind) + "}],"
      "\"animations\":["
      "{\"name\":\"walk\",\"samplers\":[{\"input\":" + n(rot_times) + ",\"output\":" + n(rot_values) +
      "},{\"input\":" + n(move_times) + ",\"output\":" + n(move_values) + "}],"
      "\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"rotation\"}},"
      "{\"sampler\":1,\"target\":{\"node\":0,\"path\":\"translation\"}}]},"
      "{\"name\":\"wave\",\"samplers\":[{\"input\":" + n(wave_times) + ",\"output\":" + n(wave_values) + "}],"
      "\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"rotation\"}}]}]";
  const fs::path path = folder / "bar.gltf";
  w.Write(path, body);
  return path;
}

const AnimationClip& Clip(const SkinnedModel& model, const std::string& name) {
  for (const AnimationClip& c : model.clips)
    if (c.name == name) return c;
  ADD_FAILURE() << "no clip " << name;
  return model.clips.at(0);
}

TriangleMesh SkinAt(const SkinnedModel& model, const AffineVector& local) {
  TriangleMesh out;
  Skin(model.mesh, ForwardKinematics(model.mesh.skeleton, local), &out);
  return out;
}

float MaxDistance(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  EXPECT_EQ(a.size(), b.size());
  float d = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

// Skinning with the rest pose gives the bind mesh back.
void ExpectRestIsBind(const SkinnedModel& model, float tolerance) {
  const TriangleMesh rest = SkinAt(model, model.mesh.skeleton.rest_local);
  EXPECT_LT(MaxDistance(rest.positions, model.mesh.bind.positions), tolerance);
  EXPECT_LT(MaxDistance(rest.normals, model.mesh.bind.normals), 1e-3f);
}

float AngleDeg(const Affine& a) {
  return static_cast<float>(Eigen::AngleAxisf(a.rotation()).angle() * 180.0 / M_PI);
}

TEST(SkinnedLoader, TinyGltfSkeletonWeightsAndBindPose) {
  testing::TempDir dir;
  const SkinnedModel m = LoadSkinnedModel(WriteBar(dir.path()));
  const Skeleton& s = m.mesh.skeleton;
  const int root = s.Find("root"), arm = s.Find("arm"), bar = s.Find("bar");
  ASSERT_GE(root, 0);
  ASSERT_GE(arm, 0);
  ASSERT_GE(bar, 0);
  EXPECT_EQ(s.parents[static_cast<size_t>(arm)], root);
  EXPECT_EQ(m.report.bones, 2u);
  EXPECT_TRUE(m.report.bind_is_rest);
  EXPECT_EQ(m.report.rigid_vertices, 1u);
  EXPECT_EQ(m.report.vertices_over_4, 0u);
  EXPECT_EQ(m.report.meshes_merged, 1u);
  EXPECT_TRUE(m.report.texture_source.empty());
  ASSERT_TRUE(m.mesh.texture);
  EXPECT_EQ(m.mesh.texture->width(), 1);
  ASSERT_EQ(m.mesh.bind.positions.size(), 6u);
  EXPECT_EQ(m.mesh.bind.triangles.size(), 4u);
  EXPECT_LT((s.rest_local[static_cast<size_t>(arm)].translation() - Eigen::Vector3f(1, 0, 0)).norm(), 1e-6f);
  // Joint_from_model of the arm is its inverse bind matrix (translation -1 along x).
  EXPECT_LT((s.joint_from_model[static_cast<size_t>(arm)].translation() - Eigen::Vector3f(-1, 0, 0)).norm(),
            1e-6f);
  for (size_t v = 0; v < m.mesh.bind.positions.size(); ++v) {
    const Eigen::Vector3f& p = m.mesh.bind.positions[v];
    const Eigen::Vector4f& w = m.mesh.weights[v];
    const Eigen::Vector4i& j = m.mesh.joints[v];
    EXPECT_NEAR(w.sum(), 1.0f, 1e-6f) << v;
    if (p.y() < -0.5f) {  // the unweighted vertex: rigid on the mesh node
      EXPECT_EQ(j[0], bar);
      EXPECT_EQ(w[0], 1.0f);
    } else if (std::abs(p.x() - 1.0f) < 1e-6f) {  // 0.3 + 0.3 -> 0.5 + 0.5
      EXPECT_NEAR(w[0], 0.5f, 1e-6f);
      EXPECT_NEAR(w[1], 0.5f, 1e-6f);
    } else {
      EXPECT_EQ(j[0], p.x() > 1.0f ? arm : root) << v;
      EXPECT_EQ(w[0], 1.0f);
    }
  }
  ExpectRestIsBind(m, 1e-6f);
  // glTF's uvs already have v = 0 at the image's top row, as here (assimp flips them, the loader back).
  for (size_t v = 0; v < m.mesh.bind.positions.size(); ++v)
    if (m.mesh.bind.positions[v].norm() < 1e-6f) {
      EXPECT_LT((m.mesh.bind.uvs[v] - Eigen::Vector2f(0.25f, 0.1f)).norm(), 1e-6f);
    }
}

TEST(SkinnedLoader, ClipsInterpolateLerpAndSlerp) {
  testing::TempDir dir;
  const SkinnedModel m = LoadSkinnedModel(WriteBar(dir.path()));
  ASSERT_EQ(m.clips.size(), 2u);
  EXPECT_EQ(m.clips[0].name, "walk");
  EXPECT_EQ(m.clips[1].name, "wave");
  const AnimationClip& walk = Clip(m, "walk");
  EXPECT_NEAR(walk.duration_s, 2.0, 1e-9);
  EXPECT_NEAR(Clip(m, "wave").duration_s, 0.5, 1e-9);
  const size_t root = static_cast<size_t>(m.mesh.skeleton.Find("root"));
  const size_t arm = static_cast<size_t>(m.mesh.skeleton.Find("arm"));
  const size_t bar = static_cast<size_t>(m.mesh.skeleton.Find("bar"));

  AffineVector local;
  SampleClip(m, walk, 0.5, true, 1.0, &local);
  ASSERT_EQ(local.size(), m.mesh.skeleton.size());
  EXPECT_NEAR(local[root].translation().z(), 0.5f, 1e-6f);  // lerp: a quarter of 0 -> 2
  EXPECT_NEAR(AngleDeg(local[arm]), 45.0f, 1e-3f);            // slerp: half of 0 -> 90
  EXPECT_NEAR((local[arm].rotation() * Eigen::Vector3f::UnitX()).y(), std::sqrt(0.5f), 1e-5f);
  EXPECT_LT((local[arm].translation() - Eigen::Vector3f(1, 0, 0)).norm(), 1e-6f);  // not animated
  EXPECT_TRUE(local[bar].isApprox(m.mesh.skeleton.rest_local[bar]));               // no channel
  SampleClip(m, walk, 1.5, true, 1.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 135.0f, 1e-3f);
  EXPECT_NEAR(local[root].translation().z(), 1.5f, 1e-6f);

  // The tip of the bar (2, 0, 0) at 0.5 s: the root moved up 0.5, the arm turned 45 degrees about x = 1.
  SampleClip(m, walk, 0.5, true, 1.0, &local);
  const TriangleMesh posed = SkinAt(m, local);
  for (size_t v = 0; v < posed.positions.size(); ++v) {
    if ((m.mesh.bind.positions[v] - Eigen::Vector3f(2, 0, 0)).norm() > 1e-6f) continue;
    const Eigen::Vector3f expected(1 + std::sqrt(0.5f), std::sqrt(0.5f), 0.5f);
    EXPECT_LT((posed.positions[v] - expected).norm(), 1e-5f);
  }
}

TEST(SkinnedLoader, ClipsClampLoopAndTimeScale) {
  testing::TempDir dir;
  const SkinnedModel m = LoadSkinnedModel(WriteBar(dir.path()));
  const AnimationClip& walk = Clip(m, "walk");
  const size_t root = static_cast<size_t>(m.mesh.skeleton.Find("root"));
  const size_t arm = static_cast<size_t>(m.mesh.skeleton.Find("arm"));
  AffineVector local;
  // Clamped outside the clip.
  SampleClip(m, walk, 5.0, false, 1.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 180.0f, 1e-3f);
  EXPECT_NEAR(local[root].translation().z(), 2.0f, 1e-6f);
  SampleClip(m, walk, -1.0, false, 1.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 0.0f, 1e-3f);
  EXPECT_NEAR(local[root].translation().z(), 0.0f, 1e-6f);
  // Looped: 5 s is 1 s into the second cycle, -0.5 s is 1.5 s.
  SampleClip(m, walk, 5.0, true, 1.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 90.0f, 1e-3f);
  EXPECT_NEAR(local[root].translation().z(), 1.0f, 1e-6f);
  SampleClip(m, walk, -0.5, true, 1.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 135.0f, 1e-3f);
  // Double speed: 0.25 s plays 0.5 s of the clip.
  SampleClip(m, walk, 0.25, true, 2.0, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 45.0f, 1e-3f);
  EXPECT_NEAR(local[root].translation().z(), 0.5f, 1e-6f);
  EXPECT_THROW(SampleClip(m, walk, std::nan(""), true, 1.0, &local), InputError);
}

TEST(SkinnedLoader, ClipAnimationSelectsClipsByName) {
  testing::TempDir dir;
  const auto model = std::make_shared<const SkinnedModel>(LoadSkinnedModel(WriteBar(dir.path())));
  const size_t arm = static_cast<size_t>(model->mesh.skeleton.Find("arm"));
  AffineVector local;
  const std::unique_ptr<Animation> first = MakeClipAnimation(model, "");
  EXPECT_NEAR(first->Duration(), 2.0, 1e-9);
  first->LocalPose(0.5, &local);
  EXPECT_NEAR(AngleDeg(local[arm]), 45.0f, 1e-3f);

  const std::unique_ptr<Animation> wave = MakeClipAnimation(model, "wave", false, 2.0);
  EXPECT_NEAR(wave->Duration(), 0.25, 1e-9);
  wave->LocalPose(0.125, &local);  // half of the wave: 45 degrees about x
  EXPECT_NEAR(AngleDeg(local[arm]), 45.0f, 1e-3f);
  EXPECT_NEAR((local[arm].rotation() * Eigen::Vector3f::UnitY()).z(), std::sqrt(0.5f), 1e-5f);
  wave->LocalPose(10.0, &local);  // clamped at the end
  EXPECT_NEAR(AngleDeg(local[arm]), 90.0f, 1e-3f);

  try {
    MakeClipAnimation(model, "run");
    ADD_FAILURE() << "made an unknown clip";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'run'"));
    EXPECT_THAT(e.what(), HasSubstr("'walk', 'wave'"));
    EXPECT_THAT(e.what(), HasSubstr("bar.gltf"));
  }
  EXPECT_THROW(MakeClipAnimation(model, "walk", true, 0.0), InputError);
  EXPECT_THROW(MakeClipAnimation(model, "walk", true, std::nan("")), InputError);
}

TEST(SkinnedLoader, ScaleScalesTheSkinConsistently) {
  testing::TempDir dir;
  const fs::path path = WriteBar(dir.path());
  const SkinnedModel one = LoadSkinnedModel(path), two = LoadSkinnedModel(path, 2.0f);
  ExpectRestIsBind(two, 1e-5f);
  for (const double t : {0.3, 0.5, 1.7}) {
    AffineVector local_one, local_two;
    SampleClip(one, one.clips[0], t, true, 1.0, &local_one);
    SampleClip(two, two.clips[0], t, true, 1.0, &local_two);
    const TriangleMesh a = SkinAt(one, local_one), b = SkinAt(two, local_two);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (size_t v = 0; v < a.positions.size(); ++v)
      EXPECT_LT((2.0f * a.positions[v] - b.positions[v]).norm(), 1e-5f) << t << " " << v;
  }
}

TEST(SkinnedLoader, BindPoseOtherThanTheRestPose) {
  // The arm was bound at x = 1.5 but rests at x = 1: the bind mesh stays as the file gives it (the mesh
  // node's frame) and the rest pose pulls the arm's vertices 0.5 towards the root.
  testing::TempDir dir;
  const SkinnedModel m = LoadSkinnedModel(WriteBar(dir.path(), 1.5f));
  EXPECT_FALSE(m.report.bind_is_rest);
  const TriangleMesh rest = SkinAt(m, m.mesh.skeleton.rest_local);
  for (size_t v = 0; v < rest.positions.size(); ++v) {
    const Eigen::Vector3f& p = m.mesh.bind.positions[v];
    const Eigen::Vector3f shift = p.x() > 1.5f ? Eigen::Vector3f(-0.5f, 0, 0)
                                  : std::abs(p.x() - 1.0f) < 1e-6f ? Eigen::Vector3f(-0.25f, 0, 0)
                                                                    : Eigen::Vector3f::Zero();
    EXPECT_LT((rest.positions[v] - (p + shift)).norm(), 1e-5f) << v;
  }
}

void ExpectInputError(const fs::path& path, const std::string& detail, float scale = 1.0f) {
  try {
    LoadSkinnedModel(path, scale);
    ADD_FAILURE() << "loaded " << path;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr(detail));
  }
}

TEST(SkinnedLoader, BadInputIsAnInputErrorNamingThePath) {
  testing::TempDir dir;
  ExpectInputError(dir.path() / "missing.glb", "no such file");
  WriteFile(dir.path() / "static.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectInputError(dir.path() / "static.obj", "has no skin");
  ExpectInputError(dir.path() / "static.obj", "cannot be animated");
  std::string noise;
  uint64_t state = 987654321;
  for (int i = 0; i < 4096; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    noise += static_cast<char>(state >> 56);
  }
  WriteFile(dir.path() / "garbage.glb", noise);
  ExpectInputError(dir.path() / "garbage.glb", "assimp cannot import it");
  WriteFile(dir.path() / "empty.obj", "this is not\na model\n");
  ExpectInputError(dir.path() / "empty.obj", "no mesh");
  const fs::path bar = WriteBar(dir.path());
  ExpectInputError(bar, "scale", 0.0f);
  ExpectInputError(bar, "scale", std::nanf(""));
}

// Bounding box corners of the posed mesh stay within `margin` of the bind mesh's box.
void ExpectBounded(const std::vector<Eigen::Vector3f>& bind, const std::vector<Eigen::Vector3f>& posed,
                   float margin) {
  Eigen::Vector3f lo = bind[0], hi = bind[0];
  for (const Eigen::Vector3f& p : bind) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const Eigen::Vector3f& p : posed) {
    ASSERT_TRUE(p.allFinite());
    ASSERT_TRUE((p.array() > lo.array() - margin).all() && (p.array() < hi.array() + margin).all())
        << p.transpose();
  }
}

TEST(SkinnedLoader, EpilepticXModel) {
  const fs::path path = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const SkinnedModel m = LoadSkinnedModel(path);
  // Three meshes (torso, head, legs), 54 bones, all in the node tree with the dummy root and the three
  // mesh nodes: 58 joints.
  EXPECT_EQ(m.report.meshes_merged, 3u);
  EXPECT_EQ(m.report.bones, 54u);
  EXPECT_EQ(m.mesh.skeleton.size(), 58u);
  EXPECT_EQ(m.report.rigid_vertices, 0u);
  EXPECT_EQ(m.report.vertices_over_4, 0u);
  EXPECT_EQ(m.report.inconsistent_bones, 0u);
  EXPECT_TRUE(m.report.bind_is_rest);
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_NEAR(m.clips[0].duration_s, 3.3, 1e-6);  // 15840 ticks at 4800 per second
  EXPECT_GE(m.clips[0].channels.size(), 54u);
  ExpectRestIsBind(m, 1e-4f);

  AffineVector local;
  SampleClip(m, m.clips[0], 0.0, true, 1.0, &local);
  const TriangleMesh start = SkinAt(m, local);
  SampleClip(m, m.clips[0], 1.0, true, 1.0, &local);
  const TriangleMesh later = SkinAt(m, local);
  EXPECT_GT(MaxDistance(start.positions, later.positions), 0.01f);
  for (double t = 0; t <= 3.3; t += 0.1) {
    SampleClip(m, m.clips[0], t, true, 1.0, &local);
    ExpectBounded(m.mesh.bind.positions, SkinAt(m, local).positions, 1.0f);
  }
  // Scaled: the same motion, twice as large.
  const SkinnedModel big = LoadSkinnedModel(path, 2.0f);
  SampleClip(big, big.clips[0], 1.0, true, 1.0, &local);
  const TriangleMesh later_big = SkinAt(big, local);
  float d = 0;
  for (size_t v = 0; v < later.positions.size(); ++v)
    d = std::max(d, (2.0f * later.positions[v] - later_big.positions[v]).norm());
  EXPECT_LT(d, 1e-4f);
}

TEST(SkinnedLoader, CesiumManWalks) {
  const fs::path path = std::string(DOE_SHARED_DIR) + "/assets/CesiumMan/CesiumMan.glb";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const SkinnedModel m = LoadSkinnedModel(path);
  EXPECT_EQ(m.report.bones, 19u);
  EXPECT_EQ(m.mesh.skeleton.size(), 22u);  // Z_UP, Armature, 19 bones, the mesh node
  EXPECT_TRUE(m.report.bind_is_rest);
  EXPECT_EQ(m.mesh.bind.triangle_count(), 4672u);
  EXPECT_THAT(m.report.texture_source, HasSubstr("embedded texture *0"));
  ASSERT_TRUE(m.mesh.texture);
  EXPECT_GE(m.mesh.texture->width(), 256);
  ASSERT_EQ(m.clips.size(), 1u);
  const AnimationClip& walk = m.clips[0];
  EXPECT_NEAR(walk.duration_s, 2.0, 1e-6);
  EXPECT_EQ(walk.channels.size(), 19u);
  ExpectRestIsBind(m, 1e-4f);

  // A person about 1.5 m tall. The mesh is modelled z up; the node Z_UP turns it into glTF's y up, and
  // the bind mesh is in that (the file's root) frame, as LoadMeshFile gives it.
  Eigen::Vector3f lo = m.mesh.bind.positions[0], hi = lo;
  for (const Eigen::Vector3f& p : m.mesh.bind.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  EXPECT_NEAR(hi.y() - lo.y(), 1.5f, 0.1f);
  EXPECT_LT(hi.z() - lo.z(), 0.5f);

  AffineVector a, b;
  for (const double t : {0.1, 0.7, 1.3}) {
    SampleClip(m, walk, t, true, 1.0, &a);
    SampleClip(m, walk, t + walk.duration_s, true, 1.0, &b);
    EXPECT_LT(MaxDistance(SkinAt(m, a).positions, SkinAt(m, b).positions), 1e-4f) << t;
  }
  const Skeleton& s = m.mesh.skeleton;
  const size_t hips = static_cast<size_t>(s.Find("Skeleton_torso_joint_1"));
  const size_t left = static_cast<size_t>(s.Find("leg_joint_L_5"));
  const size_t right = static_cast<size_t>(s.Find("leg_joint_R_5"));
  ASSERT_LT(hips, s.size());
  ASSERT_LT(left, s.size());
  ASSERT_LT(right, s.size());
  // Half a cycle apart the feet swap: each foot moves relative to the hips.
  SampleClip(m, walk, 0.25 * walk.duration_s, true, 1.0, &a);
  SampleClip(m, walk, 0.75 * walk.duration_s, true, 1.0, &b);
  const AffineVector ga = ForwardKinematics(s, a), gb = ForwardKinematics(s, b);
  for (const size_t foot : {left, right}) {
    const Eigen::Vector3f da = ga[foot].translation() - ga[hips].translation();
    const Eigen::Vector3f db = gb[foot].translation() - gb[hips].translation();
    EXPECT_GT((da - db).norm(), 0.1f) << s.names[foot];
  }
  for (double t = 0; t <= walk.duration_s; t += 0.1) {
    SampleClip(m, walk, t, true, 1.0, &a);
    ExpectBounded(m.mesh.bind.positions, SkinAt(m, a).positions, 1.0f);
  }
}

}  // namespace
}  // namespace doe::sim
