// A container's open shell for the physics world (physics_container.hpp): walls, plate and lid as
// thin boxes outside the inner volume, the mouth cut out of the lid by strips, and the model's
// collision shapes that keep clear of the inner volume. Plain geometry; no Bullet here.

#include "decant/sim/physics_container.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace decant {
namespace {

using Vec2 = Eigen::Vector2d;
using Interval = std::pair<double, double>;
using Intervals = std::vector<Interval>;

constexpr double kTiny = 1e-9;          // [m]: positions closer than this coincide
constexpr int kOutlineSegments = 32;    // circumscribed polygon of a round shape's outline
constexpr double kMaxMiter = 4.0;       // a corner's lengthening is at most this many thicknesses

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double signedArea(const std::vector<Vec2>& polygon) {
  double area = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) area += cross(polygon[i], polygon[(i + 1) % polygon.size()]);
  return 0.5 * area;
}

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& polygon) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()))
      inside = !inside;
  }
  return inside;
}

double segmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

double polygonEdgeDistance(const Vec2& p, const std::vector<Vec2>& polygon) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i)
    d = std::min(d, segmentDistance(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  return d;
}

/// True when segments ab and cd cross at a point interior to both.
bool properlyCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > kTiny * kTiny && d2 < -kTiny * kTiny) || (d1 < -kTiny * kTiny && d2 > kTiny * kTiny)) &&
         ((d3 > kTiny * kTiny && d4 < -kTiny * kTiny) || (d3 < -kTiny * kTiny && d4 > kTiny * kTiny));
}

/// True when two simple polygons share interior points (touching edges do not count).
bool polygonsOverlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (properlyCross(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  const auto strictlyInside = [](const Vec2& p, const std::vector<Vec2>& polygon) {
    return pointInPolygon(p, polygon) && polygonEdgeDistance(p, polygon) > kTiny;
  };
  for (const Vec2& p : a)
    if (strictlyInside(p, b)) return true;
  for (const Vec2& p : b)
    if (strictlyInside(p, a)) return true;
  // Equal polygons or ones meeting only at vertices: test a's centroid.
  Vec2 centre = Vec2::Zero();
  for (const Vec2& p : a) centre += p;
  centre /= static_cast<double>(a.size());
  return strictlyInside(centre, b) && strictlyInside(centre, a);
}

/// The inner top's outline: a circle (polygon empty) or the footprint polygon.
struct Outline {
  double radius = 0.0;
  std::vector<Vec2> polygon;
};

Outline topOutline(const InnerGeometry& inner) {
  if (!inner.profile.empty()) return {inner.profile.back().x(), {}};
  if (!inner.footprint.empty()) return {0.0, inner.footprint};
  return {inner.radius, {}};
}

double topOf(const InnerGeometry& inner) {
  return inner.profile.empty() ? inner.bottom + inner.height : inner.profile.back().y();
}

void requireInnerGeometry(const ContainerModel& container) {
  const InnerGeometry& in = container.inner;
  require(std::isfinite(in.bottom) && std::isfinite(in.height) && in.height > 0.0, "container.inner",
          "'" + container.name + "' needs a finite bottom and a height > 0");
  if (!in.profile.empty()) {
    require(in.profile.size() >= 2 && in.footprint.empty(), "container.inner",
            "'" + container.name + "': a profile needs at least 2 points and no footprint");
    double widest = 0.0;
    for (std::size_t i = 0; i < in.profile.size(); ++i) {
      require(in.profile[i].allFinite() && in.profile[i].x() >= 0.0, "container.inner",
              "'" + container.name + "': profile radii must be finite and >= 0");
      require(i == 0 || in.profile[i].y() >= in.profile[i - 1].y(), "container.inner",
              "'" + container.name + "': profile heights must not decrease");
      widest = std::max(widest, in.profile[i].x());
    }
    require(widest > 0.0 && in.profile.back().x() > 0.0, "container.inner",
            "'" + container.name + "': the profile needs a width and a mouth radius > 0");
  } else if (!in.footprint.empty()) {
    require(in.footprint.size() >= 3, "container.inner", "'" + container.name + "': a footprint needs 3 points");
    for (const Vec2& p : in.footprint)
      require(p.allFinite(), "container.inner", "'" + container.name + "': footprint points must be finite");
    require(std::abs(signedArea(in.footprint)) > 0.0, "container.inner",
            "'" + container.name + "': the footprint has no area");
  } else {
    require(std::isfinite(in.radius) && in.radius > 0.0, "container.inner",
            "'" + container.name + "' has neither a radius nor a footprint");
  }
}

void requireOptions(const PhysicsContainerOptions& o) {
  require(std::isfinite(o.wall_thickness) && o.wall_thickness > 0.0 && o.wall_thickness <= 0.05,
          "options.wall_thickness", "must lie in (0, 0.05] m");
  require(o.round_segments >= 3 && o.round_segments <= 360, "options.round_segments", "must lie in [3, 360]");
  require(std::isfinite(o.lid_strip_width) && o.lid_strip_width > 0.0 && o.lid_strip_width <= 0.05,
          "options.lid_strip_width", "must lie in (0, 0.05] m");
  requireNonNegative(o.lid_min_piece, "options.lid_min_piece");
  requireNonNegative(o.spout_tolerance, "options.spout_tolerance");
  require(std::isfinite(o.lid_min_fraction) && o.lid_min_fraction >= 0.0 && o.lid_min_fraction < 1.0,
          "options.lid_min_fraction", "must lie in [0, 1)");
}

/// The x intervals where the horizontal line at y crosses the outline's inside.
Intervals chords(const Outline& outline, double y) {
  Intervals out;
  if (outline.polygon.empty()) {
    if (std::abs(y) < outline.radius) {
      const double half = std::sqrt(outline.radius * outline.radius - y * y);
      out.emplace_back(-half, half);
    }
    return out;
  }
  std::vector<double> xs;
  const auto& poly = outline.polygon;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > y) != (b.y() > y)) xs.push_back(a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t k = 0; k + 1 < xs.size(); k += 2) out.emplace_back(xs[k], xs[k + 1]);
  return out;
}

