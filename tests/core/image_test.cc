#include "core/image.h"

#include <fstream>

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
