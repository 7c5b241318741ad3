// Sensor realism: profiles, seeded noise streams, depth and colour noise, lens distortion and the
// temporal capture (motion blur, rolling shutter). See sensor.h.
#include "sim/dataset/sensor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/random.h"

namespace doe::sim {

namespace {

// ---- Seeded streams ----

enum Stream : uint64_t { kDepthStream = 1, kColorStream = 2, kGainStream = 3 };

// N(0, 1) by table: 2^12 quantiles at (i + 0.5) / 2^12, rescaled to unit variance (the tails beyond
// 3.5 sigma are cut). 16 kB: it stays in the L1 cache. Four samples per 64-bit draw.
constexpr int kGaussianBits = 12;
constexpr int kGaussianSize = 1 << kGaussianBits;
const std::array<float, kGaussianSize>& GaussianTable() {
  static const std::array<float, kGaussianSize> table = [] {
    std::array<float, kGaussianSize> t{};
    std::array<double, kGaussianSize> x{};
    double sum_sq = 0;
    for (int i = 0; i < kGaussianSize / 2; ++i) {
      const double q = (i + 0.5) / kGaussianSize;  // lower tail
      // Abramowitz and Stegun 26.2.23, then Newton steps on Phi(x) = q.
      const double s = std::sqrt(-2.0 * std::log(q));
      double v = -(s - (2.515517 + 0.802853 * s + 0.010328 * s * s) /
                           (1.0 + 1.432788 * s + 0.189269 * s * s + 0.001308 * s * s * s));
      for (int k = 0; k < 4; ++k) {
        const double cdf = 0.5 * std::erfc(-v / std::sqrt(2.0));
        const double pdf = std::exp(-0.5 * v * v) / std::sqrt(2.0 * M_PI);
        v -= (cdf - q) / pdf;
      }
      x[static_cast<size_t>(i)] = v;
      x[static_cast<size_t>(kGaussianSize - 1 - i)] = -v;
      sum_sq += 2 * v * v;
    }
    const double scale = 1.0 / std::sqrt(sum_sq / kGaussianSize);
    for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>(x[i] * scale);
    return t;
  }();
  return table;
}

// A counter-based stream (splitmix64, core/random.h) for one (seed, frame, stream, row), drawn 16 bits
// at a time.
class Rng {
 public:
  Rng(uint64_t seed, uint64_t frame, uint64_t stream, uint64_t row)
      : bits_source_(Mix64(Mix64(Mix64(seed + 0x243f6a8885a308d3ULL) ^ frame) ^ (stream << 32)) ^ row),
        table_(GaussianTable().data()) {}
  uint64_t Next() { return bits_source_.Next(); }
  float Gaussian() { return table_[Chunk() >> (16 - kGaussianBits)]; }
  float Uniform() { return (static_cast<float>(Chunk()) + 0.5f) / 65536.0f; }
  uint32_t Uniform16() { return Chunk(); }  // uniform in [0, 65536)

 private:
  uint32_t Chunk() {
    if (left_ == 0) bits_ = Next(), left_ = 4;
    const uint32_t c = static_cast<uint32_t>(bits_ & 0xFFFFu);
    bits_ >>= 16;
    --left_;
    return c;
  }
  SplitMix64 bits_source_;
  const float* table_;
  uint64_t bits_ = 0;
  int left_ = 0;
};

template <typename F>
void ParallelRows(int rows, F&& f) {
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) f(y);
  });
}

// Bilinear depth at (x, y); nearest where a neighbour has no depth (no mixing with "nothing").
float SampleDepthBilinear(const cv::Mat1f& depth, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(depth.cols - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(depth.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, depth.cols - 1), y1 = std::min(y0 + 1, depth.rows - 1);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const float a = depth(y0, x0), b = depth(y0, x1), c = depth(y1, x0), d = depth(y1, x1);
  if (a <= 0 || b <= 0 || c <= 0 || d <= 0) {
    return depth(fy < 0.5f ? y0 : y1, fx < 0.5f ? x0 : x1);
  }
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

// Nearest pixel index of a coordinate, clamped into [0, size).
inline int NearestIndex(float v, int size) {
  return static_cast<int>(std::clamp(v, 0.0f, static_cast<float>(size - 1)) + 0.5f);
}

}  // namespace

// ---- Per-pixel models ----

namespace {

// 35130 / z_cm for whole centimetres up to 40.96 m.
const std::array<float, 4096>& KinectDisparityTable() {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    for (size_t cm = 1; cm < t.size(); ++cm) t[cm] = static_cast<float>(kKinectDisparityConstant / static_cast<double>(cm));
    return t;
  }();
  return table;
}

// 351.3 / k metres for the disparity levels k of depths down to 1 cm.
constexpr size_t kKinectLevels = 35200;
const std::array<float, kKinectLevels>& KinectLevelTable() {
  static const std::array<float, kKinectLevels> table = [] {
    std::array<float, kKinectLevels> t{};
    for (size_t k = 1; k < t.size(); ++k) t[k] = static_cast<float>(kKinectDisparityConstant / 100.0 / static_cast<double>(k));
    return t;
  }();
  return table;
}

}  // namespace