/// `cover` minus the sorted, disjoint `holes`.
Intervals subtract(const Interval& cover, const Intervals& holes) {
  Intervals out;
  double from = cover.first;
  for (const Interval& h : holes) {
    if (h.second <= from) continue;
    if (h.first >= cover.second) break;
    if (h.first > from) out.emplace_back(from, h.first);
    from = std::max(from, h.second);
  }
  if (cover.second > from) out.emplace_back(from, cover.second);
  return out;
}

/// y range of an outline.
Interval yRange(const Outline& outline) {
  if (outline.polygon.empty()) return {-outline.radius, outline.radius};
  Interval r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Vec2& p : outline.polygon) r = {std::min(r.first, p.y()), std::max(r.second, p.y())};
  return r;
}

/// Horizontal strips covering `outline` (grown by `grow` at each strip's ends) minus `hole` (a
/// polygon; empty: none) as boxes of thickness `thickness` between z0 and z0 + thickness; each
/// strip's hole is the hole's chord along the strip's middle line. `area` gets the covered area.
std::vector<CollisionShape> strips(const Outline& outline, const std::vector<Vec2>& hole, double z0, double thickness,
                                   double width, double grow, double min_piece, const std::string& name, double& area) {
  area = 0.0;
  const Interval range = yRange(outline);
  std::vector<double> edges{range.first};
  if (!hole.empty()) {
    const Interval h = yRange(Outline{0.0, hole});
    const double m0 = std::clamp(h.first, range.first, range.second), m1 = std::clamp(h.second, range.first, range.second);
    edges.push_back(m0);
    edges.push_back(m1);
  }
  edges.push_back(range.second);
  std::vector<double> ys;  // strip boundaries
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    const double len = edges[k + 1] - edges[k];
    if (len <= kTiny) continue;
    const int n = std::max(1, static_cast<int>(std::ceil(len / width - 1e-9)));
    for (int i = 0; i < n; ++i) ys.push_back(edges[k] + len * i / n);
  }
  ys.push_back(range.second);

  std::vector<double> vertex_ys;
  for (const Vec2& p : outline.polygon) vertex_ys.push_back(p.y());
  for (const Vec2& p : hole) vertex_ys.push_back(p.y());
  if (outline.polygon.empty()) vertex_ys.push_back(0.0);  // a circle is widest at y = 0

  std::vector<CollisionShape> out;
  for (std::size_t k = 0; k + 1 < ys.size(); ++k) {
    const double ya = ys[k], yb = ys[k + 1];
    if (yb - ya <= kTiny) continue;
    std::vector<double> samples{ya + kTiny, yb - kTiny};
    for (double v : vertex_ys)
      if (v > ya + kTiny && v < yb - kTiny) samples.insert(samples.end(), {v - kTiny, v, v + kTiny});
    // The strip covers the outline's extent over its width, minus the mouth's chords at its middle.
    Interval cover{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (double y : samples)
      for (const Interval& c : chords(outline, y)) cover = {std::min(cover.first, c.first), std::max(cover.second, c.second)};
    if (!(cover.second > cover.first)) continue;
    const Intervals holes = hole.empty() ? Intervals{} : chords(Outline{0.0, hole}, 0.5 * (ya + yb));
    for (Interval piece : subtract(cover, holes)) {
      if (piece.second - piece.first < min_piece) continue;
      area += (piece.second - piece.first) * (yb - ya);
      // A piece reaching the outline's edge reaches on into the walls.
      if (piece.first == cover.first) piece.first -= grow;
      if (piece.second == cover.second) piece.second += grow;
      CollisionShape s;
      s.name = name + "_" + std::to_string(out.size());
      s.shape = Shape::box(piece.second - piece.first, yb - ya, thickness);
      s.origin = Pose::Identity();
      s.origin.translation() = Vec3(0.5 * (piece.first + piece.second), 0.5 * (ya + yb), z0 + 0.5 * thickness);
      out.push_back(s);
    }
  }
  return out;
}

