// PNG encoding for the dataset writer: each image kind with the scanline filter, DEFLATE library and
// level that gave the best time at no larger a file in tests/benchmarks/png_benchmark.cc (README,
// "Throughput"). The files are ordinary PNGs (one IDAT chunk, no interlacing) that every reader
// decodes to the same pixels as OpenCV's own encoder writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace doe {

// PNG scanline filters (PNG specification, section 9.2).
enum class PngFilter : uint8_t { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };

// The DEFLATE (zlib stream) compressor: libdeflate (levels 0 = stored to 12; 1-9 are zlib-like) or
// Intel's ISA-L igzip (levels 0-3, all compressing: igzip's 0 is its fastest, not stored). ISA-L
// picks its kernels for the CPU at run time; its bytes are the same for any thread count.
enum class PngDeflater : uint8_t { kLibdeflate = 0, kIsal = 1 };

struct PngEncoding {
  PngFilter filter = PngFilter::kUp;
  int level = 1;
  PngDeflater deflater = PngDeflater::kLibdeflate;

  void Check() const;  // throws InputError for a level outside the deflater's range
};

// The encodings the dataset writer uses, per image kind (measured; see png_benchmark.cc).
PngEncoding ColorPngEncoding();   // 8-bit BGR colour
PngEncoding DepthPngEncoding();   // 16-bit depth in TUM units
PngEncoding LabelPngEncoding();   // 16-bit instance ids
PngEncoding MaskPngEncoding();    // 8-bit 0/255 masks
// A zlib-style level 0-9 of a scene file's `output.png_compression` mapped onto `base`: 1 keeps the
// measured default, 0 stores (libdeflate's 0), higher levels compress harder (libdeflate's levels up
// to 12 in proportion, from its level 1 when `base` is on ISA-L).
PngEncoding WithCompression(PngEncoding base, int zlib_level);

// The PNG file of `image`: CV_8UC1 (grey), CV_8UC3 (BGR, stored as RGB) or CV_16UC1 (grey, big-endian
// as PNG stores it). Throws InputError for any other type or an empty image.
std::vector<uint8_t> EncodePng(const cv::Mat& image, const PngEncoding& encoding);

// EncodePng written to `path`; throws InputError naming the path if it cannot be written.
void WritePng(const std::filesystem::path& path, const cv::Mat& image, const PngEncoding& encoding);

}  // namespace doe
