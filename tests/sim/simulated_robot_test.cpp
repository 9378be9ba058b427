// The simulated robot on the shipped iiwa14 scene: real FCL world, real IK, real planners, real
// flow model. Plans (grasp, pour) are made once per process and replayed on fresh robots.

#include "decant/sim/simulated_robot.hpp"

#include "../planners/planner_test_util.hpp"
#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace decant {
namespace {

using testing::SceneSetup;
using testing::planInContext;

const SceneSetup& setup() {
  static const SceneSetup s("iiwa14_default");
  return s;
}

MaterialModel material() { return setup().library.material(setup().scene.material); }
double fillMass() { return setup().scene.fill_mass; }

std::unique_ptr<SimulatedRobot> makeRobot(const Situation& situation, std::uint64_t seed = 1) {
  SimulatedRobotOptions options;
  options.seed = seed;
  return std::make_unique<SimulatedRobot>(setup().model, situation, material(), fillMass(), options);
}

/// Straight joint-space motion from `from` to `to` in `seconds`.
JointTrajectory line(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double seconds) {
  JointTrajectory t;
  t.times = {0.0, seconds};
  t.positions = {from, to};
  return t;
}

/// Mass bookkeeping of the truth: everything the source held is somewhere.
void expectMassConserved(const SimulatedTruth& truth) {
  EXPECT_NEAR(truth.in_receiver + truth.spilled + truth.held + truth.in_flight, fillMass(), 1e-9);
  EXPECT_GE(truth.in_receiver, 0.0);
  EXPECT_GE(truth.spilled, 0.0);
  EXPECT_GE(truth.held, -1e-12);
}

/// The scene's grasp, planned once.
const GraspPlan& graspPlan() {
  static const GraspPlan plan = [] {
    auto context = setup().context();
    GraspRequest request;
    request.stack.seed = 5;
    return planInContext<GraspPlanner>(*context, request);
  }();
  return plan;
}

/// The scene with the source held at the planned grasp (as a perception system reports it).
Situation heldSituation() {
  Situation held = setup().situation;
  held.joints = graspPlan().grasp_joints;
  held.gripper_opening = setup().situation.source.graspable->width;
  held.source_in_tool = graspPlan().source_in_tool;
  return held;
}

/// Plans a path from the robot's state to `target` and runs it.
MotionResult moveTo(SimulatedRobot& robot, const Pose& target, std::uint64_t seed) {
  PlannerContext context(setup().model);
  context.setSituation(robot.currentSituation());
  PathRequest request;
  request.target = target;
  request.gripper_opening = robot.gripperOpening();
  request.stack.seed = seed;
  const PathPlan plan = planInContext<PathPlanner>(context, request);
  EXPECT_TRUE(plan.ok()) << plan.report.message;
  return robot.executeTrajectory(plan.trajectory);
}

/// A straight joint motion from the robot's joints to the IK solution of `target` (seeded there).
MotionResult straightTo(SimulatedRobot& robot, const Pose& target, double seconds) {
  PlannerContext context(setup().model);
  context.setSituation(robot.currentSituation());
  const IkResult ik = context.solveIk(target, robot.jointPositions(), 7);
  EXPECT_TRUE(ik.ok());
  return robot.executeTrajectory(line(robot.jointPositions(), ik.q, seconds));
}

/// Runs the planned grasp on a robot standing at the scene's start: open, pre-grasp, approach,
/// close. With `close_at_pregrasp`, first closes (and re-opens) at the pre-grasp, 1.5 widths
/// short of the cylinder, where the fingers must hold nothing.
void executeGrasp(SimulatedRobot& robot, bool close_at_pregrasp = false) {
  const GraspPlan& plan = graspPlan();
  ASSERT_TRUE(plan.ok()) << plan.report.message;
  ASSERT_TRUE(robot.moveGripper(plan.approach_opening).ok);
  ASSERT_FALSE(robot.holding());
  const MotionResult path = moveTo(robot, plan.pregrasp_pose, 3);
  ASSERT_TRUE(path.ok) << path.reason << " " << path.body_a << " " << path.body_b;
  if (close_at_pregrasp) {
    ASSERT_TRUE(robot.moveGripper(plan.close_opening).ok);
    EXPECT_FALSE(robot.holding());
    EXPECT_NEAR(robot.gripperOpening(), plan.close_opening, 1e-12);
    ASSERT_TRUE(robot.moveGripper(plan.approach_opening).ok);
  }
  const MotionResult approach = straightTo(robot, plan.grasp_pose, plan.approach.duration());
  ASSERT_TRUE(approach.ok) << approach.reason << " " << approach.body_a << " " << approach.body_b;
  const MotionResult close = robot.moveGripper(plan.close_opening);
  ASSERT_TRUE(close.ok) << close.reason;
}

/// The pouring location for the held source, planned once.
const PourPlan& pourPlan() {
  static const PourPlan plan = [] {
    PlannerContext context(setup().model);
    context.setSituation(heldSituation());
    PourRequest request;
    request.stack.seed = 3;
    return planInContext<PourPlanner>(context, request);
  }();
  return plan;
}

/// The pouring edge in the tool frame: the planned lip frame turned so that +x tips it down.
Pose pouringEdgeInTool() {
  return graspPlan().source_in_tool * pourPlan().source_edge * Eigen::AngleAxisd(kPi, Vec3::UnitZ());
}

/// Tilts at `tilt_velocity` until theta reaches `max_theta` (or `seconds` pass), then holds still
/// for `settle` seconds; every wait must succeed.
void tiltAndHold(SimulatedRobot& robot, double tilt_velocity, double max_theta, double seconds, double settle) {
  robot.setPouringEdge(pouringEdgeInTool());
  robot.commandPouring({tilt_velocity, Vec3::Zero()});
  const double start = robot.time();
  while (robot.pouringAngle() < max_theta && robot.time() - start < seconds) {
    const MotionResult r = robot.wait(0.1);
    ASSERT_TRUE(r.ok) << r.reason << " " << r.body_a << " " << r.body_b << " at theta " << robot.pouringAngle();
  }
  robot.commandPouring({});
  ASSERT_TRUE(robot.wait(settle).ok);
}

TEST(SimulatedRobot, TrajectoryRunsAndTimeAdvancesByItsDuration) {
  auto robot = makeRobot(setup().situation);
  EXPECT_EQ(robot->time(), 0.0);
  EXPECT_EQ(robot->dof(), 7);
  const Eigen::VectorXd start = robot->jointPositions();
  Eigen::VectorXd goal = start;
  goal[0] -= 0.3;  // swing away from the source, above the table
  goal[3] += 0.2;
  JointTrajectory t = line(start, goal, 1.37);
  t.times = {0.5, 1.87};  // times need not start at 0
  const MotionResult r = robot->executeTrajectory(t);
  ASSERT_TRUE(r.ok) << r.reason << " " << r.body_a << " " << r.body_b;
  EXPECT_NEAR(r.seconds, 1.37, 1e-12);
  EXPECT_NEAR(robot->time(), 1.37, 1e-9);
  EXPECT_TRUE(robot->jointPositions().isApprox(goal, 1e-12));
  PlannerContext context(setup().model);
  context.setSituation(setup().situation);
  EXPECT_TRUE(robot->toolPose().isApprox(context.toolPose(goal), 1e-12));
  EXPECT_FALSE(robot->truth().collided);
  // A second motion continues the clock.
  ASSERT_TRUE(robot->executeTrajectory(line(goal, start, 0.5)).ok);
  EXPECT_NEAR(robot->time(), 1.87, 1e-9);
  // Nothing poured while the source stands upright on the table.
  EXPECT_EQ(robot->truth().in_receiver, 0.0);
  EXPECT_EQ(robot->truth().spilled, 0.0);
  EXPECT_FALSE(robot->heldMaterialMass().has_value());
}

TEST(SimulatedRobot, TrajectoryIntoTheTableStopsAtTheLastFreeStateWithThePair) {
  auto robot = makeRobot(setup().situation);
  const Eigen::VectorXd start = robot->jointPositions();
  Eigen::VectorXd goal = start;
  goal[1] += 1.0;  // the shoulder pitches the arm forward and down through the table
  goal[0] -= 0.5;  // clear of the source
  const MotionResult r = robot->executeTrajectory(line(start, goal, 4.0));
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "collision");
  const bool table_first = r.body_a == "table";
  EXPECT_TRUE(table_first || r.body_b == "table") << r.body_a << " " << r.body_b;
  const std::string link = table_first ? r.body_b : r.body_a;
  EXPECT_GE(setup().model->robot().findLink(link), 0) << link;
  EXPECT_TRUE(robot->truth().collided);
  EXPECT_EQ(robot->truth().collision_a, r.body_a);
  EXPECT_EQ(robot->truth().collision_b, r.body_b);
  // Stopped part-way, at a state that is free; the clock ran until then.
  EXPECT_GT(r.seconds, 0.0);
  EXPECT_LT(r.seconds, 4.0);
  EXPECT_NEAR(robot->time(), r.seconds, 1e-9);
  const Eigen::VectorXd stop = robot->jointPositions();
  EXPECT_FALSE(stop.isApprox(goal, 1e-6));
  EXPECT_TRUE(stop.isApprox(line(start, goal, 4.0).positionAt(r.seconds), 1e-9));
  PlannerContext context(setup().model, 0.0);
  context.setSituation(robot->currentSituation());
  EXPECT_TRUE(context.stateValid(stop, robot->gripperOpening()));
  // Going on towards the table fails at once; backing away works.
  const MotionResult again = robot->executeTrajectory(line(stop, goal, 1.0));
  EXPECT_FALSE(again.ok);
  EXPECT_TRUE(robot->executeTrajectory(line(stop, start, 1.0)).ok);
}

