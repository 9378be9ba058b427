// `decant bench service`: throughput and latency of the planning service over loopback gRPC
// (issue 7 §3).
//
//   decant bench service [--clients C] [--seconds T] [--evaluations N] [--no-store]
//                        [--server HOST:PORT] [--quick] [--json FILE]
//
// The server: a decant::PlanningServer in this process on 127.0.0.1:0 (a free port), with the
// shipped models, a fresh SQLite experience store in a temporary file (removed afterwards) and
// one planning worker per core (std::thread::hardware_concurrency()). --server HOST:PORT measures
// a running `decant serve` instead (its worker count from Stats).
//
// The query mix: every client alternates PlanGrasp and PlanPourLocation on the shipped scene
// iiwa14_default (what an executive asks before each pick and pour), with a CMA-ES budget of
// kEvaluations evaluations per query (--evaluations N; the random start's tries come on top, and
// the planners often stop earlier on patience: about 7 ms for a grasp and 15 ms for a pouring
// location on this machine's cores) and a seed that differs for every request (client c's i-th
// request uses seed kSeedBase + c * kSeedStride + i), so no two queries are alike yet the run is
// reproducible. The pouring queries hold the source as the grasp planner left it: one PlanGrasp
// made over gRPC during set-up (not measured) gives the grasp joints, the closing opening and
// source_in_tool. Queries use the store (use_store = true, the service's default path: each query
// searches the store for a warm start; --no-store turns it off); nothing writes to the store during
// the run, so every query does the same kind of work in both phases and the phases are comparable.
//
// The clients: phase 1 is one client for T seconds (single_client_throughput_per_s); phase 2 is C
// client threads for T seconds. Each client has its own channel and its own TCP connection (a
// local subchannel pool), as C separate client processes would; all channels connect before the
// clock starts. Loops are bounded: a client sends no request after T and its last request ends
// within the call deadline (kCallDeadlineSeconds). Throughput is completed requests over the wall
// time from the start until the last client finished; latencies are measured by the client around
// each call (queueing for a planning slot included); p50 and p99 are nearest-rank percentiles over
// every request of the phase. An error is a call answered with a non-OK gRPC status; how the plans
// ended (SUCCESS, INFEASIBLE, ...) is reported separately, it is the planners' business.
//
// Why more clients give more throughput: one client leaves the second core idle while its request
// is in transport and, above all, keeps only one planning slot busy; C >= workers clients keep
// every slot busy, so throughput approaches workers x the single-client rate less what two
// planners running at once cost each other (shared caches, preemption by the service's waiting
// threads). The first-come, first-served admission queue hands slots out in arrival order, so
// every request waits behind about C - workers others and p99 stays near p50. The JSON also gives
// the cores this process kept busy (cpu_cores) and those other processes took meanwhile
// (other_cpu_cores, from /proc/stat): a speed-up measured while neighbours used the cores is
// theirs as much as the service's.

#include "bench_common.hpp"
#include "benches.hpp"
#include "service_bench_common.hpp"

#include "decant/core/error.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/service/service_config.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <CLI/CLI.hpp>

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <latch>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace decant::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr long kDefaultClients = 16;
constexpr long kDefaultSeconds = 30;
constexpr long kQuickClients = 4;
constexpr long kQuickSeconds = 3;
/// The shipped scene every query is made in.
constexpr const char* kScene = "iiwa14_default";
/// CMA-ES evaluations per query (--evaluations overrides).
constexpr long kEvaluations = 300;
/// Seeds: client c's i-th request uses kSeedBase + c * kSeedStride + i.
constexpr std::uint64_t kSeedBase = 1000;
constexpr std::uint64_t kSeedStride = 1000003;
/// The gRPC deadline of every call: generous, it only bounds a call that would hang.
constexpr double kCallDeadlineSeconds = 60.0;
/// How long a client channel may take to connect.
constexpr double kConnectSeconds = 10.0;

