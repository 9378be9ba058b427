#include "decant/tactile/reactive_grasp.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace decant {
namespace {

ReactiveGraspInput frame(double t, std::array<int, kPhalanges> peak, std::array<double, kPhalanges> joints) {
  ReactiveGraspInput in;
  in.time = t;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto k = static_cast<std::size_t>(i);
    in.images[k] = TactileImage::zeros(i % 2 ? 13 : 14, 6, t);
    if (peak[k] > 0) in.images[k].at(5, 2) = static_cast<std::uint16_t>(peak[k]);
    in.joints[k] = joints[k];
  }
  return in;
}

TEST(ReactiveGrasp, BangBangMakeContactProximalThenDistal) {
  ReactiveGrasp grasp;  // contact threshold 50 counts
  std::array<double, kPhalanges> q{};
  ReactiveGraspCommand c = grasp.update(frame(0.01, {0, 0, 0, 0, 0, 0}, q));
  EXPECT_EQ(c.phase, GraspPhase::MakeContactProximal);
  for (int i = 0; i < kPhalanges; ++i) EXPECT_EQ(c.joint_velocity[static_cast<std::size_t>(i)] > 0.0, i % 2 == 0) << i;
  q = {0.1, 0, 0.1, 0, 0.1, 0};
  c = grasp.update(frame(0.02, {60, 0, 0, 0, 0, 0}, q));  // the thumb's proximal touches: it stops
  EXPECT_EQ(c.joint_velocity[0], 0.0);
  EXPECT_GT(c.joint_velocity[2], 0.0);
  q = {0.1, 0, 0.2, 0, 0.2, 0};
  c = grasp.update(frame(0.03, {60, 0, 70, 0, 80, 0}, q));
  EXPECT_EQ(c.phase, GraspPhase::MakeContactDistal);
  c = grasp.update(frame(0.04, {60, 0, 70, 0, 80, 0}, q));
  for (int i = 0; i < kPhalanges; ++i) EXPECT_EQ(c.joint_velocity[static_cast<std::size_t>(i)] > 0.0, i % 2 == 1) << i;
}

TEST(ReactiveGrasp, FaultyFramesNeverClose) {
  ReactiveGrasp grasp;
  std::array<double, kPhalanges> q{};
  grasp.update(frame(0.02, {0, 0, 0, 0, 0, 0}, q));
  const ReactiveGraspCommand c = grasp.update(frame(0.01, {0, 0, 0, 0, 0, 0}, q));  // out of order
  EXPECT_EQ(c.status, SensorStatus::OutOfOrder);
  for (double v : c.joint_velocity) EXPECT_EQ(v, 0.0);
  ReactiveGraspInput bad = frame(0.03, {0, 0, 0, 0, 0, 0}, q);
  bad.images[3].values.resize(5);
  try {
    grasp.update(bad);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "images");
  }
}

// Drives a grasp with one tactel per phalanx (value 2000 = 1.41 N on 3.4 x 3.4 mm) to lift/hold.
void toLiftHold(ReactiveGrasp& grasp, double& t) {
  const std::array<double, kPhalanges> q{};
  for (int i = 0; i < 40 && grasp.phase() != GraspPhase::LiftHold; ++i) {
    t += 0.01;
    grasp.update(frame(t, {2000, 2000, 2000, 2000, 2000, 2000}, q));
  }
  ASSERT_EQ(grasp.phase(), GraspPhase::LiftHold);
}

