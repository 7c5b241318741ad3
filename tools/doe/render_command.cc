// doe render SCENE -o DIR: a TUM RGB-D dataset with per-pixel ground truth from a scene file.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/error.h"
#include "sim/dataset/render_dataset.h"
#include "sim/scene/scene.h"
#include "sim/dataset/world_builder.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/progress.h"

namespace doe::cli {

namespace {

struct RenderFlags {
  std::string scene, output, size, backend;
  std::string sensor;  // a sensor profile replacing the scene's sensor section
  std::optional<int> frames;
  std::optional<uint64_t> seed;
  int threads = 0;
  bool force = false, quiet = false;
};

int RunRender(const RenderFlags& flags) {
  sim::SceneDescription scene = sim::ParseSceneFile(flags.scene, flags.seed);
  if (flags.frames) scene.frames = *flags.frames;
  if (!flags.size.empty()) {
    const cv::Size size = ParseImageSize(flags.size, "--size");
    scene.camera = scene.camera.Resized(size.width, size.height);
  }
  if (!flags.backend.empty()) scene.render.backend = flags.backend;
  if (!flags.sensor.empty()) scene.sensor = sim::SensorProfile(flags.sensor, scene.sensor.seed);

  const int threads = flags.threads > 0 ? flags.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));

  sim::RenderDatasetOptions options;
  options.output = flags.output;
  options.force = flags.force;
  options.program_version = DOE_VERSION;

  for (const std::string& w : sim::SceneWarnings(scene)) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());
  const std::atomic<bool>* interrupted = CatchInterrupts();
  Progress progress("render", scene.frames, flags.quiet);
  const sim::RenderDatasetReport report =
      sim::RenderDataset(scene, options, [&](int done) { progress.Update(done); }, interrupted);
  char summary[512];
  std::snprintf(summary, sizeof(summary),
                "doe render: %d frames %dx%d (%zu triangles) -> %s in %.1f s: set-up %.1f s, then %.1f frames/s "
                "with PNG writing (%.1f frames/s in the renderer)",
                report.frames, scene.camera.width, scene.camera.height, report.triangles, flags.output.c_str(),
                report.seconds, report.setup_seconds, report.frames / (report.seconds - report.setup_seconds),
                report.frames / report.render_seconds);
  progress.Finish(summary);
  return 0;
}

}  // namespace

Command AddRenderCommand(CLI::App& root) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* app = root.add_subcommand(
      "render",
      "Render SCENE (a YAML scene file, see scenes/README.md) into a TUM RGB-D dataset folder: rgb/, depth/,\n"
      "mask/ (instance ids), rgb.txt, depth.txt, associations.txt, groundtruth.txt, instances.json,\n"
      "camera.yaml (ORB-SLAM3 settings), scene.yaml and manifest.json. The folder appears only when complete.\n"
      "With a sensor profile, rgb/ and depth/ are the sensor's images; depth_gt.txt lists the clean depth\n"
      "(depth_gt/ when the sensor changes depth, otherwise depth/ itself).");
  app->add_option("SCENE", flags->scene, "scene file")->required();
  app->add_option("-o,--output", flags->output, "dataset folder to create")->required();
  app->add_option("--frames", flags->frames, "number of frames (overrides the scene's frames/duration)")
      ->check(CLI::Range(1, sim::kMaxFrames));
  app->add_option("--size", flags->size, "image size WIDTHxHEIGHT; intrinsics are scaled (e.g. 320x240)");
  app->add_option("--seed", flags->seed, "seed (overrides the scene's)");
  app->add_option("--threads", flags->threads, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  app->add_option("--backend", flags->backend, "renderer backend: embree (default), osmesa (Mesa llvmpipe, if built)")
      ->check(CLI::IsMember({"embree", "osmesa"}));
  app->add_option("--sensor", flags->sensor,
                  "sensor profile, replacing the scene's sensor section: clean, kinect_v1, nguyen, depth_noise,\n"
                  "dropouts, color_noise, motion_blur, rolling_shutter, distortion, full (see scenes/README.md)");
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress or summary on stderr");
  return {app, [flags] { return RunRender(*flags); }};
}

}  // namespace doe::cli
