#include "decant/planners/stream_landing.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace decant {

double landingRadius(const StreamParameters& p, double mouth_opening) {
  return 0.5 * std::max(p.min_width, p.width_share * std::max(0.0, mouth_opening)) + p.margin;
}

Vec3 streamVelocity(const Vec3& normal, double speed) {
  if (normal.z() < 0.0) return speed * normal;  // facing down: along the normal
  const Eigen::Vector2d horizontal = normal.head<2>();
  if (horizontal.norm() < 1e-12) return Vec3::Zero();
  const Eigen::Vector2d h = speed * horizontal.normalized();
  return Vec3(h.x(), h.y(), 0.0);
}

Eigen::Vector2d ballisticLanding(const Vec3& lip, const Vec3& velocity, double z) {
  const double drop = lip.z() - z;
  if (drop <= 0.0) return lip.head<2>();
  // z(t) = lip_z + v_z t - g t^2 / 2 reaches z at the positive root.
  const double vz = velocity.z();
  const double t = (vz + std::sqrt(vz * vz + 2.0 * kGravity * drop)) / kGravity;
  return lip.head<2>() + t * velocity.head<2>();
}

MouthOutline MouthOutline::of(const ContainerModel& container, const Pose& pose) {
  require(container.mouth.size() >= 3, "container", "'" + container.name + "' has a mouth of fewer than 3 points");
  MouthOutline out;
  for (const Vec3& m : container.mouth) {
    const Vec3 w = pose * m;
    out.polygon.emplace_back(w.x(), w.y());
    out.centre += w.head<2>();
    out.height += w.z();
  }
  out.centre /= static_cast<double>(container.mouth.size());
  out.height /= static_cast<double>(container.mouth.size());
  return out;
}

double MouthOutline::clearance(const Eigen::Vector2d& point, double radius) const {
  bool inside = false;
  double nearest = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > point.y()) != (b.y() > point.y()) &&
        point.x() < (b.x() - a.x()) * (point.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
    const Eigen::Vector2d edge = b - a;
    const double t = std::clamp((point - a).dot(edge) / std::max(edge.squaredNorm(), 1e-18), 0.0, 1.0);
    nearest = std::min(nearest, (point - (a + t * edge)).norm());
  }
  return inside ? nearest - radius : -nearest - radius;
}

}  // namespace decant
