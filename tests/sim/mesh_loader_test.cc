#include "sim/world/mesh_loader.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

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

// A 4 x 2 BGR image with a different colour in every pixel.
cv::Mat SmallImage() {
  cv::Mat image(2, 4, CV_8UC3);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 4; ++c)
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(30 * c + 10, 100 * r + 20, 200 - 40 * c);
  return image;
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Index of the vertex at `position`, or -1.
int FindVertex(const TriangleMesh& mesh, const Eigen::Vector3f& position) {
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    if ((mesh.positions[i] - position).norm() < 1e-5f) return static_cast<int>(i);
  return -1;
}

// Unit normals, one uv per vertex, valid indices, and windings that agree with the vertex normals.
void ExpectConsistent(const TriangleMesh& mesh) {
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  for (const Eigen::Vector3f& n : mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(t[k], static_cast<int>(mesh.positions.size()));
    }
}

void ExpectWindingMatchesNormals(const TriangleMesh& mesh) {
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f face =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (int k = 0; k < 3; ++k) EXPECT_GT(face.dot(mesh.normals[t[k]]), 0.0f) << t.transpose();
  }
}

// Two objects sharing one textured material: a quad in z = 0 (normal +z) and a triangle in y = 0
// (normal -y), texture coordinates in OBJ's convention (v = 0 at the image's bottom row).
void WriteObjScene(const fs::path& folder, const std::string& texture_name = "albedo.png") {
  WriteFile(folder / "scene.mtl", "newmtl paint\nKd 1 1 1\nmap_Kd " + texture_name + "\n");
  WriteFile(folder / "scene.obj",
            "mtllib scene.mtl\n"
            "o quad\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\n"
            "vt 0.1 0.2\nvt 0.9 0.2\nvt 0.9 0.7\nvt 0.1 0.7\n"
            "usemtl paint\nf 1/1 2/2 3/3 4/4\n"
            "o tri\nv 5 0 0\nv 6 0 0\nv 5 0 1\n"
            "usemtl paint\nf 5/1 6/2 7/4\n");
}

TEST(MeshLoader, ObjWithMaterialAndTexture) {
  testing::TempDir dir;
  WriteObjScene(dir.path());
  ASSERT_TRUE(cv::imwrite((dir.path() / "albedo.png").string(), SmallImage()));
  const LoadedMesh loaded = LoadMeshFile(dir.path() / "scene.obj");
  const TriangleMesh& mesh = loaded.mesh;
  EXPECT_EQ(mesh.vertex_count(), 7u);
  EXPECT_EQ(mesh.triangle_count(), 3u);
  EXPECT_EQ(loaded.meshes_merged, 2u);
  ExpectConsistent(mesh);
  ExpectWindingMatchesNormals(mesh);
  Eigen::Vector3f lo = mesh.positions[0], hi = mesh.positions[0];
  for (const Eigen::Vector3f& p : mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  EXPECT_TRUE(lo.isApprox(Eigen::Vector3f(0, 0, 0)));
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3f(6, 1, 1)));

  // Generated smooth normals of flat parts; v flipped so that v = 0 is the image's top row.
  const int origin = FindVertex(mesh, {0, 0, 0}), corner = FindVertex(mesh, {2, 1, 0});
  const int apex = FindVertex(mesh, {5, 0, 1});
  ASSERT_GE(origin, 0);
  ASSERT_GE(corner, 0);
  ASSERT_GE(apex, 0);
  EXPECT_TRUE(mesh.normals[origin].isApprox(Eigen::Vector3f(0, 0, 1), 1e-6f));
  EXPECT_TRUE(mesh.normals[apex].isApprox(Eigen::Vector3f(0, -1, 0), 1e-6f));
  EXPECT_NEAR(mesh.uvs[origin].x(), 0.1f, 1e-6f);
  EXPECT_NEAR(mesh.uvs[origin].y(), 0.8f, 1e-6f);  // vt v = 0.2 from the bottom
  EXPECT_NEAR(mesh.uvs[corner].x(), 0.9f, 1e-6f);
  EXPECT_NEAR(mesh.uvs[corner].y(), 0.3f, 1e-6f);
  EXPECT_NEAR(mesh.uvs[apex].y(), 0.3f, 1e-6f);

  EXPECT_TRUE(SameImage(loaded.texture, SmallImage()));
  EXPECT_EQ(fs::path(loaded.texture_source), dir.path() / "albedo.png");
}

