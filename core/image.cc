#include "core/image.h"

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
  cv::Mat values(depth.size(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* in = depth.ptr<float>(y);
    auto* out = values.ptr<uint16_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      // std::round(v) without the libm call (2.6 % of a `doe render`): round(v) is in [1, 65535] exactly
      // for v in [0.5, 65535.5), where v - trunc(v) is exact, so it is trunc(v) + (fraction >= 0.5);
      // everything else (<= 0, beyond the range, not finite: NaN fails the comparison) becomes 0.
      const double v = static_cast<double>(in[x]) * scale;
      if (v >= 0.5 && v < 65535.5) {
        const int i = static_cast<int>(v);
        out[x] = static_cast<uint16_t>(i + (v - static_cast<double>(i) >= 0.5 ? 1 : 0));
      } else {
        out[x] = 0;
      }
    }
  }
  return values;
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
