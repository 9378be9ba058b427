// Concurrent callers of the planning service (issue 7 §1: a worker pool with per-thread planner
// workspaces, the experience store shared safely). Eight threads plan grasps and pouring
// locations and report outcomes at once, on the engine and over gRPC; every plan equals the one
// the same seed gives single-threaded, and nothing fails. The admission queue lets at most
// worker_threads queries plan at once and hands slots out in arrival order. Also run under
// ThreadSanitizer (scripts/tsan), where the races these tests provoke would be reported.

#include "service_test_util.hpp"
#include "decant/service/planning_engine.hpp"
#include "decant/service/planning_server.hpp"

#include "decant/core/error.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/v1/planning.grpc.pb.h"

// The engine's admission queue is internal to the service library; its ordering is tested directly.
#include "../../src/service/admission_queue.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace decant {
namespace {

using test::TempDir;
using test::describe;
using test::withoutTimes;
using test::secondsSince;

const auto catalog = test::sharedCatalog;

using Clock = std::chrono::steady_clock;
using service_detail::AdmissionQueue;

/// Concurrent callers (issue 7 §3 benchmarks 16 on 2 cores; 8 keeps the test short under TSan).
constexpr int kThreads = 8;
/// Evaluation budget of every plan here: small, so each plan takes tens of milliseconds.
constexpr long kEvaluations = 150;

v1::Situation sceneSituation() {
  v1::Situation s;
  s.set_scene("iiwa14_default");
  return s;
}

void setOptions(v1::PlanOptions* options, std::uint64_t seed, bool use_store) {
  options->set_seed(seed);
  options->set_use_store(use_store);
  options->mutable_budget()->set_max_evaluations(kEvaluations);
}

v1::PlanGraspRequest graspRequest(std::uint64_t seed, bool use_store = false) {
  v1::PlanGraspRequest r;
  *r.mutable_situation() = sceneSituation();
  setOptions(r.mutable_options(), seed, use_store);
  return r;
}

v1::PlanPourLocationRequest pourRequest(const v1::Situation& held, std::uint64_t seed) {
  v1::PlanPourLocationRequest r;
  *r.mutable_situation() = held;
  setOptions(r.mutable_options(), seed, false);
  return r;
}

/// The scene with the source in the gripper as the grasp left it.
v1::Situation heldSituation(const v1::PlanGraspResponse& grasp) {
  v1::Situation situation = sceneSituation();
  v1::RobotState* state = situation.mutable_robot_state();
  for (const double q : grasp.grasp_joints()) state->add_joint_positions(q);
  state->set_gripper_opening(grasp.close_opening());
  *situation.mutable_source_in_tool() = grasp.source_in_tool();
  return situation;
}

v1::ReportOutcomeRequest successReport(const v1::PlanGraspResponse& grasp) {
  v1::ReportOutcomeRequest r;
  r.set_planner("grasp");
  *r.mutable_situation() = sceneSituation();
  *r.mutable_parameters() = grasp.parameters();
  r.set_score(grasp.score());
  r.set_success(true);
  return r;
}

/// One deterministic query: a grasp or a pouring location with its seed.
struct Job {
  bool pour = false;
  std::uint64_t seed = 0;
};

/// Grasp seeds 1..3 and pour seeds 1..3, the set every thread works through in its own order.
std::vector<Job> jobs() {
  std::vector<Job> out;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) out.push_back({false, seed});
  for (std::uint64_t seed = 1; seed <= 3; ++seed) out.push_back({true, seed});
  return out;
}

/// What a job answers (without times), as a serialized message for exact comparison.
struct Answer {
  grpc::Status status;
  std::string plan;        ///< The stripped response, serialized deterministically.
  v1::PlanStatus plan_status = v1::PLAN_STATUS_UNSPECIFIED;
  std::string message;
};

std::string serialized(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  return out;
}