namespace {

// KinectV1Depth with the tables passed in (no static-initialisation guard per pixel).
inline float KinectV1DepthWith(const float* disparities, const float* levels, float z, float gaussian,
                               float disparity_sigma) {
  if (!(z > 0)) return 0;
  const int z_cm = static_cast<int>(std::min(z, 1e4f) * 100.0f + 0.5f);
  if (z_cm < 1) return 0;
  const float disparity = z_cm < 4096 ? disparities[z_cm]
                                      : static_cast<float>(kKinectDisparityConstant) / static_cast<float>(z_cm);
  const float shifted = disparity + disparity_sigma * gaussian + 1.0f;  // round(d + n + 0.5) = floor(d + n + 1)
  if (shifted < 1.0f) return 0;  // beyond the last disparity level: no measurement
  const size_t level = static_cast<size_t>(shifted);
  return level < kKinectLevels ? levels[level]
                               : static_cast<float>(kKinectDisparityConstant / 100.0 / static_cast<double>(level));
}

}  // namespace

float KinectV1Depth(float z, float gaussian, float disparity_sigma) {
  return KinectV1DepthWith(KinectDisparityTable().data(), KinectLevelTable().data(), z, gaussian, disparity_sigma);
}

double NguyenAxialSigma(double z, double theta) {
  double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
  const double kSixty = M_PI / 3.0;
  if (theta > kSixty) {
    const double g = std::max(M_PI / 2.0 - theta, 1e-3);
    sigma += 0.0001 / std::sqrt(z) * theta * theta / (g * g);
  }
  return sigma;
}

double NguyenLateralSigma(double theta) {
  const double g = std::max(M_PI / 2.0 - theta, 1e-3);
  return 0.8 + 0.035 * theta / g;
}

double GrazingDropProbability(const SensorDesc& desc, double theta) {
  const double deg = theta * 180.0 / M_PI;
  if (deg <= desc.grazing_start_deg) return 0.0;
  if (deg >= desc.grazing_deg) return 1.0;
  const double f = (deg - desc.grazing_start_deg) / (desc.grazing_deg - desc.grazing_start_deg);
  return f * f;
}

// ---- Depth ----

DepthNoise::DepthNoise(const SensorDesc& desc, const PinholeCamera& camera) : desc_(desc), camera_(camera) {
  active_ = desc.depth_model != DepthModel::kNone || desc.dropouts;
  if (NeedsNormals()) {
    drop_.resize(kAngleSteps);
    lateral_.resize(kAngleSteps);
    axial_angle_.resize(kAngleSteps);
    for (int i = 0; i < kAngleSteps; ++i) {
      const double theta = std::acos(static_cast<double>(i) / (kAngleSteps - 1));
      drop_[static_cast<size_t>(i)] = static_cast<uint32_t>(std::lround(65536.0 * GrazingDropProbability(desc, theta)));
      lateral_[static_cast<size_t>(i)] = static_cast<float>(NguyenLateralSigma(theta));
      // NguyenAxialSigma's angle term at z = 1 (it scales with 1 / sqrt(z)).
      axial_angle_[static_cast<size_t>(i)] = static_cast<float>(NguyenAxialSigma(1.0, theta) - NguyenAxialSigma(1.0, 0.0));
    }
    rays_.create(camera.height, camera.width);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const Eigen::Vector3d r = camera.BackProject(Eigen::Vector2d(x, y), 1.0).normalized();
        rays_(y, x) = cv::Vec3f(static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()));
      }
  }
}

bool DepthNoise::NeedsNormals() const {
  return desc_.depth_model == DepthModel::kNguyen || (desc_.dropouts && desc_.grazing_start_deg < 90.0);
}

