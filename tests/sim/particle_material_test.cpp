#include "decant/sim/particle_material.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "decant/sim/particle_set.hpp"
#include "decant/sim/physics_container.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>

namespace decant {
namespace {

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

std::string argumentOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "nothing thrown";
}

/// Half the capacity of `container` of `material` [kg].
double halfFull(const ContainerModel& container, const MaterialModel& material) {
  return 0.5 * InnerVolume(container).capacity() * material.bulk_density;
}

TEST(ParticleMaterial, DerivesSizeMassAndContactsFromTheMaterialAndFill) {
  const MaterialModel rice = library().material("rice");
  ParticleOptions o;
  const ParticleMaterial p = particleMaterial(rice, 0.15, o);
  const double volume = 0.15 / rice.bulk_density;
  EXPECT_NEAR(o.count * 4.0 / 3.0 * kPi * std::pow(p.radius, 3), o.packing_fraction * volume, 1e-15);
  EXPECT_NEAR(p.mass * o.count, 0.15, 1e-15);
  EXPECT_NEAR(p.density, rice.bulk_density / o.packing_fraction, 1e-9);
  EXPECT_NEAR(p.surface.friction * p.surface.friction, rice.friction, 1e-12);       // pair = product
  EXPECT_NEAR(p.surface.restitution * p.surface.restitution, rice.restitution, 1e-12);
  EXPECT_NEAR(2.0 * p.surface.rolling_friction * p.surface.friction, o.rolling_resistance * p.radius, 1e-15);
  EXPECT_FALSE(p.liquid);
  EXPECT_EQ(p.cohesion_force, 0.0);
  EXPECT_EQ(p.linear_damping, 0.0);
  // More particles, smaller ones: r ~ count^(-1/3).
  o.count = 4800;
  EXPECT_NEAR(particleMaterial(rice, 0.15, o).radius, 0.5 * p.radius, 1e-12);

  const ParticleMaterial water = particleMaterial(library().material("water"), 0.1);
  const ParticleMaterial sauce = particleMaterial(library().material("sauce"), 0.1);
  EXPECT_TRUE(water.liquid);
  EXPECT_TRUE(sauce.liquid);
  EXPECT_NEAR(water.linear_damping, ParticleOptions{}.liquid_damping, 1e-12);
  EXPECT_GT(sauce.linear_damping, water.linear_damping + 0.4);  // 3.4 decades more viscous
  EXPECT_LT(water.surface.friction * water.surface.friction, 0.06);
  EXPECT_EQ(water.surface.rolling_friction, 0.0);

  // Jam-prone: the cohesion classes of coffee (medium) and paper clips (low); not rice, not water.
  EXPECT_TRUE(isJamProne(library().material("coffee_powder")));
  EXPECT_TRUE(isJamProne(library().material("paper_clips")));
  EXPECT_FALSE(isJamProne(rice));
  EXPECT_FALSE(isJamProne(library().material("water")));
  const ParticleMaterial coffee = particleMaterial(library().material("coffee_powder"), 0.05);
  EXPECT_NEAR(coffee.cohesion_force, ParticleOptions{}.cohesion_bond * 2 * coffee.mass * kGravity, 1e-15);
  EXPECT_NEAR(coffee.cohesion_range, ParticleOptions{}.cohesion_range * coffee.radius, 1e-15);
}

TEST(ParticleMaterial, RefusesNamingTheArgument) {
  const MaterialModel rice = library().material("rice");
  EXPECT_EQ(argumentOf([&] { particleMaterial(rice, 0.0); }), "fill_mass");
  EXPECT_EQ(argumentOf([&] { particleMaterial(rice, std::nan("")); }), "fill_mass");
  ParticleOptions o;
  o.count = 0;
  EXPECT_EQ(argumentOf([&] { particleMaterial(rice, 0.1, o); }), "options.count");
  o = {};
  o.packing_fraction = 0.8;
  EXPECT_EQ(argumentOf([&] { particleMaterial(rice, 0.1, o); }), "options.packing_fraction");
  o = {};
  o.cohesion_range = 0.0;
  EXPECT_EQ(argumentOf([&] { particleMaterial(rice, 0.1, o); }), "options.cohesion_range");
  MaterialModel bad = rice;
  bad.bulk_density = 0.0;
  EXPECT_EQ(argumentOf([&] { particleMaterial(bad, 0.1); }), "material");

  PhysicsWorld world;
  const ContainerModel cup = library().container("cup_wide");
  const int body = addContainerBody(world, "cup", cup, Pose(Eigen::Translation3d(0, 0, 0.8)));
  const double full = 2.0 * halfFull(cup, rice);
  EXPECT_EQ(argumentOf([&] { ParticleSet(world, body, cup, rice, 1.01 * full, 1); }), "fill_mass");
  EXPECT_EQ(argumentOf([&] { ParticleSet(world, body, cup, rice, 0.99 * full, 1); }), "fill_mass");  // lattice too small
  EXPECT_EQ(argumentOf([&] { ParticleSet(world, 7, cup, rice, 0.1, 1); }), "container_body");
  o = {};
  o.count = 10;
  ParticleSet few(world, body, cup, rice, 0.01, 1, o);
  EXPECT_EQ(argumentOf([&] { few.body(10); }), "particle");
  EXPECT_EQ(world.bodyName(few.body(3)), "particle_3");
  const int bodies = world.bodyCount();
  EXPECT_EQ(argumentOf([&] { ParticleSet(world, body, cup, rice, 0.01, 1, o); }), "options.name");  // names taken
  EXPECT_EQ(world.bodyCount(), bodies);  // nothing added
}

/// A source on a kinematic tilt about a horizontal axis through its lip, above a table.
struct PourRig {
  PhysicsWorld world{particleWorldOptions()};
  ContainerModel container;
  int table = -1, source = -1, receiver = -1;
  ContainerModel bowl = library().container("receiver_bowl");
  Pose upright = Pose::Identity();
  Vec3 pivot_c = Vec3::Zero();  // the lip, container frame
  std::unique_ptr<ParticleSet> particles;