/// Runs a job through any caller of the two planning calls (the engine or a stub).
template <typename GraspCall, typename PourCall>
Answer run(const Job& job, const v1::Situation& held, GraspCall&& grasp, PourCall&& pour) {
  Answer a;
  if (job.pour) {
    v1::PlanPourLocationResponse r;
    a.status = pour(pourRequest(held, job.seed), &r);
    a.plan = serialized(withoutTimes(r));
    a.plan_status = r.report().status();
    a.message = r.report().message();
  } else {
    v1::PlanGraspResponse r;
    a.status = grasp(graspRequest(job.seed), &r);
    a.plan = serialized(withoutTimes(r));
    a.plan_status = r.report().status();
    a.message = r.report().message();
  }
  return a;
}

/// An engine over the shipped models and a SQLite store file, with the held situation of a grasp.
struct EngineSetup {
  TempDir dir;
  std::shared_ptr<SqliteExperienceStore> store = std::make_shared<SqliteExperienceStore>(dir.file("store.sqlite"));
  PlanningEngine engine;
  v1::PlanGraspResponse grasp;   ///< Grasp seed 1, the source of the held situation.
  v1::Situation held;

  explicit EngineSetup(int workers) : engine(catalog(), store, ServiceLimits{}, workers) {
    const grpc::Status status = engine.planGrasp(graspRequest(1), &grasp);
    if (!status.ok() || grasp.report().status() != v1::SUCCESS)
      throw Error("the set-up grasp failed: " + status.error_message() + grasp.report().message());
    held = heldSituation(grasp);
  }

  Answer run(const Job& job) {
    return decant::run(
        job, held, [&](const v1::PlanGraspRequest& q, v1::PlanGraspResponse* r) { return engine.planGrasp(q, r); },
        [&](const v1::PlanPourLocationRequest& q, v1::PlanPourLocationResponse* r) {
          return engine.planPourLocation(q, r);
        });
  }
};

// --- The admission queue -----------------------------------------------------------------------

