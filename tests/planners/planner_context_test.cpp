#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/kinematics/trajectory_sampling.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner_context.hpp"
#include "planner_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace decant {
namespace {

using testing::SceneSetup;
using testing::inContext;
using testing::planInContext;

const char* const kScenes[] = {"iiwa14_default", "pr2_left_default"};

/// A sphere obstacle of `radius` centred at `position`.
SceneObject ball(const std::string& name, const Vec3& position, double radius) {
  SceneObject object;
  object.name = name;
  object.pose = Pose::Identity();
  object.pose.translation() = position;
  object.shapes.push_back({"ball", Shape::sphere(radius), Pose::Identity()});
  return object;
}

/// An unordered body pair.
using BodyPair = std::set<std::string>;

/// Every colliding pair of the planning world at its current state.
std::set<BodyPair> contactPairs(const CollisionWorld& world) {
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = std::numeric_limits<std::size_t>::max();
  std::set<BodyPair> pairs;
  for (const Contact& c : world.check(request).contacts) pairs.insert({c.body_a, c.body_b});
  return pairs;
}

/// Every colliding pair of the validation world at its current state.
std::set<BodyPair> contactPairs(const ValidationWorld& world) {
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = std::numeric_limits<std::size_t>::max();
  std::set<BodyPair> pairs;
  for (const Contact& c : world.check(request).contacts) pairs.insert({c.body_a, c.body_b});
  return pairs;
}

/// A static object moved to a given clearance from the robot, and the unit direction from the
/// object towards the robot's nearest point there.
struct Placement {
  Pose pose;
  Vec3 towards_robot;
};

/// Moves static object `name` of `world` (robot at its current state) along the line between the
/// nearest points until its distance to the robot is `clearance`. For convex bodies one step along
/// that line changes the distance of that pair by exactly the step; a few steps settle pair switches.
Placement placeAtClearance(CollisionWorld& world, const std::string& name, Pose pose, double clearance) {
  CollisionRequest request;
  request.self = false;
  request.distance = true;
  Placement placement{pose, Vec3::Zero()};
  for (int step = 0; step < 10; ++step) {
    world.setObjectPose(name, pose);
    const CollisionResult result = world.check(request);
    EXPECT_FALSE(result.in_collision) << name << " starts in collision";
    EXPECT_TRUE(result.closest_a == name || result.closest_b == name)
        << "nearest pair is " << result.closest_a << " / " << result.closest_b;
    const bool a = result.closest_a == name;
    const Vec3 robot_point = a ? result.nearest_b : result.nearest_a;
    const Vec3 object_point = a ? result.nearest_a : result.nearest_b;
    placement.towards_robot = (robot_point - object_point).normalized();
    const double error = result.min_distance - clearance;
    placement.pose = pose;
    if (std::abs(error) < 1e-6) return placement;
    pose.translation() += error * placement.towards_robot;
  }
  ADD_FAILURE() << name << " did not settle at clearance " << clearance;
  return placement;
}

/// A point beside the gripper: `distance` along the tool's opening axis from the tool frame.
Vec3 besideTheGripper(const SceneSetup& setup, PlannerContext& context, double distance) {
  const Pose tool = context.toolPose(setup.situation.joints);
  return tool * (distance * setup.model->robot().gripper->opening_axis);
}

/// The name of a link halfway along the arm chain.
std::string midChainLink(const KinematicModel& model) {
  const std::vector<int>& chain = model.chainSteps();
  const KinematicStep& step = model.steps()[static_cast<std::size_t>(chain[chain.size() / 2])];
  return model.robot().links[static_cast<std::size_t>(step.link)].name;
}

bool isRobotLink(const KinematicModel& model, const std::string& name) {
  for (const LinkModel& link : model.robot().links)
    if (link.name == name) return true;
  return false;
}

class PlannerContextScenes : public ::testing::TestWithParam<const char*> {};

TEST(PlannerContext, SituationBeforeSetSituationIsALogicError) {
  const SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  EXPECT_THROW(context.situation(), std::logic_error);
  EXPECT_THROW(context.toolPose(setup.situation.joints), std::logic_error);
  EXPECT_THROW(context.setContainerScale(1.2), std::logic_error);
  context.setSituation(setup.situation);
  EXPECT_NO_THROW(context.situation());
  EXPECT_EQ(context.situation().robot, "iiwa14");
}

TEST(PlannerContext, ConstructionAndSetSituationRejectMisuse) {
  const SceneSetup setup("iiwa14_default");
  try {
    PlannerContext context(nullptr);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "model") << e.what();
  }
  for (double padding : {-1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      PlannerContext context(setup.model, padding);
      ADD_FAILURE() << "expected InvalidArgument for padding " << padding;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "link_padding") << e.what();
    }
  }
  PlannerContext context(setup.model);
  Situation bad = setup.situation;
  bad.joints.conservativeResize(3);
  try {
    context.setSituation(bad);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "situation.joints") << e.what();
  }
  EXPECT_THROW(context.situation(), std::logic_error);  // A rejected situation is not kept.
}

