// Skinned, animated models from files (glTF 2.0 .glb/.gltf, Collada .dae, FBX, DirectX .x: what assimp
// 5.2 reads with bones), turned into a SkinnedMesh (sim/skinning.h) plus its animation clips.
//
// Skeleton. The joints are the nodes the skin needs: every bone node, every node that places a mesh,
// and all their ancestors up to the scene root, in depth-first (topological) order of the node tree.
// rest_local is each node's own transform (aiNode::mTransformation); the skeleton's model frame is the
// scene root's parent frame (the root node's transform is the first joint's rest_local).
//
// Bind mesh. All meshes of the file (one per node instance) are merged into one mesh in the model
// frame. assimp's skinning is model_from_vertex = global(bone) * offset(bone) * v with the raw mesh
// vertex v, but importers disagree on the frame of v (the DirectX loader gives global * offset = I,
// the vertices are already in the model frame; glTF gives global * offset = the mesh node's global
// transform). So each mesh gets a bind frame K: when global_rest(bone) * offset(bone) is the same
// matrix for all bones of the mesh (the file's bind pose is its node rest pose), K is that matrix;
// otherwise (bind pose differs from the rest pose) K is the mesh node's global rest transform. The bind
// vertices are K * v, and joint_from_model of a bone joint is offset(bone) * K^-1 (taken from the first
// mesh that uses the bone); for a non-bone joint it is the inverse of its global rest transform. Either
// way the animated vertices are exactly assimp's; when the bind pose is the rest pose, skinning with
// ForwardKinematics(rest_local) reproduces the bind mesh (up to rounding).
//
// Weights: the 4 largest influences of each vertex are kept and renormalised to sum 1; a vertex with
// no influence (or a mesh without bones) is attached rigidly to the joint of its mesh's node.
// Faces are triangulated, points and lines dropped, identical vertices joined, smooth normals made
// where the file has none; uvs from channel 0 with v = 0 at the texture image's top row (as
// sim/mesh_loader.h). The texture is the one LoadMeshFile would pick (first diffuse / base colour
// texture of the used materials, external or embedded), else a constant grey.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/people/skinning.h"

namespace doe::sim {

// The keys of one animated joint, as in the file (times converted to seconds from the clip's start,
// positions multiplied by the load scale). Each key list is sorted by time; an empty list means the
// joint keeps that part (translation, rotation or scale) of its rest_local.
struct AnimationChannel {
  int joint = -1;                                   // index into the skeleton
  std::vector<double> position_times;               // seconds, ascending
  std::vector<Eigen::Vector3f> positions;           // translation of parent_from_joint, one per time
  std::vector<double> rotation_times;               // seconds, ascending
  std::vector<Eigen::Quaternionf> rotations;        // unit rotation of parent_from_joint, one per time
  std::vector<double> scale_times;                  // seconds, ascending
  std::vector<Eigen::Vector3f> scales;              // per-axis scale of parent_from_joint, one per time
};

// One aiAnimation. The local pose of an animated joint is translation * rotation * scale.
struct AnimationClip {
  std::string name;                       // from the file; "clip<i>" when unnamed; unique in the model
  double duration_s = 0;                  // mDuration / ticks per second (25 when the file says 0)
  std::vector<AnimationChannel> channels;  // at most one per joint, in the file's order
};

// What the loader found and decided, for messages and tests.
struct SkinnedModelReport {
  size_t meshes_merged = 0;            // mesh instances merged into the bind mesh
  size_t bones = 0;                    // distinct bone nodes (joints with an offset matrix)
  size_t vertices_over_4 = 0;          // vertices that had more than 4 influences (the rest dropped)
  size_t rigid_vertices = 0;           // vertices without influence, attached to their mesh's node
  bool bind_is_rest = true;            // every skinned mesh's bind pose is the node rest pose
  size_t inconsistent_bones = 0;       // bones whose offset matrices disagree between meshes
  size_t dropped_channels = 0;         // animation channels of nodes outside the skeleton
  std::string texture_source;          // as LoadedMesh::texture_source; empty for the grey default
};

struct SkinnedModel {
  SkinnedMesh mesh;                  // bind mesh, weights, skeleton, texture (see the file comment)
  std::vector<AnimationClip> clips;  // the file's animations, in file order (may be empty)
  std::string source;                // the model's path, for messages
  SkinnedModelReport report;
};

// Loads a skinned model; positions, and every translation of the skeleton and of the animation keys,
// are multiplied by `scale` (finite, > 0), so that skinning is unchanged up to that scale.
// InputError naming the path for: a missing file, an import failure (with assimp's message), a file
// without meshes or triangles, a model without skin (no bones: it cannot be animated), a bad scale,
// and a texture that cannot be found or decoded.
SkinnedModel LoadSkinnedModel(const std::filesystem::path& path, float scale = 1.0f);

// The local pose (parent_from_joint, one per joint, written to `local`) of `clip` of `model` at t
// seconds. The clip time is t * time_scale, wrapped into [0, duration) when `loop` (a clip of zero
// duration stays at 0), else clamped to [0, duration]. Between keys positions and scales are linearly
// interpolated and rotations slerped along the shortest arc; before the first key and after the last
// the nearest key holds. Joints without a channel keep rest_local. Binary search over the keys, no
// allocation beyond resizing `local`. InputError if t * time_scale is not finite.
void SampleClip(const SkinnedModel& model, const AnimationClip& clip, double t, bool loop, double time_scale,
                AffineVector* local);

// An Animation (sim/skinning.h) playing the clip named `clip` of `model` ("" = the first clip) with
// SampleClip; its Duration() is the clip's duration / time_scale. InputError for an unknown name (the
// message lists the model's clips), a model without clips, or a time_scale that is not finite and > 0.
std::unique_ptr<Animation> MakeClipAnimation(std::shared_ptr<const SkinnedModel> model,
                                             const std::string& clip, bool loop = true,
                                             double time_scale = 1.0);

}  // namespace doe::sim
