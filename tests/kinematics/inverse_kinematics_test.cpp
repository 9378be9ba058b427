#include "decant/kinematics/inverse_kinematics.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "test_robots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace decant {
namespace {

/// Tolerance of the TRAC-IK protocol (REFERENCE §6).
constexpr double kTolerance = 1e-5;
/// Generous wall-clock budget for tests: CI machines are shared, so the attempt budget decides.
constexpr double kTestTimeout = 1.0;

/// Checks a solution independently of the solver: within limits, FK within tolerance of the target.
::testing::AssertionResult verified(const KinematicModel& model, const IkResult& result, const Pose& target) {
  if (!result.ok()) return ::testing::AssertionFailure() << "status " << toString(result.status);
  if (!model.withinLimits(result.q, 1e-12)) return ::testing::AssertionFailure() << "outside the joint limits";
  KinematicData data(model);
  const Eigen::Matrix<double, 6, 1> e = poseError(tipPose(model, data, result.q), target);
  if (e.head<3>().norm() > kTolerance || e.tail<3>().norm() > kTolerance)
    return ::testing::AssertionFailure() << "FK misses the target by " << e.head<3>().norm() << " m, "
                                         << e.tail<3>().norm() << " rad";
  return ::testing::AssertionSuccess();
}

/// The fraction of `samples` FK targets of random configurations solved from the mid-limit seed.
double solveRate(const KinematicModel& model, int samples, std::uint64_t seed) {
  IkSolver solver(model);
  KinematicData data(model);
  RandomStream random(seed);
  int solved = 0;
  for (int i = 0; i < samples; ++i) {
    IkRequest request;
    request.target = tipPose(model, data, model.randomConfiguration(random));
    request.seed = model.midConfiguration();
    request.timeout = kTestTimeout;
    request.random_seed = static_cast<std::uint64_t>(i);
    const IkResult result = solver.solve(request);
    if (verified(model, result, request.target)) ++solved;
  }
  return static_cast<double>(solved) / samples;
}

TEST(InverseKinematics, SolvesRandomReachableTargetsOnShippedRobots) {
  // Statistical (OMPL style): fixed seeds, a rate threshold, no timing assertions.
  for (const char* name : test::kShippedRobots) {
    SCOPED_TRACE(name);
    const KinematicModel model(test::shippedRobot(name));
    EXPECT_GE(solveRate(model, 500, 2024), 0.99);
  }
}

TEST(InverseKinematics, SolvesWithPrismaticAndContinuousJoints) {
  const KinematicModel model(test::mixedArm());
  EXPECT_GE(solveRate(model, 200, 7), 0.97);
  // Continuous joints come back within half a turn of the seed.
  IkSolver solver(model);
  KinematicData data(model);
  RandomStream random(8);
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q = model.randomConfiguration(random);
    IkRequest request;
    request.target = tipPose(model, data, q);
    request.seed = model.randomConfiguration(random);
    request.seed[0] += 4.0 * kPi;  // far from the principal range
    request.timeout = kTestTimeout;
    const IkResult result = solver.solve(request);
    if (!result.ok()) continue;
    EXPECT_TRUE(verified(model, result, request.target));
    for (int j : {0, 5}) {
      EXPECT_GT(result.q[j], request.seed[j] - kPi - 1e-12);
      EXPECT_LE(result.q[j], request.seed[j] + kPi + 1e-12);
    }
  }
}

TEST(InverseKinematics, IsDeterministicForAGivenRequest) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  KinematicData data(model);
  RandomStream random(99);
  for (IkMode mode : {IkMode::Speed, IkMode::Distance}) {
    for (int i = 0; i < 20; ++i) {
      IkRequest request;
      request.target = tipPose(model, data, model.randomConfiguration(random));
      request.timeout = 10.0;  // the attempt budget binds, not the clock
      request.max_attempts = 12;
      request.random_seed = 1234;
      request.mode = mode;
      // Two solvers, so no state carries over from one query to the next.
      IkSolver first(model), second(model);
      const IkResult a = first.solve(request);
      const IkResult b = second.solve(request);
      const IkResult c = first.solve(request);
      ASSERT_EQ(a.status, b.status);
      ASSERT_EQ(a.q.size(), b.q.size());
      EXPECT_EQ(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * static_cast<std::size_t>(a.q.size())), 0);
      EXPECT_EQ(std::memcmp(a.q.data(), c.q.data(), sizeof(double) * static_cast<std::size_t>(a.q.size())), 0);
      EXPECT_EQ(a.attempts, b.attempts);
      EXPECT_EQ(a.iterations, c.iterations);
    }
  }
}

TEST(InverseKinematics, DistanceModeIsNoFartherFromTheSeedThanSpeedMode) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  IkSolver solver(model);
  KinematicData data(model);
  RandomStream random(5);
  int strictly_closer = 0;
  for (int i = 0; i < 30; ++i) {
    IkRequest request;
    request.target = tipPose(model, data, model.randomConfiguration(random));
    request.seed = model.randomConfiguration(random);
    request.timeout = 10.0;
    request.max_attempts = 20;
    request.random_seed = static_cast<std::uint64_t>(i);
    request.mode = IkMode::Speed;
    const IkResult speed = solver.solve(request);
    request.mode = IkMode::Distance;
    const IkResult distance = solver.solve(request);
    if (!speed.ok()) continue;
    ASSERT_TRUE(verified(model, distance, request.target));
    const double d_speed = (speed.q - request.seed).norm();
    const double d_distance = (distance.q - request.seed).norm();
    EXPECT_LE(d_distance, d_speed + 1e-12);
    if (d_distance < d_speed - 1e-6) ++strictly_closer;
    EXPECT_EQ(distance.attempts, request.max_attempts);  // Distance mode spends the whole budget
  }
  EXPECT_GT(strictly_closer, 0);  // the extra search does find closer solutions
}

