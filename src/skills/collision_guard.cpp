#include "decant/skills/collision_guard.hpp"

#include "decant/collision/collision_request.hpp"
#include "decant/collision/collision_world.hpp"
#include "decant/core/error.hpp"

#include <algorithm>
#include <limits>

namespace decant {
namespace {

/// Mixes the prediction count into the IK restart seed (the guard's own stream of restarts).
constexpr std::uint64_t kGuardSeed = 0x6775617264ULL;
/// Contacts count as no deeper within this [m].
constexpr double kDeeper = 1e-4;

}  // namespace

CollisionGuardedRobot::CollisionGuardedRobot(RobotInterface& inner, PlannerContext& context, CollisionGuardOptions options)
    : ForwardingRobot(inner), context_(context), options_(options) {
  requirePositive(options.control_step, "options.control_step");
  requireNonNegative(options.container_padding, "options.container_padding");
  requireNonNegative(options.tolerated_depth, "options.tolerated_depth");
}

CollisionGuardedRobot::Depths CollisionGuardedRobot::depths(const Eigen::VectorXd& q, double opening) {
  CollisionWorld& world = context_.world();
  world.setState(q, opening);
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = std::numeric_limits<std::size_t>::max();
  Depths out;
  for (const Contact& c : world.check(request).contacts) {
    const auto key = c.body_a < c.body_b ? std::make_pair(c.body_a, c.body_b) : std::make_pair(c.body_b, c.body_a);
    double& depth = out[key];
    depth = std::max(depth, c.depth);
  }
  return out;
}

void CollisionGuardedRobot::setPouringEdge(const Pose& edge_in_tool) {
  ForwardingRobot::setPouringEdge(edge_in_tool);
  edge_in_tool_ = edge_in_tool;
  command_ = PouringCommand{};
  // The state velocity control starts from was planned and checked: as deep is never refused.
  const ContainerPaddingScope padding(context_, options_.container_padding);
  start_depths_ = depths(jointPositions(), gripperOpening());
}

void CollisionGuardedRobot::commandPouring(const PouringCommand& command) {
  ForwardingRobot::commandPouring(command);
  command_ = command;
}

MotionResult CollisionGuardedRobot::wait(double seconds) {
  const bool moving = edge_in_tool_ && (command_.tilt_velocity != 0.0 || !command_.edge_velocity.isZero(0.0));
  if (!moving || !holding()) return ForwardingRobot::wait(seconds);
  const double dt = std::min(options_.control_step, seconds);
  const Pose edge = edgePose();
  Pose desired = edge;
  desired.linear() = edge.linear() * Eigen::AngleAxisd(command_.tilt_velocity * dt, Vec3::UnitX()).toRotationMatrix();
  desired.translation() += command_.edge_velocity * dt;
  const Pose tool = desired * edge_in_tool_->inverse(Eigen::Isometry);
  const Eigen::VectorXd q = jointPositions();
  const IkResult ik = context_.ik().solve(
      worldIkRequest(context_.situation().base_pose, tool, q, kGuardSeed + static_cast<std::uint64_t>(predictions_++),
                     ik_settings_));
  if (!ik.ok()) return ForwardingRobot::wait(seconds);  // the robot refuses it itself
  const double opening = gripperOpening();
  bool blocked = false;
  {
    const ContainerPaddingScope padding(context_, options_.container_padding);
    if (!context_.stateValid(ik.q, opening)) {
      // Each pair into the paddings no deeper than tolerated_depth, than it is now, or than at the
      // state velocity control started from.
      const Depths now = depths(q, opening);
      const auto at = [](const Depths& d, const Depths::key_type& pair) {
        const auto it = d.find(pair);
        return it == d.end() ? 0.0 : it->second;
      };
      for (const auto& [pair, depth] : depths(ik.q, opening))
        if (depth > std::max({options_.tolerated_depth, at(now, pair), at(start_depths_, pair)}) + kDeeper) blocked = true;
    }
  }
  if (blocked) {
    ++refusals_;
    MotionResult refused;
    refused.ok = false;
    refused.reason = "blocked";
    return refused;
  }
  return ForwardingRobot::wait(seconds);
}

}  // namespace decant
