#include "decant/model/scene_model.hpp"

#include "yaml_reader.hpp"

#include <algorithm>
#include <limits>
#include <set>

namespace decant {

namespace {

PlacedContainer readPlaced(const detail::YamlField& field) {
  field.requireMap();
  PlacedContainer placed;
  placed.container = field.required("container").string();
  placed.pose = detail::readPose(field);
  field.finish();
  return placed;
}

SceneModel readScene(const detail::YamlField& root) {
  root.requireMap();
  SceneModel s;
  s.source_file = root.file();
  const auto name_field = root.required("name");
  s.name = name_field.string();
  detail::requireNameMatchesFile(name_field, s.name);
  if (auto description = root.optional("description")) (void)description->text();
  s.robot = root.required("robot").string();
  if (auto base = root.optional("base")) {
    base->requireMap();
    s.base_pose = detail::readPose(*base);
    base->finish();
  }
  if (auto joints = root.optional("initial_joints")) {
    const auto values = joints->numberList();
    s.initial_joints = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  }
  const auto table = root.required("table");
  table.requireMap();
  const Vec3 size = table.required("size").lengths();
  s.table.name = "table";
  s.table.pose = detail::readPose(table);
  s.table.shapes.push_back(CollisionShape{"top", Shape::box(size.x(), size.y(), size.z()), Pose::Identity()});
  table.finish();
  s.receiver = readPlaced(root.required("receiver"));
  s.source = readPlaced(root.required("source"));
  s.material = root.required("material").string();
  s.fill_mass = root.required("fill_mass").nonNegativeMass();
  const auto target = root.required("target_amount");
  s.target_amount = target.mass();
  if (s.target_amount > s.fill_mass) target.fail("exceeds fill_mass");
  std::set<std::string> names = {"table", "receiver", "source"};
  if (auto obstacles = root.optional("obstacles")) {
    for (const auto& entry : obstacles->elements(root.limits().max_objects, "obstacles")) {
      entry.requireMap();
      SceneObject object;
      const auto obstacle_name = entry.required("name");
      object.name = obstacle_name.string();
      if (!names.insert(object.name).second) obstacle_name.fail("duplicate object name '" + object.name + "'");
      object.pose = detail::readPose(entry);
      const auto shapes = entry.required("shapes");
      object.shapes = detail::readShapes(shapes);
      if (object.shapes.empty()) shapes.fail("an obstacle needs at least one shape");
      entry.finish();
      s.obstacles.push_back(std::move(object));
    }
  }
  root.finish();
  return s;
}

}  // namespace

SceneModel loadScene(const std::string& path, const ModelLimits& limits) {
  return readScene(detail::YamlField::load(path, limits, detail::LengthBound::Scene));
}

SceneModel parseScene(const std::string& yaml_text, const std::string& source, const ModelLimits& limits) {
  return readScene(detail::YamlField::parse(yaml_text, source, limits, detail::LengthBound::Scene));
}

double topHeight(const SceneObject& object) {
  const Eigen::AlignedBox3d box = boundingBox(object.shapes);
  if (box.isEmpty()) return object.pose.translation().z();
  double top = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < 8; ++c)
    top = std::max(top, (object.pose * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))).z());
  return top;
}

}  // namespace decant
