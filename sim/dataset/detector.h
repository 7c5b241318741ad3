// A simulated object detector that errs like YOLO-Tiny, the semantic prior of the DOE filter (see
// seed/doe-paper.txt, sections 3.1-3.2): from the renderer's ground-truth boxes of one frame it makes
// the detections a real lightweight detector would report, with misses, loose and jittered boxes,
// confidences, false positives and optionally one frame of latency.
//
// Pixel boxes are cv::Rect2d with x, y the top-left corner in the pixel-centre convention: pixel (u, v)
// covers [u - 0.5, u + 0.5) x [v - 0.5, v + 0.5), so a W x H image spans [-0.5, W - 0.5) x [-0.5, H - 0.5).
//
// Determinism: the detections computed for frame k depend only on (seed, k, the ground truth of frame
// k). Each instance draws from its own random stream seeded with hash(seed, k, instance_id), false
// positives from hash(seed, k, 0), so frames can be processed in any order, on any thread, and adding
// or removing one instance never changes what happens to the others.
//
// Dataset files (written beside the rendered frames; timestamps are the TUM stamps, as strings):
//
//   detections.json: {"frames": [{"timestamp": "1.033333", "detections": [
//                       {"class": "person", "box": [x, y, w, h], "confidence": 0.83, "instance": 3}]}]}
//     "instance" is the ground-truth instance id (>= 1) or -1 for a false positive; it may be left out
//     (read as -1), as a real detector's output has none.
//   boxes.json:      {"frames": [{"timestamp": "1.033333", "boxes": [
//                       {"instance": 3, "class": "person", "full_box": [x, y, w, h],
//                        "visible_box": [x, y, w, h], "visible_pixels": 5120, "visible_fraction": 0.64}]}]}
//
// Readers are strict: unknown keys, missing keys, wrong types, values out of range and repeated
// timestamps are InputErrors naming the file, the frame and the entry.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/detections.h"

namespace doe::sim {

// The ground truth of one instance in one frame, as the renderer projects it.
struct GroundTruthBox {
  // The instance id of the object (>= 1; 0 is the background in the instance masks).
  uint16_t instance_id = 1;
  // The object's class: "person", "box", "chair", ...
  std::string class_name;
  // The projected box of the whole object, occluded parts included, clipped to the image (pixels).
  cv::Rect2d full_box;
  // The tight box of the object's visible pixels (empty if none is visible).
  cv::Rect2d visible_box;
  // The number of pixels of the instance in the mask.
  int visible_pixels = 0;
  // visible pixels / pixels of the unoccluded silhouette, in [0, 1].
  double visible_fraction = 0;
};

// Detection and detections.json live in core (core/detections.h): the filter reads them too.
using doe::Detection;
using doe::DetectionsByTimestamp;
using doe::DetectionsToJson;
using doe::ReadDetectionsJson;

// Which box of an instance the detector estimates.
enum class DetectorBoxSource {
  // The whole object, occluded parts included: real detectors are trained on amodal person boxes and
  // predict the whole person even when a desk hides the legs.
  kFull,
  // Only the visible part (the tight box of the visible pixels).
  kVisible,
};

// How the simulated detector errs. Fields are grouped by the error they model; FromName() gives the
// calibrated profiles. Call Check() after changing fields.
struct DetectorProfile {
  // A name for reports ("yolo-tiny", "perfect", "custom").
  std::string name = "custom";
  // The classes the detector knows; instances of other classes are never detected.
  std::vector<std::string> classes = {"person"};

  // --- Misses. An instance with at least one visible pixel whose source box is not empty is detected
  // with probability (1 - miss_floor) * L(visible_fraction; visible_fraction_50, visible_fraction_width)
  //                                     * L(box height; height_50_px, height_width_px),
  // L(x; c, s) = 1 / (1 + exp(-(x - c) / s)) (a step x >= c when s = 0); the box height is that of the
  // source box. The product of the two logistics is the instance's "quality" q in [0, 1].
  // Miss rate of even large, fully visible objects, in [0, 1).
  double miss_floor = 0.0;
  // Visible fraction at which the visibility factor is 1/2, in [0, 1].
  double visible_fraction_50 = 0.0;
  // Width of the visibility logistic (>= 0; 0 = a step).
  double visible_fraction_width = 0.0;
  // Box height at which the size factor is 1/2, pixels (>= 0).
  double height_50_px = 0.0;
  // Width of the size logistic, pixels (>= 0; 0 = a step).
  double height_width_px = 0.0;

  // --- Box errors. With (cx, cy, w, h) the source box, the detector's box is centred at
  // (cx + center_jitter * w * n1, cy + center_jitter * h * n2), sized w * enlargement * exp(scale_sigma * n3)
  // by h * enlargement * exp(scale_sigma * n4) with n1..n4 standard normal, then clipped to the image.
  // Which box the detector estimates.
  DetectorBoxSource box_source = DetectorBoxSource::kFull;
  // Standard deviation of the centre error as a fraction of the box width (x) and height (y) (>= 0).
  double center_jitter = 0.0;
  // Standard deviation of the log of the width and height factors (log-normal scale error, >= 0).
  double scale_sigma = 0.0;
  // Systematic size factor of the box (> 0; YOLO-Tiny boxes are loose: about 1.05-1.15).
  double enlargement = 1.0;

