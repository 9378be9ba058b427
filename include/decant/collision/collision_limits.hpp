#pragma once
// What both collision worlds accept. Beyond some size the libraries' arithmetic stops being
// trustworthy without saying so (FCL reported no contact with a robot standing inside a cylinder
// of radius 1e100 m a client sent; Bullet already misses contacts with shapes of 1e20 m), so every
// shape and pose that enters a world (CollisionWorld, ValidationWorld) is held to the bounds here
// and refused with InvalidArgument naming the body and the shape.

#include "decant/core/pose.hpp"
#include "decant/model/shape.hpp"

#include <string>

namespace decant {

/// Largest box extent, radius or length either world accepts [m]. Measured by probing the
/// surfaces of boxes, spheres, cylinders and capsules at random orientations with small shapes
/// (tests/collision/collision_limits_test.cpp, tests/validation/validation_world_test.cpp): at
/// 1e3 m both worlds find every probe reaching 1 mm in and none stopping 1 mm short. Bullet's
/// GJK on a cylinder errs by about 1e-7 of its size: from 1e3 m it misses some 0.1 mm contacts,
/// at 1e4 m some 1 mm ones. FCL stayed exact to 1e7 m.
inline constexpr double kMaxCollisionSize = 1e3;

/// Largest |coordinate| of a pose either world accepts (an object, a shape's origin in its body,
/// an attachment, the robot base) [m]: ten times kMaxCollisionSize, so that a shape of that size
/// may stand anywhere around the robot. The same probes 8e3 m off the origin are judged as at the
/// origin (and still were at 1e6 m); the bound keeps well inside what was measured.
inline constexpr double kMaxCollisionCoordinate = 1e4;

/// Throws InvalidArgument(argument, "<owner> shape '<name>': cylinder radius 1e+100 m beyond the
/// collision worlds' bound 1000 m") unless every dimension the shape's type uses is finite,
/// positive (a capsule's length may be 0) and at most kMaxCollisionSize, and its origin passes
/// requireCollidablePose. `owner` names the body ("object 'shelf'", "link 'iiwa_link_3'").
void requireCollidableShape(const CollisionShape& shape, const std::string& owner, const std::string& argument);

/// Throws InvalidArgument(argument, ...) unless the pose is valid (requireValidPose) and every
/// coordinate of its translation lies within kMaxCollisionCoordinate.
void requireCollidablePose(const Pose& pose, const std::string& argument);

}  // namespace decant