/// The two requests of the mix, with the seed set per request.
struct QueryMix {
  v1::PlanGraspRequest grasp;
  v1::PlanPourLocationRequest pour;
};

/// What one phase measured.
struct PhaseResult {
  int clients = 0;
  double seconds = 0.0;           ///< Wall time from the start until the last client finished.
  long requests = 0;
  long errors = 0;
  std::vector<double> latencies_ms;
  std::vector<double> grasp_ms, pour_ms;      ///< The same latencies by call.
  std::vector<double> server_ms;              ///< PlanReport.seconds: the query's time on the server.
  std::map<std::string, long> plan_statuses;  ///< "PlanGrasp SUCCESS" -> count.
  std::string first_error;
  double cpu_seconds = 0.0;       ///< CPU time of this process (server and clients) over the phase.
  double machine_cpu_seconds = 0.0; ///< CPU time of the whole machine over the phase (every process).

  double throughput() const { return seconds > 0.0 ? static_cast<double>(requests) / seconds : 0.0; }
};

/// CPU time of this process so far [s] (every thread: the server's and the clients').
double processCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// Busy CPU time of the whole machine so far [s] (/proc/stat; 0 where it cannot be read).
double machineCpuSeconds() {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  if (!(stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal) || cpu != "cpu") return 0.0;
  const long ticks = sysconf(_SC_CLK_TCK);
  return static_cast<double>(user + nice + system + irq + softirq + steal) / static_cast<double>(ticks > 0 ? ticks : 100);
}

v1::PlanOptions options(std::uint64_t seed, long evaluations, bool use_store) {
  v1::PlanOptions o;
  o.set_seed(seed);
  o.set_use_store(use_store);
  o.mutable_budget()->set_max_evaluations(evaluations);
  return o;
}

/// The mix's requests: the grasp on the scene, and the pour with the source held as a set-up
/// grasp left it.
QueryMix buildMix(v1::PlanningService::Stub& stub, long evaluations, bool use_store) {
  QueryMix mix;
  mix.grasp.mutable_situation()->set_scene(kScene);
  *mix.grasp.mutable_options() = options(1, evaluations, use_store);

  grpc::ClientContext context;
  context.set_deadline(deadlineIn(kCallDeadlineSeconds));
  v1::PlanGraspResponse grasp;
  const grpc::Status status = stub.PlanGrasp(&context, mix.grasp, &grasp);
  if (!status.ok()) throw Error("bench service: the set-up grasp failed: " + status.error_message());
  if (grasp.report().status() != v1::SUCCESS)
    throw Error("bench service: the set-up grasp found no plan: " + grasp.report().message());

  v1::Situation& held = *mix.pour.mutable_situation();
  held.set_scene(kScene);
  v1::RobotState& state = *held.mutable_robot_state();
  for (double q : grasp.grasp_joints()) state.add_joint_positions(q);
  state.set_gripper_opening(grasp.close_opening());
  *held.mutable_source_in_tool() = grasp.source_in_tool();
  *mix.pour.mutable_options() = options(1, evaluations, use_store);
  return mix;
}

