#include "decant/model/container_model.hpp"

#include "decant/core/units.hpp"
#include "yaml_reader.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <optional>

namespace decant {

Vec3 ContainerModel::mouthCentre() const {
  Vec3 sum = Vec3::Zero();
  for (const auto& p : mouth) sum += p;
  return mouth.empty() ? sum : Vec3(sum / static_cast<double>(mouth.size()));
}

namespace {

/// Segments per full circle when a mouth circle or ellipse gives none.
constexpr long kDefaultMouthSegments = 16;
/// Points closer than this are duplicates [m].
constexpr double kMinPointSpacing = 1e-6;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// True when closed segments ab and cd share a point.
bool segmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  const double eps = 1e-15;
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)))
    return true;
  auto onSegment = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return r.x() >= std::min(p.x(), q.x()) - 1e-12 && r.x() <= std::max(p.x(), q.x()) + 1e-12 &&
           r.y() >= std::min(p.y(), q.y()) - 1e-12 && r.y() <= std::max(p.y(), q.y()) + 1e-12;
  };
  return (std::abs(d1) <= eps && onSegment(a, b, c)) || (std::abs(d2) <= eps && onSegment(a, b, d)) ||
         (std::abs(d3) <= eps && onSegment(c, d, a)) || (std::abs(d4) <= eps && onSegment(c, d, b));
}

/// Projects points onto their best-fit plane (2-D coordinates in the two principal directions).
std::vector<Eigen::Vector2d> projectToPlane(const std::vector<Vec3>& points) {
  Vec3 centre = Vec3::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - centre) * (p - centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Vec3 u = solver.eigenvectors().col(2), v = solver.eigenvectors().col(1);  // largest two
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points) out.emplace_back((p - centre).dot(u), (p - centre).dot(v));
  return out;
}

/// Refuses polygons with fewer than 3 points, repeated points, or crossing edges.
void requireSimplePolygon(const std::vector<Vec3>& points, const detail::YamlField& field) {
  if (points.size() < 3) field.fail("a polygon needs at least 3 points, got " + std::to_string(points.size()));
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if ((points[i] - points[j]).norm() < kMinPointSpacing)
        field.fail("points " + std::to_string(i) + " and " + std::to_string(j) + " coincide");
  const auto flat = projectToPlane(points);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbouring edges share a vertex
      if (segmentsIntersect(flat[i], flat[(i + 1) % n], flat[j], flat[(j + 1) % n]))
        field.fail("the polygon intersects itself (edges " + std::to_string(i) + " and " + std::to_string(j) + ")");
    }
  }
  // A polygon whose points all lie on a line has no area.
  double area = 0.0;
  for (std::size_t i = 0; i < n; ++i) area += cross2(flat[i], flat[(i + 1) % n]);
  if (std::abs(area) < 1e-12) field.fail("the polygon has no area (points are collinear)");
}

std::vector<Vec3> readMouth(const detail::YamlField& mouth) {
  mouth.requireMap();
  const auto points = mouth.optional("points");
  const auto circle = mouth.optional("circle");
  const auto ellipse = mouth.optional("ellipse");
  if ((points ? 1 : 0) + (circle ? 1 : 0) + (ellipse ? 1 : 0) != 1)
    mouth.fail("give exactly one of points, circle, ellipse");
  mouth.finish();
  std::vector<Vec3> out;
  if (points) {
    for (const auto& p : points->elements(mouth.limits().max_points, "points")) out.push_back(p.position());
    requireSimplePolygon(out, *points);
    return out;
  }
  const detail::YamlField& spec = circle ? *circle : *ellipse;
  spec.requireMap();
  const Vec3 centre = spec.required("center").position();
  double rx = 0.0, ry = 0.0;
  if (circle) {
    rx = ry = spec.required("radius").length();
  } else {
    rx = spec.required("radius_x").length();
    ry = spec.required("radius_y").length();
  }
  long segments = kDefaultMouthSegments;
  if (auto s = spec.optional("segments")) segments = s->integer(3, static_cast<long>(spec.limits().max_points));
  spec.finish();
  for (long i = 0; i < segments; ++i) {
    const double angle = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(segments);
    out.emplace_back(centre.x() + rx * std::cos(angle), centre.y() + ry * std::sin(angle), centre.z());
  }
  return out;
}

