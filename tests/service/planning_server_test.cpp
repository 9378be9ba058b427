// The planning server over real gRPC on loopback (issue 7 §1 and §3): a PlanningServer on a free
// port over the shipped models and a real SQLite experience store in a temporary directory, called
// through the generated stub. Every call of proto/decant/v1/planning.proto, plans checked against
// the library's own kinematics, determinism for a seed, field paths in INVALID_ARGUMENT answers,
// the client's deadline and cancellation, the bearer token, the request size limit, the experience
// store's warm start, the SimulatePour stream and the Stats counts.

#include "service_test_util.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <google/protobuf/util/message_differencer.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <thread>

namespace decant {
namespace {

using test::TempDir;
using test::describe;
using test::withoutTimes;
using test::secondsSince;
using test::kSlowdown;

const auto catalog = test::sharedCatalog;

using Clock = std::chrono::steady_clock;
using Stub = v1::PlanningService::Stub;

constexpr const char* kScene = "iiwa14_default";
constexpr const char* kRobot = "iiwa14";

/// A server on a free loopback port with its own SQLite store file, and a client stub.
struct TestServer {
  TempDir dir;
  std::string store_path = dir.file("store.sqlite");
  std::shared_ptr<SqliteExperienceStore> store;
  std::unique_ptr<PlanningServer> server;
  std::unique_ptr<Stub> stub;

  explicit TestServer(ServiceConfig config = {}) {
    config.listen_address = "127.0.0.1:0";
    config.store_path = store_path;
    if (config.worker_threads == 0) config.worker_threads = 2;
    store = std::make_shared<SqliteExperienceStore>(store_path);
    server = std::make_unique<PlanningServer>(config, catalog(), store, std::make_shared<KinematicPourSimulator>());
    stub = v1::PlanningService::NewStub(grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials()));
  }
};

/// A client context with a generous deadline, so that a hung server fails the test instead of hanging it.
std::unique_ptr<grpc::ClientContext> context(double seconds = 60.0 * kSlowdown) {
  auto c = std::make_unique<grpc::ClientContext>();
  const auto timeout = std::chrono::duration<double>(seconds);
  c->set_deadline(std::chrono::system_clock::now() +
                  std::chrono::duration_cast<std::chrono::system_clock::duration>(timeout));
  return c;
}

v1::Situation sceneSituation() {
  v1::Situation s;
  s.set_scene(kScene);
  return s;
}

/// Options with a seed, the store on or off, an evaluation budget and named parameters.
void setOptions(v1::PlanOptions* options, std::uint64_t seed, bool use_store, long evaluations = 0) {
  options->set_seed(seed);
  options->set_use_store(use_store);
  if (evaluations > 0) options->mutable_budget()->set_max_evaluations(evaluations);
}

v1::PlanGraspRequest graspRequest(std::uint64_t seed, bool use_store = false) {
  v1::PlanGraspRequest r;
  *r.mutable_situation() = sceneSituation();
  setOptions(r.mutable_options(), seed, use_store);
  return r;
}

/// Random starts a query may draw (init_guess_tries + init_guess_more_tries) in endlessGraspRequest.
constexpr double kEndlessTries = 2e6;

/// A grasp query that cannot succeed and does not end on its own: the source stands at the table's
/// far corner, out of the arm's reach, and the random start phase may draw 2e6 samples (about 30 s
/// here; with seed 1 none of the first 570,000 is valid); only a deadline or a cancellation ends it,
/// on a server whose evaluation limit lets it draw them (endlessConfig()).
/// A server configuration whose evaluation limit (which caps every query's evaluations in all)
/// lets endlessGraspRequest() run until its deadline.
ServiceConfig endlessConfig() {
  ServiceConfig config;
  config.limits.max_evaluations = 100000000;
  return config;
}

v1::PlanGraspRequest endlessGraspRequest() {
  v1::PlanGraspRequest r = graspRequest(1);
  v1::Vector3* at = r.mutable_situation()->mutable_source_pose()->mutable_position();
  at->set_x(1.03);
  at->set_y(0.57);
  at->set_z(0.30);
  auto& parameters = *r.mutable_options()->mutable_parameters();
  parameters["stack.init_guess_tries"] = kEndlessTries / 2;
  parameters["stack.init_guess_more_tries"] = kEndlessTries / 2;
  return r;
}

Eigen::VectorXd vectorOf(const google::protobuf::RepeatedField<double>& values) {
  Eigen::VectorXd v(values.size());
  for (int i = 0; i < values.size(); ++i) v[i] = values[i];
  return v;
}

Pose poseOf(const v1::Pose& pose) { return decodePose(pose, "pose", std::numeric_limits<double>::infinity()); }

/// The library's own kinematics of the scene, to check what the server answers.
struct Kinematics {
  std::shared_ptr<const KinematicModel> model = catalog()->robot(kRobot, "robot");
  Situation situation = situationFromScene(catalog()->scene(kScene, "scene"), catalog()->library(), *model);
  PlannerContext context{model};

  Kinematics() { context.setSituation(situation); }

