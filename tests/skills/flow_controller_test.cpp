// The general flow controller "Flow Ctrl" (seed 001 §5.2.4, Fig. 7) against the real simulated
// robot on the shipped iiwa14 scene: selection and learning, the Common stop, head-height
// control, spreading, failures, determinism, and the onset controller against plain tipping.

#include "decant/skills/flow_controller.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "flow_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numeric>
#include <string>

namespace decant {
namespace {

using testing::capacityMass;
using testing::flowRequest;
using testing::inOrder;
using testing::makeRobot;
using testing::PourScene;
using testing::pourScene;
using testing::RecordingClock;
using testing::statesOf;

constexpr double kRiceFill = 0.15;
constexpr double kPeasFill = 0.20;
// The tall jam bottles are poured from 0.14 m above the receiver's mouth: from the planner's
// default 0.03 m the arm's elbow meets the table before the bottle turns over.
constexpr double kJamRaise = 0.14;

const PourScene& scene(const std::string& container) {
  const PourScene& s = pourScene(container, container.rfind("bottle_jam", 0) == 0 ? kJamRaise : 0.03);
  EXPECT_TRUE(s.ok) << container << ": " << s.message;
  return s;
}

TEST(FlowController, PoursTheTargetWithTippingAndEndsBackAtZero) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "rice", kRiceFill, 51);
  const double target = 0.06;
  FlowController controller(*robot, flowRequest(s, "rice", kRiceFill, target, 30.0));
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  ASSERT_EQ(r.status, MachineStatus::Ended) << r.failure;
  EXPECT_TRUE(r.target_reached);
  EXPECT_NEAR(r.poured, target, 0.005);
  EXPECT_NEAR(robot->truth().in_receiver, target, 0.005);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);
  EXPECT_GE(r.selections, 1);
  EXPECT_EQ(r.skills_used.front(), "tipping");  // initial means 1.0 / 0.5 / 0.5 (REFERENCE §2)
  EXPECT_TRUE(inOrder(statesOf(trace, "flow_ctrl"), {"start", "select", "tipping", "stop"})) << trace.toJson();
  EXPECT_EQ(trace.visits("flow_ctrl/stop").size(), 1u) << "the stop on the target was not premature";
  EXPECT_EQ(controller.context().leadScale(), 1.0);
  EXPECT_FALSE(trace.visits("flow_ctrl/headctrl/control").empty());  // the parallel thread ran
  ASSERT_TRUE(r.predicted_onset.has_value());
  EXPECT_GT(r.max_theta, *r.predicted_onset - 0.05);
  EXPECT_GT(r.duration, 1.0);
  // The last run is credited: tipping learnt a positive score.
  ASSERT_EQ(r.skill_scores.size(), r.skills_used.size());
  EXPECT_GT(r.skill_scores.back(), 0.0);
  EXPECT_GE(controller.selector().updateCounts()[0], 1);
}

TEST(FlowController, PatienceEndsAJammedTippingBackToSelect) {
  const PourScene& s = scene("bottle_jam_b3");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "peas", kPeasFill, 52);
  FlowControlRequest request = flowRequest(s, "peas", kPeasFill, 0.1, 30.0);
  request.skills = {"tipping"};
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  EXPECT_EQ(r.status, MachineStatus::TimedOut);
  EXPECT_FALSE(r.target_reached);
  // Each tipping run ended by its noflowin(5) patience ([END]) and went back to the selection.
  const std::vector<TraceEntry> runs = trace.visits("flow_ctrl/tipping");
  ASSERT_GE(runs.size(), 2u) << trace.toJson();
  EXPECT_EQ(runs.front().outcome, "select");
  EXPECT_GE(runs.front().duration(), 5.0);
  const std::vector<std::string> sequence = statesOf(trace, "flow_ctrl");
  EXPECT_TRUE(inOrder(sequence, {"start", "select", "tipping", "select", "tipping", "stop"})) << trace.toJson();
  // The patience fired in find_flow or pour with no flow for 5 s.
  bool patience = false;
  for (const TraceEntry& e : trace.entries())
    if (e.machine == "flow_ctrl/tipping" && (e.state == "find_flow" || e.state == "pour") && e.outcome == kEndState)
      patience = true;
  EXPECT_TRUE(patience) << trace.toJson();
}

