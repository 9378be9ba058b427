// The Bullet validation world on hand-built robots and objects with known answers, then against
// the FCL planning world on the shipped iiwa14 default scene.

#include "decant/validation/validation_world.hpp"

#include "../collision/surface_probes.hpp"
#include "decant/collision/collision_limits.hpp"
#include "decant/collision/collision_world.hpp"
#include "decant/core/random.hpp"
#include "validation_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace decant {
namespace {

using test::at;
using test::named;
using test::q1;
using test::q2;

/// Depths and distances of exact primitives are expected to this accuracy [m] (brief: ~1e-4).
constexpr double kDepthTolerance = 1e-4;

/// A cube of this edge on the slider and as obstacle.
constexpr double kCube = 0.2;

/// Signed distance at the current state: -depth when in collision, else the minimum distance.
double signedDistance(const ValidationWorld& world) {
  CollisionRequest request;
  request.distance = true;
  return world.check(request).min_distance;
}

/// Deepest contact depth at the current state (0 when none).
double deepestDepth(const ValidationWorld& world) {
  CollisionRequest request;
  request.contacts = true;
  double depth = 0.0;
  for (const Contact& c : world.check(request).contacts) depth = std::max(depth, c.depth);
  return depth;
}

TEST(ValidationWorld, BoxAgainstBoxDepthAndSeparation) {
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("block", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0.3, 0, 0));
  // Carriage spans [q - 0.1, q + 0.1]; the block starts at x = 0.2.
  EXPECT_TRUE(world.inCollision(q1(0.15)));
  EXPECT_NEAR(deepestDepth(world), 0.05, kDepthTolerance);
  EXPECT_NEAR(signedDistance(world), -0.05, kDepthTolerance);
  EXPECT_FALSE(world.inCollision(q1(0.09)));
  EXPECT_NEAR(signedDistance(world), 0.01, kDepthTolerance);
}

TEST(ValidationWorld, SphereAgainstSphereAndBox) {
  ValidationWorld world(test::sliderRobot({named("ball", Shape::sphere(0.1))}));
  world.addObject("marble", {named("ball", Shape::sphere(0.05))}, at(0.3, 0, 0));
  world.addObject("wall", {named("slab", Shape::box(0.1, 1.0, 1.0))}, at(-0.5, 0, 0));
  EXPECT_TRUE(world.inCollision(q1(0.17)));  // centres 0.13 apart, radii sum 0.15
  EXPECT_NEAR(deepestDepth(world), 0.02, kDepthTolerance);
  EXPECT_FALSE(world.inCollision(q1(0.0)));
  EXPECT_NEAR(signedDistance(world), 0.15, kDepthTolerance);  // to the marble 0.15, to the wall 0.35
  EXPECT_TRUE(world.inCollision(q1(-0.37)));  // wall face at x = -0.45, the ball reaches -0.47
  EXPECT_NEAR(deepestDepth(world), 0.02, kDepthTolerance);
}

TEST(ValidationWorld, CapsuleAgainstBoxUsesTheStraightSegmentLength) {
  // A capsule along x (radius 0.05, straight segment 0.2): its tip is at q + 0.15.
  const Pose along_x = makePose(Vec3::Zero(), Vec3(0, 0.5 * kPi, 0));
  ValidationWorld world(test::sliderRobot({named("pill", Shape::capsule(0.05, 0.2), along_x)}));
  world.addObject("wall", {named("slab", Shape::box(0.1, 1.0, 1.0))}, at(0.35, 0, 0));  // face at 0.3
  EXPECT_TRUE(world.inCollision(q1(0.16)));
  EXPECT_NEAR(deepestDepth(world), 0.01, kDepthTolerance);
  EXPECT_FALSE(world.inCollision(q1(0.14)));
  EXPECT_NEAR(signedDistance(world), 0.01, kDepthTolerance);
}

