#pragma once
// Private helpers shared by the optimization planners: geometry of the grasp frame, angles,
// the descriptions' situation terms, the container-scale and allowed-contacts guards, and the
// stack run with CMA-ES.

#include "decant/core/pose.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/learners/planning_problem.hpp"
#include "decant/model/robot_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner_context.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace decant::planners_detail {

/// Rotation of the tool frame expressed in the grasp frame (x approach, y closing, z = x cross y).
Eigen::Matrix3d graspToTool(const GripperModel& gripper);

/// Rotation by angle about a unit axis.
inline Eigen::Matrix3d rotationAbout(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// The component of v orthogonal to unit n.
inline Vec3 orthogonalPart(const Vec3& v, const Vec3& n) { return v - v.dot(n) * n; }

/// Unsigned angle between two vectors in [0, pi]; 0 when either is (near) zero.
double angleBetween(const Vec3& a, const Vec3& b);

/// Signed angle from a to b about the unit axis n (both projected orthogonal to n), in (-pi, pi].
double signedAngle(const Vec3& a, const Vec3& b, const Vec3& n);

/// The situation terms of the grasp and pouring-location descriptions (seed 001 eqs. (1), (2)):
/// features [source position, rotation vector, receiver position, rotation vector] in the robot
/// base frame, the metric over p (one group, description.lower's size) and those four 3-vectors
/// with weights 1, 0.2, 1, 0.2, the situation's JSON and the source container; `source_pose` is
/// the source's world pose (held or standing).
void describeContainerSituation(ProblemDescription& description, const Situation& situation, const Pose& source_pose);

/// A compact JSON object describing the situation, for people reading the store.
std::string situationJson(const Situation& situation, const Pose& source_pose);

/// Scales the containers in the planning world for one query and restores true size after.
class ContainerScaleGuard {
public:
  /// Sets the scale.
  ContainerScaleGuard(PlannerContext& context, double factor) : context_(context) { context_.setContainerScale(factor); }
  ~ContainerScaleGuard() { context_.setContainerScale(1.0); }
  ContainerScaleGuard(const ContainerScaleGuard&) = delete;
  ContainerScaleGuard& operator=(const ContainerScaleGuard&) = delete;

private:
  PlannerContext& context_;
};

/// Largest joint step between the states segmentValid checks inside an evaluation [rad] (ours:
/// coarse enough to stay cheap, fine enough that the dense re-check rarely disagrees).
inline constexpr double kEvaluationJointStep = 0.02;

/// True when every state on the straight joint-space segment q0 -> q1 (ends excluded) is valid in
/// the planning world, contacts in `ignore` not counting.
bool segmentValid(PlannerContext& context, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double opening,
                  const ContactFilter& ignore);

/// Allows extra body pairs in both worlds for one query and restores the previous entries after.
class AllowedContactsGuard {
public:
  /// Allows every pair in both worlds.
  AllowedContactsGuard(PlannerContext& context, const std::vector<std::pair<std::string, std::string>>& pairs);
  ~AllowedContactsGuard();
  AllowedContactsGuard(const AllowedContactsGuard&) = delete;
  AllowedContactsGuard& operator=(const AllowedContactsGuard&) = delete;

private:
  struct Saved {
    std::string a, b;
    bool in_world, in_validation;
  };
  PlannerContext& context_;
  std::vector<Saved> saved_;
};

/// Each arm joint's speed when timing a motion [rad/s or m/s]: its URDF velocity limit (where the
/// URDF gives none, `joint_speed`) times `speed_scale`.
Eigen::VectorXd timedJointSpeeds(const KinematicModel& model, double joint_speed, double speed_scale);

/// "A - B" of the first contact at q (with the gripper opening) in the planning world, allowed
/// contacts applied; "unknown pair" when FCL names none.
std::string collidingPair(PlannerContext& context, const Eigen::VectorXd& q, double opening);

/// Runs the optimizer stack (CMA-ES, BOBYQA as the polish when requested) for a problem.
StackResult runStack(const PlanningProblem& problem, const ExperienceStore* store, const StackRequest& request,
                     const Termination& termination);

/// Runs the stack for `problem` and decodes its best parameters into `plan` (status and report
/// included); false when no valid sample was found. A best point that no longer decodes is a bug:
/// logic_error.
template <typename Problem, typename Plan>
bool optimizeInto(const Problem& problem, const ExperienceStore* store, const StackRequest& request,
                  const Termination& termination, Plan& plan) {
  const StackResult result = runStack(problem, store, request, termination);
  setFromStack(plan, result);
  if (!result.found) return false;
  const Evaluation decoded = problem.decode(result.parameters, plan);
  if (!decoded.valid)
    throw std::logic_error(problem.description().planner + " planner: the best parameters no longer decode: " +
                           decoded.reason);
  return true;
}

}  // namespace decant::planners_detail
