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
  (void)root.optional("description");
  m.bulk_density = root.required("bulk_density").positive();
  const auto grain = root.required("grain_diameter");
  m.grain_diameter = grain.nonNegative();
  if (m.kind != MaterialKind::Liquid && m.grain_diameter <= 0.0) grain.fail("solids need a positive grain diameter");
  const auto friction = root.required("friction");
  m.friction = friction.nonNegative();
  const auto restitution = root.required("restitution");
  m.restitution = restitution.nonNegative();
  if (m.restitution > 1.0) restitution.fail("must be within [0, 1]");
  const std::string cohesion = root.required("cohesion").oneOf({"none", "low", "medium", "high"});
  m.cohesion = cohesion == "none" ? 0 : cohesion == "low" ? 1 : cohesion == "medium" ? 2 : 3;
  const auto viscosity = root.required("viscosity");
  m.viscosity = viscosity.nonNegative();
  if (m.kind == MaterialKind::Liquid && m.viscosity <= 0.0) viscosity.fail("liquids need a positive viscosity");
  root.finish();
  return m;
}

}  // namespace

MaterialModel loadMaterial(const std::string& path) { return readMaterial(detail::YamlField::load(path)); }

MaterialModel parseMaterial(const std::string& yaml_text, const std::string& source) {
  return readMaterial(detail::YamlField::parse(yaml_text, source));
}

}  // namespace decant
