#pragma once
// Rigid poses and the small amount of rotation algebra every layer shares.

#include <Eigen/Geometry>

#include <string>

namespace decant {

/// A 3-vector in metres (or a direction).
using Vec3 = Eigen::Vector3d;
/// A rigid transform: rotation and translation, no scale.
using Pose = Eigen::Isometry3d;

/// Builds a pose from a translation and a unit quaternion.
Pose makePose(const Vec3& position, const Eigen::Quaterniond& orientation);
/// Builds a pose from a translation and roll-pitch-yaw angles (URDF convention: R = Rz(y) Ry(p) Rx(r)).
Pose makePose(const Vec3& position, const Vec3& rpy);
/// Rotation matrix from roll-pitch-yaw (URDF convention).
Eigen::Matrix3d rpyToMatrix(const Vec3& rpy);

/// Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix; robust near 0 and pi.
Vec3 rotationVector(const Eigen::Matrix3d& rotation);
/// Rotation vector of R_from^T R_to expressed in the world frame: the rotation taking `from` to `to`.
Vec3 rotationError(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to);
/// Position and orientation difference (to - from) as a 6-vector [dp; rotationError] in the world frame.
Eigen::Matrix<double, 6, 1> poseError(const Pose& from, const Pose& to);

/// True when every coefficient of `rotation` is finite and it is orthonormal to `tolerance` with
/// determinant +1 (no reflection).
bool isRotation(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);
/// Throws InvalidArgument naming `argument` when `rotation` is not finite or not a rotation.
void requireRotation(const Eigen::Matrix3d& rotation, const char* argument);

/// True when every coefficient of the pose is finite and its rotation is orthonormal to tolerance.
bool isValidPose(const Pose& pose, double tolerance = 1e-6);
/// Throws InvalidArgument naming `argument` when the pose is not finite or not a rigid rotation.
void requireValidPose(const Pose& pose, const char* argument);

/// "[x y z | qx qy qz qw]" for messages and logs.
std::string toString(const Pose& pose);

}  // namespace decant
