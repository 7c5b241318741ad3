// The full-length validation suite (ctest label "long", not part of every CI run:
// `ctest --test-dir build -L long`, 5 minutes on 2 cores): 30 s scenes at 640x480 through
// `doe run`, gated by the issue targets that hold today and by regression bounds below today's
// measurements for the rest (see the README for the figures).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

nlohmann::json FullRun(const std::string& scene, const std::string& variants) {
  const auto out = std::filesystem::temp_directory_path() / ("doe_long_" + scene + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto r = testing::RunDoe({"run", std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml", "-o",
                                  out.string(), "--variants", variants, "--overlays", "0", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  std::filesystem::remove_all(out);
  return nlohmann::json::parse(ss.str())["variants"];
}

TEST(LongValidation, StaticOfficeXyzWithinOneCentimetre) {
  const auto v = FullRun("office_xyz", "none");
  EXPECT_EQ(v["none"]["frames_tracked"], 900);
  EXPECT_LT(v["none"]["ate"]["rmse"].get<double>(), 0.01);  // the target (1.2 mm measured)
}

TEST(LongValidation, WalkingXyzAllVariants) {
  const auto v = FullRun("walking_xyz", "none,semantic,geometric,doe,oracle");
  for (const char* name : {"none", "semantic", "geometric", "doe", "oracle"}) {
    EXPECT_GE(v[name]["frames_tracked"].get<int>(), 891) << name;  // 99 %
    EXPECT_LT(v[name]["ate"]["rmse"].get<double>(), 0.005) << name;  // 1.6-1.9 mm measured
  }
  EXPECT_LT(v["doe"]["ate"]["rmse"].get<double>(), 1.5 * v["oracle"]["ate"]["rmse"].get<double>());
  EXPECT_GT(v["doe"]["filter"]["recall"].get<double>(), 0.7);      // 0.790 measured
  EXPECT_GT(v["doe"]["filter"]["precision"].get<double>(), 0.18);  // 0.229 measured
}

TEST(LongValidation, SittingXyzKeepsStaticFeaturesInBoxes) {
  const auto v = FullRun("sitting_xyz", "semantic,doe,oracle");
  EXPECT_GT(v["doe"]["filter"]["static_in_box_kept"].get<double>(), 0.4);  // 0.47 measured (target 0.5)
  for (const char* name : {"semantic", "doe", "oracle"}) EXPECT_EQ(v[name]["frames_tracked"], 900) << name;
}

// The dynamic set (scenes/dynamic_*.yaml, README "The dynamic set"): people decide the trajectory.
// The regime holds (the oracle at most 0.2 x none: a tracker change that makes people harmless, or a
// scene change that makes them small, fails here) and so does the ranking the README states for the
// scene: on dynamic_approach semantic-only removal beats doe (doe gives back in-box keypoints of a body
// walking at the camera), on dynamic_halfsphere doe beats it (the paper's Table 4 claim).
double Ate(const nlohmann::json& v, const char* variant) { return v[variant]["ate"]["rmse"].get<double>(); }

TEST(LongValidation, DynamicApproachPeopleDecideTheTrajectory) {
  const auto v = FullRun("dynamic_approach", "none,semantic,doe,oracle");
  EXPECT_LE(Ate(v, "oracle"), 0.2 * Ate(v, "none"));  // 2.1 vs 157 mm measured (seed 1)
  EXPECT_GE(Ate(v, "none"), 0.02);
  EXPECT_LT(Ate(v, "oracle"), Ate(v, "semantic"));    // 3.5 mm
  EXPECT_LT(Ate(v, "semantic"), Ate(v, "doe"));       // 52.7 mm
  EXPECT_LT(Ate(v, "doe"), Ate(v, "none"));
}

TEST(LongValidation, DynamicHalfspherePeopleDecideTheTrajectory) {
  const auto v = FullRun("dynamic_halfsphere", "none,semantic,doe,oracle");
  EXPECT_LE(Ate(v, "oracle"), 0.2 * Ate(v, "none"));  // 3.0 vs 79 mm measured (seed 1)
  EXPECT_GE(Ate(v, "none"), 0.02);
  EXPECT_LT(Ate(v, "oracle"), Ate(v, "doe"));         // 3.6 mm
  EXPECT_LT(Ate(v, "doe"), Ate(v, "semantic"));       // 13.8 mm
  EXPECT_LT(Ate(v, "semantic"), Ate(v, "none"));
}

}  // namespace
}  // namespace doe
