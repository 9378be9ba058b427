#include "decant/skills/forwarding_robot.hpp"

namespace decant {

int ForwardingRobot::dof() const { return inner_.dof(); }
Eigen::VectorXd ForwardingRobot::jointPositions() const { return inner_.jointPositions(); }
Pose ForwardingRobot::toolPose() const { return inner_.toolPose(); }
double ForwardingRobot::gripperOpening() const { return inner_.gripperOpening(); }
bool ForwardingRobot::holding() const { return inner_.holding(); }
double ForwardingRobot::time() const { return inner_.time(); }
MotionResult ForwardingRobot::wait(double seconds) { return inner_.wait(seconds); }
MotionResult ForwardingRobot::executeTrajectory(const JointTrajectory& trajectory) {
  return inner_.executeTrajectory(trajectory);
}
MotionResult ForwardingRobot::moveGripper(double opening) { return inner_.moveGripper(opening); }
MotionResult ForwardingRobot::gripWithForce(double force) { return inner_.gripWithForce(force); }
void ForwardingRobot::setPouringEdge(const Pose& edge_in_tool) { inner_.setPouringEdge(edge_in_tool); }
void ForwardingRobot::commandPouring(const PouringCommand& command) { inner_.commandPouring(command); }
double ForwardingRobot::pouringAngle() const { return inner_.pouringAngle(); }
Pose ForwardingRobot::edgePose() const { return inner_.edgePose(); }
double ForwardingRobot::pouredAmount() const { return inner_.pouredAmount(); }
double ForwardingRobot::flowRate() const { return inner_.flowRate(); }
std::optional<double> ForwardingRobot::heldMaterialMass() const { return inner_.heldMaterialMass(); }
std::vector<FingertipSample> ForwardingRobot::fingertips() const { return inner_.fingertips(); }
std::vector<TactileImage> ForwardingRobot::tactileImages() const { return inner_.tactileImages(); }

}  // namespace decant
