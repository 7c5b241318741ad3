// A feature-based RGB-D tracker in the spirit of ORB-SLAM's tracking and local mapping
// (Mur-Artal and Tardos 2017), for measuring what a dynamic-feature filter does to localisation:
//   - map points are created from keypoints with valid depth (first frame, then every keyframe);
//   - each frame: constant-velocity prediction, projection search against the local map (keypoints
//     on a grid, Hamming distance, ratio and depth checks), pose-only optimisation with a Huber kernel
//     (slam/pose_optimizer.h), then a second, finer search against the local map of covisible
//     keyframes and a final pose optimisation; the inlier count decides tracked or lost;
//   - keyframes by tracking quality (tracked points against the reference keyframe), by distance and
//     angle from it, and by time; local bundle adjustment (Ceres, slam/bundle_adjuster.h) over a
//     sliding window of keyframes after each insertion, then culling of points that are rarely found
//     where they should be seen (how moving points that got into the map leave it again);
//   - relocalisation when lost: descriptor matching against recent keyframes and PnP RANSAC
//     (OpenCV), confirmed by the local-map search; after `reinit_after_lost` frames without success
//     the map is started again at the last pose.
// Only the keypoints a frame marks usable take part (the dynamic-feature filter's static ones).
// Deterministic: the same frames give the same poses.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "core/camera.h"
#include "core/pose.h"
#include "slam/map.h"

namespace doe::slam {

struct TrackerOptions {
  double baseline = 0.08;          // metres: the virtual stereo baseline of ORB-SLAM's RGB-D mode (bf = fx x baseline)
  double min_depth = 0.1;          // metres: keypoints with depth outside [min, max] get no 3D point
  double max_depth = 6.0;
  int init_min_points = 50;        // keypoints with depth needed to start a map
  double search_radius = 7.0;      // pixels at octave 0 (x 1.2^octave), motion-model search
  double local_search_radius = 3.0;  // pixels at octave 0, the local-map search
  int max_hamming = 64;            // largest accepted descriptor distance (of 256 bits)
  double match_ratio = 0.8;        // best / second best within the search window
  int min_inliers = 30;            // fewer after the local-map search: lost
  double keyframe_translation = 0.10;  // metres from the reference keyframe
  double keyframe_rotation_deg = 10.0;
  double keyframe_quality = 0.75;  // tracked < quality x the reference keyframe's points: new keyframe
  int keyframe_max_frames = 30;    // at most this many frames between keyframes
  int local_keyframes = 10;        // covisible keyframes in the local map
  int ba_window = 5;               // keyframes optimised by local bundle adjustment (0 = no BA)
  int ba_iterations = 10;
  int max_keyframes = 300;         // stored keyframes (memory bound); the oldest are dropped
  int reloc_candidates = 12;       // keyframes tried per relocalisation attempt
  int reloc_min_inliers = 50;
  int reinit_after_lost = 10;      // frames lost before the map is started again
  void Check() const;              // throws InputError naming the field and value
};

// One frame's features as the tracker sees them.
struct TrackerFrame {
  double stamp = 0;
  std::vector<cv::KeyPoint> keypoints;  // undistorted pixel coordinates
  cv::Mat descriptors;                  // N x 32 CV_8U
  std::vector<float> depth;             // metres at each keypoint, 0 = invalid
  std::vector<uint8_t> usable;          // 1 = the tracker may use it (empty = all)
};

enum class TrackStatus : uint8_t { kInitialised, kTracked, kRelocalised, kLost };
inline constexpr size_t kTrackStatusCount = 4;
const char* TrackStatusName(TrackStatus status);

struct TrackResult {
  Pose world_from_camera = Pose::Identity();  // lost frames: the last known pose
  TrackStatus status = TrackStatus::kLost;
  int candidates = 0;        // usable keypoints
  int matches = 0;           // map points matched before the last optimisation
  int inliers = 0;           // after it
  bool keyframe = false;     // a keyframe was made from this frame
  double ba_ms = 0;          // local bundle adjustment time in this frame
};

class Tracker {
 public:
  Tracker(const PinholeCamera& camera, const TrackerOptions& options = {});
  TrackResult Track(const TrackerFrame& frame);
  const Map& map() const { return map_; }
  const TrackerOptions& options() const { return options_; }

 private:
  struct Frame;  // the usable features of the frame being tracked
  struct Search;
  bool Initialise(const Frame& f, const Pose& camera_from_world);
  std::vector<long> LocalPoints(const std::vector<long>& keyframes) const;
  std::vector<long> LocalKeyFrames(const std::vector<long>& matched_points);
  int SearchByProjection(const Frame& f, const Pose& camera_from_world, const std::vector<long>& points,
                         double radius, bool count_visible, std::vector<long>* matched) ;
  int OptimiseWithMatches(const Frame& f, Pose* camera_from_world, std::vector<long>* matched);
  bool Relocalise(const Frame& f, Pose* camera_from_world, std::vector<long>* matched);
  bool NeedKeyFrame(const Frame& f, const Pose& camera_from_world, int inliers);
  void InsertKeyFrame(const Frame& f, const Pose& camera_from_world, const std::vector<long>& matched);
  double LocalBundleAdjust();

  PinholeCamera camera_;
  TrackerOptions options_;
  double bf_;
  Map map_;
  bool initialised_ = false;
  long frame_index_ = -1;
  long last_keyframe_frame_ = -1;
  long reference_keyframe_ = -1;
  Pose last_camera_from_world_ = Pose::Identity();
  Pose velocity_ = Pose::Identity();   // camera_from_world(k) * camera_from_world(k-1)^-1
  bool have_velocity_ = false;
  int lost_frames_ = 0;
  std::vector<long> local_keyframes_;
};

}  // namespace doe::slam
