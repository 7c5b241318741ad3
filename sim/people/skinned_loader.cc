#include "sim/people/skinned_loader.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <system_error>
#include <unordered_map>
#include <utility>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/error.h"
#include "core/text.h"
#include "sim/world/mesh_loader.h"

namespace doe::sim {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& path, const std::string& message) {
  throw InputError(path.string() + ": " + message);
}

// assimp matrices are row-major with a1..a4 the first row; m[r][c] is row r, column c.
Affine ToAffine(const aiMatrix4x4& m) {
  Affine a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      a.matrix()(r, c) = m[static_cast<unsigned>(r)][static_cast<unsigned>(c)];
  a.matrix().row(3) << 0, 0, 0, 1;
  return a;
}

bool Near(const Affine& a, const Affine& b, float tolerance) {
  const float size = std::max(1.0f, a.matrix().cwiseAbs().maxCoeff());
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() <= tolerance * size;
}

// Relative tolerance under which two bind matrices count as the same.
constexpr float kBindTolerance = 1e-4f;

struct Joints {
  std::vector<const aiNode*> nodes;                  // one per joint
  std::unordered_map<const aiNode*, int> index;      // node -> joint
  AffineVector global;                               // model_from_joint at rest (unscaled)
};

void MarkWithAncestors(const aiNode* node, std::set<const aiNode*>* needed) {
  for (; node != nullptr && needed->insert(node).second; node = node->mParent) {
  }
}

void CollectJoints(const aiNode& node, int parent, const std::set<const aiNode*>& needed, Joints* joints,
                   Skeleton* skeleton) {
  if (needed.count(&node) == 0) return;
  const int self = static_cast<int>(joints->nodes.size());
  joints->nodes.push_back(&node);
  joints->index[&node] = self;
  std::string name = node.mName.C_Str();
  if (name.empty()) name = "node" + std::to_string(self);
  if (skeleton->Find(name) >= 0) name += "#" + std::to_string(self);
  skeleton->names.push_back(name);
  skeleton->parents.push_back(parent);
  skeleton->rest_local.push_back(ToAffine(node.mTransformation));
  const Affine& local = skeleton->rest_local.back();
  joints->global.push_back(parent < 0 ? local : joints->global[static_cast<size_t>(parent)] * local);
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    CollectJoints(*node.mChildren[c], self, needed, joints, skeleton);
}

void CollectInstances(const aiNode& node, const aiScene& scene,
                      std::vector<std::pair<const aiNode*, const aiMesh*>>* out) {
  for (unsigned k = 0; k < node.mNumMeshes; ++k)
    if (node.mMeshes[k] < scene.mNumMeshes) out->emplace_back(&node, scene.mMeshes[node.mMeshes[k]]);
  for (unsigned c = 0; c < node.mNumChildren; ++c) CollectInstances(*node.mChildren[c], scene, out);
}

struct MergeState {
  const aiScene* scene = nullptr;
  Joints* joints = nullptr;
  std::vector<bool> is_bone;  // per joint: joint_from_model comes from an offset matrix
  std::vector<bool> used_materials;
  SkinnedModel* model = nullptr;
};

// The 4 largest influences of one vertex, renormalised; false if it has none.
bool TopFour(std::vector<std::pair<float, int>>* influences, Eigen::Vector4i* joints,
             Eigen::Vector4f* weights, bool* over_four) {
  auto& list = *influences;
  std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  size_t merged = 0;  // the same joint named twice: weights added
  for (size_t i = 0; i < list.size(); ++i) {
    if (merged > 0 && list[merged - 1].second == list[i].second)
      list[merged - 1].first += list[i].first;
    else
      list[merged++] = list[i];
  }
  list.resize(merged);
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  *over_four = list.size() > 4;
  const size_t n = std::min<size_t>(list.size(), 4);
  float sum = 0;
  for (size_t k = 0; k < n; ++k) sum += list[k].first;
  if (!(sum > 0.0f)) return false;
  *joints = Eigen::Vector4i::Zero();
  *weights = Eigen::Vector4f::Zero();
  for (size_t k = 0; k < n; ++k) {
    (*joints)[static_cast<int>(k)] = list[k].second;
    (*weights)[static_cast<int>(k)] = list[k].first / sum;
  }
  return true;
}