TEST(FlowController, SkillSelectionSwitchesAwayFromAJammedTipping) {
  const PourScene& s = scene("bottle_jam_b3");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "peas", kPeasFill, 53);
  SkillSelector selector = SkillSelector::flowControl();
  FlowControlRequest request = flowRequest(s, "peas", kPeasFill, 0.1, 40.0);
  request.selector = &selector;
  request.seed = 3;
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  ASSERT_GE(r.skills_used.size(), 2u) << trace.toJson();
  EXPECT_EQ(r.skills_used.front(), "tipping");
  EXPECT_NE(std::find_if(r.skills_used.begin() + 1, r.skills_used.end(), [](const std::string& k) { return k != "tipping"; }),
            r.skills_used.end())
      << "after tipping jammed, shaking was never tried";
  EXPECT_LT(selector.means()[selector.indexOf("tipping")], 1.0);  // the jammed run scored ~0
  EXPECT_GT(r.poured, 0.0);
}

TEST(FlowController, ShakingBReportsEveryBoutToThePhiLearner) {
  const PourScene& s = scene("bottle_jam_b3");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "peas", kPeasFill, 54);
  OnlineParameterLearner learner = OnlineParameterLearner::shakingAxis(7);
  FlowControlRequest request = flowRequest(s, "peas", kPeasFill, 0.1, 25.0);
  request.skills = {"shaking_b"};
  request.phi_learner = &learner;
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  ASSERT_GE(r.phi_reports.size(), 3u) << trace.toJson();
  EXPECT_GE(learner.trials(), static_cast<long>(r.phi_reports.size()));
  for (const PhiReport& p : r.phi_reports) {
    EXPECT_GE(p.phi, 0.0);
    EXPECT_LE(p.phi, 0.5 * kPi);
    EXPECT_GE(p.seconds, 0.5);
  }
  // Different individuals were tried (CMA-ES samples around pi/4 with std 1.0).
  EXPECT_GT(std::abs(r.phi_reports[0].phi - r.phi_reports[1].phi), 1e-6);
  EXPECT_GT(learner.bestScore(), -std::numeric_limits<double>::infinity());
}

TEST(FlowController, CommonStopEndsAtTmaxWithTheBackRotation) {
  const PourScene& s = scene("bottle_jam_b3");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "peas", kPeasFill, 55);
  FlowController controller(*robot, flowRequest(s, "peas", kPeasFill, 0.1, 6.0));
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  EXPECT_EQ(r.status, MachineStatus::TimedOut);
  EXPECT_FALSE(r.target_reached);
  const std::vector<TraceEntry> stops = trace.visits("flow_ctrl/stop");
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_NEAR(stops[0].enter_time - trace.visits("flow_ctrl/start").front().enter_time, 6.0, 0.021);
  EXPECT_EQ(stops[0].outcome, "t_max");
  EXPECT_LE(r.duration, 6.0 + r.max_theta / (0.1 * kPi) + 0.5);
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);
}

TEST(FlowController, ACollisionEndsFlowControlAsFailed) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  // A box where the empty cup's base swings to at theta = 0.9 rad about the edge.
  const Pose edge = s.pour.source_pose * tippingFrame(s.pour.source_edge);
  const Vec3 base = s.pour.source_pose.translation();
  const Vec3 swung = edge.translation() + Eigen::AngleAxisd(0.9, edge.linear().col(0)) * (base - edge.translation());
  SceneObject box;
  box.name = "box";
  box.pose = Pose::Identity();
  box.pose.translation() = swung;
  CollisionShape cube;
  cube.name = "cube";
  cube.shape = Shape::box(0.04, 0.04, 0.04);
  box.shapes.push_back(cube);
  auto robot = makeRobot(s, "rice", 0.0, 56, {box});
  FlowControlRequest request = flowRequest(s, "rice", 0.0, 0.05, 20.0);
  request.skills = {"tipping"};
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  EXPECT_EQ(r.status, MachineStatus::Failed);
  EXPECT_NE(r.failure.find("collision"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("box"), std::string::npos) << r.failure;
  EXPECT_TRUE(robot->truth().collided);
  EXPECT_LT(r.max_theta, 0.9);
  bool failed_entry = false;
  for (const TraceEntry& e : trace.entries()) failed_entry = failed_entry || e.failed;
  EXPECT_TRUE(failed_entry);
}

