// The typed per-variant result: metrics.json written and read back give the same metrics, malformed
// files are InputErrors naming the field, frames.csv has one column layout with and without tracking.
#include "slam/variant_result.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace doe::slam {
namespace {

using ::testing::HasSubstr;

ErrorStats Stats(double base) {
  ErrorStats s;
  s.count = 90, s.rmse = base, s.mean = 0.9 * base, s.median = 0.8 * base, s.std = 0.1 * base, s.min = 0.01 * base,
  s.max = 3 * base;
  return s;
}

VariantMetrics Sample(bool tracking, bool ground_truth) {
  VariantMetrics m;
  m.variant = filter::Variant::kDoe;
  m.dataset = "/data/walking";
  m.camera = "/data/walking/camera.yaml";
  m.detections = "/data/walking/detections.json";
  m.frames = 90;
  m.ground_truth = ground_truth;
  filter::FilterSummary f;
  f.variant = filter::Variant::kDoe;
  f.fixed_theta = 1.5;
  f.keypoints = 90000, f.removed = 4100;
  f.degenerate[filter::Degeneracy::kTooFewMatches] = 1;
  f.degenerate[filter::Degeneracy::kHomography] = 3;
  if (ground_truth) {
    filter::Evaluation e;
    e.moving = {900, 3200, 250, 85650};
    e.dynamic_instance = {1500, 2600, 700, 85200};
    e.static_total = 88850, e.static_kept = 85650, e.static_in_box_total = 5000, e.static_in_box_kept = 1800;
    f.evaluation = e;
    DynamicShareAccumulator share;
    for (long k = 0; k < 90; ++k) share.Add({{k * 100, 19200}, k % 5 == 0 ? ShareCount{0, 0} : ShareCount{k % 7, 1000}});
    m.dynamic_share = share.Summary();
  }
  m.filter = f;
  m.ms_per_frame = {3.5, 6.25, 1.5, 0.75, 9.0};
  if (tracking) {
    TrackingMetrics t;
    t.tracker = TrackerKind::kDoe;
    t.status[TrackStatus::kInitialised] = 1;
    t.status[TrackStatus::kTracked] = 85;
    t.status[TrackStatus::kRelocalised] = 2;
    t.status[TrackStatus::kLost] = 2;
    t.keyframes = 12;
    t.ate = Stats(0.0017);
    t.rpe_translation = Stats(0.004);
    t.rpe_rotation_deg = Stats(0.2);
    m.tracking = t;
  }
  return m;
}

void ExpectSame(const ErrorStats& a, const ErrorStats& b) {
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.rmse, b.rmse);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.median, b.median);
  EXPECT_EQ(a.std, b.std);
  EXPECT_EQ(a.min, b.min);
  EXPECT_EQ(a.max, b.max);
}

void ExpectSame(const filter::Confusion& a, const filter::Confusion& b) {
  EXPECT_EQ(a.tp, b.tp);
  EXPECT_EQ(a.fp, b.fp);
  EXPECT_EQ(a.fn, b.fn);
  EXPECT_EQ(a.tn, b.tn);
}

