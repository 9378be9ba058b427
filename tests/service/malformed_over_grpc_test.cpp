// The validation suite over the wire (issue 7 §3): at least 1,000 generated malformed requests
// (tests/service/malformed_requests.hpp: one corruption each, from every kind of the catalogue)
// sent over gRPC to one real server on loopback. Each must be answered INVALID_ARGUMENT naming the
// corrupted field; afterwards the server is healthy, still plans, and its store is untouched.

#include "malformed_requests.hpp"

#include "service_test_util.hpp"
#include "decant/core/error.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>

namespace decant {
namespace {

using test::TempDir;

/// Requests sent (issue 7 §3: at least 1,000).
constexpr std::size_t kRequests = 1200;
/// Seed of the generator.
constexpr std::uint64_t kSeed = 20240707;

std::chrono::system_clock::time_point deadline() { return std::chrono::system_clock::now() + std::chrono::seconds(60); }

TEST(MalformedOverGrpc, EveryMalformedRequestIsInvalidArgumentNamingItsField) {
  TempDir dir;
  const auto catalog = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  const std::string store_path = dir.file("store.sqlite");
  auto store = std::make_shared<SqliteExperienceStore>(store_path);
  ServiceConfig config;
  config.listen_address = "127.0.0.1:0";
  config.worker_threads = 2;
  PlanningServer server(config, catalog, store, std::make_shared<KinematicPourSimulator>());
  const auto stub =
      v1::PlanningService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));

  const std::vector<MalformedRequest> requests = generateMalformedRequests(kSeed, kRequests, config.limits);
  ASSERT_GE(requests.size(), 1000u);
  std::map<std::string, int> by_kind, by_method;
  int failures = 0;
  for (const MalformedRequest& m : requests) {
    int events = 0;
    const grpc::Status status = sendRequest(*stub, m.method, *m.request, deadline(), &events);
    ++by_kind[m.kind];
    ++by_method[m.method];
    const std::string argument = argumentOf(status.error_message());
    const bool ok = status.error_code() == grpc::StatusCode::INVALID_ARGUMENT && events == 0 &&
                    expectedFieldMatches(argument, m.field);
    if (!ok && ++failures <= 20) {
      ADD_FAILURE() << m.method << " / " << m.kind << " (" << m.description << "): expected INVALID_ARGUMENT naming '"
                    << m.field << "', got code " << static_cast<int>(status.error_code()) << " '"
                    << status.error_message() << "'" << (events ? " after stream events" : "");
    }
  }
  EXPECT_EQ(failures, 0) << "of " << requests.size() << " malformed requests";
  std::cout << requests.size() << " malformed requests of " << by_kind.size() << " kinds over gRPC:";
  for (const auto& [method, count] : by_method) std::cout << " " << method << " " << count;
  std::cout << "\n";
  // Every corruption of the catalogue and every request method was exercised.
  for (const std::string& kind : malformedKinds()) EXPECT_GT(by_kind[kind], 0) << "kind " << kind << " never sent";
  for (const std::string& method : malformedMethods()) EXPECT_GT(by_method[method], 0) << method << " never sent";

  // The server is healthy, counted every refusal, still plans, and stored nothing.
  grpc::ClientContext health_context;
  health_context.set_deadline(deadline());
  v1::HealthResponse health;
  ASSERT_TRUE(stub->Health(&health_context, v1::HealthRequest(), &health).ok());
  EXPECT_EQ(health.status(), "SERVING");
  v1::StatsResponse stats;
  ASSERT_TRUE(server.engine().stats(v1::StatsRequest(), &stats).ok());
  for (const auto& [method, count] : by_method) {
    EXPECT_EQ(stats.calls().at(method).requests(), count) << method;
    EXPECT_EQ(stats.calls().at(method).errors(), count) << method;
  }
  EXPECT_EQ(stats.in_flight(), 0);
  EXPECT_EQ(store->count(), 0u);

  v1::PlanGraspRequest request;
  request.mutable_situation()->set_scene("iiwa14_default");
  request.mutable_options()->set_seed(5);
  request.mutable_options()->set_use_store(false);
  request.mutable_options()->mutable_budget()->set_max_evaluations(300);
  grpc::ClientContext plan_context;
  plan_context.set_deadline(deadline());
  v1::PlanGraspResponse plan;
  const grpc::Status planned = stub->PlanGrasp(&plan_context, request, &plan);
  ASSERT_TRUE(planned.ok()) << planned.error_message();
  EXPECT_EQ(plan.report().status(), v1::SUCCESS) << plan.report().message();
  EXPECT_EQ(plan.parameters_size(), 3);
}

}  // namespace
}  // namespace decant
