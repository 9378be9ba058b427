// Dense re-checking of trajectories in the validation world: sweeps through thin obstacles that
// the waypoints miss, the time and pair of the first hit, and the 5 mm / 1 degree sampling.

#include "decant/validation/validation_world.hpp"

#include "decant/collision/collision_world.hpp"

#include "validation_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

using test::at;
using test::named;
using test::q2;

/// The default joint step (TrajectoryCheckOptions): 1 degree.
constexpr double kDegree = 0.017453292519943295;

/// A trajectory through the given waypoints at times 0, 1, 2, ...
JointTrajectory through(const std::vector<Eigen::VectorXd>& waypoints) {
  JointTrajectory trajectory;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    trajectory.times.push_back(static_cast<double>(i));
    trajectory.positions.push_back(waypoints[i]);
  }
  return trajectory;
}

/// The arm with a 4 mm plate standing radially at azimuth `angle`, across link2's sweep at
/// shoulder height (radii 0.5 to 0.9), in either world.
template <typename World>
World& withPlate(World& world, double angle) {
  const Pose plate = makePose(Vec3(0.7 * std::cos(angle), 0.7 * std::sin(angle), test::kArmShoulder), Vec3(0, 0, angle));
  world.addObject("plate", {named("sheet", Shape::box(0.4, 0.004, 0.1))}, plate);
  return world;
}

TEST(TrajectoryCheck, CatchesASweepThroughAThinObstacleBetweenWaypoints) {
  ValidationWorld world(test::armRobot());
  constexpr double kPlateAngle = 0.8;
  withPlate(world, kPlateAngle);
  const JointTrajectory trajectory = through({q2(0.0, 0.0), q2(0.3, 0.0), q2(1.3, 0.0), q2(1.5, 0.0)});
  // No waypoint touches the plate.
  for (const auto& q : trajectory.positions) EXPECT_FALSE(world.inCollision(q)) << q.transpose();

  const TrajectoryCheck check = world.checkTrajectory(trajectory);
  ASSERT_FALSE(check.valid);
  // Link2 (radius 0.03, out to 0.8 m) reaches the plate (half thickness 2 mm) about
  // asin(0.032 / 0.8) = 0.04 rad before the plate's azimuth: in the second segment, t = 1 + (q - 0.3).
  EXPECT_GT(check.first_invalid_time, 1.0);
  EXPECT_LT(check.first_invalid_time, 2.0);
  EXPECT_NEAR(check.first_invalid_time, 1.0 + (kPlateAngle - 0.3) - 0.04, 0.03);
  EXPECT_TRUE((check.body_a == "link2" && check.body_b == "plate") || (check.body_a == "plate" && check.body_b == "link2"))
      << check.body_a << " " << check.body_b;
  EXPECT_GT(check.penetration_depth, 0.0);
  EXPECT_LT(check.penetration_depth, 0.01);  // caught within one small step of first contact

  // Checking the waypoints alone misses it.
  TrajectoryCheckOptions coarse;
  coarse.max_joint_step = 10.0;
  coarse.max_tool_step = 10.0;
  const TrajectoryCheck sparse = world.checkTrajectory(trajectory, coarse);
  EXPECT_TRUE(sparse.valid);
  EXPECT_EQ(sparse.states_checked, 4u);
}

TEST(TrajectoryCheck, FirstInvalidTimeFollowsTheObstacle) {
  for (const double angle : {0.5, 1.0, 2.2}) {
    ValidationWorld world(test::armRobot());
    withPlate(world, angle);
    const TrajectoryCheck check = world.checkTrajectory(through({q2(0.0, 0.0), q2(2.5, 0.0)}));
    ASSERT_FALSE(check.valid) << angle;
    EXPECT_NEAR(check.first_invalid_time, (angle - 0.04) / 2.5, 0.03 / 2.5) << angle;
  }
}

TEST(TrajectoryCheck, BothWorldsAnswerTheSameSweepThroughTheSharedInterface) {
  // One builder and one check over CollisionScene serve the FCL planning world and the Bullet
  // validation world; built alike, they find the same first hit of the same pair.
  CollisionWorld fcl(test::armRobot());
  ValidationWorld bullet(test::armRobot());
  const JointTrajectory trajectory = through({q2(0.0, 0.0), q2(2.5, 0.0)});
  std::vector<TrajectoryCheck> checks;
  for (CollisionScene* world : {static_cast<CollisionScene*>(&fcl), static_cast<CollisionScene*>(&bullet)}) {
    withPlate(*world, 1.0);
    KinematicData scratch(world->model());
    checks.push_back(checkTrajectory(*world, scratch, trajectory));
  }
  for (const TrajectoryCheck& check : checks) {
    ASSERT_FALSE(check.valid);
    EXPECT_NEAR(check.first_invalid_time, (1.0 - 0.04) / 2.5, 0.03 / 2.5);
    EXPECT_TRUE((check.body_a == "link2" && check.body_b == "plate") || (check.body_a == "plate" && check.body_b == "link2"))
        << check.body_a << " " << check.body_b;
  }
  EXPECT_EQ(checks[0].states_checked, checks[1].states_checked);
  EXPECT_DOUBLE_EQ(checks[0].first_invalid_time, checks[1].first_invalid_time);
  // The member function of the validation world is the same check.
  ValidationWorld again(test::armRobot());
  withPlate(again, 1.0);
  EXPECT_DOUBLE_EQ(again.checkTrajectory(trajectory).first_invalid_time, checks[1].first_invalid_time);
}

