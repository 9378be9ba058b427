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
//
// Three families (issue 18 §4), each its own problem with its own experiences: the body's
// cylinder and a handle's bar as above, and the rim, where the fingers come down from above and
// straddle the wall at the mouth (ContainerRim): a1 the place on the rim (0 facing the robot), a2
// the approach's lean along the rim from straight down, the ratio how far below the rim the pads
// close.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/learners/planning_problem.hpp"
#include "decant/model/container_rim.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/grasp_parameters.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// Which part of a container the fingers close on (issue 18 §4): each family its own problem.
enum class GraspFamily {
  Body,    ///< The body's graspable cylinder (seed 001 §7.2.1).
  Handle,  ///< The handle's bar, approached from the handle's side only (ContainerModel::handle).
  Rim,     ///< The wall at the mouth, straddled from above (containerRim): short cups, wide bowls.
};

/// Name of a family ("body", "handle", "rim").
const char* toString(GraspFamily family);

/// A grasp query: a source standing free in `situation`.
struct GraspRequest {
  Situation situation;                   ///< The world to grasp in (source not held).
  GraspParameters parameters;            ///< The planner's constants.
  /// The family to plan; none: every family the source offers, the best-scoring valid plan kept.
  std::optional<GraspFamily> family;
  StackRequest stack;                    ///< Seed, store use, polish.
  const ExperienceStore* store = nullptr;///< Warm starts and poison; may be null.
};

/// A grasp plan.
struct GraspPlan : PlanResult {
  Eigen::VectorXd parameters;            ///< [a1, a2, ratio] (the rim's: [place, lean, depth share]).
  double score = 0.0;                    ///< Their score.
  GraspFamily family = GraspFamily::Body;///< The part the fingers close on.
  Pose grasp_pose = Pose::Identity();    ///< Tool pose at the grasp, world.
  Pose pregrasp_pose = Pose::Identity(); ///< Tool pose at the pre-grasp, world.
  Eigen::VectorXd grasp_joints;          ///< IK solution at the grasp.
  Eigen::VectorXd pregrasp_joints;       ///< IK solution at the pre-grasp.
  double approach_opening = 0.0;         ///< Opening while approaching [m].
  double close_opening = 0.0;            ///< Opening commanded to close [m].
  Pose source_in_tool = Pose::Identity();///< The source in the tool frame once grasped.
  /// Ours: the joints along the straight approach, pre-grasp to grasp inclusive (two when the grasp's
  /// IK from the pre-grasp lies within max_approach_joint_step, else approach_steps + 1).
  std::vector<Eigen::VectorXd> approach_joints;
  JointTrajectory approach;              ///< Through approach_joints, timed (validated densely).
};

/// The decoded geometry of one parameter vector (no IK).
struct GraspGeometry {
  Pose grasp_frame = Pose::Identity();   ///< Grasp frame (x approach, y closing) in the world.
  Pose grasp_pose = Pose::Identity();    ///< Tool pose at the grasp, world.
  Pose pregrasp_pose = Pose::Identity(); ///< Tool pose at the pre-grasp, world.
  double tilt = 0.0;                     ///< Approach angle from the horizontal [rad].
  double margin = 0.0;                   ///< Mouth top to finger top along the cylinder axis [m].
  double base_clearance = 0.0;           ///< Lowest hand point above the container's base plane [m].
  double width = 0.0;                    ///< Width of the part the fingers close on here [m].
  bool on_part = true;                   ///< False when the rim cannot be gripped at this place.
};

/// Why `family` cannot hold `source` with `model`'s gripper at any pose ("" when it may): no such
/// part, a part wider than parameters.max_width, no rim site (ContainerRim::why_none), a wall
/// thinner than the gripper closes, or a mouth too narrow for the inner finger. The planner
/// refuses the family for it, and the benchmarks exclude a source no family may hold.
std::string graspFamilyRefusal(const KinematicModel& model, const ContainerModel& source, GraspFamily family,
                               const GraspParameters& parameters);

