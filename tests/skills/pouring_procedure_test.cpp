// The whole pouring procedure (seed 001 §5.3, Fig. 7) on the simulated robot: real planners, the
// real FCL world of the simulator, the real flow model and a real SQLite experience store.

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/skills/forwarding_robot.hpp"
#include "decant/skills/pouring_procedure.hpp"

#include "../planners/planner_test_util.hpp"
#include "decant/planners/tipping_check.hpp"
#include "decant/skills/onset_controller.hpp"
#include "flow_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace decant {
namespace {

using testing::SceneSetup;

/// A fresh SQLite store file under the test's temporary directory.
class TempStore {
public:
  explicit TempStore(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("decant_procedure_" + name + ".sqlite")) {
    std::filesystem::remove(path_);
    store_ = std::make_unique<SqliteExperienceStore>(path_.string());
  }
  ~TempStore() {
    store_.reset();
    std::filesystem::remove(path_);
  }
  SqliteExperienceStore& operator*() { return *store_; }
  SqliteExperienceStore* get() { return store_.get(); }

private:
  std::filesystem::path path_;
  std::unique_ptr<SqliteExperienceStore> store_;
};

/// One pour in the default iiwa14 scene (cup_wide with rice into the bowl).
struct Pour {
  SceneSetup setup{"iiwa14_default"};
  MaterialModel material = setup.library.material("rice");
  double fill = 0.15;
  double target = 0.05;

  PouringRequest request(ExperienceStore* store, std::uint64_t seed) const {
    PouringRequest r;
    r.target_amount = target;
    r.material = material;
    r.known_fill = fill;
    r.store = store;
    r.seed = seed;
    return r;
  }
  SimulatedRobotOptions options(std::uint64_t seed) const {
    SimulatedRobotOptions o;
    o.seed = seed;
    return o;
  }
};

/// Index of the first occurrence of `state` in the sequence at or after `from` (npos when absent).
std::size_t find(const std::vector<std::string>& sequence, const std::string& state, std::size_t from = 0) {
  for (std::size_t i = from; i < sequence.size(); ++i)
    if (sequence[i] == state) return i;
  return std::string::npos;
}

TEST(PouringProcedure, PoursTheTargetThroughEveryStageInOrder) {
  Pour pour;
  TempStore store("stages");
  SimulatedRobot robot(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(3));
  PlannerContext context(pour.setup.model);
  PouringProcedure procedure(robot, context, pour.setup.situation, pour.request(store.get(), 3));
  const PouringResult result = procedure.run();
  ASSERT_TRUE(result.success) << toString(result.failure) << " at " << result.failed_state << ": " << result.reason;
  EXPECT_EQ(result.failure, PouringFailure::None);
  EXPECT_TRUE(result.flow.target_reached);

  // Fig. 7 "Pouring": Preparation, Flow Ctrl, Post Proc, each stage in order.
  const std::vector<std::string> sequence = result.trace.stateSequence();
  std::size_t at = 0;
  for (const char* state : {"preparation", "plan_grasp", "pregrasp", "grasp", "plan_pour", "prepour", "flow_ctrl",
                            "post_proc", "postpour", "release", "postgrasp"}) {
    const std::size_t next = find(sequence, state, at);
    ASSERT_NE(next, std::string::npos) << "state " << state << " missing after position " << at;
    at = next;
  }
  // Planning states carry planner statistics; motions take robot time.
  const std::vector<TraceEntry> plans = result.trace.visits("plan_grasp");
  ASSERT_FALSE(plans.empty());
  EXPECT_GT(plans.front().evaluations, 0);
  EXPECT_GT(result.trace.visits("pregrasp").front().duration(), 0.0);
  EXPECT_GT(result.plan_ms, 0.0);

  // The material went where it should, nothing collided, and the source stands on the table again.
  const SimulatedTruth truth = robot.truth();
  EXPECT_FALSE(truth.collided) << truth.collision_a << "/" << truth.collision_b;
  EXPECT_GE(truth.in_receiver, 0.8 * pour.target);
  EXPECT_LE(truth.in_receiver, 1.6 * pour.target);
  EXPECT_LE(truth.spilled, 0.1 * pour.target);
  EXPECT_NEAR(truth.in_receiver + truth.spilled + truth.held + truth.in_flight, pour.fill, 1e-9);
  EXPECT_DOUBLE_EQ(truth.in_flight, 0.0);  // the pour ended long ago
  EXPECT_FALSE(robot.holding());
  EXPECT_NEAR(robot.sourcePose().translation().z(), pour.setup.situation.source_pose.translation().z(), 0.01);

  // Every plan of the finished pour is stored as an experience.
  EXPECT_GE((*store).count("grasp"), 1u);
  EXPECT_GE((*store).count("pour"), 1u);
  EXPECT_TRUE(result.poisoned.empty());
}

TEST(PouringProcedure, SameSeedSamePour) {
  const auto once = [](std::uint64_t seed) {
    Pour pour;
    SimulatedRobot robot(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(seed));
    PlannerContext context(pour.setup.model);
    PouringProcedure procedure(robot, context, pour.setup.situation, pour.request(nullptr, seed));
    const PouringResult result = procedure.run();
    return std::make_pair(result.trace.stateSequence(), robot.truth().in_receiver);
  };
  const auto a = once(11), b = once(11);
  EXPECT_EQ(a.first, b.first);
  EXPECT_DOUBLE_EQ(a.second, b.second);
}

TEST(PouringProcedure, ASourceOutOfReachFailsInGraspPlanning) {
  Pour pour;
  Situation far = pour.setup.situation;
  far.source_pose.translation().x() += 1.5;
  SimulatedRobot robot(pour.setup.model, far, pour.material, pour.fill, pour.options(5));
  PlannerContext context(pour.setup.model);
  PouringProcedure procedure(robot, context, far, pour.request(nullptr, 5));
  const PouringResult result = procedure.run();
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, PouringFailure::Planning);
  EXPECT_EQ(result.failed_state, "pouring/preparation/plan_grasp");
  EXPECT_NE(result.reason.find("grasp planning"), std::string::npos) << result.reason;
  EXPECT_DOUBLE_EQ(robot.truth().in_receiver, 0.0);
}

