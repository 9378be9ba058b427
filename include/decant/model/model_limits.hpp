#pragma once
// Bounds on every length, mass, count and name a model may hold. Beyond them a value describes
// nothing a robot pours with (a 1e100 m cup, a 60 KB name), so the model readers refuse it with a
// ModelError naming the file, line and field, as they refuse a NaN. Every shipped model lies far
// inside the defaults (docs/model_formats.md, "Limits").

#include <cstddef>
#include <string>

namespace decant {

/// What the model readers (containers, materials, scenes, robot descriptions) accept at most.
struct ModelLimits {
  /// Every length, coordinate, radius and size of a container, a material or a robot description,
  /// in the model's own frame [m]: a container beyond 10 m is no container (every shipped one
  /// lies within 0.27 m of its frame; bottle_tall is 0.264 m tall).
  double max_length = 10.0;
  /// Every length and coordinate of a scene, in the world frame [m]: a room, not a site; the
  /// service's ServiceLimits::max_coordinate is the same 100 m.
  double max_scene_length = 100.0;
  /// Every mass (a container's empty mass, a scene's fill mass and target amount) [kg]: seven
  /// times the iiwa14's 14 kg payload; the heaviest shipped container weighs 0.55 kg.
  double max_mass = 100.0;
  /// A material's bulk density [kg/m^3]: osmium, the densest element, has 22 590.
  double max_density = 25000.0;
  /// A liquid's dynamic viscosity [Pa s]: forty times peanut butter's ~250; nothing thicker pours
  /// (shipped: sauce, 2.5).
  double max_viscosity = 1e4;
  /// A material's friction coefficient: real pairs stay below ~1.5 (shipped at most 0.6).
  double max_friction = 10.0;
  /// Points of a polygon or polyline (a mouth, a footprint, the segments of a mouth circle) and
  /// entries of any other sequence: 1 mm apart around a 0.3 m rim (shipped at most 32).
  std::size_t max_points = 1024;
  /// Collision shapes of one container or scene object (shipped at most 3).
  std::size_t max_shapes = 256;
  /// Obstacles of one scene (shipped at most 1).
  std::size_t max_objects = 256;
  /// Bytes of a name or any other text, free-text descriptions and mapping keys included: the
  /// service's ServiceLimits::max_text_bytes.
  std::size_t max_name_bytes = 4096;
};

/// Throws InvalidArgument naming the field (`name` + ".max_length", ...) unless every bound is
/// finite and positive and every count at least 1.
void requireValidModelLimits(const ModelLimits& limits, const std::string& name = "limits");

}  // namespace decant
