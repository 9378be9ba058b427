#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "planner_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <thread>

namespace decant {
namespace {

using testing::SceneSetup;
using testing::shortWideCup;
using testing::inContext;
using testing::planInContext;

class GraspPlannerScenes : public ::testing::TestWithParam<const char*> {};

TEST_P(GraspPlannerScenes, PlansAValidatedGraspOnTheShippedScene) {
  const SceneSetup setup(GetParam());
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 5;
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_EQ(plan.status, PlanStatus::Success) << plan.report.message;
  EXPECT_GT(plan.score, 0.0);
  EXPECT_LE(plan.score, 1.0);
  // The tool holds the cylinder axis between the fingers: the grasp point lies on the axis.
  const GraspCylinder& c = *setup.situation.source.graspable;
  const Vec3 p1 = setup.situation.source_pose * c.p1, p2 = setup.situation.source_pose * c.p2;
  const Vec3 axis = (p2 - p1).normalized();
  const Vec3 g = plan.grasp_pose.translation();
  EXPECT_LT((g - p1 - (g - p1).dot(axis) * axis).norm(), 1e-9);
  // FK of the IK solutions reproduces both poses.
  EXPECT_LT((context->toolPose(plan.grasp_joints).translation() - g).norm(), 1e-3);
  EXPECT_LT((context->toolPose(plan.pregrasp_joints).translation() - plan.pregrasp_pose.translation()).norm(), 1e-3);
  // Pre-grasp 1.5 widths behind the grasp along the approach.
  EXPECT_NEAR((plan.pregrasp_pose.translation() - g).norm(), 1.5 * c.width, 1e-9);
  // The source in the tool frame maps the tool back onto the container.
  EXPECT_TRUE((plan.grasp_pose * plan.source_in_tool).isApprox(setup.situation.source_pose, 1e-9));
  EXPECT_NEAR(plan.close_opening, 0.9 * c.width, 1e-12);
  EXPECT_GT(plan.report.statistics.evaluations, 0);
}

INSTANTIATE_TEST_SUITE_P(Robots, GraspPlannerScenes, ::testing::Values("iiwa14_default", "pr2_left_default"));

TEST(GraspPlanner, SameSeedSamePlan) {
  const SceneSetup setup("iiwa14_default");
  auto a = setup.context();
  auto b = setup.context();
  GraspRequest request;
  request.stack.seed = 9;
  const GraspPlan pa = planInContext<GraspPlanner>(*a, request);
  const GraspPlan pb = planInContext<GraspPlanner>(*b, request);
  ASSERT_TRUE(pa.ok());
  EXPECT_EQ(pa.parameters, pb.parameters);
  EXPECT_EQ(pa.report.statistics.evaluations, pb.report.statistics.evaluations);
}

TEST(GraspPlanner, ConcurrentQueriesEqualSequentialAnswers) {
  const SceneSetup iiwa("iiwa14_default");
  const SceneSetup pr2("pr2_left_default");
  const auto run = [](const SceneSetup& setup, std::uint64_t seed) {
    auto context = setup.context();
    GraspRequest request;
    request.stack.seed = seed;
    return planInContext<GraspPlanner>(*context, request);
  };
  const GraspPlan first = run(iiwa, 3), second = run(pr2, 4);
  ASSERT_TRUE(first.ok() && second.ok());
  GraspPlan a, b;
  std::thread ta([&] { a = run(iiwa, 3); });
  std::thread tb([&] { b = run(pr2, 4); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.parameters, first.parameters);
  EXPECT_EQ(b.parameters, second.parameters);
  EXPECT_EQ(a.grasp_joints, first.grasp_joints);
  EXPECT_EQ(b.grasp_joints, second.grasp_joints);
}

TEST(GraspPlanner, SourceBeyondReachIsInfeasibleWithinBudget) {
  SceneSetup setup("iiwa14_default");
  setup.situation.source_pose.translation() = Vec3(2.5, 0.0, 0.30);
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 1;
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  EXPECT_EQ(plan.status, PlanStatus::NoIkSolution) << plan.report.message;
  const StackParameters k = request.parameters.stack;
  EXPECT_LE(plan.report.statistics.evaluations, k.init_guess_tries + k.init_guess_more_tries + k.max_evaluations);
}

/// A 1.5 l jug 120 mm across, too wide for the fingers, with a handle bar 85 mm behind its axis
/// (on -x, approached along +x).
ContainerModel wideJug(const ContainerModel& base) {
  ContainerModel jug = base;
  jug.name = "jug_wide";
  jug.graspable = GraspCylinder{Vec3(0, 0, 0.03), Vec3(0, 0, 0.14), 0.12};
  jug.handle = GraspHandle{GraspCylinder{Vec3(-0.085, 0, 0.05), Vec3(-0.085, 0, 0.12), 0.015}, Vec3::UnitX(), deg2rad(45.0)};
  jug.collision = {{"body", Shape::cylinder(0.06, 0.16), Pose(Eigen::Translation3d(0, 0, 0.08))},
                   {"handle", Shape::box(0.015, 0.02, 0.08), Pose(Eigen::Translation3d(-0.085, 0, 0.085))},
                   {"bridge", Shape::box(0.03, 0.02, 0.01), Pose(Eigen::Translation3d(-0.07, 0, 0.13))}};
  jug.bounding_box = boundingBox(jug.collision);
  jug.mouth.clear();
  for (int i = 0; i < 16; ++i) jug.mouth.emplace_back(0.055 * std::cos(kPi * i / 8), 0.055 * std::sin(kPi * i / 8), 0.16);
  jug.inner = InnerGeometry{};
  jug.inner.radius = 0.056;
  jug.inner.height = 0.155;
  jug.inner.bottom = 0.005;
  jug.inner.mouth_opening = 0.11;
  return jug;
}

/// The simulator with the robot at `plan`'s pre-grasp in `world` (holding `fill` kg of rice), after
/// it ran the approach and closed to the plan's closing opening; `moved` says whether both worked.
std::unique_ptr<SimulatedRobot> closedInSimulator(const SceneSetup& setup, Situation world, const GraspPlan& plan,
                                                  double fill, bool& moved) {
  world.joints = plan.pregrasp_joints;
  world.gripper_opening = plan.approach_opening;
  auto robot = std::make_unique<SimulatedRobot>(setup.model, world, setup.library.material("rice"), fill,
                                                SimulatedRobotOptions{});
  moved = robot->executeTrajectory(plan.approach).ok;
  moved = robot->moveGripper(plan.close_opening).ok && moved;
  return robot;
}

TEST(GraspPlanner, AContainerTooWideForTheFingersIsHeldByItsHandle) {
  SceneSetup setup("iiwa14_default");
  setup.situation.source = wideJug(setup.situation.source);
  // The handle towards the robot: the jug turned so its -x side faces the base, and stood 10 cm
  // further out than the scene's cup so that the handle is where the cup's body was.
  Vec3 out = setup.situation.source_pose.translation() - setup.situation.base_pose.translation();
  out.z() = 0.0;
  out.normalize();
  setup.situation.source_pose.linear() = Eigen::AngleAxisd(std::atan2(out.y(), out.x()), Vec3::UnitZ()).toRotationMatrix();
  setup.situation.source_pose.translation() += 0.1 * out;
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 4;
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message << " (" << testing::invalidReasons(plan.report) << ")";
  EXPECT_EQ(plan.family, GraspFamily::Handle);
  // The fingers close on the bar, the hand coming in within 45 deg of the handle's approach.
  EXPECT_NEAR(plan.close_opening, 0.9 * 0.015, 1e-9);
  const Vec3 approach = plan.grasp_pose.linear() * setup.model->robot().gripper->approach_axis;
  const Vec3 wanted = setup.situation.source_pose.linear() * Vec3::UnitX();
  EXPECT_GT(approach.head<2>().normalized().dot(wanted.head<2>()), std::cos(deg2rad(45.0)) - 1e-6);
  const Vec3 bar = setup.situation.source_pose * Vec3(-0.085, 0, 0.085);
  const Vec3 point = plan.grasp_pose.translation();
  EXPECT_LT((point - bar).head<2>().norm(), 1e-6);  // on the bar's axis
  // The simulator holds the jug by the bar: the fingers stop at the bar's width.
  bool moved = false;
  const auto robot = closedInSimulator(setup, setup.situation, plan, 0.2, moved);
  ASSERT_TRUE(moved);
  EXPECT_TRUE(robot->holding());
  EXPECT_NEAR(robot->gripperOpening(), 0.015, 1e-9);
  // The body alone cannot be held: the request for that family says why.
  request.family = GraspFamily::Body;
  const GraspPlan body = planInContext<GraspPlanner>(*context, request);
  EXPECT_EQ(body.status, PlanStatus::Infeasible);
  EXPECT_NE(body.report.message.find("graspable width 0.12"), std::string::npos) << body.report.message;
  // Without its handle the jug is held at its rim (a 5 mm wall).
  setup.situation.source.handle.reset();
  auto plain = setup.context();
  request.family.reset();
  const GraspPlan rim = planInContext<GraspPlanner>(*plain, request);
  ASSERT_TRUE(rim.ok()) << rim.report.message << " (" << testing::invalidReasons(rim.report) << ")";
  EXPECT_EQ(rim.family, GraspFamily::Rim);
  // With a wall too thick to straddle as well (a 40 mm mouth), no family can hold it, and each says why.
  for (Vec3& m : setup.situation.source.mouth) m.head<2>() *= 0.02 / 0.055;
  setup.situation.source.inner.mouth_opening = 0.04;
  auto thick = setup.context();
  const GraspPlan none = planInContext<GraspPlanner>(*thick, request);
  EXPECT_EQ(none.status, PlanStatus::Infeasible);
  for (const char* part : {"no grasp can hold 'jug_wide'", "body: its graspable width 0.120 m", "rim: its rim: no place",
                           "a wall thicker than 12 mm"})
    EXPECT_NE(none.report.message.find(part), std::string::npos) << part << " in: " << none.report.message;
}

class RimGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(RimGrasp, AShortWideCupIsHeldAcrossItsWallFromAboveAndTheSimulatorHoldsIt) {
  SceneSetup setup(GetParam());
  setup.situation.source = shortWideCup(setup.situation.source);
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 3;
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message << " (" << testing::invalidReasons(plan.report) << ")";
  EXPECT_EQ(plan.family, GraspFamily::Rim);
  const GripperModel& gripper = *setup.model->robot().gripper;
  const Pose& cup = setup.situation.source_pose;
  const Vec3 point = cup.inverse(Eigen::Isometry) * plan.grasp_pose.translation();
  // The tool point on the wall's middle (46.5 mm out), below the rim by at least rim_min_depth.
  EXPECT_NEAR(point.head<2>().norm(), 0.0465, 0.001);
  EXPECT_LT(point.z(), 0.056 - GraspParameters{}.rim_min_depth + 1e-9);
  EXPECT_GT(point.z(), 0.004);
  // The fingers close across the wall (radially) and come down within max_rim_tilt of vertical.
  const Vec3 closing = cup.linear().transpose() * (plan.grasp_pose.linear() * gripper.opening_axis);
  const Vec3 approach = cup.linear().transpose() * (plan.grasp_pose.linear() * gripper.approach_axis);
  EXPECT_GT(std::abs(closing.dot(Vec3(point.x(), point.y(), 0.0).normalized())), std::cos(deg2rad(3.0)));  // a 64-gon
  EXPECT_LT(approach.z(), -std::cos(GraspParameters{}.max_rim_tilt) + 1e-9);
  // The pre-grasp is above the rim: the fingertips clear it.
  const Vec3 pre = cup.inverse(Eigen::Isometry) * plan.pregrasp_pose.translation();
  EXPECT_GT(pre.z(), 0.056 + 0.02);
  EXPECT_NEAR(plan.close_opening, setup.model->clampOpening(0.9 * 0.003), 4e-4);
  // The simulator holds the cup by its wall.
  bool moved = false;
  const auto robot = closedInSimulator(setup, setup.situation, plan, 0.05, moved);
  ASSERT_TRUE(moved);
  EXPECT_TRUE(robot->holding());
  EXPECT_NEAR(robot->gripperOpening(), 0.003, 6e-4);
  // The same plan's rim problem is filed under its own planner.
  GraspRequest rim_request = inContext<GraspRequest>(*context);
  rim_request.situation.source = setup.situation.source;
  rim_request.family = GraspFamily::Rim;
  EXPECT_EQ(describeProblem(*setup.model, rim_request).planner, "grasp_rim");
}

INSTANTIATE_TEST_SUITE_P(ShippedArms, RimGrasp, ::testing::Values("iiwa14_default", "pr2_left_default"));

TEST(RimGrasp, TheFingersBesideTheWallButNotOnItHoldNothing) {
  SceneSetup setup("iiwa14_default");
  setup.situation.source = shortWideCup(setup.situation.source);
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 3;
  request.family = GraspFamily::Rim;
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message;
  // The cup moved 2 cm outwards from where the plan was made: the fingers close beside the wall.
  Situation moved = setup.situation;
  const Vec3 out = (plan.grasp_pose.translation() - moved.source_pose.translation()).normalized();
  moved.source_pose.translation() += 0.02 * Vec3(out.x(), out.y(), 0.0).normalized();
  bool ignored = false;
  EXPECT_FALSE(closedInSimulator(setup, moved, plan, 0.05, ignored)->holding());
}

TEST(GraspPlanner, GeometryFollowsTheParameters) {
  const SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  const GraspProblem problem(*context, inContext<GraspRequest>(*context));
  const GraspGeometry flat = problem.geometry(Eigen::Vector3d(0.0, 0.0, 0.5));
  EXPECT_NEAR(flat.tilt, 0.0, 1e-12);
  const GraspGeometry tilted = problem.geometry(Eigen::Vector3d(0.0, 0.3, 0.5));
  EXPECT_NEAR(std::abs(tilted.tilt), 0.3, 1e-9);
  // a1 = 0 approaches from the robot: the approach points away from the base in the xy plane.
  const Vec3 x = flat.grasp_frame.linear().col(0);
  const Vec3 to_source = setup.situation.source_pose.translation() - setup.situation.base_pose.translation();
  EXPECT_GT(x.head<2>().dot(to_source.head<2>()), 0.0);
  // Rotating a1 by pi turns the approach around.
  const GraspGeometry back = problem.geometry(Eigen::Vector3d(kPi, 0.0, 0.5));
  EXPECT_NEAR(back.grasp_frame.linear().col(0).dot(x), -1.0, 1e-9);
  // Larger tilt beyond 45 degrees is invalid for any a1.
  EXPECT_FALSE(problem.evaluate(Eigen::Vector3d(0.0, 1.0, 0.5)).valid);
  EXPECT_EQ(problem.evaluate(Eigen::Vector3d(0.0, 1.0, 0.5)).reason, "tilt");
}

TEST(GraspPlanner, HeldSourceIsMisuse) {
  SceneSetup setup("iiwa14_default");
  setup.situation.source_in_tool = Pose::Identity();
  auto context = setup.context();
  try {
    planInContext<GraspPlanner>(*context);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("situation.source_in_tool"), std::string::npos) << e.what();
  }
}

TEST(GraspPlanner, ValidationWorldObstacleTheModelLacksFailsThePlan) {
  const SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 5;
  const GraspPlan free_plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(free_plan.ok());
  // A thin plate only the validation world knows, right at the planned pre-grasp tool position.
  context->validation().addObject("ghost", {{"plate", Shape::box(0.05, 0.05, 0.05)}},
                                  free_plan.pregrasp_pose);
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  EXPECT_EQ(plan.status, PlanStatus::ValidationFailed) << plan.report.message;
  EXPECT_TRUE(plan.report.validation_body_a == "ghost" || plan.report.validation_body_b == "ghost");
}

TEST(GraspPlanner, AnObstacleOnTheNearestArmShapeIsPassedByAnother) {
  // A ball where the pre-grasp's IK solution nearest the current joints has its elbow: the same
  // grasp parameters stay valid through another arm shape (GraspParameters::arm_candidates).
  const SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 5;
  const GraspPlan free_plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(free_plan.ok()) << free_plan.report.message;
  KinematicData data(*setup.model);
  forwardKinematics(*setup.model, data, free_plan.pregrasp_joints, free_plan.approach_opening);
  const int elbow = setup.model->robot().linkIndex("iiwa_link_4");
  Pose ball = Pose::Identity();
  ball.translation() = setup.situation.base_pose * data.link_poses[static_cast<std::size_t>(elbow)].translation();
  Situation blocked = setup.situation;
  blocked.obstacles.push_back(SceneObject{"elbow_ball", ball, {{"ball", Shape::sphere(0.03), Pose::Identity()}}});
  context->setSituation(blocked);
  GraspRequest r = inContext<GraspRequest>(*context, request);
  r.parameters.arm_candidates = 0;
  EXPECT_EQ(GraspProblem(*context, r).evaluate(free_plan.parameters).reason, "collision pregrasp");
  r.parameters.arm_candidates = GraspParameters{}.arm_candidates;
  const Evaluation e = GraspProblem(*context, r).evaluate(free_plan.parameters);
  ASSERT_TRUE(e.valid) << e.reason;
  // Another arm shape costs arm_penalty: where the one near the current joints serves, it wins.
  EXPECT_NEAR(e.value, free_plan.score - r.parameters.arm_penalty, 1e-9);
  GraspPlan plan;
  ASSERT_TRUE(GraspProblem(*context, r).decode(free_plan.parameters, plan).valid);
  EXPECT_FALSE(plan.pregrasp_joints.isApprox(free_plan.pregrasp_joints, 1e-3));
}

TEST(GraspPlanner, AFarLowSourceIsApproachedInStepsWithinTheJointStep) {
  // A short cup far out on the PR2's table: the grasp's IK from the pre-grasp lands on another
  // branch (or needs more than one step's joint change), so the approach follows the straight line
  // in GraspParameters::approach_steps steps; each step stays within max_approach_joint_step.
  SceneSetup setup("pr2_left_default");
  setup.situation.source = setup.library.container("cup_wide");
  const double z = setup.situation.source_pose.translation().z();
  Vec3 at = setup.situation.base_pose * Vec3(0.90, 0.10, 0.0);
  at.z() = z;
  setup.situation.source_pose.translation() = at;
  auto context = setup.context();
  GraspRequest request;
  request.stack.seed = 3;
  request.family = GraspFamily::Body;  // the side approach's steps (the rim, from above, would serve)
  request.parameters.approach_steps = 1;
  request.parameters.arm_candidates = 0;
  const GraspPlan single = planInContext<GraspPlanner>(*context, request);
  request.parameters = GraspParameters{};
  const GraspPlan plan = planInContext<GraspPlanner>(*context, request);
  ASSERT_TRUE(plan.ok()) << plan.report.message << " (single step: " << single.report.message << ")";
  EXPECT_FALSE(single.ok()) << single.report.message;
  ASSERT_GE(plan.approach_joints.size(), 2u);
  EXPECT_EQ(plan.approach.positions.size(), plan.approach_joints.size());
  EXPECT_TRUE(plan.approach_joints.front().isApprox(plan.pregrasp_joints));
  EXPECT_TRUE(plan.approach_joints.back().isApprox(plan.grasp_joints));
  for (std::size_t i = 1; i < plan.approach_joints.size(); ++i)
    EXPECT_LE((plan.approach_joints[i] - plan.approach_joints[i - 1]).cwiseAbs().maxCoeff(),
              request.parameters.max_approach_joint_step + 1e-12);
  for (std::size_t i = 1; i < plan.approach.times.size(); ++i)
    EXPECT_GT(plan.approach.times[i], plan.approach.times[i - 1]);
}

}  // namespace
}  // namespace decant
