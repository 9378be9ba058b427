#include "decant/skills/robot_clock.hpp"

namespace decant {

bool RobotClock::wait(double seconds) {
  MotionResult result = robot_.wait(seconds);
  if (!result.ok) last_failure_ = result;
  return result.ok;
}

}  // namespace decant
