// instances.json (the simulator's instance table, read by the filter's ground-truth masks):
// ParseInstancesJson. Invariant: the table has one entry per possible instance id.
#include "core/error.h"
#include "filter/frame_inputs.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "instances";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::vector<bool> dynamic = doe::filter::ParseInstancesJson(doe::fuzz::Text(data, size), "instances.json");
    DOE_FUZZ_EXPECT(dynamic.size() == 65536, "table size " + std::to_string(dynamic.size()));
  } catch (const doe::InputError&) {
  }
  return 0;
}
