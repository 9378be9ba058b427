#include "decant/core/pose.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace decant {

Pose makePose(const Vec3& position, const Eigen::Quaterniond& orientation) {
  Pose pose = Pose::Identity();
  pose.linear() = orientation.normalized().toRotationMatrix();
  pose.translation() = position;
  return pose;
}

Eigen::Matrix3d rpyToMatrix(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Pose makePose(const Vec3& position, const Vec3& rpy) {
  Pose pose = Pose::Identity();
  pose.linear() = rpyToMatrix(rpy);
  pose.translation() = position;
  return pose;
}

Vec3 rotationVector(const Eigen::Matrix3d& r) {
  // Log map of SO(3). Near angle 0 use the first-order form; near pi recover the axis from the
  // symmetric part, since sin(angle) vanishes there.
  const double cos_angle = std::clamp((r.trace() - 1.0) * 0.5, -1.0, 1.0);
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double sin_angle = 0.5 * skew.norm();
  const double angle = std::atan2(sin_angle, cos_angle);
  if (angle < 1e-6) return 0.5 * skew;  // angle/sin(angle) -> 1
  if (angle > kPi - 1e-2) {
    // sin(angle) is small, so the skew part loses precision. The symmetric part gives the axis
    // exactly: (R + R^T)/2 = cos I + (1 - cos) a a^T. Take the best-conditioned column; the skew
    // part still fixes the sign.
    const Eigen::Matrix3d outer =
        (0.5 * (r + r.transpose()) - cos_angle * Eigen::Matrix3d::Identity()) / (1.0 - cos_angle);
    int k = 0;
    outer.diagonal().maxCoeff(&k);
    Vec3 axis = outer.col(k) / std::sqrt(std::max(outer(k, k), 1e-300));
    if (axis.dot(skew) < 0) axis = -axis;
    return axis.normalized() * angle;
  }
  return skew * (angle / (2.0 * sin_angle));
}

Vec3 rotationError(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to) {
  return from * rotationVector(from.transpose() * to);
}

Eigen::Matrix<double, 6, 1> poseError(const Pose& from, const Pose& to) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = to.translation() - from.translation();
  e.tail<3>() = rotationError(from.linear(), to.linear());
  return e;
}

bool isRotation(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  if (!(rotation.transpose() * rotation).isApprox(Eigen::Matrix3d::Identity(), tolerance)) return false;
  return rotation.determinant() > 0.0;
}

void requireRotation(const Eigen::Matrix3d& rotation, const char* argument) {
  if (!rotation.allFinite()) throw InvalidArgument(argument, "is not finite");
  if (!isRotation(rotation)) throw InvalidArgument(argument, "is not a rotation matrix");
}

bool isValidPose(const Pose& pose, double tolerance) {
  return pose.matrix().allFinite() && isRotation(pose.linear(), tolerance);
}

void requireValidPose(const Pose& pose, const char* argument) {
  if (!pose.matrix().allFinite()) throw InvalidArgument(argument, "pose has a NaN or infinite coefficient");
  if (!isValidPose(pose)) throw InvalidArgument(argument, "rotation is not orthonormal with determinant +1");
}

std::string toString(const Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  std::ostringstream out;
  out.precision(6);
  out << "[" << pose.translation().x() << " " << pose.translation().y() << " " << pose.translation().z()
      << " | " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "]";
  return out.str();
}

}  // namespace decant