TEST(ValidationWorld, CapsuleCapOnlyContact) {
  // Vertical capsule, radius 0.05, straight segment 0.2: the top cap's centre is at z = 0.1. A
  // sphere of radius 0.03 sits 45 degrees off the axis above it, 0.07 from the cap centre: it
  // touches only the cap (z > 0.1), 0.01 deep. Reading the length as the total length would miss.
  ValidationWorld world(test::sliderRobot({named("pill", Shape::capsule(0.05, 0.2))}));
  const double s = 0.07 / std::sqrt(2.0);
  world.addObject("marble", {named("ball", Shape::sphere(0.03))}, at(s, 0, 0.1 + s));
  EXPECT_TRUE(world.inCollision(q1(0.0)));
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult result = world.check(request);
  ASSERT_EQ(result.contacts.size(), 1u);
  EXPECT_NEAR(result.contacts[0].depth, 0.01, kDepthTolerance);
  EXPECT_GT(result.contacts[0].position.z(), 0.1);  // on the cap
  // 0.012 further out it is a 2 mm near miss.
  world.setObjectPose("marble", at(s + 0.012 / std::sqrt(2.0), 0, 0.1 + s + 0.012 / std::sqrt(2.0)));
  EXPECT_FALSE(world.inCollision());
  EXPECT_NEAR(signedDistance(world), 0.002, kDepthTolerance);
}

TEST(ValidationWorld, CapsuleAgainstCapsule) {
  ValidationWorld world(test::sliderRobot({named("pill", Shape::capsule(0.05, 0.2))}));  // vertical
  // A horizontal capsule along y, radius 0.02, centred at z = 0, at x = 0.06: 0.01 deep.
  world.addObject("rod", {named("pill", Shape::capsule(0.02, 0.5), makePose(Vec3(0.06, 0, 0), Vec3(0.5 * kPi, 0, 0)))},
                  Pose::Identity());
  EXPECT_TRUE(world.inCollision(q1(0.0)));
  EXPECT_NEAR(deepestDepth(world), 0.01, kDepthTolerance);
  EXPECT_FALSE(world.inCollision(q1(-0.02)));
  EXPECT_NEAR(signedDistance(world), 0.01, kDepthTolerance);
}

TEST(ValidationWorld, BoxCornerAndCylinderRimAreSharp) {
  // Bullet rounds box and cylinder edges by their margin (0.04 m by default): a capsule end
  // 15 mm off a box corner (radius 20 mm) and a sphere 15 mm off a cylinder rim must both touch.
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube)),
                                           named("drum", Shape::cylinder(0.05, 0.2), at(0, 1.0, 0))}));
  const Vec3 diagonal = Vec3(1, 1, 1).normalized();
  const Vec3 end = Vec3(0.1, 0.1, 0.1) + 0.015 * diagonal;  // capsule's lower segment end
  world.addObject("stick", {named("pill", Shape::capsule(0.02, 0.1), at(end.x(), end.y(), end.z() + 0.05))},
                  Pose::Identity());
  const Vec3 rim_off = Vec3(0.05, 1.0, 0.1) + 0.015 * Vec3(1, 0, 1).normalized();
  world.addObject("marble", {named("ball", Shape::sphere(0.02))}, at(rim_off.x(), rim_off.y(), rim_off.z()));
  world.setState(q1(0.0));
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult result = world.check(request);
  ASSERT_EQ(result.contacts.size(), 2u);
  for (const Contact& c : result.contacts) EXPECT_NEAR(c.depth, 0.005, kDepthTolerance) << c.body_b;
}

TEST(ValidationWorld, StaticAgainstRobotPairsAreCheckedButStaticPairsAreNot) {
  // The REFERENCE pitfall: Bullet's default filters drop static-kinematic pairs.
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("a", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0, 0, 0));
  world.addObject("b", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0.05, 0, 0));  // overlaps a
  EXPECT_TRUE(world.inCollision(q1(0.0)));
  world.setObjectPose("a", at(0, 2, 0));
  world.setObjectPose("b", at(0.05, 2, 0));
  EXPECT_FALSE(world.inCollision(q1(0.0)));  // a and b still overlap each other
}

