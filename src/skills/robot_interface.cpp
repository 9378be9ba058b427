#include "decant/skills/robot_interface.hpp"

#include "decant/core/error.hpp"

#include <cmath>

namespace decant {

MotionResult RobotInterface::gripWithForce(double force) {
  require(std::isfinite(force) && force > 0.0, "force", "must be a finite, positive force [N]");
  MotionResult r;
  r.ok = false;
  r.reason = "no gripper force control";
  return r;
}

}  // namespace decant
