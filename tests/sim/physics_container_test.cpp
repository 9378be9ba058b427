#include "decant/sim/physics_container.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/model_library.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace decant {
namespace {

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

/// Every shipped container; a spouted one with clip_spout (the tests below check the refusal).
PhysicsContainerOptions optionsFor(const ContainerModel& c) {
  PhysicsContainerOptions o;
  o.clip_spout = spoutReach(c) > o.spout_tolerance;
  return o;
}

bool insideAny(const std::vector<CollisionShape>& shapes, const Vec3& p) {
  for (const CollisionShape& s : shapes)
    if (s.shape.contains(s.origin.inverse() * p)) return true;
  return false;
}

bool inPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
    if ((polygon[i].y() > p.y()) != (polygon[j].y() > p.y()) &&
        p.x() < polygon[i].x() + (p.y() - polygon[i].y()) / (polygon[j].y() - polygon[i].y()) * (polygon[j].x() - polygon[i].x()))
      inside = !inside;
  return inside;
}

std::string argumentOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "nothing thrown";
}

/// Points on a grid over the container's inner bounds (container frame).
std::vector<Vec3> grid(const ContainerModel& c, int n, double grow) {
  const InnerGeometry& in = c.inner;
  double lo_x = -in.radius, hi_x = in.radius, lo_y = -in.radius, hi_y = in.radius;
  for (const auto& p : in.footprint) {
    lo_x = std::min(lo_x, p.x());
    hi_x = std::max(hi_x, p.x());
    lo_y = std::min(lo_y, p.y());
    hi_y = std::max(hi_y, p.y());
  }
  std::vector<Vec3> out;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k)
        out.emplace_back(lo_x - grow + (hi_x - lo_x + 2 * grow) * i / n, lo_y - grow + (hi_y - lo_y + 2 * grow) * j / n,
                         in.bottom - grow + (in.height + 2 * grow) * k / n);
  return out;
}

/// A stemmed glass with a flaring bowl (a revolved inner profile raised on a stem).
const std::string kGlass = R"(name: glass
role: source
empty_mass: 0.15
graspable: {p1: [0, 0, 0.02], p2: [0, 0, 0.08], width: 0.008}
revolved:
  outer: [[0.035, 0], [0.035, 0.005], [0.004, 0.005], [0.004, 0.09], [0.03, 0.09], [0.042, 0.2]]
  inner: [[0.026, 0.095], [0.04, 0.2]]
)";

/// A bottle as revolved profiles: a body, a shoulder narrowing to a neck.
const std::string kBottle = R"(name: profiled_bottle
role: source
empty_mass: 0.05
graspable: {p1: [0, 0, 0.03], p2: [0, 0, 0.12], width: 0.066}
revolved:
  outer: [[0.033, 0], [0.033, 0.15], [0.015, 0.18], [0.015, 0.2]]
  inner: [[0.031, 0.003], [0.031, 0.15], [0.013, 0.18], [0.013, 0.2]]
)";

std::vector<ContainerModel> everyContainer() {
  std::vector<ContainerModel> all = library().allContainers();
  all.push_back(parseContainer(kGlass, "glass.yaml"));
  all.push_back(parseContainer(kBottle, "profiled_bottle.yaml"));
  return all;
}

TEST(PhysicsContainer, TheShellLeavesTheInnerVolumeFreeAndEnclosesIt) {
  for (const ContainerModel& c : everyContainer()) {
    const PhysicsContainerOptions o = optionsFor(c);
    const std::vector<CollisionShape> shell = containerShellShapes(c, o);
    const double t = o.wall_thickness;
    int inside = 0;
    for (const Vec3& p : grid(c, 14, 0.0)) {
      if (!innerVolumeContains(c, p, 1e-6)) continue;
      ++inside;
      EXPECT_FALSE(insideAny(shell, p)) << c.name << " at " << p.transpose();
    }
    EXPECT_GT(inside, 200) << c.name;
    // The walls enclose it: every point just outside the inner volume's side and under its bottom,
    // half a wall thickness out, lies in a shell shape.
    const double top = c.inner.profile.empty() ? c.inner.bottom + c.inner.height : c.inner.profile.back().y();
    int walls = 0;
    for (int k = 0; k < 64; ++k) {
      const double phi = 2.0 * kPi * (k + 0.37) / 64.0;
      const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
      for (double f : {0.02, 0.5, 0.98}) {
        const double z = c.inner.bottom + f * (top - c.inner.bottom);
        // The boundary along this ray: march out until leaving the inner volume.
        double rho = 0.0;
        while (innerVolumeContains(c, Vec3(rho * dir.x(), rho * dir.y(), z)) && rho < 1.0) rho += 1e-5;
        if (rho < 1e-4) continue;  // a profile's axis point outside (none here)
        const Vec3 out(dir.x() * (rho + 0.5 * t), dir.y() * (rho + 0.5 * t), z);
        EXPECT_TRUE(insideAny(shell, out)) << c.name << " wall at " << out.transpose();
        ++walls;
      }
    }
    EXPECT_GT(walls, 150) << c.name;
    EXPECT_TRUE(insideAny(shell, Vec3(0.1 * t, 0.0, c.inner.bottom - 0.5 * t))) << c.name << " bottom";
    // The mouth stays open: its centre just above the inner top is in no shape.
    const Vec3 mouth = c.mouthCentre();
    EXPECT_FALSE(insideAny(shell, Vec3(mouth.x(), mouth.y(), top + 0.5 * t))) << c.name << " mouth";
  }
}

