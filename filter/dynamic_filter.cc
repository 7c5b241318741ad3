#include "filter/dynamic_filter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/calib3d.hpp>

#include "core/enum_names.h"
#include "core/error.h"
#include "core/text.h"
#include "filter/depth_motion.h"

namespace doe::filter {

namespace {

constexpr int kMinimumForF = 8;

double TransferDistance(const cv::Matx33d& h, const cv::Point2f& p1, const cv::Point2f& p2) {
  const cv::Vec3d q = h * cv::Vec3d(p1.x, p1.y, 1.0);
  if (std::abs(q[2]) < 1e-12) return 1e9;
  return std::hypot(q[0] / q[2] - p2.x, q[1] / q[2] - p2.y);
}

}  // namespace

namespace {

constexpr EnumNames<Variant, 6> kVariants{"variant",
                                         {{{Variant::kNone, "none"},
                                           {Variant::kSemantic, "semantic"},
                                           {Variant::kGeometric, "geometric"},
                                           {Variant::kDoe, "doe"},
                                           {Variant::kOracle, "oracle"},
                                           {Variant::kDoePlus, "doe+"}}}};
constexpr EnumNames<Reason, 19> kReasons{"reason",
                                        {{{Reason::kKept, "kept"},
                                          {Reason::kInBox, "in_box"},
                                          {Reason::kOutsideBox, "outside_box"},
                                          {Reason::kEpipolar, "epipolar"},
                                          {Reason::kUnmatched, "unmatched"},
                                          {Reason::kNoGeometry, "no_geometry"},
                                          {Reason::kGroundTruth, "ground_truth"},
                                          {Reason::kMotion3d, "motion_3d"},
                                          {Reason::kRegion, "region"},
                                          {Reason::kBackground, "background"},
                                          {Reason::kUntested, "untested"},
                                          {Reason::kPropagated, "propagated"},
                                          {Reason::kDrift, "drift"},
                                          {Reason::kPersistent, "persistent"},
                                          {Reason::kDepthDrift, "depth_drift"},
                                          {Reason::kFreeSpace, "free_space"},
                                          {Reason::kImageMotion, "image_motion"},
                                          {Reason::kDepthMotion, "depth_motion"},
                                          {Reason::kLongBaseline, "long_baseline"}}}};
constexpr EnumNames<Degeneracy, kDegeneracyCount> kDegeneracies{"degeneracy",
                                                                {{{Degeneracy::kNone, "none"},
                                                                  {Degeneracy::kTooFewMatches, "too_few_matches"},
                                                                  {Degeneracy::kRankDeficientF, "rank_deficient_f"},
                                                                  {Degeneracy::kHomography, "homography"}}}};

}  // namespace

Variant VariantFromName(const std::string& name) { return kVariants.FromName(name); }
const char* VariantName(Variant variant) { return kVariants.Name(variant); }
const char* ReasonName(Reason reason) { return kReasons.Name(reason); }
const char* DegeneracyName(Degeneracy degeneracy) { return kDegeneracies.Name(degeneracy); }

void FilterOptions::Check() const {
  auto fail = [](const std::string& what) { throw InputError("filter: " + what); };
  if (fixed_theta && !(std::isfinite(*fixed_theta) && *fixed_theta > 0))
    fail("theta must be a positive number of pixels, got " + FormatNumber(*fixed_theta));
  if (!(min_confidence >= 0 && min_confidence <= 1)) fail("min_confidence must be in [0, 1]");
  if (min_matches_for_f < kMinimumForF) fail("min_matches_for_f must be at least 8");
  if (!(ransac_threshold_px > 0)) fail("ransac_threshold_px must be positive");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) fail("ransac_confidence must be in (0, 1)");
  if (ransac_iterations < 1) fail("ransac_iterations must be positive");
  if (!(homography_ratio > 0 && homography_ratio <= 1)) fail("homography_ratio must be in (0, 1]");
  if (!(reprojection_px > 0)) fail("reprojection_px must be positive");
  if (!(track_px > 0)) fail("track_px must be positive");
  if (!(depth_base > 0 && depth_quadratic >= 0)) fail("the depth residual's base must be positive, its quadratic term >= 0");
  if (!(surface_base > 0 && surface_quadratic >= 0)) fail("the surface tolerance's base must be positive, its quadratic term >= 0");
  if (region_min < 1 || !(region_share >= 0 && region_share <= 1)) fail("region_min must be >= 1, region_share in [0, 1]");
  if (!(layer_m > 0 && propagate_px > 0 && propagate_m > 0)) fail("layer_m, propagate_px and propagate_m must be positive");
  if (!(velocity_jump_m > 0)) fail("velocity_jump_m must be positive");
  if (!(drift_decay >= 0 && drift_decay < 1) || !(drift_px > 0) || !(drift_now_px >= 0))
    fail("drift_decay must be in [0, 1), drift_px positive, drift_now_px >= 0");
  if (!(depth_drift > 0) || !(depth_drift_now >= 0)) fail("depth_drift must be positive, depth_drift_now >= 0");
  if (fit_outside_min < 0) fail("fit_outside_min must be >= 0");
  if (baseline_frames < 2 || baseline_frames > 30) fail("baseline_frames must be in [2, 30]");
  if (persist_frames < 0 || persist_missed < 0 || !(persist_iou > 0 && persist_iou <= 1) ||
      !(persist_share >= 0 && persist_share <= 1))
    fail("persist_frames and persist_missed must be >= 0, persist_iou in (0, 1], persist_share in [0, 1]");
}

