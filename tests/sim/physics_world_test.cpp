#include "decant/sim/physics_world.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

/// A 1 m x 1 m table whose top is at z = 0.7.
int addTable(PhysicsWorld& world) {
  return world.addStaticBody("table", {{"top", Shape::box(1.0, 1.0, 0.04), Pose(Eigen::Translation3d(0, 0, 0.68))}},
                             Pose::Identity());
}

TEST(PhysicsWorld, ABoxDroppedOnTheTableComesToRestOnItsTop) {
  PhysicsWorld world;
  const int table = addTable(world);
  const Pose start(Eigen::Translation3d(0.1, -0.05, 0.75));
  const int box = world.addRigidBody("box", {{"b", Shape::box(0.06, 0.06, 0.1), Pose::Identity()}}, start, 0.3);
  world.run(1.5);
  const Pose end = world.bodyPose(box);
  EXPECT_NEAR(end.translation().z(), 0.7 + 0.05, 1.5e-3);
  EXPECT_NEAR(end.translation().x(), 0.1, 1e-3);
  EXPECT_NEAR(end.translation().y(), -0.05, 1e-3);
  EXPECT_LT(world.linearVelocity(box).norm(), 1e-3);
  // The table carries its weight.
  EXPECT_NEAR(world.contactForce(box, table), 0.3 * world.options().gravity, 0.05 * 0.3 * 9.81);
  EXPECT_NEAR(world.time(), 1.5, 1e-9);
}

TEST(PhysicsWorld, AnOffCentreBodyKeepsItsOwnFrameWhileItsCentreOfMassMoves) {
  PhysicsWorld world;
  addTable(world);
  // Two shapes: the centre of mass is off the frame's origin; the frame is what bodyPose reports.
  const Pose start(Eigen::Translation3d(0.0, 0.0, 0.7));
  const int body = world.addRigidBody(
      "two", {{"a", Shape::box(0.1, 0.1, 0.02), Pose(Eigen::Translation3d(0.05, 0, 0.01))},
              {"b", Shape::box(0.1, 0.1, 0.02), Pose(Eigen::Translation3d(-0.05, 0, 0.01))}},
      start, 0.5);
  EXPECT_TRUE(world.bodyPose(body).isApprox(start, 1e-12));
  world.run(0.5);
  EXPECT_NEAR(world.bodyPose(body).translation().z(), 0.7, 1e-3);
  EXPECT_NEAR(world.bodyPose(body).translation().x(), 0.0, 1e-3);
  world.setBodyPose(body, Pose(Eigen::Translation3d(0.2, 0.0, 0.9)));
  EXPECT_NEAR(world.bodyPose(body).translation().x(), 0.2, 1e-12);
  EXPECT_EQ(world.linearVelocity(body).norm(), 0.0);
}

TEST(PhysicsWorld, TheSameBodiesStepTheSameWay) {
  const auto run = [] {
    PhysicsWorld world;
    addTable(world);
    int last = -1;
    for (int k = 0; k < 20; ++k)
      last = world.addRigidBody(std::string("s").append(std::to_string(k)), {{"s", Shape::sphere(0.01), Pose::Identity()}},
                                Pose(Eigen::Translation3d(0.001 * k, 0.0005 * k, 0.72 + 0.021 * k)), 0.01);
    world.run(1.0);
    return world.bodyPose(last).translation();
  };
  const Vec3 a = run(), b = run();
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.y(), b.y());
  EXPECT_EQ(a.z(), b.z());
}

TEST(PhysicsWorld, RefusesBadBodiesNamingTheArgument) {
  PhysicsWorld world;
  addTable(world);
  const std::vector<CollisionShape> one{{"s", Shape::sphere(0.01), Pose::Identity()}};
  const auto argumentOf = [](const auto& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("nothing thrown");
  };
  EXPECT_EQ(argumentOf([&] { world.addRigidBody("table", one, Pose::Identity(), 1.0); }), "name");
  EXPECT_EQ(argumentOf([&] { world.addRigidBody("", one, Pose::Identity(), 1.0); }), "name");
  EXPECT_EQ(argumentOf([&] { world.addRigidBody("x", {}, Pose::Identity(), 1.0); }), "shapes");
  EXPECT_EQ(argumentOf([&] { world.addRigidBody("x", one, Pose::Identity(), 0.0); }), "mass");
  EXPECT_EQ(argumentOf([&] { world.addRigidBody("x", {{"s", Shape::sphere(-1), Pose::Identity()}}, Pose::Identity(), 1.0); }),
            "shapes");
  Pose nan = Pose::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_EQ(argumentOf([&] { world.addStaticBody("x", one, nan); }), "pose");
  EXPECT_EQ(argumentOf([&] { world.bodyPose(7); }), "body");
  EXPECT_EQ(argumentOf([&] { world.setBodyPose(0, Pose::Identity()); }), "body");  // the table is static
  EXPECT_EQ(argumentOf([] { PhysicsWorldOptions o; o.time_step = 0.0; PhysicsWorld w(o); }), "options.time_step");
  EXPECT_EQ(world.findBody("table"), 0);
  EXPECT_EQ(world.findBody("nothing"), -1);
}

}  // namespace
}  // namespace decant