TEST(SimulatedRobot, TrajectoryFromAnotherStateIsRefusedAndNothingMoves) {
  auto robot = makeRobot(setup().situation);
  const Eigen::VectorXd start = robot->jointPositions();
  Eigen::VectorXd off = start;
  off[2] += 2e-3;
  const MotionResult r = robot->executeTrajectory(line(off, start, 1.0));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "trajectory does not start at the current state");
  EXPECT_EQ(robot->time(), 0.0);
  EXPECT_EQ(robot->jointPositions(), start);
  // Within 1e-3 rad it runs.
  off[2] = start[2] + 5e-4;
  EXPECT_TRUE(robot->executeTrajectory(line(off, start, 0.2)).ok);
}

TEST(SimulatedRobot, ATrajectoryFasterThanAJointsVelocityLimitIsRefusedNamingTheJoint) {
  auto robot = makeRobot(setup().situation);
  const Eigen::VectorXd start = robot->jointPositions();
  Eigen::VectorXd fast = start;
  fast[1] -= 0.3;  // iiwa_joint_2 at 3 rad/s; its limit is 1.4835 rad/s
  const MotionResult r = robot->executeTrajectory(line(start, fast, 0.1));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("joint 'iiwa_joint_2'"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("velocity limit"), std::string::npos) << r.reason;
  EXPECT_EQ(robot->time(), 0.0);
  EXPECT_EQ(robot->jointPositions(), start);
  const MotionResult slow = robot->executeTrajectory(line(start, fast, 0.25));  // 1.2 rad/s
  EXPECT_TRUE(slow.ok) << slow.reason;
}

