// Regression tests of issue 21, "the service under a hostile client": each defect the hostile
// client found, as the request that triggered it, sent over gRPC to one real server on loopback.

#include "malformed_requests.hpp"

#include "service_test_util.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/service/client_text.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <future>
#include <string>
#include <thread>
#include <vector>

namespace decant {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::chrono::system_clock::time_point deadline(double seconds = 60.0) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(seconds));
}

/// One real server on loopback over the shipped models, with a store in a private directory.
class HostileClient : public ::testing::Test {
protected:
  void SetUp() override { start(ServiceConfig{}); }

  void start(ServiceConfig config) {
    server_.reset();
    store_ = std::make_shared<SqliteExperienceStore>(dir_.file("store.sqlite"));
    config.listen_address = "127.0.0.1:0";
    if (config.worker_threads == 0) config.worker_threads = 2;
    config_ = config;
    server_ = std::make_unique<PlanningServer>(config, test::sharedCatalog(), store_,
                                               std::make_shared<KinematicPourSimulator>());
    stub_ = v1::PlanningService::NewStub(grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
  }

  /// Sends a request of `method`; the status.
  grpc::Status send(const std::string& method, const google::protobuf::Message& request, double seconds = 60.0) {
    int events = 0;
    return sendRequest(*stub_, method, request, deadline(seconds), &events);
  }

  /// Expects INVALID_ARGUMENT naming `field` (or a part of it), in a message under 1 KB.
  void expectRefused(const grpc::Status& status, const std::string& field) {
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << test::describe(status);
    EXPECT_LT(status.error_message().size(), 1024u);
    EXPECT_TRUE(expectedFieldMatches(argumentOf(status.error_message()), field))
        << "expected '" << field << "': " << status.error_message();
  }

  /// A successful path outcome in `scene`'s situation, to the target (0.5, 0, 0.4).
  static v1::ReportOutcomeRequest pathOutcome(const std::string& scene) {
    v1::ReportOutcomeRequest outcome;
    outcome.set_planner("path");
    outcome.mutable_situation()->set_scene(scene);
    for (const double p : {0.0, 0.0, 0.0, 0.0, 0.0}) outcome.add_parameters(p);
    outcome.set_success(true);
    outcome.mutable_path()->mutable_target()->mutable_position()->set_x(0.5);
    outcome.mutable_path()->mutable_target()->mutable_position()->set_z(0.4);
    return outcome;
  }

  static v1::PlanGraspRequest sceneGrasp() {
    v1::PlanGraspRequest r;
    r.mutable_situation()->set_scene("iiwa14_default");
    r.mutable_options()->set_seed(3);
    r.mutable_options()->set_use_store(false);
    r.mutable_options()->mutable_budget()->set_max_evaluations(300);
    return r;
  }

  /// The inline source cup of the generated requests, with `from` replaced by `to` (once).
  static std::string cupYaml(const std::string& from = {}, const std::string& to = {}) {
    std::string text = inlineContainerTexts().front();
    if (!from.empty()) {
      const auto at = text.find(from);
      if (at == std::string::npos) throw Error("no '" + from + "' in the inline cup");
      text.replace(at, from.size(), to);
    }
    return text;
  }

  test::TempDir dir_;
  std::shared_ptr<SqliteExperienceStore> store_;
  ServiceConfig config_;
  std::unique_ptr<PlanningServer> server_;
  std::unique_ptr<v1::PlanningService::Stub> stub_;
};

// issue 21 §1: a cup whose collision cylinder has radius 1e100 was planned around as if it were 3.5 cm.
TEST_F(HostileClient, AbsurdInlineContainerSizesAreRefused) {
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"cylinder: {radius: 0.035", "cylinder: {radius: 1e100"},
           {"cylinder: {radius: 0.035", "cylinder: {radius: 1e50"},
           {"radius: 0.033", "radius: 1e308"},
           {"  radius: 0.032", "  radius: 1e308"},
           {"empty_mass: 0.1", "empty_mass: 1e308"},
           {"height: 0.085", "height: 1e308"},
           {"width: 0.07", "width: 1e100"},
           {"segments: 12", "segments: 100000000"}}) {
    v1::PlanGraspRequest r = sceneGrasp();
    r.mutable_situation()->mutable_source()->set_yaml(cupYaml(from, to));
    SCOPED_TRACE(to);
    expectRefused(send("PlanGrasp", r), "situation.source.yaml");
  }
}

