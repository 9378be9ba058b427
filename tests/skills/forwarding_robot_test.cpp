// ForwardingRobot over the real simulated robot: every call reaches the inner robot, and a
// decorator changes only what it overrides.

#include "decant/skills/forwarding_robot.hpp"

#include "flow_test_util.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

/// Doubles the poured amount the skills would read; forwards everything else.
class DoublingScale : public ForwardingRobot {
public:
  using ForwardingRobot::ForwardingRobot;
  double pouredAmount() const override { return 2.0 * ForwardingRobot::pouredAmount(); }
};

TEST(ForwardingRobot, ReadsAndCommandsReachTheInnerRobotAndOverridesChangeOnlyTheirCall) {
  const testing::PourScene& scene = testing::pourScene("cup_wide");
  ASSERT_TRUE(scene.ok) << scene.message;
  const auto robot = testing::makeRobot(scene, "rice", 0.15, 3);
  DoublingScale front(*robot);

  EXPECT_EQ(front.dof(), robot->dof());
  EXPECT_EQ(front.jointPositions(), robot->jointPositions());
  EXPECT_TRUE(front.toolPose().isApprox(robot->toolPose(), 0.0));
  EXPECT_EQ(front.gripperOpening(), robot->gripperOpening());
  EXPECT_EQ(front.holding(), robot->holding());
  EXPECT_EQ(front.heldMaterialMass(), robot->heldMaterialMass());
  EXPECT_EQ(front.fingertips().size(), robot->fingertips().size());
  EXPECT_EQ(front.tactileImages().size(), robot->tactileImages().size());

  // A short joint trajectory through the front moves the inner robot.
  JointTrajectory move;
  move.times = {0.0, 0.5};
  const Eigen::VectorXd start = robot->jointPositions();
  Eigen::VectorXd goal = start;
  goal(0) += 0.02;
  move.positions = {start, goal};
  const double before = robot->time();
  ASSERT_TRUE(front.executeTrajectory(move).ok);
  EXPECT_TRUE(robot->jointPositions().isApprox(goal, 1e-9));
  EXPECT_GT(robot->time(), before);
  EXPECT_EQ(front.time(), robot->time());

  // Velocity control through the front pours; only the amount read is doubled.
  front.setPouringEdge(scene.grasp.source_in_tool * scene.pour.source_edge);
  PouringCommand tip;
  tip.tilt_velocity = 0.3;
  front.commandPouring(tip);
  for (int i = 0; i < 200 && robot->pouredAmount() <= 0.0; ++i) ASSERT_TRUE(front.wait(0.02).ok);
  EXPECT_GT(robot->pouredAmount(), 0.0);
  EXPECT_EQ(front.pouringAngle(), robot->pouringAngle());
  EXPECT_TRUE(front.edgePose().isApprox(robot->edgePose(), 0.0));
  EXPECT_EQ(front.flowRate(), robot->flowRate());
  EXPECT_EQ(front.pouredAmount(), 2.0 * robot->pouredAmount());

  // A force grip reaches the inner robot, which holds the source already: only its force changes.
  ASSERT_TRUE(robot->holding());
  ASSERT_TRUE(front.gripWithForce(12.0).ok);
  EXPECT_DOUBLE_EQ(robot->truth().grip_force, 12.0);
}

}  // namespace
}  // namespace decant
