// Cost of the sensor effects (sim/dataset/sensor.h) at 640x480 on the office: the noise models per frame
// (depth kinect_v1 / nguyen with dropouts, colour noise, lens remap; what they add to a frame), and
// the capture with motion blur (k samples) and rolling shutter on the walking scene, where each
// render also re-stages two skinned people. Threads: the /threads arg.
// Run: build/bin/doe_bench_sensor
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "sim/dataset/camera_motion.h"
#include "sim/dataset/sensor.h"
#include "sim/dataset/world_builder.h"
#include "sim/people/actors.h"
#include "sim/render/embree_renderer.h"
#include "sim/scene/scene.h"

namespace doe::sim {
namespace {

// One clean office frame with normals, rendered once.
const RenderedFrame& OfficeFrame() {
  static const RenderedFrame frame = [] {
    const SceneDescription scene = ParseSceneText("name: bench\nmotion: {type: xyz}\n", "bench.yaml", ".");
    RenderOptions o;
    o.normals = true;
    const auto renderer = MakeEmbreeRenderer(BuildWorld(scene), o);
    RenderedFrame f;
    renderer->Render(scene.camera, BuildCameraMotion(scene)->WorldFromCamera(1.0), &f);
    return f;
  }();
  return frame;
}

void DepthModel(benchmark::State& state, const SensorDesc& desc) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const RenderedFrame& f = OfficeFrame();
  const DepthNoise noise(desc, PinholeCamera());
  cv::Mat1f out;
  uint64_t k = 0;
  for (auto _ : state) {
    noise.Apply(k++, f.depth, f.normal, f.color, &out);
    benchmark::DoNotOptimize(out.data);
  }
}
void BM_DepthKinectV1(benchmark::State& state) { DepthModel(state, SensorProfile("depth_noise")); }
BENCHMARK(BM_DepthKinectV1)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_DepthKinectV1WithDropouts(benchmark::State& state) { DepthModel(state, SensorProfile("kinect_v1")); }
// The dropouts without the grazing test, which alone needs the normals.
void BM_DepthKinectV1WithDropoutsNoGrazing(benchmark::State& state) {
  SensorDesc d = SensorProfile("kinect_v1");
  d.grazing_start_deg = d.grazing_deg = 90;
  DepthModel(state, d);
}
BENCHMARK(BM_DepthKinectV1WithDropoutsNoGrazing)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DepthKinectV1WithDropouts)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_DepthNguyenWithDropouts(benchmark::State& state) { DepthModel(state, SensorProfile("nguyen")); }
BENCHMARK(BM_DepthNguyenWithDropouts)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ColorNoise(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  SensorDesc desc = SensorProfile("color_noise");
  desc.gain_drift = 0.05;
  const ColorNoise noise(desc, 30.0);
  cv::Mat3f color;
  OfficeFrame().color.convertTo(color, CV_32FC3);
  cv::Mat out;
  uint64_t k = 0;
  for (auto _ : state) {
    noise.Apply(k++, color, &out);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_ColorNoise)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the kinect_v1 profile adds to a frame after rendering: depth noise with dropouts and the
// colour noise (from the 8-bit render).
void BM_KinectV1ProfileNoise(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const SensorDesc desc = SensorProfile("kinect_v1");
  const DepthNoise depth(desc, PinholeCamera());
  const ColorNoise color(desc, 30.0);
  const RenderedFrame& f = OfficeFrame();
  cv::Mat1f out_depth;
  cv::Mat out_color;
  uint64_t k = 0;
  for (auto _ : state) {
    depth.Apply(k, f.depth, f.normal, f.color, &out_depth);
    color.Apply(k++, f.color, &out_color);
    benchmark::DoNotOptimize(out_color.data);
  }
}
BENCHMARK(BM_KinectV1ProfileNoise)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LensRemap(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const LensDistortion lens(PinholeCamera::TumFr1());
  const RenderedFrame& f = OfficeFrame();
  RenderedFrame out;
  for (auto _ : state) {
    lens.Apply(f, &out);
    benchmark::DoNotOptimize(out.depth.data);
  }
}
BENCHMARK(BM_LensRemap)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole captures of the walking scene through SensorCapture, as `doe render` makes them (without PNG
// writing). "renders" counts the band renders per frame.
void Capture(benchmark::State& state, SensorDesc desc) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  static const SceneDescription scene = ParseSceneFile(std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml");
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  SensorCapture capture(desc, scene.camera, scene.fps);
  RenderOptions o;
  o.normals = capture.NeedsNormals();
  const auto renderer = MakeEmbreeRenderer(world, o);
  const auto motion = BuildCameraMotion(scene);
  double state_time = NAN;
  const SensorCapture::StageFn stage = [&](double previous, double current) {
    auto one = [&](double t) {
      for (const auto& a : actors) a->Stage(t, renderer.get());
      renderer->AdvanceFrame();
    };
    if (!std::isnan(previous) && previous != state_time) one(previous);
    one(current);
    state_time = current;
  };
  const SensorCapture::PoseFn pose_at = [&](double t) { return motion->WorldFromCamera(t); };
  SensorFrame frame;
  int k = 30;
  for (auto _ : state) {
    capture.Capture(*renderer, static_cast<uint64_t>(k), k / scene.fps, (k - 1) / scene.fps, pose_at, stage, &frame);
    ++k;
    benchmark::DoNotOptimize(frame.color.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_CaptureClean(benchmark::State& state) { Capture(state, SensorProfile("clean")); }
BENCHMARK(BM_CaptureClean)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_CaptureKinectV1(benchmark::State& state) { Capture(state, SensorProfile("kinect_v1")); }
BENCHMARK(BM_CaptureKinectV1)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_CaptureMotionBlur(benchmark::State& state) {
  SensorDesc d = SensorProfile("motion_blur");
  d.blur_samples = static_cast<int>(state.range(0));
  Capture(state, d);
}
BENCHMARK(BM_CaptureMotionBlur)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_CaptureRollingShutter(benchmark::State& state) {
  SensorDesc d = SensorProfile("rolling_shutter");
  d.band_rows = static_cast<int>(state.range(0));
  Capture(state, d);
}
BENCHMARK(BM_CaptureRollingShutter)->Arg(16)->Arg(48)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_CaptureDistortion(benchmark::State& state) { Capture(state, SensorProfile("distortion")); }
BENCHMARK(BM_CaptureDistortion)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_CaptureFull(benchmark::State& state) { Capture(state, SensorProfile("full")); }
BENCHMARK(BM_CaptureFull)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace doe::sim

BENCHMARK_MAIN();
