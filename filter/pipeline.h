// The per-frame pipeline behind `doe filter`, `doe track` and `doe run`: over a TUM-layout dataset,
// frame by frame, the work every variant shares is done once - the images, the simulator's ground
// truth (moving and instance masks) where the dataset has it, the detector boxes, ORB features
// (filter/orb_extractor.h), their positions without lens distortion when the camera has any, the
// matches against the previous frame, the ground truth at every keypoint and the frame's share of
// moving pixels and keypoints - then each consumer
// (one per variant: the filter and its evaluation, filter/variant_filter.h; the tracker plugs in from
// slam/) sees the frame. Consumers run side by side on up to `threads` threads, each seeing the frames
// in order at its own pace (a fast one is not held at every frame by the slowest); results do not
// depend on the thread count.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/camera.h"
#include "core/detections.h"
#include "core/dynamic_share.h"
#include "core/image.h"
#include "core/tum_dataset.h"
#include "filter/evaluation.h"
#include "filter/frame_inputs.h"
#include "filter/hog_detector.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"

namespace doe::filter {

struct PipelineOptions {
  OrbOptions orb;
  MatchOptions match;
  DetectionSource detections = DetectionSource::kDataset;
  std::filesystem::path detections_file;  // kFile
  HogOptions hog;
  bool features = true;                   // ORB and matching (off for a dense consumer: images only)
  int max_frames = 0;                     // 0 = all
  double depth_scale = kTumDepthScale;    // depth PNG value per metre
  // The camera, if known: every frame's size is checked against it, and with lens distortion the
  // keypoints get undistorted positions (Features::undistorted). Unset: image coordinates.
  std::optional<PinholeCamera> camera;
  int threads = 1;                        // consumers side by side
  void Check() const;                     // throws InputError
};

// One frame as every consumer sees it; valid during Consume only.
struct PipelineFrame {
  size_t index = 0;                       // into the dataset's frames
  double stamp = 0;
  std::string name;                       // the colour image's file name (for overlays)
  RgbdFrame images;
  bool has_ground_truth = false;
  cv::Mat moving, instance;               // CV_8U / CV_16U ground truth (empty without; instance may be)
  std::vector<Detection> detections;
  const Features* current = nullptr;      // null when features are off
  const Features* previous = nullptr;     // null for the first frame
  const std::vector<cv::DMatch>* matches = nullptr;  // current (queryIdx) to previous (trainIdx)
  std::vector<KeypointTruth> truth;       // per current keypoint, with ground truth
  // With ground truth: the moving pixels of the image and, with features, the keypoints on them
  // (truth[i].moving) - how dynamic the frame is (core/dynamic_share.h).
  std::optional<FrameShare> share;
};

// Frames handed over in memory in place of the dataset's image files: a render that feeds the run as
// it goes (sim::DatasetRender in `doe run`). Each frame holds exactly what the dataset's files of that
// frame decode to, so that a run over the source gives the results of a run over the written dataset.
struct SourceFrame {
  cv::Mat color;                      // CV_8UC3, BGR
  cv::Mat depth;                      // CV_16UC1, the depth PNG's values
  cv::Mat moving, instance;           // CV_8UC1 / CV_16UC1 ground truth (the dataset's moving/, mask/)
  std::vector<Detection> detections;  // the frame's entry of the dataset's detections.json
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Frame k's inputs, for k = 0, 1, ... in order, one call at a time. The images may be reused by the
  // next call: the pipeline copies what it keeps.
  virtual void Next(size_t k, SourceFrame* frame) = 0;
};

class FrameConsumer {
 public:
  virtual ~FrameConsumer() = default;
  // Called once per frame, in order; consumers of one pipeline may run concurrently.
  virtual void Consume(const PipelineFrame& frame) = 0;
};

// Mean milliseconds per frame of the shared stages: reading the inputs (images, ground truth, boxes,
// the truth at the keypoints; from a FrameSource: making them, i.e. rendering the frame), ORB
// extraction and undistortion, matching.
struct PipelineTimings {
  int frames = 0;
  double io = 0, orb = 0, match = 0;
};

class SequencePipeline {
 public:
  // Reads the detections file and the ground truth's instance table; InputError for bad options,
  // an empty dataset or a bad file. With a `source`, the frames' images, masks and (for the dataset's
  // own detections) boxes come from it, in order, instead of from the dataset's files; everything else
  // (stamps, names, the instance table) still comes from the dataset. The source must outlive Run.
  SequencePipeline(const TumDataset& dataset, PipelineOptions options, FrameSource* source = nullptr);
  bool has_ground_truth() const { return ground_truth_.available(); }
  // Where the boxes come from (for messages and metrics).
  const std::string& detections() const { return detections_; }
  size_t frames() const { return frames_; }  // the frames a run processes (max_frames applied)

  // Runs every frame through the consumers, each in order; the next frames' inputs are read and their
  // ORB features extracted meanwhile on the other threads (up to 2 x options.threads + 2 frames in
  // flight, counted from the slowest consumer). `progress` gets the number of frames every consumer
  // is done with; a set `cancel` stops the run with InputError("interrupted: <what> ..."). A bad input
  // raises the error of the earliest bad frame after every frame before it was consumed; a consumer's
  // exception is raised the same way (it sees no later frame).
  PipelineTimings Run(const std::vector<FrameConsumer*>& consumers, const std::function<void(int)>& progress = {},
                      const std::atomic<bool>* cancel = nullptr, const std::string& what = "the output");

 private:
  void LoadInputs(size_t k, PipelineFrame& frame) const;
  void LoadFromSource(size_t k, PipelineFrame& frame) const;
  // What both loaders share: the image size against the camera, and the rest of the frame once the
  // images and masks are in it.
  void CheckImageSize(size_t k, const RgbdFrame& images) const;
  void FinishInputs(size_t k, PipelineFrame& frame) const;

  const TumDataset& dataset_;
  PipelineOptions options_;
  FrameSource* source_;
  bool source_detections_;  // the boxes come with the source's frames
  DetectionProvider boxes_;
  std::string detections_;
  GroundTruthMasks ground_truth_;
  size_t frames_ = 0;
};

// The frames a run over `dataset` processes: all, or the first `max_frames` when that is > 0.
size_t FramesToRun(const TumDataset& dataset, int max_frames);

// Undistorted positions of `features`' keypoints for `camera` (left empty when it has no distortion).
void Undistort(Features& features, const PinholeCamera& camera);

}  // namespace doe::filter