InnerGeometry readInner(const detail::YamlField& inner) {
  inner.requireMap();
  InnerGeometry out;
  const auto radius = inner.optional("radius");
  const auto footprint = inner.optional("footprint");
  if ((radius ? 1 : 0) + (footprint ? 1 : 0) != 1) inner.fail("give exactly one of radius, footprint");
  if (radius) out.radius = radius->length();
  if (footprint) {
    std::vector<Vec3> as3d;
    for (const auto& p : footprint->elements(inner.limits().max_points, "points")) {
      const auto xy = p.elements();
      if (xy.size() != 2) p.fail("expected 2 numbers, got " + std::to_string(xy.size()));
      const Eigen::Vector2d point(xy[0].coordinate(), xy[1].coordinate());
      out.footprint.push_back(point);
      as3d.emplace_back(point.x(), point.y(), 0.0);
    }
    requireSimplePolygon(as3d, *footprint);
  }
  if (auto bottom = inner.optional("bottom")) out.bottom = bottom->nonNegativeLength();
  out.height = inner.required("height").length();
  out.mouth_opening = inner.required("mouth_opening").length();
  inner.finish();
  return out;
}

/// Heights of a profile's segments are cut into pieces whose radius changes by at most this [m].
constexpr double kProfileRadiusStep = 0.003;

/// Reads a profile: (r, z) points, r >= 0, z not decreasing, at least two.
std::vector<Eigen::Vector2d> readProfile(const detail::YamlField& field) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : field.elements(field.limits().max_points, "points")) {
    const auto rz = p.elements();
    if (rz.size() != 2) p.fail("expected [r, z], got " + std::to_string(rz.size()) + " numbers");
    const double r = rz[0].nonNegativeLength(), z = rz[1].coordinate();
    if (!out.empty() && z < out.back().y())
      p.fail("heights must not decrease along the profile (" + std::to_string(z) + " after " +
             std::to_string(out.back().y()) + ")");
    out.emplace_back(r, z);
  }
  if (out.size() < 2) field.fail("a profile needs at least 2 points, got " + std::to_string(out.size()));
  return out;
}

/// The profile's radius at height z (linear between its points; the widest where it is
/// horizontal there); -1 outside its heights.
double profileRadius(const std::vector<Eigen::Vector2d>& profile, double z) {
  double r = -1.0;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Eigen::Vector2d& a = profile[i];
    const Eigen::Vector2d& b = profile[i + 1];
    if (z < a.y() - 1e-12 || z > b.y() + 1e-12) continue;
    const double t = b.y() > a.y() ? std::clamp((z - a.y()) / (b.y() - a.y()), 0.0, 1.0) : 0.0;
    r = std::max({r, a.x() + t * (b.x() - a.x()), b.y() == a.y() ? std::max(a.x(), b.x()) : -1.0});
  }
  return r;
}

