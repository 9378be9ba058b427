#include "decant/kinematics/trajectory_limits.hpp"

#include "decant/core/error.hpp"
#include "decant/model/model_library.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

KinematicModel iiwa() { return KinematicModel(ModelLibrary().robot("iiwa14")); }

TEST(TrajectoryLimits, FindsTheFirstSegmentAndJointBeyondItsVelocityLimit) {
  const KinematicModel model = iiwa();
  const Eigen::VectorXd q0 = model.midConfiguration();
  Eigen::VectorXd q1 = q0, q2 = q0;
  q1[0] += 0.10;  // 1 rad/s over 0.1 s: joint 1's limit is 1.4835 rad/s
  q2 = q1;
  q2[2] += 0.20;  // 2 rad/s over the next 0.1 s: joint 3's limit is 1.7453 rad/s
  q2[5] += 0.25;  // 2.5 rad/s: joint 6's limit is 2.2689 rad/s, later in the same segment
  JointTrajectory t;
  t.times = {0.0, 0.1, 0.2};
  t.positions = {q0, q1, q2};
  const auto violation = findVelocityLimitViolation(model, t);
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->joint, "iiwa_joint_3");
  EXPECT_EQ(violation->variable, 2);
  EXPECT_NEAR(violation->velocity, 2.0, 1e-9);
  EXPECT_NEAR(violation->limit, 1.7453, 1e-9);
  EXPECT_NEAR(violation->time, 0.1, 1e-12);
  EXPECT_EQ(violation->message(),
            "joint 'iiwa_joint_3' would move at 2 rad/s from t = 0.100 s, beyond its velocity limit 1.75 rad/s");
  // Slowed to twice the time, it complies; moving backwards counts the same.
  t.times = {0.0, 0.2, 0.4};
  EXPECT_FALSE(findVelocityLimitViolation(model, t).has_value());
  t.positions = {q2, q1, q0};
  t.times = {0.0, 0.1, 0.2};
  EXPECT_EQ(findVelocityLimitViolation(model, t)->joint, "iiwa_joint_3");
}

TEST(TrajectoryLimits, JointsWithoutALimitAreNotHeldAndBadInputIsRefused) {
  RobotModel robot = ModelLibrary().robot("iiwa14");
  robot.joints[static_cast<std::size_t>(robot.jointIndex("iiwa_joint_1"))].max_velocity = 0.0;  // the URDF gave none
  const KinematicModel model(robot);
  const Eigen::VectorXd q0 = model.midConfiguration();
  Eigen::VectorXd q1 = q0;
  q1[0] += 10.0;
  JointTrajectory t;
  t.times = {0.0, 0.1};
  t.positions = {q0, q1};
  EXPECT_FALSE(findVelocityLimitViolation(model, t).has_value());
  t.positions[1] = Eigen::VectorXd::Zero(3);
  try {
    findVelocityLimitViolation(model, t);
    FAIL() << "a wrong-sized waypoint was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(e.argument().find("trajectory"), std::string::npos) << e.what();
  }
  t.positions[1] = q1;
  EXPECT_THROW(findVelocityLimitViolation(model, t, -1.0), InvalidArgument);
}

/// Largest ratio of a joint's velocity change across a waypoint (rest before and after) to
/// acceleration * the mean duration of the segments either side.
double worstAccelerationRatio(const JointTrajectory& t, const Eigen::VectorXd& limit) {
  double worst = 0.0;
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double before = i > 0 ? t.times[i] - t.times[i - 1] : 0.0;
    const double after = i + 1 < n ? t.times[i + 1] - t.times[i] : 0.0;
    for (int j = 0; j < limit.size(); ++j) {
      const double v0 = i > 0 ? (t.positions[i][j] - t.positions[i - 1][j]) / before : 0.0;
      const double v1 = i + 1 < n ? (t.positions[i + 1][j] - t.positions[i][j]) / after : 0.0;
      worst = std::max(worst, std::abs(v1 - v0) / (limit[j] * 0.5 * (before + after)));
    }
  }
  return worst;
}

TEST(TrajectoryLimits, AccelerationLimitsRampAStraightMoveNearTheTrapezoidsTime) {
  // One joint 1 rad at 1 rad/s from rest to rest: at 2 rad/s^2 the fastest profile (a trapezoid)
  // takes 1 / 1 + 1 / 2 = 1.5 s.
  JointTrajectory t;
  t.times = {0.0, 1.0};
  t.positions = {Eigen::VectorXd::Zero(2), Eigen::Vector2d(1.0, 0.0)};
  t.gripper_openings = {0.08, 0.02};
  const Eigen::Vector2d limit(2.0, 2.0);
  const JointTrajectory ramped = limitAccelerations(t, limit, 0.02);
  EXPECT_NO_THROW(ramped.requireValid(2, "ramped"));
  EXPECT_EQ(ramped.size(), 51u);
  EXPECT_TRUE(ramped.positions.front().isApprox(t.positions.front()));
  EXPECT_TRUE(ramped.positions.back().isApprox(t.positions.back()));
  EXPECT_LE(worstAccelerationRatio(ramped, limit), 1.0 + 1e-6);
  EXPECT_GT(ramped.duration(), 1.5 * 0.95);  // the discrete second difference allows a little less
  EXPECT_LT(ramped.duration(), 1.5 * 1.2);
  // Never faster than the input anywhere: every piece at most 1 rad/s.
  for (std::size_t k = 0; k + 1 < ramped.size(); ++k)
    EXPECT_LE(std::abs(ramped.positions[k + 1][0] - ramped.positions[k][0]) / (ramped.times[k + 1] - ramped.times[k]),
              1.0 + 1e-9);
  ASSERT_EQ(ramped.gripper_openings.size(), ramped.size());
  EXPECT_NEAR(ramped.gripper_openings[25], 0.05, 1e-12);
  // A generous limit leaves the timing as it was, bar the ramps at either end.
  EXPECT_LT(limitAccelerations(t, Eigen::Vector2d(1e3, 1e3)).duration(), 1.01);
}

TEST(TrajectoryLimits, AccelerationLimitsSlowASharpCornerAndRefuseBadLimits) {
  JointTrajectory t;  // out along joint 1, back along joint 2: a right-angle corner at full speed
  t.times = {0.0, 0.5, 1.0};
  t.positions = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.5, 0), Eigen::Vector2d(0.5, 0.5)};
  const Eigen::Vector2d limit(3.0, 3.0);
  EXPECT_GT(worstAccelerationRatio(t, limit), 1.0);
  const JointTrajectory ramped = limitAccelerations(t, limit);
  EXPECT_LE(worstAccelerationRatio(ramped, limit), 1.0 + 1e-6);
  EXPECT_GT(ramped.duration(), t.duration());
  // The corner is a waypoint of the result.
  bool corner = false;
  for (const Eigen::VectorXd& q : ramped.positions) corner = corner || q.isApprox(t.positions[1], 1e-12);
  EXPECT_TRUE(corner);
  EXPECT_THROW(limitAccelerations(t, Eigen::Vector2d(3.0, 0.0)), InvalidArgument);
  EXPECT_THROW(limitAccelerations(t, Eigen::Vector3d(3.0, 3.0, 3.0)), InvalidArgument);
  EXPECT_THROW(limitAccelerations(t, limit, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace decant