TEST_P(PlannerContextScenes, SetSituationBuildsBothWorlds) {
  SceneSetup setup(GetParam());
  setup.situation.base_pose = makePose(Vec3(0.05, -0.03, 0.02), Vec3(0.0, 0.0, 0.1));
  setup.situation.obstacles.push_back(ball("post", Vec3(0.3, -0.8, 0.0), 0.05));
  auto context = setup.context();
  for (const char* name : {"table", "source", "receiver", "post"}) {
    EXPECT_TRUE(context->world().hasObject(name)) << name;
    EXPECT_TRUE(context->validation().hasObject(name)) << name;
  }
  for (const SceneObject& obstacle : setup.scene.obstacles) {
    EXPECT_TRUE(context->world().hasObject(obstacle.name)) << obstacle.name;
    EXPECT_TRUE(context->validation().hasObject(obstacle.name)) << obstacle.name;
  }
  EXPECT_FALSE(context->world().hasObject("nothing"));
  const Situation& s = setup.situation;
  EXPECT_TRUE(context->world().objectPose("source").isApprox(s.source_pose, 1e-12));
  EXPECT_TRUE(context->world().objectPose("receiver").isApprox(s.receiver_pose, 1e-12));
  EXPECT_TRUE(context->world().objectPose("table").isApprox(s.table.pose, 1e-12));
  EXPECT_TRUE(context->world().objectPose("post").isApprox(s.obstacles.back().pose, 1e-12));
  // The robot stands at the base pose in the situation's joints.
  const std::string& tip = setup.model->robot().tip_link;
  EXPECT_TRUE(context->world().linkPose(tip).isApprox(toolPose(*setup.model, s, s.joints), 1e-9));
  EXPECT_TRUE(context->toolPose(s.joints).isApprox(toolPose(*setup.model, s, s.joints), 1e-12));
  EXPECT_EQ(context->situation().joints, s.joints);
  EXPECT_TRUE(context->situation().base_pose.isApprox(s.base_pose, 1e-15));
  // The shipped scene starts clear in both worlds.
  EXPECT_TRUE(context->stateValid(s.joints, s.gripper_opening));
  EXPECT_TRUE(context->validateState(s.joints, s.gripper_opening).valid);
  // The hand links are the fingers and the link they hang from.
  const std::vector<std::string>& hand = context->handLinks();
  EXPECT_EQ(hand.size(), 3u);
  for (const std::string& finger : setup.model->robot().gripper->finger_links)
    EXPECT_NE(std::find(hand.begin(), hand.end(), finger), hand.end()) << finger;
}

TEST(PlannerContext, ASecondSituationReplacesTheObstacles) {
  SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  ASSERT_TRUE(context->world().hasObject("cereal_box"));
  Situation other = setup.situation;
  other.obstacles = {ball("lamp", Vec3(0.2, 0.7, 0.5), 0.05), ball("vase", Vec3(-0.4, 0.6, 0.4), 0.04)};
  context->setSituation(other);
  for (const char* gone : {"cereal_box"}) {
    EXPECT_FALSE(context->world().hasObject(gone));
    EXPECT_FALSE(context->validation().hasObject(gone));
  }
  for (const char* name : {"table", "source", "receiver", "lamp", "vase"}) {
    EXPECT_TRUE(context->world().hasObject(name)) << name;
    EXPECT_TRUE(context->validation().hasObject(name)) << name;
  }
  EXPECT_EQ(context->situation().obstacles.size(), 2u);
  // And back: no duplicate-name error, the old obstacles return and the new ones go.
  EXPECT_NO_THROW(context->setSituation(setup.situation));
  EXPECT_TRUE(context->world().hasObject("cereal_box"));
  EXPECT_TRUE(context->validation().hasObject("cereal_box"));
  EXPECT_FALSE(context->world().hasObject("lamp"));
  EXPECT_FALSE(context->validation().hasObject("vase"));
}

TEST_P(PlannerContextScenes, HeldSourceIsAttachedInBothWorldsAndMovesWithTheArm) {
  SceneSetup setup(GetParam());
  const Vec3 approach = setup.model->robot().gripper->approach_axis;
  // Far enough beyond the tool that the cup clears the fingers.
  const Pose grip = makePose(0.15 * approach, Vec3(0.0, 0.0, 0.0));
  setup.situation.source_in_tool = grip;
  auto context = setup.context();
  const Situation& s = setup.situation;
  ASSERT_TRUE(context->world().hasObject("source"));
  ASSERT_TRUE(context->validation().hasObject("source"));
  EXPECT_TRUE(context->world().objectPose("source").isApprox(context->toolPose(s.joints) * grip, 1e-9));
  Eigen::VectorXd moved = s.joints;
  moved[0] += 0.4;
  context->world().setState(moved, s.gripper_opening);
  const Pose carried = context->toolPose(moved) * grip;
  EXPECT_TRUE(context->world().objectPose("source").isApprox(carried, 1e-9));
  EXPECT_GT((carried.translation() - (context->toolPose(s.joints) * grip).translation()).norm(), 0.05);
  // The validation world carries it too: a probe inside the cup at the moved pose touches the
  // source there, and nothing at the start state.
  context->validation().addObject("probe", ball("probe", Vec3::Zero(), 0.01).shapes,
                                  carried * Pose(Eigen::Translation3d(0.0, 0.0, 0.05)));
  context->validation().setState(moved, s.gripper_opening);
  EXPECT_TRUE(contactPairs(context->validation()).count({"source", "probe"})) << "held source did not move";
  context->validation().setState(s.joints, s.gripper_opening);
  for (const BodyPair& pair : contactPairs(context->validation())) EXPECT_FALSE(pair.count("probe"));
}

