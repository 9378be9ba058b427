// The Hermite path planner (seed 001 §7.2.3, REFERENCE §1 "path"): knot and spline geometry by
// hand, then whole plans in the shipped scenes of both robots: free space, an obstacle on the
// straight line, determinism, concurrent contexts, the failure statuses, misuse, a validation-only
// obstacle, poisoning and the OMPL fallback.

#include "decant/planners/path_planner.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "planner_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

namespace decant {
namespace {

using testing::inContext;
using testing::planInContext;

// --- Geometry ---------------------------------------------------------------------------------

Eigen::VectorXd params(double a, double d1, double a1, double d2, double a2) {
  Eigen::VectorXd p(5);
  p << a, d1, a1, d2, a2;
  return p;
}

/// Distance of x from the line through a and b.
double distanceToLine(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 u = (b - a).normalized();
  const Vec3 d = x - a;
  return (d - d.dot(u) * u).norm();
}

TEST(HermiteGeometry, ZeroParametersGiveAStraightLine) {
  const Vec3 s(0.1, -0.2, 0.3), g(0.5, 0.1, 0.2);
  const std::vector<Vec3> knots = hermiteKnots(s, g, params(0.4, 0, 1.0, 0, 1.0), 1.0 / 3.0);
  ASSERT_EQ(knots.size(), 4u);
  EXPECT_TRUE(knots[1].isApprox(s, 1e-15));
  EXPECT_TRUE(knots[2].isApprox(g, 1e-15));
  const std::vector<Vec3> points = sampleHermite(knots, 20);
  ASSERT_EQ(points.size(), 21u);
  // Coincident knots are dropped: two knots give the straight segment, uniformly sampled.
  for (int k = 0; k <= 20; ++k) EXPECT_LT((points[k] - (s + (g - s) * k / 20.0)).norm(), 1e-12) << k;
  // Via points along the line (angle 0 near the start, pi - 0 near the goal) keep it straight too.
  for (const Vec3& x : sampleHermite(hermiteKnots(s, g, params(1.0, 1.0, 0.0, 1.0, 0.0), 1.0 / 3.0), 20))
    EXPECT_LT(distanceToLine(x, s, g), 1e-12);
}

TEST(HermiteGeometry, KnotsFollowThePlaneAndTheViaParameters) {
  const Vec3 s(0, 0, 0), g(0.3, 0, 0);
  // Plane angle 0: the plane contains the vertical; e1 = x, e2 = up. Via distance 1 = D / 3.
  std::vector<Vec3> k = hermiteKnots(s, g, params(0, 1, kPi / 2, 1, kPi / 2), 1.0 / 3.0);
  EXPECT_TRUE(k[1].isApprox(Vec3(0, 0, 0.1), 1e-12)) << k[1].transpose();
  EXPECT_TRUE(k[2].isApprox(Vec3(0.3, 0, 0.1), 1e-12)) << k[2].transpose();
  // The goal's via angle is measured from the line back towards the start (pi - angle).
  k = hermiteKnots(s, g, params(0, 2, kPi / 4, 0.5, kPi / 4), 1.0 / 3.0);
  EXPECT_TRUE(k[1].isApprox(Vec3(0.2 * std::cos(kPi / 4), 0, 0.2 * std::sin(kPi / 4)), 1e-12));
  EXPECT_TRUE(k[2].isApprox(Vec3(0.3 - 0.05 * std::cos(kPi / 4), 0, 0.05 * std::sin(kPi / 4)), 1e-12));
  // Plane angle pi/2 turns "up" about the line (right-handed about e1 = x): up becomes -y.
  k = hermiteKnots(s, g, params(kPi / 2, 1, kPi / 2, 1, kPi / 2), 1.0 / 3.0);
  EXPECT_TRUE(k[1].isApprox(Vec3(0, -0.1, 0), 1e-12)) << k[1].transpose();
  // A vertical line uses the world x axis as "up".
  k = hermiteKnots(s, Vec3(0, 0, 0.3), params(0, 1, kPi / 2, 1, kPi / 2), 1.0 / 3.0);
  EXPECT_TRUE(k[1].isApprox(Vec3(0.1, 0, 0), 1e-12)) << k[1].transpose();
  // Every knot lies in the plane through the line (coplanar: zero triple product).
  k = hermiteKnots(Vec3(0.1, 0.2, 0.3), Vec3(0.4, -0.1, 0.5), params(0.7, 1.3, 0.9, 0.6, 2.0), 0.5);
  EXPECT_NEAR((k[1] - k[0]).cross(k[3] - k[0]).dot(k[2] - k[0]), 0.0, 1e-12);
}

TEST(HermiteGeometry, SplinePassesThroughItsKnotsAndEndsAtThem) {
  // Equal chords: knot times 0, 1, 2, 3, so with 30 intervals knot i is sample 10 i.
  const std::vector<Vec3> knots{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(2, 1, 0)};
  const std::vector<Vec3> points = sampleHermite(knots, 30);
  ASSERT_EQ(points.size(), 31u);
  for (int i = 0; i < 4; ++i) EXPECT_LT((points[10 * i] - knots[i]).norm(), 1e-12) << i;
  EXPECT_EQ(points.front(), knots.front());
  EXPECT_EQ(points.back(), knots.back());
  // Catmull-Rom tangent at knot 1: (P2 - P0) / (t2 - t0) = (0.5, 0.5, 0). The spline is C1 there
  // (not C2), so differences over the samples beside it (dt = 0.001) match to first order from both sides.
  const std::vector<Vec3> fine = sampleHermite(knots, 3000);
  EXPECT_LT(((fine[1001] - fine[1000]) / 0.001 - Vec3(0.5, 0.5, 0)).norm(), 0.005);
  EXPECT_LT(((fine[1000] - fine[999]) / 0.001 - Vec3(0.5, 0.5, 0)).norm(), 0.005);
  // One-sided end tangent: (P1 - P0) / (t1 - t0) = (1, 0, 0).
  EXPECT_LT(((fine[1] - fine[0]) / 0.001 - Vec3(1, 0, 0)).norm(), 0.005);
  // Smooth: no sample jumps far from its neighbours.
  for (std::size_t i = 1; i < points.size(); ++i) EXPECT_LT((points[i] - points[i - 1]).norm(), 0.2);
  // Uneven chords still end exactly at the ends, and a coincident middle knot is harmless.
  const std::vector<Vec3> odd{Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0.05, 0.3, 0), Vec3(0.4, 0.1, 0.2)};
  const std::vector<Vec3> q = sampleHermite(odd, 20);
  EXPECT_EQ(q.front(), odd.front());
  EXPECT_EQ(q.back(), odd.back());
  for (const Vec3& x : q) EXPECT_TRUE(x.allFinite());
}

TEST(HermiteGeometry, InterpolateRotationByAxisAngle) {
  const Eigen::Matrix3d a = rpyToMatrix(Vec3(0.2, -0.4, 1.0));
  const Eigen::Matrix3d b = rpyToMatrix(Vec3(-1.1, 0.3, 2.5));
  EXPECT_TRUE(interpolateRotation(a, b, 0.0).isApprox(a, 1e-12));
  EXPECT_TRUE(interpolateRotation(a, b, 1.0).isApprox(b, 1e-12));
  const double angle = rotationVector(a.transpose() * b).norm();
  const Eigen::Matrix3d mid = interpolateRotation(a, b, 0.5);
  EXPECT_NEAR(rotationVector(a.transpose() * mid).norm(), angle / 2, 1e-12);
  EXPECT_NEAR(rotationVector(mid.transpose() * b).norm(), angle / 2, 1e-12);
  // One axis throughout (seed 001 footnote b): the relative rotation at t = 0.25 is that of t = 1, scaled.
  const Vec3 quarter = rotationVector(a.transpose() * interpolateRotation(a, b, 0.25));
  EXPECT_TRUE(quarter.isApprox(0.25 * rotationVector(a.transpose() * b), 1e-10));
  EXPECT_TRUE(interpolateRotation(a, a, 0.3).isApprox(a, 1e-15));
}

// --- Whole plans --------------------------------------------------------------------------------

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

/// A robot of a shipped scene and its situation.
struct LoadedScene {
  std::shared_ptr<const KinematicModel> model;
  Situation situation;
};

LoadedScene load(const std::string& scene_name) {
  const SceneModel scene = library().scene(scene_name);
  auto model = std::make_shared<const KinematicModel>(library().robot(scene.robot));
  Situation situation = situationFromScene(scene, library(), *model);
  return {model, situation};
}

/// The start tool pose moved by `offset` and turned by `yaw` about the world vertical.
Pose shifted(PlannerContext& context, const Vec3& offset, double yaw = 0.0) {
  const Pose start = context.toolPose(context.situation().joints);
  Pose target = start;
  target.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() * start.linear();
  target.translation() += offset;
  return target;
}

PathRequest hermiteRequest(const Pose& target, std::uint64_t seed = 1) {
  PathRequest request;
  request.target = target;
  request.method = PathMethod::Hermite;
  request.stack.seed = seed;
  return request;
}

/// A free-space offset from the start tool position in both shipped scenes: up and sideways, clear
/// of the containers.
const Vec3 kFreeOffset(0, 0.2, 0.1);

/// Checks that the plan is a valid trajectory from the start to the target.
void expectValidPath(PlannerContext& context, const PathPlan& plan, const Pose& target, double opening = 0.0) {
  ASSERT_TRUE(plan.ok()) << toString(plan.status) << ": " << plan.report.message;
  const JointTrajectory& t = plan.trajectory;
  ASSERT_GE(t.size(), 2u);
  EXPECT_NO_THROW(t.requireValid(context.model().dof(), "trajectory"));
  EXPECT_TRUE(t.positions.front().isApprox(context.situation().joints, 1e-12));
  const Eigen::Matrix<double, 6, 1> e = poseError(context.toolPose(t.positions.back()), target);
  EXPECT_LT(e.head<3>().norm(), context.ikOptions().position_tolerance);
  EXPECT_LT(e.tail<3>().norm(), context.ikOptions().rotation_tolerance);
  for (const Eigen::VectorXd& q : t.positions) {
    EXPECT_TRUE(context.stateValid(q, opening));
    EXPECT_TRUE(context.validateState(q, opening).valid);
  }
  EXPECT_TRUE(context.checkTrajectory(t, opening).valid);
  EXPECT_TRUE(context.validateTrajectory(t, opening).valid);
}

class PathPlannerScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(PathPlannerScenes, FreeSpacePathSucceedsAndEndsAtTheTarget) {
  const LoadedScene setup = load(GetParam());
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  const Pose target = shifted(context, kFreeOffset, 0.3);
  const PathPlan plan = planInContext<PathPlanner>(context, hermiteRequest(target));
  expectValidPath(context, plan, target);
  EXPECT_EQ(plan.method, PathMethod::Hermite);
  ASSERT_EQ(plan.parameters.size(), 5);
  EXPECT_NEAR(plan.score, 1.0, 1e-9);  // free space: the straight line
  ASSERT_EQ(plan.tool_poses.size(), 21u);
  EXPECT_TRUE(plan.tool_poses.back().isApprox(target, 1e-12));
  // The spline's tool poses are what the joints reach, sample by sample.
  for (std::size_t i = 0; i < plan.tool_poses.size(); ++i) {
    const Eigen::Matrix<double, 6, 1> e = poseError(context.toolPose(plan.trajectory.positions[i]), plan.tool_poses[i]);
    EXPECT_LT(e.head<3>().norm(), 1e-4) << i;
  }
  // The same query with the whole stack (no straight-line shortcut) also succeeds near score 1.
  PathRequest full = hermiteRequest(target);
  full.parameters.straight_line_first = false;
  const PathPlan optimized = planInContext<PathPlanner>(context, full);
  expectValidPath(context, optimized, target);
  EXPECT_GT(optimized.score, 0.95);
  // The stack ran (at least its patience window) and stopped for lack of improvement or budget.
  EXPECT_GE(optimized.report.statistics.evaluations, full.parameters.stack.patience);
  EXPECT_TRUE(optimized.report.statistics.optimizer_stop == "patience" ||
              optimized.report.statistics.evaluations >= full.parameters.stack.max_evaluations)
      << optimized.report.statistics.optimizer_stop;
}

TEST_P(PathPlannerScenes, ProblemEvaluatesLengthAndIsBoundedByOne) {
  const LoadedScene setup = load(GetParam());
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  PathRequest request = hermiteRequest(shifted(context, kFreeOffset));
  const PathProblem problem(context, inContext(context, request));
  const int dof = context.model().dof();
  EXPECT_EQ(problem.description().features.size(), 6 + dof);
  EXPECT_EQ(problem.description().metric.dimension(), 11 + dof);
  EXPECT_TRUE(problem.description().lower.isApprox(params(-kPi / 2, 0, 0, 0, 0)));
  EXPECT_TRUE(problem.description().upper.isApprox(params(kPi / 2, 2, 0.75 * kPi, 2, 0.75 * kPi)));
  const Evaluation straight = problem.evaluate(problem.description().initial_guess);
  ASSERT_TRUE(straight.valid) << straight.reason;
  EXPECT_NEAR(straight.value, 1.0, 1e-12);
  const Eigen::VectorXd p = params(0.2, 0.6, 0.8, 0.5, 0.7);
  const Evaluation curved = problem.evaluate(p);
  ASSERT_TRUE(curved.valid) << curved.reason;
  const std::vector<Pose> poses = problem.toolPoses(p);
  double length = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) length += (poses[i].translation() - poses[i - 1].translation()).norm();
  EXPECT_NEAR(curved.value, 1.0 - (length / problem.straightDistance() - 1.0), 1e-12);
  EXPECT_LT(curved.value, 0.99);
}

