#include "decant/model/shape.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {
Shape make(Shape::Type type, const Vec3& size) {
  Shape shape;
  shape.type = type;
  shape.size = size;
  return shape;
}
}  // namespace

Shape Shape::box(double x, double y, double z) { return make(Type::Box, Vec3(x, y, z)); }
Shape Shape::sphere(double radius) { return make(Type::Sphere, Vec3(radius, 0.0, 0.0)); }
Shape Shape::cylinder(double radius, double length) { return make(Type::Cylinder, Vec3(radius, length, 0.0)); }
Shape Shape::capsule(double radius, double length) { return make(Type::Capsule, Vec3(radius, length, 0.0)); }

Shape Shape::inflated(double padding, double scale) const {
  require(std::isfinite(padding) && padding >= 0.0, "padding", "must be finite and >= 0");
  require(std::isfinite(scale) && scale > 0.0, "scale", "must be finite and > 0");
  Shape out = *this;
  switch (type) {
    case Type::Box: out.size = size * scale + Vec3::Constant(2.0 * padding); break;
    case Type::Sphere: out.size.x() = size.x() * scale + padding; break;
    case Type::Cylinder:
      out.size.x() = size.x() * scale + padding;
      out.size.y() = size.y() * scale + 2.0 * padding;
      break;
    case Type::Capsule:  // the caps grow with the radius; the segment only scales
      out.size.x() = size.x() * scale + padding;
      out.size.y() = size.y() * scale;
      break;
  }
  return out;
}

Vec3 Shape::halfExtents() const {
  switch (type) {
    case Type::Box: return 0.5 * size;
    case Type::Sphere: return Vec3::Constant(size.x());
    case Type::Cylinder: return Vec3(size.x(), size.x(), 0.5 * size.y());
    case Type::Capsule: return Vec3(size.x(), size.x(), 0.5 * size.y() + size.x());
  }
  return Vec3::Zero();
}

Eigen::AlignedBox3d Shape::boundingBox(const Pose& pose) const {
  // Box: |R| h. Round shapes: tighter per-axis bounds from the axis direction.
  const Eigen::Matrix3d& r = pose.linear();
  Vec3 half;
  if (type == Type::Box || type == Type::Sphere) {
    half = r.cwiseAbs() * halfExtents();
  } else {
    const Vec3 axis = r.col(2);
    const double radius = size.x();
    const double half_length = 0.5 * size.y();
    for (int i = 0; i < 3; ++i) {
      const double disc = type == Type::Capsule ? radius : radius * std::sqrt(std::max(0.0, 1.0 - axis[i] * axis[i]));
      half[i] = std::abs(axis[i]) * half_length + disc;
    }
  }
  return Eigen::AlignedBox3d(pose.translation() - half, pose.translation() + half);
}

double Shape::volume() const {
  switch (type) {
    case Type::Box: return size.x() * size.y() * size.z();
    case Type::Sphere: return 4.0 / 3.0 * kPi * std::pow(size.x(), 3);
    case Type::Cylinder: return kPi * size.x() * size.x() * size.y();
    case Type::Capsule: return kPi * size.x() * size.x() * size.y() + 4.0 / 3.0 * kPi * std::pow(size.x(), 3);
  }
  return 0.0;
}

bool Shape::contains(const Vec3& point) const {
  switch (type) {
    case Type::Box: return (point.cwiseAbs() - halfExtents()).maxCoeff() <= 0.0;
    case Type::Sphere: return point.norm() <= size.x();
    case Type::Cylinder: return std::abs(point.z()) <= 0.5 * size.y() && point.head<2>().norm() <= size.x();
    case Type::Capsule: {
      const double along = std::clamp(point.z(), -0.5 * size.y(), 0.5 * size.y());
      return (point - Vec3(0.0, 0.0, along)).norm() <= size.x();
    }
  }
  return false;
}

const char* toString(Shape::Type type) {
  switch (type) {
    case Shape::Type::Box: return "box";
    case Shape::Type::Sphere: return "sphere";
    case Shape::Type::Cylinder: return "cylinder";
    case Shape::Type::Capsule: return "capsule";
  }
  return "?";
}

Eigen::AlignedBox3d boundingBox(const std::vector<CollisionShape>& shapes) {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& s : shapes) box.extend(s.shape.boundingBox(s.origin));
  return box;
}

bool sameShapes(const std::vector<CollisionShape>& a, const std::vector<CollisionShape>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].shape.type != b[i].shape.type || a[i].shape.size != b[i].shape.size ||
        a[i].origin.matrix() != b[i].origin.matrix())
      return false;
  }
  return true;
}

Vec3 scaledPlacement(const Vec3& position, double scale) {
  return Vec3(position.x(), position.y(), position.z() * scale);
}

}  // namespace decant
