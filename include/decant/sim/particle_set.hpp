#pragma once
// A container's fill as particles in the physics world (issue 20): spheres of one material
// (particle_material.hpp) placed on a seeded, jittered lattice inside a container body's inner
// volume, their cohesion applied each step, and the truth about where the mass is.
//
// Placement: a face-centred cubic lattice of spacing 2 r (1 + placement_gap), in the container
// frame, over the inner volume (innerVolumeContains with a clearance of r (1 + gap)); the `count`
// sites lowest along the world vertical at the container's current pose are taken (ties: nearer
// the container's axis first), each moved by a uniform jitter of at most r gap / sqrt(3) per axis
// from RandomStream(seed). The particles start at rest; no two overlap and none touches a wall.
// The lattice holds 70-75 % of a shipped container's capacity at the default count (40 % of the
// 15 mm deep receiver_plate); fuller fills are refused.
//
// Stepping: the owner calls applyForces() before every world.step() (Bullet clears forces after
// a step), or step() / run(), which do both. Damping (liquids) is Bullet's and needs no call.
// Cohesion sums pair forces over particles sorted by x (a sweep), in a fixed order, so the same
// seed gives the same states bit for bit.

#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/sim/particle_material.hpp"
#include "decant/sim/physics_world.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace decant {

/// World settings for particle scenes (ours): PhysicsWorldOptions with 10 solver iterations, which
/// runs a 600-particle fill about 2.3 times faster than the default 40 (docs/physics_simulator.md);
/// the particle tests hold at this setting.
PhysicsWorldOptions particleWorldOptions();

/// Particles of one material in a physics world. Keeps a reference to the world: the world
/// outlives the set.
class ParticleSet {
public:
  /// Fills the container body `container_body` (its shell from `container`, at its current pose)
  /// with `fill_mass` [kg] of `material` as options.count spheres. Throws InvalidArgument
  /// ("container_body") for an unknown body, ("fill_mass") for more than the inner capacity holds
  /// at the bulk density or more particles than fit the lattice, ("options.name") when a particle's
  /// name is taken, and as particleMaterial(); a refusal adds no body.
  ParticleSet(PhysicsWorld& world, int container_body, const ContainerModel& container, const MaterialModel& material,
              double fill_mass, std::uint64_t seed, const ParticleOptions& options = {});

  /// Applies the cohesion forces for the next step (none for cohesionless materials).
  void applyForces();
  /// applyForces(), then one world step.
  void step();
  /// step() for ceil(seconds / time step) steps.
  void run(double seconds);

  /// Number of particles.
  int count() const;
  /// Body id of particle i (0 .. count - 1); throws InvalidArgument("particle") out of range.
  int body(int particle) const;
  /// Body ids of all particles.
  const std::vector<int>& bodies() const;
  /// World position of particle i's centre [m]; throws as body().
  Vec3 position(int particle) const;
  /// The particle parameters.
  const ParticleMaterial& material() const;
  /// Total particle mass [kg] (the fill mass).
  double totalMass() const;
  /// Mass whose particle centres lie in `container`'s inner volume on body `container_body`, in
  /// its frame at its current pose [kg]. Throws InvalidArgument("container_body").
  double massInside(int container_body, const ContainerModel& container) const;
  /// totalMass() - massInside(): what is anywhere else (spilled, poured) [kg].
  double massOutside(int container_body, const ContainerModel& container) const;
  /// Mass whose centres lie below world height `height` [m] moving slower than `max_speed` [m/s].
  double massBelow(double height, double max_speed = std::numeric_limits<double>::infinity()) const;
  /// The smallest distance between two particle centres [m] (infinity for one particle).
  double minimumSeparation() const;

private:
  PhysicsWorld& world_;
  ParticleMaterial material_;
  std::vector<int> bodies_;
  std::vector<int> order_;  // particle indices sorted by x (cohesion sweep)
};

}  // namespace decant