TEST(ValidationWorld, MovingInAndOutFollowsEveryState) {
  // Stale AABBs would keep the first answer; each state must be seen afresh.
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("block", {named("cube", Shape::box(kCube, kCube, kCube))}, at(1.0, 0, 0));
  const double states[] = {-2.0, 1.0, 2.5, 0.85, -1.0, 1.15, 0.79, 1.21, 1.0};
  const bool expected[] = {false, true, false, true, false, true, false, false, true};
  for (std::size_t i = 0; i < std::size(states); ++i)
    EXPECT_EQ(world.inCollision(q1(states[i])), expected[i]) << "q = " << states[i];
  // Moving the obstacle instead of the robot.
  world.setState(q1(0.0));
  world.setObjectPose("block", at(0.1, 0, 0));
  EXPECT_TRUE(world.inCollision());
  world.setObjectPose("block", at(0.5, 0, 0));
  EXPECT_FALSE(world.inCollision());
  // And moving the base.
  world.setBasePose(at(0.4, 0, 0));
  EXPECT_TRUE(world.inCollision());
}

TEST(ValidationWorld, NearMissesWithinTheMarginAreNotCollisions) {
  // Gaps well inside Bullet's contact breaking threshold (0.02 m), where manifolds hold points
  // with positive distance.
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("block", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0.3, 0, 0));
  world.addObject("marble", {named("ball", Shape::sphere(0.05))}, at(0, 0.152, 0));
  world.addObject("stick", {named("pill", Shape::capsule(0.02, 0.1))}, at(0, -0.1205, 0));
  for (const double gap : {0.01, 0.001, 0.0002}) {
    EXPECT_FALSE(world.inCollision(q1(0.1 - gap))) << gap;
    EXPECT_NEAR(signedDistance(world), std::min(gap, 0.0005), kDepthTolerance) << gap;
  }
  EXPECT_TRUE(world.inCollision(q1(0.101)));
}

TEST(ValidationWorld, ContactsNameBodiesAndShapes) {
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("block", {named("lower", Shape::box(kCube, kCube, kCube))}, at(0.3, 0, 0));
  world.setState(q1(0.15));
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult result = world.check(request);
  ASSERT_TRUE(result.in_collision);
  ASSERT_EQ(result.contacts.size(), 1u);
  const Contact& c = result.contacts[0];
  const bool carriage_first = c.body_a == "carriage";
  EXPECT_EQ(carriage_first ? c.body_b : c.body_a, "block");
  EXPECT_EQ(carriage_first ? c.shape_a : c.shape_b, "cube");
  EXPECT_EQ(carriage_first ? c.shape_b : c.shape_a, "lower");
  // Normal from a to b: +x when a is the carriage.
  EXPECT_NEAR(c.normal.x(), carriage_first ? 1.0 : -1.0, 1e-6);
  EXPECT_NEAR(c.position.x(), 0.225, 0.03);
  EXPECT_GT(result.pairs_tested, 0u);
}

TEST(ValidationWorld, DistanceReportsTheClosestPair) {
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("near", {named("ball", Shape::sphere(0.05))}, at(0.25, 0, 0));
  world.addObject("far", {named("ball", Shape::sphere(0.05))}, at(-0.5, 0, 0));
  world.setState(q1(0.0));
  CollisionRequest request;
  request.distance = true;
  const CollisionResult result = world.check(request);
  EXPECT_FALSE(result.in_collision);
  EXPECT_NEAR(result.min_distance, 0.1, kDepthTolerance);
  EXPECT_TRUE((result.closest_a == "near") != (result.closest_b == "near")) << result.closest_a << result.closest_b;
  EXPECT_NEAR((result.nearest_a - result.nearest_b).norm(), 0.1, kDepthTolerance);
  // Without the environment there is nothing to measure.
  request.environment = false;
  EXPECT_EQ(world.check(request).min_distance, std::numeric_limits<double>::infinity());
}

