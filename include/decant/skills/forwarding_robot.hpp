#pragma once
// A robot that passes every call on to another: the base of decorators that change a few calls
// and keep the rest, such as a guard that refuses motions once a client has gone, a sensor model
// in front of real readings, or an executive's logging layer.

#include "decant/skills/robot_interface.hpp"

namespace decant {

/// Forwards every RobotInterface call to `inner()`; derived classes override what they change.
class ForwardingRobot : public RobotInterface {
public:
  /// Forwards to `inner`, which must outlive this robot.
  explicit ForwardingRobot(RobotInterface& inner) : inner_(inner) {}

  int dof() const override;
  Eigen::VectorXd jointPositions() const override;
  Pose toolPose() const override;
  double gripperOpening() const override;
  bool holding() const override;
  double time() const override;
  MotionResult wait(double seconds) override;
  MotionResult executeTrajectory(const JointTrajectory& trajectory) override;
  MotionResult moveGripper(double opening) override;
  void setPouringEdge(const Pose& edge_in_tool) override;
  void commandPouring(const PouringCommand& command) override;
  double pouringAngle() const override;
  Pose edgePose() const override;
  double pouredAmount() const override;
  double flowRate() const override;
  std::optional<double> heldMaterialMass() const override;
  std::vector<FingertipSample> fingertips() const override;

protected:
  /// The robot calls are forwarded to.
  RobotInterface& inner() const noexcept { return inner_; }

private:
  RobotInterface& inner_;
};

}  // namespace decant