TEST(SimulatedRobot, ClosingInFreeSpaceHoldsNothing) {
  auto robot = makeRobot(setup().situation);
  const double open = robot->gripperOpening();
  EXPECT_NEAR(open, 0.10, 1e-12);
  const MotionResult r = robot->moveGripper(0.0);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(robot->holding());
  EXPECT_NEAR(robot->gripperOpening(), 0.0, 1e-12);
  // Duration |change| / gripper_speed.
  EXPECT_NEAR(r.seconds, open / robot->options().gripper_speed, 1e-9);
  EXPECT_NEAR(robot->time(), r.seconds, 1e-9);
}

TEST(SimulatedRobot, ClosingAroundTheGraspableCylinderHoldsTheSource) {
  auto robot = makeRobot(setup().situation);
  const Pose standing = robot->sourcePose();
  executeGrasp(*robot, true);
  ASSERT_TRUE(robot->holding());
  const double width = setup().situation.source.graspable->width;
  EXPECT_NEAR(robot->gripperOpening(), width, 1e-12);  // the fingers stop at the cylinder
  EXPECT_TRUE(robot->sourcePose().isApprox(standing, 1e-12));  // grasping does not move it
  const Situation held = robot->currentSituation();
  ASSERT_TRUE(held.source_in_tool.has_value());
  EXPECT_TRUE((robot->toolPose() * *held.source_in_tool).isApprox(standing, 1e-9));
  EXPECT_EQ(held.joints, robot->jointPositions());
  ASSERT_TRUE(robot->heldMaterialMass().has_value());
  EXPECT_NEAR(*robot->heldMaterialMass(), fillMass(), 0.005);
  // The source follows the tool: lift it 10 cm.
  Pose up = robot->toolPose();
  up.translation().z() += 0.10;
  const MotionResult lift = straightTo(*robot, up, 2.0);
  ASSERT_TRUE(lift.ok) << lift.reason << " " << lift.body_a << " " << lift.body_b;
  EXPECT_NEAR(robot->sourcePose().translation().z() - standing.translation().z(), 0.10, 2e-3);
  EXPECT_TRUE((robot->toolPose() * *held.source_in_tool).isApprox(robot->sourcePose(), 1e-9));
  EXPECT_FALSE(robot->truth().collided);
  // Closing further does nothing while holding.
  EXPECT_TRUE(robot->moveGripper(0.0).ok);
  EXPECT_NEAR(robot->gripperOpening(), width, 1e-12);
}

TEST(SimulatedRobot, GrippingWithForceHoldsTheSourceAndRecordsTheForce) {
  auto robot = makeRobot(setup().situation);
  const GraspPlan& plan = graspPlan();
  ASSERT_TRUE(robot->moveGripper(plan.approach_opening).ok);
  ASSERT_TRUE(moveTo(*robot, plan.pregrasp_pose, 3).ok);
  ASSERT_TRUE(straightTo(*robot, plan.grasp_pose, plan.approach.duration()).ok);
  const double before = robot->time();
  const MotionResult grip = robot->gripWithForce(15.0);
  ASSERT_TRUE(grip.ok) << grip.reason;
  EXPECT_TRUE(robot->holding());
  const double width = setup().situation.source.graspable->width;
  EXPECT_NEAR(robot->gripperOpening(), width, 1e-12);  // the fingers stop at the cylinder
  EXPECT_NEAR(grip.seconds, (plan.approach_opening - width) / robot->options().gripper_speed, 1e-9);
  EXPECT_NEAR(robot->time() - before, grip.seconds, 1e-9);
  EXPECT_DOUBLE_EQ(robot->truth().grip_force, 15.0);
  // Holding, a new force only changes the force.
  EXPECT_TRUE(robot->gripWithForce(25.0).ok);
  EXPECT_DOUBLE_EQ(robot->truth().grip_force, 25.0);
  EXPECT_NEAR(robot->gripperOpening(), width, 1e-12);
  // Opening releases it on the table, and the force with it.
  ASSERT_TRUE(robot->moveGripper(plan.approach_opening).ok);
  EXPECT_FALSE(robot->holding());
  EXPECT_DOUBLE_EQ(robot->truth().grip_force, 0.0);
}

TEST(SimulatedRobot, GrippingWithForceOnNothingClosesAndFails) {
  auto robot = makeRobot(setup().situation);
  const double open = robot->gripperOpening();
  const MotionResult r = robot->gripWithForce(10.0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "nothing between the fingers");
  EXPECT_FALSE(robot->holding());
  EXPECT_NEAR(robot->gripperOpening(), 0.0, 1e-12);
  EXPECT_NEAR(r.seconds, open / robot->options().gripper_speed, 1e-9);
  EXPECT_DOUBLE_EQ(robot->truth().grip_force, 0.0);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), 1e3}) {
    try {
      robot->gripWithForce(bad);
      FAIL() << "force " << bad << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "force");
    }
  }
  // The interface's default, for hands without force control: not ok, and misuse still throws.
  const MotionResult unsupported = robot->RobotInterface::gripWithForce(10.0);
  EXPECT_FALSE(unsupported.ok);
  EXPECT_EQ(unsupported.reason, "no gripper force control");
  EXPECT_THROW(robot->RobotInterface::gripWithForce(-1.0), InvalidArgument);
  EXPECT_TRUE(robot->tactileImages().empty());  // a parallel gripper without tactile matrices
}