/// Lengthening of a box at a corner where the path turns from direction `in` to `out` (unit):
/// to the miter at a convex (left) turn, none at a concave one.
double miter(const Vec2& in, const Vec2& out, double thickness) {
  if (cross(in, out) <= 0.0) return 0.0;
  const double turn = std::atan2(cross(in, out), in.dot(out));
  return std::min(kMaxMiter * thickness, thickness * std::tan(0.5 * turn));
}

/// The revolved walls of a path of (r, z) points (bottom to top, the inside on the left): per
/// segment `segments` boxes around the axis; `before` and `after` are the directions of the
/// plate and lid the path meets (zero: none).
void revolvedWalls(const std::vector<Vec2>& path, const Vec2& before, const Vec2& after, double t, int segments,
                   std::vector<CollisionShape>& out) {
  std::vector<Vec2> points;
  for (const Vec2& p : path)
    if (points.empty() || (p - points.back()).norm() > kTiny) points.push_back(p);
  std::vector<Vec2> dirs;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) dirs.push_back((points[i + 1] - points[i]).normalized());
  const double half_angle = kPi / segments;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Vec2& s = dirs[i];
    const double ext0 = i > 0 ? miter(dirs[i - 1], s, t) : (before.isZero() ? 0.0 : miter(before, s, t));
    const double ext1 = i + 1 < dirs.size() ? miter(s, dirs[i + 1], t) : (after.isZero() ? 0.0 : miter(s, after, t));
    const Vec2 n(s.y(), -s.x());  // outward
    const Vec2 a = points[i] - ext0 * s, b = points[i + 1] + ext1 * s;
    const double length = (b - a).norm();
    const Vec2 centre = 0.5 * (a + b) + 0.5 * t * n;
    const double reach = std::max(a.x(), b.x()) + t;  // the box's farthest radius, about
    if (reach <= 0.0) continue;
    const double width = 2.0 * reach * std::tan(half_angle) * 1.01;  // the outer faces overlap a little
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * half_angle * k;
      const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
      const Vec3 tangent(-std::sin(phi), std::cos(phi), 0.0);
      const Vec3 normal = n.x() * radial + Vec3(0.0, 0.0, n.y());
      const Vec3 along = s.x() * radial + Vec3(0.0, 0.0, s.y());
      CollisionShape box;
      box.name = "shell_wall_" + std::to_string(out.size());
      box.shape = Shape::box(t, width, length);
      box.origin = Pose::Identity();
      box.origin.linear().col(0) = normal;
      box.origin.linear().col(1) = tangent;
      box.origin.linear().col(2) = along;
      box.origin.translation() = centre.x() * radial + Vec3(0.0, 0.0, centre.y());
      out.push_back(box);
    }
  }
}

