#include "decant/kinematics/kinematic_data.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "test_robots.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <string>

// Counts heap allocations in this test binary, so the no-allocation promise of KinematicData is
// checked rather than assumed. Eigen allocates with malloc and libstdc++'s operator new calls it too,
// so interposing glibc's malloc sees both. AddressSanitizer owns malloc itself: no counting there.
#if defined(__SANITIZE_ADDRESS__)
#define DECANT_COUNT_ALLOCATIONS 0
#else
#define DECANT_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#if DECANT_COUNT_ALLOCATIONS
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace decant {
namespace {

/// Agreement with KDL (REFERENCE §6 suggests KDL side by side; DESIGN: implementations checked against each other).
constexpr double kKdlTolerance = 1e-9;
/// Central-difference step for the Jacobian check; truncation ~h^2 and roundoff ~eps/h both stay near 1e-11.
constexpr double kFiniteDifferenceStep = 1e-5;
constexpr int kFkSamples = 10000;

double rotationDistance(const Pose& a, const Pose& b) { return rotationVector(a.linear().transpose() * b.linear()).norm(); }

/// Checks decant FK of every chain link against KDL on random configurations.
void expectFkMatchesKdl(const KinematicModel& model, const KDL::Chain& chain, int samples, std::uint64_t seed) {
  ASSERT_EQ(chain.getNrOfJoints(), static_cast<unsigned>(model.dof()));
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  KinematicData data(model);
  RandomStream random(seed);
  double worst_position = 0.0, worst_rotation = 0.0;
  for (int sample = 0; sample < samples; ++sample) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    forwardKinematics(model, data, q);
    const KDL::JntArray kq = test::toKdl(q);
    for (unsigned segment = 0; segment < chain.getNrOfSegments(); ++segment) {
      KDL::Frame frame;
      ASSERT_GE(kdl_fk.JntToCart(kq, frame, static_cast<int>(segment) + 1), 0);
      const Pose expected = test::fromKdl(frame);
      const int link = model.robot().linkIndex(chain.getSegment(segment).getName());
      const Pose& actual = data.link_poses[static_cast<std::size_t>(link)];
      worst_position = std::max(worst_position, (actual.translation() - expected.translation()).norm());
      worst_rotation = std::max(worst_rotation, rotationDistance(actual, expected));
    }
    // The chain-only pass gives the same tip as the full pass, to the bit.
    const Pose full_tip = data.tip_pose;
    const Pose& chain_tip = tipPose(model, data, q);
    ASSERT_TRUE(chain_tip.matrix() == full_tip.matrix());
  }
  EXPECT_LE(worst_position, kKdlTolerance);
  EXPECT_LE(worst_rotation, kKdlTolerance);
}

TEST(ForwardKinematics, AgreesWithKdlOnShippedRobots) {
  for (const char* name : test::kShippedRobots) {
    SCOPED_TRACE(name);
    const RobotModel robot = test::shippedRobot(name);
    const KDL::Chain chain = test::kdlChain(robot);
    expectFkMatchesKdl(KinematicModel(robot), chain, kFkSamples, 11);
  }
}

/// The URDFs give pi/2 to 12 significant digits: the flange agrees with the exact table to this [m, 1].
constexpr double kDhTolerance = 1e-10;

/// Rotation about x by angle a as a homogeneous transform.
Pose rotX(double a) { return Pose(Eigen::AngleAxisd(a, Vec3::UnitX())); }
/// Rotation about z by angle a.
Pose rotZ(double a) { return Pose(Eigen::AngleAxisd(a, Vec3::UnitZ())); }
/// Translation along x and z.
Pose shift(double x, double z) { return Pose(Eigen::Translation3d(x, 0.0, z)); }

TEST(ForwardKinematics, Ur5eFlangeFollowsThePublishedDhParameters) {
  // Universal Robots' UR5e DH table (standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)).
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  const KinematicModel model(test::shippedRobot("ur5e"));
  KinematicData data(model);
  RandomStream random(31);
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    Pose dh = Pose::Identity();
    for (int i = 0; i < 6; ++i) dh = dh * rotZ(q[i]) * shift(a[i], d[i]) * rotX(alpha[i]);
    forwardKinematics(model, data, q);
    const Pose& flange = data.link_poses[static_cast<std::size_t>(model.robot().linkIndex("tool0"))];
    ASSERT_LT((flange.matrix() - dh.matrix()).cwiseAbs().maxCoeff(), kDhTolerance) << "sample " << sample << "\n"
                                                                              << flange.matrix() << "\n" << dh.matrix();
  }
}

