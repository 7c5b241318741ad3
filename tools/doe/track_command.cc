// doe track DATASET --variant V -o OUT: the dynamic-feature filter and the RGB-D tracker over a
// dataset; the trajectory, per-frame status, and ATE/RPE against the dataset's ground truth.
#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "slam/sequence_runner.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"

namespace doe::cli {

namespace {

struct TrackFlags {
  std::string dataset, output, variant = "doe", tracker = "doe", detections, detector, camera;
  std::optional<double> theta, depth_scale;
  int frames = 0;
  bool force = false, quiet = false, json = false;
};

int RunTrack(const TrackFlags& flags) {
  slam::SequenceOptions options;
  options.filter.variant = filter::VariantFromName(flags.variant);
  options.filter.fixed_theta = flags.theta;
  options.kind = slam::TrackerKindFromName(flags.tracker);
  if (options.kind == slam::TrackerKind::kNone)
    throw InputError("--tracker none: doe filter runs the filter without a tracker");
  options.force = flags.force;
  options.pipeline.max_frames = flags.frames;
  options.depth_scale = flags.depth_scale;
  options.pipeline.detections = DetectionSourceFromFlags(flags.detections, flags.detector);
  options.pipeline.detections_file = flags.detections;
  if (!flags.camera.empty()) {
    if (auto preset = PinholeCamera::Preset(flags.camera)) {
      options.camera = *preset;
    } else {
      const CameraSettings settings = ReadCameraYaml(flags.camera);
      options.camera = settings.camera;
      if (!options.depth_scale) options.depth_scale = settings.depth_scale;
    }
  }
  const TumDataset dataset = TumDataset::Open(flags.dataset);
  for (const std::string& w : dataset.warnings()) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());

  const std::atomic<bool>* interrupted = CatchInterrupts();
  const long total = flags.frames > 0 ? std::min<long>(flags.frames, static_cast<long>(dataset.size()))
                                      : static_cast<long>(dataset.size());
  Progress progress("track", total, flags.quiet);
  const slam::VariantResult result =
      slam::RunSequence(dataset, options, {{options.filter.variant, flags.output}},
                        [&](int done) { progress.Update(done); }, interrupted)
          .front();
  progress.Finish("");
  const slam::VariantMetrics& m = result.metrics;
  if (flags.json) {
    std::printf("%s\n", slam::MetricsJson(m).dump(2).c_str());
    return 0;
  }
  const slam::TrackingMetrics& t = *m.tracking;
  std::printf("tracker %s, variant %s: %d frames, %ld tracked (%ld relocalised, %ld re-initialised), %ld lost, %d keyframes\n",
              flags.tracker.c_str(), flags.variant.c_str(), m.frames, t.tracked(), t.status[slam::TrackStatus::kRelocalised],
              std::max(0L, t.status[slam::TrackStatus::kInitialised] - 1), t.status[slam::TrackStatus::kLost], t.keyframes);
  if (t.ate)
    std::printf("  ATE RMSE %.4f m (mean %.4f, max %.4f, %zu poses)\n", t.ate->rmse, t.ate->mean, t.ate->max, t.ate->count);
  if (t.rpe_translation && t.rpe_rotation_deg)
    std::printf("  RPE per 1 s RMSE %.4f m, %.3f deg (%zu pairs)\n", t.rpe_translation->rmse, t.rpe_rotation_deg->rmse,
                t.rpe_translation->count);
  if (!t.evaluation_note.empty() && !flags.quiet)
    std::fprintf(stderr, "doe: note: %s%s\n", t.ate ? "" : "no trajectory error: ", t.evaluation_note.c_str());
  if (m.filter && m.filter->evaluation) {
    const filter::Evaluation& e = *m.filter->evaluation;
    std::printf("  filter: precision %s recall %s of moving features, static kept %s\n",
                Fixed(e.moving.Precision(), 3).c_str(), Fixed(e.moving.Recall(), 3).c_str(),
                Fixed(e.StaticKept(), 3).c_str());
  }
  const slam::StageTimings& ms = m.ms_per_frame;
  std::printf("  ms per frame: inputs %.2f, ORB %.2f, matching %.2f, filter %.2f, track %.2f, total %.2f\n", ms.io,
              ms.orb, ms.match, ms.filter, ms.track, ms.total());
  std::printf("  camera: %s; boxes: %s\n  results in %s (trajectory.txt, frames.csv, metrics.json)\n",
              m.camera.c_str(), m.detections.c_str(), flags.output.c_str());
  return 0;
}

}  // namespace

Command AddTrackCommand(CLI::App& root) {
  auto flags = std::make_shared<TrackFlags>();
  CLI::App* app = root.add_subcommand(
      "track",
      "Track DATASET (a TUM-layout folder) with the dynamic-feature filter in front of the RGB-D\n"
      "tracker: the variant decides which keypoints the tracker may use. Writes OUT/trajectory.txt\n"
      "(TUM format, world_from_camera, every frame), OUT/frames.csv (status per frame) and\n"
      "OUT/metrics.json (ATE, RPE per 1 s against groundtruth.txt when the dataset has one).");
  app->add_option("DATASET", flags->dataset, "dataset folder")->required();
  app->add_option("-o,--output", flags->output, "results folder to create")->required();
  app->add_option("--variant", flags->variant, "none, semantic, geometric, doe (default) or oracle");
  app->add_option("--tracker", flags->tracker, "doe (default) or opencv-rgbd (OpenCV contrib's dense RgbdOdometry)");
  app->add_option("--detections", flags->detections, "a detections.json instead of the dataset's own");
  app->add_option("--detector", flags->detector, "hog: OpenCV's HOG people detector; none: no boxes")
      ->check(CLI::IsMember({"hog", "none", "sim"}));
  app->add_option("--theta", flags->theta, "fixed epipolar threshold in pixels (default: the mean D)")
      ->check(CLI::PositiveNumber);
  app->add_option("--camera", flags->camera,
                  "fr1, fr2, fr3 or an ORB-SLAM3 camera.yaml (default: the dataset's camera.yaml, or the TUM\n"
                  "preset named by a freiburg1/2/3 folder name)");
  app->add_option("--depth-scale", flags->depth_scale, "depth PNG value per metre (default 5000 or camera.yaml's)")
      ->check(CLI::PositiveNumber);
  app->add_option("--frames", flags->frames, "track only the first N frames (0 = all)")->check(CLI::NonNegativeNumber);
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print metrics.json instead of the summary lines");
  return {app, [flags] { return RunTrack(*flags); }};
}

}  // namespace doe::cli
