#include "slam/variant_result.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/enum_names.h"
#include "core/error.h"
#include "core/metrics_json.h"
#include "core/tum_dataset.h"

namespace doe::slam {

namespace {

// The statuses metrics.json counts apart from "frames_tracked" (which sums the tracked ones).
constexpr TrackStatus kCountedStatus[] = {TrackStatus::kLost, TrackStatus::kRelocalised, TrackStatus::kInitialised};
std::string StatusKey(TrackStatus status) { return std::string("frames_") + TrackStatusName(status); }

// A share as frames.csv prints it: 6 decimals, empty where undefined (no item counted).
std::string ShareCell(const ShareCount& count) {
  if (count.total == 0) return "";
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%.6f", count.share());
  return buf;
}

}  // namespace

namespace {
constexpr EnumNames<TrackerKind, 3> kTrackers{
    "tracker", {{{TrackerKind::kNone, "none"}, {TrackerKind::kDoe, "doe"}, {TrackerKind::kOpencvRgbd, "opencv-rgbd"}}}};
// The trackers a user (--tracker) or a metrics.json names; "none" is doe filter's, never given.
constexpr EnumNames<TrackerKind, 2> kTrackerChoices{
    "tracker", {{{TrackerKind::kDoe, "doe"}, {TrackerKind::kOpencvRgbd, "opencv-rgbd"}}}};
}  // namespace

TrackerKind TrackerKindFromName(const std::string& name) { return kTrackerChoices.FromName(name); }
const char* TrackerKindName(TrackerKind kind) { return kTrackers.Name(kind); }

namespace {
VariantMetrics ReadMetrics(const nlohmann::json& j, const std::string& where);
}  // namespace

nlohmann::json MetricsJson(const VariantMetrics& m) {
  nlohmann::json j = {{"variant", filter::VariantName(m.variant)}};
  if (m.tracking) j["tracker"] = TrackerKindName(m.tracking->tracker);
  j["dataset"] = m.dataset;
  j["frames"] = m.frames;
  if (m.tracking) {
    const TrackingMetrics& t = *m.tracking;
    j["frames_tracked"] = t.tracked();
    for (TrackStatus status : kCountedStatus) j[StatusKey(status)] = t.status[status];
    j["keyframes"] = t.keyframes;
  }
  j["camera"] = m.camera;
  j["detections"] = m.detections;
  j["ground_truth"] = m.ground_truth;
  if (m.dynamic_share) j["dynamic_share"] = DynamicShareJson(*m.dynamic_share);
  if (m.filter) filter::WriteFilterSummaryJson(*m.filter, j);
  const StageTimings& ms = m.ms_per_frame;
  j["ms_per_frame"] = {{"io", ms.io},         {"orb", ms.orb},     {"match", ms.match},
                       {"filter", ms.filter}, {"track", ms.track}, {"total", ms.total()}};
  if (m.tracking) {
    const TrackingMetrics& t = *m.tracking;
    if (t.ate) {
      j["ate"] = ErrorStatsJson(*t.ate);
      j["ate"]["alignment"] = "se3";
    }
    if (t.rpe_translation && t.rpe_rotation_deg)
      j["rpe"] = {{"delta", 1.0}, {"unit", "s"}, {"translation", ErrorStatsJson(*t.rpe_translation)},
                  {"rotation_deg", ErrorStatsJson(*t.rpe_rotation_deg)}};
    if (!t.evaluation_note.empty()) j["evaluation_note"] = t.evaluation_note;
  }
  return j;
}

VariantMetrics MetricsFromJson(const nlohmann::json& j, const std::string& where) {
  try {
    return ReadMetrics(j, where);
  } catch (const InputError& e) {
    const std::string what = e.what();
    throw InputError(what.compare(0, where.size(), where) == 0 ? what : where + ": " + what);
  }
}

namespace {

VariantMetrics ReadMetrics(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": not a metrics object");
  VariantMetrics m;
  m.variant = filter::VariantFromName(JsonString(j, "variant", where));
  m.dataset = JsonString(j, "dataset", where);
  m.camera = JsonString(j, "camera", where);
  m.detections = JsonString(j, "detections", where);
  m.frames = static_cast<int>(JsonCount(j, "frames", where));
  if (!j.contains("ground_truth") || !j["ground_truth"].is_boolean())
    throw InputError(where + ": 'ground_truth' must be true or false");
  m.ground_truth = j["ground_truth"].get<bool>();
  if (j.contains("dynamic_share")) m.dynamic_share = DynamicShareFromJson(j["dynamic_share"], where + ": dynamic_share");
  if (j.contains("keypoints")) m.filter = filter::FilterSummaryFromJson(j, where);
  if (!j.contains("ms_per_frame")) throw InputError(where + ": 'ms_per_frame' is missing");
  const nlohmann::json& ms = j["ms_per_frame"];
  const std::string in = where + ": ms_per_frame";
  m.ms_per_frame = {JsonNumber(ms, "io", in), JsonNumber(ms, "orb", in), JsonNumber(ms, "match", in),
                    JsonNumber(ms, "filter", in), JsonNumber(ms, "track", in)};
  if (j.contains("tracker")) {
    TrackingMetrics t;
    t.tracker = TrackerKindFromName(JsonString(j, "tracker", where));
    for (TrackStatus status : kCountedStatus) t.status[status] = JsonCount(j, StatusKey(status), where);
    // Tracked frames are stored as their sum; the reader cannot tell tracked from initialised apart
    // beyond what is stored, so the remainder is counted as tracked.
    t.status[TrackStatus::kTracked] =
        JsonCount(j, "frames_tracked", where) - t.status[TrackStatus::kInitialised] - t.status[TrackStatus::kRelocalised];
    if (t.status[TrackStatus::kTracked] < 0) throw InputError(where + ": 'frames_tracked' is below its parts");
    t.keyframes = static_cast<int>(JsonCount(j, "keyframes", where));
    if (j.contains("ate")) t.ate = ErrorStatsFromJson(j["ate"], where + ": ate");
    if (j.contains("rpe")) {
      t.rpe_translation = ErrorStatsFromJson(j["rpe"].value("translation", nlohmann::json()), where + ": rpe: translation");
      t.rpe_rotation_deg =
          ErrorStatsFromJson(j["rpe"].value("rotation_deg", nlohmann::json()), where + ": rpe: rotation_deg");
    }
    if (j.contains("evaluation_note")) t.evaluation_note = JsonString(j, "evaluation_note", where);
    m.tracking = t;
  }
  return m;
}

}  // namespace

