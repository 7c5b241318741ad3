// Runs variants over a TUM-layout dataset - the work of `doe filter` (tracking off), `doe track` (one
// variant) and `doe run` (several) - on one pass of the per-frame pipeline (filter/pipeline.h):
// images, masks, boxes, ORB and matching once per frame, then per variant the filter and its
// evaluation (filter/variant_filter.h) and, with tracking, the tracker (the variant chooses which
// keypoints the tracker may use, as the paper inserts DOE into ORB-SLAM3). Each variant writes its
// folder:
//   metrics.json    the variant's metrics (slam/variant_result.h: MetricsJson);
//   frames.csv      one row per frame (FramesCsv);
//   trajectory.txt  with tracking: TUM format, world_from_camera, one pose per frame at the dataset's
//                   stamps (lost frames keep the last known pose; frames.csv says which they are);
//   features.csv    with `features_csv`: one row per keypoint and frame;
//   overlays/       every N-th frame: keypoints coloured by outcome, the detector boxes.
// All folders appear only when every variant is complete.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/tum_dataset.h"
#include "filter/dynamic_filter.h"
#include "filter/pipeline.h"
#include "slam/tracker.h"
#include "slam/variant_result.h"

namespace doe::slam {

struct SequenceOptions {
  filter::FilterOptions filter;        // filter.variant is each run's
  filter::PipelineOptions pipeline;    // camera, depth_scale and threads are set by the runner
  TrackerOptions tracker;
  TrackerKind kind = TrackerKind::kDoe;  // kNone: the filter alone
  // The camera; unset = the dataset's camera.yaml or a TUM preset by folder name (required with
  // tracking; without, image coordinates when there is none). Its size must match the images.
  std::optional<PinholeCamera> camera;
  std::optional<double> depth_scale;   // PNG value per metre; unset = camera.yaml's or TUM's 5000
  int overlay_every = 0;               // 0 = none; N = overlays/ of every N-th frame (and the first)
  bool features_csv = false;           // write features.csv per variant
  int threads = 1;                     // variants side by side (results do not depend on it)
  bool force = false;                  // replace existing output folders
  // How metrics.json names the dataset and the files in it (empty: by the dataset's own path); `doe
  // run SCENE` tracks a dataset in its unfinished output folder and reports it where it will be.
  std::filesystem::path dataset_name;
  void Check(filter::Variant variant) const;  // throws InputError
};

struct VariantRun {
  filter::Variant variant = filter::Variant::kDoe;
  std::filesystem::path output;
};

// Runs every variant over one pass of the dataset's frames. With a `source` the images come from it
// as they are made (filter::FrameSource: a render in the same pass) instead of from the dataset's
// image files; the first frame's images are then not checked before the run.
std::vector<VariantResult> RunSequence(const TumDataset& dataset, const SequenceOptions& options,
                                       const std::vector<VariantRun>& runs,
                                       const std::function<void(int)>& progress = {},
                                       const std::atomic<bool>* cancel = nullptr,
                                       filter::FrameSource* source = nullptr);

// The tracker's view of one frame: the keypoints at their undistorted positions (features.undistorted,
// required when the camera has lens distortion), their depth looked up at the image position (0 where
// the keypoint's neighbourhood straddles a depth discontinuity), and usable = the filter's static label.
TrackerFrame MakeTrackerFrame(double stamp, const filter::Features& features, const filter::FilterReport& report,
                              const cv::Mat1f& depth, const PinholeCamera& camera, double scale_factor);

}  // namespace doe::slam
