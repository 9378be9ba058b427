// Particles in the physics world (particle_set.hpp): lattice placement inside a container's inner
// volume, the cohesion sweep before each step, and mass counts.

#include "decant/sim/particle_set.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/sim/physics_container.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace decant {
namespace {

/// Horizontal bounds of the inner volume, container frame: (xmin, ymin) and (xmax, ymax).
void innerBounds(const InnerGeometry& in, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  if (!in.footprint.empty()) {
    lo = hi = in.footprint.front();
    for (const auto& p : in.footprint) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    return;
  }
  double r = in.radius;
  for (const auto& p : in.profile) r = std::max(r, p.x());
  lo = Eigen::Vector2d(-r, -r);
  hi = Eigen::Vector2d(r, r);
}

struct Site {
  Vec3 p;
  double height;  // along the world vertical
  double off_axis;
};

}  // namespace

PhysicsWorldOptions particleWorldOptions() {
  PhysicsWorldOptions options;
  options.solver_iterations = 10;
  return options;
}

ParticleSet::ParticleSet(PhysicsWorld& world, int container_body, const ContainerModel& container,
                         const MaterialModel& material, double fill_mass, std::uint64_t seed,
                         const ParticleOptions& options)
    : world_(world) {
  require(container_body >= 0 && container_body < world.bodyCount(), "container_body",
          "id " + std::to_string(container_body) + " is not a body of the physics world");
  material_ = particleMaterial(material, fill_mass, options);
  const InnerVolume volume(container);
  const double capacity_mass = volume.capacity() * material.bulk_density;
  require(fill_mass <= capacity_mass * (1.0 + 1e-9), "fill_mass",
          std::to_string(fill_mass) + " kg is more than '" + container.name + "' holds of '" + material.name + "' (" +
              std::to_string(capacity_mass) + " kg)");

  // Lattice sites (face-centred cubic, layers along the container's z) inside the inner volume.
  const double r = material_.radius, gap = options.placement_gap;
  const double spacing = 2.0 * r * (1.0 + gap);
  const double clearance = r * (1.0 + gap);
  const double jitter = r * gap / std::sqrt(3.0);
  const double row = spacing * std::sqrt(3.0) / 2.0, layer = spacing * std::sqrt(2.0 / 3.0);
  Eigen::Vector2d lo, hi;
  innerBounds(container.inner, lo, hi);
  const double z0 = container.inner.bottom + clearance;
  const double z1 = container.inner.bottom + container.inner.height - clearance;
  const Pose pose = world.bodyPose(container_body);
  const Vec3 up = pose.linear().transpose() * Vec3::UnitZ();
  std::vector<Site> sites;
  for (int k = 0; z0 + k * layer <= z1; ++k) {
    const double z = z0 + k * layer;
    const Eigen::Vector2d shift = static_cast<double>(k % 3) * Eigen::Vector2d(0.5 * spacing, spacing / (2.0 * std::sqrt(3.0)));
    for (int j = -1; lo.y() + (j - 1) * row <= hi.y(); ++j) {
      for (int i = -1; lo.x() + (i - 1) * spacing <= hi.x(); ++i) {
        const Vec3 p(lo.x() + i * spacing + (j % 2 != 0 ? 0.5 * spacing : 0.0) + shift.x(), lo.y() + j * row + shift.y(), z);
        if (!innerVolumeContains(container, p, clearance)) continue;
        sites.push_back({p, up.dot(p), p.head<2>().norm()});
      }
    }
  }
  require(static_cast<int>(sites.size()) >= options.count, "fill_mass",
          std::to_string(options.count) + " particles of radius " + std::to_string(r * 1000.0) + " mm do not fit '" +
              container.name + "' on the placement lattice (" + std::to_string(sites.size()) +
              " sites): fill less, or use fewer particles");
  std::stable_sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) {
    if (a.height != b.height) return a.height < b.height;
    return a.off_axis < b.off_axis;
  });

  // All names free before any body is added, so a refusal leaves the world as it was.
  for (int n = 0; n < options.count; ++n)
    require(world.findBody(options.name + "_" + std::to_string(n)) < 0, "options.name",
            "'" + options.name + "_" + std::to_string(n) + "' is already a body of the physics world");

  RandomStream random(seed);
  bodies_.reserve(static_cast<std::size_t>(options.count));
  const std::vector<CollisionShape> sphere{{"sphere", Shape::sphere(r), Pose::Identity()}};
  for (int n = 0; n < options.count; ++n) {
    Vec3 p = sites[static_cast<std::size_t>(n)].p;
    for (int axis = 0; axis < 3; ++axis) p[axis] += random.uniform(-jitter, jitter);
    const Pose at(Eigen::Translation3d(pose * p));
    const int id = world.addRigidBody(options.name + "_" + std::to_string(n), sphere, at, material_.mass, material_.surface);
    if (material_.linear_damping > 0.0 || material_.angular_damping > 0.0)
      world.setDamping(id, material_.linear_damping, material_.angular_damping);
    bodies_.push_back(id);
  }
  order_.resize(bodies_.size());
  std::iota(order_.begin(), order_.end(), 0);
}

