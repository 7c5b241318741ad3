#include "core/png_writer.h"

#if defined(__x86_64__)
#include <cpuid.h>
#endif

#include <fstream>
#include <iterator>
#include <random>
#include <thread>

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

std::string FileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(cv::Mat(a != b).reshape(1)) == 0;
}

// Every filter, deflater and level on every kind and on sizes whose rows are shorter than a pixel's
// filter distance: libpng (through OpenCV) decodes exactly the pixels that were encoded.
TEST(PngWriter, LibpngDecodesEveryFilterAndLevelToTheSamePixels) {
  const std::vector<cv::Size> sizes = {{1, 1}, {2, 3}, {31, 17}, {64, 48}};
  const std::vector<std::pair<PngDeflater, int>> deflaters = {
      {PngDeflater::kLibdeflate, 0}, {PngDeflater::kLibdeflate, 1}, {PngDeflater::kLibdeflate, 2},
      {PngDeflater::kLibdeflate, 6}, {PngDeflater::kLibdeflate, 12}, {PngDeflater::kIsal, 0},
      {PngDeflater::kIsal, 1},       {PngDeflater::kIsal, 2},       {PngDeflater::kIsal, 3}};
  uint32_t seed = 1;
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1})
    for (const cv::Size& size : sizes)
      for (int filter = 0; filter <= 4; ++filter)
        for (const auto& [deflater, level] : deflaters) {
          const cv::Mat image = Pixels(size.height, size.width, type, seed++);
          const std::vector<uint8_t> png = EncodePng(image, {static_cast<PngFilter>(filter), level, deflater});
          const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
          ASSERT_TRUE(SamePixels(decoded, image)) << "type " << type << " " << size << " filter " << filter
                                                  << " deflater " << static_cast<int>(deflater) << " level " << level;
        }
}

// EncodePng called with the stack below this frame first filled with `pattern` (what an earlier call
// chain left there): an encoder that reads memory it did not set gives other bytes.
__attribute__((noinline)) std::vector<uint8_t> EncodeOnDirtyStack(const cv::Mat& image, const PngEncoding& e,
                                                                   uint16_t pattern) {
  [&]() __attribute__((noinline)) {
    volatile uint16_t junk[128 * 1024];
    for (size_t i = 0; i < sizeof(junk) / sizeof(junk[0]); ++i) junk[i] = pattern;
  }();
  return EncodePng(image, e);
}

// An image's bytes do not depend on what the same thread encoded before (the deflaters keep working
// buffers per thread: nothing of an earlier image may leak into a later one's matches).
TEST(PngWriter, BytesDoNotDependOnTheImagesEncodedBefore) {
  for (const PngEncoding& e : {ColorPngEncoding(), DepthPngEncoding(), LabelPngEncoding(), MaskPngEncoding(),
                               PngEncoding{PngFilter::kUp, 3, PngDeflater::kIsal},
                               PngEncoding{PngFilter::kUp, 6, PngDeflater::kLibdeflate}}) {
    const int type = CV_8UC3;
    const cv::Mat a = Pixels(120, 160, type, 11), b = Pixels(120, 160, type, 12);
    const std::vector<uint8_t> first = EncodePng(a, e);
    for (int k = 0; k < 3; ++k) EncodePng(k % 2 ? b : cv::Mat(b.t()).clone(), e);
    EXPECT_EQ(EncodePng(a, e), first) << static_cast<int>(e.deflater) << " level " << e.level;
    // After larger images of other kinds (the writer's buffers are then longer than this image).
    testing::TempDir dir;
    WritePng(dir.path() / "first.png", a, e);
    for (int k = 0; k < 3; ++k) {
      WritePng(dir.path() / "big.png", Pixels(480, 640, CV_8UC3, 20 + k), ColorPngEncoding());
      WritePng(dir.path() / "big16.png", Pixels(480, 640, CV_16UC1, 30 + k), DepthPngEncoding());
      WritePng(dir.path() / "again.png", a, e);
      EXPECT_EQ(FileBytes(dir.path() / "again.png"), FileBytes(dir.path() / "first.png"))
          << static_cast<int>(e.deflater) << " level " << e.level << " round " << k;
    }
    // Nor on what the stack held (ISA-L reads fields of its stream that its init leaves as they were).
    for (uint16_t pattern : {0, 9, 12, 0xffff})
      EXPECT_EQ(EncodeOnDirtyStack(a, e, pattern), first) << static_cast<int>(e.deflater) << " level " << e.level;
    // And on a fresh thread, with fresh buffers.
    std::vector<uint8_t> fresh;
    std::thread([&] { fresh = EncodePng(a, e); }).join();
    EXPECT_EQ(fresh, first) << static_cast<int>(e.deflater) << " level " << e.level;
  }
}