TEST(FlowController, ArmRefusalsBecomeTheTiltLimitAndFlowControlCarriesOn) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  // An arm whose velocity control refuses joint steps above 1 mrad ("ik"): it cannot tilt at 0.1 pi rad/s.
  auto robot = makeRobot(s, "rice", kRiceFill, 60, {}, 0.001);
  FlowControlRequest request = flowRequest(s, "rice", kRiceFill, 0.05, 7.0);
  request.skills = {"tipping"};
  request.use_onset = false;  // full speed from the start
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  EXPECT_EQ(r.status, MachineStatus::TimedOut) << r.failure;  // not failed: the limit is remembered
  EXPECT_TRUE(r.tilt_limited);
  EXPECT_LT(r.tilt_limit, 0.05);
  EXPECT_LE(r.max_theta, r.tilt_limit + 1e-9);
  EXPECT_GT(r.refusals, 0);
  // At its limit with no flow, tipping's patience returned to the selection at least once.
  EXPECT_GE(trace.visits("flow_ctrl/tipping").size(), 2u) << trace.toJson();
  EXPECT_NEAR(robot->pouringAngle(), 0.0, 1e-3);
}

TEST(FlowController, HeadControlMovesTheEdgeToItsTargetAtItsSpeedLimit) {
  const PourScene& s = scene("bottle_jam_b3");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "peas", kPeasFill, 57);
  FlowControlRequest request = flowRequest(s, "peas", kPeasFill, 0.1, 4.0);
  request.skills = {"tipping"};
  const double start = robot->toolPose().translation().z();  // the edge moves with the tool
  const Pose edge0 = robot->toolPose() * s.grasp.source_in_tool * tippingFrame(s.pour.source_edge);
  request.head_target_height = edge0.translation().z() + 0.03;
  FlowController controller(*robot, request);
  Trace trace;
  RecordingClock clock(controller.clock(), *robot);
  controller.machine()->run(clock, trace, 0.02, 30.0);
  const FlowControlResult r = controller.result();
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  EXPECT_GT(robot->toolPose().translation().z(), start + 0.025);   // 4 s at 0.02 m/s reach 0.03 m less the ramp
  EXPECT_LE(clock.maxVerticalSpeed(), 0.02 + 2e-3);                 // REFERENCE §2: 0.02 m/s
  EXPECT_NEAR(robot->edgePose().translation().z(), edge0.translation().z() + 0.03, 0.006);
}

TEST(FlowController, HeadControlNeverBringsTheSourceCloserToTheTableThanTheClearance) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  // Nothing below the held cup but the table (the receiver taken away), an empty cup (no flow),
  // a head target at the table top, and tipping slowed to a crawl so that the arm stays clear of
  // the table while the cup descends: the descent must stop at the clearance.
  PourScene away = s;
  away.at_pour.receiver_pose.translation().x() += 1.0;
  auto robot = makeRobot(away, "rice", 0.0, 61);
  FlowControlRequest request = flowRequest(away, "rice", 0.0, 0.05, 6.0);
  request.skills = {"tipping"};
  request.head_target_height = s.table_height;
  FlowControlParameters parameters;
  parameters.max_tilt_velocity = 0.001;
  parameters.pour_tilt_velocity = 0.001;
  parameters.table_clearance = 0.03;  // the hand beside the cup hangs lower than the cup's base
  FlowController controller(*robot, request, parameters);
  const Eigen::AlignedBox3d box = s.at_pour.source.bounding_box;
  auto lowest = [&] {
    double low = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 8; ++i)
      low = std::min(low, (robot->sourcePose() * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i))).z());
    return low;
  };
  const double start = lowest();
  double low = start;
  Trace trace;
  RecordingClock clock(controller.clock(), *robot, [&] { low = std::min(low, lowest()); });
  controller.machine()->run(clock, trace, parameters.control_step, 60.0);
  const FlowControlResult r = controller.result();
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  EXPECT_GT(start - s.table_height, parameters.table_clearance + 0.015);  // it had room to descend
  EXPECT_GE(low, s.table_height + parameters.table_clearance - 1e-3);
  EXPECT_LT(low, s.table_height + parameters.table_clearance + 0.005);  // and went down to it
}

