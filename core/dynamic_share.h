// How dynamic a sequence is, measured on the simulator's ground truth: per frame the share of the
// image's pixels that move (moving/<ts>.png non-zero) and the share of the frame's ORB keypoints on
// moving pixels, and over the sequence their mean, median, 90th percentile, maximum and the number of
// frames at or above 30 %. The renderer (pixels, into manifest.json) and the filter pipeline (pixels
// and keypoints, into metrics.json) summarise with the same accumulator.
//
// A frame without keypoints has no keypoint share (0 of 0 is not a measured 0): it is left out of the
// keypoint statistics, whose "frames" counts only the frames with keypoints.
//
// JSON ("dynamic_share" in metrics.json and manifest.json; "keypoints" only where keypoints were
// extracted; statistics are null when "frames" is 0):
//   {"pixels":    {"frames": 450, "mean": 0.031, "median": 0.024, "p90": 0.071, "max": 0.22, "frames_at_least_30": 0},
//    "keypoints": {"frames": 443, "mean": 0.052, ...}}
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace doe {

// `moving` of `total` pixels or keypoints of one frame.
struct ShareCount {
  long moving = 0, total = 0;
  double share() const;      // moving / total; NaN when total is 0
  bool AtLeast30() const;    // share >= 0.3, decided on the counts (10 moving >= 3 total), total > 0
};

// One frame's counts.
struct FrameShare {
  ShareCount pixels;
  std::optional<ShareCount> keypoints;  // unset where no keypoints were extracted
};

// Statistics of one per-frame share over the frames where it is defined. The percentiles are
// linear interpolation between closest ranks (core/metrics.h: Percentile): median = q 0.5, p90 = q 0.9.
struct ShareStats {
  long frames = 0;                                  // frames the statistics are over
  double mean = NAN, median = NAN, p90 = NAN, max = NAN;  // shares in [0, 1]; NaN when frames is 0
  long frames_at_least_30 = 0;                            // frames with a share >= 0.3
};

struct DynamicShare {
  ShareStats pixels;
  std::optional<ShareStats> keypoints;  // unset where no keypoints were extracted (renderer, dense tracker)
};

// Collects the frames of a sequence, in order.
class DynamicShareAccumulator {
 public:
  void Add(const FrameShare& frame);
  DynamicShare Summary() const;

 private:
  struct Series {
    std::vector<double> shares;  // defined shares only
    long at_least_30 = 0;
    void Add(const ShareCount& count);
    ShareStats Stats() const;
  };
  Series pixels_, keypoints_;
  bool has_keypoints_ = false;
};

// The layout above, and back; InputError naming `where` and the field for a malformed object (a
// missing key, a share outside [0, 1], more frames at 30 % than frames).
nlohmann::json DynamicShareJson(const DynamicShare& share);
DynamicShare DynamicShareFromJson(const nlohmann::json& json, const std::string& where);

}  // namespace doe
