#include "sim/render/dynamic_geometry.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace doe::sim {

size_t DynamicGeometry::Add(size_t object, size_t surface) {
  const Object& o = world_->objects[object];
  StagedSurface s;
  s.object = object;
  s.surface = surface;
  s.dynamic = o.dynamic;
  s.mesh = &o.surfaces[surface].mesh;
  surfaces_.push_back(std::move(s));
  UpdateWorldVertices(surfaces_.size() - 1);
  return surfaces_.size() - 1;
}

void DynamicGeometry::CheckDynamic(size_t object, const char* what) const {
  DOE_CHECK(object < world_->objects.size(), "object index out of range");
  DOE_CHECK(world_->objects[object].dynamic, std::string("only dynamic objects ") + what + ": " +
                                                 world_->objects[object].name);
}

void DynamicGeometry::SetObjectPose(size_t object, const Pose& world_from_object) {
  CheckDynamic(object, "move");
  world_->objects[object].world_from_object = world_from_object;
  for (StagedSurface& s : surfaces_)
    if (s.object == object) s.staged = true;
}

void DynamicGeometry::SetSurfaceVertices(size_t object, size_t surface, const std::vector<Eigen::Vector3f>& positions,
                                         const std::vector<Eigen::Vector3f>& normals) {
  CheckDynamic(object, "deform");
  for (StagedSurface& s : surfaces_) {
    if (s.object != object || s.surface != surface) continue;
    DOE_CHECK(positions.size() == s.mesh->positions.size(), "deformed vertex count differs from the mesh's");
    DOE_CHECK(normals.empty() || normals.size() == positions.size(), "one normal per deformed vertex");
    s.deformed_positions = positions;
    s.deformed_normals = normals;
    s.staged = true;
  }
}

void DynamicGeometry::UpdateWorldVertices(size_t i) {
  StagedSurface& s = surfaces_[i];
  const Object& o = world_->objects[s.object];
  const Eigen::Matrix3f r = o.world_from_object.linear().cast<float>();
  const Eigen::Vector3f t = o.world_from_object.translation().cast<float>();
  const std::vector<Eigen::Vector3f>& positions = s.deformed_positions.empty() ? s.mesh->positions : s.deformed_positions;
  const std::vector<Eigen::Vector3f>& normals = s.deformed_normals.empty() ? s.mesh->normals : s.deformed_normals;
  s.world_positions.resize(positions.size());
  s.bounds.setEmpty();
  for (size_t v = 0; v < positions.size(); ++v) {
    s.world_positions[v] = r * positions[v] + t;
    s.bounds.extend(s.world_positions[v]);
  }
  s.world_normals.resize(normals.size());
  for (size_t v = 0; v < normals.size(); ++v) s.world_normals[v] = r * normals[v];
  s.staged = false;
}

std::optional<cv::Rect> DynamicGeometry::SilhouetteRegion(size_t object, const PinholeCamera& camera,
                                                          const Pose& world_from_camera) const {
  const Pose camera_from_world = world_from_camera.inverse();
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  bool behind = false, any = false;
  for (const StagedSurface& s : surfaces_) {
    if (s.object != object) continue;
    for (const Eigen::Vector3f& p : s.world_positions) {
      const Eigen::Vector3d c = camera_from_world * p.cast<double>();
      if (c.z() <= kSilhouetteNearZ) {
        behind = true;
        continue;
      }
      const Eigen::Vector2d px = camera.Project(c);
      if (!px.allFinite()) {  // a lens polynomial overflowing far outside the view: search everything
        behind = true;
        continue;
      }
      u0 = std::min(u0, px.x()), v0 = std::min(v0, px.y()), u1 = std::max(u1, px.x()), v1 = std::max(v1, px.y());
      any = true;
    }
  }
  if (!any && !behind) return std::nullopt;
  if (behind) return cv::Rect(0, 0, camera.width, camera.height);
  // Clamped before the conversion to int: a vertex just in front of the camera and far to the side
  // projects to millions of pixels (the conversion was undefined and gave an empty region: a person
  // filling the view had no silhouette, found by RenderProperty.BoxesAgreeWithTheMasksAndTheSilhouettes).
  const auto inside = [](double v, int size) { return std::clamp(v, -4.0, size + 4.0); };
  u0 = inside(u0, camera.width), u1 = inside(u1, camera.width);
  v0 = inside(v0, camera.height), v1 = inside(v1, camera.height);
  const int x0 = std::max(0, static_cast<int>(std::floor(u0)) - 1), y0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
  const int x1 = std::min(camera.width, static_cast<int>(std::ceil(u1)) + 2);
  const int y1 = std::min(camera.height, static_cast<int>(std::ceil(v1)) + 2);
  if (x1 <= x0 || y1 <= y0) return std::nullopt;
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

}  // namespace doe::sim
