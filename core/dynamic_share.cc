#include "core/dynamic_share.h"

#include <algorithm>

#include "core/error.h"
#include "core/metrics.h"
#include "core/metrics_json.h"

namespace doe {

namespace {

// The statistics as JSON stores them, by key.
const std::pair<const char*, double ShareStats::*> kShares[] = {
    {"mean", &ShareStats::mean}, {"median", &ShareStats::median}, {"p90", &ShareStats::p90}, {"max", &ShareStats::max}};

nlohmann::json ShareStatsJson(const ShareStats& s) {
  nlohmann::json j = {{"frames", s.frames}};
  for (const auto& [key, value] : kShares) j[key] = s.*value;
  j["frames_at_least_30"] = s.frames_at_least_30;
  return j;
}

ShareStats ShareStatsFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": expected an object, got " + std::string(j.type_name()));
  ShareStats s;
  s.frames = JsonCount(j, "frames", where);
  for (const auto& [key, value] : kShares) {
    s.*value = JsonNumber(j, key, where);
    const bool defined = !std::isnan(s.*value);
    if (defined != (s.frames > 0) || (defined && !(s.*value >= 0 && s.*value <= 1)))
      throw InputError(where + ": '" + key + "' must be a share in [0, 1]" +
                       (s.frames > 0 ? "" : ", or null with 'frames' 0") + ", got " + j[key].dump());
  }
  s.frames_at_least_30 = JsonCount(j, "frames_at_least_30", where);
  if (s.frames_at_least_30 > s.frames)
    throw InputError(where + ": 'frames_at_least_30' (" + std::to_string(s.frames_at_least_30) + ") exceeds 'frames' (" +
                     std::to_string(s.frames) + ")");
  return s;
}

}  // namespace

double ShareCount::share() const {
  return total > 0 ? static_cast<double>(moving) / static_cast<double>(total) : NAN;
}

bool ShareCount::AtLeast30() const { return total > 0 && 10 * moving >= 3 * total; }

void DynamicShareAccumulator::Series::Add(const ShareCount& count) {
  DOE_CHECK(count.moving >= 0 && count.moving <= count.total, "moving items are some of the items");
  if (count.total == 0) return;
  shares.push_back(count.share());
  at_least_30 += count.AtLeast30() ? 1 : 0;
}

ShareStats DynamicShareAccumulator::Series::Stats() const {
  ShareStats s;
  s.frames = static_cast<long>(shares.size());
  s.frames_at_least_30 = at_least_30;
  if (shares.empty()) return s;
  double sum = 0;
  for (double v : shares) sum += v;  // in frame order: the same sum whatever runs around it
  s.mean = sum / static_cast<double>(shares.size());
  s.median = Percentile(shares, 0.5);
  s.p90 = Percentile(shares, 0.9);
  s.max = *std::max_element(shares.begin(), shares.end());
  return s;
}

void DynamicShareAccumulator::Add(const FrameShare& frame) {
  pixels_.Add(frame.pixels);
  if (frame.keypoints) {
    has_keypoints_ = true;
    keypoints_.Add(*frame.keypoints);
  }
}

DynamicShare DynamicShareAccumulator::Summary() const {
  DynamicShare d;
  d.pixels = pixels_.Stats();
  if (has_keypoints_) d.keypoints = keypoints_.Stats();
  return d;
}

nlohmann::json DynamicShareJson(const DynamicShare& d) {
  nlohmann::json j = {{"pixels", ShareStatsJson(d.pixels)}};
  if (d.keypoints) j["keypoints"] = ShareStatsJson(*d.keypoints);
  return j;
}

DynamicShare DynamicShareFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": expected an object, got " + std::string(j.type_name()));
  if (!j.contains("pixels")) throw InputError(where + ": 'pixels' is missing");
  DynamicShare d;
  d.pixels = ShareStatsFromJson(j["pixels"], where + ": pixels");
  if (j.contains("keypoints")) d.keypoints = ShareStatsFromJson(j["keypoints"], where + ": keypoints");
  return d;
}

}  // namespace doe