/// Runs `clients` threads, each alternating the mix's queries until `seconds` have passed.
PhaseResult runPhase(const std::string& address, const QueryMix& mix, int clients, double seconds) {
  PhaseResult result;
  result.clients = clients;
  std::mutex mutex;
  std::latch connected(clients + 1);
  std::latch go(1);
  Clock::time_point start, end;
  std::atomic<int> unconnected{0};

  const auto client = [&](int c) {
    const auto channel = ownChannel(address);
    const auto stub = v1::PlanningService::NewStub(channel);
    if (!channel->WaitForConnected(deadlineIn(kConnectSeconds))) unconnected.fetch_add(1);
    connected.count_down();
    go.wait();

    std::vector<double> latencies, grasp_ms, pour_ms, server_ms;
    std::map<std::string, long> statuses;
    long errors = 0;
    std::string first_error;
    v1::PlanGraspRequest grasp = mix.grasp;
    v1::PlanPourLocationRequest pour = mix.pour;
    v1::PlanGraspResponse grasp_answer;
    v1::PlanPourLocationResponse pour_answer;
    for (std::uint64_t i = 0; Clock::now() < end; ++i) {
      const std::uint64_t seed = kSeedBase + static_cast<std::uint64_t>(c) * kSeedStride + i;
      // Half the clients start with a pour, so that the server sees both kinds at every moment.
      const bool is_grasp = (i + static_cast<std::uint64_t>(c)) % 2 == 0;
      grpc::ClientContext context;
      context.set_deadline(deadlineIn(kCallDeadlineSeconds));
      const Clock::time_point sent = Clock::now();
      grpc::Status status;
      const v1::PlanReport* report = nullptr;
      if (is_grasp) {
        grasp.mutable_options()->set_seed(seed);
        status = stub->PlanGrasp(&context, grasp, &grasp_answer);
        report = &grasp_answer.report();
      } else {
        pour.mutable_options()->set_seed(seed);
        status = stub->PlanPourLocation(&context, pour, &pour_answer);
        report = &pour_answer.report();
      }
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
      latencies.push_back(ms);
      (is_grasp ? grasp_ms : pour_ms).push_back(ms);
      const char* method = is_grasp ? "PlanGrasp" : "PlanPourLocation";
      if (!status.ok()) {
        ++errors;
        if (first_error.empty())
          first_error = std::string(method) + ": gRPC status " + std::to_string(status.error_code()) + ": " +
                        status.error_message();
      } else {
        ++statuses[std::string(method) + " " + v1::PlanStatus_Name(report->status())];
        server_ms.push_back(1e3 * report->seconds());
      }
    }
    std::lock_guard lock(mutex);
    result.requests += static_cast<long>(latencies.size());
    result.errors += errors;
    result.latencies_ms.insert(result.latencies_ms.end(), latencies.begin(), latencies.end());
    result.grasp_ms.insert(result.grasp_ms.end(), grasp_ms.begin(), grasp_ms.end());
    result.pour_ms.insert(result.pour_ms.end(), pour_ms.begin(), pour_ms.end());
    result.server_ms.insert(result.server_ms.end(), server_ms.begin(), server_ms.end());
    for (const auto& [name, count] : statuses) result.plan_statuses[name] += count;
    if (result.first_error.empty()) result.first_error = first_error;
  };

  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(clients));
  for (int c = 0; c < clients; ++c) threads.emplace_back(client, c);
  connected.arrive_and_wait();
  if (unconnected.load() > 0) {
    end = Clock::now();  // Nobody sends; the threads finish at once.
    go.count_down();
    for (auto& t : threads) t.join();
    throw Error("bench service: " + std::to_string(unconnected.load()) + " client channels did not connect to " +
                address);
  }
  const double cpu_before = processCpuSeconds();
  const double machine_before = machineCpuSeconds();
  start = Clock::now();
  end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  go.count_down();
  for (auto& t : threads) t.join();
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result.cpu_seconds = processCpuSeconds() - cpu_before;
  result.machine_cpu_seconds = machineCpuSeconds() - machine_before;
  return result;
}

Json statusesJson(const std::map<std::string, long>& statuses) {
  Json j;
  for (const auto& [name, count] : statuses) j.set(name, count);
  return j;
}

}  // namespace

