// doe run SCENE|DATASET -o OUT: the validation run in one command - render the scene (or take a
// dataset), run filter and tracker for every variant over one pass of the frames, evaluate, and
// write summary.json, summary.md and report.html. OUT appears only when complete.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/error.h"
#include "core/output_folder.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "filter/pipeline.h"
#include "sim/dataset/render_dataset.h"
#include "sim/dataset/world_builder.h"
#include "sim/scene/scene.h"
#include "slam/sequence_runner.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/progress.h"
#include "tools/doe/run_report.h"

namespace doe::cli {

namespace {

struct RunFlags {
  std::string input, output, variants = "none,semantic,geometric,doe,oracle", size, detector_profile, sensor,
      tracker = "doe";
  std::optional<int> frames;
  std::optional<uint64_t> seed;
  std::optional<double> theta;
  int threads = 0, overlays = 90;
  bool force = false, quiet = false, json = false, no_dataset = false;
};

// The render as the pipeline's frame source: frame k is rendered when the pipeline asks for it, and
// handed over as its files hold it (sim::DatasetFrame); its PNGs are written meanwhile.
class RenderSource : public filter::FrameSource {
 public:
  explicit RenderSource(sim::DatasetRender& render) : render_(render) {}
  void Next(size_t k, filter::SourceFrame* out) override {
    DOE_CHECK(static_cast<int>(k) == render_.rendered(), "the render's frames are asked for in order");
    const auto t0 = std::chrono::steady_clock::now();
    const sim::DatasetFrame& frame = render_.Next();
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out->color = frame.color;
    out->depth = frame.depth;
    out->moving = frame.moving;
    out->instance = frame.instance;
    out->detections = frame.detections;
  }
  double seconds() const { return seconds_; }  // wall time inside the renderer

 private:
  sim::DatasetRender& render_;
  double seconds_ = 0;
};

std::vector<filter::Variant> ParseVariants(const std::string& list) {
  std::vector<filter::Variant> out;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) continue;
    const filter::Variant v = filter::VariantFromName(name);
    if (std::find(out.begin(), out.end(), v) != out.end()) throw InputError("--variants: '" + name + "' given twice");
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--variants: no variant given (known: none, semantic, geometric, doe, oracle, doe+)");
  return out;
}

int RunRun(const RunFlags& flags) {
  using Clock = std::chrono::steady_clock;
  const std::vector<filter::Variant> variants = ParseVariants(flags.variants);
  std::error_code ec;
  const bool is_dataset = std::filesystem::is_directory(flags.input, ec);
  if (!is_dataset && !std::filesystem::is_regular_file(flags.input, ec))
    throw InputError(flags.input + ": neither a scene file nor a dataset folder");
  if (is_dataset && (flags.seed || !flags.size.empty() || !flags.detector_profile.empty() || !flags.sensor.empty() ||
                     flags.no_dataset))
    throw InputError("--seed, --size, --detector-profile, --sensor and --no-dataset apply to scene files, and " +
                     flags.input + " is a dataset folder");
  const int threads = flags.threads > 0 ? flags.threads : static_cast<int>(tbb::info::default_concurrency());
  const std::atomic<bool>* interrupted = CatchInterrupts();

  // Check everything that can be checked before spending minutes on rendering.
  std::optional<sim::SceneDescription> scene;
  if (!is_dataset) {
    scene = sim::ParseSceneFile(flags.input, flags.seed);
    if (flags.frames) scene->frames = *flags.frames;
    if (!flags.size.empty()) {
      const cv::Size size = ParseImageSize(flags.size, "--size");
      scene->camera = scene->camera.Resized(size.width, size.height);
    }
    if (!flags.detector_profile.empty()) {
      const std::vector<std::string>& known = sim::kDetectorProfiles;
      if (std::find(known.begin(), known.end(), flags.detector_profile) == known.end()) {
        std::string list;
        for (const std::string& name : known) list += (list.empty() ? "" : ", ") + name;
        throw InputError("--detector-profile: unknown profile '" + flags.detector_profile + "' (known: " + list + ")");
      }
      scene->detector.profile = flags.detector_profile;
    }
    if (!flags.sensor.empty()) scene->sensor = sim::SensorProfile(flags.sensor, scene->sensor.seed);
    for (const std::string& w : sim::SceneWarnings(*scene)) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());
  }
  slam::SequenceOptions options;
  options.filter.fixed_theta = flags.theta;
  options.kind = slam::TrackerKindFromName(flags.tracker);
  options.overlay_every = flags.overlays;
  // A render in the same pass uses every thread; a dataset's variants can use at most one each.
  options.threads = scene ? threads : std::min<int>(threads, static_cast<int>(variants.size()));
  if (is_dataset && flags.frames) options.pipeline.max_frames = *flags.frames;
  for (filter::Variant v : variants) options.Check(v);

