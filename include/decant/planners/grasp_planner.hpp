#pragma once
// Grasp-pose planning (seed 001 §7.2.1; REFERENCE §1 "grasp"): three parameters on the source's
// graspable cylinder (a1: rotation of the approach about the cylinder axis, a2: tilt, ratio:
// height between the axis ends), the pre-grasp pose 1.5 widths back along the approach, and the
// five evaluation aspects: mouth on the pouring side, the wrist direction kept, the gripper
// parallel to the table, the margin between mouth and fingers, and IK-solvable, collision-free
// pre-grasp and grasp states (the grasped container ignored against the hand at the grasp).
//
// Grasp frame: x = approach direction, y = the axis the fingers close along, z = x cross y. The
// robot's tool frame relates to it by GripperModel::approach_axis and opening_axis.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/learners/planning_problem.hpp"
#include "decant/planners/plan_status.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace decant {

/// Named parameters of the grasp planner; defaults from REFERENCE §1 unless marked ours.
struct GraspParameters {
  double pregrasp_factor = 1.5;        ///< Pre-grasp offset = factor * width back along the approach.
  double close_factor = 0.9;           ///< Commanded closing opening = factor * width.
  double approach_clearance = 0.02;    ///< Ours: opening while approaching = width + clearance (clamped to the gripper).
  double max_width = 0.08;             ///< Widest graspable cylinder [m].
  double offcentre_fraction = 0.2;     ///< A mouth offset beyond fraction * opening counts as off-centre.
  double offcentre_penalty = 2.0;      ///< Penalty offcentre_penalty * |angle| / pi, mouth vs pouring side.
  Vec3 pouring_side = -Vec3::UnitY();  ///< Pouring side in the grasp frame (the gripper's right, seed 001 §7.2.1 (1)).
  double wrist_penalty = 0.5;          ///< Penalty wrist_penalty * |angle| / pi, approach vs current wrist in xy.
  double max_tilt = 0.7853981633974483;///< Largest tilt of the approach from the horizontal [rad] (45 deg).
  double tilt_penalty = 3.0;           ///< Penalty tilt_penalty * |tilt| / pi.
  double min_margin = 0.03;            ///< Mouth-to-finger margin below this is invalid [m].
  double good_margin = 0.05;           ///< Margin below this costs (good - margin) / good [m].
  double margin_factor = 1.2;          ///< Container collision scale while planning.
  double max_approach_joint_step = 0.6;///< Ours: largest joint change between pre-grasp and grasp [rad].
  double min_base_clearance = 0.005;   ///< Ours: the hand stays this far above the container's base (the table) [m].
  double approach_speed = 0.05;        ///< Ours: tool speed of the approach motion [m/s].
  /// Stack constants: 1000 evaluations, sigma0 0.7 pi, init guess (3, [200, 4000]), db (3, 1000);
  /// tolerances, the 0.25 situation radius of warm starts and the patience (60 evaluations) ours
  /// (score changes below 1e-3 and steps below 0.02 rad or 0.02 of the height range mean nothing
  /// to a grasp).
  StackParameters stack{1000, 2.199114857512855, 3, 200, 4000, 3, 1000, 0.1, 0.005, 0.2, 1e-3, 2e-2, 0.25, 60};
};

/// A grasp query in the context's situation (source not held).
struct GraspRequest {
  GraspParameters parameters;
  StackRequest stack;                    ///< Seed, deadline, cancellation, store use, polish.
  const ExperienceStore* store = nullptr;///< Warm starts and poison; may be null.
};

/// A grasp plan.
struct GraspPlan {
  PlanReport report;
  Eigen::VectorXd parameters;            ///< [a1, a2, ratio].
  double score = 0.0;
  Pose grasp_pose = Pose::Identity();    ///< Tool pose at the grasp, world.
  Pose pregrasp_pose = Pose::Identity(); ///< Tool pose at the pre-grasp, world.
  Eigen::VectorXd grasp_joints;          ///< IK solution at the grasp.
  Eigen::VectorXd pregrasp_joints;       ///< IK solution at the pre-grasp.
  double approach_opening = 0.0;         ///< Opening while approaching [m].
  double close_opening = 0.0;            ///< Opening commanded to close [m].
  Pose source_in_tool = Pose::Identity();///< The source in the tool frame once grasped.
  JointTrajectory approach;              ///< Pre-grasp to grasp, timed (validated densely).
};

