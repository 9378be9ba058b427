#include "decant/sim/physics_arm.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/model/model_library.hpp"
#include "decant/learners/termination.hpp"
#include "decant/planners/ompl_planner.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/planner_context.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

namespace decant {
namespace {

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

std::shared_ptr<const KinematicModel> arm(const std::string& name) {
  return std::make_shared<const KinematicModel>(library().robot(name));
}

const Pose kBase(Eigen::Translation3d(0.1, -0.2, 0.7));

/// Joint configuration halfway between mid-limits and `towards` (a fraction of the range).
Eigen::VectorXd configuration(const KinematicModel& model, double fraction) {
  Eigen::VectorXd q = model.midConfiguration();
  for (int j = 0; j < model.dof(); ++j)
    if (std::isfinite(model.upperLimits()[j])) q[j] += fraction * (model.upperLimits()[j] - q[j]);
  return q;
}

/// A straight joint-space move from `from` to `to` whose speed rises and falls as a cosine (a
/// smooth start and stop), peaking at `share` of every joint's velocity limit; `waypoints` + 1
/// samples. With smooth = false the speed is constant (a velocity step at either end).
JointTrajectory move(const KinematicModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                     double share, bool smooth = true, int waypoints = 40) {
  double duration = 0.0;
  const std::vector<int> joints = model.robot().armJoints();
  for (int j = 0; j < model.dof(); ++j)
    duration = std::max(duration, std::abs(to[j] - from[j]) /
                                      (share * model.robot().joints[static_cast<std::size_t>(joints[static_cast<std::size_t>(j)])].max_velocity));
  if (smooth) duration *= kPi / 2.0;  // the cosine's peak speed is pi / 2 times its mean
  JointTrajectory t;
  for (int k = 0; k <= waypoints; ++k) {
    const double tau = static_cast<double>(k) / waypoints;
    const double s = smooth ? 0.5 * (1.0 - std::cos(kPi * tau)) : tau;
    t.times.push_back(tau * duration);
    t.positions.push_back(from + s * (to - from));
  }
  return t;
}

TEST(PhysicsArm, TheMultibodyMatchesDecantsForwardKinematicsOnEveryShippedArm) {
  for (const std::string& name : library().robotNames()) {
    SCOPED_TRACE(name);
    const auto model = arm(name);
    RandomStream random(7);
    KinematicData data(*model);
    for (int trial = 0; trial < 5; ++trial) {
      PhysicsWorld world;
      const Eigen::VectorXd q = model->randomConfiguration(random);
      const double opening = model->robot().gripper ? 0.5 * (model->robot().gripper->min_opening + model->robot().gripper->max_opening) : 0.0;
      PhysicsArm physics(world, model, kBase, q, opening);
      forwardKinematics(*model, data, q, opening);
      int checked = 0;
      for (std::size_t l = 0; l < model->robot().links.size(); ++l) {
        const int body = physics.linkBody(model->robot().links[l].name);
        if (body < 0 || !world.active(body)) continue;
        const Pose expected = kBase * data.link_poses[l];
        const Pose actual = world.bodyPose(body);
        EXPECT_LT((actual.translation() - expected.translation()).norm(), 1e-9) << model->robot().links[l].name;
        EXPECT_LT((actual.linear() - expected.linear()).norm(), 1e-9) << model->robot().links[l].name;
        ++checked;
      }
      EXPECT_GT(checked, model->dof());
      EXPECT_LT((physics.jointPositions() - q).norm(), 1e-12);
      EXPECT_NEAR(physics.gripperOpening(), opening, 1e-12);
    }
  }
}

TEST(PhysicsArm, HoldsItsConfigurationAgainstGravity) {
  for (const std::string& name : library().robotNames()) {
    SCOPED_TRACE(name);
    const auto model = arm(name);
    PhysicsWorld world;
    const Eigen::VectorXd q = configuration(*model, 0.3);
    PhysicsArm physics(world, model, kBase, q, 0.04);
    physics.setArmReference(q, Eigen::VectorXd::Zero(model->dof()));
    for (int k = 0; k < 500; ++k) physics.step();
    EXPECT_LT((physics.jointPositions() - q).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_LT(physics.jointVelocities().cwiseAbs().maxCoeff(), 1e-3);
    // Gravity loads the shoulder: some motor carries a torque, unless springs carry the arm.
    if (model->robot().counterbalanced) EXPECT_LT(physics.jointEfforts().cwiseAbs().maxCoeff(), 0.1);
    else EXPECT_GT(physics.jointEfforts().cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(PhysicsArm, TracksATrajectoryTimedWithinItsLimits) {
  for (const std::string& name : library().robotNames()) {
    SCOPED_TRACE(name);
    const auto model = arm(name);
    PhysicsWorld world;
    const Eigen::VectorXd from = configuration(*model, 0.1), to = configuration(*model, 0.5);
    PhysicsArm physics(world, model, kBase, from, 0.04);
    const JointTrajectory trajectory = move(*model, from, to, 0.5);
    const TrackingResult result = physics.track(trajectory, 0.3);
    ASSERT_TRUE(result.ok) << result.reason;
    EXPECT_LT(result.max_tracking_error, 0.03);
    EXPECT_LT(result.final_error, 2e-3);
    EXPECT_NEAR(result.seconds, trajectory.duration() + 0.3, 2 * world.options().time_step);
    EXPECT_LT((physics.jointPositions() - to).cwiseAbs().maxCoeff(), 2e-3);
  }
}

TEST(PhysicsArm, ATrajectoryFasterThanAJointsVelocityLimitFailsNamingTheJointBeforeMoving) {
  const auto model = arm("iiwa14");
  PhysicsWorld world;
  const Eigen::VectorXd from = configuration(*model, 0.1);
  PhysicsArm physics(world, model, kBase, from, 0.04);
  Eigen::VectorXd to = from;
  to[3] += 0.5;  // iiwa_joint_4's limit is 1.309 rad/s: 0.5 rad in 0.25 s asks 2 rad/s
  JointTrajectory trajectory;
  trajectory.times = {0.0, 0.25};
  trajectory.positions = {from, to};
  const TrackingResult result = physics.track(trajectory);
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.joint, model->jointNames()[3]);
  EXPECT_NE(result.reason.find("velocity limit"), std::string::npos) << result.reason;
  EXPECT_NE(result.reason.find(model->jointNames()[3]), std::string::npos) << result.reason;
  EXPECT_EQ(world.steps(), 0);
  // Timed within the limit, the same move runs.
  EXPECT_TRUE(physics.track(move(*model, from, to, 0.9)).ok);
}

TEST(PhysicsArm, AJointPastItsEffortLimitFailsNamingTheJoint) {
  RobotModel weak = library().robot("iiwa14");
  const std::string shoulder = "iiwa_joint_2";
  weak.joints[static_cast<std::size_t>(weak.jointIndex(shoulder))].max_effort = 5.0;  // 320 N m in the URDF
  const auto model = std::make_shared<const KinematicModel>(weak);
  PhysicsWorld world;
  Eigen::VectorXd from = Eigen::VectorXd::Zero(model->dof()), to = from;
  to[1] = 1.2;  // lifting the whole arm sideways needs far more than 5 N m
  PhysicsArm physics(world, model, kBase, from, 0.04);
  const TrackingResult result = physics.track(move(*model, from, to, 0.5));
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.joint, shoulder);
  EXPECT_NE(result.reason.find("effort at the limit"), std::string::npos) << result.reason;

  // With the URDF's effort the same move is followed.
  PhysicsWorld world2;
  PhysicsArm strong(world2, arm("iiwa14"), kBase, from, 0.04);
  EXPECT_TRUE(strong.track(move(*model, from, to, 0.5)).ok);
}

TEST(PhysicsArm, AVelocityStepNoDriveCanGiveFailsAtTheJointThatSaturates) {
  // Constant speed from rest asks for infinite acceleration: the UR5e's shoulder lift (150 N m,
  // carrying the arm held out) lags at once. The same move with a smooth start is followed.
  const auto model = arm("ur5e");
  PhysicsWorld world;
  const Eigen::VectorXd from = configuration(*model, 0.1), to = configuration(*model, 0.5);
  PhysicsArm physics(world, model, kBase, from, 0.04);
  const TrackingResult step = physics.track(move(*model, from, to, 0.5, /*smooth=*/false));
  EXPECT_FALSE(step.ok);
  EXPECT_EQ(step.joint, "shoulder_lift_joint") << step.reason;
  PhysicsWorld world2;
  PhysicsArm smooth(world2, model, kBase, from, 0.04);
  EXPECT_TRUE(smooth.track(move(*model, from, to, 0.5)).ok);
}

/// The iiwa14 with its tool pointing down over a 0.3 kg box (50 mm across the fingers) standing
/// on a narrow pedestal; closes with `force` [N], then lifts the shoulder. Returns how far the box
/// rose [m] and how far it moved in the tool frame [m].
struct LiftOutcome {
  double rise = 0.0, shift = 0.0, opening = 0.0, squeeze = 0.0;
};
LiftOutcome closeAndLift(double force) {
  const auto model = arm("iiwa14");
  PhysicsWorld world;
  Eigen::VectorXd q(7);
  q << 0, 0.5, 0, -1.6, 0, 1.04, 0;  // tool z (the approach) straight down at about (0.547, 0, 0.296)
  PhysicsArm physics(world, model, Pose::Identity(), q, 0.09);
  const Pose tool = physics.toolPose();
  EXPECT_LT((tool.linear().col(2) - Vec3(0, 0, -1)).norm(), 0.01);
  const Vec3 centre = tool.translation();
  world.addStaticBody("pedestal", {{"p", Shape::box(0.02, 0.02, 0.1), Pose::Identity()}},
                      Pose(Eigen::Translation3d(centre + Vec3(0, 0, -0.03 - 0.05))));
  const int box = world.addRigidBody("box", {{"b", Shape::box(0.03, 0.05, 0.06), Pose::Identity()}},
                                     Pose(Eigen::Translation3d(centre)), 0.3);
  physics.setArmReference(q, Eigen::VectorXd::Zero(7));
  physics.setGripperReference(0.0, 0.05, force);
  for (int k = 0; k < 600; ++k) physics.step();  // 1.2 s: the fingers close on the box
  LiftOutcome out;
  out.opening = physics.gripperOpening();
  out.squeeze = physics.gripperForce();
  const Pose box_in_tool = physics.toolPose().inverse() * world.bodyPose(box);
  const double z0 = world.bodyPose(box).translation().z();
  Eigen::VectorXd up = q;
  up[1] = 0.3;
  up[3] = -1.75;
  EXPECT_TRUE(physics.track(move(*model, q, up, 0.3), 0.2).ok);
  out.rise = world.bodyPose(box).translation().z() - z0;
  out.shift = ((physics.toolPose().inverse() * world.bodyPose(box)).translation() - box_in_tool.translation()).norm();
  return out;
}

TEST(PhysicsArm, FingersCloseOnABoxAndCarryItByFrictionWhenTheySqueezeHardEnough) {
  // Pads (0.8) on the box (0.6): mu = 0.48 per contact; a 0.3 kg box weighs 2.94 N.
  const LiftOutcome firm = closeAndLift(20.0);  // carries up to 2 * 0.48 * 20 = 19 N
  EXPECT_NEAR(firm.opening, 0.05, 2e-3);        // the fingers stopped at the box
  EXPECT_NEAR(firm.squeeze, 20.0, 1.0);         // a stalled drive pushes at its force
  EXPECT_GT(firm.rise, 0.03);
  EXPECT_LT(firm.shift, 3e-3);
  const LiftOutcome weak = closeAndLift(1.0);  // carries 0.96 N at most: the box slips out
  EXPECT_NEAR(weak.opening, 0.05, 2e-3);
  EXPECT_LT(weak.rise, 0.01);
  EXPECT_GT(weak.shift, 0.02);
}

TEST(PhysicsArm, ThePlannersPathsRunOnEveryShippedArm) {
  // The path planner's timing (each joint within its velocity limit times speed_scale) held to the
  // drives' real effort limits: a free-space move from every arm's default scene.
  for (const std::string& name : library().robotNames()) {
    SCOPED_TRACE(name);
    const SceneModel scene = library().scene(name + "_default");
    const auto model = arm(name);
    const Situation situation = situationFromScene(scene, library(), *model);
    PlannerContext context(model);
    context.setSituation(situation);
    Pose target = context.toolPose(situation.joints);
    target.translation() += Vec3(0.0, 0.2, 0.1);
    PathRequest request;
    request.target = target;
    request.method = PathMethod::Hermite;
    request.situation = situation;
    const PathPlan plan = PathPlanner(context).solve(request, Termination{});
    ASSERT_TRUE(plan.ok()) << plan.report.message;
    PhysicsWorld world;
    PhysicsArm physics(world, model, situation.base_pose, situation.joints, situation.gripper_opening);
    const TrackingResult result = physics.track(plan.trajectory, 0.2);
    EXPECT_TRUE(result.ok) << result.reason;
    EXPECT_LT(result.final_error, 2e-3);
    std::printf("%s: %.2f s, max tracking error %.4f rad, final %.5f rad\n", name.c_str(), plan.trajectory.duration(),
                result.max_tracking_error, result.final_error);
  }
}

TEST(PhysicsArm, TheJointPathTimingRunsOnEveryShippedArm) {
  // The OMPL fallback's timing (timeJointPath: speed_scale of the velocity limits, within
  // joint_acceleration) over a polyline with a corner, from rest to rest.
  for (const std::string& name : library().robotNames()) {
    SCOPED_TRACE(name);
    const auto model = arm(name);
    const Eigen::VectorXd a = configuration(*model, 0.0), c = configuration(*model, 0.4);
    Eigen::VectorXd b = 0.5 * (a + c);
    b[0] += 0.4;
    b[1] -= 0.2;
    const JointTrajectory trajectory = timeJointPath(*model, {a, b, c}, OmplParameters{});
    PhysicsWorld world;
    PhysicsArm physics(world, model, kBase, a, 0.04);
    const TrackingResult result = physics.track(trajectory, 0.3);
    EXPECT_TRUE(result.ok) << result.reason;
    EXPECT_LT(result.final_error, 2e-3);
    std::printf("%s: %.2f s, max tracking error %.4f rad\n", name.c_str(), trajectory.duration(), result.max_tracking_error);
  }
}

TEST(PhysicsArm, TheSameCommandsGiveTheSameMotionBitForBit) {
  const auto run = [] {
    const auto model = arm("panda");
    PhysicsWorld world;
    const Eigen::VectorXd from = configuration(*model, 0.0), to = configuration(*model, 0.4);
    PhysicsArm physics(world, model, kBase, from, 0.02);
    physics.track(move(*model, from, to, 0.8), 0.05);
    return physics.jointPositions();
  };
  const Eigen::VectorXd a = run(), b = run();
  for (int j = 0; j < a.size(); ++j) EXPECT_EQ(a[j], b[j]);
}

TEST(PhysicsArm, RefusesMisuseNamingTheArgument) {
  const auto model = arm("iiwa14");
  PhysicsWorld world;
  const Eigen::VectorXd q = model->midConfiguration();
  const auto argumentOf = [](const auto& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("nothing thrown");
  };
  EXPECT_EQ(argumentOf([&] { PhysicsArm a(world, nullptr, kBase, q, 0.0); }), "model");
  EXPECT_EQ(argumentOf([&] { PhysicsArm a(world, model, kBase, Eigen::VectorXd::Zero(3), 0.0); }), "joints");
  PhysicsArmOptions bad;
  bad.position_gain = -1.0;
  EXPECT_EQ(argumentOf([&] { PhysicsArm a(world, model, kBase, q, 0.0, bad); }), "options.position_gain");
  PhysicsArm physics(world, model, kBase, q, 0.0);
  EXPECT_EQ(argumentOf([&] { PhysicsArm again(world, model, kBase, q, 0.0); }), "model");  // its links are taken
  EXPECT_EQ(argumentOf([&] { physics.setArmReference(q, Eigen::VectorXd::Zero(2)); }), "velocity");
  EXPECT_EQ(argumentOf([&] { physics.setGripperReference(0.02, 0.0, 10.0); }), "speed");
  EXPECT_EQ(argumentOf([&] { physics.linkPose("no_such_link"); }), "link");
}

}  // namespace
}  // namespace decant
