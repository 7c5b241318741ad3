#include "core/image.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/png_format.h"
#include "core/png_reader.h"
#include "core/text.h"

namespace doe {

cv::Mat1f DepthFromPngValues(const cv::Mat& values, double scale) {
  DOE_CHECK(values.type() == CV_16UC1, "depth PNG values must be CV_16UC1");
  cv::Mat1f depth;
  values.convertTo(depth, CV_32F, 1.0 / scale);
  return depth;
}

cv::Mat DepthToPngValues(const cv::Mat1f& depth, double scale) {
  cv::Mat values;
  DepthToPngValues(depth, scale, &values);
  return values;
}

namespace {

// std::round(v) without the libm call: round(v) is in [1, 65535] exactly for v in [0.5, 65535.5),
// where v - trunc(v) is exact, so it is trunc(v) + (fraction >= 0.5); everything else (<= 0, beyond
// the range, not finite: NaN fails the comparison) becomes 0.
inline uint16_t DepthUnits(float depth, double scale) {
  const double v = static_cast<double>(depth) * scale;
  if (!(v >= 0.5 && v < 65535.5)) return 0;
  const int i = static_cast<int>(v);
  return static_cast<uint16_t>(i + (v - static_cast<double>(i) >= 0.5 ? 1 : 0));
}

#if defined(__SSE2__)
// DepthUnits of two values at once, the same operations in the same double precision, so the same
// results: out-of-range lanes are zeroed before the truncation and stay 0. Two int32 in the low half.
inline __m128i DepthUnits2(__m128d v) {
  const __m128d ok = _mm_and_pd(_mm_cmpge_pd(v, _mm_set1_pd(0.5)), _mm_cmplt_pd(v, _mm_set1_pd(65535.5)));
  const __m128d c = _mm_and_pd(ok, v);
  const __m128i i = _mm_cvttpd_epi32(c);
  const __m128d up = _mm_cmpge_pd(_mm_sub_pd(c, _mm_cvtepi32_pd(i)), _mm_set1_pd(0.5));
  // The 64-bit all-ones lanes of `up` as two 32-bit -1s: i - (-1) rounds up.
  return _mm_sub_epi32(i, _mm_shuffle_epi32(_mm_castpd_si128(up), _MM_SHUFFLE(2, 0, 2, 0)));
}
#endif

}  // namespace

void DepthToPngValues(const cv::Mat1f& depth, double scale, cv::Mat* values) {
  values->create(depth.size(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* in = depth.ptr<float>(y);
    auto* out = values->ptr<uint16_t>(y);
    int x = 0;
#if defined(__SSE2__)
    // Four pixels per step (the scalar loop costs 3 % of a `doe render`). Values up to 65535 are
    // packed to 16 bits through the signed saturating pack, shifted by 32768 and back.
    const __m128d s = _mm_set1_pd(scale);
    const __m128i bias = _mm_set1_epi32(32768);
    for (; x + 4 <= depth.cols; x += 4) {
      const __m128 f = _mm_loadu_ps(in + x);
      const __m128i lo = DepthUnits2(_mm_mul_pd(_mm_cvtps_pd(f), s));
      const __m128i hi = DepthUnits2(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(f, f)), s));
      const __m128i four = _mm_sub_epi32(_mm_unpacklo_epi64(lo, hi), bias);
      const __m128i packed = _mm_xor_si128(_mm_packs_epi32(four, four), _mm_set1_epi16(static_cast<short>(0x8000)));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x), packed);
    }
#endif
    for (; x < depth.cols; ++x) out[x] = DepthUnits(in[x], scale);
  }
}

void CheckImageFile(const std::filesystem::path& path) {
  CheckFileSize(path, kMaxImageFileBytes, "an image");
  // PNG: 8-byte signature, then the IHDR chunk (length, "IHDR", width, height as big-endian uint32).
  unsigned char head[24] = {0};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  if (in.gcount() < 24 || std::memcmp(head, png::kSignature, 8) != 0 || std::memcmp(head + 12, "IHDR", 4) != 0) return;
  const uint32_t width = png::ReadBe32(head + 16), height = png::ReadBe32(head + 20);
  if (width == 0 || height == 0 || width > static_cast<uint32_t>(kMaxImageSide) ||
      height > static_cast<uint32_t>(kMaxImageSide))
    throw InputError(path.string() + ": the PNG header says " + std::to_string(width) + "x" + std::to_string(height) +
                     "; images up to " + std::to_string(kMaxImageSide) + " pixels per side are accepted");
}

namespace {

cv::Mat ReadImageOrThrow(const std::filesystem::path& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such image");
  CheckImageFile(path);
  cv::Mat image;
  try {
    image = ReadImageFile(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot decode image: " + e.what());
  }
  if (image.empty()) throw InputError(path.string() + ": cannot decode image (corrupt or not an image)");
  return image;
}

}  // namespace

cv::Mat ReadColorImage(const std::filesystem::path& path) {
  return ReadImageOrThrow(path, cv::IMREAD_COLOR);
}

cv::Mat1f ReadDepthImage(const std::filesystem::path& path, double scale) {
  const cv::Mat values = ReadImageOrThrow(path, cv::IMREAD_ANYDEPTH);
  if (values.type() != CV_16UC1)
    throw InputError(path.string() + ": depth image must be a 16-bit single-channel PNG");
  return DepthFromPngValues(values, scale);
}

void WriteImage(const std::filesystem::path& path, const cv::Mat& image, const std::vector<int>& params) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, params);
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot write image: " + e.what());
  }
  if (!ok) throw InputError(path.string() + ": cannot write image: " + WriteFailureReason(path));
}

void WriteDepthImage(const std::filesystem::path& path, const cv::Mat1f& depth, double scale,
                     const std::vector<int>& params) {
  WriteImage(path, DepthToPngValues(depth, scale), params);
}

}  // namespace doe
