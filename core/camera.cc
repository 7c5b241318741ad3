#include "core/camera.h"

#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace doe {

Eigen::Vector2d Distortion::Apply(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Vector2d Distortion::Remove(const Eigen::Vector2d& distorted) const {
  if (IsZero()) return distorted;
  // OpenCV's fixed-point iteration: fast, and exact where the lens bends little.
  Eigen::Vector2d p = distorted;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d tangential(2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                                     p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
    const Eigen::Vector2d next = (distorted - tangential) / radial;
    if ((next - p).squaredNorm() < 1e-24) return next;
    p = next;
  }
  // Far from the centre of a strong lens (a wide camera with a TUM lens) it oscillates instead:
  // Newton's method on Apply(q) = distorted with a backtracking step, from the better of the
  // distorted point and the fixed point's last iterate.
  const auto residual = [&](const Eigen::Vector2d& q) -> Eigen::Vector2d { return Apply(q) - distorted; };
  Eigen::Vector2d q = residual(p).squaredNorm() < residual(distorted).squaredNorm() ? p : distorted;
  double error = residual(q).squaredNorm();
  for (int iteration = 0; iteration < 100 && error > 1e-26; ++iteration) {
    const double x = q.x(), y = q.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double slope = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r2
    // The Jacobian of Apply at q, [a b; b d] (symmetric), and the Newton step -J^-1 r.
    const double a = radial + 2.0 * x * x * slope + 2.0 * p1 * y + 6.0 * p2 * x;
    const double b = 2.0 * x * y * slope + 2.0 * p1 * x + 2.0 * p2 * y;
    const double d = radial + 2.0 * y * y * slope + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = a * d - b * b;
    const Eigen::Vector2d r = residual(q);
    const Eigen::Vector2d step(-(d * r.x() - b * r.y()) / det, -(a * r.y() - b * r.x()) / det);
    if (!step.allFinite()) break;
    double scale = 1.0;
    while (scale > 1e-6 && residual(q + scale * step).squaredNorm() >= error) scale *= 0.5;
    if (scale <= 1e-6) break;  // no step reduces the residual: as close as the lens allows
    q += scale * step;
    error = residual(q).squaredNorm();
  }
  return q;
}

PinholeCamera PinholeCamera::TumFr1() {
  PinholeCamera c;
  c.fx = 517.3, c.fy = 516.5, c.cx = 318.6, c.cy = 255.3;
  c.distortion = {0.2624, -0.9531, -0.0054, 0.0026, 1.1633};
  return c;
}

PinholeCamera PinholeCamera::TumFr2() {
  PinholeCamera c;
  c.fx = 520.9, c.fy = 521.0, c.cx = 325.1, c.cy = 249.7;
  c.distortion = {0.2312, -0.7849, -0.0033, -0.0001, 0.9172};
  return c;
}

PinholeCamera PinholeCamera::TumFr3() { return PinholeCamera{}; }

std::optional<PinholeCamera> PinholeCamera::Preset(const std::string& name) {
  if (name == "fr1" || name == "freiburg1") return TumFr1();
  if (name == "fr2" || name == "freiburg2") return TumFr2();
  if (name == "fr3" || name == "freiburg3") return TumFr3();
  return std::nullopt;
}

void PinholeCamera::Check() const {
  auto fail = [](const std::string& what) { throw InputError("camera: " + what); };
  if (!(std::isfinite(fx) && fx > 0)) fail("fx must be a positive number, got " + FormatNumber(fx));
  if (!(std::isfinite(fy) && fy > 0)) fail("fy must be a positive number, got " + FormatNumber(fy));
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail("cx and cy must be finite");
  constexpr int kMaxSide = 16384;
  if (width <= 0 || width > kMaxSide)
    fail("width must be in [1, " + std::to_string(kMaxSide) + "], got " + std::to_string(width));
  if (height <= 0 || height > kMaxSide)
    fail("height must be in [1, " + std::to_string(kMaxSide) + "], got " + std::to_string(height));
  for (double k : {distortion.k1, distortion.k2, distortion.p1, distortion.p2, distortion.k3})
    if (!std::isfinite(k)) fail("distortion coefficients must be finite");
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

cv::Mat PinholeCamera::CameraMatrixCv() const {
  return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

cv::Mat PinholeCamera::DistortionCv() const {
  return (cv::Mat_<double>(1, 5) << distortion.k1, distortion.k2, distortion.p1, distortion.p2,
          distortion.k3);
}

Eigen::Vector2d PinholeCamera::Project(const Eigen::Vector3d& p) const {
  Eigen::Vector2d normalised(p.x() / p.z(), p.y() / p.z());
  if (!distortion.IsZero()) normalised = distortion.Apply(normalised);
  return {fx * normalised.x() + cx, fy * normalised.y() + cy};
}

std::optional<Eigen::Vector2d> PinholeCamera::ProjectIfVisible(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  const Eigen::Vector2d pixel = Project(p);
  if (!InImage(pixel)) return std::nullopt;
  return pixel;
}

Eigen::Vector3d PinholeCamera::BackProject(const Eigen::Vector2d& pixel, double depth) const {
  Eigen::Vector2d normalised((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (!distortion.IsZero()) normalised = distortion.Remove(normalised);
  return {normalised.x() * depth, normalised.y() * depth, depth};
}

bool PinholeCamera::InImage(const Eigen::Vector2d& pixel, double margin) const {
  // Pixel centres run from 0 to width-1; a pixel covers [u - 0.5, u + 0.5).
  return pixel.x() >= -0.5 + margin && pixel.y() >= -0.5 + margin &&
         pixel.x() < width - 0.5 - margin && pixel.y() < height - 0.5 - margin;
}

PinholeCamera PinholeCamera::Resized(int new_width, int new_height) const {
  PinholeCamera c = *this;
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  c.fx = fx * sx, c.fy = fy * sy;
  c.cx = (cx + 0.5) * sx - 0.5, c.cy = (cy + 0.5) * sy - 0.5;
  c.width = new_width, c.height = new_height;
  return c;
}

}  // namespace doe
