// A rendered scene held in memory for the benchmarks that time per-frame stages on real frames
// (doe_bench_track, doe_bench_filter): the first `frames` frames of a scene file at its own size,
// rendered once per process into a temporary dataset that is removed again, with the dataset's
// simulated detections.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "core/tum_dataset.h"
#include "filter/frame_inputs.h"
#include "sim/dataset/render_dataset.h"
#include "sim/scene/scene.h"

namespace doe::bench {

struct RenderedSequence {
  std::vector<RgbdFrame> frames;
  std::vector<std::vector<Detection>> detections;
  PinholeCamera camera;
};

// scene: a file name in scenes/ (e.g. "walking_xyz.yaml").
inline const RenderedSequence& Rendered(const std::string& scene_file, int frames) {
  static std::map<std::pair<std::string, int>, RenderedSequence> cache;
  auto [it, added] = cache.try_emplace({scene_file, frames});
  if (!added) return it->second;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  sim::SceneDescription scene = sim::ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene_file);
  scene.frames = frames;
  sim::RenderDatasetOptions options;
  options.output = std::filesystem::temp_directory_path() / ("doe_bench_" + std::filesystem::path(scene_file).stem().string());
  options.force = true;
  sim::RenderDataset(scene, options);
  const TumDataset dataset = TumDataset::Open(options.output);
  const filter::DetectionProvider boxes(dataset, filter::DetectionSource::kDataset);
  RenderedSequence& s = it->second;
  s.camera = scene.camera;
  for (size_t k = 0; k < dataset.size(); ++k) {
    s.frames.push_back(dataset.LoadFrame(k));
    s.detections.push_back(boxes.At(dataset.stamp(k), s.frames.back().color));
  }
  std::filesystem::remove_all(options.output);
  return s;
}

}  // namespace doe::bench