TEST(VariantMetrics, JsonRoundTrip) {
  for (bool tracking : {false, true})
    for (bool ground_truth : {false, true}) {
      SCOPED_TRACE(std::to_string(tracking) + std::to_string(ground_truth));
      const VariantMetrics m = Sample(tracking, ground_truth);
      const nlohmann::json j = MetricsJson(m);
      // Through text, as metrics.json is read.
      const VariantMetrics r = MetricsFromJson(nlohmann::json::parse(j.dump(2)), "metrics.json");
      EXPECT_EQ(r.variant, m.variant);
      EXPECT_EQ(r.dataset, m.dataset);
      EXPECT_EQ(r.camera, m.camera);
      EXPECT_EQ(r.detections, m.detections);
      EXPECT_EQ(r.frames, m.frames);
      EXPECT_EQ(r.ground_truth, m.ground_truth);
      ASSERT_TRUE(r.filter);
      EXPECT_EQ(r.filter->variant, m.filter->variant);
      EXPECT_EQ(r.filter->fixed_theta, m.filter->fixed_theta);
      EXPECT_EQ(r.filter->keypoints, m.filter->keypoints);
      EXPECT_EQ(r.filter->removed, m.filter->removed);
      for (auto d : {filter::Degeneracy::kTooFewMatches, filter::Degeneracy::kRankDeficientF,
                     filter::Degeneracy::kHomography})
        EXPECT_EQ(r.filter->degenerate[d], m.filter->degenerate[d]);
      ASSERT_EQ(r.filter->evaluation.has_value(), ground_truth);
      if (ground_truth) {
        const filter::Evaluation &a = *r.filter->evaluation, &b = *m.filter->evaluation;
        ExpectSame(a.moving, b.moving);
        ExpectSame(a.dynamic_instance, b.dynamic_instance);
        EXPECT_EQ(a.static_total, b.static_total);
        EXPECT_EQ(a.static_kept, b.static_kept);
        EXPECT_EQ(a.static_in_box_total, b.static_in_box_total);
        EXPECT_EQ(a.static_in_box_kept, b.static_in_box_kept);
        EXPECT_DOUBLE_EQ(j["filter"]["precision"].get<double>(), b.moving.Precision());
        EXPECT_DOUBLE_EQ(j["filter"]["static_in_box_kept"].get<double>(), b.StaticInBoxKept());
      } else {
        EXPECT_FALSE(j.contains("filter"));
      }
      // The dynamic share with ground truth, absent (not zeros) without.
      ASSERT_EQ(r.dynamic_share.has_value(), ground_truth);
      EXPECT_EQ(j.contains("dynamic_share"), ground_truth);
      if (ground_truth) {
        const DynamicShare &a = *r.dynamic_share, &b = *m.dynamic_share;
        EXPECT_EQ(j["dynamic_share"]["keypoints"]["frames"], 72);  // the 18 frames without keypoints left out
        EXPECT_EQ(a.pixels.frames, 90);
        EXPECT_EQ(a.pixels.mean, b.pixels.mean);
        EXPECT_EQ(a.pixels.p90, b.pixels.p90);
        EXPECT_EQ(a.pixels.frames_at_least_30, b.pixels.frames_at_least_30);
        ASSERT_TRUE(a.keypoints);
        EXPECT_EQ(a.keypoints->median, b.keypoints->median);
        EXPECT_EQ(a.keypoints->max, b.keypoints->max);
        EXPECT_EQ(a.keypoints->frames_at_least_30, b.keypoints->frames_at_least_30);
      }
      EXPECT_EQ(r.ms_per_frame.total(), m.ms_per_frame.total());
      EXPECT_EQ(j["ms_per_frame"]["total"].get<double>(), 21.0);
      EXPECT_EQ(j["ms_per_frame"]["filter"].get<double>(), 0.75) << "the decisions alone";
      ASSERT_EQ(r.tracking.has_value(), tracking);
      if (tracking) {
        EXPECT_EQ(j["frames_tracked"], 88);
        EXPECT_EQ(j["frames_lost"], 2);
        EXPECT_EQ(r.tracking->tracked(), 88);
        EXPECT_EQ(r.tracking->status, m.tracking->status);
        EXPECT_EQ(r.tracking->keyframes, 12);
        ExpectSame(*r.tracking->ate, *m.tracking->ate);
        ExpectSame(*r.tracking->rpe_translation, *m.tracking->rpe_translation);
        ExpectSame(*r.tracking->rpe_rotation_deg, *m.tracking->rpe_rotation_deg);
      } else {
        EXPECT_FALSE(j.contains("tracker"));
        EXPECT_FALSE(j.contains("ate"));
      }
    }
}

TEST(VariantMetrics, UndefinedRatiosAreNullAndReadBack) {
  VariantMetrics m = Sample(true, true);
  m.filter->evaluation->moving = {0, 0, 10, 100};  // nothing removed: precision undefined
  const nlohmann::json j = nlohmann::json::parse(MetricsJson(m).dump());  // NaN is written as null
  EXPECT_TRUE(j["filter"]["precision"].is_null());
  const VariantMetrics r = MetricsFromJson(nlohmann::json::parse(j.dump()), "m");
  EXPECT_TRUE(std::isnan(r.filter->evaluation->moving.Precision()));
  EXPECT_EQ(r.filter->evaluation->moving.Recall(), 0.0);
}

