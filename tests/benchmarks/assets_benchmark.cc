// The per-frame work on the simulator's assets outside the renderers: posing and skinning the
// procedural humanoid (LocalPose + ForwardKinematics + Skin, once per person per frame) and
// Texture::Sample (once per shaded sample), on frame-coherent and on random uvs; and the set-up of
// a render: building the office with its procedural textures.
// Run: build/bin/doe_bench_assets
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "sim/people/human_motion.h"
#include "sim/people/humanoid.h"
#include "sim/world/office.h"
#include "sim/world/procedural_textures.h"
#include "sim/world/texture.h"

namespace doe::sim {
namespace {

// One walking-humanoid frame: the walk's local pose at the frame's time, forward kinematics and
// linear blend skinning of the default humanoid (about 22k triangles).
void BM_SkinWalkingHumanoid(benchmark::State& state) {
  const SkinnedMesh mesh = MakeProceduralHumanoid({});
  const auto walk = MakeWalkAnimation(mesh.skeleton, {});
  AffineVector local;
  TriangleMesh out;
  int frame = 0;
  for (auto _ : state) {
    walk->LocalPose(frame++ / 30.0, &local);
    Skin(mesh, ForwardKinematics(mesh.skeleton, local), &out);
    benchmark::DoNotOptimize(out.positions.data());
  }
  state.counters["vertices"] = static_cast<double>(mesh.bind.vertex_count());
}
BENCHMARK(BM_SkinWalkingHumanoid)->Unit(benchmark::kMillisecond);

// The default office (6 x 5 m, two desks): its meshes and procedural textures, most of a render's set-up.
void BM_BuildOffice(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(BuildOffice({}).size());
}
BENCHMARK(BM_BuildOffice)->Unit(benchmark::kMillisecond)->UseRealTime();

// Six octaves of gradient noise over a 512x512 texture, as the plaster and wood textures use it.
void BM_FbmTexture(benchmark::State& state) {
  float sum = 0;
  for (auto _ : state) {
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) sum += Fbm(x / 64.0f, y / 64.0f, 7, 6, 0.5f, 8, 8);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_FbmTexture)->Unit(benchmark::kMillisecond);

// A 512x512 texture of uniform random texels.
std::shared_ptr<const Texture> RandomTexture() {
  cv::Mat image(512, 512, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  return Texture::FromImage(image);
}

// Sample() over one 640x480 frame's (uv, footprint) pairs per iteration; items = samples.
void SampleFrame(benchmark::State& state, const std::vector<Eigen::Vector2f>& uvs, const std::vector<float>& footprints) {
  const auto texture = RandomTexture();
  for (auto _ : state) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (size_t i = 0; i < uvs.size(); ++i) sum += texture->Sample(uvs[i], footprints[i]);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(uvs.size()));
}

// As a renderer reads: a 640x480 frame of a tilted plane (uv changes smoothly along scanlines, about
// 1.3 texels per pixel, footprint growing with the row).
void BM_TextureSampleCoherent(benchmark::State& state) {
  std::vector<Eigen::Vector2f> uvs;
  std::vector<float> footprints;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const float depth = 1.0f + 2.0f * static_cast<float>(y) / 480.0f;
      uvs.emplace_back((x - 320) * 0.0025f * depth + 0.2f, y * 0.0025f * depth * depth - 0.7f);
      footprints.push_back(0.0025f * depth * depth);
    }
  SampleFrame(state, uvs, footprints);
}
BENCHMARK(BM_TextureSampleCoherent)->Unit(benchmark::kMillisecond);

// Random uvs over the whole texture: every read a cache miss (the worst case); footprints mostly of
// levels 0..3.
void BM_TextureSampleRandom(benchmark::State& state) {
  uint64_t lcg = 12345;
  auto next = [&lcg] {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(lcg >> 40) / 16777216.0f;
  };
  std::vector<Eigen::Vector2f> uvs(640 * 480);
  std::vector<float> footprints(uvs.size());
  for (size_t i = 0; i < uvs.size(); ++i) {
    uvs[i] = Eigen::Vector2f(4 * next() - 2, 4 * next() - 2);
    footprints[i] = next() * next() * 0.02f;
  }
  SampleFrame(state, uvs, footprints);
}
BENCHMARK(BM_TextureSampleRandom)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doe::sim

BENCHMARK_MAIN();