/// The grip force [N] whose two friction contacts, 2 grip_friction F, just carry the weight of the
/// source holding `contents` [kg] (the grip model in the header comment).
double holdingForce(const SimulatedRobot& robot, double contents) {
  return (setup().situation.source.empty_mass + contents) * kGravity / (2.0 * robot.options().grip_friction);
}

/// True when `reason` is the simulator's slip failure.
bool isSlip(const std::string& reason) { return reason.rfind("source slipped from the grip: load ", 0) == 0; }

TEST(SimulatedRobot, AGripTooWeakForTheFilledSourceSlipsWhenLiftedAndFails) {
  auto robot = makeRobot(heldSituation());
  const double empty = holdingForce(*robot, 0.0);
  const double full = holdingForce(*robot, robot->truth().held);
  const double weak = 0.5 * (empty + full);
  ASSERT_GT(weak, empty);  // it would hold the empty cup: the contents count
  // Standing, the table carries the source: the weak grip is accepted.
  const MotionResult grip = robot->gripWithForce(weak);
  ASSERT_TRUE(grip.ok) << grip.reason;
  ASSERT_TRUE(robot->holding());
  Pose up = robot->toolPose();
  up.translation().z() += 0.10;
  const double before = robot->time();
  const MotionResult lift = straightTo(*robot, up, 2.0);
  EXPECT_FALSE(lift.ok);
  EXPECT_TRUE(isSlip(lift.reason)) << lift.reason;
  EXPECT_NE(lift.reason.find("exceeds the friction capacity"), std::string::npos) << lift.reason;
  EXPECT_LT(lift.seconds, 0.5);  // at lift-off, not at the top
  EXPECT_NEAR(robot->time() - before, lift.seconds, 1e-9);
  EXPECT_FALSE(robot->holding());
  EXPECT_FALSE(robot->heldMaterialMass().has_value());
  const SimulatedTruth truth = robot->truth();
  EXPECT_TRUE(truth.slipped);
  EXPECT_DOUBLE_EQ(truth.grip_force, 0.0);
  expectMassConserved(truth);
  // Dropped just above the table, it stands on the table top where it stood.
  const Pose dropped = robot->sourcePose();
  const Vec3 stood = setup().situation.source_pose.translation();
  EXPECT_LT((dropped.translation() - stood).head<2>().norm(), 1e-3);
  EXPECT_DOUBLE_EQ(dropped.translation().z(), stood.z());
  // The hand goes on up without it.
  const MotionResult on = straightTo(*robot, up, 2.0);
  EXPECT_TRUE(on.ok) << on.reason << " " << on.body_a << " " << on.body_b;
  EXPECT_TRUE(robot->sourcePose().isApprox(dropped, 1e-12));
}

TEST(SimulatedRobot, AGripComfortablyAboveTheWeightHoldsThroughLiftAndPour) {
  auto robot = makeRobot(heldSituation());
  const double firm = 2.0 * holdingForce(*robot, robot->truth().held);
  ASSERT_LE(firm, robot->options().max_grip_force);
  ASSERT_TRUE(robot->gripWithForce(firm).ok);
  // Lift 15 cm where it stood and tip it (as TiltingBesideTheReceiverSpills, by force).
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  const MotionResult lift = robot->wait(1.5);
  ASSERT_TRUE(lift.ok) << lift.reason;
  tiltAndHold(*robot, 0.5, 1.6, 5.0, 2.0);
  EXPECT_TRUE(robot->holding());
  const SimulatedTruth truth = robot->truth();
  EXPECT_FALSE(truth.slipped);
  EXPECT_DOUBLE_EQ(truth.grip_force, firm);
  EXPECT_GT(truth.spilled, 0.05);  // it poured while held
  expectMassConserved(truth);
}

TEST(SimulatedRobot, ALiftedSourceSlipsAtOnceWhenTheGripLoosens) {
  auto robot = makeRobot(heldSituation());  // a position grasp: the gripper's largest force
  Pose up = robot->toolPose();
  up.translation().z() += 0.05;
  ASSERT_TRUE(straightTo(*robot, up, 1.0).ok);
  ASSERT_TRUE(robot->wait(0.1).ok);  // at rest in the air
  const double full = holdingForce(*robot, robot->truth().held);
  ASSERT_TRUE(robot->gripWithForce(1.1 * full).ok);  // still carries the weight
  EXPECT_TRUE(robot->holding());
  const Pose in_air = robot->sourcePose();
  const double before = robot->time();
  const MotionResult loose = robot->gripWithForce(0.9 * full);
  EXPECT_FALSE(loose.ok);
  EXPECT_TRUE(isSlip(loose.reason)) << loose.reason;
  EXPECT_EQ(loose.seconds, 0.0);
  EXPECT_EQ(robot->time(), before);
  EXPECT_FALSE(robot->holding());
  EXPECT_TRUE(robot->truth().slipped);
  // Not on the table, it stays where it was let go (the kinematic simulator has no falling).
  EXPECT_TRUE(robot->sourcePose().isApprox(in_air, 1e-12));
}

