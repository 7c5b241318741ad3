// Timestamp association as the TUM benchmark's associate.py defines it: every pair (a, b) with
// |a - (b + offset)| < max_difference is a candidate; candidates are taken greedily by smallest
// difference (ties: smaller a, then smaller b), each stamp used at most once; the result is sorted
// by a. This implementation is O(n log n) for streams of bounded density (the tool's is O(n^2)).
#pragma once

#include <cstddef>
#include <vector>

namespace doe {

// The TUM tools' default max_difference in seconds.
inline constexpr double kTumMaxDifference = 0.02;

struct Match {
  size_t first = 0;   // index into the first stamp list
  size_t second = 0;  // index into the second stamp list
};

// Stamps need not be sorted; each list should hold distinct values (as TUM's dictionaries do).
std::vector<Match> AssociateStamps(const std::vector<double>& first, const std::vector<double>& second,
                                   double offset = 0.0, double max_difference = kTumMaxDifference);

// TUM evaluate_rpe.py's find_closest_index: a binary search over a sorted list that returns the
// index of the closest value, with the tool's exact tie-breaking (the first closer value visited by
// the search wins). `sorted` must be non-empty.
size_t FindClosestIndex(const std::vector<double>& sorted, double t);

}  // namespace doe
