#include "filter/matcher.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <immintrin.h>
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

// The same scan on AVX-512 (with its VPOPCNTQ), eight previous descriptors at a time: the previous
// descriptors are transposed into four planes (plane k holds 64-bit word k of every descriptor), so one
// register holds word k of eight of them. Each of the eight lanes keeps, for the current descriptor, the
// best and second-best distance over the previous rows j = lane (mod 8) and the lowest j reaching the
// best; the lanes are merged at the end of the row. The result is the scalar scan's exactly:
// - the best is the smallest lane best, the lowest j among lanes that reach it (each lane's j is the
//   lowest of its own);
// - the second best of the row is the smaller of that lane's second best and the other lanes' bests
//   (the multiset's second smallest, as the scalar update `d < best ? (second = best, best = d) :
//   d < second ? second = d` keeps it; per lane it is second = min(second, max(best, d)));
// - back_best / back_idx are updated for eight previous rows at once, current rows in increasing
//   order with a strict comparison, so the lowest current index wins ties as before.
// Rows past the end of the last block are masked out and never win.
// GCC 12's AVX-512 min/max intrinsics pass _mm512_undefined_epi32() as their unused merge source, which
// -Wmaybe-uninitialized reports; nothing here reads it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
[[gnu::target("avx512f,avx512vpopcntdq")]] void ScanAvx512(const cv::Mat& cur, const cv::Mat& prev,
                                                          std::vector<Nearest>& nearest,
                                                          std::vector<int>& back_best,
                                                          std::vector<int>& back_idx) {
  const size_t n_prev = static_cast<size_t>(prev.rows);
  const size_t blocks = (n_prev + 7) / 8, padded = blocks * 8;
  thread_local std::vector<std::uint64_t> planes, back_d, back_i;
  planes.assign(4 * padded, 0);
  back_d.assign(padded, static_cast<std::uint64_t>(kNoDistance));
  back_i.assign(padded, static_cast<std::uint64_t>(-1));
  for (size_t j = 0; j < n_prev; ++j) {
    const std::uint64_t* t = prev.ptr<std::uint64_t>(static_cast<int>(j));
    for (size_t k = 0; k < 4; ++k) planes[k * padded + j] = t[k];
  }
  const __m512i no_distance = _mm512_set1_epi64(kNoDistance);
  const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  const __mmask8 last_valid =
      static_cast<__mmask8>(n_prev % 8 == 0 ? 0xFF : (1u << (n_prev % 8)) - 1u);
  for (int i = 0; i < cur.rows; ++i) {
    const std::uint64_t* q = cur.ptr<std::uint64_t>(i);
    const __m512i q0 = _mm512_set1_epi64(static_cast<long long>(q[0]));
    const __m512i q1 = _mm512_set1_epi64(static_cast<long long>(q[1]));
    const __m512i q2 = _mm512_set1_epi64(static_cast<long long>(q[2]));
    const __m512i q3 = _mm512_set1_epi64(static_cast<long long>(q[3]));
    const __m512i row = _mm512_set1_epi64(i);
    __m512i best = no_distance, second = no_distance, best_j = _mm512_set1_epi64(-1);
    for (size_t b = 0; b < blocks; ++b) {
      const size_t j0 = b * 8;
      const __mmask8 valid = b + 1 == blocks ? last_valid : static_cast<__mmask8>(0xFF);
      const std::uint64_t* p = planes.data() + j0;
      __m512i d = _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(p), q0));
      d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(p + padded), q1)));
      d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(p + 2 * padded), q2)));
      d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(p + 3 * padded), q3)));
      d = _mm512_mask_blend_epi64(valid, no_distance, d);
      const __mmask8 better = _mm512_cmplt_epu64_mask(d, best);
      second = _mm512_min_epu64(second, _mm512_max_epu64(best, d));
      best = _mm512_min_epu64(best, d);
      best_j = _mm512_mask_blend_epi64(better, best_j, _mm512_add_epi64(lane, _mm512_set1_epi64(static_cast<long long>(j0))));
      const __m512i bd = _mm512_loadu_si512(back_d.data() + j0);
      const __mmask8 closer = _mm512_cmplt_epu64_mask(d, bd);
      _mm512_storeu_si512(back_d.data() + j0, _mm512_min_epu64(bd, d));
      _mm512_mask_storeu_epi64(back_i.data() + j0, closer, row);
    }
    alignas(64) std::uint64_t lb[8], ls[8], lj[8];
    _mm512_store_si512(lb, best);
    _mm512_store_si512(ls, second);
    _mm512_store_si512(lj, best_j);
    int l_best = 0;
    for (int l = 1; l < 8; ++l) {
      if (lb[l] < lb[l_best] || (lb[l] == lb[l_best] && lj[l] < lj[l_best])) l_best = l;
    }
    Nearest n;
    std::uint64_t s = ls[l_best];
    for (int l = 0; l < 8; ++l) {
      if (l != l_best) s = std::min(s, lb[l]);
    }
    n.best = static_cast<int>(lb[l_best]);
    n.second = static_cast<int>(s);
    n.best_j = n.best == kNoDistance ? -1 : static_cast<int>(lj[l_best]);
    nearest[static_cast<size_t>(i)] = n;
  }
  for (size_t j = 0; j < n_prev; ++j) {
    back_best[j] = static_cast<int>(back_d[j]);
    back_idx[j] = back_d[j] == static_cast<std::uint64_t>(kNoDistance) ? -1 : static_cast<int>(back_i[j]);
  }
}
#pragma GCC diagnostic pop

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

bool MatchKernelAvailable(MatchKernel kernel) {
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq");
  switch (kernel) {
    case MatchKernel::kAuto:
    case MatchKernel::kScalar:
      return true;
    case MatchKernel::kAvx512:
      return avx512;
  }
  return false;
}

std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options) {
  return MatchFeatures(previous, current, options, MatchKernel::kAuto);
}

std::vector<cv::DMatch> MatchFeatures(const Features& previous, const Features& current,
                                      const MatchOptions& options, MatchKernel kernel) {
  options.Check();
  if (!MatchKernelAvailable(kernel)) throw InputError("matching: this CPU has no AVX-512 VPOPCNTQ");
  if (kernel == MatchKernel::kAuto) {
    kernel = MatchKernelAvailable(MatchKernel::kAvx512) ? MatchKernel::kAvx512 : MatchKernel::kScalar;
  }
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
  if (kernel == MatchKernel::kAvx512) {
    ScanAvx512(cur_d, prev_d, nearest, back_best, back_idx);
  } else if (has_popcnt) {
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
