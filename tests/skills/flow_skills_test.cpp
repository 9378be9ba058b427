// The flow-control skills of seed 001 Fig. 7 and their parts (flow monitor, onset controller)
// against the real simulated robot on the shipped iiwa14 scene: real IK, FCL world, flow model.

#include "decant/skills/flow_skills.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/skills/flow_monitor.hpp"
#include "decant/skills/onset_controller.hpp"
#include "flow_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

namespace decant {
namespace {

using testing::capacityMass;
using testing::inOrder;
using testing::makeRobot;
using testing::PourScene;
using testing::pourScene;
using testing::RecordingClock;
using testing::statesOf;

constexpr double kRiceFill = 0.15;  // the scene's fill of cup_wide (half full)
constexpr double kPeasFill = 0.20;  // jam bottles about half full of peas
// The tall jam bottles are poured from 0.14 m above the receiver's mouth: from the planner's
// default 0.03 m the arm's elbow meets the table before the bottle turns over.
constexpr double kJamRaise = 0.14;

const PourScene& cupScene() {
  const PourScene& s = pourScene("cup_wide");
  EXPECT_TRUE(s.ok) << s.message;
  return s;
}

std::shared_ptr<FlowSkillContext> makeContext(RobotInterface& robot, const PourScene& scene, const std::string& material,
                                              double fill, double target, double t_max, bool onset = false,
                                              OnlineParameterLearner* learner = nullptr) {
  FlowSkillSetup setup;
  setup.source_in_tool = scene.grasp.source_in_tool;
  setup.edge_in_source = scene.pour.source_edge;
  setup.capacity_mass = capacityMass(scene, material);
  setup.goal = {target, t_max};
  setup.landing_height = scene.at_pour.receiver_pose.translation().z();
  setup.known_fill = fill;
  if (onset)
    setup.onset = std::make_shared<OnsetController>(scene.at_pour.source, scene.library.material(material),
                                                    scene.pour.source_edge);
  setup.phi_learner = learner;
  return std::make_shared<FlowSkillContext>(robot, setup);
}

// ---- FlowMonitor -------------------------------------------------------------------------------

TEST(FlowMonitor, StandingStillSeesNoFlowAndNoflowinCountsFromReset) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 11);
  FlowMonitor monitor(*robot, capacityMass(scene, "rice"));
  robot->setPouringEdge(scene.grasp.source_in_tool * tippingFrame(scene.pour.source_edge));
  for (int i = 0; i < 150; ++i) {  // 3 s at the pouring location: 45 deg holds half a cup of rice
    ASSERT_TRUE(robot->wait(0.02).ok);
    EXPECT_FALSE(monitor.flow()) << "at " << robot->time() << " s, flow reading " << robot->flowRate();
    if (i == 93) {
      EXPECT_FALSE(monitor.noflowin(2.0));  // 1.88 s after reset
    }
  }
  EXPECT_TRUE(monitor.noflowin(2.0));
  EXPECT_TRUE(monitor.noflowin(2.9));
  EXPECT_FALSE(monitor.noflowin(2.0, robot->time() - 1.0));  // counted from a later start
  EXPECT_NEAR(monitor.poured(), 0.0, 5 * robot->flow().parameters().amount_noise);
  EXPECT_NEAR(monitor.elapsed(), 3.0, 1e-9);
}

TEST(FlowMonitor, SeesTheFlowOfATiltAtOnceAndScoresAsReference2) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 12);
  const double capacity = capacityMass(scene, "rice");
  FlowMonitor monitor(*robot, capacity);
  robot->setPouringEdge(scene.grasp.source_in_tool * tippingFrame(scene.pour.source_edge));
  robot->commandPouring({0.3, Vec3::Zero()});
  double first_inflow = -1.0, first_flow = -1.0;
  for (int i = 0; i < 250 && first_flow < 0.0; ++i) {
    ASSERT_TRUE(robot->wait(0.02).ok);
    if (first_inflow < 0.0 && robot->truth().in_receiver > 0.0) first_inflow = robot->time();
    if (monitor.flow()) first_flow = robot->time();
  }
  ASSERT_GT(first_inflow, 0.0) << "tilting at 0.3 rad/s must pour rice within 5 s";
  ASSERT_GT(first_flow, 0.0);
  EXPECT_GE(first_flow, first_inflow);           // nothing seen before the flow began
  EXPECT_LT(first_flow - first_inflow, 0.3);     // and the flow seen soon after its start
  EXPECT_LT(robot->truth().in_receiver, 0.003);  // while it was still small (3 g)
  EXPECT_NEAR(monitor.lastFlowTime(), first_flow, 1e-12);
  EXPECT_GT(monitor.observedFlow(), monitor.parameters().short_threshold);
  // REFERENCE §2: 100 * (amount / capacity mass) / time.
  EXPECT_NEAR(monitor.score(0.1 * capacity, 5.0), 2.0, 1e-12);
  EXPECT_EQ(monitor.score(0.1 * capacity, 0.0), 0.0);
}

