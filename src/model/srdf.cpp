#include "decant/model/srdf.hpp"

#include "decant/model/model_error.hpp"
#include "decant/model/robot_model.hpp"

#include <tinyxml2.h>

#include <fstream>
#include <sstream>

namespace decant {

std::vector<SrdfDisabledCollision> parseSrdfDisabledCollisions(const std::string& text, const std::string& file,
                                                                const RobotModel& robot) {
  tinyxml2::XMLDocument document;
  if (document.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw ModelError(file, document.ErrorLineNum(), "", std::string("invalid XML: ") + document.ErrorStr());
  const tinyxml2::XMLElement* root = document.RootElement();
  if (root == nullptr) throw ModelError(file, 0, "", "no root element");
  if (std::string(root->Name()) != "robot")
    throw ModelError(file, root->GetLineNum(), root->Name(), "the root element must be <robot>");

  std::vector<SrdfDisabledCollision> out;
  for (const tinyxml2::XMLElement* entry = root->FirstChildElement("disable_collisions"); entry != nullptr;
       entry = entry->NextSiblingElement("disable_collisions")) {
    SrdfDisabledCollision pair;
    pair.line = entry->GetLineNum();
    const auto link = [&](const char* attribute) {
      const char* value = entry->Attribute(attribute);
      const std::string field = std::string("disable_collisions.") + attribute;
      if (value == nullptr || *value == '\0') throw ModelError(file, pair.line, field, "missing or empty");
      if (robot.findLink(value) < 0)
        throw ModelError(file, pair.line, field, "robot '" + robot.name + "' has no link named '" + value + "'");
      return std::string(value);
    };
    pair.link1 = link("link1");
    pair.link2 = link("link2");
    if (pair.link1 == pair.link2)
      throw ModelError(file, pair.line, "disable_collisions.link2", "pairs link '" + pair.link1 + "' with itself");
    if (const char* reason = entry->Attribute("reason")) pair.reason = reason;
    out.push_back(std::move(pair));
  }
  return out;
}

std::vector<SrdfDisabledCollision> loadSrdfDisabledCollisions(const std::string& path, const RobotModel& robot) {
  std::ifstream in(path);
  if (!in) throw ModelError(path, 0, "", "cannot open SRDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseSrdfDisabledCollisions(buffer.str(), path, robot);
}

}  // namespace decant
