#include "decant/kinematics/joint_trajectory.hpp"

#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace decant {
namespace {

Eigen::VectorXd vec(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

JointTrajectory threeWaypoints() {
  JointTrajectory trajectory;
  trajectory.times = {0.5, 1.5, 3.5};
  trajectory.positions = {vec(0.0, 1.0), vec(1.0, 1.0), vec(3.0, -1.0)};
  return trajectory;
}

/// Expects requireValid to throw InvalidArgument naming exactly `argument`.
void expectInvalid(const JointTrajectory& trajectory, int dof, const std::string& argument) {
  try {
    trajectory.requireValid(dof, "trajectory");
    ADD_FAILURE() << "expected InvalidArgument naming " << argument;
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), argument) << error.what();
    EXPECT_NE(std::string(error.what()).find(argument), std::string::npos);
  }
}

TEST(JointTrajectory, DurationAndSize) {
  JointTrajectory trajectory = threeWaypoints();
  EXPECT_EQ(trajectory.size(), 3u);
  EXPECT_DOUBLE_EQ(trajectory.duration(), 3.0);
  trajectory.times.resize(1);
  trajectory.positions.resize(1);
  EXPECT_EQ(trajectory.duration(), 0.0);
  EXPECT_EQ(JointTrajectory{}.duration(), 0.0);
}

TEST(JointTrajectory, InterpolatesLinearlyAndClampsToTheEnds) {
  const JointTrajectory trajectory = threeWaypoints();
  EXPECT_TRUE(trajectory.positionAt(0.5).isApprox(vec(0.0, 1.0)));
  EXPECT_TRUE(trajectory.positionAt(1.0).isApprox(vec(0.5, 1.0)));
  EXPECT_TRUE(trajectory.positionAt(1.5).isApprox(vec(1.0, 1.0)));
  EXPECT_TRUE(trajectory.positionAt(3.0).isApprox(vec(2.5, -0.5)));
  EXPECT_EQ(trajectory.positionAt(-10.0), vec(0.0, 1.0));
  EXPECT_EQ(trajectory.positionAt(0.0), vec(0.0, 1.0));
  EXPECT_EQ(trajectory.positionAt(100.0), vec(3.0, -1.0));
  EXPECT_EQ(trajectory.positionAt(3.5), vec(3.0, -1.0));
  EXPECT_THROW(trajectory.positionAt(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(JointTrajectory{}.positionAt(0.0), InvalidArgument);
}

TEST(JointTrajectory, InterpolatesTheGripperOpeningOrFallsBack) {
  JointTrajectory trajectory = threeWaypoints();
  EXPECT_EQ(trajectory.openingAt(1.0, 0.07), 0.07);
  trajectory.gripper_openings = {0.1, 0.0, 0.04};
  EXPECT_DOUBLE_EQ(trajectory.openingAt(1.0, 0.07), 0.05);
  EXPECT_DOUBLE_EQ(trajectory.openingAt(2.5, 0.07), 0.02);
  EXPECT_DOUBLE_EQ(trajectory.openingAt(0.0, 0.07), 0.1);
  EXPECT_DOUBLE_EQ(trajectory.openingAt(9.0, 0.07), 0.04);
}

TEST(JointTrajectory, ValidationNamesTheOffendingField) {
  JointTrajectory trajectory = threeWaypoints();
  EXPECT_NO_THROW(trajectory.requireValid(2, "trajectory"));
  expectInvalid(JointTrajectory{}, 2, "trajectory.times");

  trajectory = threeWaypoints();
  trajectory.times.push_back(3.0);
  trajectory.positions.push_back(vec(0, 0));
  expectInvalid(trajectory, 2, "trajectory.times[3]");  // 3.0 does not follow 3.5

  trajectory = threeWaypoints();
  trajectory.times[1] = trajectory.times[0];
  expectInvalid(trajectory, 2, "trajectory.times[1]");  // equal times are not increasing

  trajectory = threeWaypoints();
  trajectory.times[0] = -0.1;
  expectInvalid(trajectory, 2, "trajectory.times[0]");

  trajectory = threeWaypoints();
  trajectory.times[2] = std::numeric_limits<double>::infinity();
  expectInvalid(trajectory, 2, "trajectory.times[2]");

  trajectory = threeWaypoints();
  trajectory.positions.pop_back();
  expectInvalid(trajectory, 2, "trajectory.positions");

  trajectory = threeWaypoints();
  trajectory.positions[1] = Eigen::VectorXd::Zero(3);
  expectInvalid(trajectory, 2, "trajectory.positions[1]");

  trajectory = threeWaypoints();
  trajectory.positions[2][0] = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(trajectory, 2, "trajectory.positions[2]");

  trajectory = threeWaypoints();
  trajectory.gripper_openings = {0.1, 0.2};
  expectInvalid(trajectory, 2, "trajectory.gripper_openings");

  trajectory.gripper_openings = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.2};
  expectInvalid(trajectory, 2, "trajectory.gripper_openings[1]");

  // Another argument name is carried through.
  try {
    threeWaypoints().requireValid(3, "plan.path");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), "plan.path.positions[0]");
  }
}

TEST(JointTrajectory, ReversedRunsThePathBackwardsFromTheSameStartTime) {
  JointTrajectory t;
  t.times = {0.5, 1.0, 2.5};
  t.positions = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 3)};
  t.gripper_openings = {0.01, 0.02, 0.03};
  const JointTrajectory r = t.reversed();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_DOUBLE_EQ(r.times[0], 0.5);
  EXPECT_DOUBLE_EQ(r.times[1], 2.0);
  EXPECT_DOUBLE_EQ(r.times[2], 2.5);
  EXPECT_TRUE(r.positions[0].isApprox(Eigen::Vector2d(3, 3)));
  EXPECT_TRUE(r.positions[2].isApprox(Eigen::Vector2d(0, 0)));
  EXPECT_DOUBLE_EQ(r.gripper_openings[0], 0.03);
  EXPECT_DOUBLE_EQ(r.duration(), t.duration());
  // Halfway back in time is where the forward path was halfway.
  EXPECT_TRUE(r.positionAt(2.5 - 0.75).isApprox(t.positionAt(1.25)));
  EXPECT_NO_THROW(r.requireValid(2, "r"));
}

}  // namespace
}  // namespace decant
