// The FCL planning world on hand-built robots and scenes whose answers are known exactly, then
// the shipped iiwa14 default scene.
#include "decant/collision/collision_world.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace decant {
namespace {

constexpr double kDepthTolerance = 1e-6;      // Box-box depth is exact up to round-off [m].
constexpr double kDistanceTolerance = 1e-4;   // GJK distance tolerance [m].

// A 3-dof arm with a parallel gripper, all boxes, at q = 0 (world = base frame):
//   base   box x,y in [-0.1, 0.1], z in [0, 0.1]
//   link1  column x,y in [-0.05, 0.05], z in [0.1, 0.5]         (j1 about z at z = 0.1)
//   link2  beam x in [0.02, 0.38], y,z within 0.03 of (., 0, 0.5) (j2 about y at z = 0.5)
//   link3  no geometry, at x = 0.38                             (j3 about y)
//   hand   palm x in [0.38, 0.50]                               (fixed to link3)
//   fingers pads x in [0.50, 0.52], inner faces at y = +-opening/2, outer 1 cm further
//   tool_frame at x = 0.51 (fixed to hand, between the pads)
constexpr const char* kArmUrdf = R"(
<robot name="tiny_arm">
  <link name="base"><collision name="body"><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="link1"><collision name="column"><origin xyz="0 0 0.2"/><geometry><box size="0.1 0.1 0.4"/></geometry></collision></link>
  <link name="link2"><collision name="beam"><origin xyz="0.2 0 0"/><geometry><box size="0.36 0.06 0.06"/></geometry></collision></link>
  <link name="link3"/>
  <link name="hand"><collision name="palm"><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.06 0.06"/></geometry></collision></link>
  <link name="finger_left"><collision name="pad"><origin xyz="0 0.005 0"/><geometry><box size="0.02 0.01 0.02"/></geometry></collision></link>
  <link name="finger_right"><collision name="pad"><origin xyz="0 -0.005 0"/><geometry><box size="0.02 0.01 0.02"/></geometry></collision></link>
  <link name="tool_frame"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0.38 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3.1" upper="3.1" effort="10" velocity="1"/></joint>
  <joint name="hand_joint" type="fixed"><parent link="link3"/><child link="hand"/></joint>
  <joint name="finger_left_joint" type="prismatic"><parent link="hand"/><child link="finger_left"/>
    <origin xyz="0.13 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.05" effort="10" velocity="1"/></joint>
  <joint name="finger_right_joint" type="prismatic"><parent link="hand"/><child link="finger_right"/>
    <origin xyz="0.13 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.05" effort="10" velocity="1"/>
    <mimic joint="finger_left_joint"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="hand"/><child link="tool_frame"/><origin xyz="0.13 0 0"/></joint>
</robot>
)";

// One rod on a revolute joint about y: a capsule of radius 0.05 whose straight part spans
// z in [0.05, 0.45] at q = 0, so its cap reaches z = 0.5 where a cylinder would stop at 0.45.
constexpr const char* kCapsuleUrdf = R"(
<robot name="capsule_bot">
  <link name="base"/>
  <link name="rod"><collision name="capsule_rod"><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
)";

std::shared_ptr<const KinematicModel> armModel() {
  RobotModel robot = parseUrdf(kArmUrdf, "tiny_arm.urdf", "base", "tool_frame");
  GripperModel gripper;
  gripper.joint = "finger_left_joint";
  gripper.min_opening = 0.0;
  gripper.max_opening = 0.1;
  gripper.joint_per_opening = 0.5;
  gripper.finger_links = {"finger_left", "finger_right"};
  robot.gripper = gripper;
  robot.allowed_pairs = {{"finger_left", "finger_right"}};
  return std::make_shared<const KinematicModel>(std::move(robot));
}

std::shared_ptr<const KinematicModel> capsuleModel() {
  return std::make_shared<const KinematicModel>(parseUrdf(kCapsuleUrdf, "capsule_bot.urdf", "base", "rod"));
}

