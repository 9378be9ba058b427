#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/container_rim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace decant {
namespace {

/// A round cup: `outer` radius body, mouth of radius `mouth` at `height`, 64 mouth segments.
std::string roundCup(double outer, double mouth, double height, const std::string& extra = "") {
  return "name: cup\nrole: source\nempty_mass: 0.1\ngraspable:\n  p1: [0, 0, 0.01]\n  p2: [0, 0, " +
         std::to_string(0.9 * height) + "]\n  width: " + std::to_string(2.0 * outer) +
         "\nmouth:\n  circle: {center: [0, 0, " + std::to_string(height) + "], radius: " + std::to_string(mouth) +
         ", segments: 64}\ncollision:\n  - {name: body, cylinder: {radius: " + std::to_string(outer) +
         ", length: " + std::to_string(height) + "}, position: [0, 0, " + std::to_string(0.5 * height) + "]}\n" +
         extra + "inner:\n  radius: " + std::to_string(mouth) + "\n  bottom: 0.004\n  height: " +
         std::to_string(height - 0.004) + "\n  mouth_opening: " + std::to_string(2.0 * mouth) + "\n";
}

TEST(ContainerRim, ASolidRoundCupHasItsWallAllRoundAndFreeBelowTheRim) {
  // A short wide cup (56 mm tall, 96 mm across) as the issue's case: 3 mm wall.
  const ContainerModel cup = parseContainer(roundCup(0.048, 0.045, 0.056), "cup.yaml");
  const ContainerRim rim = containerRim(cup);
  ASSERT_EQ(rim.sites.size(), 72u) << rim.why_none;
  for (const RimSite& s : rim.sites) {
    EXPECT_NEAR(s.wall, 0.003, 0.0006) << s.angle;
    EXPECT_NEAR(s.point.head<2>().norm(), 0.0465, 0.0005) << s.angle;
    EXPECT_NEAR(s.point.z(), 0.056, 1e-9);
    EXPECT_NEAR(s.outward.dot(Vec3(std::cos(s.angle), std::sin(s.angle), 0.0)), 1.0, 2e-3);  // a 64-gon edge normal
    EXPECT_NEAR(s.outward.z(), 0.0, 1e-12);
    // The outer face is free all the way down the probe (60 mm) or to the inner bottom (52 mm).
    EXPECT_NEAR(s.depth, 0.052, 0.0005);
  }
}

TEST(ContainerRim, AHollowWallSetIsFoundAsWellAsASolidBody) {
  // A square tray of four 4 mm walls around a 100 mm opening, the middle empty.
  const std::string tray = R"(name: tray
role: receiver
empty_mass: 0.2
mouth:
  points: [[-0.05, -0.05, 0.04], [0.05, -0.05, 0.04], [0.05, 0.05, 0.04], [-0.05, 0.05, 0.04]]
collision:
  - {name: floor, box: {size: [0.108, 0.108, 0.004]}, position: [0, 0, 0.002]}
  - {name: east, box: {size: [0.004, 0.108, 0.04]}, position: [0.052, 0, 0.02]}
  - {name: west, box: {size: [0.004, 0.108, 0.04]}, position: [-0.052, 0, 0.02]}
  - {name: north, box: {size: [0.1, 0.004, 0.04]}, position: [0, 0.052, 0.02]}
  - {name: south, box: {size: [0.1, 0.004, 0.04]}, position: [0, -0.052, 0.02]}
inner:
  footprint: [[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]
  bottom: 0.004
  height: 0.036
  mouth_opening: 0.1
)";
  const ContainerModel c = parseContainer(tray, "tray.yaml");
  const ContainerRim rim = containerRim(c);
  ASSERT_FALSE(rim.sites.empty()) << rim.why_none;
  const std::optional<RimSite> east = rim.at(0.0);
  ASSERT_TRUE(east.has_value());
  EXPECT_NEAR(east->wall, 0.004, 0.0006);
  EXPECT_NEAR(east->point.x(), 0.052, 0.0005);
  EXPECT_NEAR(east->outward.x(), 1.0, 1e-9);  // the wall's normal, not the ray's direction
  const std::optional<RimSite> diagonal = rim.at(0.3);
  ASSERT_TRUE(diagonal.has_value());
  EXPECT_NEAR(diagonal->outward.x(), 1.0, 1e-9);
  EXPECT_NEAR(east->depth, 0.036, 0.0006);  // the inner bottom bounds the inner finger
}

TEST(ContainerRim, ThickWallsLidsAndShallowRimsAreNoSites) {
  const ContainerRim thick = containerRim(parseContainer(roundCup(0.05, 0.03, 0.08), "cup.yaml"));
  EXPECT_TRUE(thick.sites.empty());
  EXPECT_NE(thick.why_none.find("thicker than"), std::string::npos) << thick.why_none;
  EXPECT_NE(thick.why_none.find("72 directions"), std::string::npos) << thick.why_none;

  const std::string lid = "  - {name: lid, cylinder: {radius: 0.06, length: 0.004}, position: [0, 0, 0.07]}\n";
  const ContainerRim covered = containerRim(parseContainer(roundCup(0.048, 0.045, 0.056, lid), "cup.yaml"));
  EXPECT_TRUE(covered.sites.empty());
  EXPECT_NE(covered.why_none.find("something above"), std::string::npos) << covered.why_none;

  // A flange 4 mm below the rim stops the outer finger: less than min_depth free.
  const std::string flange = "  - {name: flange, cylinder: {radius: 0.058, length: 0.004}, position: [0, 0, 0.05]}\n";
  const ContainerRim shallow = containerRim(parseContainer(roundCup(0.048, 0.045, 0.056, flange), "cup.yaml"));
  EXPECT_TRUE(shallow.sites.empty());
  EXPECT_NE(shallow.why_none.find("free below the rim"), std::string::npos) << shallow.why_none;
}

TEST(ContainerRim, AHandleLimitsTheDepthOnlyWhereItIs) {
  const std::string handle = "  - {name: handle, box: {size: [0.02, 0.012, 0.03]}, position: [0.058, 0, 0.025]}\n";
  const ContainerModel mug = parseContainer(roundCup(0.048, 0.045, 0.056, handle), "cup.yaml");
  const ContainerRim rim = containerRim(mug);
  ASSERT_EQ(rim.sites.size(), 72u) << rim.why_none;
  const std::optional<RimSite> over_handle = rim.at(0.0);
  const std::optional<RimSite> away = rim.at(kPi);
  ASSERT_TRUE(over_handle && away);
  EXPECT_NEAR(over_handle->depth, 0.056 - 0.040, 0.0006);  // the handle's top is 40 mm up
  EXPECT_GT(away->depth, 0.05);
}

TEST(ContainerRim, InterpolatesBetweenQualifiedSamplesOnly) {
  const ContainerModel cup = parseContainer(roundCup(0.048, 0.045, 0.056), "cup.yaml");
  ContainerRim rim = containerRim(cup);
  const double half = 0.5 * rim.spacing;
  const std::optional<RimSite> between = rim.at(half);
  ASSERT_TRUE(between.has_value());
  EXPECT_NEAR(between->point.head<2>().norm(), 0.0465, 0.0005);
  EXPECT_NEAR(between->outward.norm(), 1.0, 1e-12);
  EXPECT_TRUE(rim.at(half - 2.0 * kPi).has_value());  // any angle wraps
  rim.sites.erase(rim.sites.begin() + 1);             // the sample at one spacing no longer qualifies
  EXPECT_FALSE(rim.at(half).has_value());
  EXPECT_TRUE(rim.at(-half).has_value());
}

TEST(ContainerRim, RefusesBadOptionsNamingThem) {
  const ContainerModel cup = parseContainer(roundCup(0.048, 0.045, 0.056), "cup.yaml");
  RimOptions o;
  o.samples = 2;
  EXPECT_THROW(containerRim(cup, o), InvalidArgument);
  o = RimOptions{};
  o.step = 0.0;
  try {
    containerRim(cup, o);
    ADD_FAILURE() << "a zero step was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "options.step");
  }
}

}  // namespace
}  // namespace decant