TEST(PlannerContext, HoldingFollowsTheSituationBackAndForth) {
  SceneSetup setup("iiwa14_default");
  auto context = setup.context();
  const Situation standing = setup.situation;
  const Pose grip = makePose(Vec3(0.0, 0.0, 0.15), Vec3(0.0, 0.0, 0.3));
  Eigen::VectorXd moved = standing.joints;
  moved[0] += 0.4;

  Situation held = standing;
  held.source_in_tool = grip;
  context->setSituation(held);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(context->toolPose(held.joints) * grip, 1e-9));
  context->world().setState(moved, held.gripper_opening);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(context->toolPose(moved) * grip, 1e-9));
  // Another grip replaces the first, placed from the situation's joints.
  const Pose other_grip = makePose(Vec3(0.0, 0.0, 0.20), Vec3(0.0, 0.0, 0.0));
  held.source_in_tool = other_grip;
  context->setSituation(held);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(context->toolPose(held.joints) * other_grip, 1e-9));
  context->world().setState(moved, held.gripper_opening);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(context->toolPose(moved) * other_grip, 1e-9));

  // Standing again: back at its pose, and it no longer follows the arm.
  context->setSituation(standing);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(standing.source_pose, 1e-12));
  context->world().setState(moved, standing.gripper_opening);
  EXPECT_TRUE(context->world().objectPose("source").isApprox(standing.source_pose, 1e-12));
  EXPECT_TRUE(context->stateValid(standing.joints, standing.gripper_opening));
  EXPECT_TRUE(context->validateState(standing.joints, standing.gripper_opening).valid);
  // None of this rebuilt a body: holding is attaching, not rebuilding.
  EXPECT_EQ(context->rebuilds(), 1);

  Situation bad = held;
  bad.source_in_tool->linear() *= 2.0;
  try {
    context->setSituation(bad);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "situation.source_in_tool") << e.what();
  }
}

TEST(PlannerContext, MovingThroughSituationsRebuildsOnlyWhenShapesChange) {
  SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  EXPECT_EQ(context.rebuilds(), 1);
  // Joints, opening, poses of every body and holding change: no rebuild.
  Situation s = setup.situation;
  s.joints[1] += 0.1;
  s.gripper_opening *= 0.5;
  s.source_pose.translation().x() -= 0.05;
  s.receiver_pose.translation().y() += 0.03;
  s.table.pose.translation().z() -= 0.01;
  s.obstacles.at(0).pose.translation().x() += 0.02;
  context.setSituation(s);
  context.setSituation(s);  // the same situation twice costs nothing either
  EXPECT_EQ(context.rebuilds(), 1);
  EXPECT_TRUE(context.world().objectPose("receiver").isApprox(s.receiver_pose, 1e-15));
  EXPECT_TRUE(context.validation().hasObject(s.obstacles.at(0).name));
  // Another source container, another obstacle set: the bodies are rebuilt.
  Situation other = s;
  other.source = setup.library.container("bottle_water");
  context.setSituation(other);
  EXPECT_EQ(context.rebuilds(), 2);
  Situation fewer = other;
  fewer.obstacles.clear();
  context.setSituation(fewer);
  EXPECT_EQ(context.rebuilds(), 3);
  EXPECT_FALSE(context.world().hasObject(s.obstacles.at(0).name));
  EXPECT_FALSE(context.validation().hasObject(s.obstacles.at(0).name));
}

TEST(PlannerContext, ARefusedSituationLeavesNoHalfBuiltWorld) {
  // A receiver shape the worlds refuse (a negative radius passes the situation's own checks, which
  // do not measure shapes): the call throws, and the next situation is built afresh, not taken for
  // the last good one with some bodies missing.
  SceneSetup setup("iiwa14_default");
  PlannerContext context(setup.model);
  context.setSituation(setup.situation);
  Situation bad = setup.situation;
  bad.receiver.collision.front().shape.size.x() = -0.05;
  EXPECT_THROW(context.setSituation(bad), InvalidArgument);
  EXPECT_THROW(context.situation(), std::logic_error);
  EXPECT_FALSE(context.world().hasObject("receiver"));
  EXPECT_FALSE(context.validation().hasObject("table"));
  context.setSituation(setup.situation);
  for (const char* body : {"table", "receiver", "source"}) {
    EXPECT_TRUE(context.world().hasObject(body)) << body;
    EXPECT_TRUE(context.validation().hasObject(body)) << body;
  }
  EXPECT_EQ(context.rebuilds(), 2);
}

