#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/shape.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

TEST(Shape, InflatedGrowsEverySurfaceByPadding) {
  const Shape box = Shape::box(0.1, 0.2, 0.3).inflated(0.01);
  EXPECT_TRUE(box.size.isApprox(Vec3(0.12, 0.22, 0.32)));
  const Shape cylinder = Shape::cylinder(0.05, 0.2).inflated(0.01, 2.0);
  EXPECT_DOUBLE_EQ(cylinder.radius(), 0.11);
  EXPECT_DOUBLE_EQ(cylinder.length(), 0.42);
  const Shape capsule = Shape::capsule(0.05, 0.2).inflated(0.01);
  EXPECT_DOUBLE_EQ(capsule.radius(), 0.06);
  EXPECT_DOUBLE_EQ(capsule.length(), 0.2);  // caps carry the padding
  EXPECT_THROW(box.inflated(-0.1), InvalidArgument);
  EXPECT_THROW(box.inflated(0.0, 0.0), InvalidArgument);
}

TEST(Shape, BoundingBoxOfTiltedCapsuleAndCylinder) {
  // A capsule along x after a 90 deg turn about y: x half extent = L/2 + r, y and z = r.
  const Pose turn = makePose(Vec3(1, 0, 0), Vec3(0, kPi / 2, 0));
  const auto capsule = Shape::capsule(0.1, 0.4).boundingBox(turn);
  EXPECT_NEAR(capsule.min().x(), 1 - 0.3, 1e-12);
  EXPECT_NEAR(capsule.max().y(), 0.1, 1e-12);
  const auto cylinder = Shape::cylinder(0.1, 0.4).boundingBox(turn);
  EXPECT_NEAR(cylinder.max().x(), 1.2, 1e-12);
  EXPECT_NEAR(cylinder.max().z(), 0.1, 1e-12);
}

TEST(Shape, VolumeAndSetBoundingBox) {
  EXPECT_NEAR(Shape::capsule(1, 2).volume(), kPi * 2 + 4.0 / 3.0 * kPi, 1e-12);
  std::vector<CollisionShape> shapes = {{"a", Shape::box(1, 1, 1), Pose::Identity()},
                                        {"b", Shape::sphere(0.5), makePose(Vec3(2, 0, 0), Vec3::Zero().eval())}};
  const auto box = boundingBox(shapes);
  EXPECT_TRUE(box.min().isApprox(Vec3(-0.5, -0.5, -0.5)));
  EXPECT_TRUE(box.max().isApprox(Vec3(2.5, 0.5, 0.5)));
}

}  // namespace
}  // namespace decant
