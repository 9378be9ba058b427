#pragma once
// A collision guard for velocity-controlled pouring, as a servo's guard halts an arm before it
// hits something (MoveIt Servo's collision checking): while flow control commands the pouring edge,
// each wait() first predicts where the command takes the arm by the end of one control step (the
// edge pose rotated about its own x axis by tilt_velocity dt through the edge point, then moved by
// edge_velocity dt; IK from the current joints, as SimulatedRobot integrates it) and checks that
// state in the planning world, the held source attached as the situation holds it. A step that
// would collide there (or within the world's padding) is refused with reason "blocked" and nothing
// moves (unless the current state already collides there, which a step cannot judge: then it goes
// on); flow control then gives up that motion as it gives up one the arm cannot reach (the tilt
// becomes the limit, an edge motion is dropped). A step IK cannot predict is passed on to the robot,
// which then refuses it itself. Everything else is forwarded.

#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/skills/forwarding_robot.hpp"

#include <optional>

namespace decant {

/// A robot whose pouring-control steps are checked in a planning world before they run.
class CollisionGuardedRobot : public ForwardingRobot {
public:
  /// Guards `inner` with `context`'s planning world, whose situation must be set to the robot's
  /// (the source held); `control_step` is the step predicted ahead [s]. Both must outlive the guard.
  /// Throws InvalidArgument("control_step") unless it is positive.
  CollisionGuardedRobot(RobotInterface& inner, PlannerContext& context, double control_step);

  /// Refuses with "blocked" (no time passes) when the first control step's end state of the
  /// current command collides in the planning world; else forwards.
  MotionResult wait(double seconds) override;
  void setPouringEdge(const Pose& edge_in_tool) override;     ///< Forwarded, and remembered for the prediction.
  void commandPouring(const PouringCommand& command) override; ///< Forwarded, and remembered for the prediction.

  /// Steps refused so far.
  long refusals() const noexcept { return refusals_; }

private:
  PlannerContext& context_;
  double control_step_;
  std::optional<Pose> edge_in_tool_;
  PouringCommand command_;
  IkSettings ik_settings_;
  long refusals_ = 0;
  long predictions_ = 0;
};

}  // namespace decant
