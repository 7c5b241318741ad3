// Runs filter and tracker over a TUM-layout dataset (the work of `doe track`): per frame ORB
// features, matching against the previous frame, the dynamic-feature filter's decisions (the variant
// chooses which keypoints the tracker may use, as the paper inserts DOE into ORB-SLAM3), then
// tracking. Writes
//   trajectory.txt  TUM format, world_from_camera, one pose per frame at the dataset's stamps
//                   (lost frames keep the last known pose; frames.csv says which they are);
//   frames.csv      per frame: timestamp, status, usable keypoints, removed, matches, inliers, keyframe,
//                   and the filter's TP/FP/FN/TN where the dataset has ground-truth masks;
//   metrics.json    frames tracked, ATE (se3 alignment) and RPE (per 1 s) against groundtruth.txt when
//                   the dataset has one, the filter's precision/recall with masks, timing per stage.
// The output folder appears only when complete.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/camera.h"
#include "core/metrics.h"
#include "core/tum_dataset.h"
#include "filter/dynamic_filter.h"
#include "filter/evaluation.h"
#include "filter/frame_inputs.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"
#include "slam/tracker.h"

namespace doe::slam {

enum class TrackerKind { kDoe, kOpencvRgbd };
// "doe" or "opencv-rgbd"; InputError listing them otherwise.
TrackerKind TrackerKindFromName(const std::string& name);
const char* TrackerKindName(TrackerKind kind);

struct SequenceTrackOptions {
  filter::FilterOptions filter;
  filter::OrbOptions orb;
  filter::MatchOptions match;
  filter::DetectionSource detections = filter::DetectionSource::kDataset;
  std::filesystem::path detections_file;
  filter::HogOptions hog;
  TrackerOptions tracker;
  TrackerKind kind = TrackerKind::kDoe;
  // The camera; unset = the dataset's camera.yaml. Its size must match the images.
  std::optional<PinholeCamera> camera;
  std::optional<double> depth_scale;  // PNG value per metre; unset = camera.yaml's or TUM's 5000
  int max_frames = 0;                 // 0 = all
  int overlay_every = 0;              // 0 = none; N = overlays/ of every N-th frame (and the first)
  int threads = 1;                    // variants run side by side on this many threads (results do not depend on it)
  std::filesystem::path output;
  bool force = false;
  // How metrics.json names the dataset and the files in it (empty: by the dataset's own path); `doe
  // run SCENE` tracks a dataset in its unfinished output folder and reports it where it will be.
  std::filesystem::path dataset_name;
  void Check() const;  // throws InputError
};

struct SequenceTrackResult {
  filter::Variant variant = filter::Variant::kDoe;
  std::filesystem::path output;
  int frames = 0;
  int status[4] = {0, 0, 0, 0};  // frames per TrackStatus
  int keyframes = 0;
  std::string camera_source, detections;
  bool has_ground_truth_masks = false;
  filter::Evaluation filter_total;
  std::optional<AteResult> ate;
  std::optional<RpeResult> rpe;
  std::string evaluation_note;  // why ATE/RPE are missing, if they are
  double ms_orb = 0, ms_match = 0, ms_filter = 0, ms_track = 0, ms_total = 0;  // mean per frame
  long keypoints = 0, removed = 0;
  int tracked() const { return status[0] + status[1] + status[2]; }
};

SequenceTrackResult TrackSequence(const TumDataset& dataset, const SequenceTrackOptions& options,
                                  const std::function<void(int)>& progress = {},
                                  const std::atomic<bool>* cancel = nullptr);

// Several variants over the same frames at once (what `doe run` does): images, masks, boxes, ORB
// and matching are computed once per frame, then each variant filters and tracks on its own (in
// parallel up to options.threads). options.filter.variant and options.output are ignored; each run
// writes its own folder, all appear only when every run is complete.
struct VariantRun {
  filter::Variant variant = filter::Variant::kDoe;
  std::filesystem::path output;
};
std::vector<SequenceTrackResult> TrackSequenceVariants(const TumDataset& dataset, const SequenceTrackOptions& options,
                                                       const std::vector<VariantRun>& runs,
                                                       const std::function<void(int)>& progress = {},
                                                       const std::atomic<bool>* cancel = nullptr);

// The tracker's view of one frame: the keypoints pixel-centred (see the .cc) and undistorted, their
// depth (0 where the keypoint's neighbourhood straddles a depth discontinuity), and usable = the
// filter's static label.
TrackerFrame MakeTrackerFrame(double stamp, const filter::Features& features, const filter::FilterReport& report,
                              const cv::Mat1f& depth, const PinholeCamera& camera, double scale_factor);

// The camera for a dataset: `given` if set, else its camera.yaml, else a TUM preset recognised from
// the folder name (rgbd_dataset_freiburg1_xyz -> fr1). InputError when none applies. `source` says
// which it was.
PinholeCamera CameraForDataset(const TumDataset& dataset, const std::optional<PinholeCamera>& given,
                               std::string* source, double* depth_scale);

}  // namespace doe::slam
