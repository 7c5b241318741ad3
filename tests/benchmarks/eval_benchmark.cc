// The cost of `doe eval` on two 100,000-pose trajectories: parsing, association, ATE, RPE, and the
// whole command's library work end to end. Run: build/bin/doe_bench_eval
#include <cmath>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "core/association.h"
#include "core/metrics.h"
#include "core/trajectory.h"

namespace doe {
namespace {

constexpr size_t kPoses = 100000;

Trajectory Make(size_t n, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-jitter, jitter);
  std::normal_distribution<double> noise(0.0, 0.005);
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / 30.0;
    const Eigen::Vector3d p(std::sin(0.1 * s) + noise(rng), std::cos(0.13 * s), 0.01 * s);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * std::sin(0.05 * s), Eigen::Vector3d::UnitY()));
    t.Add(1305031102.0 + s + j(rng), PoseFromTranslationQuaternion(p, q));
  }
  return t;
}

const Trajectory& Gt() {
  static const Trajectory t = Make(kPoses, 0.002, 1);
  return t;
}
const Trajectory& Est() {
  static const Trajectory t = Make(kPoses, 0.008, 2);
  return t;
}

void BM_ParseTrajectory(benchmark::State& state) {
  const std::string text = FormatTumTrajectory(Est());
  for (auto _ : state) benchmark::DoNotOptimize(ParseTumTrajectory(text, "est"));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kPoses));
}
BENCHMARK(BM_ParseTrajectory)->Unit(benchmark::kMillisecond);

void BM_Associate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(AssociateStamps(Gt().stamps, Est().stamps));
}
BENCHMARK(BM_Associate)->Unit(benchmark::kMillisecond);

void BM_Ate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeAte(Gt(), Est()));
}
BENCHMARK(BM_Ate)->Unit(benchmark::kMillisecond);

void BM_RpeSeconds(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeRpe(Gt(), Est()));
}
BENCHMARK(BM_RpeSeconds)->Unit(benchmark::kMillisecond);

void BM_RpeFrames(benchmark::State& state) {
  RpeOptions options;
  options.unit = DeltaUnit::kFrames;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeRpe(Gt(), Est(), options));
}
BENCHMARK(BM_RpeFrames)->Unit(benchmark::kMillisecond);

// Everything `doe eval` does but reading the two files from disk: parse both, ATE and RPE.
void BM_EvalEndToEnd(benchmark::State& state) {
  const std::string gt_text = FormatTumTrajectory(Gt()), est_text = FormatTumTrajectory(Est());
  for (auto _ : state) {
    const Trajectory gt = ParseTumTrajectory(gt_text, "gt").trajectory;
    const Trajectory est = ParseTumTrajectory(est_text, "est").trajectory;
    benchmark::DoNotOptimize(ComputeAte(gt, est));
    benchmark::DoNotOptimize(ComputeRpe(gt, est));
  }
}
BENCHMARK(BM_EvalEndToEnd)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doe

BENCHMARK_MAIN();
