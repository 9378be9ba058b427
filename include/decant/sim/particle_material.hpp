#pragma once
// A pourable material as rigid spheres for the physics world (issue 20): the per-particle
// parameters derived from a MaterialModel and a fill. See docs/physics_simulator.md.
//
// - Size: `count` spheres represent the fill; they take the fill's bulk volume V = fill_mass /
//   bulk_density at `packing_fraction`, so a radius r = (3 packing V / (4 pi count))^(1/3) and a
//   mass fill_mass / count each (density bulk_density / packing). The radius follows from the
//   count, not from the real grain size: 600 particles for half a cup are ~3.4 mm spheres, whatever
//   the grain (rice 2 mm, coffee 0.5 mm, pasta 12 mm). Flow through openings of a few particle
//   diameters therefore jams as spheres of that size would, not as the real grains.
// - Contacts: Bullet combines friction and restitution of a pair as the product of both sides',
//   rolling and spinning friction as r_a f_b + r_b f_a. A particle therefore gets sqrt(friction)
//   and sqrt(restitution), so two particles meet with the material's own coefficients; against a
//   container wall of friction f_w the pair has sqrt(friction) f_w. Rolling friction (Bullet's
//   torque limit per normal force, a length) is rolling_resistance * r between two particles:
//   spheres would otherwise roll freely and never stand at a grain's angle of repose.
// - Liquids (kind Liquid, viscosity > 0 or grain_diameter 0): spheres of `liquid_friction`, no
//   rolling friction, no restitution, with velocity damping growing with the viscosity (below).
//   Not captured: pressure, incompressibility, viscous shear between layers, surface tension,
//   films and drops, splashing; the damping also slows free fall (a drag on every particle).
// - Jam-prone materials (cohesion class >= 1: low, medium, high; coffee powder, paper clips): a
//   short-range attraction between particles, cohesion_bond * class * the particle's weight
//   (standard gravity) at contact, falling linearly to 0 at a gap of cohesion_range * r, applied
//   as forces before each step (ParticleSet::applyForces). Not captured: interlocking of clips,
//   humidity, caking.

#include "decant/model/material_model.hpp"
#include "decant/sim/physics_world.hpp"

#include <string>

namespace decant {

/// Named settings of a particle fill; sources in the comments ("ours" with the reason).
struct ParticleOptions {
  int count = 600;                 ///< Ours: particles per fill; 600 run at ~0.8 simulated s per wall s with particleWorldOptions() (docs/physics_simulator.md).
  double packing_fraction = 0.6;   ///< Random packing of equal spheres, between random loose (~0.56) and random close (~0.64) packing.
  double rolling_resistance = 0.1; ///< Ours, DEM practice (0.05-0.3 makes spheres stand at the repose angles of angular grains): rolling torque / (normal force * radius).
  double liquid_friction = 0.05;   ///< Ours: liquid particles slide nearly freely but do not skate forever.
  double liquid_damping = 0.2;     ///< Ours: velocity damping of water-like liquids (viscosity <= viscous_reference) [fraction lost per second].
  double damping_per_decade = 0.15;///< Ours: extra damping per decade of viscosity above viscous_reference (sauce 2.5 Pa s: 0.71).
  double viscous_reference = 0.001;///< Viscosity of water at 20 C [Pa s].
  double max_damping = 0.9;        ///< Ours: damping cap, so a very viscous liquid still falls.
  double cohesion_bond = 1.0;      ///< Ours: peak attraction per cohesion class in particle weights (a granular Bond number; ~1 is where grains start to clump).
  double cohesion_range = 0.25;    ///< Ours: the attraction vanishes at this gap [fraction of the radius] (a liquid bridge's reach).
  double placement_gap = 0.05;     ///< Ours: lattice spacing 2 r (1 + gap); the jitter stays within the gap so no two particles overlap.
  std::string name = "particle";   ///< Body names are NAME_K, K = 0 .. count - 1.
};

/// The derived per-particle parameters of one material and fill.
struct ParticleMaterial {
  double radius = 0.0;          ///< [m].
  double mass = 0.0;            ///< Per particle [kg].
  double density = 0.0;         ///< Of a particle's solid [kg/m^3] (bulk_density / packing_fraction).
  SurfaceProperties surface;    ///< Per particle (square roots of the pair's coefficients, header comment).
  double linear_damping = 0.0;  ///< Bullet's velocity damping [fraction lost per second].
  double angular_damping = 0.0; ///< Bullet's angular velocity damping [fraction lost per second].
  double cohesion_force = 0.0;  ///< Attraction of two touching particles [N]; 0 without cohesion.
  double cohesion_range = 0.0;  ///< Gap at which the attraction vanishes [m].
  bool liquid = false;          ///< Modelled as a liquid (header comment).
};

/// True when the material is treated as a liquid: kind Liquid, viscosity > 0 or grain_diameter 0.
bool isLiquid(const MaterialModel& material);
/// True when the material is jam-prone (a solid of cohesion class >= 1), so its particles cohere.
bool isJamProne(const MaterialModel& material);

/// The particle parameters of `fill_mass` [kg] of `material` as options.count spheres. Throws
/// InvalidArgument("fill_mass") unless finite and > 0, ("material") for a bulk density <= 0,
/// friction < 0, restitution outside [0, 1] or a cohesion class outside 0..3, and
/// ("options.FIELD") for a bad option.
ParticleMaterial particleMaterial(const MaterialModel& material, double fill_mass, const ParticleOptions& options = {});

}  // namespace decant
