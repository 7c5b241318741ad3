// Static meshes from model files (OBJ, glTF/GLB, Collada, X, 3DS, PLY, STL, ... : whatever assimp 5.2
// reads), merged into one TriangleMesh with the diffuse texture of the model, if it has one.
//
// The node hierarchy is walked and each node's transform is applied, so the mesh is in the file's root
// frame (no unit or up-axis conversion beyond what the importer itself does); a mesh that several
// nodes instance is merged once per instance. Skinned meshes are taken in their bind pose. Faces are
// triangulated; points and lines are dropped; identical vertices are joined; smooth normals are
// generated where the file has none. Texture coordinates come from channel 0 (zeros if absent), with
// v = 0 at the texture image's top row (assimp delivers v = 0 at the bottom, as OpenGL: flipped here).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "sim/world/mesh.h"

struct aiScene;
struct aiMesh;
namespace Assimp {
class Importer;
}  // namespace Assimp

namespace doe::sim {

struct LoadedMesh {
  // Every triangle of the file, in its root frame times the scale; unit normals; one uv per vertex.
  TriangleMesh mesh;
  // 8-bit BGR diffuse (base colour) texture of the first material with one (external file next to the
  // model, or embedded, e.g. in a .glb); empty when the model has none.
  cv::Mat texture;
  // Where the texture came from, for messages: its path, or "<model path> embedded texture *N";
  // empty when there is no texture.
  std::string texture_source;
  // Number of mesh instances merged (a mesh instanced by two nodes counts twice).
  size_t meshes_merged = 0;
};

// Loads and merges the meshes of a model file; positions are multiplied by `scale` (finite, > 0).
// The texture is the first one, in material order, among the materials the merged meshes use, looked
// up as the DIFFUSE then the BASE_COLOR texture. An external texture path is taken relative to the
// model's folder ('\' read as '/'); when it is missing there, the file name alone is tried in the
// model's folder, then the same name in another letter case. InputError naming the path for: a missing
// file, an import failure (with assimp's message), a file without triangles, a bad scale, and a
// referenced texture that cannot be found or decoded (naming the model and the texture).
LoadedMesh LoadMeshFile(const std::filesystem::path& path, float scale = 1.0f);

// The texture LoadMeshFile picks, for other loaders of model files (sim/skinned_loader.cc): the first
// one among the materials m with used_materials[m], looked up as described above. Returns an empty
// image and an empty `source` when there is none; sets `source` as LoadedMesh::texture_source.
// InputError naming `model` as LoadMeshFile does.
cv::Mat LoadModelTexture(const std::filesystem::path& model, const aiScene& scene,
                         const std::vector<bool>& used_materials, std::string* source);

// The import both loaders share: checks `scale` (finite, > 0) and the file, then reads it triangulated,
// with identical vertices joined and smooth normals generated where missing. The scene belongs to
// `importer`. InputError naming the path for a bad scale, a missing file, an import failure (with
// assimp's message) or a file without meshes.
const aiScene* ImportModelFile(Assimp::Importer& importer, const std::filesystem::path& path, float scale);

// The triangles of `mesh` for both loaders: faces that are not triangles or index past the vertices are
// skipped; each vertex a triangle uses is added once, in first-use order, by `add_vertex(v)`, which
// returns its index in the output; `mirrored` (a node with a negative determinant) swaps two corners to
// keep the front face counter-clockwise.
std::vector<Eigen::Vector3i> MeshTriangles(const aiMesh& mesh, bool mirrored,
                                           const std::function<int(unsigned vertex)>& add_vertex);

}  // namespace doe::sim
