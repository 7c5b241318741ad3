#include "slam/pose_optimizer.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace doe::slam {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Residual (observation minus prediction) and its Jacobian with respect to a left perturbation of
// camera_from_world, for an observation with (3 rows) or without (2 rows) depth. False if the point
// is behind the camera.
// The residual alone, with the camera-frame point (false when it is behind the camera).
bool Residual(const PinholeCamera& camera, double bf, const PoseObservation& o, const Pose& camera_from_world,
              Eigen::Vector3d* residual, Eigen::Vector3d* point_camera) {
  const Eigen::Vector3d p = camera_from_world * o.point_world;
  if (p.z() <= 1e-6) return false;
  const double inv_z = 1.0 / p.z();
  const double u = camera.fx * p.x() * inv_z + camera.cx;
  const double v = camera.fy * p.y() * inv_z + camera.cy;
  const double ur = u - bf * inv_z;
  (*residual) << o.pixel.x() - u, o.pixel.y() - v, o.right_u >= 0 ? o.right_u - ur : 0.0;
  *point_camera = p;
  return true;
}

bool Linearise(const PinholeCamera& camera, double bf, const PoseObservation& o, const Pose& camera_from_world,
               Eigen::Vector3d* residual, Eigen::Matrix<double, 3, 6>* jacobian) {
  Eigen::Vector3d p;
  if (!Residual(camera, bf, o, camera_from_world, residual, &p)) return false;
  const double inv_z = 1.0 / p.z();
  Eigen::Matrix<double, 3, 3> d_proj;
  d_proj << camera.fx * inv_z, 0, -camera.fx * p.x() * inv_z * inv_z,  //
      0, camera.fy * inv_z, -camera.fy * p.y() * inv_z * inv_z,        //
      camera.fx * inv_z, 0, (-camera.fx * p.x() + bf) * inv_z * inv_z;
  Eigen::Matrix<double, 3, 6> d_point;
  d_point << Eigen::Matrix3d::Identity(), -Skew(p);
  *jacobian = -d_proj * d_point;
  if (o.right_u < 0) jacobian->row(2).setZero();
  return true;
}

}  // namespace

Pose Orthonormalised(const Pose& pose) {
  Pose out = Pose::Identity();
  out.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
  out.translation() = pose.translation();
  return out;
}

Pose ExpSe3(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  const double angle = phi.norm();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d v = Eigen::Matrix3d::Identity();
  if (angle > 1e-12) {
    const Eigen::Vector3d axis = phi / angle;
    rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Matrix3d k = Skew(axis);
    v += (1 - std::cos(angle)) / angle * k + (angle - std::sin(angle)) / angle * k * k;
  }
  Pose pose = Pose::Identity();
  pose.linear() = rotation;
  pose.translation() = v * rho;
  return pose;
}

PoseOptimizerResult OptimizePose(const PinholeCamera& camera, double bf, const std::vector<PoseObservation>& observations,
                                 Pose* camera_from_world, const PoseOptimizerOptions& options) {
  PoseOptimizerResult result;
  const size_t n = observations.size();
  result.inlier.assign(n, true);
  if (n == 0) return result;
  const double huber_mono = std::sqrt(options.chi2_mono), huber_rgbd = std::sqrt(options.chi2_rgbd);
  Pose pose = *camera_from_world;
  Eigen::Vector3d e;
  Eigen::Matrix<double, 3, 6> j;
  for (int round = 0; round < options.rounds; ++round) {
    const bool robust = round + 1 < options.rounds;
    for (int it = 0; it < options.iterations; ++it) {
      Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      int used = 0;
      for (size_t i = 0; i < n; ++i) {
        if (!result.inlier[i]) continue;
        const PoseObservation& o = observations[i];
        if (!Linearise(camera, bf, o, pose, &e, &j)) continue;
        const double info = 1.0 / (o.sigma * o.sigma);
        double weight = info;
        if (robust) {
          const double chi = std::sqrt(e.squaredNorm() * info);
          const double k = o.right_u >= 0 ? huber_rgbd : huber_mono;
          if (chi > k) weight *= k / chi;
        }
        h.noalias() += weight * j.transpose() * j;
        b.noalias() -= weight * j.transpose() * e;
        ++used;
      }
      if (used < 3) break;
      const Eigen::Matrix<double, 6, 1> delta = h.ldlt().solve(b);
      if (!delta.allFinite()) break;
      pose = ExpSe3(delta) * pose;
      if (delta.squaredNorm() < 1e-20) break;
    }
    // Classify every observation (outliers of an earlier round may return).
    result.inliers = 0;
    result.final_cost = 0;
    for (size_t i = 0; i < n; ++i) {
      const PoseObservation& o = observations[i];
      Eigen::Vector3d point_camera;
      if (!Residual(camera, bf, o, pose, &e, &point_camera)) {
        result.inlier[i] = false;
        continue;
      }
      const double chi2 = e.squaredNorm() / (o.sigma * o.sigma);
      result.inlier[i] = chi2 <= (o.right_u >= 0 ? options.chi2_rgbd : options.chi2_mono);
      if (result.inlier[i]) ++result.inliers, result.final_cost += chi2;
    }
    if (result.inliers < 10) break;
  }
  *camera_from_world = Orthonormalised(pose);
  return result;
}

}  // namespace doe::slam
