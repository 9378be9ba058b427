#pragma once
// Pouring-location planning (seed 001 §7.2.2; REFERENCE §1 "pouring location"): three parameters
// (an angle on the source's mouth polygon, an angle on the receiver's mouth polygon, an
// edge-to-centre ratio on the receiver). Both locations carry a frame whose x axis is the tipping
// axis (along the mouth edge), z the polygon's normal and y from the polygon's centre towards
// the edge point. The receiver location is raised 0.03 m and rotated about x by the source's
// initial pouring angle; the pre-pour location is 0.12 m above it. Evaluation: the tipping axis
// within +-70 deg of the robot's forward axis, the source's tipping axis within 45 deg of the
// gripper's approach axis (or, with tip_about_closing_axis, of the fingers' closing axis; with
// tip_away_from_fingers, of the axis across both, for a lip on the far side from the fingers), and the
// pre-pour state valid with the source held. Ours beyond the
// seed: the pouring state must be reachable from the pre-pour state and collision-free along the
// way down; where the source's body (a bottle's shoulder) would touch the receiver, the pouring
// location rises in steps of extra_raise_step up to max_extra_raise, at a score penalty; and the
// stream must land inside the receiver's mouth: a disc of the stream's width (stream_width_share
// of the source's mouth opening, at least min_stream_width) plus landing_margin, about the lip
// carried towards the receiver's far side by the stream's throw over the drop (stream_exit_speed
// times the fall time from the lip to the receiver's mouth), so that a narrow receiver is aimed at
// its middle and a wide stream is not poured into a narrow mouth.
//
// Orientation convention (the seed leaves it open): the source's lip frame is turned half a turn
// about z against the receiver's, so the source's centre-to-lip direction points into the
// receiver: the lip hangs over the receiver, the body stays outside, and tipping further is a
// positive rotation about pour_frame's x axis. With the robot's forward axis as reference this
// pours from the receiver's left side, as seed 001 §7.1 assumes.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/learners/planning_problem.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/planners/pour_parameters.hpp"
#include "decant/planners/stream_landing.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// A pouring-location query: the source held in `situation`.
struct PourRequest {
  Situation situation;                   ///< The world to pour in (source held).
  PourParameters parameters;             ///< The planner's constants.
  StackRequest stack;                    ///< Seed, store use, polish.
  const ExperienceStore* store = nullptr;///< Warm starts and poison; may be null.
};

/// A pouring-location plan.
struct PourPlan : PlanResult {
  Eigen::VectorXd parameters;            ///< [source angle, receiver angle, ratio].
  double score = 0.0;                    ///< Their score.
  Pose pour_frame = Pose::Identity();    ///< x_pl in the world, initial rotation included; tipping = +rotation about its x.
  Pose source_edge = Pose::Identity();   ///< x_pe in the source frame: the pour edge point and its frame.
  Pose source_pose = Pose::Identity();   ///< Source container pose at the pouring location, world.
  Pose pour_pose = Pose::Identity();     ///< Tool pose at the pouring location, world.
  Pose prepour_pose = Pose::Identity();  ///< Tool pose at the pre-pour location, world.
  Eigen::VectorXd pour_joints;           ///< IK solution at the pouring location.
  Eigen::VectorXd prepour_joints;        ///< IK solution at the pre-pour location.
  JointTrajectory lowering;              ///< Pre-pour down to the pouring location, timed (validated densely).
};

/// A point on a mouth polygon with its frame (seed 001 §7.2.2).
struct MouthLocation {
  Vec3 point = Vec3::Zero();             ///< On the polygon, container frame.
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity(); ///< Columns x (tipping axis), y (centre to point), z (normal).
};

/// The point where the ray from the polygon's centroid at `angle` (about the container z, from x)
/// leaves the polygon, with its frame: y from `axis` (container xy; the polygon's centroid when not
/// given) towards the point. For a spout off the body's axis, `axis` is the body's: every point of
/// the spout then tips outwards, away from the body, as a pour from a spout must.
MouthLocation mouthLocation(const std::vector<Vec3>& mouth, double angle,
                            const std::optional<Eigen::Vector2d>& axis = std::nullopt);
/// The vertical axis of a container's body (container xy): the centroid of its inner footprint,
/// the origin for a round body.
Eigen::Vector2d bodyAxis(const ContainerModel& container);

/// True when `plan` failed and none of its samples got past the orientation checks (the tipping
/// axis vs the gripper and vs the robot's forward axis), which no pouring height changes: raising
/// the location cannot help, turning the source in the hand may.
bool failedOnOrientationOnly(const PourPlan& plan);

/// The problem a pouring-location request poses, without a collision world: the box [source
/// window, receiver window, ratio range], x0 at the windows' midpoints and ratio 0.3, scaling
/// [range_b / 2 pi, range_c / 2 pi, 0.01] (REFERENCE §1), the grasp's features with the held
/// source's pose and the metric of seed 001 eq. (2), filed under the source container.
ProblemDescription describeProblem(const KinematicModel& model, const PourRequest& request);

/// The pouring location as a planning problem in the request's situation. While it lives, the
/// planning world also holds "receiver_true", a true-size copy of the receiver checked at the
/// pouring state, where the inflated receiver is ignored.
class PourProblem : public PlanningProblem {
public:
  /// The problem of `request`, bringing `context` to its situation; throws InvalidArgument
  /// ("request.situation.source_in_tool", "request.parameters.*") when the source is not held or
  /// the windows are malformed. The context must outlive the problem, and serves no other
  /// problem meanwhile.
  PourProblem(PlannerContext& context, const PourRequest& request);
  ~PourProblem() override;
  PourProblem(const PourProblem&) = delete;
  PourProblem& operator=(const PourProblem&) = delete;
  /// Score after seed 001 §7.2.2's aspects, or invalid with the failing one.
  Evaluation evaluate(const Eigen::VectorXd& p) const override;

  /// Decodes p fully into `plan`'s parameters, poses and joints; the evaluation says whether p is
  /// valid, and why not.
  Evaluation decode(const Eigen::VectorXd& p, PourPlan& plan) const;

private:
  Evaluation evaluateInto(const Eigen::VectorXd& p, PourPlan* plan) const;

  PlannerContext& context_;
  PourParameters parameters_;
  Pose tool_in_source_;                  ///< Inverse of situation.source_in_tool.
  Vec3 approach_in_source_;              ///< The gripper's approach axis in the source frame.
  Vec3 closing_in_source_;               ///< The fingers' closing axis in the source frame.
  Vec3 across_in_source_;                ///< approach x closing, the tool's third axis, in the source frame.
  Vec3 forward_;                         ///< The robot's forward axis in the world xy plane.
  MouthOutline receiver_mouth_;          ///< The receiver's mouth seen from above.
  double landing_radius_ = 0.0;          ///< Half the stream's width plus the landing margin [m].

  /// True when the stream poured from the lip at `lip` (world), thrown horizontally along
  /// `towards` (unit, world xy), lands with its footprint inside the receiver's mouth.
  bool streamLandsInside(const Vec3& lip, const Eigen::Vector2d& towards) const;
};

/// Plans a pouring location (seed 001 §7.2.2) with the containers scaled by margin_factor, and
/// re-checks the pre-pour state and the lowering motion in the validation world at true size.
class PourPlanner : public WorkspacePlanner<PourRequest, PourPlan> {
public:
  /// A planner on `context` (which must outlive it).
  explicit PourPlanner(PlannerContext& context) : WorkspacePlanner(context, "pour") {}

protected:
  PourPlan doSolve(const PourRequest& request, const Termination& termination) override;
};

}  // namespace decant
