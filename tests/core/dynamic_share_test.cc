// The dynamic-share statistics on hand-made frames with known answers: mean, median and 90th
// percentile by linear interpolation, maximum, frames at or above 30 % decided on the counts, frames
// without items left out, no frames at all, and the JSON round trip with its errors.
#include "core/dynamic_share.h"

#include <algorithm>
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

// Frames with shares 0, 0.1, 0.2, 0.3, 0.4 and 1.0 of 10 pixels, in the given order.
DynamicShareAccumulator SixFrames(const std::vector<long>& moving) {
  DynamicShareAccumulator a;
  for (long m : moving) a.Add({{m, 10}, std::nullopt});
  return a;
}

TEST(DynamicShare, StatisticsOfKnownShares) {
  const DynamicShare d = SixFrames({0, 1, 2, 3, 4, 10}).Summary();
  EXPECT_FALSE(d.keypoints) << "no frame had keypoints";
  const ShareStats& s = d.pixels;
  EXPECT_EQ(s.frames, 6);
  EXPECT_DOUBLE_EQ(s.mean, 2.0 / 6);
  EXPECT_DOUBLE_EQ(s.median, 0.25);  // h = 0.5 * 5 = 2.5: between 0.2 and 0.3
  EXPECT_DOUBLE_EQ(s.p90, 0.7);      // h = 0.9 * 5 = 4.5: between 0.4 and 1.0
  EXPECT_EQ(s.max, 1.0);
  EXPECT_EQ(s.frames_at_least_30, 3) << "0.3 itself counts";
  // The order of the frames does not change the statistics.
  const DynamicShare shuffled = SixFrames({10, 3, 0, 4, 1, 2}).Summary();
  EXPECT_EQ(shuffled.pixels.median, s.median);
  EXPECT_EQ(shuffled.pixels.p90, s.p90);
  EXPECT_EQ(shuffled.pixels.frames_at_least_30, 3);
}

TEST(DynamicShare, ThirtyPerCentIsDecidedOnTheCounts) {
  EXPECT_TRUE((ShareCount{3, 10}.AtLeast30()));
  EXPECT_TRUE((ShareCount{92160, 307200}.AtLeast30()));   // exactly 30 % of 640x480
  EXPECT_FALSE((ShareCount{92159, 307200}.AtLeast30()));
  EXPECT_FALSE((ShareCount{0, 0}.AtLeast30()));
  EXPECT_TRUE(std::isnan(ShareCount{}.share()));
  EXPECT_DOUBLE_EQ((ShareCount{1, 4}.share()), 0.25);
}

TEST(DynamicShare, FramesWithoutKeypointsAreLeftOut) {
  DynamicShareAccumulator a;
  a.Add({{0, 100}, ShareCount{1, 2}});
  a.Add({{50, 100}, ShareCount{0, 0}});  // no keypoints: no share, not a 0
  a.Add({{20, 100}, ShareCount{0, 4}});
  const DynamicShare d = a.Summary();
  EXPECT_EQ(d.pixels.frames, 3);
  EXPECT_DOUBLE_EQ(d.pixels.mean, 0.7 / 3);
  EXPECT_EQ(d.pixels.frames_at_least_30, 1);
  ASSERT_TRUE(d.keypoints);
  EXPECT_EQ(d.keypoints->frames, 2);
  EXPECT_DOUBLE_EQ(d.keypoints->mean, 0.25);
  EXPECT_DOUBLE_EQ(d.keypoints->median, 0.25);
  EXPECT_DOUBLE_EQ(d.keypoints->p90, 0.45);
  EXPECT_EQ(d.keypoints->max, 0.5);
  EXPECT_EQ(d.keypoints->frames_at_least_30, 1);
}

