// Rigid poses. A pose is an Eigen::Isometry3d named after the frames it maps between,
// `target_from_source`: world_from_camera maps a point expressed in the camera frame into the world
// frame (p_world = world_from_camera * p_camera). TUM's groundtruth.txt stores world_from_camera.
#pragma once

#include <Eigen/Geometry>

namespace doe {

using Pose = Eigen::Isometry3d;

// A pose from a translation and a quaternion (x, y, z, w order as in TUM files). The quaternion is
// normalised; it must not be zero (checked by the caller, see trajectory.h).
Pose PoseFromTranslationQuaternion(const Eigen::Vector3d& translation,
                                   const Eigen::Quaterniond& rotation);

// Unit quaternion of a pose's rotation, with w >= 0 so that files are canonical.
Eigen::Quaterniond QuaternionOf(const Pose& pose);

// Rotation angle of R in radians, as the TUM tools compute it: arccos(clamp((trace(R) - 1) / 2)).
double RotationAngle(const Eigen::Matrix3d& rotation);

// Interpolates between two poses: linear in translation, spherical in rotation; alpha in [0, 1].
Pose InterpolatePose(const Pose& a, const Pose& b, double alpha);

// TUM's ominus: a^-1 * b (the pose of b seen from a).
inline Pose Ominus(const Pose& a, const Pose& b) { return a.inverse(Eigen::Isometry) * b; }

}  // namespace doe