// The bind frame K of a mesh (see the header) and, in `bone_joints`, the joint of each of its bones.
Affine BindFrame(const aiMesh& mesh, const Affine& mesh_global, MergeState* state, std::vector<int>* bone_joints) {
  const Joints& joints = *state->joints;
  bone_joints->assign(mesh.mNumBones, 0);
  Affine bind_frame = mesh_global;
  bool consistent = mesh.mNumBones > 0;
  for (unsigned b = 0; b < mesh.mNumBones; ++b) {
    const aiBone& bone = *mesh.mBones[b];
    const aiNode* bone_node = state->scene->mRootNode->FindNode(bone.mName);
    DOE_CHECK(bone_node != nullptr && joints.index.count(bone_node) == 1, "bone nodes are joints");
    (*bone_joints)[b] = joints.index.at(bone_node);
    const Affine k = joints.global[static_cast<size_t>((*bone_joints)[b])] * ToAffine(bone.mOffsetMatrix);
    if (b == 0) bind_frame = k;
    else if (!Near(k, bind_frame, kBindTolerance)) consistent = false;
  }
  if (mesh.mNumBones > 0 && !consistent) {
    bind_frame = mesh_global;
    state->model->report.bind_is_rest = false;
  }
  return bind_frame;
}

// Each vertex's (weight, joint) influences; sets the bones' joint_from_model (counting the bones whose
// offset matrices disagree between meshes).
std::vector<std::vector<std::pair<float, int>>> Influences(const aiMesh& mesh, const std::vector<int>& bone_joints,
                                                           const Affine& mesh_from_model, MergeState* state) {
  Skeleton& skeleton = state->model->mesh.skeleton;
  std::vector<std::vector<std::pair<float, int>>> influences(mesh.mNumVertices);
  for (unsigned b = 0; b < mesh.mNumBones; ++b) {
    const aiBone& bone = *mesh.mBones[b];
    const size_t j = static_cast<size_t>(bone_joints[b]);
    const Affine joint_from_model = ToAffine(bone.mOffsetMatrix) * mesh_from_model;
    if (!state->is_bone[j]) {
      state->is_bone[j] = true;
      skeleton.joint_from_model[j] = joint_from_model;
    } else if (!Near(skeleton.joint_from_model[j], joint_from_model, kBindTolerance)) {
      ++state->model->report.inconsistent_bones;
    }
    for (unsigned w = 0; w < bone.mNumWeights; ++w) {
      const aiVertexWeight& vw = bone.mWeights[w];
      if (vw.mVertexId < mesh.mNumVertices && std::isfinite(vw.mWeight) && vw.mWeight > 0.0f)
        influences[vw.mVertexId].emplace_back(vw.mWeight, bone_joints[b]);
    }
  }
  return influences;
}

