// The collision worlds' bounds (collision_limits.hpp): what they refuse, with messages naming the
// body and the shape, and that the FCL world judges contacts with shapes at the size bound, and
// around a robot far off the origin, as it does at table scale. The same for the Bullet world is
// in tests/validation/validation_world_test.cpp.
#include "decant/collision/collision_limits.hpp"
#include "decant/collision/collision_world.hpp"
#include "decant/core/error.hpp"
#include "surface_probes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace decant {
namespace {

/// The message of the InvalidArgument f throws, after checking that it names `argument`.
std::string invalidArgumentOf(const std::function<void()>& f, const std::string& argument) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidArgument naming '" << argument << "'";
  return "";
}

Pose at(double x, double y, double z) {
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(x, y, z);
  return pose;
}

CollisionShape named(const std::string& name, const Shape& shape, const Pose& origin = Pose::Identity()) {
  return CollisionShape{name, shape, origin};
}

/// The four primitives with every dimension `size`.
std::vector<Shape> primitives(double size) {
  return {Shape::box(size, size, size), Shape::sphere(size), Shape::cylinder(size, size), Shape::capsule(size, size)};
}

/// Robot-link-sized probes of each primitive.
std::vector<Shape> probes() {
  return {Shape::box(0.1, 0.08, 0.06), Shape::sphere(0.05), Shape::cylinder(0.05, 0.1), Shape::capsule(0.04, 0.1)};
}

TEST(CollisionLimits, ShapesBeyondTheBoundOrWithoutSizeAreRefused) {
  const auto check = [](const Shape& shape) {
    return invalidArgumentOf([&] { requireCollidableShape(named("y", shape), "obstacle 'x'", "shapes"); }, "shapes");
  };
  EXPECT_EQ(check(Shape::cylinder(1e100, 0.1)),
            "argument 'shapes': obstacle 'x' shape 'y': cylinder radius 1e+100 m beyond the collision worlds' bound "
            "1000 m");
  EXPECT_NE(check(Shape::box(0.1, 0.1, 2e3)).find("box size z 2000 m beyond"), std::string::npos);
  EXPECT_NE(check(Shape::sphere(1e308)).find("sphere radius 1e+308 m beyond"), std::string::npos);
  EXPECT_NE(check(Shape::capsule(0.1, 1001)).find("capsule length 1001 m beyond"), std::string::npos);
  EXPECT_NE(check(Shape::cylinder(0.1, std::nan(""))).find("cylinder length nan m is non-positive or non-finite"),
            std::string::npos);
  EXPECT_NE(check(Shape::sphere(0.0)).find("non-positive"), std::string::npos);
  EXPECT_NE(check(Shape::box(0.1, -0.1, 0.1)).find("box size y -0.1 m is non-positive"), std::string::npos);
  EXPECT_NE(check(Shape::capsule(0.1, -1.0)).find("non-positive"), std::string::npos);
  EXPECT_NE(check(Shape::capsule(0.0, 0.1)).find("capsule radius 0 m is non-positive"), std::string::npos);
  // At the bound, and a capsule without a straight part, are fine.
  for (const Shape& shape : primitives(kMaxCollisionSize))
    EXPECT_NO_THROW(requireCollidableShape(named("y", shape), "obstacle 'x'", "shapes"));
  EXPECT_NO_THROW(requireCollidableShape(named("y", Shape::capsule(0.1, 0.0)), "obstacle 'x'", "shapes"));

  // A shape's origin in its body, and any pose, within the coordinate bound.
  const std::string far = invalidArgumentOf(
      [] { requireCollidableShape(named("y", Shape::sphere(0.1), at(0, -2e4, 0)), "link 'l'", "model"); }, "model");
  EXPECT_EQ(far, "argument 'model': link 'l' shape 'y': origin position y -20000 m beyond the collision worlds' bound "
                 "10000 m");
  Pose nan_origin = Pose::Identity();
  nan_origin.translation().x() = std::nan("");
  EXPECT_NE(invalidArgumentOf([&] { requireCollidableShape(named("y", Shape::sphere(0.1), nan_origin), "link 'l'", "m"); }, "m")
                .find("shape 'y': origin has a NaN"),
            std::string::npos);
  EXPECT_NE(invalidArgumentOf([] { requireCollidablePose(at(0, 0, 1e100), "pose"); }, "pose").find("position z 1e+100 m"),
            std::string::npos);
  EXPECT_NE(invalidArgumentOf([&] { requireCollidablePose(nan_origin, "pose"); }, "pose").find("NaN"), std::string::npos);
  EXPECT_NO_THROW(requireCollidablePose(at(kMaxCollisionCoordinate, -kMaxCollisionCoordinate, 0), "pose"));
}

