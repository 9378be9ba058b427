#include "decant/kinematics/kinematic_model.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/model_error.hpp"
#include "test_robots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace decant {
namespace {

using test::mixedArm;
using test::shippedRobot;

TEST(KinematicModel, ShippedRobotsHaveSixOrSevenJointArmsWithFiniteLimits) {
  for (const char* name : test::kShippedRobots) {
    SCOPED_TRACE(name);
    const KinematicModel model(shippedRobot(name));
    const int dof = std::string(name) == "ur5e" ? 6 : 7;
    EXPECT_EQ(model.dof(), dof);
    ASSERT_EQ(model.jointNames().size(), static_cast<std::size_t>(dof));
    EXPECT_EQ(model.robot().linkIndex(model.robot().tip_link), model.tipLink());
    EXPECT_EQ(model.robot().linkIndex(model.robot().base_link), model.baseLink());
    // The arm variables are the lead's RobotModel::armJoints(), in order.
    const std::vector<int> arm = model.robot().armJoints();
    ASSERT_EQ(arm.size(), static_cast<std::size_t>(dof));
    for (std::size_t i = 0; i < arm.size(); ++i)
      EXPECT_EQ(model.jointNames()[i], model.robot().joints[static_cast<std::size_t>(arm[i])].name);
    // Every link except the base has exactly one step, parents first.
    EXPECT_EQ(model.steps().size(), static_cast<std::size_t>(model.linkCount() - 1));
    std::vector<bool> evaluated(static_cast<std::size_t>(model.linkCount()), false);
    evaluated[static_cast<std::size_t>(model.baseLink())] = true;
    for (const KinematicStep& step : model.steps()) {
      ASSERT_GE(step.parent, 0);
      EXPECT_TRUE(evaluated[static_cast<std::size_t>(step.parent)]) << "parent of step for link " << step.link;
      EXPECT_FALSE(evaluated[static_cast<std::size_t>(step.link)]);
      evaluated[static_cast<std::size_t>(step.link)] = true;
    }
  }
}

TEST(KinematicModel, MidAndRandomConfigurationsRespectLimits) {
  const KinematicModel model(shippedRobot("iiwa14"));
  const Eigen::VectorXd mid = model.midConfiguration();
  EXPECT_TRUE(mid.isApprox(0.5 * (model.lowerLimits() + model.upperLimits())));
  RandomStream a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::VectorXd q = model.randomConfiguration(a);
    ASSERT_TRUE(model.withinLimits(q));
    ASSERT_EQ(q, model.randomConfiguration(b));  // the stream alone decides
  }
  Eigen::VectorXd outside = mid;
  outside[3] = model.upperLimits()[3] + 1e-3;
  EXPECT_FALSE(model.withinLimits(outside));
  EXPECT_TRUE(model.withinLimits(outside, 2e-3));
  EXPECT_FALSE(model.withinLimits(Eigen::VectorXd::Zero(6)));
}

