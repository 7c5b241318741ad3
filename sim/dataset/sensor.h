// Sensor realism on top of the clean render (issue 9; formulas in REFERENCE.md section 5):
//   - depth noise: ICL-NUIM / Handa et al. 2014 Kinect v1 (lateral jitter with bilinear resampling,
//     Barron-Malik disparity quantisation) or Nguyen, Izadi, Lovell 2012 (axial and lateral sigma with
//     the incidence-angle term);
//   - dropouts: outside the working range, at grazing incidence, on very dark surfaces, and holes
//     around depth discontinuities;
//   - colour: ICL-NUIM CCD noise (signal-dependent plus constant) and a drifting exposure gain;
//   - motion blur: k renders spread over the exposure, colour averaged, the geometry (depth, ids,
//     displacement, normals) from the mid-exposure render;
//   - rolling shutter: bands of rows rendered at their own times (camera pose and skinned geometry);
//   - lens distortion: Brown-Conrady applied to the ideal render by a remap (nearest for depth, ids
//     and displacement, bilinear for colour).
// All randomness comes from counter-based streams seeded by (seed, frame, stream, row): the output
// does not depend on the thread count or on which frames were rendered before.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/camera.h"
#include "core/pose.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene.h"

namespace doe::sim {

// ---- The models, one pixel at a time (exposed for tests) ----

// Barron-Malik quantisation as ICL-NUIM uses it, z in metres, `gaussian` a N(0, 1) sample:
//   z' = 35130 / round(35130 / round(100 z) + sigma * gaussian + 0.5) / 100.
// 35130 = 8 f b in 1/8-pixel disparity units and centimetres (f about 585 px, b = 7.5 cm): the output
// lies on the levels 351.3 / k metres for whole k.
// Computed in float (round(x) as floor(x + 0.5), no ties in practice) with a table of 35130 / z_cm.
float KinectV1Depth(float z, float gaussian, float disparity_sigma = 1.0f / 6.0f);
inline constexpr double kKinectDisparityConstant = 35130.0;
// Nguyen et al. 2012: axial sigma (metres) at z metres and incidence theta (radians from the
// surface normal); the angle term only beyond 60 degrees.
double NguyenAxialSigma(double z, double theta);
// Nguyen et al. 2012: lateral sigma in pixels.
double NguyenLateralSigma(double theta);
// Probability that a pixel seen at incidence theta (radians) has no depth: 0 up to
// desc.grazing_start_deg, rising quadratically to 1 at desc.grazing_deg.
double GrazingDropProbability(const SensorDesc& desc, double theta);

// ---- Whole images ----

// Depth noise and dropouts for one camera. Normals (camera frame) are needed for the incidence
// angle by the nguyen model and grazing dropouts (NeedsNormals).
class DepthNoise {
 public:
  DepthNoise(const SensorDesc& desc, const PinholeCamera& camera);
  bool active() const { return active_; }
  bool NeedsNormals() const;
  // Sensor depth of `frame` from the clean depth, normals (may be empty when not needed) and the
  // clean colour (CV_8UC3 BGR, for dark surfaces). `out` never shares memory with `depth`.
  void Apply(uint64_t frame, const cv::Mat1f& depth, const cv::Mat3f& normal, const cv::Mat& color,
             cv::Mat1f* out) const;

 private:
  SensorDesc desc_;
  PinholeCamera camera_;
  bool active_ = false;
  cv::Mat3f rays_;  // unit viewing direction per pixel (camera frame)
  // The angle-dependent terms tabulated over cos(theta) in [0, 1] (kAngleSteps entries): the drop
  // probability (x 65536), sigma_L, and Nguyen's axial angle term before its 1 / sqrt(z).
  static constexpr int kAngleSteps = 4096;
  std::vector<uint32_t> drop_;
  std::vector<float> lateral_, axial_angle_;
};

// Colour noise and gain for one sequence: `color` CV_32FC3 BGR in [0, 255] (e.g. a motion-blur
// average) or CV_8UC3 (the same values give the same bytes) to CV_8UC3. Gain(frame) is the drifting
// exposure gain (1 without drift).
class ColorNoise {
 public:
  ColorNoise(const SensorDesc& desc, double fps);
  bool active() const { return desc_.color_noise || desc_.gain_drift > 0; }
  double Gain(uint64_t frame) const;
  void Apply(uint64_t frame, const cv::Mat& color, cv::Mat* out) const;

