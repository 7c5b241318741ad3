#include "slam/tracker.h"

#include <algorithm>
#include <array>
#include <climits>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "slam/bundle_adjuster.h"
#include "slam/pose_optimizer.h"

namespace doe::slam {

const char* TrackStatusName(TrackStatus status) {
  switch (status) {
    case TrackStatus::kInitialised: return "initialised";
    case TrackStatus::kTracked: return "tracked";
    case TrackStatus::kRelocalised: return "relocalised";
    case TrackStatus::kLost: return "lost";
  }
  return "?";
}

void TrackerOptions::Check() const {
  auto fail = [](const std::string& what) { throw InputError("tracker: " + what); };
  if (!(baseline > 0)) fail("baseline must be > 0, got " + std::to_string(baseline));
  if (!(min_depth > 0 && max_depth > min_depth)) fail("depth range must satisfy 0 < min_depth < max_depth");
  if (init_min_points < 10) fail("init_min_points must be >= 10");
  if (!(search_radius > 0 && local_search_radius > 0)) fail("search radii must be > 0");
  if (max_hamming < 1 || max_hamming > 256) fail("max_hamming must be in 1..256");
  if (!(match_ratio > 0 && match_ratio <= 1)) fail("match_ratio must be in (0, 1]");
  if (min_inliers < 6) fail("min_inliers must be >= 6");
  if (!(keyframe_quality > 0 && keyframe_quality <= 1)) fail("keyframe_quality must be in (0, 1]");
  if (keyframe_max_frames < 1 || local_keyframes < 1 || ba_window < 0 || ba_iterations < 1)
    fail("keyframe_max_frames, local_keyframes and ba_iterations must be >= 1, ba_window >= 0");
  if (max_keyframes < std::max(local_keyframes, ba_window) + 2)
    fail("max_keyframes must exceed the local map and BA window by 2");
  if (reloc_candidates < 1 || reloc_min_inliers < 10 || reinit_after_lost < 1)
    fail("reloc_candidates >= 1, reloc_min_inliers >= 10, reinit_after_lost >= 1 required");
}

namespace {

int Hamming(const uint8_t* a, const uint8_t* b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

constexpr double kScale = 1.2;  // ORB pyramid ratio (the extractor's default)
// kScale^octave for the pyramid's octaves 0-7, as std::pow gives them.
const std::array<double, 8> kScalePowers = [] {
  std::array<double, 8> powers{};
  for (int i = 0; i < 8; ++i) powers[static_cast<size_t>(i)] = std::pow(kScale, i);
  return powers;
}();
constexpr int kCell = 16;       // keypoint grid cell, pixels

}  // namespace

struct Tracker::Frame {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  std::vector<float> depth;
  std::vector<double> right_u;  // u - bf / depth, -1 without depth
  int cols = 0, rows = 0;
  std::vector<std::vector<int>> grid;

