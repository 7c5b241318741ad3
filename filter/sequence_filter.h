// Runs the filter over a TUM-layout dataset (the work of `doe filter`): per frame ORB features,
// matching against the previous frame, the dynamic-feature decisions, and - where the dataset has the
// simulator's ground truth (moving/, mask/, instances.json) - their per-feature evaluation. Writes
//   features.csv   one row per keypoint: timestamp, x, y, octave, label, reason, D, in_box, matched,
//                  and the truth (moving, dynamic_instance; empty without ground truth);
//   frames.csv     one row per frame: timestamp, keypoints, matches, removed, theta, degeneracy, boxes,
//                  and TP, FP, FN, TN (empty without ground truth);
//   metrics.json   totals (TP, FP, FN, TN, precision, recall, F1, static points kept, static points in
//                  boxes kept), per-stage timing, degenerate-frame counts;
//   overlays/      every N-th frame: keypoints coloured by outcome, detector boxes drawn.
// The output folder appears only when complete (a temporary folder renamed into place).
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "core/tum_dataset.h"
#include "filter/dynamic_filter.h"
#include "filter/evaluation.h"
#include "filter/frame_inputs.h"
#include "filter/hog_detector.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"

namespace doe::filter {


struct SequenceFilterOptions {
  FilterOptions filter;
  OrbOptions orb;
  MatchOptions match;
  DetectionSource detections = DetectionSource::kDataset;
  std::filesystem::path detections_file;  // kFile
  HogOptions hog;
  int overlay_every = 0;                  // 0 = no overlays; N = every N-th frame (and the first)
  std::filesystem::path output;
  bool force = false;
  void Check() const;
};

struct SequenceFilterResult {
  int frames = 0;
  bool has_ground_truth = false;
  Evaluation total;
  int degenerate[4] = {0, 0, 0, 0};   // frames per Degeneracy value
  double ms_orb = 0, ms_match = 0, ms_filter = 0;  // mean per frame
  long keypoints = 0, removed = 0;
  std::string detections;             // where the boxes came from, for messages
};

SequenceFilterResult FilterSequence(const TumDataset& dataset, const SequenceFilterOptions& options,
                                    const std::function<void(int)>& progress = {},
                                    const std::atomic<bool>* cancel = nullptr);

}  // namespace doe::filter