TEST(PouringProcedure, AnUnseenObstacleFailsThePreGraspAndPoisonsTheGrasp) {
  // The simulated world has a wall between the robot and the source that the planner's perception
  // lacks: every pre-grasp motion hits it, each failure poisons the grasp (REFERENCE §1 rules) and
  // sends the procedure back to grasp planning, until the attempts run out.
  Pour pour;
  TempStore store("unseen");
  Situation world = pour.setup.situation;
  SceneObject wall;
  wall.name = "unseen_wall";
  const Vec3 source = world.source_pose.translation();
  const Vec3 base = world.base_pose.translation();
  Vec3 towards = source - base;
  towards.z() = 0.0;
  towards.normalize();
  wall.pose = Pose::Identity();
  wall.pose.translation() = source - 0.12 * towards + Vec3(0, 0, 0.25);
  wall.pose.linear() = Eigen::AngleAxisd(std::atan2(towards.y(), towards.x()), Vec3::UnitZ()).toRotationMatrix();
  wall.shapes = {{"slab", Shape::box(0.01, 0.5, 0.5)}};
  world.obstacles.push_back(wall);
  SimulatedRobot robot(pour.setup.model, world, pour.material, pour.fill, pour.options(7));
  PlannerContext context(pour.setup.model);
  PouringParameters parameters;
  parameters.max_attempts = 2;
  PouringProcedure procedure(robot, context, pour.setup.situation, pour.request(store.get(), 7), parameters);
  const PouringResult result = procedure.run();
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, PouringFailure::Execution);
  EXPECT_TRUE(robot.truth().collided);
  const long grasp_poisoned = std::count(result.poisoned.begin(), result.poisoned.end(), std::string("grasp"));
  EXPECT_EQ(grasp_poisoned, 2);
  EXPECT_EQ((*store).poisonExamples("grasp").size(), 2u);
  EXPECT_EQ(result.trace.visits("plan_grasp").size(), 2u);
  EXPECT_EQ(result.failed_state, "pouring/preparation/pregrasp");
}

