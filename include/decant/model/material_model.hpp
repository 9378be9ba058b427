#pragma once
// A pourable material as data (granular, powder or liquid) for the flow model.

#include "decant/model/model_limits.hpp"

#include <optional>
#include <string>

namespace decant {

/// Broad class of a material's flow behaviour.
enum class MaterialKind { Granular, Powder, Liquid };

/// Constants of the analytic flow model fitted to particle runs in the physics simulator (the
/// YAML's optional `flow_calibration` block, written by `decant models calibrate-flow`; see
/// docs/physics_simulator.md). An absent field keeps the model's own value.
struct FlowCalibration {
  std::optional<double> static_repose;  ///< Angle a solid's surface stands at before it avalanches [rad] (default atan(friction)); solids only.
  std::optional<double> repose_drop;    ///< Static minus dynamic angle of repose [rad] (default FlowModelParameters::repose_drop); solids only.
  std::optional<double> discharge_scale;///< Factor on the discharge law (Beverloo's C, the weir's C_d) (default 1).
  /// True when no field is set.
  bool empty() const { return !static_repose && !repose_drop && !discharge_scale; }
};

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
  FlowCalibration flow_calibration;  ///< Fitted flow constants (empty: the flow model's defaults).
};

/// The static angle of repose of a solid [rad]: its calibrated static_repose, else atan(friction)
/// (a grain on the surface slides once the slope's tangent exceeds the friction coefficient);
/// 0 for liquids.
double staticReposeAngle(const MaterialModel& material);

/// Loads one material YAML; throws ModelError naming file, line and field, also for a value beyond
/// `limits` (density, viscosity, friction, the grain diameter up to limits.max_length), and
/// InvalidArgument for invalid limits.
MaterialModel loadMaterial(const std::string& path, const ModelLimits& limits = {});
/// Parses material YAML text; `source` names it in messages. See loadMaterial.
MaterialModel parseMaterial(const std::string& yaml_text, const std::string& source, const ModelLimits& limits = {});

/// Material YAML text with its `flow_calibration` block replaced by `calibration` (appended at the
/// end; an existing block, its comment line and its indented lines removed; every other line kept
/// as it was), with `note` as the block's `source`. The result is parsed before it is returned;
/// throws ModelError naming `source` when the text or the result does not parse.
std::string withFlowCalibration(const std::string& yaml_text, const FlowCalibration& calibration,
                                const std::string& note, const std::string& source);
/// Rewrites the material file at `path` with withFlowCalibration (through a temporary file and a
/// rename, so a failure leaves the file as it was). Throws ModelError naming the file.
void writeFlowCalibration(const std::string& path, const FlowCalibration& calibration, const std::string& note);

}  // namespace decant