TEST(MeshLoader, ScaleMultipliesPositionsOnly) {
  testing::TempDir dir;
  WriteObjScene(dir.path());
  ASSERT_TRUE(cv::imwrite((dir.path() / "albedo.png").string(), SmallImage()));
  const LoadedMesh one = LoadMeshFile(dir.path() / "scene.obj");
  const LoadedMesh big = LoadMeshFile(dir.path() / "scene.obj", 2.5f);
  ASSERT_EQ(big.mesh.vertex_count(), one.mesh.vertex_count());
  for (size_t i = 0; i < one.mesh.vertex_count(); ++i) {
    EXPECT_TRUE(big.mesh.positions[i].isApprox(2.5f * one.mesh.positions[i])) << i;
    EXPECT_TRUE(big.mesh.normals[i].isApprox(one.mesh.normals[i])) << i;
    EXPECT_EQ(big.mesh.uvs[i], one.mesh.uvs[i]) << i;
  }
  EXPECT_NE(FindVertex(big.mesh, {15, 0, 0}), -1);
  EXPECT_NE(FindVertex(big.mesh, {5, 2.5f, 0}), -1);
  EXPECT_THROW(LoadMeshFile(dir.path() / "scene.obj", 0.0f), InputError);
  EXPECT_THROW(LoadMeshFile(dir.path() / "scene.obj", -1.0f), InputError);
}

// One triangle instanced by two nodes: translated by (10, 0, 0), and mirrored in x then moved by
// (0, 5, 0) (a negative determinant, whose winding must be flipped to stay front-facing).
TEST(MeshLoader, AppliesNodeTransformsPerInstance) {
  testing::TempDir dir;
  WriteFile(dir.path() / "nodes.dae", R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-pos">
          <float_array id="tri-pos-array" count="9">0 0 0 1 0 0 0 2 0</float_array>
          <technique_common>
            <accessor source="#tri-pos-array" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="moved"><translate>10 0 0</translate><instance_geometry url="#tri"/></node>
      <node id="parent"><translate>0 5 0</translate>
        <node id="mirrored"><matrix>-1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1</matrix>
          <instance_geometry url="#tri"/></node>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)");
  const LoadedMesh loaded = LoadMeshFile(dir.path() / "nodes.dae");
  EXPECT_EQ(loaded.meshes_merged, 2u);
  ASSERT_EQ(loaded.mesh.triangle_count(), 2u);
  ExpectConsistent(loaded.mesh);
  ExpectWindingMatchesNormals(loaded.mesh);
  for (const Eigen::Vector3f& p :
       {Eigen::Vector3f(10, 0, 0), Eigen::Vector3f(11, 0, 0), Eigen::Vector3f(10, 2, 0),
        Eigen::Vector3f(0, 5, 0), Eigen::Vector3f(-1, 5, 0), Eigen::Vector3f(0, 7, 0)})
    EXPECT_NE(FindVertex(loaded.mesh, p), -1) << p.transpose();
  EXPECT_TRUE(loaded.texture.empty());
  EXPECT_TRUE(loaded.texture_source.empty());
  // A mirror in x keeps the normal +z; only the flipped winding keeps the mirrored face front-facing
  // (checked above).
  EXPECT_TRUE(loaded.mesh.normals[FindVertex(loaded.mesh, {10, 0, 0})].isApprox(Eigen::Vector3f(0, 0, 1)));
  EXPECT_TRUE(loaded.mesh.normals[FindVertex(loaded.mesh, {-1, 5, 0})].isApprox(Eigen::Vector3f(0, 0, 1)));
}

