#include "decant/model/model_error.hpp"
#include "decant/model/robot_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

using test::expectModelError;

/// A 2-joint arm with a capsule link, a plain cylinder, a gripper finger and a tool frame.
std::string urdf(const std::string& joint2_type = "revolute", const std::string& extra = "") {
  return R"(<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="upper">
    <collision name="capsule"><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
  </link>
  <link name="lower">
    <collision name="plain"><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>
  </link>
  <link name="finger"><collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type=")" + joint2_type + R"("><parent link="upper"/><child link="lower"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="lower"/><child link="finger"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.05" velocity="1" effort="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="lower"/><child link="tool"/><origin xyz="0 0 0.2"/></joint>
  )" + extra + R"(
</robot>)";
}

TEST(RobotModel, ParsesTreeChainAndCapsuleConvention) {
  const RobotModel robot = parseUrdf(urdf(), "tiny.urdf", "base", "tool");
  EXPECT_EQ(robot.name, "tiny");
  ASSERT_EQ(robot.links.size(), 5u);
  EXPECT_EQ(robot.links[0].name, "base");
  const LinkModel& upper = robot.links[static_cast<std::size_t>(robot.linkIndex("upper"))];
  ASSERT_EQ(upper.collision.size(), 1u);
  EXPECT_EQ(upper.collision[0].shape.type, Shape::Type::Capsule);
  EXPECT_DOUBLE_EQ(upper.collision[0].shape.radius(), 0.05);
  EXPECT_DOUBLE_EQ(upper.collision[0].shape.length(), 0.3);
  EXPECT_NEAR(upper.collision[0].origin.translation().z(), 0.15, 1e-15);
  const LinkModel& lower = robot.links[static_cast<std::size_t>(robot.linkIndex("lower"))];
  EXPECT_EQ(lower.collision[0].shape.type, Shape::Type::Cylinder);
  const auto arm = robot.armJoints();
  ASSERT_EQ(arm.size(), 2u);
  EXPECT_EQ(robot.joints[static_cast<std::size_t>(arm[0])].name, "j1");
  EXPECT_EQ(robot.joints[static_cast<std::size_t>(arm[1])].name, "j2");
  EXPECT_EQ(robot.chainJoints().size(), 3u);  // j1, j2, tool_joint
  // Parents precede children.
  for (const auto& joint : robot.joints) EXPECT_LT(joint.parent_link, joint.child_link);
}

TEST(RobotModel, ContinuousJointsHaveInfiniteLimits) {
  const RobotModel robot = parseUrdf(urdf("continuous"), "tiny.urdf", "base", "tool");
  const JointModel& j2 = robot.joints[static_cast<std::size_t>(robot.jointIndex("j2"))];
  EXPECT_EQ(j2.type, JointType::Continuous);
  EXPECT_TRUE(std::isinf(j2.lower) && j2.lower < 0);
  EXPECT_TRUE(std::isinf(j2.upper) && j2.upper > 0);
}

TEST(RobotModel, RefusesUnsupportedJointTypes) {
  for (const std::string type : {"floating", "planar"}) {
    expectModelError([&] { parseUrdf(urdf(type), "tiny.urdf", "base", "tool"); }, "joint 'j2'.type",
                     type + " joints are not supported");
  }
}

TEST(RobotModel, RefusesChainThatDoesNotReachTip) {
  expectModelError([] { parseUrdf(urdf(), "tiny.urdf", "lower", "upper"); }, "tip_link", "does not reach 'upper'",
                   false);
  expectModelError([] { parseUrdf(urdf(), "tiny.urdf", "base", "nowhere"); }, "tip_link", "no link named 'nowhere'",
                   false);
  expectModelError([] { parseUrdf(urdf(), "tiny.urdf", "nobase", "tool"); }, "base_link", "no link named 'nobase'",
                   false);
}

TEST(RobotModel, RefusesMeshesNegativeSizesAndNaN) {
  std::string text = urdf();
  const std::string box = R"(<box size="0.01 0.02 0.05"/>)";
  std::string mesh = text;
  mesh.replace(mesh.find(box), box.size(), R"(<mesh filename="finger.stl"/>)");
  expectModelError([&] { parseUrdf(mesh, "tiny.urdf", "base", "tool"); }, "link 'finger'.collision[0].geometry",
                   "mesh collision geometry is not supported");
  std::string negative = text;
  negative.replace(negative.find(box), box.size(), R"(<box size="0.01 -0.02 0.05"/>)");
  expectModelError([&] { parseUrdf(negative, "tiny.urdf", "base", "tool"); }, "link 'finger'", "must be positive");
  std::string nan = text;
  nan.replace(nan.find(R"(<origin xyz="0 0 0.3"/>)"), 23, R"(<origin xyz="0 nan 0.3"/>)");
  // urdfdom refuses the number itself; the error still points at the joint and its line.
  expectModelError([&] { parseUrdf(nan, "tiny.urdf", "base", "tool"); }, "joint 'j2'", "nan");
}

