#pragma once
// A timed sequence of arm configurations (and gripper openings), the output of every path planner
// and the input of trajectory validation.

#include <Eigen/Core>

#include <vector>

namespace decant {

/// Waypoints with strictly increasing times; linear interpolation between them.
struct JointTrajectory {
  std::vector<double> times;                ///< [s], strictly increasing, starting at 0 or later.
  std::vector<Eigen::VectorXd> positions;   ///< Arm configurations, one per time.
  std::vector<double> gripper_openings;     ///< [m] per waypoint, or empty for a constant opening.

  /// Number of waypoints.
  std::size_t size() const { return times.size(); }
  /// Time of the last waypoint minus the first [s]; 0 for fewer than two waypoints.
  double duration() const;
  /// Linear interpolation of the configuration at time t (clamped to the ends).
  Eigen::VectorXd positionAt(double t) const;
  /// Linear interpolation of the gripper opening at time t; `fallback` when openings are empty.
  double openingAt(double t, double fallback) const;
  /// The same path backwards in time (times t' = last - t, starting at the first time).
  JointTrajectory reversed() const;
  /// Throws InvalidArgument naming the field when sizes differ, times do not increase, values are not finite
  /// or a configuration does not have dof entries.
  void requireValid(int dof, const char* argument) const;
};

}  // namespace decant
