// TUM image lists (rgb.txt, depth.txt): ParseTumList. Invariants: entries sorted with distinct
// stamps, and FormatTumList parsed again gives the same entries when the formatted stamps stay distinct.
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/tum_dataset.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "tum_list";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<doe::TumListEntry> entries;
  try {
    entries = doe::ParseTumList(doe::fuzz::Text(data, size), "rgb.txt");
  } catch (const doe::InputError&) {
    return 0;
  }
  std::set<std::string> stamps;
  for (size_t i = 0; i < entries.size(); ++i) {
    DOE_FUZZ_EXPECT(std::isfinite(entries[i].stamp), "stamp " + std::to_string(i));
    DOE_FUZZ_EXPECT(!entries[i].path.empty(), "path " + std::to_string(i));
    if (i > 0) DOE_FUZZ_EXPECT(entries[i - 1].stamp < entries[i].stamp, "order at " + std::to_string(i));
    stamps.insert(doe::FormatStamp(entries[i].stamp));
  }
  if (stamps.size() != entries.size()) return 0;  // stamps closer than the format's 1 us
  std::vector<doe::TumListEntry> again;
  try {
    again = doe::ParseTumList(doe::FormatTumList(entries, "fuzz"), "again.txt");
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("formatted list does not parse: ") + e.what());
  }
  DOE_FUZZ_EXPECT(again.size() == entries.size(), "re-parsed size");
  for (size_t i = 0; i < entries.size(); ++i) {
    DOE_FUZZ_EXPECT(again[i].path == entries[i].path, "path " + std::to_string(i));
    DOE_FUZZ_EXPECT(std::abs(again[i].stamp - entries[i].stamp) <= 5e-7 + 1e-15 * std::abs(entries[i].stamp),
                    "stamp " + std::to_string(i));
  }
  return 0;
}
