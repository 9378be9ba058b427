#pragma once
// The models a server answers about: the model library plus each robot's kinematic model, loaded
// once and shared read-only by every worker thread. Lookups by client-supplied names throw
// InvalidArgument naming the request field and listing the known names.

#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/model_library.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/service/client_text.hpp"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// Every robot, container, material and scene of a model directory, loaded and validated up front.
class ModelCatalog {
public:
  /// Loads every model of `model_dir` (empty: $DECANT_MODEL_DIR or the shipped directory); throws
  /// ModelError for the first bad one.
  explicit ModelCatalog(const std::string& model_dir = {});

  /// The library the models came from.
  const ModelLibrary& library() const { return library_; }
  /// The kinematic model of a robot; throws InvalidArgument(field, "unknown robot ...").
  std::shared_ptr<const KinematicModel> robot(const std::string& name, const std::string& field) const;
  /// A container model; throws InvalidArgument(field, "unknown container ...").
  const ContainerModel& container(const std::string& name, const std::string& field) const;
  /// A material model; throws InvalidArgument(field, "unknown material ...").
  const MaterialModel& material(const std::string& name, const std::string& field) const;
  /// A scene; throws InvalidArgument(field, "unknown scene ...").
  const SceneModel& scene(const std::string& name, const std::string& field) const;

  /// Robot names, sorted.
  std::vector<std::string> robotNames() const;
  /// Container names, sorted.
  std::vector<std::string> containerNames() const;
  /// Material names, sorted.
  std::vector<std::string> materialNames() const;
  /// Scene names, sorted.
  std::vector<std::string> sceneNames() const;

private:
  ModelLibrary library_;
  std::map<std::string, std::shared_ptr<const KinematicModel>> robots_;
  std::map<std::string, ContainerModel> containers_;
  std::map<std::string, MaterialModel> materials_;
  std::map<std::string, SceneModel> scenes_;
};

}  // namespace decant
