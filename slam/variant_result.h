// The result of one variant over a sequence - what `doe filter`, `doe track` and `doe run` report -
// as one typed value: the metrics (written to metrics.json and read back from it, e.g. by `doe
// sweep`), the per-frame rows (frames.csv, the report's plots) and, with tracking, the trajectory and
// its per-pose ATE. Timings have one meaning each (StageTimings).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dynamic_share.h"
#include "core/enum_counts.h"
#include "core/metrics.h"
#include "core/trajectory.h"
#include "filter/variant_filter.h"
#include "slam/tracker.h"

namespace doe::slam {

// kNone: the filter alone (`doe filter`); kDoe: slam/tracker.h; kOpencvRgbd: OpenCV's dense odometry.
enum class TrackerKind { kNone, kDoe, kOpencvRgbd };
// "doe" or "opencv-rgbd" (kNone is not a name a user gives); InputError listing them otherwise.
TrackerKind TrackerKindFromName(const std::string& name);
const char* TrackerKindName(TrackerKind kind);

// Mean milliseconds per frame, each stage counted once: io = reading images, ground truth and boxes;
// orb = extraction (and undistortion); match = matching; filter = the variant's decisions alone;
// track = the tracker. io, orb and match are shared by the variants of one run.
struct StageTimings {
  double io = 0, orb = 0, match = 0, filter = 0, track = 0;
  double total() const { return io + orb + match + filter + track; }
};

struct TrackingMetrics {
  TrackerKind tracker = TrackerKind::kDoe;
  EnumCounts<TrackStatus, kTrackStatusCount> status;  // frames per status
  int keyframes = 0;
  std::optional<ErrorStats> ate;                      // se3 alignment
  std::optional<ErrorStats> rpe_translation, rpe_rotation_deg;  // per 1 s
  std::string evaluation_note;                        // why ATE/RPE are missing, if they are
  long tracked() const {
    return status[TrackStatus::kInitialised] + status[TrackStatus::kTracked] + status[TrackStatus::kRelocalised];
  }
};

struct VariantMetrics {
  filter::Variant variant = filter::Variant::kDoe;
  std::string dataset, camera, detections;  // as reported (paths where the dataset will be)
  int frames = 0;
  bool ground_truth = false;                // the dataset has the simulator's masks
  std::optional<DynamicShare> dynamic_share;  // with ground truth: moving pixels and keypoints per frame
  std::optional<filter::FilterSummary> filter;  // unset for the dense tracker (no keypoints)
  StageTimings ms_per_frame;
  std::optional<TrackingMetrics> tracking;  // unset with tracking off
};

// metrics.json, and back (InputError naming `where` and the field for a malformed file).
nlohmann::json MetricsJson(const VariantMetrics& metrics);
VariantMetrics MetricsFromJson(const nlohmann::json& json, const std::string& where);

struct TrackFrameRow {
  TrackStatus status = TrackStatus::kLost;
  int usable = 0, matches = 0, inliers = 0;  // usable keypoints; map points matched; inliers
  bool keyframe = false;
};

struct FrameRow {
  double stamp = 0;
  std::optional<FrameShare> share;               // with ground truth (keypoints unset for the dense tracker)
  std::optional<filter::FilterFrameRow> filter;  // unset for the dense tracker
  std::optional<TrackFrameRow> track;            // unset with tracking off
};

struct VariantResult {
  VariantMetrics metrics;
  std::filesystem::path output;   // the variant's folder (where it is once committed)
  std::vector<FrameRow> frames;
  Trajectory trajectory;          // with tracking: one pose per frame (lost frames keep the last)
  std::optional<AteResult> ate;   // with tracking and ground truth: alignment and per-pose errors
};

// frames.csv: timestamp, the filter's columns (keypoints, matches, removed, theta, degeneracy, boxes,
// tp, fp, fn, tn), the frame's dynamic share (moving_pixels, moving_keypoints: shares in [0, 1] with 6
// decimals), then with tracking status, usable, map_matches, inliers, keyframe. Cells that do not
// apply are empty (moving_keypoints also for a frame without keypoints).
std::string FramesCsv(const VariantResult& result);

}  // namespace doe::slam
