// The DOE filter and its ablations on planted truth: static correspondences of a random relative pose,
// points pushed off their epipolar lines, boxes, degenerate frames.
#include "filter/dynamic_filter.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/error.h"
#include "core/pose.h"
#include "filter/frame_inputs.h"

namespace doe::filter {
namespace {

// Two views of random points 1-6 m away; previous = camera 1, current = camera 2. `dynamic` of them
// (chosen at random) are pushed `push_px` pixels along the normal of their epipolar line in view 2.
struct Planted {
  std::vector<cv::KeyPoint> previous, current;
  std::vector<cv::DMatch> matches;
  std::vector<bool> dynamic;  // per current keypoint
};

// With `push_region`, only dynamic points whose current position falls inside it are pushed (the others
// become static).
Planted Plant(std::mt19937& rng, int n, double noise_px, int dynamic, double push_px, bool translate = true,
              const cv::Rect2d* push_region = nullptr) {
  const PinholeCamera camera = PinholeCamera::TumFr3();
  std::uniform_real_distribution<double> u(-1, 1), depth(1, 6), angle(-0.08, 0.08);
  std::normal_distribution<double> noise(0.0, noise_px);
  Pose c2_from_c1 = Pose::Identity();
  c2_from_c1.linear() = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                         Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix();
  if (translate) c2_from_c1.translation() = 0.1 * Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
  Planted p;
  // The true F of the pair: F = K^-T [t]x R K^-1.
  const Eigen::Matrix3d k = camera.K();
  const Eigen::Vector3d t = c2_from_c1.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d f = k.inverse().transpose() * tx * c2_from_c1.linear() * k.inverse();
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  std::shuffle(order.begin(), order.end(), rng);
  p.dynamic.assign(static_cast<size_t>(n), false);
  for (int i = 0; i < dynamic; ++i) p.dynamic[static_cast<size_t>(order[static_cast<size_t>(i)])] = true;
  while (static_cast<int>(p.current.size()) < n) {
    const Eigen::Vector2d px1(320 + 300 * u(rng), 240 + 220 * u(rng));
    const Eigen::Vector3d x1 = camera.BackProject(px1, depth(rng));
    const Eigen::Vector3d x2 = c2_from_c1 * x1;
    const auto px2 = camera.ProjectIfVisible(x2);
    if (!px2) continue;
    Eigen::Vector2d q2 = *px2;
    const size_t i = p.current.size();
    if (push_region && !push_region->contains(cv::Point2d(q2.x(), q2.y()))) p.dynamic[i] = false;
    if (p.dynamic[i]) {
      const Eigen::Vector3d line = f * Eigen::Vector3d(px1.x(), px1.y(), 1.0);
      Eigen::Vector2d normal(line.x(), line.y());
      if (normal.norm() < 1e-12) normal = Eigen::Vector2d(1, 0);
      q2 += push_px * normal.normalized() * (u(rng) > 0 ? 1.0 : -1.0);
    }
    p.previous.emplace_back(static_cast<float>(px1.x() + noise(rng)), static_cast<float>(px1.y() + noise(rng)), 31.f);
    p.current.emplace_back(static_cast<float>(q2.x() + noise(rng)), static_cast<float>(q2.y() + noise(rng)), 31.f);
    p.matches.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.f);
  }
  return p;
}

FilterReport RunOn(const Planted& p, FilterOptions options, const std::vector<Detection>* detections = nullptr) {
  FilterInput input;
  input.current = &p.current;
  input.previous = &p.previous;
  input.matches = &p.matches;
  input.detections = detections;
  return DynamicFilter(options).Run(input);
}

TEST(DynamicFilter, StaticCorrespondencesStayStaticWithAFixedThreshold) {
  std::mt19937 rng(1);
  long total = 0, kept = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Planted p = Plant(rng, 500, 0.5, 0, 0.0);
    FilterOptions o;
    o.variant = Variant::kGeometric;
    o.fixed_theta = 2.5;  // about 3.5 sigma of D for 0.5 px noise on both points
    const FilterReport r = RunOn(p, o);
    ASSERT_TRUE(r.has_geometry) << DegeneracyName(r.degeneracy);
    EXPECT_EQ(r.degeneracy, Degeneracy::kNone);  // a translating camera is not mistaken for a rotation
    total += static_cast<long>(p.current.size()), kept += r.static_count;
  }
  EXPECT_GE(static_cast<double>(kept) / static_cast<double>(total), 0.99);
}

