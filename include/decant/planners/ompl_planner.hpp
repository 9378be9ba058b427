#pragma once
// The sampling-based fallback (seed 001 §7.3: "for those cases, we can use ... RRT"): a joint-space
// RRTConnect (OMPL) with the planning world as validity checker (attached source included) and
// motion validation at the validation world's resolution, then path simplification and
// shortcutting, returned as the same trajectory type as the Hermite planner. Deterministic by
// seed; bounded by the termination's deadline or cancellation.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/ompl_parameters.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// A joint-space planning query from the situation's joints to a goal configuration.
struct JointPathRequest {
  Situation situation;                 ///< The world; its joints are the start configuration.
  Eigen::VectorXd goal;                ///< Goal configuration (dof entries).
  double gripper_opening = 0.0;        ///< Opening held along the path [m].
  std::vector<std::pair<std::string, std::string>> allowed_contacts; ///< Extra pairs allowed during this query.
  std::optional<double> max_source_tilt; ///< When set: states tilting the held source more than this are invalid [rad].
  double container_clearance = 0.0;    ///< Source and receiver grow by this while planning when start and goal stay valid with it, else true sizes [m].
  OmplParameters parameters;           ///< The planner's constants (time_limit binds only without a deadline).
  std::uint64_t seed = 0;              ///< Seed of every random draw.
};

/// A joint-space plan: Success, StartInCollision, InvalidRequest (a start the tilt bound refuses),
/// Infeasible (goal in collision or outside the limits), TimedOut, Cancelled or ValidationFailed.
struct JointPathPlan : PlanResult {
  JointTrajectory trajectory;          ///< Timed, simplified path from start to goal when found.
  double joint_length = 0.0;           ///< Sum of joint-space segment lengths [rad].
};

/// Plans in joint space with RRTConnect in the request's situation until the termination's
/// deadline (else parameters.time_limit) or cancellation; throws InvalidArgument naming the field
/// for NaN or wrongly sized configurations, bad parameters or unknown body names in
/// allowed_contacts. The same seed gives the same trajectory whenever planning and simplification
/// finish within their time shares. The termination's evaluation cap does not apply (the planner
/// counts state checks, not evaluations).
class JointPathPlanner : public WorkspacePlanner<JointPathRequest, JointPathPlan> {
public:
  /// A planner on `context` (which must outlive it).
  explicit JointPathPlanner(PlannerContext& context) : WorkspacePlanner(context, "joint_path") {}

protected:
  JointPathPlan doSolve(const JointPathRequest& request, const Termination& termination) override;
};

/// Times a joint-space polyline: each segment takes the longest per-joint time at the joints'
/// velocity limits (joint_speed where the URDF gives none) times speed_scale, repeated waypoints
/// dropped; then every joint's acceleration is held within parameters.joint_acceleration, from rest
/// to rest (limitAccelerations, segments cut into pieces of at most 0.05 rad). Throws
/// InvalidArgument naming "waypoints" or "parameters.*" for bad input.
JointTrajectory timeJointPath(const KinematicModel& model, const std::vector<Eigen::VectorXd>& waypoints,
                              const OmplParameters& parameters);

}  // namespace decant
