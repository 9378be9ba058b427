#pragma once
// The fixed part of a robot's kinematics (Pinocchio's Model): the whole link tree flattened for
// one forward pass, and the arm chain from base_link to tip_link whose movable joints are the
// planners' degrees of freedom. Immutable after construction and shared between threads; all
// per-query scratch lives in KinematicData. Poses are in the base_link frame.

#include "decant/core/pose.hpp"
#include "decant/core/random.hpp"
#include "decant/model/robot_model.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace decant {

/// Where a link's parent joint gets its value from during forward kinematics.
enum class JointSource { Fixed, Arm, Gripper, Mimic, Held };

/// One step of the flattened tree: child pose = parent pose * origin * motion(value).
struct KinematicStep {
  int link = -1;                 ///< Link index in RobotModel::links (the child).
  int parent = -1;               ///< Parent link index, -1 for the base link.
  JointType type = JointType::Fixed;
  Pose origin = Pose::Identity();
  Vec3 axis = Vec3::UnitZ();
  JointSource source = JointSource::Fixed;
  int index = -1;                ///< Arm variable index (Arm), or the followed step (Mimic).
  double multiplier = 1.0;       ///< Gripper: joint per opening; Mimic: multiplier.
  double offset = 0.0;           ///< Mimic offset; Held: the constant value (joints off the chain).
};

/// The robot's kinematic structure, built once from a RobotModel.
class KinematicModel {
public:
  /// Builds the tree and the chain; throws ModelError if base_link has movable ancestors or
  /// tip_link is not below base_link.
  explicit KinematicModel(RobotModel robot);

  /// The model it was built from.
  const RobotModel& robot() const noexcept { return robot_; }
  /// Number of arm degrees of freedom.
  int dof() const noexcept { return static_cast<int>(arm_joints_.size()); }
  /// Names of the arm joints in variable order.
  const std::vector<std::string>& jointNames() const noexcept { return joint_names_; }
  /// Lower joint limits (-inf for continuous joints).
  const Eigen::VectorXd& lowerLimits() const noexcept { return lower_; }
  /// Upper joint limits (+inf for continuous joints).
  const Eigen::VectorXd& upperLimits() const noexcept { return upper_; }
  /// True for continuous (unbounded) arm joints.
  bool isContinuous(int variable) const { return continuous_[static_cast<std::size_t>(variable)]; }
  /// Mid-limit configuration (0 for continuous joints): the TRAC-IK protocol's seed.
  Eigen::VectorXd midConfiguration() const;
  /// Uniform configuration within limits; continuous joints uniform in [-pi, pi).
  Eigen::VectorXd randomConfiguration(RandomStream& random) const;
  /// True when q has dof() finite entries within limits (+ tolerance).
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 0.0) const;
  /// Throws InvalidArgument naming `argument` unless q has dof() finite entries.
  void requireConfiguration(const Eigen::VectorXd& q, const char* argument) const;

  /// Number of links in the tree (including those not on the chain).
  int linkCount() const noexcept { return static_cast<int>(robot_.links.size()); }
  /// Link index of the chain's tip (tool frame).
  int tipLink() const noexcept { return tip_link_; }
  /// Link index of the chain's base.
  int baseLink() const noexcept { return base_link_; }
  /// Flattened tree in evaluation order (parents first), covering every link except the base.
  const std::vector<KinematicStep>& steps() const noexcept { return steps_; }
  /// Step indices from the base to the tip, in order.
  const std::vector<int>& chainSteps() const noexcept { return chain_steps_; }
  /// Clamped gripper opening range; [0, 0] without a gripper.
  double clampOpening(double opening) const;

private:
  RobotModel robot_;
  std::vector<int> arm_joints_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_;
  std::vector<bool> continuous_;
  std::vector<KinematicStep> steps_;
  std::vector<int> chain_steps_;
  int base_link_ = -1;
  int tip_link_ = -1;
};

}  // namespace decant
