#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/container_family.hpp"
#include "decant/model/container_writer.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace decant {
namespace {

namespace fs = std::filesystem;

/// Tests use seeds below kFirstBenchmarkSeed only (the benchmarks' seeds stay unseen).
const std::uint64_t kTestSeeds[] = {0, 1, 7, 42, 311, 999};
constexpr int kPerSeed = 4;
constexpr double kTol = 1e-9;

/// The collision shape named `name`, or nullptr.
const CollisionShape* shapeNamed(const ContainerModel& c, const std::string& name) {
  for (const auto& s : c.collision)
    if (s.name == name) return &s;
  return nullptr;
}

/// Outer width of a shape: a cylinder's diameter, a box's x size.
double widthOf(const CollisionShape& s) {
  return s.shape.type == Shape::Type::Box ? s.shape.size.x() : 2.0 * s.shape.radius();
}

/// The inner prism's bottom.
double innerBottom(const ContainerModel& c) { return c.inner.bottom; }

/// The inner prism's axis-aligned bounds in the container frame.
Eigen::AlignedBox3d innerBox(const ContainerModel& c) {
  Eigen::AlignedBox3d box;
  const double z0 = innerBottom(c), z1 = z0 + c.inner.height;
  if (c.inner.footprint.empty()) {
    box.extend(Vec3(-c.inner.radius, -c.inner.radius, z0));
    box.extend(Vec3(c.inner.radius, c.inner.radius, z1));
  } else {
    for (const auto& p : c.inner.footprint) {
      box.extend(Vec3(p.x(), p.y(), z0));
      box.extend(Vec3(p.x(), p.y(), z1));
    }
  }
  return box;
}

bool within(const Eigen::AlignedBox3d& inner, const Eigen::AlignedBox3d& outer) {
  return (inner.min().array() >= outer.min().array() - kTol).all() &&
         (inner.max().array() <= outer.max().array() + kTol).all();
}

/// True when some upright shape centred on the z axis is `width` across over the grasp's z span.
bool graspOnBody(const ContainerModel& c) {
  const GraspCylinder& g = *c.graspable;
  const double z0 = std::min(g.p1.z(), g.p2.z()), z1 = std::max(g.p1.z(), g.p2.z());
  for (const auto& s : c.collision) {
    if (s.shape.type != Shape::Type::Cylinder && s.shape.type != Shape::Type::Box) continue;
    if (!s.origin.linear().isIdentity(0.0) || std::abs(s.origin.translation().x()) > kTol ||
        std::abs(s.origin.translation().y()) > kTol)
      continue;
    const double half = s.shape.halfExtents().z(), centre = s.origin.translation().z();
    if (std::abs(widthOf(s) - g.width) < kTol && z0 >= centre - half - kTol && z1 <= centre + half + kTol) return true;
  }
  return false;
}

/// Every check a generated container must pass, whatever its family.
void expectConsistent(const GeneratedContainer& g) {
  SCOPED_TRACE(g.model.name);
  const ContainerModel& c = g.model;
  const FamilyRanges& ranges = familyRanges(g.family);
  const CollisionShape* body = shapeNamed(c, "body");
  ASSERT_NE(body, nullptr);
  EXPECT_TRUE(ranges.width.contains(widthOf(*body))) << widthOf(*body);
  EXPECT_NEAR(c.bounding_box.min().z(), 0.0, kTol);  // stands on the frame's origin
  EXPECT_TRUE(ranges.height.contains(c.bounding_box.max().z())) << c.bounding_box.max().z();
  EXPECT_TRUE(ranges.mass.contains(c.empty_mass)) << c.empty_mass;
  EXPECT_GT(c.initial_pouring_angle, deg2rad(20.0));
  EXPECT_LT(c.initial_pouring_angle, deg2rad(75.0));
  if (ranges.source_share == 1.0) {
    EXPECT_EQ(c.role, ContainerRole::Source);
  }
  if (ranges.source_share == 0.0) {
    EXPECT_EQ(c.role, ContainerRole::Receiver);
  }
  // The inner prism lies inside the collision shapes' box and within the body's footprint.
  EXPECT_TRUE(within(innerBox(c), c.bounding_box)) << innerBox(c).min().transpose() << " / "
                                                    << innerBox(c).max().transpose();
  const Vec3 body_half = body->shape.halfExtents();
  EXPECT_LE(innerBox(c).max().x(), body_half.x() + kTol);
  EXPECT_LE(innerBox(c).max().y(), body_half.y() + kTol);
  // The mouth is level, at the top of the inner volume.
  for (const auto& p : c.mouth) EXPECT_NEAR(p.z(), innerBottom(c) + c.inner.height, kTol);
  EXPECT_GT(c.inner.mouth_opening, 0.0);
  // Sources are held on their body, the fingers closing across its outer width there.
  if (c.role == ContainerRole::Source) {
    ASSERT_TRUE(c.graspable.has_value());
  }
  if (c.graspable) {
    EXPECT_TRUE(graspOnBody(c));
  }
  // The flow model takes it.
  const InnerVolume volume(c);
  EXPECT_GT(volume.capacity(), 0.0);
  EXPECT_LT(volume.capacity(), c.bounding_box.volume());
}

TEST(ContainerFamily, NamesRoundTripAndUnknownOnesListTheValidNames) {
  ASSERT_EQ(allContainerFamilies().size(), 12u);
  for (ContainerFamily f : allContainerFamilies()) EXPECT_EQ(containerFamilyFromName(toString(f)), f);
  try {
    containerFamilyFromName("teapot");
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "family");
    EXPECT_NE(std::string(e.what()).find("unknown family 'teapot'; expects cup, mug, stemmed_glass"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("plate or all"), std::string::npos) << e.what();
  }
}

TEST(ContainerFamily, EveryFamilyAtSeveralSeedsIsConsistentAndInItsRanges) {
  for (ContainerFamily f : allContainerFamilies())
    for (std::uint64_t seed : kTestSeeds)
      for (int i = 0; i < kPerSeed; ++i) expectConsistent(generateContainer(f, seed, static_cast<std::uint64_t>(i)));
}

TEST(ContainerFamily, FamiliesHaveTheirParts) {
  for (std::uint64_t seed : kTestSeeds) {
    for (int i = 0; i < kPerSeed; ++i) {
      const auto index = static_cast<std::uint64_t>(i);
      for (ContainerFamily f : {ContainerFamily::Mug, ContainerFamily::Jug, ContainerFamily::Kettle}) {
        const ContainerModel c = generateContainer(f, seed, index).model;
        const CollisionShape* handle = shapeNamed(c, "handle");
        ASSERT_NE(handle, nullptr) << c.name;
        EXPECT_LT(handle->origin.translation().x(), -shapeNamed(c, "body")->shape.radius()) << c.name;  // on -x
      }
      {  // pourer: a small mouth 13-40 mm off the axis
        const ContainerModel c = generateContainer(ContainerFamily::Pourer, seed, index).model;
        const Vec3 centre = c.mouthCentre();
        EXPECT_GE(std::hypot(centre.x(), centre.y()), 0.013 - kTol) << c.name;
        EXPECT_LE(std::hypot(centre.x(), centre.y()), 0.040 + kTol) << c.name;
        EXPECT_LT(c.inner.mouth_opening, 0.02) << c.name;
        EXPECT_NE(shapeNamed(c, "spout"), nullptr);
      }
      {  // kettle: the mouth at a spout tip 40-140 mm beyond the body, inside the spout capsule's box
        const ContainerModel c = generateContainer(ContainerFamily::Kettle, seed, index).model;
        const double reach = c.mouthCentre().x() - shapeNamed(c, "body")->shape.radius();
        EXPECT_GE(reach, 0.040 - kTol) << c.name;
        EXPECT_LE(reach, 0.140 + kTol) << c.name;
        const CollisionShape* spout = shapeNamed(c, "spout");
        ASSERT_NE(spout, nullptr);
        EXPECT_EQ(spout->shape.type, Shape::Type::Capsule);
        // The mouth circle lies inside the capsule's end sphere (its segment ends at the tip).
        const Vec3 axis = spout->origin.linear().col(2);
        const Vec3 end = spout->origin.translation() + 0.5 * spout->shape.length() * axis;
        for (const auto& p : c.mouth) EXPECT_LT((p - end).norm(), spout->shape.radius()) << c.name;
      }
      {  // jug: a lip 8-30 mm beyond the body on +x
        const ContainerModel c = generateContainer(ContainerFamily::Jug, seed, index).model;
        double tip = 0.0;
        for (const auto& p : c.mouth) tip = std::max(tip, p.x());
        const double reach = tip - shapeNamed(c, "body")->shape.radius();
        EXPECT_GE(reach, 0.008 - kTol) << c.name;
        EXPECT_LE(reach, 0.030 + kTol) << c.name;
      }
      {  // carton: a square footprint, the cap off the axis on the gable
        const ContainerModel c = generateContainer(ContainerFamily::Carton, seed, index).model;
        EXPECT_EQ(c.inner.footprint.size(), 4u);
        EXPECT_GT(c.mouthCentre().x(), 0.01) << c.name;
        EXPECT_NE(shapeNamed(c, "gable"), nullptr);
      }
      {  // bottle: a small mouth on a neck narrower than the body
        const ContainerModel c = generateContainer(ContainerFamily::Bottle, seed, index).model;
        EXPECT_LT(shapeNamed(c, "neck")->shape.radius(), shapeNamed(c, "shoulder")->shape.radius());
        EXPECT_LT(shapeNamed(c, "shoulder")->shape.radius(), shapeNamed(c, "body")->shape.radius());
        EXPECT_LT(c.inner.mouth_opening, 0.04) << c.name;
      }
    }
  }
}

TEST(ContainerFamily, StemmedGlassesRaiseTheirBowlAndAreHeldAtTheBowlOrTheStem) {
  int at_stem = 0, at_bowl = 0;
  for (std::uint64_t seed : kTestSeeds) {
    for (int i = 0; i < kPerSeed; ++i) {
      const auto index = static_cast<std::uint64_t>(i);
      const ContainerModel c = generateContainer(ContainerFamily::StemmedGlass, seed, index).model;
      const CollisionShape* stem = shapeNamed(c, "stem");
      const CollisionShape* bowl = shapeNamed(c, "body");
      ASSERT_NE(stem, nullptr);
      ASSERT_NE(shapeNamed(c, "foot"), nullptr);
      const double stem_top = stem->origin.translation().z() + 0.5 * stem->shape.length();
      EXPECT_GT(c.inner.bottom, stem_top) << c.name;  // the inner volume starts in the bowl, above its base
      EXPECT_LE(c.inner.radius, bowl->shape.radius()) << c.name;
      ASSERT_TRUE(c.graspable.has_value());
      if (std::abs(c.graspable->width - 2.0 * stem->shape.radius()) < kTol) ++at_stem;
      if (std::abs(c.graspable->width - 2.0 * bowl->shape.radius()) < kTol) ++at_bowl;
      // Upright and full to the rim, it holds its capacity; the volume below the bowl is empty.
      const InnerVolume volume(c);
      EXPECT_NEAR(volume.volumeBelow(stem_top, Eigen::Matrix3d::Identity()), 0.0, 1e-12) << c.name;
    }
  }
  EXPECT_GT(at_stem, 0);
  EXPECT_GT(at_bowl, 0);
  EXPECT_EQ(at_stem + at_bowl, static_cast<int>(std::size(kTestSeeds)) * kPerSeed);
}

TEST(ContainerFamily, RolesFollowTheFamilies) {
  int cup_receivers = 0, cups = 0;
  for (std::uint64_t seed : kTestSeeds)
    for (int i = 0; i < 10; ++i, ++cups)
      if (generateContainer(ContainerFamily::Cup, seed, static_cast<std::uint64_t>(i)).model.role ==
          ContainerRole::Receiver)
        ++cup_receivers;
  EXPECT_GT(cup_receivers, 0);  // some cups are receivers (a quarter of them)
  EXPECT_LT(cup_receivers, cups / 2);
}

TEST(ContainerFamily, SameSeedSameBytesAndContainerIDoesNotDependOnTheCount) {
  const auto a = generateContainers("all", 17, 30), b = generateContainers("all", 17, 30);
  const auto few = generateContainers("all", 17, 5);
  ASSERT_EQ(a.size(), 30u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].yaml, b[i].yaml);
    if (i < few.size()) {
      EXPECT_EQ(a[i].yaml, few[i].yaml);
    }
    EXPECT_EQ(a[i].family, allContainerFamilies()[i % 12]);
    EXPECT_EQ(a[i].model.name, std::string(toString(a[i].family)) + "_17_" + std::to_string(i));
  }
  // `--family mug` and `--family all` agree on the container they both name.
  EXPECT_EQ(generateContainers("mug", 17, 2)[1].yaml, a[1].yaml);
}

