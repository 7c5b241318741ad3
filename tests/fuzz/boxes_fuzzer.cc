// boxes.json (the simulator's ground-truth boxes, nlohmann-json): ParseBoxesJson. Invariants: values
// in the format's ranges, and writing with BoxesToJson and parsing again gives the same boxes.
#include <cmath>

#include "core/error.h"
#include "sim/dataset/detector.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "boxes";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  doe::sim::BoxesByTimestamp read;
  try {
    read = doe::sim::ParseBoxesJson(doe::fuzz::Text(data, size), "boxes.json");
  } catch (const doe::InputError&) {
    return 0;
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& [stamp, list] : read) {
    for (const doe::sim::GroundTruthBox& b : list) {
      DOE_FUZZ_EXPECT(b.instance_id >= 1 && !b.class_name.empty(), "instance, class");
      DOE_FUZZ_EXPECT(b.visible_pixels >= 0 && b.visible_fraction >= 0 && b.visible_fraction <= 1, "visible");
    }
    frames.push_back(doe::sim::BoxesToJson(stamp, list));
  }
  doe::sim::BoxesByTimestamp again;
  try {
    again = doe::sim::ParseBoxesJson(nlohmann::json{{"frames", frames}}.dump(), "again.json");
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("written boxes do not parse: ") + e.what());
  }
  DOE_FUZZ_EXPECT(again.size() == read.size(), "frame count");
  for (const auto& [stamp, list] : read) {
    const auto it = again.find(stamp);
    DOE_FUZZ_EXPECT(it != again.end() && it->second.size() == list.size(), "frame " + stamp);
    for (size_t i = 0; i < list.size(); ++i) {
      const doe::sim::GroundTruthBox &a = list[i], &b = it->second[i];
      DOE_FUZZ_EXPECT(a.instance_id == b.instance_id && a.class_name == b.class_name && a.full_box == b.full_box &&
                          a.visible_box == b.visible_box && a.visible_pixels == b.visible_pixels &&
                          a.visible_fraction == b.visible_fraction,
                      "box " + std::to_string(i) + " of " + stamp);
    }
  }
  return 0;
}