TEST(AdmissionQueue, HandsSlotsOutInArrivalOrderAndNeverMoreThanItHas) {
  AdmissionQueue queue(2);
  AdmissionQueue::Slot a = queue.acquire(std::nullopt, nullptr);
  AdmissionQueue::Slot b = queue.acquire(std::nullopt, nullptr);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_EQ(queue.busy(), 2);

  // Six waiters, each queued before the next arrives.
  constexpr int kWaiters = 6;
  std::mutex mutex;
  std::vector<int> order;
  std::atomic<int> holding{2}, most{2};
  std::vector<std::thread> waiters;
  for (int i = 0; i < kWaiters; ++i) {
    waiters.emplace_back([&, i] {
      AdmissionQueue::Slot slot = queue.acquire(std::nullopt, nullptr);
      ASSERT_TRUE(slot);
      const int now = ++holding;
      int seen = most.load();
      while (now > seen && !most.compare_exchange_weak(seen, now)) {
      }
      {
        std::lock_guard lock(mutex);
        order.push_back(i);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      --holding;
    });
    const auto start = Clock::now();
    while (queue.waiting() < i + 1 && secondsSince(start) < 10.0) std::this_thread::yield();
    ASSERT_EQ(queue.waiting(), i + 1);
  }
  // A newcomer with a deadline cannot overtake them while both slots are held.
  const auto start = Clock::now();
  EXPECT_FALSE(queue.acquire(Clock::now() + std::chrono::milliseconds(30), nullptr));
  EXPECT_GE(secondsSince(start), 0.03);
  EXPECT_EQ(queue.waiting(), kWaiters);
  {
    std::lock_guard lock(mutex);
    EXPECT_TRUE(order.empty());
  }

  // One slot freed: the waiters pass through it one after another, in the order they came.
  --holding;
  a = AdmissionQueue::Slot();
  for (std::thread& t : waiters) t.join();
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_LE(most.load(), 2);
  EXPECT_EQ(queue.waiting(), 0);
  EXPECT_EQ(queue.busy(), 1);
  b = AdmissionQueue::Slot();
  EXPECT_EQ(queue.busy(), 0);
}

TEST(AdmissionQueue, AWaiterGivesUpAtItsDeadlineOrWhenCancelled) {
  AdmissionQueue queue(1);
  AdmissionQueue::Slot held = queue.acquire(std::nullopt, nullptr);
  ASSERT_TRUE(held);
  std::atomic<bool> cancel{false};
  std::atomic<bool> gave_up{false};
  std::thread waiter([&] {
    const AdmissionQueue::Slot slot = queue.acquire(std::nullopt, &cancel);
    gave_up = !slot;
  });
  const auto start = Clock::now();
  while (queue.waiting() < 1 && secondsSince(start) < 10.0) std::this_thread::yield();
  ASSERT_EQ(queue.waiting(), 1);
  const auto raised = Clock::now();
  cancel = true;
  waiter.join();
  EXPECT_TRUE(gave_up.load());
  EXPECT_LT(secondsSince(raised), 1.0);  // polled every 20 ms
  EXPECT_EQ(queue.waiting(), 0);
  // The abandoned place is gone: the slot goes to the next waiter when released.
  std::thread next([&] { EXPECT_TRUE(queue.acquire(Clock::now() + std::chrono::seconds(30), nullptr)); });
  while (queue.waiting() < 1 && secondsSince(start) < 10.0) std::this_thread::yield();
  held = AdmissionQueue::Slot();
  next.join();
  EXPECT_EQ(queue.busy(), 0);
}

// --- The engine --------------------------------------------------------------------------------

TEST(PlanningEngineConcurrency, EightThreadsPlanAndReportAsDeterministicallyAsOne) {
  EngineSetup setup(2);
  const std::vector<Job> all = jobs();
  // Single-threaded answers first.
  std::vector<Answer> expected;
  for (const Job& job : all) {
    expected.push_back(setup.run(job));
    ASSERT_TRUE(expected.back().status.ok()) << describe(expected.back().status);
    ASSERT_EQ(expected.back().plan_status, v1::SUCCESS) << expected.back().message;
  }

  // Eight threads: each runs every job (starting at a different one), reports a success to the
  // shared store and plans once with the store (warm-started from whatever is there by then).
  std::vector<std::vector<Answer>> answers(kThreads);
  std::vector<grpc::Status> reports(kThreads), warm(kThreads);
  std::vector<v1::ReportOutcomeResponse> ids(kThreads);
  std::vector<v1::PlanGraspResponse> warm_plans(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      ++ready;
      while (ready.load() < kThreads) std::this_thread::yield();  // start together
      for (std::size_t i = 0; i < all.size(); ++i) {
        answers[t].push_back(setup.run(all[(i + t) % all.size()]));
        if (i == 2) reports[t] = setup.engine.reportOutcome(successReport(setup.grasp), &ids[t]);
      }
      warm[t] = setup.engine.planGrasp(graspRequest(100 + t, true), &warm_plans[t]);
    });
  }
  for (std::thread& t : threads) t.join();

  for (int t = 0; t < kThreads; ++t) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::size_t j = (i + t) % all.size();
      const Answer& a = answers[t][i];
      ASSERT_TRUE(a.status.ok()) << "thread " << t << " job " << j << ": " << describe(a.status);
      EXPECT_EQ(a.plan_status, v1::SUCCESS) << a.message;
      EXPECT_TRUE(a.plan == expected[j].plan)
          << "thread " << t << " job " << j << " (" << (all[j].pour ? "pour" : "grasp") << " seed " << all[j].seed
          << ") differs from the single-threaded plan";
    }
    ASSERT_TRUE(reports[t].ok()) << describe(reports[t]);
    EXPECT_GT(ids[t].experience_id(), 0);
    ASSERT_TRUE(warm[t].ok()) << describe(warm[t]);
    EXPECT_EQ(warm_plans[t].report().status(), v1::SUCCESS) << warm_plans[t].report().message();
  }
  // Every report got its own entry, and every one is in the store.
  std::vector<std::int64_t> stored;
  for (const auto& id : ids) stored.push_back(id.experience_id());
  std::sort(stored.begin(), stored.end());
  EXPECT_EQ(std::adjacent_find(stored.begin(), stored.end()), stored.end());
  EXPECT_EQ(setup.store->count("grasp"), static_cast<std::size_t>(kThreads));
  // The stats saw every call and no error.
  v1::StatsResponse s;
  ASSERT_TRUE(setup.engine.stats(v1::StatsRequest(), &s).ok());
  EXPECT_EQ(s.calls().at("PlanGrasp").requests(), 1 + 3 + kThreads * 3 + kThreads);
  EXPECT_EQ(s.calls().at("PlanGrasp").errors(), 0);
  EXPECT_EQ(s.calls().at("PlanPourLocation").requests(), 3 + kThreads * 3);
  EXPECT_EQ(s.calls().at("PlanPourLocation").errors(), 0);
  EXPECT_EQ(s.calls().at("ReportOutcome").requests(), kThreads);
  EXPECT_EQ(s.in_flight(), 0);
  EXPECT_EQ(s.store_entries(), kThreads);
}