TEST(DynamicFilter, MeanThresholdOfEq6FlagsTheUpperPartOfStaticNoise) {
  // With theta = mean D (Algorithm 1), a frame with no motion at all still loses the keypoints whose
  // noise is above average: for half-normal D, P(D <= E[D]) = 2 Phi(sqrt(2 / pi)) - 1 = 0.575.
  std::mt19937 rng(2);
  long total = 0, kept = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Planted p = Plant(rng, 500, 0.5, 0, 0.0);
    FilterOptions o;
    o.variant = Variant::kGeometric;
    const FilterReport r = RunOn(p, o);
    double mean = 0;
    for (const auto& k : r.keypoints) mean += k.distance;
    mean /= static_cast<double>(r.keypoints.size());
    EXPECT_NEAR(r.theta, mean, 1e-9);  // theta is the mean D over the matches (Eq. 6)
    total += static_cast<long>(p.current.size()), kept += r.static_count;
  }
  EXPECT_NEAR(static_cast<double>(kept) / static_cast<double>(total), 0.575, 0.03);
}

TEST(DynamicFilter, PointsPushedOffTheirEpipolarLinesAreDynamic) {
  std::mt19937 rng(3);
  long dynamic_total = 0, dynamic_found = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // Pushes of 4, 6 and 9 px with 0.5 px noise on both points (sigma of D about 0.7 px) against the
    // threshold that keeps 99 % of static points: D > 2.5 for all but about 1.6 % of the 4 px ones.
    const Planted p = Plant(rng, 500, 0.5, 100, trial % 3 == 0 ? 4.0 : (trial % 3 == 1 ? 6.0 : 9.0));
    FilterOptions o;
    o.variant = Variant::kGeometric;
    o.fixed_theta = 2.5;
    const FilterReport r = RunOn(p, o);
    for (size_t i = 0; i < p.current.size(); ++i)
      if (p.dynamic[i]) ++dynamic_total, dynamic_found += r.keypoints[i].label == Label::kDynamic;
  }
  EXPECT_GE(static_cast<double>(dynamic_found) / static_cast<double>(dynamic_total), 0.99);
}

TEST(DynamicFilter, SemanticDecisionsFollowTheBoxesExactly) {
  std::mt19937 rng(4);
  const Planted p = Plant(rng, 400, 0.5, 0, 0.0);
  std::vector<Detection> detections = {{"person", cv::Rect2d(100, 50, 200, 300), 0.9, 1},
                                       {"chair", cv::Rect2d(400, 0, 240, 480), 0.9, 2},  // not a dynamic class
                                       {"person", cv::Rect2d(500, 300, 100, 100), 0.1, 3}};
  FilterOptions o;
  o.variant = Variant::kSemantic;
  o.min_confidence = 0.25;  // the third box is ignored
  const FilterReport r = RunOn(p, o, &detections);
  for (size_t i = 0; i < p.current.size(); ++i) {
    const cv::Point2f q = p.current[i].pt;
    const bool inside = q.x >= 100 && q.x < 300 && q.y >= 50 && q.y < 350;
    EXPECT_EQ(r.keypoints[i].label == Label::kDynamic, inside) << q;
    EXPECT_EQ(r.keypoints[i].in_box, inside);
  }
}

TEST(DynamicFilter, DoeRecoversStaticPointsInBoxesAndFitsFOnTheBackground) {
  std::mt19937 rng(5);
  const Planted p = Plant(rng, 600, 0.5, 0, 0.0);
  // A box over the left third: all points in it are static, so DOE keeps most of them (theta fixed).
  std::vector<Detection> detections = {{"person", cv::Rect2d(-0.5, -0.5, 213, 480), 0.9, 1}};
  FilterOptions o;
  o.fixed_theta = 2.5;
  const FilterReport doe = RunOn(p, o, &detections);
  o.variant = Variant::kSemantic;
  const FilterReport semantic = RunOn(p, o, &detections);
  int in_box = 0, doe_kept = 0, semantic_kept = 0;
  for (size_t i = 0; i < p.current.size(); ++i) {
    if (!doe.keypoints[i].in_box) continue;
    ++in_box;
    doe_kept += doe.keypoints[i].label == Label::kStatic;
    semantic_kept += semantic.keypoints[i].label == Label::kStatic;
  }
  ASSERT_GT(in_box, 100);
  EXPECT_EQ(semantic_kept, 0);
  EXPECT_GE(doe_kept, 0.98 * in_box);
  EXPECT_FALSE(doe.f_from_all_matches);
  EXPECT_EQ(doe.matches_outside_boxes, static_cast<int>(p.current.size()) - in_box);
}

