#include "decant/sim/finger_probe_sim.hpp"
#include "decant/sim/sdh_hand_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

GraspObject byName(const std::string& name) {
  for (const auto& o : seed002Objects())
    if (o.name == name) return o;
  throw std::runtime_error("no object " + name);
}

TEST(SdhHandSim, OpenLoopDamagesADeformableObjectAndTheReactiveGraspDoesNot) {
  const GraspObject carton = byName("chocolate_milk");
  SdhHandSim open(SdhHandSimParameters{}, carton, seed002Positions()[1], 1);
  const GraspTrialResult o = open.runOpenLoop();
  EXPECT_TRUE(o.damaged);  // seed 002 §4.1: deformable = the open-loop grasp leaves a mark
  EXPECT_GT(o.peak_phalanx_force, carton.damage_force);
  SdhHandSim reactive(SdhHandSimParameters{}, carton, seed002Positions()[1], 1);
  const GraspTrialResult r = reactive.runReactive(ReactiveGraspParameters{});
  EXPECT_FALSE(r.damaged);
  EXPECT_EQ(r.outcome, GraspOutcome::Success);
  EXPECT_LT(r.grasp_force, 0.5 * o.grasp_force);
}

TEST(SdhHandSim, ASlipperyHeavyObjectIsNotLiftedWithALightGrip) {
  GraspObject melon = byName("melon");
  melon.friction = 0.1;
  SdhHandSim sim(SdhHandSimParameters{}, melon, seed002Positions()[1], 2);
  ReactiveGraspParameters p;
  p.max_load_force = p.load_force;  // no slip reaction allowed
  const GraspTrialResult r = sim.runReactive(p);
  EXPECT_NE(r.outcome, GraspOutcome::Success);
}

TEST(SdhHandSim, AHeavyTallBoxThatSlidInTheHandIsStillLiftedTheFullHeight) {
  // The bathroom cleaner (0.55 kg, 0.2 m tall) is too heavy for the first load reference: the pads
  // slide along its faces, and the slip shows only once its top edge enters a distal matrix. Each
  // slip reaction raises the reference; the lift then starts over, so the object ends up lifted
  // by lift_height, not by what was left of the arm's travel.
  const GraspObject box = byName("bathroom_cleaner");
  SdhHandSim sim(SdhHandSimParameters{}, box, seed002Positions()[0], 7);
  const GraspTrialResult r = sim.runReactive(ReactiveGraspParameters{});
  EXPECT_GE(r.slip_reactions, 2);
  EXPECT_EQ(r.outcome, GraspOutcome::Success) << toString(r.outcome);
  EXPECT_GE(sim.objectHeight(), ReactiveGraspParameters{}.lift_height - 1e-3);
  EXPECT_FALSE(r.damaged);
}

TEST(SdhHandSim, TheMotorForceStopsAPhalanxPressingOnItsUncoveredPadEnd) {
  // A stiffer, larger small ball held high: the thumb's distal pad meets it on the 8 mm its matrix
  // does not cover. Without a motor force the phalanx closes blind until the matrix sees the patch's
  // edge, and load presses further: the ball is marked (over 6 N on one phalanx).
  GraspObject ball = byName("small_ball");
  ball.stiffness = 1080.0;
  ball.width = 0.065;
  const GraspPosition high{-0.0017, 0.0134};
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SdhHandSimParameters blind;
    blind.report_effort = false;
    SdhHandSim without(blind, ball, high, seed);
    const GraspTrialResult b = without.runReactive(ReactiveGraspParameters{});
    EXPECT_TRUE(b.damaged) << seed;
    SdhHandSim with(SdhHandSimParameters{}, ball, high, seed);
    const GraspTrialResult r = with.runReactive(ReactiveGraspParameters{});
    EXPECT_FALSE(r.damaged) << seed;
    EXPECT_LT(r.peak_phalanx_force, 0.5 * ball.damage_force) << seed;
    EXPECT_EQ(r.outcome, GraspOutcome::Success) << seed;
  }
}

TEST(SdhHandSim, MotorForceIsTheTrueNormalForcePlusItsNoiseOrNaNWhenNotReported) {
  const GraspObject can = byName("soda_can_full");
  SdhHandSim sim(SdhHandSimParameters{}, can, seed002Positions()[1], 3);
  std::array<double, kPhalanges> close{};
  close.fill(0.4);
  ReactiveGraspInput in;
  for (int i = 0; i < 400; ++i) in = sim.step(close, 0.0);  // closed on the can, open loop
  double squared = 0.0;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_GT(sim.normalForces()[k], 0.5) << i;  // every phalanx presses on the can
    squared += std::pow(in.joint_effort[k] - sim.normalForces()[k], 2);
  }
  EXPECT_LT(std::sqrt(squared / kPhalanges), 4.0 * SdhHandSimParameters{}.effort_noise);
  SdhHandSimParameters none;
  none.report_effort = false;
  SdhHandSim quiet(none, can, seed002Positions()[1], 3);
  for (double e : quiet.step(close, 0.0).joint_effort) EXPECT_TRUE(std::isnan(e));
}

TEST(FingerProbeSim, RigidBlockHardlyMovesAndTheCartonStaysDented) {
  const auto objects = seed004Objects();
  auto find = [&](const std::string& name) {
    for (const auto& o : objects)
      if (o.name == name) return o;
    throw std::runtime_error(name);
  };
  FingerProbeSim block(find("wooden_block"), FingerProbeParameters{}, 1);
  std::vector<FingerCommand> press(3, {FingerCommand::Mode::Force, 2.8});
  for (int i = 0; i < 100; ++i) block.apply(press, 0.01);
  EXPECT_LT(block.positions()[0] - 0.005, 0.0005);
  FingerProbeSim carton(find("carton_package"), FingerProbeParameters{}, 1);
  for (int i = 0; i < 100; ++i) carton.apply(press, 0.01);
  // Back to first touch: the dent keeps the surface away (plastic), so the force is lost.
  std::vector<FingerCommand> back(3, {FingerCommand::Mode::Velocity, -0.05});
  while (carton.positions()[0] > 0.0051) carton.apply(back, 0.001);
  EXPECT_LT(carton.trueForces()[0], 0.05);
}

}  // namespace
}  // namespace decant