  size_t size() const { return keypoints.size(); }
  void Index(int width, int height) {
    cols = (width + kCell - 1) / kCell, rows = (height + kCell - 1) / kCell;
    grid.assign(static_cast<size_t>(cols * rows), {});
    for (size_t i = 0; i < keypoints.size(); ++i) {
      const int cx = std::clamp(static_cast<int>(keypoints[i].pt.x / kCell), 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(keypoints[i].pt.y / kCell), 0, rows - 1);
      grid[static_cast<size_t>(cy * cols + cx)].push_back(static_cast<int>(i));
    }
  }
};

Tracker::Tracker(const PinholeCamera& camera, const TrackerOptions& options)
    : camera_(camera), options_(options), bf_(camera.fx * options.baseline) {
  camera_.Check();
  options_.Check();
}

bool Tracker::Initialise(const Frame& f, const Pose& camera_from_world) {
  int with_depth = 0;
  for (float d : f.depth) with_depth += d > 0 ? 1 : 0;
  if (with_depth < options_.init_min_points) return false;
  map_.Clear();
  InsertKeyFrame(f, camera_from_world, std::vector<long>(f.size(), -1));
  initialised_ = true;
  last_camera_from_world_ = camera_from_world;
  have_velocity_ = false;
  lost_frames_ = 0;
  local_keyframes_ = {reference_keyframe_};
  return true;
}

std::vector<long> Tracker::LocalPoints(const std::vector<long>& keyframes) const {
  std::vector<long> points;
  long lo = LONG_MAX, hi = -1;
  for (long id : keyframes) {
    const KeyFrame* kf = map_.FindKeyFrame(id);
    if (!kf) continue;
    for (long p : kf->points)
      if (p >= 0) points.push_back(p), lo = std::min(lo, p), hi = std::max(hi, p);
  }
  if (points.empty()) return points;
  // Sorted and unique. The local keyframes are recent, so their point ids span a narrow range: marks
  // over that range give the same list as sorting the (several times repeated) ids, at a fraction of
  // the cost (the sort was 3.5 % of a `doe run`).
  const size_t range = static_cast<size_t>(hi - lo) + 1;
  if (range > 16 * points.size()) {
    std::sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    return points;
  }
  std::vector<uint8_t> seen(range, 0);
  for (long p : points) seen[static_cast<size_t>(p - lo)] = 1;
  points.clear();
  for (size_t i = 0; i < range; ++i)
    if (seen[i]) points.push_back(lo + static_cast<long>(i));
  return points;
}

std::vector<long> Tracker::LocalKeyFrames(const std::vector<long>& matched_points) {
  std::map<long, int> shared;
  for (long pid : matched_points) {
    if (pid < 0) continue;
    if (const MapPoint* p = map_.FindPoint(pid))
      for (const auto& [kf, index] : p->observations) ++shared[kf];
  }
  std::vector<std::pair<long, int>> ranked(shared.begin(), shared.end());
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first > b.first;
  });
  std::vector<long> out;
  for (const auto& [kf, count] : ranked) {
    if (static_cast<int>(out.size()) >= options_.local_keyframes) break;
    out.push_back(kf);
  }
  if (!ranked.empty()) reference_keyframe_ = ranked.front().first;
  const auto& kfs = map_.keyframes();
  for (size_t i = kfs.size() > static_cast<size_t>(options_.ba_window) ? kfs.size() - options_.ba_window : 0;
       i < kfs.size(); ++i)
    if (std::find(out.begin(), out.end(), kfs[i]->id) == out.end()) out.push_back(kfs[i]->id);
  if (out.empty() && !kfs.empty()) out.push_back(kfs.back()->id);
  return out;
}

int Tracker::SearchByProjection(const Frame& f, const Pose& camera_from_world, const std::vector<long>& points,
                                double radius, bool count_visible, std::vector<long>* matched) {
  matched->assign(f.size(), -1);
  std::vector<int> best_for_keypoint(f.size(), 257);
  const double log_scale = std::log(kScale);
  int found = 0;
  for (long pid : points) {
    MapPoint* p = map_.FindPoint(pid);
    if (!p || p->bad) continue;
    const Eigen::Vector3d pc = camera_from_world * p->position;
    if (pc.z() < 0.05) continue;
    const double u = camera_.fx * pc.x() / pc.z() + camera_.cx, v = camera_.fy * pc.y() / pc.z() + camera_.cy;
    if (u < 0 || v < 0 || u > camera_.width - 1 || v > camera_.height - 1) continue;
    if (count_visible) ++p->visible;
    const int predicted_octave =
        std::clamp(p->octave + static_cast<int>(std::lround(std::log(p->distance / pc.norm()) / log_scale)), 0, 7);
    const double r = radius * kScalePowers[static_cast<size_t>(predicted_octave)];
    const double ur = u - bf_ / pc.z();
    const int x0 = std::max(0, static_cast<int>((u - r) / kCell)), x1 = std::min(f.cols - 1, static_cast<int>((u + r) / kCell));
    const int y0 = std::max(0, static_cast<int>((v - r) / kCell)), y1 = std::min(f.rows - 1, static_cast<int>((v + r) / kCell));
    int best = 257, second = 257, best_index = -1, best_octave = -1, second_octave = -1;
    for (int cy = y0; cy <= y1; ++cy)
      for (int cx = x0; cx <= x1; ++cx)
        for (int i : f.grid[static_cast<size_t>(cy * f.cols + cx)]) {
          const cv::KeyPoint& k = f.keypoints[static_cast<size_t>(i)];
          if (std::abs(k.octave - predicted_octave) > 1) continue;
          const double du = k.pt.x - u, dv = k.pt.y - v;
          if (du * du + dv * dv > r * r) continue;
          if (f.right_u[static_cast<size_t>(i)] >= 0 && std::abs(f.right_u[static_cast<size_t>(i)] - ur) > r) continue;
          const int d = Hamming(p->descriptor.ptr<uint8_t>(0), f.descriptors.ptr<uint8_t>(i));
          if (d < best) {
            second = best, second_octave = best_octave;
            best = d, best_index = i, best_octave = k.octave;
          } else if (d < second) {
            second = d, second_octave = k.octave;
          }
        }
    if (best_index < 0 || best > options_.max_hamming) continue;
    if (best_octave == second_octave && best > options_.match_ratio * second) continue;
    const size_t bi = static_cast<size_t>(best_index);
    if (best >= best_for_keypoint[bi]) continue;
    if ((*matched)[bi] < 0) ++found;
    (*matched)[bi] = pid;
    best_for_keypoint[bi] = best;
  }
  return found;
}