// Unusable normals of the vertices from `base` on: the area-weighted normal of the adjacent faces.
void RepairNormals(size_t base, const std::vector<Eigen::Vector3i>& triangles, TriangleMesh* bind) {
  std::vector<Eigen::Vector3f> face_sums(bind->positions.size() - base, Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3f& a = bind->positions[static_cast<size_t>(t[0])];
    const Eigen::Vector3f n = (bind->positions[static_cast<size_t>(t[1])] - a)
                                  .cross(bind->positions[static_cast<size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) face_sums[static_cast<size_t>(t[k]) - base] += n;
  }
  for (size_t i = base; i < bind->positions.size(); ++i) {
    Eigen::Vector3f& n = bind->normals[i];
    if (!(n.allFinite() && n.norm() > 1e-20f)) n = face_sums[i - base];
    n = (n.allFinite() && n.norm() > 1e-30f) ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitZ();
  }
}

void AppendInstance(const aiNode& node, const aiMesh& mesh, MergeState* state) {
  SkinnedModelReport& report = state->model->report;
  const int node_joint = state->joints->index.at(&node);
  const Affine& mesh_global = state->joints->global[static_cast<size_t>(node_joint)];
  std::vector<int> bone_joints;
  const Affine bind_frame = BindFrame(mesh, mesh_global, state, &bone_joints);
  const float det = bind_frame.linear().determinant();
  if (!(std::abs(det) > 1e-30f)) return;  // a node that flattens its mesh
  const Affine model_from_mesh = bind_frame;
  const Affine mesh_from_model = bind_frame.inverse();
  const Eigen::Matrix3f normal_matrix = model_from_mesh.linear().inverse().transpose();
  const bool mirrored = det < 0.0f;

  std::vector<std::vector<std::pair<float, int>>> influences = Influences(mesh, bone_joints, mesh_from_model, state);

  SkinnedMesh& out = state->model->mesh;
  const size_t base = out.bind.positions.size();
  const std::vector<Eigen::Vector3i> triangles = MeshTriangles(mesh, mirrored, [&](unsigned v) {
    const int index = static_cast<int>(out.bind.positions.size());
    const aiVector3D& p = mesh.mVertices[v];
    out.bind.positions.push_back(model_from_mesh * Eigen::Vector3f(p.x, p.y, p.z));
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    if (mesh.HasNormals()) n = normal_matrix * Eigen::Vector3f(mesh.mNormals[v].x, mesh.mNormals[v].y, mesh.mNormals[v].z);
    out.bind.normals.push_back(n);
    if (mesh.HasTextureCoords(0))
      out.bind.uvs.emplace_back(mesh.mTextureCoords[0][v].x, 1.0f - mesh.mTextureCoords[0][v].y);
    else
      out.bind.uvs.emplace_back(0.0f, 0.0f);
    Eigen::Vector4i vertex_joints;
    Eigen::Vector4f vertex_weights;
    bool over_four = false;
    if (!TopFour(&influences[v], &vertex_joints, &vertex_weights, &over_four)) {
      vertex_joints = Eigen::Vector4i(node_joint, 0, 0, 0);
      vertex_weights = Eigen::Vector4f(1, 0, 0, 0);
      ++report.rigid_vertices;
    }
    if (over_four) ++report.vertices_over_4;
    out.joints.push_back(vertex_joints);
    out.weights.push_back(vertex_weights);
    return index;
  });
  if (triangles.empty()) return;

  RepairNormals(base, triangles, &out.bind);
  out.bind.triangles.insert(out.bind.triangles.end(), triangles.begin(), triangles.end());
  ++report.meshes_merged;
  if (mesh.mMaterialIndex < state->used_materials.size()) state->used_materials[mesh.mMaterialIndex] = true;
}

// Sorts keys by time (stable) when the file did not.
template <typename Value, typename Alloc>
void SortKeys(std::vector<double>* times, std::vector<Value, Alloc>* values) {
  if (std::is_sorted(times->begin(), times->end())) return;
  std::vector<size_t> order(times->size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return (*times)[a] < (*times)[b]; });
  std::vector<double> t;
  std::vector<Value, Alloc> v;
  for (size_t i : order) t.push_back((*times)[i]), v.push_back((*values)[i]);
  *times = std::move(t);
  *values = std::move(v);
}

void LoadClips(const fs::path& path, const aiScene& scene, const Joints& joints, float scale,
               SkinnedModel* model) {
  std::set<std::string> names;
  for (unsigned a = 0; a < scene.mNumAnimations; ++a) {
    const aiAnimation& animation = *scene.mAnimations[a];
    AnimationClip clip;
    clip.name = animation.mName.C_Str();
    if (clip.name.empty()) clip.name = "clip" + std::to_string(a);
    if (names.count(clip.name) > 0) clip.name += "_" + std::to_string(a);
    names.insert(clip.name);
    const double ticks = animation.mTicksPerSecond > 0 ? animation.mTicksPerSecond : 25.0;
    clip.duration_s = animation.mDuration / ticks;
    if (!std::isfinite(clip.duration_s) || clip.duration_s < 0)
      Fail(path, "animation '" + clip.name + "' has a bad duration");
    std::set<int> animated;
    for (unsigned c = 0; c < animation.mNumChannels; ++c) {
      const aiNodeAnim& in = *animation.mChannels[c];
      const aiNode* node = scene.mRootNode->FindNode(in.mNodeName);
      const auto it = node == nullptr ? joints.index.end() : joints.index.find(node);
      if (it == joints.index.end() || !animated.insert(it->second).second) {
        ++model->report.dropped_channels;
        continue;
      }
      AnimationChannel channel;
      channel.joint = it->second;
      bool finite = true;
      for (unsigned k = 0; k < in.mNumPositionKeys; ++k) {
        const aiVectorKey& key = in.mPositionKeys[k];
        channel.position_times.push_back(key.mTime / ticks);
        channel.positions.emplace_back(scale * key.mValue.x, scale * key.mValue.y, scale * key.mValue.z);
        finite = finite && std::isfinite(channel.position_times.back()) &&
                 channel.positions.back().allFinite();
      }
      for (unsigned k = 0; k < in.mNumRotationKeys; ++k) {
        const aiQuatKey& key = in.mRotationKeys[k];
        channel.rotation_times.push_back(key.mTime / ticks);
        const Eigen::Quaternionf q(key.mValue.w, key.mValue.x, key.mValue.y, key.mValue.z);
        finite = finite && std::isfinite(channel.rotation_times.back()) && q.coeffs().allFinite() &&
                 q.norm() > 1e-6f;
        channel.rotations.push_back(q.normalized());
      }
      for (unsigned k = 0; k < in.mNumScalingKeys; ++k) {
        const aiVectorKey& key = in.mScalingKeys[k];
        channel.scale_times.push_back(key.mTime / ticks);
        channel.scales.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
        finite = finite && std::isfinite(channel.scale_times.back()) && channel.scales.back().allFinite();
      }
      if (!finite)
        Fail(path, "animation '" + clip.name + "', channel '" + in.mNodeName.C_Str() +
                       "': a key is not finite (or a rotation is zero)");
      SortKeys(&channel.position_times, &channel.positions);
      SortKeys(&channel.rotation_times, &channel.rotations);
      SortKeys(&channel.scale_times, &channel.scales);
      clip.channels.push_back(std::move(channel));
    }
    model->clips.push_back(std::move(clip));
  }
}

