// The renderer interface every backend implements (Embree now, OSMesa later): draw a World from a
// camera pose into colour, z-depth, instance ids and normals.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "core/camera.h"
#include "core/pose.h"
#include "sim/world.h"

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
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual std::string name() const = 0;
  // Moves a rigid object (an index into World::objects) to a new pose for the next Render.
  virtual void SetObjectPose(size_t object, const Pose& world_from_object) = 0;
  // Renders the world as seen by `camera` at world_from_camera. Buffers are (re)allocated to the
  // camera's size. Pixel centres are at integer coordinates (see core/camera.h).
  virtual void Render(const PinholeCamera& camera, const Pose& world_from_camera, RenderedFrame* out) = 0;
};

}  // namespace doe::sim