TEST(ForwardKinematics, PandaFlangeFollowsThePublishedModifiedDhParameters) {
  // Franka's Panda table (modified DH: Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)), then the flange.
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  const KinematicModel model(test::shippedRobot("panda"));
  KinematicData data(model);
  RandomStream random(32);
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    Pose dh = Pose::Identity();
    for (int i = 0; i < 7; ++i) dh = dh * rotX(alpha[i]) * shift(a[i], 0.0) * rotZ(q[i]) * shift(0.0, d[i]);
    dh = dh * shift(0.0, 0.107);
    forwardKinematics(model, data, q);
    const Pose& flange = data.link_poses[static_cast<std::size_t>(model.robot().linkIndex("panda_link8"))];
    ASSERT_LT((flange.matrix() - dh.matrix()).cwiseAbs().maxCoeff(), kDhTolerance) << "sample " << sample << "\n"
                                                                              << flange.matrix() << "\n" << dh.matrix();
  }
}

TEST(ForwardKinematics, AgreesWithKdlOnPrismaticAndContinuousJoints) {
  const KinematicModel model(test::mixedArm());
  expectFkMatchesKdl(model, test::kdlChainFromString(test::kMixedArmUrdf, "base", "tool"), 2000, 12);
}

TEST(ForwardKinematics, LinksAboveTheBaseAndHeldJoints) {
  const KinematicModel model(test::mixedArm());
  KinematicData data(model);
  const Eigen::VectorXd q = model.midConfiguration();
  forwardKinematics(model, data, q);
  const RobotModel& robot = model.robot();
  // world is the base's parent through the fixed mount: base pose in world is the mount origin.
  const Pose mount = makePose(Vec3(0.1, -0.2, 0.3), Vec3(0, 0, 0.5));
  const Pose& world = data.link_poses[static_cast<std::size_t>(robot.linkIndex("world"))];
  EXPECT_TRUE(world.isApprox(mount.inverse(), 1e-12));
  EXPECT_TRUE(data.link_poses[static_cast<std::size_t>(model.baseLink())].isApprox(Pose::Identity(), 0.0));
  // camera_pan is off the chain and held at 0 clamped into [0.2, 0.6]; yaw is 0 at mid.
  const Pose& camera = data.link_poses[static_cast<std::size_t>(robot.linkIndex("camera"))];
  const Pose expected = makePose(Vec3(0, 0.1, 0.4), Vec3(0, 0, 0.2));
  EXPECT_TRUE(camera.isApprox(expected, 1e-12)) << toString(camera);
}

/// Finger separation of a robot at an opening: the distance between the finger link origins.
double fingerSeparation(const KinematicModel& model, KinematicData& data, const Eigen::VectorXd& q, double opening) {
  forwardKinematics(model, data, q, opening);
  const auto& fingers = model.robot().gripper->finger_links;
  return (data.link_poses[static_cast<std::size_t>(model.robot().linkIndex(fingers[0]))].translation() -
          data.link_poses[static_cast<std::size_t>(model.robot().linkIndex(fingers[1]))].translation())
      .norm();
}

TEST(ForwardKinematics, GripperOpeningMovesTheFingers) {
  for (const char* name : {"iiwa14", "mixed_arm"}) {
    SCOPED_TRACE(name);
    const KinematicModel model(std::string(name) == "mixed_arm" ? test::mixedArm() : test::shippedRobot(name));
    ASSERT_TRUE(model.robot().gripper.has_value());
    const GripperModel& gripper = *model.robot().gripper;
    ASSERT_EQ(gripper.finger_links.size(), 2u);
    KinematicData data(model);
    RandomStream random(5);
    const Eigen::VectorXd q = model.randomConfiguration(random);
    const double closed = fingerSeparation(model, data, q, gripper.min_opening);
    const Pose tip_closed = data.tip_pose;
    // Both fingers slide by joint_per_opening * opening (the right one by mimic), in opposite directions.
    for (double opening : {0.01, 0.03, 0.05}) {
      if (opening > gripper.max_opening) continue;
      const double separation = fingerSeparation(model, data, q, opening);
      EXPECT_NEAR(separation - closed, 2.0 * gripper.joint_per_opening * (opening - gripper.min_opening), 1e-12);
      EXPECT_TRUE(data.tip_pose.isApprox(tip_closed, 1e-15));  // the gripper never moves the tool frame
    }
    // Openings beyond the range are clamped.
    EXPECT_NEAR(fingerSeparation(model, data, q, gripper.max_opening + 1.0),
                fingerSeparation(model, data, q, gripper.max_opening), 1e-15);
  }
}

