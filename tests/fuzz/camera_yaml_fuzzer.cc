// camera.yaml (ORB-SLAM3 settings, read with OpenCV's FileStorage): ParseCameraYaml. Invariants: the
// settings pass the camera's own check, and FormatCameraYaml parsed again gives the same settings.
#include <cmath>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "camera_yaml";

bool Close(double a, double b) { return std::abs(a - b) <= 1e-8 * std::max(1.0, std::abs(a)); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  doe::CameraSettings s;
  try {
    s = doe::ParseCameraYaml(doe::fuzz::Text(data, size), "camera.yaml");
  } catch (const doe::InputError&) {
    return 0;
  }
  try {
    s.camera.Check();
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("accepted a camera that fails Check: ") + e.what());
  }
  DOE_FUZZ_EXPECT(std::isfinite(s.fps) && s.fps > 0, "fps " + std::to_string(s.fps));
  DOE_FUZZ_EXPECT(std::isfinite(s.depth_scale) && s.depth_scale > 0, "depth_scale");
  doe::CameraSettings again;
  try {
    again = doe::ParseCameraYaml(doe::FormatCameraYaml(s), "again.yaml");
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("formatted settings do not parse: ") + e.what());
  }
  const doe::PinholeCamera &a = s.camera, &b = again.camera;
  DOE_FUZZ_EXPECT(a.width == b.width && a.height == b.height, "size");
  DOE_FUZZ_EXPECT(Close(a.fx, b.fx) && Close(a.fy, b.fy) && Close(a.cx, b.cx) && Close(a.cy, b.cy), "intrinsics");
  DOE_FUZZ_EXPECT(Close(a.distortion.k1, b.distortion.k1) && Close(a.distortion.k2, b.distortion.k2) &&
                      Close(a.distortion.p1, b.distortion.p1) && Close(a.distortion.p2, b.distortion.p2) &&
                      Close(a.distortion.k3, b.distortion.k3),
                  "distortion");
  // camera.yaml writes the integer frame rate ORB-SLAM3 reads.
  DOE_FUZZ_EXPECT(static_cast<double>(doe::CameraYamlFps(s.fps)) == again.fps, "fps");
  DOE_FUZZ_EXPECT(Close(s.depth_scale, again.depth_scale), "depth scale");
  return 0;
}