TEST(TrajectoryCheck, AValidTrajectoryIsValid) {
  ValidationWorld world(test::armRobot());
  withPlate(world, -1.0);
  const TrajectoryCheck check = world.checkTrajectory(through({q2(0.0, 0.0), q2(1.0, 0.5), q2(0.5, -0.5)}));
  EXPECT_TRUE(check.valid);
  EXPECT_TRUE(check.body_a.empty());
  EXPECT_EQ(check.penetration_depth, 0.0);
  EXPECT_GT(check.states_checked, 3u);
}

TEST(TrajectoryCheck, AStartInCollisionIsReportedAtTheStart) {
  ValidationWorld world(test::armRobot());
  withPlate(world, 0.0);
  JointTrajectory trajectory = through({q2(0.0, 0.0), q2(-1.0, 0.0)});
  trajectory.times = {0.5, 1.5};
  const TrajectoryCheck check = world.checkTrajectory(trajectory);
  EXPECT_FALSE(check.valid);
  EXPECT_EQ(check.first_invalid_time, 0.5);
  EXPECT_EQ(check.states_checked, 1u);
}

TEST(TrajectoryCheck, JointStepBoundsTheSamplingWhenTheToolBarelyMoves) {
  // Link2 folded back to 3.0 rad puts the tool frame 4 mm from joint 1's axis: turning joint 1 by
  // 1 rad moves the tool 4 mm, so the 1 degree joint step sets the count: ceil(1 / 1 deg) = 58.
  ValidationWorld world(test::armRobot());
  world.allowed().setAllowed("base", "link2");  // folded, link2 rests on the column
  const TrajectoryCheck check = world.checkTrajectory(through({q2(0.0, 3.0), q2(1.0, 3.0)}));
  EXPECT_TRUE(check.valid);
  EXPECT_EQ(check.states_checked, 1u + static_cast<std::size_t>(std::ceil(1.0 / kDegree)));
}

TEST(TrajectoryCheck, ToolStepBoundsTheSamplingWhenTheToolMovesFar) {
  // Joint 1 by 1 rad with the arm stretched: the tool runs 0.8 m along an arc; at most 5 mm per
  // step needs at least 160 steps; chord-based bisection may double that, never more.
  ValidationWorld world(test::armRobot());
  const TrajectoryCheck check = world.checkTrajectory(through({q2(0.0, 0.0), q2(1.0, 0.0)}));
  EXPECT_TRUE(check.valid);
  const auto minimum = 1u + static_cast<std::size_t>(std::ceil(0.8 / 0.005));
  EXPECT_GE(check.states_checked, minimum);
  EXPECT_LE(check.states_checked, 2 * minimum);

  // A coarser tool step samples less.
  TrajectoryCheckOptions options;
  options.max_tool_step = 0.05;
  const TrajectoryCheck coarse = world.checkTrajectory(through({q2(0.0, 0.0), q2(1.0, 0.0)}), options);
  EXPECT_GE(coarse.states_checked, 1u + static_cast<std::size_t>(std::ceil(1.0 / kDegree)));
  EXPECT_LT(coarse.states_checked, check.states_checked);
}

TEST(TrajectoryCheck, SegmentsShareTheirWaypoints) {
  ValidationWorld world(test::armRobot());
  world.allowed().setAllowed("base", "link2");
  const TrajectoryCheck one = world.checkTrajectory(through({q2(0.0, 3.0), q2(1.0, 3.0)}));
  const TrajectoryCheck two = world.checkTrajectory(through({q2(0.0, 3.0), q2(1.0, 3.0), q2(0.0, 3.0)}));
  EXPECT_EQ(two.states_checked, 2 * one.states_checked - 1);
}

TEST(TrajectoryCheck, ErrorsNameTheArgument) {
  ValidationWorld world(test::armRobot());
  JointTrajectory trajectory = through({q2(0.0, 0.0), q2(1.0, 0.0)});
  TrajectoryCheckOptions options;
  options.max_tool_step = 0.0;
  test::expectInvalidArgument([&] { world.checkTrajectory(trajectory, options); }, "options.max_tool_step");
  options = {};
  options.max_joint_step = std::nan("");
  test::expectInvalidArgument([&] { world.checkTrajectory(trajectory, options); }, "options.max_joint_step");
  trajectory.positions[1] = Eigen::VectorXd::Zero(3);
  test::expectInvalidArgument([&] { world.checkTrajectory(trajectory); }, "trajectory.positions[1]");
  test::expectInvalidArgument([&] { world.checkTrajectory(JointTrajectory{}); }, "trajectory.times");
}

}  // namespace
}  // namespace decant