/// The decoded geometry of one parameter vector (no IK).
struct GraspGeometry {
  Pose grasp_frame = Pose::Identity();   ///< Grasp frame (x approach, y closing) in the world.
  Pose grasp_pose = Pose::Identity();    ///< Tool pose at the grasp, world.
  Pose pregrasp_pose = Pose::Identity(); ///< Tool pose at the pre-grasp, world.
  double tilt = 0.0;                     ///< Approach angle from the horizontal [rad].
  double margin = 0.0;                   ///< Mouth top to finger top along the cylinder axis [m].
  double base_clearance = 0.0;           ///< Lowest hand point above the container's base plane [m].
};

/// The grasp as a planning problem over the context's situation.
class GraspProblem : public PlanningProblem {
public:
  /// A problem in the context's situation; throws InvalidArgument("situation.source", ...) when the
  /// source is held, has no graspable cylinder or is wider than max_width. The context must outlive it.
  GraspProblem(PlannerContext& context, const GraspParameters& parameters = {});
  std::string plannerId() const override { return "grasp"; }
  int dimension() const override { return 3; }
  Eigen::VectorXd lowerBounds() const override;  ///< [-pi, -pi/2, 0.05].
  Eigen::VectorXd upperBounds() const override;  ///< [pi, pi/2, 0.95].
  Eigen::VectorXd initialGuess() const override; ///< [0, 0, 0.9].
  Eigen::VectorXd stepScaling() const override;  ///< [1, 0.5, 0.2].
  Evaluation evaluate(const Eigen::VectorXd& p) const override;
  Eigen::VectorXd features() const override;     ///< [source position, rotation vector, receiver position, rotation vector], base frame.
  std::string situationJson() const override;
  std::string containerId() const override;      ///< The source container's model name.
  MaxNormMetric poisonMetric() const override;   ///< Seed 001 eq. (1).
  StackParameters stackParameters() const override { return parameters_.stack; }

  /// The geometry of p.
  GraspGeometry geometry(const Eigen::VectorXd& p) const;
  /// Decodes p fully (IK at pre-grasp and grasp); false with a reason when p is invalid.
  bool decode(const Eigen::VectorXd& p, GraspPlan& plan, const char** reason) const;

private:
  Evaluation evaluateInto(const Eigen::VectorXd& p, GraspPlan* plan) const;

  PlannerContext& context_;
  GraspParameters parameters_;
  Vec3 axis_p1_, axis_p2_;            ///< Cylinder axis ends, world.
  double width_ = 0.0;
  double approach_opening_ = 0.0;
  Vec3 mouth_centre_;                 ///< World.
  double mouth_top_ = 0.0;            ///< Highest mouth point along the axis from p1 [m].
  double base_height_ = 0.0;          ///< The container's base plane (frame origin) along the axis from p1 [m].
  Vec3 reference_direction_;          ///< a1 = 0: from the base towards the container, orthogonal to the axis.
  Vec3 wrist_direction_;              ///< Current approach direction in the world xy plane (unit or zero).
  Eigen::Matrix3d grasp_to_tool_;     ///< Rotation of the tool frame in the grasp frame.
  std::vector<Vec3> finger_corners_;  ///< Finger collision-box corners in the grasp frame, open gripper.
  std::vector<Vec3> hand_corners_;    ///< Hand (fingers and palm) collision-box corners, grasp frame.
};

/// Plans a grasp in the context's situation and re-checks it in the validation world.
GraspPlan planGrasp(PlannerContext& context, const GraspRequest& request = {});

}  // namespace decant
