#include "core/metrics.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

Trajectory Transformed(const Trajectory& t, const Pose& left, double scale = 1.0) {
  Trajectory out;
  for (size_t i = 0; i < t.size(); ++i) {
    Pose p = left * t.poses[i];
    p.translation() = left.linear() * (scale * t.poses[i].translation()) + left.translation();
    out.Add(t.stamps[i], p);
  }
  return out;
}

TEST(ErrorStats, MatchNumpyDefinitions) {
  const ErrorStats s = ErrorStats::Of({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // ddof = 0
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(ErrorStats::Of({5, 1, 3}).median, 3);
}

TEST(Percentile, LinearInterpolationBetweenClosestRanks) {
  const std::vector<double> v = {4, 1, 3, 2};  // unsorted on purpose
  EXPECT_EQ(Percentile(v, 0.0), 1);
  EXPECT_EQ(Percentile(v, 1.0), 4);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 2.5);  // numpy.percentile([1, 2, 3, 4], 50)
  EXPECT_DOUBLE_EQ(Percentile(v, 0.9), 3.7);  // h = 0.9 * 3 = 2.7: 0.3 * 3 + 0.7 * 4
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4, 5}, 0.9), 4.6);
  EXPECT_EQ(Percentile({0.125}, 0.9), 0.125);
  EXPECT_EQ(Percentile({2, 2, 2}, 0.37), 2);
}

// Property: any rigid motion of the whole estimate is removed by the SE(3) alignment.
TEST(Ate, RandomRigidMotionGivesZeroError) {
  std::mt19937 rng(7);
  const Trajectory gt = testing::SmoothTrajectory(600);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose motion = testing::RandomPose(rng, 100.0);
    const AteResult r = ComputeAte(gt, Transformed(gt, motion));
    ASSERT_EQ(r.matches.size(), gt.size());
    EXPECT_LT(r.stats.rmse, 1e-9) << "trial " << trial;
    EXPECT_LT(r.stats.max, 1e-9);
    EXPECT_TRUE((r.gt_from_estimate * motion).isApprox(Pose::Identity(), 1e-9));
  }
}

TEST(Ate, PlantedNoiseGivesExpectedRmse) {
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Trajectory gt = testing::SmoothTrajectory(6000);
  Trajectory est = Transformed(gt, testing::RandomPose(rng));
  for (auto& p : est.poses) p.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const AteResult r = ComputeAte(gt, est);
  // E|n|^2 = 3 sigma^2; the 6 aligned degrees of freedom absorb a negligible share at n = 6000.
  EXPECT_NEAR(r.stats.rmse, 0.01 * std::sqrt(3.0), 0.01 * std::sqrt(3.0) * 0.03);
}

TEST(Ate, Sim3RecoversPlantedScale) {
  std::mt19937 rng(9);
  const Trajectory gt = testing::SmoothTrajectory(300);
  for (double scale : {0.25, 1.0, 3.7}) {
    const Trajectory est = Transformed(gt, testing::RandomPose(rng), scale);
    AteOptions options;
    options.alignment = Alignment::kSim3;
    const AteResult r = ComputeAte(gt, est, options);
    EXPECT_NEAR(r.scale, 1.0 / scale, 1e-9);
    EXPECT_LT(r.stats.rmse, 1e-9);
    // SE(3) cannot absorb a scale change.
    if (scale != 1.0) {
      EXPECT_GT(ComputeAte(gt, est).stats.rmse, 1e-3);
    }
  }
}

TEST(Ate, NoAlignmentHandComputed) {
  const Trajectory gt = testing::SmoothTrajectory(10);
  Trajectory est = gt;
  for (auto& p : est.poses) p.translation() += Eigen::Vector3d(0.1, 0, 0);
  AteOptions none;
  none.alignment = Alignment::kNone;
  const AteResult r = ComputeAte(gt, est, none);
  EXPECT_NEAR(r.stats.rmse, 0.1, 1e-12);
  EXPECT_NEAR(r.stats.std, 0.0, 1e-12);
  EXPECT_LT(ComputeAte(gt, est).stats.rmse, 1e-12);  // a pure shift aligns away
}

TEST(Ate, UsesOnlyAssociatedPairs) {
  const Trajectory gt = testing::SmoothTrajectory(100);
  Trajectory est;
  for (size_t i = 0; i < gt.size(); i += 2) est.Add(gt.stamps[i] + 0.019, gt.poses[i]);
  EXPECT_EQ(ComputeAte(gt, est).matches.size(), 50u);
  Trajectory late;
  for (size_t i = 0; i < gt.size(); ++i) late.Add(gt.stamps[i] + 0.021, gt.poses[i]);
  // Shifted by more than 0.02 s each estimate stamp is still within 0.02 s of the next gt stamp
  // at 30 Hz (0.0333 - 0.021 = 0.0123), so all but the last associate.
  EXPECT_EQ(ComputeAte(gt, late).matches.size(), 99u);
}

