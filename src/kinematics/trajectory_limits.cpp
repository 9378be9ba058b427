#include "decant/kinematics/trajectory_limits.hpp"

#include "decant/core/error.hpp"

#include <cmath>
#include <cstdio>

namespace decant {

std::string VelocityLimitViolation::message() const {
  char text[256];
  const char* unit = prismatic ? "m/s" : "rad/s";
  std::snprintf(text, sizeof text, "would move at %.3g %s from t = %.3f s, beyond its velocity limit %.3g %s",
                velocity, unit, time, limit, unit);
  return "joint '" + joint + "' " + text;
}

std::optional<VelocityLimitViolation> findVelocityLimitViolation(const KinematicModel& model,
                                                                 const JointTrajectory& trajectory, double tolerance) {
  trajectory.requireValid(model.dof(), "trajectory");
  require(std::isfinite(tolerance) && tolerance >= 0.0, "tolerance", "must be finite and >= 0");
  const RobotModel& robot = model.robot();
  const std::vector<int> arm = robot.armJoints();
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const double dt = trajectory.times[k + 1] - trajectory.times[k];
    for (int j = 0; j < model.dof(); ++j) {
      const JointModel& joint = robot.joints[static_cast<std::size_t>(arm[static_cast<std::size_t>(j)])];
      if (!(joint.max_velocity > 0.0)) continue;
      const double speed = std::abs(trajectory.positions[k + 1][j] - trajectory.positions[k][j]) / dt;
      if (speed > joint.max_velocity * (1.0 + tolerance))
        return VelocityLimitViolation{joint.name, j, speed, joint.max_velocity, trajectory.times[k],
                                      joint.type == JointType::Prismatic};
    }
  }
  return std::nullopt;
}

}  // namespace decant
