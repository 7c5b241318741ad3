#include "core/association.h"

#include <algorithm>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

namespace doe {
namespace {

// associate.py literally: all candidate pairs, sorted by (difference, a, b), taken greedily.
std::vector<std::pair<double, double>> BruteForce(const std::vector<double>& first,
                                                  const std::vector<double>& second, double offset,
                                                  double max_difference) {
  std::vector<std::tuple<double, double, double>> candidates;
  for (double a : first)
    for (double b : second)
      if (std::abs(a - (b + offset)) < max_difference) candidates.emplace_back(std::abs(a - (b + offset)), a, b);
  std::sort(candidates.begin(), candidates.end());
  std::set<double> used_a, used_b;
  std::vector<std::pair<double, double>> matches;
  for (const auto& [d, a, b] : candidates) {
    if (used_a.count(a) || used_b.count(b)) continue;
    used_a.insert(a), used_b.insert(b);
    matches.emplace_back(a, b);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

std::vector<std::pair<double, double>> Values(const std::vector<Match>& m, const std::vector<double>& a,
                                              const std::vector<double>& b) {
  std::vector<std::pair<double, double>> out;
  for (const Match& x : m) out.emplace_back(a[x.first], b[x.second]);
  return out;
}

TEST(AssociateStamps, WindowIsStrict) {
  const std::vector<double> a = {10.0, 20.0};
  EXPECT_EQ(AssociateStamps(a, {10.0199}).size(), 1u);   // just below 0.02 s
  EXPECT_EQ(AssociateStamps(a, {10.0201}).size(), 0u);   // just above
  EXPECT_EQ(AssociateStamps(a, {9.9801}).size(), 1u);
  EXPECT_EQ(AssociateStamps(a, {9.9799}).size(), 0u);
  EXPECT_EQ(AssociateStamps({0.5}, {0.5 + 0.0199}).size(), 1u);
  EXPECT_EQ(AssociateStamps({0.5}, {0.5 + 0.0201}).size(), 0u);
}

TEST(AssociateStamps, EachStampUsedOnceGreedyBySmallestDifference) {
  // 1.005 is closer to 1.0 than 1.012 is; 1.012 may not take 1.0 again.
  const std::vector<double> a = {1.0}, b = {1.012, 1.005};
  const auto m = AssociateStamps(a, b);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].second, 1u);
  // Two first-list stamps compete for one second-list stamp: the closer one wins, the other is left out.
  const auto m2 = AssociateStamps({1.0, 1.01}, {1.008});
  ASSERT_EQ(m2.size(), 1u);
  EXPECT_EQ(m2[0].first, 1u);
}

TEST(AssociateStamps, TiesGoToTheSmallerFirstStamp) {
  const auto m = AssociateStamps({1.0, 1.02}, {1.01});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_DOUBLE_EQ((std::vector<double>{1.0, 1.02})[m[0].first], 1.0);
}

TEST(AssociateStamps, OffsetShiftsTheSecondList) {
  const auto m = AssociateStamps({100.0, 101.0}, {0.001, 1.0}, 100.0);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].first, 0u);
  EXPECT_EQ(m[0].second, 0u);
  EXPECT_TRUE(AssociateStamps({100.0}, {0.0}).empty());
}

TEST(AssociateStamps, GapsAndEmptyLists) {
  EXPECT_TRUE(AssociateStamps({}, {1.0}).empty());
  EXPECT_TRUE(AssociateStamps({1.0}, {}).empty());
  std::vector<double> a, b;
  for (int i = 0; i < 100; ++i) a.push_back(i / 30.0);
  for (int i = 0; i < 100; ++i)
    if (i < 40 || i >= 60) b.push_back(i / 30.0 + 0.001);
  EXPECT_EQ(AssociateStamps(a, b).size(), 80u);
}

TEST(AssociateStamps, UnsortedInputGivesTheSameMatches) {
  const std::vector<double> a = {3.0, 1.0, 2.0}, b = {2.001, 3.002, 0.999};
  const auto m = AssociateStamps(a, b);
  EXPECT_EQ(Values(m, a, b), (std::vector<std::pair<double, double>>{{1.0, 0.999}, {2.0, 2.001}, {3.0, 3.002}}));
}

// Property: equal to the tool's O(n^2) greedy on random streams, dense and sparse, with offsets,
// including duplicated values across the two lists.
TEST(AssociateStamps, EqualsBruteForceOnRandomStreams) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_real_distribution<double> jitter(-0.015, 0.015);
    const double rate_a = trial % 2 ? 30.0 : 100.0, rate_b = trial % 3 ? 30.0 : 57.0;
    std::vector<double> a, b;
    for (int i = 0; i < 150; ++i) a.push_back(1305031102.0 + i / rate_a + jitter(rng));
    for (int i = 0; i < 150; ++i)
      if (rng() % 5) b.push_back(1305031102.0 + i / rate_b + jitter(rng));
    if (trial % 7 == 0) b.push_back(a[10]);  // an exact duplicate value across lists
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    std::sort(b.begin(), b.end());
    b.erase(std::unique(b.begin(), b.end()), b.end());
    const double offset = trial % 4 == 0 ? 0.013 : 0.0;
    ASSERT_EQ(Values(AssociateStamps(a, b, offset), a, b), BruteForce(a, b, offset, 0.02)) << "trial " << trial;
  }
}