TEST(PlannerContext, AWorldBroughtToASituationAnswersAsAFreshOne) {
  // A context moved through other situations (poses, holding, scale) answers every state check of
  // the last one as a context built for it alone, in both worlds.
  SceneSetup setup("iiwa14_default");
  PlannerContext moved(setup.model), fresh(setup.model);
  RandomStream random(17);
  Situation s = setup.situation;
  moved.setSituation(s);
  moved.setContainerScale(1.2);
  Situation held = s;
  held.source_in_tool = makePose(Vec3(0.0, 0.0, 0.12), Vec3(0.0, 0.0, 0.0));
  moved.setSituation(held);
  s.source_pose.translation().x() += 0.04;
  s.receiver_pose.translation().y() -= 0.02;
  s.joints[3] -= 0.2;
  moved.setSituation(s);
  fresh.setSituation(s);
  int disagreements = 0, collisions = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = setup.model->randomConfiguration(random);
    const bool a = moved.stateValid(q, s.gripper_opening), b = fresh.stateValid(q, s.gripper_opening);
    const bool va = moved.validateState(q, s.gripper_opening).valid;
    const bool vb = fresh.validateState(q, s.gripper_opening).valid;
    disagreements += (a != b) + (va != vb);
    collisions += !b;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(collisions, 10);  // the sample reaches the scene's bodies, so agreement means something
}

TEST(PlannerContext, AllowSourceInHandTogglesHandContactsInBothWorlds) {
  SceneSetup setup("iiwa14_default");
  auto probe_context = setup.context();
  Situation& s = setup.situation;
  // Put the source right against the side of the hand, then 1.5 cm into it.
  Pose pose = Pose::Identity();
  pose.translation() = besideTheGripper(setup, *probe_context, 0.15) - Vec3(0.0, 0.0, 0.05);
  const Placement near = placeAtClearance(probe_context->world(), "source", pose, 0.002);
  s.source_pose = near.pose;
  s.source_pose.translation() += 0.015 * near.towards_robot;
  auto context = setup.context();
  ASSERT_FALSE(context->stateValid(s.joints, s.gripper_opening));
  ASSERT_FALSE(context->validateState(s.joints, s.gripper_opening).valid);
  const std::vector<std::string>& hand = context->handLinks();
  for (const std::set<BodyPair>& pairs : {contactPairs(context->world()), contactPairs(context->validation())}) {
    ASSERT_FALSE(pairs.empty());
    for (const BodyPair& pair : pairs) {
      ASSERT_TRUE(pair.count("source")) << *pair.begin() << " / " << *pair.rbegin();
      const std::string link = *pair.begin() == "source" ? *pair.rbegin() : *pair.begin();
      ASSERT_NE(std::find(hand.begin(), hand.end(), link), hand.end()) << link << " is not a hand link";
    }
  }
  context->allowSourceInHand(true);
  EXPECT_TRUE(context->stateValid(s.joints, s.gripper_opening));
  EXPECT_TRUE(context->validateState(s.joints, s.gripper_opening).valid);
  context->allowSourceInHand(false);
  EXPECT_FALSE(context->stateValid(s.joints, s.gripper_opening));
  EXPECT_FALSE(context->validateState(s.joints, s.gripper_opening).valid);
}

TEST(PlannerContext, ContainerScaleGrowsTheContainersInThePlanningWorldOnly) {
  SceneSetup setup("iiwa14_default");
  auto probe_context = setup.context();
  Situation& s = setup.situation;
  Pose pose = Pose::Identity();
  pose.translation() = besideTheGripper(setup, *probe_context, 0.15) - Vec3(0.0, 0.0, 0.05);
  // 2 mm clear of the padded links; scale 1.2 grows the cup's radius by 7.5 mm.
  s.source_pose = placeAtClearance(probe_context->world(), "source", pose, 0.002).pose;
  auto context = setup.context();
  const Eigen::VectorXd& q = s.joints;
  const double o = s.gripper_opening;
  ASSERT_TRUE(context->stateValid(q, o));
  ASSERT_TRUE(context->validateState(q, o).valid);

  context->setContainerScale(1.2);
  EXPECT_FALSE(context->stateValid(q, o));
  context->world().setState(q, o);
  for (const BodyPair& pair : contactPairs(context->world())) EXPECT_TRUE(pair.count("source"));
  EXPECT_TRUE(context->validateState(q, o).valid) << "the validation world must keep true sizes";
  context->setContainerScale(1.0);
  EXPECT_TRUE(context->stateValid(q, o));
  // setSituation resets the scale to 1.
  context->setContainerScale(1.2);
  ASSERT_FALSE(context->stateValid(q, o));
  context->setSituation(s);
  EXPECT_TRUE(context->stateValid(q, o));

  for (double factor : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    try {
      context->setContainerScale(factor);
      ADD_FAILURE() << "expected InvalidArgument for factor " << factor;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "factor") << e.what();
    }
  }
}

