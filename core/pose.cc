#include "core/pose.h"

#include <algorithm>
#include <cmath>

namespace doe {

Pose PoseFromTranslationQuaternion(const Eigen::Vector3d& translation,
                                   const Eigen::Quaterniond& rotation) {
  Pose pose = Pose::Identity();
  pose.linear() = rotation.normalized().toRotationMatrix();
  pose.translation() = translation;
  return pose;
}

Eigen::Quaterniond QuaternionOf(const Pose& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  const double c = (rotation.trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

Pose InterpolatePose(const Pose& a, const Pose& b, double alpha) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(alpha, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

}  // namespace doe
