// The default suite's check that doe can still produce the regime where dynamic-feature removal
// matters (issue 16): tests/data/dynamic_short.yaml (60 frames at 320x240) keeps 30 % or more of its
// pixels, and of its ORB keypoints, on moving surfaces in most frames. Counted here from the ground
// truth (the moving/ masks), not taken from doe's own statistics, which are compared against it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

namespace fs = std::filesystem;

class DynamicScene : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("doe_dynamic_short_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    const auto r = testing::RunDoe({"render", std::string(DOE_SOURCE_DIR) + "/tests/data/dynamic_short.yaml", "-o",
                                    (*root_ / "dataset").string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static fs::path dataset() { return *root_ / "dataset"; }

  // Per frame, in timestamp order: the share of pixels that moving/ marks.
  static std::vector<double> MovingPixelShares() {
    std::vector<fs::path> masks;
    for (const auto& e : fs::directory_iterator(dataset() / "moving")) masks.push_back(e.path());
    std::sort(masks.begin(), masks.end(),
              [](const fs::path& a, const fs::path& b) { return std::stod(a.stem()) < std::stod(b.stem()); });
    std::vector<double> shares;
    for (const fs::path& m : masks) {
      const cv::Mat mask = cv::imread(m.string(), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(mask.type(), CV_8UC1) << m;
      shares.push_back(static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total()));
    }
    return shares;
  }

  static fs::path* root_;
};
fs::path* DynamicScene::root_ = nullptr;

TEST_F(DynamicScene, MovingPixelsCoverAtLeast30PercentOfMostFrames) {
  const std::vector<double> shares = MovingPixelShares();
  ASSERT_EQ(shares.size(), 60u);
  const long at_least_30 = std::count_if(shares.begin(), shares.end(), [](double s) { return s >= 0.3; });
  EXPECT_GT(at_least_30, 30) << "frames with >= 30 % moving pixels";  // 57 of 60 measured
}

// The keypoints doe filter extracts (features.csv), looked up in the moving masks here: 30 % or more
// of them are on moving pixels in most frames, and doe's own count of such frames (metrics.json) agrees.
TEST_F(DynamicScene, KeypointsOnMovingPixelsAtLeast30PercentOfMostFrames) {
  const fs::path out = *root_ / "filter";
  const auto r = testing::RunDoe({"filter", dataset().string(), "--variant", "none", "-o", out.string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(out / "features.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  ASSERT_EQ(line.rfind("timestamp,x,y,", 0), 0u) << line;
  std::map<std::string, std::pair<long, long>> per_frame;  // stamp -> (on moving pixels, all)
  std::map<std::string, cv::Mat> masks;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string stamp, x, y;
    std::getline(fields, stamp, ',');
    std::getline(fields, x, ',');
    std::getline(fields, y, ',');
    cv::Mat& mask = masks[stamp];
    if (mask.empty()) mask = cv::imread((dataset() / "moving" / (stamp + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << stamp;
    const int u = std::clamp(static_cast<int>(std::lround(std::stod(x))), 0, mask.cols - 1);
    const int v = std::clamp(static_cast<int>(std::lround(std::stod(y))), 0, mask.rows - 1);
    per_frame[stamp].first += mask.at<uint8_t>(v, u) != 0;
    per_frame[stamp].second += 1;
  }
  ASSERT_EQ(per_frame.size(), 60u);
  long at_least_30 = 0;
  for (const auto& [stamp, counts] : per_frame) at_least_30 += 10 * counts.first >= 3 * counts.second;
  EXPECT_GT(at_least_30, 30) << "frames with >= 30 % of the keypoints on moving pixels";  // 38 of 60 measured

  std::ifstream in(out / "metrics.json");
  std::stringstream text;
  text << in.rdbuf();
  const auto share = nlohmann::json::parse(text.str()).at("dynamic_share").at("keypoints");
  EXPECT_EQ(share.at("frames").get<long>(), 60);
  // features.csv prints the positions exactly (9 significant digits of a float): the same pixels.
  EXPECT_EQ(share.at("frames_at_least_30").get<long>(), at_least_30);
}

// doe+ reads what a real RGB-D camera and detector give, never the ground truth: on a copy of the
// dataset without moving/, mask/, instances.json and boxes.json it makes the same decisions.
TEST_F(DynamicScene, DoePlusDecidesWithoutTheGroundTruth) {
  const fs::path blind = *root_ / "blind";
  fs::copy(dataset(), blind, fs::copy_options::recursive);
  for (const char* truth : {"moving", "mask", "instances.json", "boxes.json"}) ASSERT_GT(fs::remove_all(blind / truth), 0u) << truth;
  auto decisions = [](const fs::path& features) {
    std::ifstream in(features);
    std::string line, all;
    while (std::getline(in, line)) {
      // timestamp,x,y,octave,label,reason,distance,in_box,matched - the truth columns follow.
      size_t cut = 0;
      for (int commas = 0; commas < 9 && cut != std::string::npos; ++commas) cut = line.find(',', cut + 1);
      all += line.substr(0, cut) + "\n";
    }
    return all;
  };
  const auto with = testing::RunDoe({"filter", dataset().string(), "--variant", "doe+", "-o", (*root_ / "plus").string(), "-q"});
  ASSERT_EQ(with.exit_code, 0) << with.err;
  const auto without = testing::RunDoe({"filter", blind.string(), "--variant", "doe+", "-o", (*root_ / "plus_blind").string(), "-q"});
  ASSERT_EQ(without.exit_code, 0) << without.err;
  const std::string a = decisions(*root_ / "plus" / "features.csv"), b = decisions(*root_ / "plus_blind" / "features.csv");
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 1000);
  EXPECT_NE(a.find(",dynamic,"), std::string::npos);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace doe
