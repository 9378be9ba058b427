// The joint-space RRTConnect fallback (seed 001 §7.3) on the shipped scenes of both robots: paths
// around an obstacle that are collision-free when re-checked densely, the start/goal statuses,
// deadlines and cancellation, validation-only obstacles, extra allowed contacts, determinism by
// seed (also across threads), misuse, and the velocity-limited timing.

#include "decant/planners/ompl_planner.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/kinematics/situation_kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace decant {
namespace {

/// Joint 1 swing between the start (the scene's initial joints) and the goal [rad]: about 0.65 m
/// of tool travel on both robots, past the receiver on the iiwa and along the table on the PR2.
constexpr double kSwing = -1.0;
/// Edge of the obstacle cube put on the straight joint-space path [m].
constexpr double kObstacleSize = 0.12;
/// Planning budget of the ordinary queries [s]: generous, so that load (a sanitizer build running
/// tests in parallel) never cuts the simplification short and so never decides a result.
constexpr double kTimeLimit = 30.0;

/// A world-aligned box of full extents `size` centred at `centre`.
CollisionShape boxShape(const std::string& name, const Vec3& size) {
  CollisionShape shape;
  shape.name = name;
  shape.shape = Shape::box(size.x(), size.y(), size.z());
  return shape;
}

Pose translation(const Vec3& position) {
  Pose pose = Pose::Identity();
  pose.translation() = position;
  return pose;
}

/// A two-waypoint trajectory from a to b.
JointTrajectory straight(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  JointTrajectory trajectory;
  trajectory.times = {0.0, 1.0};
  trajectory.positions = {a, b};
  return trajectory;
}

bool names(const std::string& a, const std::string& b, const std::string& body) { return a == body || b == body; }

bool sameTrajectory(const JointTrajectory& a, const JointTrajectory& b) {
  if (a.times != b.times || a.positions.size() != b.positions.size()) return false;
  for (std::size_t k = 0; k < a.positions.size(); ++k)
    if (a.positions[k] != b.positions[k]) return false;
  return true;
}

/// One shipped scene with a planner context set up for it.
class OmplPlannerTest : public ::testing::TestWithParam<const char*> {
protected:
  void SetUp() override {
    const SceneModel scene = library_.scene(GetParam());
    model_ = std::make_shared<const KinematicModel>(library_.robot(scene.robot));
    situation_ = situationFromScene(scene, library_, *model_);
    context_ = makeContext();
    start_ = situation_.joints;
    goal_ = start_;
    goal_[0] += kSwing;
    ASSERT_TRUE(context_->stateValid(start_, 0.0));
    ASSERT_TRUE(context_->stateValid(goal_, 0.0));
  }

  std::unique_ptr<PlannerContext> makeContext() const {
    auto context = std::make_unique<PlannerContext>(model_);
    context->setSituation(situation_);
    return context;
  }

  /// The tool position halfway along the straight joint-space path.
  Vec3 midTool() { return context_->toolPose(0.5 * (start_ + goal_)).translation(); }

  /// Adds a cube at `centre` to the planning world, the validation world, or both.
  static void addCube(PlannerContext& context, const std::string& name, const Vec3& centre, bool planning = true,
                      bool validation = true) {
    const std::vector<CollisionShape> shapes{boxShape("cube", Vec3::Constant(kObstacleSize))};
    if (planning) context.world().addObject(name, shapes, translation(centre));
    if (validation) context.validation().addObject(name, shapes, translation(centre));
  }

  /// The obstacle "pillar" across the straight path in both worlds.
  static void addPillar(PlannerContext& context, const Vec3& centre) { addCube(context, "pillar", centre); }

  JointPathRequest request(std::uint64_t seed) const {
    JointPathRequest r;
    r.situation = situation_;
    r.situation.joints = start_;
    r.goal = goal_;
    r.parameters.time_limit = kTimeLimit;
    r.seed = seed;
    return r;
  }

