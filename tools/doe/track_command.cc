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
#include "tools/doe/run_report.h"

namespace doe::cli {

namespace {

struct TrackFlags {
  std::string dataset, output, variant = "doe", tracker = "doe", detections, detector, camera, without;
  std::optional<double> theta, depth_scale;
  int frames = 0;
  bool force = false, quiet = false, json = false;
};

int RunTrack(const TrackFlags& flags) {
  slam::SequenceOptions options;
  options.filter.variant = filter::VariantFromName(flags.variant);
  options.filter.fixed_theta = flags.theta;
  ApplyDoePlusWithout(flags.without, options.filter);
  options.kind = slam::TrackerKindFromName(flags.tracker);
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

  return RunOneVariant(dataset, options, flags.output, flags.quiet, flags.json);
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
  app->add_option("--variant", flags->variant, "none, semantic, geometric, doe (default), oracle or doe+");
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
  app->add_option("--without", flags->without, WithoutHelp());
  app->add_option("--frames", flags->frames, "track only the first N frames (0 = all)")->check(CLI::NonNegativeNumber);
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print metrics.json instead of the summary lines");
  return {app, [flags] { return RunTrack(*flags); }};
}

}  // namespace doe::cli