Eigen::VectorXd arm(double j1, double j2, double j3) { return Eigen::Vector3d(j1, j2, j3); }

Pose at(double x, double y, double z) {
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(x, y, z);
  return pose;
}

std::vector<CollisionShape> cube(double edge, const std::string& name = "cube") {
  return {CollisionShape{name, Shape::box(edge, edge, edge), Pose::Identity()}};
}

std::vector<CollisionShape> ball(double radius) {
  return {CollisionShape{"ball", Shape::sphere(radius), Pose::Identity()}};
}

bool samePair(const std::string& a, const std::string& b, const std::string& x, const std::string& y) {
  return (a == x && b == y) || (a == y && b == x);
}

/// Asserts that `call` throws InvalidArgument naming `argument`, with `fragment` in its message.
template <typename Call>
void expectInvalidArgument(Call call, const std::string& argument, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "expected InvalidArgument for '" << argument << "'";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

CollisionRequest withContacts() {
  CollisionRequest request;
  request.contacts = true;
  return request;
}

CollisionRequest withDistance() {
  CollisionRequest request;
  request.distance = true;
  return request;
}

TEST(CollisionWorld, ArmAtZeroIsFree) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0), 0.04);
  EXPECT_FALSE(world.inCollision());
  const CollisionResult result = world.check(withContacts());
  EXPECT_FALSE(result.in_collision);
  EXPECT_TRUE(result.contacts.empty());
  EXPECT_TRUE(world.linkPose("tool_frame").translation().isApprox(Vec3(0.51, 0, 0.5), 1e-12));
}

TEST(CollisionWorld, OverlappingBoxesReportDepthAndPair) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0));
  // Base spans x <= 0.1; the block's face at x = 0.14 - 0.05 = 0.09 overlaps it by 1 cm.
  world.addObject("block", cube(0.1, "brick"), at(0.14, 0, 0.04));
  EXPECT_TRUE(world.inCollision());
  CollisionRequest request = withContacts();
  request.self = false;
  const CollisionResult result = world.check(request);
  ASSERT_TRUE(result.in_collision);
  ASSERT_FALSE(result.contacts.empty());
  double deepest = 0.0;
  for (const Contact& contact : result.contacts) {
    EXPECT_EQ(contact.body_a, "base");
    EXPECT_EQ(contact.body_b, "block");
    EXPECT_EQ(contact.shape_a, "body");
    EXPECT_EQ(contact.shape_b, "brick");
    EXPECT_NEAR(contact.normal.x(), 1.0, 1e-9) << "normal points from a (base) to b (block)";
    EXPECT_NEAR(contact.position.x(), 0.095, 0.0051);
    deepest = std::max(deepest, contact.depth);
  }
  EXPECT_NEAR(deepest, 0.01, kDepthTolerance);

  // The plain query stops at the first contact but still names it with its depth.
  const CollisionResult first = world.check(CollisionRequest{});
  ASSERT_EQ(first.contacts.size(), 1u);
  EXPECT_TRUE(samePair(first.contacts[0].body_a, first.contacts[0].body_b, "base", "block"));
  EXPECT_NEAR(first.contacts[0].depth, 0.01, kDepthTolerance);
  EXPECT_GE(first.pairs_tested, 1u);

  // In collision, the distance query reports minus the largest depth.
  const CollisionResult distance = world.check(withDistance());
  EXPECT_NEAR(distance.min_distance, -0.01, kDepthTolerance);
  EXPECT_TRUE(samePair(distance.closest_a, distance.closest_b, "base", "block"));
}