  /// A closed shell of 2 cm walls around the hand links at the goal, 3 cm clear of them, that
  /// every other link may cross: a goal no continuous motion reaches from outside.
  std::vector<std::pair<std::string, std::string>> cageHandAtGoal(PlannerContext& context) const {
    context.world().setState(goal_, 0.0);
    Eigen::AlignedBox3d hand;
    for (const std::string& link : context.handLinks()) {
      const LinkModel& model = model_->robot().links[static_cast<std::size_t>(model_->robot().linkIndex(link))];
      for (const CollisionShape& shape : model.collision)
        hand.extend(shape.shape.boundingBox(context.world().linkPose(link) * shape.origin));
    }
    constexpr double kClearance = 0.03, kWall = 0.02;
    const Vec3 inner = hand.sizes() + Vec3::Constant(2 * kClearance);
    const Vec3 outer = inner + Vec3::Constant(2 * kWall);
    std::vector<CollisionShape> walls;
    for (int axis = 0; axis < 3; ++axis) {
      for (const double side : {-1.0, 1.0}) {
        Vec3 size = outer;
        size[axis] = kWall;
        CollisionShape wall = boxShape("wall" + std::to_string(2 * axis + (side > 0)), size);
        wall.origin.translation()[axis] = side * 0.5 * (inner[axis] + kWall);
        walls.push_back(wall);
      }
    }
    context.world().addObject("cage", walls, translation(hand.center()));
    context.validation().addObject("cage", walls, translation(hand.center()));
    std::vector<std::pair<std::string, std::string>> allowed;
    for (const LinkModel& link : model_->robot().links) {
      const auto& hand_links = context.handLinks();
      if (std::find(hand_links.begin(), hand_links.end(), link.name) == hand_links.end())
        allowed.emplace_back("cage", link.name);
    }
    return allowed;
  }

  ModelLibrary library_{DECANT_TEST_MODEL_DIR};
  std::shared_ptr<const KinematicModel> model_;
  Situation situation_;
  std::unique_ptr<PlannerContext> context_;
  Eigen::VectorXd start_, goal_;
};

TEST_P(OmplPlannerTest, FindsACollisionFreePathAroundAnObstacle) {
  addPillar(*context_, midTool());
  // The straight joint-space path runs through the pillar.
  const TrajectoryCheck blocked = context_->checkTrajectory(straight(start_, goal_), 0.0);
  ASSERT_FALSE(blocked.valid);
  EXPECT_TRUE(names(blocked.body_a, blocked.body_b, "pillar")) << blocked.body_a << " " << blocked.body_b;

  const JointPathPlan result = JointPathPlanner(*context_).solve(request(1));
  ASSERT_EQ(result.status, PlanStatus::Success) << result.report.message;
  const JointTrajectory& trajectory = result.trajectory;
  ASSERT_GE(trajectory.size(), 3u);  // a straight segment is blocked
  EXPECT_EQ(trajectory.positions.front(), start_);
  EXPECT_EQ(trajectory.positions.back(), goal_);
  EXPECT_NO_THROW(trajectory.requireValid(model_->dof(), "trajectory"));
  for (const Eigen::VectorXd& q : trajectory.positions) EXPECT_TRUE(model_->withinLimits(q, 1e-9)) << q.transpose();

  const TrajectoryCheck dense = context_->checkTrajectory(trajectory, 0.0);
  EXPECT_TRUE(dense.valid) << dense.body_a << " - " << dense.body_b << " at " << dense.first_invalid_time;
  EXPECT_GT(dense.states_checked, 50u);
  EXPECT_TRUE(context_->validateTrajectory(trajectory, 0.0).valid);

  double length = 0.0;
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k)
    length += (trajectory.positions[k + 1] - trajectory.positions[k]).norm();
  EXPECT_NEAR(result.joint_length, length, 1e-9);
  EXPECT_GT(result.joint_length, (goal_ - start_).norm());
  // Simplified: no longer than a few times the straight distance.
  EXPECT_LT(result.joint_length, 4.0 * (goal_ - start_).norm());
  EXPECT_GT(result.report.statistics.evaluations, 0);
  EXPECT_GT(result.report.seconds, 0.0);
}