TEST(ValidationWorld, ScalingAContainerGrowsAnOffAxisPartInPlaceInBothWorlds) {
  // A mug-like object: a body on its axis and a grip cylinder (a handle) 80 mm behind it, the
  // handle 5 mm from the slider's cube. Scaled by 1.2 (a planning margin) the handle grows in place
  // (radius 10 -> 12 mm: 3 mm left); scaling its position about the object frame as well would
  // have moved it 16 mm into the cube.
  const std::vector<CollisionShape> mug{
      {"body", Shape::cylinder(0.03, 0.10), at(0.0, 0, 0.05)},
      {"handle", Shape::cylinder(0.01, 0.06), at(-0.08, 0, 0.05)}};
  const Pose frame = at(0.195, 0, -0.05);  // the handle's axis at x = 0.115; the cube's face at 0.1
  ValidationWorld bullet(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  CollisionWorld fcl(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  for (CollisionScene* world : {static_cast<CollisionScene*>(&bullet), static_cast<CollisionScene*>(&fcl)}) {
    world->addObject("mug", mug, frame, 0.0, 1.2);
    world->setState(q1(0.0));
    CollisionRequest request;
    request.distance = true;
    const CollisionResult result = world->check(request);
    EXPECT_FALSE(result.in_collision);
    EXPECT_NEAR(result.min_distance, 0.003, kDepthTolerance);
  }
  // Heights scale about the object's base, so a scaled container still stands where it stood.
  EXPECT_TRUE(scaledPlacement(Vec3(-0.08, 0.02, 0.05), 1.2).isApprox(Vec3(-0.08, 0.02, 0.06), 1e-15));
}

TEST(ValidationWorld, AllowedPairsAndRequestFlagsAreSkipped) {
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("block", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0.15, 0, 0));
  world.setState(q1(0.0));
  EXPECT_TRUE(world.inCollision());
  world.allowed().setAllowed("carriage", "block");
  EXPECT_FALSE(world.inCollision());
  world.allowed().setAllowed("block", "carriage", false);
  EXPECT_TRUE(world.inCollision());
  CollisionRequest request;
  request.environment = false;
  EXPECT_FALSE(world.check(request).in_collision);
}

TEST(ValidationWorld, SelfCollisionUsesTheRobotDefaults) {
  ValidationWorld world(test::armRobot());
  // Adjacent links (base-link1, link1-link2) touch at every state and are allowed by default.
  EXPECT_TRUE(world.allowed().allowed("base", "link1"));
  EXPECT_TRUE(world.allowed().allowed("link1", "link2"));
  EXPECT_FALSE(world.inCollision(q2(0.0, 0.0)));
  // Folding link2 down and back drives it into the base column.
  EXPECT_TRUE(world.inCollision(q2(0.0, 2.8)));
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult result = world.check(request);
  ASSERT_FALSE(result.contacts.empty());
  for (const Contact& c : result.contacts) {
    EXPECT_TRUE((c.body_a == "base" && c.body_b == "link2") || (c.body_a == "link2" && c.body_b == "base"))
        << c.body_a << " " << c.body_b;
  }
  request.self = false;
  EXPECT_FALSE(world.check(request).in_collision);
}

TEST(ValidationWorld, LinkPaddingGrowsTheLinks) {
  ValidationWorld padded(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}), 0.02);
  padded.addObject("block", {named("cube", Shape::box(kCube, kCube, kCube))}, at(0.3, 0, 0));
  EXPECT_TRUE(padded.inCollision(q1(0.09)));  // 0.01 gap, 0.02 padding
  EXPECT_NEAR(deepestDepth(padded), 0.01, kDepthTolerance);
}