TEST(CollisionLimits, FclWorldRefusesAHugeCylinderAroundTheRobot) {
  // The issue: the robot stands inside a cylinder of radius 1e100 m and FCL reported it free.
  CollisionWorld world(test::probeRobot(Shape::sphere(0.05)));
  world.setState(Eigen::VectorXd::Zero(1));
  const std::string message = invalidArgumentOf(
      [&] { world.addObject("x", {named("y", Shape::cylinder(1e100, 1.0))}, Pose::Identity()); }, "shapes");
  EXPECT_NE(message.find("object 'x' shape 'y': cylinder radius 1e+100 m beyond the collision worlds' bound 1000 m"),
            std::string::npos)
      << message;
  EXPECT_FALSE(world.hasObject("x"));
  // The same at the bound is a collision.
  world.addObject("x", {named("y", Shape::cylinder(kMaxCollisionSize, 1.0))}, Pose::Identity());
  EXPECT_TRUE(world.inCollision());
  world.removeObject("x");
  EXPECT_FALSE(world.inCollision());
}

TEST(CollisionLimits, FclWorldRefusesPosesPaddingAndLinksBeyondTheBounds) {
  CollisionWorld world(test::probeRobot(Shape::sphere(0.05)));
  const std::vector<CollisionShape> ball = {named("b", Shape::sphere(0.1))};
  invalidArgumentOf([&] { world.addObject("far", ball, at(2e4, 0, 0)); }, "pose");
  EXPECT_FALSE(world.hasObject("far"));
  invalidArgumentOf([&] { world.addObject("far", {named("b", Shape::sphere(0.1), at(0, 0, 1e5))}, Pose::Identity()); },
                    "shapes");
  EXPECT_FALSE(world.hasObject("far"));
  world.addObject("ball", ball, at(1, 0, 0));
  invalidArgumentOf([&] { world.setObjectPose("ball", at(0, 1e300, 0)); }, "pose");
  EXPECT_EQ(world.objectPose("ball").translation().x(), 1.0);
  invalidArgumentOf([&] { world.setBasePose(at(-1e5, 0, 0)); }, "base_pose");
  invalidArgumentOf([&] { world.attachObject("held", ball, "probe", at(0, 0, 2e4), {}); }, "pose_in_link");
  EXPECT_FALSE(world.hasObject("held"));
  // Padding and scale count: what FCL would be given is checked, and a refused change keeps the object.
  const std::string padded = invalidArgumentOf(
      [&] { world.addObject("wide", {named("w", Shape::sphere(kMaxCollisionSize))}, at(0, 0, 0), 0.5); }, "shapes");
  EXPECT_NE(padded.find("object 'wide' (padded and scaled) shape 'w': sphere radius 1000.5 m beyond"), std::string::npos)
      << padded;
  invalidArgumentOf([&] { world.setObjectPadding("ball", 0.0, 1e5); }, "shapes");
  world.setState(Eigen::VectorXd::Constant(1, 1.0));  // the probe at x = 1, in the ball
  EXPECT_TRUE(world.inCollision());
  world.setState(Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_FALSE(world.inCollision());
  // A robot link beyond the bound.
  const std::string link = invalidArgumentOf([] { CollisionWorld w(test::probeRobot(Shape::box(0.1, 1e9, 0.1))); }, "model");
  EXPECT_NE(link.find("link 'probe' shape 'probe': box size y 1e+09 m beyond"), std::string::npos) << link;
}

TEST(CollisionLimits, FclWorldJudgesShapesAtTheBoundAsAtTableScale) {
  // Probes reaching 1 mm into boxes, spheres, cylinders and capsules of kMaxCollisionSize, or
  // stopping 1 mm short, at random orientations and surface points; then all of it moved near the
  // coordinate bound. (FCL stays right to 1e7 m; Bullet sets the bound, see validation_world_test.)
  constexpr double kDepth = 1e-3;
  constexpr int kProbes = 150;
  const Vec3 far_off = Vec3::Constant(0.8 * kMaxCollisionCoordinate);
  std::uint64_t seed = 2100;
  for (const Shape& probe : probes()) {
    CollisionWorld world(test::probeRobot(probe));
    for (const Shape& big : primitives(kMaxCollisionSize)) {
      for (const Vec3& offset : {Vec3(Vec3::Zero()), far_off}) {
        const test::ProbeCounts counts = test::probeSurface(world, probe, big, kProbes, kDepth, kDepth, ++seed, offset);
        EXPECT_EQ(counts.missed, 0) << toString(probe.type) << " into " << toString(big.type) << " off " << offset.x();
        EXPECT_EQ(counts.phantom, 0) << toString(probe.type) << " near " << toString(big.type) << " off " << offset.x();
      }
    }
  }
}

}  // namespace
}  // namespace decant