/// The walls around a footprint polygon: one box per edge, outside, from z0 to z1.
void polygonWalls(std::vector<Vec2> polygon, double z0, double z1, double t, std::vector<CollisionShape>& out) {
  if (signedArea(polygon) < 0.0) std::reverse(polygon.begin(), polygon.end());  // counter-clockwise: inside on the left
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    if ((b - a).norm() <= kTiny) continue;
    const Vec2 d = (b - a).normalized();
    // Neighbouring edge directions (skipping repeated points).
    Vec2 prev = d, next = d;
    for (std::size_t k = 1; k < n; ++k) {
      const Vec2 e = polygon[(i + n - k + 1) % n] - polygon[(i + n - k) % n];
      if (e.norm() > kTiny) { prev = e.normalized(); break; }
    }
    for (std::size_t k = 1; k < n; ++k) {
      const Vec2 e = polygon[(i + k + 1) % n] - polygon[(i + k) % n];
      if (e.norm() > kTiny) { next = e.normalized(); break; }
    }
    const double ext0 = miter(prev, d, t), ext1 = miter(d, next, t);
    const Vec2 normal(d.y(), -d.x());
    const Vec2 p0 = a - ext0 * d, p1 = b + ext1 * d;
    const Vec2 centre = 0.5 * (p0 + p1) + 0.5 * t * normal;
    CollisionShape box;
    box.name = "shell_wall_" + std::to_string(out.size());
    box.shape = Shape::box((p1 - p0).norm(), t, z1 - z0);
    box.origin = Pose::Identity();
    box.origin.linear() = Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Vec3::UnitZ()).toRotationMatrix();
    box.origin.translation() = Vec3(centre.x(), centre.y(), 0.5 * (z0 + z1));
    out.push_back(box);
  }
}

/// A shape's outline seen from above (container frame): exact for spheres, upright round shapes
/// and boxes turned about z, else its bounding rectangle.
std::vector<Vec2> horizontalOutline(const CollisionShape& s) {
  const Eigen::Matrix3d& r = s.origin.linear();
  const Vec2 c = s.origin.translation().head<2>();
  const bool upright = std::abs(r(2, 2)) > 1.0 - 1e-12;
  std::vector<Vec2> out;
  if (s.shape.type == Shape::Type::Sphere || (upright && s.shape.type != Shape::Type::Box)) {
    const double rho = s.shape.radius() / std::cos(kPi / kOutlineSegments);
    for (int k = 0; k < kOutlineSegments; ++k) {
      const double phi = 2.0 * kPi * k / kOutlineSegments;
      out.push_back(c + rho * Vec2(std::cos(phi), std::sin(phi)));
    }
    return out;
  }
  if (upright) {
    const Vec3 h = 0.5 * s.shape.size;
    for (const Vec2& sign : {Vec2(1, 1), Vec2(-1, 1), Vec2(-1, -1), Vec2(1, -1)})
      out.push_back(c + (r * Vec3(sign.x() * h.x(), sign.y() * h.y(), 0.0)).head<2>());
    return out;
  }
  const Eigen::AlignedBox3d box = s.shape.boundingBox(s.origin);
  out = {Vec2(box.min().x(), box.min().y()), Vec2(box.max().x(), box.min().y()), Vec2(box.max().x(), box.max().y()),
         Vec2(box.min().x(), box.max().y())};
  return out;
}

