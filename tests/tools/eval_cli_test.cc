// `doe eval` as a user runs it: output, JSON structure, exit codes and messages for bad input.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/metrics.h"
#include "core/trajectory.h"
#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;

const std::string kGt = std::string(DOE_SOURCE_DIR) + "/tests/data/example_groundtruth.txt";
const std::string kEst = std::string(DOE_SOURCE_DIR) + "/tests/data/example_estimate.txt";

TEST(EvalCli, JsonHasTheDocumentedFieldsAndMatchesTheLibrary) {
  const auto r = RunDoe({"eval", kGt, kEst, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"rmse", "mean", "median", "std", "min", "max"}) EXPECT_TRUE(j["ate"].contains(key)) << key;
  for (const char* key : {"pairs", "trans_rmse", "trans_mean", "rot_rmse_deg", "rot_mean_deg"})
    EXPECT_TRUE(j["rpe"].contains(key)) << key;
  const Trajectory gt = ReadTumTrajectory(kGt).trajectory, est = ReadTumTrajectory(kEst).trajectory;
  const AteResult ate = ComputeAte(gt, est);
  const RpeResult rpe = ComputeRpe(gt, est);
  EXPECT_EQ(j["pairs"].get<size_t>(), ate.matches.size());
  EXPECT_DOUBLE_EQ(j["ate"]["rmse"].get<double>(), ate.stats.rmse);
  EXPECT_EQ(j["rpe"]["pairs"].get<size_t>(), rpe.pairs.size());
  EXPECT_DOUBLE_EQ(j["rpe"]["trans_rmse"].get<double>(), rpe.translation.rmse);
  EXPECT_DOUBLE_EQ(j["rpe"]["rot_mean_deg"].get<double>(), rpe.rotation_deg.mean);
  // The example estimate drifts: its error is real, not zero.
  EXPECT_GT(ate.stats.rmse, 0.005);
}

TEST(EvalCli, TableOutputAndOptions) {
  const auto r = RunDoe({"eval", kGt, kEst, "--delta", "5", "--delta-unit", "f", "--align", "sim3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ATE"));
  EXPECT_THAT(r.out, HasSubstr("sim3 alignment, scale"));
  EXPECT_THAT(r.out, HasSubstr("delta 5 frames"));
  EXPECT_THAT(r.out, HasSubstr("rot (deg)"));
}

TEST(EvalCli, HelpExplainsTheCommand) {
  const auto r = RunDoe({"eval", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--delta-unit"));
  EXPECT_THAT(r.out, HasSubstr("evaluate_rpe.py"));
  const auto top = RunDoe({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_THAT(top.out, HasSubstr("eval"));
}

class EvalCliBadInput : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const auto p = dir_.path() / name;
    std::ofstream(p) << text;
    return p.string();
  }
  testing::TempDir dir_;
};

TEST_F(EvalCliBadInput, MalformedLineGivesFileLineAndExit2) {
  const std::string bad = Write("bad.txt", "# h\n1 0 0 0 0 0 0 1\n2 0 0 0 1\n");
  const auto r = RunDoe({"eval", kGt, bad});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(bad + ":3: expected 8 numbers, got 5"));
  EXPECT_TRUE(r.out.empty());
}

TEST_F(EvalCliBadInput, MissingFileNamesThePath) {
  const auto r = RunDoe({"eval", kGt, "/nonexistent/est.txt"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/est.txt: no such file"));
}

TEST_F(EvalCliBadInput, NoOverlapExit2) {
  const std::string far = Write("far.txt", "5000 0 0 0 0 0 0 1\n5001 0 0 0 0 0 0 1\n5002 1 0 0 0 0 0 1\n");
  const auto r = RunDoe({"eval", kGt, far});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no estimated timestamp lies within 0.02 s"));
}

TEST_F(EvalCliBadInput, NanLinesWarnButWork) {
  std::ifstream in(kEst);
  std::stringstream ss;
  ss << in.rdbuf() << "1700000005.000000 nan 0 0 0 0 0 1\n";
  const std::string with_nan = Write("nan.txt", ss.str());
  const auto r = RunDoe({"eval", kGt, with_nan, "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("has NaNs, skipping line"));
  EXPECT_NO_THROW(nlohmann::json::parse(r.out));
}

TEST_F(EvalCliBadInput, FlagsOutOfRangeExit2) {
  EXPECT_EQ(RunDoe({"eval", kGt, kEst, "--delta", "-1"}).exit_code, 2);
  EXPECT_EQ(RunDoe({"eval", kGt, kEst, "--delta", "1.5", "--delta-unit", "f"}).exit_code, 2);
  const auto unit = RunDoe({"eval", kGt, kEst, "--delta-unit", "m"});
  EXPECT_EQ(unit.exit_code, 2);
  EXPECT_THAT(unit.err, HasSubstr("--delta-unit"));
  EXPECT_EQ(RunDoe({"eval", kGt, kEst, "--align", "affine"}).exit_code, 2);
  EXPECT_EQ(RunDoe({"eval", kGt}).exit_code, 2);
  EXPECT_EQ(RunDoe({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(RunDoe({}).exit_code, 2);
}

TEST_F(EvalCliBadInput, EmptyTrajectoryExit2) {
  const std::string empty = Write("empty.txt", "# nothing\n");
  const auto r = RunDoe({"eval", empty, kEst});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no poses"));
}

}  // namespace
}  // namespace doe