TEST(CollisionWorld, SeparatedBoxesReportDistanceAndClosestPair) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0), 0.04);
  world.addObject("block", cube(0.1), at(0.18, 0, 0.04));  // Face at x = 0.13: 3 cm from the base.
  EXPECT_FALSE(world.inCollision());
  const CollisionResult result = world.check(withDistance());
  EXPECT_FALSE(result.in_collision);
  EXPECT_NEAR(result.min_distance, 0.03, kDistanceTolerance);
  EXPECT_EQ(result.closest_a, "base");
  EXPECT_EQ(result.closest_b, "block");
  EXPECT_NEAR(result.nearest_a.x(), 0.10, kDistanceTolerance);
  EXPECT_NEAR(result.nearest_b.x(), 0.13, kDistanceTolerance);
  EXPECT_NEAR((result.nearest_b - result.nearest_a).norm(), 0.03, kDistanceTolerance);
  EXPECT_GE(result.pairs_tested, 1u);

  // Without the distance flag nothing is computed.
  EXPECT_TRUE(std::isinf(world.check(CollisionRequest{}).min_distance));
}

TEST(CollisionWorld, DistanceCoversSelfPairs) {
  CollisionWorld world(armModel());
  // Beam pitched 1.2 rad down: the palm ends about 2 cm from the base's edge, no contact.
  world.setState(arm(0, 1.2, 0), 0.04);
  CollisionRequest request = withDistance();
  request.environment = false;
  const CollisionResult self = world.check(request);
  ASSERT_FALSE(self.in_collision);
  EXPECT_GT(self.min_distance, 0.0);
  EXPECT_LT(self.min_distance, 0.5);
  EXPECT_FALSE(world.allowed().allowed(self.closest_a, self.closest_b));
  EXPECT_NEAR((self.nearest_b - self.nearest_a).norm(), self.min_distance, kDistanceTolerance);
}

TEST(CollisionWorld, CapsuleCapReachesWhereCylinderWouldNot) {
  CollisionWorld world(capsuleModel());
  world.setState(Eigen::VectorXd::Zero(1));
  // Sphere bottom at z = 0.49: inside the cap (top z = 0.5), 4 cm above a cylinder's top face.
  world.addObject("ball", ball(0.04), at(0, 0, 0.53));
  const CollisionResult result = world.check(withContacts());
  ASSERT_TRUE(result.in_collision);
  EXPECT_EQ(result.contacts[0].body_a, "rod");
  EXPECT_EQ(result.contacts[0].shape_a, "capsule_rod");
  EXPECT_EQ(result.contacts[0].body_b, "ball");
  EXPECT_NEAR(result.contacts[0].depth, 0.01, 1e-6);

  // 1 cm higher the sphere is clear, 1 cm away from the cap.
  world.setObjectPose("ball", at(0, 0, 0.55));
  EXPECT_FALSE(world.inCollision());
  EXPECT_NEAR(world.check(withDistance()).min_distance, 0.01, 1e-6);
}

TEST(CollisionWorld, AnswerFollowsEveryStateChange) {
  // REFERENCE §6: stale bounding boxes after a move silently break culling.
  CollisionWorld world(armModel());
  world.addObject("post", cube(0.1), at(0, 0.3, 0.5));  // Where the beam points at j1 = pi/2.
  CollisionWorld rod(capsuleModel());
  rod.addObject("ball", ball(0.04), at(0.53, 0, 0));      // Where the cap points at j = pi/2.
  for (int round = 0; round < 4; ++round) {
    world.setState(arm(0, 0, 0));
    EXPECT_FALSE(world.inCollision()) << "round " << round;
    world.setState(arm(kPi / 2, 0, 0));
    EXPECT_TRUE(world.inCollision()) << "round " << round;
    const CollisionResult hit = world.check(CollisionRequest{});
    ASSERT_TRUE(hit.in_collision);
    EXPECT_EQ(hit.contacts[0].body_a, "link2");
    EXPECT_EQ(hit.contacts[0].body_b, "post");
    world.setState(arm(-kPi / 2, 0, 0));
    EXPECT_FALSE(world.inCollision()) << "round " << round;

    EXPECT_TRUE(rod.inCollision(Eigen::VectorXd::Constant(1, kPi / 2))) << "round " << round;
    EXPECT_FALSE(rod.inCollision(Eigen::VectorXd::Zero(1))) << "round " << round;
  }
  // Moving the obstacle is followed too.
  world.setState(arm(0, 0, 0));
  world.setObjectPose("post", at(0.2, 0, 0.5));
  EXPECT_TRUE(world.inCollision());
  world.setObjectPose("post", at(0.2, 0.3, 0.5));
  EXPECT_FALSE(world.inCollision());
  // And the base pose.
  world.setBasePose(at(0, 0.3, 0));  // The beam now runs through the post.
  EXPECT_TRUE(world.inCollision());
  EXPECT_TRUE(world.linkPose("base").translation().isApprox(Vec3(0, 0.3, 0)));
}

