#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <set>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/text.h"

namespace doe {

namespace {

double Median(std::vector<double> values) { return Percentile(std::move(values), 0.5); }

std::string FormatSeconds(double s) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g s", s);
  return buffer;
}

}  // namespace

double Percentile(std::vector<double> values, double q) {
  DOE_CHECK(!values.empty(), "a percentile of no values");
  DOE_CHECK(q >= 0 && q <= 1, "a quantile in [0, 1]");
  const double h = q * static_cast<double>(values.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(h));
  const double f = h - static_cast<double>(i);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(i);
  std::nth_element(values.begin(), at, values.end());
  const double lower = *at;
  if (f == 0) return lower;
  const double upper = *std::min_element(at + 1, values.end());
  return (1 - f) * lower + f * upper;  // at f = 0.5 exactly 0.5 (lower + upper)
}

ErrorStats ErrorStats::Of(std::vector<double> values) {
  DOE_CHECK(!values.empty(), "ErrorStats of no values");
  ErrorStats s;
  s.count = values.size();
  const double n = static_cast<double>(values.size());
  double sum = 0, sum_squares = 0;
  for (double v : values) sum += v, sum_squares += v * v;
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_squares / n);
  double variance = 0;
  for (double v : values) variance += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(variance / n);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo, s.max = *hi;
  s.median = Median(std::move(values));
  return s;
}

const char* AlignmentName(Alignment alignment) {
  switch (alignment) {
    case Alignment::kSe3: return "se3";
    case Alignment::kSim3: return "sim3";
    case Alignment::kNone: return "none";
  }
  return "?";
}

const char* ConventionName(Convention convention) { return convention == Convention::kEvo ? "evo" : "tum"; }

void AteOptions::Check() const {
  if (!(std::isfinite(max_difference) && max_difference > 0))
    throw InputError("max difference must be a positive number of seconds, got " +
                     FormatNumber(max_difference));
  if (!std::isfinite(offset)) throw InputError("offset must be finite");
}

void RpeOptions::Check() const {
  if (!(std::isfinite(delta) && delta > 0))
    throw InputError("delta must be a positive number, got " + FormatNumber(delta));
  if (unit == DeltaUnit::kFrames && delta != std::floor(delta))
    throw InputError("delta in frames must be a whole number, got " + FormatNumber(delta));
  if (!std::isfinite(offset)) throw InputError("offset must be finite");
  if (convention == Convention::kEvo && unit != DeltaUnit::kFrames)
    throw InputError("the evo convention measures the RPE delta in frames (evo_rpe --delta_unit f): use --delta-unit f");
  if (convention == Convention::kEvo && !(std::isfinite(max_difference) && max_difference > 0))
    throw InputError("max difference must be a positive number of seconds, got " + FormatNumber(max_difference));
}

