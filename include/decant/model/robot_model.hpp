#pragma once
// A robot as data: links with primitive collision geometry, joints, the arm chain the planners
// move (base link to tool frame), the gripper and the extra allowed collision pairs. Loaded from a
// robot description (YAML naming a URDF) or from a bare URDF with base and tip given.

#include "decant/model/model_limits.hpp"
#include "decant/model/parametric_gripper.hpp"
#include "decant/model/shape.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// The joint types decant supports (URDF floating and planar joints are refused).
enum class JointType { Revolute, Continuous, Prismatic, Fixed };

/// A joint that copies another: value = multiplier * other + offset (URDF <mimic>).
struct MimicJoint {
  int joint = -1;          ///< Index of the joint copied.
  double multiplier = 1.0; ///< Gain.
  double offset = 0.0;     ///< Offset [rad or m].
};

/// One URDF joint; its child link moves by origin * motion(value) relative to the parent link.
struct JointModel {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Pose origin = Pose::Identity();  ///< Parent link frame to joint frame at zero value.
  Vec3 axis = Vec3::UnitZ();       ///< Unit axis in the joint frame.
  double lower = 0.0;              ///< Lower limit [rad or m]; -inf for continuous joints.
  double upper = 0.0;              ///< Upper limit [rad or m]; +inf for continuous joints.
  double max_velocity = 0.0;       ///< Velocity limit [rad/s or m/s], 0 when the URDF gives none.
  double max_effort = 0.0;         ///< Effort limit [N m or N] (URDF limit effort), 0 when the URDF gives none.
  std::optional<MimicJoint> mimic; ///< Set when this joint follows another.

  /// True for revolute, continuous and prismatic joints.
  bool movable() const { return type != JointType::Fixed; }
};

/// A link's mass properties (URDF <inertial>).
struct LinkInertial {
  double mass = 0.0;                                   ///< [kg], > 0.
  Pose origin = Pose::Identity();                      ///< Centre of mass frame in the link frame.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< About the centre of mass, in the origin's axes [kg m^2].
};

/// One URDF link with its collision geometry and mass properties (visual geometry is not kept).
struct LinkModel {
  std::string name;
  int parent_joint = -1;                 ///< -1 for the root link.
  std::vector<CollisionShape> collision; ///< In the link frame.
  std::optional<LinkInertial> inertial;  ///< When the URDF gives one (the physics simulator's defaults apply otherwise).
};

/// A parallel-jaw gripper driven by one joint: joint value = joint_per_opening * opening.
struct GripperModel {
  std::string joint;              ///< The driving (prismatic) joint; others follow by URDF mimic.
  double min_opening = 0.0;       ///< Smallest opening between the fingers [m].
  double max_opening = 0.0;       ///< Largest opening between the fingers [m].
  double joint_per_opening = 0.5; ///< Joint displacement per metre of opening.
  std::vector<std::string> finger_links; ///< Links that touch a grasped object.
  Vec3 approach_axis = Vec3::UnitX();     ///< Approach direction in the tool frame (unit; PR2 convention x).
  Vec3 opening_axis = Vec3::UnitY();      ///< Direction the fingers open along, tool frame (unit, orthogonal to approach).
  std::optional<ParametricGripper> parametric; ///< The sizes, when the gripper was generated (see parametric_gripper.hpp).
};

/// A complete robot: tree, arm chain, gripper and allowed pairs.
class RobotModel {
public:
  std::string name;                 ///< Robot name ("iiwa14").
  std::string source_file;          ///< The URDF file it was parsed from (or the source name given).
  std::string description_file;     ///< The robot description YAML, when loaded through one.
  std::string srdf_file;            ///< The SRDF its disabled collisions came from, when the description names one.
  std::vector<LinkModel> links;     ///< Parents precede children.
  std::vector<JointModel> joints;   ///< In URDF order of appearance along the tree.
  std::string base_link;            ///< First link of the arm chain.
  std::string tip_link;             ///< Tool frame: last link of the arm chain.
  std::optional<GripperModel> gripper;                          ///< When the robot has one.
  std::vector<std::pair<std::string, std::string>> allowed_pairs; ///< Extra always-allowed link pairs.
  /// The arm's own weight is carried by springs, not its motors (the PR2's counterbalance): the
  /// physics simulator then applies its links' gravity torques outside the effort limits. A payload
  /// is not counterbalanced. From the description's `counterbalanced: true`.
  bool counterbalanced = false;

  /// Index of the link with this name; throws InvalidArgument("link", ...) if there is none.
  int linkIndex(const std::string& link) const;
  /// Index of the joint with this name; throws InvalidArgument("joint", ...) if there is none.
  int jointIndex(const std::string& joint) const;
  /// Index of the link or -1.
  int findLink(const std::string& link) const;
  /// Index of the joint or -1.
  int findJoint(const std::string& joint) const;
  /// Joints from base_link to tip_link in order (fixed ones included).
  std::vector<int> chainJoints() const;
  /// The movable, non-mimic joints of the arm chain in order: the planners' degrees of freedom.
  std::vector<int> armJoints() const;
  /// The links of the hand a grasped container may touch: the finger links and the links they
  /// hang from (none without a gripper).
  std::vector<std::string> handLinks() const;
};

/// Parses a URDF file; base and tip name the arm chain. Throws ModelError naming the file and field.
RobotModel loadUrdf(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link);
/// Parses URDF text (source names it in messages); see loadUrdf.
RobotModel parseUrdf(const std::string& urdf_text, const std::string& source, const std::string& base_link,
                     const std::string& tip_link);
/// Loads a robot description YAML (see docs/model_formats.md "Robots"): URDF path relative to the
/// YAML, chain, gripper (from the URDF or generated by `gripper.parametric`), allowed pairs and an
/// optional SRDF's disabled collisions. The description's own values are held to `limits` (the gripper opening up to
/// limits.max_length, names, counts); the URDF is not (the collision worlds bound its geometry).
RobotModel loadRobot(const std::string& description_path, const ModelLimits& limits = {});

}  // namespace decant
