#pragma once
// Re-grasp planning (seed 001 §7.2.4; REFERENCE §1 "re-grasp"): when no pouring location is valid
// because the mouth sits on the wrong side of the gripper (a soda can's hole), put the source
// down turned by the ideal angle theta_put that brings the mouth to the pouring side of a new
// grasp from the robot's side, and grasp it again. Three parameters: dx, dy and d-theta from the
// current position and theta_put. Valid only if the put pose, the pose 0.10 m above it, the
// withdrawal (2.5 openings back along the approach) and the roughly estimated new grasp (the current
// grasp moved with the container to the put position, so that the turned mouth ends on its pouring side) are all
// IK-solvable and collision-free; score 1 - (|dx| + |dy| + |dtheta|).

#include "decant/learners/experience_store.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/learners/planning_problem.hpp"
#include "decant/planners/plan_status.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <string>

namespace decant {

/// Named parameters of the re-grasp planner; defaults from REFERENCE §1 unless marked ours.
struct RegraspParameters {
  double max_shift = 0.04;              ///< |dx|, |dy| at most [m].
  double lift_height = 0.10;            ///< Via point above the put pose [m].
  double withdraw_factor = 2.5;         ///< Withdrawal = factor * the holding gripper opening, back along the approach.
  Vec3 pouring_side = -Vec3::UnitY();   ///< Pouring side in the grasp frame (as GraspParameters).
  double grasp_clearance = 0.02;        ///< Ours: opening for the new grasp = width + clearance.
  /// Stack constants: 500 evaluations, sigma0 0.5 pi, init guess (5, [100, 4000]), db (5, 200);
  /// tolerances, the 0.25 situation radius of warm starts and the patience (120 evaluations) ours.
  StackParameters stack{500, 1.5707963267948966, 5, 100, 4000, 5, 200, 0.1, 0.005, 0.2, 1e-3, 1e-3, 0.25, 120};
};

/// A re-grasp query in the context's situation (the source held, standing on the table).
struct RegraspRequest {
  RegraspParameters parameters;
  StackRequest stack;                    ///< Seed, deadline, cancellation, store use, polish.
  const ExperienceStore* store = nullptr;///< Warm starts and poison; may be null.
};

/// A re-grasp plan: the via points of the re-grasping motion.
struct RegraspPlan {
  PlanReport report;
  Eigen::VectorXd parameters;            ///< [dx, dy, dtheta].
  double score = 0.0;
  double put_angle = 0.0;                ///< theta_put [rad] about the vertical.
  Pose put_source_pose = Pose::Identity(); ///< Source pose after putting it down, world.
  Pose put_pose = Pose::Identity();      ///< Tool pose at the put, world.
  Pose above_pose = Pose::Identity();    ///< Tool pose lift_height above the put.
  Pose withdraw_pose = Pose::Identity(); ///< Tool pose after releasing and withdrawing.
  Pose regrasp_pose = Pose::Identity();  ///< Estimated new grasp tool pose.
  Eigen::VectorXd above_joints, put_joints, withdraw_joints, regrasp_joints; ///< IK at the via points.
};

/// The re-grasp as a planning problem. While it lives, the planning world holds a body
/// "source_put" standing for the released source, and the held source may touch the table.
class RegraspProblem : public PlanningProblem {
public:
  /// A problem in the context's situation; throws InvalidArgument("situation.source_in_tool", ...)
  /// when the source is not held. The context must outlive the problem.
  RegraspProblem(PlannerContext& context, const RegraspParameters& parameters = {});
  ~RegraspProblem() override;
  RegraspProblem(const RegraspProblem&) = delete;
  RegraspProblem& operator=(const RegraspProblem&) = delete;
  std::string plannerId() const override { return "regrasp"; }
  int dimension() const override { return 3; }
  Eigen::VectorXd lowerBounds() const override;  ///< [-0.04, -0.04, -pi].
  Eigen::VectorXd upperBounds() const override;  ///< [0.04, 0.04, pi].
  Eigen::VectorXd initialGuess() const override; ///< Zero.
  Eigen::VectorXd stepScaling() const override;  ///< [0.005, 0.005, 1].
  Evaluation evaluate(const Eigen::VectorXd& p) const override;
  Eigen::VectorXd features() const override;     ///< [source position, rotation vector], base frame.
  std::string situationJson() const override;
  std::string containerId() const override;      ///< The source container's model name.
  MaxNormMetric poisonMetric() const override;   ///< Seed 001 eq. (4).
  StackParameters stackParameters() const override { return parameters_.stack; }

  /// theta_put: the turn about the vertical that brings the mouth to the new grasp's pouring side.
  double putAngle() const { return put_angle_; }
  /// Decodes p fully; false with a reason when p is invalid.
  bool decode(const Eigen::VectorXd& p, RegraspPlan& plan, const char** reason) const;

private:
  Evaluation evaluateInto(const Eigen::VectorXd& p, RegraspPlan* plan) const;

  PlannerContext& context_;
  RegraspParameters parameters_;
  Pose source_pose_;                     ///< Current source pose (held, on the table).
  Pose tool_in_source_;
  Pose current_tool_;                    ///< Tool pose of the current grasp, world.
  double put_angle_ = 0.0;
  double opening_ = 0.0;
  Eigen::Matrix3d grasp_to_tool_;
};

/// Plans a re-grasp and re-checks its via points in the validation world.
RegraspPlan planRegrasp(PlannerContext& context, const RegraspRequest& request = {});

}  // namespace decant
