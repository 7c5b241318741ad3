#include "core/detections.h"

#include <algorithm>

#include "core/json_reader.h"

namespace doe {

nlohmann::json DetectionsToJson(const std::string& timestamp, const std::vector<Detection>& detections) {
  nlohmann::json list = nlohmann::json::array();
  for (const Detection& d : detections) {
    list.push_back({{"class", d.class_name},
                    {"box", JsonBox(d.box)},
                    {"confidence", d.confidence},
                    {"instance", d.instance_id}});
  }
  return {{"timestamp", timestamp}, {"detections", list}};
}

namespace {

DetectionsByTimestamp ReadDetections(const JsonFileReader& r) {
  return r.Frames<Detection>("detections", [&r](const nlohmann::json& e, const std::string& where) {
    r.OnlyKeys(e, {"class", "box", "confidence", "instance"}, where);
    Detection d;
    d.class_name = r.String(e, "class", where);
    d.box = r.Box(e, "box", where);
    d.confidence = r.Number(e, "confidence", 0, 1, true, where);
    if (e.contains("instance")) {
      d.instance_id = static_cast<int>(r.Integer(e, "instance", -1, 65535, where));
      if (d.instance_id == 0) r.Fail(where, "'instance' must be -1 (false positive) or >= 1, got 0");
    }
    return d;
  }, {"frames", "profile", "seed"});
}

}  // namespace

double IntersectionOverUnion(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double iw = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const double ih = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  const double inter = (iw > 0 && ih > 0) ? iw * ih : 0.0;
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

DetectionsByTimestamp ReadDetectionsJson(const std::filesystem::path& path) {
  return ReadDetections(JsonFileReader(path));
}

DetectionsByTimestamp ParseDetectionsJson(const std::string& text, const std::string& name) {
  return ReadDetections(JsonFileReader(name, text));
}


}  // namespace doe