  // --- Confidence of true detections: confidence_at_zero + (confidence_at_one - confidence_at_zero) * q
  // + confidence_noise * n, clamped to [0.001, 1]: larger and better visible objects score higher.
  // Confidence of an instance of quality 0, in (0, 1].
  double confidence_at_zero = 1.0;
  // Confidence of an instance of quality 1, in (0, 1].
  double confidence_at_one = 1.0;
  // Standard deviation of the confidence noise (>= 0).
  double confidence_noise = 0.0;

  // --- False positives: Poisson(false_positive_rate) boxes per frame of a random known class, of
  // height log-uniform in [false_positive_min_height_px, false_positive_max_height * image height],
  // aspect (width / height) uniform in [false_positive_min_aspect, false_positive_max_aspect], placed
  // uniformly inside the image (clipped when larger), confidence uniform in
  // [false_positive_min_confidence, false_positive_max_confidence], instance -1.
  // Mean false positives per frame before the confidence threshold (>= 0, <= 100).
  double false_positive_rate = 0.0;
  // Smallest false-positive box height, pixels (> 0).
  double false_positive_min_height_px = 30.0;
  // Largest false-positive box height as a fraction of the image height (> 0, <= 1).
  double false_positive_max_height = 0.8;
  // Aspect range of false-positive boxes (0 < min <= max).
  double false_positive_min_aspect = 0.3;
  double false_positive_max_aspect = 0.6;
  // Confidence range of false positives (0 < min <= max <= 1).
  double false_positive_min_confidence = 0.25;
  double false_positive_max_confidence = 0.5;

  // --- Output.
  // Detections (true and false) with a confidence below this are dropped, in [0, 1].
  double confidence_threshold = 0.0;
  // One frame of latency: frame k reports the boxes computed for frame k - 1; frame 0 reports none.
  bool one_frame_latency = false;

  // Throws InputError naming the first bad field and its value.
  void Check() const;

  // Probability that the instance is reported (detected and not dropped by the threshold) by DetectImage,
  // from the formulas above: 0 for unknown classes, no visible pixel or an empty source box.
  double ReportProbability(const GroundTruthBox& truth) const;
  // The quality q of an instance (the product of the two logistics; see "Misses").
  double Quality(const GroundTruthBox& truth) const;
  // Mean number of false positives per frame that pass the confidence threshold.
  double ReportedFalsePositiveRate() const;
  // Whether the detector knows the class.
  bool Knows(const std::string& class_name) const;

  // The calibrated profiles, InputError listing the known names for any other:
  //  - "yolo-tiny": median IoU with the full box about 0.76, recall about 0.92 for people taller than
  //    50 px that are at least half visible, 0.2 false positives per frame, threshold 0.25, no latency
  //    (measured by tests/sim/detector_test.cc on people of log-uniform height in [20, 450] px and
  //    uniform visible fraction, 640x480);
  //  - "perfect": every known-class instance with a visible pixel, box = full box, confidence 1, no
  //    false positives, no latency.
  static DetectorProfile FromName(const std::string& name);
  // The names FromName accepts.
  static std::vector<std::string> KnownNames();
};

// The detector of one sequence.
class SimulatedDetector {
 public:
  // Checks the profile (InputError) and the image size (positive, InputError).
  SimulatedDetector(DetectorProfile profile, uint64_t seed, cv::Size image);

  // What the detector reports at frame `frame_index` (>= 0). Without latency this is
  // DetectImage(frame_index, truth). With latency it is DetectImage(frame_index - 1, truth of the
  // previous call), frame 0 reporting none; the calls must then come in frame order (a call for frame k
  // > 0 must follow the call for frame k - 1; a broken order is a DOE_CHECK). Out of order, call
  // DetectImage(k - 1, truth of k - 1) directly.
  std::vector<Detection> Detect(int frame_index, const std::vector<GroundTruthBox>& truth);

  // The detections computed from the image of frame `frame_index` (>= 0), ignoring latency: true
  // detections in the order of `truth`, then the false positives. Stateless and thread-safe.
  // Instance ids must be >= 1 and unique within the frame (DOE_CHECK).
  std::vector<Detection> DetectImage(int frame_index, const std::vector<GroundTruthBox>& truth) const;

  const DetectorProfile& profile() const { return profile_; }
  cv::Size image_size() const { return image_; }

 private:
  DetectorProfile profile_;
  uint64_t seed_;
  cv::Size image_;
  // With latency: the frame and the truth of the previous call of Detect.
  int previous_frame_ = -1;
  std::vector<GroundTruthBox> previous_truth_;
};

// One frame's entry of boxes.json / detections.json (see the file comment):
// {"timestamp": timestamp, "boxes": [...]} and {"timestamp": timestamp, "detections": [...]}.
nlohmann::json BoxesToJson(const std::string& timestamp, const std::vector<GroundTruthBox>& boxes);

// The contents of a boxes.json or detections.json file, keyed by the timestamp string exactly as written
// (std::map orders the strings lexicographically, which is time order only for equally formatted stamps).
using BoxesByTimestamp = std::map<std::string, std::vector<GroundTruthBox>>;

// Read the files above. InputError naming the file (and the frame and entry) if the file is missing,
// not JSON, or does not follow the format.
BoxesByTimestamp ReadBoxesJson(const std::filesystem::path& path);
// Parses the text of a boxes.json; `name` is used in messages in place of a path.
BoxesByTimestamp ParseBoxesJson(const std::string& text, const std::string& name);

}  // namespace doe::sim
