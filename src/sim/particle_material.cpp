// Particle parameters of a material (particle_material.hpp): sphere size from the fill, contact
// coefficients from the material's, liquid damping and cohesion.

#include "decant/sim/particle_material.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace decant {
namespace {

void requireOptions(const ParticleOptions& o) {
  require(o.count >= 1 && o.count <= 100000, "options.count", "must lie in [1, 100000]");
  require(std::isfinite(o.packing_fraction) && o.packing_fraction > 0.0 && o.packing_fraction <= 0.74,
          "options.packing_fraction", "must lie in (0, 0.74] (0.74: the densest sphere packing)");
  requireNonNegative(o.rolling_resistance, "options.rolling_resistance");
  requireNonNegative(o.liquid_friction, "options.liquid_friction");
  require(std::isfinite(o.liquid_damping) && o.liquid_damping >= 0.0 && o.liquid_damping <= 1.0,
          "options.liquid_damping", "must lie in [0, 1]");
  requireNonNegative(o.damping_per_decade, "options.damping_per_decade");
  requirePositive(o.viscous_reference, "options.viscous_reference");
  require(std::isfinite(o.max_damping) && o.max_damping >= 0.0 && o.max_damping <= 1.0, "options.max_damping",
          "must lie in [0, 1]");
  requireNonNegative(o.cohesion_bond, "options.cohesion_bond");
  requirePositive(o.cohesion_range, "options.cohesion_range");
  require(std::isfinite(o.placement_gap) && o.placement_gap > 0.0 && o.placement_gap <= 1.0, "options.placement_gap",
          "must lie in (0, 1]");
  require(!o.name.empty(), "options.name", "must not be empty");
}

}  // namespace

bool isLiquid(const MaterialModel& material) {
  return material.kind == MaterialKind::Liquid || material.viscosity > 0.0 || material.grain_diameter <= 0.0;
}

bool isJamProne(const MaterialModel& material) { return !isLiquid(material) && material.cohesion >= 1; }

ParticleMaterial particleMaterial(const MaterialModel& material, double fill_mass, const ParticleOptions& options) {
  requireOptions(options);
  requirePositive(fill_mass, "fill_mass");
  const std::string who = "'" + material.name + "'";
  require(std::isfinite(material.bulk_density) && material.bulk_density > 0.0, "material",
          who + " needs a bulk density > 0");
  require(std::isfinite(material.friction) && material.friction >= 0.0, "material", who + " needs a friction >= 0");
  require(std::isfinite(material.restitution) && material.restitution >= 0.0 && material.restitution <= 1.0,
          "material", who + " needs a restitution in [0, 1]");
  require(material.cohesion >= 0 && material.cohesion <= 3, "material", who + " needs a cohesion class 0..3");
  require(std::isfinite(material.viscosity) && material.viscosity >= 0.0, "material", who + " needs a viscosity >= 0");

  ParticleMaterial p;
  p.liquid = isLiquid(material);
  const double n = static_cast<double>(options.count);
  const double bulk_volume = fill_mass / material.bulk_density;
  p.radius = std::cbrt(3.0 * options.packing_fraction * bulk_volume / (4.0 * kPi * n));
  p.mass = fill_mass / n;
  p.density = material.bulk_density / options.packing_fraction;

  // Pair coefficients are products of both sides' (Bullet): each side gets the square root.
  const double pair_friction = p.liquid ? options.liquid_friction : material.friction;
  p.surface.friction = std::sqrt(pair_friction);
  p.surface.restitution = p.liquid ? 0.0 : std::sqrt(material.restitution);
  // Between two particles the rolling limit is r_a f_b + r_b f_a = 2 R sqrt(mu) = rolling_resistance * r.
  if (!p.liquid && pair_friction > 0.0) {
    p.surface.rolling_friction = options.rolling_resistance * p.radius / (2.0 * p.surface.friction);
    p.surface.spinning_friction = p.surface.rolling_friction;
  }
  if (p.liquid) {
    const double decades = std::max(0.0, std::log10(std::max(material.viscosity, options.viscous_reference) /
                                                    options.viscous_reference));
    p.linear_damping = std::min(options.max_damping, options.liquid_damping + options.damping_per_decade * decades);
    p.angular_damping = p.linear_damping;
  }
  if (isJamProne(material)) {
    p.cohesion_force = options.cohesion_bond * material.cohesion * p.mass * kGravity;
    p.cohesion_range = options.cohesion_range * p.radius;
  }
  return p;
}

}  // namespace decant