TEST(ReactiveGrasp, ForceGrowthRaisesTheTargetPerMillisecondWhileSlipPersistsUpToTheLimit) {
  ReactiveGraspParameters p;
  p.slip_response = SlipResponse::ForceGrowth;  // REFERENCE §4: 0.2 % per ms
  ReactiveGrasp grasp(p);
  double t = 0.0;
  toLiftHold(grasp, t);
  // The contacts move two rows (>= 0.6 tactel) down the pads: slip after slip_confirm = 3 frames.
  auto slid = [&](double time) {
    ReactiveGraspInput in = frame(time, {0, 0, 0, 0, 0, 0}, {});
    for (auto& image : in.images) image.at(7, 2) = 2000;
    return in;
  };
  for (int i = 0; i < 2; ++i) {
    t += 0.01;
    EXPECT_FALSE(grasp.update(slid(t)).slip);
    EXPECT_DOUBLE_EQ(grasp.loadForce(), p.load_force);
  }
  double expected = p.load_force;
  for (int i = 0; i < 20; ++i) {
    t += 0.01;
    const ReactiveGraspCommand c = grasp.update(slid(t));
    EXPECT_TRUE(c.slip);
    EXPECT_EQ(c.phase, GraspPhase::LiftHold);  // no return to load
    expected *= std::pow(1.002, 10.0);         // 10 ms of slip
    EXPECT_NEAR(grasp.loadForce(), expected, 1e-9) << i;
  }
  EXPECT_EQ(grasp.slipReactions(), 1);  // one persisting slip
  // A faulty (out-of-order) frame never raises the target.
  EXPECT_EQ(grasp.update(slid(t - 0.005)).status, SensorStatus::OutOfOrder);
  EXPECT_NEAR(grasp.loadForce(), expected, 1e-9);
  // After a 0.3 s gap only the monitor's longest normal gap (50 ms) counts.
  t += 0.3;
  grasp.update(slid(t));
  expected *= std::pow(1.002, 50.0);
  EXPECT_NEAR(grasp.loadForce(), expected, 1e-9);
  // Capped by max_load_force (8 N) however long the slip lasts.
  for (int i = 0; i < 200; ++i) {
    t += 0.01;
    grasp.update(slid(t));
    EXPECT_LE(grasp.loadForce(), p.max_load_force);
  }
  EXPECT_DOUBLE_EQ(grasp.loadForce(), p.max_load_force);
  EXPECT_DOUBLE_EQ(grasp.loadScale(), p.max_load_force / p.load_force);
}

TEST(ReactiveGrasp, ReloadMultipliesTheTargetAndRunsLoadAgain) {
  ReactiveGrasp grasp;  // default: SlipResponse::Reload
  double t = 0.0;
  toLiftHold(grasp, t);
  ReactiveGraspCommand c;
  for (int i = 0; i < 3; ++i) {
    t += 0.01;
    ReactiveGraspInput in = frame(t, {0, 0, 0, 0, 0, 0}, {});
    for (auto& image : in.images) image.at(7, 2) = 2000;
    c = grasp.update(in);
  }
  EXPECT_TRUE(c.slip);
  EXPECT_EQ(c.phase, GraspPhase::Load);
  EXPECT_DOUBLE_EQ(grasp.loadForce(), 0.8 * 1.5);
}

TEST(ReactiveGrasp, AfterASlipReactionTheLiftStartsOverFromWhereTheSlipStruck) {
  ReactiveGraspParameters p;  // lift 0.05 m at 0.05 m/s
  ReactiveGrasp grasp(p);
  double t = 0.0;
  toLiftHold(grasp, t);
  EXPECT_DOUBLE_EQ(grasp.liftBase(), 0.0);
  // The arm has risen 0.03 m when the contacts are seen to slide (the pads slid along an object
  // still standing on the table): load runs again with the raised reference.
  ReactiveGraspCommand c;
  for (int i = 0; i < 3; ++i) {
    t += 0.01;
    ReactiveGraspInput in = frame(t, {0, 0, 0, 0, 0, 0}, {});
    for (auto& image : in.images) image.at(7, 2) = 2000;
    in.arm_height = 0.03;
    c = grasp.update(in);
  }
  ASSERT_EQ(c.phase, GraspPhase::Load);
  // Load settles on the slid contacts, and lift/hold begins again at 0.03 m.
  auto held = [&](double time, double height) {
    ReactiveGraspInput in = frame(time, {0, 0, 0, 0, 0, 0}, {});
    for (auto& image : in.images) image.at(7, 2) = 2000;
    in.arm_height = height;
    return in;
  };
  for (int i = 0; i < 40 && grasp.phase() != GraspPhase::LiftHold; ++i) grasp.update(held(t += 0.01, 0.03));
  ASSERT_EQ(grasp.phase(), GraspPhase::LiftHold);
  EXPECT_DOUBLE_EQ(grasp.liftBase(), 0.03);
  // The first lift's 0.05 m is reached, but the lift goes on to 0.03 + 0.05 m.
  EXPECT_GT(grasp.update(held(t += 0.01, 0.05)).arm_velocity, 0.0);
  EXPECT_GT(grasp.update(held(t += 0.01, 0.0799)).arm_velocity, 0.0);
  EXPECT_EQ(grasp.update(held(t += 0.01, 0.0801)).arm_velocity, 0.0);
}

