#pragma once
// Per-thread workspace for kinematic queries (Pinocchio's Data): sized once for a model so that
// forward kinematics and Jacobians allocate nothing.

#include "decant/kinematics/kinematic_model.hpp"

#include <Eigen/Core>

#include <vector>

namespace decant {

/// Scratch and outputs of forward kinematics for one thread.
struct KinematicData {
  /// Sizes every buffer for `model`.
  explicit KinematicData(const KinematicModel& model);

  std::vector<Pose> link_poses;      ///< Every link in the base frame, indexed like RobotModel::links.
  Pose tip_pose = Pose::Identity();  ///< Tool frame in the base frame.
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian; ///< Geometric Jacobian [v; w] of the tip, base frame.
  std::vector<Pose> chain_frames;    ///< Joint frames along the chain (scratch for the Jacobian).
};

/// Computes every link pose for arm configuration q and gripper opening (metres between fingers).
void forwardKinematics(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q,
                       double gripper_opening = 0.0);
/// Computes only the tip pose along the chain; returns data.tip_pose.
const Pose& tipPose(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q);
/// Computes the tip pose and the 6 x dof geometric Jacobian (linear rows first), base frame.
void tipJacobian(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q);

}  // namespace decant