TEST(PouringProcedure, AnOffCentreMouthOnTheWrongSideIsReGraspedAndPoured) {
  // A soda can's opening on the wrong side of the gripper: the pouring location is infeasible, the
  // can is put down turned by theta_put and grasped again (seed 001 §7.2.4). Here the can pours
  // over the outer rim of its opening only (the pouring location's source window keeps the edge on
  // the side away from the can's axis), so some yaws leave no grasp with the mouth on the pouring
  // side; the test looks for one among fixed yaws.
  Pour pour;
  pour.material = pour.setup.library.material("water");
  pour.fill = 0.15;
  pour.target = 0.04;
  bool regrasped = false;
  for (int k = 0; k < 8 && !regrasped; ++k) {
    Situation s = pour.setup.situation;
    s.source = pour.setup.library.container("can_soda");
    s.source_pose.linear() = Eigen::AngleAxisd(0.25 * M_PI * k, Vec3::UnitZ()).toRotationMatrix();
    SimulatedRobot robot(pour.setup.model, s, pour.material, pour.fill, pour.options(20 + k));
    PlannerContext context(pour.setup.model);
    PouringParameters parameters;
    parameters.pour.source_window = Eigen::Vector2d(-0.5, 0.5);
    PouringProcedure procedure(robot, context, s, pour.request(nullptr, 20 + k), parameters);
    const PouringResult result = procedure.run();
    std::cout << "can_soda yaw " << k << ": " << (result.success ? "success" : toString(result.failure)) << " "
              << result.failed_state << " " << result.reason << ", regrasps " << result.regrasps << '\n';
    if (result.regrasps == 0) continue;
    regrasped = true;
    EXPECT_TRUE(result.success) << toString(result.failure) << " at " << result.failed_state << ": " << result.reason;
    const std::vector<std::string> sequence = result.trace.stateSequence();
    const std::size_t first_pour = find(sequence, "plan_pour");
    const std::size_t regrasp = find(sequence, "regrasp", first_pour);
    ASSERT_NE(regrasp, std::string::npos);
    EXPECT_NE(find(sequence, "plan_grasp", regrasp), std::string::npos);
    EXPECT_NE(find(sequence, "flow_ctrl", regrasp), std::string::npos);
  }
  EXPECT_TRUE(regrasped) << "no yaw of the soda can needed a re-grasp";
}

TEST(PouringProcedure, ATallSourceOverAFlatReceiverRisesInsteadOfReGrasping) {
  // A 25 cm bottle tipped to its initial pouring angle with its lip 3 cm above a slice of bread
  // reaches below the table: no location at the lowest height is free. Higher locations are, so the
  // procedure rises to them; a re-grasp (a turn about the vertical) could not help.
  Pour pour;
  pour.material = pour.setup.library.material("rice");
  pour.fill = 0.2;
  pour.target = 0.02;
  Situation s = pour.setup.situation;
  s.source = pour.setup.library.container("bottle_tall");
  s.receiver = pour.setup.library.container("receiver_bread");
  SimulatedRobot robot(pour.setup.model, s, pour.material, pour.fill, pour.options(5));
  PlannerContext context(pour.setup.model);
  PouringRequest request = pour.request(nullptr, 5);
  request.spreading = true;
  PouringProcedure procedure(robot, context, s, request);
  const PouringResult result = procedure.run();
  EXPECT_NE(result.failure, PouringFailure::Planning) << result.failed_state << ": " << result.reason;
  EXPECT_EQ(result.regrasps, 0);
  const std::vector<std::string> sequence = result.trace.stateSequence();
  EXPECT_NE(find(sequence, "prepour"), std::string::npos);
}

