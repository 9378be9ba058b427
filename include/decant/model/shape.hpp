#pragma once
// Primitive collision geometry shared by the robot, container and scene models. Both collision
// worlds (FCL for planning, Bullet for validation) are built from these, never from each other.

#include "decant/core/pose.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace decant {

/// A primitive solid centred at its frame's origin; cylinders and capsules lie along z.
struct Shape {
  /// Which primitive this is.
  enum class Type { Box, Sphere, Cylinder, Capsule };

  Type type = Type::Box;
  /// Box: full extents (x, y, z). Sphere: (radius, 0, 0). Cylinder and capsule: (radius, length, 0),
  /// where a capsule's length is its straight segment and its hemispherical caps extend radius beyond.
  Vec3 size = Vec3::Zero();

  /// A box with full extents x, y, z.
  static Shape box(double x, double y, double z);
  /// A sphere of the given radius.
  static Shape sphere(double radius);
  /// A cylinder along z of the given radius and length.
  static Shape cylinder(double radius, double length);
  /// A capsule along z: a segment of the given length swept by a sphere of the given radius.
  static Shape capsule(double radius, double length);

  /// Radius of a sphere, cylinder or capsule.
  double radius() const { return size.x(); }
  /// Length of a cylinder or capsule (the capsule's straight part).
  double length() const { return size.y(); }
  /// This shape scaled by `scale` about its centre, then grown by `padding` metres on every surface.
  Shape inflated(double padding, double scale = 1.0) const;
  /// Axis-aligned half extents of the shape in its own frame.
  Vec3 halfExtents() const;
  /// Axis-aligned bounding box of the shape placed at `pose`.
  Eigen::AlignedBox3d boundingBox(const Pose& pose) const;
  /// Volume in m^3.
  double volume() const;
  /// True when `point`, in the shape's own frame, lies inside the solid or on its surface.
  bool contains(const Vec3& point) const;
};

/// Name of a shape type as used in model files: "box", "sphere", "cylinder", "capsule".
const char* toString(Shape::Type type);

/// A named shape placed in its owner's frame (a link, a container, a scene object).
struct CollisionShape {
  std::string name;              ///< Unique within its owner; used in reports.
  Shape shape;                   ///< The geometry.
  Pose origin = Pose::Identity();///< Pose of the shape in the owner's frame.
};

/// Where a shape placed at `position` in its owner's frame sits when its owner is scaled by `scale`
/// (a planning margin): heights scale about the owner's base plane z = 0, so a container scaled on
/// the table still stands on it, and the horizontal position stays, so a part far off the axis (a
/// handle, a spout) grows in place rather than moving away from the body.
Vec3 scaledPlacement(const Vec3& position, double scale);

/// True when both lists hold the same shapes (names, types, sizes and origins, exactly) in the same order.
bool sameShapes(const std::vector<CollisionShape>& a, const std::vector<CollisionShape>& b);

/// Bounding box of a set of shapes in their owner's frame (empty box when there are none).
Eigen::AlignedBox3d boundingBox(const std::vector<CollisionShape>& shapes);

}  // namespace decant