  /// True when the tool pose at `joints` is `pose` within the IK tolerances.
  void expectToolPose(const google::protobuf::RepeatedField<double>& joints, const v1::Pose& pose,
                      const std::string& what) {
    ASSERT_EQ(joints.size(), model->dof()) << what;
    const Eigen::Matrix<double, 6, 1> e = poseError(context.toolPose(vectorOf(joints)), poseOf(pose));
    EXPECT_LT(e.head<3>().norm(), context.ikOptions().position_tolerance) << what;
    EXPECT_LT(e.tail<3>().norm(), context.ikOptions().rotation_tolerance) << what;
  }
  /// Every configuration within the joint limits.
  void expectWithinLimits(const google::protobuf::RepeatedField<double>& joints, const std::string& what) {
    ASSERT_EQ(joints.size(), model->dof()) << what;
    for (int i = 0; i < joints.size(); ++i) {
      EXPECT_GE(joints[i], model->lowerLimits()[i] - 1e-9) << what << " joint " << i;
      EXPECT_LE(joints[i], model->upperLimits()[i] + 1e-9) << what << " joint " << i;
    }
  }
};

/// A trajectory with the arm's joint names, at least two points, increasing times.
void expectTrajectory(const v1::JointTrajectory& t, const KinematicModel& model, const std::string& what) {
  ASSERT_EQ(t.joint_names_size(), model.dof()) << what;
  for (int i = 0; i < model.dof(); ++i) EXPECT_EQ(t.joint_names(i), model.jointNames()[static_cast<std::size_t>(i)]);
  ASSERT_GE(t.points_size(), 2) << what;
  for (int i = 0; i < t.points_size(); ++i) {
    ASSERT_EQ(t.points(i).positions_size(), model.dof()) << what << " point " << i;
    if (i > 0) {
      EXPECT_GT(t.points(i).time_from_start(), t.points(i - 1).time_from_start()) << what << " point " << i;
    }
  }
}

v1::PlanGraspResponse planGraspOk(Stub& stub, const v1::PlanGraspRequest& request) {
  v1::PlanGraspResponse response;
  const grpc::Status status = stub.PlanGrasp(context().get(), request, &response);
  EXPECT_TRUE(status.ok()) << describe(status);
  EXPECT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
  return response;
}

/// The scene with the source in the gripper as the grasp left it.
v1::Situation heldSituation(const v1::PlanGraspResponse& grasp, v1::Situation situation = sceneSituation()) {
  v1::RobotState* state = situation.mutable_robot_state();
  state->clear_joint_positions();
  for (const double q : grasp.grasp_joints()) state->add_joint_positions(q);
  state->set_gripper_opening(grasp.close_opening());
  *situation.mutable_source_in_tool() = grasp.source_in_tool();
  return situation;
}

v1::StatsResponse stats(Stub& stub) {
  v1::StatsResponse response;
  const grpc::Status status = stub.Stats(context().get(), v1::StatsRequest(), &response);
  EXPECT_TRUE(status.ok()) << describe(status);
  return response;
}

bool healthy(Stub& stub) {
  v1::HealthResponse response;
  const grpc::Status status = stub.Health(context(10.0 * kSlowdown).get(), v1::HealthRequest(), &response);
  return status.ok() && response.status() == "SERVING";
}

// --- Listing and health ------------------------------------------------------------------------

TEST(PlanningServer, HealthAnswersServingWithVersionAndUptime) {
  const Clock::time_point before_server = Clock::now();
  TestServer s;
  EXPECT_GT(s.server->port(), 0);
  EXPECT_EQ(s.server->address(), "127.0.0.1:" + std::to_string(s.server->port()));
  v1::HealthResponse first;
  grpc::Status status = s.stub->Health(context().get(), v1::HealthRequest(), &first);
  ASSERT_TRUE(status.ok()) << describe(status);
  EXPECT_EQ(first.status(), "SERVING");
  EXPECT_FALSE(first.version().empty());
  // The uptime is the server's age: it grows by at least a known pause between two calls, and it
  // never exceeds the time this test has measured since before the server existed.
  const double pause = 0.2;
  std::this_thread::sleep_for(std::chrono::duration<double>(pause));
  v1::HealthResponse second;
  status = s.stub->Health(context().get(), v1::HealthRequest(), &second);
  ASSERT_TRUE(status.ok()) << describe(status);
  const double lifetime = secondsSince(before_server);
  EXPECT_GT(first.uptime_seconds(), 0.0);
  EXPECT_GE(second.uptime_seconds() - first.uptime_seconds(), pause);
  EXPECT_LE(second.uptime_seconds(), lifetime);
  EXPECT_LE(first.uptime_seconds(), lifetime - pause);
}

TEST(PlanningServer, ListsTheShippedRobotsScenesContainersAndMaterials) {
  TestServer s;
  v1::ListRobotsResponse robots;
  grpc::Status status = s.stub->ListRobots(context().get(), v1::ListRobotsRequest(), &robots);
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(robots.robots_size(), 4);
  EXPECT_EQ(robots.robots(0).name(), "iiwa14");
  EXPECT_EQ(robots.robots(1).name(), "panda");
  EXPECT_EQ(robots.robots(2).name(), "pr2_left");
  EXPECT_EQ(robots.robots(3).name(), "ur5e");
  EXPECT_EQ(robots.robots(3).joint_names_size(), 6);
  EXPECT_EQ(robots.robots(3).tool_link(), "tool_frame");
  const v1::RobotInfo& iiwa = robots.robots(0);
  const auto model = catalog()->robot(kRobot, "robot");
  ASSERT_EQ(iiwa.joint_names_size(), 7);
  ASSERT_EQ(iiwa.lower_limits_size(), 7);
  ASSERT_EQ(iiwa.upper_limits_size(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(iiwa.joint_names(i), model->jointNames()[static_cast<std::size_t>(i)]);
    EXPECT_LT(iiwa.lower_limits(i), iiwa.upper_limits(i));
    EXPECT_EQ(iiwa.lower_limits(i), model->lowerLimits()[i]);
  }
  EXPECT_FALSE(iiwa.base_link().empty());
  EXPECT_FALSE(iiwa.tool_link().empty());
  EXPECT_LT(iiwa.gripper_min_opening(), iiwa.gripper_max_opening());
  ASSERT_EQ(robots.scenes_size(), 4);
  EXPECT_EQ(robots.scenes(0), "iiwa14_default");
  EXPECT_EQ(robots.scenes(1), "panda_default");
  EXPECT_EQ(robots.scenes(2), "pr2_left_default");
  EXPECT_EQ(robots.scenes(3), "ur5e_default");

  v1::ListContainersResponse containers;
  status = s.stub->ListContainers(context().get(), v1::ListContainersRequest(), &containers);
  ASSERT_TRUE(status.ok()) << describe(status);
  EXPECT_EQ(containers.containers_size(), static_cast<int>(catalog()->containerNames().size()));
  EXPECT_EQ(containers.containers_size(), 20);
  bool cup = false, bowl = false;
  for (const v1::ContainerInfo& c : containers.containers()) {
    EXPECT_TRUE(c.role() == "source" || c.role() == "receiver") << c.name() << ": " << c.role();
    EXPECT_GT(c.height(), 0.0) << c.name();
    EXPECT_GE(c.mouth_points(), 3) << c.name();
    if (c.name() == "cup_wide") {
      cup = true;
      EXPECT_EQ(c.role(), "source");
      EXPECT_TRUE(c.graspable());
      EXPECT_GT(c.grasp_width(), 0.0);
      EXPECT_GT(c.empty_mass(), 0.0);
    }
    if (c.name() == "receiver_bowl") {
      bowl = true;
      EXPECT_EQ(c.role(), "receiver");
    }
  }
  EXPECT_TRUE(cup);
  EXPECT_TRUE(bowl);
  ASSERT_EQ(containers.materials_size(), 8);
  EXPECT_NE(std::find(containers.materials().begin(), containers.materials().end(), "rice"),
            containers.materials().end());
}

// --- Planning calls ----------------------------------------------------------------------------

TEST(PlanningServer, PlanGraspPlansTheFamilyAskedForAndItsOutcomeIsFiledUnderIt) {
  TestServer s;
  v1::PlanGraspRequest request = graspRequest(7);
  request.set_family("rim");
  const v1::PlanGraspResponse rim = planGraspOk(*s.stub, request);
  ASSERT_EQ(rim.report().status(), v1::SUCCESS) << rim.report().message();
  EXPECT_EQ(rim.family(), "rim");
  // Reported with its family, the outcome is the rim's experience, not the body's.
  v1::ReportOutcomeRequest outcome;
  outcome.set_planner("grasp");
  *outcome.mutable_situation() = request.situation();
  outcome.mutable_parameters()->CopyFrom(rim.parameters());
  outcome.set_success(true);
  outcome.set_grasp_family(rim.family());
  v1::ReportOutcomeResponse stored;
  const grpc::Status status = s.stub->ReportOutcome(context().get(), outcome, &stored);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(s.store->count("grasp_rim"), 1u);
  EXPECT_EQ(s.store->count("grasp"), 0u);
  // A family the cup does not offer is refused, naming the field.
  request.set_family("handle");
  v1::PlanGraspResponse none;
  const grpc::Status refused = s.stub->PlanGrasp(context().get(), request, &none);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("family"), std::string::npos) << refused.error_message();
}

TEST(PlanningServer, PlanGraspReturnsAValidPlanAndIsDeterministicForASeed) {
  TestServer s;
  Kinematics k;
  const v1::PlanGraspResponse first = planGraspOk(*s.stub, graspRequest(7));
  ASSERT_EQ(first.report().status(), v1::SUCCESS);
  ASSERT_EQ(first.parameters_size(), 3);
  EXPECT_TRUE(std::isfinite(first.score()));
  EXPECT_EQ(first.family(), "body");  // the scene's cup is held by its body
  k.expectToolPose(first.grasp_joints(), first.grasp_pose(), "grasp");
  k.expectToolPose(first.pregrasp_joints(), first.pregrasp_pose(), "pregrasp");
  k.expectWithinLimits(first.grasp_joints(), "grasp");
  EXPECT_GT(first.approach_opening(), first.close_opening());
  // Grasped, the source sits where it stands: grasp pose times source-in-tool is the source pose.
  const Pose source = poseOf(first.grasp_pose()) * poseOf(first.source_in_tool());
  EXPECT_LT((source.translation() - k.situation.source_pose.translation()).norm(), 1e-6);
  expectTrajectory(first.approach(), *k.model, "approach");
  EXPECT_EQ(vectorOf(first.approach().points(0).positions()), vectorOf(first.pregrasp_joints()));
  const v1::Statistics& statistics = first.report().statistics();
  EXPECT_GT(statistics.evaluations(), 0);
  EXPECT_GT(statistics.valid_evaluations(), 0);
  EXPECT_LE(statistics.evaluations(), 1000 + 4200 + 100);  // CMA-ES budget plus the random starts at most
  EXPECT_EQ(statistics.start_source(), "random");           // use_store off
  EXPECT_GT(first.report().seconds(), 0.0);

  // The same seed and parameters give the same plan, bit for bit; another seed another one.
  const v1::PlanGraspResponse again = planGraspOk(*s.stub, graspRequest(7));
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(withoutTimes(first), withoutTimes(again)))
      << withoutTimes(first).ShortDebugString() << "\nvs\n" << withoutTimes(again).ShortDebugString();
  const v1::PlanGraspResponse other = planGraspOk(*s.stub, graspRequest(8));
  EXPECT_NE(vectorOf(other.parameters()), vectorOf(first.parameters()));
}

