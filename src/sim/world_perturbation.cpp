#include "decant/sim/world_perturbation.hpp"

#include "decant/core/error.hpp"
#include "decant/model/inner_volume.hpp"

#include <algorithm>
#include <cmath>

namespace decant {
namespace {

void requireSpread(double value, const char* field, bool relative) {
  requireNonNegative(value, field);
  if (relative) require(value < 1.0, field, "must be below 1 (a relative spread)");
}

/// A factor uniform in [1 - spread, 1 + spread].
double factor(RandomStream& random, double spread) { return spread > 0.0 ? random.uniform(1.0 - spread, 1.0 + spread) : 1.0; }

/// A pose on the table moved horizontally and turned about the vertical.
Pose nudged(const Pose& pose, const PerturbationParameters& p, RandomStream& random) {
  Pose out = pose;
  const double dx = p.position_sigma * random.normal();
  const double dy = p.position_sigma * random.normal();
  const double turn = p.yaw_sigma * random.normal();
  out.translation() += Vec3(dx, dy, 0.0);
  out.linear() = Eigen::AngleAxisd(turn, Vec3::UnitZ()).toRotationMatrix() * pose.linear();
  return out;
}

/// How a length along `axis` (a unit vector in the container frame) scales under diag(s, s, sz).
double alongAxis(const Vec3& axis, double s, double sz) { return Vec3(s * axis.x(), s * axis.y(), sz * axis.z()).norm(); }

}  // namespace

PerturbationParameters PerturbationParameters::none() {
  PerturbationParameters p;
  p.position_sigma = p.yaw_sigma = p.dimension = p.fill = p.material = p.flow_constants = 0.0;
  p.scale_bias = p.scale_lag = 0.0;
  return p;
}

ContainerModel resizedContainer(const ContainerModel& container, double radial, double vertical) {
  require(std::isfinite(radial), "radial", "is not finite");
  require(std::isfinite(vertical), "vertical", "is not finite");
  const Eigen::AlignedBox3d& box = container.bounding_box;
  const double reach = std::max({std::abs(box.min().x()), std::abs(box.max().x()), std::abs(box.min().y()),
                                 std::abs(box.max().y())});
  const double height = box.sizes().z();
  require(reach > 0.0 && 1.0 + radial / reach > 0.0, "radial", "would shrink the container to nothing");
  require(height > 0.0 && 1.0 + vertical / height > 0.0, "vertical", "would shrink the container to nothing");
  const double s = 1.0 + radial / reach;
  const double sz = 1.0 + vertical / height;
  const Eigen::DiagonalMatrix<double, 3> scale(s, s, sz);

  ContainerModel out = container;
  for (CollisionShape& c : out.collision) {
    const Eigen::Matrix3d r = c.origin.linear();
    const double fx = alongAxis(r.col(0), s, sz), fy = alongAxis(r.col(1), s, sz), fz = alongAxis(r.col(2), s, sz);
    Shape& shape = c.shape;
    switch (shape.type) {
      case Shape::Type::Box: shape.size = Vec3(shape.size.x() * fx, shape.size.y() * fy, shape.size.z() * fz); break;
      case Shape::Type::Sphere: shape.size.x() *= (fx + fy + fz) / 3.0; break;
      case Shape::Type::Cylinder:
      case Shape::Type::Capsule:
        shape.size.x() *= 0.5 * (fx + fy);
        shape.size.y() *= fz;
        break;
    }
    c.origin.translation() = scale * c.origin.translation();
  }
  for (Vec3& m : out.mouth) m = scale * m;
  if (out.graspable) {
    GraspCylinder& g = *out.graspable;
    const Vec3 axis = (g.p2 - g.p1).norm() > 0.0 ? Vec3((g.p2 - g.p1).normalized()) : Vec3::UnitZ();
    // The width lies across the axis: it scales as the directions orthogonal to it do.
    const Vec3 across = std::abs(axis.z()) < 0.9 ? Vec3(axis.cross(Vec3::UnitZ()).normalized()) : Vec3::UnitX();
    g.width *= alongAxis(across, s, sz);
    g.p1 = scale * g.p1;
    g.p2 = scale * g.p2;
  }
  out.inner.radius *= s;
  for (Eigen::Vector2d& p : out.inner.footprint) p *= s;
  out.inner.height *= sz;
  out.inner.bottom *= sz;
  for (Eigen::Vector2d& p : out.inner.profile) p = Eigen::Vector2d(p.x() * s, p.y() * sz);
  out.inner.mouth_opening *= s;
  out.bounding_box = boundingBox(out.collision);
  return out;
}

TrueWorld perturbWorld(const Situation& told, const MaterialModel& material, double fill,
                       const FlowModelParameters& flow, const PerturbationParameters& p, RandomStream& random) {
  requireSpread(p.position_sigma, "parameters.position_sigma", false);
  requireSpread(p.yaw_sigma, "parameters.yaw_sigma", false);
  requireSpread(p.dimension, "parameters.dimension", false);
  requireSpread(p.fill, "parameters.fill", true);
  requireSpread(p.material, "parameters.material", true);
  requireSpread(p.flow_constants, "parameters.flow_constants", true);
  requireSpread(p.scale_bias, "parameters.scale_bias", false);
  requireSpread(p.scale_lag, "parameters.scale_lag", false);
  require(std::isfinite(fill) && fill >= 0.0, "fill", "must be a finite mass >= 0 [kg]");

  TrueWorld w;
  w.situation = told;
  if (!told.source_in_tool) w.situation.source_pose = nudged(told.source_pose, p, random);
  w.situation.receiver_pose = nudged(told.receiver_pose, p, random);
  const auto resize = [&](const ContainerModel& c) {
    const double radial = p.dimension > 0.0 ? random.uniform(-p.dimension, p.dimension) : 0.0;
    const double vertical = p.dimension > 0.0 ? random.uniform(-p.dimension, p.dimension) : 0.0;
    return p.dimension > 0.0 ? resizedContainer(c, radial, vertical) : c;
  };
  w.situation.source = resize(told.source);
  w.situation.receiver = resize(told.receiver);

  const double fill_factor = factor(random, p.fill);
  w.material = material;
  w.material.bulk_density *= factor(random, p.material);
  w.material.friction *= factor(random, p.material);
  const double viscosity_factor = factor(random, p.material);
  if (w.material.kind == MaterialKind::Liquid) w.material.viscosity *= viscosity_factor;
  const double capacity = InnerVolume(w.situation.source).capacity() * w.material.bulk_density;
  w.fill = std::min(fill * fill_factor, capacity);

  w.flow = flow;
  w.flow.weir_discharge *= factor(random, p.flow_constants);
  w.flow.beverloo_c *= factor(random, p.flow_constants);
  w.scale_bias = p.scale_bias > 0.0 ? random.uniform(-p.scale_bias, p.scale_bias) : 0.0;
  w.scale_lag = p.scale_lag;
  return w;
}

}  // namespace decant
