// `doe filter` on a short rendered walking scene: every variant runs, the metrics are consistent with
// the per-feature file, the oracle is exact, DOE relates to its ablations as the paper argues where
// it robustly does; bad input is exit code 2 with a message naming the file or value.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/text.h"
#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

// One rendered dataset shared by the tests of a process (rendered on first use, removed at exit).
struct RenderedWalking {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("doe_filter_cli_walking_" + std::to_string(::getpid()));
  RenderedWalking() {
    std::filesystem::remove_all(path);
    const auto r = RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml", "-o", path.string(),
                           "--frames", "45", "--size", "320x240", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  ~RenderedWalking() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

const std::filesystem::path& Walking() {
  static const RenderedWalking walking;
  return walking.path;
}

nlohmann::json Filter(const std::string& variant, const std::filesystem::path& out,
                      std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"filter", Walking().string(), "--variant", variant, "-o", out.string(), "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = RunDoe(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(Slurp(out / "metrics.json"));
}

TEST(FilterCli, VariantsOracleAndAblations) {
  testing::TempDir dir;
  const auto none = Filter("none", dir.path() / "none");
  const auto semantic = Filter("semantic", dir.path() / "semantic");
  const auto geometric = Filter("geometric", dir.path() / "geometric");
  const auto doe = Filter("doe", dir.path() / "doe", {"--overlays", "every:20"});
  const auto oracle = Filter("oracle", dir.path() / "oracle");
  for (const char* key : {"variant", "frames", "keypoints", "removed", "degenerate_frames", "ms_per_frame", "filter"})
    EXPECT_TRUE(doe.contains(key)) << key;
  for (const char* key : {"tp", "fp", "fn", "tn", "precision", "recall", "f1", "static_kept", "static_in_box_kept",
                          "against_dynamic_instances"})
    EXPECT_TRUE(doe["filter"].contains(key)) << key;
  EXPECT_FALSE(doe.contains("tracker")) << "doe filter runs no tracker";
  EXPECT_EQ(doe["frames"], 45);
  EXPECT_EQ(none["filter"]["tp"], 0);
  EXPECT_EQ(none["filter"]["fp"], 0);
  ASSERT_GT(oracle["filter"]["tp"].get<long>(), 100);  // people were seen
  EXPECT_EQ(oracle["filter"]["fp"], 0);
  EXPECT_EQ(oracle["filter"]["fn"], 0);
  EXPECT_DOUBLE_EQ(oracle["filter"]["precision"].get<double>(), 1.0);
  // The same keypoints for every variant: the positives are fixed by the ground truth.
  EXPECT_EQ(doe["filter"]["tp"].get<long>() + doe["filter"]["fn"].get<long>(), oracle["filter"]["tp"].get<long>());
  EXPECT_EQ(semantic["filter"]["tp"].get<long>() + semantic["filter"]["fn"].get<long>(), oracle["filter"]["tp"].get<long>());
  // semantic throws away every static point in a box; doe recovers some (Algorithm 1), and finds far
  // more of the moving points than the epipolar test alone.
  EXPECT_EQ(semantic["filter"]["static_in_box_kept"].get<double>(), 0.0);
  EXPECT_GT(doe["filter"]["static_in_box_kept"].get<double>(), 0.1);
  EXPECT_GT(doe["filter"]["recall"].get<double>(), geometric["filter"]["recall"].get<double>() + 0.2);
  // features.csv: one row per keypoint, the labels add up to the metrics.
  const std::string csv = Slurp(dir.path() / "doe" / "features.csv");
  long rows = -1, dynamic = 0;
  std::istringstream lines(csv);
  for (std::string line; std::getline(lines, line);) {
    ++rows;
    if (line.find(",dynamic,") != std::string::npos) ++dynamic;
  }
  EXPECT_EQ(rows, doe["keypoints"].get<long>());
  EXPECT_EQ(dynamic, doe["filter"]["tp"].get<long>() + doe["filter"]["fp"].get<long>());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "doe" / "overlays" / "0.000000.png"));
  // frames.csv: one row per frame whose TP column adds up to the total.
  std::istringstream frame_lines(Slurp(dir.path() / "doe" / "frames.csv"));
  long frame_rows = -1, tp = 0;
  for (std::string line; std::getline(frame_lines, line); ++frame_rows) {
    if (frame_rows < 0) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), 13u) << line;
    tp += std::stol(fields[7]);
  }
  EXPECT_EQ(frame_rows, 45);
  EXPECT_EQ(tp, doe["filter"]["tp"].get<long>());
}

