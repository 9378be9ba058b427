#include "decant/model/container_rim.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace decant {
namespace {

/// True when `point` (container frame) lies inside any of the container's collision shapes.
bool solidAt(const ContainerModel& c, const Vec3& point) {
  for (const CollisionShape& s : c.collision)
    if (s.shape.contains(s.origin.inverse(Eigen::Isometry) * point)) return true;
  return false;
}

/// Where the ray from `centre` along `direction` (both in xy) leaves the mouth polygon: the
/// farthest crossing, with the crossed edge's outward normal; false when it crosses none.
bool mouthCrossing(const std::vector<Vec3>& mouth, const Vec3& centre, const Eigen::Vector2d& direction, Vec3& point,
                   Eigen::Vector2d& normal) {
  bool found = false;
  double best = -1.0;
  const std::size_t n = mouth.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = mouth[i];
    const Vec3& b = mouth[(i + 1) % n];
    const Eigen::Vector2d e = (b - a).head<2>();
    const Eigen::Vector2d w = (a - centre).head<2>();
    const double denominator = direction.x() * e.y() - direction.y() * e.x();
    if (std::abs(denominator) < 1e-12) continue;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denominator;   // along the ray
    const double s = (w.x() * direction.y() - w.y() * direction.x()) / denominator;  // along the edge
    if (t <= 0.0 || s < -1e-9 || s > 1.0 + 1e-9 || t <= best) continue;
    best = t;
    found = true;
    point = a + std::clamp(s, 0.0, 1.0) * (b - a);
    normal = Eigen::Vector2d(e.y(), -e.x()).normalized();
    if (normal.dot(direction) < 0.0) normal = -normal;
  }
  return found;
}

}  // namespace

std::optional<RimSite> ContainerRim::at(double angle) const {
  if (sites.empty() || spacing <= 0.0) return std::nullopt;
  // The samples lie at k * spacing; find the two about `angle` and whether both qualified.
  const double wrapped = angle - 2.0 * kPi * std::floor(angle / (2.0 * kPi));
  const auto samples = static_cast<long>(std::lround(2.0 * kPi / spacing));
  const long below = static_cast<long>(std::floor(wrapped / spacing)) % samples;
  const long above = (below + 1) % samples;
  const RimSite* lo = nullptr;
  const RimSite* hi = nullptr;
  for (const RimSite& s : sites) {
    const long k = std::lround(s.angle / spacing) % samples;
    if (k == below) lo = &s;
    if (k == above) hi = &s;
  }
  if (lo == nullptr || hi == nullptr) return std::nullopt;
  const double t = std::clamp(wrapped / spacing - std::floor(wrapped / spacing), 0.0, 1.0);
  RimSite site;
  site.angle = wrapped;
  site.point = (1.0 - t) * lo->point + t * hi->point;
  site.outward = ((1.0 - t) * lo->outward + t * hi->outward).normalized();
  site.wall = (1.0 - t) * lo->wall + t * hi->wall;
  site.depth = std::min(lo->depth, hi->depth);
  return site;
}

ContainerRim containerRim(const ContainerModel& c, const RimOptions& o) {
  require(o.samples >= 8 && o.samples <= 3600, "options.samples", "must be in [8, 3600]");
  using Option = std::pair<double, const char*>;
  for (const auto& [value, name] : {Option{o.max_wall, "options.max_wall"}, Option{o.probe_depth, "options.probe_depth"},
                                    Option{o.step, "options.step"}, Option{o.min_depth, "options.min_depth"},
                                    Option{o.max_depth, "options.max_depth"},
                                    Option{o.face_clearance, "options.face_clearance"}})
    require(std::isfinite(value) && value > 0.0, name, "must be positive and finite");
  require(o.min_depth <= o.max_depth, "options.min_depth", "must not exceed options.max_depth");
  ContainerRim rim;
  rim.spacing = 2.0 * kPi / static_cast<double>(o.samples);
  if (c.mouth.size() < 3 || c.collision.empty()) {
    rim.why_none = "it has no mouth polygon and collision body to find a rim on";
    return rim;
  }
  const Vec3 centre = c.mouthCentre();
  const double top = boundingBox(c.collision).max().z();
  int no_wall = 0, thick = 0, covered = 0, shallow = 0;
  for (int k = 0; k < o.samples; ++k) {
    const double angle = rim.spacing * static_cast<double>(k);
    Vec3 edge = Vec3::Zero();
    Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
    if (!mouthCrossing(c.mouth, centre, Eigen::Vector2d(std::cos(angle), std::sin(angle)), edge, normal)) {
      ++no_wall;
      continue;
    }
    const Vec3 n(normal.x(), normal.y(), 0.0);
    // The wall along the normal, just below the edge: where the solid starts (at once for a solid
    // body, a little out for a hollow one) and where it ends.
    const Vec3 probe = edge - o.probe_depth * Vec3::UnitZ();
    const double reach = o.max_wall + 2.0 * o.step + o.face_clearance;
    double entry = -1.0, exit = -1.0;
    for (double d = 0.0; d <= reach; d += o.step) {
      const bool solid = solidAt(c, probe + d * n);
      if (solid && entry < 0.0) entry = d;
      if (!solid && entry >= 0.0) {
        exit = d;
        break;
      }
    }
    if (entry < 0.0 || entry > o.face_clearance + o.step) {
      ++no_wall;
      continue;
    }
    if (exit < 0.0 || exit - entry > o.max_wall) {
      ++thick;
      continue;
    }
    RimSite site;
    site.angle = angle;
    site.wall = exit - entry;
    site.outward = n;
    site.point = edge + 0.5 * (entry + exit) * n;
    const Vec3 outer = edge + (exit + o.face_clearance) * n;
    const Vec3 inner = edge + std::max(0.0, entry - o.face_clearance) * n;
    // Open above: nothing over the wall or either finger's side of it.
    bool open = true;
    for (double z = edge.z() + o.step; z <= top + 0.01 && open; z += 4.0 * o.step)
      for (const Vec3& column : {site.point, outer, inner})
        if (solidAt(c, Vec3(column.x(), column.y(), z))) open = false;
    if (!open) {
      ++covered;
      continue;
    }
    // Free below the rim: the outer face (and a hollow wall's inner face) clear, and inside no
    // deeper than the inner bottom.
    const double inside = std::max(0.0, edge.z() - c.inner.bottom);
    double depth = 0.0;
    for (double d = o.step; d <= std::min(o.max_depth, inside) + 1e-12; d += o.step) {
      const Vec3 down = -d * Vec3::UnitZ();
      if (solidAt(c, outer + down) || (entry > 0.0 && solidAt(c, inner + down))) break;
      depth = d;
    }
    if (depth < o.min_depth) {
      ++shallow;
      continue;
    }
    site.depth = depth;
    rim.sites.push_back(site);
  }
  if (rim.sites.empty()) {
    rim.why_none = "no place on its rim can be gripped from above (of " + std::to_string(o.samples) +
                   " directions: " + std::to_string(no_wall) + " find no wall at the mouth's edge, " +
                   std::to_string(thick) + " a wall thicker than " + std::to_string(static_cast<int>(std::lround(1e3 * o.max_wall))) + " mm, " +
                   std::to_string(covered) + " something above the wall, " + std::to_string(shallow) +
                   " less than " + std::to_string(static_cast<int>(std::lround(1e3 * o.min_depth))) + " mm free below the rim)";
  }
  return rim;
}

}  // namespace decant