TEST(RobotModel, ReadsMassPropertiesAndEffortLimitsAndRefusesImpossibleInertias) {
  const std::string link = R"(<link name="upper">)";
  const auto withInertial = [&](const std::string& inertial) {
    std::string text = urdf();
    text.replace(text.find(link), link.size(), link + inertial);
    return text;
  };
  const RobotModel robot = parseUrdf(
      withInertial(R"(<inertial><origin xyz="0 0 0.15"/><mass value="2.5"/>
        <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.004"/></inertial>)"),
      "tiny.urdf", "base", "tool");
  const LinkModel& upper = robot.links[static_cast<std::size_t>(robot.linkIndex("upper"))];
  ASSERT_TRUE(upper.inertial.has_value());
  EXPECT_EQ(upper.inertial->mass, 2.5);
  EXPECT_NEAR(upper.inertial->origin.translation().z(), 0.15, 1e-12);
  EXPECT_EQ(upper.inertial->inertia(0, 1), 0.001);
  EXPECT_EQ(upper.inertial->inertia(1, 0), 0.001);
  EXPECT_FALSE(robot.links[static_cast<std::size_t>(robot.linkIndex("tool"))].inertial.has_value());
  EXPECT_EQ(robot.joints[static_cast<std::size_t>(robot.jointIndex("j1"))].max_effort, 1.0);
  // A massless link is a frame.
  EXPECT_FALSE(parseUrdf(withInertial(R"(<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>)"),
                         "tiny.urdf", "base", "tool")
                   .links[1]
                   .inertial.has_value());
  expectModelError([&] {
    parseUrdf(withInertial(R"(<inertial><mass value="1"/><inertia ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)"),
              "tiny.urdf", "base", "tool");
  }, "link 'upper'.inertial.inertia", "not positive semi-definite");
  expectModelError([&] {
    parseUrdf(withInertial(R"(<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.5"/></inertial>)"),
              "tiny.urdf", "base", "tool");
  }, "link 'upper'.inertial.inertia", "triangle inequality");
  expectModelError([&] {
    parseUrdf(withInertial(R"(<inertial><mass value="-1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>)"),
              "tiny.urdf", "base", "tool");
  }, "link 'upper'.inertial.mass", "must be finite and >= 0");
}

TEST(RobotModel, ReportsUrdfdomErrors) {
  const std::string duplicate = urdf("revolute", R"(<link name="tool"/>)");
  try {
    parseUrdf(duplicate, "dup.urdf", "base", "tool");
    FAIL() << "duplicate link accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.file(), "dup.urdf");
    EXPECT_NE(std::string(e.what()).find("invalid URDF"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tool"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseUrdf("<robot", "broken.urdf", "base", "tool"), ModelError);
}

TEST(RobotModel, DescriptionYamlAddsGripperAndAllowedPairs) {
  test::TempDir dir;
  dir.write("tiny.urdf", urdf());
  const std::string yaml = dir.write("tiny.yaml", R"(name: tiny
urdf: tiny.urdf
base_link: base
tip_link: tool
gripper:
  joint: finger_joint
  opening: [0.0, 0.1]
  joint_per_opening: 0.5
  finger_links: [finger]
allowed_pairs:
  - [base, finger]
)");
  const RobotModel robot = loadRobot(yaml);
  ASSERT_TRUE(robot.gripper);
  EXPECT_EQ(robot.gripper->joint, "finger_joint");
  EXPECT_DOUBLE_EQ(robot.gripper->max_opening, 0.1);
  ASSERT_EQ(robot.allowed_pairs.size(), 1u);
  EXPECT_EQ(robot.description_file, yaml);
  EXPECT_NE(robot.source_file.find("tiny.urdf"), std::string::npos);
}

TEST(RobotModel, DescriptionYamlErrorsNameFileLineAndField) {
  test::TempDir dir;
  dir.write("tiny.urdf", urdf());
  const std::string base = "name: tiny\nurdf: tiny.urdf\nbase_link: base\ntip_link: tool\n";
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", base + "gripper:\n  joint: j1\n  opening: [0, 0.1]\n")); },
                   "gripper.joint", "must be prismatic");
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", base + "colour: red\n")); }, "colour", "unknown field");
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", "name: tiny\nurdf: tiny.urdf\nbase_link: base\n")); },
                   "tip_link", "missing required field");
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", base + "allowed_pairs:\n  - [base, elbow]\n")); },
                   "allowed_pairs[0][1]", "no link named 'elbow'");
  expectModelError([&] { loadRobot(dir.write("other.yaml", base)); }, "name", "differs from the file name");
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", "name: tiny\nurdf: missing.urdf\nbase_link: b\ntip_link: t\n")); },
                   "urdf", "does not exist");
}

}  // namespace
}  // namespace decant