TEST(ContainerFamily, DifferentSeedsAndIndicesDiffer) {
  for (ContainerFamily f : allContainerFamilies()) {
    const std::string a = generateContainer(f, 3, 0).yaml, b = generateContainer(f, 4, 0).yaml;
    const std::string c = generateContainer(f, 3, 1).yaml;
    // Compare past the name lines, which differ anyway.
    const auto body = [](const std::string& text) { return text.substr(text.find("role:")); };
    EXPECT_NE(body(a), body(b)) << toString(f);
    EXPECT_NE(body(a), body(c)) << toString(f);
  }
}

TEST(ContainerFamily, CountAndFamilyAreChecked) {
  const auto expectRefused = [](const std::string& family, long long count, const std::string& argument,
                                const std::string& reason) {
    try {
      generateContainers(family, 0, count);
      ADD_FAILURE() << "expected InvalidArgument for " << family << " " << count;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), argument);
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  expectRefused("teapot", 3, "family", "unknown family 'teapot'");
  expectRefused("cup", 0, "count", "must be in 1..10000, got 0");
  expectRefused("all", -2, "count", "got -2");
  expectRefused("all", kMaxGeneratedContainers + 1, "count", "got 10001");
}

/// The fields parseContainer reads, compared exactly (rotations to 1e-12: they travel as rpy).
void expectSameModel(const ContainerModel& a, const ContainerModel& b) {
  SCOPED_TRACE(a.name);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.role, b.role);
  EXPECT_EQ(a.empty_mass, b.empty_mass);
  EXPECT_EQ(a.initial_pouring_angle, b.initial_pouring_angle);
  ASSERT_EQ(a.graspable.has_value(), b.graspable.has_value());
  if (a.graspable) {
    EXPECT_EQ(a.graspable->p1, b.graspable->p1);
    EXPECT_EQ(a.graspable->p2, b.graspable->p2);
    EXPECT_EQ(a.graspable->width, b.graspable->width);
  }
  EXPECT_EQ(a.mouth, b.mouth);
  ASSERT_EQ(a.collision.size(), b.collision.size());
  for (std::size_t i = 0; i < a.collision.size(); ++i) {
    EXPECT_EQ(a.collision[i].name, b.collision[i].name);
    EXPECT_EQ(a.collision[i].shape.type, b.collision[i].shape.type);
    EXPECT_EQ(a.collision[i].shape.size, b.collision[i].shape.size);
    EXPECT_EQ(a.collision[i].origin.translation(), b.collision[i].origin.translation());
    EXPECT_TRUE(a.collision[i].origin.linear().isApprox(b.collision[i].origin.linear(), 1e-12)) << a.collision[i].name;
  }
  EXPECT_EQ(a.inner.radius, b.inner.radius);
  EXPECT_EQ(a.inner.footprint, b.inner.footprint);
  EXPECT_EQ(a.inner.bottom, b.inner.bottom);
  EXPECT_EQ(a.inner.height, b.inner.height);
  EXPECT_EQ(a.inner.mouth_opening, b.inner.mouth_opening);
}