int Tracker::OptimiseWithMatches(const Frame& f, Pose* camera_from_world, std::vector<long>* matched) {
  std::vector<PoseObservation> observations;
  std::vector<size_t> index;
  for (size_t i = 0; i < f.size(); ++i) {
    const long pid = (*matched)[i];
    if (pid < 0) continue;
    const MapPoint* p = map_.FindPoint(pid);
    if (!p) {
      (*matched)[i] = -1;
      continue;
    }
    PoseObservation o;
    o.point_world = p->position;
    o.pixel = {f.keypoints[i].pt.x, f.keypoints[i].pt.y};
    o.right_u = f.right_u[i];
    o.sigma = std::pow(kScale, f.keypoints[i].octave);
    observations.push_back(o);
    index.push_back(i);
  }
  if (observations.size() < 6) return 0;
  const PoseOptimizerResult r = OptimizePose(camera_, bf_, observations, camera_from_world);
  for (size_t k = 0; k < index.size(); ++k)
    if (!r.inlier[k]) (*matched)[index[k]] = -1;
  return r.inliers;
}

bool Tracker::Relocalise(const Frame& f, Pose* camera_from_world, std::vector<long>* matched) {
  const auto& kfs = map_.keyframes();
  const cv::Mat k = camera_.CameraMatrixCv();
  int tried = 0;
  for (auto it = kfs.rbegin(); it != kfs.rend() && tried < options_.reloc_candidates; ++it, ++tried) {
    const KeyFrame& kf = **it;
    std::vector<long> candidate(f.size(), -1);
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    std::vector<size_t> which;
    for (size_t i = 0; i < f.size(); ++i) {
      int best = 257, second = 257;
      long best_point = -1;
      for (size_t j = 0; j < kf.keypoints.size(); ++j) {
        if (kf.points[j] < 0) continue;
        const int d = Hamming(f.descriptors.ptr<uint8_t>(static_cast<int>(i)), kf.descriptors.ptr<uint8_t>(static_cast<int>(j)));
        if (d < best) second = best, best = d, best_point = kf.points[j];
        else if (d < second) second = d;
      }
      if (best_point < 0 || best > 50 || best > 0.75 * second) continue;
      const MapPoint* p = map_.FindPoint(best_point);
      if (!p) continue;
      object.emplace_back(static_cast<float>(p->position.x()), static_cast<float>(p->position.y()),
                          static_cast<float>(p->position.z()));
      image.push_back(f.keypoints[i].pt);
      which.push_back(i);
      candidate[i] = best_point;
    }
    if (object.size() < 15) continue;
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    if (!cv::solvePnPRansac(object, image, k, cv::noArray(), rvec, tvec, false, 200, 4.0f, 0.99, inliers,
                            cv::SOLVEPNP_EPNP) ||
        inliers.size() < 15)
      continue;
    cv::Mat rotation;
    cv::Rodrigues(rvec, rotation);
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    cv::cv2eigen(rotation, r);
    cv::cv2eigen(tvec, t);
    Pose pose = Pose::Identity();
    pose.linear() = r;  // Rodrigues gives an orthonormal matrix
    pose.translation() = t;
    std::vector<long> m(f.size(), -1);
    for (int i : inliers) m[which[static_cast<size_t>(i)]] = candidate[which[static_cast<size_t>(i)]];
    if (OptimiseWithMatches(f, &pose, &m) < 10) continue;
    std::vector<long> local = {kf.id};
    for (const auto& [other, count] : map_.Covisible(kf.id, 15)) {
      if (static_cast<int>(local.size()) >= options_.local_keyframes) break;
      local.push_back(other);
    }
    SearchByProjection(f, pose, LocalPoints(local), 10.0, false, &m);
    if (OptimiseWithMatches(f, &pose, &m) < options_.reloc_min_inliers) continue;
    *camera_from_world = pose;
    *matched = m;
    return true;
  }
  return false;
}