TEST(KinematicModel, MixedArmSourcesOfEveryJoint) {
  const KinematicModel model(mixedArm());
  ASSERT_EQ(model.dof(), 6);
  EXPECT_EQ(model.jointNames(), (std::vector<std::string>{"yaw", "lift", "shoulder", "elbow", "wrist_pitch", "wrist_roll"}));
  EXPECT_TRUE(model.isContinuous(0));
  EXPECT_FALSE(model.isContinuous(1));
  EXPECT_TRUE(model.isContinuous(5));
  EXPECT_EQ(model.lowerLimits()[0], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(model.upperLimits()[5], std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(model.lowerLimits()[1], -0.1);
  EXPECT_DOUBLE_EQ(model.upperLimits()[1], 0.4);

  const Eigen::VectorXd mid = model.midConfiguration();
  EXPECT_EQ(mid[0], 0.0);
  EXPECT_EQ(mid[5], 0.0);
  EXPECT_DOUBLE_EQ(mid[1], 0.15);
  RandomStream random(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    ASSERT_TRUE(model.withinLimits(q));
    ASSERT_GE(q[0], -kPi);
    ASSERT_LT(q[0], kPi);
  }

  const RobotModel& robot = model.robot();
  auto stepOf = [&](const std::string& link) -> const KinematicStep& {
    for (const KinematicStep& step : model.steps())
      if (step.link == robot.linkIndex(link)) return step;
    throw std::runtime_error("no step for " + link);
  };
  EXPECT_EQ(stepOf("turret").source, JointSource::Arm);
  EXPECT_EQ(stepOf("turret").index, 0);
  EXPECT_EQ(stepOf("tool").source, JointSource::Fixed);
  EXPECT_EQ(stepOf("world").source, JointSource::Fixed);  // above the base, evaluated backwards
  EXPECT_EQ(stepOf("world").parent, robot.linkIndex("base"));
  EXPECT_EQ(stepOf("finger_left").source, JointSource::Gripper);
  EXPECT_DOUBLE_EQ(stepOf("finger_left").multiplier, 0.5);
  EXPECT_EQ(stepOf("finger_right").source, JointSource::Mimic);
  EXPECT_EQ(model.steps()[static_cast<std::size_t>(stepOf("finger_right").index)].link, robot.linkIndex("finger_left"));
  EXPECT_EQ(stepOf("camera").source, JointSource::Held);
  EXPECT_DOUBLE_EQ(stepOf("camera").offset, 0.2);  // 0 clamped into [0.2, 0.6]

  ASSERT_EQ(model.chainSteps().size(), 7u);
  EXPECT_EQ(model.steps()[static_cast<std::size_t>(model.chainSteps().back())].link, model.tipLink());
  EXPECT_DOUBLE_EQ(model.clampOpening(0.5), 0.1);
  EXPECT_DOUBLE_EQ(model.clampOpening(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(model.clampOpening(0.04), 0.04);
}

TEST(KinematicModel, RequireConfigurationNamesTheArgument) {
  const KinematicModel model(shippedRobot("iiwa14"));
  EXPECT_NO_THROW(model.requireConfiguration(model.midConfiguration(), "q"));
  try {
    model.requireConfiguration(Eigen::VectorXd::Zero(3), "start.q");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), "start.q");
    EXPECT_NE(std::string(error.what()).find("start.q"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("3 entries"), std::string::npos) << error.what();
  }
  Eigen::VectorXd q = model.midConfiguration();
  q[2] = std::nan("");
  EXPECT_THROW(model.requireConfiguration(q, "q"), InvalidArgument);
}

TEST(KinematicModel, RefusesATipOutsideTheBaseSubtree) {
  // The parser already refuses a chain that does not exist ...
  try {
    parseUrdf(test::kMixedArmUrdf, "mixed_arm.urdf", "base", "world");
    FAIL() << "expected ModelError";
  } catch (const ModelError& error) {
    EXPECT_EQ(error.field(), "tip_link");
  }
  // ... and so does KinematicModel for a RobotModel built (or edited) by hand.
  RobotModel robot = mixedArm();
  robot.tip_link = "world";  // above the base, not below it
  try {
    const KinematicModel model(robot);
    FAIL() << "expected ModelError";
  } catch (const ModelError& error) {
    EXPECT_EQ(error.field(), "tip_link");
    EXPECT_EQ(error.file(), "mixed_arm.urdf");
    EXPECT_NE(error.reason().find("world"), std::string::npos) << error.what();
  }
  robot.tip_link = "no_such_link";
  try {
    const KinematicModel model(robot);
    FAIL() << "expected ModelError";
  } catch (const ModelError& error) {
    EXPECT_EQ(error.field(), "tip_link");
  }
}

TEST(KinematicModel, RefusesABaseWithMovableAncestors) {
  // forearm hangs below shoulder and elbow: its ancestors move, so poses in its frame are not rigid.
  const RobotModel robot = parseUrdf(test::kMixedArmUrdf, "mixed_arm.urdf", "forearm", "tool");
  try {
    const KinematicModel model(robot);
    FAIL() << "expected ModelError";
  } catch (const ModelError& error) {
    EXPECT_EQ(error.field(), "base_link");
    EXPECT_EQ(error.file(), "mixed_arm.urdf");
    EXPECT_NE(error.reason().find("elbow"), std::string::npos) << error.what();
  }
  // A base whose ancestors are attached by fixed joints only is fine.
  EXPECT_NO_THROW(KinematicModel(parseUrdf(test::kMixedArmUrdf, "mixed_arm.urdf", "base", "tool")));
}

TEST(KinematicModel, RefusesAGripperJointOnTheChain) {
  RobotModel robot = mixedArm();
  robot.gripper->joint = "elbow";
  try {
    const KinematicModel model(robot);
    FAIL() << "expected ModelError";
  } catch (const ModelError& error) {
    EXPECT_EQ(error.field(), "gripper.joint");
  }
}

}  // namespace
}  // namespace decant