/// The problem a grasp request poses, without a collision world: the box [-pi, -pi/2, 0.05] ..
/// [pi, pi/2, 0.95], x0 [0, 0, 0.9], scaling [1, 0.5, 0.2] (REFERENCE §1), the features [source
/// position, rotation vector, receiver position, rotation vector] in the base frame and the metric
/// of seed 001 eq. (1), filed under the source container. What storing and poisoning need. For
/// the handle family (request.family) a1 spans the handle's approach window instead, centred on
/// its approach direction, and the experiences are filed as planner "grasp_handle"; for the rim
/// the box is [-pi, -max_rim_tilt, 0] .. [pi, max_rim_tilt, 1] from [0, 0, 0.5], filed as "grasp_rim".
ProblemDescription describeProblem(const KinematicModel& model, const GraspRequest& request);

/// The grasp as a planning problem in the request's situation.
class GraspProblem : public PlanningProblem {
public:
  /// The problem of `request` for its family (the body when none), bringing `context` to its
  /// situation; throws InvalidArgument ("request.situation.source_in_tool", ...) when the source
  /// is held, has no such part or it is wider than max_width. The context must outlive the
  /// problem, and serves no other problem meanwhile.
  GraspProblem(PlannerContext& context, const GraspRequest& request);
  /// Score after seed 001 §7.2.1's five aspects, or invalid with the failing one.
  Evaluation evaluate(const Eigen::VectorXd& p) const override;

  /// The geometry of p.
  GraspGeometry geometry(const Eigen::VectorXd& p) const;
  /// Decodes p fully (IK at pre-grasp and grasp) into `plan`'s parameters and poses; the
  /// evaluation says whether p is valid, and why not.
  Evaluation decode(const Eigen::VectorXd& p, GraspPlan& plan) const;

private:
  Evaluation evaluateInto(const Eigen::VectorXd& p, GraspPlan* plan) const;
  /// Aspect (5), the arm, for geometry g of p scored `score` so far; fills `plan` when valid.
  Evaluation armAspect(const GraspGeometry& g, const Eigen::VectorXd& p, double score, GraspPlan* plan) const;
  /// Aspect (5) for one IK seed of the pre-grasp: null with the approach's joints, pre-grasp to
  /// grasp, in `path`, or the name of the failing check.
  const char* armAt(const GraspGeometry& g, const Eigen::VectorXd& seed, std::uint64_t random_seed,
                    std::vector<Eigen::VectorXd>& path) const;

  PlannerContext& context_;
  GraspParameters parameters_;
  GraspFamily family_ = GraspFamily::Body;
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
  std::vector<Eigen::VectorXd> arm_seeds_; ///< GraspParameters::arm_candidates fixed IK seeds.
  // The rim family's.
  GraspGeometry rimGeometry(const Eigen::VectorXd& p) const;
  ContainerRim rim_;                  ///< Container frame.
  Pose source_pose_ = Pose::Identity();///< World.
  double rim_reference_angle_ = 0.0;  ///< a1 = 0: the rim's side facing the robot, container frame [rad].
  double finger_tip_ = 0.0;           ///< How far the fingers reach past the tool point along the approach [m].
  double finger_root_ = 0.0;          ///< How far back from the tool point the fingers start (the palm) [m].
};

/// Plans a grasp (seed 001 §7.2.1) and re-checks it in the validation world: StartInCollision
/// when the current state collides at true size, Infeasible ("no grasp can hold ...", naming each
/// family's reason) when no family's part fits max_width, else the stack for each family with the
/// containers scaled by margin_factor, the best-scoring valid plan kept (the body's on a tie; the
/// rim only planned when neither the body nor a handle gave one), then
/// its pre-grasp state and approach re-checked at true size.
class GraspPlanner : public WorkspacePlanner<GraspRequest, GraspPlan> {
public:
  /// A planner on `context` (which must outlive it).
  explicit GraspPlanner(PlannerContext& context) : WorkspacePlanner(context, "grasp") {}

protected:
  GraspPlan doSolve(const GraspRequest& request, const Termination& termination) override;
};

}  // namespace decant
