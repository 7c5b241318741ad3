// detections.json (nlohmann-json): ParseDetectionsJson. Invariants: every detection is in the
// format's ranges, and writing the result with DetectionsToJson and parsing it again gives it back.
#include <cmath>

#include "core/detections.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "detections";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  doe::DetectionsByTimestamp read;
  try {
    read = doe::ParseDetectionsJson(doe::fuzz::Text(data, size), "detections.json");
  } catch (const doe::InputError&) {
    return 0;
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& [stamp, list] : read) {
    DOE_FUZZ_EXPECT(!stamp.empty(), "empty timestamp");
    for (const doe::Detection& d : list) {
      DOE_FUZZ_EXPECT(!d.class_name.empty(), "class");
      DOE_FUZZ_EXPECT(d.confidence > 0 && d.confidence <= 1, "confidence");
      DOE_FUZZ_EXPECT(d.instance_id == -1 || (d.instance_id >= 1 && d.instance_id <= 65535), "instance");
      DOE_FUZZ_EXPECT(std::isfinite(d.box.x) && std::isfinite(d.box.y) && d.box.width >= 0 && d.box.height >= 0,
                      "box");
    }
    frames.push_back(doe::DetectionsToJson(stamp, list));
  }
  doe::DetectionsByTimestamp again;
  try {
    again = doe::ParseDetectionsJson(nlohmann::json{{"frames", frames}}.dump(), "again.json");
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("written detections do not parse: ") + e.what());
  }
  DOE_FUZZ_EXPECT(again.size() == read.size(), "frame count");
  for (const auto& [stamp, list] : read) {
    const auto it = again.find(stamp);
    DOE_FUZZ_EXPECT(it != again.end() && it->second.size() == list.size(), "frame " + stamp);
    for (size_t i = 0; i < list.size(); ++i) {
      const doe::Detection &a = list[i], &b = it->second[i];
      DOE_FUZZ_EXPECT(a.class_name == b.class_name && a.box == b.box && a.confidence == b.confidence &&
                          a.instance_id == b.instance_id,
                      "detection " + std::to_string(i) + " of " + stamp);
    }
  }
  return 0;
}