TEST(FlowMonitor, MisuseNamesTheArgument) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 1);
  try {
    FlowMonitor monitor(*robot, 0.0);
    FAIL() << "a zero capacity must be refused";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "capacity_mass");
  }
  FlowMonitorParameters p;
  p.long_window = std::nan("");
  EXPECT_THROW(
      {
        try {
          FlowMonitor monitor(*robot, 1.0, p);
        } catch (const InvalidArgument& e) {
          EXPECT_EQ(e.argument(), "parameters.long_window");
          throw;
        }
      },
      InvalidArgument);
}

// ---- Vibration ------------------------------------------------------------------------------

TEST(Vibration, StrokesAreOneSidedAndEndAtRest) {
  Vibration v;
  v.stroke = 0.08;
  v.cycle = 0.4;
  v.period = 0.4;
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.005 * i;
    EXPECT_GE(v.displacement(t), 0.0);
    EXPECT_LE(v.displacement(t), 0.08 + 1e-12);
  }
  EXPECT_NEAR(v.displacement(0.2), 0.08, 1e-12);
  EXPECT_NEAR(v.displacement(0.4), 0.0, 1e-12);
  EXPECT_NEAR(v.displacement(1.2), 0.0, 1e-9);
  Vibration tap;
  tap.stroke = 0.006;
  tap.cycle = 0.1;
  tap.period = 0.5;
  EXPECT_NEAR(tap.displacement(0.05), 0.006, 1e-12);
  EXPECT_EQ(tap.displacement(0.3), 0.0);  // resting between impulses
  EXPECT_NEAR(tap.displacement(0.55), 0.006, 1e-9);
}

// ---- Tipping --------------------------------------------------------------------------------

TEST(Tipping, PoursTheTargetWithinToleranceThroughItsPhasesInOrder) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 21);
  const double target = 0.06;
  auto context = makeContext(*robot, scene, "rice", kRiceFill, target, 30.0);
  auto tipping = makeTipping(context);
  Trace trace;
  ASSERT_EQ(tipping->run(context->clock(), trace, 0.02, 60.0), MachineStatus::Ended)
      << tipping->failureReason();
  const std::vector<std::string> states = statesOf(trace, "tipping");
  EXPECT_TRUE(inOrder(states, {"to_init", "find_flow", "pour", "stop"})) << trace.toJson();
  EXPECT_EQ(states.front(), "to_init");
  EXPECT_EQ(states.back(), "stop");
  EXPECT_TRUE(context->targetWasReached());
  EXPECT_NEAR(robot->truth().in_receiver, target, 0.005);
  EXPECT_LT(robot->truth().spilled, 0.005);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);  // Stop turned back to theta = 0
  EXPECT_GT(context->maxTheta(), 0.1);
  EXPECT_FALSE(robot->truth().collided);
}

TEST(Tipping, StopsAtTmaxWhenTheTargetCannotBeReached) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 22);
  auto context = makeContext(*robot, scene, "rice", kRiceFill, 10.0 /* kg: more than it holds */, 4.0);
  auto tipping = makeTipping(context);
  Trace trace;
  ASSERT_EQ(tipping->run(context->clock(), trace, 0.02, 60.0), MachineStatus::Ended);
  EXPECT_FALSE(context->targetWasReached());
  EXPECT_TRUE(context->timeUp());
  const std::vector<TraceEntry> stops = trace.visits("tipping/stop");
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NEAR(stops[0].enter_time, 4.0, 0.021);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);
}

