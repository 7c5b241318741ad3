// Flag values several `doe` commands share, parsed in one place so that they mean and say the same.
#pragma once

#include <string>

#include <opencv2/core/types.hpp>

#include "filter/dynamic_filter.h"
#include "filter/frame_inputs.h"

namespace doe::cli {

// "WIDTHxHEIGHT", each in [1, 16384]; InputError "<what>: expected WIDTHxHEIGHT ..., got '<text>'".
cv::Size ParseImageSize(const std::string& text, const std::string& what);

// Where boxes come from, from --detections FILE and --detector hog|none|sim (both empty: the dataset's
// own detections); InputError when both are given.
filter::DetectionSource DetectionSourceFromFlags(const std::string& detections_file, const std::string& detector);

// --without PARTS (doe+ only): switches those parts of doe+ off in `options`; InputError for another
// variant or an unknown part. Empty: nothing.
void ApplyDoePlusWithout(const std::string& without, filter::FilterOptions& options);

// The --without option's help text.
std::string WithoutHelp();

}  // namespace doe::cli
