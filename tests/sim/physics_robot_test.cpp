// The physics simulator as a robot: the whole pouring procedure on it, collisions, slips, its
// sensors and its refusals. Real planners, real Bullet, real particles.

#include "decant/sim/physics_robot.hpp"

#include "decant/core/error.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/learners/termination.hpp"
#include "decant/model/model_library.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/skills/pouring_procedure.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <tuple>
#include <string>

namespace decant {
namespace {

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

/// A shipped scene's robot and situation.
struct Scene {
  std::shared_ptr<const KinematicModel> model;
  Situation situation;
  explicit Scene(const std::string& name) {
    const SceneModel scene = library().scene(name);
    model = std::make_shared<const KinematicModel>(library().robot(scene.robot));
    situation = situationFromScene(scene, library(), *model);
  }
};

std::string argumentOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "nothing thrown";
}

TEST(PhysicsRobot, RunsTheWholePouringProcedureAndTheTruthMeetsTheTarget) {
  // cup_wide with 150 g of rice into the bowl, 50 g asked: the planners and skills as on a real
  // robot, the grip by friction, the flow by particles.
  const Scene scene("iiwa14_default");
  const MaterialModel rice = library().material("rice");
  PhysicsRobotOptions options;
  options.seed = 3;
  PhysicsRobot robot(scene.model, scene.situation, rice, 0.15, options);
  PlannerContext context(scene.model);
  PouringRequest request;
  request.target_amount = 0.05;
  request.material = rice;
  request.known_fill = 0.15;
  request.seed = 3;
  PouringProcedure procedure(robot, context, scene.situation, request);
  const PouringResult result = procedure.run();
  ASSERT_TRUE(result.success) << toString(result.failure) << " at " << result.failed_state << ": " << result.reason;
  const SimulatedTruth truth = robot.truth();
  EXPECT_NEAR(truth.in_receiver, 0.05, 0.005);  // bench success's tolerance: max(5 g, 10 %)
  EXPECT_LT(truth.spilled, 0.05 * 0.05);
  EXPECT_FALSE(truth.collided) << truth.collision_a << " / " << truth.collision_b;
  EXPECT_FALSE(truth.slipped);
  EXPECT_NEAR(truth.in_receiver + truth.held + truth.spilled + truth.in_flight, 0.15, 1e-9);
  // The scale reads the truth within its noise (no lag, no bias here).
  EXPECT_NEAR(robot.pouredAmount(), truth.in_receiver, 0.002);
  // The source stands back where it was, upright, and the hand has let go.
  EXPECT_FALSE(robot.holding());
  const Pose end = robot.sourcePose();
  EXPECT_LT((end.translation() - scene.situation.source_pose.translation()).head<2>().norm(), 0.01);
  EXPECT_GT(end.linear().col(2).z(), std::cos(0.1));
  // Robot time is physics time: the procedure took tens of seconds of it.
  EXPECT_GT(robot.time(), 10.0);
}

TEST(PhysicsRobot, TheArmDrivenIntoTheTableStopsWithTheCollidingPairNamed) {
  const Scene scene("iiwa14_default");
  PhysicsRobot robot(scene.model, scene.situation, library().material("rice"), 0.1);
  const Eigen::VectorXd start = robot.jointPositions();
  Eigen::VectorXd down = start;
  down[1] += 0.9;  // the shoulder forward and down: the hand goes through the table top
  down[3] += 0.6;
  JointTrajectory t;
  for (int k = 0; k <= 40; ++k) {
    t.times.push_back(0.1 * k);
    t.positions.push_back(start + (down - start) * (k / 40.0));
  }
  const MotionResult motion = robot.executeTrajectory(t);
  ASSERT_FALSE(motion.ok);
  EXPECT_EQ(motion.reason, "collision");
  EXPECT_TRUE(motion.body_a == kTableBody || motion.body_b == kTableBody) << motion.body_a << " / " << motion.body_b;
  EXPECT_TRUE(robot.truth().collided);
  EXPECT_LT(motion.seconds, t.duration());  // it stopped on the way
}

TEST(PhysicsRobot, AGripTooWeakForTheLoadLetsTheSourceSlipOut) {
  // A planned grasp of the cup with 100 g of rice: the robot starts at its pre-grasp, approaches,
  // closes with a squeeze whose friction cannot carry the load (0.5 N: at most 2 * 0.4 * 0.5 =
  // 0.4 N against about 2 N) and backs out along the approach, which rises away from the table.
  const Scene scene("iiwa14_default");
  const MaterialModel rice = library().material("rice");
  PlannerContext context(scene.model);
  GraspRequest request;
  request.situation = scene.situation;
  request.stack.seed = 5;
  const GraspPlan grasp = GraspPlanner(context).solve(request, Termination{});
  ASSERT_TRUE(grasp.ok()) << grasp.report.message;
  const auto lifted = [&](double force) {
    Situation at_pregrasp = scene.situation;
    at_pregrasp.joints = grasp.pregrasp_joints;
    at_pregrasp.gripper_opening = grasp.approach_opening;
    PhysicsRobot robot(scene.model, at_pregrasp, rice, 0.1);
    const MotionResult approached = robot.executeTrajectory(grasp.approach);
    EXPECT_TRUE(approached.ok) << approached.reason << " " << approached.body_a << " / " << approached.body_b;
    const MotionResult gripped = robot.gripWithForce(force);
    EXPECT_TRUE(gripped.ok) << gripped.reason;  // the fingers do touch it
    EXPECT_TRUE(robot.holding());
    JointTrajectory back = grasp.approach.reversed();
    back.positions.front() = robot.jointPositions();
    const MotionResult moved = robot.executeTrajectory(back);
    return std::make_tuple(moved, robot.truth(), robot.sourcePose(), robot.holding());
  };
  const auto [weak_motion, weak_truth, weak_pose, weak_holding] = lifted(0.5);
  EXPECT_FALSE(weak_motion.ok);
  EXPECT_NE(weak_motion.reason.find("slipped"), std::string::npos) << weak_motion.reason;
  EXPECT_TRUE(weak_truth.slipped);
  EXPECT_FALSE(weak_holding);
  // A firm grip (40 N: up to 32 N of friction) carries the same cup along the same motion.
  const auto [firm_motion, firm_truth, firm_pose, firm_holding] = lifted(40.0);
  EXPECT_TRUE(firm_motion.ok) << firm_motion.reason;
  EXPECT_FALSE(firm_truth.slipped);
  EXPECT_TRUE(firm_holding);
  EXPECT_GT(firm_pose.translation().z() - weak_pose.translation().z(), 0.01);  // it rose with the hand
}

TEST(PhysicsRobot, TheSameSeedGivesTheSameWorldBitForBit) {
  const Scene scene("iiwa14_default");
  const auto run = [&] {
    PhysicsRobotOptions options;
    options.seed = 11;
    options.scale_noise = 0.001;
    PhysicsRobot robot(scene.model, scene.situation, library().material("peas"), 0.1, options);
    robot.moveGripper(0.06);
    robot.wait(0.3);
    return std::make_pair(robot.particles().position(17), robot.pouredAmount());
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first.x(), b.first.x());
  EXPECT_EQ(a.first.z(), b.first.z());
  EXPECT_EQ(a.second, b.second);
}

TEST(PhysicsRobot, RefusesWhatItCannotSimulateNamingTheArgument) {
  const Scene scene("iiwa14_default");
  const MaterialModel rice = library().material("rice");
  Situation held = scene.situation;
  held.source_in_tool = Pose::Identity();
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(scene.model, held, rice, 0.1); }), "situation.source_in_tool");
  Situation spouted = scene.situation;
  spouted.source = library().container("jug_measuring");  // its spout would need a channel
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(scene.model, spouted, rice, 0.1); }), "container.mouth");
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(scene.model, scene.situation, rice, 5.0); }), "fill_mass");
  PhysicsRobotOptions bad;
  bad.control_step = 0.0;
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(scene.model, scene.situation, rice, 0.1, bad); }), "options.control_step");
  PhysicsRobotOptions no_debounce;
  no_debounce.lost_time = 0.0;
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(scene.model, scene.situation, rice, 0.1, no_debounce); }),
            "options.lost_time");
  EXPECT_EQ(argumentOf([&] { PhysicsRobot r(nullptr, scene.situation, rice, 0.1); }), "model");
  PhysicsRobot robot(scene.model, scene.situation, rice, 0.1);
  EXPECT_EQ(argumentOf([&] { robot.moveGripper(1.0); }), "opening");
  EXPECT_EQ(argumentOf([&] { robot.gripWithForce(0.0); }), "force");
  EXPECT_THROW(robot.commandPouring(PouringCommand{}), std::logic_error);
  EXPECT_FALSE(robot.heldMaterialMass().has_value());  // no fingertip sensors by default
}

}  // namespace
}  // namespace decant
