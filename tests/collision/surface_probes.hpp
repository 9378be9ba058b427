#pragma once
// Probes of a big shape's surface in any collision world (CollisionScene): a small robot-link
// shape at the world origin, and the big shape placed at random orientations so that the probe
// reaches into it by a given depth, or stops short of it by a given gap, at a random point of its
// surface. What tests/collision and tests/validation measure kMaxCollisionLength with.

#include "decant/collision/collision_scene.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/robot_model.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <string>

namespace decant::test {

/// A robot of one link, "probe", on a prismatic joint along x (q in [-1, 1] m) carrying `probe`
/// centred on the link frame: at q = 0 the probe sits at the world origin, unrotated.
inline std::shared_ptr<const KinematicModel> probeRobot(const Shape& probe) {
  RobotModel robot;
  robot.name = "prober";
  robot.source_file = "prober (test)";
  LinkModel base;
  base.name = "base";
  LinkModel link;
  link.name = "probe";
  link.parent_joint = 0;
  link.collision.push_back(CollisionShape{"probe", probe, Pose::Identity()});
  JointModel joint;
  joint.name = "slide";
  joint.type = JointType::Prismatic;
  joint.parent_link = 0;
  joint.child_link = 1;
  joint.axis = Vec3::UnitX();
  joint.lower = -1.0;
  joint.upper = 1.0;
  joint.max_velocity = 1.0;
  robot.links = {base, link};
  robot.joints = {joint};
  robot.base_link = "base";
  robot.tip_link = "probe";
  return std::make_shared<const KinematicModel>(std::move(robot));
}

/// How far a centred shape reaches from its centre along the unit direction d (its frame).
inline double reach(const Shape& shape, const Vec3& d) {
  switch (shape.type) {
    case Shape::Type::Box: return 0.5 * shape.size.cwiseProduct(d.cwiseAbs()).sum();
    case Shape::Type::Sphere: return shape.radius();
    case Shape::Type::Cylinder:
      return shape.radius() * std::sqrt(std::max(0.0, 1.0 - d.z() * d.z())) + 0.5 * shape.length() * std::abs(d.z());
    case Shape::Type::Capsule: return shape.radius() + 0.5 * shape.length() * std::abs(d.z());
  }
  return 0.0;
}

/// A point of a shape's surface (its frame) and the outward unit normal there.
struct SurfacePoint {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
};

/// A random surface point of a flat face, side or cap, kept within 90% of the face (away from
/// box edges and cylinder rims, where the normal is not unique).
inline SurfacePoint randomSurfacePoint(const Shape& shape, RandomStream& random) {
  constexpr double kInner = 0.9;
  SurfacePoint out;
  const auto direction = [&] {
    Vec3 v(random.normal(), random.normal(), random.normal());
    return Vec3(v.normalized());
  };
  switch (shape.type) {
    case Shape::Type::Box: {
      const int axis = static_cast<int>(random.uniformIndex(3));
      const double sign = random.uniform() < 0.5 ? -1.0 : 1.0;
      const Vec3 half = 0.5 * shape.size;
      for (int i = 0; i < 3; ++i) out.point[i] = random.uniform(-kInner, kInner) * half[i];
      out.point[axis] = sign * half[axis];
      out.normal = sign * Vec3::Unit(axis);
      break;
    }
    case Shape::Type::Sphere:
      out.normal = direction();
      out.point = shape.radius() * out.normal;
      break;
    case Shape::Type::Cylinder: {
      const double half = 0.5 * shape.length();
      if (random.uniform() < 0.5) {  // side
        const double angle = random.uniform(-kPi, kPi);
        out.normal = Vec3(std::cos(angle), std::sin(angle), 0.0);
        out.point = shape.radius() * out.normal + Vec3(0, 0, random.uniform(-kInner, kInner) * half);
      } else {  // a cap
        const double sign = random.uniform() < 0.5 ? -1.0 : 1.0;
        const double angle = random.uniform(-kPi, kPi);
        const double radius = kInner * shape.radius() * std::sqrt(random.uniform());
        out.point = Vec3(radius * std::cos(angle), radius * std::sin(angle), sign * half);
        out.normal = sign * Vec3::UnitZ();
      }
      break;
    }
    case Shape::Type::Capsule: {
      out.normal = direction();
      const double half = 0.5 * shape.length();
      // A point of the segment, then the swept sphere's surface along the normal: on a cap when
      // the normal points away from the segment's end, else on the side at a random height.
      const double z = out.normal.z() > 0.3 ? half : out.normal.z() < -0.3 ? -half : random.uniform(-half, half);
      if (std::abs(out.normal.z()) <= 0.3) out.normal = Vec3(out.normal.x(), out.normal.y(), 0.0).normalized();
      out.point = Vec3(0, 0, z) + shape.radius() * out.normal;
      break;
    }
  }
  return out;
}

/// What a world got wrong among `probes` placements.
struct ProbeCounts {
  int probes = 0;   ///< Placements tried of each kind.
  int missed = 0;   ///< Probes reaching `depth` into the shape that the world saw free.
  int phantom = 0;  ///< Probes stopping `gap` short of it that the world saw colliding.
};

/// Adds `big` as object "big" to `world` (whose robot is probeRobot(probe), at q = 0 with its base
/// at `offset`) and places it `probes` times at a random orientation and surface point so that the
/// probe reaches `depth` into it, and as often so that the probe stops `gap` short of it; counts
/// the wrong answers. Removes "big" again and puts the base back at the origin.
inline ProbeCounts probeSurface(CollisionScene& world, const Shape& probe, const Shape& big, int probes, double depth,
                                double gap, std::uint64_t seed, const Vec3& offset = Vec3::Zero()) {
  RandomStream random(seed);
  Pose base = Pose::Identity();
  base.translation() = offset;
  world.setBasePose(base);
  world.setState(Eigen::VectorXd::Zero(1));
  world.addObject("big", {CollisionShape{"big", big, Pose::Identity()}}, Pose::Identity());
  ProbeCounts counts;
  counts.probes = probes;
  for (int i = 0; i < probes; ++i) {
    const Eigen::Matrix3d rotation =
        Eigen::Quaterniond(random.normal(), random.normal(), random.normal(), random.normal()).normalized().toRotationMatrix();
    const SurfacePoint surface = randomSurfacePoint(big, random);
    const Vec3 normal = rotation * surface.normal;  // world frame, from the big shape towards the probe
    const double probe_reach = reach(probe, -normal);
    for (const bool into : {true, false}) {
      // The surface point lies on the probe's side at the distance that gives the depth or gap.
      const Vec3 at_surface = -normal * (into ? probe_reach - depth : probe_reach + gap);
      Pose pose = Pose::Identity();
      pose.linear() = rotation;
      pose.translation() = offset + at_surface - rotation * surface.point;
      world.setObjectPose("big", pose);
      const bool colliding = world.inCollision();
      if (into && !colliding) ++counts.missed;
      if (!into && colliding) ++counts.phantom;
    }
  }
  world.removeObject("big");
  world.setBasePose(Pose::Identity());
  return counts;
}

}  // namespace decant::test
