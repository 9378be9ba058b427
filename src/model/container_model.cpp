#include "decant/model/container_model.hpp"

#include "decant/core/units.hpp"
#include "yaml_reader.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>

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
  out.height = inner.required("height").length();
  out.mouth_opening = inner.required("mouth_opening").length();
  inner.finish();
  return out;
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
  if (auto grasp = root.optional("graspable")) {
    grasp->requireMap();
    GraspCylinder g;
    g.p1 = grasp->required("p1").position();
    g.p2 = grasp->required("p2").position();
    g.width = grasp->required("width").length();
    if ((g.p1 - g.p2).norm() < kMinPointSpacing) grasp->required("p2").fail("p1 and p2 coincide");
    grasp->finish();
    c.graspable = g;
  } else if (c.role == ContainerRole::Source) {
    root.required("graspable");  // throws "missing required field"
  }
  c.mouth = readMouth(root.required("mouth"));
  const auto collision = root.required("collision");
  c.collision = detail::readShapes(collision);
  if (c.collision.empty()) collision.fail("a container needs at least one collision shape");
  c.bounding_box = boundingBox(c.collision);
  c.inner = readInner(root.required("inner"));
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
