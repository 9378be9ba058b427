#include "decant/model/material_model.hpp"

#include "yaml_reader.hpp"

#include "decant/core/units.hpp"
#include "decant/model/container_writer.hpp"
#include "decant/model/model_error.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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
  if (auto block = root.optional("flow_calibration")) {
    block->requireMap();
    const auto angle = [&](const char* key, double max_degrees) -> std::optional<double> {
      auto field = block->optional(key);
      if (!field) return std::nullopt;
      if (m.kind == MaterialKind::Liquid) field->fail("a liquid's surface has no angle of repose");
      const double degrees = field->nonNegative();
      if (degrees > max_degrees) field->fail("must be at most " + std::to_string(static_cast<int>(max_degrees)) + " degrees");
      return deg2rad(degrees);
    };
    m.flow_calibration.static_repose = angle("static_repose_deg", 80.0);
    m.flow_calibration.repose_drop = angle("repose_drop_deg", 45.0);
    if (auto scale = block->optional("discharge_scale")) {
      const double v = scale->positive();
      if (v > 100.0) scale->fail("must be at most 100");
      m.flow_calibration.discharge_scale = v;
    }
    if (auto note = block->optional("source")) (void)note->text();  // how the fit was made, for people
    block->finish();
    if (m.flow_calibration.static_repose && m.flow_calibration.repose_drop &&
        *m.flow_calibration.repose_drop > *m.flow_calibration.static_repose)
      block->required("repose_drop_deg").fail("must not exceed static_repose_deg");
  }
  root.finish();
  return m;
}

}  // namespace

double staticReposeAngle(const MaterialModel& material) {
  if (material.kind == MaterialKind::Liquid) return 0.0;
  if (material.flow_calibration.static_repose) return *material.flow_calibration.static_repose;
  return std::atan(material.friction);
}

MaterialModel loadMaterial(const std::string& path, const ModelLimits& limits) {
  return readMaterial(detail::YamlField::load(path, limits));
}

MaterialModel parseMaterial(const std::string& yaml_text, const std::string& source, const ModelLimits& limits) {
  return readMaterial(detail::YamlField::parse(yaml_text, source, limits));
}

namespace {

constexpr const char* kCalibrationComment = "# Fitted flow constants (decant models calibrate-flow; docs/physics_simulator.md).";

/// A YAML double-quoted scalar.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

/// `value` rounded to `digits` decimals, in its shortest form.
std::string rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return shortestDecimal(std::round(value * scale) / scale);
}

}  // namespace

std::string withFlowCalibration(const std::string& yaml_text, const FlowCalibration& calibration,
                                const std::string& note, const std::string& source) {
  (void)parseMaterial(yaml_text, source);  // the text must be a material before it is touched
  std::istringstream in(yaml_text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<std::string> kept;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("flow_calibration:", 0) == 0) {
      if (!kept.empty() && kept.back() == kCalibrationComment) kept.pop_back();
      while (i + 1 < lines.size() && (lines[i + 1].empty() || lines[i + 1][0] == ' ' || lines[i + 1][0] == '\t')) ++i;
      continue;
    }
    kept.push_back(lines[i]);
  }
  while (!kept.empty() && kept.back().empty()) kept.pop_back();
  std::ostringstream out;
  for (const std::string& line : kept) out << line << '\n';
  if (!calibration.empty()) {
    out << kCalibrationComment << '\n' << "flow_calibration:\n";
    if (calibration.static_repose) out << "  static_repose_deg: " << rounded(rad2deg(*calibration.static_repose), 2) << '\n';
    if (calibration.repose_drop) out << "  repose_drop_deg: " << rounded(rad2deg(*calibration.repose_drop), 2) << '\n';
    if (calibration.discharge_scale) out << "  discharge_scale: " << rounded(*calibration.discharge_scale, 3) << '\n';
    if (!note.empty()) out << "  source: " << quoted(note) << '\n';
  }
  const std::string text = out.str();
  (void)parseMaterial(text, source);  // refuses a calibration the loader would refuse
  return text;
}

void writeFlowCalibration(const std::string& path, const FlowCalibration& calibration, const std::string& note) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path, 0, "", "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string updated = withFlowCalibration(text.str(), calibration, note, path);
  const std::string temporary = path + ".calibrating";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << updated;
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw ModelError(path, 0, "", "cannot write " + temporary);
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw ModelError(path, 0, "", "cannot replace the file: " + error.message());
  }
}

}  // namespace decant