TEST(SimulatedRobot, TheInertialLoadOfAnUpwardJerkCounts) {
  // Starting up at g * control_step within one step accelerates the source at about g, so the
  // load about doubles: a grip of 1.5 times the weight slips, one of 3 times holds.
  for (const double margin : {1.5, 3.0}) {
    auto robot = makeRobot(heldSituation());
    robot->setPouringEdge(pouringEdgeInTool());
    robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.05)});
    ASSERT_TRUE(robot->wait(0.5).ok);  // off the table by the position grasp
    robot->commandPouring({});
    ASSERT_TRUE(robot->wait(0.1).ok);  // at rest
    ASSERT_TRUE(robot->gripWithForce(margin * holdingForce(*robot, robot->truth().held)).ok);
    ASSERT_TRUE(robot->wait(0.2).ok);  // it carries the weight at rest
    const double dt = robot->options().control_step;
    robot->commandPouring({0.0, Vec3(0.0, 0.0, kGravity * dt)});
    const MotionResult jerk = robot->wait(0.2);
    if (margin < 2.0) {
      EXPECT_FALSE(jerk.ok) << "margin " << margin;
      EXPECT_TRUE(isSlip(jerk.reason)) << jerk.reason;
      EXPECT_NEAR(jerk.seconds, dt, 1e-12);  // at the first step of the jerk
      EXPECT_TRUE(robot->truth().slipped);
      // Without the source, velocity control has nothing to turn.
      EXPECT_EQ(robot->wait(0.1).reason, "not holding");
    } else {
      EXPECT_TRUE(jerk.ok) << "margin " << margin << ": " << jerk.reason;
      EXPECT_FALSE(robot->truth().slipped);
    }
  }
}

TEST(SimulatedRobot, ReleasingInTheAirIsNotSupportedAndOnTheTableStands) {
  auto robot = makeRobot(heldSituation());
  ASSERT_TRUE(robot->holding());
  const Pose on_table = robot->sourcePose();
  // Released where it stands: supported.
  const MotionResult put = robot->moveGripper(0.10);
  EXPECT_TRUE(put.ok) << put.reason;
  EXPECT_FALSE(robot->holding());
  EXPECT_LT((robot->sourcePose().translation() - on_table.translation()).norm(), 1e-3);
  EXPECT_NEAR(robot->sourcePose().translation().z(), 0.30, 1e-12);  // on the table top
  EXPECT_FALSE(robot->currentSituation().source_in_tool.has_value());

  // Lifted 5 cm and released: not supported, it stays where it was let go.
  auto lifted = makeRobot(heldSituation());
  Pose up = lifted->toolPose();
  up.translation().z() += 0.05;
  ASSERT_TRUE(straightTo(*lifted, up, 1.0).ok);
  const Pose in_air = lifted->sourcePose();
  const MotionResult drop = lifted->moveGripper(0.10);
  EXPECT_FALSE(drop.ok);
  EXPECT_EQ(drop.reason, "source not supported");
  EXPECT_FALSE(lifted->holding());
  EXPECT_TRUE(lifted->sourcePose().isApprox(in_air, 1e-9));
}

TEST(SimulatedRobot, StartsHoldingWhenTheSituationHoldsTheSource) {
  const Situation held = heldSituation();
  auto robot = makeRobot(held);
  EXPECT_TRUE(robot->holding());
  // Where the tool holds it: the planned grasp, up to the IK tolerance.
  EXPECT_LT((robot->sourcePose().translation() - setup().situation.source_pose.translation()).norm(), 1e-3);
  ASSERT_TRUE(robot->heldMaterialMass().has_value());
  EXPECT_NEAR(robot->truth().held, fillMass(), 1e-12);
}

TEST(SimulatedRobot, TiltingAtThePouringLocationPoursIntoTheReceiver) {
  const PourPlan& plan = pourPlan();
  ASSERT_TRUE(plan.ok()) << plan.report.message;
  auto robot = makeRobot(setup().situation);
  executeGrasp(*robot);
  ASSERT_TRUE(robot->holding());
  // Lift off the table (the planners do not start from a container resting on it), then plan.
  Pose up = robot->toolPose();
  up.translation().z() += 0.05;
  ASSERT_TRUE(straightTo(*robot, up, 1.0).ok);
  const MotionResult to_prepour = moveTo(*robot, plan.prepour_pose, 4);
  ASSERT_TRUE(to_prepour.ok) << to_prepour.reason << " " << to_prepour.body_a << " " << to_prepour.body_b;
  const MotionResult lower = straightTo(*robot, plan.pour_pose, plan.lowering.duration());
  ASSERT_TRUE(lower.ok) << lower.reason << " " << lower.body_a << " " << lower.body_b;
  // The edge is where the plan put it.
  robot->setPouringEdge(pouringEdgeInTool());
  EXPECT_LT((robot->edgePose().translation() - plan.pour_frame.translation()).norm(), 2e-3);
  EXPECT_EQ(robot->truth().in_receiver, 0.0);  // 45 deg does not pour a half-full cup of rice yet

  const double before = robot->pouredAmount();
  tiltAndHold(*robot, 0.3, 0.8, 10.0, 2.0);
  const SimulatedTruth truth = robot->truth();
  EXPECT_GT(truth.in_receiver, 0.03);
  EXPECT_GT(robot->pouredAmount(), before + 0.03);
  EXPECT_LT(truth.spilled, 0.1 * truth.in_receiver);
  EXPECT_NEAR(robot->pouredAmount(), truth.in_receiver, 5 * robot->flow().parameters().amount_noise);
  expectMassConserved(truth);
  EXPECT_FALSE(truth.collided);
  // theta is the rotation about the edge's x axis; the edge point stayed put.
  EXPECT_GE(robot->pouringAngle(), 0.8 - 1e-9);
  EXPECT_LT((robot->edgePose().translation() - plan.pour_frame.translation()).norm(), 3e-3);
  const Eigen::Matrix3d turned = plan.pour_frame.linear().transpose() * robot->edgePose().linear();
  EXPECT_NEAR(Eigen::AngleAxisd(turned).angle(), robot->pouringAngle(), 5e-3);
}

