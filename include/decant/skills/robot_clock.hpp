#pragma once
// The robot's clock as a state machine's clock: now() is the robot's time, wait() lets the robot
// run under its current velocity command and keeps the last result, so a machine that stopped
// because the robot stopped can say why.

#include "decant/skills/robot_interface.hpp"
#include "decant/skills/state_machine.hpp"

namespace decant {

/// MachineClock over a RobotInterface.
class RobotClock : public MachineClock {
public:
  /// A clock of `robot` (which must outlive it).
  explicit RobotClock(RobotInterface& robot) : robot_(robot) {}
  double now() const override { return robot_.time(); }
  bool wait(double seconds) override;
  /// The result of the last wait that failed (ok when none failed).
  const MotionResult& lastFailure() const noexcept { return last_failure_; }

private:
  RobotInterface& robot_;
  MotionResult last_failure_;
};

}  // namespace decant
