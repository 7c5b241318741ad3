// `doe score` on a short rendered walking scene: doe filter's own features.csv, scored as if an
// external filter had written it, reproduces doe filter's figures exactly; masks equal to the truth
// score 1, masks grown by the band score 1 only where the band is ignored; bad input is exit code 2
// with a message naming the file and line, and leaves no output folder.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/text.h"
#include "core/tum_dataset.h"
#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::CsvColumn;
using testing::RunDoe;
using testing::Slurp;

// One rendered dataset and one doe filter run, shared by the tests of a process.
struct Rendered {
  fs::path root = fs::temp_directory_path() / ("doe_score_cli_" + std::to_string(::getpid()));
  fs::path dataset = root / "walking", filtered = root / "doe";
  Rendered() {
    fs::remove_all(root);
    fs::create_directories(root);
    auto r = RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml", "-o", dataset.string(),
                     "--frames", "40", "--size", "320x240", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = RunDoe({"filter", dataset.string(), "--variant", "doe", "-o", filtered.string(), "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  ~Rendered() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

const Rendered& Data() {
  static const Rendered data;
  return data;
}

nlohmann::json Json(const fs::path& p) { return nlohmann::json::parse(Slurp(p)); }

std::vector<std::string> Lines(const fs::path& p) {
  std::istringstream in(Slurp(p));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ScoreCli, DoeFiltersOwnKeypointsScoreToItsMetricsExactly) {
  testing::TempDir dir;
  const fs::path out = dir.path() / "score";
  const auto r = RunDoe({"score", Data().dataset.string(), "--keypoints", (Data().filtered / "features.csv").string(),
                         "-o", out.string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ours = Json(out / "metrics.json"), theirs = Json(Data().filtered / "metrics.json");
  ASSERT_GT(theirs["filter"]["tp"].get<long>(), 50);
  ASSERT_GT(theirs["filter"]["static_in_box_keypoints"].get<long>(), 50);
  EXPECT_EQ(ours["filter"], theirs["filter"]);  // every count and ratio, silhouettes and instances included
  EXPECT_EQ(ours["keypoints"], theirs["keypoints"]);
  EXPECT_EQ(ours["removed"], theirs["removed"]);
  EXPECT_EQ(ours["frames_scored"], 40);
  EXPECT_THAT(r.out, HasSubstr("precision"));
  for (const char* f : {"frames.csv", "summary.md", "report.html"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(Lines(out / "frames.csv").size(), 41u);
  EXPECT_THAT(Slurp(out / "report.html"), HasSubstr("<svg"));

  // The minimal format: four columns, no header, 1 / 0 labels, a comment; the same figures.
  std::string minimal = "# written by an external filter\n";
  const auto lines = Lines(Data().filtered / "features.csv");
  for (size_t k = 1; k < lines.size(); ++k) {
    std::vector<std::string> f;
    std::stringstream row(lines[k]);
    for (std::string field; std::getline(row, field, ',');) f.push_back(field);
    minimal += f[0] + "," + f[1] + "," + f[2] + "," + (f[4] == "dynamic" ? "1" : "0") + "\n";
  }
  std::ofstream(dir.path() / "minimal.csv") << minimal;
  const auto r2 = RunDoe({"score", Data().dataset.string(), "--keypoints", (dir.path() / "minimal.csv").string(),
                          "-o", (dir.path() / "minimal").string(), "-q", "--json"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(nlohmann::json::parse(r2.out)["filter"], theirs["filter"]);
}

// Masks for every frame, made from the ground truth: `grow` pixels of dilation (0 = the moving mask).
fs::path WriteMasks(const fs::path& folder, int grow) {
  fs::create_directories(folder);
  for (const auto& e : fs::directory_iterator(Data().dataset / "moving")) {
    cv::Mat m = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    if (grow > 0) cv::dilate(m, m, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * grow + 1, 2 * grow + 1)));
    cv::imwrite((folder / e.path().filename()).string(), m);
  }
  return folder;
}

TEST(ScoreCli, MasksAgainstTheTruthStrictAndWithTheBoundaryBand) {
  testing::TempDir dir;
  const fs::path exact = WriteMasks(dir.path() / "exact", 0);
  auto r = RunDoe({"score", Data().dataset.string(), "--masks", exact.string(), "-o", (dir.path() / "a").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = Json(dir.path() / "a" / "metrics.json");
  ASSERT_GT(a["against_moving"]["strict"]["tp"].get<long>(), 1000);
  for (const char* band : {"strict", "tolerant"})
    for (const char* key : {"precision", "recall", "iou"}) EXPECT_EQ(a["against_moving"][band][key], 1.0) << band << key;
  EXPECT_EQ(a["frames_scored"], 40);
  // Moving pixels belong to dynamic instances; not every pixel of a person moves.
  EXPECT_EQ(a["against_dynamic_instances"]["strict"]["precision"], 1.0);
  EXPECT_LT(a["against_dynamic_instances"]["strict"]["recall"].get<double>(), 1.0);
  EXPECT_EQ(Lines(dir.path() / "a" / "frames.csv").size(), 41u);

  // Grown by the band's width: wrong only inside the band.
  const fs::path grown = WriteMasks(dir.path() / "grown", 2);
  r = RunDoe({"score", Data().dataset.string(), "--masks", grown.string(), "-o", (dir.path() / "b").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto b = Json(dir.path() / "b" / "metrics.json");
  EXPECT_LT(b["against_moving"]["strict"]["precision"].get<double>(), 0.95);
  EXPECT_EQ(b["against_moving"]["strict"]["recall"], 1.0);
  EXPECT_EQ(b["against_moving"]["tolerant"]["precision"], 1.0);
  EXPECT_EQ(b["against_moving"]["tolerant"]["iou"], 1.0);
  // Grown by more than the band: wrong outside it too.
  const fs::path wide = WriteMasks(dir.path() / "wide", 4);
  r = RunDoe({"score", Data().dataset.string(), "--masks", wide.string(), "-o", (dir.path() / "c").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(Json(dir.path() / "c" / "metrics.json")["against_moving"]["tolerant"]["precision"].get<double>(), 1.0);

  // Some frames only: scored on those, the rest counted as without a mask.
  const fs::path some = dir.path() / "some";
  fs::copy(exact, some);
  int removed = 0;
  for (const auto& e : fs::directory_iterator(exact))
    if (removed < 10 && fs::remove(some / e.path().filename())) ++removed;
  r = RunDoe({"score", Data().dataset.string(), "--masks", some.string(), "-o", (dir.path() / "d").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Json(dir.path() / "d" / "metrics.json")["frames_without_mask"], 10);
}

TEST(ScoreCli, BadInputNamesTheFileAndLineAndLeavesNoOutput) {
  testing::TempDir dir;
  const std::string dataset = Data().dataset.string();
  const std::string stamp = FormatStamp(std::stod(CsvColumn(Data().filtered / "frames.csv", "timestamp").at(3)));
  auto expect_error = [&](const std::vector<std::string>& extra, const std::string& message) {
    std::vector<std::string> args = {"score", dataset, "-o", (dir.path() / "out").string(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = RunDoe(args);
    EXPECT_EQ(r.exit_code, 2) << message << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << message;
  };
  auto csv = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir.path() / name) << text;
    return (dir.path() / name).string();
  };
  const std::string header = "timestamp,x,y,label\n";
  expect_error({"--keypoints", csv("stamp.csv", header + stamp + ",10,10,dynamic\n1.5,10,10,static\n")},
               "stamp.csv:3: timestamp 1.5 is not a frame of");
  expect_error({"--keypoints", csv("outside.csv", header + stamp + ",10,10,dynamic\n" + stamp + ",320,10,static\n")},
               "outside.csv:3: keypoint (320, 10) is outside the 320x240 image");
  expect_error({"--keypoints", csv("nan.csv", header + stamp + ",nan,10,static\n")}, "nan.csv:2: keypoint (nan, 10)");
  expect_error({"--keypoints", csv("label.csv", header + stamp + ",10,10,moving\n")},
               "label.csv:2: label 'moving' is not dynamic or static");
  expect_error({"--keypoints", csv("short.csv", header + stamp + ",10,10\n")}, "short.csv:2: expected at least 4 fields");
  expect_error({"--keypoints", csv("noheader.csv", "time,x,y,label\n")}, "noheader.csv:1: the header has no 'timestamp'");
  expect_error({"--keypoints", csv("empty.csv", "# nothing\n")}, "empty.csv: no keypoint rows");
  expect_error({"--keypoints", (dir.path() / "absent.csv").string()}, "absent.csv");
  expect_error({}, "give one of --keypoints FILE.csv or --masks DIR");

  const fs::path masks = dir.path() / "masks";
  fs::create_directories(masks);
  const cv::Mat small(120, 160, CV_8UC1, cv::Scalar(0));
  cv::imwrite((masks / (stamp + ".png")).string(), small);
  expect_error({"--masks", masks.string()}, stamp + ".png: 160x120, but the dataset's images are 320x240");
  cv::imwrite((masks / (stamp + ".png")).string(), cv::Mat(240, 320, CV_16UC1, cv::Scalar(0)));
  expect_error({"--masks", masks.string()}, stamp + ".png: not an 8-bit mask (16-bit)");
  std::ofstream(masks / (stamp + ".png")) << "not a png";
  expect_error({"--masks", masks.string()}, stamp + ".png");
  fs::remove(masks / (stamp + ".png"));
  cv::imwrite((masks / "frame_0001.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  expect_error({"--masks", masks.string()}, "frame_0001.png: not named by a timestamp");
  fs::remove(masks / "frame_0001.png");
  cv::imwrite((masks / "12.5.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  expect_error({"--masks", masks.string()}, "12.5.png: timestamp 12.5 is not a frame of");
  fs::remove(masks / "12.5.png");
  expect_error({"--masks", masks.string()}, "no <timestamp>.png masks");

  // A dataset without the simulator's ground truth (a real TUM sequence) cannot be scored.
  const fs::path real = dir.path() / "real";
  fs::copy(Data().dataset, real, fs::copy_options::recursive);
  fs::remove_all(real / "moving");
  const auto r = RunDoe({"score", real.string(), "--masks", masks.string(), "-o", (dir.path() / "out").string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no ground-truth masks"));
}

}  // namespace
}  // namespace doe
