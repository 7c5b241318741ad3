// Renders a scene into a TUM RGB-D dataset folder (the work of `doe render`):
//   rgb/<ts>.png, depth/<ts>.png (16-bit, metres x 5000), mask/<ts>.png (16-bit instance ids),
//   moving/<ts>.png (8-bit, 255 where the surface seen moved more than ground_truth.moving_threshold
//   in the world since the previous frame), rgb.txt, depth.txt, associations.txt, groundtruth.txt
//   (world_from_camera per frame), instances.json, boxes.json (per frame, the dynamic objects' full and
//   visible boxes and visible fractions), detections.json (the simulated detector's output, see
//   sim/dataset/detector.h for both formats), camera.yaml (ORB-SLAM3 settings), scene.yaml, manifest.json
//   (the options, and "dynamic_share": the moving masks' share of pixels over the frames, core/dynamic_share.h).
// With a sensor profile (scene `sensor:`, sim/dataset/sensor.h) rgb/ and depth/ hold the sensor's images; the
// clean depth is listed in depth_gt.txt (same stamps): depth_gt/<ts>.png when the sensor changes depth
// (a depth model or dropouts), otherwise depth/<ts>.png itself (no copy is written), and mask/,
// moving/, boxes.json describe the clean geometry on the sensor's pixel grid (after distortion and
// rolling shutter; the mid-exposure render under motion blur). groundtruth.txt: the mid-exposure pose.
// Everything is written into a hidden temporary folder beside the output and renamed into place at
// the end, so an interrupted render never leaves a folder that looks complete. PNG encoding of one
// frame overlaps the rendering of the next. Output bytes do not depend on the thread count.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/scene/scene.h"

namespace doe::sim {

struct RenderDatasetOptions {
  std::filesystem::path output;       // the dataset folder to create
  bool force = false;                 // replace an existing output folder
  std::string program_version;        // written to manifest.json
  void Check() const;                 // throws InputError
};

struct RenderDatasetReport {
  int frames = 0;
  size_t triangles = 0;
  double seconds = 0;          // wall time of the whole render
  double setup_seconds = 0;    // of which building the world, textures and acceleration structure
  double render_seconds = 0;   // of which inside Renderer::Render (PNG encoding runs alongside)
};

// `progress(done)` is called after each frame; `cancel` (may be null) is polled between frames: when
// set, the temporary folder is removed and InputError("interrupted") is thrown.
RenderDatasetReport RenderDataset(const SceneDescription& scene, const RenderDatasetOptions& options,
                                  const std::function<void(int)>& progress = {},
                                  const std::atomic<bool>* cancel = nullptr);

}  // namespace doe::sim
