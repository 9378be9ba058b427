#pragma once
// What every planner sees (seed 001 §7.1): the robot's joint state and base pose, the source and
// receiving containers with their models and world poses, the table, further obstacles, and how
// the source is held when it is. Poses are world-frame; planners convert to the base frame for IK.

#include "decant/core/pose.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/model_library.hpp"
#include "decant/model/scene_model.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// A planning situation: everything a planner's evaluation depends on.
struct Situation {
  std::string robot;                       ///< Robot model name (for the store and messages).
  Pose base_pose = Pose::Identity();       ///< Robot base link in the world.
  Eigen::VectorXd joints;                  ///< Current arm configuration (dof entries).
  double gripper_opening = 0.0;            ///< Current distance between the fingers [m].
  ContainerModel source;                   ///< The container poured from.
  Pose source_pose = Pose::Identity();     ///< Source container frame in the world.
  ContainerModel receiver;                 ///< The container poured into (or spread onto).
  Pose receiver_pose = Pose::Identity();   ///< Receiver container frame in the world.
  SceneObject table;                       ///< The support surface.
  std::vector<SceneObject> obstacles;      ///< Further static obstacles.
  /// When the source is in the gripper: the source frame in the tool frame (source_pose is then
  /// ignored and follows the tool).
  std::optional<Pose> source_in_tool;

  /// World pose of the tool frame at configuration q.
  Pose toolPose(const KinematicModel& model, const Eigen::VectorXd& q) const;
  /// The source's world pose: held (tool pose at `joints` times source_in_tool) or source_pose.
  Pose currentSourcePose(const KinematicModel& model) const;
};

/// The situation of a scene: its robot state, containers, table and obstacles (nothing held).
/// Empty initial joints become the model's mid configuration.
Situation situationFromScene(const SceneModel& scene, const ModelLibrary& library, const KinematicModel& model);
/// The same with the scene's source and receiver models already loaded (no file is read): what a
/// server with its models in memory uses.
Situation situationFromScene(const SceneModel& scene, const ContainerModel& source, const ContainerModel& receiver,
                             const KinematicModel& model);

/// Throws InvalidArgument naming the field ("situation.joints", "situation.source_pose", ...) when a
/// pose or number is not finite, a rotation is not orthonormal, joints have the wrong size, the
/// source has no graspable part or mouth, or the receiver has no mouth polygon.
void requireValidSituation(const Situation& situation, const KinematicModel& model);

}  // namespace decant
