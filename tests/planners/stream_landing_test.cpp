// The robot's estimate of where its stream lands (stream_landing.hpp).

#include "decant/planners/stream_landing.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

TEST(StreamLanding, AWeirThrowsHorizontallyAnInvertedMouthAlongItsNormal) {
  // Facing up (tilted 45 deg towards +x): horizontal, along the normal's horizontal part.
  const Vec3 up = Vec3(1.0, 0.0, 1.0).normalized();
  EXPECT_TRUE(streamVelocity(up, 0.3).isApprox(Vec3(0.3, 0.0, 0.0), 1e-12));
  // Facing down: along the normal itself, at the full speed.
  const Vec3 down = Vec3(1.0, 0.0, -1.0).normalized();
  EXPECT_TRUE(streamVelocity(down, 0.3).isApprox(0.3 * down, 1e-12));
  // Level and facing up: no horizontal direction to leave in.
  EXPECT_TRUE(streamVelocity(Vec3::UnitZ(), 0.3).isZero());
}

TEST(StreamLanding, ABallisticFallLandsWhereTheFallTimeCarriesIt) {
  // Horizontal at 0.3 m/s from 0.1 m: t = sqrt(2 h / g).
  const Vec3 lip(0.5, 0.2, 0.4);
  const Eigen::Vector2d landing = ballisticLanding(lip, Vec3(0.3, 0.0, 0.0), 0.3);
  EXPECT_NEAR(landing.x(), 0.5 + 0.3 * std::sqrt(2.0 * 0.1 / kGravity), 1e-12);
  EXPECT_NEAR(landing.y(), 0.2, 1e-15);
  // Thrown downwards it lands sooner, so nearer.
  EXPECT_LT(ballisticLanding(lip, Vec3(0.3, 0.0, -0.5), 0.3).x(), landing.x());
  // From below the height: where it is.
  EXPECT_TRUE(ballisticLanding(lip, Vec3(0.3, 0.0, 0.0), 0.5).isApprox(lip.head<2>(), 1e-15));
}

TEST(StreamLanding, TheClearanceOfADiscInsideAMouth) {
  ContainerModel jar;
  jar.name = "jar";
  for (int i = 0; i < 64; ++i) jar.mouth.emplace_back(0.02 * std::cos(kPi * i / 32), 0.02 * std::sin(kPi * i / 32), 0.17);
  const Pose at(Eigen::Translation3d(0.6, -0.2, 0.3));
  const MouthOutline mouth = MouthOutline::of(jar, at);
  EXPECT_NEAR(mouth.height, 0.47, 1e-12);
  EXPECT_TRUE(mouth.centre.isApprox(Eigen::Vector2d(0.6, -0.2), 1e-12));
  EXPECT_NEAR(mouth.clearance(mouth.centre, 0.005), 0.015, 1e-4);       // 20 mm to the rim, less the radius
  EXPECT_NEAR(mouth.clearance(Eigen::Vector2d(0.615, -0.2), 0.01), -0.005, 1e-4);  // reaches 5 mm out
  EXPECT_NEAR(mouth.clearance(Eigen::Vector2d(0.63, -0.2), 0.005), -0.015, 1e-4);  // outside: 10 mm + radius
  // The disc: half the stream's width (half the opening, at least the jet's) plus the margin.
  const StreamParameters p;
  EXPECT_NEAR(landingRadius(p, 0.072), 0.5 * 0.036 + 0.005, 1e-15);
  EXPECT_NEAR(landingRadius(p, 0.004), 0.5 * 0.005 + 0.005, 1e-15);
  jar.mouth.resize(2);
  EXPECT_THROW(MouthOutline::of(jar, at), InvalidArgument);
}

}  // namespace
}  // namespace decant