bool Tracker::NeedKeyFrame(const Frame& f, const Pose& camera_from_world, int inliers) {
  if (frame_index_ - last_keyframe_frame_ >= options_.keyframe_max_frames) return true;
  KeyFrame* ref = map_.FindKeyFrame(reference_keyframe_);
  if (!ref) return true;
  // The quality reference: what the first frame tracked after the keyframe matched.
  if (ref->tracked < 0) {
    ref->tracked = inliers;
    return false;
  }
  if (inliers < options_.keyframe_quality * ref->tracked) return true;
  const Pose relative = camera_from_world * ref->world_from_camera;
  if (relative.translation().norm() > options_.keyframe_translation) return true;
  if (RotationAngle(relative.rotation()) * 180.0 / M_PI > options_.keyframe_rotation_deg) return true;
  (void)f;
  return false;
}

void Tracker::InsertKeyFrame(const Frame& f, const Pose& camera_from_world, const std::vector<long>& matched) {
  KeyFrame fresh;
  fresh.frame = frame_index_;
  fresh.world_from_camera = camera_from_world.inverse(Eigen::Isometry);
  fresh.keypoints = f.keypoints;
  fresh.descriptors = f.descriptors.clone();
  fresh.depth = f.depth;
  fresh.points.assign(f.size(), -1);
  KeyFrame& kf = map_.AddKeyFrame(std::move(fresh));
  for (size_t i = 0; i < f.size(); ++i) {
    if (matched[i] >= 0) {
      map_.Observe(matched[i], &kf, static_cast<int>(i));
      continue;
    }
    const double z = f.depth[i];
    if (z < options_.min_depth || z > options_.max_depth) continue;
    MapPoint p;
    const Eigen::Vector3d pc = camera_.BackProject({f.keypoints[i].pt.x, f.keypoints[i].pt.y}, z);
    p.position = kf.world_from_camera * pc;
    p.descriptor = f.descriptors.row(static_cast<int>(i)).clone();
    p.octave = f.keypoints[i].octave;
    p.distance = pc.norm();
    p.first_keyframe = kf.id;
    p.visible = p.found = 1;
    const long id = map_.AddPoint(std::move(p)).id;
    map_.Observe(id, &kf, static_cast<int>(i));
  }
  last_keyframe_frame_ = frame_index_;
  reference_keyframe_ = kf.id;
  while (static_cast<int>(map_.keyframes().size()) > options_.max_keyframes) {
    std::vector<long> protect = local_keyframes_;
    protect.push_back(kf.id);
    map_.EraseOldestKeyFrame(protect);
  }
}

