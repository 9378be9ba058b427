#include "decant/service/model_catalog.hpp"

#include "decant/core/error.hpp"
#include "decant/service/client_text.hpp"

#include <utility>

namespace decant {
namespace {

/// "a, b, c" of a map's keys (sorted, as std::map keeps them).
template <typename Map>
std::string joinedKeys(const Map& map) {
  std::string out;
  for (const auto& [name, value] : map) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out.empty() ? std::string("(none)") : out;
}

template <typename Map>
const typename Map::mapped_type& lookup(const Map& map, const std::string& name, const std::string& field,
                                        const char* kind) {
  const auto it = map.find(name);
  if (it == map.end())
    throw InvalidArgument(printableText(field),
                          std::string("unknown ") + kind + " '" + quotedText(name) + "'; known: " + joinedKeys(map));
  return it->second;
}

template <typename Map>
std::vector<std::string> keys(const Map& map) {
  std::vector<std::string> out;
  out.reserve(map.size());
  for (const auto& [name, value] : map) out.push_back(name);
  return out;
}

}  // namespace

ModelCatalog::ModelCatalog(const std::string& model_dir) : library_(model_dir) {
  for (const std::string& name : library_.robotNames())
    robots_.emplace(name, std::make_shared<const KinematicModel>(library_.robot(name)));
  for (const std::string& name : library_.containerNames()) containers_.emplace(name, library_.container(name));
  for (const std::string& name : library_.materialNames()) materials_.emplace(name, library_.material(name));
  // library.scene() also checks the scene's references (robot, containers, material) exist.
  for (const std::string& name : library_.sceneNames()) scenes_.emplace(name, library_.scene(name));
}

std::shared_ptr<const KinematicModel> ModelCatalog::robot(const std::string& name, const std::string& field) const {
  return lookup(robots_, name, field, "robot");
}

const ContainerModel& ModelCatalog::container(const std::string& name, const std::string& field) const {
  return lookup(containers_, name, field, "container");
}

const MaterialModel& ModelCatalog::material(const std::string& name, const std::string& field) const {
  return lookup(materials_, name, field, "material");
}

const SceneModel& ModelCatalog::scene(const std::string& name, const std::string& field) const {
  return lookup(scenes_, name, field, "scene");
}

std::vector<std::string> ModelCatalog::robotNames() const { return keys(robots_); }
std::vector<std::string> ModelCatalog::containerNames() const { return keys(containers_); }
std::vector<std::string> ModelCatalog::materialNames() const { return keys(materials_); }
std::vector<std::string> ModelCatalog::sceneNames() const { return keys(scenes_); }

}  // namespace decant