TEST(DynamicFilter, DoeRemovesMovingPointsPlantedInsideABox) {
  // Half the points inside a person box move (6 px off their epipolar lines, 0.5 px noise); the
  // background outside is static. DOE fits F on the background, removes the moving in-box points and
  // recovers the static ones; semantic removes the whole box.
  std::mt19937 rng(9);
  const cv::Rect2d box(100, 60, 220, 360);
  const Planted p = Plant(rng, 800, 0.5, 400, 6.0, true, &box);
  const std::vector<Detection> detections = {{"person", box, 0.9, 1}};
  FilterOptions o;
  o.fixed_theta = 2.5;
  const FilterReport doe = RunOn(p, o, &detections);
  ASSERT_TRUE(doe.has_geometry) << DegeneracyName(doe.degeneracy);
  EXPECT_FALSE(doe.f_from_all_matches);
  int moving = 0, moving_in_box = 0, moving_removed = 0, still = 0, still_kept = 0, outside = 0, outside_kept = 0;
  for (size_t i = 0; i < p.current.size(); ++i) {
    const bool removed = doe.keypoints[i].label == Label::kDynamic;
    if (p.dynamic[i]) {  // a few pushed across the box's edge: the epipolar test outside finds them too
      ++moving, moving_removed += removed, moving_in_box += doe.keypoints[i].in_box;
      EXPECT_EQ(doe.keypoints[i].reason, Reason::kEpipolar);
    } else if (doe.keypoints[i].in_box) {
      ++still, still_kept += !removed;
    } else {
      ++outside, outside_kept += !removed;
    }
  }
  EXPECT_GT(moving_in_box, 0.9 * moving);
  ASSERT_GT(moving, 50);
  ASSERT_GT(still, 50);
  EXPECT_GE(moving_removed, 0.98 * moving) << moving_removed << " of " << moving;
  EXPECT_GE(still_kept, 0.95 * still) << still_kept << " of " << still;
  EXPECT_GE(outside_kept, 0.98 * outside) << outside_kept << " of " << outside;
  o.variant = Variant::kSemantic;
  const FilterReport semantic = RunOn(p, o, &detections);
  for (size_t i = 0; i < p.current.size(); ++i)
    EXPECT_EQ(semantic.keypoints[i].label == Label::kDynamic, semantic.keypoints[i].in_box);
}

TEST(DynamicFilter, UnmatchedKeypointsAreDynamicOnlyInsideBoxes) {
  std::mt19937 rng(6);
  Planted p = Plant(rng, 300, 0.5, 0, 0.0);
  // Two extra current keypoints with no match: one inside the box, one outside.
  p.current.emplace_back(150.f, 150.f, 31.f);
  p.current.emplace_back(600.f, 450.f, 31.f);
  std::vector<Detection> detections = {{"person", cv::Rect2d(100, 100, 100, 100), 0.9, 1}};
  const FilterReport r = RunOn(p, FilterOptions{}, &detections);
  const auto& inside = r.keypoints[p.current.size() - 2];
  const auto& outside = r.keypoints[p.current.size() - 1];
  EXPECT_EQ(inside.reason, Reason::kUnmatched);
  EXPECT_EQ(inside.label, Label::kDynamic);
  EXPECT_EQ(outside.label, Label::kStatic);
  EXPECT_EQ(inside.distance, -1.0);
}