INSTANTIATE_TEST_SUITE_P(Robots, PathPlannerScenes, ::testing::Values("iiwa14_default", "pr2_left_default"));

/// iiwa14 scene with a box across the straight line from the start to start + (0, 0.3, 0).
struct ObstacleSetup {
  LoadedScene setup = load("iiwa14_default");
  Vec3 offset = Vec3(0, 0.3, 0);
  SceneObject box;
  ObstacleSetup() {
    PlannerContext probe(setup.model);
    probe.setSituation(setup.situation);
    const Pose start = probe.toolPose(setup.situation.joints);
    box.name = "blocker";
    box.pose = Pose::Identity();
    box.pose.translation() = start.translation() + 0.5 * offset;
    box.shapes.push_back({"box", Shape::box(0.05, 0.05, 0.05), Pose::Identity()});
    setup.situation.obstacles.push_back(box);
  }
};

TEST(PathPlanner, RoutesAroundAnObstacleOnTheStraightLine) {
  ObstacleSetup scene;
  PlannerContext context(scene.setup.model);
  context.setSituation(scene.setup.situation);
  const Pose target = shifted(context, scene.offset);
  PathRequest request = hermiteRequest(target, 3);
  {
    const PathProblem problem(context, inContext(context, request));
    const Evaluation straight = problem.evaluate(problem.description().initial_guess);
    ASSERT_FALSE(straight.valid);
    EXPECT_EQ(straight.reason, "collision");
  }
  const PathPlan plan = planInContext<PathPlanner>(context, request);
  expectValidPath(context, plan, target);
  EXPECT_EQ(plan.method, PathMethod::Hermite);
  EXPECT_LT(plan.score, 1.0 - 1e-3);
  EXPECT_GT(plan.score, 0.0);
  // The tool keeps clear of the box centre.
  double closest = 1e9;
  for (const Pose& pose : plan.tool_poses) closest = std::min(closest, (pose.translation() - scene.box.pose.translation()).norm());
  EXPECT_GT(closest, 0.03);
  // The stack ran past the invalid straight line: at least its patience window.
  EXPECT_GT(plan.report.statistics.evaluations, PathParameters{}.stack.patience);
  EXPECT_GT(plan.report.statistics.invalid_reasons.count("collision"), 0u);
}

