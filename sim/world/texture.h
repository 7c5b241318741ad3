// Albedo textures with a mip-map pyramid, sampled with repeat wrapping and trilinear filtering so
// that distant or grazing textured surfaces do not alias.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace doe::sim {

class Texture {
 public:
  // From an 8-bit BGR (or grey) image, any size >= 1x1. Builds the full mip pyramid (box filter,
  // linear light is not modelled: the values are filtered as stored).
  static std::shared_ptr<const Texture> FromImage(const cv::Mat& image);
  // A 1x1 texture of one colour (r, g, b in [0, 1]).
  static std::shared_ptr<const Texture> Constant(const Eigen::Vector3f& rgb);

  // Colour (r, g, b in [0, 1]) at texture coordinate uv (repeat wrapping; v = 0 is the image's
  // top row). `footprint` is the size of one screen pixel in uv units (>= 0); it selects the mip
  // level: level = log2(footprint * texture size), blended between the two nearest levels.
  Eigen::Vector3f Sample(const Eigen::Vector2f& uv, float footprint) const;

  int width() const;
  int height() const;
  int levels() const { return static_cast<int>(levels_.size()); }
  // Level i of the mip pyramid (0 = full size; each next one max(1, n / 2) per axis), row-major rgb in
  // [0, 1], for backends that upload the same pyramid to a GPU.
  struct LevelView {
    int width = 0, height = 0;
    const Eigen::Vector3f* texels = nullptr;
  };
  LevelView level(int i) const;

 private:
  struct Level {
    int width = 0, height = 0;
    float fwidth = 0.0f, fheight = 0.0f;  // width and height as floats (saves conversions per sample)
    std::vector<Eigen::Vector3f> texels;  // row-major, rgb in [0, 1]
  };
  // Builds the pyramid below levels_[0].
  void BuildPyramid();
  // Bilinear lookup in one level; u, v already wrapped into [0, 1].
  Eigen::Vector3f Bilinear(const Level& level, float u, float v) const;
  std::vector<Level> levels_;
  float log2_size_ = 0.0f;  // log2(max(width, height)) of level 0
};

}  // namespace doe::sim