TEST(DynamicFilter, DegenerateFramesAreFlaggedNeverFatal) {
  std::mt19937 rng(7);
  // Fewer than 8 matches: no geometry; boxes decide for doe, nothing is removed by geometric.
  const Planted few = Plant(rng, 6, 0.5, 0, 0.0);
  std::vector<Detection> everything = {{"person", cv::Rect2d(-0.5, -0.5, 640, 480), 0.9, 1}};
  FilterReport r = RunOn(few, FilterOptions{}, &everything);
  EXPECT_EQ(r.degeneracy, Degeneracy::kTooFewMatches);
  EXPECT_FALSE(r.has_geometry);
  EXPECT_EQ(r.dynamic_count, 6);
  FilterOptions geometric;
  geometric.variant = Variant::kGeometric;
  EXPECT_EQ(RunOn(few, geometric).dynamic_count, 0);
  // A camera that only rotates: a homography explains everything; flagged, and D is the transfer
  // distance, so static points stay static and pushed ones are found.
  const Planted rotation = Plant(rng, 500, 0.3, 50, 6.0, /*translate=*/false);
  geometric.fixed_theta = 2.0;
  r = RunOn(rotation, geometric);
  EXPECT_EQ(r.degeneracy, Degeneracy::kHomography) << r.inliers << " inliers of " << r.matches << ", has_geometry " << r.has_geometry << " theta " << r.theta;
  EXPECT_TRUE(r.has_geometry);
  int wrong = 0;
  for (size_t i = 0; i < rotation.current.size(); ++i)
    wrong += (r.keypoints[i].label == Label::kDynamic) != rotation.dynamic[i];
  EXPECT_LE(wrong, 10);
  // No previous frame, no keypoints: fine.
  std::vector<cv::KeyPoint> none;
  FilterInput empty;
  empty.current = &none;
  EXPECT_EQ(DynamicFilter().Run(empty).keypoints.size(), 0u);
}

TEST(DynamicFilter, SeededRansacIsDeterministic) {
  std::mt19937 rng(8);
  const Planted p = Plant(rng, 500, 0.8, 80, 5.0);
  const FilterReport a = RunOn(p, FilterOptions{}), b = RunOn(p, FilterOptions{});
  EXPECT_EQ(a.theta, b.theta);
  for (size_t i = 0; i < p.current.size(); ++i) EXPECT_EQ(a.keypoints[i].distance, b.keypoints[i].distance);
}

TEST(DynamicFilter, OracleAndNone) {
  std::mt19937 rng(9);
  const Planted p = Plant(rng, 200, 0.5, 0, 0.0);
  cv::Mat moving(480, 640, CV_8UC1, cv::Scalar(0));
  moving(cv::Rect(0, 0, 320, 480)).setTo(255);
  FilterOptions o;
  o.variant = Variant::kOracle;
  FilterInput input;
  input.current = &p.current;
  input.moving_mask = &moving;
  const FilterReport r = DynamicFilter(o).Run(input);
  for (size_t i = 0; i < p.current.size(); ++i)
    EXPECT_EQ(r.keypoints[i].label == Label::kDynamic, std::lround(p.current[i].pt.x) < 320);
  o.variant = Variant::kNone;
  EXPECT_EQ(RunOn(p, o).dynamic_count, 0);
}

TEST(DynamicFilter, OptionsAndNames) {
  EXPECT_EQ(VariantFromName("doe"), Variant::kDoe);
  EXPECT_THAT([] { VariantFromName("magic"); }, ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("known: none")));
  FilterOptions o;
  o.fixed_theta = -1;
  EXPECT_THROW(o.Check(), InputError);
  o = FilterOptions{};
  o.min_matches_for_f = 3;
  EXPECT_THROW(DynamicFilter{o}, InputError);
}

}  // namespace
}  // namespace doe::filter

#include "filter/evaluation.h"

