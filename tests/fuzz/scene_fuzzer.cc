// Scene files (YAML through yaml-cpp and sim/yaml_reader): ParseSceneText. Relative paths resolve
// against a folder that does not exist; the parser records paths and reads no other file. Invariants:
// an accepted scene has a valid camera, frames and fps in range, and keeps its text.
#include "core/error.h"
#include "sim/scene/scene.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "scene";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = doe::fuzz::Text(data, size);
  const std::filesystem::path base = "/nonexistent/doe-fuzz";
  doe::sim::SceneDescription scene;
  try {
    scene = doe::sim::ParseSceneText(text, "fuzz.yaml", base);
  } catch (const doe::InputError&) {
    return 0;
  }
  try {
    scene.camera.Check();
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("accepted a camera that fails Check: ") + e.what());
  }
  DOE_FUZZ_EXPECT(scene.frames >= 1 && scene.frames <= doe::sim::kMaxFrames, "frames " + std::to_string(scene.frames));
  DOE_FUZZ_EXPECT(scene.fps > 0, "fps");
  DOE_FUZZ_EXPECT(scene.text == text, "text");
  return 0;
}
