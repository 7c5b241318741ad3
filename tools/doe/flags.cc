#include "tools/doe/flags.h"

#include <cstdio>

#include "core/error.h"

namespace doe::cli {

cv::Size ParseImageSize(const std::string& text, const std::string& what) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 ||
      w > 16384 || h > 16384)
    throw InputError(what + ": expected WIDTHxHEIGHT with each in [1, 16384], got '" + text + "'");
  return {w, h};
}

filter::DetectionSource DetectionSourceFromFlags(const std::string& detections_file, const std::string& detector) {
  if (!detections_file.empty() && !detector.empty())
    throw InputError("give either --detections FILE or --detector, not both");
  if (!detections_file.empty()) return filter::DetectionSource::kFile;
  if (detector == "hog") return filter::DetectionSource::kHog;
  if (detector == "none") return filter::DetectionSource::kNone;
  return filter::DetectionSource::kDataset;
}

std::string WithoutHelp() {
  return "doe+ ablation: parts switched off, comma-separated (" + filter::DoePlusPartNames() + ")";
}

void ApplyDoePlusWithout(const std::string& without, filter::FilterOptions& options) {
  if (without.empty()) return;
  if (options.variant != filter::Variant::kDoePlus)
    throw InputError(std::string("--without switches off parts of doe+; the variant is ") + filter::VariantName(options.variant));
  filter::SwitchOffDoePlusParts(without, options);
}

}  // namespace doe::cli