/// A SQLite store that counts how many callers are inside search() at once, each staying there a
/// while. Every plan that uses the store searches it for warm starts while it holds its planning
/// slot, so the most searches at once is a lower bound of the most queries planning at once, and
/// at most the slots there are.
class OccupancyStore : public ExperienceStore {
public:
  OccupancyStore(const std::string& path, std::chrono::milliseconds stay) : store_(path), stay_(stay) {}

  std::vector<Experience> search(const ExperienceQuery& query) const override {
    const int now = ++inside_;
    for (int seen = most_.load(); now > seen && !most_.compare_exchange_weak(seen, now);) {
    }
    ++searches_;
    std::this_thread::sleep_for(stay_);
    std::vector<Experience> found = store_.search(query);
    --inside_;
    return found;
  }
  /// The most callers inside search() at once so far.
  int most() const { return most_.load(); }
  /// Searches so far.
  int searches() const { return searches_.load(); }

  std::int64_t add(const Experience& e) override { return store_.add(e); }
  std::vector<Experience> poisonExamples(const std::string& planner) const override {
    return store_.poisonExamples(planner);
  }
  std::size_t count(const std::string& planner) const override { return store_.count(planner); }
  void exportJsonLines(std::ostream& out) const override { store_.exportJsonLines(out); }
  std::size_t importJsonLines(std::istream& in) override { return store_.importJsonLines(in); }
  std::size_t prune(std::optional<double> age, std::optional<std::size_t> count) override {
    return store_.prune(age, count);
  }
  void saveState(const std::string& key, const std::string& json) override { store_.saveState(key, json); }
  std::optional<std::string> loadState(const std::string& key) const override { return store_.loadState(key); }

private:
  SqliteExperienceStore store_;
  std::chrono::milliseconds stay_;
  mutable std::atomic<int> inside_{0}, most_{0}, searches_{0};
};

TEST(PlanningEngineConcurrency, AtMostWorkerThreadsQueriesPlanAtOnce) {
  // Six callers at once on two slots; each plan stays 100 ms in its warm-start search.
  TempDir dir;
  const auto store = std::make_shared<OccupancyStore>(dir.file("store.sqlite"), std::chrono::milliseconds(100));
  PlanningEngine engine(catalog(), store, ServiceLimits{}, 2);
  constexpr int kCallers = 6;
  std::vector<grpc::Status> statuses(kCallers);
  std::vector<v1::PlanGraspResponse> plans(kCallers);
  std::atomic<int> ready{0};
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int i = 0; i < kCallers; ++i) {
    threads.emplace_back([&, i] {
      ++ready;
      while (ready.load() < kCallers) std::this_thread::yield();
      statuses[i] = engine.planGrasp(graspRequest(40 + i, true), &plans[i]);
    });
  }
  for (std::thread& t : threads) t.join();
  const double elapsed = secondsSince(start);
  for (int i = 0; i < kCallers; ++i) {
    ASSERT_TRUE(statuses[i].ok()) << describe(statuses[i]);
    EXPECT_EQ(plans[i].report().status(), v1::SUCCESS) << plans[i].report().message();
  }
  EXPECT_EQ(store->searches(), kCallers);
  EXPECT_LE(store->most(), 2) << "more queries planned at once than there are worker slots";
  EXPECT_EQ(store->most(), 2) << "the two slots were never used at once";
  // Three rounds of two: at least three searches' time one after another.
  EXPECT_GE(elapsed, 0.3);
}