TEST(SimulatedRobot, TiltingBesideTheReceiverSpills) {
  auto robot = makeRobot(heldSituation());
  // Lift the cup 15 cm where it stood (far from the receiver), then tip it.
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  const MotionResult lift = robot->wait(1.5);
  ASSERT_TRUE(lift.ok) << lift.reason << " " << lift.body_a << " " << lift.body_b;
  EXPECT_NEAR(robot->sourcePose().translation().z() - setup().situation.source_pose.translation().z(), 0.15, 2e-3);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-12);
  tiltAndHold(*robot, 0.5, 1.6, 5.0, 2.0);
  const SimulatedTruth truth = robot->truth();
  EXPECT_GT(truth.spilled, 0.05);
  EXPECT_EQ(truth.in_receiver, 0.0);
  expectMassConserved(truth);
  // The observed flow into the receiver is noise only.
  EXPECT_LT(std::abs(robot->flowRate()), 5 * robot->flow().parameters().flow_noise);
}

/// Holds the prepared pour at the pouring location: grasp, lift, carry, lower; `options` given.
std::unique_ptr<SimulatedRobot> robotAtThePouringLocation(const Situation& situation, SimulatedRobotOptions options) {
  auto robot = std::make_unique<SimulatedRobot>(setup().model, situation, material(), fillMass(), options);
  executeGrasp(*robot);
  Pose up = robot->toolPose();
  up.translation().z() += 0.05;
  EXPECT_TRUE(straightTo(*robot, up, 1.0).ok);
  EXPECT_TRUE(moveTo(*robot, pourPlan().prepour_pose, 4).ok);
  EXPECT_TRUE(straightTo(*robot, pourPlan().pour_pose, pourPlan().lowering.duration()).ok);
  return robot;
}

TEST(SimulatedRobot, TheScaleLagsTheLandedMassAndReadsItsBias) {
  ASSERT_TRUE(pourPlan().ok()) << pourPlan().report.message;
  SimulatedRobotOptions lagging;
  lagging.seed = 1;
  lagging.scale_lag = 0.2;
  lagging.scale_bias = 0.02;
  auto robot = robotAtThePouringLocation(setup().situation, lagging);
  const double noise = 5 * robot->flow().parameters().amount_noise;
  EXPECT_NEAR(robot->pouredAmount(), 0.02, noise);  // nothing landed: the bias alone
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.3, Vec3::Zero()});
  double largest_lag = 0.0;
  while (robot->pouringAngle() < 1.2) {
    ASSERT_TRUE(robot->wait(0.02).ok);
    largest_lag = std::max(largest_lag, robot->truth().in_receiver + 0.02 - robot->pouredAmount());
  }
  robot->commandPouring({});
  // While it pours, the reading falls behind what landed by about flow x lag (rice at a few
  // tens of grams per second: several grams), far beyond the noise.
  EXPECT_GT(largest_lag, 0.002);
  // Held still long after the last grain, the reading settles on the landed mass plus the bias.
  robot->commandPouring({-0.3, Vec3::Zero()});
  while (robot->pouringAngle() > 0.1) ASSERT_TRUE(robot->wait(0.02).ok);
  robot->commandPouring({});
  ASSERT_TRUE(robot->wait(3.0).ok);
  EXPECT_GT(robot->truth().in_receiver, 0.01);
  EXPECT_NEAR(robot->pouredAmount(), robot->truth().in_receiver + 0.02, noise);
}

TEST(SimulatedRobot, AHandWithoutAMassSensorReportsNoHeldMass) {
  SimulatedRobotOptions options;
  options.held_mass_sensor = false;
  SimulatedRobot robot(setup().model, heldSituation(), material(), fillMass(), options);
  ASSERT_TRUE(robot.holding());
  EXPECT_FALSE(robot.heldMaterialMass().has_value());
  EXPECT_TRUE(makeRobot(heldSituation())->heldMaterialMass().has_value());
}

TEST(SimulatedRobot, AStreamWiderThanTheMouthSpillsMostOfIt) {
  ASSERT_TRUE(pourPlan().ok()) << pourPlan().report.message;
  // The receiver's mouth shrunk to a 2 mm pinhole at its centre: a stream at least 5 mm wide
  // lands there with at most its centre point (1 of 19), the rest is spilled.
  Situation pinhole = setup().situation;
  const Vec3 centre = pinhole.receiver.mouthCentre();
  pinhole.receiver.mouth.clear();
  for (int k = 0; k < 12; ++k)
    pinhole.receiver.mouth.push_back(centre + 0.001 * Vec3(std::cos(kPi * k / 6), std::sin(kPi * k / 6), 0.0));
  SimulatedRobotOptions options;
  options.seed = 1;
  auto robot = robotAtThePouringLocation(pinhole, options);
  tiltAndHold(*robot, 0.3, 1.2, 10.0, 2.0);
  const SimulatedTruth truth = robot->truth();
  ASSERT_GT(truth.spilled + truth.in_receiver, 0.02);
  EXPECT_LE(truth.in_receiver, (truth.spilled + truth.in_receiver) / 19.0 + 1e-9);
  expectMassConserved(truth);
}

