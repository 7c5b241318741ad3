// Uses the installed filter library: labels a planted moving point among static ones.
#include <cstdio>

#include "filter/dynamic_filter.h"

int main() {
  std::vector<cv::KeyPoint> previous, current;
  std::vector<cv::DMatch> matches;
  for (int i = 0; i < 60; ++i) {
    const float x = 20.f + 10.f * static_cast<float>(i % 10), y = 20.f + 15.f * static_cast<float>(i / 10);
    previous.emplace_back(x, y, 31.f);
    current.emplace_back(x + 3.f + 0.001f * x, i == 7 ? y + 9.f : y + 0.002f * y, 31.f);  // point 7 moves
    matches.emplace_back(i, i, 0.f);
  }
  doe::filter::FilterOptions options;
  options.variant = doe::filter::Variant::kGeometric;
  options.fixed_theta = 2.0;
  doe::filter::FilterInput input;
  input.current = &current;
  input.previous = &previous;
  input.matches = &matches;
  const doe::filter::FilterReport report = doe::filter::DynamicFilter(options).Run(input);
  std::printf("dynamic: %d, point 7 %s\n", report.dynamic_count,
              report.keypoints[7].label == doe::filter::Label::kDynamic ? "dynamic" : "static");
  return report.keypoints[7].label == doe::filter::Label::kDynamic ? 0 : 1;
}