/// A spreading run on cup_wide: two points 1 and 2 cm from the starting edge along the tipping
/// axis (level, so the stream stays over the receiver and the hand off its rim).
struct SpreadingRun {
  std::unique_ptr<SimulatedRobot> robot;
  Pose edge0;
  Vec3 along;
  FlowControlRequest request;
};

SpreadingRun spreadingRun(const PourScene& s) {
  SpreadingRun run;
  run.robot = makeRobot(s, "rice", kRiceFill, 58);
  run.edge0 = run.robot->toolPose() * s.grasp.source_in_tool * tippingFrame(s.pour.source_edge);
  run.along = run.edge0.linear().col(0);
  run.along.z() = 0.0;
  run.along.normalize();
  run.request = flowRequest(s, "rice", kRiceFill, 0.08, 30.0);
  run.request.spreading_points = {run.edge0.translation() + 0.01 * run.along, run.edge0.translation() + 0.02 * run.along};
  return run;
}

TEST(FlowController, SpreadingFollowsThePointsWhileTippingAlone) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  SpreadingRun run = spreadingRun(s);
  auto& robot = run.robot;
  const Pose& edge0 = run.edge0;
  const Vec3& along = run.along;
  FlowControlRequest& request = run.request;
  request.skills = {"shaking_a", "shaking_b"};  // spreading uses tipping regardless (seed 001 §5.4)
  FlowController controller(*robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  for (const std::string& k : r.skills_used) EXPECT_EQ(k, "tipping");
  EXPECT_TRUE(r.target_reached);
  EXPECT_EQ(r.spreading_points_reached, 2);
  const Vec3 moved = robot->edgePose().translation() - edge0.translation();
  EXPECT_NEAR(moved.dot(along), 0.02, 0.006);
  EXPECT_NEAR(moved.z(), 0.0, 0.003);  // the height stayed head control's
}

TEST(FlowController, SpreadingWithSkillsUsesTheRequestedSkills) {
  // A material that may jam, spread: tipping alone cannot free it, so the request's skills run.
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  SpreadingRun run = spreadingRun(s);
  FlowControlRequest& request = run.request;
  request.skills = {"shaking_a"};
  request.spread_with_skills = true;
  FlowController controller(*run.robot, request);
  Trace trace;
  const FlowControlResult r = controller.run(trace);
  ASSERT_NE(r.status, MachineStatus::Failed) << r.failure;
  ASSERT_FALSE(r.skills_used.empty());
  for (const std::string& k : r.skills_used) EXPECT_EQ(k, "shaking_a");
}

TEST(FlowController, SameSeedGivesTheSameTrace) {
  const PourScene& s = scene("bottle_jam_b4");
  ASSERT_TRUE(s.ok);
  std::string json[2];
  double poured[2];
  for (int k = 0; k < 2; ++k) {
    auto robot = makeRobot(s, "peas", kPeasFill, 59);
    FlowControlRequest request = flowRequest(s, "peas", kPeasFill, 0.05, 12.0);
    request.seed = 17;
    FlowController controller(*robot, request);
    Trace trace;
    poured[k] = controller.run(trace).poured;
    json[k] = trace.toJson();
  }
  EXPECT_EQ(json[0], json[1]);
  EXPECT_EQ(poured[0], poured[1]);
}