TEST_P(OmplPlannerTest, AContainerClearanceIsKeptWhereTheEndsAllowIt) {
  addPillar(*context_, midTool());
  JointPathRequest r = request(1);
  r.container_clearance = 0.01;
  const JointPathPlan result = JointPathPlanner(*context_).solve(r);
  ASSERT_EQ(result.status, PlanStatus::Success) << result.report.message;
  context_->setContainerPadding(0.01);
  const TrajectoryCheck padded = context_->checkTrajectory(result.trajectory, 0.0);
  context_->setContainerPadding(0.0);
  EXPECT_TRUE(padded.valid) << padded.body_a << " - " << padded.body_b;
  // A clearance no end state can keep (half a metre around the containers) falls back to true
  // sizes instead of reporting the start in collision.
  r.container_clearance = 0.5;
  context_->setContainerPadding(0.5);
  ASSERT_FALSE(context_->stateValid(start_, 0.0) && context_->stateValid(goal_, 0.0));
  context_->setContainerPadding(0.0);
  EXPECT_EQ(JointPathPlanner(*context_).solve(r).status, PlanStatus::Success);
  r.container_clearance = -0.01;
  EXPECT_THROW(JointPathPlanner(*context_).solve(r), InvalidArgument);
}

TEST_P(OmplPlannerTest, SameSeedGivesTheSameTrajectory) {
  addPillar(*context_, midTool());
  const JointPathPlan first = JointPathPlanner(*context_).solve(request(7));
  const JointPathPlan second = JointPathPlanner(*context_).solve(request(7));
  ASSERT_EQ(first.status, PlanStatus::Success) << first.report.message;
  ASSERT_EQ(second.status, PlanStatus::Success) << second.report.message;
  EXPECT_TRUE(sameTrajectory(first.trajectory, second.trajectory));
  EXPECT_EQ(first.joint_length, second.joint_length);

  // The seed is what decides: some other seed leads elsewhere.
  bool any_differs = false;
  for (const std::uint64_t seed : {8u, 9u, 10u}) {
    const JointPathPlan other = JointPathPlanner(*context_).solve(request(seed));
    ASSERT_EQ(other.status, PlanStatus::Success) << other.report.message;
    any_differs = any_differs || !sameTrajectory(first.trajectory, other.trajectory);
  }
  EXPECT_TRUE(any_differs);
}