TEST(PhysicsContainer, NarrowMouthsGetALidAndWideOnesStayOpen) {
  const auto lidCount = [](const std::vector<CollisionShape>& shapes) {
    int n = 0;
    for (const CollisionShape& s : shapes) n += s.name.rfind("shell_lid", 0) == 0;
    return n;
  };
  for (const char* open : {"cup_wide", "mug", "cup_paper", "receiver_bowl", "receiver_plate", "receiver_cup"})
    EXPECT_EQ(lidCount(containerShellShapes(library().container(open))), 0) << open;
  for (const char* closed : {"bottle_water", "bottle_sauce", "can_soda", "carton_juice", "jar_coffee"}) {
    const ContainerModel c = library().container(closed);
    const std::vector<CollisionShape> shell = containerShellShapes(c);
    EXPECT_GT(lidCount(shell), 0) << closed;
    // The lid covers the top away from the mouth: half way between the mouth's edge and the wall.
    const double top = c.inner.bottom + c.inner.height;
    const Eigen::Vector2d m = c.mouthCentre().head<2>();
    const Eigen::Vector2d away = m.norm() > 1e-6 ? Eigen::Vector2d(-m.normalized()) : Eigen::Vector2d::UnitX();
    std::vector<Eigen::Vector2d> mouth;
    for (const Vec3& p : c.mouth) mouth.push_back(p.head<2>());
    double s_mouth = 0.0, s_wall = 0.0;
    while (inPolygon(m + away * s_mouth, mouth)) s_mouth += 1e-5;
    while (innerVolumeContains(c, Vec3((m + away * s_wall).x(), (m + away * s_wall).y(), top - 1e-4))) s_wall += 1e-5;
    ASSERT_LT(s_mouth + 0.002, s_wall) << closed;
    const Eigen::Vector2d covered = m + away * (0.5 * (s_mouth + s_wall));
    EXPECT_TRUE(insideAny(shell, Vec3(covered.x(), covered.y(), top + 0.002))) << closed << " " << covered.transpose();
  }
}

TEST(PhysicsContainer, KeepsOnlyTheSolidsClearOfTheInnerVolume) {
  const auto names = [](const std::vector<CollisionShape>& shapes) {
    std::vector<std::string> out;
    for (const CollisionShape& s : shapes)
      if (s.name.rfind("shell_", 0) != 0) out.push_back(s.name);
    return out;
  };
  EXPECT_EQ(names(containerShellShapes(library().container("mug"))), std::vector<std::string>{"handle"});
  EXPECT_TRUE(names(containerShellShapes(library().container("bottle_water"))).empty());  // body, shoulder, neck
  EXPECT_TRUE(names(containerShellShapes(library().container("receiver_bowl"))).empty());  // the foot reaches z 0.02 > bottom 0
  PhysicsContainerOptions clip;
  clip.clip_spout = true;
  EXPECT_EQ(names(containerShellShapes(library().container("jug_measuring"), clip)),
            std::vector<std::string>{"handle"});  // the spout box reaches into the column
  // A nozzle wholly above the inner top, over the mouth, would plug it: it goes too.
  ContainerModel capped = library().container("cup_wide");
  capped.collision.push_back({"nozzle", Shape::cylinder(0.01, 0.02), Pose(Eigen::Translation3d(0, 0, 0.11))});
  capped.collision.push_back({"lug", Shape::box(0.01, 0.01, 0.02), Pose(Eigen::Translation3d(0.06, 0, 0.11))});
  EXPECT_EQ(names(containerShellShapes(capped)), std::vector<std::string>{"lug"});
  // The glass keeps its foot and stem (below the raised bowl), not the bowl's cylinders.
  const ContainerModel glass = parseContainer(kGlass, "glass.yaml");
  const std::vector<std::string> kept = names(containerShellShapes(glass));
  ASSERT_FALSE(kept.empty());
  for (const CollisionShape& s : containerShellShapes(glass)) {
    if (s.name.rfind("shell_", 0) == 0) continue;
    EXPECT_LE(s.shape.boundingBox(s.origin).max().z(), glass.inner.bottom + 1e-9) << s.name;
  }
}