TEST(FlowController, TheOnsetControllerAtLeastHalvesTheOvershootAtASmallTarget) {
  // Seed 001 §8.1.1: tipping overshoots the small target 0.1 because flow keeps arriving after the
  // stop is decided: the initial burst of the grains (the flow model's static-to-dynamic angle of
  // repose), and the receiver's scale seeing the stream only when it has landed after its free
  // fall from the lip (the simulated robot credits it then), so material in flight arrives after
  // the stop; the onset controller slows down before the predicted onset and anticipates the stop
  // by flow * lead time. Overshoot is measured on the ground truth.
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  const double target = 0.1 * capacityMass(s, "rice");
  const std::uint64_t seeds[] = {61, 62, 63, 64};
  double overshoot[2] = {0.0, 0.0};
  for (int onset = 0; onset < 2; ++onset) {
    for (std::uint64_t seed : seeds) {
      auto robot = makeRobot(s, "rice", kRiceFill, seed);
      FlowControlRequest request = flowRequest(s, "rice", kRiceFill, target, 30.0);
      request.use_onset = onset == 1;
      request.skills = {"tipping"};
      FlowController controller(*robot, request);
      Trace trace;
      const FlowControlResult r = controller.run(trace);
      ASSERT_EQ(r.status, MachineStatus::Ended) << r.failure;
      overshoot[onset] += std::abs(robot->truth().in_receiver - target) / 4.0;
      if (onset == 1) {
        // Rice stands at its static angle of repose, atan(friction), before it flows: the predicted
        // onset is the liquid one (the inner geometry's) plus about that angle.
        const MaterialModel rice = s.library.material("rice");
        const double liquid = InnerVolume(s.at_pour.source)
                                  .onsetTilt(kRiceFill / rice.bulk_density, s.pour.source_pose.linear(),
                                             tippingFrame(s.pour.source_edge).linear().col(0));
        ASSERT_TRUE(r.predicted_onset.has_value());
        EXPECT_NEAR(*r.predicted_onset, liquid + std::atan(rice.friction), 0.01);
      }
    }
  }
  EXPECT_GT(overshoot[0], 0.0015) << "plain tipping was expected to overshoot by the material in flight";
  EXPECT_LE(overshoot[1], 0.5 * overshoot[0]) << "plain " << overshoot[0] << " kg, onset " << overshoot[1] << " kg";
}

TEST(FlowController, AStopPredictedTooEarlyResumesUntilTheTargetIsIn) {
  // Coffee powder turned over flows only while shaken: the stream stops with the strokes, far
  // short of what the onset controller predicted from the turn back. The settled reading is short,
  // so flow control resumes (stop -> select) with the prediction scaled down, and ends with the
  // target in the receiver rather than reporting it reached at about half of it.
  const PourScene& s = scene("jar_coffee");
  ASSERT_TRUE(s.ok);
  const double fill = 0.07, target = 0.045;
  const double tolerance = FlowControlParameters{}.resume_shortfall * capacityMass(s, "coffee_powder");
  for (std::uint64_t seed : {71, 72}) {
    auto robot = makeRobot(s, "coffee_powder", fill, seed);
    FlowControlRequest request = flowRequest(s, "coffee_powder", fill, target, 40.0);
    request.skills = {"shaking_a"};
    FlowController controller(*robot, request);
    Trace trace;
    const FlowControlResult r = controller.run(trace);
    ASSERT_EQ(r.status, MachineStatus::Ended) << r.failure;
    EXPECT_TRUE(r.target_reached);
    EXPECT_GE(robot->truth().in_receiver, target - tolerance - 0.002) << "seed " << seed;
    EXPECT_LT(controller.context().leadScale(), 0.5) << "seed " << seed;
    EXPECT_TRUE(inOrder(statesOf(trace, "flow_ctrl"), {"select", "shaking_a", "stop", "select", "shaking_a", "stop"}))
        << trace.toJson();
    const std::vector<TraceEntry> stops = trace.visits("flow_ctrl/stop");
    ASSERT_GE(stops.size(), 2u);
    EXPECT_EQ(stops.front().outcome, "short");
    EXPECT_EQ(stops.back().outcome, "target");
  }
}