// issue 21 §2: a 2000-byte name of control bytes came back RESOURCE_EXHAUSTED (metadata too large).
TEST_F(HostileClient, RefusalsQuoteAShortEscapedPrefix) {
  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_situation()->set_scene(std::string(2000, '\x01'));
  const grpc::Status status = send("PlanGrasp", r);
  expectRefused(status, "situation.scene");
  EXPECT_NE(status.error_message().find("(2000 bytes)"), std::string::npos) << status.error_message();

  // A 9000-byte scalar inside inline YAML.
  r = sceneGrasp();
  r.mutable_situation()->mutable_source()->set_yaml(cupYaml("description: a plain cup given inline",
                                                            "description: " + std::string(9000, '\x02')));
  const grpc::Status yaml = send("PlanGrasp", r);
  EXPECT_EQ(yaml.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << test::describe(yaml);
  EXPECT_LT(yaml.error_message().size(), 1024u);

  // A parameter name of 4000 control bytes is quoted short in the field path.
  r = sceneGrasp();
  (*r.mutable_options()->mutable_parameters())[std::string(4000, '\x03')] = 1.0;
  const grpc::Status parameter = send("PlanGrasp", r);
  expectRefused(parameter, "options.parameters");
  EXPECT_LT(parameter.error_message().size(), 1024u);
}

// issue 21 §3: fields a call does not use were never validated.
TEST_F(HostileClient, FieldsACallIgnoresAreValidatedOrRefused) {
  v1::PlanSpreadingRequest spreading;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {0.1, 0}, {0.1, 0.1}, {0, 0.1}}) {
    v1::Vector2* p = spreading.add_polygon();
    p->set_x(x);
    p->set_y(y);
  }
  ASSERT_TRUE(send("PlanSpreading", spreading).ok());
  spreading.mutable_situation()->set_scene("iiwa14_default");
  spreading.mutable_situation()->mutable_base_pose()->mutable_position()->set_x(kNaN);
  expectRefused(send("PlanSpreading", spreading), "situation.base_pose.position.x");
  spreading.mutable_situation()->mutable_base_pose()->mutable_position()->set_x(0.0);
  expectRefused(send("PlanSpreading", spreading), "situation");  // a polygon and a situation
  spreading.mutable_situation()->set_scene(std::string(1 << 20, 's'));
  expectRefused(send("PlanSpreading", spreading), "situation.scene");

  // A grasp outcome carrying a path query with a NaN: refused, nothing stored.
  v1::ReportOutcomeRequest outcome;
  outcome.set_planner("grasp");
  outcome.mutable_situation()->set_scene("iiwa14_default");
  for (const double p : {0.0, 0.5, 0.5}) outcome.add_parameters(p);
  outcome.set_success(true);
  outcome.set_score(0.5);
  { const grpc::Status base = send("ReportOutcome", outcome); ASSERT_TRUE(base.ok()) << test::describe(base); }
  const std::size_t stored = store_->count();
  outcome.mutable_path()->mutable_situation()->set_scene("iiwa14_default");
  outcome.mutable_path()->mutable_situation()->mutable_source_pose()->mutable_position()->set_y(kNaN);
  expectRefused(send("ReportOutcome", outcome), "path.situation.source_pose.position.y");
  outcome.mutable_path()->mutable_situation()->mutable_source_pose()->mutable_position()->set_y(0.0);
  expectRefused(send("ReportOutcome", outcome), "path");  // not a path outcome
  EXPECT_EQ(store_->count(), stored);
}

// issue 21 §4: an outcome whose parts are for different robots was stored.
TEST_F(HostileClient, OutcomesMixingRobotsAreRefused) {
  for (const auto& [outer, inner] : std::vector<std::pair<std::string, std::string>>{
           {"iiwa14_default", "pr2_left_default"}, {"pr2_left_default", "iiwa14_default"}}) {
    v1::ReportOutcomeRequest outcome = pathOutcome(outer);
    outcome.mutable_path()->mutable_situation()->set_scene(inner);
    const grpc::Status status = send("ReportOutcome", outcome);
    SCOPED_TRACE(outer + " / " + inner);
    expectRefused(status, "path.situation");
  }
  EXPECT_EQ(store_->count(), 0u);
}

// One server, arms with different joint counts: a path outcome of the six-joint ur5e (12 features)
// after one of the seven-joint iiwa14 (13) was an internal error; both are stored now.
TEST_F(HostileClient, PathOutcomesOfArmsWithOtherJointCountsAreBothStored) {
  for (const std::string scene : {"iiwa14_default", "ur5e_default", "iiwa14_default"}) {
    SCOPED_TRACE(scene);
    const grpc::Status status = send("ReportOutcome", pathOutcome(scene));
    EXPECT_TRUE(status.ok()) << status.error_message();
  }
  EXPECT_EQ(store_->count("path"), 3u);
}