// --- The server --------------------------------------------------------------------------------

TEST(PlanningServerConcurrency, EightClientsOverGrpcGetTheSinglethreadedPlans) {
  EngineSetup reference(1);
  const std::vector<Job> all = jobs();
  std::vector<Answer> expected;
  for (const Job& job : all) expected.push_back(reference.run(job));

  TempDir dir;
  ServiceConfig config;
  config.listen_address = "127.0.0.1:0";
  config.worker_threads = 2;
  auto store = std::make_shared<SqliteExperienceStore>(dir.file("store.sqlite"));
  PlanningServer server(config, catalog(), store);
  const auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());

  std::vector<std::vector<Answer>> answers(kThreads);
  std::vector<grpc::Status> reports(kThreads), healths(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Half the clients share one channel, the others have their own.
      const auto own = t % 2 == 0 ? channel : grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
      const auto stub = v1::PlanningService::NewStub(own);
      const auto deadline = [] { return std::chrono::system_clock::now() + std::chrono::minutes(5); };
      ++ready;
      while (ready.load() < kThreads) std::this_thread::yield();
      for (std::size_t i = 0; i < 2; ++i) {
        const Job& job = all[(2 * t + i) % all.size()];
        answers[t].push_back(run(
            job, reference.held,
            [&](const v1::PlanGraspRequest& q, v1::PlanGraspResponse* r) {
              grpc::ClientContext c;
              c.set_deadline(deadline());
              return stub->PlanGrasp(&c, q, r);
            },
            [&](const v1::PlanPourLocationRequest& q, v1::PlanPourLocationResponse* r) {
              grpc::ClientContext c;
              c.set_deadline(deadline());
              return stub->PlanPourLocation(&c, q, r);
            }));
      }
      grpc::ClientContext c;
      c.set_deadline(deadline());
      v1::ReportOutcomeResponse id;
      reports[t] = stub->ReportOutcome(&c, successReport(reference.grasp), &id);
      grpc::ClientContext h;
      h.set_deadline(deadline());
      v1::HealthResponse health;
      healths[t] = stub->Health(&h, v1::HealthRequest(), &health);
    });
  }
  for (std::thread& t : threads) t.join();

  int grasps = 0, pours = 0;
  for (int t = 0; t < kThreads; ++t) {
    for (std::size_t i = 0; i < 2; ++i) {
      const std::size_t j = (2 * t + i) % all.size();
      (all[j].pour ? pours : grasps) += 1;
      const Answer& a = answers[t][i];
      ASSERT_TRUE(a.status.ok()) << describe(a.status);
      EXPECT_TRUE(a.plan == expected[j].plan)
          << "client " << t << " job " << j << " differs from the single-threaded plan";
    }
    EXPECT_TRUE(reports[t].ok()) << describe(reports[t]);
    EXPECT_TRUE(healths[t].ok()) << describe(healths[t]);
  }
  v1::StatsResponse s;
  ASSERT_TRUE(server.engine().stats(v1::StatsRequest(), &s).ok());
  EXPECT_EQ(s.calls().at("PlanGrasp").requests(), grasps);
  EXPECT_EQ(s.calls().at("PlanPourLocation").requests(), pours);
  EXPECT_EQ(s.calls().at("ReportOutcome").requests(), kThreads);
  EXPECT_EQ(s.calls().at("Health").requests(), kThreads);
  for (const auto& [method, calls] : s.calls()) EXPECT_EQ(calls.errors(), 0) << method;
  EXPECT_EQ(s.store_entries(), kThreads);
  EXPECT_EQ(s.in_flight(), 0);
}

}  // namespace
}  // namespace decant