namespace doe::filter {
namespace {

TEST(Evaluation, CountsAgainstTheMasks) {
  std::vector<cv::KeyPoint> keypoints = {{10.f, 10.f, 31.f}, {30.f, 10.f, 31.f}, {10.f, 30.f, 31.f}, {30.f, 30.f, 31.f}};
  cv::Mat moving(40, 40, CV_8UC1, cv::Scalar(0));
  moving(cv::Rect(0, 0, 20, 40)).setTo(255);  // the left two keypoints move
  cv::Mat instance(40, 40, CV_16UC1, cv::Scalar(1));
  instance(cv::Rect(0, 0, 40, 20)).setTo(2);  // instance 2 (dynamic) covers the top row
  const std::vector<bool> dynamic_ids = {false, false, true};
  const auto truth = TruthAt(keypoints, moving, instance, dynamic_ids);
  FilterReport report;
  report.keypoints.resize(4);
  report.keypoints[0].label = Label::kDynamic;  // moving, removed: TP
  report.keypoints[1].label = Label::kDynamic;  // static, removed: FP
  report.keypoints[1].in_box = true;
  report.keypoints[3].in_box = true;            // static in a box, kept
  const Evaluation e = Evaluate(report, truth);  // keypoint 2: moving, kept: FN
  EXPECT_EQ(e.moving.tp, 1);
  EXPECT_EQ(e.moving.fp, 1);
  EXPECT_EQ(e.moving.fn, 1);
  EXPECT_EQ(e.moving.tn, 1);
  EXPECT_DOUBLE_EQ(e.moving.Precision(), 0.5);
  EXPECT_DOUBLE_EQ(e.moving.F1(), 0.5);
  EXPECT_EQ(e.dynamic_instance.tp, 2);  // both removed keypoints are on instance 2
  EXPECT_EQ(e.static_in_box_total, 2);
  EXPECT_EQ(e.static_in_box_kept, 1);
  EXPECT_DOUBLE_EQ(e.StaticKept(), 0.5);
}

TEST(Evaluation, StaticKeypointsNextToAMovingOutlineCountApart) {
  // A moving body covers x < 20 (its last pixel column is 19). Static keypoints 2, 3 and 5 px from it, and one on it.
  std::vector<cv::KeyPoint> keypoints = {{21.f, 10.f, 31.f}, {22.f, 10.f, 31.f}, {24.f, 10.f, 31.f}, {19.f, 10.f, 31.f}};
  cv::Mat moving(40, 40, CV_8UC1, cv::Scalar(0));
  moving(cv::Rect(0, 0, 20, 40)).setTo(255);
  const auto truth = TruthAt(keypoints, moving, cv::Mat(), {});
  EXPECT_TRUE(truth[0].at_silhouette);
  EXPECT_TRUE(truth[1].at_silhouette) << "within FAST's circle (3 px)";
  EXPECT_FALSE(truth[2].at_silhouette);
  EXPECT_TRUE(truth[3].moving);
  EXPECT_FALSE(truth[3].at_silhouette) << "a moving keypoint is not a silhouette one";
  FilterReport report;
  report.keypoints.resize(4);
  for (auto& d : report.keypoints) d.label = Label::kDynamic;  // all removed: TP 1, FP 3, 2 of them at the outline
  const Evaluation e = Evaluate(report, truth);
  EXPECT_EQ(e.moving.fp, 3);
  EXPECT_EQ(e.static_at_silhouette, 2);
  EXPECT_EQ(e.fp_at_silhouette, 2);
  EXPECT_DOUBLE_EQ(e.moving.Precision(), 0.25);
  EXPECT_DOUBLE_EQ(e.PrecisionOffSilhouettes(), 0.5);
}

// instances.json: found by tests/fuzz (instances) - an id of 1e300 went through an undefined cast to int.
TEST(InstancesJson, IdsMustBeIntegersInRange) {
  const std::vector<bool> d =
      ParseInstancesJson(R"({"instances": [{"id": 3, "dynamic": true}, {"id": 4, "dynamic": false}]})", "i.json");
  ASSERT_EQ(d.size(), 65536u);
  EXPECT_TRUE(d[3]);
  EXPECT_FALSE(d[4]);
  for (const char* bad : {R"({"instances": [{"id": 1e300, "dynamic": true}]})", R"({"instances": [{"id": 2.5, "dynamic": true}]})",
                          R"({"instances": [{"id": 65536, "dynamic": true}]})", R"({"instances": [{"id": -1, "dynamic": true}]})",
                          R"({"instances": [{"id": 18446744073709551615, "dynamic": true}]})"}) {
    try {
      ParseInstancesJson(bad, "i.json");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("i.json: instance id must be an integer in [0, 65535]")) << bad;
    }
  }
  EXPECT_THROW(ParseInstancesJson(R"({"instances": [{"id": 1, "dynamic": 1}]})", "i.json"), InputError);
  EXPECT_THROW(ParseInstancesJson("[", "i.json"), InputError);
}

}  // namespace
}  // namespace doe::filter
