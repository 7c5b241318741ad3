#include "sim/world/texture.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace doe::sim {
namespace {

// A grey image whose texel (x, y) is `values[y][x]` (0..255).
cv::Mat GreyImage(const std::vector<std::vector<int>>& values) {
  cv::Mat image(static_cast<int>(values.size()), static_cast<int>(values[0].size()), CV_8UC1);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(values[y][x]);
  return image;
}

cv::Mat Checker(int size, int cell) {
  cv::Mat image(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const uint8_t v = ((x / cell + y / cell) % 2 == 0) ? 255 : 0;
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
    }
  return image;
}

TEST(Texture, ConstantIsConstantEverywhere) {
  const auto t = Texture::Constant({0.2f, 0.4f, 0.6f});
  EXPECT_EQ(t->width(), 1);
  EXPECT_EQ(t->levels(), 1);
  for (float u : {-3.7f, 0.0f, 0.3f, 0.999f, 12.5f})
    for (float footprint : {0.0f, 0.01f, 10.0f}) {
      const Eigen::Vector3f c = t->Sample({u, 0.5f * u}, footprint);
      EXPECT_FLOAT_EQ(c.x(), 0.2f);
      EXPECT_FLOAT_EQ(c.y(), 0.4f);
      EXPECT_FLOAT_EQ(c.z(), 0.6f);
    }
  // The same from an image of one colour, through the whole pyramid.
  const auto u = Texture::FromImage(cv::Mat(37, 20, CV_8UC3, cv::Scalar(51, 102, 153)));
  for (float footprint : {0.0f, 0.03f, 0.3f, 100.0f}) {
    const Eigen::Vector3f c = u->Sample({0.37f, 0.71f}, footprint);
    EXPECT_NEAR(c.x(), 153 / 255.0f, 1e-6);
    EXPECT_NEAR(c.y(), 102 / 255.0f, 1e-6);
    EXPECT_NEAR(c.z(), 51 / 255.0f, 1e-6);
  }
}

TEST(Texture, ConvertsBgrToRgb) {
  cv::Mat image(2, 2, CV_8UC3, cv::Scalar(255, 0, 0));  // OpenCV: pure blue
  image.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 255);     // pure red at x = 1, y = 0
  const auto t = Texture::FromImage(image);
  const Eigen::Vector3f blue = t->Sample({0.25f, 0.25f}, 0.0f);
  EXPECT_EQ(blue, Eigen::Vector3f(0, 0, 1));
  const Eigen::Vector3f red = t->Sample({0.75f, 0.25f}, 0.0f);
  EXPECT_EQ(red, Eigen::Vector3f(1, 0, 0));
}

TEST(Texture, BilinearReturnsTexelsAtCentresAndMeansBetween) {
  const cv::Mat image = GreyImage({{0, 40, 80, 120}, {160, 200, 240, 20}});
  const auto t = Texture::FromImage(image);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const Eigen::Vector2f uv((x + 0.5f) / 4.0f, (y + 0.5f) / 2.0f);
      EXPECT_EQ(t->Sample(uv, 0.0f).x(), image.at<uint8_t>(y, x) / 255.0f) << x << "," << y;
    }
  // Halfway between texels (1, 0) and (2, 0): the mean; in the middle of four texels: their mean.
  EXPECT_NEAR(t->Sample({0.5f, 0.25f}, 0.0f).x(), 60 / 255.0f, 1e-6);
  EXPECT_NEAR(t->Sample({0.5f, 0.5f}, 0.0f).x(), (40 + 80 + 200 + 240) / 4.0f / 255.0f, 1e-6);
  // A quarter of the way from texel (0, 1) to (1, 1).
  EXPECT_NEAR(t->Sample({0.1875f, 0.75f}, 0.0f).x(), (160 * 0.75f + 200 * 0.25f) / 255.0f, 1e-6);
}

TEST(Texture, WrapsRepeatedly) {
  const cv::Mat image = GreyImage({{0, 40, 80, 120}, {160, 200, 240, 20}});
  const auto t = Texture::FromImage(image);
  // Between the last and the first column (u = 0 or 1): the mean of texels 3 and 0.
  EXPECT_NEAR(t->Sample({0.0f, 0.25f}, 0.0f).x(), 60 / 255.0f, 1e-6);
  EXPECT_NEAR(t->Sample({1.0f, 0.25f}, 0.0f).x(), 60 / 255.0f, 1e-6);
  // Between the rows across the v seam: the mean of rows 1 and 0.
  EXPECT_NEAR(t->Sample({0.125f, 0.0f}, 0.0f).x(), 80 / 255.0f, 1e-6);
  for (float u : {0.1f, 0.37f, 0.5f, 0.93f})
    for (float v : {0.05f, 0.4f, 0.8f}) {
      const float a = t->Sample({u, v}, 0.0f).x();
      EXPECT_NEAR(t->Sample({u + 1.0f, v + 1.0f}, 0.0f).x(), a, 1e-5);
      EXPECT_NEAR(t->Sample({u - 1.0f, v - 3.0f}, 0.0f).x(), a, 1e-5);
      EXPECT_NEAR(t->Sample({u + 7.0f, v - 1.0f}, 0.01f).x(), t->Sample({u, v}, 0.01f).x(), 1e-5);
    }
  // Negative coordinates are the texture continued to the left / up.
  EXPECT_NEAR(t->Sample({-0.125f, -0.25f}, 0.0f).x(), 20 / 255.0f, 1e-6);  // texel (3, 1)
  // Non-finite coordinates do not read outside the texture.
  EXPECT_TRUE(t->Sample({std::nanf(""), INFINITY}, 0.0f).allFinite());
}