namespace {
const std::pair<const char*, bool FilterOptions::*> kDoePlusParts[] = {{"tracking", &FilterOptions::plus_tracking},
                                                                      {"history", &FilterOptions::plus_history},
                                                                      {"regions", &FilterOptions::plus_regions},
                                                                      {"vote", &FilterOptions::plus_vote},
                                                                      {"prior", &FilterOptions::plus_prior},
                                                                      {"drift", &FilterOptions::plus_drift},
                                                                      {"persistence", &FilterOptions::plus_persistence},
                                                                      {"depth_drift", &FilterOptions::plus_depth_drift},
                                                                      {"near_layer", &FilterOptions::plus_near_layer},
                                                                      {"depth_edges", &FilterOptions::plus_depth_edges},
                                                                      {"baseline", &FilterOptions::plus_baseline}};
}  // namespace

void SwitchOffDoePlusParts(const std::string& list, FilterOptions& options) {
  std::stringstream stream(list);
  std::string name;
  while (std::getline(stream, name, ',')) {
    bool found = false;
    for (const auto& [part, member] : kDoePlusParts)
      if (name == part) options.*member = false, found = true;
    if (!found) throw InputError("doe+ has no part '" + name + "' (" + DoePlusPartNames() + ")");
  }
}

std::string DoePlusPartNames() {
  std::string names;
  for (const auto& [part, member] : kDoePlusParts) names += (names.empty() ? "" : ", ") + std::string(part);
  return names;
}

std::vector<std::string> DoePlusPartsOff(const FilterOptions& options) {
  std::vector<std::string> off;
  for (const auto& [part, member] : kDoePlusParts)
    if (!(options.*member)) off.emplace_back(part);
  return off;
}

double EpipolarDistance(const cv::Matx33d& f, const cv::Point2f& p1, const cv::Point2f& p2) {
  const cv::Vec3d line = f * cv::Vec3d(p1.x, p1.y, 1.0);
  const double norm = std::hypot(line[0], line[1]);
  if (norm < 1e-12) return 0.0;
  return std::abs(line[0] * p2.x + line[1] * p2.y + line[2]) / norm;
}

DynamicFilter::DynamicFilter(FilterOptions options) : options_(std::move(options)) {
  options_.Check();
  if (options_.variant == Variant::kDoePlus && !options_.camera)
    throw InputError("filter: doe+ needs the camera (the dataset's camera.yaml, a TUM freiburg folder name, or --camera)");
}

std::vector<cv::Rect2d> SelectDynamicBoxes(const std::vector<Detection>& detections, const FilterOptions& options) {
  std::vector<cv::Rect2d> boxes;
  for (const Detection& d : detections) {
    if (d.confidence < options.min_confidence) continue;
    if (std::find(options.dynamic_classes.begin(), options.dynamic_classes.end(), d.class_name) ==
        options.dynamic_classes.end())
      continue;
    boxes.push_back(d.box);
  }
  return boxes;
}

cv::Point2f GeometryPoint(const std::vector<cv::KeyPoint>& keypoints, const std::vector<cv::Point2f>* points, int index) {
  return points ? (*points)[static_cast<size_t>(index)] : keypoints[static_cast<size_t>(index)].pt;
}

cv::UsacParams SeededUsac(const FilterOptions& options, double threshold_px) {
  cv::UsacParams params;
  params.sampler = cv::SAMPLING_UNIFORM;
  params.threshold = threshold_px;
  params.confidence = options.ransac_confidence;
  params.maxIterations = options.ransac_iterations;
  params.randomGeneratorState = static_cast<int>(options.seed & 0x7fffffff);
  // OpenCV's calib3d also calls cv::randShuffle without an RNG (the only RNG symbol it imports), which
  // draws from the calling thread's cv::theRNG(): reset here, so that a call's result cannot depend on
  // which thread ran which frames before it. (SequencePipeline's thread-count test once failed in CI
  // with two frames' F swapped between one and two threads; not reproduced in 100 local runs, so this
  // is the likely cause, not a confirmed one. Decisions on real datasets are unchanged by it.)
  cv::theRNG().state = options.seed ^ 0x9E3779B97F4A7C15ull;
  return params;
}

