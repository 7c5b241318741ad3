#include "sim/world/texture.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>

#include "core/error.h"

namespace doe::sim {
namespace {

// One source texel's share in a destination texel along one axis.
struct Tap {
  int index;
  float weight;
};

// Box filter from n source texels onto m destination texels (m = max(1, n / 2)): destination j
// covers the source interval [j n / m, (j + 1) n / m), so odd sizes blend three texels with
// fractional weights and no texel is dropped (the mean is preserved exactly).
std::vector<std::vector<Tap>> AxisTaps(int n, int m) {
  std::vector<std::vector<Tap>> taps(static_cast<size_t>(m));
  const double scale = static_cast<double>(n) / m;
  for (int j = 0; j < m; ++j) {
    const double lo = j * scale, hi = (j + 1) * scale;
    for (int i = static_cast<int>(std::floor(lo)); i < n && i < hi; ++i) {
      const double overlap = std::min(hi, i + 1.0) - std::max(lo, static_cast<double>(i));
      if (overlap > 0) taps[static_cast<size_t>(j)].push_back({i, static_cast<float>(overlap / scale)});
    }
  }
  return taps;
}

// floor() for the hot path: without SSE4.1 std::floor is a library call. Exact for |x| < 2^31;
// larger values (and NaN) are left to std::floor.
inline float FastFloor(float x) {
  if (!(std::abs(x) < 2.0e9f)) return std::floor(x);
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

}  // namespace

std::shared_ptr<const Texture> Texture::FromImage(const cv::Mat& image) {
  if (image.empty()) throw InputError("texture image is empty (need at least 1x1 pixels)");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InputError("texture image has " + std::to_string(image.channels()) + " channels of depth " +
                     std::to_string(image.depth()) + ": expected 8-bit BGR or grey");
  auto texture = std::shared_ptr<Texture>(new Texture());
  Level level;
  level.width = image.cols;
  level.height = image.rows;
  level.texels.resize(static_cast<size_t>(image.cols) * static_cast<size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    Eigen::Vector3f* out = level.texels.data() + static_cast<size_t>(y) * static_cast<size_t>(image.cols);
    if (image.channels() == 3) {
      const cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < image.cols; ++x)
        out[x] = Eigen::Vector3f(row[x][2] / 255.0f, row[x][1] / 255.0f, row[x][0] / 255.0f);
    } else {
      const uint8_t* row = image.ptr<uint8_t>(y);
      for (int x = 0; x < image.cols; ++x) out[x] = Eigen::Vector3f::Constant(row[x] / 255.0f);
    }
  }
  texture->levels_.push_back(std::move(level));
  texture->BuildPyramid();
  return texture;
}

std::shared_ptr<const Texture> Texture::Constant(const Eigen::Vector3f& rgb) {
  DOE_CHECK(rgb.allFinite(), "constant texture colour must be finite");
  auto texture = std::shared_ptr<Texture>(new Texture());
  Level level;
  level.width = level.height = 1;
  level.texels.push_back(rgb);
  texture->levels_.push_back(std::move(level));
  texture->BuildPyramid();
  return texture;
}

void Texture::BuildPyramid() {
  DOE_CHECK(levels_.size() == 1, "the pyramid is built once from level 0");
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& src = levels_.back();
    Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    const auto taps_x = AxisTaps(src.width, dst.width);
    const auto taps_y = AxisTaps(src.height, dst.height);
    // Each destination row accumulates the (2 or 3) source rows it covers, filtered horizontally.
    dst.texels.assign(static_cast<size_t>(dst.width) * static_cast<size_t>(dst.height),
                      Eigen::Vector3f::Zero());
    for (int y = 0; y < dst.height; ++y) {
      Eigen::Vector3f* out = dst.texels.data() + static_cast<size_t>(y) * static_cast<size_t>(dst.width);
      for (const Tap& ty : taps_y[static_cast<size_t>(y)]) {
        const Eigen::Vector3f* in =
            src.texels.data() + static_cast<size_t>(ty.index) * static_cast<size_t>(src.width);
        for (int x = 0; x < dst.width; ++x) {
          Eigen::Vector3f sum = Eigen::Vector3f::Zero();
          for (const Tap& tx : taps_x[static_cast<size_t>(x)]) sum += tx.weight * in[tx.index];
          out[x] += ty.weight * sum;
        }
      }
    }
    levels_.push_back(std::move(dst));
  }
  for (Level& level : levels_) {
    level.fwidth = static_cast<float>(level.width);
    level.fheight = static_cast<float>(level.height);
  }
  log2_size_ = std::log2(static_cast<float>(std::max(levels_[0].width, levels_[0].height)));
}

int Texture::width() const { return levels_[0].width; }
int Texture::height() const { return levels_[0].height; }

Texture::LevelView Texture::level(int i) const {
  DOE_CHECK(i >= 0 && i < levels(), "mip level out of range");
  const Level& l = levels_[static_cast<size_t>(i)];
  return {l.width, l.height, l.texels.data()};
}

Eigen::Vector3f Texture::Bilinear(const Level& level, float u, float v) const {
  // Texel i's centre is at (i + 0.5) / width.
  const float x = u * level.fwidth - 0.5f;
  const float y = v * level.fheight - 0.5f;
  // x, y >= -0.5: truncating x + 1 is floor(x) + 1.
  int x0 = static_cast<int>(x + 1.0f) - 1, y0 = static_cast<int>(y + 1.0f) - 1;
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  if (x0 < 0) x0 += level.width;
  if (y0 < 0) y0 += level.height;
  const int x1 = x0 + 1 < level.width ? x0 + 1 : 0;
  const int y1 = y0 + 1 < level.height ? y0 + 1 : 0;
  const Eigen::Vector3f* row0 = level.texels.data() + static_cast<ptrdiff_t>(y0) * level.width;
  const Eigen::Vector3f* row1 = level.texels.data() + static_cast<ptrdiff_t>(y1) * level.width;
  const Eigen::Vector3f top = row0[x0] + ax * (row0[x1] - row0[x0]);
  const Eigen::Vector3f bottom = row1[x0] + ax * (row1[x1] - row1[x0]);
  return top + ay * (bottom - top);
}

Eigen::Vector3f Texture::Sample(const Eigen::Vector2f& uv, float footprint) const {
  float u = uv.x() - FastFloor(uv.x());
  float v = uv.y() - FastFloor(uv.y());
  // NaN or infinite coordinates (never produced by a sane mesh) read texel (0, 0) instead of memory.
  if (!(u >= 0.0f && u <= 1.0f)) u = 0.0f;
  if (!(v >= 0.0f && v <= 1.0f)) v = 0.0f;
  if (!(footprint > 0.0f) || levels_.size() == 1) return Bilinear(levels_[0], u, v);
  const float lambda = std::log2(footprint) + log2_size_;
  if (!(lambda > 0.0f)) return Bilinear(levels_[0], u, v);
  const float last = static_cast<float>(levels_.size() - 1);
  if (lambda >= last) return Bilinear(levels_.back(), u, v);
  const int level = static_cast<int>(lambda);
  const float t = lambda - static_cast<float>(level);
  const Eigen::Vector3f a = Bilinear(levels_[static_cast<size_t>(level)], u, v);
  if (t == 0.0f) return a;
  const Eigen::Vector3f b = Bilinear(levels_[static_cast<size_t>(level) + 1], u, v);
  return a + t * (b - a);
}

}  // namespace doe::sim