namespace {

// Holes at depth discontinuities: both pixels of a jump of more than `jump` metres to a 4-neighbour
// (both with depth), grown to `radius`. Each pixel from its own 4 neighbours (a border pixel compares
// with itself: no jump), branch-free.
cv::Mat1b DepthEdgeHoles(const cv::Mat1f& depth, float jump, int radius) {
  const int rows = depth.rows, cols = depth.cols;
  cv::Mat1b holes(rows, cols);
  ParallelRows(rows, [&](int y) {
    const float* c = depth[y];
    const float* up = y > 0 ? depth[y - 1] : c;
    const float* down = y + 1 < rows ? depth[y + 1] : c;
    uint8_t* h = holes[y];
    for (int x = 0; x < cols; ++x) {
      const float z = c[x], left = c[x > 0 ? x - 1 : x], right = c[x + 1 < cols ? x + 1 : x];
      auto differs = [&](float n) { return (n > 0) & (std::abs(n - z) > jump); };
      h[x] = static_cast<uint8_t>((z > 0) & (differs(left) | differs(right) | differs(up[x]) | differs(down[x])));
    }
  });
  if (radius > 1) {
    const int k = 2 * (radius - 1) + 1;
    cv::dilate(holes, holes, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  return holes;
}

}  // namespace

void DepthNoise::Apply(uint64_t frame, const cv::Mat1f& depth, const cv::Mat3f& normal, const cv::Mat& color,
                       cv::Mat1f* out) const {
  const int rows = depth.rows, cols = depth.cols;
  const bool normals = NeedsNormals();
  DOE_CHECK(!normals || (normal.size() == depth.size() && rays_.size() == depth.size()),
            "DepthNoise: normals of the depth image's size are needed");
  DOE_CHECK(!desc_.dropouts || desc_.dark_threshold <= 0 || (color.size() == depth.size() && color.type() == CV_8UC3),
            "DepthNoise: the clean colour is needed for dark-surface dropouts");
  if (out->data == depth.data) out->release();
  out->create(rows, cols);
  const bool edges = desc_.dropouts && desc_.edge_jump > 0;
  cv::Mat1b holes;
  if (edges) holes = DepthEdgeHoles(depth, static_cast<float>(desc_.edge_jump), desc_.edge_radius);
  const bool kinect = desc_.depth_model == DepthModel::kKinectV1, nguyen = desc_.depth_model == DepthModel::kNguyen;
  const float jitter = static_cast<float>(desc_.lateral_jitter_px);
  const float disparity_sigma = static_cast<float>(desc_.disparity_sigma);
  const float* disparities = KinectDisparityTable().data();  // built before the threads start
  const float* levels = KinectLevelTable().data();
  const float min_range = static_cast<float>(desc_.min_range), max_range = static_cast<float>(desc_.max_range);
  const float dark = static_cast<float>(desc_.dark_threshold * 255.0);
  const bool dropouts = desc_.dropouts;
  // One row, specialised on the model (0 none, 1 kinect_v1, 2 nguyen), normals and dropouts so that
  // the per-pixel loop carries no tests of the settings.
  auto row = [&]<int kModel, bool kNormals, bool kDropouts>(int y) {
    Rng rng(desc_.seed, frame, kDepthStream, static_cast<uint64_t>(y));
    const float* in = depth[y];
    float* o = (*out)[y];
    const uint8_t* bgr = kDropouts && dark > 0 ? color.ptr<uint8_t>(y) : nullptr;
    const uint8_t* hole_row = edges ? holes[y] : nullptr;
    const cv::Vec3f* normal_row = kNormals ? normal[y] : nullptr;
    const cv::Vec3f* ray_row = kNormals ? rays_[y] : nullptr;
    for (int x = 0; x < cols; ++x) {
      const float z0 = in[x];
      if (z0 <= 0) {
        o[x] = 0;
        continue;
      }
      size_t angle = kAngleSteps - 1;  // index of cos(theta) into the angle tables
      if constexpr (kNormals) {
        const cv::Vec3f& n = normal_row[x];
        const cv::Vec3f& r = ray_row[x];
        const float c = std::min(1.0f, std::abs(n[0] * r[0] + n[1] * r[1] + n[2] * r[2]));
        angle = static_cast<size_t>(c * (kAngleSteps - 1) + 0.5f);
      }
      float z = z0;
      if constexpr (kModel == 1) {
        const float sx = static_cast<float>(x) + jitter * rng.Gaussian();
        const float sy = static_cast<float>(y) + jitter * rng.Gaussian();
        z = SampleDepthBilinear(depth, sx, sy);
        if (z > 0) z = KinectV1DepthWith(disparities, levels, z, rng.Gaussian(), disparity_sigma);
      } else if constexpr (kModel == 2) {
        const float lateral = lateral_[angle];
        const int sx = NearestIndex(static_cast<float>(x) + lateral * rng.Gaussian(), cols);
        const int sy = NearestIndex(static_cast<float>(y) + lateral * rng.Gaussian(), rows);
        z = depth(sy, sx);
        if (z > 0) {
          const float d = z - 0.4f, extra = axial_angle_[angle];
          const float sigma = 0.0012f + 0.0019f * d * d + (extra > 0 ? extra / std::sqrt(z) : 0.0f);
          z += sigma * rng.Gaussian();
        }
      }
      if constexpr (kDropouts) {  // evaluated without branches on the (unpredictable) outcomes
        bool keep = (z >= min_range) & (z <= max_range);
        if constexpr (kNormals) keep &= rng.Uniform16() >= drop_[angle];  // a probability of 65536 always drops
        if (bgr) keep &= 0.114f * bgr[3 * x] + 0.587f * bgr[3 * x + 1] + 0.299f * bgr[3 * x + 2] >= dark;
        if (hole_row) keep &= hole_row[x] == 0;
        z = keep ? z : 0.0f;
      }
      o[x] = std::max(z, 0.0f);
    }
  };
  auto run = [&]<int kModel, bool kNormals, bool kDropouts>() {
    ParallelRows(rows, [&](int y) { row.template operator()<kModel, kNormals, kDropouts>(y); });
  };
  auto with_model = [&]<bool kNormals, bool kDropouts>() {
    if (kinect) run.template operator()<1, kNormals, kDropouts>();
    else if (nguyen) run.template operator()<2, kNormals, kDropouts>();
    else run.template operator()<0, kNormals, kDropouts>();
  };
  if (normals && dropouts) with_model.template operator()<true, true>();
  else if (normals) with_model.template operator()<true, false>();
  else if (dropouts) with_model.template operator()<false, true>();
  else with_model.template operator()<false, false>();
}

// ---- Colour ----

ColorNoise::ColorNoise(const SensorDesc& desc, double fps) : desc_(desc), fps_(fps) {
  // Variance in 8-bit units: (sigma_s^2 I + sigma_c^2) * 255^2 with I = v / 255.
  for (int c = 0; c < 3; ++c) {  // BGR order in the image, r g b in the settings
    const int rgb = 2 - c;
    const double s = desc.sigma_signal[rgb], k = desc.sigma_constant[rgb];
    sigma_[c].resize(kSigmaSteps);
    for (int i = 0; i < kSigmaSteps; ++i) {
      const double v = (i + 0.5) * 256.0 / kSigmaSteps;
      sigma_[c][static_cast<size_t>(i)] = static_cast<float>(std::sqrt(s * s * 255.0 * v + k * k * 255.0 * 255.0));
    }
  }
}

double ColorNoise::Gain(uint64_t frame) const {
  if (desc_.gain_drift <= 0) return 1.0;
  if (log_gain_.empty()) log_gain_.push_back(0.0);
  const double step = desc_.gain_drift * std::sqrt(1.0 / fps_);
  while (log_gain_.size() <= frame) {
    Rng rng(desc_.seed, log_gain_.size(), kGainStream, 0);
    log_gain_.push_back(std::clamp(log_gain_.back() + step * rng.Gaussian(), std::log(0.5), std::log(2.0)));
  }
  return std::exp(log_gain_[frame]);
}

template <typename T>
void ColorNoise::ApplyTo(uint64_t frame, const cv::Mat& color, cv::Mat* out) const {
  const float gain = static_cast<float>(Gain(frame));
  out->create(color.rows, color.cols, CV_8UC3);
  const bool noise = desc_.color_noise;
  constexpr float kStepsPerLevel = kSigmaSteps / 256.0f;
  ParallelRows(color.rows, [&](int y) {
    Rng rng(desc_.seed, frame, kColorStream, static_cast<uint64_t>(y));
    const T* in = color.ptr<T>(y);
    uint8_t* o = out->ptr<uint8_t>(y);
    for (int x = 0; x < color.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        float v = static_cast<float>(in[3 * x + c]) * gain;
        if (noise) {
          const int step = static_cast<int>(std::clamp(v * kStepsPerLevel, 0.0f, kSigmaSteps - 1.0f));
          v += sigma_[c][static_cast<size_t>(step)] * rng.Gaussian();
        }
        o[3 * x + c] = cv::saturate_cast<uint8_t>(v);
      }
  });
}

void ColorNoise::Apply(uint64_t frame, const cv::Mat& color, cv::Mat* out) const {
  DOE_CHECK(color.type() == CV_32FC3 || color.type() == CV_8UC3, "ColorNoise: CV_32FC3 or CV_8UC3 expected");
  DOE_CHECK(out->data != color.data, "ColorNoise: the output must not share the input's memory");
  if (color.type() == CV_32FC3) ApplyTo<float>(frame, color, out);
  else ApplyTo<uint8_t>(frame, color, out);
}

// ---- Lens distortion ----

LensDistortion::LensDistortion(const PinholeCamera& camera) : camera_(camera) {
  const int w = camera.width, h = camera.height;
  map_.create(h, w);
  float min_x = 0, min_y = 0, max_x = static_cast<float>(w - 1), max_y = static_cast<float>(h - 1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector2d n((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy);
      const Eigen::Vector2d p = camera.distortion.Remove(n);
      const float x = static_cast<float>(camera.fx * p.x() + camera.cx);
      const float y = static_cast<float>(camera.fy * p.y() + camera.cy);
      map_(v, u) = cv::Vec2f(x, y);
      min_x = std::min(min_x, x), max_x = std::max(max_x, x), min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
  // The canvas covers every distorted pixel's source, at most one image size beyond each border.
  const int x0 = std::max(-w, static_cast<int>(std::floor(min_x)));
  const int y0 = std::max(-h, static_cast<int>(std::floor(min_y)));
  const int x1 = std::min(2 * w - 1, static_cast<int>(std::ceil(max_x)));
  const int y1 = std::min(2 * h - 1, static_cast<int>(std::ceil(max_y)));
  offset_ = cv::Point2i(x0, y0);
  ideal_ = camera;
  ideal_.distortion = Distortion();
  ideal_.width = x1 - x0 + 1;
  ideal_.height = y1 - y0 + 1;
  ideal_.cx = camera.cx - x0;
  ideal_.cy = camera.cy - y0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) map_(v, u) -= cv::Vec2f(static_cast<float>(x0), static_cast<float>(y0));
  // Fixed point once (cv::remap would convert float maps on every call): rounded for nearest, 1/32 px
  // for bilinear.
  cv::Mat unused;
  cv::convertMaps(map_, cv::noArray(), nearest_map_, unused, CV_16SC2, true);
  cv::convertMaps(map_, cv::noArray(), linear_map_, linear_fraction_, CV_16SC2, false);
}

void LensDistortion::Apply(const RenderedFrame& ideal, RenderedFrame* out) const {
  auto nearest = [&](const cv::Mat& src, cv::Mat& dst) {
    cv::remap(src, dst, nearest_map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  };
  cv::Mat depth, instance, displacement, normal, color;
  nearest(ideal.depth, depth);
  nearest(ideal.instance, instance);
  nearest(ideal.displacement, displacement);
  if (!ideal.normal.empty()) nearest(ideal.normal, normal);
  cv::remap(ideal.color, color, linear_map_, linear_fraction_, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  out->depth = depth;
  out->instance = instance;
  out->displacement = displacement;
  out->normal = normal;
  out->color = color;
}

void LensDistortion::ApplyColor(const cv::Mat3f& ideal, cv::Mat3f* out) const {
  cv::Mat result;
  cv::remap(ideal, result, linear_map_, linear_fraction_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  *out = result;
}

// ---- Capture ----

namespace {

PinholeCamera OutputCamera(const SensorDesc& desc, const PinholeCamera& camera) {
  PinholeCamera c = camera;
  if (desc.distortion) c.distortion = desc.coefficients;
  return c;
}

}  // namespace

SensorCapture::SensorCapture(const SensorDesc& desc, const PinholeCamera& camera, double fps)
    : desc_(desc),
      camera_(OutputCamera(desc, camera)),
      render_camera_(camera_),
      fps_(fps),
      depth_noise_(desc, camera_),
      color_noise_(desc, fps) {
  if (desc.blur_samples < 1 || desc.blur_samples > 64) throw InputError("sensor: motion blur samples must be in [1, 64]");
  if (desc.exposure < 0 || desc.readout < 0) throw InputError("sensor: exposure and readout must not be negative");
  if (desc.band_rows < 1) throw InputError("sensor: rolling-shutter bands need at least one row");
  if (desc.distortion) {
    lens_.emplace(camera_);
    render_camera_ = lens_->ideal_camera();
  }
}

void SensorCapture::RenderTemporal(Renderer& renderer, double t, double t_previous, const PoseFn& pose_at,
                                   const StageFn& stage, RenderedFrame* ideal, cv::Mat3f* color) {
  const int h = render_camera_.height, w = render_camera_.width;
  for (RenderedFrame* f : {ideal, &sample_}) {
    f->color.create(h, w, CV_8UC3);
    f->depth.create(h, w);
    f->instance.create(h, w);
    f->displacement.create(h, w);
    if (NeedsNormals()) f->normal.create(h, w);
  }
  color_sum_.create(h, w);
  color_sum_.setTo(cv::Scalar::all(0));
  const int k = desc_.blur_samples;
  const int mid = k % 2 == 1 ? (k - 1) / 2 : -1;
  const int band = desc_.readout > 0 ? desc_.band_rows : h;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int y0 = 0; y0 < h; y0 += band) {
    const int y1 = std::min(h, y0 + band);
    const cv::Range rows(y0, y1);
    // The band's rows share the time of its centre line.
    const double band_offset = desc_.readout * (0.5 * (y0 + y1) / h - 0.5);
    for (int s = 0; s < k; ++s) {
      const double o = band_offset + (k > 1 ? desc_.exposure * ((s + 0.5) / k - 0.5) : 0.0);
      RenderedFrame* target = s == mid ? ideal : &sample_;
      stage(s == mid ? t_previous + o : nan, t + o);
      renderer.RenderRows(render_camera_, pose_at(t + o), y0, y1, target);
      cv::Mat sum_rows = color_sum_.rowRange(rows);
      cv::accumulate(target->color.rowRange(rows), sum_rows);
    }
    if (mid < 0) {
      stage(t_previous + band_offset, t + band_offset);
      renderer.RenderRows(render_camera_, pose_at(t + band_offset), y0, y1, ideal);
    }
  }
  color->create(h, w);
  const float inv = static_cast<float>(k);
  for (int y = 0; y < h; ++y) {
    const float* in = color_sum_.ptr<float>(y);
    float* o = color->ptr<float>(y);
    for (int i = 0; i < 3 * w; ++i) o[i] = in[i] / inv;
  }
  stage(t_previous, t);  // leave the state of the frame time (silhouettes, the next frame)
}

void SensorCapture::Capture(Renderer& renderer, uint64_t frame, double t, double t_previous, const PoseFn& pose_at,
                            const StageFn& stage, SensorFrame* out) {
  const bool blur = temporal();
  if (!lens_ && !blur) {
    stage(t_previous, t);
    renderer.Render(render_camera_, pose_at(t), &out->truth);
  } else {
    RenderedFrame& ideal = lens_ ? ideal_ : out->truth;
    if (blur) {
      RenderTemporal(renderer, t, t_previous, pose_at, stage, &ideal, &color_);
    } else {
      stage(t_previous, t);
      renderer.Render(render_camera_, pose_at(t), &ideal);
    }
    if (lens_) {
      lens_->Apply(ideal, &out->truth);
      if (blur) lens_->ApplyColor(color_, &color_);
    }
  }
  // Colour: the temporal average (float) or the clean render, with gain and noise.
  if (color_noise_.active()) {
    if (out->color.data == out->truth.color.data) out->color.release();
    if (blur) color_noise_.Apply(frame, color_, &out->color);
    else color_noise_.Apply(frame, out->truth.color, &out->color);  // straight from 8 bits
  } else if (blur) {
    if (out->color.data == out->truth.color.data) out->color.release();
    color_.convertTo(out->color, CV_8UC3);
  } else {
    out->color = out->truth.color;
  }
  if (depth_noise_.active()) {
    depth_noise_.Apply(frame, out->truth.depth, out->truth.normal, out->truth.color, &out->depth);
  } else {
    out->depth = out->truth.depth;
  }
}

}  // namespace doe::sim