// issue 21 §5: a query whose own budget ran out in the queue got DEADLINE_EXCEEDED, the client's code.
TEST_F(HostileClient, AQueryTimingOutInTheQueueIsUnavailableNotDeadlineExceeded) {
  ServiceConfig config;
  config.worker_threads = 1;
  start(config);
  // One long query holds the only slot (cancelled when the test ends): a spreading pattern over a
  // 0.5 m square with the finest parameters the limits allow, about 8e8 elementary steps.
  grpc::ClientContext long_context;
  v1::PlanSpreadingRequest long_request;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}}) {
    v1::Vector2* p = long_request.add_polygon();
    p->set_x(x);
    p->set_y(y);
  }
  auto& fine = *long_request.mutable_options()->mutable_parameters();
  fine["coverage_cell"] = 1e-4;
  fine["cycle_length"] = 0.004;
  fine["samples_per_cycle"] = 1000;
  fine["stream_width"] = 0.001;
  fine["amplitude_iterations"] = 200;
  long_request.mutable_options()->mutable_budget()->set_deadline_seconds(60.0);
  std::thread holder([&] {
    v1::PlanSpreadingResponse response;
    stub_->PlanSpreading(&long_context, long_request, &response);
  });
  // Wait until it runs.
  for (int i = 0; i < 500; ++i) {
    v1::StatsResponse stats;
    ASSERT_TRUE(server_->engine().stats(v1::StatsRequest(), &stats).ok());
    if (stats.in_flight() >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  v1::PlanGraspRequest quick = sceneGrasp();
  quick.mutable_options()->mutable_budget()->set_deadline_seconds(0.1);
  const grpc::Status status = send("PlanGrasp", quick);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << test::describe(status);
  EXPECT_NE(status.error_message().find("retry"), std::string::npos) << status.error_message();
  // The client's own deadline passing in the queue is still DEADLINE_EXCEEDED.
  const grpc::Status client = send("PlanGrasp", sceneGrasp(), 0.15);
  EXPECT_EQ(client.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << test::describe(client);
  v1::StatsResponse stats;
  ASSERT_TRUE(server_->engine().stats(v1::StatsRequest(), &stats).ok());
  EXPECT_EQ(stats.in_flight(), 1) << "the spreading query should still hold the slot";
  long_context.TryCancel();
  holder.join();
}

// issue 21 §5: unparseable bytes came back INTERNAL with an empty message, from gRPC's own parser.
TEST_F(HostileClient, UnparseableBytesAreInvalidArgument) {
  grpc::GenericStub generic(grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
  for (const std::string method : {"PlanGrasp", "PlanPath", "ReportOutcome", "ListRobots", "Health"}) {
    // 0xff 0xff ...: a field tag whose varint never ends.
    const std::string garbage(16, '\xff');
    grpc::Slice slice(garbage);
    const grpc::ByteBuffer request(&slice, 1);
    grpc::ByteBuffer response;
    grpc::ClientContext context;
    context.set_deadline(deadline());
    std::promise<grpc::Status> done;
    generic.UnaryCall(&context, "/decant.v1.PlanningService/" + method, grpc::StubOptions(), &request, &response,
                      [&](grpc::Status status) { done.set_value(status); });
    const grpc::Status status = done.get_future().get();
    SCOPED_TRACE(method);
    expectRefused(status, "request");
    EXPECT_NE(status.error_message().find(method), std::string::npos) << status.error_message();
  }
  // The server still answers well-formed calls.
  EXPECT_TRUE(send("Health", v1::HealthRequest()).ok());
}

// issue 21 §6: an inline mouth radius of 1e308 gave "argument 'pose'", SimulatePour 'container.inner'.
TEST_F(HostileClient, EveryRefusalNamesTheRequestsOwnField) {
  v1::PlanRegraspRequest regrasp;
  regrasp.mutable_situation()->set_scene("iiwa14_default");
  regrasp.mutable_situation()->mutable_source()->set_yaml(cupYaml("radius: 0.033", "radius: 1e308"));
  regrasp.mutable_situation()->mutable_source_in_tool()->mutable_position()->set_z(0.05);
  expectRefused(send("PlanRegrasp", regrasp), "situation.source.yaml");

  v1::SimulatePourRequest simulate;
  simulate.mutable_situation()->set_scene("iiwa14_default");
  simulate.mutable_situation()->mutable_source()->set_yaml(cupYaml("  radius: 0.032", "  radius: 1e308"));
  expectRefused(send("SimulatePour", simulate), "situation.source.yaml");
  // More material than the source holds names fill_mass, not the flow model's own argument.
  simulate.mutable_situation()->clear_source();
  simulate.set_fill_mass(50.0);
  expectRefused(send("SimulatePour", simulate), "fill_mass");
}

// issue 21 §7: stack parameters asking for a million random tries ran 61,807 evaluations.
TEST_F(HostileClient, EveryEvaluationCountsTowardTheServersLimit) {
  ServiceConfig config;
  config.limits.max_evaluations = 2000;
  start(config);
  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_options()->mutable_budget()->set_max_evaluations(2000);
  auto& parameters = *r.mutable_options()->mutable_parameters();
  parameters["stack.init_guess_num"] = 1000;
  parameters["stack.init_guess_tries"] = 1e6;
  parameters["stack.init_guess_more_tries"] = 1e6;
  parameters["stack.tolfun"] = 0;
  parameters["stack.tolx"] = 0;
  parameters["stack.patience"] = 1e6;
  grpc::ClientContext context;
  context.set_deadline(deadline());
  v1::PlanGraspResponse response;
  const grpc::Status status = stub_->PlanGrasp(&context, r, &response);
  ASSERT_TRUE(status.ok()) << test::describe(status);
  EXPECT_LE(response.report().statistics().evaluations(), config.limits.max_evaluations);
  EXPECT_GT(response.report().statistics().evaluations(), 0);
  // A request asking for more than the server allows is refused, naming the field.
  r.mutable_options()->mutable_budget()->set_max_evaluations(2001);
  expectRefused(send("PlanGrasp", r), "options.budget.max_evaluations");
}

// issue 21 §8: a grip of 1e-9 N poured exactly what a grip of 100 N poured.
TEST_F(HostileClient, AGripTooWeakForTheWeightSlipsAndFails) {
  for (const double force : {1e-9, 100.0}) {
    v1::SimulatePourRequest r;
    r.mutable_situation()->set_scene("iiwa14_default");
    r.set_grip_force(force);
    r.set_seed(1);
    r.set_use_store(false);
    grpc::ClientContext context;
    context.set_deadline(deadline(600));
    auto reader = stub_->SimulatePour(&context, r);
    v1::SimulatePourEvent event;
    std::optional<v1::PourResult> result;
    while (reader->Read(&event)) {
      if (event.has_result()) result = event.result();
    }
    const grpc::Status status = reader->Finish();
    ASSERT_TRUE(status.ok()) << test::describe(status);
    ASSERT_TRUE(result.has_value());
    SCOPED_TRACE("grip force " + std::to_string(force) + " N: " + result->reason());
    EXPECT_EQ(result->success(), force > 1.0);
    if (force < 1.0) {
      EXPECT_NE(result->reason().find("slip"), std::string::npos);
    }
  }
}

// issue 21 §7: SimulatePour's procedure ran its own planner limits, whatever the server's were.
TEST_F(HostileClient, ASimulatedPourStopsAtTheServersLongestDeadline) {
  ServiceConfig config;
  config.limits.max_deadline_seconds = 0.05;
  config.limits.default_deadline_seconds = 0.05;
  start(config);
  v1::SimulatePourRequest r;
  r.mutable_situation()->set_scene("iiwa14_default");
  r.set_use_store(false);
  grpc::ClientContext context;  // no client deadline: the server's own bounds the call
  const auto sent = std::chrono::steady_clock::now();
  auto reader = stub_->SimulatePour(&context, r);
  v1::SimulatePourEvent event;
  std::optional<v1::PourResult> result;
  while (reader->Read(&event)) {
    if (event.has_result()) result = event.result();
  }
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << test::describe(status);
  ASSERT_TRUE(result.has_value());
  EXPECT_FALSE(result->success());
  EXPECT_NE(result->reason().find("time on the server"), std::string::npos) << result->reason();
  EXPECT_LT(test::secondsSince(sent), 10.0 * test::kSlowdown);
}

// issue 21 §9: a 60 KB container name was stored; duplicate keys were taken silently.
TEST_F(HostileClient, InlineModelsKeepTheRequestLimitsAndRefuseDuplicateKeys) {
  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_situation()->mutable_source()->set_yaml(cupYaml("name: inline_cup", "name: " + std::string(60000, 'n')));
  expectRefused(send("PlanGrasp", r), "situation.source.yaml");

  r.mutable_situation()->mutable_source()->set_yaml(cupYaml("role: source", "role: source\nrole: receiver"));
  const grpc::Status duplicate = send("PlanGrasp", r);
  expectRefused(duplicate, "situation.source.yaml");
  EXPECT_NE(duplicate.error_message().find("duplicate key 'role'"), std::string::npos) << duplicate.error_message();
  EXPECT_NE(duplicate.error_message().find("line 3"), std::string::npos) << duplicate.error_message();
}

}  // namespace
}  // namespace decant