TEST(CollisionWorld, SelfCollisionSkipsAllowedPairs) {
  CollisionWorld world(armModel());
  // Beam straight down inside the column (adjacent, allowed); the palm then sits in the base
  // and the column's foot (two joints away: reported).
  world.setState(arm(0, kPi / 2, 0), 0.04);
  CollisionRequest request = withContacts();
  request.environment = false;
  const CollisionResult down = world.check(request);
  ASSERT_TRUE(down.in_collision);
  bool base_hand = false;
  for (const Contact& contact : down.contacts) {
    EXPECT_FALSE(world.allowed().allowed(contact.body_a, contact.body_b))
        << contact.body_a << " - " << contact.body_b;
    EXPECT_FALSE(samePair(contact.body_a, contact.body_b, "link1", "link2"));
    base_hand = base_hand || samePair(contact.body_a, contact.body_b, "base", "hand");
  }
  EXPECT_TRUE(base_hand);

  // Hand folded back along the beam: palm - beam is allowed (through bare link3), the fingers are not.
  world.setState(arm(0, 0, 3.0), 0.0);
  const CollisionResult folded = world.check(request);
  ASSERT_TRUE(folded.in_collision);
  bool finger_beam = false;
  for (const Contact& contact : folded.contacts) {
    EXPECT_FALSE(samePair(contact.body_a, contact.body_b, "link2", "hand"));
    EXPECT_FALSE(samePair(contact.body_a, contact.body_b, "finger_left", "finger_right"));
    finger_beam = finger_beam || samePair(contact.body_a, contact.body_b, "finger_left", "link2");
  }
  EXPECT_TRUE(finger_beam);

  // Allowing the reported pairs by hand clears the state.
  for (const Contact& contact : folded.contacts) world.allowed().setAllowed(contact.body_a, contact.body_b);
  EXPECT_FALSE(world.check(request).in_collision);
  EXPECT_TRUE(world.check(CollisionRequest{}).contacts.empty());
}

TEST(CollisionWorld, EditsThroughAHeldAllowedMatrixReferenceTakeEffect) {
  CollisionWorld world(armModel());
  AllowedCollisionMatrix& acm = world.allowed();  // held across queries, as a planner might
  world.setState(arm(0, 0, 3.0), 0.0);
  CollisionRequest request = withContacts();
  request.environment = false;
  const CollisionResult folded = world.check(request);
  ASSERT_TRUE(folded.in_collision);
  for (const Contact& contact : folded.contacts) acm.setAllowed(contact.body_a, contact.body_b);
  EXPECT_FALSE(world.check(request).in_collision);
  for (const Contact& contact : folded.contacts) acm.setAllowed(contact.body_a, contact.body_b, false);
  EXPECT_TRUE(world.check(request).in_collision);
}

TEST(CollisionWorld, RequestSelectsSelfOrEnvironment) {
  CollisionWorld world(armModel());
  world.setState(arm(0, kPi / 2, 0));  // Self collision only.
  CollisionRequest environment;
  environment.self = false;
  EXPECT_FALSE(world.check(environment).in_collision);
  CollisionRequest self;
  self.environment = false;
  EXPECT_TRUE(world.check(self).in_collision);

  world.setState(arm(0, 0, 0));
  world.addObject("block", cube(0.1), at(0.14, 0, 0.04));  // Environment collision only.
  EXPECT_TRUE(world.check(environment).in_collision);
  EXPECT_FALSE(world.check(self).in_collision);
}

