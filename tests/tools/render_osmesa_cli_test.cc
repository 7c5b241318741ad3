// `doe render --backend osmesa`: the same dataset layout as the Embree backend with agreeing ground
// truth, byte-identical output for one and two threads, and clear errors (shadows; a build without
// OSMesa says the backend is not available).
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

const std::string kScenes = std::string(DOE_SOURCE_DIR) + "/scenes/";

#ifdef DOE_HAVE_OSMESA

std::set<std::string> Files(const std::filesystem::path& root) {
  std::set<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) files.insert(std::filesystem::relative(e.path(), root).string());
  return files;
}

TEST(RenderOsmesaCli, WritesTheSameDatasetLayoutAsEmbreeWithAgreeingGroundTruth) {
  testing::TempDir dir;
  const std::vector<std::string> common = {"render", kScenes + "walking_xyz.yaml", "--frames", "8", "--size",
                                           "160x120", "-q"};
  for (const std::string backend : {"osmesa", "embree"}) {
    std::vector<std::string> args = common;
    args.insert(args.end(), {"-o", (dir.path() / backend).string(), "--backend", backend});
    const auto r = RunDoe(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto gl = dir.path() / "osmesa", rt = dir.path() / "embree";
  EXPECT_EQ(Files(gl), Files(rt));
  EXPECT_EQ(Files(gl).size(), 11u + 8u * 4u);  // 11 top-level files; rgb, depth, mask, moving per frame
  EXPECT_EQ(nlohmann::json::parse(Slurp(gl / "manifest.json"))["backend"], "osmesa");
  EXPECT_EQ(Slurp(gl / "groundtruth.txt"), Slurp(rt / "groundtruth.txt"));
  EXPECT_EQ(Slurp(gl / "instances.json"), Slurp(rt / "instances.json"));
  long pixels = 0, same_id = 0, same_moving = 0, moving = 0;
  for (const auto& e : std::filesystem::directory_iterator(gl / "mask")) {
    const auto name = e.path().filename();
    const cv::Mat a = cv::imread((gl / "mask" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread((rt / "mask" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat ma = cv::imread((gl / "moving" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mb = cv::imread((rt / "moving" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(a.type(), CV_16UC1);
    ASSERT_EQ(ma.type(), CV_8UC1);
    pixels += static_cast<long>(a.total());
    same_id += static_cast<long>(a.total()) - cv::countNonZero(a != b);
    same_moving += static_cast<long>(ma.total()) - cv::countNonZero(ma != mb);
    moving += cv::countNonZero(mb);
  }
  EXPECT_GT(moving, 0);
  EXPECT_GE(same_id, 0.99 * pixels);
  EXPECT_GE(same_moving, 0.98 * pixels);
}

TEST(RenderOsmesaCli, OneAndTwoThreadsGiveByteIdenticalDatasets) {
  testing::TempDir dir;
  auto run = [&](const std::string& name, const std::string& threads) {
    return RunDoe({"render", kScenes + "walking_xyz.yaml", "--frames", "3", "--size", "160x120", "-q", "--backend",
                   "osmesa", "-o", (dir.path() / name).string(), "--threads", threads});
  };
  ASSERT_EQ(run("one", "1").exit_code, 0);
  ASSERT_EQ(run("two", "2").exit_code, 0);
  size_t compared = 0;
  for (const std::string& f : Files(dir.path() / "one")) {
    ASSERT_EQ(Slurp(dir.path() / "one" / f), Slurp(dir.path() / "two" / f)) << f;
    ++compared;
  }
  EXPECT_EQ(compared, 11u + 3u * 4u);  // rgb, depth, mask, moving per frame (clean sensor: no depth_gt/)
}

TEST(RenderOsmesaCli, ShadowsAreRefusedWithAClearMessage) {
  testing::TempDir dir;
  const auto r = RunDoe({"render", kScenes + "office_halfsphere.yaml", "--frames", "1", "--size", "160x120", "-q",
                         "--backend", "osmesa", "-o", (dir.path() / "out").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("osmesa backend does not render shadows"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
}

#else

TEST(RenderOsmesaCli, SaysTheBackendIsNotAvailableInThisBuild) {
  testing::TempDir dir;
  const auto r = RunDoe({"render", kScenes + "office_xyz.yaml", "--frames", "1", "--size", "160x120", "-q",
                         "--backend", "osmesa", "-o", (dir.path() / "out").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("backend 'osmesa' is not available in this build"));
}

#endif

}  // namespace
}  // namespace doe
