#pragma once
// Hand-built robots with known geometry for the validation tests, and an assertion on
// InvalidArgument's argument name.

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/robot_model.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace decant::test {

/// A named shape at a pose.
inline CollisionShape named(const std::string& name, const Shape& shape, const Pose& origin = Pose::Identity()) {
  CollisionShape s;
  s.name = name;
  s.shape = shape;
  s.origin = origin;
  return s;
}

/// A pose that is a pure translation.
inline Pose at(double x, double y, double z) {
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(x, y, z);
  return pose;
}

/// Appends a link and the joint that carries it; returns the link index.
inline int addLink(RobotModel& robot, const std::string& name, int parent, JointType type, const Pose& origin,
                   const Vec3& axis, double lower, double upper, std::vector<CollisionShape> shapes) {
  LinkModel link;
  link.name = name;
  link.collision = std::move(shapes);
  const int index = static_cast<int>(robot.links.size());
  if (parent >= 0) {
    JointModel joint;
    joint.name = name + "_joint";
    joint.type = type;
    joint.parent_link = parent;
    joint.child_link = index;
    joint.origin = origin;
    joint.axis = axis;
    joint.lower = lower;
    joint.upper = upper;
    joint.max_velocity = 1.0;
    link.parent_joint = static_cast<int>(robot.joints.size());
    robot.joints.push_back(joint);
  }
  robot.links.push_back(link);
  return index;
}

/// A bare "base" and a "carriage" sliding along world x (one prismatic joint, q in [-3, 3] m)
/// that carries `shapes`: the probe for shape-against-object tests.
inline std::shared_ptr<const KinematicModel> sliderRobot(std::vector<CollisionShape> shapes) {
  RobotModel robot;
  robot.name = "slider";
  robot.source_file = "slider (test)";
  const int base = addLink(robot, "base", -1, JointType::Fixed, Pose::Identity(), Vec3::UnitZ(), 0, 0, {});
  addLink(robot, "carriage", base, JointType::Prismatic, Pose::Identity(), Vec3::UnitX(), -3.0, 3.0,
          std::move(shapes));
  robot.base_link = "base";
  robot.tip_link = "carriage";
  return std::make_shared<const KinematicModel>(robot);
}

/// Geometry of the planar test arm.
inline constexpr double kArmLinkLength = 0.4;   ///< Both arm links [m].
inline constexpr double kArmLinkRadius = 0.03;  ///< Capsule radius of both arm links [m].
inline constexpr double kArmShoulder = 0.25;    ///< Height of joint 1 above the base [m].

/// A two-link arm: a base column (0.1 x 0.1 x 0.2 box, top at z = 0.2), "link1" turning about z at
/// height kArmShoulder, "link2" turning about y at the end of link1, and a bare "tool" at the end
/// of link2. Both links are capsules along their x axes. The tool frame starts at x = 0.8.
inline std::shared_ptr<const KinematicModel> armRobot() {
  RobotModel robot;
  robot.name = "arm";
  robot.source_file = "arm (test)";
  const Pose along_x = makePose(Vec3(0.5 * kArmLinkLength, 0, 0), Vec3(0, 0.5 * kPi, 0));
  const Shape capsule = Shape::capsule(kArmLinkRadius, kArmLinkLength - 2.0 * kArmLinkRadius);
  const int base = addLink(robot, "base", -1, JointType::Fixed, Pose::Identity(), Vec3::UnitZ(), 0, 0,
                           {named("column", Shape::box(0.1, 0.1, 0.2), at(0, 0, 0.1))});
  const int link1 = addLink(robot, "link1", base, JointType::Revolute, at(0, 0, kArmShoulder), Vec3::UnitZ(), -3.0,
                            3.0, {named("beam", capsule, along_x)});
  const int link2 = addLink(robot, "link2", link1, JointType::Revolute, at(kArmLinkLength, 0, 0), Vec3::UnitY(),
                            -3.0, 3.0, {named("beam", capsule, along_x)});
  addLink(robot, "tool", link2, JointType::Fixed, at(kArmLinkLength, 0, 0), Vec3::UnitZ(), 0, 0, {});
  robot.base_link = "base";
  robot.tip_link = "tool";
  return std::make_shared<const KinematicModel>(robot);
}

/// A one-entry configuration vector.
inline Eigen::VectorXd q1(double value) { return Eigen::VectorXd::Constant(1, value); }

/// A two-entry configuration vector.
inline Eigen::VectorXd q2(double a, double b) {
  Eigen::VectorXd q(2);
  q << a, b;
  return q;
}

/// Runs f, expecting an InvalidArgument naming `argument` (and its message saying so).
inline void expectInvalidArgument(const std::function<void()>& f, const std::string& argument) {
  try {
    f();
    ADD_FAILURE() << "expected InvalidArgument naming '" << argument << "'";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
    EXPECT_NE(std::string(e.what()).find("argument '" + argument + "'"), std::string::npos) << e.what();
  }
}

}  // namespace decant::test