TEST(ValidationWorld, AttachedObjectsMoveWithTheirLinkAndTouchLinksMayTouch) {
  ValidationWorld world(test::armRobot());
  // A 0.1 m cube held at the tool frame, overlapping the end of link2.
  world.attachObject("parcel", {named("body", Shape::box(0.1, 0.1, 0.1))}, "tool", Pose::Identity(), {"link2"});
  EXPECT_TRUE(world.hasObject("parcel"));
  world.addObject("post", {named("pole", Shape::cylinder(0.02, 1.0))}, at(0.0, 0.86, 0.25));
  EXPECT_FALSE(world.inCollision(q2(0.0, 0.0)));  // touching link2 is allowed
  // Turning link1 by 90 degrees swings the tool frame to (0, 0.8): the parcel (y up to 0.85) hits
  // the post (y from 0.84); link2's end (y = 0.8) stays 0.04 clear of it.
  EXPECT_TRUE(world.inCollision(q2(0.5 * kPi, 0.0)));
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult hit = world.check(request);
  ASSERT_FALSE(hit.contacts.empty());
  for (const Contact& c : hit.contacts) {
    EXPECT_TRUE((c.body_a == "parcel" && c.body_b == "post") || (c.body_a == "post" && c.body_b == "parcel"))
        << c.body_a << " " << c.body_b;
    EXPECT_NEAR(c.depth, 0.01, kDepthTolerance);
  }

  // Detached, it stays where it is, a static object beside the post (static pairs are not
  // checked); link2 is no longer its touch link and now collides with it.
  world.detachObject("parcel");
  const CollisionResult after = world.check(request);
  ASSERT_TRUE(after.in_collision);
  for (const Contact& c : after.contacts)
    EXPECT_TRUE((c.body_a == "parcel" && c.body_b == "link2") || (c.body_a == "link2" && c.body_b == "parcel"))
        << c.body_a << " " << c.body_b;
  EXPECT_FALSE(world.inCollision(q2(0.0, 0.0)));  // the arm leaves; the parcel stays behind
  EXPECT_TRUE(world.inCollision(q2(0.5 * kPi, 0.0)));
  world.removeObject("parcel");
  EXPECT_FALSE(world.hasObject("parcel"));
  EXPECT_FALSE(world.inCollision(q2(0.5 * kPi, 0.0)));
}

TEST(ValidationWorld, AttachingAStaticObjectKeepsItsPose) {
  ValidationWorld world(test::sliderRobot({named("cube", Shape::box(kCube, kCube, kCube))}));
  world.addObject("crate", {named("box", Shape::box(0.1, 0.1, 0.1))}, at(0.0, 0.5, 0));  // y in [0.45, 0.55]
  world.addObject("wall", {named("slab", Shape::box(0.1, 0.2, 1.0))}, at(1.0, 0.5, 0));  // crate's row only
  EXPECT_FALSE(world.inCollision(q1(0.92)));  // the carriage passes beside the wall; the crate stays
  world.setState(q1(0.0));
  world.attachObject("crate", "carriage", {});
  EXPECT_FALSE(world.inCollision(q1(0.85)));  // crate reaches x = 0.90, wall face at 0.95
  EXPECT_TRUE(world.inCollision(q1(0.92)));   // crate reaches 0.97
  // Detached at q = 0.92, it stays inside the wall (a static pair, not a collision).
  world.detachObject("crate");
  EXPECT_FALSE(world.inCollision(q1(0.0)));
  world.removeObject("wall");
  world.setBasePose(at(0, 0.5, 0));  // now the carriage runs along the crate's row
  EXPECT_FALSE(world.inCollision(q1(0.0)));
  EXPECT_TRUE(world.inCollision(q1(0.92)));
}

