#include "decant/model/parametric_gripper.hpp"

#include "decant/core/error.hpp"
#include "decant/model/model_error.hpp"
#include "decant/model/robot_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace decant {
namespace {

using test::expectModelError;
using Names = ParametricGripperNames;

/// A 2-joint arm without a hand: base -> upper -> flange.
const char* const kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <link name="flange"/>
  <link name="side"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="flange"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="side_joint" type="fixed"><parent link="base"/><child link="side"/><origin xyz="0.5 0 0"/></joint>
</robot>)";

const char* const kHeader = "name: arm\nurdf: arm.urdf\nbase_link: base\n";

const char* const kGripper = R"(gripper:
  parametric:
    flange: flange
    stroke: 0.08
    finger_length: 0.05
    finger_width: 0.02
    finger_thickness: 0.01
    palm: [0.06, 0.12, 0.04]
    tool_offset: 0.065
)";

const LinkModel& link(const RobotModel& robot, const std::string& name) {
  return robot.links[static_cast<std::size_t>(robot.linkIndex(name))];
}
const JointModel& joint(const RobotModel& robot, const std::string& name) {
  return robot.joints[static_cast<std::size_t>(robot.jointIndex(name))];
}

bool hasPair(const RobotModel& robot, const std::string& a, const std::string& b) {
  return std::any_of(robot.allowed_pairs.begin(), robot.allowed_pairs.end(), [&](const auto& p) {
    return (p.first == a && p.second == b) || (p.first == b && p.second == a);
  });
}

TEST(ParametricGripper, GeneratesPalmFingersMimicAndToolFrame) {
  test::TempDir dir;
  dir.write("arm.urdf", kArm);
  const RobotModel robot = loadRobot(dir.write("arm.yaml", std::string(kHeader) + kGripper));
  EXPECT_EQ(robot.tip_link, Names::tool_frame);
  ASSERT_TRUE(robot.gripper);
  EXPECT_EQ(robot.gripper->joint, Names::finger_joint);
  EXPECT_DOUBLE_EQ(robot.gripper->min_opening, 0.0);
  EXPECT_DOUBLE_EQ(robot.gripper->max_opening, 0.08);
  EXPECT_DOUBLE_EQ(robot.gripper->joint_per_opening, 0.5);
  EXPECT_EQ(robot.gripper->finger_links, (std::vector<std::string>{Names::finger_left, Names::finger_right}));
  EXPECT_TRUE(robot.gripper->approach_axis.isApprox(Vec3::UnitZ()));
  EXPECT_TRUE(robot.gripper->opening_axis.isApprox(Vec3::UnitY()));
  ASSERT_TRUE(robot.gripper->parametric);
  EXPECT_EQ(robot.gripper->parametric->flange, "flange");

  // Palm on the flange, box from the flange face to 0.04 m.
  const JointModel& palm_joint = joint(robot, Names::palm_joint);
  EXPECT_EQ(palm_joint.type, JointType::Fixed);
  EXPECT_EQ(robot.links[static_cast<std::size_t>(palm_joint.parent_link)].name, "flange");
  const LinkModel& palm = link(robot, Names::palm);
  ASSERT_EQ(palm.collision.size(), 1u);
  EXPECT_EQ(palm.collision[0].shape.type, Shape::Type::Box);
  EXPECT_NEAR(palm.collision[0].origin.translation().z(), 0.02, 1e-15);

  // The driving finger joint and its mimic, each half the stroke.
  const JointModel& drive = joint(robot, Names::finger_joint);
  EXPECT_EQ(drive.type, JointType::Prismatic);
  EXPECT_DOUBLE_EQ(drive.upper, 0.04);
  EXPECT_FALSE(drive.mimic);
  EXPECT_TRUE(drive.origin.translation().isApprox(Vec3(0, 0, 0.04)));
  const JointModel& mimic = joint(robot, Names::mimic_joint);
  ASSERT_TRUE(mimic.mimic);
  EXPECT_EQ(mimic.mimic->joint, robot.jointIndex(Names::finger_joint));
  EXPECT_DOUBLE_EQ(mimic.mimic->multiplier, 1.0);
  EXPECT_TRUE((drive.origin.linear() * drive.axis).isApprox(Vec3::UnitY()));
  EXPECT_TRUE((mimic.origin.linear() * mimic.axis).isApprox(-Vec3::UnitY()));
  for (const char* finger : {Names::finger_left, Names::finger_right}) {
    const LinkModel& f = link(robot, finger);
    ASSERT_EQ(f.collision.size(), 1u) << finger;
    EXPECT_EQ(f.collision[0].shape.type, Shape::Type::Box);
  }
  // Inner faces touch when closed: the left pad spans [0, thickness] along the opening axis.
  EXPECT_NEAR(link(robot, Names::finger_left).collision[0].origin.translation().y(), 0.005, 1e-15);
  EXPECT_NEAR(link(robot, Names::finger_right).collision[0].origin.translation().y(), -0.005, 1e-15);

  // The tool frame at tool_offset along the approach axis, the arm chain ending there.
  EXPECT_TRUE(joint(robot, Names::tool_joint).origin.translation().isApprox(Vec3(0, 0, 0.065)));
  EXPECT_EQ(robot.armJoints().size(), 2u);
  EXPECT_TRUE(hasPair(robot, "flange", Names::palm));
  EXPECT_TRUE(hasPair(robot, Names::palm, Names::finger_left));
  EXPECT_TRUE(hasPair(robot, Names::palm, Names::finger_right));
  EXPECT_TRUE(hasPair(robot, Names::finger_left, Names::finger_right));
  const auto hand = robot.handLinks();
  EXPECT_NE(std::find(hand.begin(), hand.end(), Names::palm), hand.end());
}

