// PNG decoding for the frames doe reads in bulk (colour, depth, masks), on libdeflate: the common
// PNGs - 8-bit RGB, 8- or 16-bit grey, not interlaced, no palette or transparency - are decoded here,
// 2-3 times faster than libpng with zlib (tests/benchmarks/png_benchmark.cc, README "Throughput");
// every other PNG, every other format and every file that is not quite right (a bad CRC, truncated
// data, an unknown filter) goes to OpenCV's cv::imdecode, so that what is read and which files are
// refused, with OpenCV's message, do not change.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace doe {

// The pixels of a PNG as cv::imdecode(bytes, flags) gives them (flags: cv::IMREAD_COLOR,
// IMREAD_ANYDEPTH, IMREAD_UNCHANGED or IMREAD_GRAYSCALE), or nullopt when this decoder leaves the
// file to OpenCV (see above).
std::optional<cv::Mat> DecodeCommonPng(const uint8_t* data, size_t size, int flags);

// cv::imdecode's result for the bytes, through DecodeCommonPng where it applies: an empty Mat when the
// bytes are not a decodable image.
cv::Mat DecodeImage(const std::vector<uint8_t>& bytes, int flags);

// cv::imread's result for the file (an empty Mat when it is missing, unreadable or not an image).
cv::Mat ReadImageFile(const std::filesystem::path& path, int flags);

}  // namespace doe
