#include "decant/kinematics/kinematic_model.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/model_error.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <utility>

namespace decant {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Index of the named link, or a ModelError naming `field` in the robot's source file.
int requireLink(const RobotModel& robot, const std::string& name, const char* field) {
  const int link = robot.findLink(name);
  if (link < 0) throw ModelError(robot.source_file, 0, field, "no link named '" + name + "'");
  return link;
}

/// The joint whose child is `link` (-1 for the root), checked against the joint table.
int parentJoint(const RobotModel& robot, int link) {
  const LinkModel& model = robot.links[static_cast<std::size_t>(link)];
  if (model.parent_joint >= static_cast<int>(robot.joints.size()))
    throw ModelError(robot.source_file, 0, "links", "link '" + model.name + "' names a parent joint that does not exist");
  return model.parent_joint;
}

/// The field path of a joint in messages: "joints[NAME]".
std::string jointField(const JointModel& joint, const char* member = nullptr) {
  std::string field = "joints[" + joint.name + "]";
  if (member != nullptr) field += std::string(".") + member;
  return field;
}

}  // namespace

KinematicModel::KinematicModel(RobotModel robot) : robot_(std::move(robot)) {
  const RobotModel& r = robot_;
  base_link_ = requireLink(r, r.base_link, "base_link");
  tip_link_ = requireLink(r, r.tip_link, "tip_link");

  // Links above base_link are reached by inverting their joints, which is only constant when
  // every joint between the root and base_link is fixed (docs/model_formats.md, "Robots").
  for (int link = base_link_; parentJoint(r, link) >= 0;) {
    const JointModel& joint = r.joints[static_cast<std::size_t>(parentJoint(r, link))];
    if (joint.movable())
      throw ModelError(r.source_file, 0, "base_link",
                       "'" + r.base_link + "' has a movable ancestor joint '" + joint.name +
                           "'; links above the base must be connected by fixed joints only");
    link = joint.parent_link;
  }

  // The chain: the joints from tip_link up to base_link, reversed into base-to-tip order.
  std::vector<int> chain_joints;
  for (int link = tip_link_; link != base_link_;) {
    const int joint = parentJoint(r, link);
    if (joint < 0)
      throw ModelError(r.source_file, 0, "tip_link",
                       "'" + r.tip_link + "' is not a descendant of base link '" + r.base_link + "'");
    chain_joints.push_back(joint);
    link = r.joints[static_cast<std::size_t>(joint)].parent_link;
  }
  std::reverse(chain_joints.begin(), chain_joints.end());
  std::vector<int> variable_of_joint(r.joints.size(), -1);

  int gripper_joint = -1;
  if (r.gripper) {
    gripper_joint = r.findJoint(r.gripper->joint);
    if (gripper_joint < 0)
      throw ModelError(r.source_file, 0, "gripper.joint", "no joint named '" + r.gripper->joint + "'");
    if (!r.joints[static_cast<std::size_t>(gripper_joint)].movable())
      throw ModelError(r.source_file, 0, "gripper.joint", "joint '" + r.gripper->joint + "' is fixed");
    if (std::find(chain_joints.begin(), chain_joints.end(), gripper_joint) != chain_joints.end())
      throw ModelError(r.source_file, 0, "gripper.joint",
                       "joint '" + r.gripper->joint + "' lies on the arm chain from base_link to tip_link");
  }

  // Arm variables: the movable, non-mimic chain joints in chain order.
  for (int j : chain_joints) {
    const JointModel& joint = r.joints[static_cast<std::size_t>(j)];
    if (!joint.movable() || joint.mimic) continue;
    variable_of_joint[static_cast<std::size_t>(j)] = static_cast<int>(arm_joints_.size());
    arm_joints_.push_back(j);
  }
  const auto dof = static_cast<Eigen::Index>(arm_joints_.size());
  lower_.resize(dof);
  upper_.resize(dof);
  continuous_.assign(arm_joints_.size(), false);
  for (Eigen::Index i = 0; i < dof; ++i) {
    const JointModel& joint = r.joints[static_cast<std::size_t>(arm_joints_[static_cast<std::size_t>(i)])];
    joint_names_.push_back(joint.name);
    if (joint.type == JointType::Continuous) {
      continuous_[static_cast<std::size_t>(i)] = true;
      lower_[i] = -kInfinity;
      upper_[i] = kInfinity;
      continue;
    }
    if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) || joint.lower > joint.upper)
      throw ModelError(r.source_file, 0, jointField(joint, "limit"),
                       "needs finite limits with lower <= upper for a " +
                           std::string(joint.type == JointType::Prismatic ? "prismatic" : "revolute") + " arm joint");
    lower_[i] = joint.lower;
    upper_[i] = joint.upper;
  }

  // Flatten the tree breadth-first from the base, treating it as undirected: joints below a
  // visited link are evaluated forwards, the fixed joints above the base backwards (inverted).
  std::vector<std::vector<int>> child_joints(r.links.size());
  for (std::size_t j = 0; j < r.joints.size(); ++j) {
    const JointModel& joint = r.joints[j];
    if (joint.parent_link < 0 || joint.parent_link >= linkCount() || joint.child_link < 0 ||
        joint.child_link >= linkCount())
      throw ModelError(r.source_file, 0, jointField(joint), "parent or child link index out of range");
    child_joints[static_cast<std::size_t>(joint.parent_link)].push_back(static_cast<int>(j));
  }
  std::vector<int> step_of_link(r.links.size(), -1);
  std::vector<int> step_of_joint(r.joints.size(), -1);
  std::vector<bool> visited(r.links.size(), false);
  std::deque<int> queue{base_link_};
  visited[static_cast<std::size_t>(base_link_)] = true;
  while (!queue.empty()) {
    const int link = queue.front();
    queue.pop_front();
    const int up = parentJoint(r, link);
    if (up >= 0) {
      const JointModel& joint = r.joints[static_cast<std::size_t>(up)];
      if (!visited[static_cast<std::size_t>(joint.parent_link)]) {
        KinematicStep step;  // a fixed joint above the base, evaluated from child to parent
        step.link = joint.parent_link;
        step.parent = link;
        step.origin = joint.origin.inverse();
        step_of_link[static_cast<std::size_t>(step.link)] = static_cast<int>(steps_.size());
        steps_.push_back(step);
        visited[static_cast<std::size_t>(step.link)] = true;
        queue.push_back(step.link);
      }
    }
    for (int j : child_joints[static_cast<std::size_t>(link)]) {
      const JointModel& joint = r.joints[static_cast<std::size_t>(j)];
      if (visited[static_cast<std::size_t>(joint.child_link)]) continue;
      KinematicStep step;
      step.link = joint.child_link;
      step.parent = link;
      step.type = joint.type;
      step.origin = joint.origin;
      step.axis = joint.axis.normalized();
      if (!joint.movable()) {
        step.source = JointSource::Fixed;
      } else if (joint.mimic) {
        step.source = JointSource::Mimic;  // index resolved below, once every step exists
        step.multiplier = joint.mimic->multiplier;
        step.offset = joint.mimic->offset;
      } else if (j == gripper_joint) {
        step.source = JointSource::Gripper;
        step.multiplier = r.gripper->joint_per_opening;
      } else if (variable_of_joint[static_cast<std::size_t>(j)] >= 0) {
        step.source = JointSource::Arm;
        step.index = variable_of_joint[static_cast<std::size_t>(j)];
      } else {
        // Off the chain and driven by nothing: held at zero, clamped into its limits.
        step.source = JointSource::Held;
        step.offset = joint.type == JointType::Continuous ? 0.0 : std::clamp(0.0, joint.lower, joint.upper);
      }
      step_of_link[static_cast<std::size_t>(step.link)] = static_cast<int>(steps_.size());
      step_of_joint[static_cast<std::size_t>(j)] = static_cast<int>(steps_.size());
      steps_.push_back(step);
      visited[static_cast<std::size_t>(step.link)] = true;
      queue.push_back(step.link);
    }
  }

  // Mimic joints point at the step of the joint they copy; refuse dangling references and cycles.
  for (std::size_t j = 0; j < r.joints.size(); ++j) {
    const JointModel& joint = r.joints[j];
    const int step = step_of_joint[j];
    if (step < 0 || steps_[static_cast<std::size_t>(step)].source != JointSource::Mimic) continue;
    const int followed = joint.mimic->joint;
    if (followed < 0 || followed >= static_cast<int>(r.joints.size()) ||
        step_of_joint[static_cast<std::size_t>(followed)] < 0 || !r.joints[static_cast<std::size_t>(followed)].movable())
      throw ModelError(r.source_file, 0, jointField(joint, "mimic"), "must copy a movable joint below the base link");
    steps_[static_cast<std::size_t>(step)].index = step_of_joint[static_cast<std::size_t>(followed)];
  }
  for (const KinematicStep& start : steps_) {
    const KinematicStep* step = &start;
    for (std::size_t hops = 0; step->source == JointSource::Mimic; ++hops) {
      if (hops > steps_.size())
        throw ModelError(r.source_file, 0, "joints", "mimic joints form a cycle");
      step = &steps_[static_cast<std::size_t>(step->index)];
    }
  }

  for (int j : chain_joints) chain_steps_.push_back(step_of_joint[static_cast<std::size_t>(j)]);
}