TEST(PouringProcedure, AForceGripHoldsTheSourceWithThatForceThroughThePour) {
  // A force-controlled hand: the grasp closes through gripWithForce, not to the planned opening.
  Pour pour;
  SimulatedRobot robot(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(3));
  PlannerContext context(pour.setup.model);
  PouringParameters parameters;
  parameters.grip_force = 20.0;
  PouringRequest request = pour.request(nullptr, 3);
  std::vector<std::pair<std::string, double>> forces;  // state -> grip force as it ended
  request.on_state = [&](const TraceEntry& e) { forces.emplace_back(e.state, robot.truth().grip_force); };
  PouringProcedure procedure(robot, context, pour.setup.situation, request, parameters);
  const PouringResult result = procedure.run();
  ASSERT_TRUE(result.success) << toString(result.failure) << " at " << result.failed_state << ": " << result.reason;
  bool saw_flow = false;
  for (const auto& [state, force] : forces) {
    if (state == "grasp" || state == "prepour" || state == "flow_ctrl") {
      EXPECT_DOUBLE_EQ(force, 20.0) << state;
    }
    saw_flow = saw_flow || state == "flow_ctrl";
  }
  EXPECT_TRUE(saw_flow);
  EXPECT_DOUBLE_EQ(robot.truth().grip_force, 0.0);  // released at the end
  parameters.grip_force = -1.0;
  try {
    PouringProcedure bad(robot, context, pour.setup.situation, pour.request(nullptr, 3), parameters);
    FAIL() << "a negative grip force was accepted";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), "parameters.grip_force");
  }
}

/// A robot that stops the 10th wait of a pour with its own reason (an arm's fault, a lost grip).
class StopsWhilePouring : public ForwardingRobot {
public:
  using ForwardingRobot::ForwardingRobot;
  void commandPouring(const PouringCommand& command) override {
    pouring_ = true;
    ForwardingRobot::commandPouring(command);
  }
  MotionResult wait(double seconds) override {
    if (pouring_ && ++waits_ == 10) {
      MotionResult stopped;
      stopped.ok = false;
      stopped.reason = "the arm's drive faulted";
      return stopped;
    }
    return ForwardingRobot::wait(seconds);
  }

private:
  bool pouring_ = false;
  int waits_ = 0;
};

TEST(PouringProcedure, ARobotThatStopsWhilePouringSaysWhy) {
  Pour pour;
  TempStore store("stopped");
  SimulatedRobot simulated(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(3));
  StopsWhilePouring robot(simulated);
  PlannerContext context(pour.setup.model);
  PouringProcedure procedure(robot, context, pour.setup.situation, pour.request(store.get(), 3));
  const PouringResult result = procedure.run();
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.failed_state.find("flow_ctrl"), std::string::npos) << result.failed_state;
  EXPECT_EQ(result.reason.rfind("robot stopped: ", 0), 0u) << result.reason;
  EXPECT_NE(result.reason.find("the arm's drive faulted"), std::string::npos) << result.reason;
}

TEST(PouringProcedure, ASourceThatSlipsFromTheGripFailsThePourAtOnceAndPoisonsNothing) {
  // Half the force whose friction (2 mu F) carries the filled cup: it slips as the lift leaves the table.
  Pour pour;
  TempStore store("slip");
  SimulatedRobot robot(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(3));
  PlannerContext context(pour.setup.model);
  PouringParameters parameters;
  const double weight = (pour.setup.situation.source.empty_mass + pour.fill) * kGravity;
  parameters.grip_force = 0.5 * weight / (2.0 * robot.options().grip_friction);
  std::vector<std::string> sequence;
  PouringRequest request = pour.request(store.get(), 3);
  request.on_state = [&](const TraceEntry& e) { sequence.push_back(e.state); };
  PouringProcedure procedure(robot, context, pour.setup.situation, request, parameters);
  const PouringResult result = procedure.run();
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, PouringFailure::Execution);
  EXPECT_EQ(result.failed_state, "pouring/preparation/grasp");
  EXPECT_EQ(result.reason.rfind("lift: ", 0), 0u) << result.reason;
  EXPECT_NE(result.reason.find("source slipped from the grip"), std::string::npos) << result.reason;
  EXPECT_TRUE(robot.truth().slipped);
  EXPECT_FALSE(robot.holding());
  EXPECT_EQ(robot.truth().in_receiver, 0.0);
  // One grasp, no retry; the grip lost the source, so no plan is blamed.
  EXPECT_EQ(std::count(sequence.begin(), sequence.end(), std::string("grasp")), 1);
  EXPECT_EQ(find(sequence, "plan_pour"), std::string::npos);
  EXPECT_TRUE(result.poisoned.empty());
  EXPECT_EQ((*store).count("grasp"), 0u);
}

