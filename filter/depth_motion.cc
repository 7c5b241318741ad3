#include "filter/depth_motion.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace doe::filter {

float ReliableDepth(const cv::Mat1f& depth, const cv::Point2f& p) {
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  std::array<float, 9> values{};
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int u = x + dx, v = y + dy;
      if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
      const float z = depth(v, u);
      if (z > 0 && std::isfinite(z)) values[static_cast<size_t>(n++)] = z;
    }
  if (n < 5) return 0.0f;
  std::sort(values.begin(), values.begin() + n);
  const float median = values[static_cast<size_t>(n / 2)];
  if (values[static_cast<size_t>(n - 1)] - values[0] > 0.05f + 0.05f * median) return 0.0f;
  return median;
}

namespace {

constexpr int kMinimumForPose = 6;

struct Tested {
  bool tested = false;   // matched, with a reliable depth in the previous frame, and a pose
  bool moving = false;
  float depth = 0;       // reliable depth at the current keypoint (0 = none)
};

// The relative pose current_from_previous by PnP (USAC, seeded) on `object` / `image`, refined on its
// inliers; their number, 0 if there is no pose.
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
  std::vector<cv::Point2f> in_image;
  for (size_t idx : kept) in_object.push_back(object[idx]), in_image.push_back(image[idx]);
  cv::solvePnPRefineLM(in_object, in_image, cv::Mat(k), cv::noArray(), r, t);
  *rvec = cv::Vec3d(r.ptr<double>());
  *tvec = cv::Vec3d(t.ptr<double>());
  return static_cast<int>(kept.size());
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