TEST(ContainerWriter, ShippedAndGeneratedContainersRoundTrip) {
  for (const ContainerModel& shipped : ModelLibrary(DECANT_TEST_MODEL_DIR).allContainers()) {
    if (!shipped.inner.profile.empty()) {  // from `revolved`: refused, the explicit fields cannot hold it
      EXPECT_THROW(containerYaml(shipped), InvalidArgument);
      continue;
    }
    expectSameModel(parseContainer(containerYaml(shipped), shipped.name + ".yaml"), shipped);
  }
  for (const auto& g : generateContainers("all", 99, 24))
    expectSameModel(parseContainer(containerYaml(g.model, {"a comment\nover two lines", g.description}),
                                   g.model.name + ".yaml"),
                    g.model);
}

TEST(ContainerWriter, NumbersAreShortAndExact) {
  EXPECT_EQ(shortestDecimal(0.0345), "0.0345");
  EXPECT_EQ(shortestDecimal(-0.0), "0");
  EXPECT_EQ(shortestDecimal(1e-5), "1e-05");
  EXPECT_EQ(shortestDecimal(0.1 + 0.2), "0.30000000000000004");
  ContainerModel bad = generateContainer(ContainerFamily::Cup, 0, 0).model;
  bad.empty_mass = std::nan("");
  EXPECT_THROW(containerYaml(bad), InvalidArgument);
  bad.name.clear();
  EXPECT_THROW(containerYaml(bad), InvalidArgument);
}

