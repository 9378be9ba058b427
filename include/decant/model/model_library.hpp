#pragma once
// Finds and loads the shipped (or a user's) models by name from a models directory laid out as
// robots/NAME.yaml, containers/NAME.yaml, materials/NAME.yaml, scenes/NAME.yaml.

#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/robot_model.hpp"
#include "decant/model/scene_model.hpp"

#include <string>
#include <vector>

namespace decant {

/// The models directory in use: $DECANT_MODEL_DIR, else the source tree's models/ when it exists,
/// else the installed share/decant/models.
std::string defaultModelDirectory();

/// Loads every container YAML of a folder of containers (`folder`/containers when that exists, as
/// in a models directory, else `folder` itself), sorted by name; throws InvalidArgument("models")
/// for a missing folder or one without container files, and ModelError for a bad file.
std::vector<ContainerModel> loadContainerFolder(const std::string& folder);

/// Loads models by name from one directory and checks cross-references.
class ModelLibrary {
public:
  /// A library over `directory` (defaultModelDirectory() when empty).
  explicit ModelLibrary(std::string directory = {});
  /// The directory searched.
  const std::string& directory() const noexcept { return directory_; }

  /// Names available in each category, sorted.
  std::vector<std::string> robotNames() const;
  std::vector<std::string> containerNames() const;   ///< Container names, sorted.
  std::vector<std::string> materialNames() const;    ///< Material names, sorted.
  std::vector<std::string> sceneNames() const;       ///< Scene names, sorted.

  /// Loads a model by name; throws InvalidArgument naming the argument if the name is unknown.
  RobotModel robot(const std::string& name) const;
  ContainerModel container(const std::string& name) const;   ///< See robot().
  MaterialModel material(const std::string& name) const;     ///< See robot().
  SceneModel scene(const std::string& name) const;           ///< See robot(); also checks its references.

  /// The scene's static bodies as both collision worlds name them: "table", "receiver" and
  /// "source" (their containers' collision shapes at their poses), then each obstacle.
  std::vector<SceneObject> sceneObjects(const SceneModel& scene) const;

  /// Loads every model and returns all containers; throws ModelError on a duplicate name.
  std::vector<ContainerModel> allContainers() const;

private:
  std::string path(const char* category, const std::string& name) const;
  std::vector<std::string> names(const char* category) const;
  std::string directory_;
};

}  // namespace decant
