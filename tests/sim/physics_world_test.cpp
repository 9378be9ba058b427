#include "decant/sim/physics_world.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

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

TEST(PhysicsWorld, AKinematicBodyMovesWhereItIsToldAndPushesWhatItMeets) {
  PhysicsWorld world;
  addTable(world);
  // A paddle 5 mm above the table top, moved along +x at 0.2 m/s into a resting box.
  const int paddle = world.addKinematicBody("paddle", {{"p", Shape::box(0.01, 0.2, 0.05), Pose::Identity()}},
                                            Pose(Eigen::Translation3d(-0.1, 0.0, 0.73)));
  const int box = world.addRigidBody("box", {{"b", Shape::box(0.04, 0.04, 0.04), Pose::Identity()}},
                                     Pose(Eigen::Translation3d(0.0, 0.0, 0.72)), 0.2);
  EXPECT_EQ(world.bodyKind(paddle), PhysicsBodyKind::Kinematic);
  EXPECT_EQ(world.mass(paddle), 0.0);
  world.run(0.3);  // the box settles
  const double dt = world.options().time_step;
  for (int k = 1; k <= 500; ++k) {  // 1 s
    world.moveKinematicBody(paddle, Pose(Eigen::Translation3d(-0.1 + 0.2 * k * dt, 0.0, 0.73)));
    world.step();
  }
  // The paddle is exactly where it was told, moving at the commanded speed; the box went ahead of it.
  EXPECT_NEAR(world.bodyPose(paddle).translation().x(), 0.1, 1e-12);
  EXPECT_NEAR(world.linearVelocity(paddle).x(), 0.2, 1e-6);
  EXPECT_GT(world.bodyPose(box).translation().x(), 0.1 + 0.005 + 0.02 - 0.003);
  EXPECT_NEAR(world.bodyPose(box).translation().y(), 0.0, 0.01);
  // Only kinematic bodies take a prescribed pose; a rigid body is not one.
  EXPECT_THROW(world.moveKinematicBody(box, Pose::Identity()), InvalidArgument);
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(world.moveKinematicBody(paddle, bad), InvalidArgument);
  EXPECT_THROW(world.setBodyPose(paddle, Pose::Identity()), InvalidArgument);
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


TEST(PhysicsWorld, AForceActsForOneStepAndDampingSlowsABody) {
  PhysicsWorld world;
  const std::vector<CollisionShape> ball{{"s", Shape::sphere(0.01), Pose::Identity()}};
  const int hover = world.addRigidBody("hover", ball, Pose(Eigen::Translation3d(0, 0, 1.0)), 0.2);
  const int fall = world.addRigidBody("fall", ball, Pose(Eigen::Translation3d(0.5, 0, 1.0)), 0.2);
  const int damped = world.addRigidBody("damped", ball, Pose(Eigen::Translation3d(1.0, 0, 1.0)), 0.2);
  world.setDamping(damped, 0.5, 0.5);
  // Lifting its weight before every step holds a body in the air; the force does not persist.
  for (int k = 0; k < 250; ++k) {
    world.applyForce(hover, Vec3(0, 0, 0.2 * world.options().gravity));
    world.step();
  }
  EXPECT_NEAR(world.bodyPose(hover).translation().z(), 1.0, 1e-9);
  world.step();  // no force: it starts to fall
  EXPECT_NEAR(world.linearVelocity(hover).z(), -world.options().gravity * world.options().time_step, 1e-9);
  // Damping 0.5 keeps half the velocity per second: the damped body falls slower, as dv/dt = -g - c v.
  const double v_free = world.linearVelocity(fall).z(), v_damped = world.linearVelocity(damped).z();
  EXPECT_NEAR(v_free, -world.options().gravity * 0.502, 1e-6);
  const double c = -std::log(1.0 - 0.5), t = 0.502;  // dv/dt = -g - c v
  EXPECT_NEAR(v_damped, -world.options().gravity / c * (1.0 - std::exp(-c * t)), 0.01 * std::abs(v_damped));
  EXPECT_GT(v_damped, 0.9 * v_free);  // slower
  // The bare sphere (one centred sphere) keeps a solid sphere's mass and reports its frame.
  EXPECT_NEAR(world.mass(fall), 0.2, 1e-15);
  EXPECT_NEAR(world.bodyPose(fall).translation().x(), 0.5, 1e-12);
  const auto argumentOf = [](const auto& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("nothing thrown");
  };
  const int wall = world.addStaticBody("wall", {{"b", Shape::box(0.1, 0.1, 0.1), Pose::Identity()}}, Pose::Identity());
  EXPECT_EQ(argumentOf([&] { world.applyForce(wall, Vec3::UnitZ()); }), "body");
  EXPECT_EQ(argumentOf([&] { world.applyForce(hover, Vec3(std::nan(""), 0, 0)); }), "force");
  EXPECT_EQ(argumentOf([&] { world.setDamping(hover, 1.5, 0.0); }), "linear");
  EXPECT_EQ(argumentOf([&] { world.setDamping(hover, 0.0, -0.1); }), "angular");
  EXPECT_EQ(argumentOf([] { PhysicsWorldOptions o; o.pair_padding = -1.0; PhysicsWorld w(o); }), "options.pair_padding");
}

TEST(PhysicsWorld, FourHundredSmallSpheresRestOnTheTable) {
  // Many small spheres in contact (the particles' case) with tight broadphase boxes: none sinks
  // into the table.
  PhysicsWorld world;
  addTable(world);
  int last = -1;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      last = world.addRigidBody(std::string("s").append(std::to_string(20 * i + j)), {{"s", Shape::sphere(0.003), Pose::Identity()}},
                                Pose(Eigen::Translation3d(0.0062 * i, 0.0062 * j, 0.7031 + 0.0001 * ((i + j) % 3))), 0.001);
  world.run(0.5);
  for (int b = 1; b <= last; ++b) EXPECT_GT(world.bodyPose(b).translation().z(), 0.7 + 0.003 - 2e-4) << b;
}

TEST(PhysicsWorld, RollingFrictionCombinesAsTheParticlesAssume) {
  // particle_material.hpp relies on Bullet's pair rule r_a f_b + r_b f_a for rolling friction, a
  // torque limit per normal force: a solid sphere then rolls to a stop at a = c g / (1.4 r).
  const double r = 0.01, roll = 0.002, table_friction = 0.6;
  PhysicsWorld world;
  SurfaceProperties table;
  table.friction = table_friction;
  world.addStaticBody("table", {{"top", Shape::box(10.0, 10.0, 0.1), Pose(Eigen::Translation3d(0, 0, -0.05))}},
                      Pose::Identity(), table);
  SurfaceProperties ball;
  ball.friction = 0.5;
  ball.rolling_friction = roll;
  const int b = world.addRigidBody("ball", {{"s", Shape::sphere(r), Pose::Identity()}}, Pose(Eigen::Translation3d(0, 0, r)),
                                   0.1, ball);
  world.run(0.1);
  world.applyForce(b, Vec3(0.1 * 1.0 / world.options().time_step, 0, 0));  // 1 m/s in one step
  world.run(0.3);                                                          // sliding turns into rolling
  const double v0 = world.linearVelocity(b).x();
  world.run(0.2);
  const double v1 = world.linearVelocity(b).x();
  const double c = roll * table_friction;  // the table has no rolling friction of its own
  EXPECT_GT(v1, 0.1);
  EXPECT_NEAR((v0 - v1) / 0.2, c * world.options().gravity / (1.4 * r), 0.02 * c * 9.81 / (1.4 * r));
}

}  // namespace
}  // namespace decant
