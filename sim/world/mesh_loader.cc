#include "sim/world/mesh_loader.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <system_error>
#include <vector>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/text.h"

namespace doe::sim {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& path, const std::string& message) {
  throw InputError(path.string() + ": " + message);
}

Eigen::Vector3f ToEigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }

// Appends the triangles of one mesh instance, transformed by world_from_mesh and scaled; returns the
// number of triangles added. Vertices used by no triangle (points, lines) are left out.
size_t AppendInstance(const aiMesh& mesh, const aiMatrix4x4& world_from_mesh, float scale,
                      TriangleMesh* out) {
  const aiMatrix3x3 linear(world_from_mesh);
  const float det = linear.Determinant();
  if (!(std::abs(det) > 1e-30f)) return 0;  // a node that flattens its mesh
  aiMatrix3x3 normal_matrix = linear;
  normal_matrix.Inverse().Transpose();
  const bool mirrored = det < 0.0f;

  const size_t base = out->positions.size();
  const std::vector<Eigen::Vector3i> triangles = MeshTriangles(mesh, mirrored, [&](unsigned v) {
    const int index = static_cast<int>(out->positions.size());
    out->positions.push_back(scale * ToEigen(world_from_mesh * mesh.mVertices[v]));
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    if (mesh.HasNormals()) n = ToEigen(normal_matrix * mesh.mNormals[v]);
    out->normals.push_back(n);
    if (mesh.HasTextureCoords(0)) {
      const aiVector3D& uv = mesh.mTextureCoords[0][v];
      out->uvs.emplace_back(uv.x, 1.0f - uv.y);  // assimp: v = 0 at the bottom; here at the top row
    } else {
      out->uvs.emplace_back(0.0f, 0.0f);
    }
    return index;
  });

  // Normals: unit length; where the file's (or the generated) normal is unusable, the area-weighted
  // normal of the adjacent faces.
  std::vector<Eigen::Vector3f> face_sums(out->positions.size() - base, Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3f& a = out->positions[t[0]];
    const Eigen::Vector3f n = (out->positions[t[1]] - a).cross(out->positions[t[2]] - a);
    for (int k = 0; k < 3; ++k) face_sums[t[k] - base] += n;
  }
  for (size_t i = base; i < out->positions.size(); ++i) {
    Eigen::Vector3f& n = out->normals[i];
    if (!(n.allFinite() && n.norm() > 1e-20f)) n = face_sums[i - base];
    n = (n.allFinite() && n.norm() > 1e-30f) ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitZ();
  }
  out->triangles.insert(out->triangles.end(), triangles.begin(), triangles.end());
  return triangles.size();
}

struct MergeState {
  const aiScene* scene = nullptr;
  float scale = 1.0f;
  LoadedMesh* out = nullptr;
  std::vector<bool> used_materials;
};

