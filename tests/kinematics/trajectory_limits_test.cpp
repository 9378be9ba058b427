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

}  // namespace
}  // namespace decant