/// A 1 m x 1 m table whose top is at z = 0.7.
int addTable(PhysicsWorld& world) {
  return world.addStaticBody("table", {{"top", Shape::box(1.0, 1.0, 0.04), Pose(Eigen::Translation3d(0, 0, 0.68))}},
                             Pose::Identity());
}

TEST(PhysicsContainer, EveryShippedSourceStandsStillOnTheTable) {
  int tested = 0;
  for (const ContainerModel& c : library().allContainers()) {
    if (c.role != ContainerRole::Source || !c.graspable) continue;
    PhysicsWorld world;
    addTable(world);
    const PhysicsContainerOptions o = optionsFor(c);
    const double lowest = boundingBox(containerShellShapes(c, o)).min().z();
    const Pose start(Eigen::Translation3d(0.05, -0.02, 0.7 - lowest));
    const int body = addContainerBody(world, c.name, c, start, ContainerBodyKind::Dynamic, o);
    EXPECT_EQ(world.bodyKind(body), PhysicsBodyKind::Rigid);
    EXPECT_NEAR(world.mass(body), c.empty_mass, 1e-12);
    world.run(1.0);
    const Pose end = world.bodyPose(body);
    EXPECT_LT((end.translation() - start.translation()).norm(), 1e-3) << c.name;
    EXPECT_LT(Eigen::AngleAxisd(end.linear() * start.linear().transpose()).angle(), 0.01) << c.name;
    EXPECT_LT(world.linearVelocity(body).norm(), 2e-3) << c.name;
    EXPECT_NEAR(world.contactForce(body, 0), c.empty_mass * world.options().gravity, 0.1 * c.empty_mass * 9.81)
        << c.name;
    ++tested;
  }
  EXPECT_GE(tested, 15);
}

TEST(PhysicsContainer, AReceiverCanBeStatic) {
  PhysicsWorld world;
  const ContainerModel bowl = library().container("receiver_bowl");
  const int body = addContainerBody(world, "receiver", bowl, Pose(Eigen::Translation3d(0, 0, 0.704)),
                                    ContainerBodyKind::Static);
  EXPECT_EQ(world.bodyKind(body), PhysicsBodyKind::Static);
  world.run(0.1);
  EXPECT_NEAR(world.bodyPose(body).translation().z(), 0.704, 1e-12);
}

TEST(PhysicsContainer, RefusesSpoutsAndBadOptionsNamingTheArgument) {
  const ContainerModel jug = library().container("jug_measuring");
  EXPECT_GT(spoutReach(jug), 0.012);
  EXPECT_LT(spoutReach(library().container("cup_wide")), 1e-9);   // a rim 2 mm wider all round
  EXPECT_LT(spoutReach(library().container("cup_paper")), 1e-9);  // 6 mm wider all round
  EXPECT_EQ(spoutReach(library().container("can_soda")), 0.0);    // inside the outline
  EXPECT_EQ(argumentOf([&] { containerShellShapes(jug); }), "container.mouth");
  try {
    containerShellShapes(jug);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("spout"), std::string::npos) << e.what();
  }
  const ContainerModel cup = library().container("cup_wide");
  PhysicsContainerOptions o;
  o.wall_thickness = 0.0;
  EXPECT_EQ(argumentOf([&] { containerShellShapes(cup, o); }), "options.wall_thickness");
  o = {};
  o.round_segments = 2;
  EXPECT_EQ(argumentOf([&] { containerShellShapes(cup, o); }), "options.round_segments");
  o = {};
  o.lid_strip_width = -1.0;
  EXPECT_EQ(argumentOf([&] { containerShellShapes(cup, o); }), "options.lid_strip_width");
  ContainerModel flat = cup;
  flat.inner.height = 0.0;
  EXPECT_EQ(argumentOf([&] { containerShellShapes(flat); }), "container.inner");
  ContainerModel sunk = cup;
  for (Vec3& m : sunk.mouth) m.z() = 0.05;  // a hole in the side wall
  EXPECT_EQ(argumentOf([&] { containerShellShapes(sunk); }), "container.mouth");
  ContainerModel weightless = cup;
  weightless.empty_mass = 0.0;
  PhysicsWorld world;
  EXPECT_EQ(argumentOf([&] { addContainerBody(world, "cup", weightless, Pose::Identity()); }), "container.empty_mass");
  addContainerBody(world, "cup", cup, Pose::Identity());
  EXPECT_EQ(argumentOf([&] { addContainerBody(world, "cup", cup, Pose::Identity()); }), "name");
}

}  // namespace
}  // namespace decant