/// Central differences of the tip pose: [dp/dq_i; log(R(q+h) R(q-h)^T)/(2h)].
Eigen::Matrix<double, 6, Eigen::Dynamic> numericJacobian(const KinematicModel& model, KinematicData& data,
                                                         const Eigen::VectorXd& q) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(6, model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    Eigen::VectorXd plus = q, minus = q;
    plus[i] += kFiniteDifferenceStep;
    minus[i] -= kFiniteDifferenceStep;
    const Pose a = tipPose(model, data, plus);
    const Pose b = tipPose(model, data, minus);
    jacobian.col(i).head<3>() = (a.translation() - b.translation()) / (2.0 * kFiniteDifferenceStep);
    jacobian.col(i).tail<3>() = rotationVector(a.linear() * b.linear().transpose()) / (2.0 * kFiniteDifferenceStep);
  }
  return jacobian;
}

void expectJacobianMatches(const KinematicModel& model, const KDL::Chain& chain, int samples) {
  KDL::ChainJntToJacSolver kdl_jacobian(chain);
  KinematicData data(model);
  RandomStream random(21);
  double worst_numeric = 0.0, worst_kdl = 0.0;
  for (int sample = 0; sample < samples; ++sample) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    const auto numeric = numericJacobian(model, data, q);
    tipJacobian(model, data, q);
    worst_numeric = std::max(worst_numeric, (data.jacobian - numeric).cwiseAbs().maxCoeff());
    KDL::Jacobian expected(chain.getNrOfJoints());
    ASSERT_GE(kdl_jacobian.JntToJac(test::toKdl(q), expected), 0);
    worst_kdl = std::max(worst_kdl, (data.jacobian - expected.data).cwiseAbs().maxCoeff());
    // tipJacobian leaves the tip pose of q in data.
    ASSERT_TRUE(data.tip_pose.isApprox(tipPose(model, data, q), 1e-15));
  }
  EXPECT_LE(worst_numeric, kKdlTolerance);
  EXPECT_LE(worst_kdl, kKdlTolerance);
}

TEST(TipJacobian, AgreesWithFiniteDifferencesAndKdl) {
  for (const char* name : test::kShippedRobots) {
    SCOPED_TRACE(name);
    const RobotModel robot = test::shippedRobot(name);
    expectJacobianMatches(KinematicModel(robot), test::kdlChain(robot), 500);
  }
  SCOPED_TRACE("mixed_arm");
  expectJacobianMatches(KinematicModel(test::mixedArm()), test::kdlChainFromString(test::kMixedArmUrdf, "base", "tool"),
                        500);
}

TEST(TipJacobian, RevoluteAndPrismaticColumnsByHand) {
  const KinematicModel model(test::mixedArm());
  KinematicData data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.dof());
  q[1] = 0.2;
  tipJacobian(model, data, q);
  // The prismatic lift moves the tip along its axis (z of its frame, tilted by roll 0.2 then yaw 0.3)
  // without turning it.
  Eigen::Matrix<double, 6, 1> lift = Eigen::Matrix<double, 6, 1>::Zero();
  lift.head<3>() = rpyToMatrix(Vec3(0.2, 0, 0.3)) * Vec3::UnitZ();
  EXPECT_TRUE(data.jacobian.col(1).isApprox(lift, 1e-14));
  // The yaw joint turns about base z through the base's origin: v = z x p_tip.
  const Vec3 tip = data.tip_pose.translation();
  EXPECT_TRUE(data.jacobian.col(0).head<3>().isApprox(Vec3::UnitZ().cross(tip), 1e-14));
  EXPECT_TRUE(data.jacobian.col(0).tail<3>().isApprox(Vec3::UnitZ(), 1e-14));
}

// Not built under AddressSanitizer, which owns malloc: the plain suite runs it.
#if DECANT_COUNT_ALLOCATIONS
TEST(ForwardKinematics, AllocatesNothingAfterConstruction) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  KinematicData data(model);
  const Eigen::VectorXd q = model.midConfiguration();
  const long before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    forwardKinematics(model, data, q, 0.02);
    tipPose(model, data, q);
    tipJacobian(model, data, q);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter does see allocations (so the check above can fail).
  const long probe = g_allocations.load();
  Eigen::VectorXd copy = q * 2.0;
  EXPECT_GT(g_allocations.load(), probe);
  EXPECT_EQ(copy.size(), q.size());
}
#endif

TEST(ForwardKinematics, RefusesAWrongSizedConfiguration) {
  const KinematicModel model(test::shippedRobot("iiwa14"));
  KinematicData data(model);
  try {
    forwardKinematics(model, data, Eigen::VectorXd::Zero(6));
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), "q");
  }
  EXPECT_THROW(tipJacobian(model, data, Eigen::VectorXd::Zero(8)), InvalidArgument);
}

}  // namespace
}  // namespace decant
