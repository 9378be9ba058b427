#pragma once
// A pourable material as data (granular, powder or liquid) for the flow model.

#include "decant/model/model_limits.hpp"

#include <string>

namespace decant {

/// Broad class of a material's flow behaviour.
enum class MaterialKind { Granular, Powder, Liquid };

/// One material model.
struct MaterialModel {
  std::string name;         ///< Unique id ("rice").
  std::string source_file;  ///< File it came from.
  MaterialKind kind = MaterialKind::Granular;
  double bulk_density = 0.0;   ///< [kg/m^3].
  double grain_diameter = 0.0; ///< [m]; 0 for liquids.
  double friction = 0.0;       ///< Coulomb friction coefficient between grains (or wall), dimensionless.
  double restitution = 0.0;    ///< Coefficient of restitution, 0..1.
  /// Cohesion class for solids (0 none, 1 low, 2 medium, 3 high); unused for liquids.
  int cohesion = 0;
  double viscosity = 0.0;      ///< Dynamic viscosity for liquids [Pa s]; 0 for solids.
};

/// Loads one material YAML; throws ModelError naming file, line and field, also for a value beyond
/// `limits` (density, viscosity, friction, the grain diameter up to limits.max_length), and
/// InvalidArgument for invalid limits.
MaterialModel loadMaterial(const std::string& path, const ModelLimits& limits = {});
/// Parses material YAML text; `source` names it in messages. See loadMaterial.
MaterialModel parseMaterial(const std::string& yaml_text, const std::string& source, const ModelLimits& limits = {});

}  // namespace decant
