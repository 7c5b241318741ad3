// `doe track` on short rendered scenes: the static office is tracked to millimetres, runs are
// deterministic, a black frame is reported lost and tracking recovers, the OpenCV baseline runs
// behind the same interface; bad input is exit code 2 with a message naming the file or value.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/trajectory.h"
#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

// A rendered dataset shared by the tests of a process (rendered on first use, removed at exit).
struct Rendered {
  std::filesystem::path path;
  Rendered(const std::string& scene, int frames) {
    path = std::filesystem::temp_directory_path() / ("doe_track_cli_" + scene + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    const auto r = RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml", "-o", path.string(),
                           "--frames", std::to_string(frames), "--size", "320x240", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  ~Rendered() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

const std::filesystem::path& Office() {
  static const Rendered office("office_xyz", 90);
  return office.path;
}

nlohmann::json Track(const std::filesystem::path& dataset, const std::filesystem::path& out,
                     std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"track", dataset.string(), "-o", out.string(), "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = RunDoe(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(Slurp(out / "metrics.json"));
}

// A copy of the first `frames` frames of a dataset, for tests that damage it.
std::filesystem::path CopyDataset(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
  return to;
}

TEST(TrackCli, StaticOfficeIsTrackedToMillimetres) {
  testing::TempDir dir;
  const nlohmann::json m = Track(Office(), dir.path() / "t", {"--variant", "none"});
  for (const char* key : {"variant", "frames", "frames_tracked", "ate", "rpe", "ms_per_frame"})
    EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_EQ(m["frames"], 90);
  EXPECT_EQ(m["frames_tracked"], 90);
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.005);
  EXPECT_EQ(m["ate"]["count"], 90);
  EXPECT_GT(m["keyframes"].get<int>(), 1);
  const TrajectoryFile t = ReadTumTrajectory(dir.path() / "t" / "trajectory.txt");
  EXPECT_EQ(t.trajectory.size(), 90u);
  // The estimate is not the ground truth copied: it starts at the identity, the ground truth does not.
  EXPECT_LT(t.trajectory.poses[0].translation().norm(), 1e-9);
  for (const char* key : {"orb", "match", "filter", "track", "total"}) EXPECT_GT(m["ms_per_frame"][key].get<double>(), 0);
}

TEST(TrackCli, DeterministicAcrossRuns) {
  testing::TempDir dir;
  Track(Office(), dir.path() / "a", {"--frames", "40"});
  Track(Office(), dir.path() / "b", {"--frames", "40"});
  EXPECT_EQ(Slurp(dir.path() / "a" / "trajectory.txt"), Slurp(dir.path() / "b" / "trajectory.txt"));
  EXPECT_EQ(Slurp(dir.path() / "a" / "frames.csv"), Slurp(dir.path() / "b" / "frames.csv"));
  // metrics.json too, but for the timings.
  auto a = nlohmann::json::parse(Slurp(dir.path() / "a" / "metrics.json"));
  auto b = nlohmann::json::parse(Slurp(dir.path() / "b" / "metrics.json"));
  a.erase("ms_per_frame"), b.erase("ms_per_frame");
  a.erase("dataset"), b.erase("dataset");
  EXPECT_EQ(a, b);
}

TEST(TrackCli, BlackFrameIsLostAndTrackingRecovers) {
  testing::TempDir dir;
  const auto data = CopyDataset(Office(), dir.path() / "data");
  // Frame 30 (1.0 s) goes black.
  const auto black = data / "rgb" / "1.000000.png";
  ASSERT_TRUE(std::filesystem::exists(black));
  cv::imwrite(black.string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)));
  const nlohmann::json m = Track(data, dir.path() / "t", {"--variant", "none", "--frames", "60"});
  EXPECT_EQ(m["frames_lost"], 1);
  EXPECT_EQ(m["frames_tracked"], 59);
  const auto stamps = testing::CsvColumn(dir.path() / "t" / "frames.csv", "timestamp");
  const auto status = testing::CsvColumn(dir.path() / "t" / "frames.csv", "status");
  ASSERT_EQ(stamps.size(), 60u);
  ASSERT_EQ(status.size(), 60u);
  EXPECT_EQ(stamps[30], "1.000000");
  EXPECT_EQ(status[30], "lost");
  EXPECT_EQ(status[31], "tracked");
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.01);
}

