#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/tipping_check.hpp"
#include "planner_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

using testing::SceneSetup;
using testing::inContext;
using testing::planInContext;

/// The scene with the source grasped by the grasp planner (robot at the grasp).
Situation heldSituation(const SceneSetup& setup) {
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 5;
  const GraspPlan grasp = planInContext<GraspPlanner>(*context, request);
  EXPECT_TRUE(grasp.ok()) << grasp.report.message;
  Situation held = setup.situation;
  held.joints = grasp.grasp_joints;
  held.gripper_opening = grasp.close_opening;
  held.source_in_tool = grasp.source_in_tool;
  return held;
}

TEST(MouthLocation, CircleFramePointsOutwardWithTheTippingAxisAlongTheEdge) {
  std::vector<Vec3> circle;
  for (int i = 0; i < 32; ++i) {
    const double a = 2.0 * kPi * i / 32.0;
    circle.emplace_back(0.05 * std::cos(a), 0.05 * std::sin(a), 0.1);
  }
  const MouthLocation at = mouthLocation(circle, 0.5 * kPi);
  EXPECT_NEAR(at.point.x(), 0.0, 1e-9);
  EXPECT_NEAR(at.point.y(), 0.05, 2e-4);  // on the 32-gon's edge, inside the circle
  EXPECT_NEAR(at.point.z(), 0.1, 1e-12);
  EXPECT_TRUE(at.frame.col(1).isApprox(Vec3::UnitY(), 1e-9));
  EXPECT_TRUE(at.frame.col(2).isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE(at.frame.col(0).isApprox(Vec3::UnitX(), 1e-9));  // y cross z
  EXPECT_NEAR(at.frame.determinant(), 1.0, 1e-12);
}

TEST(MouthLocation, AnOffAxisSpoutTipsOutwardsFromTheBodyAtEveryAngle) {
  // A pourer's spout: a 10 mm circle 40 mm off the body's axis along +x. Seen from the spout's own
  // centre half its points face the body; from the body's axis every point tips outwards (+x).
  std::vector<Vec3> spout;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * kPi * i / 12.0;
    spout.emplace_back(0.04 + 0.005 * std::cos(a), 0.005 * std::sin(a), 0.2);
  }
  for (double angle = -kPi; angle < kPi; angle += kPi / 8) {
    const MouthLocation at = mouthLocation(spout, angle, Eigen::Vector2d::Zero());
    EXPECT_GT(at.frame.col(1).x(), 0.99) << angle;  // outwards: within 8 deg of +x
    EXPECT_NEAR(at.frame.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((at.point - Vec3(0.04, 0, 0.2)).norm(), 0.005, 2e-4) << angle;  // on the spout
  }
  // The body's axis is its footprint's centroid; the origin for a round body.
  ContainerModel carton;
  carton.inner.footprint = {{0.0, 0.0}, {0.07, 0.0}, {0.07, 0.07}, {0.0, 0.07}};
  EXPECT_TRUE(bodyAxis(carton).isApprox(Eigen::Vector2d(0.035, 0.035), 1e-12));
  carton.inner.footprint.clear();
  EXPECT_TRUE(bodyAxis(carton).isZero());
}

class PourPlannerScenes : public ::testing::TestWithParam<const char*> {};

TEST_P(PourPlannerScenes, PlansAValidatedPouringLocation) {
  const SceneSetup setup(GetParam());
  PlannerContext context(setup.model);
  context.setSituation(heldSituation(setup));
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  ASSERT_EQ(plan.status, PlanStatus::Success) << plan.report.message;
  // The source's lip lies at the pouring location, above the receiver's mouth.
  const Vec3 lip = plan.source_pose * plan.source_edge.translation();
  EXPECT_LT((lip - plan.pour_frame.translation()).norm(), 1e-9);
  const double rim = (setup.situation.receiver_pose * setup.situation.receiver.mouth.front()).z();
  // 0.03 m above the rim, plus an extra raise in 0.02 m steps of at most 0.08 m where needed.
  const double extra = lip.z() - (rim + 0.03);
  EXPECT_GE(extra, -1e-9);
  EXPECT_LE(extra, 0.08 + 1e-9);
  EXPECT_NEAR(extra / 0.02, std::round(extra / 0.02), 1e-6);
  // The pre-pour pose is 0.12 m straight above the first pour pose; both IK solutions reproduce them.
  const Vec3 up = plan.prepour_pose.translation() - plan.pour_pose.translation();
  EXPECT_NEAR(up.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(up.z(), 0.12 - extra, 1e-9);
  EXPECT_LT((context.toolPose(plan.pour_joints).translation() - plan.pour_pose.translation()).norm(), 1e-3);
  // Tipping axis within 70 degrees of the robot's forward axis.
  const Vec3 x = plan.pour_frame.linear().col(0);
  EXPECT_LE(std::abs(std::atan2(x.y(), x.x())), 70.0 * kPi / 180.0 + 1e-9);
  // The source's top leans into the receiver by the initial pouring angle.
  const Vec3 top = plan.source_pose.linear().col(2);
  EXPECT_NEAR(std::acos(top.z()), setup.situation.source.initial_pouring_angle, 1e-9);
  const Vec3 to_centre = setup.situation.receiver_pose.translation() - lip;
  EXPECT_GT(top.head<2>().dot(to_centre.head<2>()), 0.0);
  // The stream, thrown from the lip towards the receiver's inside, lands with its footprint inside
  // the receiver's mouth (a round mouth here: within its radius less the footprint's).
  const PourParameters& k = request.parameters;
  const Situation& s = setup.situation;
  const double mouth_z = (s.receiver_pose * s.receiver.mouth.front()).z();
  const Vec3 centre = s.receiver_pose * s.receiver.mouthCentre();
  Eigen::Vector2d towards = -plan.pour_frame.linear().col(1).head<2>();
  towards.normalize();
  const Eigen::Vector2d landing =
      lip.head<2>() + k.stream_exit_speed * std::sqrt(2.0 * (lip.z() - mouth_z) / kGravity) * towards;
  double mouth_radius = 1e9;  // of the polygon's vertices about its centre: its inscribed circle is smaller
  for (const Vec3& m : s.receiver.mouth) mouth_radius = std::min(mouth_radius, (s.receiver_pose * m - centre).head<2>().norm());
  const double footprint = 0.5 * std::max(k.min_stream_width, k.stream_width_share * s.source.inner.mouth_opening);
  EXPECT_LE((landing - centre.head<2>()).norm() + footprint + k.landing_margin, mouth_radius + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Robots, PourPlannerScenes, ::testing::Values("iiwa14_default", "pr2_left_default"));

TEST(PourPlanner, AStreamWiderThanTheReceiversMouthIsNotPouredIntoIt) {
  // The scene's receiver replaced by a narrow jar (40 mm mouth, 170 mm tall): the source's stream
  // (half its 72 mm opening) cannot land inside it anywhere, so no location is valid and the
  // report says why.
  const SceneSetup setup("iiwa14_default");
  Situation held = heldSituation(setup);
  ContainerModel& jar = held.receiver;
  jar.name = "jar_narrow";
  jar.collision = {{"body", Shape::cylinder(0.024, 0.17), Pose(Eigen::Translation3d(0, 0, 0.085))}};
  jar.bounding_box = boundingBox(jar.collision);
  jar.mouth.clear();
  for (int i = 0; i < 16; ++i)
    jar.mouth.emplace_back(0.02 * std::cos(kPi * i / 8), 0.02 * std::sin(kPi * i / 8), 0.17);
  jar.inner = InnerGeometry{};
  jar.inner.radius = 0.02;
  jar.inner.height = 0.165;
  jar.inner.bottom = 0.005;
  jar.inner.mouth_opening = 0.04;
  PlannerContext context(setup.model);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  EXPECT_FALSE(plan.ok());
  const auto& reasons = plan.report.statistics.invalid_reasons;
  ASSERT_TRUE(reasons.count("stream lands outside the receiver")) << plan.report.message;
  // With a thin stream (a bottle's neck) the same jar is a valid target, aimed near its edge so
  // that the stream's throw carries it to the middle.
  held.source.inner.mouth_opening = 0.012;
  context.setSituation(held);
  const PourPlan thin = planInContext<PourPlanner>(context, request);
  EXPECT_TRUE(thin.ok()) << testing::invalidReasons(thin.report);
}

TEST(PourPlanner, NothingHeldIsMisuse) {
  const SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  try {
    planInContext<PourPlanner>(*context);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("situation.source_in_tool"), std::string::npos) << e.what();
  }
}

TEST(PourPlanner, ReceiverBeyondReachEndsWithinBudget) {
  const SceneSetup setup("iiwa14_default");
  Situation held = heldSituation(setup);
  held.receiver_pose.translation() = Vec3(2.0, -1.5, 0.3);
  PlannerContext context(setup.model);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 2;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  EXPECT_FALSE(plan.ok());
  EXPECT_TRUE(plan.status == PlanStatus::NoIkSolution || plan.status == PlanStatus::Infeasible)
      << toString(plan.status);
  const StackParameters k = request.parameters.stack;
  EXPECT_LE(plan.report.statistics.evaluations, k.init_guess_tries + k.init_guess_more_tries + k.max_evaluations);
}

TEST(PourPlanner, EnclosedReceiverEndsWithinBudgetWithoutAPlan) {
  const SceneSetup setup("iiwa14_default");
  Situation held = heldSituation(setup);
  // A closed box around the receiver.
  const Eigen::AlignedBox3d box = held.receiver.bounding_box;
  const Vec3 half = 0.5 * box.sizes() + Vec3::Constant(0.01);
  const double height = box.max().z() + 0.06 - box.min().z();
  const auto wall = [&](const std::string& name, const Vec3& size, const Vec3& at) {
    SceneObject o;
    o.name = name;
    o.pose = held.receiver_pose * Eigen::Translation3d(at);
    o.shapes = {{"wall", Shape::box(size.x(), size.y(), size.z())}};
    held.obstacles.push_back(o);
  };
  const Vec3 c = box.center();
  const double z = box.min().z() + 0.5 * height + 0.001;
  wall("px", {0.01, 2 * half.y() + 0.02, height}, {c.x() + half.x() + 0.005, c.y(), z});
  wall("nx", {0.01, 2 * half.y() + 0.02, height}, {c.x() - half.x() - 0.005, c.y(), z});
  wall("py", {2 * half.x(), 0.01, height}, {c.x(), c.y() + half.y() + 0.005, z});
  wall("ny", {2 * half.x(), 0.01, height}, {c.x(), c.y() - half.y() - 0.005, z});
  // The lid is a block through every height a pouring location can take (raise + extra raise).
  wall("lid", {2 * half.x() + 0.02, 2 * half.y() + 0.02, 0.3}, {c.x(), c.y(), box.max().z() + 0.01 + 0.15});
  PlannerContext context(setup.model);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  EXPECT_EQ(plan.status, PlanStatus::Infeasible) << plan.report.message;
  EXPECT_FALSE(failedOnOrientationOnly(plan)) << "the walls stop it, which a height may change";
  const StackParameters k = request.parameters.stack;
  EXPECT_LE(plan.report.statistics.evaluations, k.init_guess_tries + k.init_guess_more_tries + k.max_evaluations);
}

TEST(PourPlanner, ARimHeldSourceTipsAwayFromTheFingersOverTheFarLipOnly) {
  // The short wide cup held at its rim from above: the far lip's tangent lies across both the
  // approach (down) and the closing axis (radial), so only tip_away_from_fingers lets it pour there;
  // the near lip, over the fingers, stays refused with it.
  SceneSetup setup("iiwa14_default");
  setup.situation.source = testing::shortWideCup(setup.situation.source);
  auto grasp_context = setup.context();
  GraspRequest grasp_request;
  grasp_request.stack.seed = 3;
  const GraspPlan grasp = planInContext<GraspPlanner>(*grasp_context, grasp_request);
  ASSERT_TRUE(grasp.ok()) << grasp.report.message;
  ASSERT_EQ(grasp.family, GraspFamily::Rim);
  Situation held = setup.situation;
  held.joints = grasp.grasp_joints;
  held.gripper_opening = grasp.close_opening;
  held.source_in_tool = grasp.source_in_tool;
  const Vec3 fingers = held.source_in_tool->inverse(Eigen::Isometry).translation();
  const double near = std::atan2(fingers.y(), fingers.x());
  PlannerContext context(setup.model);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 4;
  request.parameters.tip_about_closing_axis = true;
  request.parameters.source_window = Eigen::Vector2d(near + kPi - 0.1, near + kPi + 0.1);
  const PourPlan side_only = planInContext<PourPlanner>(context, request);
  EXPECT_EQ(side_only.status, PlanStatus::Infeasible) << side_only.report.message;
  EXPECT_TRUE(failedOnOrientationOnly(side_only)) << side_only.report.message;
  request.parameters.tip_away_from_fingers = true;
  const PourPlan away = planInContext<PourPlanner>(context, request);
  EXPECT_EQ(away.report.statistics.invalid_reasons.count("tipping axis vs gripper"), 0u)
      << testing::invalidReasons(away.report);
  request.parameters.source_window = Eigen::Vector2d(near - 0.1, near + 0.1);
  const PourPlan over_fingers = planInContext<PourPlanner>(context, request);
  EXPECT_TRUE(failedOnOrientationOnly(over_fingers)) << over_fingers.report.message;
}

TEST(PourPlanner, AWindowWithNoTippingAxisTheWristRollsAboutFailsOnOrientationOnly) {
  // The source window around the mouth edge in front of the fingers: its tangent, the tipping axis,
  // lies across the approach axis, so no sample passes the gripper check at any height.
  const SceneSetup setup("iiwa14_default");
  const Situation held = heldSituation(setup);
  const Vec3 approach = held.source_in_tool->inverse(Eigen::Isometry).linear() * setup.model->robot().gripper->approach_axis;
  const double ahead = std::atan2(approach.y(), approach.x());
  PlannerContext context(setup.model);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 4;
  request.parameters.source_window = Eigen::Vector2d(ahead - 0.1, ahead + 0.1);
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  EXPECT_EQ(plan.status, PlanStatus::Infeasible) << plan.report.message;
  EXPECT_TRUE(failedOnOrientationOnly(plan)) << plan.report.message;
  // Tipping about the fingers' closing axis allowed (a handle grasp's wrist pitch), the same
  // window's tangent lies along that axis and passes the gripper check.
  request.parameters.tip_about_closing_axis = true;
  const PourPlan pitched = planInContext<PourPlanner>(context, request);
  EXPECT_FALSE(failedOnOrientationOnly(pitched)) << pitched.report.message;
  EXPECT_EQ(pitched.report.statistics.invalid_reasons.count("tipping axis vs gripper"), 0u);
  request.parameters.tip_about_closing_axis = false;
  request.parameters.source_window = PourParameters{}.source_window;
  const PourPlan found = planInContext<PourPlanner>(context, request);
  ASSERT_TRUE(found.ok()) << found.report.message;
  EXPECT_FALSE(failedOnOrientationOnly(found));
}

TEST(PourPlanner, ValidationWorldObstacleTheModelLacksFailsThePlan) {
  const SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(heldSituation(setup));
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan free_plan = planInContext<PourPlanner>(context, request);
  ASSERT_TRUE(free_plan.ok()) << free_plan.report.message;
  context.validation().addObject("ghost", {{"block", Shape::box(0.04, 0.04, 0.04)}}, free_plan.prepour_pose);
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  EXPECT_EQ(plan.status, PlanStatus::ValidationFailed) << plan.report.message;
  EXPECT_TRUE(plan.report.validation_body_a == "ghost" || plan.report.validation_body_b == "ghost");
}

// --- The tipping check (tipping_check.hpp) ------------------------------------------------------

TEST(TippingCheck, FollowsTheTippingInStepsDeterministicallyAndWithinItsBounds) {
  const SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  const Situation held = heldSituation(setup);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message;
  const TippingCheckParameters check;
  const auto tilt = [&](double limit, std::uint64_t seed, const TippingCheckParameters& p) {
    RandomStream seeds(seed);
    return reachableTilt(context, held, plan, plan.pour_joints, limit, p, seeds);
  };
  const double half = tilt(1.0, 1, check);
  EXPECT_GT(half, 0.5) << "the default scene's bowl is reached with the cup tipped well past the onset";
  EXPECT_LE(half, 1.0 + 1e-9);
  EXPECT_NEAR(half / check.tilt_step, std::round(half / check.tilt_step), 1e-6);  // whole steps
  EXPECT_EQ(tilt(1.0, 1, check), half);                                            // same seeds, same answer
  EXPECT_EQ(tilt(0.0, 1, check), 0.0);
  // No joint may move more than path.max_joint_step per step: a tiny bound stops the first one.
  TippingCheckParameters stiff = check;
  stiff.path.max_joint_step = 1e-6;
  EXPECT_EQ(tilt(1.0, 1, stiff), 0.0);
  // Enough already: the plan's own arm configuration is kept.
  PourPlan kept = plan;
  RandomStream seeds(1);
  EXPECT_EQ(bestArmForTipping(context, held, kept, 0.2, 1.0, check, seeds), half);
  EXPECT_EQ(kept.pour_joints, plan.pour_joints);
  EXPECT_EQ(kept.prepour_joints, plan.prepour_joints);
}

TEST(TippingCheck, NeedsAHeldSource) {
  const SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  Situation held = heldSituation(setup);
  context.setSituation(held);
  PourRequest request;
  request.stack.seed = 3;
  const PourPlan plan = planInContext<PourPlanner>(context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message;
  held.source_in_tool.reset();
  RandomStream seeds(1);
  try {
    reachableTilt(context, held, plan, plan.pour_joints, 1.0, {}, seeds);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "held.source_in_tool");
  }
}

}  // namespace
}  // namespace decant