// Key index i and fraction a in [0, 1) with the value at clip time t between keys i and i + 1.
void Bracket(const std::vector<double>& times, double t, size_t* i, float* a) {
  *a = 0.0f;
  if (t <= times.front()) {
    *i = 0;
    return;
  }
  if (t >= times.back()) {
    *i = times.size() - 1;
    return;
  }
  const size_t k = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  *i = k;
  const double span = times[k + 1] - times[k];
  if (span > 0) *a = static_cast<float>((t - times[k]) / span);
}

Eigen::Vector3f Lerp(const std::vector<double>& times, const std::vector<Eigen::Vector3f>& values, double t) {
  size_t i = 0;
  float a = 0;
  Bracket(times, t, &i, &a);
  if (a == 0.0f) return values[i];
  return (1.0f - a) * values[i] + a * values[i + 1];
}

Eigen::Quaternionf Slerp(const std::vector<double>& times, const std::vector<Eigen::Quaternionf>& values,
                         double t) {
  size_t i = 0;
  float a = 0;
  Bracket(times, t, &i, &a);
  if (a == 0.0f) return values[i];
  return values[i].slerp(a, values[i + 1]).normalized();  // Eigen's slerp takes the shortest arc
}

class ClipAnimation : public Animation {
 public:
  ClipAnimation(std::shared_ptr<const SkinnedModel> model, size_t clip, bool loop, double time_scale)
      : model_(std::move(model)), clip_(clip), loop_(loop), time_scale_(time_scale) {}
  void LocalPose(double t, AffineVector* local) const override {
    SampleClip(*model_, model_->clips[clip_], t, loop_, time_scale_, local);
  }
  double Duration() const override { return model_->clips[clip_].duration_s / time_scale_; }

 private:
  std::shared_ptr<const SkinnedModel> model_;
  size_t clip_;
  bool loop_;
  double time_scale_;
};

}  // namespace

SkinnedModel LoadSkinnedModel(const fs::path& path, float scale) {
  Assimp::Importer importer;
  const aiScene* scene = ImportModelFile(importer, path, scale);

  std::vector<std::pair<const aiNode*, const aiMesh*>> instances;
  CollectInstances(*scene->mRootNode, *scene, &instances);
  std::set<const aiNode*> needed;
  bool has_bones = false;
  for (const auto& [node, mesh] : instances) {
    MarkWithAncestors(node, &needed);
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiNode* bone_node = scene->mRootNode->FindNode(mesh->mBones[b]->mName);
      if (bone_node == nullptr)
        Fail(path, std::string("bone '") + mesh->mBones[b]->mName.C_Str() + "' has no node in the scene");
      MarkWithAncestors(bone_node, &needed);
      has_bones = true;
    }
  }
  if (!has_bones)
    Fail(path, "the model has no skin (no mesh placed in the scene has bones), so it cannot be animated");

  SkinnedModel model;
  model.source = path.string();
  Joints joints;
  Skeleton& skeleton = model.mesh.skeleton;
  CollectJoints(*scene->mRootNode, -1, needed, &joints, &skeleton);
  for (const Affine& global : joints.global) skeleton.joint_from_model.push_back(global.inverse());

  MergeState state;
  state.scene = scene;
  state.joints = &joints;
  state.is_bone.assign(skeleton.size(), false);
  state.used_materials.assign(scene->mNumMaterials, false);
  state.model = &model;
  for (const auto& [node, mesh] : instances) AppendInstance(*node, *mesh, &state);
  if (model.mesh.bind.triangles.empty())
    Fail(path, "the file holds no triangles (" + std::to_string(scene->mNumMeshes) +
                   " mesh(es) with only points or lines, or none placed in the scene)");
  model.report.bones = static_cast<size_t>(std::count(state.is_bone.begin(), state.is_bone.end(), true));

  for (Eigen::Vector3f& p : model.mesh.bind.positions) p *= scale;
  for (Affine& a : skeleton.rest_local) a.translation() *= scale;
  for (Affine& a : skeleton.joint_from_model) a.translation() *= scale;

  const cv::Mat image = LoadModelTexture(path, *scene, state.used_materials, &model.report.texture_source);
  model.mesh.texture = image.empty() ? Texture::Constant({0.5f, 0.5f, 0.5f}) : Texture::FromImage(image);
  LoadClips(path, *scene, joints, scale, &model);
  try {
    model.mesh.Check();
  } catch (const InputError& e) {
    Fail(path, e.what());
  }
  return model;
}

