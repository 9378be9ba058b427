// `decant bench hostile` (issue 21, targets): C client threads (default 32) send a mixed stream of
// valid and invalid requests to a real server on loopback for T seconds (default 60): malformed
// requests of every kind of the generated catalogue (tests/service/malformed_requests.hpp), valid
// requests of every call with small budgets, valid requests cancelled mid-call, and valid requests
// with deadlines of a few milliseconds. A watchdog asks Health every second. It reports:
//   - invalid requests answered OK, or refused with another status than INVALID_ARGUMENT;
//   - INTERNAL or UNKNOWN answers to anything;
//   - hangs: a call answered later than its deadline plus kHangSlackSeconds, or a Health probe
//     unanswered within its deadline;
//   - the resident set size of the process (server and clients) after the warm-up and at the end,
//     and its growth (target <= 10 MB), beside the store's entries and file size (the store and
//     SQLite's page caches grow with every accepted outcome); crashes end the run itself.
// The server runs in this process, so its memory is measured from /proc/self/status.

#include "bench_common.hpp"
#include "benches.hpp"
#include "malformed_requests.hpp"
#include "service_bench_common.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace decant::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr long kDefaultClients = 32;
constexpr long kDefaultSeconds = 60;
constexpr long kQuickClients = 8;
constexpr long kQuickSeconds = 10;
/// Memory is measured from the end of the warm-up: this share of the run (caches, pools, the
/// workspaces of every robot and gRPC's buffers settle first).
constexpr double kWarmupShare = 0.25;
/// Generated malformed requests in the pool (every kind of the catalogue several times).
constexpr std::size_t kMalformedPool = 2000;
/// Valid bases per call in the pool.
constexpr std::uint64_t kValidPerMethod = 6;
/// Evaluation budget of every valid plan request (keeps valid calls short).
constexpr long kValidEvaluations = 150;
/// Shares of the stream: malformed, valid, valid then cancelled, valid with a tiny deadline.
constexpr double kMalformedShare = 0.55, kValidShare = 0.25, kCancelledShare = 0.1;
/// The deadline of an ordinary call, and how much later an answer counts as a hang [s].
constexpr double kCallDeadlineSeconds = 30.0;
constexpr double kHangSlackSeconds = 5.0;
/// The watchdog's probe period and deadline [s].
constexpr double kProbePeriodSeconds = 1.0;
constexpr double kProbeDeadlineSeconds = 5.0;
/// The growth the issue allows after warm-up [MB].
constexpr double kRssGrowthTargetMb = 10.0;

/// Resident set size of this process [MB] (/proc/self/status VmRSS; 0 where it cannot be read).
double residentMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

/// One request of the pool.
struct PoolEntry {
  std::string method;
  std::shared_ptr<google::protobuf::Message> request;
  bool valid = false;
};

/// Small budgets on a valid plan request's options, so that valid calls stay short.
void shorten(google::protobuf::Message& request) {
  const auto* field = request.GetDescriptor()->FindFieldByName("options");
  if (field == nullptr || field->message_type()->full_name() != "decant.v1.PlanOptions") return;
  auto* options = static_cast<v1::PlanOptions*>(request.GetReflection()->MutableMessage(&request, field));
  options->mutable_budget()->set_max_evaluations(kValidEvaluations);
  options->mutable_budget()->set_deadline_seconds(5.0);
}

/// What the clients counted.
struct Counts {
  std::mutex mutex;
  std::map<std::string, long> statuses;  ///< "valid OK", "invalid INVALID_ARGUMENT", ...
  long requests = 0;
  long invalid_sent = 0;
  long invalid_accepted = 0;       ///< Invalid requests answered OK.
  long invalid_other_status = 0;   ///< Invalid requests refused with another status.
  long internal = 0;               ///< INTERNAL or UNKNOWN answers.
  long hangs = 0;                  ///< Answers later than their deadline plus the slack.
  long probe_failures = 0;         ///< Health probes not answered OK within their deadline.
  std::string first_finding;
};

std::string codeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    default: return "CODE_" + std::to_string(static_cast<int>(code));
  }
}

}  // namespace

CLI::App* addHostileBench(CLI::App& bench, HostileBenchSettings& settings) {
  CLI::App* hostile = bench.add_subcommand(
      "hostile", "C clients send mixed valid, malformed, cancelled and deadline-bound requests to a loopback server");
  addCountOption(*hostile, "--clients", "C", settings.clients, "concurrent clients, at most 1024", kDefaultClients,
                 kQuickClients);
  addCountOption(*hostile, "--seconds", "T", settings.seconds, "length of the run [s], at most 3600", kDefaultSeconds,
                 kQuickSeconds);
  addSeedOption(*hostile, settings.seed, "seeds the request pool and every client's draws");
  hostile->add_flag("--quick", settings.quick, "a short run: fewer clients, 10 s");
  addJsonOption(*hostile, settings.json);
  return hostile;
}

