// The CPU side of geometry that moves, shared by both renderer backends: what SetObjectPose and
// SetSurfaceVertices stage (renderer.h), the world-frame vertices computed from the staged state, and
// the image region a silhouette search has to cover. The backends keep their own device-side copies
// (Embree's vertex buffers, OSMesa's GL buffers) and the previous state they need for displacement.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

#include "core/camera.h"
#include "core/pose.h"
#include "sim/render/renderer.h"
#include "sim/world/world.h"

namespace doe::sim {

// Camera z (metres) at or below which a vertex counts as behind the camera for the silhouette search
// (its projection is not used, and the whole image is searched). Both backends use this one value:
// Embree had 1e-3, OSMesa its near clipping plane 1e-3f (1e-3 + 4.7e-11). The result does not depend
// on which of the two it is: while every vertex lies in front of the camera centre, the object's image
// lies inside the box of the projected vertices, so searching that box (with its margin) or the whole
// image finds the same pixels.
inline constexpr double kSilhouetteNearZ = 1e-3;

// One surface of an object as a backend draws it, in the order the backend added them.
struct StagedSurface {
  size_t object = 0, surface = 0;
  bool dynamic = false;
  const TriangleMesh* mesh = nullptr;  // object-frame data (owned by the world the staging poses)
  std::vector<Eigen::Vector3f> deformed_positions, deformed_normals;  // object frame; empty = the mesh's
  bool staged = false;                 // new vertices or pose waiting for the next frame
  // World frame, from the last UpdateWorldVertices: positions, normals (of the deformed or rest
  // normals; empty when there are none) and the positions' bounding box.
  std::vector<Eigen::Vector3f> world_positions, world_normals;
  Eigen::AlignedBox3f bounds;
};

class DynamicGeometry {
 public:
  // `world` is the backend's own copy: poses are written into its objects. It must outlive this.
  explicit DynamicGeometry(World* world) : world_(world) {}

  // Adds surface `surface` of object `object` and computes its world-frame vertices; returns its index.
  size_t Add(size_t object, size_t surface);
  size_t size() const { return surfaces_.size(); }
  StagedSurface& operator[](size_t i) { return surfaces_[i]; }
  const StagedSurface& operator[](size_t i) const { return surfaces_[i]; }

  // Renderer::SetObjectPose and SetSurfaceVertices: checks, then stages (DOE_CHECK on a bad index, a
  // static object or a vertex count other than the mesh's).
  void SetObjectPose(size_t object, const Pose& world_from_object);
  void SetSurfaceVertices(size_t object, size_t surface, const std::vector<Eigen::Vector3f>& positions,
                          const std::vector<Eigen::Vector3f>& normals);

  // The world-frame vertices of surface i from its object's pose and its deformed (or rest) vertices;
  // clears `staged`.
  void UpdateWorldVertices(size_t i);

  // Where a silhouette search of a dynamic object must look: the box of its projected vertices with a
  // margin of one pixel before and two after, clipped to the image; the whole image if a vertex lies
  // behind the camera (z <= kSilhouetteNearZ); nullopt if no vertex is in front or the box misses the image.
  std::optional<cv::Rect> SilhouetteRegion(size_t object, const PinholeCamera& camera,
                                           const Pose& world_from_camera) const;

 private:
  void CheckDynamic(size_t object, const char* what) const;

  World* world_;
  std::vector<StagedSurface> surfaces_;
};

// The base of both backends: it owns the backend's copy of the world, whose poses and meshes the
// staging refers to, and implements the staging half of the Renderer interface with DynamicGeometry.
class StagingRenderer : public Renderer {
 public:
  StagingRenderer(const StagingRenderer&) = delete;
  StagingRenderer& operator=(const StagingRenderer&) = delete;

  void SetObjectPose(size_t object, const Pose& world_from_object) final {
    staging_.SetObjectPose(object, world_from_object);
  }
  void SetSurfaceVertices(size_t object, size_t surface, const std::vector<Eigen::Vector3f>& positions,
                          const std::vector<Eigen::Vector3f>& normals) final {
    staging_.SetSurfaceVertices(object, surface, positions, normals);
  }

 protected:
  explicit StagingRenderer(const World& world) : world_(world), staging_(&world_) {}

  World world_;              // a copy: the renderer owns the meshes its surfaces point into
  DynamicGeometry staging_;  // per surface the backend draws, in the order it added them
};

}  // namespace doe::sim