#if defined(__x86_64__)
// XINUSE (xgetbv with ecx = 1): which parts of the register state are not in their initial state.
// Bit 2: the upper halves of ymm0-15; bit 6: those of zmm0-15. Both make later SSE code slow.
bool XinuseReadable() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  return __get_cpuid_count(0xD, 1, &a, &b, &c, &d) && (a & 4u) != 0;
}
uint64_t Xinuse() {
  uint32_t lo = 0, hi = 0;
  asm volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(1));
  return (static_cast<uint64_t>(hi) << 32) | lo;
}

// ISA-L's AVX-512 kernels return with the upper vector halves dirty, and every SSE instruction on the
// thread then pays for merging them (the renderer ran slower on a thread that had encoded a PNG).
// The writer leaves them clean.
TEST(PngWriter, LeavesTheUpperVectorRegistersClean) {
  if (!XinuseReadable()) GTEST_SKIP() << "this CPU does not report XINUSE";
  const cv::Mat colour = Pixels(480, 640, CV_8UC3, 5), depth = Pixels(480, 640, CV_16UC1, 6);
  for (const PngEncoding& e : {ColorPngEncoding(), DepthPngEncoding(), PngEncoding{PngFilter::kUp, 3, PngDeflater::kIsal}}) {
    const std::vector<uint8_t> png = EncodePng(colour, e);
    const uint64_t state = Xinuse();
    EXPECT_EQ(state & 0x44u, 0u) << "XINUSE " << std::hex << state << " after an ISA-L level " << e.level;
    EXPECT_FALSE(png.empty());
  }
  EncodePng(depth, DepthPngEncoding());
  const uint64_t state = Xinuse();
  EXPECT_EQ(state & 0x44u, 0u) << "XINUSE " << std::hex << state << " after a depth image";
}
#endif

// Incompressible pixels (uniform noise) still fit: both deflaters fall back to stored blocks within
// the writer's bound, and the file decodes to the pixels.
TEST(PngWriter, IncompressibleImagesFitAndDecode) {
  std::mt19937 rng(7);
  cv::Mat noise(480, 640, CV_8UC3);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols * 3; ++x) noise.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(rng());
  for (const PngEncoding& e : {PngEncoding{PngFilter::kNone, 1, PngDeflater::kIsal},
                               PngEncoding{PngFilter::kNone, 3, PngDeflater::kIsal},
                               PngEncoding{PngFilter::kNone, 1, PngDeflater::kLibdeflate}}) {
    const std::vector<uint8_t> png = EncodePng(noise, e);
    EXPECT_TRUE(SamePixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), noise)) << static_cast<int>(e.deflater);
    EXPECT_LT(png.size(), noise.total() * 3 + 1024) << static_cast<int>(e.deflater);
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
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), {PngFilter::kUp, 4, PngDeflater::kIsal}), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), {PngFilter::kUp, -1, PngDeflater::kIsal}), InputError);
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
  // The defaults on ISA-L: 1 keeps them; 0 stores and 2-9 compress harder, both on libdeflate.
  const PngEncoding isal{PngFilter::kSub, 1, PngDeflater::kIsal};
  EXPECT_EQ(WithCompression(isal, 1).deflater, PngDeflater::kIsal);
  EXPECT_EQ(WithCompression(isal, 1).level, 1);
  EXPECT_EQ(WithCompression(isal, 0).deflater, PngDeflater::kLibdeflate);
  EXPECT_EQ(WithCompression(isal, 0).level, 0);
  EXPECT_EQ(WithCompression(isal, 2).deflater, PngDeflater::kLibdeflate);
  EXPECT_EQ(WithCompression(isal, 9).level, 12);
  EXPECT_EQ(WithCompression(isal, 9).filter, PngFilter::kSub);
}

}  // namespace
}  // namespace doe
