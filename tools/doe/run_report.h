// The outputs of `doe run`: summary.json (every metric per variant, and the dataset's dynamic share
// once), summary.md (the dynamic share - moving pixels and keypoints on moving pixels per frame - and
// tables in the style of the DOE paper's Tables 2-4: ATE and RPE RMSE with the improvement over
// `none`, and the filter's precision, recall, F1 and static points kept) and report.html
// (self-contained: the same tables, inline SVG plots of the trajectories, ATE and the dynamic share
// over time side by side, precision/recall, per-frame feature counts, and overlay images embedded as
// data URIs - it opens without network access).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/tum_dataset.h"
#include "slam/sequence_runner.h"
#include "slam/variant_result.h"

namespace doe::cli {

struct RunSummary {
  std::string source;                 // the scene file or dataset given
  std::filesystem::path dataset;      // the dataset tracked
  std::filesystem::path output;       // the run's folder once committed (the variants' folders are inside)
  bool rendered = false;
  bool dataset_kept = true;           // false: rendered in memory only (doe run --no-dataset)
  // Wall times: the whole run; of which the renderer's set-up and frames (a scene is rendered in the
  // same pass as the variants run, so with several threads both overlap); the rest.
  double seconds = 0, render_seconds = 0, track_seconds = 0;
  std::vector<slam::VariantResult> results;  // one per variant, folders committed
};

nlohmann::json SummaryJson(const RunSummary& run);
std::string SummaryMarkdown(const RunSummary& run);
std::string ReportHtml(const RunSummary& run, const TumDataset& dataset);

// The variants' metrics of a summary.json (by variant name), as `doe sweep` reads its jobs' results.
// InputError naming the file for a malformed one.
std::map<std::string, slam::VariantMetrics> ReadRunSummary(const std::filesystem::path& summary_json);

// Writes summary.json, summary.md and report.html into `folder`.
void WriteRunReport(const RunSummary& run, const TumDataset& dataset, const std::filesystem::path& folder);

// `doe filter` and `doe track`: one variant over `dataset` into `output`, with progress on stderr,
// then the summary lines (or, with `json`, metrics.json) on stdout and notes on stderr. Returns 0.
int RunOneVariant(const TumDataset& dataset, const slam::SequenceOptions& options, const std::filesystem::path& output,
                  bool quiet, bool json);

// Improvement of `value` over `baseline` in per cent, as the paper quotes it: (baseline - value) / baseline.
double ImprovementPercent(double baseline, double value);

}  // namespace doe::cli
