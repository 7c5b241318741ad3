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
// DatasetRender below is the same render frame by frame, for a caller that uses the frames directly.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/detections.h"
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

// One rendered frame as the dataset's files hold it: the pixels its PNGs decode to, and its entry of
// detections.json as that file reads back.
struct DatasetFrame {
  int index = 0;
  double stamp = 0;
  cv::Mat color;     // CV_8UC3, BGR (rgb/)
  cv::Mat depth;     // CV_16UC1, metres x 5000 (depth/)
  cv::Mat instance;  // CV_16UC1 instance ids (mask/)
  cv::Mat moving;    // CV_8UC1, 255 where the surface moved (moving/)
  std::vector<Detection> detections;
};

// The render behind RenderDataset, frame by frame, for a caller that uses every frame as soon as it
// is rendered (`doe run` tracks it in the same pass, without reading the images back). Output bytes
// are those of RenderDataset. The caller owns the folder and its atomicity (RenderDataset renders
// into a temporary folder that it renames at the end).
class DatasetRender {
 public:
  // Builds the world, the camera motion, the sensor and the renderer (InputError for a bad scene) and
  // writes into `folder` (created if missing; must be empty) what is known before the first frame:
  // rgb.txt, depth.txt, associations.txt, groundtruth.txt, camera.yaml, instances.json and scene.yaml,
  // and the image folders. With `images` false no image is written (the folders stay empty): the
  // frames are only handed to the caller.
  DatasetRender(const SceneDescription& scene, const std::filesystem::path& folder, const std::string& program_version,
                bool images = true);
  ~DatasetRender();  // waits for the PNG encoders still running
  DatasetRender(const DatasetRender&) = delete;
  DatasetRender& operator=(const DatasetRender&) = delete;

  int frames() const;    // the scene's
  int rendered() const;  // frames rendered so far
  double setup_seconds() const;
  // Renders the next frame and queues its PNGs (encoded while the next frames render). The frame
  // stays valid until the next call. InputError once every frame is rendered.
  const DatasetFrame& Next();
  // Renders the next frame for the files alone (what RenderDataset does): its depth values and
  // moving mask are computed by the encoders, off the caller's thread.
  void RenderNext();
  // After the last frame: waits for the PNGs, then writes boxes.json, detections.json, depth_gt.txt
  // and manifest.json. `seconds` of the report is the time since construction.
  RenderDatasetReport Finish();

 private:
  void Advance(bool hand_over);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace doe::sim
