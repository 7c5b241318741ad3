// The renderer interface both backends implement (Embree: embree_renderer.h, ray casting; OSMesa:
// osmesa_renderer.h, rasterisation; make_renderer.h makes one by name): draw a World from a camera
// pose into colour, z-depth, instance ids, displacement and normals.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/camera.h"
#include "core/pose.h"
#include "sim/world/world.h"

namespace doe::sim {

struct RenderOptions {
  int supersample = 1;   // s x s colour samples per pixel (depth and ids come from the pixel centre)
  bool shadows = false;  // hard shadows for lights with cast_shadows
  bool normals = false;  // fill RenderedFrame::normal
  int threads = 0;       // worker threads for the backend's own pool; 0 = all cores
  void Check() const;    // throws InputError
};

struct RenderedFrame {
  cv::Mat color;              // CV_8UC3, BGR
  cv::Mat1f depth;            // z-depth in metres along the optical axis; 0 = no surface
  cv::Mat_<uint16_t> instance;  // Object::instance_id of the surface seen; 0 = none
  cv::Mat3f normal;           // unit surface normal in the camera frame (only with options.normals)
  // World-space motion (metres, x y z) of the surface point seen, from the previous frame's state to
  // this one's (see Renderer::AdvanceFrame): the deformed geometry's displacement at the hit point.
  // Zero on static objects and where nothing is hit.
  cv::Mat3f displacement;
};

// The projection of one object, for ground-truth boxes.
struct Silhouette {
  cv::Rect full_box;   // bounding box of the object's unoccluded silhouette (pixels), empty if unseen
  int pixels = 0;      // pixel centres the object would cover if nothing occluded it
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual std::string name() const = 0;
  // Stages a new pose for an object (an index into World::objects).
  virtual void SetObjectPose(size_t object, const Pose& world_from_object) = 0;
  // Stages deformed vertices (object frame; positions and normals, as many as the surface's mesh has)
  // for one surface of a dynamic object, e.g. a skinned person.
  virtual void SetSurfaceVertices(size_t object, size_t surface, const std::vector<Eigen::Vector3f>& positions,
                                  const std::vector<Eigen::Vector3f>& normals) = 0;
  // Makes the staged state current: the state before becomes "previous" for RenderedFrame::displacement
  // (objects with nothing staged did not move), and acceleration structures are refit. Call once per
  // frame, after staging and before Render.
  virtual void AdvanceFrame() = 0;
  // The unoccluded silhouette of a dynamic object in the current state (pixel centres covered).
  // `rendered_instance`, if given, is RenderedFrame::instance of this renderer's Render with the same
  // camera and pose in the current state: a renderer may count the pixels where it shows the object
  // without testing them again (the result is the same).
  virtual Silhouette ObjectSilhouette(size_t object, const PinholeCamera& camera, const Pose& world_from_camera,
                                      const cv::Mat_<uint16_t>* rendered_instance = nullptr) = 0;
  // Renders the world as seen by `camera` at world_from_camera. Buffers are (re)allocated to the
  // camera's size. Pixel centres are at integer coordinates (see core/camera.h).
  virtual void Render(const PinholeCamera& camera, const Pose& world_from_camera, RenderedFrame* out) = 0;
  // Renders only rows [row_begin, row_end) of that image into `out`, whose buffers must already have
  // the camera's size (the other rows are left as they are); each rendered pixel equals Render's.
  // Used for rolling shutter (sim/dataset/sensor.h). The default renders the whole image and copies the rows.
  virtual void RenderRows(const PinholeCamera& camera, const Pose& world_from_camera, int row_begin, int row_end,
                          RenderedFrame* out);
};

inline void Renderer::RenderRows(const PinholeCamera& camera, const Pose& world_from_camera, int row_begin,
                                 int row_end, RenderedFrame* out) {
  RenderedFrame full;
  Render(camera, world_from_camera, &full);
  const cv::Range rows(row_begin, row_end);
  full.color.rowRange(rows).copyTo(out->color.rowRange(rows));
  full.depth.rowRange(rows).copyTo(out->depth.rowRange(rows));
  full.instance.rowRange(rows).copyTo(out->instance.rowRange(rows));
  full.displacement.rowRange(rows).copyTo(out->displacement.rowRange(rows));
  if (!full.normal.empty()) full.normal.rowRange(rows).copyTo(out->normal.rowRange(rows));
}

}  // namespace doe::sim
