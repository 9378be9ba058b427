#include "decant/planners/situation.hpp"

#include "decant/core/error.hpp"
#include "decant/kinematics/kinematic_data.hpp"

#include <cmath>
#include <string>

namespace decant {
namespace {

void requireShapes(const SceneObject& object, const std::string& argument) {
  requireValidPose(object.pose, (argument + ".pose").c_str());
  require(!object.shapes.empty(), argument.c_str(), "has no shapes");
}

}  // namespace

Pose Situation::toolPose(const KinematicModel& model, const Eigen::VectorXd& q) const {
  KinematicData data(model);
  return base_pose * tipPose(model, data, q);
}

Pose Situation::currentSourcePose(const KinematicModel& model) const {
  if (source_in_tool) return toolPose(model, joints) * *source_in_tool;
  return source_pose;
}

Situation situationFromScene(const SceneModel& scene, const ModelLibrary& library, const KinematicModel& model) {
  return situationFromScene(scene, library.container(scene.source.container),
                            library.container(scene.receiver.container), model);
}

Situation situationFromScene(const SceneModel& scene, const ContainerModel& source, const ContainerModel& receiver,
                             const KinematicModel& model) {
  Situation s;
  s.robot = scene.robot;
  s.base_pose = scene.base_pose;
  s.joints = scene.initial_joints.size() > 0 ? scene.initial_joints : model.midConfiguration();
  s.gripper_opening = model.robot().gripper ? model.robot().gripper->max_opening : 0.0;
  s.source = source;
  s.source_pose = scene.source.pose;
  s.receiver = receiver;
  s.receiver_pose = scene.receiver.pose;
  s.table = scene.table;
  s.obstacles = scene.obstacles;
  return s;
}

void requireValidSituation(const Situation& situation, const KinematicModel& model) {
  model.requireConfiguration(situation.joints, "situation.joints");
  requireFinite(situation.gripper_opening, "situation.gripper_opening");
  require(situation.gripper_opening >= 0.0, "situation.gripper_opening", "is negative");
  requireValidPose(situation.base_pose, "situation.base_pose");
  requireValidPose(situation.source_pose, "situation.source_pose");
  requireValidPose(situation.receiver_pose, "situation.receiver_pose");
  if (situation.source_in_tool) requireValidPose(*situation.source_in_tool, "situation.source_in_tool");
  require(situation.source.graspable.has_value(), "situation.source",
          "container '" + situation.source.name + "' has no graspable part");
  require(situation.source.mouth.size() >= 3, "situation.source",
          "container '" + situation.source.name + "' has no mouth polygon");
  require(situation.receiver.mouth.size() >= 3, "situation.receiver",
          "container '" + situation.receiver.name + "' has no mouth polygon");
  require(!situation.source.collision.empty(), "situation.source", "has no collision shapes");
  require(!situation.receiver.collision.empty(), "situation.receiver", "has no collision shapes");
  requireShapes(situation.table, "situation.table");
  for (std::size_t i = 0; i < situation.obstacles.size(); ++i) {
    const std::string argument = "situation.obstacles[" + std::to_string(i) + "]";
    requireShapes(situation.obstacles[i], argument);
    require(!situation.obstacles[i].name.empty(), argument.c_str(), "has no name");
    for (const char* reserved : {"table", "source", "receiver"})
      require(situation.obstacles[i].name != reserved, argument.c_str(),
              std::string("may not be named '") + reserved + "'");
  }
}

}  // namespace decant