TEST_P(OmplPlannerTest, ConcurrentContextsGiveTheSequentialAnswers) {
  const Vec3 pillar = midTool();
  addPillar(*context_, pillar);
  const std::vector<std::uint64_t> seeds{11, 12};
  std::vector<JointPathPlan> sequential;
  for (const std::uint64_t seed : seeds) sequential.push_back(JointPathPlanner(*context_).solve(request(seed)));

  std::vector<JointPathPlan> concurrent(seeds.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    threads.emplace_back([&, i] {
      const std::unique_ptr<PlannerContext> own = makeContext();
      addPillar(*own, pillar);
      concurrent[i] = JointPathPlanner(*own).solve(request(seeds[i]));
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    ASSERT_EQ(sequential[i].status, PlanStatus::Success) << sequential[i].report.message;
    ASSERT_EQ(concurrent[i].status, PlanStatus::Success) << concurrent[i].report.message;
    EXPECT_TRUE(sameTrajectory(sequential[i].trajectory, concurrent[i].trajectory)) << "seed " << seeds[i];
  }
}

TEST_P(OmplPlannerTest, StartInCollisionNamesThePair) {
  addCube(*context_, "blocker", context_->toolPose(start_).translation());
  const JointPathPlan result = JointPathPlanner(*context_).solve(request(1));
  EXPECT_EQ(result.status, PlanStatus::StartInCollision);
  EXPECT_NE(result.report.message.find("blocker"), std::string::npos) << result.report.message;
  EXPECT_EQ(result.trajectory.size(), 0u);
}

TEST_P(OmplPlannerTest, GoalInCollisionIsInfeasible) {
  addCube(*context_, "blocker", context_->toolPose(goal_).translation());
  const JointPathPlan result = JointPathPlanner(*context_).solve(request(1));
  EXPECT_EQ(result.status, PlanStatus::Infeasible);
  EXPECT_NE(result.report.message.find("goal in collision"), std::string::npos) << result.report.message;
  EXPECT_NE(result.report.message.find("blocker"), std::string::npos) << result.report.message;
  EXPECT_EQ(result.trajectory.size(), 0u);
}

TEST_P(OmplPlannerTest, UnreachableGoalTimesOutWithinTheDeadline) {
  JointPathRequest r = request(3);
  r.allowed_contacts = cageHandAtGoal(*context_);
  // Long enough that the 10 % slack covers scheduling noise on a loaded machine.
  constexpr double kDeadline = 0.5;
  const Stopwatch clock;
  const JointPathPlan result = JointPathPlanner(*context_).solve(r, Termination::within(kDeadline));
  const double elapsed = clock.seconds();
  EXPECT_EQ(result.status, PlanStatus::TimedOut) << result.report.message;
  EXPECT_LE(elapsed, 1.1 * kDeadline);
  EXPECT_GE(elapsed, kDeadline);
  EXPECT_EQ(result.trajectory.size(), 0u);
  // The extra allowed pairs held only during the query, in both worlds.
  for (const auto& [a, b] : r.allowed_contacts) {
    EXPECT_FALSE(context_->world().allowed().allowed(a, b)) << a << " " << b;
    EXPECT_FALSE(context_->validation().allowed().allowed(a, b)) << a << " " << b;
  }
}

TEST_P(OmplPlannerTest, CancellationStopsTheSearch) {
  JointPathRequest r = request(3);
  r.allowed_contacts = cageHandAtGoal(*context_);
  std::atomic<bool> cancel{false};
  Termination termination;
  termination.cancel = &cancel;
  const Stopwatch clock;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    cancel = true;
  });
  const JointPathPlan result = JointPathPlanner(*context_).solve(r, termination);
  canceller.join();
  EXPECT_EQ(result.status, PlanStatus::Cancelled) << result.report.message;
  EXPECT_LT(clock.seconds(), 0.5 * kTimeLimit);
}

TEST_P(OmplPlannerTest, ValidationOnlyObstacleGivesValidationFailed) {
  // Only the validation world has the ghost, so the planner takes the straight path through it.
  addCube(*context_, "ghost", midTool(), /*planning=*/false, /*validation=*/true);
  const JointPathPlan result = JointPathPlanner(*context_).solve(request(1));
  ASSERT_EQ(result.status, PlanStatus::ValidationFailed) << result.report.message;
  EXPECT_TRUE(names(result.report.validation_body_a, result.report.validation_body_b, "ghost"))
      << result.report.validation_body_a << " " << result.report.validation_body_b;
  EXPECT_NE(result.report.message.find("ghost"), std::string::npos) << result.report.message;
  EXPECT_GT(result.report.validation_seconds, 0.0);
}

TEST_P(OmplPlannerTest, AllowedContactsHoldInBothWorldsDuringTheQueryOnly) {
  addCube(*context_, "blocker", context_->toolPose(goal_).translation());
  JointPathRequest r = request(5);
  for (const LinkModel& link : model_->robot().links) r.allowed_contacts.emplace_back("blocker", link.name);
  const JointPathPlan result = JointPathPlanner(*context_).solve(r);
  ASSERT_EQ(result.status, PlanStatus::Success) << result.report.message;
  EXPECT_EQ(result.trajectory.positions.back(), goal_);
  // Afterwards the blocker counts again.
  EXPECT_FALSE(context_->stateValid(goal_, 0.0));
  EXPECT_FALSE(context_->validateState(goal_, 0.0).valid);
}

