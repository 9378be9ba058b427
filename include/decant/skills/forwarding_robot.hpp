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

  int dof() const override;  ///< Forwarded to inner().
  Eigen::VectorXd jointPositions() const override;  ///< Forwarded to inner().
  Pose toolPose() const override;  ///< Forwarded to inner().
  double gripperOpening() const override;  ///< Forwarded to inner().
  bool holding() const override;  ///< Forwarded to inner().
  double time() const override;  ///< Forwarded to inner().
  MotionResult wait(double seconds) override;  ///< Forwarded to inner().
  MotionResult executeTrajectory(const JointTrajectory& trajectory) override;  ///< Forwarded to inner().
  MotionResult moveGripper(double opening) override;  ///< Forwarded to inner().
  MotionResult gripWithForce(double force) override;  ///< Forwarded to inner().
  void setPouringEdge(const Pose& edge_in_tool) override;  ///< Forwarded to inner().
  void commandPouring(const PouringCommand& command) override;  ///< Forwarded to inner().
  double pouringAngle() const override;  ///< Forwarded to inner().
  Pose edgePose() const override;  ///< Forwarded to inner().
  double pouredAmount() const override;  ///< Forwarded to inner().
  double flowRate() const override;  ///< Forwarded to inner().
  std::optional<double> heldMaterialMass() const override;  ///< Forwarded to inner().
  std::vector<FingertipSample> fingertips() const override;  ///< Forwarded to inner().
  std::vector<TactileImage> tactileImages() const override;  ///< Forwarded to inner().

protected:
  /// The robot calls are forwarded to.
  RobotInterface& inner() const noexcept { return inner_; }

private:
  RobotInterface& inner_;
};

}  // namespace decant