/// A robot at the pouring location whose receiver scale has `bias` [kg] and a first-order lag of `lag` [s].
std::unique_ptr<SimulatedRobot> robotWithScale(const PourScene& s, std::uint64_t seed, double bias, double lag) {
  SimulatedRobotOptions options;
  options.seed = seed;
  options.scale_bias = bias;
  options.scale_lag = lag;
  return std::make_unique<SimulatedRobot>(s.model, s.at_pour, s.library.material("rice"), kRiceFill, options);
}

TEST(FlowController, TheTargetCountsFromTheReadingAtTheStartSoAScaleBiasCancels) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  const double target = 0.06;
  for (const double bias : {-0.03, 0.03}) {
    auto robot = robotWithScale(s, 51, bias, 0.0);
    FlowController controller(*robot, flowRequest(s, "rice", kRiceFill, target, 30.0));
    Trace trace;
    const FlowControlResult r = controller.run(trace);
    ASSERT_EQ(r.status, MachineStatus::Ended) << r.failure;
    // A reading of the absolute scale would stop 30 g early or late.
    EXPECT_NEAR(robot->truth().in_receiver, target, 0.005) << "bias " << bias;
    EXPECT_NEAR(r.poured, target, 0.005) << "bias " << bias;
  }
}

TEST(FlowController, KnowingTheScaleLagCutsTheOvershoot) {
  // A scale lagging 0.2 s has not shown flow x 0.2 s of what already landed when the stop is
  // decided; counting it (sensor_lag) brings the true amount back towards the target.
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  const double target = 0.06, lag = 0.2;
  double error[2] = {0.0, 0.0};
  for (int known = 0; known < 2; ++known) {
    for (std::uint64_t seed : {81, 82, 83, 84}) {
      auto robot = robotWithScale(s, seed, 0.0, lag);
      FlowControlParameters parameters;
      parameters.sensor_lag = known == 1 ? lag : 0.0;
      FlowControlRequest request = flowRequest(s, "rice", kRiceFill, target, 30.0);
      request.skills = {"tipping"};
      FlowController controller(*robot, request, parameters);
      Trace trace;
      const FlowControlResult r = controller.run(trace);
      ASSERT_EQ(r.status, MachineStatus::Ended) << r.failure;
      error[known] += (robot->truth().in_receiver - target) / 4.0;
    }
  }
  EXPECT_GT(error[0], 0.002) << "the lagging scale was expected to make the stop late";
  EXPECT_LT(std::abs(error[1]), 0.5 * error[0]) << "unknown lag " << error[0] << " kg, known " << error[1] << " kg";
}

TEST(FlowController, MisuseNamesTheArgument) {
  const PourScene& s = scene("cup_wide");
  ASSERT_TRUE(s.ok);
  auto robot = makeRobot(s, "rice", kRiceFill, 1);
  const FlowControlRequest good = flowRequest(s, "rice", kRiceFill, 0.05, 10.0);
  auto expectArgument = [&](FlowControlRequest request, const std::string& argument) {
    try {
      FlowController controller(*robot, request);
      ADD_FAILURE() << "expected InvalidArgument naming " << argument;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), argument) << e.what();
    }
  };
  FlowControlRequest r = good;
  r.skills = {"tipping", "juggling"};
  expectArgument(r, "request.skills");
  r = good;
  r.skills = {};
  expectArgument(r, "request.skills");
  r = good;
  r.max_duration = 0.0;
  expectArgument(r, "request.max_duration");
  r = good;
  r.target_amount = std::nan("");
  expectArgument(r, "request.target_amount");
  r = good;
  r.receiver.inner = InnerGeometry{};
  expectArgument(r, "request.receiver");
  r = good;
  r.fixed_phi = -0.1;
  expectArgument(r, "request.fixed_phi");
  SkillSelector two({"tipping", "shaking_a"}, {1.0, 0.5});
  r = good;
  r.selector = &two;  // knows no shaking_b
  expectArgument(r, "request.selector");
  FlowControlParameters p;
  p.head_speed = 0.0;
  try {
    FlowController controller(*robot, good, p);
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "parameters.head_speed");
  }
}

}  // namespace
}  // namespace decant