Eigen::VectorXd KinematicModel::midConfiguration() const {
  Eigen::VectorXd q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = isContinuous(i) ? 0.0 : 0.5 * (lower_[i] + upper_[i]);
  return q;
}

Eigen::VectorXd KinematicModel::randomConfiguration(RandomStream& random) const {
  Eigen::VectorXd q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = isContinuous(i) ? random.uniform(-kPi, kPi) : random.uniform(lower_[i], upper_[i]);
  return q;
}

bool KinematicModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i])) return false;
    if (q[i] < lower_[i] - tolerance || q[i] > upper_[i] + tolerance) return false;
  }
  return true;
}

void KinematicModel::requireConfiguration(const Eigen::VectorXd& q, const char* argument) const {
  if (q.size() != dof())
    throw InvalidArgument(argument, "has " + std::to_string(q.size()) + " entries, the chain has " +
                                        std::to_string(dof()) + " degrees of freedom");
  for (int i = 0; i < dof(); ++i)
    if (!std::isfinite(q[i]))
      throw InvalidArgument(argument, "entry " + std::to_string(i) + " (" + joint_names_[static_cast<std::size_t>(i)] +
                                          ") is not finite");
}

double KinematicModel::clampOpening(double opening) const {
  if (!robot_.gripper) return 0.0;
  if (std::isnan(opening)) return robot_.gripper->min_opening;
  return std::clamp(opening, robot_.gripper->min_opening, robot_.gripper->max_opening);
}

}  // namespace decant
