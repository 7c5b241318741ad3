#include "filter/matcher.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>

#include "core/error.h"

namespace doe::filter {
namespace {

constexpr int kNoDistance = 1 << 20;

// The two nearest previous descriptors of one current descriptor.
struct Nearest {
  int best = kNoDistance, second = kNoDistance, best_j = -1;
};

// All pairs: nearest[i] for each current row, back_best/back_idx (nearest current row) for each previous
// row. Ties go to the lower index, as in cv::BFMatcher.
[[gnu::always_inline]] inline void ScanImpl(const cv::Mat& cur, const cv::Mat& prev,
                                            std::vector<Nearest>& nearest, std::vector<int>& back_best,
                                            std::vector<int>& back_idx) {
  for (int i = 0; i < cur.rows; ++i) {
    const std::uint64_t* q = cur.ptr<std::uint64_t>(i);
    Nearest n;
    for (int j = 0; j < prev.rows; ++j) {
      const std::uint64_t* t = prev.ptr<std::uint64_t>(j);
      const int d = std::popcount(q[0] ^ t[0]) + std::popcount(q[1] ^ t[1]) + std::popcount(q[2] ^ t[2]) +
                    std::popcount(q[3] ^ t[3]);
      if (d < n.best) {
        n.second = n.best;
        n.best = d;
        n.best_j = j;
      } else if (d < n.second) {
        n.second = d;
      }
      if (d < back_best[static_cast<size_t>(j)]) {
        back_best[static_cast<size_t>(j)] = d;
        back_idx[static_cast<size_t>(j)] = i;
      }
    }
    nearest[static_cast<size_t>(i)] = n;
  }
}

// The same compiled for the POPCNT instruction, used when the CPU has it (Debian's baseline does not).
[[gnu::target("popcnt")]] void ScanPopcnt(const cv::Mat& cur, const cv::Mat& prev,
                                          std::vector<Nearest>& nearest, std::vector<int>& back_best,
                                          std::vector<int>& back_idx) {
  ScanImpl(cur, prev, nearest, back_best, back_idx);
}
void ScanGeneric(const cv::Mat& cur, const cv::Mat& prev, std::vector<Nearest>& nearest,
                 std::vector<int>& back_best, std::vector<int>& back_idx) {
  ScanImpl(cur, prev, nearest, back_best, back_idx);
}

void CheckDescriptors(const Features& f, const char* which) {
  const cv::Mat& d = f.descriptors;
  if (d.type() != CV_8UC1 || d.cols != 32 || d.rows != static_cast<int>(f.keypoints.size())) {
    throw InputError(std::string("matching: ") + which +
                     " descriptors must be CV_8U with 32 columns and one row "
                     "per keypoint, got " +
                     std::to_string(d.rows) + " x " + std::to_string(d.cols) + " " +
                     cv::typeToString(d.type()) + " for " + std::to_string(f.keypoints.size()) +
                     " keypoints");
  }
}

}  // namespace

void MatchOptions::Check() const {
  if (!(std::isfinite(ratio) && ratio > 0.0 && ratio <= 1.0)) {
    std::ostringstream value;
    value << ratio;
    throw InputError("match option ratio = " + value.str() + ": must be in (0, 1]");
  }
  if (max_distance < 0 || max_distance > 256) {
    throw InputError("match option max_distance = " + std::to_string(max_distance) + ": must be in 0..256");
  }
}

std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options) {
  options.Check();
  if (previous.keypoints.empty() || current.keypoints.empty()) return {};
  CheckDescriptors(previous, "previous");
  CheckDescriptors(current, "current");

  // One brute-force pass over all pairs gives what cv::BFMatcher(NORM_HAMMING) would give from a kNN
  // (k = 2) match one way and a 1-NN match the other way, at half the cost: for each current
  // descriptor its two nearest previous ones, for each previous descriptor its nearest current one.
  // Ties go to the lower index, as in BFMatcher.
  const cv::Mat prev_d =
      previous.descriptors.isContinuous() ? previous.descriptors : previous.descriptors.clone();
  const cv::Mat cur_d =
      current.descriptors.isContinuous() ? current.descriptors : current.descriptors.clone();
  std::vector<Nearest> nearest(static_cast<size_t>(cur_d.rows));
  std::vector<int> back_best(static_cast<size_t>(prev_d.rows), kNoDistance);
  std::vector<int> back_idx(static_cast<size_t>(prev_d.rows), -1);
  static const bool has_popcnt = __builtin_cpu_supports("popcnt");
  if (has_popcnt) {
    ScanPopcnt(cur_d, prev_d, nearest, back_best, back_idx);
  } else {
    ScanGeneric(cur_d, prev_d, nearest, back_best, back_idx);
  }
  std::vector<cv::DMatch> matches;
  for (int i = 0; i < cur_d.rows; ++i) {
    const Nearest& n = nearest[static_cast<size_t>(i)];
    if (n.best > options.max_distance) continue;
    if (n.second != kNoDistance && options.ratio < 1.0 &&
        !(static_cast<double>(n.best) < options.ratio * static_cast<double>(n.second))) {
      continue;
    }
    matches.emplace_back(i, n.best_j, 0, static_cast<float>(n.best));
  }
  if (options.mutual) {
    std::erase_if(matches, [&](const cv::DMatch& m) {
      return back_idx[static_cast<size_t>(m.trainIdx)] != m.queryIdx;
    });
  }
  return matches;
}

}  // namespace doe::filter