AteResult ComputeAte(const Trajectory& ground_truth, const Trajectory& estimate,
                     const AteOptions& options) {
  options.Check();
  AteResult result;
  result.matches = options.convention == Convention::kEvo
                       ? AssociateStampsEvo(ground_truth.stamps, estimate.stamps, options.offset, options.max_difference)
                       : AssociateStamps(ground_truth.stamps, estimate.stamps, options.offset, options.max_difference);
  if (result.matches.empty()) {
    throw InputError("no estimated timestamp lies within " + FormatSeconds(options.max_difference) +
                     " of a ground-truth timestamp (ground truth " +
                     FormatSeconds(ground_truth.stamps.front()) + " to " +
                     FormatSeconds(ground_truth.stamps.back()) + ", estimate " +
                     FormatSeconds(estimate.stamps.front()) + " to " +
                     FormatSeconds(estimate.stamps.back()) +
                     "): are they of the same sequence? (--offset shifts the estimate)");
  }
  const size_t n = result.matches.size();
  if (options.alignment != Alignment::kNone && n < 3) {
    throw InputError("only " + std::to_string(n) + " pose pair(s) associate; " +
                     AlignmentName(options.alignment) + " alignment needs at least 3 (or use --align none)");
  }

  Eigen::Matrix3Xd gt(3, n), est(3, n);
  for (size_t k = 0; k < n; ++k) {
    gt.col(static_cast<Eigen::Index>(k)) = ground_truth.poses[result.matches[k].first].translation();
    est.col(static_cast<Eigen::Index>(k)) = estimate.poses[result.matches[k].second].translation();
  }

  // Sim(3)'s scale divides by the spread of the estimate's positions: with all of them at one point
  // (a camera that never moved, as estimated) it is 0 / 0, and Umeyama's closed form gives NaN
  // everywhere. Found by a property test (tests/property/eval_properties.cc).
  if (options.alignment == Alignment::kSim3) {
    const Eigen::Vector3d mean = est.rowwise().mean();
    const double spread = std::sqrt((est.colwise() - mean).squaredNorm() / static_cast<double>(n));
    if (!(spread > 0.0))
      throw InputError("sim3 alignment: all " + std::to_string(n) +
                       " associated estimate positions are the same point, so the scale is undefined (use --align "
                       "se3 or none)");
  }
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  if (options.alignment != Alignment::kNone)
    transform = Eigen::umeyama(est, gt, options.alignment == Alignment::kSim3);
  const Eigen::Matrix3d scaled_rotation = transform.topLeftCorner<3, 3>();
  result.scale = options.alignment == Alignment::kSim3 ? std::cbrt(scaled_rotation.determinant()) : 1.0;
  result.gt_from_estimate = Pose::Identity();
  result.gt_from_estimate.linear() = scaled_rotation / result.scale;
  result.gt_from_estimate.translation() = transform.topRightCorner<3, 1>();

  result.errors.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    const Eigen::Vector3d aligned = scaled_rotation * est.col(c) + transform.topRightCorner<3, 1>();
    result.errors[k] = (aligned - gt.col(c)).norm();
  }
  result.stats = ErrorStats::Of(result.errors);
  return result;
}

namespace {

// The relative pose error of one pair. TUM (evaluate_rpe.py, ominus(a, b) = a^-1 b):
// ominus(ominus(E_j, E_i), ominus(G_j, G_i)) = (E_j^-1 E_i)^-1 (G_j^-1 G_i). evo (RPE.rpe_base):
// (G_i^-1 G_j)^-1 (E_i^-1 E_j). The two have the same rotation angle (they are conjugate) but not the
// same translation once the camera turns.
RpePair PairError(const Trajectory& ground_truth, const Trajectory& estimate, size_t i, size_t j, size_t gi,
                  size_t gj, Convention convention) {
  const Pose error =
      convention == Convention::kEvo
          ? Ominus(Ominus(ground_truth.poses[gi], ground_truth.poses[gj]), Ominus(estimate.poses[i], estimate.poses[j]))
          : Ominus(Ominus(estimate.poses[j], estimate.poses[i]), Ominus(ground_truth.poses[gj], ground_truth.poses[gi]));
  RpePair pair;
  pair.estimate_i = i, pair.estimate_j = j, pair.gt_i = gi, pair.gt_j = gj;
  pair.translation = error.translation().norm();
  pair.rotation_deg = RotationAngle(error.linear()) * 180.0 / std::numbers::pi;
  return pair;
}

void Summarise(RpeResult& result) {
  std::vector<double> translations, rotations;
  translations.reserve(result.pairs.size()), rotations.reserve(result.pairs.size());
  for (const RpePair& p : result.pairs) translations.push_back(p.translation), rotations.push_back(p.rotation_deg);
  result.translation = ErrorStats::Of(std::move(translations));
  result.rotation_deg = ErrorStats::Of(std::move(rotations));
}

// evo_rpe: associate, then the consecutive pairs (0, d), (d, 2d), ... of the associated poses.
RpeResult ComputeRpeEvo(const Trajectory& ground_truth, const Trajectory& estimate, const RpeOptions& options) {
  const std::vector<Match> matches =
      AssociateStampsEvo(ground_truth.stamps, estimate.stamps, options.offset, options.max_difference);
  if (matches.empty())
    throw InputError("RPE: no estimated timestamp lies within " + FormatSeconds(options.max_difference) +
                     " of a ground-truth timestamp: are they of the same sequence?");
  const size_t d = static_cast<size_t>(options.delta);
  RpeResult result;
  for (size_t a = 0; a + d < matches.size(); a += d) {
    const Match &i = matches[a], &j = matches[a + d];
    result.pairs.push_back(PairError(ground_truth, estimate, i.second, j.second, i.first, j.first, Convention::kEvo));
  }
  if (result.pairs.size() < 2) {
    throw InputError("RPE: fewer than 2 pose pairs at delta " + FormatNumber(options.delta) + " frames among " +
                     std::to_string(matches.size()) + " associated poses; try a smaller --delta");
  }
  Summarise(result);
  return result;
}

}  // namespace