/// A round body from its revolved outer and inner profiles: collision cylinders along the outer
/// one, the inner volume, and the rim circle of the inner one's last point as the mouth.
void readRevolved(const detail::YamlField& revolved, ContainerModel& c, bool mouth_given) {
  revolved.requireMap();
  const auto outer_field = revolved.required("outer");
  const auto inner_field = revolved.required("inner");
  const std::vector<Eigen::Vector2d> outer = readProfile(outer_field);
  const std::vector<Eigen::Vector2d> inner = readProfile(inner_field);
  long segments = kDefaultMouthSegments;
  if (auto s = revolved.optional("segments")) segments = s->integer(3, static_cast<long>(revolved.limits().max_points));
  std::optional<double> opening;
  if (auto o = revolved.optional("mouth_opening")) opening = o->length();
  revolved.finish();
  // The inner profile widens and then narrows at most once (a bottle's shoulder), and lies inside
  // the outer one.
  bool narrowing = false;
  for (std::size_t i = 1; i < inner.size(); ++i) {
    if (inner[i].x() < inner[i - 1].x() - 1e-12) narrowing = true;
    else if (narrowing && inner[i].x() > inner[i - 1].x() + 1e-12)
      inner_field.fail("the inner profile widens again at point " + std::to_string(i) +
                       " after narrowing; it may widen and then narrow once (a bottle's shoulder)");
  }
  if (inner.back().x() <= 0.0) inner_field.fail("the inner profile's last point (the mouth) needs a radius > 0");
  for (std::size_t i = 0; i < inner.size(); ++i) {
    const double r = profileRadius(outer, inner[i].y());
    if (r < 0.0 || inner[i].x() > r + 1e-9)
      inner_field.fail("point " + std::to_string(i) + " lies outside the outer profile");
  }
  // Collision: each outer segment a stack of cylinders, each as wide as the segment's widest point
  // over its height, cut so the radius changes by at most kProfileRadiusStep per piece, or by more
  // where that many pieces would pass the limits' shape count (half of it; the rest for the extras).
  const std::size_t budget = std::max<std::size_t>(1, revolved.limits().max_shapes / 2);
  std::size_t segments_with_height = 0;
  double radius_change = 0.0;
  for (std::size_t i = 0; i + 1 < outer.size(); ++i) {
    if (outer[i + 1].y() - outer[i].y() < kMinPointSpacing) continue;
    ++segments_with_height;
    radius_change += std::abs(outer[i + 1].x() - outer[i].x());
  }
  if (segments_with_height > budget)
    outer_field.fail("the outer profile has " + std::to_string(segments_with_height) +
                     " segments with height, more than the " + std::to_string(budget) +
                     " collision shapes a profile may derive (half of limits.max_shapes)");
  const double spare = static_cast<double>(budget - segments_with_height);
  const double step = spare > 0.0 ? std::max(kProfileRadiusStep, radius_change / spare) : 1e9;
  for (std::size_t i = 0; i + 1 < outer.size(); ++i) {
    const Eigen::Vector2d& a = outer[i];
    const Eigen::Vector2d& b = outer[i + 1];
    const double dz = b.y() - a.y();
    if (dz < kMinPointSpacing) continue;
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(b.x() - a.x()) / step)));
    for (int k = 0; k < pieces; ++k) {
      const double t0 = static_cast<double>(k) / pieces, t1 = static_cast<double>(k + 1) / pieces;
      const double r = std::max(a.x() + t0 * (b.x() - a.x()), a.x() + t1 * (b.x() - a.x()));
      if (r <= 0.0) continue;
      CollisionShape shape;
      shape.name = "revolved_" + std::to_string(c.collision.size());
      shape.shape = Shape::cylinder(r, dz / pieces);
      shape.origin.translation() = Vec3(0.0, 0.0, a.y() + 0.5 * (t0 + t1) * dz);
      c.collision.push_back(shape);
    }
  }
  if (c.collision.empty()) outer_field.fail("the outer profile has no height");
  c.inner.profile = inner;
  c.inner.bottom = inner.front().y();
  c.inner.height = inner.back().y() - inner.front().y();
  if (c.inner.height <= 0.0) inner_field.fail("the inner profile has no height");
  for (const auto& p : inner) c.inner.radius = std::max(c.inner.radius, p.x());
  const double rim = inner.back().x();
  c.inner.mouth_opening = opening.value_or(2.0 * rim);
  if (!mouth_given) {
    for (long i = 0; i < segments; ++i) {
      const double angle = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(segments);
      c.mouth.emplace_back(rim * std::cos(angle), rim * std::sin(angle), inner.back().y());
    }
  }
}

/// A carton: a box of `size` with walls `wall` thick whose vertical edges are cut by `chamfer`;
/// collision the box, the inner volume its chamfered footprint inset by the wall from the floor to
/// the top, and (unless a mouth is given: a gable top's spout) the inner top as the mouth.
void readCarton(const detail::YamlField& carton, ContainerModel& c, bool mouth_given) {
  carton.requireMap();
  const auto size_field = carton.required("size");
  const Vec3 size = size_field.lengths();
  const auto wall_field = carton.required("wall");
  const double wall = wall_field.length();
  double chamfer = 0.0;
  std::optional<detail::YamlField> chamfer_field = carton.optional("chamfer");
  if (chamfer_field) chamfer = chamfer_field->nonNegativeLength();
  std::optional<double> opening;
  if (auto o = carton.optional("mouth_opening")) opening = o->length();
  carton.finish();
  const double ix = 0.5 * size.x() - wall, iy = 0.5 * size.y() - wall;
  if (ix <= 0.0 || iy <= 0.0 || size.z() <= 2.0 * wall) wall_field.fail("the walls leave no inside in a carton of this size");
  // The inner chamfer: the outer one less what the wall takes off the diagonal (at least none).
  const double cut = std::max(0.0, chamfer - wall * (std::sqrt(2.0) - 1.0));
  if (chamfer_field && cut >= std::min(ix, iy)) chamfer_field->fail("the chamfer cuts the whole side away");
  c.collision.push_back({"carton", Shape::box(size.x(), size.y(), size.z()), Pose::Identity()});
  c.collision.back().origin.translation() = Vec3(0.0, 0.0, 0.5 * size.z());
  std::vector<Eigen::Vector2d> footprint;
  if (cut > 0.0) {
    footprint = {{ix - cut, -iy}, {ix, -iy + cut}, {ix, iy - cut}, {ix - cut, iy},
                 {-ix + cut, iy}, {-ix, iy - cut}, {-ix, -iy + cut}, {-ix + cut, -iy}};
  } else {
    footprint = {{ix, -iy}, {ix, iy}, {-ix, iy}, {-ix, -iy}};
  }
  c.inner.footprint = footprint;
  c.inner.bottom = wall;
  c.inner.height = size.z() - wall;
  c.inner.mouth_opening = opening.value_or(2.0 * std::min(ix, iy));
  if (!mouth_given)
    for (const auto& p : footprint) c.mouth.emplace_back(p.x(), p.y(), size.z());
}