  PourRig(const std::string& container_name, const MaterialModel& material, double fill, std::uint64_t seed,
          const ParticleOptions& options = {})
      : container(library().container(container_name)) {
    table = world.addStaticBody("table", {{"top", Shape::box(1.0, 1.0, 0.04), Pose(Eigen::Translation3d(0, 0, 0.68))}},
                                Pose::Identity());
    const double lowest = boundingBox(containerShellShapes(container)).min().z();
    upright = Pose(Eigen::Translation3d(0.0, 0.0, 0.85 - lowest));
    source = addContainerBody(world, "source", container, upright);
    double lip_x = 0.0;
    for (const Vec3& m : container.mouth) lip_x = std::max(lip_x, m.x());
    pivot_c = Vec3(std::min(lip_x, container.inner.radius), 0.0, container.inner.bottom + container.inner.height);
    particles = std::make_unique<ParticleSet>(world, source, container, material, fill, seed, options);
    // A static bowl on the table under the lip, 3 cm further out.
    const double bowl_lowest = boundingBox(containerShellShapes(bowl)).min().z();
    receiver = addContainerBody(world, "receiver", bowl,
                                Pose(Eigen::Translation3d((upright * pivot_c).x() + 0.03, 0.0, 0.7 - bowl_lowest)),
                                ContainerBodyKind::Static);
  }
  /// The source tilted by theta about the container's +y axis through the lip (+x side down).
  Pose at(double theta) const {
    const Vec3 pivot_w = upright * pivot_c;
    return Pose(Eigen::Translation3d(pivot_w)) * Eigen::AngleAxisd(theta, Vec3::UnitY()) *
           Eigen::Translation3d(-pivot_c);
  }
  /// Holds the source upright for `settle` s, tilts it at `rate` [rad/s] to `theta`, holds for `hold` s.
  void pour(double settle, double theta, double rate, double hold) {
    const double dt = world.options().time_step;
    for (double t = 0.0; t < settle; t += dt) {
      world.setBodyPose(source, upright);
      particles->step();
    }
    for (double a = 0.0; a < theta; a = std::min(theta, a + rate * dt)) {
      world.setBodyPose(source, at(std::min(theta, a + rate * dt)));
      particles->step();
    }
    for (double t = 0.0; t < hold; t += dt) {
      world.setBodyPose(source, at(theta));
      particles->step();
    }
  }
  double poured() const { return particles->massOutside(source, container); }
};

TEST(ParticleSet, FillsTheInnerVolumeWithoutOverlapAndStaysInUpright) {
  const MaterialModel rice = library().material("rice");
  const ContainerModel cup = library().container("cup_wide");
  const double fill = halfFull(cup, rice);
  PhysicsWorld world(particleWorldOptions());
  world.addStaticBody("table", {{"top", Shape::box(1.0, 1.0, 0.04), Pose(Eigen::Translation3d(0, 0, 0.68))}},
                      Pose::Identity());
  const double lowest = boundingBox(containerShellShapes(cup)).min().z();
  const int body = addContainerBody(world, "cup", cup, Pose(Eigen::Translation3d(0.0, 0.0, 0.7 - lowest)));
  ParticleSet set(world, body, cup, rice, fill, 7);
  EXPECT_EQ(set.count(), ParticleOptions{}.count);
  EXPECT_NEAR(set.totalMass(), fill, 1e-12);
  EXPECT_GE(set.minimumSeparation(), 2.0 * set.material().radius);
  EXPECT_NEAR(set.massInside(body, cup), fill, 1e-12);
  // Placement: every particle at least its radius inside the inner volume, seeded jitter.
  const Pose to_cup = world.bodyPose(body).inverse();
  for (int i = 0; i < set.count(); ++i) EXPECT_TRUE(innerVolumeContains(cup, to_cup * set.position(i), set.material().radius));
  {
    PhysicsWorld other(particleWorldOptions());
    const int cup2 = addContainerBody(other, "cup", cup, world.bodyPose(body));
    ParticleOptions seeded;
    const ParticleSet same(other, cup2, cup, rice, fill, 7, seeded);
    EXPECT_EQ(same.position(123), set.position(123));
    seeded.name = "other";
    const ParticleSet different(other, cup2, cup, rice, fill, 8, seeded);
    EXPECT_NE(different.position(123), set.position(123));
    EXPECT_LT((different.position(123) - set.position(123)).norm(), 2.0 * set.material().radius * ParticleOptions{}.placement_gap);
  }
  const auto start = std::chrono::steady_clock::now();
  const double seconds = 1.5;
  set.run(seconds);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[ particles ] " << set.count() << " particles (radius " << set.material().radius * 1000.0
            << " mm): " << seconds / wall << " simulated s per wall s, " << set.count() * seconds / wall
            << " particle-seconds per wall second\n";
  EXPECT_GE(set.massInside(body, cup), 0.99 * fill);
  // The cup stays on the table under its load, and the grains came to rest in it.
  EXPECT_LT((world.bodyPose(body).translation() - Vec3(0.0, 0.0, 0.7 - lowest)).norm(), 1.5e-3);
  const double bottom = 0.7 - lowest + cup.inner.bottom;  // the inner bottom, world
  EXPECT_NEAR(set.massBelow(bottom + 0.75 * cup.inner.height, 0.05), fill, 1e-12);
  EXPECT_LT(set.massBelow(bottom + 0.25 * cup.inner.height), 0.7 * fill);  // it is a pile, not a puddle
}

TEST(ParticleSet, FillsATiltedContainerFromItsLowSide) {
  // A cup held at 30 deg (+x side down): the particles fill the inner volume from its lowest part.
  const MaterialModel peas = library().material("peas");
  const ContainerModel cup = library().container("cup_wide");
  PhysicsWorld world(particleWorldOptions());
  const Pose tilted(Eigen::Translation3d(0.0, 0.0, 0.9) * Eigen::AngleAxisd(deg2rad(30.0), Vec3::UnitY()));
  const int body = addContainerBody(world, "cup", cup, tilted);
  ParticleOptions o;
  o.count = 200;
  const ParticleSet set(world, body, cup, peas, 0.2 * InnerVolume(cup).capacity() * peas.bulk_density, 3, o);
  Vec3 mean = Vec3::Zero();
  for (int i = 0; i < set.count(); ++i) {
    const Vec3 p = tilted.inverse() * set.position(i);
    EXPECT_TRUE(innerVolumeContains(cup, p, set.material().radius)) << i;
    mean += p / set.count();
  }
  // Towards the low side, as the held volume's centroid (InnerVolume) is.
  const Vec3 held = InnerVolume(cup).centroid(0.2 * InnerVolume(cup).capacity(), tilted.linear());
  EXPECT_GT(held.x(), 0.005);
  EXPECT_GT(mean.x(), 0.5 * held.x()) << held.transpose();
  EXPECT_LT(mean.z(), cup.inner.bottom + 0.3 * cup.inner.height);
}

TEST(ParticleSet, AnUpsideDownCartonLosesParticlesOnlyThroughItsMouth) {
  // The lid's strips and the walls leave no gap: whatever leaves falls from under the mouth.
  const MaterialModel water = library().material("water");
  const ContainerModel carton = library().container("carton_juice");
  PhysicsWorld world(particleWorldOptions());
  const Pose flipped(Eigen::Translation3d(0.0, 0.0, 1.0) * Eigen::AngleAxisd(kPi, Vec3::UnitX()));
  const int body = addContainerBody(world, "carton", carton, flipped, ContainerBodyKind::Static);
  ParticleOptions o;
  o.count = 400;
  ParticleSet set(world, body, carton, water, 0.3 * InnerVolume(carton).capacity() * water.bulk_density, 5, o);
  ASSERT_LT(2.0 * set.material().radius, carton.inner.mouth_opening);  // grains can pass the mouth
  // Where each particle is (container frame) on the first step it is found outside the inner volume.
  double mouth_radius = 0.0;
  for (const Vec3& m : carton.mouth) mouth_radius = std::max(mouth_radius, (m - carton.mouthCentre()).norm());
  const double top = carton.inner.bottom + carton.inner.height;
  std::vector<bool> left(static_cast<std::size_t>(set.count()), false);
  int out = 0;
  for (int k = 0; k < 300; ++k) {
    set.step();
    for (int i = 0; i < set.count(); ++i) {
      if (left[static_cast<std::size_t>(i)]) continue;
      const Vec3 p = flipped.inverse() * set.position(i);
      if (innerVolumeContains(carton, p)) continue;
      left[static_cast<std::size_t>(i)] = true;
      ++out;
      EXPECT_GT(p.z(), top - 1e-3) << i;  // through the top, not a wall or the bottom
      EXPECT_LT((p - carton.mouthCentre()).head<2>().norm(), mouth_radius + 1e-3) << i << " at " << p.transpose();
    }
  }
  EXPECT_GT(out, 10);  // it does pour through the mouth
  EXPECT_GT(set.massInside(body, carton), 0.5 * set.totalMass());  // but slowly: the mouth is ~3 particles wide
}

TEST(ParticleSet, PoursPastTheFlowModelsOnsetAndHoldsWellBelowIt) {
  const MaterialModel rice = library().material("rice");
  const ContainerModel cup = library().container("cup_wide");
  const double fill = halfFull(cup, rice);
  const double onset = InnerVolume(cup).onsetTilt(fill / rice.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  ASSERT_GT(onset, 0.6);
  const double repose = std::atan(rice.friction);  // the flow model's static angle of repose
  {
    PourRig below("cup_wide", rice, fill, 11);
    below.pour(0.3, onset - 0.3, 1.0, 0.5);
    std::cout << "[ pour ] rice, cup_wide at " << rad2deg(onset - 0.3) << " deg: " << below.poured() / fill << "\n";
    EXPECT_LE(below.poured(), 0.01 * fill) << "tilt " << rad2deg(onset - 0.3) << " deg";
  }
  double received = 0.0;
  const auto pastOnset = [&](std::uint64_t seed) {
    PourRig past("cup_wide", rice, fill, seed);
    past.pour(0.3, onset + repose + 0.3, 1.0, 0.5);
    received = past.particles->massInside(past.receiver, past.bowl);
    return past.poured();
  };
  const double poured = pastOnset(11);
  std::cout << "[ pour ] rice, cup_wide at " << rad2deg(onset + repose + 0.3) << " deg: " << poured / fill
            << " of the fill poured, " << received / fill << " in the bowl\n";
  EXPECT_GE(poured, 0.1 * fill) << "tilt " << rad2deg(onset + repose + 0.3) << " deg";
  // Most of it lands in the bowl under the lip (the rest is still falling or bounced off).
  EXPECT_GE(received, 0.5 * poured) << received << " of " << poured << " kg";
  // The same seed pours the same mass, bit for bit.
  EXPECT_EQ(pastOnset(11), poured);
}

TEST(ParticleSet, LiquidParticlesPourWhereGrainsStillHold) {
  // Water (low friction, no rolling resistance) against rice (friction, rolling resistance) in the
  // same cup at the same tilt, past the level-surface onset but short of rice's repose.
  const MaterialModel water = library().material("water"), rice = library().material("rice");
  const ContainerModel cup = library().container("cup_wide");
  const double volume = 0.5 * InnerVolume(cup).capacity();
  const double onset = InnerVolume(cup).onsetTilt(volume, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  const auto poured = [&](const MaterialModel& m) {
    PourRig rig("cup_wide", m, volume * m.bulk_density, 3);
    EXPECT_EQ(rig.particles->material().liquid, &m == &water);
    rig.pour(0.3, onset + 0.45, 1.0, 0.5);
    return rig.poured() / (volume * m.bulk_density);
  };
  const double from_water = poured(water), from_rice = poured(rice);
  std::cout << "[ pour ] cup_wide at " << rad2deg(onset + 0.45) << " deg: water " << from_water << ", rice " << from_rice
            << " of the fill\n";
  EXPECT_GE(from_water, 0.1);
  EXPECT_LE(from_rice, 0.03);
}

TEST(ParticleSet, CohesionHoldsAJamProneMaterialTogether) {
  // Coffee powder in the mug, tilted to where it pours freely without cohesion.
  const MaterialModel coffee = library().material("coffee_powder");
  MaterialModel loose = coffee;
  loose.cohesion = 0;
  const ContainerModel mug = library().container("mug");
  const double fill = halfFull(mug, coffee);
  const double onset = InnerVolume(mug).onsetTilt(fill / coffee.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  const double tilt = onset + std::atan(coffee.friction) + 0.3;
  const auto poured = [&](const MaterialModel& m) {
    PourRig rig("mug", m, fill, 5);
    rig.pour(0.3, tilt, 1.0, 0.5);
    return rig.poured();
  };
  const double free_flow = poured(loose), cohesive = poured(coffee);
  std::cout << "[ pour ] coffee, mug at " << rad2deg(tilt) << " deg: " << free_flow / fill << " without cohesion, "
            << cohesive / fill << " with\n";
  EXPECT_GE(free_flow, 0.15 * fill);
  EXPECT_LE(cohesive, 0.3 * free_flow) << "free " << free_flow << " kg, cohesive " << cohesive << " kg";
}

}  // namespace
}  // namespace decant