TEST(PlannerContext, ContainerPaddingGrowsTheContainersInThePlanningWorldOnly) {
  SceneSetup setup("iiwa14_default");
  auto probe_context = setup.context();
  Situation& s = setup.situation;
  Pose pose = Pose::Identity();
  pose.translation() = besideTheGripper(setup, *probe_context, 0.15) - Vec3(0.0, 0.0, 0.05);
  s.source_pose = placeAtClearance(probe_context->world(), "source", pose, 0.002).pose;  // 2 mm clear
  auto context = setup.context();
  const Eigen::VectorXd& q = s.joints;
  const double o = s.gripper_opening;
  ASSERT_TRUE(context->stateValid(q, o));
  context->setContainerPadding(0.001);
  EXPECT_TRUE(context->stateValid(q, o)) << "1 mm of the 2 mm clearance";
  context->setContainerPadding(0.003);
  EXPECT_FALSE(context->stateValid(q, o)) << "3 mm grows past it";
  EXPECT_TRUE(context->validateState(q, o).valid) << "the validation world must keep true sizes";
  context->setContainerScale(1.0001);  // the scale keeps the padding
  EXPECT_FALSE(context->stateValid(q, o));
  context->setContainerScale(1.0);
  context->setContainerPadding(0.0);
  EXPECT_TRUE(context->stateValid(q, o));
  context->setContainerPadding(0.003);
  context->setSituation(s);  // resets the padding
  EXPECT_TRUE(context->stateValid(q, o));
  for (double padding : {-0.001, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      context->setContainerPadding(padding);
      ADD_FAILURE() << "expected InvalidArgument for padding " << padding;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), "padding") << e.what();
    }
  }
}

TEST_P(PlannerContextScenes, DefaultLinkPaddingKeepsThePlanningWorldMoreCareful) {
  SceneSetup setup(GetParam());
  // Measure true clearance in an unpadded planning world.
  PlannerContext exact(setup.model, 0.0);
  setup.situation.obstacles.push_back(ball("probe", Vec3::Zero(), 0.02));
  setup.situation.obstacles.back().pose.translation() = Vec3(5.0, 5.0, 5.0);  // Out of the way while measuring.
  exact.setSituation(setup.situation);
  Pose start = Pose::Identity();
  start.translation() = besideTheGripper(setup, exact, 0.15);
  setup.situation.obstacles.back().pose = placeAtClearance(exact.world(), "probe", start, 0.003).pose;

  auto context = setup.context();  // Default padding.
  const Eigen::VectorXd& q = setup.situation.joints;
  const double o = setup.situation.gripper_opening;
  EXPECT_DOUBLE_EQ(PlannerContext::kDefaultLinkPadding, 0.005);
  EXPECT_FALSE(context->stateValid(q, o)) << "3 mm must be inside the 5 mm padding";
  EXPECT_TRUE(context->validateState(q, o).valid) << "the validation world keeps true sizes";
  exact.setSituation(setup.situation);
  EXPECT_TRUE(exact.stateValid(q, o));
  PlannerContext thin(setup.model, 0.002);
  thin.setSituation(setup.situation);
  EXPECT_TRUE(thin.stateValid(q, o)) << "2 mm padding leaves 1 mm";
}

TEST_P(PlannerContextScenes, StateValidAndValidateStateAgree) {
  SceneSetup setup(GetParam());
  const Eigen::VectorXd& q = setup.situation.joints;
  const double o = setup.situation.gripper_opening;
  {
    auto context = setup.context();
    EXPECT_TRUE(context->stateValid(q, o));
    const StateCheck clear = context->validateState(q, o);
    EXPECT_TRUE(clear.valid);
    EXPECT_TRUE(clear.body_a.empty() && clear.body_b.empty());
  }
  // A ball around the joint halfway along the arm.
  const std::string link = midChainLink(*setup.model);
  {
    auto context = setup.context();
    setup.situation.obstacles.push_back(ball("probe", context->world().linkPose(link).translation(), 0.03));
  }
  auto context = setup.context();
  EXPECT_FALSE(context->stateValid(q, o));
  const StateCheck hit = context->validateState(q, o);
  EXPECT_FALSE(hit.valid);
  const BodyPair pair{hit.body_a, hit.body_b};
  ASSERT_TRUE(pair.count("probe")) << hit.body_a << " / " << hit.body_b;
  const std::string other = hit.body_a == "probe" ? hit.body_b : hit.body_a;
  EXPECT_TRUE(isRobotLink(*setup.model, other)) << other;
  context->world().setState(q, o);
  EXPECT_TRUE(contactPairs(context->world()).count(pair)) << "the planning world misses " << other << " / probe";
}