// ---- Shaking --------------------------------------------------------------------------------

TEST(ShakingA, ShakesAtItsTiltLimitAndPoursFromAJamBottleWithoutGoingBelowTheStart) {
  const PourScene& scene = pourScene("bottle_jam_b4", kJamRaise);
  ASSERT_TRUE(scene.ok) << scene.message;
  auto robot = makeRobot(scene, "peas", kPeasFill, 31);
  auto context = makeContext(*robot, scene, "peas", kPeasFill, 10.0, 20.0);
  auto shaking = makeShakingA(context);
  Trace trace;
  RecordingClock clock(context->clock(), *robot);
  ASSERT_EQ(shaking->run(clock, trace, 0.02, 60.0), MachineStatus::Ended) << shaking->failureReason();
  EXPECT_TRUE(inOrder(statesOf(trace, "shaking_a"), {"to_max", "shake"})) << trace.toJson();
  // To Max went as far as it could: upside down, or where the arm refused to tilt further.
  EXPECT_NEAR(context->maxTheta(), context->tiltLimit(), 2e-3);
  // Shaking broke the jam: peas left the bottle (where the stream lands is the simulator's); tipping
  // alone frees less than 1 g from these bottles before its patience ends it.
  EXPECT_GT(kPeasFill - robot->truth().held, 0.002) << "shaking A must free peas from the B4-like bottle";
  // Standalone, the jam detection noflowin(2) ends the shake and Stop turns back.
  EXPECT_TRUE(inOrder(statesOf(trace, "shaking_a"), {"to_max", "shake", "stop"})) << trace.toJson();
  EXPECT_GE(clock.lowestZ(), clock.startZ() - 2e-3);        // one-sided strokes
  EXPECT_GT(clock.highestZ(), clock.startZ() + 0.05);       // the 0.08 m stroke happened
  EXPECT_FALSE(robot->truth().collided);
}

TEST(ShakingA, StandaloneAPrematureStopGoesBackToToMaxUntilTheTargetIsIn) {
  // Coffee powder flows only while shaken: the onset controller's stop, made from the flow and the
  // turn back, comes far too early; checkStop() finds the settled reading short and the machine
  // goes back to To Max instead of ending with the target counted reached.
  const PourScene& scene = pourScene("jar_coffee");
  ASSERT_TRUE(scene.ok) << scene.message;
  const double fill = 0.07, target = 0.045;
  auto robot = makeRobot(scene, "coffee_powder", fill, 71);
  auto context = makeContext(*robot, scene, "coffee_powder", fill, target, 40.0, true);
  auto shaking = makeShakingA(context);
  Trace trace;
  ASSERT_EQ(shaking->run(context->clock(), trace, 0.02, 80.0), MachineStatus::Ended) << shaking->failureReason();
  EXPECT_TRUE(inOrder(statesOf(trace, "shaking_a"), {"to_max", "stop", "to_max", "stop"})) << trace.toJson();
  EXPECT_TRUE(context->targetWasReached());
  EXPECT_LT(context->leadScale(), 0.5);
  const double tolerance = FlowSkillParameters{}.resume_shortfall * capacityMass(scene, "coffee_powder");
  EXPECT_GE(robot->truth().in_receiver, target - tolerance - 0.002);
  EXPECT_EQ(context->checkStop(), StopCheck::Settled);  // decided once: no second answer
}

TEST(ShakingB, ShakesAtTheFlowAngleAndPoursFromTheHardJamBottle) {
  const PourScene& scene = pourScene("bottle_jam_b3", kJamRaise);
  ASSERT_TRUE(scene.ok) << scene.message;
  auto robot = makeRobot(scene, "peas", kPeasFill, 32);
  auto context = makeContext(*robot, scene, "peas", kPeasFill, 10.0, 20.0);
  auto shaking = makeShakingB(context);
  Trace trace;
  RecordingClock clock(context->clock(), *robot);
  ASSERT_EQ(shaking->run(clock, trace, 0.02, 60.0), MachineStatus::Ended) << shaking->failureReason();
  EXPECT_TRUE(inOrder(statesOf(trace, "shaking_b"), {"find_flow", "shake"})) << trace.toJson();
  EXPECT_GT(kPeasFill - robot->truth().held, 0.002) << "shaking B(pi/4) must free peas from the B3-like bottle";
  ASSERT_FALSE(context->phiReports().empty());
  for (const PhiReport& r : context->phiReports()) EXPECT_NEAR(r.phi, 0.25 * kPi, 1e-12);
  EXPECT_GE(clock.lowestZ(), clock.startZ() - 2e-3);
  EXPECT_FALSE(robot->truth().collided);
}

