#include "core/png_writer.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/image.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

// Random pixels with some structure (runs and gradients), so that every filter has something to do.
cv::Mat Pixels(int rows, int cols, int type, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat m(rows, cols, type);
  const int channels = m.channels();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols * channels; ++x) {
      const uint32_t r = rng();
      const uint32_t v = (r % 4 == 0) ? r >> 8 : static_cast<uint32_t>(x * 7 + y * 13);  // noise or gradient
      if (m.depth() == CV_16U) m.ptr<uint16_t>(y)[x] = static_cast<uint16_t>(v);
      else m.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(v);
    }
  return m;
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(cv::Mat(a != b).reshape(1)) == 0;
}

// Every filter and level on every kind and on sizes whose rows are shorter than a pixel's filter
// distance: libpng (through OpenCV) decodes exactly the pixels that were encoded.
TEST(PngWriter, LibpngDecodesEveryFilterAndLevelToTheSamePixels) {
  const std::vector<cv::Size> sizes = {{1, 1}, {2, 3}, {31, 17}, {64, 48}};
  uint32_t seed = 1;
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1})
    for (const cv::Size& size : sizes)
      for (int filter = 0; filter <= 4; ++filter)
        for (int level : {0, 1, 2, 6, 12}) {
          const cv::Mat image = Pixels(size.height, size.width, type, seed++);
          const std::vector<uint8_t> png = EncodePng(image, {static_cast<PngFilter>(filter), level});
          const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
          ASSERT_TRUE(SamePixels(decoded, image))
              << "type " << type << " " << size << " filter " << filter << " level " << level;
        }
}

// The colour channels: OpenCV's BGR is stored as PNG's RGB, so that any other reader sees red as red.
TEST(PngWriter, StoresBgrAsRgbAndSixteenBitsBigEndian) {
  cv::Mat bgr(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  const std::vector<uint8_t> png = EncodePng(bgr, {PngFilter::kNone, 0});
  // IHDR: 8-bit, colour type 2 (RGB); the stored (level 0) scanline is: filter byte, R, G, B.
  EXPECT_EQ(png[24], 8);
  EXPECT_EQ(png[25], 2);
  const std::vector<uint8_t> scanline = {0, 30, 20, 10};
  EXPECT_NE(std::search(png.begin(), png.end(), scanline.begin(), scanline.end()), png.end());

  cv::Mat wide(1, 1, CV_16UC1, cv::Scalar(0x1234));
  const std::vector<uint8_t> png16 = EncodePng(wide, {PngFilter::kNone, 0});
  EXPECT_EQ(png16[24], 16);
  EXPECT_EQ(png16[25], 0);
  const std::vector<uint8_t> big_endian = {0, 0x12, 0x34};
  EXPECT_NE(std::search(png16.begin(), png16.end(), big_endian.begin(), big_endian.end()), png16.end());
}

TEST(PngWriter, DepthWrittenByThePngWriterReadsBackAsWrittenByOpenCv) {
  testing::TempDir dir;
  cv::Mat1f depth(48, 64);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) depth(y, x) = 0.4f + 0.0021f * static_cast<float>(x * y);
  WritePng(dir.path() / "ours.png", DepthToPngValues(depth), DepthPngEncoding());
  WriteDepthImage(dir.path() / "opencv.png", depth);
  const cv::Mat1f ours = ReadDepthImage(dir.path() / "ours.png"), opencv = ReadDepthImage(dir.path() / "opencv.png");
  EXPECT_TRUE(SamePixels(ours, opencv));
}

TEST(PngWriter, RefusesOtherTypesAndLevelsAndNamesAFileItCannotWrite) {
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)), ColorPngEncoding()), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC4, cv::Scalar(1)), ColorPngEncoding()), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(), ColorPngEncoding()), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), {PngFilter::kUp, 13}), InputError);
  try {
    WritePng("/nonexistent-folder/x.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), MaskPngEncoding());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent-folder/x.png: cannot write image"));
  }
}

TEST(PngWriter, SceneCompressionLevelsMapOntoLibdeflatesScale) {
  const PngEncoding base{PngFilter::kUp, 1};
  EXPECT_EQ(WithCompression(base, 1).level, 1);  // the measured default is kept
  EXPECT_EQ(WithCompression(base, 0).level, 0);  // stored
  EXPECT_EQ(WithCompression(base, 9).level, 12);
  EXPECT_EQ(WithCompression(base, 5).level, 6);
  EXPECT_EQ(WithCompression(base, 9).filter, PngFilter::kUp);
  for (int z = 2; z <= 9; ++z) EXPECT_GT(WithCompression(base, z).level, WithCompression(base, z - 1).level);
  EXPECT_THROW(WithCompression(base, 10), InputError);
}

}  // namespace
}  // namespace doe