TEST(CollisionWorld, ContactsAreCapped) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0));
  world.addObject("slab", {CollisionShape{"top", Shape::box(2, 2, 0.1), Pose::Identity()}}, at(0, 0, 0.5));
  CollisionRequest request = withContacts();
  const CollisionResult all = world.check(request);
  ASSERT_GT(all.contacts.size(), 2u);  // Column, beam, palm, pads all cut the slab.
  request.max_contacts = 2;
  EXPECT_EQ(world.check(request).contacts.size(), 2u);
}

TEST(CollisionWorld, TouchLinksMayTouchTheAttachedObjectOthersMayNot) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0), 0.028);
  // A 3 cm wide cup held at the tool frame: each pad (inner face at +-1.4 cm) cuts it by 1 mm;
  // it stays 2 mm clear of the palm (x <= 0.50).
  world.addObject("cup", {CollisionShape{"body", Shape::box(0.016, 0.03, 0.02), Pose::Identity()}}, at(0.51, 0, 0.5));
  const CollisionResult before = world.check(withContacts());
  ASSERT_TRUE(before.in_collision);

  world.attachObject("cup", "tool_frame", {"finger_left"});
  EXPECT_TRUE(world.allowed().allowed("cup", "finger_left"));
  const CollisionResult held = world.check(withContacts());
  ASSERT_TRUE(held.in_collision);
  for (const Contact& contact : held.contacts) {
    EXPECT_TRUE(samePair(contact.body_a, contact.body_b, "cup", "finger_right"))
        << contact.body_a << " - " << contact.body_b;
  }

  world.removeObject("cup");
  EXPECT_FALSE(world.hasObject("cup"));
  EXPECT_FALSE(world.allowed().allowed("cup", "finger_left"));
  world.attachObject("cup", {CollisionShape{"body", Shape::box(0.016, 0.03, 0.02), Pose::Identity()}}, "tool_frame",
                     Pose::Identity(), {"finger_left", "finger_right"});
  EXPECT_FALSE(world.inCollision());
  EXPECT_TRUE(world.objectPose("cup").isApprox(world.linkPose("tool_frame"), 1e-12));

  // The attached cup is checked against the environment and against the robot's other links.
  world.addObject("post", cube(0.1), at(0, 0.56, 0.5));
  world.setState(arm(kPi / 2, 0, 0), 0.028);  // Tool frame at (0, 0.51, 0.5): the cup cuts the post.
  const CollisionResult carried = world.check(withContacts());
  ASSERT_TRUE(carried.in_collision);
  bool cup_post = false;
  for (const Contact& contact : carried.contacts) cup_post = cup_post || samePair(contact.body_a, contact.body_b, "cup", "post");
  EXPECT_TRUE(cup_post);
  world.setState(arm(0, 0, 3.0), 0.028);  // Folded back: the cup lies on the beam.
  CollisionRequest self = withContacts();
  self.environment = false;
  const CollisionResult folded = world.check(self);
  bool cup_beam = false;
  for (const Contact& contact : folded.contacts) cup_beam = cup_beam || samePair(contact.body_a, contact.body_b, "cup", "link2");
  EXPECT_TRUE(cup_beam);
}