TEST(PlanningServer, PlanPourLocationPlansForTheHeldSource) {
  TestServer s;
  Kinematics k;
  const v1::PlanGraspResponse grasp = planGraspOk(*s.stub, graspRequest(5));
  v1::PlanPourLocationRequest request;
  *request.mutable_situation() = heldSituation(grasp);
  setOptions(request.mutable_options(), 3, false);
  v1::PlanPourLocationResponse response;
  const grpc::Status status = s.stub->PlanPourLocation(context().get(), request, &response);
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
  ASSERT_EQ(response.parameters_size(), 3);
  k.expectToolPose(response.pour_joints(), response.pour_pose(), "pour");
  k.expectToolPose(response.prepour_joints(), response.prepour_pose(), "prepour");
  k.expectWithinLimits(response.pour_joints(), "pour");
  // The held source follows the tool: pour pose times source-in-tool is the source pose there.
  const Pose source = poseOf(response.pour_pose()) * poseOf(grasp.source_in_tool());
  EXPECT_LT((source.translation() - poseOf(response.source_pose()).translation()).norm(), 1e-6);
  // The pouring location lies above the receiver's mouth (the bowl at z 0.30).
  EXPECT_GT(poseOf(response.pour_frame()).translation().z(), k.situation.receiver_pose.translation().z());
  expectTrajectory(response.lowering(), *k.model, "lowering");

  // Without the grip the pouring planner has nothing to pour from: the field is named.
  request.mutable_situation()->clear_source_in_tool();
  const grpc::Status refused = s.stub->PlanPourLocation(context().get(), request, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("situation.source_in_tool"), std::string::npos) << refused.error_message();
}

/// A path target: the tool at the scene's start moved by (0, 0.2, 0.1) m and turned 0.3 rad about z.
v1::Pose pathTarget(Kinematics& k) {
  const Pose start = k.context.toolPose(k.situation.joints);
  Pose target = start;
  target.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix() * start.linear();
  target.translation() += Vec3(0.0, 0.2, 0.1);
  v1::Pose out;
  const Eigen::Quaterniond q(target.linear());
  out.mutable_position()->set_x(target.translation().x());
  out.mutable_position()->set_y(target.translation().y());
  out.mutable_position()->set_z(target.translation().z());
  out.mutable_orientation()->set_x(q.x());
  out.mutable_orientation()->set_y(q.y());
  out.mutable_orientation()->set_z(q.z());
  out.mutable_orientation()->set_w(q.w());
  return out;
}