double Tracker::LocalBundleAdjust() {
  const auto& kfs = map_.keyframes();
  if (options_.ba_window == 0 || kfs.size() < 2) return 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<long> window;
  for (size_t i = kfs.size() > static_cast<size_t>(options_.ba_window) ? kfs.size() - options_.ba_window : 0;
       i < kfs.size(); ++i)
    window.push_back(kfs[i]->id);
  const std::vector<long> points = LocalPoints(window);
  std::map<long, int> camera_of;  // keyframe id -> camera index
  BaProblem problem;
  auto camera_index = [&](long kf_id, bool fixed) {
    auto it = camera_of.find(kf_id);
    if (it != camera_of.end()) return it->second;
    const int index = static_cast<int>(problem.camera_from_world.size());
    problem.camera_from_world.push_back(map_.FindKeyFrame(kf_id)->world_from_camera.inverse(Eigen::Isometry));
    problem.fixed.push_back(fixed);
    camera_of[kf_id] = index;
    return index;
  };
  for (long id : window) camera_index(id, id == kfs.front()->id);
  struct Ref {
    long point, keyframe;
    int keypoint;
  };
  std::vector<Ref> refs;
  for (size_t pi = 0; pi < points.size(); ++pi) {
    MapPoint* p = map_.FindPoint(points[pi]);
    problem.points.push_back(p->position);
    for (const auto& [kf_id, index] : p->observations) {
      const KeyFrame* kf = map_.FindKeyFrame(kf_id);
      if (!kf) continue;
      const bool in_window = std::find(window.begin(), window.end(), kf_id) != window.end();
      BaObservation o;
      o.camera = camera_index(kf_id, !in_window);
      o.point = static_cast<int>(pi);
      const cv::KeyPoint& k = kf->keypoints[static_cast<size_t>(index)];
      o.pixel = {k.pt.x, k.pt.y};
      const float z = kf->depth[static_cast<size_t>(index)];
      o.right_u = z > 0 ? k.pt.x - bf_ / z : -1.0;
      o.sigma = std::pow(kScale, k.octave);
      problem.observations.push_back(o);
      refs.push_back({points[pi], kf_id, index});
    }
  }
  // Without a fixed camera the window floats: anchor its oldest keyframe.
  if (std::find(problem.fixed.begin(), problem.fixed.end(), true) == problem.fixed.end()) problem.fixed[0] = true;
  BaOptions ba;
  ba.iterations = options_.ba_iterations;
  const BaReport report = BundleAdjust(camera_, bf_, &problem, ba);
  for (const auto& [kf_id, index] : camera_of)
    if (!problem.fixed[static_cast<size_t>(index)])
      map_.FindKeyFrame(kf_id)->world_from_camera =
          problem.camera_from_world[static_cast<size_t>(index)].inverse(Eigen::Isometry);
  for (size_t pi = 0; pi < points.size(); ++pi) map_.FindPoint(points[pi])->position = problem.points[pi];
  for (size_t i = 0; i < refs.size(); ++i) {
    if (!report.outlier[i]) continue;
    MapPoint* p = map_.FindPoint(refs[i].point);
    KeyFrame* kf = map_.FindKeyFrame(refs[i].keyframe);
    if (!p || !kf) continue;
    p->observations.erase(refs[i].keyframe);
    kf->points[static_cast<size_t>(refs[i].keypoint)] = -1;
    if (p->observations.empty()) map_.ErasePoint(refs[i].point);
  }
  // Culling: points seen where they should be but rarely found (moving, or bad matches).
  for (long pid : points) {
    const MapPoint* p = map_.FindPoint(pid);
    if (p && p->visible >= 10 && p->found < 0.25 * p->visible) map_.ErasePoint(pid);
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

TrackResult Tracker::Track(const TrackerFrame& input) {
  ++frame_index_;
  const size_t n = input.keypoints.size();
  if (input.descriptors.rows != static_cast<int>(n) || (n > 0 && (input.descriptors.cols != 32 ||
                                                                   input.descriptors.type() != CV_8U)))
    throw InputError("tracker: descriptors must be N x 32 CV_8U, one row per keypoint");
  if (input.depth.size() != n || (!input.usable.empty() && input.usable.size() != n))
    throw InputError("tracker: depth and usable flags must have one entry per keypoint");
  Frame f;
  std::vector<int> rows;
  for (size_t i = 0; i < n; ++i) {
    if (!input.usable.empty() && !input.usable[i]) continue;
    f.keypoints.push_back(input.keypoints[i]);
    f.depth.push_back(std::isfinite(input.depth[i]) && input.depth[i] > 0 ? input.depth[i] : 0.0f);
    f.right_u.push_back(f.depth.back() > 0 ? input.keypoints[i].pt.x - bf_ / f.depth.back() : -1.0);
    rows.push_back(static_cast<int>(i));
  }
  f.descriptors.create(static_cast<int>(rows.size()), 32, CV_8U);
  for (size_t r = 0; r < rows.size(); ++r) input.descriptors.row(rows[r]).copyTo(f.descriptors.row(static_cast<int>(r)));
  f.Index(camera_.width, camera_.height);

  TrackResult result;
  result.candidates = static_cast<int>(f.size());
  auto lost = [&] {
    ++lost_frames_;
    have_velocity_ = false;
    result.status = TrackStatus::kLost;
    if (lost_frames_ >= options_.reinit_after_lost && Initialise(f, last_camera_from_world_)) {
      result.status = TrackStatus::kInitialised;
      result.keyframe = true;
    }
    result.world_from_camera = last_camera_from_world_.inverse(Eigen::Isometry);
    return result;
  };
  if (!initialised_) {
    if (Initialise(f, last_camera_from_world_)) {
      result.status = TrackStatus::kInitialised;
      result.keyframe = true;
      result.world_from_camera = last_camera_from_world_.inverse(Eigen::Isometry);
      return result;
    }
    return lost();
  }

  const Pose predicted =
      have_velocity_ ? Orthonormalised(velocity_ * last_camera_from_world_) : last_camera_from_world_;
  std::vector<long> matched;
  Pose pose = predicted;
  int inliers = 0;
  const int enough = std::max(20, options_.min_inliers / 2);
  const std::vector<long> local_points = LocalPoints(local_keyframes_);
  if (SearchByProjection(f, pose, local_points, options_.search_radius, false, &matched) >= enough)
    inliers = OptimiseWithMatches(f, &pose, &matched);
  if (inliers < enough) {
    pose = predicted;
    if (SearchByProjection(f, pose, local_points, 2 * options_.search_radius, false, &matched) >= enough)
      inliers = OptimiseWithMatches(f, &pose, &matched);
  }
  if (inliers < enough && have_velocity_) {
    pose = last_camera_from_world_;
    if (SearchByProjection(f, pose, local_points, 2 * options_.search_radius, false, &matched) >= enough)
      inliers = OptimiseWithMatches(f, &pose, &matched);
  }
  bool relocalised = false;
  if (inliers < enough) {
    if (map_.keyframes().empty() || !Relocalise(f, &pose, &matched)) return lost();
    relocalised = true;
  }
  // The local map: keyframes covisible with what was matched, searched again from the refined pose.
  local_keyframes_ = LocalKeyFrames(matched);
  result.matches =
      SearchByProjection(f, pose, LocalPoints(local_keyframes_), options_.local_search_radius + (relocalised ? 2 : 0),
                         true, &matched);
  inliers = OptimiseWithMatches(f, &pose, &matched);
  result.inliers = inliers;
  if (inliers < options_.min_inliers) return lost();
  for (long pid : matched)
    if (pid >= 0) ++map_.FindPoint(pid)->found;

  velocity_ = Orthonormalised(pose * last_camera_from_world_.inverse(Eigen::Isometry));
  have_velocity_ = !relocalised;
  last_camera_from_world_ = pose;
  lost_frames_ = 0;
  result.status = relocalised ? TrackStatus::kRelocalised : TrackStatus::kTracked;
  result.world_from_camera = pose.inverse(Eigen::Isometry);
  if (NeedKeyFrame(f, pose, inliers)) {
    InsertKeyFrame(f, pose, matched);
    result.keyframe = true;
    result.ba_ms = LocalBundleAdjust();
  }
  return result;
}

}  // namespace doe::slam
