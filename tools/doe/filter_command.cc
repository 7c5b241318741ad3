// doe filter DATASET --variant V -o OUT: the dynamic-feature filter over a dataset, evaluated per
// feature against the simulator's ground truth where the dataset has it.
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/tum_dataset.h"
#include "filter/sequence_filter.h"
#include "tools/doe/command.h"
#include "tools/doe/flags.h"
#include "tools/doe/number_format.h"
#include "tools/doe/progress.h"

namespace doe::cli {

namespace {

std::atomic<bool> g_filter_interrupted{false};
extern "C" void OnFilterInterrupt(int) { g_filter_interrupted.store(true); }

struct FilterFlags {
  std::string dataset, output, variant = "doe", detections, detector, overlays;
  std::optional<double> theta;
  double match_ratio = 0.8;
  bool no_mutual = false;
  bool force = false, quiet = false;
};

int RunFilter(const FilterFlags& flags) {
  filter::SequenceFilterOptions options;
  options.filter.variant = filter::VariantFromName(flags.variant);
  options.filter.fixed_theta = flags.theta;
  options.match.ratio = flags.match_ratio;
  options.match.mutual = !flags.no_mutual;
  options.output = flags.output;
  options.force = flags.force;
  options.detections = DetectionSourceFromFlags(flags.detections, flags.detector);
  options.detections_file = flags.detections;
  if (!flags.overlays.empty()) {
    int every = 0;
    char rest = 0;
    if (std::sscanf(flags.overlays.c_str(), "every:%d%c", &every, &rest) != 1 || every < 1)
      throw InputError("--overlays: expected every:N with N >= 1, got '" + flags.overlays + "'");
    options.overlay_every = every;
  }
  const TumDataset dataset = TumDataset::Open(flags.dataset);
  for (const std::string& w : dataset.warnings()) std::fprintf(stderr, "doe: warning: %s\n", w.c_str());

  std::signal(SIGINT, OnFilterInterrupt);
  std::signal(SIGTERM, OnFilterInterrupt);
  Progress progress("filter", static_cast<long>(dataset.size()), flags.quiet);
  const filter::SequenceFilterResult r =
      filter::FilterSequence(dataset, options, [&](int done) { progress.Update(done); }, &g_filter_interrupted);
  progress.Finish("");
  if (!r.has_ground_truth && !flags.quiet)
    std::fprintf(stderr, "doe: note: %s has no ground-truth masks (moving/, instances.json): labels and counts only\n",
                 flags.dataset.c_str());
  std::printf("variant %s: %d frames, %ld keypoints, %ld removed (boxes: %s)\n", flags.variant.c_str(), r.frames,
              r.keypoints, r.removed, r.detections.c_str());
  if (r.has_ground_truth) {
    const filter::Confusion& c = r.total.moving;
    std::printf("  moving features: precision %s  recall %s  F1 %s  (TP %ld FP %ld FN %ld TN %ld)\n",
                Fixed(c.Precision(), 3).c_str(), Fixed(c.Recall(), 3).c_str(), Fixed(c.F1(), 3).c_str(), c.tp, c.fp,
                c.fn, c.tn);
    std::printf("  static features kept %s, static features inside boxes kept %s\n",
                Fixed(r.total.StaticKept(), 3).c_str(), Fixed(r.total.StaticInBoxKept(), 3).c_str());
  }
  std::printf("  ms per frame: ORB %.2f, matching %.2f, filter %.2f; degenerate frames: %d too few matches, "
              "%d homography\n",
              r.ms_orb, r.ms_match, r.ms_filter, r.degenerate[1], r.degenerate[3]);
  std::printf("  results in %s (metrics.json, features.csv%s)\n", flags.output.c_str(),
              options.overlay_every ? ", overlays/" : "");
  return 0;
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
  app->add_option("--variant", flags->variant, "none, semantic, geometric, doe (default) or oracle");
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
  app->add_flag("--force", flags->force, "replace the output folder if it exists");
  app->add_flag("-q,--quiet", flags->quiet, "no progress on stderr");
  return {app, [flags] { return RunFilter(*flags); }};
}

}  // namespace doe::cli
