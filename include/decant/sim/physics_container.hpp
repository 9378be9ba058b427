#pragma once
// A container for the physics world (issue 20): an open shell derived from the container model
// alone, so material (ParticleSet) can lie inside it and pour out of its mouth.
//
// What is modelled (container frame, z up; see docs/physics_simulator.md):
// - Walls: thin boxes of `wall_thickness` placed OUTSIDE the inner volume, so the inner volume
//   stays exactly as modelled (InnerGeometry): around a round footprint `round_segments` boxes
//   whose inner faces are tangent to the circle; around a polygon footprint one box per edge,
//   lengthened to the miter at convex corners so no gap opens; around a revolved `profile` a ring
//   of `round_segments` boxes per profile segment, tilted along it. They run from the inner bottom
//   (lengthened by the thickness to meet the plate) up to the inner top.
// - A bottom plate of the same thickness under the inner bottom (a cylinder under a round or
//   revolved footprint, strips under a polygon). With inner.bottom = 0 (most shipped models) the
//   shell therefore reaches wall_thickness below the model's base: place it by
//   boundingBox(shapes).min().z().
// - A lid where the mouth does not cover the inner top (bottles, cans, cartons): strips of
//   `lid_strip_width` across the top outline with the mouth cut out: a strip covers
//   the outline's extent over its width minus the mouth's chord along its middle line, so the
//   hole follows the mouth to about a strip's width (strips are aligned to the mouth's extent). Where the mouth
//   covers the top but for slivers (cups, mugs, bowls: lid_min_fraction) the top stays open.
// - The model's collision shapes that lie wholly outside the inner volume (its footprint column
//   between the inner bottom and top, by the shapes' horizontal outlines): a stem, a foot below a
//   raised bottom, a handle; they stay solid. Shapes overlapping the inner volume (the body, a
//   neck, a lid) or lying over the mouth above the inner top (a nozzle, which would plug it) are
//   replaced by the shell; no shape is cut.
//
// What is not modelled:
// - The real wall thickness and outer shape: the shell's outside is the inner volume grown by
//   wall_thickness (a mug's 4.5 mm wall becomes 4 mm, a can's 1 mm wall 4 mm).
// - Spouts: a mouth reaching beyond the inner top's outline (jug_measuring's spout, 13 mm beyond
//   its rim) would need a channel the model does not describe. Such a container is refused
//   (InvalidArgument("container.mouth")) unless `clip_spout` is set; then the mouth is clipped
//   to the outline and material leaves over the rim, later in a tilt than the flow model's lip at
//   the spout tip says. spoutReach() tells how far a mouth reaches out.
// - A rim wider than the inner outline all round (cup_paper's 39 mm rim over its 33 mm mean inner
//   radius): the walls stop at the inner outline, so material leaves over the inner outline.
// - A mouth below the inner top (a hole in a side wall): refused (InvalidArgument("container.mouth")).
// - Rounded insides (receiver_bowl's equivalent radius is a cylinder here, as in InnerVolume).

#include "decant/core/pose.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/shape.hpp"
#include "decant/sim/physics_world.hpp"

#include <string>
#include <vector>

namespace decant {

/// Named settings of a container shell (ours, with the reason for each).
struct PhysicsContainerOptions {
  double wall_thickness = 0.004;  ///< Ours: 4 mm, above the shipped particles' 2-4 mm radii so no particle tunnels at 2 ms steps, thin beside every inner radius.
  int round_segments = 24;        ///< Ours: boxes around a round footprint (15 deg each; the corners bulge 0.9 % of the radius outward, outside the inner volume).
  double lid_strip_width = 0.003; ///< Ours: width of a lid's strips [m]; the mouth's outline is followed to about this (a 6 mm nozzle gets two strips).
  double lid_min_piece = 0.0005;  ///< Ours: lid pieces narrower than this [m] are left out (slivers where a mouth polygon almost covers the top).
  double lid_min_fraction = 0.05; ///< Ours: no lid when it would cover less than this of the top (the slivers between a polygon rim and a round outline: receiver_plate's 32-gon leaves 1.6 %).
  double spout_tolerance = 0.002; ///< Ours: a spoutReach() up to this [m] counts as a rim (a polygon rim over a round outline).
  bool clip_spout = false;        ///< Accept a spouted mouth by clipping it to the outline (header comment); refused otherwise.
  SurfaceProperties surface{0.5, 0.0, 0.0, 0.1};  ///< Ours: glass/ceramic/plastic against dry goods: friction 0.5, restitution 0.1.
};

/// How a container body moves in the physics world.
enum class ContainerBodyKind {
  Dynamic,  ///< A rigid body of the container's empty_mass (a source held or standing).
  Static,   ///< Immovable (a receiver on the table).
  Kinematic ///< Moved along a prescribed path (PhysicsWorld::moveKinematicBody: a tilting rig).
};

/// A spout's reach [m]: how much farther the mouth's farthest point lies (horizontally) outside
/// the inner top's outline than its nearest does; 0 for a mouth on or inside the outline and for
/// a rim uniformly wider than it (a tapered cup's). Throws InvalidArgument("container.inner")
/// without inner geometry.
double spoutReach(const ContainerModel& container);

/// True when `point` (container frame) lies inside the inner volume as modelled (InnerGeometry:
/// prism or revolved profile) at least `clearance` [m] from its walls, bottom and top.
bool innerVolumeContains(const ContainerModel& container, const Vec3& point, double clearance = 0.0);

/// The shell's shapes in the container frame (header comment): walls "shell_wall_K", the plate
/// "shell_bottom[_K]", lid strips "shell_lid_K", then the kept collision shapes under their names.
/// Throws InvalidArgument("container.inner") without inner geometry, ("container.mouth") for an
/// empty mouth, one below the inner top or a refused spout, ("options.FIELD") for bad options.
std::vector<CollisionShape> containerShellShapes(const ContainerModel& container,
                                                 const PhysicsContainerOptions& options = {});

/// Adds the container's shell to `world` at `pose` (the container frame's world pose) as a rigid
/// body of its empty_mass or as a static body; returns the body id. Throws as
/// containerShellShapes and PhysicsWorld::addRigidBody / addStaticBody / addKinematicBody.
int addContainerBody(PhysicsWorld& world, const std::string& name, const ContainerModel& container, const Pose& pose,
                     ContainerBodyKind kind = ContainerBodyKind::Dynamic,
                     const PhysicsContainerOptions& options = {});

}  // namespace decant