TEST(PlannerContextFilter, IgnoresExactlyTheNamedPairs) {
  const ContactFilter any{"source", {}};
  EXPECT_TRUE(any.ignores("source", "finger_left"));
  EXPECT_TRUE(any.ignores("table", "source"));
  EXPECT_TRUE(any.ignores("source", "source"));
  EXPECT_FALSE(any.ignores("table", "finger_left"));
  EXPECT_FALSE(any.ignores("receiver", "table"));
  EXPECT_FALSE(any.ignores("sourced", "table"));

  const ContactFilter hand{"source", {"finger_left", "finger_right"}};
  EXPECT_TRUE(hand.ignores("source", "finger_left"));
  EXPECT_TRUE(hand.ignores("finger_right", "source"));
  EXPECT_FALSE(hand.ignores("source", "gripper_base"));
  EXPECT_FALSE(hand.ignores("source", "table"));
  EXPECT_FALSE(hand.ignores("finger_left", "table"));
  EXPECT_FALSE(hand.ignores("finger_left", "finger_right"));
  EXPECT_FALSE(hand.ignores("table", "receiver"));
}

TEST(PlannerContext, StateChecksWithAFilterIgnoreOnlyItsPairs) {
  SceneSetup setup("iiwa14_default");
  const Eigen::VectorXd& q = setup.situation.joints;
  const double o = setup.situation.gripper_opening;
  auto probe_context = setup.context();
  Pose pose = Pose::Identity();
  pose.translation() = besideTheGripper(setup, *probe_context, 0.15) - Vec3(0.0, 0.0, 0.05);
  const Placement near = placeAtClearance(probe_context->world(), "source", pose, 0.002);
  setup.situation.source_pose = near.pose;
  setup.situation.source_pose.translation() += 0.015 * near.towards_robot;
  auto context = setup.context();
  ASSERT_FALSE(context->stateValid(q, o));
  context->world().setState(q, o);
  const std::set<BodyPair> pairs = contactPairs(context->world());
  std::vector<std::string> touched;
  for (const BodyPair& pair : pairs) {
    ASSERT_TRUE(pair.count("source"));
    touched.push_back(*pair.begin() == "source" ? *pair.rbegin() : *pair.begin());
  }
  ASSERT_FALSE(touched.empty());

  EXPECT_TRUE(context->stateValid(q, o, {"source", {}}));
  EXPECT_TRUE(context->stateValid(q, o, {"source", touched}));
  EXPECT_FALSE(context->stateValid(q, o, {"source", {"table", "receiver"}}));
  EXPECT_FALSE(context->stateValid(q, o, {"receiver", {}}));
  if (touched.size() == 1) {
    EXPECT_TRUE(context->stateValid(q, o, {touched[0], {"source"}}));
  }
  EXPECT_TRUE(context->validateState(q, o, {"source", {}}).valid);
  EXPECT_TRUE(context->validateState(q, o, {"source", touched}).valid);

  // A second contact elsewhere on the arm is not covered by the source's filter.
  const std::string link = midChainLink(*setup.model);
  setup.situation.obstacles.push_back(ball("probe", context->world().linkPose(link).translation(), 0.03));
  context->setSituation(setup.situation);
  EXPECT_FALSE(context->stateValid(q, o, {"source", {}}));
  EXPECT_FALSE(context->stateValid(q, o, {"probe", {}}));
}

// Regression: validateState with a filter once kept a pointer into a temporary contact list.
TEST(PlannerContext, ValidateStateWithAFilterNamesTheRemainingPair) {
  SceneSetup setup("iiwa14_default");
  const Eigen::VectorXd& q = setup.situation.joints;
  const double o = setup.situation.gripper_opening;
  auto probe_context = setup.context();
  Pose pose = Pose::Identity();
  pose.translation() = besideTheGripper(setup, *probe_context, 0.15) - Vec3(0.0, 0.0, 0.05);
  const Placement near = placeAtClearance(probe_context->world(), "source", pose, 0.002);
  setup.situation.source_pose = near.pose;
  setup.situation.source_pose.translation() += 0.015 * near.towards_robot;
  auto context = setup.context();
  // Only source-hand contacts: a filter on another body leaves them.
  const StateCheck unfiltered = context->validateState(q, o, {"table", {}});
  EXPECT_FALSE(unfiltered.valid);
  EXPECT_TRUE(unfiltered.body_a == "source" || unfiltered.body_b == "source")
      << unfiltered.body_a << " / " << unfiltered.body_b;
  // With a probe at the mid-arm joint, ignoring the source leaves the probe's pair.
  const std::string link = midChainLink(*setup.model);
  setup.situation.obstacles.push_back(ball("probe", context->world().linkPose(link).translation(), 0.03));
  context->setSituation(setup.situation);
  const StateCheck rest = context->validateState(q, o, {"source", {}});
  EXPECT_FALSE(rest.valid);
  EXPECT_TRUE(rest.body_a == "probe" || rest.body_b == "probe") << rest.body_a << " / " << rest.body_b;
}

