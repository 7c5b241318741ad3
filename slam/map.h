// The tracker's map: keyframes (a pose, their keypoints and descriptors, and which map point each
// keypoint observes) and map points (a 3D position, a descriptor, and counters for culling). Storage
// is bounded: beyond TrackerOptions::max_keyframes the oldest keyframe outside the local window is
// dropped together with the points no remaining keyframe observes, so memory does not grow with the
// length of a sequence.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "core/pose.h"

namespace doe::slam {

// A map point's observations, keyframe id -> keypoint index, in keyframe-id order (as the std::map it
// replaces iterated them): a sorted vector, since a point has a handful of observations and the
// tracker walks them for every local point of every frame.
class Observations {
 public:
  using value_type = std::pair<long, int>;
  // The index stored for keyframe `kf`, inserted (0) when there is none.
  int& operator[](long kf) {
    auto it = Find(kf);
    if (it == items_.end() || it->first != kf) it = items_.insert(it, {kf, 0});
    return it->second;
  }
  void erase(long kf) {
    const auto it = Find(kf);
    if (it != items_.end() && it->first == kf) items_.erase(it);
  }
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  std::vector<value_type>::const_iterator begin() const { return items_.begin(); }
  std::vector<value_type>::const_iterator end() const { return items_.end(); }

 private:
  std::vector<value_type>::iterator Find(long kf) {
    return std::lower_bound(items_.begin(), items_.end(), kf, [](const value_type& o, long id) { return o.first < id; });
  }
  std::vector<value_type> items_;
};

struct MapPoint {
  long id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world frame
  cv::Mat descriptor;                                  // 1 x 32 CV_8U
  int octave = 0;                                      // of the keypoint that created it
  double distance = 1.0;                               // from the camera that created it (metres)
  long first_keyframe = 0;
  int visible = 0;                                     // frames it was projected into
  int found = 0;                                       // frames it was matched in
  Observations observations;                           // keyframe id -> keypoint index
  bool bad = false;
};

struct KeyFrame {
  long id = 0;
  long frame = 0;                       // index of the frame it was made from
  Pose world_from_camera = Pose::Identity();
  std::vector<cv::KeyPoint> keypoints;  // undistorted
  cv::Mat descriptors;                  // N x 32
  std::vector<float> depth;             // metres, 0 = none
  std::vector<long> points;             // map point id per keypoint, -1 = none
  int tracked = -1;                     // inliers of the first frame tracked after it (-1 = not yet)
};

class Map {
 public:
  KeyFrame& AddKeyFrame(KeyFrame keyframe);
  MapPoint& AddPoint(MapPoint point);
  KeyFrame* FindKeyFrame(long id);
  MapPoint* FindPoint(long id);
  const KeyFrame* FindKeyFrame(long id) const { return const_cast<Map*>(this)->FindKeyFrame(id); }
  const MapPoint* FindPoint(long id) const { return const_cast<Map*>(this)->FindPoint(id); }
  const std::deque<std::unique_ptr<KeyFrame>>& keyframes() const { return keyframes_; }
  size_t point_count() const { return point_count_; }
  long next_point_id() const { return next_point_id_; }
  long next_keyframe_id() const { return next_keyframe_id_; }

  // Adds an observation of point `id` by keypoint `index` of keyframe `kf`.
  void Observe(long id, KeyFrame* kf, int index);
  // Removes a point and every observation of it.
  void ErasePoint(long id);
  // Removes the oldest keyframe whose id is not in `protect`, and points left without observations.
  void EraseOldestKeyFrame(const std::vector<long>& protect);
  // Keyframes sharing at least `min_shared` points with keyframe `id`, most shared first (ties: newer first).
  std::vector<std::pair<long, int>> Covisible(long id, int min_shared) const;
  void Clear();

 private:
  void RemovePoint(long id);  // the point alone (its observations are the caller's)

  std::deque<std::unique_ptr<KeyFrame>> keyframes_;   // by id, oldest first
  // Indexed by id (ids are handed out in sequence and never reused): a lookup is one load, where a
  // std::map's was a tree walk that cost 5 % of a run (issue 19's profile). Erased points are null.
  std::vector<std::unique_ptr<MapPoint>> points_;
  size_t point_count_ = 0;
  long next_point_id_ = 0, next_keyframe_id_ = 0;
};

}  // namespace doe::slam