TEST(ParametricGripper, DefaultPalmPutsTheToolFrameMidPad) {
  ParametricGripper gripper;
  gripper.stroke = 0.1;
  gripper.finger_length = 0.05;
  gripper.finger_width = 0.02;
  gripper.finger_thickness = 0.01;
  gripper.tool_offset = 0.105;
  EXPECT_TRUE(gripper.palmSize().isApprox(Vec3(0.04, 0.12, 0.08)));
}

TEST(ParametricGripper, OtherAxesTurnTheGripper) {
  test::TempDir dir;
  dir.write("arm.urdf", kArm);
  const RobotModel robot = loadRobot(dir.write(
      "arm.yaml", std::string(kHeader) + "tip_link: tool_frame\n" + kGripper + "  approach_axis: [1, 0, 0]\n  opening_axis: [0, 0, 1]\n"));
  EXPECT_TRUE(joint(robot, Names::tool_joint).origin.translation().isApprox(Vec3(0.065, 0, 0)));
  const JointModel& drive = joint(robot, Names::finger_joint);
  EXPECT_TRUE((drive.origin.linear() * drive.axis).isApprox(Vec3::UnitZ()));
  EXPECT_TRUE(robot.gripper->approach_axis.isApprox(Vec3::UnitX()));
}

TEST(ParametricGripper, RefusalsNameFileLineAndField) {
  test::TempDir dir;
  dir.write("arm.urdf", kArm);
  const std::string header = kHeader;
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = kGripper;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return header + text.replace(at, from.size(), to);
  };
  const auto load = [&](const std::string& text) { return [&dir, text] { loadRobot(dir.write("arm.yaml", text)); }; };
  expectModelError(load(with("flange: flange", "flange: wrist")), "gripper.parametric.flange", "no link named 'wrist'");
  std::string upper_base = with("flange: flange", "flange: side");
  upper_base.replace(upper_base.find("base_link: base"), 15, "base_link: upper");
  expectModelError(load(upper_base), "gripper.parametric.flange", "is not below base_link");
  expectModelError(load(with("stroke: 0.08", "stroke: 0")), "gripper.parametric.stroke", "");
  expectModelError(load(with("finger_width: 0.02", "finger_width: -0.02")), "gripper.parametric.finger_width", "");
  expectModelError(load(with("palm: [0.06, 0.12, 0.04]", "palm: [0.06, 0, 0.04]")), "gripper.parametric.palm[1]", "");
  expectModelError(load(with("tool_offset: 0.065", "tool_offset: 0.2")), "gripper.parametric.tool_offset",
                   "between the palm face");
  expectModelError(load(with("tool_offset: 0.065", "tool_offset: 0.03")), "gripper.parametric.tool_offset",
                   "between the palm face");
  expectModelError(load(with("    stroke: 0.08\n", "")), "gripper.parametric.stroke", "missing");
  expectModelError(load(with("    palm: [0.06, 0.12, 0.04]\n", "    colour: red\n")), "gripper.parametric.colour",
                   "unknown field");
  expectModelError(load(std::string(kHeader) + kGripper + "  joint: j2\n"), "gripper.joint", "not both");
  expectModelError(load(std::string(kHeader) + kGripper + "  opening: [0, 0.1]\n"), "gripper.opening", "not both");
  expectModelError(load(std::string(kHeader) + "tip_link: flange\n" + kGripper), "tip_link", "tool frame");
  expectModelError(load(std::string(kHeader) + kGripper + "  approach_axis: [0, 1, 0]\n"), "gripper",
                   "not orthogonal");
  // Without a parametric gripper tip_link stays required.
  expectModelError(load(kHeader), "tip_link", "missing required field");
}

TEST(ParametricGripper, AttachRefusesMisuseNamingTheArgument) {
  RobotModel robot = parseUrdf(kArm, "arm.urdf", "base", "flange");
  ParametricGripper gripper;
  gripper.flange = "nowhere";
  try {
    attachParametricGripper(robot, gripper, Vec3::UnitZ(), Vec3::UnitY());
    FAIL() << "unknown flange accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "gripper.flange");
  }
  gripper.flange = "flange";
  gripper.finger_length = 0.0;
  EXPECT_THROW(attachParametricGripper(robot, gripper, Vec3::UnitZ(), Vec3::UnitY()), InvalidArgument);
  gripper.finger_length = 0.05;
  EXPECT_THROW(attachParametricGripper(robot, gripper, Vec3::UnitZ(), Vec3::UnitZ()), InvalidArgument);
  attachParametricGripper(robot, gripper, Vec3::UnitZ(), Vec3::UnitY());
  try {
    attachParametricGripper(robot, gripper, Vec3::UnitZ(), Vec3::UnitY());
    FAIL() << "second gripper accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "gripper");
    EXPECT_NE(std::string(e.what()).find("already has a gripper"), std::string::npos);
  }
}

TEST(ParametricGripper, UrdfNamesTakenAreRefused) {
  test::TempDir dir;
  std::string arm = kArm;
  arm.replace(arm.find("<link name=\"side\"/>"), 19, "<link name=\"gripper_palm\"/>");
  arm.replace(arm.find("<child link=\"side\"/>"), 20, "<child link=\"gripper_palm\"/>");
  dir.write("arm.urdf", arm);
  expectModelError([&] { loadRobot(dir.write("arm.yaml", std::string(kHeader) + kGripper)); }, "gripper.parametric",
                   "already has a link named 'gripper_palm'");
}

}  // namespace
}  // namespace decant