 private:
  template <typename T>
  void ApplyTo(uint64_t frame, const cv::Mat& color, cv::Mat* out) const;
  SensorDesc desc_;
  double fps_;
  mutable std::vector<double> log_gain_;  // prefix sums of the random walk, grown on demand
  // Per channel (BGR), sigma in 8-bit units at intensity v (0-255), tabulated in 1/8 steps.
  static constexpr int kSigmaSteps = 2048;
  std::vector<float> sigma_[3];
};

// Brown-Conrady distortion of ideal (pinhole) renders into the image of `camera` (with its
// distortion): the map from each distorted pixel to where it lies in the ideal image. The ideal
// camera is the same pinhole, on a canvas grown so that every distorted pixel falls inside it.
class LensDistortion {
 public:
  explicit LensDistortion(const PinholeCamera& camera);
  const PinholeCamera& ideal_camera() const { return ideal_; }
  const cv::Mat2f& map() const { return map_; }  // distorted pixel -> ideal canvas pixel
  cv::Point2i canvas_offset() const { return offset_; }  // ideal canvas pixel + offset = pinhole pixel
  // Depth, ids, displacement and normals nearest, colour bilinear; 0 outside the canvas.
  void Apply(const RenderedFrame& ideal, RenderedFrame* out) const;
  void ApplyColor(const cv::Mat3f& ideal, cv::Mat3f* out) const;

 private:
  PinholeCamera camera_, ideal_;
  cv::Mat2f map_;
  cv::Mat nearest_map_, linear_map_, linear_fraction_;  // fixed-point maps (cv::convertMaps)
  cv::Point2i offset_;
};

// One captured frame: the clean ground truth on the sensor's pixel grid and the sensor images.
struct SensorFrame {
  RenderedFrame truth;  // clean depth (depth_gt), ids, displacement (moving masks), clean colour
  cv::Mat color;        // CV_8UC3 sensor colour (rgb/)
  cv::Mat1f depth;      // sensor depth (depth/), 0 = no measurement
};

// Renders frames through a Renderer with the temporal effects (motion blur, rolling shutter), then
// distortion, depth noise and colour noise. The clean profile is one Render call, as without it.
class SensorCapture {
 public:
  SensorCapture(const SensorDesc& desc, const PinholeCamera& camera, double fps);
  // The camera of the output images (with the sensor's distortion if any): camera.yaml, boxes.
  const PinholeCamera& camera() const { return camera_; }
  // The camera the renderer draws with (pinhole when the sensor distorts).
  const PinholeCamera& render_camera() const { return render_camera_; }
  bool NeedsNormals() const { return depth_noise_.NeedsNormals(); }
  // True when the depth images are the clean depth itself (no depth model, no dropouts).
  bool CleanDepth() const { return !depth_noise_.active(); }
  bool temporal() const { return desc_.blur_samples > 1 || desc_.readout > 0; }
  // True when SensorFrame::truth is one Render with camera() at the frame's pose (no lens, no blur or
  // rolling shutter), as the renderer left it.
  bool DirectRender() const { return !lens_ && !temporal(); }

  // Makes the renderer's state that at time `current`, with `previous` as the state before (for the
  // displacement): stages the actors and calls AdvanceFrame. `previous` is NaN when the render's
  // displacement is not used (motion-blur samples other than the middle one).
  using StageFn = std::function<void(double previous, double current)>;
  using PoseFn = std::function<Pose(double t)>;
  // Captures frame `frame` whose mid-exposure time is t (the previous frame's: t_previous). Every
  // render at t + o is staged as stage(t_previous + o, t + o). On return the renderer's state is that
  // of time t (for silhouettes).
  void Capture(Renderer& renderer, uint64_t frame, double t, double t_previous, const PoseFn& pose_at,
               const StageFn& stage, SensorFrame* out);

 private:
  void RenderTemporal(Renderer& renderer, double t, double t_previous, const PoseFn& pose_at, const StageFn& stage,
                      RenderedFrame* ideal, cv::Mat3f* color);

  SensorDesc desc_;
  PinholeCamera camera_, render_camera_;
  double fps_;
  DepthNoise depth_noise_;
  ColorNoise color_noise_;
  std::optional<LensDistortion> lens_;
  RenderedFrame ideal_, sample_;  // scratch
  cv::Mat3f color_sum_, color_;
};

}  // namespace doe::sim