TEST_P(PlannerContextScenes, TrajectoryChecksAgreeOnTheObstacleAndTime) {
  SceneSetup setup(GetParam());
  const double o = setup.situation.gripper_opening;
  JointTrajectory trajectory;
  Eigen::VectorXd end = setup.situation.joints;
  end[0] += 1.0;
  trajectory.times = {0.0, 2.0};
  trajectory.positions = {setup.situation.joints, end};
  {
    auto context = setup.context();
    const TrajectoryCheck plan = context->checkTrajectory(trajectory, o);
    const TrajectoryCheck valid = context->validateTrajectory(trajectory, o);
    EXPECT_TRUE(plan.valid) << plan.body_a << " / " << plan.body_b << " at " << plan.first_invalid_time;
    EXPECT_TRUE(valid.valid) << valid.body_a << " / " << valid.body_b << " at " << valid.first_invalid_time;
    EXPECT_EQ(plan.states_checked, valid.states_checked);
    // A ball in the way of the mid-arm joint halfway through.
    context->world().setState(trajectory.positionAt(1.0), o);
    setup.situation.obstacles.push_back(
        ball("probe", context->world().linkPose(midChainLink(*setup.model)).translation(), 0.03));
  }
  // Unpadded, both worlds see the same geometry: the same pair within one interpolation step.
  PlannerContext exact(setup.model, 0.0);
  exact.setSituation(setup.situation);
  const TrajectoryCheck plan = exact.checkTrajectory(trajectory, o);
  const TrajectoryCheck valid = exact.validateTrajectory(trajectory, o);
  ASSERT_FALSE(plan.valid);
  ASSERT_FALSE(valid.valid);
  EXPECT_EQ((BodyPair{plan.body_a, plan.body_b}), (BodyPair{valid.body_a, valid.body_b}))
      << plan.body_a << " / " << plan.body_b << " vs " << valid.body_a << " / " << valid.body_b;
  EXPECT_TRUE(plan.body_a == "probe" || plan.body_b == "probe");
  EXPECT_GT(plan.first_invalid_time, 0.0);
  EXPECT_LT(valid.first_invalid_time, 1.0);
  EXPECT_GT(plan.penetration_depth, 0.0);
  KinematicData data(*setup.model);
  TrajectoryCheckOptions options;
  options.gripper_opening = o;
  std::vector<double> times;
  forEachTrajectoryState(*setup.model, data, trajectory, options, [&](const Eigen::VectorXd&, double, double t) {
    times.push_back(t);
    return true;
  });
  ASSERT_GT(times.size(), 10u);
  double step = 0.0;
  for (std::size_t i = 1; i < times.size(); ++i) step = std::max(step, times[i] - times[i - 1]);
  EXPECT_LE(std::abs(plan.first_invalid_time - valid.first_invalid_time), step + 1e-12)
      << "plan " << plan.first_invalid_time << " s, validation " << valid.first_invalid_time << " s";
  // With the default padding the planning world meets the ball first, never later.
  auto padded = setup.context();
  const TrajectoryCheck careful = padded->checkTrajectory(trajectory, o);
  ASSERT_FALSE(careful.valid);
  EXPECT_LE(careful.first_invalid_time, valid.first_invalid_time + 1e-12);
  EXPECT_LE(careful.first_invalid_time, plan.first_invalid_time + 1e-12);
  EXPECT_FALSE(padded->validateTrajectory(trajectory, o).valid);
  EXPECT_DOUBLE_EQ(padded->validateTrajectory(trajectory, o).first_invalid_time, valid.first_invalid_time);
}

TEST_P(PlannerContextScenes, SolveIkReproducesToolPosesOfRandomConfigurations) {
  SceneSetup setup(GetParam());
  setup.situation.base_pose = makePose(Vec3(0.1, -0.2, 0.05), Vec3(0.0, 0.0, 0.6));
  auto context = setup.context();
  const KinematicModel& model = *setup.model;
  // From the mid configuration to anywhere takes more local solves than the planners' budget of
  // three (they seed from nearby states); the attempt budget still binds before the time budget.
  context->ikOptions().max_attempts = 40;
  context->ikOptions().timeout = 5.0;
  RandomStream random(17);
  int solved = 0;
  const int trials = 5;
  for (int i = 0; i < trials; ++i) {
    const Eigen::VectorXd q = model.randomConfiguration(random);
    const Pose target = context->toolPose(q);
    const IkResult result = context->solveIk(target, model.midConfiguration(), 100 + i);
    if (!result.ok()) continue;
    ++solved;
    const Pose reached = context->toolPose(result.q);
    EXPECT_LE((reached.translation() - target.translation()).norm(), context->ikOptions().position_tolerance + 1e-9);
    EXPECT_LE(rotationError(reached.linear(), target.linear()).norm(), context->ikOptions().rotation_tolerance + 1e-9);
    EXPECT_TRUE(model.withinLimits(result.q, 1e-9));
  }
  EXPECT_EQ(solved, trials);
  // The same seeds give the same answer.
  RandomStream again(17);
  const Eigen::VectorXd q = model.randomConfiguration(again);
  const IkResult a = context->solveIk(context->toolPose(q), model.midConfiguration(), 100);
  const IkResult b = context->solveIk(context->toolPose(q), model.midConfiguration(), 100);
  EXPECT_EQ(a.q, b.q);
}

INSTANTIATE_TEST_SUITE_P(PlannerContextRobots, PlannerContextScenes, ::testing::ValuesIn(kScenes));