TEST(CollisionWorld, AttachAndDetachKeepTheWorldPose) {
  CollisionWorld world(armModel());
  world.setState(arm(0.3, -0.4, 0.5), 0.05);
  const Pose placed = makePose(Vec3(0.45, 0.2, 0.62), Vec3(0.1, 0.2, 0.3));
  world.addObject("cup", cube(0.02), placed);
  const Pose tool_before = world.linkPose("tool_frame");
  world.attachObject("cup", "tool_frame", {"finger_left", "finger_right"});
  EXPECT_TRUE(world.objectPose("cup").isApprox(placed, 1e-12));

  const Eigen::VectorXd moved = arm(-0.6, 0.2, -0.3);
  world.setState(moved, 0.05);
  const Pose expected = world.linkPose("tool_frame") * tool_before.inverse() * placed;
  EXPECT_TRUE(world.objectPose("cup").isApprox(expected, 1e-12));
  EXPECT_FALSE(world.objectPose("cup").isApprox(placed, 1e-3));

  world.detachObject("cup");
  EXPECT_TRUE(world.objectPose("cup").isApprox(expected, 1e-12));
  EXPECT_FALSE(world.allowed().allowed("cup", "finger_left"));  // Touch entries go with the grasp.
  world.setState(arm(0, 0, 0));
  EXPECT_TRUE(world.objectPose("cup").isApprox(expected, 1e-12));
  EXPECT_TRUE(world.hasObject("cup"));
}

TEST(CollisionWorld, PaddingTurnsANearMissIntoACollision) {
  CollisionWorld world(armModel());
  world.setState(arm(0, 0, 0));
  world.addObject("block", cube(0.1), at(0.155, 0, 0.04));  // 5 mm from the base.
  EXPECT_FALSE(world.inCollision());
  EXPECT_NEAR(world.check(withDistance()).min_distance, 0.005, kDistanceTolerance);
  world.setObjectPadding("block", 0.01);
  EXPECT_TRUE(world.inCollision());
  EXPECT_NEAR(world.check(withDistance()).min_distance, -0.005, kDepthTolerance);
  world.setObjectPadding("block", 0.0);
  EXPECT_FALSE(world.inCollision());
  // Scale about the object frame: twice the size reaches the base.
  world.setObjectPadding("block", 0.0, 2.0);
  EXPECT_TRUE(world.inCollision());

  world.removeObject("block");
  world.addObject("block", cube(0.1), at(0.155, 0, 0.04), 0.01);
  EXPECT_TRUE(world.inCollision());

  // Link padding grows every robot link the same way.
  CollisionWorld padded(armModel(), 0.01);
  padded.setState(arm(0, 0, 0));
  padded.addObject("block", cube(0.1), at(0.155, 0, 0.04));
  EXPECT_TRUE(padded.inCollision());
}

std::vector<Eigen::VectorXd> randomStates(const KinematicModel& model, std::size_t count, std::uint64_t seed) {
  RandomStream random(seed);
  std::vector<Eigen::VectorXd> states;
  for (std::size_t i = 0; i < count; ++i) states.push_back(model.randomConfiguration(random));
  return states;
}

CollisionWorld clutteredArmWorld() {
  CollisionWorld world(armModel());
  world.addObject("post", cube(0.1), at(0, 0.3, 0.5));
  world.addObject("block", cube(0.1), at(0.3, 0, 0.1));
  world.addObject("cup", cube(0.016), at(0.51, 0, 0.5));
  world.attachObject("cup", "tool_frame", {"finger_left", "finger_right"});
  return world;
}

TEST(CollisionWorld, CloneGivesTheSameAnswersAndIsIndependent) {
  CollisionWorld world = clutteredArmWorld();
  CollisionWorld copy = world.clone();
  const auto states = randomStates(world.model(), 200, 7);
  int collisions = 0;
  for (const Eigen::VectorXd& q : states) {
    const bool hit = world.inCollision(q, 0.03);
    EXPECT_EQ(copy.inCollision(q, 0.03), hit);
    collisions += hit ? 1 : 0;
  }
  EXPECT_GT(collisions, 10);
  EXPECT_LT(collisions, 190);

  world.setState(arm(0, 0, 0));
  copy.setState(arm(kPi / 2, 0, 0));
  EXPECT_TRUE(world.linkPose("link2").translation().isApprox(Vec3(0, 0, 0.5)));
  EXPECT_TRUE(world.objectPose("cup").translation().isApprox(Vec3(0.51, 0, 0.5), 1e-12));
  EXPECT_FALSE(world.inCollision());
  EXPECT_TRUE(copy.inCollision());
  copy.addObject("wall", cube(0.1), at(0.3, 0, 0.5));
  copy.removeObject("post");
  EXPECT_FALSE(world.hasObject("wall"));
  EXPECT_TRUE(world.hasObject("post"));
  EXPECT_FALSE(world.inCollision());
  copy.allowed().setAllowed("base", "hand");
  EXPECT_FALSE(world.allowed().allowed("base", "hand"));
}