/// A short deterministic episode: lift, tip, hold; returns the truth and a sensor trace.
std::pair<SimulatedTruth, std::vector<double>> episode(std::uint64_t seed) {
  auto robot = makeRobot(heldSituation(), seed);
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  EXPECT_TRUE(robot->wait(1.0).ok);
  robot->commandPouring({0.6, Vec3::Zero()});
  std::vector<double> trace;
  for (int i = 0; i < 30; ++i) {
    if (i == 26) robot->commandPouring({0.0, Vec3::Zero()});  // hold at 1.56 rad: the rice, past its repose, flows
    const MotionResult r = robot->wait(0.1);
    EXPECT_TRUE(r.ok) << r.reason << " " << r.body_a << " " << r.body_b;
    trace.push_back(robot->pouredAmount());
    trace.push_back(robot->flowRate());
    trace.push_back(*robot->heldMaterialMass());
    trace.push_back(robot->pouringAngle());
  }
  return {robot->truth(), trace};
}

TEST(SimulatedRobot, SameSeedGivesIdenticalTruthAndReadings) {
  const auto a = episode(11);
  const auto b = episode(11);
  EXPECT_EQ(a.first.in_receiver, b.first.in_receiver);
  EXPECT_EQ(a.first.spilled, b.first.spilled);
  EXPECT_EQ(a.first.held, b.first.held);
  EXPECT_EQ(a.first.in_flight, b.first.in_flight);
  EXPECT_GT(a.first.spilled + a.first.in_receiver + a.first.in_flight, 0.0);  // the episode does pour
  EXPECT_EQ(a.second, b.second);
  // Another seed draws other sensor noise.
  const auto c = episode(12);
  EXPECT_NE(a.second, c.second);
}

TEST(SimulatedRobot, SensorsDrawOncePerControlStep) {
  auto robot = makeRobot(setup().situation);
  ASSERT_TRUE(robot->wait(0.05).ok);  // ceil(0.05 / 0.02) = 3 control steps
  EXPECT_NEAR(robot->time(), 0.06, 1e-12);
  const double amount = robot->pouredAmount(), flow = robot->flowRate();
  EXPECT_EQ(robot->pouredAmount(), amount);
  EXPECT_EQ(robot->flowRate(), flow);
  EXPECT_LT(std::abs(amount), 5 * robot->flow().parameters().amount_noise);
  ASSERT_TRUE(robot->wait(1e-4).ok);  // at least one step
  EXPECT_NEAR(robot->time(), 0.08, 1e-12);
  EXPECT_NE(robot->pouredAmount(), amount);
  EXPECT_NE(robot->flowRate(), flow);
}

TEST(SimulatedRobot, VelocityControlWithoutTheSourceFails) {
  auto robot = makeRobot(setup().situation);
  EXPECT_THROW(robot->commandPouring({0.1, Vec3::Zero()}), std::logic_error);
  robot->setPouringEdge(Pose::Identity());
  ASSERT_TRUE(robot->wait(0.1).ok);  // a zero command just stands
  const Eigen::VectorXd q = robot->jointPositions();
  robot->commandPouring({0.1, Vec3::Zero()});
  const MotionResult r = robot->wait(0.5);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "not holding");
  EXPECT_EQ(robot->jointPositions(), q);
  EXPECT_EQ(robot->pouringAngle(), 0.0);
}

TEST(SimulatedRobot, TooFastACommandFailsWithIkAndTheRobotStaysThenContinues) {
  auto robot = makeRobot(heldSituation());
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  ASSERT_TRUE(robot->wait(1.0).ok);  // clear of the table
  const Eigen::VectorXd q = robot->jointPositions();
  const double theta = robot->pouringAngle();
  const double t = robot->time();
  robot->commandPouring({40.0, Vec3::Zero()});  // 0.8 rad per control step
  const MotionResult r = robot->wait(1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "ik");
  EXPECT_EQ(robot->jointPositions(), q);
  EXPECT_EQ(robot->pouringAngle(), theta);
  EXPECT_NEAR(robot->time(), t + robot->options().control_step, 1e-12);  // stopped after one step
  robot->commandPouring({0.2, Vec3::Zero()});
  EXPECT_TRUE(robot->wait(0.5).ok);
  EXPECT_NEAR(robot->pouringAngle(), theta + 0.1, 1e-9);
}

TEST(SimulatedRobot, PressingTheHeldSourceIntoTheTableStopsAtTheLastFreeState) {
  auto robot = makeRobot(heldSituation());
  robot->setPouringEdge(pouringEdgeInTool());
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  ASSERT_TRUE(robot->wait(0.5).ok);
  robot->commandPouring({0.0, Vec3(0.0, 0.0, -0.1)});
  const MotionResult r = robot->wait(2.0);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "collision");
  const bool source_first = r.body_a == "source";
  EXPECT_TRUE(source_first ? r.body_b == "table" : (r.body_a == "table" && r.body_b == "source"))
      << r.body_a << " " << r.body_b;
  EXPECT_TRUE(robot->truth().collided);
  // Back near the table top (the contact is deeper than resting, so at most a few mm in), free.
  EXPECT_NEAR(robot->sourcePose().translation().z(), 0.30, 0.005);
  EXPECT_LT(r.seconds, 0.6);
  PlannerContext context(setup().model, 0.0);
  context.setSituation(robot->currentSituation());
  context.allowSourceInHand(true);
  const ContactFilter resting{"source", {"table"}};
  EXPECT_TRUE(context.stateValid(robot->jointPositions(), robot->gripperOpening(), resting));
  // Lifting again works.
  robot->commandPouring({0.0, Vec3(0.0, 0.0, 0.1)});
  EXPECT_TRUE(robot->wait(0.2).ok);
}