RpeResult ComputeRpe(const Trajectory& ground_truth, const Trajectory& estimate,
                     const RpeOptions& options) {
  options.Check();
  if (options.convention == Convention::kEvo) return ComputeRpeEvo(ground_truth, estimate, options);
  if (ground_truth.size() < 2) throw InputError("RPE needs at least 2 ground-truth poses");
  const std::vector<double>& gt_stamps = ground_truth.stamps;
  const std::vector<double>& est_stamps = estimate.stamps;

  // The tool's overlap check: estimated stamps that map to a ground-truth stamp and back.
  std::set<double> overlapping;
  for (double t : est_stamps) {
    const double t_gt = gt_stamps[FindClosestIndex(gt_stamps, t + options.offset)];
    overlapping.insert(est_stamps[FindClosestIndex(est_stamps, t_gt - options.offset)]);
    if (overlapping.size() >= 2) break;
  }
  if (overlapping.size() < 2) {
    throw InputError(
        "RPE: the timestamps of ground truth and estimate barely overlap; are they of the same sequence?");
  }

  // The index that delta is measured in: stamps (seconds) or positions (frames).
  std::vector<double> index;
  if (options.unit == DeltaUnit::kSeconds) {
    index = est_stamps;
  } else {
    index.resize(est_stamps.size());
    std::iota(index.begin(), index.end(), 0.0);
  }

  std::vector<double> intervals(gt_stamps.size() - 1);
  for (size_t k = 0; k + 1 < gt_stamps.size(); ++k) intervals[k] = gt_stamps[k + 1] - gt_stamps[k];
  const double max_gt_gap = 2.0 * Median(intervals);

  RpeResult result;
  const size_t last = est_stamps.size() - 1;
  for (size_t i = 0; i < est_stamps.size(); ++i) {
    const size_t j = FindClosestIndex(index, index[i] + options.delta);
    if (j == last) continue;
    const double ti = est_stamps[i] + options.offset;
    const double tj = est_stamps[j] + options.offset;
    const size_t gi = FindClosestIndex(gt_stamps, ti);
    const size_t gj = FindClosestIndex(gt_stamps, tj);
    if (std::abs(gt_stamps[gi] - ti) > max_gt_gap || std::abs(gt_stamps[gj] - tj) > max_gt_gap) continue;

    result.pairs.push_back(PairError(ground_truth, estimate, i, j, gi, gj, Convention::kTum));
  }
  if (result.pairs.size() < 2) {
    throw InputError("RPE: fewer than 2 pose pairs at delta " + FormatNumber(options.delta) +
                     (options.unit == DeltaUnit::kSeconds ? " s" : " frames") +
                     " have ground truth (estimate spans " +
                     FormatSeconds(est_stamps.back() - est_stamps.front()) + "); try a smaller --delta");
  }
  Summarise(result);
  return result;
}

}  // namespace doe