// ---- Tapping --------------------------------------------------------------------------------

TEST(Tapping, AlternatesTiltsAndTapsAndPoursASmallTargetWithOneArm) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 41);
  const double target = 0.03;
  auto context = makeContext(*robot, scene, "rice", kRiceFill, target, 40.0, true);
  auto tapping = makeTapping(context);
  Trace trace;
  RecordingClock clock(context->clock(), *robot);
  ASSERT_EQ(tapping->run(clock, trace, 0.02, 80.0), MachineStatus::Ended) << tapping->failureReason();
  const std::vector<std::string> states = statesOf(trace, "tapping");
  EXPECT_TRUE(inOrder(states, {"to_tap", "tilt", "tap", "tilt", "tap", "stop"})) << trace.toJson();
  EXPECT_TRUE(context->targetWasReached());
  EXPECT_NEAR(robot->truth().in_receiver, target, 0.012);
  EXPECT_GE(clock.lowestZ(), clock.startZ() - 2e-3);
  EXPECT_GT(clock.highestZ(), clock.startZ() + 0.003);  // the impulses moved the edge
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);
}

TEST(FlowSkills, UnknownSkillNameIsRefusedByName) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  auto robot = makeRobot(scene, "rice", kRiceFill, 1);
  auto context = makeContext(*robot, scene, "rice", kRiceFill, 0.05, 10.0);
  try {
    makeFlowSkill("juggling", context);
    FAIL() << "an unknown skill must be refused";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "name");
  }
  for (const std::string& name : flowSkillNames()) EXPECT_EQ(makeFlowSkill(name, context)->name(), name);
  FlowSkillSetup bad;
  bad.capacity_mass = 1.0;
  bad.fixed_phi = 2.0;
  try {
    FlowSkillContext c(*robot, bad);
    FAIL() << "phi outside [0, pi/2] must be refused";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "setup.fixed_phi");
  }
}

// ---- OnsetController ------------------------------------------------------------------------

TEST(OnsetController, PredictsTheInnerVolumeOnsetAndShapesFindFlow) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  const MaterialModel rice = scene.library.material("rice");
  OnsetParameters level;
  level.use_repose = false;  // a level surface: the inner-volume onset itself
  OnsetController onset(scene.at_pour.source, rice, scene.pour.source_edge, level);
  const Eigen::Matrix3d upright = scene.pour.source_pose.linear();
  onset.start(upright, std::nullopt);
  EXPECT_FALSE(onset.active());
  EXPECT_EQ(onset.findFlowVelocity(0.0, 0.3), 0.3);  // no held mass: plain tipping
  onset.start(upright, kRiceFill);
  ASSERT_TRUE(onset.active());
  const Vec3 axis = tippingFrame(scene.pour.source_edge).linear().col(0);
  const double expected = InnerVolume(scene.at_pour.source).onsetTilt(kRiceFill / rice.bulk_density, upright, axis);
  EXPECT_NEAR(onset.onset(), expected, 2e-3);
  EXPECT_GT(onset.onset(), 0.05);  // 45 deg holds half a cup: the flow starts further on
  // Grains stand at their angle of repose before they flow: later, by about atan(friction).
  OnsetController granular(scene.at_pour.source, rice, scene.pour.source_edge);
  granular.start(upright, kRiceFill);
  EXPECT_GT(granular.onset(), onset.onset() + 0.5 * std::atan(rice.friction));
  EXPECT_LT(granular.onset(), onset.onset() + 1.5 * std::atan(rice.friction));
  // Less material flows later; a full cup at once.
  EXPECT_GT(onset.onsetFor(0.5 * kRiceFill), onset.onset());
  EXPECT_LT(onset.onsetFor(2.0 * kRiceFill), onset.onset());
  // Fast up to onset - margin, slow through the band, fast again beyond it.
  const OnsetParameters& p = onset.parameters();
  EXPECT_EQ(onset.findFlowVelocity(onset.onset() - p.margin - 0.01, 0.3), 0.3);
  EXPECT_EQ(onset.findFlowVelocity(onset.onset(), 0.3), p.slow_velocity);
  EXPECT_EQ(onset.findFlowVelocity(onset.onset() + p.band + 0.01, 0.3), 0.3);
  // Lead time: free fall from the lip, the reading's lag, the back-rotation share.
  const double fall = 0.1;
  EXPECT_NEAR(onset.leadTime(onset.onset(), fall, 0.3), std::sqrt(2.0 * fall / kGravity) + p.command_delay, 1e-12);
  EXPECT_NEAR(onset.leadTime(onset.onset() + 0.3, fall, 0.3) - onset.leadTime(onset.onset(), fall, 0.3),
              p.back_rotation_share * 0.3 / 0.3, 1e-12);
}

