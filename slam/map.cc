#include "slam/map.h"

#include <algorithm>

namespace doe::slam {

KeyFrame& Map::AddKeyFrame(KeyFrame keyframe) {
  keyframe.id = next_keyframe_id_++;
  keyframes_.push_back(std::make_unique<KeyFrame>(std::move(keyframe)));
  return *keyframes_.back();
}

MapPoint& Map::AddPoint(MapPoint point) {
  point.id = next_point_id_++;
  points_.resize(static_cast<size_t>(next_point_id_));
  std::unique_ptr<MapPoint>& slot = points_[static_cast<size_t>(point.id)];
  slot = std::make_unique<MapPoint>(std::move(point));
  ++point_count_;
  return *slot;
}

KeyFrame* Map::FindKeyFrame(long id) {
  auto it = std::lower_bound(keyframes_.begin(), keyframes_.end(), id,
                             [](const std::unique_ptr<KeyFrame>& k, long value) { return k->id < value; });
  return it != keyframes_.end() && (*it)->id == id ? it->get() : nullptr;
}

MapPoint* Map::FindPoint(long id) {
  return id >= 0 && static_cast<size_t>(id) < points_.size() ? points_[static_cast<size_t>(id)].get() : nullptr;
}

void Map::RemovePoint(long id) {
  if (FindPoint(id) == nullptr) return;
  points_[static_cast<size_t>(id)].reset();
  --point_count_;
}

void Map::Observe(long id, KeyFrame* kf, int index) {
  MapPoint* p = FindPoint(id);
  if (!p) return;
  p->observations[kf->id] = index;
  kf->points[static_cast<size_t>(index)] = id;
}

void Map::ErasePoint(long id) {
  const MapPoint* p = FindPoint(id);
  if (!p) return;
  for (const auto& [kf_id, index] : p->observations)
    if (KeyFrame* kf = FindKeyFrame(kf_id)) kf->points[static_cast<size_t>(index)] = -1;
  RemovePoint(id);
}

void Map::EraseOldestKeyFrame(const std::vector<long>& protect) {
  for (auto it = keyframes_.begin(); it != keyframes_.end(); ++it) {
    if (std::find(protect.begin(), protect.end(), (*it)->id) != protect.end()) continue;
    const long id = (*it)->id;
    for (long pid : (*it)->points) {
      if (pid < 0) continue;
      MapPoint* p = FindPoint(pid);
      if (!p) continue;
      p->observations.erase(id);
      if (p->observations.empty()) RemovePoint(pid);
    }
    keyframes_.erase(it);
    return;
  }
}

std::vector<std::pair<long, int>> Map::Covisible(long id, int min_shared) const {
  std::map<long, int> shared;
  auto it = std::lower_bound(keyframes_.begin(), keyframes_.end(), id,
                             [](const std::unique_ptr<KeyFrame>& k, long value) { return k->id < value; });
  if (it == keyframes_.end() || (*it)->id != id) return {};
  for (long pid : (*it)->points) {
    if (pid < 0) continue;
    const MapPoint* p = FindPoint(pid);
    if (!p) continue;
    for (const auto& [other, index] : p->observations)
      if (other != id) ++shared[other];
  }
  std::vector<std::pair<long, int>> out;
  for (const auto& [other, count] : shared)
    if (count >= min_shared) out.emplace_back(other, count);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first > b.first;
  });
  return out;
}

void Map::Clear() {
  keyframes_.clear();
  for (auto& p : points_) p.reset();
  point_count_ = 0;
}

}  // namespace doe::slam
