#include "core/image.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

TEST(DepthPng, RoundTripIsExactToTheTumQuantum) {
  testing::TempDir dir;
  cv::Mat1f depth(48, 64);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) depth(y, x) = 0.5f + 0.0137f * static_cast<float>(x + 64 * y);
  depth(0, 0) = 0.0f;  // no measurement stays 0
  WriteDepthImage(dir.path() / "d.png", depth);
  const cv::Mat1f back = ReadDepthImage(dir.path() / "d.png");
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(back(0, 0), 0.0f);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (depth(y, x) > 0 && depth(y, x) < 13.1f) {
        EXPECT_NEAR(back(y, x), depth(y, x), 0.5 / 5000 + 1e-6);
      }
}

TEST(DepthPng, OutOfRangeBecomesNoMeasurement) {
  cv::Mat1f depth(1, 4);
  depth << -1.0f, 14.0f, std::numeric_limits<float>::quiet_NaN(), 2.0f;
  const cv::Mat values = DepthToPngValues(depth);
  EXPECT_EQ(values.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(values.at<uint16_t>(0, 1), 0);
  EXPECT_EQ(values.at<uint16_t>(0, 2), 0);
  EXPECT_EQ(values.at<uint16_t>(0, 3), 10000);
}

// The conversion rounds as std::round does, also at and next to every half-unit boundary, at both
// ends of the range, and for depths whose product with the scale lands there.
TEST(DepthPng, RoundsAsStdRoundAtEveryBoundary) {
  std::vector<float> depths = {0.0f, 1e-30f, 0.5f / 5000, 65535.5f / 5000, 65534.5f / 5000, 13.1f, 13.107f,
                               std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::quiet_NaN(),
                               -0.0f, -1.0f};
  for (int unit = 0; unit <= 65536; unit += (unit < 4 || unit > 65530) ? 1 : 97) {
    const float at = (unit + 0.5f) / 5000.0f;
    float below = at, above = at;
    for (int k = 0; k < 3; ++k) {
      depths.push_back(below), depths.push_back(above);
      below = std::nextafter(below, 0.0f), above = std::nextafter(above, 100.0f);
    }
    depths.push_back(static_cast<float>(unit) / 5000.0f);
  }
  // Shifted by 0-4 columns, so that every value passes through every lane of the vectorised loop
  // and through its scalar tail.
  for (int shift = 0; shift <= 4; ++shift) {
    cv::Mat1f depth(1, static_cast<int>(depths.size()) + shift, 1.0f);
    for (size_t i = 0; i < depths.size(); ++i) depth(0, static_cast<int>(i) + shift) = depths[i];
    const cv::Mat values = DepthToPngValues(depth, 5000.0);
    for (size_t i = 0; i < depths.size(); ++i) {
      const double v = std::round(static_cast<double>(depths[i]) * 5000.0);
      const uint16_t expected = (std::isfinite(v) && v > 0 && v <= 65535.0) ? static_cast<uint16_t>(v) : 0;
      ASSERT_EQ(values.at<uint16_t>(0, static_cast<int>(i) + shift), expected)
          << "depth " << depths[i] << ", shift " << shift;
    }
  }
}

TEST(Images, CorruptPngNamesThePath) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "bad.png") << "not a png at all";
  try {
    ReadColorImage(dir.path() / "bad.png");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.png"));
    EXPECT_THAT(e.what(), HasSubstr("cannot decode"));
  }
  EXPECT_THROW(ReadDepthImage(dir.path() / "missing.png"), InputError);
}

TEST(Images, EightBitImageIsNotADepthImage) {
  testing::TempDir dir;
  WriteImage(dir.path() / "c.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(ReadDepthImage(dir.path() / "c.png"), InputError);
  const cv::Mat color = ReadColorImage(dir.path() / "c.png");
  EXPECT_EQ(color.at<cv::Vec3b>(2, 2), cv::Vec3b(1, 2, 3));
}

}  // namespace
}  // namespace doe