TEST(ValidationWorld, ErrorsNameTheArgument) {
  ValidationWorld world(test::armRobot());
  world.addObject("box", {named("b", Shape::box(0.1, 0.1, 0.1))}, at(2, 0, 0));
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  test::expectInvalidArgument([&] { world.addObject("box", {}, at(3, 0, 0)); }, "name");
  test::expectInvalidArgument([&] { world.addObject("link1", {}, at(3, 0, 0)); }, "name");
  test::expectInvalidArgument([&] { world.addObject("ghost", {}, bad); }, "pose");
  test::expectInvalidArgument([&] { world.setObjectPose("ghost", at(0, 0, 0)); }, "name");
  test::expectInvalidArgument([&] { world.setObjectPose("box", bad); }, "pose");
  test::expectInvalidArgument([&] { world.removeObject("ghost"); }, "name");
  test::expectInvalidArgument([&] { world.attachObject("box", "no_such_link", {}); }, "link");
  test::expectInvalidArgument([&] { world.attachObject("box", "tool", {"no_such_link"}); }, "touch_links");
  test::expectInvalidArgument([&] { world.attachObject("ghost", "tool", {}); }, "name");
  test::expectInvalidArgument([&] { world.attachObject("new", {}, "tool", bad, {}); }, "pose_in_link");
  test::expectInvalidArgument([&] { world.detachObject("box"); }, "name");
  test::expectInvalidArgument([&] { world.setState(Eigen::VectorXd::Zero(3)); }, "q");
  test::expectInvalidArgument([&] { world.setBasePose(bad); }, "base_pose");
  test::expectInvalidArgument([&] { world.addObject("p", {}, at(0, 0, 0), -1.0); }, "padding");
  test::expectInvalidArgument([&] { world.addObject("p", {named("dot", Shape::sphere(0.0))}, at(0, 0, 0)); }, "shapes");
  test::expectInvalidArgument([&] { world.addObject("p", {}, at(0, 0, 0), 0.0, 0.0); }, "scale");
  test::expectInvalidArgument([&] { ValidationWorld w(nullptr); }, "model");
  // A failed call leaves the world usable.
  EXPECT_FALSE(world.inCollision(q2(0.0, 0.0)));
}

// ---- the collision worlds' bounds (collision_limits.hpp) ----

/// The message of the InvalidArgument f throws ("" when none), after checking that it names `argument`.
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

TEST(ValidationWorldLimits, RefusesAHugeCylinderAroundTheRobot) {
  // The cylinder (Bullet misses contacts already with shapes of 1e20 m).
  ValidationWorld world(test::probeRobot(Shape::sphere(0.05)));
  world.setState(q1(0.0));
  const std::string message =
      invalidArgumentOf([&] { world.addObject("x", {named("y", Shape::cylinder(1e100, 1.0))}, Pose::Identity()); },
                        "shapes");
  EXPECT_NE(message.find("object 'x' shape 'y': cylinder radius 1e+100 m beyond the collision worlds' bound 1000 m"),
            std::string::npos)
      << message;
  EXPECT_FALSE(world.hasObject("x"));
  world.addObject("x", {named("y", Shape::cylinder(kMaxCollisionSize, 1.0))}, Pose::Identity());
  EXPECT_TRUE(world.inCollision());
}

TEST(ValidationWorldLimits, RefusesPosesPaddingAndLinksBeyondTheBounds) {
  ValidationWorld world(test::probeRobot(Shape::sphere(0.05)));
  const std::vector<CollisionShape> ball = {named("b", Shape::sphere(0.1))};
  invalidArgumentOf([&] { world.addObject("far", ball, at(2e4, 0, 0)); }, "pose");
  invalidArgumentOf([&] { world.addObject("far", {named("b", Shape::sphere(0.1), at(0, 0, 1e5))}, Pose::Identity()); },
                    "shapes");
  EXPECT_FALSE(world.hasObject("far"));
  world.addObject("ball", ball, at(1, 0, 0));
  invalidArgumentOf([&] { world.setObjectPose("ball", at(0, 1e300, 0)); }, "pose");
  invalidArgumentOf([&] { world.setBasePose(at(-1e5, 0, 0)); }, "base_pose");
  invalidArgumentOf([&] { world.attachObject("held", ball, "probe", at(0, 0, 2e4), {}); }, "pose_in_link");
  EXPECT_FALSE(world.hasObject("held"));
  const std::string padded = invalidArgumentOf(
      [&] { world.addObject("wide", {named("w", Shape::sphere(kMaxCollisionSize))}, at(0, 0, 0), 0.5); }, "shapes");
  EXPECT_NE(padded.find("object 'wide' (padded and scaled) shape 'w': sphere radius 1000.5 m beyond"), std::string::npos)
      << padded;
  invalidArgumentOf([&] { world.addObject("grown", ball, at(0, 0, 0), 0.0, 1e5); }, "shapes");
  EXPECT_FALSE(world.hasObject("grown"));
  EXPECT_TRUE(world.inCollision(q1(1.0)));  // the probe in the ball, which stayed where it was
  EXPECT_FALSE(world.inCollision(q1(-1.0)));
  const std::string link =
      invalidArgumentOf([] { ValidationWorld w(test::probeRobot(Shape::capsule(1e9, 0.1))); }, "model");
  EXPECT_NE(link.find("link 'probe' shape 'probe': capsule radius 1e+09 m beyond"), std::string::npos) << link;
}

