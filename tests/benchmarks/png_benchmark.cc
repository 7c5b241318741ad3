// PNG encoding of the dataset's image kinds, measured on rendered 640x480 frames: OpenCV's imwrite
// (libpng + zlib, as doe render wrote PNGs before; its default filter heuristic, zlib level 1, and the
// RLE strategy that OpenCV uses when no level is given) against doe's own writer (core/png_writer.h)
// on libdeflate and on ISA-L for every scanline filter and several levels. Counters: bytes per image and
// MB/s of raw pixels; the choice per kind (ColorPngEncoding() etc.) is the one with the best time at
// a size no larger than imwrite's. A decode check runs once per case: the decoded pixels must equal
// the input, or the benchmark stops with an error.
// Decoding: OpenCV's imdecode against doe's reader (core/png_reader.h).
// Run: build/bin/doe_bench_png [--benchmark_filter=Color]
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/global_control.h>

#include "core/png_reader.h"
#include "core/png_writer.h"
#include "core/tum_dataset.h"
#include "sim/dataset/render_dataset.h"
#include "sim/scene/scene.h"

namespace doe {
namespace {

// One frame of each kind, as doe render writes them: colour, depth and instance ids of walking_xyz's
// frame 60 (a walker in view) and its moving mask; the depth of the kinect_v1 sensor (noisy, holes).
struct Images {
  cv::Mat color, depth, depth_kinect, instance, moving;
};

// Frame 60 of a scene's dataset: its PNGs decoded, by folder (rgb, depth, mask, moving).
std::map<std::string, cv::Mat> RenderedFrame(const std::string& scene_file) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  sim::SceneDescription scene = sim::ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene_file);
  scene.frames = 61;
  sim::RenderDatasetOptions options;
  options.output = std::filesystem::temp_directory_path() / ("doe_bench_png_" + std::filesystem::path(scene_file).stem().string());
  options.force = true;
  sim::RenderDataset(scene, options);
  const TumDataset dataset = TumDataset::Open(options.output);
  const std::string name = TumDatasetWriter::FileName(dataset.stamp(60));
  std::map<std::string, cv::Mat> images;
  for (const char* folder : {"rgb", "depth", "mask", "moving"})
    images[folder] = cv::imread((options.output / folder / name).string(), cv::IMREAD_UNCHANGED);
  std::filesystem::remove_all(options.output);
  return images;
}

const Images& Frame() {
  static const Images images = [] {
    std::map<std::string, cv::Mat> walking = RenderedFrame("walking_xyz.yaml");
    Images i;
    i.color = walking["rgb"];
    i.depth = walking["depth"];
    i.instance = walking["mask"];
    i.moving = walking["moving"];
    i.depth_kinect = RenderedFrame("walking_xyz_kinect.yaml")["depth"];
    return i;
  }();
  return images;
}

const cv::Mat& Kind(int kind) {
  const Images& i = Frame();
  const cv::Mat* kinds[] = {&i.color, &i.depth, &i.depth_kinect, &i.instance, &i.moving};
  return *kinds[kind];
}
const char* KindName(int kind) {
  static const char* names[] = {"color", "depth", "depth_kinect", "instance", "moving"};
  return names[kind];
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(cv::Mat(a != b).reshape(1)) == 0;
}

void Report(benchmark::State& state, const cv::Mat& image, size_t bytes) {
  state.counters["bytes"] = static_cast<double>(bytes);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(image.total() * image.elemSize()));
  state.SetLabel(KindName(static_cast<int>(state.range(0))));
}

// OpenCV's imwrite into memory; range(1): -1 = no parameters (OpenCV's speed defaults), else the level.
void BM_ImencodeLibpng(benchmark::State& state) {
  const cv::Mat& image = Kind(static_cast<int>(state.range(0)));
  std::vector<int> params;
  if (state.range(1) >= 0) params = {cv::IMWRITE_PNG_COMPRESSION, static_cast<int>(state.range(1))};
  std::vector<uint8_t> png;
  for (auto _ : state) {
    cv::imencode(".png", image, png, params);
    benchmark::DoNotOptimize(png.data());
  }
  if (!SamePixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), image)) state.SkipWithError("decoded pixels differ");
  Report(state, image, png.size());
}
BENCHMARK(BM_ImencodeLibpng)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {-1, 1}})
    ->Unit(benchmark::kMillisecond);

// doe's writer; range(1): the filter (0 None .. 4 Paeth), range(2): libdeflate's level.
void BM_EncodePngLibdeflate(benchmark::State& state) {
  const cv::Mat& image = Kind(static_cast<int>(state.range(0)));
  const PngEncoding encoding{static_cast<PngFilter>(state.range(1)), static_cast<int>(state.range(2))};
  std::vector<uint8_t> png;
  for (auto _ : state) {
    png = EncodePng(image, encoding);
    benchmark::DoNotOptimize(png.data());
  }
  cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  if (!SamePixels(decoded, image)) state.SkipWithError("decoded pixels differ");
  Report(state, image, png.size());
}
BENCHMARK(BM_EncodePngLibdeflate)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1, 2, 4}, {1, 2, 4, 6}})
    ->Unit(benchmark::kMillisecond);

// The same on ISA-L's igzip; range(2): its level (0-3).
void BM_EncodePngIsal(benchmark::State& state) {
  const cv::Mat& image = Kind(static_cast<int>(state.range(0)));
  const PngEncoding encoding{static_cast<PngFilter>(state.range(1)), static_cast<int>(state.range(2)), PngDeflater::kIsal};
  std::vector<uint8_t> png;
  for (auto _ : state) {
    png = EncodePng(image, encoding);
    benchmark::DoNotOptimize(png.data());
  }
  if (!SamePixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), image)) state.SkipWithError("decoded pixels differ");
  Report(state, image, png.size());
}
BENCHMARK(BM_EncodePngIsal)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1, 2, 4}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

// Decoding of doe's chosen encodings: range(1) 0 = OpenCV's imdecode (libpng + zlib), 1 = doe's reader
// (core/png_reader.h, libdeflate), as the pipeline reads frames.
void BM_DecodePng(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  const cv::Mat& image = Kind(kind);
  const PngEncoding encodings[] = {ColorPngEncoding(), DepthPngEncoding(), DepthPngEncoding(), LabelPngEncoding(),
                                   MaskPngEncoding()};
  const std::vector<uint8_t> png = EncodePng(image, encodings[kind]);
  cv::Mat decoded;
  for (auto _ : state) {
    decoded = state.range(1) == 0 ? cv::imdecode(png, cv::IMREAD_UNCHANGED) : DecodeImage(png, cv::IMREAD_UNCHANGED);
    benchmark::DoNotOptimize(decoded.data);
  }
  if (!SamePixels(decoded, image)) state.SkipWithError("decoded pixels differ");
  Report(state, image, png.size());
}
BENCHMARK(BM_DecodePng)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doe

BENCHMARK_MAIN();