  // 1. The 3-D motion test.
  struct Candidate {
    size_t current;
    cv::Point3f previous_point;  // in the previous camera frame
    cv::Point2f image;           // current geometry position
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
      candidates.push_back({i, x, GeometryPoint(current, input.current_points, static_cast<int>(i))});
    }
  }
  std::vector<cv::Point3f> object, object_out;
  std::vector<cv::Point2f> image, image_out;
  for (const Candidate& c : candidates) {
    object.push_back(c.previous_point), image.push_back(c.image);
    if (!report.keypoints[c.current].in_box) object_out.push_back(c.previous_point), image_out.push_back(c.image);
  }
  report.matches_outside_boxes = static_cast<int>(object_out.size());
  const bool use_outside = static_cast<int>(object_out.size()) >= options.min_matches_for_f;
  report.f_from_all_matches = !use_outside;
  cv::Vec3d rvec, tvec;
  report.inliers = FitPose(use_outside ? object_out : object, use_outside ? image_out : image, k, options, &rvec, &tvec);
  report.has_geometry = report.inliers > 0;
  if (!report.has_geometry) report.degeneracy = Degeneracy::kTooFewMatches;
  if (report.has_geometry) {
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    for (const Candidate& c : candidates) {
      const cv::Vec3d p = r * cv::Vec3d(c.previous_point.x, c.previous_point.y, c.previous_point.z) + tvec;
      if (p[2] <= 1e-6) continue;
      const double u = cam.fx * p[0] / p[2] + cam.cx, v = cam.fy * p[1] / p[2] + cam.cy;
      const double residual = std::hypot(u - c.image.x, v - c.image.y);
      const double level_scale = std::pow(1.2, current[c.current].octave);
      Tested& t = tested[c.current];
      t.tested = true;
      t.moving = residual > options.reprojection_px * level_scale;
      if (t.depth > 0) {
        const double z = t.depth;
        t.moving = t.moving || std::abs(p[2] - z) > options.depth_base + options.depth_quadratic * z * z;
      }
      report.keypoints[c.current].distance = residual;
    }
  }

  // 2. Boxes as regions: the depth layer of their moving evidence.
  const std::vector<cv::Rect2d> boxes =
      input.detections ? SelectDynamicBoxes(*input.detections, options) : std::vector<cv::Rect2d>{};
  std::vector<int> region_of(current.size(), -1);        // box whose moving layer holds the keypoint
  std::vector<bool> behind(current.size(), false);       // in a region box, clearly behind its layer
  std::vector<bool> in_region_box(current.size(), false);
  std::vector<bool> foreground(current.size(), false);   // in a box without evidence, on its near layer
  for (size_t b = 0; b < boxes.size(); ++b) {
    const cv::Rect2d& box = boxes[b];
    auto inside = [&](const cv::Point2f& p) {
      return p.x >= box.x && p.x < box.x + box.width && p.y >= box.y && p.y < box.y + box.height;
    };
    std::vector<float> evidence;
    int tested_in_box = 0;
    for (size_t i = 0; i < current.size(); ++i) {
      if (!inside(current[i].pt) || !tested[i].tested) continue;
      ++tested_in_box;
      if (tested[i].moving && tested[i].depth > 0) evidence.push_back(tested[i].depth);
    }
    if (static_cast<int>(evidence.size()) < options.region_min ||
        static_cast<double>(evidence.size()) < options.region_share * tested_in_box) {
      // No moving evidence: the box's foreground (the near quarter of its depths, where a person
      // stands in front of the background) is suspect where the test cannot speak.
      std::vector<float> depths;
      for (size_t i = 0; i < current.size(); ++i)
        if (inside(current[i].pt) && tested[i].depth > 0) depths.push_back(tested[i].depth);
      if (depths.empty()) continue;
      std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 4), depths.end());
      const float near = depths[depths.size() / 4];
      for (size_t i = 0; i < current.size(); ++i)
        if (inside(current[i].pt) && tested[i].depth > 0 && std::abs(tested[i].depth - near) <= options.layer_m)
          foreground[i] = true;
      continue;
    }
    std::nth_element(evidence.begin(), evidence.begin() + static_cast<long>(evidence.size() / 2), evidence.end());
    const float layer = evidence[evidence.size() / 2];
    for (size_t i = 0; i < current.size(); ++i) {
      if (!inside(current[i].pt)) continue;
      in_region_box[i] = true;
      const float z = tested[i].depth;
      if (z <= 0 || std::abs(z - layer) <= options.layer_m) region_of[i] = static_cast<int>(b);
      else if (z > layer + options.layer_m && region_of[i] < 0) behind[i] = true;
    }
  }

  // Labels: regions first, then the test; then 3. the neighbours' vote.
  for (size_t i = 0; i < current.size(); ++i) {
    KeypointDecision& d = report.keypoints[i];
    if (region_of[i] >= 0) {
      d.label = Label::kDynamic, d.reason = Reason::kRegion;
    } else if (tested[i].tested) {
      d.label = tested[i].moving ? Label::kDynamic : Label::kStatic;
      d.reason = in_region_box[i] && behind[i] && !tested[i].moving ? Reason::kBackground : Reason::kMotion3d;
    } else if (in_region_box[i] && behind[i]) {
      d.label = Label::kStatic, d.reason = Reason::kBackground;
    } else if (foreground[i]) {
      d.label = Label::kDynamic, d.reason = Reason::kUntested;
    } else {
      d.label = Label::kStatic, d.reason = Reason::kUntested;
    }
  }
  const double radius2 = options.propagate_px * options.propagate_px;
  std::vector<Label> voted(current.size());
  for (size_t i = 0; i < current.size(); ++i) {
    voted[i] = report.keypoints[i].label;
    if (region_of[i] >= 0 || tested[i].depth <= 0 || report.keypoints[i].reason == Reason::kBackground) continue;
    int moving = 0, still = 0;
    for (size_t j = 0; j < current.size(); ++j) {
      if (j == i || !tested[j].tested || tested[j].depth <= 0) continue;
      const cv::Point2f d = current[j].pt - current[i].pt;
      if (d.dot(d) > radius2 || std::abs(tested[j].depth - tested[i].depth) > options.propagate_m) continue;
      (tested[j].moving ? moving : still) += 1;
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