std::string Le32(uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}

template <typename T>
std::string Bytes(const std::vector<T>& values) {
  std::string s(values.size() * sizeof(T), '\0');
  std::memcpy(s.data(), values.data(), s.size());
  return s;
}

// A binary glTF with one triangle and its PNG texture embedded in the binary chunk. glTF puts v = 0
// at the image's top row, as LoadedMesh does, so the uvs must come out as written.
TEST(MeshLoader, GlbWithEmbeddedTexture) {
  testing::TempDir dir;
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", SmallImage(), png));
  std::string bin = Bytes(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});         // 36 bytes
  bin += Bytes(std::vector<float>{0.25f, 0.125f, 0.75f, 0.125f, 0.25f, 0.625f});  // 24 bytes
  bin += Bytes(std::vector<uint16_t>{0, 1, 2}) + std::string(2, '\0');            // 6 + 2 bytes
  bin += std::string(png.begin(), png.end());
  while (bin.size() % 4) bin += '\0';
  std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"material":0}]}],
"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
"textures":[{"source":0}],"images":[{"bufferView":3,"mimeType":"image/png"}],
"buffers":[{"byteLength":)" + std::to_string(bin.size()) + R"(}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},
{"buffer":0,"byteOffset":60,"byteLength":6},{"buffer":0,"byteOffset":68,"byteLength":)" +
                     std::to_string(png.size()) + R"(}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"},
{"bufferView":2,"componentType":5123,"count":3,"type":"SCALAR"}]})";
  while (json.size() % 4) json += ' ';
  const std::string glb = Le32(0x46546C67) + Le32(2) +
                          Le32(static_cast<uint32_t>(28 + json.size() + bin.size())) +
                          Le32(static_cast<uint32_t>(json.size())) + Le32(0x4E4F534A) + json +
                          Le32(static_cast<uint32_t>(bin.size())) + Le32(0x004E4942) + bin;
  WriteFile(dir.path() / "tri.glb", glb);

  const LoadedMesh loaded = LoadMeshFile(dir.path() / "tri.glb");
  ASSERT_EQ(loaded.mesh.triangle_count(), 1u);
  ASSERT_EQ(loaded.mesh.vertex_count(), 3u);
  ExpectConsistent(loaded.mesh);
  ExpectWindingMatchesNormals(loaded.mesh);
  const int a = FindVertex(loaded.mesh, {0, 0, 0}), b = FindVertex(loaded.mesh, {1, 0, 0});
  const int c = FindVertex(loaded.mesh, {0, 1, 0});
  ASSERT_GE(std::min({a, b, c}), 0);
  EXPECT_TRUE(loaded.mesh.uvs[a].isApprox(Eigen::Vector2f(0.25f, 0.125f), 1e-6f)) << loaded.mesh.uvs[a];
  EXPECT_TRUE(loaded.mesh.uvs[b].isApprox(Eigen::Vector2f(0.75f, 0.125f), 1e-6f)) << loaded.mesh.uvs[b];
  EXPECT_TRUE(loaded.mesh.uvs[c].isApprox(Eigen::Vector2f(0.25f, 0.625f), 1e-6f)) << loaded.mesh.uvs[c];
  EXPECT_TRUE(SameImage(loaded.texture, SmallImage()));
  EXPECT_THAT(loaded.texture_source, HasSubstr("tri.glb embedded texture *0"));
}

const fs::path kModels = "/usr/share/assimp/models";