TEST(Texture, LevelCountFollowsTheLargerSide) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{
           {1, 1}, {2, 1}, {3, 3}, {4, 4}, {5, 2}, {1, 7}, {8, 8}, {640, 480}, {1000, 3}, {1024, 1024}}) {
    const auto t = Texture::FromImage(cv::Mat(h, w, CV_8UC3, cv::Scalar(1, 2, 3)));
    EXPECT_EQ(t->levels(), static_cast<int>(std::floor(std::log2(std::max(w, h)))) + 1) << w << "x" << h;
    EXPECT_EQ(t->width(), w);
    EXPECT_EQ(t->height(), h);
  }
}

TEST(Texture, OddSizesKeepTheMean) {
  // A 3x1 image: its single coarser texel is the mean of all three (no texel is dropped).
  const auto t = Texture::FromImage(GreyImage({{0, 90, 255}}));
  ASSERT_EQ(t->levels(), 2);
  EXPECT_NEAR(t->Sample({0.3f, 0.3f}, 1.0f).x(), (0 + 90 + 255) / 3.0f / 255.0f, 1e-6);
  // 5x3 random image: the last level is the mean.
  cv::Mat image(3, 5, CV_8UC1);
  double sum = 0;
  for (int i = 0; i < 15; ++i) {
    image.at<uint8_t>(i / 5, i % 5) = static_cast<uint8_t>((i * 97) % 256);
    sum += (i * 97) % 256;
  }
  const auto odd = Texture::FromImage(image);
  EXPECT_NEAR(odd->Sample({0.1f, 0.9f}, 100.0f).x(), sum / 15.0 / 255.0, 1e-6);
}

TEST(Texture, HugeFootprintOfACheckerIsMidGrey) {
  const auto t = Texture::FromImage(Checker(256, 4));
  ASSERT_EQ(t->levels(), 9);
  for (float u : {0.0f, 0.13f, 0.5f, 0.77f}) {
    const Eigen::Vector3f c = t->Sample({u, 1.0f - u}, 10.0f);
    EXPECT_NEAR(c.x(), 0.5f, 1e-3);
    EXPECT_NEAR(c.y(), 0.5f, 1e-3);
    EXPECT_NEAR(c.z(), 0.5f, 1e-3);
  }
  // Footprint of one 4-texel cell: level 2 holds 64x64 cells exactly, so still black or white.
  EXPECT_NEAR(t->Sample({0.5f / 64, 0.5f / 64}, 4.0f / 256).x(), 1.0f, 1e-6);
  // A footprint of 16 texels: level 4, where every texel averages 2x2 cells: grey.
  EXPECT_NEAR(t->Sample({0.3f, 0.6f}, 16.0f / 256).x(), 0.5f, 1e-6);
}

TEST(Texture, TrilinearBlendsTheTwoNearestLevels) {
  const auto t = Texture::FromImage(Checker(256, 1));  // level 0 black/white, level 1 grey
  const Eigen::Vector2f uv(0.5f / 256, 0.5f / 256);    // centre of a white texel
  EXPECT_NEAR(t->Sample(uv, 0.0f).x(), 1.0f, 1e-6);
  EXPECT_NEAR(t->Sample(uv, 1.0f / 256).x(), 1.0f, 1e-6);  // lambda = 0
  // lambda = 0.5: halfway between the white texel and level 1's grey (bilinear there at a quarter
  // texel from the centre reads grey too, since all of level 1 is 0.5).
  EXPECT_NEAR(t->Sample(uv, std::sqrt(2.0f) / 256).x(), 0.75f, 1e-5);
  EXPECT_NEAR(t->Sample(uv, 2.0f / 256).x(), 0.5f, 1e-6);  // lambda = 1
}

TEST(Texture, RejectsUnusableImages) {
  EXPECT_THROW(Texture::FromImage(cv::Mat()), InputError);
  EXPECT_THROW(Texture::FromImage(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0))), InputError);
  EXPECT_THROW(Texture::FromImage(cv::Mat(4, 4, CV_8UC2, cv::Scalar(0))), InputError);
}

}  // namespace
}  // namespace doe::sim