TEST(Ate, NoOverlapIsAClearError) {
  const Trajectory gt = testing::SmoothTrajectory(100, 30.0, 0.0);
  const Trajectory est = testing::SmoothTrajectory(100, 30.0, 500.0);
  try {
    ComputeAte(gt, est);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no estimated timestamp lies within"));
  }
  AteOptions shifted;
  shifted.offset = -500.0;
  EXPECT_LT(ComputeAte(gt, est, shifted).stats.rmse, 1e-9);
}

TEST(Ate, TooFewPairsForAlignment) {
  const Trajectory gt = testing::SmoothTrajectory(2);
  EXPECT_THROW(ComputeAte(gt, gt), InputError);
  AteOptions none;
  none.alignment = Alignment::kNone;
  EXPECT_EQ(ComputeAte(gt, gt, none).matches.size(), 2u);
}

// Found by a property test: with every estimate position at one point, Sim(3)'s scale is 0 / 0; doe
// eval printed NaN and exited 0. Now a clear error; se3 and none still give 0.
TEST(Ate, Sim3OfAStationaryEstimateIsAnError) {
  Trajectory still;
  for (int i = 0; i < 6; ++i) still.Add(100.0 + 0.01 * i, Pose::Identity());
  AteOptions sim3;
  sim3.alignment = Alignment::kSim3;
  try {
    ComputeAte(still, still, sim3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("all 6 associated estimate positions are the same point"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ComputeAte(still, still).stats.rmse, 0.0);
  AteOptions none;
  none.alignment = Alignment::kNone;
  EXPECT_EQ(ComputeAte(still, still, none).stats.rmse, 0.0);
}

TEST(Rpe, TrajectoryAgainstItselfIsZero) {
  const Trajectory gt = testing::SmoothTrajectory(300);
  for (DeltaUnit unit : {DeltaUnit::kSeconds, DeltaUnit::kFrames}) {
    RpeOptions options;
    options.unit = unit;
    const RpeResult r = ComputeRpe(gt, gt, options);
    EXPECT_GT(r.pairs.size(), 200u);
    EXPECT_LT(r.translation.max, 1e-12);
    EXPECT_LT(r.rotation_deg.max, 1e-5);  // arccos near 1 amplifies rounding: ~1e-8 rad
  }
}

TEST(Rpe, InvariantToRigidMotionOfTheEstimate) {
  std::mt19937 rng(10);
  const Trajectory gt = testing::SmoothTrajectory(300);
  const RpeResult r = ComputeRpe(gt, Transformed(gt, testing::RandomPose(rng, 50.0)));
  EXPECT_LT(r.translation.max, 1e-9);
}

// Five poses on the x axis one second apart; the estimate's pose at t = 2 is off by 0.5 m.
Trajectory Line(double bump) {
  Trajectory t;
  for (int i = 0; i < 5; ++i) {
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(i == 2 ? i + bump : i, 0, 0);
    t.Add(100.0 + i, p);
  }
  return t;
}

TEST(Rpe, HandComputedFrames) {
  RpeOptions options;
  options.unit = DeltaUnit::kFrames;
  options.delta = 1;
  const RpeResult r = ComputeRpe(Line(0.0), Line(0.5), options);
  // Pairs (0,1), (1,2), (2,3); (3,4) is dropped because j is the last pose (as the TUM tool does).
  ASSERT_EQ(r.pairs.size(), 3u);
  EXPECT_NEAR(r.pairs[0].translation, 0.0, 1e-12);
  EXPECT_NEAR(r.pairs[1].translation, 0.5, 1e-12);
  EXPECT_NEAR(r.pairs[2].translation, 0.5, 1e-12);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(1.0 / 6.0), 1e-12);
  EXPECT_NEAR(r.translation.mean, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.translation.median, 0.5, 1e-12);
}

TEST(Rpe, EvoConventionUsesEveryConsecutivePair) {
  RpeOptions options;
  options.convention = Convention::kEvo;
  options.unit = DeltaUnit::kFrames;
  options.delta = 1;
  const RpeResult r = ComputeRpe(Line(0.0), Line(0.5), options);
  // evo_rpe: (0,1), (1,2), (2,3) and (3,4) - the last pair is kept.
  ASSERT_EQ(r.pairs.size(), 4u);
  EXPECT_NEAR(r.pairs[3].translation, 0.0, 1e-12);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(0.5 / 4.0), 1e-12);
  // delta 2: the non-overlapping pairs (0,2), (2,4), as evo without --all_pairs.
  options.delta = 2;
  const RpeResult r2 = ComputeRpe(Line(0.0), Line(0.5), options);
  ASSERT_EQ(r2.pairs.size(), 2u);
  EXPECT_EQ(r2.pairs[1].estimate_i, 2u);
  EXPECT_EQ(r2.pairs[1].estimate_j, 4u);
  // evo has no delta in seconds.
  options.unit = DeltaUnit::kSeconds;
  EXPECT_THROW(ComputeRpe(Line(0.0), Line(0.5), options), InputError);
}