TEST(InverseKinematics, ReportsUnreachableTargets) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  IkSolver solver(model);
  IkRequest request;
  request.target = makePose(Vec3(5.0, 0.0, 0.5), Vec3(0, 0, 0));
  const IkResult result = solver.solve(request);
  EXPECT_EQ(result.status, IkStatus::Unreachable);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.q.size(), model.dof());
  EXPECT_GT(result.position_error, 3.0);
  EXPECT_STREQ(toString(result.status), "unreachable");
}

// A one-joint arm: a revolute joint about z limited to [-0.5, 0.5] and a link of 0.3 m along x.
constexpr const char* kOneJointUrdf = R"(<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <link name="arm"/>
  <joint name="tip_joint" type="fixed">
    <parent link="arm"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
)";

TEST(InverseKinematics, ReportsJointLimitsAndBudget) {
  const KinematicModel model(parseUrdf(kOneJointUrdf, "one_joint.urdf", "base", "tip"));
  IkSolver solver(model);
  auto targetAt = [](double angle) {
    return makePose(Vec3(0.3 * std::cos(angle), 0.3 * std::sin(angle), 0.0), Vec3(0, 0, angle));
  };
  IkRequest request;
  request.timeout = kTestTimeout;
  request.target = targetAt(0.3);
  IkResult result = solver.solve(request);
  ASSERT_TRUE(verified(model, result, request.target));
  EXPECT_NEAR(result.q[0], 0.3, 1e-5);

  // Reachable only beyond the limit: JointLimits, and the best attempt stays within the limits.
  request.target = targetAt(1.2);
  result = solver.solve(request);
  EXPECT_EQ(result.status, IkStatus::JointLimits);
  EXPECT_TRUE(model.withinLimits(result.q));
  EXPECT_NEAR(result.q[0], 0.5, 1e-6);

  // Within reach but with an orientation no configuration has: BudgetExhausted.
  request.target = makePose(Vec3(0.3, 0.0, 0.0), Vec3(0.7, 0, 0));
  request.max_attempts = 5;
  result = solver.solve(request);
  EXPECT_EQ(result.status, IkStatus::BudgetExhausted);
  EXPECT_EQ(result.attempts, 5);
}

TEST(InverseKinematics, TheTimeoutIsThreadCpuTime) {
  // An orientation no configuration has, an attempt budget that cannot bind: the search runs
  // until the thread has used the timeout in CPU time, and not much longer.
  const KinematicModel model(parseUrdf(kOneJointUrdf, "one_joint.urdf", "base", "tip"));
  IkSolver solver(model);
  IkRequest request;
  request.target = makePose(Vec3(0.3, 0.0, 0.0), Vec3(0.7, 0, 0));
  request.timeout = 0.02;
  request.max_attempts = 100000000;
  request.classify_failure = false;
  const IkResult result = solver.solve(request);
  EXPECT_EQ(result.status, IkStatus::BudgetExhausted);
  EXPECT_LT(result.attempts, request.max_attempts);
  EXPECT_GE(result.cpu_seconds, request.timeout);
  EXPECT_LT(result.cpu_seconds, request.timeout + 0.01);
  EXPECT_LE(result.cpu_seconds, result.seconds + 1e-4);  // CPU time never runs ahead of wall time
}

TEST(InverseKinematics, RefusesBadRequestsNamingTheArgument) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  IkSolver solver(model);
  auto expectRefused = [&](const IkRequest& request, const std::string& argument) {
    try {
      solver.solve(request);
      ADD_FAILURE() << "expected InvalidArgument for " << argument;
    } catch (const InvalidArgument& error) {
      EXPECT_EQ(error.argument(), argument);
      EXPECT_NE(std::string(error.what()).find(argument), std::string::npos) << error.what();
    }
  };
  IkRequest request;
  request.target.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expectRefused(request, "request.target");
  request.target = Pose::Identity();
  request.target.linear() *= 2.0;  // not a rotation
  expectRefused(request, "request.target");
  request.target = Pose::Identity();
  request.seed = Eigen::VectorXd::Zero(6);
  expectRefused(request, "request.seed");
  request.seed = Eigen::VectorXd::Zero(7);
  request.seed[4] = std::numeric_limits<double>::infinity();
  expectRefused(request, "request.seed");
  request.seed = Eigen::VectorXd();
  request.max_attempts = 0;
  expectRefused(request, "request.max_attempts");
}

TEST(InverseKinematics, ReturnsTheSeedWhenItAlreadySolves) {
  const KinematicModel model(test::shippedRobot("pr2_left"));
  IkSolver solver(model);
  KinematicData data(model);
  RandomStream random(4);
  IkRequest request;
  request.seed = model.randomConfiguration(random);
  request.target = tipPose(model, data, request.seed);
  const IkResult result = solver.solve(request);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result.q, request.seed);
  EXPECT_EQ(result.attempts, 1);
  EXPECT_EQ(result.iterations, 0);
}

}  // namespace
}  // namespace decant
