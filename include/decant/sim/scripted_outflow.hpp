#pragma once
// A scripted outflow for a cylindrical container holding a granular material: the material kept is
// what lies below the plane through the lip, steepened by the angle of repose; anything above it
// leaves at a rate limited by Beverloo's orifice discharge (REFERENCE §5). No particles, no
// clogging: a stand-in until the flow model exists.

#include "decant/model/material_model.hpp"
#include "decant/sim/outflow_model.hpp"

#include <string>

namespace decant {

/// A granular material for ScriptedOutflow.
struct GranularMaterial {
  /// Name for reports.
  std::string name;
  /// Bulk density [kg/m^3].
  double bulk_density = 800.0;
  /// Grain size d [m] (Beverloo's k d term).
  double grain_size = 2e-3;
  /// Angle of repose [rad]: how much steeper than horizontal the surface may stand.
  double repose = 0.55;

  /// A shipped material (models/materials/NAME.yaml, loaded through ModelLibrary): its name, bulk
  /// density and grain diameter, and the static angle of repose the flow model uses
  /// (staticReposeAngle: atan(friction) unless calibrated, docs/flow_model.md). Throws
  /// InvalidArgument for a liquid.
  static GranularMaterial fromModel(const MaterialModel& material);
  /// Red beans (seed 000 Table 4.1), which no file under models/ describes: ~780 kg/m^3, 6 mm
  /// grains, repose ~25 deg.
  static GranularMaterial redBeans();
};

/// Geometry of the cylindrical container and the run's constants.
struct ScriptedOutflowParameters {
  /// Inner radius [m] and height [m] of the cylinder (the seed's rigid bottle is about this size).
  double radius = 0.03;
  /// See radius.
  double height = 0.15;
  /// Diameter of the mouth [m] (Beverloo's D).
  double mouth_diameter = 0.03;
  /// Initial material mass [kg].
  double initial_mass = 0.2;
  /// Beverloo constant C (REFERENCE §5: about 0.58) and k (1.4-2.9).
  double beverloo_c = 0.58;
  /// See beverloo_c.
  double beverloo_k = 1.5;
  /// Time constant [s] with which excess material above the retaining plane leaves.
  double release_time = 0.15;
  /// Strips of the numerical integration over the cross-section.
  int strips = 48;
};

/// The scripted outflow.
class ScriptedOutflow final : public OutflowModel {
public:
  /// An outflow of `material`; throws InvalidArgument if the material does not fit the container.
  ScriptedOutflow(GranularMaterial material, ScriptedOutflowParameters parameters);
  void reset() override;
  void advance(double tilt, double dt) override;
  double materialMass() const override { return mass_; }
  Vec3 centreOfMass() const override { return com_; }
  bool flowing() const override { return flowing_; }
  std::unique_ptr<OutflowModel> clone() const override { return std::make_unique<ScriptedOutflow>(*this); }

  /// Mass [kg] the container keeps at tilt [rad] (repose included) and the centroid of that region.
  double retainedMass(double tilt, Vec3* centroid = nullptr) const;
  /// Beverloo's discharge through the mouth [kg/s] (REFERENCE §5).
  double dischargeLimit() const;
  /// The smallest tilt [rad] at which this initial fill starts to flow (bisection on retainedMass).
  double startTilt() const;
  /// The material.
  const GranularMaterial& material() const noexcept { return material_; }

private:
  double retainedVolume(double surface_tilt, Vec3* centroid) const;
  GranularMaterial material_;
  ScriptedOutflowParameters parameters_;
  double mass_ = 0.0;
  Vec3 com_ = Vec3::Zero();
  bool flowing_ = false;
  double start_tilt_ = 0.0;
};

}  // namespace decant
