// TUM trajectories (groundtruth.txt, estimates): ParseTumTrajectory. Invariants: stamps strictly
// increase, rotations are orthonormal, and formatting the result and parsing it again gives the
// same poses (to the format's precision) when the formatted stamps stay distinct.
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/trajectory.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "trajectory";

bool Close(double a, double b, double relative) {
  return std::abs(a - b) <= relative * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  doe::TrajectoryFile file;
  try {
    file = doe::ParseTumTrajectory(doe::fuzz::Text(data, size), "fuzz.txt");
  } catch (const doe::InputError&) {
    return 0;
  }
  const doe::Trajectory& t = file.trajectory;
  DOE_FUZZ_EXPECT(!t.empty() && t.stamps.size() == t.poses.size(), "size");
  for (size_t i = 0; i < t.size(); ++i) {
    DOE_FUZZ_EXPECT(std::isfinite(t.stamps[i]), "stamp " + std::to_string(i));
    if (i > 0) DOE_FUZZ_EXPECT(t.stamps[i - 1] < t.stamps[i], "order at " + std::to_string(i));
    const Eigen::Matrix3d r = t.poses[i].linear();
    DOE_FUZZ_EXPECT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9,
                    "rotation of pose " + std::to_string(i) + " is not orthonormal");
    DOE_FUZZ_EXPECT(t.poses[i].translation().allFinite(), "translation " + std::to_string(i));
  }
  std::set<std::string> formatted;
  for (double s : t.stamps) {
    char buffer[400];
    std::snprintf(buffer, sizeof(buffer), "%.6f", s);
    formatted.insert(buffer);
  }
  if (formatted.size() != t.size()) return 0;  // stamps closer than the format's 1 us
  doe::TrajectoryFile again;
  try {
    again = doe::ParseTumTrajectory(doe::FormatTumTrajectory(t, "fuzz"), "again.txt");
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("formatted trajectory does not parse: ") + e.what());
  }
  DOE_FUZZ_EXPECT(again.trajectory.size() == t.size(), "re-parsed size");
  DOE_FUZZ_EXPECT(again.warnings.empty(), "re-parse warns: " + again.warnings.front());
  for (size_t i = 0; i < t.size(); ++i) {
    const doe::Pose& a = t.poses[i];
    const doe::Pose& b = again.trajectory.poses[i];
    DOE_FUZZ_EXPECT(std::abs(t.stamps[i] - again.trajectory.stamps[i]) <= 5e-7 + 1e-15 * std::abs(t.stamps[i]),
                    "stamp " + std::to_string(i));
    for (int k = 0; k < 3; ++k)
      DOE_FUZZ_EXPECT(Close(a.translation()[k], b.translation()[k], 1e-9), "translation " + std::to_string(i));
    DOE_FUZZ_EXPECT((a.linear() - b.linear()).cwiseAbs().maxCoeff() < 1e-7, "rotation " + std::to_string(i));
  }
  return 0;
}
