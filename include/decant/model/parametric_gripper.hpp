#pragma once
// A parametric parallel-jaw gripper generated onto a flange link of an arm whose URDF has no hand:
// a palm box, two finger boxes on a prismatic driving joint and its mimic, and a tool frame
// between the finger pads. The generated links and joints are ordinary RobotModel links and
// joints, so the collision worlds, the kinematics and the simulator take them as they take a URDF's.

#include "decant/core/pose.hpp"

#include <optional>
#include <string>

namespace decant {

class RobotModel;

/// The sizes of a parametric gripper. Lengths in metres; "gripper axes" are x = opening × approach,
/// y = opening axis, z = approach axis, which is also the generated tool frame's orientation.
struct ParametricGripper {
  std::string flange;              ///< Link the palm is bolted to (the palm frame is the flange frame).
  double stroke = 0.10;            ///< Largest opening between the finger pads [m] (closed at 0).
  double finger_length = 0.05;     ///< Finger extent along the approach axis [m].
  double finger_width = 0.02;      ///< Finger extent along gripper x [m].
  double finger_thickness = 0.01;  ///< Finger extent along the opening axis [m].
  /// Palm box extents along gripper x, y, z [m]; default [2 finger_width, stroke + 2 finger_thickness,
  /// tool_offset - finger_length / 2] (the tool frame then sits at the middle of the pads).
  std::optional<Vec3> palm;
  double tool_offset = 0.10;       ///< Flange to tool frame along the approach axis [m].
  double finger_velocity = 0.1;    ///< Velocity limit of the finger joints [m/s].

  /// The palm extents, palm or its default.
  Vec3 palmSize() const;
};

/// Names of the links and joints a parametric gripper generates (fixed, so descriptions can refer
/// to them in allowed_pairs, SRDF files and as tip_link).
struct ParametricGripperNames {
  static constexpr const char* palm = "gripper_palm";                  ///< Palm link.
  static constexpr const char* finger_left = "gripper_finger_left";    ///< Finger on +opening side.
  static constexpr const char* finger_right = "gripper_finger_right";  ///< Finger on -opening side.
  static constexpr const char* tool_frame = "tool_frame";              ///< Tool frame link.
  static constexpr const char* palm_joint = "gripper_palm_joint";      ///< Fixed flange -> palm.
  static constexpr const char* finger_joint = "gripper_finger_joint";  ///< Prismatic, drives the left finger.
  static constexpr const char* mimic_joint = "gripper_finger_mimic_joint";  ///< Right finger, mimics the left.
  static constexpr const char* tool_joint = "tool_frame_joint";        ///< Fixed palm -> tool frame.
};

/// Adds the gripper's links, joints and allowed pairs (palm-flange, fingers-palm, finger-finger) to
/// robot, sets robot.gripper (approach and opening axes as given, unit and orthogonal, in the
/// flange frame) and robot.tip_link to the tool frame. Throws InvalidArgument naming the field
/// ("gripper.flange", "gripper.stroke", ...) for an unknown flange, non-positive or non-finite
/// sizes, a tool frame outside the finger pads, a robot that already has a gripper, or a
/// generated name already taken.
void attachParametricGripper(RobotModel& robot, const ParametricGripper& gripper, const Vec3& approach_axis,
                             const Vec3& opening_axis);

}  // namespace decant
