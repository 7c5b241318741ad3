// Procedural textures, meshes and the built-in office.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "core/error.h"
#include "sim/dataset/world_builder.h"
#include "sim/scene/scene.h"
#include "sim/world/office.h"
#include "sim/world/procedural_meshes.h"
#include "sim/world/procedural_textures.h"

namespace doe::sim {
namespace {

using ::testing::HasSubstr;

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// ---- Noise and random numbers -------------------------------------------------------------------

TEST(Rng, IsSplitMix64) {
  // Reference outputs of splitmix64 seeded with 0.
  Rng rng(0);
  EXPECT_EQ(rng.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(rng.Next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(rng.Next(), 0x06c45d188009454fULL);
}

TEST(Rng, RangesAndCoverage) {
  Rng rng(42);
  std::vector<int> hits(7, 0);
  double sum = 0;
  for (int i = 0; i < 70000; ++i) {
    const int k = rng.Int(-3, 3);
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 3);
    ++hits[static_cast<size_t>(k + 3)];
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  for (int h : hits) EXPECT_NEAR(h, 10000, 400);
  EXPECT_NEAR(sum / 70000, 0.5, 0.005);
  Rng a(5), b(5);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.Next(), b.Next());
}

TEST(Noise, ValueNoiseIsInUnitRangeAndPeriodic) {
  float lo = 1, hi = 0;
  for (int i = 0; i < 4000; ++i) {
    const float x = 0.37f * i, y = 0.11f * i + 0.5f;
    const float v = ValueNoise(x, y, 3);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
  EXPECT_LT(lo, 0.1f);  // it spans the range
  EXPECT_GT(hi, 0.9f);
  for (float x : {0.25f, 1.5f, 3.75f})
    for (float y : {0.125f, 2.5f}) {
      EXPECT_EQ(ValueNoise(x + 8.0f, y, 9, 8, 4), ValueNoise(x, y, 9, 8, 4));
      EXPECT_EQ(ValueNoise(x, y + 4.0f, 9, 8, 4), ValueNoise(x, y, 9, 8, 4));
      EXPECT_EQ(Fbm(x + 4.0f, y + 4.0f, 9, 4, 0.5f, 4, 4), Fbm(x, y, 9, 4, 0.5f, 4, 4));
    }
  EXPECT_NE(ValueNoise(0.3f, 0.3f, 1), ValueNoise(0.3f, 0.3f, 2));
}

TEST(Noise, GradientNoiseVanishesOnTheLatticeAndIsCentred) {
  for (int i = -5; i < 5; ++i) EXPECT_EQ(GradientNoise(static_cast<float>(i), 3.0f, 11), 0.0f);
  double sum = 0, sum2 = 0;
  float peak = 0;
  const int n = 200 * 200;
  for (int i = 0; i < n; ++i) {
    const float v = Fbm((i % 200) * 0.173f, (i / 200) * 0.173f, 5, 5);
    sum += v;
    sum2 += v * v;
    peak = std::max(peak, std::abs(v));
  }
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  EXPECT_GT(std::sqrt(sum2 / n), 0.15);  // not flat
  EXPECT_LT(peak, 1.6f);
}

// ---- Textures -----------------------------------------------------------------------------------

struct NamedTexture {
  std::string name;
  std::function<cv::Mat(cv::Size, uint64_t)> make;
};

std::vector<NamedTexture> AllTextures() {
  return {
      {"noise", [](cv::Size s, uint64_t seed) { return NoiseTexture(s, seed); }},
      {"wood", [](cv::Size s, uint64_t seed) { return WoodTexture(s, seed); }},
      {"floor_boards",
       [](cv::Size s, uint64_t seed) {
         WoodOptions o;
         o.planks = 6;
         return WoodTexture(s, seed, o);
       }},
      {"fabric", [](cv::Size s, uint64_t seed) { return FabricTexture(s, seed); }},
      {"carpet", [](cv::Size s, uint64_t seed) { return CarpetTexture(s, seed); }},
      {"plaster", [](cv::Size s, uint64_t seed) { return PlasterTexture(s, seed); }},
      {"metal", [](cv::Size s, uint64_t seed) { return MetalTexture(s, seed); }},
      {"cardboard", [](cv::Size s, uint64_t seed) { return CardboardTexture(s, seed); }},
      {"poster", [](cv::Size s, uint64_t seed) { return PosterTexture(s, seed); }},
      {"screen", [](cv::Size s, uint64_t seed) { return ScreenTexture(s, seed); }},
      {"book_spines", [](cv::Size s, uint64_t seed) { return BookSpinesTexture(s, seed, 8); }},
      {"keyboard", [](cv::Size s, uint64_t seed) { return KeyboardTexture(s, seed); }},
      {"whiteboard", [](cv::Size s, uint64_t seed) { return WhiteboardTexture(s, seed); }},
      {"leaves", [](cv::Size s, uint64_t seed) { return LeavesTexture(s, seed); }},
  };
}

// The noise memoises its cells' corner hashes per thread (a 64-entry table): whatever the order of
// the calls, whichever entries collide, and on a thread with an empty table, every value is the same.
TEST(Noise, ValuesDoNotDependOnTheOrderOfCallsOrTheThread) {
  struct Point {
    float x, y;
    uint64_t seed;
    int px, py;
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coordinate(-3.0f, 3.0f);  // few cells: each seen with many seeds and periods
  std::mt19937_64 rng64(5);
  std::vector<uint64_t> seeds(40);  // 64-bit seeds, as Fbm's octaves use (small ones never collide in the table)
  for (uint64_t& seed : seeds) seed = rng64();
  std::vector<Point> points;
  for (int i = 0; i < 20000; ++i)
    points.push_back({coordinate(rng), coordinate(rng), seeds[rng() % 40], static_cast<int>(rng() % 3) * 4,
                      static_cast<int>(rng() % 3) * 8});
  const auto values = [](const std::vector<Point>& ps) {
    std::vector<std::pair<float, float>> v;
    for (const Point& p : ps) v.emplace_back(GradientNoise(p.x, p.y, p.seed, p.px, p.py), ValueNoise(p.x, p.y, p.seed, p.px, p.py));
    return v;
  };
  // In order along rows (the cache hits), then shuffled (it misses and evicts), then on a new thread.
  std::vector<Point> sorted = points;
  std::sort(sorted.begin(), sorted.end(), [](const Point& a, const Point& b) { return std::tie(a.seed, a.y, a.x) < std::tie(b.seed, b.y, b.x); });
  const auto in_order = values(sorted);
  std::vector<size_t> order(sorted.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Point> shuffled;
  for (size_t i : order) shuffled.push_back(sorted[i]);
  const auto out_of_order = values(shuffled);
  std::vector<std::pair<float, float>> on_thread;
  std::thread([&] { on_thread = values(sorted); }).join();
  for (size_t k = 0; k < order.size(); ++k) {
    ASSERT_EQ(std::memcmp(&out_of_order[k], &in_order[order[k]], sizeof(in_order[0])), 0) << k;
    ASSERT_EQ(std::memcmp(&on_thread[k], &in_order[k], sizeof(in_order[0])), 0) << k;
  }
}

TEST(ProceduralTextures, DeterministicBySeedAndSized) {
  for (const NamedTexture& t : AllTextures())
    for (const cv::Size size : {cv::Size(160, 96), cv::Size(64, 200)}) {
      const cv::Mat a = t.make(size, 17), b = t.make(size, 17), c = t.make(size, 18);
      EXPECT_EQ(a.size(), size) << t.name;
      EXPECT_EQ(a.type(), CV_8UC3) << t.name;
      EXPECT_TRUE(SameBytes(a, b)) << t.name << ": same seed, different bytes";
      EXPECT_FALSE(SameBytes(a, c)) << t.name << ": different seeds, same bytes";
    }
}

TEST(ProceduralTextures, CheckerIsExactAndBgr) {
  const cv::Mat m = CheckerTexture({64, 32}, 4, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  ASSERT_EQ(m.size(), cv::Size(64, 32));
  EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));   // red, stored BGR
  EXPECT_EQ(m.at<cv::Vec3b>(0, 16), cv::Vec3b(255, 0, 0));  // blue
  EXPECT_EQ(m.at<cv::Vec3b>(15, 15), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(m.at<cv::Vec3b>(16, 15), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(m.at<cv::Vec3b>(31, 63), cv::Vec3b(0, 0, 255));  // cell (3, 1): odd + odd = even
}

// The mean colour (rgb, 0..1) of an 8-bit BGR image, and its grey standard deviation (0..255).
std::pair<Eigen::Vector3f, double> MeanAndContrast(const cv::Mat& bgr) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(bgr, mean, stddev);
  const double grey = (stddev[0] + stddev[1] + stddev[2]) / 3;
  return {Eigen::Vector3f(mean[2], mean[1], mean[0]) / 255.0f, grey};
}

TEST(ProceduralTextures, MaterialsKeepTheirColour) {
  WoodOptions wood;
  wood.rgb = {0.6f, 0.4f, 0.25f};
  const auto [wood_mean, wood_contrast] = MeanAndContrast(WoodTexture({256, 256}, 1, wood));
  EXPECT_NEAR(wood_mean.x(), 0.6f, 0.1f);
  EXPECT_GT(wood_mean.x(), wood_mean.y());  // brown: r > g > b
  EXPECT_GT(wood_mean.y(), wood_mean.z());
  EXPECT_GT(wood_contrast, 6.0);  // rings and grain
  PlasterOptions paint;
  paint.rgb = {0.8f, 0.82f, 0.7f};
  const auto [wall_mean, wall_contrast] = MeanAndContrast(PlasterTexture({256, 256}, 1, paint));
  EXPECT_NEAR(wall_mean.x(), 0.8f, 0.04f);
  EXPECT_NEAR(wall_mean.z(), 0.7f, 0.04f);
  EXPECT_LT(wall_contrast, 12.0);  // subtle
  EXPECT_GT(wall_contrast, 1.5);   // but not flat
  FabricOptions fabric;
  fabric.rgb = fabric.rgb2 = {0.2f, 0.3f, 0.5f};
  const auto [cloth_mean, cloth_contrast] = MeanAndContrast(FabricTexture({256, 256}, 1, fabric));
  EXPECT_NEAR(cloth_mean.z(), 0.5f * 0.8f, 0.1f);  // threads are shaded darker at their edges
  EXPECT_GT(cloth_mean.z(), cloth_mean.x());
}

// Mean absolute difference between columns a and b (BGR bytes).
double ColumnDifference(const cv::Mat& m, int a, int b) {
  double sum = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int c = 0; c < 3; ++c) sum += std::abs(m.at<cv::Vec3b>(y, a)[c] - m.at<cv::Vec3b>(y, b)[c]);
  return sum / (3.0 * m.rows);
}

// Wrapped, the last column continues into the first no more abruptly than any two neighbouring columns.
void ExpectSeamlessAcrossX(const std::string& name, const cv::Mat& m) {
  double largest = 0;
  for (int x = 1; x < m.cols; ++x) largest = std::max(largest, ColumnDifference(m, x - 1, x));
  EXPECT_LT(ColumnDifference(m, m.cols - 1, 0), 1.1 * largest + 0.5) << name;
}

TEST(ProceduralTextures, TilingMaterialsAreSeamless) {
  WoodOptions boards;
  boards.planks = 4;
  const std::vector<std::pair<std::string, cv::Mat>> tiles = {
      {"wood", WoodTexture({256, 256}, 3)},       {"floor_boards", WoodTexture({256, 256}, 3, boards)},
      {"fabric", FabricTexture({256, 256}, 3)},   {"carpet", CarpetTexture({256, 256}, 3)},
      {"plaster", PlasterTexture({256, 256}, 3)}, {"metal", MetalTexture({256, 256}, 3)},
      {"noise", NoiseTexture({256, 256}, 3)}};
  for (const auto& [name, m] : tiles) {
    ExpectSeamlessAcrossX(name, m);
    if (name != "wood") {  // a solid wood piece has an edge across its height
      cv::Mat turned;
      cv::transpose(m, turned);
      ExpectSeamlessAcrossX(name + " (y)", turned);
    }
  }
}

int OrbCount(const cv::Mat& image) {
  std::vector<cv::KeyPoint> keypoints;
  cv::ORB::create(1000)->detect(image, keypoints);
  return static_cast<int>(keypoints.size());
}

TEST(ProceduralTextures, OrbFindsManyFeatures) {
  // Measured on this machine for seeds 1..8: poster and screen 1000 (the cap), wood 726-809,
  // fabric 581-602. The thresholds leave margin.
  const cv::Size size(512, 512);
  for (uint64_t seed : {1, 2, 3}) {
    const int poster = OrbCount(PosterTexture(size, seed)), screen = OrbCount(ScreenTexture(size, seed));
    const int wood = OrbCount(WoodTexture(size, seed)), fabric = OrbCount(FabricTexture(size, seed));
    std::cout << "ORB(1000) on 512x512, seed " << seed << ": poster " << poster << ", screen " << screen
              << ", wood " << wood << ", fabric " << fabric << "\n";
    if (seed == 1) {
      RecordProperty("orb_poster", poster);
      RecordProperty("orb_screen", screen);
      RecordProperty("orb_wood", wood);
      RecordProperty("orb_fabric", fabric);
    }
    EXPECT_GE(poster, 800);
    EXPECT_GE(screen, 800);
    EXPECT_GE(wood, 500);
    EXPECT_GE(fabric, 400);
  }
  // A flat image has none: the count measures the texture, not the detector.
  EXPECT_EQ(OrbCount(cv::Mat(size, CV_8UC3, cv::Scalar(90, 120, 150))), 0);
}

TEST(ProceduralTextures, OptionsAreValidated) {
  auto expect_error = [](const std::function<void()>& f, const std::string& field) {
    try {
      f();
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
  };
  WoodOptions wood;
  wood.planks = 0;
  expect_error([&] { wood.Check(); }, "planks = 0");
  wood = {};
  wood.rgb = {1.5f, 0, 0};
  expect_error([&] { WoodTexture({8, 8}, 1, wood); }, "rgb");
  FabricOptions fabric;
  fabric.thread_px = 1;
  expect_error([&] { fabric.Check(); }, "thread_px = 1");
  CarpetOptions carpet;
  carpet.tiles = 0;
  expect_error([&] { carpet.Check(); }, "tiles = 0");
  PlasterOptions plaster;
  plaster.stains = -1;
  expect_error([&] { plaster.Check(); }, "stains");
  MetalOptions metal;
  metal.brushed = 2;
  expect_error([&] { metal.Check(); }, "brushed");
  NoiseOptions noise;
  noise.octaves = 0;
  expect_error([&] { noise.Check(); }, "octaves = 0");
  expect_error([] { PlasterTexture({0, 10}, 1); }, "0x10");
  expect_error([] { PosterTexture({8, 8}, 1); }, "at least 16x16");
  expect_error([] { BookSpinesTexture({64, 64}, 1, 17); }, "count = 17");
  expect_error([] { CheckerTexture({8, 8}, 0); }, "cells = 0");
}

// ---- Meshes -------------------------------------------------------------------------------------

struct MeshStats {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(1e9f), max = Eigen::Vector3f::Constant(-1e9f);
  Eigen::Vector3f area_normal = Eigen::Vector3f::Zero();  // sum of area x geometric normal
  double volume = 0;                                      // divergence theorem (closed meshes)
  double area = 0;
  int inconsistent = 0;  // triangles whose winding disagrees with their vertex normals
  int degenerate = 0;
};

MeshStats Stats(const TriangleMesh& m) {
  MeshStats s;
  for (const Eigen::Vector3f& p : m.positions) {
    s.min = s.min.cwiseMin(p);
    s.max = s.max.cwiseMax(p);
  }
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3f a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
    const Eigen::Vector3f cross = (b - a).cross(c - a);  // 2 x area x normal
    if (cross.norm() < 1e-12f) {
      ++s.degenerate;
      continue;
    }
    s.area += 0.5 * cross.norm();
    s.area_normal += 0.5f * cross;
    s.volume += a.cast<double>().dot((b - a).cast<double>().cross((c - a).cast<double>())) / 6.0;
    const Eigen::Vector3f n = m.normals[t[0]] + m.normals[t[1]] + m.normals[t[2]];
    if (cross.dot(n) <= 0) ++s.inconsistent;
  }
  return s;
}

TEST(ProceduralMeshes, QuadTessellationAndUvs) {
  MeshMapping mapping;
  mapping.texture_size = {0.5f, 0.25f};
  mapping.max_edge = 0.25f;
  const TriangleMesh q = MakeQuad({1, 2, 3}, {2, 0, 0}, {0, 0, 1}, mapping);
  EXPECT_EQ(MeshProblem(q), "");
  EXPECT_EQ(q.triangle_count(), 2u * 8 * 4);
  EXPECT_EQ(q.vertex_count(), 9u * 5);
  for (const Eigen::Vector3f& n : q.normals) EXPECT_TRUE(n.isApprox(Eigen::Vector3f(0, -1, 0)));  // x cross z
  // Bottom-left corner: u = 0, v = height / size_v; top-right: u = width / size_u, v = 0.
  EXPECT_TRUE(q.uvs.front().isApprox(Eigen::Vector2f(0, 4)));
  EXPECT_TRUE(q.positions.back().isApprox(Eigen::Vector3f(3, 2, 4)));
  EXPECT_TRUE(q.uvs.back().isApprox(Eigen::Vector2f(4, 0)));
  const MeshStats s = Stats(q);
  EXPECT_EQ(s.inconsistent, 0);
  EXPECT_NEAR(s.area, 2.0, 1e-5);
  EXPECT_EQ(MakeQuad({0, 0, 0}, {1, 0, 0}, {0, 1, 0}).triangle_count(), 2u);  // no tessellation
  EXPECT_THROW(MakeQuad({0, 0, 0}, {1, 0, 0}, {2, 0, 0}), InputError);        // parallel edges
}

TEST(ProceduralMeshes, BoxIsClosedAndOutward) {
  const Eigen::Vector3f min(-0.5f, 0.2f, 0.0f), max(1.5f, 1.0f, 0.3f);
  for (float edge : {0.0f, 0.1f}) {
    const TriangleMesh box = MakeBox(min, max, TiledMapping(0.5f, edge));
    EXPECT_EQ(MeshProblem(box), "");
    // Cells: 2 x 0.8 (top, bottom), 2 x 0.3 (front, back), 0.8 x 0.3 (sides).
    const size_t cells = edge == 0 ? 6 : 2 * (20 * 8) + 2 * (20 * 3) + 2 * (8 * 3);
    EXPECT_EQ(box.triangle_count(), 2 * cells);
    const MeshStats s = Stats(box);
    EXPECT_TRUE(s.min.isApprox(min));
    EXPECT_TRUE(s.max.isApprox(max));
    EXPECT_LT(s.area_normal.norm(), 1e-5f);
    EXPECT_NEAR(s.volume, 2.0 * 0.8 * 0.3, 1e-6);  // positive: outward
    EXPECT_EQ(s.inconsistent, 0);
    const Eigen::Vector3f centre = 0.5f * (min + max);
    for (const Eigen::Vector3i& t : box.triangles) {
      const Eigen::Vector3f c = (box.positions[t[0]] + box.positions[t[1]] + box.positions[t[2]]) / 3;
      EXPECT_GT((c - centre).dot(box.normals[t[0]]), 0.0f);
    }
  }
  // Only the top face, mapped so that one texture covers 0.5 m: uv spans size / 0.5.
  const TriangleMesh top = MakeBox(min, max, TiledMapping(0.5f), kBoxZMax);
  ASSERT_EQ(top.triangle_count(), 2u);
  Eigen::Vector2f uv_max = Eigen::Vector2f::Zero();
  for (size_t i = 0; i < top.vertex_count(); ++i) {
    EXPECT_TRUE(top.normals[i].isApprox(Eigen::Vector3f::UnitZ()));
    uv_max = uv_max.cwiseMax(top.uvs[i]);
  }
  EXPECT_TRUE(uv_max.isApprox(Eigen::Vector2f(4.0f, 1.6f)));
  EXPECT_THROW(MakeBox(min, Eigen::Vector3f(1.5f, 0.2f, 0.3f)), InputError);  // zero depth
}

TEST(ProceduralMeshes, RoomFacesInward) {
  const Eigen::Vector3f min(-3, -2.5f, 0), max(3, 2.5f, 2.8f);
  const RoomMeshes room =
      MakeRoom(min, max, TiledMapping(1.0f, 0.5f), TiledMapping(1.4f, 0.5f), TiledMapping(1.2f, 0.5f));
  const Eigen::Vector3f centre = 0.5f * (min + max);
  const std::vector<std::pair<const TriangleMesh*, Eigen::Vector3f>> parts = {
      {&room.floor, {0, 0, 1}},      {&room.ceiling, {0, 0, -1}},   {&room.wall_north, {0, -1, 0}},
      {&room.wall_south, {0, 1, 0}}, {&room.wall_east, {-1, 0, 0}}, {&room.wall_west, {1, 0, 0}}};
  double volume = 0;
  for (const auto& [mesh, normal] : parts) {
    EXPECT_EQ(MeshProblem(*mesh), "");
    const MeshStats s = Stats(*mesh);
    EXPECT_EQ(s.inconsistent, 0);
    EXPECT_TRUE(s.area_normal.normalized().isApprox(normal, 1e-5f));
    for (const Eigen::Vector3f& n : mesh->normals) EXPECT_TRUE(n.isApprox(normal));
    EXPECT_GT((centre - 0.5f * (s.min + s.max)).dot(normal), 0.0f);
    volume += s.volume;
  }
  EXPECT_NEAR(volume, -6.0 * 5.0 * 2.8, 1e-3);  // a closed box, seen from inside
  EXPECT_EQ(room.floor.triangle_count(), 2u * 12 * 10);
  EXPECT_EQ(room.wall_north.triangle_count(), 2u * 12 * 6);
  // Walls are mapped upright: v = 0 along the top edge.
  for (size_t i = 0; i < room.wall_east.vertex_count(); ++i)
    if (room.wall_east.positions[i].z() == max.z()) {
      EXPECT_NEAR(room.wall_east.uvs[i].y(), 0.0f, 1e-6);
    }
  // With an overlap the walls reach behind their neighbours.
  const RoomMeshes sealed = MakeRoom(min, max, {}, {}, {}, 0.01f);
  const MeshStats north = Stats(sealed.wall_north);
  EXPECT_NEAR(north.min.x(), -3.01f, 1e-5);
  EXPECT_NEAR(north.max.z(), 2.81f, 1e-5);
  EXPECT_NEAR(Stats(sealed.floor).max.x(), 3.0f, 1e-6);
}

TEST(ProceduralMeshes, CylinderVolumeAndCounts) {
  CylinderShape shape;
  shape.radius_bottom = 0.3f;
  shape.radius_top = 0.2f;
  shape.height = 0.8f;
  shape.segments = 32;
  const TriangleMesh frustum = MakeCylinder(shape, TiledMapping(0.5f, 0.1f));
  EXPECT_EQ(MeshProblem(frustum), "");
  // Side: 32 x ceil(slant 0.806 / 0.1) = 9 rings; caps: 3 and 2 rings.
  EXPECT_EQ(frustum.triangle_count(), 2u * 32 * 9 + 32u * (2 * 3 - 1) + 32u * (2 * 2 - 1));
  const MeshStats s = Stats(frustum);
  EXPECT_EQ(s.inconsistent, 0);
  EXPECT_EQ(s.degenerate, 0);
  EXPECT_LT(s.area_normal.norm(), 1e-5f);
  // Exact volume of a frustum over a regular 32-gon: h/3 (A1 + A2 + sqrt(A1 A2)).
  const double k = 0.5 * 32 * std::sin(2 * M_PI / 32);
  const double a1 = k * 0.09, a2 = k * 0.04;
  EXPECT_NEAR(s.volume, 0.8 / 3 * (a1 + a2 + std::sqrt(a1 * a2)), 1e-5);
  EXPECT_NEAR(s.min.z(), 0.0f, 1e-7);
  EXPECT_NEAR(s.max.z(), 0.8f, 1e-6);
  EXPECT_NEAR(s.max.x(), 0.3f, 1e-6);
  // Side normals point outward and tilt up because the top is narrower.
  for (size_t i = 0; i < frustum.vertex_count(); ++i) {
    const Eigen::Vector3f& p = frustum.positions[i];
    const Eigen::Vector3f& n = frustum.normals[i];
    if (std::abs(n.z()) < 0.9f) {
      EXPECT_GT(n.head<2>().dot(p.head<2>()), 0.0f);
      EXPECT_NEAR(n.z(), 0.1f / std::hypot(0.8f, 0.1f), 1e-5);
    }
  }
  shape.cap_top = shape.cap_bottom = false;
  EXPECT_EQ(MakeCylinder(shape).triangle_count(), 2u * 32);
  shape.segments = 2;
  EXPECT_THROW(MakeCylinder(shape), InputError);
}

TEST(ProceduralMeshes, SphereAndTube) {
  const TriangleMesh sphere = MakeSphere(0.5f, 48, 24);
  EXPECT_EQ(MeshProblem(sphere), "");
  EXPECT_EQ(sphere.triangle_count(), 2u * 48 * 24 - 2 * 48);  // one triangle per segment at the poles
  const MeshStats s = Stats(sphere);
  EXPECT_EQ(s.inconsistent, 0);
  EXPECT_EQ(s.degenerate, 0);
  EXPECT_NEAR(s.volume, 4.0 / 3.0 * M_PI * 0.125, 0.02 * 4.0 / 3.0 * M_PI * 0.125);
  for (const Eigen::Vector3f& p : sphere.positions) EXPECT_NEAR(p.norm(), 0.5f, 1e-6);

  const Eigen::Vector3f a(0.1f, 0.2f, 0.3f), b(0.6f, -0.2f, 0.9f);
  const TriangleMesh tube = MakeTube(a, b, 0.05f, 24);
  EXPECT_EQ(MeshProblem(tube), "");
  const MeshStats t = Stats(tube);
  EXPECT_EQ(t.inconsistent, 0);
  const double length = (b - a).norm();
  EXPECT_NEAR(t.volume, 0.5 * 24 * std::sin(2 * M_PI / 24) * 0.0025 * length, 1e-6);
  const Eigen::Vector3f axis = (b - a).normalized();
  for (const Eigen::Vector3f& p : tube.positions) {
    const float along = (p - a).dot(axis);
    EXPECT_GE(along, -1e-5f);
    EXPECT_LE(along, length + 1e-5f);
    EXPECT_LE((p - a - along * axis).norm(), 0.05f + 1e-5f);
  }
}

TEST(ProceduralMeshes, PlacedAndValidation) {
  const TriangleMesh box = Placed(MakeBox({0, 0, 0}, {1, 2, 1}), static_cast<float>(M_PI / 2), {5, 0, 0});
  const MeshStats s = Stats(box);
  EXPECT_TRUE(s.min.isApprox(Eigen::Vector3f(3, 0, 0), 1e-5f));  // (x, y) -> (-y, x), then + (5, 0, 0)
  EXPECT_TRUE(s.max.isApprox(Eigen::Vector3f(5, 1, 1), 1e-5f));
  MeshMapping bad;
  bad.texture_size = {0.0f, 1.0f};
  try {
    MakeQuad({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("texture_size"));
  }
  EXPECT_THROW(MakeQuad({0, 0, 0}, {100, 0, 0}, {0, 100, 0}, TiledMapping(1.0f, 1e-3f)), InputError);
  TriangleMesh broken = MakeBox({0, 0, 0}, {1, 1, 1});
  broken.normals[3] *= 2.0f;
  EXPECT_THAT(MeshProblem(broken), HasSubstr("normal 3"));
  broken.uvs.pop_back();
  EXPECT_THAT(MeshProblem(broken), HasSubstr("uvs"));
}

// ---- The office ---------------------------------------------------------------------------------

const std::vector<Object>& DefaultOffice() {
  static const std::vector<Object> office = BuildOffice(OfficeOptions{});
  return office;
}

size_t Triangles(const std::vector<Object>& objects) {
  size_t n = 0;
  for (const Object& o : objects) n += o.triangle_count();
  return n;
}

// Calls f(object, world position) for every vertex.
void ForEachVertex(const std::vector<Object>& objects,
                   const std::function<void(const Object&, const Eigen::Vector3d&)>& f) {
  for (const Object& o : objects)
    for (const Surface& s : o.surfaces)
      for (const Eigen::Vector3f& p : s.mesh.positions) f(o, o.world_from_object * p.cast<double>());
}

TEST(Office, TriangleBudgetAndStructure) {
  const std::vector<Object>& office = DefaultOffice();
  const size_t triangles = Triangles(office);
  std::cout << "office: " << office.size() << " objects, " << triangles << " triangles\n";
  RecordProperty("triangles", static_cast<int>(triangles));
  EXPECT_GE(triangles, 80000u);
  EXPECT_LE(triangles, 130000u);
  std::set<std::string> names;
  std::multiset<std::string> classes;
  for (const Object& o : office) {
    EXPECT_TRUE(names.insert(o.name).second) << "duplicate name " << o.name;
    classes.insert(o.class_name);
    EXPECT_EQ(o.instance_id, 0) << o.name;
    EXPECT_FALSE(o.dynamic) << o.name;
    EXPECT_GE(o.surfaces.size(), 1u) << o.name;
    for (const Surface& s : o.surfaces) {
      EXPECT_NE(s.texture, nullptr) << o.name;
      EXPECT_EQ(MeshProblem(s.mesh), "") << o.name;
      EXPECT_GT(s.mesh.triangle_count(), 0u) << o.name;
      EXPECT_EQ(Stats(s.mesh).inconsistent, 0) << o.name;
    }
  }
  for (const char* name : {"floor", "ceiling", "wall_north", "wall_south", "wall_east", "wall_west", "desk_1",
                           "desk_2", "monitor_1", "monitor_2", "keyboard_1", "chair_1", "chair_2", "shelf_1",
                           "poster_1", "poster_4", "box_1"})
    EXPECT_EQ(names.count(name), 1u) << name;
  EXPECT_EQ(classes.count("wall"), 4u);
  EXPECT_EQ(classes.count("desk"), 2u);
  EXPECT_EQ(classes.count("chair"), 2u);
  EXPECT_GE(classes.count("monitor"), 2u);
  // A monitor has a frame and a screen.
  for (const Object& o : office)
    if (o.class_name == "monitor") {
      EXPECT_EQ(o.surfaces.size(), 2u) << o.name;
    }
}

TEST(Office, EverythingIsInsideTheRoom) {
  const OfficeOptions options;
  const double tolerance = 0.01;
  Eigen::AlignedBox3d room(
      Eigen::Vector3d(-options.width / 2, -options.depth / 2, 0.0) - Eigen::Vector3d::Constant(tolerance),
      Eigen::Vector3d(options.width / 2, options.depth / 2, options.height) +
          Eigen::Vector3d::Constant(tolerance));
  int outside = 0;
  ForEachVertex(DefaultOffice(), [&](const Object& o, const Eigen::Vector3d& p) {
    if (!room.contains(p) && outside++ < 5) ADD_FAILURE() << o.name << " has a vertex at " << p.transpose();
  });
  EXPECT_EQ(outside, 0);
}

// Bounding box (x, y) of the desks and what belongs to them; then checks that the 1.2 m ring around it
// holds no other furniture below head height, that it fits the room and matches the plan.
void ExpectFreeWalkway(const OfficeOptions& options, const std::vector<Object>& office) {
  const std::set<std::string> workplace = {"desk", "chair", "monitor", "keyboard", "mouse"};
  const std::set<std::string> structure = {"floor", "ceiling", "wall"};
  Eigen::AlignedBox2d area;
  ForEachVertex(office, [&](const Object& o, const Eigen::Vector3d& p) {
    if (workplace.count(o.class_name)) area.extend(p.head<2>());
  });
  ASSERT_FALSE(area.isEmpty());
  const OfficeLayout layout = PlanOffice(options);
  const Eigen::Vector2d float_rounding = Eigen::Vector2d::Constant(1e-5);
  EXPECT_TRUE(
      Eigen::AlignedBox2d(layout.desk_area.min() - float_rounding, layout.desk_area.max() + float_rounding)
          .contains(area))
      << "desks outside the planned area";
  EXPECT_GE(layout.walkway_width, 1.2);
  Eigen::AlignedBox2d ring(area.min() - Eigen::Vector2d::Constant(1.2),
                           area.max() + Eigen::Vector2d::Constant(1.2));
  const Eigen::AlignedBox2d floor(Eigen::Vector2d(-options.width / 2, -options.depth / 2),
                                  Eigen::Vector2d(options.width / 2, options.depth / 2));
  EXPECT_TRUE(floor.contains(ring)) << "the walkway leaves the room";
  int blocked = 0;
  ForEachVertex(office, [&](const Object& o, const Eigen::Vector3d& p) {
    if (workplace.count(o.class_name) || structure.count(o.class_name) || p.z() > 2.2) return;
    if (ring.contains(p.head<2>()) && !area.contains(p.head<2>()) && blocked++ < 5)
      ADD_FAILURE() << o.name << " blocks the walkway at " << p.transpose();
  });
  EXPECT_EQ(blocked, 0);
  ASSERT_EQ(layout.walk_loop.size(), 4u);
  for (const Eigen::Vector2d& corner : layout.walk_loop) {
    EXPECT_TRUE(ring.contains(corner));
    EXPECT_FALSE(area.contains(corner));
  }
}

TEST(Office, WalkwayAroundTheDesksIsFree) {
  const OfficeOptions options;
  ExpectFreeWalkway(options, DefaultOffice());
  // Desks stand in the back half, so that a camera at (0, -1.8, 1.3) sees them.
  ForEachVertex(DefaultOffice(), [&](const Object& o, const Eigen::Vector3d& p) {
    if (o.class_name == "desk") {
      EXPECT_GT(p.y(), -0.5) << o.name;
    }
  });
}

TEST(Office, OtherSizesKeepTheWalkway) {
  for (const auto& [desks, width, depth] :
       std::vector<std::tuple<int, double, double>>{{1, 5.0, 4.5}, {5, 9.0, 7.0}}) {
    OfficeOptions options;
    options.desks = desks;
    options.width = width;
    options.depth = depth;
    options.seed = 3;
    options.detail = 0.5;
    const std::vector<Object> office = BuildOffice(options);
    int count = 0;
    for (const Object& o : office) count += o.class_name == "desk";
    EXPECT_EQ(count, desks);
    SCOPED_TRACE("desks = " + std::to_string(desks));
    ExpectFreeWalkway(options, office);
  }
}

TEST(Office, CameraSeesTheFurniture) {
  // A camera at (0, -1.8, 1.3) looking along +y (x right, z up), 640x480 with f = 525 (TUM-like).
  const Eigen::Vector3d eye(0, -1.8, 1.3);
  auto project = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - eye;
    return Eigen::Vector2d(320 + 525 * d.x() / d.y(), 240 - 525 * d.z() / d.y());
  };
  // In view: at least a tenth of the object's vertices project into the image.
  std::set<std::string> seen;
  for (const Object& o : DefaultOffice()) {
    size_t inside = 0, n = 0;
    for (const Surface& s : o.surfaces)
      for (const Eigen::Vector3f& p : s.mesh.positions) {
        const Eigen::Vector3d q = o.world_from_object * p.cast<double>();
        const Eigen::Vector2d px = project(q);
        inside += q.y() > eye.y() + 0.3 && px.x() >= 0 && px.x() < 640 && px.y() >= 0 && px.y() < 480;
        ++n;
      }
    if (10 * inside >= n) seen.insert(o.name);
  }
  for (const char* name : {"desk_1", "desk_2", "monitor_1", "monitor_2", "chair_1", "chair_2", "shelf_1",
                           "poster_1", "poster_2", "wall_north"})
    EXPECT_EQ(seen.count(name), 1u) << name << " is not in view";
  // Screens face the camera.
  for (const Object& o : DefaultOffice())
    if (o.class_name == "monitor") {
      const Surface& screen = o.surfaces.back();
      const Eigen::Vector3d n = o.world_from_object.linear() * screen.mesh.normals[0].cast<double>();
      const Eigen::Vector3d p = o.world_from_object * screen.mesh.positions[0].cast<double>();
      EXPECT_GT(n.dot((eye - p).normalized()), 0.8) << o.name;
    }
}

// Colours of a texture on a grid of uvs at two mip levels.
std::vector<float> Fingerprint(const Texture& t) {
  std::vector<float> values;
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i)
      for (float footprint : {0.0f, 0.05f}) {
        const Eigen::Vector3f c = t.Sample({(i + 0.3f) / 24, (j + 0.6f) / 24}, footprint);
        values.insert(values.end(), {c.x(), c.y(), c.z()});
      }
  return values;
}

TEST(Office, DeterministicBySeed) {
  OfficeOptions options;
  options.seed = 7;
  const std::vector<Object> a = BuildOffice(options), b = BuildOffice(options);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].name, b[i].name);
    EXPECT_TRUE(a[i].world_from_object.isApprox(b[i].world_from_object, 0.0)) << a[i].name;
    ASSERT_EQ(a[i].surfaces.size(), b[i].surfaces.size());
    for (size_t k = 0; k < a[i].surfaces.size(); ++k) {
      const Surface &sa = a[i].surfaces[k], &sb = b[i].surfaces[k];
      EXPECT_EQ(sa.mesh.positions, sb.mesh.positions) << a[i].name;
      EXPECT_EQ(sa.mesh.normals, sb.mesh.normals) << a[i].name;
      EXPECT_EQ(sa.mesh.uvs, sb.mesh.uvs) << a[i].name;
      EXPECT_EQ(sa.mesh.triangles, sb.mesh.triangles) << a[i].name;
      EXPECT_EQ(sa.texture->width(), sb.texture->width());
      EXPECT_EQ(sa.texture->height(), sb.texture->height());
      EXPECT_EQ(Fingerprint(*sa.texture), Fingerprint(*sb.texture)) << a[i].name;
    }
  }
  // Another seed changes textures and placements.
  const std::vector<Object>& other = DefaultOffice();
  int texture_changes = 0, pose_changes = 0;
  for (const Object& o : a)
    for (const Object& p : other)
      if (o.name == p.name) {
        pose_changes += !o.world_from_object.isApprox(p.world_from_object, 1e-9);
        texture_changes += Fingerprint(*o.surfaces[0].texture) != Fingerprint(*p.surfaces[0].texture);
      }
  EXPECT_GT(texture_changes, 10);
  EXPECT_GT(pose_changes, 5);
}

TEST(Office, DetailScalesTessellation) {
  OfficeOptions coarse;
  coarse.detail = 0.5;
  const size_t n = Triangles(BuildOffice(coarse));
  std::cout << "office at detail 0.5: " << n << " triangles\n";
  EXPECT_LT(n, Triangles(DefaultOffice()) / 2);
  EXPECT_GT(n, 10000u);
}

TEST(Office, OptionsAreValidated) {
  auto expect_error = [](const OfficeOptions& o, const std::string& text) {
    try {
      o.Check();
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(text));
    }
    EXPECT_THROW(BuildOffice(o), InputError);
  };
  OfficeOptions o;
  EXPECT_NO_THROW(o.Check());
  o.width = 2.0;
  expect_error(o, "width = 2");
  o = {};
  o.depth = std::nan("");
  expect_error(o, "depth");
  o = {};
  o.height = 10;
  expect_error(o, "height = 10");
  o = {};
  o.desks = 7;
  expect_error(o, "desks = 7");
  o = {};
  o.detail = 0;
  expect_error(o, "detail = 0");
  o = {};
  o.desks = 4;  // two rows do not fit a 6 x 5 m room with walkways
  expect_error(o, "need a room of at least");
  o.depth = 7;
  EXPECT_NO_THROW(o.Check());
  o = {};
  o.desks = 0;
  EXPECT_TRUE(PlanOffice(o).desk_area.isEmpty());
  EXPECT_TRUE(PlanOffice(o).walk_loop.empty());
}

