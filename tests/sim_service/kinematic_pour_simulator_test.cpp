// The kinematic pour simulator that `decant serve` plugs into the engine: the events it streams,
// a whole simulated pour through the engine, a grip too weak to hold the source failing it, and the
// grip-force range the decoder holds requests to.

#include "decant/sim_service/kinematic_pour_simulator.hpp"

#include "decant/core/error.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_engine.hpp"
#include "decant/sim/simulated_robot.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace decant {
namespace {

TEST(KinematicPourSimulator, StateEventsCarryEveryField) {
  TraceEntry e;
  e.machine = "pouring/preparation";
  e.state = "grasp";
  e.enter_time = 1.0;
  e.exit_time = 2.5;
  e.outcome = "lift";
  e.failed = false;
  e.plan_ms = 12.5;
  e.evaluations = 300;
  v1::StateEvent m;
  encodeStateEvent(e, &m);
  EXPECT_EQ(m.machine(), "pouring/preparation");
  EXPECT_EQ(m.state(), "grasp");
  EXPECT_DOUBLE_EQ(m.enter_time(), 1.0);
  EXPECT_DOUBLE_EQ(m.exit_time(), 2.5);
  EXPECT_EQ(m.outcome(), "lift");
  EXPECT_FALSE(m.failed());
  EXPECT_DOUBLE_EQ(m.plan_ms(), 12.5);
  EXPECT_EQ(m.evaluations(), 300);
}

TEST(KinematicPourSimulator, AnEngineWithoutOneRefusesSimulatePour) {
  const auto catalog = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  PlanningEngine engine(catalog, nullptr, {}, 1);
  v1::SimulatePourRequest request;
  request.mutable_situation()->set_scene("iiwa14_default");
  int events = 0;
  const grpc::Status status = engine.simulatePour(request, [&](const v1::SimulatePourEvent&) { return ++events, true; });
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED) << status.error_message();
  EXPECT_EQ(events, 0);
}

TEST(KinematicPourSimulator, AWholePourStreamsItsStatesThenTheResult) {
  const auto catalog = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  PlanningEngine engine(catalog, nullptr, {}, 1, std::make_shared<KinematicPourSimulator>());
  v1::SimulatePourRequest request;
  request.mutable_situation()->set_scene("iiwa14_default");
  request.set_seed(3);
  std::vector<std::string> states;
  std::vector<v1::PourResult> results;
  const grpc::Status status = engine.simulatePour(request, [&](const v1::SimulatePourEvent& event) {
    if (event.has_state()) states.push_back(event.state().state());
    if (event.has_result()) results.push_back(event.result());
    return true;
  });
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(results.size(), 1u);
  const v1::PourResult& result = results.front();
  EXPECT_TRUE(result.success()) << result.failed_state() << ": " << result.reason();
  EXPECT_GT(result.in_receiver(), 0.0);
  // The procedure's states in their order: the grasp planned before the pour, flow control between.
  const auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < states.size(); ++i)
      if (states[i] == name) return static_cast<long>(i);
    return -1L;
  };
  ASSERT_GE(at("plan_grasp"), 0);
  EXPECT_LT(at("plan_grasp"), at("plan_pour"));
  EXPECT_LT(at("plan_pour"), at("postpour"));
}

/// The result of SimulatePour of the default iiwa14 scene with seed 3 and `grip_force` [N] (0: by position).
v1::PourResult simulateWithGrip(double grip_force) {
  const auto catalog = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  PlanningEngine engine(catalog, nullptr, {}, 1, std::make_shared<KinematicPourSimulator>());
  v1::SimulatePourRequest request;
  request.mutable_situation()->set_scene("iiwa14_default");
  request.set_seed(3);
  request.set_grip_force(grip_force);
  std::vector<v1::PourResult> results;
  const grpc::Status status = engine.simulatePour(request, [&](const v1::SimulatePourEvent& event) {
    if (event.has_result()) results.push_back(event.result());
    return true;
  });
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(results.size(), 1u);
  return results.empty() ? v1::PourResult() : results.front();
}

TEST(KinematicPourSimulator, AGripTooWeakForTheSourceSlipsAndThePourFails) {
  // A grip of 1e-9 N must not pour what 100 N pours.
  const v1::PourResult weak = simulateWithGrip(1e-9);
  EXPECT_FALSE(weak.success());
  EXPECT_EQ(weak.failure(), "execution") << weak.reason();
  EXPECT_EQ(weak.failed_state(), "pouring/preparation/grasp");
  EXPECT_NE(weak.reason().find("source slipped from the grip"), std::string::npos) << weak.reason();
  EXPECT_EQ(weak.in_receiver(), 0.0);
  // The gripper's largest force holds it, and the pour goes as by position.
  const v1::PourResult firm = simulateWithGrip(SimulatedRobotOptions{}.max_grip_force);
  EXPECT_TRUE(firm.success()) << firm.failed_state() << ": " << firm.reason();
  EXPECT_DOUBLE_EQ(firm.grip_force(), SimulatedRobotOptions{}.max_grip_force);
  EXPECT_GT(firm.in_receiver(), 0.0);
}

TEST(KinematicPourSimulator, TheDecodersGripForceRangeIsTheSimulatedGrippers) {
  // The service links no simulator, so it states the range itself: a force it accepts must be one
  // the simulated gripper takes, and one just above is refused there as here.
  const auto catalog = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  const RequestDecoder decoder(*catalog, {});
  v1::SimulatePourRequest request;
  request.mutable_situation()->set_scene("iiwa14_default");
  const double largest = SimulatedRobotOptions{}.max_grip_force;
  request.set_grip_force(largest);
  EXPECT_DOUBLE_EQ(*decoder.simulation(request).grip_force, largest);
  request.set_grip_force(largest * (1.0 + 1e-9));
  try {
    decoder.simulation(request);
    ADD_FAILURE() << "a grip force beyond the simulated gripper's range passed";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "grip_force") << e.what();
  }
}

}  // namespace
}  // namespace decant