TEST(PathPlanner, DeterministicBySeed) {
  ObstacleSetup scene;
  PlannerContext context(scene.setup.model);
  context.setSituation(scene.setup.situation);
  const PathRequest request = hermiteRequest(shifted(context, scene.offset), 5);
  const PathPlan a = planInContext<PathPlanner>(context, request);
  const PathPlan b = planInContext<PathPlanner>(context, request);
  ASSERT_TRUE(a.ok()) << a.report.message;
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.trajectory.times, b.trajectory.times);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) EXPECT_EQ(a.trajectory.positions[i], b.trajectory.positions[i]);
  EXPECT_EQ(a.report.statistics.evaluations, b.report.statistics.evaluations);
  // A fresh context gives the same answer too (nothing is carried between queries).
  PlannerContext other(scene.setup.model);
  other.setSituation(scene.setup.situation);
  const PathPlan c = planInContext<PathPlanner>(other, request);
  EXPECT_EQ(a.parameters, c.parameters);
}

TEST(PathPlanner, ConcurrentQueriesEqualSequentialAnswers) {
  ObstacleSetup scene;
  const LoadedScene pr2 = load("pr2_left_default");
  auto run = [](const LoadedScene& setup, const Vec3& offset, std::uint64_t seed) {
    PlannerContext context(setup.model);
    context.setSituation(setup.situation);
    PathRequest request = hermiteRequest(shifted(context, offset, 0.2), seed);
    request.parameters.straight_line_first = false;  // the whole stack, so that there is work to race
    return planInContext<PathPlanner>(context, request);
  };
  const PathPlan first = run(scene.setup, scene.offset, 4);
  const PathPlan second = run(pr2, kFreeOffset, 8);
  ASSERT_TRUE(first.ok()) << first.report.message;
  ASSERT_TRUE(second.ok()) << second.report.message;
  PathPlan a, b;
  std::thread ta([&] { a = run(scene.setup, scene.offset, 4); });
  std::thread tb([&] { b = run(pr2, kFreeOffset, 8); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.parameters, first.parameters);
  EXPECT_EQ(b.parameters, second.parameters);
  EXPECT_EQ(a.trajectory.times, first.trajectory.times);
  EXPECT_EQ(b.trajectory.times, second.trajectory.times);
  EXPECT_EQ(a.trajectory.positions.back(), first.trajectory.positions.back());
  EXPECT_EQ(b.trajectory.positions.back(), second.trajectory.positions.back());
}

TEST(PathPlanner, StartInCollision) {
  LoadedScene setup = load("iiwa14_default");
  PlannerContext probe(setup.model);
  probe.setSituation(setup.situation);
  SceneObject box;
  box.name = "around_the_hand";
  box.pose = probe.toolPose(setup.situation.joints);
  box.shapes.push_back({"box", Shape::box(0.1, 0.1, 0.1), Pose::Identity()});
  setup.situation.obstacles.push_back(box);
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  for (const PathMethod method : {PathMethod::Hermite, PathMethod::Auto}) {
    PathRequest request = hermiteRequest(shifted(context, Vec3(0, 0.2, 0.1)));
    request.method = method;
    const PathPlan plan = planInContext<PathPlanner>(context, request);
    EXPECT_EQ(plan.status, PlanStatus::StartInCollision) << plan.report.message;
    EXPECT_EQ(plan.trajectory.size(), 0u);
  }
}

TEST(PathPlanner, NoIkSolutionForAnUnreachableTarget) {
  const LoadedScene setup = load("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  for (const PathMethod method : {PathMethod::Hermite, PathMethod::Auto}) {
    PathRequest request = hermiteRequest(shifted(context, Vec3(2.0, 0, 0)));
    request.method = method;
    const PathPlan plan = planInContext<PathPlanner>(context, request);
    EXPECT_EQ(plan.status, PlanStatus::NoIkSolution) << plan.report.message;
    EXPECT_EQ(plan.report.statistics.evaluations, 0);  // found before any optimization
  }
}

TEST(PathPlanner, AGoalThatDoesNotReachTheTargetIsAnInvalidRequest) {
  const LoadedScene setup = load("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  PathRequest request = hermiteRequest(shifted(context, Vec3(0, 0.2, 0.1)));
  request.target_joints = context.situation().joints;  // the start: it does not reach the target
  const PathPlan plan = planInContext<PathPlanner>(context, request);
  EXPECT_EQ(plan.status, PlanStatus::InvalidRequest) << plan.report.message;
  EXPECT_NE(plan.report.message.find("target_joints"), std::string::npos) << plan.report.message;
  EXPECT_EQ(plan.report.statistics.evaluations, 0);
}

/// Expects planInContext<PathPlanner>(request) to throw InvalidArgument naming `argument`.
void expectMisuse(PlannerContext& context, const PathRequest& request, const std::string& argument) {
  try {
    planInContext<PathPlanner>(context, request);
    ADD_FAILURE() << "no exception for " << argument;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
    EXPECT_NE(std::string(e.what()).find(argument), std::string::npos);
  }
}

TEST(PathPlanner, MisuseThrowsNamingTheField) {
  const LoadedScene setup = load("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  const PathRequest good = hermiteRequest(shifted(context, Vec3(0, 0.2, 0.1)));
  PathRequest r = good;
  r.target.translation().x() = std::nan("");
  expectMisuse(context, r, "request.target");
  r = good;
  r.target.linear() *= 1.5;
  expectMisuse(context, r, "request.target");
  r = good;
  r.gripper_opening = std::nan("");
  expectMisuse(context, r, "request.gripper_opening");
  r = good;
  r.target_joints = Eigen::VectorXd::Zero(3);
  expectMisuse(context, r, "request.target_joints");
  r = good;
  r.parameters.samples = 0;
  expectMisuse(context, r, "request.parameters.samples");
  r = good;
  r.parameters.speed_scale = 2.0;
  expectMisuse(context, r, "request.parameters.speed_scale");
  r = good;
  r.allowed_contacts.emplace_back("", "table");
  expectMisuse(context, r, "request.allowed_contacts");
  // A request without a situation is refused before anything is planned.
  PlannerContext empty(setup.model);
  PathRequest no_situation = good;
  no_situation.situation = {};
  try {
    PathPlanner(empty).solve(no_situation);
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "request.situation.joints") << e.what();
  }
}

TEST(PathPlanner, ValidationOnlyObstacleGivesValidationFailedNamingThePair) {
  const LoadedScene setup = load("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  const Vec3 offset(0, 0.3, 0);
  const Pose target = shifted(context, offset);
  Pose ghost = Pose::Identity();
  ghost.translation() = context.toolPose(setup.situation.joints).translation() + 0.5 * offset;
  context.validation().addObject("ghost", {{"box", Shape::box(0.06, 0.06, 0.06), Pose::Identity()}}, ghost);
  const PathPlan plan = planInContext<PathPlanner>(context, hermiteRequest(target));
  EXPECT_EQ(plan.status, PlanStatus::ValidationFailed) << plan.report.message;
  EXPECT_TRUE(plan.report.validation_body_a == "ghost" || plan.report.validation_body_b == "ghost")
      << plan.report.validation_body_a << " / " << plan.report.validation_body_b;
  EXPECT_NE(plan.report.message.find("ghost"), std::string::npos) << plan.report.message;
  EXPECT_EQ(plan.trajectory.size(), 0u);  // never returned as valid
}

TEST(PathPlanner, PoisonedParametersAreAvoidedNextTime) {
  ObstacleSetup scene;
  PlannerContext context(scene.setup.model);
  context.setSituation(scene.setup.situation);
  SqliteExperienceStore store(":memory:");
  PathRequest request = hermiteRequest(shifted(context, scene.offset), 11);
  request.store = &store;
  const PathPlan first = planInContext<PathPlanner>(context, request);
  ASSERT_TRUE(first.ok()) << first.report.message;
  const PathProblem problem(context, inContext(context, request));
  recordFailure(store, problem.description(), first.parameters, Assessment{"path", "the executed path failed", true});
  const PathPlan second = planInContext<PathPlanner>(context, request);
  ASSERT_TRUE(second.ok()) << second.report.message;
  Eigen::VectorXd a(11 + context.model().dof()), b(a.size());
  a << first.parameters, problem.description().features;
  b << second.parameters, problem.description().features;
  EXPECT_GE(problem.description().metric.distance(a, b), kPoisonThreshold);
  EXPECT_GT(second.report.statistics.poisoned, 0);

  // In free space the straight line is poisoned the same way (the shortcut honours poison).
  LoadedScene free = load("iiwa14_default");
  PlannerContext open(free.model);
  open.setSituation(free.situation);
  SqliteExperienceStore open_store(":memory:");
  PathRequest line = hermiteRequest(shifted(open, Vec3(0, 0.2, 0.1)), 12);
  line.store = &open_store;
  const PathPlan straight = planInContext<PathPlanner>(open, line);
  ASSERT_TRUE(straight.ok());
  EXPECT_EQ(straight.report.statistics.evaluations, 1);
  const PathProblem open_problem(open, inContext(open, line));
  recordFailure(open_store, open_problem.description(), straight.parameters, Assessment{"path", "operator", true});
  const PathPlan moved = planInContext<PathPlanner>(open, line);
  ASSERT_TRUE(moved.ok()) << moved.report.message;
  a << straight.parameters, open_problem.description().features;
  b << moved.parameters, open_problem.description().features;
  EXPECT_GE(open_problem.description().metric.distance(a, b), kPoisonThreshold);
}

TEST(PathPlanner, AutoFallsBackToOmplWhenNoSplineIsValid) {
  const LoadedScene setup = load("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  const Pose target = shifted(context, Vec3(0, 0.2, 0.1), 0.3);
  PathRequest request = hermiteRequest(target, 2);
  request.parameters.max_joint_step = 1e-4;  // no spline can keep every joint step this small
  request.parameters.stack.init_guess_tries = 20;
  request.parameters.stack.init_guess_more_tries = 20;
  const PathPlan hermite = planInContext<PathPlanner>(context, request);
  EXPECT_EQ(hermite.status, PlanStatus::Infeasible) << hermite.report.message;
  EXPECT_GT(hermite.report.statistics.invalid_reasons.count("joint jump"), 0u);
  request.method = PathMethod::Auto;
  const PathPlan plan = planInContext<PathPlanner>(context, request);
  expectValidPath(context, plan, target);
  EXPECT_EQ(plan.method, PathMethod::Ompl);
  EXPECT_NE(plan.report.message.find("hermite"), std::string::npos) << plan.report.message;
  // OMPL alone gets there too.
  request.method = PathMethod::Ompl;
  const PathPlan ompl = planInContext<PathPlanner>(context, request);
  expectValidPath(context, ompl, target);
  EXPECT_EQ(ompl.method, PathMethod::Ompl);
}

TEST(PathPlanner, CancelledAndTimedOutQueriesSayWhy) {
  ObstacleSetup scene;  // the straight line is blocked, so the stack has to run
  PlannerContext context(scene.setup.model);
  context.setSituation(scene.setup.situation);
  const std::atomic<bool> cancel{true};
  for (const PathMethod method : {PathMethod::Hermite, PathMethod::Auto}) {
    PathRequest request = hermiteRequest(shifted(context, scene.offset));
    request.method = method;
    Termination termination;
    termination.cancel = &cancel;
    const PathPlan cancelled = planInContext<PathPlanner>(context, request, termination);
    EXPECT_EQ(cancelled.status, PlanStatus::Cancelled) << cancelled.report.message;
    EXPECT_EQ(cancelled.trajectory.size(), 0u);
    const PathPlan late = planInContext<PathPlanner>(context, request, Termination::within(0.0));
    EXPECT_EQ(late.status, PlanStatus::TimedOut) << late.report.message;
    EXPECT_EQ(late.trajectory.size(), 0u);
  }
}

TEST(PathPlanner, PlansWithAHeldSource) {
  // A held source travels with the tool and is checked along the path (the context attaches it).
  LoadedScene setup = load("iiwa14_default");
  PlannerContext probe(setup.model);
  probe.setSituation(setup.situation);
  const Pose tool = probe.toolPose(setup.situation.joints);
  // Hold the source 0.12 m beyond the tool along its approach axis (below the fingers).
  Pose in_tool = Pose::Identity();
  in_tool.translation() = Vec3(0, 0, 0.12);
  in_tool.linear() = tool.linear().transpose();  // upright in the world
  setup.situation.source_in_tool = in_tool;
  setup.situation.gripper_opening = 0.09;
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  const Pose target = shifted(context, Vec3(0, 0.2, 0.1));
  PathRequest request = hermiteRequest(target);
  request.gripper_opening = 0.09;
  const PathPlan plan = planInContext<PathPlanner>(context, request);
  expectValidPath(context, plan, target, 0.09);
}

TEST(PathPlanner, AHeldSourceStaysWithinItsTiltBound) {
  // Carried material must not pour on the way: with max_source_tilt no state of the path tilts
  // the held source more; a target beyond the bound is no path at all, for both methods.
  LoadedScene setup = load("iiwa14_default");
  PlannerContext probe(setup.model);
  probe.setSituation(setup.situation);
  const Pose tool = probe.toolPose(setup.situation.joints);
  Pose in_tool = Pose::Identity();
  in_tool.translation() = Vec3(0, 0, 0.12);
  in_tool.linear() = tool.linear().transpose();  // upright in the world at the start
  setup.situation.source_in_tool = in_tool;
  setup.situation.gripper_opening = 0.09;
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  EXPECT_NEAR(context.sourceTilt(tool), 0.0, 1e-9);
  // The target tilts the source by 0.3 rad.
  Pose target = shifted(context, Vec3(0, 0.2, 0.1));
  target.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix() * target.linear();
  EXPECT_NEAR(context.sourceTilt(target), 0.3, 1e-9);
  for (PathMethod method : {PathMethod::Hermite, PathMethod::Ompl}) {
    PathRequest request = hermiteRequest(target);
    request.method = method;
    request.gripper_opening = 0.09;
    request.max_source_tilt = 0.35;
    // The bounded tilt narrows the free space; OMPL returns at its first solution, and the room
    // beyond the 1 s default is for a loaded sanitizer build, not for the planner.
    request.ompl.time_limit = 10.0;
    const PathPlan plan = planInContext<PathPlanner>(context, request);
    ASSERT_TRUE(plan.ok()) << toString(method) << ": " << plan.report.message;
    for (const Eigen::VectorXd& q : plan.trajectory.positions)
      EXPECT_LE(context.sourceTilt(context.toolPose(q)), 0.35 + 1e-6) << toString(method);
    request.max_source_tilt = 0.2;  // the target itself is beyond it
    const PathPlan refused = planInContext<PathPlanner>(context, request);
    EXPECT_FALSE(refused.ok()) << toString(method);
    if (method == PathMethod::Ompl) {
      EXPECT_NE(refused.report.message.find("max_source_tilt"), std::string::npos) << refused.report.message;
    }
  }
  // Nothing held: no tilt to bound.
  context.setSituation(load("iiwa14_default").situation);
  EXPECT_DOUBLE_EQ(context.sourceTilt(tool), 0.0);
}

}  // namespace
}  // namespace decant