TEST(VariantMetrics, MalformedJsonNamesTheField) {
  nlohmann::json j = MetricsJson(Sample(true, true));
  auto expect_error = [](const nlohmann::json& bad, const std::string& what) {
    try {
      MetricsFromJson(bad, "run/doe/metrics.json");
      FAIL() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("run/doe/metrics.json")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  };
  nlohmann::json bad = j;
  bad.erase("frames");
  expect_error(bad, "'frames'");
  bad = j;
  bad["filter"]["tp"] = "many";
  expect_error(bad, "'tp'");
  bad = j;
  bad["ate"]["count"] = 2.5;
  expect_error(bad, "'count'");
  bad = j;
  bad["variant"] = "magic";
  expect_error(bad, "magic");
  bad = j;
  bad["dynamic_share"]["keypoints"]["max"] = -0.5;
  expect_error(bad, "dynamic_share: keypoints: 'max'");
  bad = j;
  bad["frames_tracked"] = 1;  // fewer than initialised + relocalised
  expect_error(bad, "frames_tracked");
  expect_error(nlohmann::json::array(), "not a metrics object");
}

TEST(FramesCsv, OneLayoutWithAndWithoutTracking) {
  VariantResult r;
  r.metrics = Sample(false, true);
  FrameRow a;
  a.stamp = 1.5;
  a.filter = filter::FilterFrameRow{1000, 800, 40, 3, 1.25, filter::Degeneracy::kNone, filter::Confusion{10, 30, 2, 958}};
  a.share = FrameShare{{1536, 19200}, ShareCount{12, 1000}};
  r.frames = {a};
  EXPECT_EQ(FramesCsv(r),
            "timestamp,keypoints,matches,removed,theta,degeneracy,boxes,tp,fp,fn,tn,moving_pixels,moving_keypoints\n"
            "1.500000,1000,800,40,1.25,none,3,10,30,2,958,0.080000,0.012000\n");
  r.metrics = Sample(true, false);
  r.frames[0].filter->confusion.reset();
  r.frames[0].share.reset();
  r.frames[0].track = TrackFrameRow{TrackStatus::kTracked, 960, 700, 650, true};
  FrameRow dense;
  dense.stamp = 1.533333;
  dense.share = FrameShare{{1, 3}, std::nullopt};  // the dense tracker: moving pixels, no keypoints
  dense.track = TrackFrameRow{TrackStatus::kLost, 0, 0, 0, false};
  r.frames.push_back(dense);
  FrameRow empty = r.frames[0];
  empty.stamp = 1.566667;
  empty.share = FrameShare{{0, 3}, ShareCount{0, 0}};  // no keypoints: no keypoint share
  r.frames.push_back(empty);
  EXPECT_EQ(FramesCsv(r),
            "timestamp,keypoints,matches,removed,theta,degeneracy,boxes,tp,fp,fn,tn,moving_pixels,moving_keypoints,"
            "status,usable,map_matches,inliers,keyframe\n"
            "1.500000,1000,800,40,1.25,none,3,,,,,,,tracked,960,700,650,1\n"
            "1.533333,,,,,,,,,,,0.333333,,lost,0,0,0,0\n"
            "1.566667,1000,800,40,1.25,none,3,,,,,0.000000,,tracked,960,700,650,1\n");
}

TEST(TrackerKind, Names) {
  for (TrackerKind k : {TrackerKind::kDoe, TrackerKind::kOpencvRgbd}) EXPECT_EQ(TrackerKindFromName(TrackerKindName(k)), k);
  EXPECT_STREQ(TrackerKindName(TrackerKind::kNone), "none");
  EXPECT_THROW(TrackerKindFromName("none"), InputError);  // doe filter's, not a tracker a user picks
  EXPECT_THROW(TrackerKindFromName("orb-slam"), InputError);
}

}  // namespace
}  // namespace doe::slam
