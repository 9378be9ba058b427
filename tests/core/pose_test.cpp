#include "decant/core/error.hpp"
#include "decant/core/pose.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

TEST(Pose, RpyFollowsUrdfConvention) {
  const Eigen::Matrix3d r = rpyToMatrix(Vec3(0.1, -0.2, 0.3));
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Vec3::UnitX())).toRotationMatrix();
  EXPECT_TRUE(r.isApprox(expected, 1e-14));
}

TEST(Pose, RotationVectorInvertsAngleAxisEverywhere) {
  RandomStream random(7);
  for (int i = 0; i < 2000; ++i) {
    Vec3 axis(random.normal(), random.normal(), random.normal());
    axis.normalize();
    // Angles across (0, pi], including values within 1e-9 of pi where sin vanishes.
    const double angle = i < 100 ? kPi - 1e-9 * i : random.uniform(1e-9, kPi);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Vec3 v = rotationVector(r);
    EXPECT_NEAR(v.norm(), angle, 1e-7) << "i=" << i;
    EXPECT_TRUE(Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix().isApprox(r, 1e-7)) << "i=" << i;
  }
  EXPECT_TRUE(rotationVector(Eigen::Matrix3d::Identity()).isZero(0.0));
}

TEST(Pose, PoseErrorIsZeroForEqualPosesAndMatchesDisplacement) {
  const Pose a = makePose(Vec3(1, 2, 3), Vec3(0.2, 0.1, -0.4));
  EXPECT_TRUE(poseError(a, a).isZero(1e-12));
  Pose b = a;
  b.translation() += Vec3(0.01, -0.02, 0.03);
  b.linear() = Eigen::AngleAxisd(0.05, Vec3::UnitZ()).toRotationMatrix() * a.linear();
  const auto e = poseError(a, b);
  EXPECT_TRUE(e.head<3>().isApprox(Vec3(0.01, -0.02, 0.03), 1e-12));
  EXPECT_TRUE(e.tail<3>().isApprox(Vec3(0, 0, 0.05), 1e-12));
}

TEST(Pose, RequireValidPoseNamesTheArgument) {
  Pose bad = Pose::Identity();
  bad.translation().x() = std::nan("");
  try {
    requireValidPose(bad, "target");
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "target");
    EXPECT_NE(std::string(e.what()).find("argument 'target'"), std::string::npos);
  }
  Pose skewed = Pose::Identity();
  skewed.linear()(0, 1) = 0.3;
  EXPECT_THROW(requireValidPose(skewed, "target"), InvalidArgument);
  EXPECT_NO_THROW(requireValidPose(makePose(Vec3(1, 0, 0), Vec3(1, 2, 3)), "target"));
}

TEST(Pose, IsRotationRefusesReflectionsSkewAndNaN) {
  EXPECT_TRUE(isRotation(rpyToMatrix(Vec3(0.3, -0.2, 1.0))));
  EXPECT_FALSE(isRotation(Eigen::Vector3d(1, 1, -1).asDiagonal().toDenseMatrix()));  // a mirror
  Eigen::Matrix3d skewed = Eigen::Matrix3d::Identity();
  skewed(0, 1) = 0.3;
  EXPECT_FALSE(isRotation(skewed));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_FALSE(isRotation(nan));
  try {
    requireRotation(-Eigen::Matrix3d::Identity(), "hand_to_world");
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "hand_to_world");
  }
}

}  // namespace
}  // namespace decant
