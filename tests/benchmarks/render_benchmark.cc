// Rendering speed of the Embree and OSMesa backends on the default office at 640x480: render only
// (colour + z-depth + instance ids), with supersampling or shadows, and a whole `doe render`-style
// dataset write (PNG encoding overlapped with rendering). Threads: --benchmark_filter and the /threads
// arg. llvmpipe takes its thread count once per process (LP_NUM_THREADS, set by the first OSMesa
// renderer), so run one OSMesa thread count per process, e.g. --benchmark_filter=Osmesa.*/2$.
// Run: build/bin/doe_bench_render
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "sim/dataset/camera_motion.h"
#include "sim/dataset/render_dataset.h"
#include "sim/dataset/world_builder.h"
#include "sim/render/embree_renderer.h"
#include "sim/render/make_renderer.h"
#include "sim/scene/scene.h"

namespace doe::sim {
namespace {

// CPU time of the whole process (all threads, the backends' own pools included), in seconds: per
// frame, a figure that other load on the machine does not inflate the way wall time is inflated.
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// False (and the benchmark marked skipped) when this build lacks the backend.
bool HaveBackend(benchmark::State& state, const std::string& backend) {
  const std::vector<std::string> available = AvailableRendererBackends();
  if (std::find(available.begin(), available.end(), backend) != available.end()) return true;
  state.SkipWithError(("backend " + backend + " is not available in this build").c_str());
  return false;
}

const SceneDescription& Office() {
  static const SceneDescription scene = ParseSceneText("name: bench\nmotion: {type: xyz}\n", "bench.yaml", ".");
  return scene;
}

void RenderOnly(benchmark::State& state, RenderOptions options, const std::string& backend = "embree") {
  if (!HaveBackend(state, backend)) return;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const World world = BuildWorld(Office());
  const auto renderer = MakeRenderer(backend, world, options);
  const auto motion = BuildCameraMotion(Office());
  RenderedFrame frame;
  int k = 0;
  const double cpu = ProcessCpuSeconds();
  for (auto _ : state) {
    renderer->Render(Office().camera, motion->WorldFromCamera(k++ / 30.0), &frame);
    benchmark::DoNotOptimize(frame.depth.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * (ProcessCpuSeconds() - cpu) / static_cast<double>(state.iterations());
  state.counters["triangles"] = static_cast<double>(world.triangle_count());
}

void BM_RenderOffice(benchmark::State& state) { RenderOnly(state, {}); }
BENCHMARK(BM_RenderOffice)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderOfficeOsmesa(benchmark::State& state) { RenderOnly(state, {}, "osmesa"); }
BENCHMARK(BM_RenderOfficeOsmesa)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderOfficeShadows(benchmark::State& state) {
  RenderOptions o;
  o.shadows = true;
  RenderOnly(state, o);
}
BENCHMARK(BM_RenderOfficeShadows)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderOfficeSupersample2(benchmark::State& state) {
  RenderOptions o;
  o.supersample = 2;
  RenderOnly(state, o);
}
BENCHMARK(BM_RenderOfficeSupersample2)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The walking scene: two skinned people (about 22k triangles each) staged (animation, skinning, refit
// or buffer upload) and rendered each frame; "stage_ms_per_person" is the per-frame cost of the people
// alone. The people's unoccluded silhouettes (for ground-truth boxes, once per person and frame in
// `doe render`) are timed outside the frame loop: "silhouette_ms_per_person".
void Walking(benchmark::State& state, const std::string& backend) {
  if (!HaveBackend(state, backend)) return;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  static const SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml");
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  RenderOptions options;
  const auto renderer = MakeRenderer(backend, world, options);
  const auto motion = BuildCameraMotion(scene);
  RenderedFrame frame;
  int k = 0;
  double stage_seconds = 0, silhouette_seconds = 0;
  const double cpu = ProcessCpuSeconds();
  for (auto _ : state) {
    const double t = k++ / 30.0;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& a : actors) a->Stage(t, renderer.get());
    renderer->AdvanceFrame();
    stage_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    renderer->Render(scene.camera, motion->WorldFromCamera(t), &frame);
    state.PauseTiming();
    const auto silhouettes = std::chrono::steady_clock::now();
    for (const auto& a : actors)
      benchmark::DoNotOptimize(renderer->ObjectSilhouette(a->object(), scene.camera, motion->WorldFromCamera(t)));
    silhouette_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - silhouettes).count();
    state.ResumeTiming();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["fps"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["stage_ms_per_person"] = 1e3 * stage_seconds / n / 2.0;
  state.counters["silhouette_ms_per_person"] = 1e3 * silhouette_seconds / n / 2.0;
  state.counters["cpu_ms_per_frame"] = 1e3 * (ProcessCpuSeconds() - cpu) / n;  // silhouettes included
  state.counters["triangles"] = static_cast<double>(world.triangle_count());
}
void BM_RenderWalking(benchmark::State& state) { Walking(state, "embree"); }
BENCHMARK(BM_RenderWalking)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
void BM_RenderWalkingOsmesa(benchmark::State& state) { Walking(state, "osmesa"); }
BENCHMARK(BM_RenderWalkingOsmesa)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// 60 frames written as a dataset (rgb, depth, mask PNGs and all metadata), per iteration.
void Dataset60(benchmark::State& state, const std::string& backend) {
  if (!HaveBackend(state, backend)) return;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  SceneDescription scene = Office();
  scene.render.backend = backend;
  scene.frames = 60;
  RenderDatasetOptions options;
  options.output = std::filesystem::temp_directory_path() / "doe_bench_render_dataset";
  options.force = true;
  double setup = 0, after_setup = 0;
  for (auto _ : state) {
    const RenderDatasetReport report = RenderDataset(scene, options);
    setup += report.setup_seconds;
    after_setup += report.seconds - report.setup_seconds;
  }
  std::filesystem::remove_all(options.output);
  const double n = static_cast<double>(state.iterations());
  state.counters["setup_s"] = setup / n;
  // Frames per second once the world is built: rendering with PNG writing overlapped.
  state.counters["fps_after_setup"] = n * scene.frames / after_setup;
}
void BM_RenderDataset60(benchmark::State& state) { Dataset60(state, "embree"); }
BENCHMARK(BM_RenderDataset60)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

void BM_RenderDataset60Osmesa(benchmark::State& state) { Dataset60(state, "osmesa"); }
BENCHMARK(BM_RenderDataset60Osmesa)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// Issue 19's ratio, in one run: a scene file's first 300 frames rendered only (people staged, colour,
// depth, ids and displacement; no silhouettes, sensor or files), then written as a whole `doe render`
// dataset (everything: ground-truth boxes, detections, PNGs, metadata), alternately, twice each.
// Counters: frames/s of each (the dataset's after its set-up, as `doe render` prints it) and their ratio;
// also the frames/s of the same dataset without its images, to tell the PNGs' share from the rest.
void EndToEnd(benchmark::State& state, const std::string& scene_file) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene_file);
  scene.frames = 300;
  RenderDatasetOptions options;
  options.output = std::filesystem::temp_directory_path() / "doe_bench_render_end_to_end";
  options.force = true;
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  const auto renderer = MakeRenderer(scene.render.backend, world, RenderOptions{});
  const auto motion = BuildCameraMotion(scene);
  RenderedFrame frame;
  double render_only = 0, end_to_end = 0, without_images = 0;
  for (auto _ : state) {
    for (int round = 0; round < 2; ++round) {
      const auto start = std::chrono::steady_clock::now();
      for (int k = 0; k < scene.frames; ++k) {
        const double t = k / scene.fps;
        for (const auto& a : actors) a->Stage(t, renderer.get());
        renderer->AdvanceFrame();
        renderer->Render(scene.camera, motion->WorldFromCamera(t), &frame);
      }
      render_only += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const RenderDatasetReport report = RenderDataset(scene, options);
      end_to_end += report.seconds - report.setup_seconds;
      // The same render with every file but the images (ground-truth boxes, silhouettes, detections):
      // what the PNGs cost is the difference to the end-to-end figure.
      std::filesystem::remove_all(options.output);
      DatasetRender bare(scene, options.output, "bench", /*images=*/false);
      const auto bare_start = std::chrono::steady_clock::now();
      for (int k = 0; k < scene.frames; ++k) bare.RenderNext();
      bare.Finish();
      without_images += std::chrono::duration<double>(std::chrono::steady_clock::now() - bare_start).count();
    }
  }
  std::filesystem::remove_all(options.output);
  const double frames = 2.0 * static_cast<double>(state.iterations()) * scene.frames;
  state.counters["render_only_fps"] = frames / render_only;
  state.counters["end_to_end_fps"] = frames / end_to_end;
  state.counters["without_images_fps"] = frames / without_images;
  state.counters["ratio"] = render_only / end_to_end;
}
void BM_RenderEndToEndOffice(benchmark::State& state) { EndToEnd(state, "office_xyz.yaml"); }
BENCHMARK(BM_RenderEndToEndOffice)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
void BM_RenderEndToEndWalking(benchmark::State& state) { EndToEnd(state, "walking_xyz.yaml"); }
BENCHMARK(BM_RenderEndToEndWalking)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace doe::sim

BENCHMARK_MAIN();
