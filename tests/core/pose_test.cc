#include "core/pose.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "tests/core/test_util.h"

namespace doe {
namespace {

TEST(Pose, QuaternionIsNormalisedAndCanonical) {
  const Pose p = PoseFromTranslationQuaternion({1, 2, 3}, Eigen::Quaterniond(-2, 0, 0, 0));
  EXPECT_TRUE(p.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  const Eigen::Quaterniond q = QuaternionOf(p);
  EXPECT_NEAR(q.w(), 1.0, 1e-15);
}

TEST(Pose, RotationAngleMatchesAxisAngle) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(0.0, std::numbers::pi);
  for (int i = 0; i < 100; ++i) {
    const double a = angle(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    EXPECT_NEAR(RotationAngle(Eigen::AngleAxisd(a, axis).toRotationMatrix()), a, 1e-7);
  }
}

TEST(Pose, OminusIsRelativePose) {
  std::mt19937 rng(4);
  const Pose a = testing::RandomPose(rng), b = testing::RandomPose(rng);
  EXPECT_TRUE((a * Ominus(a, b)).isApprox(b, 1e-12));
}

TEST(Pose, InterpolateEndsAndMiddle) {
  std::mt19937 rng(5);
  const Pose a = testing::RandomPose(rng), b = testing::RandomPose(rng);
  EXPECT_TRUE(InterpolatePose(a, b, 0.0).isApprox(a, 1e-12));
  EXPECT_TRUE(InterpolatePose(a, b, 1.0).isApprox(b, 1e-12));
  const Pose m = InterpolatePose(a, b, 0.5);
  EXPECT_TRUE(m.translation().isApprox(0.5 * (a.translation() + b.translation()), 1e-12));
  EXPECT_NEAR(RotationAngle((a.linear().transpose() * m.linear())),
              RotationAngle((m.linear().transpose() * b.linear())), 1e-9);
}

}  // namespace
}  // namespace doe