TEST(PlanningServer, PlanPathWithHermiteAndWithOmplReachesTheTarget) {
  TestServer s;
  Kinematics k;
  const v1::Pose target = pathTarget(k);
  for (const v1::PathMethod method : {v1::PATH_METHOD_HERMITE, v1::PATH_METHOD_OMPL}) {
    SCOPED_TRACE(v1::PathMethod_Name(method));
    v1::PlanPathRequest request;
    *request.mutable_situation() = sceneSituation();
    *request.mutable_target() = target;
    request.set_gripper_opening(k.situation.gripper_opening);
    request.set_method(method);
    setOptions(request.mutable_options(), 2, false);
    v1::PlanPathResponse response;
    const grpc::Status status = s.stub->PlanPath(context().get(), request, &response);
    ASSERT_TRUE(status.ok()) << describe(status);
    ASSERT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
    EXPECT_EQ(response.method(), method);
    expectTrajectory(response.trajectory(), *k.model, "trajectory");
    const auto& points = response.trajectory().points();
    EXPECT_TRUE(vectorOf(points.begin()->positions()).isApprox(k.situation.joints, 1e-12));
    k.expectToolPose(points.rbegin()->positions(), target, "path end");
    for (const auto& point : points) k.expectWithinLimits(point.positions(), "path point");
    if (method == v1::PATH_METHOD_HERMITE) {
      EXPECT_EQ(response.parameters_size(), 5);
      EXPECT_EQ(response.tool_poses_size(), points.size());  // one tool pose per spline sample
    }
  }
}

TEST(PlanningServer, PlanRegraspTurnsAnOffCentreMouthAround) {
  TestServer s;
  // The soda can (mouth off-centre) where the arm can withdraw from it, grasped anywhere.
  v1::Situation situation = sceneSituation();
  situation.mutable_source()->set_model("can_soda");
  v1::Vector3* at = situation.mutable_source_pose()->mutable_position();
  at->set_x(0.7);
  at->set_y(0.0);
  at->set_z(0.30);
  v1::PlanGraspRequest grasp_request = graspRequest(5);
  *grasp_request.mutable_situation() = situation;
  (*grasp_request.mutable_options()->mutable_parameters())["offcentre_penalty"] = 0.0;
  const v1::PlanGraspResponse grasp = planGraspOk(*s.stub, grasp_request);

  v1::PlanRegraspRequest request;
  *request.mutable_situation() = heldSituation(grasp, situation);
  setOptions(request.mutable_options(), 4, false);
  v1::PlanRegraspResponse response;
  const grpc::Status status = s.stub->PlanRegrasp(context().get(), request, &response);
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
  ASSERT_EQ(response.parameters_size(), 3);
  EXPECT_NEAR(response.score(), 1.0 - vectorOf(response.parameters()).cwiseAbs().sum(), 1e-12);
  Kinematics k;
  k.expectToolPose(response.put_joints(), response.put_pose(), "put");
  k.expectToolPose(response.regrasp_joints(), response.regrasp_pose(), "regrasp");
  // The put pose stands the can on the table where it stood, within the shift bounds.
  const Pose put = poseOf(response.put_source_pose());
  EXPECT_NEAR(put.translation().z(), 0.30, 1e-6);
  EXPECT_LE(std::abs(put.translation().x() - 0.7), 0.04 + 1e-9);
  EXPECT_LE(std::abs(put.translation().y()), 0.04 + 1e-9);
}

TEST(PlanningServer, PlanSpreadingOverTheReceiverAndOverAPolygon) {
  TestServer s;
  v1::PlanSpreadingRequest request;
  *request.mutable_situation() = sceneSituation();
  v1::PlanSpreadingResponse response;
  grpc::Status status = s.stub->PlanSpreading(context().get(), request, &response);
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
  ASSERT_GE(response.points_size(), 3);
  EXPECT_EQ(response.world_points_size(), response.points_size());
  EXPECT_GT(response.covered_fraction(), 0.5);
  EXPECT_LE(response.covered_fraction(), 1.0);
  // World points lie over the bowl (at (0.6, -0.25)).
  for (const v1::Vector3& p : response.world_points()) {
    EXPECT_LT(std::hypot(p.x() - 0.6, p.y() + 0.25), 0.2);
  }

  // An explicit 0.2 m square: the pattern stays inside it, no world points.
  v1::PlanSpreadingRequest square;
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, {0.2, 0.0}, {0.2, 0.2}, {0.0, 0.2}}) {
    v1::Vector2* p = square.add_polygon();
    p->set_x(x);
    p->set_y(y);
  }
  status = s.stub->PlanSpreading(context().get(), square, &response);
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(response.report().status(), v1::SUCCESS) << response.report().message();
  EXPECT_EQ(response.world_points_size(), 0);
  ASSERT_GE(response.points_size(), 3);
  for (const v1::Vector2& p : response.points()) {
    EXPECT_GE(p.x(), -1e-9);
    EXPECT_LE(p.x(), 0.2 + 1e-9);
    EXPECT_GE(p.y(), -1e-9);
    EXPECT_LE(p.y(), 0.2 + 1e-9);
  }
  EXPECT_NEAR(response.centre().x(), 0.1, 1e-9);
  EXPECT_NEAR(response.centre().y(), 0.1, 1e-9);
}

// --- Bad input ---------------------------------------------------------------------------------

