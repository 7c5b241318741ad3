#include "core/png_reader.h"

#include <libdeflate.h>

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/png_format.h"
#include "core/png_writer.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

cv::Mat Pixels(int rows, int cols, int type, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat m(rows, cols, type);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols * m.channels(); ++x) {
      const uint32_t r = rng();
      const uint32_t v = (r % 3 == 0) ? r >> 8 : static_cast<uint32_t>(x * 5 + y * 11);
      if (m.depth() == CV_16U) m.ptr<uint16_t>(y)[x] = static_cast<uint16_t>(v);
      else m.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(v);
    }
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(cv::Mat(a != b).reshape(1)) == 0;
}

const int kFlags[] = {cv::IMREAD_COLOR, cv::IMREAD_ANYDEPTH, cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE};

// PNGs from libpng (OpenCV's writer: its per-row adaptive filters, several levels) and from doe's writer
// (each filter): for every read flag, the decoded pixels are OpenCV's own.
TEST(PngReader, DecodesWhatOpenCvDecodesForEveryFlag) {
  uint32_t seed = 7;
  int fast = 0;
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1})
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(3, 2), cv::Size(37, 19), cv::Size(64, 48)}) {
      const cv::Mat image = Pixels(size.height, size.width, type, seed++);
      std::vector<std::vector<uint8_t>> files;
      for (int level : {0, 1, 6, 9}) {
        std::vector<uint8_t> png;
        ASSERT_TRUE(cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, level}));
        files.push_back(png);
      }
      for (int filter = 0; filter <= 4; ++filter) files.push_back(EncodePng(image, {static_cast<PngFilter>(filter), 1}));
      for (const std::vector<uint8_t>& png : files)
        for (int flags : kFlags) {
          const cv::Mat expected = cv::imdecode(png, flags);
          ASSERT_TRUE(Same(DecodeImage(png, flags), expected)) << "type " << type << " " << size << " flags " << flags;
          if (DecodeCommonPng(png.data(), png.size(), flags)) ++fast;
        }
    }
  EXPECT_GT(fast, 200);  // the fast path did decode most of them
}

// What it leaves to OpenCV: a bad CRC, truncated data, a palette, transparency, 16-bit colour, other
// formats - and so OpenCV's answer (an image or a refusal) stands.
TEST(PngReader, LeavesUnusualOrDamagedFilesToOpenCv) {
  const cv::Mat image = Pixels(20, 30, CV_8UC3, 3);
  std::vector<uint8_t> png = EncodePng(image, ColorPngEncoding());
  ASSERT_TRUE(DecodeCommonPng(png.data(), png.size(), cv::IMREAD_COLOR));

  std::vector<uint8_t> bad_crc = png;
  bad_crc[40] ^= 0x55;  // inside the IDAT data
  EXPECT_FALSE(DecodeCommonPng(bad_crc.data(), bad_crc.size(), cv::IMREAD_COLOR));
  std::vector<uint8_t> truncated(png.begin(), png.begin() + static_cast<long>(png.size() / 2));
  EXPECT_FALSE(DecodeCommonPng(truncated.data(), truncated.size(), cv::IMREAD_COLOR));
  EXPECT_TRUE(DecodeImage(truncated, cv::IMREAD_COLOR).empty());  // OpenCV refuses it too

  std::vector<uint8_t> rgba;
  cv::Mat four(10, 10, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  ASSERT_TRUE(cv::imencode(".png", four, rgba));
  EXPECT_FALSE(DecodeCommonPng(rgba.data(), rgba.size(), cv::IMREAD_UNCHANGED));
  EXPECT_TRUE(Same(DecodeImage(rgba, cv::IMREAD_UNCHANGED), four));

  std::vector<uint8_t> wide;
  cv::Mat colour16(10, 10, CV_16UC3, cv::Scalar(1000, 2000, 3000));
  ASSERT_TRUE(cv::imencode(".png", colour16, wide));
  EXPECT_FALSE(DecodeCommonPng(wide.data(), wide.size(), cv::IMREAD_UNCHANGED));
  EXPECT_TRUE(Same(DecodeImage(wide, cv::IMREAD_UNCHANGED), colour16));

  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", image, jpeg));
  EXPECT_FALSE(DecodeCommonPng(jpeg.data(), jpeg.size(), cv::IMREAD_COLOR));
  EXPECT_EQ(DecodeImage(jpeg, cv::IMREAD_COLOR).size(), image.size());

  // 16-bit grey read as colour or as 8-bit grey needs OpenCV's conversion.
  const std::vector<uint8_t> depth = EncodePng(Pixels(8, 8, CV_16UC1, 5), DepthPngEncoding());
  EXPECT_FALSE(DecodeCommonPng(depth.data(), depth.size(), cv::IMREAD_COLOR));
  EXPECT_FALSE(DecodeCommonPng(depth.data(), depth.size(), cv::IMREAD_GRAYSCALE));
  EXPECT_TRUE(DecodeCommonPng(depth.data(), depth.size(), cv::IMREAD_ANYDEPTH));
}

TEST(PngReader, ReadsFilesAndGivesAnEmptyImageForAMissingOne) {
  testing::TempDir dir;
  const cv::Mat image = Pixels(12, 16, CV_16UC1, 9);
  WritePng(dir.path() / "d.png", image, DepthPngEncoding());
  EXPECT_TRUE(Same(ReadImageFile(dir.path() / "d.png", cv::IMREAD_UNCHANGED), image));
  EXPECT_TRUE(ReadImageFile(dir.path() / "missing.png", cv::IMREAD_UNCHANGED).empty());
}

// A header that claims far more pixels than its compressed data can hold (deflate expands at most
// about 1032 : 1) is left to OpenCV, and the reader checks that before it allocates the image's size
// (60000 x 60000 RGB would be 10.8 GB): the bound itself, then a file claiming that size.
TEST(PngReader, AHeaderClaimingMorePixelsThanItsDataCanHoldIsNotAllocated) {
  EXPECT_TRUE(png::DeflateCanExpandTo(300, 300 * 1032));
  EXPECT_FALSE(png::DeflateCanExpandTo(300, 300 * 1100 + 1025));
  // An all-zero 640x480 mask, the most compressible image doe writes, is within the bound.
  const std::vector<uint8_t> zeros = EncodePng(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), {PngFilter::kNone, 12});
  EXPECT_TRUE(DecodeCommonPng(zeros.data(), zeros.size(), cv::IMREAD_UNCHANGED));
  std::vector<uint8_t> png = EncodePng(Pixels(4, 4, CV_8UC3, 11), ColorPngEncoding());
  ASSERT_TRUE(DecodeCommonPng(png.data(), png.size(), cv::IMREAD_COLOR));
  for (int at : {16, 20}) png[at] = 0, png[at + 1] = 0, png[at + 2] = 0xEA, png[at + 3] = 0x60;  // 60000
  const uint32_t crc = libdeflate_crc32(0, &png[12], 17);  // over "IHDR" and its 13 bytes
  png[29] = static_cast<uint8_t>(crc >> 24), png[30] = static_cast<uint8_t>(crc >> 16);
  png[31] = static_cast<uint8_t>(crc >> 8), png[32] = static_cast<uint8_t>(crc);
  EXPECT_FALSE(DecodeCommonPng(png.data(), png.size(), cv::IMREAD_COLOR));
}

}  // namespace
}  // namespace doe
