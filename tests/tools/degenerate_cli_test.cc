// Degenerate worlds through the CLI, as a user would meet them: a room without texture (no features),
// a person filling the view (everything dynamic), a camera that only rotates (F degenerate), black and
// saturated frames, depth all zero, a single-frame dataset, timestamps out of order. Each either works
// or stops with a clear message (exit code 2); the tracker reports lost frames and recovers; nothing
// crashes and no number is reported that was not measured.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

void WriteFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Renders `scene_text` (a scene file's content) at 320x240 into dir/name and returns the dataset.
std::filesystem::path Render(const std::filesystem::path& dir, const std::string& name, const std::string& scene_text) {
  const auto scene = dir / (name + ".yaml");
  WriteFile(scene, scene_text);
  const auto out = dir / name;
  const auto r = RunDoe({"render", scene.string(), "-o", out.string(), "--size", "320x240", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

// `doe run DATASET` (all five variants); returns summary.json.
nlohmann::json RunAll(const std::filesystem::path& dataset, const std::filesystem::path& out) {
  const auto r = RunDoe({"run", dataset.string(), "-o", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(Slurp(out / "summary.json"));
}

std::vector<std::string> Statuses(const std::filesystem::path& frames_csv) { return testing::CsvColumn(frames_csv, "status"); }

void Overwrite(const std::filesystem::path& png, const cv::Mat& image) { ASSERT_TRUE(cv::imwrite(png.string(), image)); }

std::vector<std::filesystem::path> Pngs(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) out.push_back(e.path());
  std::sort(out.begin(), out.end());  // names are fixed-width stamps from 0: sorted by name = by time
  return out;
}

TEST(DegenerateCli, TexturelessRoomHasNoFeaturesAndNoTrajectoryError) {
  testing::TempDir dir;
  const auto dataset = Render(dir.path(), "plain",
                              "frames: 12\n"
                              "world:\n"
                              "  office: false\n"
                              "  objects:\n"
                              "    - {shape: box, size: [8, 8, 4], position: [0, 0, -0.01], texture: {color: [0.6, 0.6, 0.6]}}\n"
                              "lighting: {ambient: 1.0, lights: []}\n"
                              "motion: {type: xyz}\n");
  const nlohmann::json s = RunAll(dataset, dir.path() / "run");
  ASSERT_EQ(s["variants"].size(), 5u);
  for (const auto& [name, v] : s["variants"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(v["frames"], 12);
    EXPECT_EQ(v["frames_tracked"], 0);
    EXPECT_EQ(v["frames_lost"], 12);
    EXPECT_EQ(v["keypoints"], 0);
    // Nothing was tracked or removed: no trajectory error, no ratios (null, not a measured 0).
    EXPECT_FALSE(v.contains("ate"));
    EXPECT_THAT(v["evaluation_note"].get<std::string>(), HasSubstr("no frame was tracked"));
    EXPECT_TRUE(v["filter"]["precision"].is_null());
    EXPECT_TRUE(v["filter"]["recall"].is_null());
  }
  // No keypoints in any frame: the keypoint share is over no frame (null), the pixels' share is 0.
  EXPECT_EQ(s["dynamic_share"]["keypoints"]["frames"], 0);
  EXPECT_TRUE(s["dynamic_share"]["keypoints"]["mean"].is_null());
  EXPECT_EQ(s["dynamic_share"]["pixels"]["max"], 0.0);
  const std::string md = Slurp(dir.path() / "run" / "summary.md");
  EXPECT_THAT(md, HasSubstr("| doe | - | - |"));
  EXPECT_THAT(md, HasSubstr("| frames tracked |"));
  EXPECT_THAT(md, HasSubstr("| 0 / 12 |"));
  EXPECT_THAT(md, HasSubstr("| keypoints on moving pixels | - | - | - | - | 0 / 0 |"));
}

TEST(DegenerateCli, PersonFillingTheViewMakesEveryVariantReportLostFrames) {
  testing::TempDir dir;
  // A person 0.35 m in front of a still camera, turning: for the first frames every pixel is moving.
  const auto dataset = Render(dir.path(), "fill",
                              "frames: 20\n"
                              "motion: {type: static, eye: [0, -1.8, 1.3], look_at: [0, 1, 0.9], jitter: 0, jitter_deg: 0}\n"
                              "people:\n"
                              "  - {name: blocker, action: stand, position: [0, -1.45, 0], yaw_deg: -90, turn_deg_per_s: 90}\n");
  const cv::Mat moving = cv::imread(Pngs(dataset / "moving").front().string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(moving.empty());
  EXPECT_GT(cv::countNonZero(moving), static_cast<int>(0.99 * moving.total()));
  const nlohmann::json s = RunAll(dataset, dir.path() / "run");
  for (const auto& [name, v] : s["variants"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(v["frames"], 20);
    EXPECT_LT(v["frames_tracked"].get<int>(), 20);  // measured: 3 to 8 of 20
    EXPECT_GT(v["frames_lost"].get<int>(), 0);
  }
  // The dataset's dynamic share says so: frames almost wholly moving.
  EXPECT_GE(s["dynamic_share"]["pixels"]["max"].get<double>(), 0.99);
  EXPECT_GT(s["dynamic_share"]["pixels"]["frames_at_least_30"].get<int>(), 0);
  // The semantic box covers the whole image: everything in it is removed.
  EXPECT_EQ(s["variants"]["semantic"]["filter"]["static_in_box_kept"], 0.0);
  EXPECT_GT(s["variants"]["semantic"]["filter"]["recall"].get<double>(), 0.8);
}

TEST(DegenerateCli, RotationOnlyCameraIsDetectedAsDegenerateAndTracked) {
  testing::TempDir dir;
  const auto dataset = dir.path() / "rpy";
  const auto r = RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/scenes/office_rpy.yaml", "-o", dataset.string(),
                         "--frames", "30", "--size", "320x240", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Pure rotation: the fundamental matrix is undefined; the filter sees it (homography check).
  const auto f = RunDoe({"filter", dataset.string(), "-o", (dir.path() / "f").string(), "--variant", "doe"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto m = nlohmann::json::parse(Slurp(dir.path() / "f" / "metrics.json"));
  EXPECT_GT(m["degenerate_frames"]["homography"].get<int>(), 20) << m.dump(2);
  const auto t = RunDoe({"track", dataset.string(), "-o", (dir.path() / "t").string(), "-q", "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto tm = nlohmann::json::parse(t.out);
  EXPECT_EQ(tm["frames_tracked"], 30);
  EXPECT_LT(tm["ate"]["rmse"].get<double>(), 0.01);
}

// One office dataset, damaged in place by the tests below (each on its own copy).
std::filesystem::path OfficeCopy(const std::filesystem::path& dir) {
  static const std::filesystem::path source = [] {
    const auto p = std::filesystem::temp_directory_path() / ("doe_degenerate_office_" + std::to_string(::getpid()));
    std::filesystem::remove_all(p);
    const auto r = RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/scenes/office_xyz.yaml", "-o", p.string(),
                           "--frames", "45", "--size", "320x240", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                      ("doe_degenerate_office_" + std::to_string(::getpid())),
                                  ec);
    });
    return p;
  }();
  const auto copy = dir / "office";
  std::filesystem::copy(source, copy, std::filesystem::copy_options::recursive);
  return copy;
}

TEST(DegenerateCli, BlackAndSaturatedFramesAreLostThenTrackingRecovers) {
  testing::TempDir dir;
  const auto dataset = OfficeCopy(dir.path());
  const auto rgb = Pngs(dataset / "rgb");
  ASSERT_EQ(rgb.size(), 45u);
  for (int i = 10; i < 13; ++i) Overwrite(rgb[i], cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)));
  for (int i = 25; i < 28; ++i) Overwrite(rgb[i], cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(255)));
  const nlohmann::json s = RunAll(dataset, dir.path() / "run");
  for (const std::string variant : {"none", "doe"}) {
    SCOPED_TRACE(variant);
    const auto status = Statuses(dir.path() / "run" / variant / "frames.csv");
    ASSERT_EQ(status.size(), 45u);
    for (int i : {10, 11, 12, 25, 26, 27}) EXPECT_EQ(status[i], "lost") << i;
    for (int i : {14, 20, 24, 29, 35, 44}) EXPECT_NE(status[i], "lost") << i;
    EXPECT_EQ(s["variants"][variant]["frames_lost"], 6);
    EXPECT_LT(s["variants"][variant]["ate"]["rmse"].get<double>(), 0.02);
  }
}

TEST(DegenerateCli, DepthAllZeroIsRefusedAndZeroDepthFramesDoNotBreakTracking) {
  testing::TempDir dir;
  const auto dataset = OfficeCopy(dir.path());
  const auto depth = Pngs(dataset / "depth");
  // Zero depth in the middle: keypoints without depth, the map still locates the camera.
  for (int i = 15; i < 20; ++i) Overwrite(depth[i], cv::Mat(240, 320, CV_16U, cv::Scalar(0)));
  const auto t = RunDoe({"track", dataset.string(), "-o", (dir.path() / "t").string(), "-q", "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto m = nlohmann::json::parse(t.out);
  EXPECT_EQ(m["frames"], 45);
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.02);
  const auto status = Statuses(dir.path() / "t" / "frames.csv");
  ASSERT_EQ(status.size(), 45u);
  EXPECT_NE(status.back(), "lost");
  // All of it zero: nothing to track, said so.
  for (const auto& p : depth) Overwrite(p, cv::Mat(240, 320, CV_16U, cv::Scalar(0)));
  const auto z = RunDoe({"run", dataset.string(), "-o", (dir.path() / "z").string(), "-q"});
  EXPECT_EQ(z.exit_code, 2);
  EXPECT_THAT(z.err, HasSubstr("no valid pixel"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "z"));
}

TEST(DegenerateCli, SingleFrameDatasetRunsAndReportsNoTrajectoryError) {
  testing::TempDir dir;
  const auto dataset = Render(dir.path(), "one", "frames: 1\n");
  const nlohmann::json s = RunAll(dataset, dir.path() / "run");
  for (const auto& [name, v] : s["variants"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(v["frames"], 1);
    EXPECT_EQ(v["frames_tracked"], 1);
    EXPECT_FALSE(v.contains("ate"));  // one pose cannot be aligned
    EXPECT_THAT(v["evaluation_note"].get<std::string>(), HasSubstr("ATE"));
  }
  // From a scene, with --json: what it prints is the committed summary, naming committed paths only.
  WriteFile(dir.path() / "scene.yaml", "frames: 2\n");
  const auto j = RunDoe({"run", (dir.path() / "scene.yaml").string(), "-o", (dir.path() / "js").string(), "--size",
                         "160x120", "--variants", "none,doe", "-q", "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(j.out, Slurp(dir.path() / "js" / "summary.json"));
  EXPECT_EQ(j.out.find(".partial-"), std::string::npos) << j.out;
  EXPECT_EQ(nlohmann::json::parse(j.out)["variants"]["doe"]["results"], (dir.path() / "js" / "doe").string());
  const auto f = RunDoe({"filter", dataset.string(), "-o", (dir.path() / "f").string(), "-q"});
  EXPECT_EQ(f.exit_code, 0) << f.err;
  const auto e = RunDoe({"eval", (dataset / "groundtruth.txt").string(),
                         (dir.path() / "run" / "doe" / "trajectory.txt").string()});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_THAT(e.err, HasSubstr("only 1 pose pair"));
}

TEST(DegenerateCli, TimestampsOutOfOrderAreSortedWithAWarningAndGiveTheSameResult) {
  testing::TempDir dir;
  const auto dataset = OfficeCopy(dir.path());
  const auto sorted = RunDoe({"track", dataset.string(), "-o", (dir.path() / "sorted").string(), "-q"});
  ASSERT_EQ(sorted.exit_code, 0) << sorted.err;
  // Swap two lines of rgb.txt and reverse groundtruth.txt.
  std::vector<std::string> lines;
  {
    std::ifstream in(dataset / "rgb.txt");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_GT(lines.size(), 12u);
  std::swap(lines[5], lines[11]);
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  WriteFile(dataset / "rgb.txt", text);
  std::vector<std::string> gt_lines;
  {
    std::ifstream in(dataset / "groundtruth.txt");
    for (std::string l; std::getline(in, l);)
      if (!l.empty() && l[0] != '#') gt_lines.push_back(l);
  }
  ASSERT_EQ(gt_lines.size(), 45u);
  std::string reversed;
  for (auto it = gt_lines.rbegin(); it != gt_lines.rend(); ++it) reversed += *it + "\n";
  WriteFile(dataset / "groundtruth.txt", reversed);

  const auto shuffled = RunDoe({"track", dataset.string(), "-o", (dir.path() / "shuffled").string(), "-q"});
  ASSERT_EQ(shuffled.exit_code, 0) << shuffled.err;
  EXPECT_THAT(shuffled.err, HasSubstr("rgb.txt:"));
  EXPECT_THAT(shuffled.err, HasSubstr("not in increasing order"));
  EXPECT_THAT(shuffled.err, HasSubstr("groundtruth.txt"));
  EXPECT_EQ(Slurp(dir.path() / "sorted" / "trajectory.txt"), Slurp(dir.path() / "shuffled" / "trajectory.txt"));
  const auto a = nlohmann::json::parse(Slurp(dir.path() / "sorted" / "metrics.json"));
  const auto b = nlohmann::json::parse(Slurp(dir.path() / "shuffled" / "metrics.json"));
  EXPECT_EQ(a["ate"]["rmse"], b["ate"]["rmse"]);

  // A stamp listed twice is ambiguous: refused, naming it.
  WriteFile(dataset / "rgb.txt", text + lines[lines.size() - 1] + "\n");
  const auto dup = RunDoe({"track", dataset.string(), "-o", (dir.path() / "dup").string(), "-q"});
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_THAT(dup.err, HasSubstr("listed twice"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "dup"));
}

}  // namespace
}  // namespace doe