TEST(CollisionWorld, ClonesOnThreadsAgreeWithSequential) {
  constexpr std::size_t kStates = 1000;
  constexpr int kThreads = 2;
  CollisionWorld world = clutteredArmWorld();
  const auto states = randomStates(world.model(), kStates, 11);
  std::vector<int> expected(kStates);
  std::vector<std::string> expected_body(kStates);
  for (std::size_t i = 0; i < kStates; ++i) {
    world.setState(states[i], 0.03);
    const CollisionResult result = world.check(CollisionRequest{});
    expected[i] = result.in_collision ? 1 : 0;
    expected_body[i] = result.in_collision ? result.contacts[0].body_a + "/" + result.contacts[0].body_b : "";
  }
  std::vector<std::vector<int>> got(kThreads, std::vector<int>(kStates));
  std::vector<std::vector<std::string>> got_body(kThreads, std::vector<std::string>(kStates));
  std::vector<CollisionWorld> clones;
  for (int t = 0; t < kThreads; ++t) clones.push_back(world.clone());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < kStates; ++i) {
        clones[static_cast<std::size_t>(t)].setState(states[i], 0.03);
        const CollisionResult result = clones[static_cast<std::size_t>(t)].check(CollisionRequest{});
        got[static_cast<std::size_t>(t)][i] = result.in_collision ? 1 : 0;
        got_body[static_cast<std::size_t>(t)][i] =
            result.in_collision ? result.contacts[0].body_a + "/" + result.contacts[0].body_b : "";
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(got[static_cast<std::size_t>(t)], expected) << "thread " << t;
    EXPECT_EQ(got_body[static_cast<std::size_t>(t)], expected_body) << "thread " << t;
  }
}

TEST(CollisionWorld, ErrorsNameTheArgument) {
  CollisionWorld world(armModel());
  world.addObject("block", cube(0.1), at(1, 0, 0));
  expectInvalidArgument([&] { world.addObject("block", cube(0.1), at(2, 0, 0)); }, "name", "already exists");
  expectInvalidArgument([&] { world.addObject("hand", cube(0.1), at(2, 0, 0)); }, "name", "robot link");
  Pose bad = at(0, 0, 0);
  bad.translation().x() = std::nan("");
  expectInvalidArgument([&] { world.addObject("other", cube(0.1), bad); }, "pose", "NaN");
  expectInvalidArgument([&] { world.setObjectPose("block", bad); }, "pose", "NaN");
  expectInvalidArgument([&] { world.setBasePose(bad); }, "base_pose", "NaN");
  expectInvalidArgument([&] { world.setObjectPose("nothing", at(0, 0, 0)); }, "name", "nothing");
  expectInvalidArgument([&] { world.removeObject("hand"); }, "name", "hand");
  expectInvalidArgument([&] { world.objectPose("nothing"); }, "name", "nothing");
  expectInvalidArgument([&] { world.linkPose("nothing"); }, "link", "nothing");
  expectInvalidArgument([&] { world.attachObject("block", "nothing", {}); }, "link", "nothing");
  expectInvalidArgument([&] { world.attachObject("block", "hand", {"thumb"}); }, "touch_links", "thumb");
  expectInvalidArgument([&] { world.attachObject("nothing", "hand", {}); }, "name", "nothing");
  expectInvalidArgument([&] { world.detachObject("block"); }, "name", "not attached");
  expectInvalidArgument([&] { world.attachObject("cup", cube(0.02), "hand", bad, {}); }, "pose_in_link", "NaN");
  EXPECT_FALSE(world.hasObject("cup"));
  expectInvalidArgument([&] { world.setState(Eigen::VectorXd::Zero(2)); }, "q", "");
  expectInvalidArgument([&] { world.setState(arm(0, std::nan(""), 0)); }, "q", "");
  expectInvalidArgument([&] { world.setState(arm(0, 0, 0), std::nan("")); }, "gripper_opening", "finite");
  expectInvalidArgument([&] { world.setObjectPadding("block", 0.0, -1.0); }, "scale", "positive");
  expectInvalidArgument([&] { world.setObjectPadding("block", -0.06); }, "padding", ">= 0");
  expectInvalidArgument([&] { world.addObject("flat", {CollisionShape{"f", Shape::box(0, 1, 1), Pose::Identity()}}, at(0, 0, 0)); },
                        "shapes", "non-positive");
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = 0;
  expectInvalidArgument([&] { world.check(request); }, "request.max_contacts", "positive");
  // A failed padding change leaves the object as it was.
  world.setState(arm(0, 0, 0));
  EXPECT_FALSE(world.inCollision());
  EXPECT_TRUE(world.hasObject("block"));
}

