#include "filter/variant_filter.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/metrics_json.h"
#include "filter/overlay.h"

namespace doe::filter {

namespace {

using Clock = std::chrono::steady_clock;

// The degenerate cases metrics.json counts (by their names), and the counts it stores as they are named.
constexpr Degeneracy kDegenerateCases[] = {Degeneracy::kTooFewMatches, Degeneracy::kRankDeficientF,
                                           Degeneracy::kHomography};
const std::pair<const char*, long Confusion::*> kConfusionCounts[] = {
    {"tp", &Confusion::tp}, {"fp", &Confusion::fp}, {"fn", &Confusion::fn}, {"tn", &Confusion::tn}};
const std::pair<const char*, long Evaluation::*> kEvaluationCounts[] = {
    {"static_keypoints", &Evaluation::static_total},
    {"static_keypoints_kept", &Evaluation::static_kept},
    {"static_in_box_keypoints", &Evaluation::static_in_box_total},
    {"static_in_box_keypoints_kept", &Evaluation::static_in_box_kept}};

}  // namespace

nlohmann::json ConfusionJson(const Confusion& c) {
  nlohmann::json j = {{"precision", c.Precision()}, {"recall", c.Recall()}, {"f1", c.F1()}};
  for (const auto& [key, count] : kConfusionCounts) j[key] = c.*count;
  return j;
}

Confusion ConfusionFromJson(const nlohmann::json& j, const std::string& where) {
  Confusion c;
  for (const auto& [key, count] : kConfusionCounts) c.*count = JsonCount(j, key, where);
  return c;
}

void WriteFilterSummaryJson(const FilterSummary& s, nlohmann::json& m) {
  m["theta"] = s.fixed_theta ? nlohmann::json(*s.fixed_theta) : nlohmann::json("mean");
  m["keypoints"] = s.keypoints;
  m["removed"] = s.removed;
  if (!s.without.empty()) m["without"] = s.without;
  m["degenerate_frames"] = nlohmann::json::object();
  for (Degeneracy d : kDegenerateCases) m["degenerate_frames"][DegeneracyName(d)] = s.degenerate[d];
  if (s.evaluation) m["filter"] = EvaluationJson(*s.evaluation);
}

nlohmann::json EvaluationJson(const Evaluation& e) {
  nlohmann::json f = ConfusionJson(e.moving);
  f["static_kept"] = e.StaticKept();
  f["static_in_box_kept"] = e.StaticInBoxKept();
  for (const auto& [key, count] : kEvaluationCounts) f[key] = e.*count;
  f["static_at_silhouettes"] = e.static_at_silhouette;
  f["fp_at_silhouettes"] = e.fp_at_silhouette;
  f["precision_off_silhouettes"] = e.PrecisionOffSilhouettes();
  f["against_dynamic_instances"] = ConfusionJson(e.dynamic_instance);
  return f;
}

FilterSummary FilterSummaryFromJson(const nlohmann::json& m, const std::string& where) {
  FilterSummary s;
  s.variant = VariantFromName(JsonString(m, "variant", where));
  if (m.contains("theta") && m["theta"].is_number()) s.fixed_theta = m["theta"].get<double>();
  s.keypoints = JsonCount(m, "keypoints", where);
  s.removed = JsonCount(m, "removed", where);
  if (m.contains("without") && m["without"].is_array())
    for (const auto& part : m["without"])
      if (part.is_string()) s.without.push_back(part.get<std::string>());
  if (m.contains("degenerate_frames"))
    for (Degeneracy d : kDegenerateCases)
      s.degenerate[d] = JsonCount(m["degenerate_frames"], DegeneracyName(d), where + ": degenerate_frames");
  if (!m.contains("filter")) return s;
  const nlohmann::json& f = m["filter"];
  Evaluation e;
  e.moving = ConfusionFromJson(f, where + ": filter");
  for (const auto& [key, count] : kEvaluationCounts) e.*count = JsonCount(f, key, where + ": filter");
  // Written since the silhouette counts were added; older files read as none.
  if (f.contains("fp_at_silhouettes")) {
    e.static_at_silhouette = JsonCount(f, "static_at_silhouettes", where + ": filter");
    e.fp_at_silhouette = JsonCount(f, "fp_at_silhouettes", where + ": filter");
  }
  if (!f.contains("against_dynamic_instances")) throw InputError(where + ": filter: 'against_dynamic_instances' is missing");
  e.dynamic_instance = ConfusionFromJson(f["against_dynamic_instances"], where + ": filter: against_dynamic_instances");
  s.evaluation = e;
  return s;
}

const char* FeaturesCsvHeader() {
  return "timestamp,x,y,octave,label,reason,distance,in_box,matched,truth_moving,truth_dynamic_instance,truth_silhouette\n";
}

VariantFilter::VariantFilter(const FilterOptions& options, Outputs outputs)
    : filter_(options), outputs_(std::move(outputs)), history_(options) {
  summary_.variant = options.variant;
  summary_.fixed_theta = options.fixed_theta;
  summary_.without = DoePlusPartsOff(options);
}

const FilterReport& VariantFilter::Step(const PipelineFrame& s) {
  DOE_CHECK(s.current != nullptr, "the filter needs the pipeline's features");
  if (s.has_ground_truth && !summary_.evaluation) summary_.evaluation = Evaluation{};
  const auto t0 = Clock::now();
  FilterInput input;
  input.current = &s.current->keypoints;
  input.previous = s.previous ? &s.previous->keypoints : nullptr;
  // F and D on the undistorted positions where the camera has distortion (the pipeline fills both
  // frames' or neither's).
  if (!s.current->undistorted.empty()) input.current_points = &s.current->undistorted;
  if (s.previous && !s.previous->undistorted.empty()) input.previous_points = &s.previous->undistorted;
  input.matches = s.matches;
  input.detections = &s.detections;
  input.moving_mask = s.has_ground_truth ? &s.moving : nullptr;
  const bool depth = filter_.options().variant == Variant::kDoePlus;
  if (depth) history_.Prepare(s.images.color, s.images.depth, s.previous != nullptr, input);
  report_ = filter_.Run(input);
  if (depth) history_.Keep(report_);
  summary_.ms_filter += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  row_ = FilterFrameRow{};
  row_.keypoints = static_cast<int>(s.current->keypoints.size());
  row_.matches = report_.matches;
  row_.removed = report_.dynamic_count;
  row_.boxes = static_cast<int>(s.detections.size());
  row_.theta = report_.theta;
  row_.degeneracy = report_.degeneracy;
  if (s.has_ground_truth) {
    const Evaluation e = Evaluate(report_, s.truth);
    row_.confusion = e.moving;
    summary_.evaluation->Add(e);
  }
  summary_.keypoints += row_.keypoints;
  summary_.removed += row_.removed;
  summary_.degenerate[report_.degeneracy] += 1;
  if (outputs_.overlay_every > 0 && s.index % static_cast<size_t>(outputs_.overlay_every) == 0)
    DrawFilterOverlay(s.images.color, s.current->keypoints, report_, s.has_ground_truth ? &s.truth : nullptr,
                      s.detections, outputs_.overlays / s.name);
  if (outputs_.features_csv) WriteFeatureRows(s);
  return report_;
}

void VariantFilter::WriteFeatureRows(const PipelineFrame& s) const {
  std::ostream& csv = *outputs_.features_csv;
  const std::string stamp = FormatStamp(s.stamp);
  char row[256];
  for (size_t i = 0; i < s.current->keypoints.size(); ++i) {
    const KeypointDecision& d = report_.keypoints[i];
    const cv::KeyPoint& p = s.current->keypoints[i];
    // %.9g: the keypoint's float position exactly (doe score looks the same pixel up again).
    std::snprintf(row, sizeof(row), "%s,%.9g,%.9g,%d,%s,%s,%.4f,%d,%d,", stamp.c_str(), p.pt.x, p.pt.y, p.octave,
                  d.label == Label::kDynamic ? "dynamic" : "static", ReasonName(d.reason), d.distance, d.in_box ? 1 : 0,
                  d.previous >= 0 ? 1 : 0);
    csv << row;
    if (s.has_ground_truth)
      csv << (s.truth[i].moving ? 1 : 0) << "," << (s.truth[i].dynamic_instance ? 1 : 0) << "," << (s.truth[i].at_silhouette ? 1 : 0);
    else csv << ",,";
    csv << "\n";
  }
}

}  // namespace doe::filter