void ParticleSet::applyForces() {
  if (!(material_.cohesion_force > 0.0)) return;
  const std::size_t n = bodies_.size();
  std::vector<Vec3> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = world_.bodyPose(bodies_[i]).translation();
  // Sweep along x: re-sort the previous order (nearly sorted: cheap), then scan forward.
  std::stable_sort(order_.begin(), order_.end(), [&p](int a, int b) {
    return p[static_cast<std::size_t>(a)].x() < p[static_cast<std::size_t>(b)].x();
  });
  const double contact = 2.0 * material_.radius, reach = contact + material_.cohesion_range;
  std::vector<Vec3> force(n, Vec3::Zero());
  for (std::size_t a = 0; a < n; ++a) {
    const auto i = static_cast<std::size_t>(order_[a]);
    if (!world_.active(bodies_[i])) continue;
    for (std::size_t b = a + 1; b < n; ++b) {
      const auto j = static_cast<std::size_t>(order_[b]);
      if (p[j].x() - p[i].x() >= reach) break;
      if (!world_.active(bodies_[j])) continue;
      const Vec3 d = p[j] - p[i];
      const double dist = d.norm();
      if (!(dist < reach) || dist <= 0.0) continue;
      const double gap = dist - contact;
      const double f = material_.cohesion_force * (gap <= 0.0 ? 1.0 : 1.0 - gap / material_.cohesion_range);
      const Vec3 pull = (f / dist) * d;  // on i towards j
      force[i] += pull;
      force[j] -= pull;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (world_.active(bodies_[i]) && !force[i].isZero(0.0)) world_.applyForce(bodies_[i], force[i]);
}

void ParticleSet::step() {
  applyForces();
  world_.step();
}

void ParticleSet::run(double seconds) {
  if (!(seconds > 0.0)) return;
  const long n = static_cast<long>(std::ceil(seconds / world_.options().time_step - 1e-9));
  for (long k = 0; k < n; ++k) step();
}

int ParticleSet::count() const { return static_cast<int>(bodies_.size()); }

int ParticleSet::body(int particle) const {
  require(particle >= 0 && particle < count(), "particle",
          std::to_string(particle) + " is not a particle of the set (" + std::to_string(count()) + ")");
  return bodies_[static_cast<std::size_t>(particle)];
}

const std::vector<int>& ParticleSet::bodies() const { return bodies_; }

Vec3 ParticleSet::position(int particle) const { return world_.bodyPose(body(particle)).translation(); }

const ParticleMaterial& ParticleSet::material() const { return material_; }

double ParticleSet::totalMass() const { return material_.mass * static_cast<double>(bodies_.size()); }

double ParticleSet::massInside(int container_body, const ContainerModel& container) const {
  require(container_body >= 0 && container_body < world_.bodyCount(), "container_body",
          "id " + std::to_string(container_body) + " is not a body of the physics world");
  const Pose to_container = world_.bodyPose(container_body).inverse();
  int inside = 0;
  for (int b : bodies_)
    if (innerVolumeContains(container, to_container * world_.bodyPose(b).translation())) ++inside;
  return material_.mass * inside;
}

double ParticleSet::massOutside(int container_body, const ContainerModel& container) const {
  return totalMass() - massInside(container_body, container);
}

double ParticleSet::massBelow(double height, double max_speed) const {
  int below = 0;
  for (int b : bodies_)
    if (world_.bodyPose(b).translation().z() < height && world_.linearVelocity(b).norm() < max_speed) ++below;
  return material_.mass * below;
}

double ParticleSet::minimumSeparation() const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    for (std::size_t j = i + 1; j < bodies_.size(); ++j)
      best = std::min(best, (world_.bodyPose(bodies_[i]).translation() - world_.bodyPose(bodies_[j]).translation()).norm());
  return best;
}

}  // namespace decant
