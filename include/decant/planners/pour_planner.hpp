#pragma once
// Pouring-location planning (seed 001 §7.2.2; REFERENCE §1 "pouring location"): three parameters
// (an angle on the source's mouth polygon, an angle on the receiver's mouth polygon, an
// edge-to-centre ratio on the receiver). Both locations carry a frame whose x axis is the tipping
// axis (along the mouth edge), z the polygon's normal and y from the polygon's centre towards
// the edge point. The receiver location is raised 0.03 m and rotated about x by the source's
// initial pouring angle; the pre-pour location is 0.12 m above it. Evaluation: the tipping axis
// within +-70 deg of the robot's forward axis, the source's tipping axis within 45 deg of the
// gripper's approach axis, and the pre-pour state valid with the source held. Ours beyond the
// seed: the pouring state must be reachable from the pre-pour state and collision-free along the
// way down; where the source's body (a bottle's shoulder) would touch the receiver, the pouring
// location rises in steps of extra_raise_step up to max_extra_raise, at a score penalty.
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
#include "decant/planners/plan_status.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace decant {

/// Named parameters of the pouring-location planner; defaults from REFERENCE §1 unless marked ours.
struct PourParameters {
  Eigen::Vector2d source_window{-3.141592653589793, 3.141592653589793};   ///< Angle window on the source mouth [rad].
  Eigen::Vector2d receiver_window{-3.141592653589793, 3.141592653589793}; ///< Angle window on the receiver mouth [rad].
  double min_ratio = 0.1;                ///< Edge-to-centre ratio bounds.
  double max_ratio = 0.5;                ///< See min_ratio.
  double raise = 0.03;                   ///< Pouring location above the receiver's mouth [m].
  double prepour_height = 0.12;          ///< Pre-pour location above the pouring location [m].
  double max_forward_angle = 1.2217304763960306; ///< Tipping axis vs the robot's forward x axis, at most (70 deg).
  double forward_penalty = 0.5;          ///< Penalty per radian of that angle.
  double max_gripper_angle = 0.7853981633974483; ///< Source tipping axis vs the gripper's approach axis, at most (45 deg).
  double gripper_penalty = 1.0;          ///< Penalty per radian of that angle.
  double margin_factor = 1.15;           ///< Container collision scale while planning.
  double max_lowering_joint_step = 0.6;  ///< Ours: largest joint change between pre-pour and pour [rad].
  double lowering_speed = 0.05;          ///< Ours: tool speed from pre-pour down to the pour location [m/s].
  double max_extra_raise = 0.08;         ///< Ours: the pour pose may rise this much more when the source would touch the receiver [m].
  double extra_raise_step = 0.02;        ///< Ours: in steps of this [m].
  double extra_raise_penalty = 2.0;      ///< Ours: score penalty per metre of extra raise.
  /// Stack constants: 1000 evaluations, sigma0 0.5 pi, init guess (5, [200, 1000]), db (5, 1000);
  /// tolerances, the 0.25 situation radius of warm starts and the patience (60 evaluations) ours.
  StackParameters stack{1000, 1.5707963267948966, 5, 200, 1000, 5, 1000, 0.1, 0.005, 0.2, 1e-3, 1e-2, 0.25, 60};
};

/// A pouring-location query in the context's situation (the source must be held).
struct PourRequest {
  PourParameters parameters;
  StackRequest stack;                    ///< Seed, deadline, cancellation, store use, polish.
  const ExperienceStore* store = nullptr;///< Warm starts and poison; may be null.
};

/// A pouring-location plan.
struct PourPlan {
  PlanReport report;
  Eigen::VectorXd parameters;            ///< [source angle, receiver angle, ratio].
  double score = 0.0;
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
/// leaves the polygon, with its frame.
MouthLocation mouthLocation(const std::vector<Vec3>& mouth, double angle);

/// The pouring location as a planning problem over the context's situation. While it lives, the
/// planning world also holds "receiver_true", a true-size copy of the receiver checked at the
/// pouring state, where the inflated receiver is ignored.
class PourProblem : public PlanningProblem {
public:
  /// A problem in the context's situation; throws InvalidArgument("situation.source_in_tool", ...)
  /// when the source is not held. The context must outlive the problem.
  PourProblem(PlannerContext& context, const PourParameters& parameters = {});
  ~PourProblem() override;
  PourProblem(const PourProblem&) = delete;
  PourProblem& operator=(const PourProblem&) = delete;
  std::string plannerId() const override { return "pour"; }
  int dimension() const override { return 3; }
  Eigen::VectorXd lowerBounds() const override;  ///< [source window lo, receiver window lo, min_ratio].
  Eigen::VectorXd upperBounds() const override;  ///< [source window hi, receiver window hi, max_ratio].
  Eigen::VectorXd initialGuess() const override; ///< Window midpoints, 0.3.
  Eigen::VectorXd stepScaling() const override;  ///< [range_b / 2 pi, range_c / 2 pi, 0.01].
  Evaluation evaluate(const Eigen::VectorXd& p) const override;
  Eigen::VectorXd features() const override;     ///< As the grasp's: source and receiver poses, base frame.
  std::string situationJson() const override;
  std::string containerId() const override;      ///< The source container's model name.
  MaxNormMetric poisonMetric() const override;   ///< Seed 001 eq. (2).
  StackParameters stackParameters() const override { return parameters_.stack; }

  /// Decodes p fully; false with a reason when p is invalid.
  bool decode(const Eigen::VectorXd& p, PourPlan& plan, const char** reason) const;

private:
  Evaluation evaluateInto(const Eigen::VectorXd& p, PourPlan* plan) const;

  PlannerContext& context_;
  PourParameters parameters_;
  Pose tool_in_source_;                  ///< Inverse of situation.source_in_tool.
  Vec3 approach_in_source_;              ///< The gripper's approach axis in the source frame.
  Vec3 forward_;                         ///< The robot's forward axis in the world xy plane.
};

/// Plans a pouring location in the context's situation and re-checks it in the validation world.
PourPlan planPour(PlannerContext& context, const PourRequest& request = {});

}  // namespace decant