TEST_P(OmplPlannerTest, StartEqualToGoalGivesTheStartAlone) {
  JointPathRequest r = request(1);
  r.goal = r.situation.joints;
  const JointPathPlan result = JointPathPlanner(*context_).solve(r);
  ASSERT_EQ(result.status, PlanStatus::Success) << result.report.message;
  ASSERT_EQ(result.trajectory.size(), 1u);
  EXPECT_EQ(result.trajectory.positions.front(), start_);
  EXPECT_EQ(result.joint_length, 0.0);
}

TEST_P(OmplPlannerTest, MisuseNamesTheArgument) {
  const auto expectArgument = [&](const JointPathRequest& r, const std::string& argument) {
    try {
      JointPathPlanner(*context_).solve(r);
      ADD_FAILURE() << "no InvalidArgument for " << argument;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.argument(), argument) << e.what();
    }
  };
  JointPathRequest nan_start = request(1);
  nan_start.situation.joints[2] = std::numeric_limits<double>::quiet_NaN();
  expectArgument(nan_start, "request.situation.joints");
  JointPathRequest short_start = request(1);
  short_start.situation.joints = start_.head(model_->dof() - 1);
  expectArgument(short_start, "request.situation.joints");
  JointPathRequest nan_goal = request(1);
  nan_goal.goal[0] = std::numeric_limits<double>::infinity();
  expectArgument(nan_goal, "request.goal");
  JointPathRequest unknown_body = request(1);
  unknown_body.allowed_contacts = {{"table", "no_such_link"}};
  expectArgument(unknown_body, "request.allowed_contacts");
  JointPathRequest bad_step = request(1);
  bad_step.parameters.max_joint_step = 0.0;
  expectArgument(bad_step, "request.parameters.max_joint_step");
  // A failed request leaves no allowed pair behind.
  EXPECT_FALSE(context_->world().allowed().allowed("table", "no_such_link"));
}

INSTANTIATE_TEST_SUITE_P(ShippedScenes, OmplPlannerTest, ::testing::Values("iiwa14_default", "pr2_left_default"),
                         [](const auto& info) { return std::string(info.param); });

/// The iiwa14's model, optionally with one arm joint's URDF velocity limit removed.
std::shared_ptr<const KinematicModel> iiwa(int joint_without_limit = -1) {
  ModelLibrary library{DECANT_TEST_MODEL_DIR};
  RobotModel robot = library.robot("iiwa14");
  if (joint_without_limit >= 0)
    robot.joints[static_cast<std::size_t>(robot.armJoints()[static_cast<std::size_t>(joint_without_limit)])]
        .max_velocity = 0.0;
  return std::make_shared<const KinematicModel>(robot);
}

/// The speed each arm joint is timed at.
Eigen::VectorXd timedSpeeds(const KinematicModel& model, const OmplParameters& parameters) {
  Eigen::VectorXd speed(model.dof());
  const std::vector<int> arm = model.robot().armJoints();
  for (int i = 0; i < model.dof(); ++i) {
    const double limit = model.robot().joints[static_cast<std::size_t>(arm[static_cast<std::size_t>(i)])].max_velocity;
    speed[i] = (limit > 0.0 ? limit : parameters.joint_speed) * parameters.speed_scale;
  }
  return speed;
}