TEST(PlanStatus, ToStringUsesMoveItNames) {
  EXPECT_STREQ(toString(PlanStatus::Success), "SUCCESS");
  EXPECT_STREQ(toString(PlanStatus::Infeasible), "INFEASIBLE");
  EXPECT_STREQ(toString(PlanStatus::NoIkSolution), "NO_IK_SOLUTION");
  EXPECT_STREQ(toString(PlanStatus::StartInCollision), "START_IN_COLLISION");
  EXPECT_STREQ(toString(PlanStatus::TimedOut), "TIMED_OUT");
  EXPECT_STREQ(toString(PlanStatus::Cancelled), "CANCELLED");
  EXPECT_STREQ(toString(PlanStatus::ValidationFailed), "VALIDATION_FAILED");
  EXPECT_STREQ(toString(PlanStatus::InvalidRequest), "INVALID_REQUEST");
}

/// A finished stack run with the given outcome and invalid reasons.
StackResult stackResult(PlanStatus status, bool found, std::map<std::string, long> reasons) {
  StackResult result;
  result.status = status;
  result.found = found;
  result.score = found ? 0.75 : 0.0;
  long invalid = 0;
  for (const auto& [name, count] : reasons) invalid += count;
  result.statistics.invalid_reasons = std::move(reasons);
  result.statistics.valid_evaluations = found ? 4 : 0;
  result.statistics.evaluations = invalid + result.statistics.valid_evaluations;
  result.statistics.seconds = 0.125;
  return result;
}

/// setFromStack's verdict on a stack result.
PlanResult fromStack(const StackResult& stack) {
  PlanResult result;
  setFromStack(result, stack);
  return result;
}

TEST(PlanStatus, ReportFromStackMapsOutcomes) {
  const auto status = [](PlanStatus s, bool found, std::map<std::string, long> reasons) {
    return fromStack(stackResult(s, found, std::move(reasons))).status;
  };
  // Found wins over how the run ended.
  EXPECT_EQ(status(PlanStatus::Success, true, {{"ik grasp", 3}}), PlanStatus::Success);
  EXPECT_EQ(status(PlanStatus::TimedOut, true, {}), PlanStatus::Success);
  EXPECT_EQ(status(PlanStatus::Cancelled, true, {{"collision grasp", 2}}), PlanStatus::Success);
  // Deadline and cancellation without a plan.
  EXPECT_EQ(status(PlanStatus::TimedOut, false, {{"ik grasp", 3}}), PlanStatus::TimedOut);
  EXPECT_EQ(status(PlanStatus::Cancelled, false, {{"collision pour", 3}}), PlanStatus::Cancelled);
  // Only IK failures besides geometric filters: the targets are out of reach.
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"ik grasp", 5}}), PlanStatus::NoIkSolution);
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"ik pregrasp", 2}, {"ik grasp", 1}, {"tilt", 9}}),
            PlanStatus::NoIkSolution);
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"ik", 1}}), PlanStatus::NoIkSolution);
  // A sample that reached a collision or joint-jump check makes it Infeasible.
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"ik grasp", 9}, {"collision pregrasp", 1}}),
            PlanStatus::Infeasible);
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"collision", 4}}), PlanStatus::Infeasible);
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"ik", 3}, {"joint jump", 1}}), PlanStatus::Infeasible);
  // No IK failure at all, or no reasons: Infeasible.
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {{"tilt", 4}}), PlanStatus::Infeasible);
  EXPECT_EQ(status(PlanStatus::Infeasible, false, {}), PlanStatus::Infeasible);
}

TEST(PlanStatus, ReportFromStackCarriesStatisticsAndAMessage) {
  const StackResult found = stackResult(PlanStatus::Success, true, {{"ik grasp", 2}});
  const PlanResult ok = fromStack(found);
  EXPECT_TRUE(ok.ok());
  EXPECT_DOUBLE_EQ(ok.report.seconds, 0.125);
  EXPECT_EQ(ok.report.statistics.evaluations, 6);
  EXPECT_EQ(ok.report.statistics.invalid_reasons, found.statistics.invalid_reasons);
  EXPECT_NE(ok.report.message.find("plan found"), std::string::npos) << ok.report.message;
  EXPECT_NE(ok.report.message.find("6 evaluations"), std::string::npos) << ok.report.message;

  const PlanResult failed =
      fromStack(stackResult(PlanStatus::Infeasible, false, {{"ik grasp", 1}, {"collision grasp", 7}}));
  EXPECT_FALSE(failed.ok());
  EXPECT_NE(failed.report.message.find("'collision grasp'"), std::string::npos) << failed.report.message;
  const PlanResult late = fromStack(stackResult(PlanStatus::TimedOut, false, {{"ik pour", 3}}));
  EXPECT_NE(late.report.message.find("deadline"), std::string::npos) << late.report.message;
  EXPECT_NE(late.report.message.find("'ik pour'"), std::string::npos) << late.report.message;
  const PlanResult stopped = fromStack(stackResult(PlanStatus::Cancelled, false, {}));
  EXPECT_NE(stopped.report.message.find("cancelled"), std::string::npos) << stopped.report.message;
}

}  // namespace
}  // namespace decant
