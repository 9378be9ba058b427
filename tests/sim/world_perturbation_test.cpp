// The world unlike the robot's belief (issue 19 §2): resized containers and the perturbed truth.

#include "decant/sim/world_perturbation.hpp"

#include "decant/core/error.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "../planners/planner_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace decant {
namespace {

const testing::SceneSetup& setup() {
  static const testing::SceneSetup s("iiwa14_default");
  return s;
}

MaterialModel rice() { return setup().library.material("rice"); }

TEST(ResizedContainer, GrowsEveryDescriptionByTheGivenMillimetres) {
  const ContainerModel cup = setup().library.container("cup_wide");
  const double reach = std::max(cup.bounding_box.max().x(), -cup.bounding_box.min().x());
  const ContainerModel big = resizedContainer(cup, 0.002, -0.002);
  EXPECT_NEAR(std::max(big.bounding_box.max().x(), -big.bounding_box.min().x()), reach + 0.002, 1e-9);
  EXPECT_NEAR(big.bounding_box.sizes().z(), cup.bounding_box.sizes().z() - 0.002, 1e-9);
  const double s = 1.0 + 0.002 / reach;
  EXPECT_NEAR(big.graspable->width, cup.graspable->width * s, 1e-12);
  EXPECT_NEAR(big.inner.radius, cup.inner.radius * s, 1e-12);
  EXPECT_NEAR(big.inner.mouth_opening, cup.inner.mouth_opening * s, 1e-12);
  EXPECT_LT(big.inner.height, cup.inner.height);
  EXPECT_NEAR(big.mouthCentre().z(), cup.mouthCentre().z() * big.bounding_box.sizes().z() / cup.bounding_box.sizes().z(),
              1e-9);
  EXPECT_EQ(big.name, cup.name);
  // Nothing changes at zero.
  const ContainerModel same = resizedContainer(cup, 0.0, 0.0);
  EXPECT_TRUE(sameShapes(same.collision, cup.collision));
  EXPECT_EQ(same.inner.radius, cup.inner.radius);
}

TEST(ResizedContainer, AnOffAxisPartKeepsItsPlaceAlongTheScale) {
  // A mug's handle (off the axis) moves out with the body it is part of, never away from it.
  const ContainerModel mug = setup().library.container("mug");
  const ContainerModel grown = resizedContainer(mug, 0.002, 0.0);
  const double reach = std::max({mug.bounding_box.max().x(), -mug.bounding_box.min().x(), mug.bounding_box.max().y(),
                                 -mug.bounding_box.min().y()});
  const double s = 1.0 + 0.002 / reach;
  ASSERT_EQ(grown.collision.size(), mug.collision.size());
  for (std::size_t i = 0; i < mug.collision.size(); ++i) {
    const Vec3 a = mug.collision[i].origin.translation(), b = grown.collision[i].origin.translation();
    EXPECT_NEAR(b.x(), s * a.x(), 1e-12) << mug.collision[i].name;
    EXPECT_NEAR(b.y(), s * a.y(), 1e-12) << mug.collision[i].name;
    EXPECT_NEAR(b.z(), a.z(), 1e-12) << mug.collision[i].name;
  }
}

TEST(ResizedContainer, RefusesShrinkingToNothing) {
  const ContainerModel cup = setup().library.container("cup_wide");
  EXPECT_THROW(resizedContainer(cup, -1.0, 0.0), InvalidArgument);
  EXPECT_THROW(resizedContainer(cup, 0.0, -1.0), InvalidArgument);
  EXPECT_THROW(resizedContainer(cup, std::nan(""), 0.0), InvalidArgument);
}

TEST(PerturbWorld, NoneIsTheBelief) {
  RandomStream random(3);
  const Situation& told = setup().situation;
  const TrueWorld w = perturbWorld(told, rice(), 0.15, FlowModelParameters{}, PerturbationParameters::none(), random);
  EXPECT_TRUE(w.situation.source_pose.isApprox(told.source_pose, 0.0));
  EXPECT_TRUE(w.situation.receiver_pose.isApprox(told.receiver_pose, 0.0));
  EXPECT_TRUE(sameShapes(w.situation.source.collision, told.source.collision));
  EXPECT_EQ(w.fill, 0.15);
  EXPECT_EQ(w.material.bulk_density, rice().bulk_density);
  EXPECT_EQ(w.flow.weir_discharge, FlowModelParameters{}.weir_discharge);
  EXPECT_EQ(w.scale_bias, 0.0);
  EXPECT_EQ(w.scale_lag, 0.0);
}

TEST(PerturbWorld, DrawsWithinTheDocumentedSpreadsAndHasTheStatedSpread) {
  const Situation& told = setup().situation;
  const PerturbationParameters p;
  RandomStream random(11);
  constexpr int kDraws = 400;
  double sum_dx2 = 0.0, sum_yaw2 = 0.0;
  double fill_lo = 1e9, fill_hi = -1e9;
  for (int i = 0; i < kDraws; ++i) {
    const TrueWorld w = perturbWorld(told, rice(), 0.15, FlowModelParameters{}, p, random);
    const Vec3 d = w.situation.source_pose.translation() - told.source_pose.translation();
    EXPECT_EQ(d.z(), 0.0);  // still on the table
    EXPECT_NEAR(w.situation.source_pose.linear().col(2).z(), 1.0, 1e-12);  // still upright
    sum_dx2 += d.x() * d.x();
    const Eigen::Matrix3d turn = told.source_pose.linear().transpose() * w.situation.source_pose.linear();
    sum_yaw2 += std::pow(std::atan2(turn(1, 0), turn(0, 0)), 2);
    fill_lo = std::min(fill_lo, w.fill / 0.15);
    fill_hi = std::max(fill_hi, w.fill / 0.15);
    EXPECT_LE(std::abs(w.material.bulk_density / rice().bulk_density - 1.0), p.material + 1e-12);
    EXPECT_LE(std::abs(w.flow.beverloo_c / FlowModelParameters{}.beverloo_c - 1.0), p.flow_constants + 1e-12);
    EXPECT_LE(std::abs(w.scale_bias), p.scale_bias);
    EXPECT_EQ(w.scale_lag, p.scale_lag);
    EXPECT_LE(std::abs(w.situation.source.bounding_box.sizes().z() - told.source.bounding_box.sizes().z()),
              p.dimension + 1e-12);
    EXPECT_LE(w.fill, InnerVolume(w.situation.source).capacity() * w.material.bulk_density + 1e-12);
  }
  // The sample std lies near the stated sigma (400 draws: within about 15 %).
  EXPECT_NEAR(std::sqrt(sum_dx2 / kDraws), p.position_sigma, 0.15 * p.position_sigma);
  EXPECT_NEAR(std::sqrt(sum_yaw2 / kDraws), p.yaw_sigma, 0.15 * p.yaw_sigma);
  EXPECT_GE(fill_lo, 1.0 - p.fill);
  EXPECT_LE(fill_hi, 1.0 + p.fill);
  EXPECT_LT(fill_lo, 1.0 - 0.8 * p.fill);  // the spread is used, not only its middle
  EXPECT_GT(fill_hi, 1.0 + 0.8 * p.fill);
}

TEST(PerturbWorld, SameStreamSameTruth) {
  RandomStream a(5), b(5);
  const TrueWorld x = perturbWorld(setup().situation, rice(), 0.15, FlowModelParameters{}, PerturbationParameters{}, a);
  const TrueWorld y = perturbWorld(setup().situation, rice(), 0.15, FlowModelParameters{}, PerturbationParameters{}, b);
  EXPECT_TRUE(x.situation.source_pose.isApprox(y.situation.source_pose, 0.0));
  EXPECT_EQ(x.fill, y.fill);
  EXPECT_EQ(x.scale_bias, y.scale_bias);
}

TEST(PerturbWorld, RefusesSpreadsThatMakeNoSense) {
  RandomStream random(1);
  const auto message = [&](PerturbationParameters p) {
    try {
      perturbWorld(setup().situation, rice(), 0.15, FlowModelParameters{}, p, random);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PerturbationParameters p;
  p.fill = 1.0;
  EXPECT_NE(message(p).find("'parameters.fill'"), std::string::npos);
  p = {};
  p.position_sigma = -0.001;
  EXPECT_NE(message(p).find("'parameters.position_sigma'"), std::string::npos);
  p = {};
  p.scale_lag = std::nan("");
  EXPECT_NE(message(p).find("'parameters.scale_lag'"), std::string::npos);
}

}  // namespace
}  // namespace decant