TEST(MeshLoader, DebianTestModels) {
  if (!fs::exists(kModels)) GTEST_SKIP() << kModels << " is absent (Debian package assimp-testmodels)";
  {
    // The skinned humanoid, in its bind pose: 3 meshes, about 5k triangles, no texture.
    const LoadedMesh m = LoadMeshFile(kModels / "X/BCN_Epileptic.X");
    EXPECT_EQ(m.meshes_merged, 3u);
    EXPECT_EQ(m.mesh.triangle_count(), 5126u);
    ExpectConsistent(m.mesh);
    EXPECT_TRUE(m.texture.empty());
  }
  {
    // Textures referenced with Windows separators ('.\wal67ar_small.jpg').
    const LoadedMesh m = LoadMeshFile(kModels / "OBJ/spider.obj");
    EXPECT_EQ(m.mesh.triangle_count(), 1368u);
    EXPECT_GT(m.meshes_merged, 10u);
    ExpectConsistent(m.mesh);
    ASSERT_FALSE(m.texture.empty());
    EXPECT_EQ(m.texture.type(), CV_8UC3);
    EXPECT_EQ(fs::path(m.texture_source).parent_path(), kModels / "OBJ");
  }
  {
    // A texture referenced as 'TEST.PNG' that is stored as test.png.
    const LoadedMesh m = LoadMeshFile(kModels / "3DS/cube_with_diffuse_texture.3DS");
    EXPECT_EQ(m.mesh.triangle_count(), 12u);
    ASSERT_FALSE(m.texture.empty());
    EXPECT_EQ(fs::path(m.texture_source).filename(), "test.png");
  }
  {
    const LoadedMesh m = LoadMeshFile(kModels / "STL/Wuson.stl");
    EXPECT_EQ(m.mesh.triangle_count(), 3732u);
    ExpectConsistent(m.mesh);
    for (const Eigen::Vector2f& uv : m.mesh.uvs) EXPECT_EQ(uv, Eigen::Vector2f(0, 0));  // the file has no uvs
  }
}

TEST(MeshLoader, CesiumManWithEmbeddedTexture) {
  const fs::path path = std::string(DOE_SHARED_DIR) + "/assets/CesiumMan/CesiumMan.glb";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const LoadedMesh m = LoadMeshFile(path);
  EXPECT_EQ(m.mesh.triangle_count(), 4672u);
  ExpectConsistent(m.mesh);
  ASSERT_FALSE(m.texture.empty());
  EXPECT_EQ(m.texture.type(), CV_8UC3);
  EXPECT_GE(m.texture.cols, 256);
  EXPECT_THAT(m.texture_source, HasSubstr("embedded texture *0"));
  // A standing person about 1.5 units tall.
  Eigen::Vector3f lo = m.mesh.positions[0], hi = m.mesh.positions[0];
  for (const Eigen::Vector3f& p : m.mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  EXPECT_GT((hi - lo).maxCoeff(), 1.0f);
  EXPECT_LT((hi - lo).maxCoeff(), 2.5f);
}

void ExpectInputError(const fs::path& path, const std::string& detail) {
  try {
    LoadMeshFile(path);
    ADD_FAILURE() << "loaded " << path;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr(detail));
  }
}

TEST(MeshLoader, BadInputIsAnInputErrorNamingThePath) {
  testing::TempDir dir;
  ExpectInputError(dir.path() / "missing.obj", "no such file");

  std::string noise;
  uint64_t state = 12345;
  for (int i = 0; i < 4096; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    noise += static_cast<char>(state >> 56);
  }
  WriteFile(dir.path() / "garbage.glb", noise);
  ExpectInputError(dir.path() / "garbage.glb", "assimp cannot import it");
  WriteFile(dir.path() / "garbage.obj", "this is not\na model\n");
  ExpectInputError(dir.path() / "garbage.obj", "no mesh");

  WriteFile(dir.path() / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectInputError(dir.path() / "points.obj", "no triangles");

  WriteObjScene(dir.path(), "nowhere.png");
  ExpectInputError(dir.path() / "scene.obj", "nowhere.png");
  WriteFile(dir.path() / "broken.png", "not a png");
  WriteObjScene(dir.path(), "broken.png");
  ExpectInputError(dir.path() / "scene.obj", (dir.path() / "broken.png").string());
}

}  // namespace
}  // namespace doe::sim
