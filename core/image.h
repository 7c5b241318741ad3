// Image containers, bridging OpenCV. Colour is cv::Mat CV_8UC3 in OpenCV's BGR order; depth is a
// cv::Mat1f of z-depth in metres with 0 meaning "no measurement", as in TUM RGB-D. On disk, depth is
// a 16-bit PNG holding metres x scale (TUM: 5000, so one unit is 0.2 mm).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace doe {

// The TUM RGB-D depth scale: PNG value = metres * 5000.
inline constexpr double kTumDepthScale = 5000.0;

// One RGB-D frame as a tracker sees it.
struct RgbdFrame {
  double timestamp = 0.0;  // seconds, the colour image's stamp
  cv::Mat color;           // CV_8UC3, BGR
  cv::Mat1f depth;         // metres, 0 = no measurement; same size as color
};

// 16-bit PNG values to metres (0 stays 0).
cv::Mat1f DepthFromPngValues(const cv::Mat& values, double scale = kTumDepthScale);
// Metres to 16-bit PNG values, rounded to the nearest unit. Depth <= 0, not finite, or beyond the
// 16-bit range (65535 / scale metres, 13.1 m for TUM) becomes 0: no measurement, never a clamped lie.
cv::Mat DepthToPngValues(const cv::Mat1f& depth, double scale = kTumDepthScale);
// The same into `values`, whose buffer is reused when it has the size and type already.
void DepthToPngValues(const cv::Mat1f& depth, double scale, cv::Mat* values);

// Readers throw InputError naming the path for a missing, corrupt or wrongly typed image.
// Images wider or taller than this, or files above kMaxImageFileBytes, are refused before decoding
// (from the PNG header; OpenCV's own 2^30-pixel limit covers the other formats).
inline constexpr int kMaxImageSide = 16384;
inline constexpr uintmax_t kMaxImageFileBytes = uintmax_t{512} << 20;
// Throws InputError naming the file when it is too large to decode (see above).
void CheckImageFile(const std::filesystem::path& path);

cv::Mat ReadColorImage(const std::filesystem::path& path);
cv::Mat1f ReadDepthImage(const std::filesystem::path& path, double scale = kTumDepthScale);

// Writers throw InputError if the file cannot be written. WriteDepthImage stores metres * scale.
// `params` are OpenCV's imwrite flags (e.g. {cv::IMWRITE_PNG_COMPRESSION, 1}).
void WriteImage(const std::filesystem::path& path, const cv::Mat& image, const std::vector<int>& params = {});
void WriteDepthImage(const std::filesystem::path& path, const cv::Mat1f& depth,
                     double scale = kTumDepthScale, const std::vector<int>& params = {});

}  // namespace doe
