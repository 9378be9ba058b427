#pragma once
// A container as data: what to grasp, where the mouth is, how it collides, and the inner geometry
// the flow model needs. Sources are poured from; receivers are poured into (or spread onto).

#include "decant/model/model_limits.hpp"
#include "decant/model/shape.hpp"

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// Whether the container is poured from or into.
enum class ContainerRole { Source, Receiver };

/// The part of a container a parallel gripper may hold: a cylinder from p1 to p2 (seed 001 §7.2.1).
struct GraspCylinder {
  Vec3 p1 = Vec3::Zero(); ///< One end of the axis, container frame [m].
  Vec3 p2 = Vec3::Zero(); ///< Other end of the axis, container frame [m].
  double width = 0.0;     ///< Diameter the fingers close on [m].
};

/// Inner geometry for flow modelling (REFERENCE §5): a round or polygonal inner footprint.
struct InnerGeometry {
  double radius = 0.0;                 ///< Inner radius of a round body [m]; 0 when footprint is used.
  std::vector<Eigen::Vector2d> footprint; ///< Inner footprint polygon (x, y) [m]; empty for round bodies.
  double bottom = 0.0;                 ///< z of the inner bottom in the container frame [m] (raised: a stemmed glass).
  double height = 0.0;                 ///< Inner height from the bottom to the mouth [m].
  double mouth_opening = 0.0;          ///< Characteristic opening size of the mouth [m].
  /// Inner profile (r, z) of a revolved body, bottom to mouth [m]; when given, the inner volume
  /// at distance r from the axis spans the heights where the profile is at least r wide, and
  /// radius is the profile's widest (empty for prisms).
  std::vector<Eigen::Vector2d> profile;
};

/// One container model.
struct ContainerModel {
  std::string name;                     ///< Unique id ("cup_wide").
  std::string source_file;              ///< File it came from.
  ContainerRole role = ContainerRole::Source;
  std::optional<GraspCylinder> graspable;  ///< Required for sources.
  std::vector<Vec3> mouth;              ///< Mouth polygon, container frame, in order [m].
  std::vector<CollisionShape> collision;///< Collision primitives, container frame.
  Eigen::AlignedBox3d bounding_box;     ///< Computed from `collision`.
  double empty_mass = 0.0;              ///< [kg].
  InnerGeometry inner;                  ///< For the flow model.
  double initial_pouring_angle = 0.7853981633974483; ///< Tilt at the pouring location [rad]; REFERENCE §1 default 45 deg.

  /// Centroid of the mouth polygon in the container frame.
  Vec3 mouthCentre() const;
};

/// Loads one container YAML; throws ModelError naming file, line and field, also for a value
/// beyond `limits` (lengths up to limits.max_length), and InvalidArgument for invalid limits.
ContainerModel loadContainer(const std::string& path, const ModelLimits& limits = {});
/// Parses container YAML text; `source` names it in messages. See loadContainer.
ContainerModel parseContainer(const std::string& yaml_text, const std::string& source,
                              const ModelLimits& limits = {});

}  // namespace decant
