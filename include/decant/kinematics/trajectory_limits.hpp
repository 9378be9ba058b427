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

/// Stretches a timed trajectory so that no arm joint accelerates faster than its limit, from rest
/// at the start to rest at the end: each segment is cut into pieces of at most `max_step` [rad or
/// m] on every joint (so speed can ramp within a long segment; at most 8000 pieces a segment), and
/// pieces are slowed until every joint's change of velocity across each waypoint, divided by the
/// mean duration of the pieces on either side, is within `max_acceleration` (per arm joint, > 0;
/// from rest before the first piece and to rest after the last). Times only grow, so every rule
/// the input was timed by (velocity limits, tool speed, shortest segment) still holds. Gripper
/// openings are interpolated onto the new waypoints; max_step = infinity keeps the input's
/// waypoints. Throws InvalidArgument naming the argument for an invalid trajectory, a wrong-sized
/// or non-positive max_acceleration, or max_step <= 0 or NaN.
JointTrajectory limitAccelerations(const JointTrajectory& trajectory, const Eigen::VectorXd& max_acceleration,
                                   double max_step = 0.02);

}  // namespace decant