/// Runs f and returns the InvalidArgument's message ("" when nothing was thrown).
template <typename F>
std::string misuse(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(SimulatedRobot, MisuseNamesTheArgument) {
  const Situation s = setup().situation;
  const auto has = [](const std::string& message, const std::string& name) {
    return message.find("'" + name + "'") != std::string::npos;
  };
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), -0.1); }), "fill_mass"));
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), 10.0); }), "fill_mass"));
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(nullptr, s, material(), 0.1); }), "model"));
  SimulatedRobotOptions bad;
  bad.control_step = 0.0;
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), 0.1, bad); }), "options.control_step"));
  SimulatedRobotOptions frictionless;
  frictionless.grip_friction = 0.0;
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), 0.1, frictionless); }),
                  "options.grip_friction"));
  SimulatedRobotOptions lag;
  lag.scale_lag = -0.2;
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), 0.1, lag); }), "options.scale_lag"));
  SimulatedRobotOptions bias;
  bias.scale_bias = std::nan("");
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, s, material(), 0.1, bias); }), "options.scale_bias"));
  Situation wrong = s;
  wrong.joints.resize(3);
  EXPECT_TRUE(has(misuse([&] { SimulatedRobot(setup().model, wrong, material(), 0.1); }), "situation.joints"));

  auto robot = makeRobot(s);
  EXPECT_TRUE(has(misuse([&] { robot->moveGripper(0.2); }), "opening"));
  EXPECT_TRUE(has(misuse([&] { robot->moveGripper(-0.01); }), "opening"));
  EXPECT_TRUE(has(misuse([&] { robot->wait(0.0); }), "seconds"));
  EXPECT_TRUE(has(misuse([&] { robot->wait(std::nan("")); }), "seconds"));
  JointTrajectory short_q = line(s.joints, s.joints, 1.0);
  short_q.positions[1].resize(6);
  EXPECT_TRUE(has(misuse([&] { robot->executeTrajectory(short_q); }), "trajectory.positions[1]"));
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_TRUE(has(misuse([&] { robot->setPouringEdge(nan_pose); }), "edge_in_tool"));
  robot->setPouringEdge(Pose::Identity());
  EXPECT_TRUE(has(misuse([&] { robot->commandPouring({std::nan(""), Vec3::Zero()}); }), "command.tilt_velocity"));
  // Misuse changed nothing.
  EXPECT_EQ(robot->time(), 0.0);
  EXPECT_EQ(robot->jointPositions(), s.joints);
}

}  // namespace
}  // namespace decant

namespace decant {
namespace {

// --- arms shipped without a hand, with the gripper the robot description generates ----------------

/// Plans the default scene's grasp for `scene_name` and runs it on a simulated robot: open, path to
/// the pre-grasp, straight approach, close. The generated fingers must close on the source.
void graspWithTheGeneratedGripper(const std::string& scene_name) {
  const SceneSetup scene(scene_name);
  ASSERT_TRUE(scene.model->robot().gripper && scene.model->robot().gripper->parametric) << scene_name;
  auto context = scene.context();
  GraspRequest grasp_request;
  grasp_request.stack.seed = 5;
  const GraspPlan grasp = planInContext<GraspPlanner>(*context, grasp_request);
  ASSERT_TRUE(grasp.ok()) << scene_name << ": " << grasp.report.message;

  SimulatedRobotOptions options;
  options.seed = 1;
  const MaterialModel material = scene.library.material(scene.scene.material);
  SimulatedRobot robot(scene.model, scene.situation, material, scene.scene.fill_mass, options);
  ASSERT_TRUE(robot.moveGripper(grasp.approach_opening).ok);

  PlannerContext path_context(scene.model);
  path_context.setSituation(robot.currentSituation());
  PathRequest path_request;
  path_request.target = grasp.pregrasp_pose;
  path_request.target_joints = grasp.approach_joints.front();  // where the planned approach starts
  path_request.gripper_opening = robot.gripperOpening();
  path_request.stack.seed = 3;
  const PathPlan path = planInContext<PathPlanner>(path_context, path_request);
  ASSERT_TRUE(path.ok()) << scene_name << ": " << path.report.message;
  const MotionResult to_pregrasp = robot.executeTrajectory(path.trajectory);
  ASSERT_TRUE(to_pregrasp.ok) << to_pregrasp.reason << " " << to_pregrasp.body_a << " " << to_pregrasp.body_b;
  // The path may end at another IK solution of the pre-grasp than the planned approach's: then
  // approach straight from where it ended (as straightTo does).
  MotionResult approach;
  if (robot.jointPositions().isApprox(grasp.approach.positions.front(), 1e-9)) {
    approach = robot.executeTrajectory(grasp.approach);
  } else {
    path_context.setSituation(robot.currentSituation());
    const IkResult ik = path_context.solveIk(grasp.grasp_pose, robot.jointPositions(), 7);
    ASSERT_TRUE(ik.ok()) << scene_name;
    approach = robot.executeTrajectory(line(robot.jointPositions(), ik.q, grasp.approach.duration()));
  }
  ASSERT_TRUE(approach.ok) << scene_name << ": " << approach.reason << " " << approach.body_a << " " << approach.body_b;
  const MotionResult close = robot.moveGripper(grasp.close_opening);
  ASSERT_TRUE(close.ok) << close.reason;
  EXPECT_TRUE(robot.holding()) << scene_name;
  EXPECT_NEAR(robot.gripperOpening(), scene.situation.source.graspable->width, 1e-12);
  EXPECT_FALSE(robot.truth().collided);
}

TEST(SimulatedRobotGeneratedGripper, Ur5eGraspsTheSource) { graspWithTheGeneratedGripper("ur5e_default"); }

TEST(SimulatedRobotGeneratedGripper, PandaGraspsTheSource) { graspWithTheGeneratedGripper("panda_default"); }

}  // namespace
}  // namespace decant
