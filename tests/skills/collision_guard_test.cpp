// The collision guard of velocity-controlled pouring: against the real simulated robot and the
// real FCL planning world on the shipped iiwa14 scene.

#include "decant/skills/collision_guard.hpp"

#include "decant/core/error.hpp"
#include "flow_test_util.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

using testing::flowRequest;
using testing::makeRobot;
using testing::PourScene;
using testing::pourScene;

/// A 4 cm box where the empty cup's base swings to at theta = kSwing about the pouring edge.
constexpr double kSwing = 1.3;
SceneObject boxInTheSwing(const PourScene& s) {
  const Pose edge = s.pour.source_pose * tippingFrame(s.pour.source_edge);
  const Vec3 base = s.pour.source_pose.translation();
  SceneObject box;
  box.name = "box";
  box.pose = Pose::Identity();
  box.pose.translation() = edge.translation() + Eigen::AngleAxisd(kSwing, edge.linear().col(0)) * (base - edge.translation());
  CollisionShape cube;
  cube.name = "cube";
  cube.shape = Shape::box(0.04, 0.04, 0.04);
  box.shapes.push_back(cube);
  return box;
}

TEST(CollisionGuard, FlowControlStopsTiltingBeforeTheBoxInsteadOfHittingIt) {
  const PourScene& s = pourScene("cup_wide");
  ASSERT_TRUE(s.ok) << s.message;
  const SceneObject box = boxInTheSwing(s);
  FlowControlRequest request = flowRequest(s, "rice", 0.0, 0.05, 8.0);
  request.skills = {"tipping"};
  {  // Without the guard the tipping runs into the box.
    auto unguarded = makeRobot(s, "rice", 0.0, 56, {box});
    FlowController controller(*unguarded, request);
    Trace trace;
    EXPECT_EQ(controller.run(trace).status, MachineStatus::Failed);
    ASSERT_TRUE(unguarded->truth().collided);
    EXPECT_EQ(unguarded->truth().collision_b, "box");
  }
  auto robot = makeRobot(s, "rice", 0.0, 56, {box});
  PlannerContext context(s.model);
  Situation perceived = s.at_pour;
  perceived.obstacles.push_back(box);
  context.setSituation(perceived);
  CollisionGuardedRobot guarded(*robot, context);
  ASSERT_TRUE(context.stateValid(robot->jointPositions(), robot->gripperOpening()))
      << "the box must stand clear of the start, padding included";
  FlowController controller(guarded, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  EXPECT_FALSE(robot->truth().collided) << robot->truth().collision_a << " / " << robot->truth().collision_b;
  EXPECT_EQ(r.status, MachineStatus::TimedOut) << r.failure;  // nothing pours from an empty cup: t_max
  EXPECT_TRUE(r.tilt_limited);
  EXPECT_LT(r.tilt_limit, kSwing);
  EXPECT_GT(guarded.refusals(), 0);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);  // and it turned back
}

TEST(CollisionGuard, AFreeMotionRunsAsWithoutTheGuard) {
  const PourScene& s = pourScene("cup_wide");
  ASSERT_TRUE(s.ok) << s.message;
  auto plain = makeRobot(s, "rice", 0.0, 57);
  auto inner = makeRobot(s, "rice", 0.0, 57);
  PlannerContext context(s.model);
  context.setSituation(s.at_pour);
  CollisionGuardedRobot guarded(*inner, context);
  const Pose edge_in_tool = s.grasp.source_in_tool * tippingFrame(s.pour.source_edge);
  for (RobotInterface* robot : {static_cast<RobotInterface*>(plain.get()), static_cast<RobotInterface*>(&guarded)}) {
    robot->setPouringEdge(edge_in_tool);
    robot->commandPouring({0.2, Vec3(0.0, 0.0, 0.01)});
    for (int i = 0; i < 25; ++i) ASSERT_TRUE(robot->wait(0.02).ok);
  }
  EXPECT_EQ(guarded.refusals(), 0);
  EXPECT_EQ(plain->jointPositions(), inner->jointPositions());
  EXPECT_EQ(plain->pouringAngle(), inner->pouringAngle());
}

TEST(CollisionGuard, RefusesADescentIntoTheTableWithoutMoving) {
  const PourScene& s = pourScene("cup_wide");
  ASSERT_TRUE(s.ok) << s.message;
  auto inner = makeRobot(s, "rice", 0.0, 58);
  PlannerContext context(s.model);
  context.setSituation(s.at_pour);
  CollisionGuardedRobot guarded(*inner, context);
  guarded.setPouringEdge(s.grasp.source_in_tool * tippingFrame(s.pour.source_edge));
  guarded.commandPouring({0.0, Vec3(0.0, 0.0, -0.5)});  // 1 cm per control step straight down
  MotionResult last;
  int steps = 0;
  while ((last = guarded.wait(0.02)).ok && steps < 100) ++steps;
  ASSERT_FALSE(last.ok);
  EXPECT_EQ(last.reason, "blocked");
  EXPECT_FALSE(inner->truth().collided);
  const Eigen::VectorXd q = inner->jointPositions();
  EXPECT_FALSE(guarded.wait(0.02).ok);  // refused again, and nothing moved
  EXPECT_EQ(inner->jointPositions(), q);
  CollisionGuardOptions bad;
  bad.control_step = 0.0;
  EXPECT_THROW(CollisionGuardedRobot(*inner, context, bad), InvalidArgument);
  bad = {};
  bad.container_padding = -0.001;
  EXPECT_THROW(CollisionGuardedRobot(*inner, context, bad), InvalidArgument);
}

}  // namespace
}  // namespace decant
