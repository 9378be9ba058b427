#include "decant/model/parametric_gripper.hpp"

#include "decant/core/error.hpp"
#include "decant/model/robot_model.hpp"

#include <cmath>
#include <string>

namespace decant {

namespace {

/// Tolerance of the unit-length and orthogonality checks of the axes.
constexpr double kAxisTolerance = 1e-6;
/// Default palm extent along gripper x, in finger widths.
constexpr double kDefaultPalmWidths = 2.0;

/// A box collision shape `size` centred at `centre`, axis-aligned in `axes`, all in the link frame.
CollisionShape boxShape(const std::string& name, const Vec3& size, const Vec3& centre, const Eigen::Matrix3d& axes) {
  CollisionShape shape;
  shape.name = name;
  shape.shape = Shape::box(size.x(), size.y(), size.z());
  shape.origin = Pose::Identity();
  shape.origin.linear() = axes;
  shape.origin.translation() = centre;
  return shape;
}

}  // namespace

Vec3 ParametricGripper::palmSize() const {
  if (palm) return *palm;
  return Vec3(kDefaultPalmWidths * finger_width, stroke + 2.0 * finger_thickness, tool_offset - 0.5 * finger_length);
}

void attachParametricGripper(RobotModel& robot, const ParametricGripper& gripper, const Vec3& approach_axis,
                             const Vec3& opening_axis) {
  using Names = ParametricGripperNames;
  require(!robot.gripper.has_value(), "gripper", "robot '" + robot.name + "' already has a gripper");
  const int flange = robot.findLink(gripper.flange);
  require(flange >= 0, "gripper.flange", "robot '" + robot.name + "' has no link named '" + gripper.flange + "'");
  requirePositive(gripper.stroke, "gripper.stroke");
  requirePositive(gripper.finger_length, "gripper.finger_length");
  requirePositive(gripper.finger_width, "gripper.finger_width");
  requirePositive(gripper.finger_thickness, "gripper.finger_thickness");
  requirePositive(gripper.tool_offset, "gripper.tool_offset");
  requirePositive(gripper.finger_velocity, "gripper.finger_velocity");
  const Vec3 palm = gripper.palmSize();
  if (gripper.palm) {
    requirePositive(palm.x(), "gripper.palm[0]");
    requirePositive(palm.y(), "gripper.palm[1]");
    requirePositive(palm.z(), "gripper.palm[2]");
  } else {
    require(palm.z() > 0.0, "gripper.tool_offset", "must exceed finger_length / 2 when palm is not given");
  }
  // The tool frame lies between the finger pads: beyond the palm, not beyond the fingertips.
  require(gripper.tool_offset > palm.z() && gripper.tool_offset <= palm.z() + gripper.finger_length + 1e-12,
          "gripper.tool_offset",
          "must lie between the palm face (" + std::to_string(palm.z()) + " m) and the fingertips (" +
              std::to_string(palm.z() + gripper.finger_length) + " m)");
  require(approach_axis.allFinite() && std::abs(approach_axis.norm() - 1.0) < kAxisTolerance, "gripper.approach_axis",
          "must be a unit vector");
  require(opening_axis.allFinite() && std::abs(opening_axis.norm() - 1.0) < kAxisTolerance, "gripper.opening_axis",
          "must be a unit vector");
  require(std::abs(approach_axis.dot(opening_axis)) < kAxisTolerance, "gripper.opening_axis",
          "must be orthogonal to approach_axis");
  for (const char* link : {Names::palm, Names::finger_left, Names::finger_right, Names::tool_frame})
    require(robot.findLink(link) < 0, "gripper", "robot '" + robot.name + "' already has a link named '" + std::string(link) + "'");
  for (const char* joint : {Names::palm_joint, Names::finger_joint, Names::mimic_joint, Names::tool_joint})
    require(robot.findJoint(joint) < 0, "gripper", "robot '" + robot.name + "' already has a joint named '" + std::string(joint) + "'");

  // Gripper axes in the flange frame: columns x = opening × approach, y = opening, z = approach.
  Eigen::Matrix3d axes;
  axes.col(0) = opening_axis.cross(approach_axis);
  axes.col(1) = opening_axis;
  axes.col(2) = approach_axis;

  const auto addLink = [&](const std::string& name, int parent_joint, std::vector<CollisionShape> shapes) {
    LinkModel link;
    link.name = name;
    link.parent_joint = parent_joint;
    link.collision = std::move(shapes);
    robot.links.push_back(std::move(link));
    const int index = static_cast<int>(robot.links.size()) - 1;
    if (parent_joint >= 0) robot.joints[static_cast<std::size_t>(parent_joint)].child_link = index;
    return index;
  };
  const auto addJoint = [&](const std::string& name, JointType type, int parent, const Pose& origin) {
    JointModel joint;
    joint.name = name;
    joint.type = type;
    joint.parent_link = parent;
    joint.origin = origin;
    robot.joints.push_back(std::move(joint));
    return static_cast<int>(robot.joints.size()) - 1;
  };

  // Palm: the flange frame itself, the box from the flange face to depth palm.z() along approach.
  const int palm_joint = addJoint(Names::palm_joint, JointType::Fixed, flange, Pose::Identity());
  const int palm_link = addLink(Names::palm, palm_joint,
                                {boxShape("palm", palm, axes * Vec3(0.0, 0.0, 0.5 * palm.z()), axes)});

  // Fingers: joint frames at the palm face in gripper axes; each slides half the opening outwards
  // (inner faces touch at 0), the right one by mimic.
  Pose finger_origin = Pose::Identity();
  finger_origin.linear() = axes;
  finger_origin.translation() = palm.z() * approach_axis;
  const Vec3 finger_size(gripper.finger_width, gripper.finger_thickness, gripper.finger_length);
  const double half_stroke = 0.5 * gripper.stroke;
  const auto addFinger = [&](const char* joint_name, const char* link_name, double side) {
    const int joint = addJoint(joint_name, JointType::Prismatic, palm_link, finger_origin);
    JointModel& j = robot.joints[static_cast<std::size_t>(joint)];
    j.axis = Vec3(0.0, side, 0.0);
    j.lower = 0.0;
    j.upper = half_stroke;
    j.max_velocity = gripper.finger_velocity;
    addLink(link_name, joint,
            {boxShape("pad", finger_size, Vec3(0.0, side * 0.5 * gripper.finger_thickness, 0.5 * gripper.finger_length),
                      Eigen::Matrix3d::Identity())});
    return joint;
  };
  const int finger_joint = addFinger(Names::finger_joint, Names::finger_left, 1.0);
  const int mimic_joint = addFinger(Names::mimic_joint, Names::finger_right, -1.0);
  MimicJoint mimic;
  mimic.joint = finger_joint;
  robot.joints[static_cast<std::size_t>(mimic_joint)].mimic = mimic;

  // Tool frame: tool_offset along approach, oriented as the flange.
  Pose tool_origin = Pose::Identity();
  tool_origin.translation() = gripper.tool_offset * approach_axis;
  const int tool_joint = addJoint(Names::tool_joint, JointType::Fixed, palm_link, tool_origin);
  addLink(Names::tool_frame, tool_joint, {});

  GripperModel model;
  model.joint = Names::finger_joint;
  model.min_opening = 0.0;
  model.max_opening = gripper.stroke;
  model.joint_per_opening = 0.5;
  model.finger_links = {Names::finger_left, Names::finger_right};
  model.approach_axis = approach_axis;
  model.opening_axis = opening_axis;
  model.parametric = gripper;
  robot.gripper = model;
  robot.tip_link = Names::tool_frame;
  robot.allowed_pairs.emplace_back(gripper.flange, Names::palm);
  robot.allowed_pairs.emplace_back(Names::palm, Names::finger_left);
  robot.allowed_pairs.emplace_back(Names::palm, Names::finger_right);
  robot.allowed_pairs.emplace_back(Names::finger_left, Names::finger_right);
}

}  // namespace decant
