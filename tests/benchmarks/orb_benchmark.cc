// The cost of the filter's front end on one core: ORB extraction at 640x480 with 1000 features (ours and
// OpenCV's plain ORB for reference) and matching 1000 x 1000 features. Run: build/bin/doe_bench_orb
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "filter/matcher.h"
#include "filter/orb_extractor.h"

namespace doe::filter {
namespace {

// Blurred noise with rectangles, circles and text, 640x480: a textured office-like frame.
cv::Mat TexturedImage(unsigned seed, cv::Point offset = {0, 0}) {
  cv::RNG rng(seed);
  cv::Mat noise(520, 680, CV_8U);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat img;
  cv::GaussianBlur(noise, img, cv::Size(0, 0), 1.5);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  for (int i = 0; i < 60; ++i) {
    const cv::Point a(rng.uniform(0, img.cols), rng.uniform(0, img.rows));
    cv::rectangle(img, a, a + cv::Point(rng.uniform(8, 60), rng.uniform(8, 60)),
                  cv::Scalar(rng.uniform(0, 256)), cv::FILLED);
    cv::putText(img, "doe " + std::to_string(i),
                cv::Point(rng.uniform(0, img.cols), rng.uniform(0, img.rows)), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(rng.uniform(0, 256)), 2);
  }
  return img(cv::Rect(cv::Point(20, 20) - offset, cv::Size(640, 480))).clone();
}

void BM_OrbExtract(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat img = TexturedImage(1);
  const OrbExtractor orb;
  size_t n = 0;
  for (auto _ : state) {
    const Features f = orb.Extract(img);
    n = f.keypoints.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["features"] = static_cast<double>(n);
}
BENCHMARK(BM_OrbExtract)->Unit(benchmark::kMillisecond);

// Reference: OpenCV's own ORB detectAndCompute with 1000 features (REFERENCE.md: 7.8 ms).
void BM_OpenCvOrb(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat img = TexturedImage(1);
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    orb->detectAndCompute(img, cv::noArray(), kps, desc);
    benchmark::DoNotOptimize(desc.data);
  }
}
BENCHMARK(BM_OpenCvOrb)->Unit(benchmark::kMillisecond);

// Arg: the Hamming kernel (0 = what MatchFeatures uses, 1 = scalar, 2 = AVX-512).
void BM_MatchFeatures(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto kernel = static_cast<MatchKernel>(state.range(0));
  if (!MatchKernelAvailable(kernel)) {
    state.SkipWithError("this CPU lacks the kernel");
    return;
  }
  const OrbExtractor orb;
  const Features previous = orb.Extract(TexturedImage(1)), current = orb.Extract(TexturedImage(1, {7, 3}));
  size_t n = 0;
  for (auto _ : state) {
    const std::vector<cv::DMatch> matches = MatchFeatures(previous, current, {}, kernel);
    n = matches.size();
    benchmark::DoNotOptimize(matches.data());
  }
  state.counters["previous"] = static_cast<double>(previous.keypoints.size());
  state.counters["current"] = static_cast<double>(current.keypoints.size());
  state.counters["matches"] = static_cast<double>(n);
  state.SetLabel(kernel == MatchKernel::kAuto ? "auto" : kernel == MatchKernel::kScalar ? "scalar" : "avx512");
}
BENCHMARK(BM_MatchFeatures)
    ->Arg(static_cast<int>(MatchKernel::kAuto))
    ->Arg(static_cast<int>(MatchKernel::kScalar))
    ->Arg(static_cast<int>(MatchKernel::kAvx512))
    ->Unit(benchmark::kMillisecond);

// One frame of the front end: extract the current frame and match it against the previous one.
void BM_ExtractAndMatch(benchmark::State& state) {
  cv::setNumThreads(1);
  const OrbExtractor orb;
  const Features previous = orb.Extract(TexturedImage(1));
  const cv::Mat img = TexturedImage(1, {7, 3});
  for (auto _ : state) {
    const Features current = orb.Extract(img);
    benchmark::DoNotOptimize(MatchFeatures(previous, current).data());
  }
}
BENCHMARK(BM_ExtractAndMatch)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doe::filter

BENCHMARK_MAIN();
