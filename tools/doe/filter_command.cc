// doe filter DATASET --variant V -o OUT: the dynamic-feature filter over a dataset, evaluated per
// feature against the simulator's ground truth where the dataset has it.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/tum_dataset.h"
#include "slam/sequence_runner.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/run_report.h"

namespace doe::cli {

namespace {

struct FilterFlags {
  std::string dataset, output, variant = "doe", detections, detector, overlays, without;
  std::optional<double> theta;
  double match_ratio = 0.8;
  bool no_mutual = false;
  bool force = false, quiet = false, json = false;
};

int RunFilter(const FilterFlags& flags) {
  slam::SequenceOptions options;
  options.kind = slam::TrackerKind::kNone;
  options.filter.variant = filter::VariantFromName(flags.variant);
  options.filter.fixed_theta = flags.theta;
  ApplyDoePlusWithout(flags.without, options.filter);
  options.pipeline.match.ratio = flags.match_ratio;
  options.pipeline.match.mutual = !flags.no_mutual;
  options.pipeline.detections = DetectionSourceFromFlags(flags.detections, flags.detector);
  options.pipeline.detections_file = flags.detections;
  options.features_csv = true;
  options.force = flags.force;
  if (!flags.overlays.empty()) {
    int every = 0;
    char rest = 0;
    if (std::sscanf(flags.overlays.c_str(), "every:%d%c", &every, &rest) != 1 || every < 1)
      throw InputError("--overlays: expected every:N with N >= 1, got '" + flags.overlays + "'");
    options.overlay_every = every;
  }
  const TumDataset dataset = TumDataset::Open(flags.dataset);
  for (const std::string& w : dataset.warnings()) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());

  return RunOneVariant(dataset, options, flags.output, flags.quiet, flags.json);
}

}  // namespace

Command AddFilterCommand(CLI::App& root) {
  auto flags = std::make_shared<FilterFlags>();
  CLI::App* app = root.add_subcommand(
      "filter",
      "Run a dynamic-feature filter over DATASET (a TUM-layout folder): ORB features as ORB-SLAM extracts\n"
      "them, matching against the previous frame, and the variant's decisions; with the simulator's\n"
      "ground truth (moving/, mask/, instances.json), per-feature precision and recall of the removal.\n"
      "Writes OUT/metrics.json, OUT/features.csv and, with --overlays, OUT/overlays/.");
  app->add_option("DATASET", flags->dataset, "dataset folder")->required();
  app->add_option("-o,--output", flags->output, "results folder to create")->required();
  app->add_option("--variant", flags->variant, "none, semantic, geometric, doe (default), oracle or doe+");
  app->add_option("--detections", flags->detections,
                  "a detections.json (see README) instead of the dataset's own simulated detections");
  app->add_option("--detector", flags->detector, "hog: OpenCV's HOG people detector; none: no boxes")
      ->check(CLI::IsMember({"hog", "none", "sim"}));
  app->add_option("--theta", flags->theta, "fixed epipolar threshold in pixels (default: the mean D, Eq. 6)")
      ->check(CLI::PositiveNumber);
  app->add_option("--overlays", flags->overlays, "every:N - overlay images of every N-th frame");
  app->add_option("--match-ratio", flags->match_ratio, "matching ratio test, best / second best (default 0.8)")
      ->check(CLI::Range(0.01, 1.0));
  app->add_flag("--no-mutual", flags->no_mutual, "matching without the mutual (cross) check");
  app->add_option("--without", flags->without, WithoutHelp());
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  app->add_flag("--json", flags->json, "print metrics.json instead of the summary lines");
  return {app, [flags] { return RunFilter(*flags); }};
}

}  // namespace doe::cli
