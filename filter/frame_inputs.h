// What a filter needs per frame beside the images, wherever it runs (`doe filter`, `doe track`):
// the detector boxes (the dataset's simulated detections, a detections file, OpenCV's HOG, or none)
// and, where the dataset has the simulator's ground truth, the moving and instance masks.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/detections.h"
#include "core/tum_dataset.h"
#include "filter/hog_detector.h"

namespace doe::filter {

// Where the detector boxes come from.
enum class DetectionSource {
  kDataset,  // the dataset's own detections.json (the simulated detector); none if it has no file
  kFile,     // a detections.json given by path
  kHog,      // OpenCV's HOG people detector on each frame
  kNone,     // no boxes
};

class DetectionProvider {
 public:
  // Reads the detections file if the source has one (InputError naming file and entry if bad).
  DetectionProvider(const TumDataset& dataset, DetectionSource source, const std::filesystem::path& file = {},
                    const HogOptions& hog = {});
  // The boxes of the frame at `stamp` (colour image for HOG). InputError if a file has no entry for
  // the stamp (tolerance 0.5 ms).
  std::vector<Detection> At(double stamp, const cv::Mat& color) const;
  // Where the boxes come from, for messages and metrics.
  const std::string& description() const { return description_; }

 private:
  struct Row {
    double stamp;
    std::vector<Detection> detections;
  };
  DetectionSource source_;
  HogOptions hog_;
  std::vector<Row> rows_;  // sorted by stamp (file sources)
  bool have_table_ = false;
  std::string file_, description_;
};

// The simulator's per-pixel ground truth of a dataset: moving/ (8-bit), mask/ (16-bit instance ids)
// and instances.json. Absent on real data.
class GroundTruthMasks {
 public:
  explicit GroundTruthMasks(const TumDataset& dataset);
  bool available() const { return available_; }
  const std::vector<bool>& dynamic_ids() const { return dynamic_ids_; }  // by instance id
  // Masks of frame k (index into dataset.frames()); `instance` may come back empty when mask/ lacks
  // the frame. InputError for a missing or malformed moving mask.
  void Load(size_t frame, cv::Size size, cv::Mat* moving, cv::Mat* instance) const;

 private:
  const TumDataset* dataset_;
  bool available_ = false;
  std::vector<bool> dynamic_ids_;
};

// Parses an instances.json ({"instances": [{"id": 3, "dynamic": true}, ...]}) into a table indexed by
// instance id (65536 entries) that is true for dynamic instances; InputError naming `name` if malformed.
std::vector<bool> ParseInstancesJson(const std::string& text, const std::string& name);

}  // namespace doe::filter