ContainerModel readContainer(const detail::YamlField& root) {
  root.requireMap();
  ContainerModel c;
  c.source_file = root.file();
  const auto name_field = root.required("name");
  c.name = name_field.string();
  detail::requireNameMatchesFile(name_field, c.name);
  c.role = root.required("role").oneOf({"source", "receiver"}) == "source" ? ContainerRole::Source
                                                                           : ContainerRole::Receiver;
  if (auto description = root.optional("description")) (void)description->text();  // free text for people
  c.empty_mass = root.required("empty_mass").mass();
  if (auto angle = root.optional("initial_pouring_angle_deg")) {
    const double degrees = angle->positive();
    if (degrees >= 180.0) angle->fail("must be below 180 degrees");
    c.initial_pouring_angle = deg2rad(degrees);
  }
  const auto cylinder = [](const detail::YamlField& field) {
    GraspCylinder g;
    g.p1 = field.required("p1").position();
    g.p2 = field.required("p2").position();
    g.width = field.required("width").length();
    if ((g.p1 - g.p2).norm() < kMinPointSpacing) field.required("p2").fail("p1 and p2 coincide");
    return g;
  };
  if (auto grasp = root.optional("graspable")) {
    grasp->requireMap();
    c.graspable = cylinder(*grasp);
    grasp->finish();
  } else if (c.role == ContainerRole::Source) {
    root.required("graspable");  // throws "missing required field"
  }
  if (auto handle = root.optional("handle")) {
    handle->requireMap();
    GraspHandle h;
    h.bar = cylinder(*handle);
    const auto approach = handle->required("approach");
    Vec3 a = approach.vec3();
    a.z() = 0.0;
    if (a.norm() < 1e-9) approach.fail("must have a horizontal part (the hand moves in from the side)");
    h.approach = a.normalized();
    if (auto window = handle->optional("window_deg")) {
      const double degrees = window->positive();
      if (degrees > 90.0) window->fail("must be at most 90 degrees");
      h.window = deg2rad(degrees);
    }
    handle->finish();
    c.handle = h;
  }
  // The body: a revolved profile, a carton, or its parts given one by one (mouth, collision, inner).
  const auto revolved = root.optional("revolved");
  const auto carton = root.optional("carton");
  const auto mouth = root.optional("mouth");
  if (revolved && carton) carton->fail("give one of revolved and carton, not both");
  if (revolved || carton) {
    const detail::YamlField& body = revolved ? *revolved : *carton;
    if (root.has("inner")) root.required("inner").fail("is derived from '" + std::string(revolved ? "revolved" : "carton") + "'; give one of them");
    if (mouth) c.mouth = readMouth(*mouth);  // a spout instead of the derived rim
    if (revolved) readRevolved(body, c, mouth.has_value());
    else readCarton(body, c, mouth.has_value());
    if (auto extra = root.optional("collision")) {  // parts beside the body: a handle, a spout
      for (CollisionShape& shape : detail::readShapes(*extra)) {
        for (const CollisionShape& other : c.collision)
          if (other.name == shape.name) extra->fail("shape name '" + shape.name + "' is taken by the derived body");
        c.collision.push_back(std::move(shape));
      }
      if (c.collision.size() > root.limits().max_shapes)
        extra->fail("with the derived body's " + std::to_string(c.collision.size() - extra->elements().size()) +
                    " shapes this makes " + std::to_string(c.collision.size()) + ", more than limits.max_shapes (" +
                    std::to_string(root.limits().max_shapes) + ")");
    }
  } else {
    c.mouth = readMouth(root.required("mouth"));
    const auto collision = root.required("collision");
    c.collision = detail::readShapes(collision);
    if (c.collision.empty()) collision.fail("a container needs at least one collision shape");
    c.inner = readInner(root.required("inner"));
  }
  c.bounding_box = boundingBox(c.collision);
  root.finish();
  return c;
}

}  // namespace

ContainerModel loadContainer(const std::string& path, const ModelLimits& limits) {
  return readContainer(detail::YamlField::load(path, limits));
}

ContainerModel parseContainer(const std::string& yaml_text, const std::string& source, const ModelLimits& limits) {
  return readContainer(detail::YamlField::parse(yaml_text, source, limits));
}

}  // namespace decant