TEST(DynamicShare, NoFramesGiveUndefinedStatistics) {
  const DynamicShare d = DynamicShareAccumulator().Summary();
  EXPECT_EQ(d.pixels.frames, 0);
  EXPECT_EQ(d.pixels.frames_at_least_30, 0);
  for (double v : {d.pixels.mean, d.pixels.median, d.pixels.p90, d.pixels.max}) EXPECT_TRUE(std::isnan(v));
  EXPECT_FALSE(d.keypoints);
  // Keypoints extracted, but none in any frame (a textureless room): statistics over no frame.
  DynamicShareAccumulator a;
  a.Add({{0, 100}, ShareCount{0, 0}});
  const DynamicShare k = a.Summary();
  ASSERT_TRUE(k.keypoints);
  EXPECT_EQ(k.keypoints->frames, 0);
  EXPECT_TRUE(std::isnan(k.keypoints->mean));
  const nlohmann::json j = nlohmann::json::parse(DynamicShareJson(k).dump());
  EXPECT_TRUE(j["keypoints"]["mean"].is_null()) << "0 of 0 is not a measured 0";
  EXPECT_EQ(j["pixels"]["mean"], 0.0);
  const DynamicShare r = DynamicShareFromJson(j, "m");
  EXPECT_TRUE(std::isnan(r.keypoints->p90));
  EXPECT_EQ(r.keypoints->frames, 0);
}

TEST(DynamicShare, JsonRoundTrip) {
  DynamicShareAccumulator a;
  for (long m = 0; m < 9; ++m) a.Add({{m * m, 97}, ShareCount{m, 13}});
  const DynamicShare d = a.Summary();
  const nlohmann::json j = DynamicShareJson(d);
  EXPECT_EQ(j["pixels"]["frames"], 9);
  EXPECT_EQ(j["keypoints"]["frames_at_least_30"], 5);  // 4..8 of 13
  for (const char* key : {"frames", "mean", "median", "p90", "max", "frames_at_least_30"}) {
    EXPECT_TRUE(j["pixels"].contains(key)) << key;
    EXPECT_TRUE(j["keypoints"].contains(key)) << key;
  }
  const DynamicShare r = DynamicShareFromJson(nlohmann::json::parse(j.dump(2)), "metrics.json");
  for (const auto& [a_stats, r_stats] : {std::pair{d.pixels, r.pixels}, std::pair{*d.keypoints, *r.keypoints}}) {
    EXPECT_EQ(r_stats.frames, a_stats.frames);
    EXPECT_EQ(r_stats.mean, a_stats.mean);
    EXPECT_EQ(r_stats.median, a_stats.median);
    EXPECT_EQ(r_stats.p90, a_stats.p90);
    EXPECT_EQ(r_stats.max, a_stats.max);
    EXPECT_EQ(r_stats.frames_at_least_30, a_stats.frames_at_least_30);
  }
  // Without keypoints (the renderer's manifest.json) there is no "keypoints" object, and none read back.
  const nlohmann::json pixels_only = DynamicShareJson(SixFrames({0, 1, 2, 3, 4, 10}).Summary());
  EXPECT_FALSE(pixels_only.contains("keypoints"));
  EXPECT_FALSE(DynamicShareFromJson(pixels_only, "manifest.json").keypoints);
}

TEST(DynamicShare, MalformedJsonNamesTheField) {
  const nlohmann::json good = DynamicShareJson(SixFrames({0, 1, 2, 3, 4, 10}).Summary());
  auto expect_error = [](const nlohmann::json& bad, const std::string& what) {
    try {
      DynamicShareFromJson(bad, "run/doe/metrics.json: dynamic_share");
      FAIL() << "accepted: " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("run/doe/metrics.json: dynamic_share")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  };
  expect_error(nlohmann::json::array(), "expected an object");
  expect_error(nlohmann::json::object(), "'pixels' is missing");
  nlohmann::json bad = good;
  bad["pixels"]["p90"] = 1.5;
  expect_error(bad, "pixels: 'p90' must be a share in [0, 1]");
  bad = good;
  bad["pixels"]["mean"] = nullptr;  // undefined, though there are frames
  expect_error(bad, "'mean' must be a share");
  bad = good;
  bad["pixels"]["frames_at_least_30"] = 7;
  expect_error(bad, "'frames_at_least_30' (7) exceeds 'frames' (6)");
  bad = good;
  bad["pixels"].erase("median");
  expect_error(bad, "'median' is missing");
  bad = good;
  bad["keypoints"] = "many";
  expect_error(bad, "keypoints: expected an object");
}

}  // namespace
}  // namespace doe
