// Matching ORB features between consecutive frames: brute-force Hamming nearest neighbours with
// Lowe's ratio test, a mutual (cross) check and a distance limit.
#pragma once

#include <opencv2/core/types.hpp>
#include <vector>

#include "filter/orb_extractor.h"

namespace doe::filter {

struct MatchOptions {
  // Lowe's ratio: the best distance must be < ratio * the second best (0 < ratio <= 1; 1 disables it).
  double ratio = 0.8;
  // Largest accepted Hamming distance between two 256-bit descriptors (0..256).
  int max_distance = 64;
  // Keep a match only if the current keypoint is also the best match of the previous one.
  bool mutual = true;

  // Throws InputError naming the field and its value when an option is out of range.
  void Check() const;
};

// Matches `current` against `previous`. Each DMatch has queryIdx = index into current.keypoints,
// trainIdx = index into previous.keypoints, distance = Hamming distance, imgIdx = 0. At most one match
// per current keypoint; the result is sorted by queryIdx and deterministic (ties go to the lower
// index). When `previous` holds one feature the ratio test is skipped. Empty inputs give an empty
// result; descriptors that are not CV_8U x 32 with one row per keypoint are an InputError.
std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options = {});

// The all-pairs Hamming scan behind MatchFeatures, for tests and benchmarks: kScalar compares one pair
// at a time (with POPCNT where the CPU has it), kAvx512 eight at a time (AVX-512 with VPOPCNTQ); both
// give identical matches. kAuto, what MatchFeatures uses, is the fastest the CPU has.
enum class MatchKernel { kAuto, kScalar, kAvx512 };
bool MatchKernelAvailable(MatchKernel kernel);
// MatchFeatures with a chosen kernel; InputError if the CPU lacks it.
std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options, MatchKernel kernel);

}  // namespace doe::filter
