#include "filter/depth_motion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/detections.h"
#include "core/error.h"
#include "core/rounding.h"

namespace doe::filter {

namespace {
// Lucas-Kanade: window (pixels), pyramid levels above the finest, iterations per level and the step
// (pixels) that ends them.
constexpr int kLkWindow = 9, kLkLevels = 2, kLkIterations = 5;
constexpr double kLkEpsilon = 0.03;
// The finest level alone explains a track at the prediction when its patch error is at most
// ratio x the free search's + slack (grey levels).
constexpr double kExplainedRatio = 1.2, kExplainedSlack = 1.0;
}  // namespace

float ReliableDepth(const cv::Mat1f& depth, const cv::Point2f& p) {
  const int x = RoundToInt(p.x), y = RoundToInt(p.y);
  std::array<float, 9> values{};
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    const int v = y + dy;
    if (v < 0 || v >= depth.rows) continue;
    const float* row = depth[v];
    for (int dx = -1; dx <= 1; ++dx) {
      const int u = x + dx;
      if (u < 0 || u >= depth.cols) continue;
      const float z = row[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      // Insertion into the sorted prefix: at most nine values.
      int at = n++;
      for (; at > 0 && values[static_cast<size_t>(at - 1)] > z; --at) values[static_cast<size_t>(at)] = values[static_cast<size_t>(at - 1)];
      values[static_cast<size_t>(at)] = z;
    }
  }
  if (n < 5) return 0.0f;
  const float spread = values[static_cast<size_t>(n - 1)] - values[0];
  const float median = values[static_cast<size_t>(n / 2)];  // the sorted order's middle
  if (spread > 0.05f + 0.05f * median) return 0.0f;
  return median;
}

void DepthRange(const cv::Mat1f& depth, const cv::Point2f& p, float* nearest, float* farthest, int radius) {
  const int x = RoundToInt(p.x), y = RoundToInt(p.y);
  *nearest = *farthest = 0.f;
  const int u0 = std::max(0, x - radius), u1 = std::min(depth.cols - 1, x + radius);
  const int v0 = std::max(0, y - radius), v1 = std::min(depth.rows - 1, y + radius);
  for (int v = v0; v <= v1; ++v) {
    const float* row = depth[v];
    for (int u = u0; u <= u1; ++u) {
      const float z = row[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      if (*nearest == 0.f || z < *nearest) *nearest = z;
      if (z > *farthest) *farthest = z;
    }
  }
}

namespace {

// The pyramid into `pyramid`, reusing its buffers where their sizes fit (grey: a buffer for the
// conversion from colour).
void BuildLkPyramid(const cv::Mat& image, cv::Mat& grey, std::vector<cv::Mat>& pyramid) {
  const cv::Mat* source = &image;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    source = &grey;
  }
  cv::buildOpticalFlowPyramid(*source, pyramid, cv::Size(kLkWindow, kLkWindow), kLkLevels);
}

}  // namespace

std::vector<cv::Mat> LkPyramid(const cv::Mat& image) {
  cv::Mat grey;
  std::vector<cv::Mat> pyramid;
  BuildLkPyramid(image, grey, pyramid);
  return pyramid;
}

void DepthMotionHistory::Prepare(const cv::Mat& image, const cv::Mat1f& depth, bool has_previous, FilterInput& input) {
  BuildLkPyramid(image, grey_, pyramid_);  // into the buffers of the frame before last
  depth_ = depth;
  const bool previous = has_previous && !older_.empty();
  input.current_depth = &depth_;
  input.previous_depth = previous ? &older_.front().depth : nullptr;
  input.current_pyramid = &pyramid_;
  input.previous_pyramid = previous ? &previous_pyramid_ : nullptr;
  input.previous_labels = previous ? &previous_labels_ : nullptr;
  input.previous_motion = previous && has_previous_motion_ ? &previous_motion_ : nullptr;
  input.previous_coasting = previous ? previous_coasting_ : 0;
  input.previous_drift = previous ? &previous_drift_ : nullptr;
  input.previous_depth_drift = previous ? &previous_depth_drift_ : nullptr;
  input.previous_boxes = previous ? &previous_boxes_ : nullptr;
  // The older frame baseline_frames back, with a pose for every frame after it.
  input.older_depth = nullptr;
  const size_t k = static_cast<size_t>(baseline_frames_);
  if (previous && k >= 2 && older_.size() >= k) {
    cv::Matx44d previous_from_older = cv::Matx44d::eye();
    bool chained = true;
    for (size_t j = 0; j + 1 < k; ++j) {  // frames previous, previous - 1, ..., older + 1
      chained = chained && older_[j].has_motion;
      previous_from_older = previous_from_older * older_[j].motion;
    }
    if (chained) input.older_depth = &older_[k - 1].depth, input.previous_from_older = previous_from_older;
  }
}

void DepthMotionHistory::Keep(const FilterReport& report) {
  std::swap(previous_pyramid_, pyramid_);  // pyramid_ keeps the old buffers for the next frame
  previous_labels_.resize(report.keypoints.size());
  for (size_t i = 0; i < report.keypoints.size(); ++i) previous_labels_[i] = report.keypoints[i].label;
  previous_motion_ = report.motion;
  has_previous_motion_ = report.has_geometry;
  previous_coasting_ = report.coasting;
  previous_drift_ = report.drift;
  previous_depth_drift_ = report.depth_drift;
  previous_boxes_ = report.boxes;
  // The depth into its own buffer (the caller's may change later): the oldest one's when the ring is full.
  Older entry;
  if (older_.size() >= static_cast<size_t>(std::max(baseline_frames_, 1))) entry = std::move(older_.back()), older_.pop_back();
  depth_.copyTo(entry.depth);
  entry.motion = report.motion;
  entry.has_motion = report.has_geometry && report.coasting == 0;  // a seen motion, not the prior standing in
  older_.push_front(std::move(entry));
}

namespace {

constexpr int kMinimumForPose = 6;
constexpr int kPoseMatches = 200;  // matches the pose is fitted on, at most
// Frames in a row the previous motion may stand in for a pose the images do not give (1 s at 30 Hz).
constexpr int kMaxCoasting = 30;
constexpr double kRefineRadii[] = {1.5, 0.8, 0.5};  // pixels: the tracks that refine a pose, in turn
constexpr size_t kRefineTracks = 200;                 // ... at most this many of them, evenly spread
constexpr int kRefineIterations = 10;                 // Levenberg-Marquardt iterations per radius
constexpr double kSamePriorM = 0.002, kSamePriorRad = 0.002;  // a fit this close to the prior is not compared

// [r | t] as a 4x4 matrix.
cv::Matx44d Motion(const cv::Matx33d& r, const cv::Vec3d& t) {
  return cv::Matx44d(r(0, 0), r(0, 1), r(0, 2), t[0], r(1, 0), r(1, 1), r(1, 2), t[1], r(2, 0), r(2, 1), r(2, 2), t[2], 0, 0, 0, 1);
}

// The angle (radians) of a rotation matrix.
double RotationAngle(const cv::Matx33d& r) { return std::acos(std::clamp((cv::trace(r) - 1) / 2, -1.0, 1.0)); }

struct Tested {
  bool tested = false;   // matched, with a reliable depth in the previous frame, and a pose
  bool moving = false;
  bool drifted = false;  // static in this frame's test, moving by its drift
  bool depth_drifted = false;  // ... by its depth drift
  bool long_baseline = false;  // ... by its depth against baseline_frames back
  Reason cause = Reason::kMotion3d;  // moving: what the first hypothesis found moving showed
  float depth = 0;       // reliable depth at the current keypoint (0 = none)
};

void RefinePose(const std::vector<cv::Point3f>& points, const std::vector<Eigen::Vector2d>& seen, double fx, double fy,
                int iterations, cv::Matx33d& rot, cv::Vec3d& trans);

bool Inside(const cv::Rect2d& box, const cv::Point2f& p) {
  return p.x >= box.x && p.x < box.x + box.width && p.y >= box.y && p.y < box.y + box.height;
}

constexpr int kFitRefineIterations = 20;  // Levenberg-Marquardt iterations on the PnP inliers

// The relative pose current_from_previous by PnP (USAC, seeded) on `object` / `image`, refined on its
// inliers by RefinePose; their number, 0 if there is no pose.
int FitPose(const std::vector<cv::Point3f>& object, const std::vector<cv::Point2f>& image, const cv::Matx33d& k,
            const FilterOptions& options, cv::Vec3d* rvec, cv::Vec3d* tvec) {
  if (static_cast<int>(object.size()) < kMinimumForPose) return 0;
  cv::UsacParams params = SeededUsac(options, options.reprojection_px);
  params.score = cv::SCORE_METHOD_MSAC;
  params.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  cv::Mat r, t, inliers;
  try {
    if (!cv::solvePnPRansac(object, image, cv::Mat(k), cv::noArray(), r, t, inliers, params)) return 0;
  } catch (const cv::Exception&) {
    return 0;
  }
  // OpenCV returns inlier indices (CV_32S); a 0/1 mask (CV_8U, one per point) is read as well.
  std::vector<size_t> kept;
  const cv::Mat flat = inliers.reshape(1, 1);
  if (flat.type() == CV_32S) {
    for (int i = 0; i < flat.cols; ++i) {
      const int idx = flat.at<int>(0, i);
      if (idx >= 0 && static_cast<size_t>(idx) < object.size()) kept.push_back(static_cast<size_t>(idx));
    }
  } else if (flat.type() == CV_8U && static_cast<size_t>(flat.cols) == object.size()) {
    for (int i = 0; i < flat.cols; ++i)
      if (flat.at<uint8_t>(0, i)) kept.push_back(static_cast<size_t>(i));
  }
  if (kept.size() < static_cast<size_t>(kMinimumForPose)) return 0;
  std::vector<cv::Point3f> in_object;
  std::vector<Eigen::Vector2d> seen;
  in_object.reserve(kept.size());
  seen.reserve(kept.size());
  for (size_t idx : kept) {
    in_object.push_back(object[idx]);
    seen.emplace_back((image[idx].x - k(0, 2)) / k(0, 0), (image[idx].y - k(1, 2)) / k(1, 1));
  }
  cv::Matx33d rot;
  cv::Vec3d trans(t.ptr<double>());
  cv::Rodrigues(cv::Vec3d(r.ptr<double>()), rot);
  RefinePose(in_object, seen, k(0, 0), k(1, 1), kFitRefineIterations, rot, trans);
  cv::Rodrigues(rot, *rvec);
  *tvec = trans;
  return static_cast<int>(kept.size());
}

// Levenberg-Marquardt on a pose (rot, trans) that maps `points` into a camera where they were seen at
// `seen` (normalised, undistorted image coordinates): the residuals are the reprojection errors in
// pixels (fx, fy times the normalised ones; exactly the pixel errors without lens distortion), the
// update is on the left, X' = exp(w) (R X + t) + v. A few hundred tracks fix the six parameters in a
// handful of iterations; in Eigen, about ten times faster here than cv::solvePnPRefineLM.
void RefinePose(const std::vector<cv::Point3f>& points, const std::vector<Eigen::Vector2d>& seen, double fx, double fy,
                int iterations, cv::Matx33d& rot, cv::Vec3d& trans) {
  Eigen::Matrix3d r;
  Eigen::Vector3d t(trans[0], trans[1], trans[2]);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = rot(a, b);
  auto cost_of = [&](const Eigen::Matrix3d& rr, const Eigen::Vector3d& tt) {
    double cost = 0;
    for (size_t n = 0; n < points.size(); ++n) {
      const Eigen::Vector3d x = rr * Eigen::Vector3d(points[n].x, points[n].y, points[n].z) + tt;
      if (x.z() <= 1e-6) return std::numeric_limits<double>::infinity();
      const double ex = fx * (x.x() / x.z() - seen[n].x()), ey = fy * (x.y() / x.z() - seen[n].y());
      cost += ex * ex + ey * ey;
    }
    return cost;
  };
  double cost = cost_of(r, t), lambda = 1e-3;
  bool done = !std::isfinite(cost);
  for (int iteration = 0; iteration < iterations && !done; ++iteration) {
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t n = 0; n < points.size(); ++n) {
      const Eigen::Vector3d x = r * Eigen::Vector3d(points[n].x, points[n].y, points[n].z) + t;
      const double iz = 1.0 / x.z(), iz2 = iz * iz;
      const Eigen::Vector2d e(fx * (x.x() * iz - seen[n].x()), fy * (x.y() * iz - seen[n].y()));
      Eigen::Matrix<double, 2, 3> dp;  // d pixel / d X'
      dp << fx * iz, 0, -fx * x.x() * iz2, 0, fy * iz, -fy * x.y() * iz2;
      Eigen::Matrix3d skew;  // d X' / d w = -[X']x
      skew << 0, x.z(), -x.y(), -x.z(), 0, x.x(), x.y(), -x.x(), 0;
      Eigen::Matrix<double, 2, 6> j;
      j << dp * skew, dp;
      h.noalias() += j.transpose() * j;
      g.noalias() += j.transpose() * e;
    }
    for (;;) {
      Eigen::Matrix<double, 6, 6> damped = h;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, 6, 1> step = damped.ldlt().solve(-g);
      const Eigen::Vector3d w = step.head<3>();
      const Eigen::Matrix3d dr = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d r_new = dr * r;
      const Eigen::Vector3d t_new = dr * t + step.tail<3>();
      const double cost_new = cost_of(r_new, t_new);
      if (cost_new <= cost) {
        r = r_new, t = t_new;
        const bool converged = step.norm() < 1e-10 || cost - cost_new <= 1e-12 * cost;
        cost = cost_new;
        lambda = std::max(lambda / 10, 1e-9);
        done = converged;
        break;
      }
      lambda *= 10;
      if (lambda > 1e6) {
        done = true;  // no step lowers the cost
        break;
      }
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) rot(a, b) = r(a, b);
  trans = cv::Vec3d(t.x(), t.y(), t.z());
}

}  // namespace

void RunDepthMotion(const FilterInput& input, const FilterOptions& options, FilterReport& report) {
  DOE_CHECK(options.camera.has_value(), "doe+ needs the camera");
  DOE_CHECK(input.current_depth != nullptr && !input.current_depth->empty(), "doe+ needs the current depth");
  const std::vector<cv::KeyPoint>& current = *input.current;
  const PinholeCamera& cam = *options.camera;
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  std::vector<Tested> tested(current.size());
  for (size_t i = 0; i < current.size(); ++i) tested[i].depth = ReliableDepth(*input.current_depth, current[i].pt);

  // 1. The relative pose, from the matches with a reliable previous depth: on those whose previous
  // keypoint was static (in a box or not), else on those outside the boxes, else on all.
  struct Candidate {
    size_t current;
    cv::Point3f previous_point;  // in the previous camera frame
    cv::Point2f image;           // current geometry position
    int tier;                    // 0 previously static, 1 outside the boxes, 2 in a box
  };
  std::vector<Candidate> candidates;
  const bool have_previous = input.previous && input.previous_depth && !input.previous_depth->empty();
  if (have_previous) {
    for (size_t i = 0; i < current.size(); ++i) {
      const int j = report.keypoints[i].previous;
      if (j < 0) continue;
      const float z = ReliableDepth(*input.previous_depth, (*input.previous)[static_cast<size_t>(j)].pt);
      if (z <= 0) continue;
      const cv::Point2f a = GeometryPoint(*input.previous, input.previous_points, j);
      const cv::Point3f x(static_cast<float>((a.x - cam.cx) / cam.fx * z), static_cast<float>((a.y - cam.cy) / cam.fy * z), z);
      int tier = report.keypoints[i].in_box ? 2 : 1;
      if (options.plus_history && input.previous_labels && static_cast<size_t>(j) < input.previous_labels->size() &&
          (*input.previous_labels)[static_cast<size_t>(j)] == Label::kStatic)
        tier = 0;
      candidates.push_back({i, x, GeometryPoint(current, input.current_points, static_cast<int>(i)), tier});
    }
  }
  int tiers[3] = {0, 0, 0}, outside = 0;
  for (const Candidate& c : candidates) ++tiers[c.tier], outside += !report.keypoints[c.current].in_box;
  const int max_tier = tiers[0] >= options.min_matches_for_f ? 0 : tiers[0] + tiers[1] >= options.min_matches_for_f ? 1 : 2;
  const std::vector<cv::Rect2d> boxes =
      input.detections ? SelectDynamicBoxes(*input.detections, options) : std::vector<cv::Rect2d>{};
  // Each box's near layer: the near quarter of its keypoints' depths, where a person stands in front
  // of the background (0: no depth in the box). Used by the fit below and by the regions (step 2).
  std::vector<float> box_near(boxes.size(), 0.f);
  {
    std::vector<float> depths;
    for (size_t b = 0; b < boxes.size(); ++b) {
      depths.clear();
      for (size_t i = 0; i < current.size(); ++i)
        if (Inside(boxes[b], current[i].pt) && tested[i].depth > 0) depths.push_back(tested[i].depth);
      if (depths.empty()) continue;
      std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 4), depths.end());
      box_near[b] = depths[depths.size() / 4];
    }
  }
  // Fitted on what was static, the pose would follow a person who sat still and now gets up (their
  // keypoints were static a frame ago): with enough static matches outside the boxes, those on a box's
  // near layer - its near-quarter depth + layer_m, or without a depth - are left out of the fit.
  if (options.plus_near_layer && max_tier == 0) {
    int static_outside = 0;
    for (const Candidate& c : candidates) static_outside += c.tier == 0 && !report.keypoints[c.current].in_box;
    if (static_outside >= std::max(options.fit_outside_min, options.min_matches_for_f)) {
      for (size_t b = 0; b < boxes.size(); ++b) {
        if (box_near[b] <= 0) continue;
        for (Candidate& c : candidates) {
          const float z = tested[c.current].depth;
          if (c.tier == 0 && Inside(boxes[b], current[c.current].pt) && (z <= 0 || z <= box_near[b] + options.layer_m))
            c.tier = 1;
        }
      }
    }
  }
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  int eligible = 0;
  for (const Candidate& c : candidates) eligible += c.tier <= max_tier;
  // An even subsample of at most kPoseMatches: RANSAC's cost grows with them, its pose does not gain.
  const int pose_stride = std::max(1, (eligible + kPoseMatches - 1) / kPoseMatches);
  int taken = 0;
  for (const Candidate& c : candidates)
    if (c.tier <= max_tier && taken++ % pose_stride == 0) object.push_back(c.previous_point), image.push_back(c.image);
  report.matches_outside_boxes = outside;
  report.f_from_all_matches = max_tier == 2;
  cv::Vec3d rvec, tvec;
  cv::Matx33d r = cv::Matx33d::eye();
  const bool have_prior = options.plus_prior && input.previous_motion != nullptr;
  const bool may_coast = have_prior && input.previous_coasting < kMaxCoasting;
  const bool can_track = options.plus_tracking && have_previous && input.current_pyramid && input.previous_pyramid &&
                         !input.current_pyramid->empty() && !input.previous_pyramid->empty();
  report.inliers = FitPose(object, image, k, options, &rvec, &tvec);
  report.has_geometry = report.inliers > 0;
  if (report.has_geometry) cv::Rodrigues(rvec, r);
  // Without a fit (the view full of a mover, or of nothing), the previous motion stands in for a while.
  if (!report.has_geometry && may_coast) {
    const cv::Matx44d& m = *input.previous_motion;
    r = m.get_minor<3, 3>(0, 0);
    tvec = cv::Vec3d(m(0, 3), m(1, 3), m(2, 3));
    report.has_geometry = true;
    report.coasting = input.previous_coasting + 1;
  }
  if (!report.has_geometry) report.degeneracy = Degeneracy::kTooFewMatches;
  report.motion = Motion(r, tvec);
  // The depth residual of a moving keypoint at a depth z (metres).
  auto depth_tolerance = [&](double z) { return options.depth_base + options.depth_quadratic * z * z; };
  auto depth_moves = [&](double predicted, double measured) { return std::abs(predicted - measured) > depth_tolerance(measured); };

  // 2. The 3-D motion test. With the images' pyramids, every keypoint with a depth is back-projected,
  // moved into the previous frame by the pose, and tracked (pyramidal Lucas-Kanade, started at that
  // prediction) into the previous image: a static point is found where predicted, a moving one away
  // from it (pixels), or at another depth. Without the pyramids, the matched previous keypoints are
  // moved into the current frame instead.
  const bool track = can_track && report.has_geometry;
  if (track) {
    // Hypotheses: the keypoint's reliable depth, or on a depth edge the nearest and the farthest of
    // its neighbourhood (the keypoint lies on one side: static if either side explains it).
    struct Hypothesis {
      size_t keypoint;
      cv::Point3f point;  // in the current camera frame
    };
    std::vector<Hypothesis> hypotheses;
    for (size_t i = 0; i < current.size(); ++i) {
      float depths[2] = {tested[i].depth, 0.f};
      if (depths[0] <= 0) DepthRange(*input.current_depth, current[i].pt, &depths[0], &depths[1]);
      for (float z : depths) {
        if (z <= 0) continue;
        const Eigen::Vector3d x = cam.BackProject(Eigen::Vector2d(current[i].pt.x, current[i].pt.y), z);
        hypotheses.push_back({i, cv::Point3f(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()))});
      }
    }
    // The pose previous_from_current, and each hypothesis' predicted previous pixel and depth under it.
    cv::Matx33d rb = r.t();
    cv::Vec3d tb = -(rb * tvec);
    std::vector<cv::Point2f> prediction(hypotheses.size());
    std::vector<float> predicted_depth(hypotheses.size());
    std::vector<bool> visible(hypotheses.size());
    auto predict = [&] {
      for (size_t n = 0; n < hypotheses.size(); ++n) {
        const cv::Point3f& x = hypotheses[n].point;
        const cv::Vec3d xp = rb * cv::Vec3d(x.x, x.y, x.z) + tb;
        visible[n] = xp[2] > 0.05;
        if (!visible[n]) continue;
        const Eigen::Vector2d q = cam.Project(Eigen::Vector3d(xp[0], xp[1], xp[2]));
        visible[n] = cam.InImage(q, 1.0);
        prediction[n] = cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
        predicted_depth[n] = static_cast<float>(xp[2]);
      }
    };
    // What the previous frame saw where the point would have been if static: something nearer (the
    // point was hidden: no verdict), something farther (free space where the point should have been:
    // it moved), or the same surface (the image decides).
    enum class There { kHidden, kFreeSpace, kSameSurface };
    auto there = [&](size_t n) {
      float nearest = 0, farthest = 0;
      DepthRange(*input.previous_depth, prediction[n], &nearest, &farthest);
      const double z = predicted_depth[n], tolerance = options.surface_base + options.surface_quadratic * z * z;
      if (nearest > 0 && nearest < z - tolerance) return There::kHidden;
      if (nearest > z + tolerance) return There::kFreeSpace;
      return There::kSameSurface;
    };
    // A point's previous pixel under a pose previous_from_current (false when behind or outside).
    auto project = [&](const cv::Matx33d& rot, const cv::Vec3d& trans, const cv::Point3f& x, cv::Point2f* q) {
      const cv::Vec3d xp = rot * cv::Vec3d(x.x, x.y, x.z) + trans;
      if (xp[2] <= 0.05) return false;
      const Eigen::Vector2d p = cam.Project(Eigen::Vector3d(xp[0], xp[1], xp[2]));
      *q = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
      return cam.InImage(p, 1.0);
    };
    // The previous frame's motion (constant velocity) as previous_from_current, and its translation
    // current_from_previous.
    const cv::Vec3d prior_translation = have_prior ? cv::Vec3d((*input.previous_motion)(0, 3), (*input.previous_motion)(1, 3), (*input.previous_motion)(2, 3)) : cv::Vec3d();
    const cv::Matx33d rp = have_prior ? cv::Matx33d(input.previous_motion->get_minor<3, 3>(0, 0)).t() : cv::Matx33d::eye();
    const cv::Vec3d tp = -(rp * prior_translation);
    predict();
    // Lucas-Kanade starts at the prediction of the prior where there is one (it converges on the
    // image either way; the prior is what a static point follows when the fit went to a mover).
    std::vector<size_t> which;  // hypotheses tracked
    std::vector<cv::Point2f> from, to;
    for (size_t n = 0; n < hypotheses.size(); ++n) {
      if (!visible[n]) continue;
      cv::Point2f start = prediction[n];
      if (have_prior) project(rp, tp, hypotheses[n].point, &start);
      which.push_back(n), from.push_back(current[hypotheses[n].keypoint].pt), to.push_back(start);
    }
    std::vector<uchar> status;
    std::vector<float> error;
    if (!which.empty()) {
      cv::calcOpticalFlowPyrLK(*input.current_pyramid, *input.previous_pyramid, from, to, status, error,
                               cv::Size(kLkWindow, kLkWindow), kLkLevels,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, kLkIterations, kLkEpsilon),
                               cv::OPTFLOW_USE_INITIAL_FLOW);
    }
    // The tracks are denser and finer than the ORB matches: a pose is refined on those that agree with
    // it, within radii that shrink (the last is near the tracks' precision, where a mover's motion and
    // the camera's part even where far background cannot tell a rotation from a translation). The
    // support is the number agreeing at the last radius.
    auto refine = [&](cv::Matx33d& rot, cv::Vec3d& trans) {
      size_t support = 0;
      for (double radius : kRefineRadii) {
        std::vector<cv::Point3f> agreeing;
        std::vector<cv::Point2f> found;
        for (size_t m = 0; m < which.size(); ++m) {
          cv::Point2f q;
          if (!status[m] || !project(rot, trans, hypotheses[which[m]].point, &q) || cv::norm(to[m] - q) > radius) continue;
          agreeing.push_back(hypotheses[which[m]].point), found.push_back(to[m]);
        }
        support = agreeing.size();
        if (static_cast<int>(support) < options.min_matches_for_f) break;
        // Refined on an even subsample: the tracks are precise, a few hundred fix six parameters.
        const size_t stride = (agreeing.size() + kRefineTracks - 1) / kRefineTracks;
        for (size_t a = 0; a * stride < agreeing.size(); ++a) agreeing[a] = agreeing[a * stride], found[a] = found[a * stride];
        agreeing.resize((agreeing.size() + stride - 1) / stride), found.resize(agreeing.size());
        std::vector<Eigen::Vector2d> seen(found.size());
        for (size_t a = 0; a < found.size(); ++a) {
          const Eigen::Vector2d normalised((found[a].x - cam.cx) / cam.fx, (found[a].y - cam.cy) / cam.fy);
          seen[a] = cam.distortion.IsZero() ? normalised : cam.distortion.Remove(normalised);
        }
        RefinePose(agreeing, seen, cam.fx, cam.fy, kRefineIterations, rot, trans);
      }
      return support;
    };
    // How far a pose's translation (rot, trans: previous_from_current) is from the prior's, in metres.
    auto off_prior = [&](const cv::Matx33d& rot, const cv::Vec3d& trans) { return cv::norm(-(rot.t() * trans) - prior_translation); };
    auto jumps = [&](const cv::Matx33d& rot, const cv::Vec3d& trans) { return off_prior(rot, trans) > options.velocity_jump_m; };
    const size_t support = refine(rb, tb);
    // Standing in for a missing fit, the prior must not be carried off to a mover's motion by the
    // tracks it is refined on (a mover filling the view agrees with it near its centre).
    if (report.coasting > 0 && jumps(rb, tb)) rb = rp, tb = tp;
    // The fit against the prior: the prior wins with more support, or when the fit would be a jump in
    // velocity no hand-held or robot camera makes in one frame (a mover's motion) and the prior keeps
    // some support (the background is still seen). Where it has none, the prior itself stands in for
    // up to kMaxCoasting frames.
    // A fit within a few millimetres and milliradians of the prior is the prior refined already.
    const bool near_prior = have_prior && off_prior(rb, tb) <= kSamePriorM &&
                            RotationAngle(rb * rp.t()) <= kSamePriorRad;
    if (have_prior && report.coasting == 0 && !near_prior) {
      cv::Matx33d rq = rp;
      cv::Vec3d tq = tp;
      const size_t prior_support = refine(rq, tq);
      // The prior is seen when enough tracks agree with it and refining on them did not carry it
      // off to the fit's motion (a mover filling the view also agrees with the prior near its centre).
      const bool jump = jumps(rb, tb), prior_seen = static_cast<int>(prior_support) >= options.min_matches_for_f && !jumps(rq, tq);
      if (!jump ? prior_support > support : prior_seen) {
        rb = rq, tb = tq;
      } else if (jump && may_coast) {
        rb = rp, tb = tp;
        report.coasting = input.previous_coasting + 1;
      }
    }
    report.motion = Motion(rb.t(), -(rb.t() * tb));
    predict();
    // The static hypothesis on its own, for the tracks found away from the prediction: Lucas-Kanade on
    // the finest level only, from the prediction (it can move a few pixels at most). Where it finds
    // the patch as well as the free search did, the keypoint is static - the free search can be
    // pulled away by a strong moving edge nearby.
    std::vector<size_t> away;  // into which
    std::vector<cv::Point2f> away_from, local;
    for (size_t m = 0; m < which.size(); ++m)
      if (status[m] && cv::norm(to[m] - prediction[which[m]]) > options.track_px)
        away.push_back(m), away_from.push_back(from[m]), local.push_back(prediction[which[m]]);
    std::vector<uchar> local_status;
    std::vector<float> local_error;
    if (!away.empty())
      cv::calcOpticalFlowPyrLK(*input.current_pyramid, *input.previous_pyramid, away_from, local, local_status, local_error,
                               cv::Size(kLkWindow, kLkWindow), 0,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, kLkIterations, kLkEpsilon),
                               cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<int> tracked(hypotheses.size(), -1), explained(which.size(), 0);
    for (size_t m = 0; m < which.size(); ++m) tracked[which[m]] = static_cast<int>(m);
    for (size_t a = 0; a < away.size(); ++a) {
      const size_t m = away[a];
      explained[m] = local_status[a] && cv::norm(local[a] - prediction[which[m]]) <= options.track_px &&
                     local_error[a] <= kExplainedRatio * error[m] + kExplainedSlack;
    }
    // Per keypoint: static if one hypothesis is, moving if every tested one moves.
    std::vector<int> verdicts(current.size(), 0);  // bit 1: a hypothesis static, bit 2: one moving
    std::vector<double> residuals(current.size(), -1.0);
    std::vector<cv::Point2f> offsets(current.size(), cv::Point2f(0, 0));  // of the best hypothesis
    std::vector<float> depth_offsets(current.size(), 0.f);  // measured - predicted previous depth, of the best hypothesis
    for (size_t n = 0; n < hypotheses.size(); ++n) {
      if (!visible[n]) continue;
      const There seen = there(n);
      int& verdict = verdicts[hypotheses[n].keypoint];
      if (seen == There::kHidden) continue;
      if (seen == There::kFreeSpace) {
        if (!(verdict & 2)) tested[hypotheses[n].keypoint].cause = Reason::kFreeSpace;
        verdict |= 2;
        continue;
      }
      const int m = tracked[n];
      if (m < 0 || !status[static_cast<size_t>(m)]) continue;
      const size_t mu = static_cast<size_t>(m);
      const double z = predicted_depth[n], tolerance = options.surface_base + options.surface_quadratic * z * z;
      const double residual = cv::norm(to[mu] - prediction[n]);
      // The image: found away from the prediction, unless the finest level alone explains it there;
      // no verdict from the image where the window straddles a depth edge.
      const bool image_moves = residual > options.track_px && !explained[mu];
      if (image_moves) {
        float window_near = 0, window_far = 0;
        DepthRange(*input.current_depth, from[mu], &window_near, &window_far, kLkWindow / 2);
        if (window_far - window_near > tolerance) continue;
      }
      // The depth where the point was found: finer than the surface test above.
      const cv::Point2f found = image_moves ? to[mu] : prediction[n];
      const float z_previous = cam.InImage(Eigen::Vector2d(found.x, found.y)) ? ReliableDepth(*input.previous_depth, found) : 0.f;
      bool depth_says_moves = z_previous > 0 && depth_moves(z, z_previous);
      if (depth_says_moves && options.plus_depth_edges && !report.keypoints[hypotheses[n].keypoint].in_box) {
        // Depth steps within a pixel: the keypoint's depth is the median of its 3 x 3, the previous
        // one that of the prediction's, and on a step a fraction of a pixel picks the side (a reliable
        // 3 x 3 may hold a step of 5 cm + 5 %: 28 cm at 4.7 m, against a tolerance of 7.6 cm; a
        // keypoint on a larger step has the nearest and the farthest depth around it as its
        // hypotheses). So outside the boxes, where nothing is expected to move, the depth moves only
        // when it lies beyond every depth of the prediction's 3 x 3 by the tolerance. Inside them the
        // median's residual stays evidence enough: a body's parts are depth steps too.
        float nearest = 0, farthest = 0;
        DepthRange(*input.previous_depth, found, &nearest, &farthest);
        const double tolerance_there = depth_tolerance(z_previous);
        depth_says_moves = z < nearest - tolerance_there || z > farthest + tolerance_there;
      }
      const bool moves = image_moves || depth_says_moves;
      if (moves && !(verdict & 2)) tested[hypotheses[n].keypoint].cause = image_moves ? Reason::kImageMotion : Reason::kDepthMotion;
      verdict |= moves ? 2 : 1;
      double& best = residuals[hypotheses[n].keypoint];
      if (best < 0 || residual < best) {
        best = residual, offsets[hypotheses[n].keypoint] = to[mu] - prediction[n];
        depth_offsets[hypotheses[n].keypoint] = z_previous > 0 ? static_cast<float>(z_previous - z) : 0.f;
      }
    }
    // The drift: a surface moving too slowly for one frame's residual adds it up along its matches
    // (outside the boxes, where nothing else would catch it).
    report.drift.assign(current.size(), cv::Point2f(0, 0));
    report.depth_drift.assign(current.size(), 0.f);
    for (size_t i = 0; i < current.size(); ++i) {
      if (!verdicts[i]) continue;
      const int j = report.keypoints[i].previous;
      cv::Point2f drift = offsets[i];
      const size_t jj = static_cast<size_t>(j);
      if (j >= 0 && input.previous_drift && jj < input.previous_drift->size())
        drift += static_cast<float>(options.drift_decay) * (*input.previous_drift)[jj];
      tested[i].tested = true;
      tested[i].moving = !(verdicts[i] & 1);
      // Kept for the next frame only where this frame's test found no motion: a keypoint the test
      // flags carries nothing on (a wrong match must not hand its residual to a static point).
      report.drift[i] = tested[i].moving ? cv::Point2f(0, 0) : drift;
      // The same along the depth, inside the boxes (a person walking at the camera far off).
      float depth_drift = depth_offsets[i];
      if (j >= 0 && input.previous_depth_drift && jj < input.previous_depth_drift->size())
        depth_drift += static_cast<float>(options.drift_decay) * (*input.previous_depth_drift)[jj];
      report.depth_drift[i] = tested[i].moving ? 0.f : depth_drift;
      const double z = tested[i].depth, tolerance = depth_tolerance(z);
      tested[i].depth_drifted = !tested[i].moving && options.plus_depth_drift && report.keypoints[i].in_box && z > 0 &&
                                std::abs(depth_drift) > options.depth_drift * tolerance &&
                                std::abs(depth_offsets[i]) >= options.depth_drift_now * tolerance &&
                                depth_drift * depth_offsets[i] > 0;
      tested[i].drifted = !tested[i].moving && options.plus_drift && !report.keypoints[i].in_box &&
                          cv::norm(drift) > options.drift_px && cv::norm(offsets[i]) > options.drift_now_px &&
                          drift.dot(offsets[i]) > 0;
      tested[i].moving = tested[i].moving || tested[i].drifted || tested[i].depth_drifted;
      report.keypoints[i].distance = residuals[i];
    }
    // The long baseline: a keypoint the test found static, moved into the frame baseline_frames back.
    // A body walking at or away from the camera far off has changed its depth there by several
    // frames' worth, beyond the noise that one frame's residual drowns in; unmatched keypoints (no
    // chain for the depth drift) are caught as well.
    if (input.older_depth && report.coasting == 0) {
      const cv::Matx44d older_from_current = (report.motion * input.previous_from_older).inv();
      const cv::Matx33d ro = older_from_current.get_minor<3, 3>(0, 0);
      const cv::Vec3d t_older(older_from_current(0, 3), older_from_current(1, 3), older_from_current(2, 3));
      for (size_t i = 0; i < current.size(); ++i) {
        Tested& t = tested[i];
        if (!t.tested || t.moving || t.depth <= 0) continue;
        const Eigen::Vector3d x = cam.BackProject(Eigen::Vector2d(current[i].pt.x, current[i].pt.y), t.depth);
        const cv::Vec3d xo = ro * cv::Vec3d(x.x(), x.y(), x.z()) + t_older;
        if (xo[2] <= 0.05) continue;
        const Eigen::Vector2d q = cam.Project(Eigen::Vector3d(xo[0], xo[1], xo[2]));
        if (!cam.InImage(q, 1.0)) continue;
        float nearest = 0, farthest = 0;
        DepthRange(*input.older_depth, cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y())), &nearest, &farthest);
        if (nearest <= 0) continue;
        const double tolerance = depth_tolerance(xo[2]);
        // Free space there (the surface was farther: the point came closer), or a surface nearer by
        // less than a layer (the same body, gone away; farther off, it hid the point).
        const bool came_closer = nearest > xo[2] + tolerance;
        const bool went_away = farthest < xo[2] - tolerance && farthest > xo[2] - options.layer_m;
        if (came_closer || went_away) t.moving = t.long_baseline = true;
      }
    }
  } else if (report.has_geometry) {
    for (const Candidate& c : candidates) {
      const cv::Vec3d p = r * cv::Vec3d(c.previous_point.x, c.previous_point.y, c.previous_point.z) + tvec;
      if (p[2] <= 1e-6) continue;
      const double u = cam.fx * p[0] / p[2] + cam.cx, v = cam.fy * p[1] / p[2] + cam.cy;
      const double residual = std::hypot(u - c.image.x, v - c.image.y);
      const double level_scale = std::pow(1.2, current[c.current].octave);
      Tested& t = tested[c.current];
      t.tested = true;
      t.moving = residual > options.reprojection_px * level_scale;
      if (t.depth > 0) t.moving = t.moving || depth_moves(p[2], t.depth);
      report.keypoints[c.current].distance = residual;
    }
  }

  // 2. Boxes as regions: the depth layer of their moving evidence.
  std::vector<int> region_of(current.size(), -1);        // box whose moving layer holds the keypoint
  std::vector<bool> behind(current.size(), false);       // in a region box, clearly behind its layer
  std::vector<bool> in_region_box(current.size(), false);
  std::vector<bool> foreground(current.size(), false);   // in a box without evidence, on its near layer
  std::vector<bool> persistent(current.size(), false);   // in a remembered box, on its last moving layer
  // The remembered box a box continues: the previous one it overlaps most, at persist_iou or more.
  const size_t previous_boxes = input.previous_boxes ? input.previous_boxes->size() : 0;
  std::vector<bool> continued(previous_boxes, false);
  auto remembered = [&](const cv::Rect2d& box) -> const BoxMemory* {
    if (!options.plus_persistence) return nullptr;
    const BoxMemory* best = nullptr;
    double best_iou = options.persist_iou;
    for (size_t j = 0; j < previous_boxes; ++j) {
      const BoxMemory& m = (*input.previous_boxes)[j];
      const double iou = IntersectionOverUnion(box, m.box);
      if (m.since < options.persist_frames && iou >= best_iou) best = &m, best_iou = iou;
    }
    if (best) continued[static_cast<size_t>(best - input.previous_boxes->data())] = true;
    return best;
  };
  for (size_t b = 0; b < (options.plus_regions ? boxes.size() : 0); ++b) {
    const cv::Rect2d& box = boxes[b];
    auto inside = [&](const cv::Point2f& p) { return Inside(box, p); };
    const BoxMemory* memory = remembered(box);  // every box continues its predecessor, with evidence or not
    std::vector<float> evidence;
    int tested_in_box = 0;
    for (size_t i = 0; i < current.size(); ++i) {
      if (!inside(current[i].pt) || !tested[i].tested) continue;
      ++tested_in_box;
      if (tested[i].moving && tested[i].depth > 0) evidence.push_back(tested[i].depth);
    }
    if (static_cast<int>(evidence.size()) < options.region_min ||
        static_cast<double>(evidence.size()) < options.region_share * tested_in_box) {
      // No moving evidence now, but earlier: the keypoints on that evidence's layer stay dynamic
      // whatever their test says (a person who stopped still breathes and sways, below one frame's
      // threshold), those clearly behind it are background.
      if (const BoxMemory* m = memory) {
        for (size_t i = 0; i < current.size(); ++i) {
          if (!inside(current[i].pt)) continue;
          in_region_box[i] = true;
          const float z = tested[i].depth;
          if (tested[i].moving) continue;
          if (z <= 0 ? !tested[i].tested : std::abs(z - m->layer) <= options.layer_m)
            persistent[i] = true;
          else if (z > m->layer + options.layer_m && !tested[i].tested && region_of[i] < 0)
            behind[i] = true;
        }
        report.boxes.push_back({box, m->layer, m->since + 1, 0});
        continue;
      }
      // No moving evidence: the box's foreground (its near layer) is suspect where the test cannot speak.
      const float near = box_near[b];
      if (near <= 0) continue;
      for (size_t i = 0; i < current.size(); ++i)
        if (inside(current[i].pt) && tested[i].depth > 0 && std::abs(tested[i].depth - near) <= options.layer_m)
          foreground[i] = true;
      continue;
    }
    std::nth_element(evidence.begin(), evidence.begin() + static_cast<long>(evidence.size() / 2), evidence.end());
    const float layer = evidence[evidence.size() / 2];
    // The box remembers this layer when its body moved as a whole (a hand's gesture is not enough:
    // the persistence would take a sitting person's desk and chair with them); else it carries on
    // what it remembered.
    if (static_cast<double>(evidence.size()) >= options.persist_share * tested_in_box)
      report.boxes.push_back({box, layer, 0, 0});
    else if (memory)
      report.boxes.push_back({box, memory->layer, memory->since + 1, 0});
    for (size_t i = 0; i < current.size(); ++i) {
      if (!inside(current[i].pt)) continue;
      in_region_box[i] = true;
      const float z = tested[i].depth;
      if (tested[i].tested) continue;
      if (z <= 0 || std::abs(z - layer) <= options.layer_m) region_of[i] = static_cast<int>(b);
      else if (z > layer + options.layer_m && region_of[i] < 0) behind[i] = true;
    }
  }

  // A remembered box the detector missed in this frame is carried on for a few frames.
  for (size_t j = 0; j < previous_boxes; ++j) {
    const BoxMemory& m = (*input.previous_boxes)[j];
    if (!continued[j] && options.plus_persistence && m.missed < options.persist_missed && m.since < options.persist_frames)
      report.boxes.push_back({m.box, m.layer, m.since + 1, m.missed + 1});
  }

  // Labels: regions first, then the test; then 3. the neighbours' vote.
  for (size_t i = 0; i < current.size(); ++i) {
    KeypointDecision& d = report.keypoints[i];
    if (region_of[i] >= 0) {
      d.label = Label::kDynamic, d.reason = Reason::kRegion;
    } else if (persistent[i]) {
      d.label = Label::kDynamic, d.reason = Reason::kPersistent;
    } else if (tested[i].tested) {
      d.label = tested[i].moving ? Label::kDynamic : Label::kStatic;
      d.reason = in_region_box[i] && behind[i] && !tested[i].moving ? Reason::kBackground
                 : tested[i].drifted                                   ? Reason::kDrift
                 : tested[i].depth_drifted                             ? Reason::kDepthDrift
                 : tested[i].long_baseline                             ? Reason::kLongBaseline
                 : tested[i].moving                                    ? tested[i].cause
                                                                       : Reason::kMotion3d;
    } else if (in_region_box[i] && behind[i]) {
      d.label = Label::kStatic, d.reason = Reason::kBackground;
    } else if (foreground[i] || (!options.plus_regions && d.in_box)) {
      d.label = Label::kDynamic, d.reason = Reason::kUntested;
    } else {
      d.label = Label::kStatic, d.reason = Reason::kUntested;
    }
  }
  // The voters (tested, with a depth) in a grid of propagate_px cells: each keypoint looks at its own
  // and the eight neighbouring cells.
  const double radius2 = options.propagate_px * options.propagate_px;
  const double cell = options.propagate_px;
  const int columns = static_cast<int>(std::ceil((cam.width + 1) / cell)) + 1, rows = static_cast<int>(std::ceil((cam.height + 1) / cell)) + 1;
  auto cell_of = [&](const cv::Point2f& p, int* cx, int* cy) {
    *cx = std::clamp(static_cast<int>(std::floor(p.x / cell)), 0, columns - 1);
    *cy = std::clamp(static_cast<int>(std::floor(p.y / cell)), 0, rows - 1);
  };
  // Flat, sorted by cell (counting sort): the three cells of a grid row are one contiguous range.
  struct Voter {
    float x, y, z;
    bool moving;
    size_t index;
  };
  std::vector<int> cell_start(static_cast<size_t>(columns * rows + 1), 0);
  std::vector<int> cell_index(current.size(), -1);
  for (size_t j = 0; j < current.size(); ++j) {
    if (!tested[j].tested || tested[j].depth <= 0) continue;
    int cx, cy;
    cell_of(current[j].pt, &cx, &cy);
    cell_index[j] = cy * columns + cx;
    ++cell_start[static_cast<size_t>(cell_index[j]) + 1];
  }
  std::vector<int> moving_in_cell(static_cast<size_t>(columns * rows), 0);
  for (size_t j = 0; j < current.size(); ++j)
    if (cell_index[j] >= 0 && tested[j].moving) ++moving_in_cell[static_cast<size_t>(cell_index[j])];
  for (size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  std::vector<Voter> voters(static_cast<size_t>(cell_start.back()));
  {
    std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
    for (size_t j = 0; j < current.size(); ++j)
      if (cell_index[j] >= 0)
        voters[static_cast<size_t>(fill[static_cast<size_t>(cell_index[j])]++)] = {current[j].pt.x, current[j].pt.y, tested[j].depth,
                                                                                    tested[j].moving, j};
  }
  const float radius2f = static_cast<float>(radius2), depth_window = static_cast<float>(options.propagate_m);
  std::vector<Label> voted(current.size());
  for (size_t i = 0; i < current.size(); ++i) {
    voted[i] = report.keypoints[i].label;
    if (!options.plus_vote || region_of[i] >= 0 || persistent[i] || tested[i].depth <= 0 ||
        report.keypoints[i].reason == Reason::kBackground)
      continue;
    int moving = 0, still = 0, cx, cy;
    cell_of(current[i].pt, &cx, &cy);
    const float xi = current[i].pt.x, yi = current[i].pt.y, zi = tested[i].depth;
    const int gx0 = std::max(cx - 1, 0), gx1 = std::min(cx + 1, columns - 1);
    // Without a moving voter around, only a moving keypoint's label can change (to static).
    if (!(tested[i].tested && tested[i].moving)) {
      int around = 0;
      for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, rows - 1); ++gy)
        for (int gx = gx0; gx <= gx1; ++gx) around += moving_in_cell[static_cast<size_t>(gy * columns + gx)];
      if (around == 0) continue;
    }
    for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, rows - 1); ++gy) {
      const int end = cell_start[static_cast<size_t>(gy * columns + gx1 + 1)];
      for (int v = cell_start[static_cast<size_t>(gy * columns + gx0)]; v < end; ++v) {
        const Voter& o = voters[static_cast<size_t>(v)];
        const float dx = o.x - xi, dy = o.y - yi;
        if (dx * dx + dy * dy > radius2f || std::abs(o.z - zi) > depth_window || o.index == i) continue;
        (o.moving ? moving : still) += 1;
      }
    }
    if (!tested[i].tested) {
      if (moving >= 2 && moving >= still) voted[i] = Label::kDynamic;
    } else if (!tested[i].moving) {
      if (moving >= 3 && moving > 2 * still) voted[i] = Label::kDynamic;
    } else if (moving == 0 && still >= 4) {
      voted[i] = Label::kStatic;  // an isolated residual among still neighbours: noise
    }
  }
  for (size_t i = 0; i < current.size(); ++i)
    if (voted[i] != report.keypoints[i].label) report.keypoints[i].label = voted[i], report.keypoints[i].reason = Reason::kPropagated;
}

}  // namespace doe::filter