/// True when the shape reaches into the inner volume's column between its bottom and top, or
/// lies over the mouth above the inner top (a nozzle, a cap), where it would plug the mouth.
bool replacedByShell(const CollisionShape& s, const InnerGeometry& inner, const std::vector<Vec2>& mouth) {
  const Eigen::AlignedBox3d box = s.shape.boundingBox(s.origin);
  const std::vector<Vec2> outline = horizontalOutline(s);
  if (box.max().z() > topOf(inner) - kTiny && polygonsOverlap(outline, mouth)) return true;
  if (box.max().z() <= inner.bottom + kTiny || box.min().z() >= topOf(inner) - kTiny) return false;
  if (!inner.footprint.empty()) return polygonsOverlap(outline, inner.footprint);
  const double radius = inner.radius > 0.0 ? inner.radius : topOutline(inner).radius;  // a profile: its widest
  if (pointInPolygon(Vec2::Zero(), outline)) return true;
  return polygonEdgeDistance(Vec2::Zero(), outline) < radius - kTiny;
}

/// The radius of a revolved inner volume at height z (the widest of the profile's segments there).
double profileRadiusAt(const std::vector<Vec2>& profile, double z, bool& inside) {
  double r = -1.0;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Vec2& a = profile[i];
    const Vec2& b = profile[i + 1];
    if (z < a.y() || z > b.y()) continue;
    const double dz = b.y() - a.y();
    r = std::max(r, dz > 0.0 ? a.x() + (z - a.y()) / dz * (b.x() - a.x()) : std::max(a.x(), b.x()));
  }
  inside = r >= 0.0;
  return r;
}

}  // namespace

double spoutReach(const ContainerModel& container) {
  requireInnerGeometry(container);
  const Outline outline = topOutline(container.inner);
  if (container.mouth.empty()) return 0.0;
  // Signed distance of each mouth point outside the outline (negative inside).
  double most = -std::numeric_limits<double>::infinity(), least = std::numeric_limits<double>::infinity();
  for (const Vec3& m : container.mouth) {
    const Vec2 p = m.head<2>();
    double d = 0.0;
    if (outline.polygon.empty()) d = p.norm() - outline.radius;
    else d = (pointInPolygon(p, outline.polygon) ? -1.0 : 1.0) * polygonEdgeDistance(p, outline.polygon);
    most = std::max(most, d);
    least = std::min(least, d);
  }
  return std::max(0.0, most) - std::max(0.0, least);
}

bool innerVolumeContains(const ContainerModel& container, const Vec3& point, double clearance) {
  const InnerGeometry& in = container.inner;
  const double top = topOf(in);
  if (!(point.z() >= in.bottom + clearance && point.z() <= top - clearance)) return false;
  const Vec2 p = point.head<2>();
  if (!in.footprint.empty()) return pointInPolygon(p, in.footprint) && polygonEdgeDistance(p, in.footprint) >= clearance;
  if (in.profile.empty()) return p.norm() <= in.radius - clearance;
  // Revolved: inside the profile at this height, and `clearance` from every profile segment.
  bool inside = false;
  const double radius = profileRadiusAt(in.profile, point.z(), inside);
  const Vec2 q(p.norm(), point.z());
  if (!inside || q.x() > radius) return false;
  for (std::size_t i = 0; i + 1 < in.profile.size(); ++i)
    if (segmentDistance(q, in.profile[i], in.profile[i + 1]) < clearance) return false;
  return true;
}