int runHostileBench(const HostileBenchSettings& settings, std::ostream& out) {
  try {
    const long clients = settings.clients.value_or(settings.quick ? kQuickClients : kDefaultClients);
    const long seconds = settings.seconds.value_or(settings.quick ? kQuickSeconds : kDefaultSeconds);
    if (clients > 1024) throw InvalidArgument("--clients", "at most 1024, got " + std::to_string(clients));
    if (seconds > 3600) throw InvalidArgument("--seconds", "at most 3600, got " + std::to_string(seconds));

    // The server's process policy, as `decant serve` applies it (the clients share the process).
    applyServerMemoryPolicy();
    const TemporaryStore store_file("decant_bench_hostile");
    ServiceConfig config;
    config.listen_address = "127.0.0.1:0";
    config.worker_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    config.store_path = store_file.path;
    const auto catalog = std::make_shared<const ModelCatalog>();
    const auto store = std::make_shared<SqliteExperienceStore>(store_file.path);
    PlanningServer server(config, catalog, store, std::make_shared<KinematicPourSimulator>());

    // The pool: malformed requests of every kind, valid ones of every call (and the four without
    // fields), all built before the clocks start.
    std::vector<PoolEntry> malformed, valid;
    for (MalformedRequest& m : generateMalformedRequests(settings.seed, kMalformedPool, config.limits))
      malformed.push_back({m.method, m.request, false});
    for (const std::string& method : malformedMethods())
      for (std::uint64_t i = 0; i < kValidPerMethod; ++i) {
        MalformedRequest base = validRequest(method, settings.seed * 1000 + i);
        shorten(*base.request);
        valid.push_back({method, base.request, true});
      }
    valid.push_back({"ListContainers", std::make_shared<v1::ListContainersRequest>(), true});
    valid.push_back({"ListRobots", std::make_shared<v1::ListRobotsRequest>(), true});
    valid.push_back({"Health", std::make_shared<v1::HealthRequest>(), true});
    valid.push_back({"Stats", std::make_shared<v1::StatsRequest>(), true});

    out << "decant bench hostile: in-process server on " << server.address() << " with " << config.worker_threads
        << " planning workers; " << clients << " clients for " << seconds << " s over " << malformed.size()
        << " malformed and " << valid.size() << " valid requests" << std::endl;

    Counts counts;
    const Clock::time_point start = Clock::now();
    const Clock::time_point end = start + std::chrono::seconds(seconds);
    const auto note = [&](const std::string& finding) {
      if (counts.first_finding.empty()) counts.first_finding = finding;
    };

    const auto client = [&](long c) {
      const auto stub = v1::PlanningService::NewStub(ownChannel(server.address()));
      RandomStream random(settings.seed * 7919 + static_cast<std::uint64_t>(c));
      while (Clock::now() < end) {
        const double draw = random.uniform(0.0, 1.0);
        const bool is_malformed = draw < kMalformedShare;
        const std::vector<PoolEntry>& pool = is_malformed ? malformed : valid;
        const PoolEntry& entry = pool[static_cast<std::size_t>(random.uniformIndex(pool.size()))];
        double deadline_s = kCallDeadlineSeconds;
        if (!is_malformed && draw >= kMalformedShare + kValidShare + kCancelledShare)
          deadline_s = random.uniform(0.001, 0.05);
        const bool cancel = !is_malformed && draw >= kMalformedShare + kValidShare &&
                            draw < kMalformedShare + kValidShare + kCancelledShare;
        grpc::ClientContext context;
        context.set_deadline(deadlineIn(deadline_s));
        std::thread canceller;
        if (cancel) {
          const auto after = std::chrono::microseconds(static_cast<long>(random.uniform(0.0, 0.2) * 1e6));
          canceller = std::thread([&context, after] {
            std::this_thread::sleep_for(after);
            context.TryCancel();
          });
        }
        const Clock::time_point sent = Clock::now();
        int events = 0;
        grpc::Status status;
        try {
          status = sendRequestWith(*stub, context, entry.method, *entry.request, &events);
        } catch (const std::exception& e) {
          status = grpc::Status(grpc::StatusCode::UNKNOWN, std::string("client: ") + e.what());
        }
        if (canceller.joinable()) canceller.join();
        const double took = std::chrono::duration<double>(Clock::now() - sent).count();
        std::lock_guard lock(counts.mutex);
        ++counts.requests;
        ++counts.statuses[std::string(entry.valid ? "valid " : "invalid ") + codeName(status.error_code())];
        if (took > deadline_s + kHangSlackSeconds) {
          ++counts.hangs;
          note(entry.method + " answered after " + std::to_string(took) + " s");
        }
        if (status.error_code() == grpc::StatusCode::INTERNAL || status.error_code() == grpc::StatusCode::UNKNOWN) {
          ++counts.internal;
          note(entry.method + " " + codeName(status.error_code()) + ": " + status.error_message());
        }
        if (!entry.valid) {
          ++counts.invalid_sent;
          if (status.ok()) {
            ++counts.invalid_accepted;
            note(entry.method + ": an invalid request was answered OK");
          } else if (status.error_code() != grpc::StatusCode::INVALID_ARGUMENT) {
            ++counts.invalid_other_status;
            note(entry.method + ": an invalid request got " + codeName(status.error_code()) + ": " +
                 status.error_message());
          }
        }
      }
    };

    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(clients));
    for (long c = 0; c < clients; ++c) threads.emplace_back(client, c);
    // The watchdog: one Health probe a second, and the memory after the warm-up.
    double rss_warm = 0.0, rss_peak = 0.0;
    {
      const auto stub = v1::PlanningService::NewStub(ownChannel(server.address()));
      const Clock::time_point warm = start + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(kWarmupShare * seconds));
      long last_report = -1;
      while (Clock::now() < end) {
        grpc::ClientContext context;
        context.set_deadline(deadlineIn(kProbeDeadlineSeconds));
        v1::HealthResponse health;
        if (!stub->Health(&context, v1::HealthRequest(), &health).ok()) {
          std::lock_guard lock(counts.mutex);
          ++counts.probe_failures;
          note("a Health probe failed");
        }
        const double rss = residentMb();
        if (Clock::now() >= warm && rss_warm == 0.0) rss_warm = rss;
        rss_peak = std::max(rss_peak, rss);
        const double done = std::chrono::duration<double>(Clock::now() - start).count() / static_cast<double>(seconds);
        const long tenth = static_cast<long>(10.0 * done);
        if (tenth != last_report && tenth < 10) {
          last_report = tenth;
          std::lock_guard lock(counts.mutex);
          out << "  " << tenth * 10 << " %: " << counts.requests << " requests, RSS " << fixed(rss, 1) << " MB"
              << std::endl;
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(kProbePeriodSeconds));
      }
    }
    for (std::thread& t : threads) t.join();
    const double rss_end = residentMb();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    server.shutdown();
    // The store grows with every accepted outcome, and SQLite's page caches (the writer's and up to
    // eight idle readers', 2 MB each by default) with it: memory that is data, not a leak.
    const std::size_t stored = store->count();
    std::error_code ignored;
    double store_mb = 0.0;
    for (const char* suffix : {"", "-wal"}) {
      const auto bytes = std::filesystem::file_size(store_file.path + suffix, ignored);
      if (!ignored) store_mb += static_cast<double>(bytes) / (1024.0 * 1024.0);
    }

    const double growth = rss_end - rss_warm;
    std::vector<std::vector<std::string>> rows;
    for (const auto& [status, count] : counts.statuses) rows.push_back({status, std::to_string(count)});
    printTable(out, {"answer", "count"}, rows);
    out << "invalid answered OK: " << counts.invalid_accepted << ", invalid refused otherwise: "
        << counts.invalid_other_status << ", INTERNAL/UNKNOWN: " << counts.internal << ", hangs: " << counts.hangs
        << ", failed probes: " << counts.probe_failures << " (targets 0); RSS after warm-up " << fixed(rss_warm, 1)
        << " MB, at the end " << fixed(rss_end, 1) << " MB, growth " << fixed(growth, 1) << " MB (target <= "
        << fixed(kRssGrowthTargetMb, 0) << ")\n";
    if (!counts.first_finding.empty()) std::cerr << "decant bench hostile: first finding: " << counts.first_finding << '\n';

    Json statuses;
    for (const auto& [status, count] : counts.statuses) statuses.set(status, count);
    Json json;
    json.set("clients", clients);
    json.set("seconds", seconds);
    json.set("elapsed_seconds", elapsed);
    json.set("requests", counts.requests);
    json.set("requests_per_s", elapsed > 0.0 ? static_cast<double>(counts.requests) / elapsed : 0.0);
    json.set("invalid_sent", counts.invalid_sent);
    json.set("invalid_accepted", counts.invalid_accepted);
    json.set("invalid_other_status", counts.invalid_other_status);
    json.set("internal", counts.internal);
    json.set("hangs", counts.hangs);
    json.set("probe_failures", counts.probe_failures);
    json.set("rss_after_warmup_mb", rss_warm);
    json.set("rss_end_mb", rss_end);
    json.set("rss_peak_mb", rss_peak);
    json.set("rss_growth_mb", growth);
    json.set("store_entries", static_cast<long>(stored));
    json.set("store_file_mb", store_mb);
    json.set("statuses", statuses);
    json.set("workers", config.worker_threads);
    const bool clean = counts.invalid_accepted == 0 && counts.invalid_other_status == 0 && counts.internal == 0 &&
                       counts.hangs == 0 && counts.probe_failures == 0;
    json.setBool("meets_targets", clean && growth <= kRssGrowthTargetMb);
    if (!settings.json.empty()) writeJsonFile(settings.json, json);
    out << json.dump() << '\n';
    return clean ? 0 : 1;
  } catch (const InvalidArgument& e) {
    std::cerr << "decant bench hostile: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace decant::bench
