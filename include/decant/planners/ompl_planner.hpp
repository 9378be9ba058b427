#pragma once
// The sampling-based fallback (seed 001 §7.3: "for those cases, we can use ... RRT"): a joint-space
// RRTConnect (OMPL) with the planning world as validity checker (attached source included) and
// motion validation at the validation world's resolution, then path simplification and
// shortcutting, returned as the same trajectory type as the Hermite planner. Deterministic by
// seed; bounded by the request's deadline.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/planners/plan_status.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// Named parameters of the joint-space fallback.
struct OmplParameters {
  double time_limit = 1.0;           ///< Planning time when the request has no deadline [s].
  double range = 0.0;                ///< RRTConnect step in joint space [rad]; 0 lets OMPL choose.
  double max_joint_step = 0.017453292519943295; ///< Motion check resolution per joint [rad] (validation world's 1 deg).
  double max_tool_step = 0.005;      ///< Motion check resolution of the tool [m] (validation world's 5 mm).
  double simplify_fraction = 0.3;    ///< Share of the remaining time spent simplifying and shortcutting (a safety net).
  int shortcut_attempts = 100;       ///< Random shortcuts tried; this budget binds before the time, so answers depend on the seed only.
  /// Distance every shortcut keeps from non-allowed bodies in the planning world [m]: shortcuts otherwise
  /// graze obstacles, where states between the checked ones (or the other engine) touch by ~0.1 mm.
  double shortcut_clearance = 0.002;
  double joint_speed = 0.5;          ///< Timing: joint speed limit used when the URDF gives none [rad/s].
  double speed_scale = 0.5;          ///< Timing: fraction of each joint's velocity limit used.
};

/// A joint-space planning query.
struct JointPathRequest {
  Eigen::VectorXd start;               ///< Start configuration (dof entries).
  Eigen::VectorXd goal;                ///< Goal configuration (dof entries).
  double gripper_opening = 0.0;        ///< Opening held along the path [m].
  std::vector<std::pair<std::string, std::string>> allowed_contacts; ///< Extra pairs allowed during this query.
  std::optional<double> max_source_tilt; ///< When set: states tilting the held source more than this are invalid [rad].
  OmplParameters parameters;
  std::optional<std::chrono::steady_clock::time_point> deadline; ///< Wall-clock limit.
  const std::atomic<bool>* cancel = nullptr; ///< Raised by another thread to stop.
  std::uint64_t seed = 0;              ///< Seed of every random draw.
};

/// A joint-space plan.
struct JointPathResult {
  PlanReport report;                   ///< Success, StartInCollision, Infeasible (goal in collision), TimedOut, ...
  JointTrajectory trajectory;          ///< Timed, simplified path from start to goal when found.
  double joint_length = 0.0;           ///< Sum of joint-space segment lengths [rad].
};

/// Checks `parameters` against omplParameterTable(), naming a field as PREFIX + name; time_limit
/// only when `needs_time_limit` (a query with a deadline plans until the deadline instead).
void requireOmplParameters(const OmplParameters& parameters, bool needs_time_limit, const std::string& prefix);

/// Plans in joint space with RRTConnect in the context's current situation; throws InvalidArgument
/// naming the field for NaN or wrongly sized configurations, bad parameters or unknown body names in
/// allowed_contacts. The same seed gives the same trajectory whenever planning and simplification
/// finish within their time shares.
JointPathResult planJointPath(PlannerContext& context, const JointPathRequest& request);

/// Times a joint-space polyline: each segment takes the longest per-joint time at the joints'
/// velocity limits (joint_speed where the URDF gives none) times speed_scale; repeated waypoints are
/// dropped. Throws InvalidArgument naming "waypoints" or "parameters.*" for bad input.
JointTrajectory timeJointPath(const KinematicModel& model, const std::vector<Eigen::VectorXd>& waypoints,
                              const OmplParameters& parameters);

}  // namespace decant
