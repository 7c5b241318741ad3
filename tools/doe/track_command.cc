// doe track DATASET --variant V -o OUT: the dynamic-feature filter and the RGB-D tracker over a
// dataset; the trajectory, per-frame status, and ATE/RPE against the dataset's ground truth.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "slam/sequence_tracker.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"

namespace doe::cli {

namespace {

std::atomic<bool> g_track_interrupted{false};
extern "C" void OnTrackInterrupt(int) { g_track_interrupted.store(true); }

struct TrackFlags {
  std::string dataset, output, variant = "doe", tracker = "doe", detections, detector, camera;
  std::optional<double> theta, depth_scale;
  int frames = 0;
  bool force = false, quiet = false, json = false;
};

int RunTrack(const TrackFlags& flags) {
  slam::SequenceTrackOptions options;
  options.filter.variant = filter::VariantFromName(flags.variant);
  options.filter.fixed_theta = flags.theta;
  options.kind = slam::TrackerKindFromName(flags.tracker);
  options.output = flags.output;
  options.force = flags.force;
  options.max_frames = flags.frames;
  options.depth_scale = flags.depth_scale;
  options.detections = DetectionSourceFromFlags(flags.detections, flags.detector);
  options.detections_file = flags.detections;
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

  std::signal(SIGINT, OnTrackInterrupt);
  std::signal(SIGTERM, OnTrackInterrupt);
  const long total = flags.frames > 0 ? std::min<long>(flags.frames, static_cast<long>(dataset.size()))
                                      : static_cast<long>(dataset.size());
  Progress progress("track", total, flags.quiet);
  const slam::SequenceTrackResult r =
      slam::TrackSequence(dataset, options, [&](int done) { progress.Update(done); }, &g_track_interrupted);
  progress.Finish("");
  if (flags.json) {
    std::printf("%s", ReadTextFile(std::filesystem::path(flags.output) / "metrics.json").c_str());
    return 0;
  }
  std::printf("tracker %s, variant %s: %d frames, %d tracked (%d relocalised, %d re-initialised), %d lost, %d keyframes\n",
              flags.tracker.c_str(), flags.variant.c_str(), r.frames, r.tracked(),
              r.status[static_cast<int>(slam::TrackStatus::kRelocalised)],
              std::max(0, r.status[static_cast<int>(slam::TrackStatus::kInitialised)] - 1),
              r.status[static_cast<int>(slam::TrackStatus::kLost)], r.keyframes);
  if (r.ate)
    std::printf("  ATE RMSE %.4f m (mean %.4f, max %.4f, %zu poses)\n", r.ate->stats.rmse, r.ate->stats.mean,
                r.ate->stats.max, r.ate->stats.count);
  if (r.rpe)
    std::printf("  RPE per 1 s RMSE %.4f m, %.3f deg (%zu pairs)\n", r.rpe->translation.rmse, r.rpe->rotation_deg.rmse,
                r.rpe->translation.count);
  if (!r.evaluation_note.empty() && !flags.quiet) {
    std::fprintf(stderr, "doe: note: %s%s\n", r.ate ? "" : "no trajectory error: ", r.evaluation_note.c_str());
  }
  if (r.has_ground_truth_masks && options.kind == slam::TrackerKind::kDoe) {
    const filter::Confusion& c = r.filter_total.moving;
    std::printf("  filter: precision %s recall %s of moving features, static kept %s\n", Fixed(c.Precision(), 3).c_str(),
                Fixed(c.Recall(), 3).c_str(), Fixed(r.filter_total.StaticKept(), 3).c_str());
  }
  std::printf("  ms per frame: filter %.2f (ORB %.2f, matching %.2f, decisions %.2f), track %.2f, total %.2f\n",
              r.ms_orb + r.ms_match + r.ms_filter, r.ms_orb, r.ms_match, r.ms_filter, r.ms_track, r.ms_total);
  std::printf("  camera: %s; boxes: %s\n  results in %s (trajectory.txt, frames.csv, metrics.json)\n",
              r.camera_source.c_str(), r.detections.c_str(), flags.output.c_str());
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