TEST(ValidationWorldLimits, JudgesShapesAtTheBoundAsAtTableScale) {
  // What sets kMaxCollisionSize: probes reaching 1 mm into boxes, spheres, cylinders and capsules
  // of that size, or stopping 1 mm short, at random orientations and surface points, then all of
  // it moved near the coordinate bound. Bullet's GJK errs by about 1e-7 of the size on cylinders:
  // measured before the worlds refused larger shapes, it missed about one 1 mm contact in 3000 at
  // 1e4 m and a few 0.1 mm ones in 3000 from 1e3 m on.
  constexpr double kDepth = 1e-3;
  constexpr int kProbes = 150;
  const std::vector<Shape> probes = {Shape::box(0.1, 0.08, 0.06), Shape::sphere(0.05), Shape::cylinder(0.05, 0.1),
                                     Shape::capsule(0.04, 0.1)};
  const double size = kMaxCollisionSize;
  const std::vector<Shape> bigs = {Shape::box(size, size, size), Shape::sphere(size), Shape::cylinder(size, size),
                                   Shape::capsule(size, size)};
  const Vec3 far_off = Vec3::Constant(0.8 * kMaxCollisionCoordinate);
  std::uint64_t seed = 2100;
  for (const Shape& probe : probes) {
    ValidationWorld world(test::probeRobot(probe));
    for (const Shape& big : bigs) {
      for (const Vec3& offset : {Vec3(Vec3::Zero()), far_off}) {
        const test::ProbeCounts counts = test::probeSurface(world, probe, big, kProbes, kDepth, kDepth, ++seed, offset);
        EXPECT_EQ(counts.missed, 0) << toString(probe.type) << " into " << toString(big.type) << " off " << offset.x();
        EXPECT_EQ(counts.phantom, 0) << toString(probe.type) << " near " << toString(big.type) << " off " << offset.x();
      }
    }
  }
}

// ---- agreement with the FCL planning world on the shipped scene ----

/// The shipped models directory (set by CMake for tests).
std::string modelDir() { return DECANT_TEST_MODEL_DIR; }

TEST(ValidationWorldAgreement, AgreesWithFclOnTheDefaultScene) {
  const ModelLibrary library(modelDir());
  const SceneModel scene = library.scene("iiwa14_default");
  const auto model = std::make_shared<const KinematicModel>(library.robot(scene.robot));
  ValidationWorld bullet(model);
  CollisionWorld fcl(model);
  bullet.addScene(scene, library);
  fcl.addScene(scene, library);
  RandomStream random(2024);
  constexpr int kStates = 2000;
  int agree = 0, collide = 0;
  for (int i = 0; i < kStates; ++i) {
    const Eigen::VectorXd q = model->randomConfiguration(random);
    const bool a = bullet.inCollision(q);
    const bool b = fcl.inCollision(q);
    agree += a == b ? 1 : 0;
    collide += b ? 1 : 0;
  }
  const double agreement = static_cast<double>(agree) / kStates;
  EXPECT_GE(agreement, 0.995);
  // Both outcomes must occur, or agreement says nothing.
  EXPECT_GT(collide, kStates / 20);
  EXPECT_LT(collide, kStates - kStates / 20);
}

}  // namespace
}  // namespace decant