TEST(ReactiveGrasp, ForceGrowthAlsoStartsTheLiftOverAtASlipOnset) {
  ReactiveGraspParameters p;
  p.slip_response = SlipResponse::ForceGrowth;
  ReactiveGrasp grasp(p);
  double t = 0.0;
  toLiftHold(grasp, t);
  for (int i = 0; i < 3; ++i) {
    ReactiveGraspInput in = frame(t += 0.01, {0, 0, 0, 0, 0, 0}, {});
    for (auto& image : in.images) image.at(7, 2) = 2000;
    in.arm_height = 0.02 + 0.001 * i;
    grasp.update(in);
  }
  EXPECT_EQ(grasp.slipReactions(), 1);
  EXPECT_DOUBLE_EQ(grasp.liftBase(), 0.022);  // the frame on which the slip was confirmed
}

TEST(ReactiveGrasp, AMotorForceStopsAPhalanxItsMatrixCannotSeeAndNaNMeansNotReported) {
  ReactiveGrasp grasp;  // contact_force 0.3 N + effort_margin 1.0 N
  std::array<double, kPhalanges> q{};
  ReactiveGraspInput in = frame(0.01, {0, 0, 0, 0, 0, 0}, q);
  in.joint_effort = {1.31, 0.0, 1.29, 0.0, kNoEffort, 0.0};  // no matrix sees anything
  const ReactiveGraspCommand c = grasp.update(in);
  EXPECT_EQ(c.joint_velocity[0], 0.0);  // the thumb's proximal presses 1.31 N on a blind spot
  EXPECT_GT(c.joint_velocity[2], 0.0);  // 1.29 N: within the margin
  EXPECT_GT(c.joint_velocity[4], 0.0);  // not reported: the matrix alone decides
  ReactiveGraspInput bad = frame(0.02, {0, 0, 0, 0, 0, 0}, q);
  bad.joint_effort[1] = std::numeric_limits<double>::infinity();
  try {
    grasp.update(bad);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "joint_effort");
  }
}

// The argument ReactiveGrasp's constructor names when it refuses `parameters` ("" if it accepts them).
std::string refusedArgument(const ReactiveGraspParameters& parameters) {
  try {
    ReactiveGrasp grasp(parameters);
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "";
}

TEST(ReactiveGrasp, MisuseNamesTheArgument) {
  ReactiveGraspParameters p;
  EXPECT_EQ(refusedArgument(p), "");
  p.contact_threshold = 5000;
  EXPECT_EQ(refusedArgument(p), "contact_threshold");
  ReactiveGraspParameters m;
  m.effort_margin = -0.1;
  EXPECT_EQ(refusedArgument(m), "effort_margin");
  m.effort_margin = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusedArgument(m), "effort_margin");
  ReactiveGraspParameters g;
  g.slip_growth_per_ms = -0.001;
  EXPECT_EQ(refusedArgument(g), "slip_growth_per_ms");
}

}  // namespace
}  // namespace decant