// The room desks need is public (OfficeRoomForDesks), agrees with Check, and a scene whose desks do
// not fit is refused with the office mapping's line and the size in whole centimetres (it said
// 4.449999999999999, after the file name only).
TEST(Office, TheRoomDesksNeedIsStatedWithTheLine) {
  EXPECT_EQ(OfficeRoomForDesks(0), Eigen::Vector2d(4, 4));
  EXPECT_THROW(OfficeRoomForDesks(7), InputError);
  for (int desks = 1; desks <= 6; ++desks) {
    const Eigen::Vector2d need = OfficeRoomForDesks(desks);
    OfficeOptions o;
    o.desks = desks, o.width = need.x(), o.depth = need.y();
    EXPECT_NO_THROW(o.Check()) << desks;
    o.width = need.x() - 0.01;
    EXPECT_THROW(o.Check(), InputError) << desks;
    o.width = need.x(), o.depth = need.y() - 0.01;
    EXPECT_THROW(o.Check(), InputError) << desks;
  }
  EXPECT_NEAR(OfficeRoomForDesks(3).x(), 7.2, 1e-9);
  EXPECT_GT(OfficeRoomForDesks(4).y(), OfficeRoomForDesks(3).y());
  try {
    BuildWorld(ParseSceneText("name: x\nworld:\n  office: {width: 5, depth: 4, desks: 1}\n", "scene.yaml", "/base"));
    ADD_FAILURE() << "a room too small for its desk was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr(
                              "scene.yaml:3:11: world.office: office desks = 1 need a room of at least 4.6 x 4.45 m"));
  }
}

}  // namespace
}  // namespace doe::sim
