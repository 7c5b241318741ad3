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

// evo's default association window in seconds (evo_ape / evo_rpe --t_max_diff).
inline constexpr double kEvoMaxDifference = 0.01;

// Timestamp association as evo defines it (evo.core.sync.associate_trajectories): each stamp of the
// shorter list (`second`, the estimate, when both are as long) is paired with the closest stamp of the
// other (the first of equally close ones, as numpy's argmin) if that is at most max_difference away
// (<=); a stamp of the longer list may be paired more than once. `offset` is added to `second`'s stamps
// (subtracted from `first`'s when `first` is the longer list, as evo does). Both lists must be sorted.
// The result is in the shorter list's order.
std::vector<Match> AssociateStampsEvo(const std::vector<double>& first, const std::vector<double>& second,
                                      double offset = 0.0, double max_difference = kEvoMaxDifference);

// TUM evaluate_rpe.py's find_closest_index: a binary search over a sorted list that returns the
// index of the closest value, with the tool's exact tie-breaking (the first closer value visited by
// the search wins). `sorted` must be non-empty.
size_t FindClosestIndex(const std::vector<double>& sorted, double t);

}  // namespace doe