TEST(PouringProcedure, TheNeededTiltIsTurnedOverForAJamElseTheOnsetLeftPlusTheMargin) {
  const PouringParameters p;
  const testing::PourScene& cup = testing::pourScene("cup_wide");
  const testing::PourScene& bottle = testing::pourScene("bottle_jam_b3", 0.14);
  ASSERT_TRUE(cup.ok && bottle.ok) << cup.message << bottle.message;
  const MaterialModel rice = cup.library.material("rice"), peas = cup.library.material("peas"),
                      water = cup.library.material("water");
  EXPECT_TRUE(mayJam(bottle.at_pour.source, peas, p.jam_ratio));
  EXPECT_FALSE(mayJam(bottle.at_pour.source, water, p.jam_ratio));
  EXPECT_FALSE(mayJam(cup.at_pour.source, rice, p.jam_ratio));
  EXPECT_DOUBLE_EQ(neededPourTilt(bottle.at_pour.source, peas, bottle.pour, 0.15, 0.05, p), turnOverTilt(bottle.pour));
  // Rice from the wide cup: where 0.15 - 0.06 kg still held starts to flow, plus the margin.
  OnsetController onset(cup.at_pour.source, rice, cup.pour.source_edge, p.flow.onset);
  onset.start(cup.pour.source_pose.linear(), 0.15);
  const double needed = neededPourTilt(cup.at_pour.source, rice, cup.pour, 0.15, 0.06, p);
  EXPECT_DOUBLE_EQ(needed, onset.onsetFor(0.09) + p.tilt_margin);
  EXPECT_LT(needed, turnOverTilt(cup.pour));
  // Pouring more needs more tilt; pouring everything may need it turned over.
  EXPECT_GT(neededPourTilt(cup.at_pour.source, rice, cup.pour, 0.15, 0.12, p), needed);
  EXPECT_DOUBLE_EQ(neededPourTilt(cup.at_pour.source, rice, cup.pour, 0.15, 0.15, p), turnOverTilt(cup.pour));
  EXPECT_THROW(neededPourTilt(cup.at_pour.source, rice, cup.pour, -0.1, 0.06, p), InvalidArgument);
}

TEST(PouringProcedure, MisuseNamesTheField) {
  Pour pour;
  SimulatedRobot robot(pour.setup.model, pour.setup.situation, pour.material, pour.fill, pour.options(1));
  PlannerContext context(pour.setup.model);
  const auto expectInvalid = [&](PouringRequest request, const Situation& situation, const std::string& field) {
    try {
      PouringProcedure procedure(robot, context, situation, request);
      FAIL() << "expected InvalidArgument for " << field;
    } catch (const InvalidArgument& error) {
      EXPECT_EQ(error.argument(), field);
    }
  };
  PouringRequest r = pour.request(nullptr, 1);
  r.target_amount = 0.0;
  expectInvalid(r, pour.setup.situation, "request.target_amount");
  r = pour.request(nullptr, 1);
  r.max_flow_duration = -1.0;
  expectInvalid(r, pour.setup.situation, "request.max_flow_duration");
  r = pour.request(nullptr, 1);
  r.known_fill = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(r, pour.setup.situation, "request.known_fill");
  Situation held = pour.setup.situation;
  held.source_in_tool = Pose::Identity();
  expectInvalid(pour.request(nullptr, 1), held, "situation.source_in_tool");
  EXPECT_STREQ(toString(PouringFailure::FlowControl), "flow_control");
}

}  // namespace
}  // namespace decant