// The statistics of per-frame shares as the README defines them, computed here from scratch: mean,
// median and 90th percentile by linear interpolation between closest ranks, maximum, frames >= 30 %.
struct Expected {
  double mean = 0, median = 0, p90 = 0, max = 0;
  long at_least_30 = 0;
};
Expected ExpectedStats(const std::vector<std::pair<long, long>>& counts) {  // (moving, total), total > 0
  std::vector<double> v;
  Expected e;
  for (const auto& [moving, total] : counts) {
    v.push_back(static_cast<double>(moving) / static_cast<double>(total));
    e.at_least_30 += 10 * moving >= 3 * total;
  }
  std::sort(v.begin(), v.end());
  const auto quantile = [&](double q) {
    const double h = q * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(h);
    return i + 1 < v.size() ? v[i] + (h - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
  };
  for (double x : v) e.mean += x / static_cast<double>(v.size());
  e.median = quantile(0.5), e.p90 = quantile(0.9), e.max = v.back();
  return e;
}
void ExpectShareStats(const nlohmann::json& j, const std::vector<std::pair<long, long>>& counts) {
  const Expected e = ExpectedStats(counts);
  EXPECT_EQ(j["frames"].get<size_t>(), counts.size());
  EXPECT_NEAR(j["mean"].get<double>(), e.mean, 1e-12);
  EXPECT_NEAR(j["median"].get<double>(), e.median, 1e-12);
  EXPECT_NEAR(j["p90"].get<double>(), e.p90, 1e-12);
  EXPECT_EQ(j["max"].get<double>(), e.max);
  EXPECT_EQ(j["frames_at_least_30"].get<long>(), e.at_least_30);
}

// The dynamic share three ways: the renderer's manifest.json against a recount of the moving/ PNGs;
// frames.csv's shares against the same PNGs and against the keypoints' confusion counts (a keypoint on
// a moving pixel is a TP or an FN whatever the variant decides); metrics.json against both.
TEST(FilterCli, DynamicShareMatchesFramesCsvAndTheMovingMasks) {
  testing::TempDir dir;
  const auto r = RunDoe({"filter", Walking().string(), "--variant", "doe", "-o", (dir.path() / "doe").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("dynamic share: keypoints on moving pixels mean "));
  const auto metrics = nlohmann::json::parse(Slurp(dir.path() / "doe" / "metrics.json"));
  const auto manifest = nlohmann::json::parse(Slurp(Walking() / "manifest.json"));
  ASSERT_TRUE(manifest.contains("dynamic_share"));
  EXPECT_FALSE(manifest["dynamic_share"].contains("keypoints")) << "the renderer extracts no keypoints";

  const auto csv = dir.path() / "doe" / "frames.csv";
  const auto stamps = testing::CsvColumn(csv, "timestamp"), keypoints = testing::CsvColumn(csv, "keypoints"),
             tp = testing::CsvColumn(csv, "tp"), fn = testing::CsvColumn(csv, "fn"),
             moving_pixels = testing::CsvColumn(csv, "moving_pixels"),
             moving_keypoints = testing::CsvColumn(csv, "moving_keypoints");
  ASSERT_EQ(stamps.size(), 45u);
  ASSERT_EQ(moving_keypoints.size(), 45u);
  std::vector<std::pair<long, long>> pixel_counts, keypoint_counts;
  for (size_t k = 0; k < stamps.size(); ++k) {
    const cv::Mat moving = cv::imread((Walking() / "moving" / (stamps[k] + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(moving.type(), CV_8UC1) << stamps[k];
    pixel_counts.push_back({cv::countNonZero(moving), static_cast<long>(moving.total())});
    EXPECT_NEAR(std::stod(moving_pixels[k]), static_cast<double>(pixel_counts.back().first) / pixel_counts.back().second,
                5e-7);
    const long n = std::stol(keypoints[k]), on_moving = std::stol(tp[k]) + std::stol(fn[k]);
    ASSERT_GT(n, 0) << "a textured office has keypoints in every frame";
    keypoint_counts.push_back({on_moving, n});
    EXPECT_NEAR(std::stod(moving_keypoints[k]), static_cast<double>(on_moving) / n, 5e-7) << stamps[k];
  }
  ExpectShareStats(manifest["dynamic_share"]["pixels"], pixel_counts);
  ExpectShareStats(metrics["dynamic_share"]["pixels"], pixel_counts);
  ExpectShareStats(metrics["dynamic_share"]["keypoints"], keypoint_counts);
  EXPECT_GT(metrics["dynamic_share"]["keypoints"]["max"].get<double>(), 0.02) << "people are seen";
}

TEST(FilterCli, DeterministicAndFixedTheta) {
  testing::TempDir dir;
  Filter("doe", dir.path() / "a");
  Filter("doe", dir.path() / "b");
  EXPECT_EQ(Slurp(dir.path() / "a" / "features.csv"), Slurp(dir.path() / "b" / "features.csv"));
  const auto fixed = Filter("doe", dir.path() / "c", {"--theta", "0.8"});
  EXPECT_EQ(fixed["theta"], 0.8);
  // Looser matching pairs more keypoints: fewer are left unmatched (and removed) inside the boxes.
  const auto strict = Filter("doe", dir.path() / "d");
  const auto loose = Filter("doe", dir.path() / "e", {"--match-ratio", "1.0", "--no-mutual"});
  EXPECT_GT(loose["filter"]["static_in_box_kept"].get<double>(), strict["filter"]["static_in_box_kept"].get<double>());
}

TEST(FilterCli, ExternalDetectionsHogAndNoBoxes) {
  testing::TempDir dir;
  // The dataset's own file given explicitly gives the same result as the default.
  const auto own = Filter("semantic", dir.path() / "own");
  const auto given = Filter("semantic", dir.path() / "given", {"--detections", (Walking() / "detections.json").string()});
  EXPECT_EQ(own["filter"]["fp"], given["filter"]["fp"]);
  const auto none = Filter("semantic", dir.path() / "none", {"--detector", "none"});
  EXPECT_EQ(none["filter"]["tp"], 0);
  const auto hog = Filter("semantic", dir.path() / "hog", {"--detector", "hog"});
  EXPECT_EQ(hog["detections"], "hog");
}

class FilterCliBadInput : public ::testing::Test {
 protected:
  testing::TempDir dir_;
  std::string Out() const { return (dir_.path() / "out").string(); }
};

TEST_F(FilterCliBadInput, UnknownVariantDetectorAndFlags) {
  auto r = RunDoe({"filter", Walking().string(), "--variant", "magic", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown variant 'magic' (known: none, semantic, geometric, doe, oracle, doe+)"));
  r = RunDoe({"filter", Walking().string(), "--detector", "yolo", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  r = RunDoe({"filter", Walking().string(), "--match-ratio", "1.5", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--match-ratio"));
  r = RunDoe({"filter", Walking().string(), "--overlays", "sometimes", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--overlays"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
}

TEST_F(FilterCliBadInput, DoePlusAblationNamesItsPartsAndIsRecorded) {
  auto r = RunDoe({"filter", Walking().string(), "--variant", "doe+", "--without", "tracking,magic", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("doe+ has no part 'magic' (tracking, history, regions, vote, prior, drift, persistence, depth_drift, near_layer, depth_edges, baseline)"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
  r = RunDoe({"filter", Walking().string(), "--variant", "doe", "--without", "vote", "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--without switches off parts of doe+"));
  r = RunDoe({"filter", Walking().string(), "--variant", "doe+", "--without", "vote,regions", "-o", Out(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir_.path() / "out" / "metrics.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["without"], nlohmann::json::array({"regions", "vote"}));
}

TEST_F(FilterCliBadInput, BadOrMismatchedDetectionsFiles) {
  const auto bad = dir_.path() / "bad.json";
  std::ofstream(bad) << R"({"frames": [{"timestamp": "0.000000", "detections": [{"class": "person", "box": [1, 2]}]}]})";
  auto r = RunDoe({"filter", Walking().string(), "--detections", bad.string(), "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.json: frames[0] (timestamp 0.000000): detections[0]"));
  const auto other = dir_.path() / "other.json";
  std::ofstream(other) << R"({"frames": [{"timestamp": "7.5", "detections": []}]})";
  r = RunDoe({"filter", Walking().string(), "--detections", other.string(), "-o", Out()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no entry for the frame at timestamp 0.000000"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
  for (const auto& e : std::filesystem::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().extension(), ".json") << e.path();  // no partial results folder left behind
}

TEST_F(FilterCliBadInput, DatasetWithoutMasksWorksWithoutMetricsButNotForTheOracle) {
  // A copy of the dataset without the simulator's ground truth, as a real TUM download has none.
  const auto plain = dir_.path() / "plain";
  std::filesystem::copy(Walking(), plain, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(plain / "moving");
  std::filesystem::remove(plain / "instances.json");
  auto r = RunDoe({"filter", plain.string(), "--variant", "doe", "-o", Out()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("has no ground-truth masks"));
  const auto metrics = nlohmann::json::parse(Slurp(dir_.path() / "out" / "metrics.json"));
  EXPECT_FALSE(metrics.contains("precision"));
  EXPECT_EQ(metrics["ground_truth"], false);
  EXPECT_FALSE(metrics.contains("dynamic_share")) << "no moving masks: absent, not zeros";
  EXPECT_EQ(testing::CsvColumn(dir_.path() / "out" / "frames.csv", "moving_pixels"),
            std::vector<std::string>(45, ""));
  r = RunDoe({"filter", plain.string(), "--variant", "oracle", "-o", (dir_.path() / "o").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("the oracle variant needs"));
}

}  // namespace
}  // namespace doe
