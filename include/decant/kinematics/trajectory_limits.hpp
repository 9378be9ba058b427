#pragma once
// A joint trajectory held to the robot's velocity limits (URDF <limit velocity>): the check a
// robot (or a physics simulator) makes before it runs a trajectory, so that one timed faster than
// a joint can move fails with the joint named rather than running late. The planners time their
// trajectories within the limits (planners_detail::timedJointSpeeds); this is the executor's side.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/kinematics/kinematic_model.hpp"

#include <optional>
#include <string>

namespace decant {

/// Where a trajectory first asks a joint to move faster than its limit.
struct VelocityLimitViolation {
  std::string joint;      ///< The joint's URDF name.
  int variable = -1;      ///< Its arm variable index.
  double velocity = 0.0;  ///< The segment's speed of that joint [rad/s or m/s] (absolute).
  double limit = 0.0;     ///< Its velocity limit [rad/s or m/s].
  double time = 0.0;      ///< Start of the segment [s].
  bool prismatic = false; ///< The joint is prismatic (speeds in m/s, else rad/s).

  /// "joint 'iiwa_joint_2' would move at 2.10 rad/s from t = 0.400 s, beyond its velocity limit 1.48 rad/s".
  std::string message() const;
};

/// The first segment (waypoint to waypoint, at constant velocity) where some arm joint moves
/// faster than its limit times (1 + tolerance); joints whose URDF gives no limit (0) are not held.
/// Throws InvalidArgument("trajectory", ...) for an invalid trajectory (JointTrajectory::requireValid).
std::optional<VelocityLimitViolation> findVelocityLimitViolation(const KinematicModel& model,
                                                                 const JointTrajectory& trajectory,
                                                                 double tolerance = 1e-6);

}  // namespace decant