std::string FramesCsv(const VariantResult& r) {
  const bool tracking = r.metrics.tracking.has_value();
  std::ostringstream o;
  o << "timestamp,keypoints,matches,removed,theta,degeneracy,boxes,tp,fp,fn,tn,moving_pixels,moving_keypoints";
  if (tracking) o << ",status,usable,map_matches,inliers,keyframe";
  o << "\n";
  for (const FrameRow& row : r.frames) {
    o << FormatStamp(row.stamp) << ",";
    if (row.filter) {
      const filter::FilterFrameRow& f = *row.filter;
      o << f.keypoints << "," << f.matches << "," << f.removed << "," << f.theta << ","
        << filter::DegeneracyName(f.degeneracy) << "," << f.boxes << ",";
      if (f.confusion) o << f.confusion->tp << "," << f.confusion->fp << "," << f.confusion->fn << "," << f.confusion->tn;
      else o << ",,,";
    } else {
      o << ",,,,,,,,,";
    }
    o << "," << ShareCell(row.share ? row.share->pixels : ShareCount{}) << ","
      << ShareCell(row.share && row.share->keypoints ? *row.share->keypoints : ShareCount{});
    if (row.track) {
      const TrackFrameRow& t = *row.track;
      o << "," << TrackStatusName(t.status) << "," << t.usable << "," << t.matches << "," << t.inliers << ","
        << (t.keyframe ? 1 : 0);
    } else if (tracking) {
      o << ",,,,,";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace doe::slam
