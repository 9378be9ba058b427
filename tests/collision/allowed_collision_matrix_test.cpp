// The allowed-collision matrix: symmetric pair logic and the robot defaults (adjacent links,
// looking through links without geometry, rigid groups, the description's allowed pairs).
#include "decant/collision/allowed_collision_matrix.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace decant {
namespace {

// base - link1 - link2 - link3 (no geometry) = hand (fixed) - fingers (prismatic), hand = tool (fixed).
// Also a bare "mount" above base (fixed) and a "camera" rigidly fixed to link1.
constexpr const char* kArmUrdf = R"(
<robot name="acm_arm">
  <link name="mount"/>
  <link name="base"><collision name="body"><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="link1"><collision name="column"><geometry><box size="0.1 0.1 0.4"/></geometry></collision></link>
  <link name="camera"><collision name="case"><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <link name="link2"><collision name="beam"><geometry><box size="0.4 0.06 0.06"/></geometry></collision></link>
  <link name="link3"/>
  <link name="hand"><collision name="palm"><geometry><box size="0.1 0.06 0.06"/></geometry></collision></link>
  <link name="finger_left"><collision name="pad"><geometry><box size="0.02 0.01 0.02"/></geometry></collision></link>
  <link name="finger_right"><collision name="pad"><geometry><box size="0.02 0.01 0.02"/></geometry></collision></link>
  <link name="tool_frame"/>
  <joint name="mount_joint" type="fixed"><parent link="mount"/><child link="base"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="camera_joint" type="fixed"><parent link="link1"/><child link="camera"/><origin xyz="0.1 0 0.3"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="hand_joint" type="fixed"><parent link="link3"/><child link="hand"/></joint>
  <joint name="finger_left_joint" type="prismatic"><parent link="hand"/><child link="finger_left"/>
    <origin xyz="0.12 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.05" effort="10" velocity="1"/></joint>
  <joint name="finger_right_joint" type="prismatic"><parent link="hand"/><child link="finger_right"/>
    <origin xyz="0.12 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.05" effort="10" velocity="1"/>
    <mimic joint="finger_left_joint"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="hand"/><child link="tool_frame"/><origin xyz="0.13 0 0"/></joint>
</robot>
)";

RobotModel armRobot() { return parseUrdf(kArmUrdf, "acm_arm.urdf", "base", "tool_frame"); }

TEST(AllowedCollisionMatrix, IsSymmetricAndRemovable) {
  AllowedCollisionMatrix acm;
  EXPECT_FALSE(acm.allowed("a", "b"));
  acm.setAllowed("b", "a");
  EXPECT_TRUE(acm.allowed("a", "b"));
  EXPECT_TRUE(acm.allowed("b", "a"));
  acm.setAllowed("a", "b");  // Once only.
  acm.setAllowed("c", "a");
  ASSERT_EQ(acm.pairs().size(), 2u);
  EXPECT_EQ(acm.pairs()[0], std::make_pair(std::string("a"), std::string("b")));
  EXPECT_EQ(acm.pairs()[1], std::make_pair(std::string("a"), std::string("c")));
  acm.setAllowed("a", "b", false);
  EXPECT_FALSE(acm.allowed("b", "a"));
  EXPECT_TRUE(acm.allowed("a", "c"));
  acm.setAllowed("c", "d");
  acm.removeBody("c");
  EXPECT_TRUE(acm.pairs().empty());
}

TEST(AllowedCollisionMatrix, RejectsEmptyNames) {
  AllowedCollisionMatrix acm;
  try {
    acm.setAllowed("", "b");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "a");
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

TEST(AllowedCollisionMatrix, RobotDefaultsAllowAdjacentLinks) {
  const AllowedCollisionMatrix acm = AllowedCollisionMatrix::robotDefaults(armRobot());
  EXPECT_TRUE(acm.allowed("base", "link1"));
  EXPECT_TRUE(acm.allowed("link1", "link2"));
  EXPECT_TRUE(acm.allowed("hand", "finger_left"));
  EXPECT_TRUE(acm.allowed("finger_right", "hand"));
  // Links two joints apart are checked.
  EXPECT_FALSE(acm.allowed("base", "link2"));
  EXPECT_FALSE(acm.allowed("link1", "finger_left"));
  EXPECT_FALSE(acm.allowed("finger_left", "finger_right"));  // Siblings, not in allowed_pairs here.
}

TEST(AllowedCollisionMatrix, RobotDefaultsLookThroughLinksWithoutGeometry) {
  const AllowedCollisionMatrix acm = AllowedCollisionMatrix::robotDefaults(armRobot());
  // link2 - link3 (no geometry) - hand: adjacent.
  EXPECT_TRUE(acm.allowed("link2", "hand"));
  // But not one further: link2 and the fingers stay checked.
  EXPECT_FALSE(acm.allowed("link2", "finger_left"));
  EXPECT_FALSE(acm.allowed("link1", "hand"));
}

TEST(AllowedCollisionMatrix, RobotDefaultsAllowRigidGroups) {
  const AllowedCollisionMatrix acm = AllowedCollisionMatrix::robotDefaults(armRobot());
  EXPECT_TRUE(acm.allowed("link3", "tool_frame"));   // link3 = hand = tool_frame.
  EXPECT_TRUE(acm.allowed("mount", "base"));
  EXPECT_TRUE(acm.allowed("link1", "camera"));
  // camera is rigid with link1, so link1's neighbours are not automatically its neighbours.
  EXPECT_FALSE(acm.allowed("camera", "base"));
  EXPECT_FALSE(acm.allowed("camera", "link2"));
}

TEST(AllowedCollisionMatrix, RobotDefaultsIncludeAllowedPairs) {
  RobotModel robot = armRobot();
  robot.allowed_pairs = {{"finger_left", "finger_right"}, {"camera", "link2"}};
  const AllowedCollisionMatrix acm = AllowedCollisionMatrix::robotDefaults(robot);
  EXPECT_TRUE(acm.allowed("finger_right", "finger_left"));
  EXPECT_TRUE(acm.allowed("link2", "camera"));
}

TEST(AllowedCollisionMatrix, RobotDefaultsRejectUnknownAllowedPairs) {
  RobotModel robot = armRobot();
  robot.allowed_pairs = {{"finger_left", "thumb"}};
  try {
    AllowedCollisionMatrix::robotDefaults(robot);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "robot.allowed_pairs");
    EXPECT_NE(std::string(e.what()).find("thumb"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace decant