// evo.core.sync.matching_time_indices literally: for each stamp of the shorter list, numpy's argmin
// over all stamps of the longer one (offset added to those), kept if the difference is <= max_diff.
std::vector<Match> EvoBruteForce(const std::vector<double>& first, const std::vector<double>& second, double offset,
                                 double max_difference) {
  const bool second_longer = second.size() > first.size();
  const std::vector<double>& short_list = second_longer ? first : second;
  std::vector<double> long_list = second_longer ? second : first;
  for (double& t : long_list) t += second_longer ? offset : -offset;
  std::vector<Match> out;
  for (size_t s = 0; s < short_list.size(); ++s) {
    size_t best = 0;
    for (size_t k = 1; k < long_list.size(); ++k)
      if (std::abs(long_list[k] - short_list[s]) < std::abs(long_list[best] - short_list[s])) best = k;
    if (std::abs(long_list[best] - short_list[s]) <= max_difference)
      out.push_back(second_longer ? Match{s, best} : Match{best, s});
  }
  return out;
}

TEST(AssociateStampsEvo, ClosestOfTheLongerListWithinAnInclusiveWindow) {
  // The estimate (second) is shorter: each of its stamps takes the closest ground-truth stamp, which
  // may serve twice; the window is inclusive and 0.01 s by default.
  const std::vector<double> gt = {1.0, 1.01, 1.02, 1.03, 1.04}, est = {1.004, 1.0049, 1.03 + 0.01};
  const auto m = AssociateStampsEvo(gt, est);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].first, 0u);
  EXPECT_EQ(m[1].first, 0u);  // 1.0 again
  EXPECT_EQ(m[2].first, 4u);
  EXPECT_EQ(m[2].second, 2u);
  EXPECT_EQ(AssociateStampsEvo({1.0}, {1.0 + 0.0099}).size(), 1u);
  EXPECT_EQ(AssociateStampsEvo({1.0}, {1.0 + 0.0101}).size(), 0u);
  // Equally close: the first (smaller) stamp, as argmin.
  const auto tie = AssociateStampsEvo({1.0, 2.0, 3.0}, {1.5}, 0.0, 1.0);
  ASSERT_EQ(tie.size(), 1u);
  EXPECT_EQ(tie[0].first, 0u);
  EXPECT_TRUE(AssociateStampsEvo({}, {1.0}).empty());
}

TEST(AssociateStampsEvo, EqualsTheLiteralAlgorithmOnRandomStreams) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_real_distribution<double> jitter(-0.012, 0.012);
    std::vector<double> a, b;
    const int rate_a = trial % 2 ? 30 : 100, n = 20 + trial % 17;
    for (int i = 0; i < n * rate_a / 30; ++i) a.push_back(100.0 + i / static_cast<double>(rate_a) + jitter(rng) / 4);
    for (int i = 0; i < n; ++i)
      if (rng() % 5) b.push_back(100.0 + i / 30.0 + jitter(rng));
    std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
    const double offset = trial % 3 == 0 ? 0.004 : 0.0;
    const auto ours = AssociateStampsEvo(a, b, offset, 0.01), literal = EvoBruteForce(a, b, offset, 0.01);
    ASSERT_EQ(ours.size(), literal.size()) << trial;
    for (size_t k = 0; k < ours.size(); ++k) {
      EXPECT_EQ(ours[k].first, literal[k].first) << trial;
      EXPECT_EQ(ours[k].second, literal[k].second) << trial;
    }
  }
}

TEST(FindClosestIndex, MatchesLinearScanWithoutTies) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<double> v(1 + rng() % 50);
    for (double& x : v) x = u(rng);
    std::sort(v.begin(), v.end());
    const double t = u(rng) * 1.2 - 10.0;
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i)
      if (std::abs(v[i] - t) < std::abs(v[best] - t)) best = i;
    ASSERT_EQ(FindClosestIndex(v, t), best);
  }
}

TEST(FindClosestIndex, ExactHitAndEnds) {
  const std::vector<double> v = {0, 1, 2, 3, 4};
  EXPECT_EQ(FindClosestIndex(v, 3.0), 3u);
  EXPECT_EQ(FindClosestIndex(v, -5.0), 0u);
  EXPECT_EQ(FindClosestIndex(v, 99.0), 4u);
  // A tie: the tool's search visits index 2 first (middle of [0, 5)), then 3, and keeps 2.
  EXPECT_EQ(FindClosestIndex(v, 2.5), 2u);
}

}  // namespace
}  // namespace doe
