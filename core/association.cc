#include "core/association.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace doe {

namespace {

struct Candidate {
  double difference;
  double a, b;
  size_t ia, ib;
};

std::vector<size_t> SortedOrder(const std::vector<double>& stamps) {
  std::vector<size_t> order(stamps.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return stamps[x] < stamps[y]; });
  return order;
}

}  // namespace

std::vector<Match> AssociateStamps(const std::vector<double>& first, const std::vector<double>& second,
                                   double offset, double max_difference) {
  std::vector<Match> matches;
  if (first.empty() || second.empty() || !(max_difference > 0)) return matches;

  const std::vector<size_t> order_b = SortedOrder(second);
  std::vector<double> sorted_b(order_b.size());
  for (size_t k = 0; k < order_b.size(); ++k) sorted_b[k] = second[order_b[k]];

  // Candidates: for each a, the b's within a window around a - offset, widened by a margin so that
  // rounding never hides a pair; the exact test is the tool's own expression.
  std::vector<Candidate> candidates;
  candidates.reserve(first.size() * 2);
  const double margin = 2.0 * max_difference;
  for (size_t ia = 0; ia < first.size(); ++ia) {
    const double a = first[ia];
    auto it = std::lower_bound(sorted_b.begin(), sorted_b.end(), a - offset - margin);
    for (; it != sorted_b.end() && *it <= a - offset + margin; ++it) {
      const double b = *it;
      const double difference = std::abs(a - (b + offset));
      if (difference < max_difference) {
        const size_t kb = static_cast<size_t>(it - sorted_b.begin());
        candidates.push_back({difference, a, b, ia, order_b[kb]});
      }
    }
  }

  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    if (x.difference != y.difference) return x.difference < y.difference;
    if (x.a != y.a) return x.a < y.a;
    if (x.b != y.b) return x.b < y.b;
    if (x.ia != y.ia) return x.ia < y.ia;
    return x.ib < y.ib;
  });

  std::vector<char> used_a(first.size(), 0), used_b(second.size(), 0);
  for (const Candidate& c : candidates) {
    if (used_a[c.ia] || used_b[c.ib]) continue;
    used_a[c.ia] = used_b[c.ib] = 1;
    matches.push_back({c.ia, c.ib});
  }
  std::sort(matches.begin(), matches.end(), [&](const Match& x, const Match& y) {
    if (first[x.first] != first[y.first]) return first[x.first] < first[y.first];
    return second[x.second] < second[y.second];
  });
  return matches;
}

std::vector<Match> AssociateStampsEvo(const std::vector<double>& first, const std::vector<double>& second,
                                      double offset, double max_difference) {
  DOE_CHECK(std::is_sorted(first.begin(), first.end()) && std::is_sorted(second.begin(), second.end()),
            "AssociateStampsEvo needs sorted stamps");
  std::vector<Match> matches;
  if (first.empty() || second.empty()) return matches;
  // evo: short = the shorter trajectory (the second when both are as long), long = the other, whose
  // stamps get the offset (+offset for the estimate, -offset for the ground truth).
  const bool second_longer = second.size() > first.size();
  const std::vector<double>& short_stamps = second_longer ? first : second;
  std::vector<double> long_stamps = second_longer ? second : first;
  const double long_offset = second_longer ? offset : -offset;
  for (double& t : long_stamps) t += long_offset;  // evo: stamps_2 += offset_2 (still sorted)
  const size_t n = long_stamps.size();
  for (size_t s = 0; s < short_stamps.size(); ++s) {
    const double t = short_stamps[s];
    auto difference = [&](size_t k) { return std::abs(long_stamps[k] - t); };
    // |long - t| falls, then rises along the sorted list: its minimum is next to t's insertion point;
    // of equal differences numpy's argmin takes the first.
    size_t k = static_cast<size_t>(std::lower_bound(long_stamps.begin(), long_stamps.end(), t) - long_stamps.begin());
    if (k == n || (k > 0 && difference(k - 1) <= difference(k))) k = k == n ? n - 1 : k - 1;
    while (k > 0 && difference(k - 1) == difference(k)) --k;
    if (!(difference(k) <= max_difference)) continue;
    matches.push_back(second_longer ? Match{s, k} : Match{k, s});
  }
  return matches;
}

size_t FindClosestIndex(const std::vector<double>& sorted, double t) {
  DOE_CHECK(!sorted.empty(), "FindClosestIndex needs a non-empty list");
  size_t begin = 0, end = sorted.size(), best = 0;
  double best_difference = std::abs(sorted[0] - t);
  while (begin < end) {
    const size_t middle = (begin + end) / 2;
    const double difference = std::abs(sorted[middle] - t);
    if (difference < best_difference) {
      best_difference = difference;
      best = middle;
    }
    if (sorted[middle] == t) return middle;
    if (sorted[middle] > t) end = middle;
    else begin = middle + 1;
  }
  return best;
}

}  // namespace doe
