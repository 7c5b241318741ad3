// The per-frame cost of `doe track` on one core, images already in memory (as ORB-SLAM's timings
// are quoted): ORB, matching, the dynamic-feature filter and the tracker, over the first 150 frames
// of the walking_xyz scene at 640x480 (rendered once into a temporary dataset), per variant.
// Run: build/bin/doe_bench_track
#include <chrono>
#include <ctime>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "core/tum_dataset.h"
#include "filter/depth_motion.h"
#include "filter/dynamic_filter.h"
#include "filter/frame_inputs.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"
#include "slam/sequence_runner.h"
#include "slam/tracker.h"
#include "tests/benchmarks/rendered_sequence.h"

namespace doe {
namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void BM_TrackWalking(benchmark::State& state) {
  cv::setNumThreads(1);
  const bench::RenderedSequence& data = bench::Rendered("walking_xyz.yaml", 150);
  filter::FilterOptions filter_options;
  filter_options.variant = static_cast<filter::Variant>(state.range(0));
  filter_options.camera = data.camera;
  const filter::OrbExtractor orb;
  const filter::DynamicFilter dynamic(filter_options);
  double frames = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  for (auto _ : state) {
    slam::Tracker tracker(data.camera);
    filter::DepthMotionHistory history(filter_options);  // doe+
    filter::Features previous;
    for (size_t k = 0; k < data.frames.size(); ++k) {
      const RgbdFrame& frame = data.frames[k];
      filter::Features current = orb.Extract(frame.color);
      const auto matches = k ? filter::MatchFeatures(previous, current) : std::vector<cv::DMatch>{};
      filter::FilterInput input;
      input.current = &current.keypoints;
      input.previous = k ? &previous.keypoints : nullptr;
      input.matches = &matches;
      input.detections = &data.detections[k];
      if (filter_options.variant == filter::Variant::kDoePlus) history.Prepare(frame.color, frame.depth, k > 0, input);
      const filter::FilterReport report = dynamic.Run(input);
      if (filter_options.variant == filter::Variant::kDoePlus) history.Keep(report);
      const slam::TrackerFrame tf = slam::MakeTrackerFrame(0, current, report, frame.depth, data.camera, 1.2);
      benchmark::DoNotOptimize(tracker.Track(tf));
      previous = std::move(current);
      ++frames;
    }
  }
  // Per frame: wall time, and CPU time of this process (the honest figure when other jobs share the cores).
  state.counters["ms_per_frame"] = 1000.0 * Seconds(wall0, std::chrono::steady_clock::now()) / frames;
  state.counters["cpu_ms_per_frame"] = 1000.0 * (static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC) / frames;
  state.SetLabel(filter::VariantName(filter_options.variant));
}
BENCHMARK(BM_TrackWalking)->Arg(static_cast<int>(filter::Variant::kDoePlus))->Arg(static_cast<int>(filter::Variant::kDoe))->Arg(static_cast<int>(filter::Variant::kNone))
    ->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace doe

BENCHMARK_MAIN();