namespace {

// The matches of the frame, checked, with each current keypoint's previous match recorded.
std::vector<cv::DMatch> CollectMatches(const FilterInput& input, FilterReport& report) {
  std::vector<cv::DMatch> matches;
  if (!input.matches || !input.previous) return matches;
  for (const cv::DMatch& m : *input.matches) {
    DOE_CHECK(m.queryIdx >= 0 && static_cast<size_t>(m.queryIdx) < input.current->size() && m.trainIdx >= 0 &&
                  static_cast<size_t>(m.trainIdx) < input.previous->size(),
              "match indices out of range");
    matches.push_back(m);
    report.keypoints[static_cast<size_t>(m.queryIdx)].previous = m.trainIdx;
  }
  return matches;
}

// F by MAGSAC on (fit1, fit2); an empty matrix when OpenCV finds none.
cv::Mat FitFundamental(const std::vector<cv::Point2f>& fit1, const std::vector<cv::Point2f>& fit2,
                       const FilterOptions& options, cv::Mat* inliers) {
  cv::UsacParams params = SeededUsac(options, options.ransac_threshold_px);
  params.score = cv::SCORE_METHOD_MAGSAC;
  params.loMethod = cv::LOCAL_OPTIM_SIGMA;
  try {
    return cv::findFundamentalMat(fit1, fit2, *inliers, params);
  } catch (const cv::Exception&) {
    return {};
  }
}

// A homography that explains the matches about as well as F (ORB-SLAM's model selection in spirit):
// the camera only rotated or did not move, F is undefined, the transfer test applies. H is a
// least-squares fit on F's inliers (one solve, no second RANSAC); the transfer error is 2-D where D is
// 1-D, so twice the threshold admits the same noise.
void CheckHomography(const std::vector<cv::Point2f>& fit1, const std::vector<cv::Point2f>& fit2,
                     const cv::Mat& inliers, const FilterOptions& options, FilterReport& report) {
  std::vector<cv::Point2f> in1, in2;
  for (int k = 0; k < inliers.rows * inliers.cols; ++k) {
    if (!inliers.at<uint8_t>(k)) continue;
    in1.push_back(fit1[static_cast<size_t>(k)]), in2.push_back(fit2[static_cast<size_t>(k)]);
  }
  const cv::Mat h = in1.size() >= 8 ? cv::findHomography(in1, in2, 0) : cv::Mat();
  if (h.rows != 3 || h.cols != 3) return;
  const cv::Matx33d hm(h.ptr<double>());
  int h_inliers = 0;
  for (size_t k = 0; k < fit1.size(); ++k)
    h_inliers += TransferDistance(hm, fit1[k], fit2[k]) < 2.0 * options.ransac_threshold_px;
  if (h_inliers >= options.homography_ratio * static_cast<double>(report.inliers)) {
    report.degeneracy = Degeneracy::kHomography;
    report.homography = hm;
  }
}

// F (or H) from the matches - doe fits on the background (matches outside the boxes), geometric on
// all - then D of every match and theta.
void EstimateGeometry(const FilterInput& input, const std::vector<cv::DMatch>& matches, const FilterOptions& options,
                      FilterReport& report) {
  const bool boxes_for_f = options.variant == Variant::kDoe;
  std::vector<cv::Point2f> p1, p2, p1_out, p2_out;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f a = GeometryPoint(*input.previous, input.previous_points, m.trainIdx);
    const cv::Point2f b = GeometryPoint(*input.current, input.current_points, m.queryIdx);
    p1.push_back(a), p2.push_back(b);
    if (!(boxes_for_f && report.keypoints[static_cast<size_t>(m.queryIdx)].in_box))
      p1_out.push_back(a), p2_out.push_back(b);
  }
  report.matches_outside_boxes = static_cast<int>(p1_out.size());
  const bool use_outside = static_cast<int>(p1_out.size()) >= options.min_matches_for_f;
  report.f_from_all_matches = !use_outside;
  const std::vector<cv::Point2f>& fit1 = use_outside ? p1_out : p1;
  const std::vector<cv::Point2f>& fit2 = use_outside ? p2_out : p2;
  if (static_cast<int>(fit1.size()) < kMinimumForF) {
    report.degeneracy = Degeneracy::kTooFewMatches;
    return;
  }
  cv::Mat inliers;
  const cv::Mat f = FitFundamental(fit1, fit2, options, &inliers);
  if (f.rows != 3 || f.cols != 3) {
    report.degeneracy = Degeneracy::kTooFewMatches;
    return;
  }
  report.fundamental = cv::Matx33d(f.ptr<double>());
  report.inliers = cv::countNonZero(inliers);
  cv::Vec3d singular;
  cv::SVD::compute(cv::Mat(report.fundamental), singular);
  if (singular[0] <= 0 || singular[1] / singular[0] < 1e-9) report.degeneracy = Degeneracy::kRankDeficientF;
  if (report.degeneracy == Degeneracy::kNone) CheckHomography(fit1, fit2, inliers, options, report);
  if (report.degeneracy != Degeneracy::kNone && report.degeneracy != Degeneracy::kHomography) return;
  report.has_geometry = true;
  double sum = 0;
  for (size_t k = 0; k < matches.size(); ++k) {
    const double d = report.degeneracy == Degeneracy::kHomography ? TransferDistance(report.homography, p1[k], p2[k])
                                                                  : EpipolarDistance(report.fundamental, p1[k], p2[k]);
    report.keypoints[static_cast<size_t>(matches[k].queryIdx)].distance = d;
    sum += d;
  }
  report.theta = options.fixed_theta ? *options.fixed_theta : sum / static_cast<double>(matches.size());
}