std::vector<CollisionShape> containerShellShapes(const ContainerModel& container,
                                                 const PhysicsContainerOptions& options) {
  requireOptions(options);
  requireInnerGeometry(container);
  require(!container.mouth.empty(), "container.mouth", "'" + container.name + "' has no mouth");
  const InnerGeometry& in = container.inner;
  const double t = options.wall_thickness;
  const double bottom = in.bottom, top = topOf(in);
  for (std::size_t i = 0; i < container.mouth.size(); ++i)
    require(container.mouth[i].z() >= top - t, "container.mouth",
            "'" + container.name + "': point " + std::to_string(i) + " lies below the inner top (z " +
                std::to_string(top) + " m); the shell opens only the top");
  const double spout = spoutReach(container);
  require(spout <= options.spout_tolerance || options.clip_spout, "container.mouth",
          "'" + container.name + "': part of the mouth reaches " + std::to_string(spout * 1000.0) +
              " mm farther beyond the inner top's outline than the rest (a spout); the shell has no spout "
              "channel: set options.clip_spout to pour over the rim instead");

  std::vector<Vec2> mouth;
  for (const Vec3& m : container.mouth) mouth.push_back(m.head<2>());
  const Outline outline = topOutline(in);
  double lid_area = 0.0, plate_area = 0.0;
  std::vector<CollisionShape> lid =
      strips(outline, mouth, top, t, options.lid_strip_width, 0.5 * t, options.lid_min_piece, "shell_lid", lid_area);
  const double top_area = outline.polygon.empty() ? kPi * outline.radius * outline.radius : std::abs(signedArea(outline.polygon));
  if (lid_area < options.lid_min_fraction * top_area) lid.clear();  // slivers beside a polygon rim
  const bool lidded = !lid.empty();

  std::vector<CollisionShape> out;
  if (!in.footprint.empty()) {
    polygonWalls(in.footprint, bottom - t, top + (lidded ? t : 0.0), t, out);
    std::vector<CollisionShape> plate =
        strips(outline, {}, bottom - t, t, options.lid_strip_width * 4.0, 0.5 * t, 0.0, "shell_bottom", plate_area);
    out.insert(out.end(), plate.begin(), plate.end());
  } else {
    const std::vector<Vec2> path =
        in.profile.empty() ? std::vector<Vec2>{Vec2(in.radius, bottom), Vec2(in.radius, top)} : in.profile;
    const double floor_radius = path.front().x();
    revolvedWalls(path, floor_radius > 0.0 ? Vec2(1.0, 0.0) : Vec2::Zero(), lidded ? Vec2(-1.0, 0.0) : Vec2::Zero(), t,
                  options.round_segments, out);
    if (floor_radius > 0.0) {
      CollisionShape plate;
      plate.name = "shell_bottom";
      plate.shape = Shape::cylinder(floor_radius + t, t);
      plate.origin = Pose::Identity();
      plate.origin.translation() = Vec3(0.0, 0.0, bottom - 0.5 * t);
      out.push_back(plate);
    }
  }
  out.insert(out.end(), lid.begin(), lid.end());
  for (const CollisionShape& s : container.collision)
    if (!replacedByShell(s, in, mouth)) out.push_back(s);
  return out;
}

int addContainerBody(PhysicsWorld& world, const std::string& name, const ContainerModel& container, const Pose& pose,
                     ContainerBodyKind kind, const PhysicsContainerOptions& options) {
  const std::vector<CollisionShape> shapes = containerShellShapes(container, options);
  if (kind == ContainerBodyKind::Static) return world.addStaticBody(name, shapes, pose, options.surface);
  if (kind == ContainerBodyKind::Kinematic) return world.addKinematicBody(name, shapes, pose, options.surface);
  requirePositive(container.empty_mass, "container.empty_mass");
  return world.addRigidBody(name, shapes, pose, container.empty_mass, options.surface);
}

}  // namespace decant