TEST(Ate, EvoConventionAssociatesAsEvo) {
  // An estimate 8 ms late: inside evo's 0.01 s and TUM's 0.02 s; 15 ms late: only TUM's.
  Trajectory gt = Line(0.0), late8, late15;
  for (size_t i = 0; i < gt.size(); ++i) late8.Add(gt.stamps[i] + 0.008, gt.poses[i]), late15.Add(gt.stamps[i] + 0.015, gt.poses[i]);
  AteOptions evo;
  evo.convention = Convention::kEvo;
  evo.max_difference = kEvoMaxDifference;
  EXPECT_EQ(ComputeAte(gt, late8, evo).matches.size(), gt.size());
  EXPECT_NEAR(ComputeAte(gt, late8, evo).stats.rmse, 0.0, 1e-9);
  EXPECT_EQ(ComputeAte(gt, late15, AteOptions{}).matches.size(), gt.size());
  EXPECT_THROW(ComputeAte(gt, late15, evo), InputError);
}

TEST(Rpe, HandComputedSeconds) {
  RpeOptions options;
  options.delta = 2.0;
  const RpeResult r = ComputeRpe(Line(0.0), Line(0.5), options);
  // i = 0 -> j = 2 (error 0.5), i = 1 -> j = 3 (error 0), i >= 2 -> j = 4 = last: dropped.
  ASSERT_EQ(r.pairs.size(), 2u);
  EXPECT_EQ(r.pairs[0].estimate_j, 2u);
  EXPECT_NEAR(r.pairs[0].translation, 0.5, 1e-12);
  EXPECT_NEAR(r.pairs[1].translation, 0.0, 1e-12);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(0.125), 1e-12);
}

TEST(Rpe, HandComputedRotation) {
  Trajectory gt, est;
  for (int i = 0; i < 5; ++i) {
    gt.Add(i, Pose::Identity());
    Pose p = Pose::Identity();
    if (i == 2) p.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    est.Add(i, p);
  }
  RpeOptions options;
  options.unit = DeltaUnit::kFrames;
  const RpeResult r = ComputeRpe(gt, est, options);
  ASSERT_EQ(r.pairs.size(), 3u);
  EXPECT_NEAR(r.pairs[0].rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(r.pairs[1].rotation_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.pairs[2].rotation_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.translation.max, 0.0, 1e-12);
}

TEST(Rpe, GroundTruthFartherThanTwiceMedianIntervalIsRejected) {
  Trajectory gt;  // 10 Hz, with a 1 s hole in the middle
  for (int i = 0; i < 60; ++i)
    if (i < 20 || i >= 30) gt.Add(i * 0.1, Pose::Identity());
  Trajectory est;
  for (int i = 0; i < 60; ++i) est.Add(i * 0.1, Pose::Identity());
  RpeOptions options;
  options.unit = DeltaUnit::kFrames;
  const RpeResult r = ComputeRpe(gt, est, options);
  // est stamps 2.0 .. 2.9 are farther than 0.2 s from ground truth except 2.0, 2.1 and 2.8, 2.9.
  for (const RpePair& p : r.pairs) {
    EXPECT_LE(std::abs(gt.stamps[p.gt_i] - est.stamps[p.estimate_i]), 0.2 + 1e-12);
    EXPECT_LE(std::abs(gt.stamps[p.gt_j] - est.stamps[p.estimate_j]), 0.2 + 1e-12);
  }
  EXPECT_LT(r.pairs.size(), 58u);
}

TEST(Rpe, TooShortTrajectoryIsAClearError) {
  const Trajectory gt = testing::SmoothTrajectory(10);  // 0.3 s
  try {
    ComputeRpe(gt, gt);  // delta 1 s
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("try a smaller --delta"));
  }
}

TEST(Rpe, OptionsAreValidated) {
  RpeOptions bad;
  bad.delta = 0;
  EXPECT_THROW(bad.Check(), InputError);
  bad.delta = 1.5;
  bad.unit = DeltaUnit::kFrames;
  EXPECT_THROW(bad.Check(), InputError);
  AteOptions ate;
  ate.max_difference = -1;
  EXPECT_THROW(ate.Check(), InputError);
}

}  // namespace
}  // namespace doe