// The variant's label of keypoint i (its in_box, previous and distance already set).
void LabelKeypoint(const FilterInput& input, const FilterOptions& options, const FilterReport& report, size_t i,
                   KeypointDecision& k) {
  const bool matched = k.previous >= 0;
  switch (options.variant) {
    case Variant::kNone:
      k.label = Label::kStatic, k.reason = Reason::kKept;
      return;
    case Variant::kSemantic:
      k.label = k.in_box ? Label::kDynamic : Label::kStatic;
      k.reason = k.in_box ? Reason::kInBox : Reason::kOutsideBox;
      return;
    case Variant::kOracle: {
      DOE_CHECK(input.moving_mask != nullptr && !input.moving_mask->empty(), "the oracle needs the moving mask");
      const cv::Point2f& p = (*input.current)[i].pt;
      const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, input.moving_mask->cols - 1);
      const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, input.moving_mask->rows - 1);
      k.label = input.moving_mask->at<uint8_t>(y, x) ? Label::kDynamic : Label::kStatic;
      k.reason = Reason::kGroundTruth;
      return;
    }
    case Variant::kDoePlus:
      DOE_CHECK(false, "doe+ is labelled by RunDepthMotion");
      return;
    case Variant::kGeometric:
    case Variant::kDoe: {
      const bool boxes_count = options.variant == Variant::kDoe;
      if (!report.has_geometry) {
        k.label = boxes_count && k.in_box ? Label::kDynamic : Label::kStatic;
        k.reason = Reason::kNoGeometry;
      } else if (!matched) {
        k.label = boxes_count && k.in_box ? Label::kDynamic : Label::kStatic;
        k.reason = Reason::kUnmatched;
      } else {
        // Algorithm 1: the same epipolar test inside a box (D <= theta recovers a static point) and
        // outside every box.
        k.label = k.distance > report.theta ? Label::kDynamic : Label::kStatic;
        k.reason = Reason::kEpipolar;
      }
      return;
    }
  }
}

}  // namespace

bool InBox(const cv::Point2f& p, const std::vector<cv::Rect2d>& boxes) {
  for (const cv::Rect2d& b : boxes)
    if (p.x >= b.x && p.x < b.x + b.width && p.y >= b.y && p.y < b.y + b.height) return true;
  return false;
}

FilterReport DynamicFilter::Run(const FilterInput& input) const {
  DOE_CHECK(input.current != nullptr, "the filter needs the current keypoints");
  DOE_CHECK(!input.current_points || input.current_points->size() == input.current->size(),
            "one undistorted position per current keypoint");
  DOE_CHECK(!input.previous_points || (input.previous && input.previous_points->size() == input.previous->size()),
            "one undistorted position per previous keypoint");
  const std::vector<cv::KeyPoint>& current = *input.current;
  FilterReport report;
  report.keypoints.resize(current.size());
  const std::vector<cv::Rect2d> boxes =
      input.detections ? SelectDynamicBoxes(*input.detections, options_) : std::vector<cv::Rect2d>{};
  for (size_t i = 0; i < current.size(); ++i) report.keypoints[i].in_box = InBox(current[i].pt, boxes);
  const std::vector<cv::DMatch> matches = CollectMatches(input, report);
  report.matches = static_cast<int>(matches.size());
  if (options_.variant == Variant::kGeometric || options_.variant == Variant::kDoe)
    EstimateGeometry(input, matches, options_, report);
  if (options_.variant == Variant::kDoePlus) RunDepthMotion(input, options_, report);
  for (size_t i = 0; i < current.size(); ++i) {
    if (options_.variant != Variant::kDoePlus) LabelKeypoint(input, options_, report, i, report.keypoints[i]);
    (report.keypoints[i].label == Label::kDynamic ? report.dynamic_count : report.static_count) += 1;
  }
  return report;
}

}  // namespace doe::filter
