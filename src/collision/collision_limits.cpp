#include "decant/collision/collision_limits.hpp"

#include "decant/core/error.hpp"

#include <cmath>
#include <sstream>

namespace decant {
namespace {

/// A number as the messages print it: 0.05, 1000, 1e+100.
std::string format(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// The reason a pose's translation is refused, or "" when it lies within the bound.
std::string translationProblem(const Pose& pose) {
  static const char* const kAxes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const double value = pose.translation()[i];
    if (std::abs(value) > kMaxCollisionCoordinate)
      return std::string("position ") + kAxes[i] + " " + format(value) + " m beyond the collision worlds' bound " +
             format(kMaxCollisionCoordinate) + " m";
  }
  return "";
}

}  // namespace

void requireCollidablePose(const Pose& pose, const std::string& argument) {
  requireValidPose(pose, argument.c_str());
  const std::string problem = translationProblem(pose);
  if (!problem.empty()) throw InvalidArgument(argument, problem);
}

void requireCollidableShape(const CollisionShape& shape, const std::string& owner, const std::string& argument) {
  const std::string where = owner + " shape '" + shape.name + "': ";
  const Shape& s = shape.shape;
  const auto check = [&](double value, const char* dimension, bool zero_allowed) {
    const std::string what = std::string(toString(s.type)) + " " + dimension + " " + format(value) + " m";
    if (!std::isfinite(value) || value < 0.0 || (value == 0.0 && !zero_allowed))
      throw InvalidArgument(argument, where + what + " is non-positive or non-finite");
    if (value > kMaxCollisionSize)
      throw InvalidArgument(argument,
                            where + what + " beyond the collision worlds' bound " + format(kMaxCollisionSize) + " m");
  };
  switch (s.type) {
    case Shape::Type::Box:
      check(s.size.x(), "size x", false);
      check(s.size.y(), "size y", false);
      check(s.size.z(), "size z", false);
      break;
    case Shape::Type::Sphere: check(s.radius(), "radius", false); break;
    case Shape::Type::Cylinder:
      check(s.radius(), "radius", false);
      check(s.length(), "length", false);
      break;
    case Shape::Type::Capsule:
      check(s.radius(), "radius", false);
      check(s.length(), "length", true);
      break;
  }
  if (!shape.origin.matrix().allFinite())
    throw InvalidArgument(argument, where + "origin has a NaN or infinite coefficient");
  if (!isValidPose(shape.origin))
    throw InvalidArgument(argument, where + "origin's rotation is not orthonormal with determinant +1");
  const std::string problem = translationProblem(shape.origin);
  if (!problem.empty()) throw InvalidArgument(argument, where + "origin " + problem);
}

}  // namespace decant
