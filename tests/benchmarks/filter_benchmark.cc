// The cost of the filter stage on one core: F (MAGSAC), the homography check, D for every match and
// the decisions, for 1000 keypoints with about 800 matches (10 % pushed off their epipolar lines) and
// two person boxes; doe+ with each point's depth around it in both frames, without images (the
// matches alone are tested) and with them (BM_DoePlusTracked: every keypoint is tracked, the frame's
// image pyramid built as part of the cost); and on real frames (BM_FilterStageRendered: the first 150
// frames of a rendered scene, ORB and matching done beforehand, the stage timed as `doe filter` times
// it - doe+'s history, pyramid and decisions). Run: build/bin/doe_bench_filter
#include <chrono>
#include <ctime>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "filter/depth_motion.h"
#include "filter/dynamic_filter.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"
#include "tests/benchmarks/rendered_sequence.h"

namespace doe::filter {
namespace {

struct Frame {
  std::vector<cv::KeyPoint> previous, current;
  std::vector<cv::DMatch> matches;
  std::vector<Detection> detections;
  cv::Mat1f previous_depth = cv::Mat1f(480, 640, 3.0f), current_depth = cv::Mat1f(480, 640, 3.0f);  // doe+: depth around each point
};

// A camera moving 2 cm sideways and turning slightly in front of points 1-5 m away (f = 535 px).
Frame MakeFrame() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1), depth(1, 5);
  std::normal_distribution<double> noise(0.0, 0.5);
  Frame f;
  for (int i = 0; i < 1000; ++i) {
    const double x = 320 + 300 * u(rng), y = 240 + 220 * u(rng), z = depth(rng);
    const double flow_x = 535.0 * 0.02 / z + 2.0, flow_y = 0.5;
    const double push = i % 10 == 0 ? 6.0 : 0.0;
    f.previous.emplace_back(static_cast<float>(x + noise(rng)), static_cast<float>(y + noise(rng)), 31.f);
    f.current.emplace_back(static_cast<float>(x + flow_x + noise(rng)), static_cast<float>(y + flow_y + push + noise(rng)),
                           31.f);
    if (i % 5 != 4) f.matches.emplace_back(i, i, 0.f);
    for (auto [image, kp] : {std::pair{&f.previous_depth, &f.previous.back()}, std::pair{&f.current_depth, &f.current.back()}})
      (*image)(cv::Rect(static_cast<int>(kp->pt.x) - 1, static_cast<int>(kp->pt.y) - 1, 3, 3) & cv::Rect(0, 0, 640, 480))
          .setTo(static_cast<float>(z));
  }
  f.detections = {{"person", cv::Rect2d(50, 60, 150, 380), 0.8, 1}, {"person", cv::Rect2d(400, 100, 120, 300), 0.7, 2}};
  return f;
}

// The filter's input for frame f (no image pyramids).
FilterInput Input(const Frame& f) {
  FilterInput input;
  input.current = &f.current;
  input.previous = &f.previous;
  input.matches = &f.matches;
  input.detections = &f.detections;
  input.current_depth = &f.current_depth;
  input.previous_depth = &f.previous_depth;
  return input;
}

void BM_FilterStage(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frame f = MakeFrame();
  FilterOptions options;
  options.variant = static_cast<Variant>(state.range(0));
  options.camera = PinholeCamera{};
  const DynamicFilter filter(options);
  const FilterInput input = Input(f);
  for (auto _ : state) benchmark::DoNotOptimize(filter.Run(input));
  state.SetLabel(VariantName(options.variant));
}
// Blurred noise: texture everywhere, so that every track is a real Lucas-Kanade solve.
cv::Mat Noise(int seed) {
  cv::Mat image(480, 640, CV_8U);
  cv::RNG rng(static_cast<uint64>(seed));
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  return image;
}

void BM_DoePlusTracked(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frame f = MakeFrame();
  FilterOptions options;
  options.variant = Variant::kDoePlus;
  options.camera = PinholeCamera{};
  const DynamicFilter filter(options);
  const cv::Mat previous_image = Noise(1), current_image = Noise(2);
  const std::vector<cv::Mat> previous_pyramid = LkPyramid(previous_image);
  FilterInput input = Input(f);
  input.previous_pyramid = &previous_pyramid;
  for (auto _ : state) {
    const std::vector<cv::Mat> pyramid = LkPyramid(current_image);
    input.current_pyramid = &pyramid;
    benchmark::DoNotOptimize(filter.Run(input));
  }
  state.SetLabel("doe+ tracked");
}
BENCHMARK(BM_DoePlusTracked)->Unit(benchmark::kMillisecond);

// Real frames: ORB and matches of every frame first, then the filter stage alone over the sequence,
// in order (doe+ carries its history from frame to frame). ms_per_frame: the stage's mean.
const char* const kRenderedScenes[] = {"walking_xyz.yaml", "dynamic_approach.yaml", "dynamic_trolley.yaml"};

void BM_FilterStageRendered(benchmark::State& state) {
  cv::setNumThreads(1);
  const bench::RenderedSequence& data = bench::Rendered(kRenderedScenes[state.range(1)], 150);
  const OrbExtractor orb;
  std::vector<Features> features;
  std::vector<std::vector<cv::DMatch>> matches;
  for (size_t k = 0; k < data.frames.size(); ++k) {
    features.push_back(orb.Extract(data.frames[k].color));
    matches.push_back(k ? MatchFeatures(features[k - 1], features[k]) : std::vector<cv::DMatch>{});
  }
  FilterOptions options;
  options.variant = static_cast<Variant>(state.range(0));
  options.camera = data.camera;
  const DynamicFilter filter(options);
  double seconds = 0, cpu_seconds = 0, frames = 0;
  for (auto _ : state) {
    DepthMotionHistory history(options);
    for (size_t k = 0; k < data.frames.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      FilterInput input;
      input.current = &features[k].keypoints;
      input.previous = k ? &features[k - 1].keypoints : nullptr;
      input.matches = &matches[k];
      input.detections = &data.detections[k];
      if (options.variant == Variant::kDoePlus) history.Prepare(data.frames[k].color, data.frames[k].depth, k > 0, input);
      const FilterReport report = filter.Run(input);
      if (options.variant == Variant::kDoePlus) history.Keep(report);
      benchmark::DoNotOptimize(report);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cpu_seconds += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      ++frames;
    }
  }
  // Wall time, and CPU time of this process (the honest figure when other jobs share the cores).
  state.counters["ms_per_frame"] = 1000.0 * seconds / frames;
  state.counters["cpu_ms_per_frame"] = 1000.0 * cpu_seconds / frames;
  state.SetLabel(std::string(VariantName(options.variant)) + " on " + kRenderedScenes[state.range(1)]);
}
BENCHMARK(BM_FilterStageRendered)
    ->ArgsProduct({{static_cast<int>(Variant::kDoePlus), static_cast<int>(Variant::kDoe)}, {0, 1, 2}})
    ->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

BENCHMARK(BM_FilterStage)->Arg(static_cast<int>(Variant::kDoePlus))->Arg(static_cast<int>(Variant::kDoe))->Arg(static_cast<int>(Variant::kGeometric))
    ->Arg(static_cast<int>(Variant::kSemantic))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doe::filter

BENCHMARK_MAIN();
