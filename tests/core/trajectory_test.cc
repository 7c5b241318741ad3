#include "core/trajectory.h"

#include <filesystem>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"
#include "core/text.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(std::string_view text, const std::string& name = "traj.txt") {
  try {
    ParseTumTrajectory(text, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TumTrajectory, ParsesCommentsSeparatorsAndNormalisesQuaternions) {
  const auto file = ParseTumTrajectory(
      "# timestamp tx ty tz qx qy qz qw\n"
      "1.0 1 2 3 0 0 0 2\n"
      "2.0,4,5,6,0,0,0.7071068,0.7071068\n"
      "3.0\t7\t8\t9\t0\t0\t0\t-1\n",
      "t");
  ASSERT_EQ(file.trajectory.size(), 3u);
  EXPECT_TRUE(file.warnings.empty());
  EXPECT_TRUE(file.trajectory.poses[0].linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  EXPECT_TRUE(file.trajectory.poses[1].translation().isApprox(Eigen::Vector3d(4, 5, 6)));
  EXPECT_NEAR(RotationAngle(file.trajectory.poses[1].linear()), M_PI / 2, 1e-6);
  EXPECT_DOUBLE_EQ(file.trajectory.stamps[2], 3.0);
}

TEST(TumTrajectory, WrongFieldCountNamesFileAndLine) {
  EXPECT_THAT(ErrorOf("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 1\n", "gt.txt"),
              HasSubstr("gt.txt:3: expected 8 numbers, got 5"));
}

TEST(TumTrajectory, NonNumberNamesField) {
  EXPECT_THAT(ErrorOf("1 0 0 zero 0 0 0 1\n"), HasSubstr("traj.txt:1: field 4 'zero' is not a number"));
}

TEST(TumTrajectory, NanLinesAreSkippedWithWarning) {
  const auto file = ParseTumTrajectory("1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n", "t");
  EXPECT_EQ(file.trajectory.size(), 2u);
  ASSERT_EQ(file.warnings.size(), 1u);
  EXPECT_THAT(file.warnings[0], HasSubstr("t:2: has NaNs, skipping line"));
}

TEST(TumTrajectory, ZeroQuaternionAndInfinityAreErrors) {
  EXPECT_THAT(ErrorOf("1 0 0 0 0 0 0 0\n"), HasSubstr("traj.txt:1: zero quaternion"));
  EXPECT_THAT(ErrorOf("1 inf 0 0 0 0 0 1\n"), HasSubstr("traj.txt:1: field 2 is not finite"));
}

TEST(TumTrajectory, EmptyFileIsAnError) {
  EXPECT_THAT(ErrorOf("# only a comment\n\n"), HasSubstr("no poses"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("no poses"));
}

TEST(TumTrajectory, UnsortedLinesAreSortedAndRepeatsKeepTheLaterLine) {
  const auto file = ParseTumTrajectory(
      "3 3 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n1 9 0 0 0 0 0 1\n", "t");
  ASSERT_EQ(file.trajectory.size(), 3u);
  EXPECT_EQ(file.trajectory.stamps, (std::vector<double>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(file.trajectory.poses[0].translation().x(), 9.0);  // line 4 wins over line 2
  EXPECT_EQ(file.warnings.size(), 2u);
}

TEST(TumTrajectory, MissingFileNamesThePath) {
  try {
    ReadTumTrajectory("/nonexistent/gt.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/gt.txt"));
  }
}

// Found while fuzzing (tests/fuzz/regressions/trajectory): huge values must neither overrun the
// formatter's buffer nor overflow the quaternion's norm into a silent identity rotation.
TEST(TumTrajectory, HugeFiniteValuesRoundTrip) {
  const auto file = ParseTumTrajectory("1e308 1e300 0 -1e300 0 0 0 1\n2 0 0 0 1e200 0 0 1\n", "t");
  ASSERT_EQ(file.trajectory.size(), 2u);
  const Eigen::Matrix3d about_x = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  // Sorted by time: the stamp-2 line comes first.
  EXPECT_TRUE(file.trajectory.poses[0].linear().isApprox(about_x, 1e-12));
  EXPECT_TRUE(file.trajectory.poses[1].linear().isIdentity(1e-12));
  const auto back = ParseTumTrajectory(FormatTumTrajectory(file.trajectory), "again").trajectory;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.stamps[1], 1e308);
  EXPECT_EQ(back.poses[1].translation().x(), 1e300);
  EXPECT_TRUE(back.poses[0].linear().isApprox(about_x, 1e-9));
  EXPECT_TRUE(back.poses[1].linear().isIdentity(1e-9));
}

TEST(TumTrajectory, WriteReadRoundTrip) {
  testing::TempDir dir;
  std::mt19937 rng(11);
  Trajectory t;
  for (int i = 0; i < 50; ++i) t.Add(1305031102.175304 + i / 30.0, testing::RandomPose(rng));
  WriteTumTrajectory(dir.path() / "t.txt", t, "test");
  const auto back = ReadTumTrajectory(dir.path() / "t.txt").trajectory;
  ASSERT_EQ(back.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(back.stamps[i], t.stamps[i], 1e-6);
    EXPECT_TRUE(back.poses[i].isApprox(t.poses[i], 1e-8));
  }
}

TEST(TumTrajectory, RealTumGroundTruthParses) {
  const std::filesystem::path path = std::filesystem::path(DOE_SHARED_DIR) / "data/tum_fr1_xyz/groundtruth.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const auto file = ReadTumTrajectory(path);
  EXPECT_TRUE(file.warnings.empty());
  EXPECT_GT(file.trajectory.size(), 1000u);  // fr1/xyz: 30 s of 100 Hz motion capture
  const double span = file.trajectory.stamps.back() - file.trajectory.stamps.front();
  EXPECT_GT(span, 20.0);
  EXPECT_LT(span, 60.0);
  // The text round-trips: the same line count as the file's data lines.
  EXPECT_EQ(file.trajectory.size(), SplitDataLines(ReadTextFile(path)).size());
}

}  // namespace
}  // namespace doe
