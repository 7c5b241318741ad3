// doe's PNG reader (DecodeCommonPng, core/png_reader.h), differentially against OpenCV: for every read
// flag, whatever doe decodes, OpenCV's cv::imdecode decodes too, to the same pixels (doe leaves
// everything it does not decode to OpenCV, so agreement where it does decode is the whole contract).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/png_reader.h"
#include "tests/fuzz/fuzz_common.h"

namespace {
constexpr const char* kTarget = "png";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 20)) return 0;
  const std::vector<uint8_t> bytes(data, data + size);
  for (int flags : {cv::IMREAD_COLOR, cv::IMREAD_ANYDEPTH, cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE}) {
    const std::optional<cv::Mat> ours = doe::DecodeCommonPng(data, size, flags);
    if (!ours) continue;
    cv::Mat theirs;
    try {
      theirs = cv::imdecode(bytes, flags);
    } catch (const cv::Exception&) {
    }
    const std::string what = "flags " + std::to_string(flags);
    DOE_FUZZ_EXPECT(!theirs.empty(), what + ": OpenCV refuses what doe decoded");
    DOE_FUZZ_EXPECT(theirs.size() == ours->size() && theirs.type() == ours->type(), what + ": size or type");
    DOE_FUZZ_EXPECT(cv::countNonZero(cv::Mat(theirs != *ours).reshape(1)) == 0, what + ": pixels");
  }
  return 0;
}