  const auto t0 = Clock::now();
  OutputFolder folder(flags.output, flags.force);
  RunSummary run;
  run.source = flags.input;
  run.output = flags.output;
  run.rendered = !is_dataset;
  run.dataset_kept = !flags.no_dataset;
  std::filesystem::path dataset_path = flags.input;
  // A scene is rendered in the same pass as the variants run: each frame goes from the renderer to
  // the pipeline in memory (no PNG is read back) while its PNGs are written into OUT/dataset.
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::unique_ptr<sim::DatasetRender> render;
  if (scene) {
    dataset_path = folder.path() / "dataset";
    render = std::make_unique<sim::DatasetRender>(*scene, dataset_path, DOE_VERSION, !flags.no_dataset);
  }
  const TumDataset dataset = TumDataset::Open(dataset_path);
  for (const std::string& w : dataset.warnings()) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());
  run.dataset = scene ? std::filesystem::path(flags.output) / "dataset" : dataset_path;
  if (scene) options.dataset_name = flags.no_dataset ? std::filesystem::path("(not kept)") : run.dataset;
  std::vector<slam::VariantRun> runs;
  for (filter::Variant v : variants) runs.push_back({v, folder.path() / filter::VariantName(v)});
  const long total = static_cast<long>(filter::FramesToRun(dataset, options.pipeline.max_frames));
  std::optional<RenderSource> source;
  if (render) source.emplace(*render);
  {
    Progress progress((scene ? "render and track " : "track ") + std::to_string(variants.size()) + " variants", total,
                      flags.quiet);
    run.results = slam::RunSequence(dataset, options, runs, [&](int d) { progress.Update(d); }, interrupted,
                                    source ? &*source : nullptr);
    progress.Finish("");
  }
  if (render) {
    render->Finish();
    run.render_seconds = render->setup_seconds() + source->seconds();
    render.reset();
    if (flags.no_dataset) {
      std::filesystem::remove_all(dataset_path, ec);
      if (ec) throw InputError(dataset_path.string() + ": cannot remove: " + ec.message());
    }
  }
  run.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  run.track_seconds = run.seconds - run.render_seconds;
  WriteRunReport(run, dataset, folder.path());
  folder.Commit();
  if (flags.json) {
    std::printf("%s\n", SummaryJson(run).dump(2).c_str());
  } else {
    std::printf("%s\n", SummaryMarkdown(run).c_str());
    std::printf("report: %s/report.html (summary.json, summary.md; per variant: trajectory.txt, frames.csv, "
                "metrics.json%s)\n",
                flags.output.c_str(), flags.overlays > 0 ? ", overlays/" : "");
  }
  return 0;
}

}  // namespace

Command AddRunCommand(CLI::App& root) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* app = root.add_subcommand(
      "run",
      "The validation run: render SCENE (a scene file) or take DATASET (a TUM-layout folder), run the\n"
      "dynamic-feature filter and the tracker for every variant over one pass of the frames, and write\n"
      "OUT/summary.json, OUT/summary.md (ATE/RPE with the improvement over `none`, precision/recall) and\n"
      "OUT/report.html (self-contained: plots and overlays). OUT appears only when complete.");
  app->add_option("INPUT", flags->input, "scene file or dataset folder")->required();
  app->add_option("-o,--output", flags->output, "results folder to create")->required();
  app->add_option("--variants", flags->variants, "comma-separated (default none,semantic,geometric,doe,oracle; also doe+)");
  app->add_option("--frames", flags->frames, "number of frames (scene: render this many; dataset: the first N)")
      ->check(CLI::Range(1, 1000000));
  app->add_option("--size", flags->size, "scene only: image size WIDTHxHEIGHT (intrinsics scaled)");
  app->add_option("--seed", flags->seed, "scene only: replaces the scene's seed");
  app->add_option("--detector-profile", flags->detector_profile, "scene only: yolo-tiny or perfect");
  app->add_option("--sensor", flags->sensor, "scene only: sensor profile replacing the scene's (see doe render --help)");
  app->add_option("--theta", flags->theta, "fixed epipolar threshold in pixels (default: the mean D)")
      ->check(CLI::PositiveNumber);
  app->add_option("--tracker", flags->tracker, "doe (default) or opencv-rgbd");
  app->add_option("--threads", flags->threads, "threads for rendering and the variants (default: all cores)")
      ->check(CLI::Range(0, 256));
  app->add_option("--overlays", flags->overlays, "overlay images of every N-th frame per variant (0 = none; default 90)")
      ->check(CLI::Range(0, 1000000));
  app->add_flag("--no-dataset", flags->no_dataset,
                "scene only: keep no dataset (the frames go to the variants in memory; doe render with the same "
                "options writes it byte for byte)");
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print summary.json instead of the tables");
  return {app, [flags] { return RunRun(*flags); }};
}

}  // namespace doe::cli
