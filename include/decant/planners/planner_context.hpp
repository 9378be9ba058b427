#pragma once
// The per-thread workspace of the planners (DESIGN.md: a fixed model, a per-thread data): the
// shared kinematic model plus this thread's IK solver, kinematic data, FCL planning world and
// Bullet validation world, kept in step with the situation of the query at hand (a
// SituationScene: moving to the next situation rebuilds bodies only when their shapes change).
// Planners borrow a context for a query; two threads never share one. Body names in both worlds:
// "table", "source", "receiver" and the obstacles' names; a held source is attached to the tool
// link and may touch the hand links.

#include "decant/collision/collision_world.hpp"
#include "decant/core/pose.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/validation/validation_world.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// The result of checking one state in the validation world.
struct StateCheck {
  bool valid = true;
  std::string body_a, body_b; ///< The colliding pair when invalid.
};

/// Contacts a state check may ignore: those between `body` and any of `others`, or every contact
/// of `body` when `others` is empty.
struct ContactFilter {
  std::string body;                 ///< A body name ("source", ...).
  std::vector<std::string> others;  ///< Bodies it may touch; empty means any.
  /// True when the contact between a and b is ignored.
  bool ignores(const std::string& a, const std::string& b) const;
};

/// One thread's planning workspace.
class PlannerContext {
public:
  /// Robot-link padding of the planning world by default [m]: planning stays a few millimetres
  /// more careful than the validation world, so that grazing contacts the two engines judge
  /// differently (REFERENCE §6) do not turn valid plans into validation failures.
  static constexpr double kDefaultLinkPadding = 0.005;
  /// A workspace for robots of `model` (shared, read-only); robot links in the planning world are
  /// padded by link_padding, the validation world keeps true sizes.
  explicit PlannerContext(std::shared_ptr<const KinematicModel> model, double link_padding = kDefaultLinkPadding);
  ~PlannerContext();
  PlannerContext(const PlannerContext&) = delete;
  PlannerContext& operator=(const PlannerContext&) = delete;

  /// The kinematic model.
  const KinematicModel& model() const;
  /// The shared pointer to the kinematic model (to build further contexts).
  const std::shared_ptr<const KinematicModel>& sharedModel() const;

  /// Validates the situation (requireValidSituation, fields named after `name`) and brings both
  /// worlds to it: the robot at its base pose and joints, the table, containers and obstacles, the
  /// source attached to the tool when held. Bodies are rebuilt only when their shapes change
  /// (SituationScene); the container scale is back at 1 afterwards. Every planner calls it with
  /// its request's situation ("request.situation").
  void setSituation(const Situation& situation, const std::string& name = "situation");
  /// The situation last set; throws std::logic_error before setSituation.
  const Situation& situation() const;
  /// How often setSituation rebuilt the worlds' bodies (the first time included).
  long rebuilds() const;

  /// Scales the source and receiver collision shapes in the planning world only (the planners'
  /// "bounding-box margin factor" of REFERENCE §1; 1 = true size). The validation world keeps true sizes.
  void setContainerScale(double factor);

  /// Grows the source and receiver collision shapes in the planning world only by `padding` [m]
  /// on every surface (after the scale): a clearance for what perception may be off by. 0 again
  /// after setSituation. Throws InvalidArgument("padding") unless finite and >= 0.
  void setContainerPadding(double padding);

  /// The planning world (FCL).
  CollisionWorld& world();
  /// The validation world (Bullet). Tests may add objects here that the planning world lacks.
  ValidationWorld& validation();
  /// This thread's IK solver.
  IkSolver& ik();
  /// This thread's kinematic scratch.
  KinematicData& data();

  /// IK settings used by solveIk.
  IkSettings& ikOptions();

  /// World pose of the tool at q.
  Pose toolPose(const Eigen::VectorXd& q);
  /// Tilt of the held source from upright (its z axis against the world's) when the tool is at
  /// `tool_in_world` [rad]; 0 when the situation holds no source.
  double sourceTilt(const Pose& tool_in_world) const;
  /// Solves IK for a world tool pose from `seed` (an arm configuration); random_seed seeds restarts.
  /// Failures are not classified (BudgetExhausted, or Unreachable beyond the arm's reach).
  IkResult solveIk(const Pose& tool_in_world, const Eigen::VectorXd& seed, std::uint64_t random_seed);

  /// True when q (with the gripper opening) is collision-free in the planning world.
  bool stateValid(const Eigen::VectorXd& q, double gripper_opening);
  /// Checks q in the validation world.
  StateCheck validateState(const Eigen::VectorXd& q, double gripper_opening);
  /// Like stateValid, but contacts the filter names do not count (e.g. the source in the hand at a grasp).
  bool stateValid(const Eigen::VectorXd& q, double gripper_opening, const ContactFilter& ignore);
  /// Like validateState, but contacts the filter names do not count.
  StateCheck validateState(const Eigen::VectorXd& q, double gripper_opening, const ContactFilter& ignore);
  /// Checks a trajectory densely (5 mm / 1 deg) in the planning world; the first colliding pair.
  TrajectoryCheck checkTrajectory(const JointTrajectory& trajectory, double gripper_opening);
  /// Re-checks a trajectory densely in the validation world.
  TrajectoryCheck validateTrajectory(const JointTrajectory& trajectory, double gripper_opening);

  /// Links of the hand that may touch a grasped container: the finger links and the link they hang from.
  const std::vector<std::string>& handLinks() const;

  /// Allows or forbids contact between the source and the hand links in both worlds.
  void allowSourceInHand(bool allowed);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Grows the containers of a context's planning world by a clearance while it lives
/// (PlannerContext::setContainerPadding), and none again afterwards; the context must outlive it.
class ContainerPaddingScope {
public:
  /// Sets the padding [m].
  ContainerPaddingScope(PlannerContext& context, double padding) : context_(context) { context_.setContainerPadding(padding); }
  ~ContainerPaddingScope() { context_.setContainerPadding(0.0); }
  ContainerPaddingScope(const ContainerPaddingScope&) = delete;
  ContainerPaddingScope& operator=(const ContainerPaddingScope&) = delete;

private:
  PlannerContext& context_;
};

}  // namespace decant
