// One variant's dynamic-feature filter over a sequence: per frame (filter/pipeline.h) the variant's
// decisions (filter/dynamic_filter.h), their per-feature evaluation against the ground truth where
// the dataset has it (filter/evaluation.h), the frame's row of counts, its overlay image and its
// features.csv rows; over the sequence the totals. `doe filter` is this alone; `doe track` and `doe
// run` put the tracker behind it (slam/variant_runner.h).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/enum_counts.h"
#include "filter/depth_motion.h"
#include "filter/dynamic_filter.h"
#include "filter/evaluation.h"
#include "filter/pipeline.h"

namespace doe::filter {

// One frame's filter outcome (a row of frames.csv).
struct FilterFrameRow {
  int keypoints = 0, matches = 0, removed = 0, boxes = 0;
  double theta = 0;
  Degeneracy degeneracy = Degeneracy::kNone;
  std::optional<Confusion> confusion;  // against the moving mask, with ground truth
};

// A variant's filter totals over a sequence.
struct FilterSummary {
  Variant variant = Variant::kDoe;
  std::optional<double> fixed_theta;    // unset: theta is the mean D of each frame (Eq. 6)
  long keypoints = 0, removed = 0;
  EnumCounts<Degeneracy, kDegeneracyCount> degenerate;  // frames per case
  std::optional<Evaluation> evaluation;  // with ground truth
  double ms_filter = 0;                 // total milliseconds of the decisions (DynamicFilter::Run)
  std::vector<std::string> without;     // doe+'s parts switched off (an ablation)
};

// FilterSummary as metrics.json writes it (the "filter" object holds the evaluation), and back.
// The JSON's ratios are derived; the reader rebuilds the summary from the counts.
void WriteFilterSummaryJson(const FilterSummary& summary, nlohmann::json& metrics);
FilterSummary FilterSummaryFromJson(const nlohmann::json& metrics, const std::string& where);
nlohmann::json ConfusionJson(const Confusion& c);
// The "filter" object of metrics.json: precision, recall, F1, the counts, static kept (in boxes), the
// silhouette counts and the same against dynamic instances (`doe score` writes it too).
nlohmann::json EvaluationJson(const Evaluation& e);
Confusion ConfusionFromJson(const nlohmann::json& j, const std::string& where);

// The header line of features.csv (one row per keypoint and frame).
const char* FeaturesCsvHeader();

class VariantFilter {
 public:
  struct Outputs {
    std::filesystem::path overlays;      // folder for overlay PNGs (with overlay_every > 0)
    int overlay_every = 0;               // 0 = none; N = every N-th frame, the first included
    std::ostream* features_csv = nullptr;  // rows of features.csv; null = none
  };
  VariantFilter(const FilterOptions& options, Outputs outputs);

  // Filters one frame (the pipeline's features must be on), evaluates it where the frame has ground
  // truth, writes its overlay and features.csv rows, and adds it to the summary.
  const FilterReport& Step(const PipelineFrame& frame);
  const FilterReport& report() const { return report_; }  // the last frame's
  const FilterFrameRow& row() const { return row_; }        // the last frame's
  const FilterSummary& summary() const { return summary_; }

 private:
  void WriteFeatureRows(const PipelineFrame& frame) const;

  DynamicFilter filter_;
  Outputs outputs_;
  FilterReport report_;
  FilterFrameRow row_;
  FilterSummary summary_;
  DepthMotionHistory history_;  // doe+: the previous frames' depths, image pyramid and labels
};

}  // namespace doe::filter