void Visit(const aiNode& node, const aiMatrix4x4& world_from_parent, MergeState* state) {
  const aiMatrix4x4 world_from_node = world_from_parent * node.mTransformation;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    if (node.mMeshes[k] >= state->scene->mNumMeshes) continue;
    const aiMesh& mesh = *state->scene->mMeshes[node.mMeshes[k]];
    if (AppendInstance(mesh, world_from_node, state->scale, &state->out->mesh) == 0) continue;
    ++state->out->meshes_merged;
    if (mesh.mMaterialIndex < state->used_materials.size()) state->used_materials[mesh.mMaterialIndex] = true;
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) Visit(*node.mChildren[c], world_from_node, state);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// The texture file a model refers to, or an empty path; `tried` lists what was looked for.
fs::path FindTextureFile(const fs::path& model, std::string reference, std::string* tried) {
  std::replace(reference.begin(), reference.end(), '\\', '/');
  const fs::path folder = model.parent_path();
  const fs::path relative(reference);
  const fs::path direct = (relative.is_absolute() ? relative : folder / relative).lexically_normal();
  *tried = direct.string();
  if (IsFile(direct)) return direct;
  const fs::path name = relative.filename();
  if (name.empty()) return {};
  const fs::path beside = (folder / name).lexically_normal();
  if (beside != direct) *tried += ", " + beside.string();
  if (IsFile(beside)) return beside;
  *tried += " in any letter case";
  std::error_code ec;
  const std::string wanted = Lower(name.string());
  for (fs::directory_iterator it(folder.empty() ? fs::path(".") : folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (Lower(it->path().filename().string()) == wanted && IsFile(it->path())) return it->path();
  }
  return {};
}

cv::Mat DecodeEmbedded(const aiTexture& texture) {
  if (texture.pcData == nullptr || texture.mWidth == 0) return {};
  if (texture.mHeight == 0) {  // compressed (png, jpg, ...): mWidth bytes
    if (texture.mWidth > static_cast<unsigned>(INT_MAX)) return {};
    const cv::Mat bytes(1, static_cast<int>(texture.mWidth), CV_8UC1, texture.pcData);
    return cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  if (texture.mWidth > 65536 || texture.mHeight > 65536) return {};
  // Raw aiTexel rows: b, g, r, a bytes.
  const cv::Mat bgra(static_cast<int>(texture.mHeight), static_cast<int>(texture.mWidth), CV_8UC4,
                     texture.pcData);
  cv::Mat bgr;
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
  return bgr;
}

}  // namespace

cv::Mat LoadModelTexture(const fs::path& model, const aiScene& scene, const std::vector<bool>& used,
                         std::string* source) {
  source->clear();
  for (unsigned m = 0; m < scene.mNumMaterials; ++m) {
    if (m >= used.size() || !used[m]) continue;
    const aiMaterial& material = *scene.mMaterials[m];
    aiString reference;
    if (material.GetTexture(aiTextureType_DIFFUSE, 0, &reference) != AI_SUCCESS &&
        material.GetTexture(aiTextureType_BASE_COLOR, 0, &reference) != AI_SUCCESS)
      continue;
    const std::string name = reference.C_Str();
    if (name.empty()) continue;

    if (const auto [embedded, index] = scene.GetEmbeddedTextureAndIndex(name.c_str()); embedded != nullptr) {
      const std::string what = "embedded texture *" + std::to_string(index);
      cv::Mat texture = DecodeEmbedded(*embedded);
      if (texture.empty())
        Fail(model,
             "cannot decode its " + what + " ('" + name + "', format '" + embedded->achFormatHint + "')");
      *source = model.string() + " " + what;
      return texture;
    }
    if (name[0] == '*')
      Fail(model, "material " + std::to_string(m) + " refers to embedded texture '" + name +
                      "', but the file embeds " + std::to_string(scene.mNumTextures));
    std::string tried;
    const fs::path file = FindTextureFile(model, name, &tried);
    if (file.empty()) Fail(model, "texture '" + name + "' not found (looked for " + tried + ")");
    CheckImageFile(file);
    cv::Mat texture = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (texture.empty()) Fail(model, "cannot read its texture " + file.string());
    *source = file.lexically_normal().string();  // no "./" from the file's reference
    return texture;
  }
  return {};
}

const aiScene* ImportModelFile(Assimp::Importer& importer, const fs::path& path, float scale) {
  if (!(std::isfinite(scale) && scale > 0.0f))
    Fail(path, "scale must be finite and > 0, got " + FormatNumber(scale));
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail(path, "no such file");
  if (!fs::is_regular_file(path, ec)) Fail(path, "not a regular file");
  // assimp reads the whole file into memory and then builds its scene from it: refuse a huge file
  // before it does (the largest common humanoid models are tens of MB).
  CheckFileSize(path, uintmax_t{1} << 30, "a mesh or model file");
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_GenSmoothNormals);
  if (scene == nullptr) Fail(path, std::string("assimp cannot import it: ") + importer.GetErrorString());
  if (scene->mRootNode == nullptr || scene->mNumMeshes == 0) Fail(path, "the file holds no mesh");
  return scene;
}

LoadedMesh LoadMeshFile(const fs::path& path, float scale) {
  Assimp::Importer importer;
  const aiScene* scene = ImportModelFile(importer, path, scale);

  LoadedMesh loaded;
  MergeState state;
  state.scene = scene;
  state.scale = scale;
  state.out = &loaded;
  state.used_materials.assign(scene->mNumMaterials, false);
  Visit(*scene->mRootNode, aiMatrix4x4(), &state);
  if (loaded.mesh.triangles.empty())
    Fail(path, "the file holds no triangles (" + std::to_string(scene->mNumMeshes) +
                   " mesh(es) with only points or lines, or none placed in the scene)");
  DOE_CHECK(loaded.mesh.normals.size() == loaded.mesh.positions.size() &&
                loaded.mesh.uvs.size() == loaded.mesh.positions.size(),
            "merged mesh attributes out of step");
  loaded.texture = LoadModelTexture(path, *scene, state.used_materials, &loaded.texture_source);
  return loaded;
}

std::vector<Eigen::Vector3i> MeshTriangles(const aiMesh& mesh, bool mirrored,
                                           const std::function<int(unsigned vertex)>& add_vertex) {
  std::vector<int> remap(mesh.mNumVertices, -1);
  std::vector<Eigen::Vector3i> triangles;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3) continue;
    if (face.mIndices[0] >= mesh.mNumVertices || face.mIndices[1] >= mesh.mNumVertices ||
        face.mIndices[2] >= mesh.mNumVertices)
      continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& index = remap[face.mIndices[k]];
      if (index < 0) index = add_vertex(face.mIndices[k]);
      tri[k] = index;
    }
    if (mirrored) std::swap(tri[1], tri[2]);
    triangles.push_back(tri);
  }
  return triangles;
}

}  // namespace doe::sim