void SampleClip(const SkinnedModel& model, const AnimationClip& clip, double t, bool loop, double time_scale,
                AffineVector* local) {
  DOE_CHECK(local != nullptr, "SampleClip needs an output");
  const Skeleton& skeleton = model.mesh.skeleton;
  double ct = t * time_scale;
  if (!std::isfinite(ct))
    throw InputError(model.source + ": clip '" + clip.name + "' sampled at a time that is not finite (t = " +
                     FormatNumber(t) + ", time scale " + FormatNumber(time_scale) + ")");
  const double duration = std::max(clip.duration_s, 0.0);
  if (loop) {
    ct = duration > 0 ? std::fmod(ct, duration) : 0.0;
    if (ct < 0) ct += duration;
    if (ct >= duration) ct = 0;  // -tiny + duration rounding up
  } else {
    ct = std::clamp(ct, 0.0, duration);
  }
  local->assign(skeleton.rest_local.begin(), skeleton.rest_local.end());
  for (const AnimationChannel& channel : clip.channels) {
    DOE_CHECK(channel.joint >= 0 && static_cast<size_t>(channel.joint) < skeleton.size(),
              "clip channel of another skeleton");
    DOE_CHECK(channel.positions.size() == channel.position_times.size() &&
                  channel.rotations.size() == channel.rotation_times.size() &&
                  channel.scales.size() == channel.scale_times.size(),
              "one key value per key time");
    const Affine& rest = skeleton.rest_local[static_cast<size_t>(channel.joint)];
    Eigen::Quaternionf rotation;
    Eigen::Vector3f scaling;
    if (channel.rotations.empty() || channel.scales.empty()) {
      Eigen::Matrix3f r, s;
      rest.computeRotationScaling(&r, &s);
      rotation = Eigen::Quaternionf(r);
      scaling = s.diagonal();
    }
    const Eigen::Vector3f translation = channel.positions.empty()
                                            ? Eigen::Vector3f(rest.translation())
                                            : Lerp(channel.position_times, channel.positions, ct);
    if (!channel.rotations.empty()) rotation = Slerp(channel.rotation_times, channel.rotations, ct);
    if (!channel.scales.empty()) scaling = Lerp(channel.scale_times, channel.scales, ct);
    Affine& out = (*local)[static_cast<size_t>(channel.joint)];
    out.setIdentity();
    out.translation() = translation;
    out.linear() = rotation.toRotationMatrix() * scaling.asDiagonal();
  }
}

std::unique_ptr<Animation> MakeClipAnimation(std::shared_ptr<const SkinnedModel> model,
                                             const std::string& clip, bool loop, double time_scale) {
  DOE_CHECK(model != nullptr, "MakeClipAnimation needs a model");
  if (!(std::isfinite(time_scale) && time_scale > 0))
    throw InputError(model->source + ": time scale must be finite and > 0, got " + FormatNumber(time_scale));
  if (model->clips.empty()) throw InputError(model->source + ": the model has no animation clips");
  size_t index = 0;
  if (!clip.empty()) {
    index = model->clips.size();
    for (size_t i = 0; i < model->clips.size(); ++i)
      if (model->clips[i].name == clip) {
        index = i;
        break;
      }
    if (index == model->clips.size()) {
      std::string names;
      for (const AnimationClip& c : model->clips) names += (names.empty() ? "'" : ", '") + c.name + "'";
      throw InputError(model->source + ": no animation clip '" + clip + "'; the model has " + names);
    }
  }
  return std::make_unique<ClipAnimation>(std::move(model), index, loop, time_scale);
}

}  // namespace doe::sim
