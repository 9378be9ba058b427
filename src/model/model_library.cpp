#include "decant/model/model_library.hpp"

#include "decant/model/model_error.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace decant {

namespace fs = std::filesystem;

std::string defaultModelDirectory() {
  if (const char* env = std::getenv("DECANT_MODEL_DIR"); env != nullptr && *env != '\0') return env;
  if (fs::is_directory(DECANT_SOURCE_MODEL_DIR)) return DECANT_SOURCE_MODEL_DIR;
  return DECANT_INSTALL_MODEL_DIR;
}

ModelLibrary::ModelLibrary(std::string directory)
    : directory_(directory.empty() ? defaultModelDirectory() : std::move(directory)) {
  if (!fs::is_directory(directory_))
    throw InvalidArgument("directory", "models directory '" + directory_ + "' does not exist");
}

std::string ModelLibrary::path(const char* category, const std::string& name) const {
  const bool plain = !name.empty() && name.find('/') == std::string::npos && name.find('\\') == std::string::npos &&
                     name != "." && name != "..";
  if (!plain) throw InvalidArgument(category, "'" + name + "' is not a model name");
  const fs::path file = fs::path(directory_) / category / (name + ".yaml");
  if (!fs::is_regular_file(file)) {
    std::string known;
    for (const auto& n : names(category)) known += (known.empty() ? "" : ", ") + n;
    throw InvalidArgument(category, "unknown name '" + name + "' in " + (fs::path(directory_) / category).string() +
                                        " (known: " + known + ")");
  }
  return file.string();
}

std::vector<std::string> ModelLibrary::names(const char* category) const {
  std::vector<std::string> out;
  const fs::path folder = fs::path(directory_) / category;
  if (!fs::is_directory(folder)) return out;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") out.push_back(entry.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> ModelLibrary::robotNames() const { return names("robots"); }
std::vector<std::string> ModelLibrary::containerNames() const { return names("containers"); }
std::vector<std::string> ModelLibrary::materialNames() const { return names("materials"); }
std::vector<std::string> ModelLibrary::sceneNames() const { return names("scenes"); }

RobotModel ModelLibrary::robot(const std::string& name) const { return loadRobot(path("robots", name)); }
ContainerModel ModelLibrary::container(const std::string& name) const { return loadContainer(path("containers", name)); }
MaterialModel ModelLibrary::material(const std::string& name) const { return loadMaterial(path("materials", name)); }

SceneModel ModelLibrary::scene(const std::string& name) const {
  SceneModel scene = loadScene(path("scenes", name));
  const std::string& file = scene.source_file;
  auto check = [&](const char* field, auto&& load) {
    try {
      return load();
    } catch (const InvalidArgument& e) {
      throw ModelError(file, 0, field, e.what());
    }
  };
  const RobotModel robot = check("robot", [&] { return this->robot(scene.robot); });
  const ContainerModel receiver = check("receiver.container", [&] { return container(scene.receiver.container); });
  const ContainerModel source = check("source.container", [&] { return container(scene.source.container); });
  check("material", [&] { return material(scene.material); });
  if (source.role != ContainerRole::Source)
    throw ModelError(file, 0, "source.container", "'" + source.name + "' is not a source container");
  if (receiver.role != ContainerRole::Receiver)
    throw ModelError(file, 0, "receiver.container", "'" + receiver.name + "' is not a receiver container");
  if (scene.initial_joints.size() > 0) {
    const auto arm = robot.armJoints();
    if (static_cast<std::size_t>(scene.initial_joints.size()) != arm.size())
      throw ModelError(file, 0, "initial_joints",
                       "robot '" + robot.name + "' has " + std::to_string(arm.size()) + " arm joints, got " +
                           std::to_string(scene.initial_joints.size()) + " values");
    for (std::size_t i = 0; i < arm.size(); ++i) {
      const JointModel& joint = robot.joints[static_cast<std::size_t>(arm[i])];
      const double value = scene.initial_joints[static_cast<Eigen::Index>(i)];
      if (value < joint.lower || value > joint.upper)
        throw ModelError(file, 0, "initial_joints[" + std::to_string(i) + "]",
                         "value " + std::to_string(value) + " is outside the limits of joint '" + joint.name + "'");
    }
  }
  return scene;
}

std::vector<SceneObject> ModelLibrary::sceneObjects(const SceneModel& scene) const {
  std::vector<SceneObject> objects;
  objects.push_back(scene.table);
  objects.back().name = "table";
  objects.push_back({"receiver", scene.receiver.pose, container(scene.receiver.container).collision});
  objects.push_back({"source", scene.source.pose, container(scene.source.container).collision});
  objects.insert(objects.end(), scene.obstacles.begin(), scene.obstacles.end());
  return objects;
}

std::vector<ContainerModel> ModelLibrary::allContainers() const {
  std::vector<ContainerModel> out;
  std::set<std::string> seen;
  for (const auto& name : containerNames()) {
    ContainerModel c = container(name);
    if (!seen.insert(c.name).second) throw ModelError(c.source_file, 0, "name", "duplicate container name '" + c.name + "'");
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ContainerModel> loadContainerFolder(const std::string& folder) {
  if (!fs::is_directory(folder)) throw InvalidArgument("models", "container folder '" + folder + "' does not exist");
  const fs::path nested = fs::path(folder) / "containers";
  const fs::path dir = fs::is_directory(nested) ? nested : fs::path(folder);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InvalidArgument("models", "no container YAML (*.yaml) in '" + dir.string() + "'");
  // Names match their file names (loadContainer checks), so one folder cannot give a name twice.
  std::vector<ContainerModel> out;
  for (const fs::path& file : files) out.push_back(loadContainer(file.string()));
  return out;
}

}  // namespace decant