TEST(TimeJointPath, RespectsTheScaledVelocityLimits) {
  const auto model = iiwa(/*joint_without_limit=*/3);
  OmplParameters parameters;
  parameters.speed_scale = 0.4;
  parameters.joint_speed = 0.3;
  const Eigen::VectorXd speed = timedSpeeds(*model, parameters);
  EXPECT_DOUBLE_EQ(speed[3], 0.3 * 0.4);  // no URDF limit: joint_speed
  EXPECT_DOUBLE_EQ(speed[0], 1.4835 * 0.4);

  Eigen::VectorXd a = model->midConfiguration(), b = a, c = a;
  b << 0.8, -0.3, 0.2, -1.0, 0.5, 0.7, -1.2;
  c << -0.5, 0.4, 0.1, -0.2, 0.0, 0.2, 1.5;
  const JointTrajectory trajectory = timeJointPath(*model, {a, b, b, c}, parameters);
  EXPECT_EQ(trajectory.times.front(), 0.0);
  EXPECT_NO_THROW(trajectory.requireValid(model->dof(), "trajectory"));
  EXPECT_TRUE(trajectory.positions.front().isApprox(a, 1e-12));
  EXPECT_TRUE(trajectory.positions.back().isApprox(c, 1e-12));
  bool corner = false;  // the polyline's corner b is a waypoint; the repeated b is dropped
  for (const Eigen::VectorXd& q : trajectory.positions) corner = corner || q.isApprox(b, 1e-12);
  EXPECT_TRUE(corner);
  double fastest = 0.0;
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const double dt = trajectory.times[k + 1] - trajectory.times[k];
    const Eigen::ArrayXd ratio =
        (trajectory.positions[k + 1] - trajectory.positions[k]).cwiseAbs().array() / (speed.array() * dt);
    EXPECT_LE(ratio.maxCoeff(), 1.0 + 1e-12) << "segment " << k;
    fastest = std::max(fastest, ratio.maxCoeff());
  }
  EXPECT_NEAR(fastest, 1.0, 1e-9);  // between the ramps the slowest joint runs at its limit
  // Every joint's velocity change across a waypoint (from rest, to rest) stays within the acceleration.
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const double before = i > 0 ? trajectory.times[i] - trajectory.times[i - 1] : 0.0;
    const double after = i + 1 < trajectory.size() ? trajectory.times[i + 1] - trajectory.times[i] : 0.0;
    const Eigen::VectorXd v0 = i > 0 ? Eigen::VectorXd((trajectory.positions[i] - trajectory.positions[i - 1]) / before)
                                     : Eigen::VectorXd::Zero(model->dof());
    const Eigen::VectorXd v1 = i + 1 < trajectory.size()
                                   ? Eigen::VectorXd((trajectory.positions[i + 1] - trajectory.positions[i]) / after)
                                   : Eigen::VectorXd::Zero(model->dof());
    EXPECT_LE((v1 - v0).cwiseAbs().maxCoeff() / (0.5 * (before + after)), parameters.joint_acceleration * (1 + 1e-6))
        << "waypoint " << i;
  }
  // With a drive that accelerates at once, the timing is the velocity limits' alone: halving the
  // speed scale doubles the duration.
  parameters.joint_acceleration = 1000.0;
  const double quick = timeJointPath(*model, {a, b, c}, parameters).duration();
  EXPECT_LT(quick, trajectory.duration());
  parameters.speed_scale = 0.2;
  EXPECT_NEAR(timeJointPath(*model, {a, b, c}, parameters).duration(), 2.0 * quick, 0.02 * quick);
}

TEST(TimeJointPath, MisuseNamesTheArgument) {
  const auto model = iiwa();
  OmplParameters parameters;
  try {
    timeJointPath(*model, {}, parameters);
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "waypoints");
  }
  try {
    timeJointPath(*model, {model->midConfiguration(), Eigen::VectorXd::Zero(3)}, parameters);
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "waypoints[1]");
  }
  parameters.speed_scale = 0.0;
  try {
    timeJointPath(*model, {model->midConfiguration()}, parameters);
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "parameters.speed_scale");
  }
}

}  // namespace
}  // namespace decant
