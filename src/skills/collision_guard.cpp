#include "decant/skills/collision_guard.hpp"

#include "decant/core/error.hpp"

namespace decant {
namespace {

/// Mixes the prediction count into the IK restart seed (the guard's own stream of restarts).
constexpr std::uint64_t kGuardSeed = 0x6775617264ULL;

}  // namespace

CollisionGuardedRobot::CollisionGuardedRobot(RobotInterface& inner, PlannerContext& context, double control_step)
    : ForwardingRobot(inner), context_(context), control_step_(control_step) {
  requirePositive(control_step, "control_step");
}

void CollisionGuardedRobot::setPouringEdge(const Pose& edge_in_tool) {
  ForwardingRobot::setPouringEdge(edge_in_tool);
  edge_in_tool_ = edge_in_tool;
  command_ = PouringCommand{};
}

void CollisionGuardedRobot::commandPouring(const PouringCommand& command) {
  ForwardingRobot::commandPouring(command);
  command_ = command;
}

MotionResult CollisionGuardedRobot::wait(double seconds) {
  const bool moving = edge_in_tool_ && (command_.tilt_velocity != 0.0 || !command_.edge_velocity.isZero(0.0));
  if (!moving || !holding()) return ForwardingRobot::wait(seconds);
  const double dt = std::min(control_step_, seconds);
  const Pose edge = edgePose();
  Pose desired = edge;
  desired.linear() = edge.linear() * Eigen::AngleAxisd(command_.tilt_velocity * dt, Vec3::UnitX()).toRotationMatrix();
  desired.translation() += command_.edge_velocity * dt;
  const Pose tool = desired * edge_in_tool_->inverse(Eigen::Isometry);
  const Eigen::VectorXd q = jointPositions();
  const IkResult ik = context_.ik().solve(
      worldIkRequest(context_.situation().base_pose, tool, q, kGuardSeed + static_cast<std::uint64_t>(predictions_++),
                     ik_settings_));
  // A state already colliding there cannot be judged by the step's end: the motion goes on.
  const double opening = gripperOpening();
  if (ik.ok() && !context_.stateValid(ik.q, opening) && context_.stateValid(q, opening)) {
    ++refusals_;
    MotionResult refused;
    refused.ok = false;
    refused.reason = "blocked";
    return refused;
  }
  return ForwardingRobot::wait(seconds);
}

}  // namespace decant