TEST(ContainerFamily, WritesAModelsDirectoryAndNeverOverwrites) {
  const test::TempDir dir;
  const auto containers = generateContainers("all", 5, 13);
  const auto paths = writeGeneratedContainers(containers, dir.path());
  ASSERT_EQ(paths.size(), 13u);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    EXPECT_EQ(fs::path(paths[i]).parent_path(), fs::path(dir.path()) / "containers");
    std::ifstream in(paths[i], std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(), containers[i].yaml);
    expectSameModel(loadContainer(paths[i]), containers[i].model);
  }
  EXPECT_EQ(ModelLibrary(dir.path()).allContainers().size(), 13u);
  // Again into the same folder: refused, naming the first file that exists, and nothing written.
  const auto more = generateContainers("all", 5, 14);
  try {
    writeGeneratedContainers(more, dir.path());
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "directory");
    EXPECT_NE(std::string(e.what()).find("cup_5_0.yaml' exists"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(dir.path()) / "containers" / (more.back().model.name + ".yaml")));
  // Other seeds go beside them.
  EXPECT_EQ(writeGeneratedContainers(generateContainers("bowl", 6, 2), dir.path()).size(), 2u);
  // A file where the folder should be.
  const std::string file = dir.write("not_a_dir", "x");
  EXPECT_THROW(writeGeneratedContainers(containers, file), InvalidArgument);
}

}  // namespace
}  // namespace decant