CLI::App* addServiceBench(CLI::App& bench, ServiceBenchSettings& settings) {
  CLI::App* service = bench.add_subcommand(
      "service", "C concurrent gRPC clients against a loopback server: throughput and latency");
  addCountOption(*service, "--clients", "C", settings.clients, "concurrent clients, at most 1024", kDefaultClients,
                 kQuickClients);
  addCountOption(*service, "--seconds", "T", settings.seconds, "length of each phase [s], at most 3600", kDefaultSeconds,
                 kQuickSeconds);
  addCountOption(*service, "--evaluations", "N", settings.evaluations, "each query's evaluation budget", kEvaluations,
                 std::nullopt);
  service->add_flag("--no-store", settings.no_store, "the server without an experience store");
  service->add_option("--server", settings.server, "measure this running server instead of starting one")
      ->type_name("HOST:PORT");
  service->add_flag("--quick", settings.quick, "a short run: fewer clients, shorter phases");
  addJsonOption(*service, settings.json);
  return service;
}

int runServiceBench(const ServiceBenchSettings& settings, std::ostream& out) {
  try {
    const bool quick = settings.quick;
    const long clients = settings.clients.value_or(quick ? kQuickClients : kDefaultClients);
    const long seconds = settings.seconds.value_or(quick ? kQuickSeconds : kDefaultSeconds);
    const long evaluations = settings.evaluations.value_or(kEvaluations);
    const bool use_store = !settings.no_store;
    if (clients > 1024) throw InvalidArgument("--clients", "at most 1024, got " + std::to_string(clients));
    if (seconds > 3600) throw InvalidArgument("--seconds", "at most 3600, got " + std::to_string(seconds));
    if (evaluations > ServiceLimits{}.max_evaluations)
      throw InvalidArgument("--evaluations", "at most " + std::to_string(ServiceLimits{}.max_evaluations) + ", got " +
                                                 std::to_string(evaluations));
    int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const std::string external = settings.server;

    // Both phases against `address`, with the mix built there.
    PhaseResult single, many;
    const auto run = [&](const std::string& address) {
      const auto channel = ownChannel(address);
      const auto stub = v1::PlanningService::NewStub(channel);
      if (!external.empty()) {
        grpc::ClientContext context;
        context.set_deadline(deadlineIn(kConnectSeconds));
        v1::StatsResponse stats;
        const grpc::Status status = stub->Stats(&context, v1::StatsRequest(), &stats);
        if (!status.ok()) throw Error("bench service: no server at " + address + ": " + status.error_message());
        workers = stats.worker_threads();
      }
      const QueryMix mix = buildMix(*stub, evaluations, use_store);
      out << "decant bench service: " << (external.empty() ? "in-process server on " : "server at ") << address
          << " with " << workers << " planning workers; alternating PlanGrasp and PlanPourLocation on " << kScene
          << ", " << evaluations << " evaluations per query\n";
      out << "phase 1: 1 client for " << seconds << " s" << std::endl;
      single = runPhase(address, mix, 1, static_cast<double>(seconds));
      out << "phase 2: " << clients << " clients for " << seconds << " s" << std::endl;
      many = runPhase(address, mix, static_cast<int>(clients), static_cast<double>(seconds));
    };
    if (!external.empty()) {
      run(external);
    } else {
      const TemporaryStore store_file("decant_bench_service");
      ServiceConfig config;
      config.listen_address = "127.0.0.1:0";
      config.worker_threads = workers;
      config.store_path = store_file.path;
      const auto catalog = std::make_shared<const ModelCatalog>();
      const auto store = std::make_shared<SqliteExperienceStore>(store_file.path);
      PlanningServer server(config, catalog, store);
      run(server.address());
      server.shutdown();
    }

    const double p50 = nearestRankQuantile(many.latencies_ms, 0.50), p99 = nearestRankQuantile(many.latencies_ms, 0.99);
    const double single_p50 = nearestRankQuantile(single.latencies_ms, 0.50), single_p99 = nearestRankQuantile(single.latencies_ms, 0.99);
    const double speedup = single.throughput() > 0.0 ? many.throughput() / single.throughput() : 0.0;
    const long errors = single.errors + many.errors;

    printTable(out, {"phase", "clients", "seconds", "requests", "errors", "throughput_per_s", "p50_ms", "p99_ms"},
               {{"single", "1", fixed(single.seconds, 2), std::to_string(single.requests), std::to_string(single.errors),
                 fixed(single.throughput(), 2), fixed(single_p50, 1), fixed(single_p99, 1)},
                {"concurrent", std::to_string(clients), fixed(many.seconds, 2), std::to_string(many.requests),
                 std::to_string(many.errors), fixed(many.throughput(), 2), fixed(p50, 1), fixed(p99, 1)}});
    out << "speed-up over one client: " << fixed(speedup, 2) << "x (target >= 1.6); p99/p50: "
        << fixed(p50 > 0.0 ? p99 / p50 : 0.0, 2) << " (target <= 5); errors: " << errors << " (target 0)\n";
    const std::string first_error = !single.first_error.empty() ? single.first_error : many.first_error;
    if (!first_error.empty()) std::cerr << "decant bench service: first error: " << first_error << '\n';

    Json json;
    json.set("clients", clients);
    json.set("seconds", seconds);
    json.set("requests", many.requests);
    json.set("errors", many.errors);
    json.set("throughput_per_s", many.throughput());
    json.set("p50_ms", p50);
    json.set("p99_ms", p99);
    json.set("single_client_throughput_per_s", single.throughput());
    json.set("single_client_requests", single.requests);
    json.set("single_client_errors", single.errors);
    json.set("single_client_p50_ms", single_p50);
    json.set("single_client_p99_ms", single_p99);
    json.set("single_client_grasp_p50_ms", nearestRankQuantile(single.grasp_ms, 0.50));
    json.set("single_client_pour_p50_ms", nearestRankQuantile(single.pour_ms, 0.50));
    json.set("grasp_p50_ms", nearestRankQuantile(many.grasp_ms, 0.50));
    json.set("pour_p50_ms", nearestRankQuantile(many.pour_ms, 0.50));
    // The planners' own time per query (PlanReport.seconds, planning slot held); the rest of a
    // latency is decoding, queueing for a slot, encoding and transport.
    json.set("single_client_server_mean_ms", mean(single.server_ms));
    json.set("server_mean_ms", mean(many.server_ms));
    json.set("speedup", speedup);
    json.set("p99_over_p50", p50 > 0.0 ? p99 / p50 : 0.0);
    json.set("elapsed_seconds", many.seconds);
    // Cores this process kept busy on average (server and clients): about 1 for one client, up to
    // the core count when the workers are saturated; less when other processes take the cores.
    json.set("single_client_cpu_cores", single.seconds > 0.0 ? single.cpu_seconds / single.seconds : 0.0);
    json.set("cpu_cores", many.seconds > 0.0 ? many.cpu_seconds / many.seconds : 0.0);
    // Cores other processes took meanwhile: near 0 on a quiet machine; when it is not, the
    // speed-up measures the neighbours as much as the service.
    const auto others = [](const PhaseResult& r) {
      return r.seconds > 0.0 ? std::max(0.0, (r.machine_cpu_seconds - r.cpu_seconds) / r.seconds) : 0.0;
    };
    json.set("single_client_other_cpu_cores", others(single));
    json.set("other_cpu_cores", others(many));
    json.set("workers", workers);
    json.set("server", external.empty() ? "in-process" : external);
    json.set("query_mix", std::string("alternating PlanGrasp and PlanPourLocation on ") + kScene);
    json.set("max_evaluations", evaluations);
    json.setBool("use_store", use_store);
    json.set("channels", "one per client");
    json.set("plan_statuses", statusesJson(many.plan_statuses));
    json.setBool("meets_targets", errors == 0 && speedup >= 1.6 && p99 <= 5.0 * p50);
    if (!settings.json.empty()) writeJsonFile(settings.json, json);
    out << json.dump() << '\n';
    return 0;
  } catch (const InvalidArgument& e) {
    std::cerr << "decant bench service: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace decant::bench