TEST(PlanningServer, BadInputIsInvalidArgumentNamingTheField) {
  TestServer s;
  v1::PlanGraspResponse response;

  // A NaN joint: the entry's path.
  v1::PlanGraspRequest nan_joint = graspRequest(1);
  v1::RobotState* state = nan_joint.mutable_situation()->mutable_robot_state();
  for (const double q : {0.0, 0.5, std::numeric_limits<double>::quiet_NaN(), -1.2, 0.0, 1.0, 0.0})
    state->add_joint_positions(q);
  state->set_gripper_opening(0.08);
  grpc::Status status = s.stub->PlanGrasp(context().get(), nan_joint, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << describe(status);
  EXPECT_EQ(status.error_message(), "argument 'situation.robot_state.joint_positions[2]': must be finite");

  // An unknown container: the reference's path, the name, and the known ones.
  v1::PlanGraspRequest unknown = graspRequest(1);
  unknown.mutable_situation()->mutable_source()->set_model("teapot");
  status = s.stub->PlanGrasp(context().get(), unknown, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << describe(status);
  EXPECT_EQ(status.error_message().rfind("argument 'situation.source.model': unknown container 'teapot'", 0), 0u)
      << status.error_message();
  EXPECT_NE(status.error_message().find("cup_wide"), std::string::npos) << status.error_message();

  // The same refusals for the other planners' situations.
  v1::PlanPathRequest path;
  *path.mutable_situation() = unknown.situation();
  path.mutable_target()->mutable_orientation()->set_w(1.0);
  v1::PlanPathResponse path_response;
  status = s.stub->PlanPath(context().get(), path, &path_response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << describe(status);
  EXPECT_EQ(status.error_message().rfind("argument 'situation.source.model'", 0), 0u) << status.error_message();

  // A budget beyond the limit.
  v1::PlanGraspRequest budget = graspRequest(1);
  budget.mutable_options()->mutable_budget()->set_max_evaluations(20001);
  status = s.stub->PlanGrasp(context().get(), budget, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << describe(status);
  EXPECT_EQ(status.error_message().rfind("argument 'options.budget.max_evaluations'", 0), 0u)
      << status.error_message();

  // The server is none the worse.
  EXPECT_TRUE(healthy(*s.stub));
  EXPECT_EQ(stats(*s.stub).calls().at("PlanGrasp").errors(), 3);
}

// --- Deadlines and cancellation ----------------------------------------------------------------

// Allowance beyond the 10 % of a deadline: the answer still crosses loopback gRPC and the
// planner's last evaluation, the validation re-check and the encoding end after the stop
// condition fires (together a few milliseconds here; 50 ms leaves room for a loaded machine).
constexpr double kTransportAllowance = 0.05 * kSlowdown;

TEST(PlanningServer, ClientDeadlineIsHonouredWithTheBestPlanSoFar) {
  TestServer s(endlessConfig());
  // The engine plans for 90 % of the time the client left (kDeadlinePlanningShare) and answers OK
  // with the best plan so far, so the answer arrives before the client's deadline passes.
  constexpr double kDeadline = 0.5;
  const v1::PlanGraspRequest request = endlessGraspRequest();
  v1::PlanGraspResponse response;
  const auto started = Clock::now();
  const grpc::Status status = s.stub->PlanGrasp(context(kDeadline * kSlowdown).get(), request, &response);
  const double elapsed = secondsSince(started);
  ASSERT_TRUE(status.ok()) << describe(status) << " after " << elapsed << " s";
  std::cout << "client deadline " << kDeadline * kSlowdown << " s: answered after " << elapsed << " s, planned "
            << response.report().seconds() << " s, " << response.report().statistics().evaluations() << " evaluations, "
            << v1::PlanStatus_Name(response.report().status()) << ", stop '"
            << response.report().statistics().optimizer_stop() << "'\n";
  EXPECT_LT(elapsed, 1.1 * kDeadline * kSlowdown + kTransportAllowance);
  // It planned until the deadline stopped it and answered with its outcome so far.
  const v1::PlanReport& report = response.report();
  EXPECT_EQ(report.status(), v1::TIMED_OUT) << report.message();
  EXPECT_NE(report.message().find("deadline"), std::string::npos) << report.message();
  EXPECT_LT(report.statistics().evaluations(), kEndlessTries);
  EXPECT_GT(report.seconds(), 0.5 * kDeadlinePlanningShare * kDeadline * kSlowdown) << report.message();
  EXPECT_LE(report.seconds(), kDeadline * kSlowdown);
  EXPECT_EQ(stats(*s.stub).in_flight(), 0);
}

TEST(PlanningServer, TheEvaluationLimitCapsEveryQueryInAll) {
  // The endless query on a server with the default limit: its random starts alone would draw 2e6
  // samples, but the run stops where the server's limit says, deadline or not.
  TestServer s;
  v1::PlanGraspResponse response;
  ASSERT_TRUE(s.stub->PlanGrasp(context().get(), endlessGraspRequest(), &response).ok());
  EXPECT_EQ(response.report().statistics().evaluations(), ServiceLimits{}.max_evaluations);
  EXPECT_NE(response.report().status(), v1::SUCCESS);
  EXPECT_NE(response.report().status(), v1::TIMED_OUT) << response.report().message();
}

TEST(PlanningServer, BudgetDeadlineIsHonouredWithinTenPercent) {
  TestServer s(endlessConfig());
  // No gRPC deadline: only the request's budget bounds the query.
  constexpr double kDeadline = 0.5;
  v1::PlanGraspRequest request = endlessGraspRequest();
  request.mutable_options()->mutable_budget()->set_deadline_seconds(kDeadline * kSlowdown);
  v1::PlanGraspResponse response;
  grpc::ClientContext plain;
  const auto started = Clock::now();
  const grpc::Status status = s.stub->PlanGrasp(&plain, request, &response);
  const double elapsed = secondsSince(started);
  ASSERT_TRUE(status.ok()) << describe(status);
  std::cout << "budget deadline " << kDeadline * kSlowdown << " s: answered after " << elapsed << " s, planned "
            << response.report().seconds() << " s, " << response.report().statistics().evaluations() << " evaluations, "
            << v1::PlanStatus_Name(response.report().status()) << "\n";
  EXPECT_LT(elapsed, 1.1 * kDeadline * kSlowdown + kTransportAllowance);
  EXPECT_GT(elapsed, 0.9 * kDeadline * kSlowdown);  // it did use its time: the deadline stopped it
  EXPECT_EQ(response.report().status(), v1::TIMED_OUT) << response.report().message();
  EXPECT_LT(response.report().statistics().evaluations(), kEndlessTries);
}

TEST(PlanningServer, PlanSpreadingHonoursTheClientDeadline) {
  TestServer s;
  // Fine parameters within the decoder's work limit: about a second of geometry over a 0.3 m
  // circle in a Release build (250 samples per 1 mm cycle, 60 bisection steps per amplitude).
  v1::PlanSpreadingRequest request;
  for (int i = 0; i < 64; ++i) {
    v1::Vector2* p = request.add_polygon();
    p->set_x(0.15 * std::cos(2.0 * kPi * i / 64));
    p->set_y(0.15 * std::sin(2.0 * kPi * i / 64));
  }
  auto& parameters = *request.mutable_options()->mutable_parameters();
  parameters["cycle_length"] = 0.001;
  parameters["samples_per_cycle"] = 250;
  parameters["amplitude_iterations"] = 60;
  constexpr double kDeadline = 0.3;
  v1::PlanSpreadingResponse response;
  const auto started = Clock::now();
  const grpc::Status status = s.stub->PlanSpreading(context(kDeadline * kSlowdown).get(), request, &response);
  const double elapsed = secondsSince(started);
  ASSERT_TRUE(status.ok()) << describe(status) << " after " << elapsed << " s";
  EXPECT_EQ(response.report().status(), v1::TIMED_OUT) << response.report().message();
  EXPECT_EQ(response.points_size(), 0);
  EXPECT_LT(elapsed, 1.1 * kDeadline * kSlowdown + kTransportAllowance);
  // TIMED_OUT: the pattern was still being planned when the deadline came (a Release build needs
  // about 1.1 s for the whole of it).
  EXPECT_NE(response.report().message().find("deadline"), std::string::npos) << response.report().message();
  std::cout << "PlanSpreading: " << kDeadline * kSlowdown << " s deadline answered after " << elapsed << " s\n";
  EXPECT_EQ(stats(*s.stub).in_flight(), 0);
}

TEST(PlanningServer, CancellationFreesTheWorkerPromptlyAndTheServerKeepsServing) {
  ServiceConfig config = endlessConfig();
  config.worker_threads = 1;  // the next query can only plan once the cancelled one left its slot
  TestServer s(config);
  v1::PlanGraspRequest request = endlessGraspRequest();
  request.mutable_options()->mutable_budget()->set_deadline_seconds(60.0);
  grpc::ClientContext call;
  v1::PlanGraspResponse response;
  grpc::Status status;
  std::atomic<bool> returned{false};
  std::thread caller([&] {
    status = s.stub->PlanGrasp(&call, request, &response);
    returned = true;
  });
  // Wait until the query is in the server, then let it plan for a while.
  const auto waiting = Clock::now();
  while (stats(*s.stub).in_flight() < 1 && secondsSince(waiting) < 10.0 * kSlowdown)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_FALSE(returned.load()) << "the endless query ended on its own: " << describe(status);
  ASSERT_EQ(stats(*s.stub).in_flight(), 1);

  const auto cancelled = Clock::now();
  call.TryCancel();
  caller.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << describe(status);
  // The server notices within its watch period and the planner stops at its next evaluation.
  while (stats(*s.stub).in_flight() > 0 && secondsSince(cancelled) < 10.0 * kSlowdown)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const double freed = secondsSince(cancelled);
  std::cout << "cancelled query left its worker " << 1e3 * freed << " ms after TryCancel\n";
  EXPECT_EQ(stats(*s.stub).in_flight(), 0);
  EXPECT_LT(freed, 0.25 * kSlowdown) << "the cancelled query held its worker for " << freed << " s";

  // The only slot is free again: a normal query plans at once.
  const auto next = Clock::now();
  const v1::PlanGraspResponse grasp = planGraspOk(*s.stub, graspRequest(5));
  EXPECT_EQ(grasp.report().status(), v1::SUCCESS);
  EXPECT_LT(secondsSince(next), grasp.report().seconds() + 0.5 * kSlowdown);
  EXPECT_TRUE(healthy(*s.stub));
}

// --- Security ----------------------------------------------------------------------------------

TEST(PlanningServer, BearerTokenIsRequiredWhenConfigured) {
  ServiceConfig config;
  config.bearer_token = "s3cret-token";
  TestServer s(config);
  const auto health = [&](const char* authorization) {
    auto c = context();
    if (authorization != nullptr) c->AddMetadata("authorization", authorization);
    v1::HealthResponse response;
    return s.stub->Health(c.get(), v1::HealthRequest(), &response);
  };
  EXPECT_EQ(health(nullptr).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(health("Bearer wrong-token").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(health("Bearer s3cret-token-and-more").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(health("s3cret-token").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  const grpc::Status ok = health("Bearer s3cret-token");
  EXPECT_TRUE(ok.ok()) << describe(ok);

  // Planning calls too: refused before decoding without the token, planned with it.
  v1::PlanSpreadingRequest request;
  *request.mutable_situation() = sceneSituation();
  v1::PlanSpreadingResponse response;
  const grpc::Status refused = s.stub->PlanSpreading(context().get(), request, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(refused.error_message().find("authorization"), std::string::npos) << refused.error_message();
  auto authorized = context();
  authorized->AddMetadata("authorization", "Bearer s3cret-token");
  const grpc::Status planned = s.stub->PlanSpreading(authorized.get(), request, &response);
  ASSERT_TRUE(planned.ok()) << describe(planned);
  EXPECT_EQ(response.report().status(), v1::SUCCESS);
  // Refusals count as errors of their method.
  // (Stats itself needs the token too; the engine answers it directly here.)
  v1::StatsResponse counts;
  ASSERT_TRUE(s.server->engine().stats(v1::StatsRequest(), &counts).ok());
  EXPECT_EQ(counts.calls().at("Health").errors(), 4);
  EXPECT_EQ(counts.calls().at("PlanSpreading").requests(), 2);
  EXPECT_EQ(counts.calls().at("PlanSpreading").errors(), 1);
}

TEST(PlanningServer, TlsServesTrustingClientsAndRefusesPlainText) {
  // A self-signed certificate for localhost and 127.0.0.1 (tests/service/data, valid until 2126).
  const std::string data = DECANT_TEST_DATA_DIR;
  ServiceConfig config;
  config.tls_certificate_file = data + "/tls_test_cert.pem";
  config.tls_key_file = data + "/tls_test_key.pem";
  TestServer s(config);
  std::ifstream in(config.tls_certificate_file);
  const std::string certificate((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(certificate.empty());

  grpc::SslCredentialsOptions trust;
  trust.pem_root_certs = certificate;
  const auto secure = v1::PlanningService::NewStub(grpc::CreateChannel(s.server->address(), grpc::SslCredentials(trust)));
  v1::HealthResponse health;
  const grpc::Status ok = secure->Health(context().get(), v1::HealthRequest(), &health);
  ASSERT_TRUE(ok.ok()) << describe(ok);
  EXPECT_EQ(health.status(), "SERVING");
  // A plain-text client gets no answer (TestServer's stub is insecure).
  EXPECT_EQ(s.stub->Health(context(5.0).get(), v1::HealthRequest(), &health).error_code(), grpc::StatusCode::UNAVAILABLE);
  // Nor does a TLS client that does not trust the certificate.
  const auto untrusting = v1::PlanningService::NewStub(
      grpc::CreateChannel(s.server->address(), grpc::SslCredentials(grpc::SslCredentialsOptions())));
  EXPECT_FALSE(untrusting->Health(context(5.0).get(), v1::HealthRequest(), &health).ok());
}

TEST(PlanningServer, UnreadableTlsFilesAreRefusedNamingTheFile) {
  ServiceConfig config;
  config.listen_address = "127.0.0.1:0";
  config.tls_certificate_file = "/no/such/cert.pem";
  config.tls_key_file = "/no/such/key.pem";
  try {
    PlanningServer server(config, catalog(), nullptr);
    FAIL() << "a server started without its TLS files";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/"), std::string::npos) << e.what();
  }
}

TEST(PlanningServer, OversizeRequestsAreRefusedAndTheServerSurvives) {
  ServiceConfig config;
  config.limits.max_request_bytes = 16 * 1024;
  TestServer s(config);
  // Above the limit: gRPC refuses the message before it is parsed.
  v1::ReportOutcomeRequest big;
  big.set_planner("grasp");
  big.set_reason(std::string(20 * 1024, 'x'));
  v1::ReportOutcomeResponse response;
  const grpc::Status refused = s.stub->ReportOutcome(context().get(), big, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << describe(refused);
  // Just below it the request reaches the decoder, which names the field that is too long.
  big.set_reason(std::string(15 * 1024, 'x'));
  const grpc::Status decoded = s.stub->ReportOutcome(context().get(), big, &response);
  EXPECT_EQ(decoded.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << describe(decoded);
  EXPECT_EQ(decoded.error_message().rfind("argument 'reason'", 0), 0u) << decoded.error_message();
  // Several oversize requests in a row, then normal service.
  for (int i = 0; i < 5; ++i) {
    v1::PlanSpreadingRequest polygon;
    for (int p = 0; p < 2000; ++p) {
      v1::Vector2* v = polygon.add_polygon();
      v->set_x(std::cos(p * 0.001));
      v->set_y(std::sin(p * 0.001));
    }
    v1::PlanSpreadingResponse ignored;
    EXPECT_EQ(s.stub->PlanSpreading(context().get(), polygon, &ignored).error_code(),
              grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  EXPECT_TRUE(healthy(*s.stub));
  v1::PlanSpreadingRequest request;
  *request.mutable_situation() = sceneSituation();
  v1::PlanSpreadingResponse plan;
  const grpc::Status ok = s.stub->PlanSpreading(context().get(), request, &plan);
  ASSERT_TRUE(ok.ok()) << describe(ok);
  EXPECT_EQ(plan.report().status(), v1::SUCCESS);
}

// --- The experience store ----------------------------------------------------------------------

TEST(PlanningServer, ReportedSuccessWarmStartsTheNextPlanFromTheStore) {
  TestServer s;
  const v1::PlanGraspResponse grasp = planGraspOk(*s.stub, graspRequest(21));
  ASSERT_EQ(grasp.report().statistics().start_source(), "random");

  v1::ReportOutcomeRequest report;
  report.set_planner("grasp");
  *report.mutable_situation() = sceneSituation();
  *report.mutable_parameters() = grasp.parameters();
  report.set_score(grasp.score());
  report.set_success(true);
  v1::ReportOutcomeResponse stored;
  grpc::Status status = s.stub->ReportOutcome(context().get(), report, &stored);
  ASSERT_TRUE(status.ok()) << describe(status);
  EXPECT_GT(stored.experience_id(), 0);
  EXPECT_FALSE(stored.poison());
  // On disk when acknowledged: the store file holds it for any other reader.
  {
    SqliteExperienceStore reader(s.store_path);
    EXPECT_EQ(reader.count("grasp"), 1u);
  }
  v1::StatsResponse counts = stats(*s.stub);
  EXPECT_EQ(counts.store_entries(), 1);
  EXPECT_EQ(counts.store_by_planner().at("grasp"), 1);

  // With the store: the stored grasp is re-evaluated and valid, the optimizer starts from it.
  const v1::PlanGraspResponse warm = planGraspOk(*s.stub, graspRequest(22, true));
  const v1::Statistics& statistics = warm.report().statistics();
  EXPECT_EQ(statistics.start_source(), "database");
  EXPECT_GE(statistics.database_candidates(), 1);
  EXPECT_GE(statistics.database_valid(), 1);
  EXPECT_EQ(statistics.random_tries(), 0);
  // Without it: a random start, as before.
  EXPECT_EQ(planGraspOk(*s.stub, graspRequest(22, false)).report().statistics().start_source(), "random");

  // A failure at the grasp stage is stored as a bad example of the grasp planner.
  report.set_success(false);
  report.set_stage("grasp");
  report.set_reason("slipped");
  v1::ReportOutcomeResponse poisoned;
  status = s.stub->ReportOutcome(context().get(), report, &poisoned);
  ASSERT_TRUE(status.ok()) << describe(status);
  EXPECT_TRUE(poisoned.poison());
  EXPECT_GT(poisoned.experience_id(), stored.experience_id());
  // A stage that blames another planner is refused, naming the stage.
  report.set_stage("flow_control");
  status = s.stub->ReportOutcome(context().get(), report, &poisoned);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("argument 'stage'", 0), 0u) << status.error_message();
  // Parameters outside the planner's box are refused, naming the entry, and never stored.
  report.set_stage("grasp");
  report.set_parameters(1, 1e3);
  status = s.stub->ReportOutcome(context().get(), report, &poisoned);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("argument 'parameters[1]'", 0), 0u) << status.error_message();
  counts = stats(*s.stub);
  EXPECT_EQ(counts.store_entries(), 2);
}

TEST(PlanningServer, ReportOutcomeWithoutAStoreIsAFailedPrecondition) {
  ServiceConfig config;
  config.listen_address = "127.0.0.1:0";
  config.worker_threads = 1;
  PlanningServer server(config, catalog(), nullptr);
  auto stub = v1::PlanningService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  v1::ReportOutcomeRequest report;
  report.set_planner("grasp");
  v1::ReportOutcomeResponse response;
  const grpc::Status status = stub->ReportOutcome(context().get(), report, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << describe(status);
  EXPECT_TRUE(healthy(*stub));
}

// --- Simulation --------------------------------------------------------------------------------

TEST(PlanningServer, SimulatePourStreamsStateEventsThenTheResult) {
  TestServer s;
  v1::SimulatePourRequest request;
  *request.mutable_situation() = sceneSituation();
  request.set_known_fill(true);
  request.set_seed(3);
  auto c = context();
  std::unique_ptr<grpc::ClientReader<v1::SimulatePourEvent>> reader = s.stub->SimulatePour(c.get(), request);
  std::vector<v1::StateEvent> states;
  std::vector<v1::PourResult> results;
  v1::SimulatePourEvent event;
  while (reader->Read(&event)) {
    ASSERT_TRUE(results.empty()) << "an event after the result";
    if (event.has_state()) states.push_back(event.state());
    else if (event.has_result()) results.push_back(event.result());
    else ADD_FAILURE() << "an empty event";
  }
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << describe(status);
  ASSERT_EQ(results.size(), 1u);
  const v1::PourResult& result = results.front();
  ASSERT_TRUE(result.success()) << result.failure() << " at " << result.failed_state() << ": " << result.reason();
  EXPECT_EQ(result.failure(), "none");
  // Rice from the scene (0.15 kg in the cup) poured to the 0.05 kg target.
  EXPECT_GE(result.in_receiver(), 0.8 * 0.05);
  EXPECT_LE(result.in_receiver(), 1.6 * 0.05);
  EXPECT_LE(result.spilled(), 0.1 * 0.05);
  EXPECT_GT(result.duration(), 0.0);
  EXPECT_DOUBLE_EQ(result.grip_force(), 0.0);  // grasped by position
  // The state visits in robot-clock order, with the stages of the procedure among them.
  ASSERT_GE(states.size(), 5u);
  bool plan_grasp = false, flow = false;
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_FALSE(states[i].machine().empty());
    EXPECT_LE(states[i].enter_time(), states[i].exit_time());
    if (i > 0) {
      EXPECT_GE(states[i].exit_time(), states[i - 1].exit_time());
    }
    if (states[i].state() == "plan_grasp") {
      plan_grasp = true;
      EXPECT_GT(states[i].evaluations(), 0);
    }
    if (states[i].state() == "flow_ctrl") flow = true;
  }
  EXPECT_TRUE(plan_grasp);
  EXPECT_TRUE(flow);
  EXPECT_LE(states.back().exit_time(), result.duration() + 1e-9);
  // The run's plans went into the store.
  EXPECT_GE(stats(*s.stub).store_by_planner().at("grasp"), 1);
}

TEST(PlanningServer, SimulatePourGripsByForceWhenAsked) {
  TestServer s;
  v1::SimulatePourRequest request;
  *request.mutable_situation() = sceneSituation();
  request.set_known_fill(true);
  request.set_seed(3);
  request.set_grip_force(20.0);
  auto c = context();
  std::unique_ptr<grpc::ClientReader<v1::SimulatePourEvent>> reader = s.stub->SimulatePour(c.get(), request);
  v1::SimulatePourEvent event;
  std::optional<v1::PourResult> result;
  while (reader->Read(&event))
    if (event.has_result()) result = event.result();
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_TRUE(result.has_value());
  ASSERT_TRUE(result->success()) << result->failure() << " at " << result->failed_state() << ": " << result->reason();
  EXPECT_DOUBLE_EQ(result->grip_force(), 20.0);
}

// --- Stats -------------------------------------------------------------------------------------

TEST(PlanningServer, StatsCountsCallsErrorsAndTheStore) {
  ServiceConfig config;
  config.worker_threads = 3;
  TestServer s(config);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(healthy(*s.stub));
  v1::ListRobotsResponse robots;
  ASSERT_TRUE(s.stub->ListRobots(context().get(), v1::ListRobotsRequest(), &robots).ok());
  v1::PlanGraspRequest bad = graspRequest(1);
  bad.mutable_situation()->set_scene("no_such_scene");
  v1::PlanGraspResponse ignored;
  EXPECT_EQ(s.stub->PlanGrasp(context().get(), bad, &ignored).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::PlanSpreadingRequest spreading;
  *spreading.mutable_situation() = sceneSituation();
  v1::PlanSpreadingResponse plan;
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(s.stub->PlanSpreading(context().get(), spreading, &plan).ok());

  const v1::StatsResponse first = stats(*s.stub);
  EXPECT_EQ(first.worker_threads(), 3);
  EXPECT_EQ(first.in_flight(), 0);
  EXPECT_EQ(first.store_entries(), 0);
  EXPECT_GT(first.uptime_seconds(), 0.0);
  EXPECT_EQ(first.calls().at("Health").requests(), 3);
  EXPECT_EQ(first.calls().at("Health").errors(), 0);
  EXPECT_EQ(first.calls().at("ListRobots").requests(), 1);
  EXPECT_EQ(first.calls().at("PlanGrasp").requests(), 1);
  EXPECT_EQ(first.calls().at("PlanGrasp").errors(), 1);
  const v1::CallStats& spread = first.calls().at("PlanSpreading");
  EXPECT_EQ(spread.requests(), 2);
  EXPECT_EQ(spread.errors(), 0);
  EXPECT_GT(spread.p50_ms(), 0.0);
  EXPECT_LE(spread.p50_ms(), spread.p99_ms());
  EXPECT_EQ(first.calls().count("Stats"), 0u);  // a call is counted once it has ended
  EXPECT_EQ(first.calls().count("PlanPath"), 0u);
  EXPECT_EQ(stats(*s.stub).calls().at("Stats").requests(), 1);
}

TEST(PlanningServer, ShutdownAnswersARunningQueryAndRefusesNewOnes) {
  auto s = std::make_unique<TestServer>(endlessConfig());
  v1::PlanGraspRequest request = endlessGraspRequest();
  request.mutable_options()->mutable_budget()->set_deadline_seconds(60.0);
  v1::PlanGraspResponse response;
  grpc::Status status;
  std::thread caller([&] { status = s->stub->PlanGrasp(context().get(), request, &response); });
  const auto waiting = Clock::now();
  while (stats(*s->stub).in_flight() < 1 && secondsSince(waiting) < 10.0 * kSlowdown)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto stopping = Clock::now();
  s->server->shutdown();
  caller.join();
  // The running query stopped at its next evaluation and was answered (cancelled, best so far).
  EXPECT_LT(secondsSince(stopping), 1.0 * kSlowdown);
  if (status.ok()) {
    EXPECT_EQ(response.report().status(), v1::CANCELLED) << response.report().message();
    EXPECT_LT(response.report().statistics().evaluations(), kEndlessTries);
  } else {
    EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << describe(status);
  }
  EXPECT_FALSE(healthy(*s->stub));
}

}  // namespace
}  // namespace decant
