// Forward kinematics over the flattened tree and the geometric Jacobian of the chain tip.
// Every call works in the KinematicData buffers sized at construction; nothing is allocated.

#include "decant/kinematics/kinematic_data.hpp"

#include "decant/core/error.hpp"

#include <string>

namespace decant {

namespace {

/// The value of a movable step's joint: an arm variable, the gripper, a copy of another joint
/// (URDF <mimic>: multiplier * followed + offset) or a constant.
double jointValue(const KinematicModel& model, const KinematicStep& step, const Eigen::VectorXd& q, double opening) {
  switch (step.source) {
    case JointSource::Arm: return q[step.index];
    case JointSource::Gripper: return step.multiplier * opening;
    case JointSource::Held: return step.offset;
    case JointSource::Mimic:
      return step.multiplier * jointValue(model, model.steps()[static_cast<std::size_t>(step.index)], q, opening) +
             step.offset;
    case JointSource::Fixed: break;
  }
  return 0.0;
}

/// Parent-to-child transform of a step at joint value `value`: origin * motion(value).
void stepTransform(const KinematicStep& step, double value, Pose& out) {
  out = step.origin;
  switch (step.type) {
    case JointType::Revolute:
    case JointType::Continuous:
      out.linear() = step.origin.linear() * Eigen::AngleAxisd(value, step.axis).toRotationMatrix();
      break;
    case JointType::Prismatic: out.translation() += step.origin.linear() * (value * step.axis); break;
    case JointType::Fixed: break;
  }
}

/// The arm variable a chain step moves and the rate at which it does (1 for an arm joint, the
/// product of multipliers for a mimic of one); false for steps no arm variable drives.
bool drivingVariable(const KinematicModel& model, const KinematicStep& step, int& variable, double& gain) {
  gain = 1.0;
  const KinematicStep* current = &step;
  while (current->source == JointSource::Mimic) {
    gain *= current->multiplier;
    current = &model.steps()[static_cast<std::size_t>(current->index)];
  }
  variable = current->index;
  return current->source == JointSource::Arm;
}

void requireSize(const KinematicModel& model, const KinematicData& data, const Eigen::VectorXd& q) {
  if (q.size() != model.dof())
    throw InvalidArgument("q", "has " + std::to_string(q.size()) + " entries, the chain has " +
                                   std::to_string(model.dof()) + " degrees of freedom");
  if (data.link_poses.size() != static_cast<std::size_t>(model.linkCount()) ||
      data.chain_frames.size() != model.chainSteps().size() || data.jacobian.cols() != model.dof())
    throw InvalidArgument("data", "was sized for a different kinematic model");
}

/// Chain poses from the base to the tip; fills data.chain_frames (joint frames) and data.tip_pose.
void chainPass(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q) {
  const double opening = model.clampOpening(0.0);
  const std::vector<int>& chain = model.chainSteps();
  Pose pose = Pose::Identity();
  Pose motion;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const KinematicStep& step = model.steps()[static_cast<std::size_t>(chain[i])];
    data.chain_frames[i] = pose * step.origin;
    stepTransform(step, step.type == JointType::Fixed ? 0.0 : jointValue(model, step, q, opening), motion);
    pose = pose * motion;
    data.link_poses[static_cast<std::size_t>(step.link)] = pose;
  }
  data.link_poses[static_cast<std::size_t>(model.baseLink())] = Pose::Identity();
  data.tip_pose = pose;
}

}  // namespace

KinematicData::KinematicData(const KinematicModel& model)
    : link_poses(static_cast<std::size_t>(model.linkCount()), Pose::Identity()),
      jacobian(Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model.dof())),
      chain_frames(model.chainSteps().size(), Pose::Identity()) {}

void forwardKinematics(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q,
                       double gripper_opening) {
  requireSize(model, data, q);
  const double opening = model.clampOpening(gripper_opening);
  data.link_poses[static_cast<std::size_t>(model.baseLink())] = Pose::Identity();
  Pose motion;
  for (const KinematicStep& step : model.steps()) {
    stepTransform(step, step.type == JointType::Fixed ? 0.0 : jointValue(model, step, q, opening), motion);
    data.link_poses[static_cast<std::size_t>(step.link)] = data.link_poses[static_cast<std::size_t>(step.parent)] * motion;
  }
  data.tip_pose = data.link_poses[static_cast<std::size_t>(model.tipLink())];
}

const Pose& tipPose(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q) {
  requireSize(model, data, q);
  chainPass(model, data, q);
  return data.tip_pose;
}

void tipJacobian(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q) {
  requireSize(model, data, q);
  chainPass(model, data, q);
  data.jacobian.setZero();
  const Vec3 tip = data.tip_pose.translation();
  const std::vector<int>& chain = model.chainSteps();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const KinematicStep& step = model.steps()[static_cast<std::size_t>(chain[i])];
    int variable = -1;
    double gain = 1.0;
    if (step.type == JointType::Fixed || !drivingVariable(model, step, variable, gain)) continue;
    const Vec3 axis = data.chain_frames[i].linear() * step.axis;
    if (step.type == JointType::Prismatic) {
      data.jacobian.col(variable).head<3>() += gain * axis;
    } else {
      // Revolute column [w x (p_tip - p_joint); w]; the joint axis passes through the joint frame's origin.
      data.jacobian.col(variable).head<3>() += gain * axis.cross(tip - data.chain_frames[i].translation());
      data.jacobian.col(variable).tail<3>() += gain * axis;
    }
  }
}

}  // namespace decant
