#pragma once
// A collision guard for velocity-controlled pouring, as a servo's guard halts an arm before it
// hits something (MoveIt Servo's collision checking): while flow control commands the pouring edge,
// each wait() first predicts where the command takes the arm by the end of one control step (the
// edge pose rotated about its own x axis by tilt_velocity dt through the edge point, then moved by
// edge_velocity dt; IK from the current joints, as SimulatedRobot integrates it) and checks that
// state in the planning world, the held source attached as the situation holds it, the source and
// the receiver grown by container_padding (what perception may be off by). A step that would
// bring a pair of bodies deeper into the paddings (the world's link padding and this one) than
// tolerated_depth, than the pair is now, and than it was at the state where setPouringEdge found the
// robot (planned and checked) is refused with reason "blocked" and nothing moves.
// Flow control then gives up that motion as it gives up one the arm cannot reach (the tilt
// becomes the limit, an edge motion is dropped). A step IK cannot predict is passed on to the robot,
// which then refuses it itself. Everything else is forwarded.

#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/skills/forwarding_robot.hpp"

#include <map>
#include <optional>
#include <string>
#include <utility>

namespace decant {

/// Named settings of the collision guard (ours).
struct CollisionGuardOptions {
  double control_step = 0.02;       ///< The step predicted ahead [s] (REFERENCE §2's control step).
  double container_padding = 0.0;   ///< Source and receiver grow by this in the guard's checks [m] (a clearance for perception error; 0: the pour brings the lip close to the receiver by design, and a padded receiver blocks the tipping).
  double tolerated_depth = 0.0;     ///< A step may bring a pair this deep into the paddings [m]; 0: flow control ends where the planners may start (valid at their link padding).
};

/// A robot whose pouring-control steps are checked in a planning world before they run.
class CollisionGuardedRobot : public ForwardingRobot {
public:
  /// Guards `inner` with `context`'s planning world, whose situation must be set to the robot's
  /// (the source held). Both must outlive the guard. Throws InvalidArgument naming
  /// "options.control_step" (unless positive), "options.container_padding" or
  /// "options.tolerated_depth" (unless non-negative).
  CollisionGuardedRobot(RobotInterface& inner, PlannerContext& context, CollisionGuardOptions options = {});

  /// Refuses with "blocked" (no time passes) when the predicted end of the first control step of
  /// the current command brings a pair deeper than the header comment allows; else forwards.
  MotionResult wait(double seconds) override;
  void setPouringEdge(const Pose& edge_in_tool) override;     ///< Forwarded, remembered for the prediction; the state now is the start state.
  void commandPouring(const PouringCommand& command) override; ///< Forwarded, and remembered for the prediction.

  /// Steps refused so far.
  long refusals() const noexcept { return refusals_; }

private:
  /// The deepest contact of each colliding pair (names in order) in the planning world [m].
  using Depths = std::map<std::pair<std::string, std::string>, double>;
  /// The planning world's Depths at (q, opening).
  Depths depths(const Eigen::VectorXd& q, double opening);

  PlannerContext& context_;
  CollisionGuardOptions options_;
  std::optional<Pose> edge_in_tool_;
  PouringCommand command_;
  IkSettings ik_settings_;
  long refusals_ = 0;
  Depths start_depths_;  ///< The padded contacts where setPouringEdge found the robot.
  long predictions_ = 0;
};

}  // namespace decant