TEST(OnsetController, UncertaintiesSlowDownFromTheEarliestOnsetTheyAllow) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  const MaterialModel rice = scene.library.material("rice");
  const Eigen::Matrix3d upright = scene.pour.source_pose.linear();
  OnsetController exact(scene.at_pour.source, rice, scene.pour.source_edge);
  exact.start(upright, kRiceFill);
  EXPECT_EQ(exact.earliestOnset(), exact.onset());  // no uncertainty: the onset itself
  OnsetParameters fuller;
  fuller.mass_uncertainty = 0.25;
  OnsetController by_mass(scene.at_pour.source, rice, scene.pour.source_edge, fuller);
  by_mass.start(upright, kRiceFill);
  EXPECT_EQ(by_mass.onset(), exact.onset());  // the prediction itself is unchanged
  EXPECT_NEAR(by_mass.earliestOnset(), exact.onsetFor(1.25 * kRiceFill), 2e-3);  // as for 25 % more
  EXPECT_LT(by_mass.earliestOnset(), exact.onset() - 0.01);
  OnsetParameters both = fuller;
  both.friction_uncertainty = 0.3;
  OnsetController by_both(scene.at_pour.source, rice, scene.pour.source_edge, both);
  by_both.start(upright, kRiceFill);
  EXPECT_LT(by_both.earliestOnset(), by_mass.earliestOnset() - 0.01);  // a lower angle of repose flows earlier still
  // The slow band starts margin before the earliest onset and still ends band past the onset.
  const double margin = both.margin;
  EXPECT_EQ(by_both.findFlowVelocity(by_both.earliestOnset() - margin + 0.005, 0.3), both.slow_velocity);
  EXPECT_EQ(exact.findFlowVelocity(by_both.earliestOnset() - margin + 0.005, 0.3), 0.3);
  EXPECT_EQ(by_both.findFlowVelocity(by_both.onset() + both.band + 0.01, 0.3), 0.3);
  OnsetParameters bad;
  bad.friction_uncertainty = 1.5;
  EXPECT_THROW(OnsetController(scene.at_pour.source, rice, scene.pour.source_edge, bad), InvalidArgument);
  bad = {};
  bad.mass_uncertainty = -0.1;
  EXPECT_THROW(OnsetController(scene.at_pour.source, rice, scene.pour.source_edge, bad), InvalidArgument);
}

TEST(OnsetController, MisuseNamesTheArgument) {
  const PourScene& scene = cupScene();
  ASSERT_TRUE(scene.ok);
  MaterialModel weightless = scene.library.material("rice");
  weightless.bulk_density = 0.0;
  try {
    OnsetController onset(scene.at_pour.source, weightless, scene.pour.source_edge);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "material");
  }
  ContainerModel hollowless = scene.at_pour.source;
  hollowless.inner = InnerGeometry{};
  try {
    OnsetController onset(hollowless, scene.library.material("rice"), scene.pour.source_edge);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "source");
  }
  OnsetParameters p;
  p.slow_velocity = 0.0;
  try {
    OnsetController onset(scene.at_pour.source, scene.library.material("rice"), scene.pour.source_edge, p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "parameters.slow_velocity");
  }
}

}  // namespace
}  // namespace decant