// --- the shipped models -------------------------------------------------------------------

struct ShippedScene {
  ModelLibrary library{DECANT_TEST_MODEL_DIR};
  SceneModel scene = library.scene("iiwa14_default");
  std::shared_ptr<const KinematicModel> model =
      std::make_shared<const KinematicModel>(library.robot(scene.robot));
  Eigen::VectorXd initial() const {
    return scene.initial_joints.size() > 0 ? scene.initial_joints : model->midConfiguration();
  }
};

TEST(CollisionWorldShipped, DefaultSceneStartIsFree) {
  ShippedScene shipped;
  CollisionWorld world(shipped.model);
  world.addScene(shipped.scene, shipped.library);
  for (const char* name : {"table", "receiver", "source"}) EXPECT_TRUE(world.hasObject(name)) << name;
  world.setState(shipped.initial());
  const CollisionResult result = world.check(withContacts());
  EXPECT_FALSE(result.in_collision) << (result.contacts.empty() ? std::string()
                                                               : result.contacts[0].body_a + " - " +
                                                                     result.contacts[0].body_b);
}

TEST(CollisionWorldShipped, EveryDefaultSceneStartIsFree) {
  const ModelLibrary library{DECANT_TEST_MODEL_DIR};
  for (const std::string& name : library.sceneNames()) {
    const SceneModel scene = library.scene(name);
    CollisionWorld world(std::make_shared<const KinematicModel>(library.robot(scene.robot)));
    world.addScene(scene, library);
    world.setState(scene.initial_joints, library.robot(scene.robot).gripper->max_opening);
    const CollisionResult result = world.check(withContacts());
    EXPECT_FALSE(result.in_collision) << name << ": "
                                      << (result.contacts.empty() ? std::string()
                                                                  : result.contacts[0].body_a + " - " + result.contacts[0].body_b);
  }
}

TEST(CollisionWorldShipped, ArmFoldedIntoTheTableHitsTheTable) {
  ShippedScene shipped;
  CollisionWorld world(shipped.model);
  world.addScene(shipped.scene, shipped.library);
  // Shoulder (joint 2) pitched forward past horizontal: the forearm and flange go down into the table.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(shipped.model->dof());
  q[1] = 1.9;
  world.setState(q);
  CollisionRequest request = withContacts();
  request.self = false;
  const CollisionResult result = world.check(request);
  ASSERT_TRUE(result.in_collision);
  bool table = false;
  for (const Contact& contact : result.contacts) table = table || contact.body_b == "table";
  EXPECT_TRUE(table);
  // Pitched backwards the same amount, away from the table: the scene is clear.
  q[1] = -1.9;
  world.setState(q);
  EXPECT_FALSE(world.check(request).in_collision);
}

}  // namespace
}  // namespace decant
