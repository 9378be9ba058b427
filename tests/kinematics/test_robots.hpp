#pragma once
// Shared fixtures of the kinematics tests: the shipped robots, KDL chains built independently from
// the same URDF files, and small URDF strings covering prismatic, continuous, held and mimic joints.

#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/robot_model.hpp"

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace decant::test {

/// The shipped robots every kinematics test runs on.
inline const char* const kShippedRobots[] = {"iiwa14", "pr2_left", "ur5e", "panda"};

/// Loads models/robots/NAME.yaml from the source tree.
inline RobotModel shippedRobot(const std::string& name) {
  return loadRobot(std::string(DECANT_TEST_MODEL_DIR) + "/robots/" + name + ".yaml");
}

/// The KDL chain base_link -> tip_link parsed by kdl_parser from URDF text.
inline KDL::Chain kdlChainFromString(const std::string& urdf, const std::string& base, const std::string& tip) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(urdf, tree)) throw std::runtime_error("kdl_parser could not parse the URDF");
  KDL::Chain chain;
  if (!tree.getChain(base, tip, chain)) throw std::runtime_error("KDL has no chain " + base + " -> " + tip);
  return chain;
}

/// A decant pose as a KDL frame.
inline KDL::Frame toKdlFrame(const Pose& pose) {
  KDL::Frame frame;
  for (int r = 0; r < 3; ++r) {
    frame.p(r) = pose.translation()[r];
    for (int c = 0; c < 3; ++c) frame.M(r, c) = pose.linear()(r, c);
  }
  return frame;
}

/// The KDL chain of a robot loaded from a file (robot.source_file is the URDF path). A generated
/// (parametric) gripper is not in the URDF: the chain then ends at its flange and the generated
/// fixed joints up to the tool frame are appended from the model.
inline KDL::Chain kdlChain(const RobotModel& robot) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(robot.source_file, tree))
    throw std::runtime_error("kdl_parser could not parse " + robot.source_file);
  const bool generated = robot.gripper && robot.gripper->parametric && robot.tip_link == ParametricGripperNames::tool_frame;
  const std::string urdf_tip = generated ? robot.gripper->parametric->flange : robot.tip_link;
  KDL::Chain chain;
  if (!tree.getChain(robot.base_link, urdf_tip, chain))
    throw std::runtime_error("KDL has no chain " + robot.base_link + " -> " + urdf_tip);
  if (!generated) return chain;
  std::vector<int> joints;
  for (int link = robot.linkIndex(robot.tip_link); robot.links[static_cast<std::size_t>(link)].name != urdf_tip;) {
    const int joint = robot.links[static_cast<std::size_t>(link)].parent_joint;
    joints.insert(joints.begin(), joint);
    link = robot.joints[static_cast<std::size_t>(joint)].parent_link;
  }
  for (const int j : joints) {
    const JointModel& joint = robot.joints[static_cast<std::size_t>(j)];
    chain.addSegment(KDL::Segment(robot.links[static_cast<std::size_t>(joint.child_link)].name,
                                  KDL::Joint(joint.name, KDL::Joint::None), toKdlFrame(joint.origin)));
  }
  return chain;
}

/// q as a KDL joint array.
inline KDL::JntArray toKdl(const Eigen::VectorXd& q) {
  KDL::JntArray out(static_cast<unsigned>(q.size()));
  out.data = q;
  return out;
}

/// A KDL frame as a decant pose.
inline Pose fromKdl(const KDL::Frame& frame) {
  Pose pose = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    pose.translation()[r] = frame.p(r);
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = frame.M(r, c);
  }
  return pose;
}

/// A six-joint test arm: a fixed mount above the base, a continuous yaw, a prismatic lift, three
/// revolute joints, a continuous wrist, a held off-chain joint with limits excluding 0, and a
/// two-finger gripper whose right finger mimics the left.
inline const char* const kMixedArmUrdf = R"(<?xml version="1.0"?>
<robot name="mixed_arm">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0 0 0.5"/>
  </joint>
  <link name="base"/>
  <joint name="yaw" type="continuous">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="turret"/>
  <joint name="lift" type="prismatic">
    <parent link="turret"/><child link="carriage"/>
    <origin xyz="0.05 0 0.2" rpy="0.2 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.4" effort="10" velocity="0.5"/>
  </joint>
  <link name="carriage"/>
  <joint name="shoulder" type="revolute">
    <parent link="carriage"/><child link="upper_arm"/>
    <origin xyz="0 0.05 0.1" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/>
  </joint>
  <link name="upper_arm"/>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.4 0 0" rpy="0 0.2 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <link name="forearm"/>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/><child link="wrist"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/><axis xyz="1 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/>
  </joint>
  <link name="wrist"/>
  <joint name="wrist_roll" type="continuous">
    <parent link="wrist"/><child link="hand"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="hand"/>
  <joint name="tool_joint" type="fixed">
    <parent link="hand"/><child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="hand"/><child link="finger_left"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="10" velocity="0.1"/>
  </joint>
  <link name="finger_left"/>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="hand"/><child link="finger_right"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" effort="10" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_right"/>
  <joint name="camera_pan" type="revolute">
    <parent link="turret"/><child link="camera"/>
    <origin xyz="0 0.1 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0.2" upper="0.6" effort="1" velocity="1"/>
  </joint>
  <link name="camera"/>
</robot>
)";

/// kMixedArmUrdf with the arm chain "base" -> "tool" and a gripper on finger_left_joint.
inline RobotModel mixedArm() {
  RobotModel robot = parseUrdf(kMixedArmUrdf, "mixed_arm.urdf", "base", "tool");
  GripperModel gripper;
  gripper.joint = "finger_left_joint";
  gripper.min_opening = 0.0;
  gripper.max_opening = 0.1;
  gripper.joint_per_opening = 0.5;
  gripper.finger_links = {"finger_left", "finger_right"};
  robot.gripper = gripper;
  return robot;
}

}  // namespace decant::test
