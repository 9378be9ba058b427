#include "decant/model/material_model.hpp"

#include "yaml_reader.hpp"

namespace decant {

namespace {

MaterialModel readMaterial(const detail::YamlField& root) {
  root.requireMap();
  MaterialModel m;
  m.source_file = root.file();
  const auto name_field = root.required("name");
  m.name = name_field.string();
  detail::requireNameMatchesFile(name_field, m.name);
  const std::string kind = root.required("kind").oneOf({"granular", "powder", "liquid"});
  m.kind = kind == "granular" ? MaterialKind::Granular : kind == "powder" ? MaterialKind::Powder : MaterialKind::Liquid;
  if (auto description = root.optional("description")) (void)description->text();
  m.bulk_density = root.required("bulk_density").positiveAtMost(root.limits().max_density, "kg/m^3");
  const auto grain = root.required("grain_diameter");
  m.grain_diameter = grain.nonNegativeLength();
  if (m.kind != MaterialKind::Liquid && m.grain_diameter <= 0.0) grain.fail("solids need a positive grain diameter");
  const auto friction = root.required("friction");
  m.friction = friction.nonNegativeAtMost(root.limits().max_friction, "");
  const auto restitution = root.required("restitution");
  m.restitution = restitution.nonNegative();
  if (m.restitution > 1.0) restitution.fail("must be within [0, 1]");
  const std::string cohesion = root.required("cohesion").oneOf({"none", "low", "medium", "high"});
  m.cohesion = cohesion == "none" ? 0 : cohesion == "low" ? 1 : cohesion == "medium" ? 2 : 3;
  const auto viscosity = root.required("viscosity");
  m.viscosity = viscosity.nonNegativeAtMost(root.limits().max_viscosity, "Pa s");
  if (m.kind == MaterialKind::Liquid && m.viscosity <= 0.0) viscosity.fail("liquids need a positive viscosity");
  root.finish();
  return m;
}

}  // namespace

MaterialModel loadMaterial(const std::string& path, const ModelLimits& limits) {
  return readMaterial(detail::YamlField::load(path, limits));
}

MaterialModel parseMaterial(const std::string& yaml_text, const std::string& source, const ModelLimits& limits) {
  return readMaterial(detail::YamlField::parse(yaml_text, source, limits));
}

}  // namespace decant