TEST(TrackCli, OpencvRgbdBaselineRunsBehindTheSameInterface) {
  testing::TempDir dir;
  const nlohmann::json m = Track(Office(), dir.path() / "cv", {"--tracker", "opencv-rgbd", "--variant", "none"});
  EXPECT_EQ(m["tracker"], "opencv-rgbd");
  EXPECT_EQ(m["frames"], 90);
  EXPECT_GE(m["frames_tracked"].get<int>(), 85);
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.1);  // dense frame-to-frame odometry drifts (5.5 cm measured here)
  // No keypoints, so only the moving pixels' share (none in an office without people).
  EXPECT_FALSE(m["dynamic_share"].contains("keypoints"));
  EXPECT_EQ(m["dynamic_share"]["pixels"]["frames"], 90);
  EXPECT_EQ(m["dynamic_share"]["pixels"]["max"], 0.0);
}

class TrackCliBadInput : public ::testing::Test {
 protected:
  testing::TempDir dir;
  std::filesystem::path Out() const { return dir.path() / "out"; }
};

TEST_F(TrackCliBadInput, CameraThatDisagreesWithTheImages) {
  const auto r = RunDoe({"track", Office().string(), "-o", Out().string(), "--camera", "fr1", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("the camera is 640x480 but the images of"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
}

TEST_F(TrackCliBadInput, UnknownTrackerAndDenseTrackerWithKeypointVariant) {
  auto r = RunDoe({"track", Office().string(), "-o", Out().string(), "--tracker", "orbslam9", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown tracker 'orbslam9' (known: doe, opencv-rgbd)"));
  r = RunDoe({"track", Office().string(), "-o", Out().string(), "--tracker", "opencv-rgbd", "--variant", "doe", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("opencv-rgbd tracker is dense"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
}

TEST_F(TrackCliBadInput, DoePlusAblationOnlyForDoePlusAndKnownParts) {
  auto r = RunDoe({"track", Office().string(), "-o", Out().string(), "--variant", "doe", "--without", "prior", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--without switches off parts of doe+; the variant is doe"));
  r = RunDoe({"track", Office().string(), "-o", Out().string(), "--variant", "doe+", "--without", "prior,speed", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("doe+ has no part 'speed'"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
}

TEST_F(TrackCliBadInput, MissingDepthImageAndNoDepthAtAll) {
  const auto data = CopyDataset(Office(), dir.path() / "data");
  std::filesystem::remove(data / "depth" / "0.500000.png");
  auto r = RunDoe({"track", data.string(), "-o", Out().string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("0.500000.png"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
  std::filesystem::remove(data / "depth.txt");
  r = RunDoe({"track", data.string(), "-o", Out().string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("depth.txt"));
}

TEST_F(TrackCliBadInput, WithoutGroundTruthTrajectoryOnlyANote) {
  const auto data = CopyDataset(Office(), dir.path() / "data");
  std::filesystem::remove(data / "groundtruth.txt");
  const auto r = RunDoe({"track", data.string(), "-o", Out().string(), "--frames", "20"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no trajectory error: the dataset has no groundtruth.txt"));
  const auto m = nlohmann::json::parse(Slurp(Out() / "metrics.json"));
  EXPECT_FALSE(m.contains("ate"));
  EXPECT_EQ(ReadTumTrajectory(Out() / "trajectory.txt").trajectory.size(), 20u);
}

}  // namespace
}  // namespace doe
