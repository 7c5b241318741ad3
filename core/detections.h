// Detections: the boxes an object detector reports per frame, and detections.json, the file that
// carries them (written by `doe render` from the simulated detector, or by any other detector):
//
//   {"frames": [{"timestamp": "1.033333", "detections": [
//       {"class": "person", "box": [x, y, w, h], "confidence": 0.83, "instance": 3}]}]}
//
// Boxes are pixels, x, y the top-left corner, in the pixel-centre convention (pixel (u, v) covers
// [u - 0.5, u + 0.5)). "instance" is the ground-truth instance id (>= 1) or -1 for a false positive;
// it may be left out (read as -1), as a real detector's output has none. Optional top-level keys
// "profile" and "seed" describe a simulated detector. Timestamps are the TUM stamps, as strings.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>

namespace doe {

// One box a detector reports.
struct Detection {
  // The class the detector reports.
  std::string class_name;
  // The box (pixels, clipped to the image).
  cv::Rect2d box;
  // The detector's score, in (0, 1].
  double confidence = 0;
  // The ground-truth instance the box came from, -1 for a false positive.
  int instance_id = -1;
};

// Intersection over union of two boxes (0 when both are empty).
double IntersectionOverUnion(const cv::Rect2d& a, const cv::Rect2d& b);

// One frame's entry: {"timestamp": timestamp, "detections": [...]}.
nlohmann::json DetectionsToJson(const std::string& timestamp, const std::vector<Detection>& detections);

// A detections.json file keyed by the timestamp string exactly as written.
using DetectionsByTimestamp = std::map<std::string, std::vector<Detection>>;

// InputError naming the file (and the frame and entry) if it is missing, not JSON, or off-format.
DetectionsByTimestamp ReadDetectionsJson(const std::filesystem::path& path);
// Parses the text of such a file; `name` is used in messages in place of a path.
DetectionsByTimestamp ParseDetectionsJson(const std::string& text, const std::string& name);

}  // namespace doe
