#pragma once
// A pouring situation as data: which robot where, the table, the receiver and the source with
// their poses, extra obstacles, the material and the target amount.

#include "decant/model/model_limits.hpp"
#include "decant/model/shape.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// A placed container in a scene.
struct PlacedContainer {
  std::string container;       ///< Container model name.
  Pose pose = Pose::Identity();///< Container frame in the world.
};

/// A static obstacle: named shapes at a pose.
struct SceneObject {
  std::string name;                      ///< Unique in the scene.
  Pose pose = Pose::Identity();          ///< Object frame in the world.
  std::vector<CollisionShape> shapes;    ///< In the object frame.
};

/// World height of an object's top: the highest corner of its shapes' bounding box (a table's
/// top face); the frame origin's height when it has no shapes.
double topHeight(const SceneObject& object);

/// One scene.
struct SceneModel {
  std::string name;
  std::string source_file;
  std::string robot;                     ///< Robot model name.
  Pose base_pose = Pose::Identity();     ///< Robot base link in the world.
  Eigen::VectorXd initial_joints;        ///< Arm joint values; empty means mid-limits.
  SceneObject table;                     ///< The support surface.
  PlacedContainer receiver;
  PlacedContainer source;
  std::string material;                  ///< Material model name in the source.
  double fill_mass = 0.0;                ///< Material held by the source at the start [kg].
  double target_amount = 0.0;            ///< Amount to pour [kg].
  std::vector<SceneObject> obstacles;    ///< Further obstacles.
};

/// Loads one scene YAML; throws ModelError naming file, line and field, also for a value beyond
/// `limits` (lengths and coordinates up to limits.max_scene_length, masses, counts, names), and
/// InvalidArgument for invalid limits.
SceneModel loadScene(const std::string& path, const ModelLimits& limits = {});
/// Parses scene YAML text; `source` names it in messages. See loadScene.
SceneModel parseScene(const std::string& yaml_text, const std::string& source, const ModelLimits& limits = {});

}  // namespace decant
