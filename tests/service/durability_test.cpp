// Durability of reported outcomes (issue 7 §3): a real `decant serve` process on a free loopback
// port and a SQLite store file; client threads stream ReportOutcome calls and record every
// acknowledged experience id; the server is SIGKILLed mid-stream. Every acknowledged id must then
// be in the store file (ReportOutcome answers only once the entry is committed), and a restarted
// server on the same file serves them and goes on numbering after them.

#include "service_test_util.hpp"
#include "decant/core/error.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace decant {
namespace {

using test::TempDir;
using test::secondsSince;
using test::kSlowdown;

using Clock = std::chrono::steady_clock;

/// Client threads streaming reports at once (the store has one writer; the calls contend for it).
constexpr int kClients = 4;
/// Acknowledged reports before the kill.
constexpr std::size_t kAcknowledgedBeforeKill = 300;

/// A `decant serve` child process with its standard output on a pipe.
class ServeProcess {
public:
  /// Starts `decant serve --listen 127.0.0.1:0 --store STORE --workers 2` with the test models and
  /// waits for its "listening on HOST:PORT" line.
  explicit ServeProcess(const std::string& store) {
    int pipe_fds[2];
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw Error("pipe failed");
    out_ = pipe_fds[0];
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);

    std::vector<std::string> args = {DECANT_CLI_PATH, "serve", "--listen", "127.0.0.1:0", "--store", store,
                                     "--workers", "2"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // The environment with the models the tests use.
    std::vector<std::string> env = {std::string("DECANT_MODEL_DIR=") + DECANT_TEST_MODEL_DIR};
    for (char** e = environ; *e != nullptr; ++e)
      if (std::string(*e).rfind("DECANT_MODEL_DIR=", 0) != 0) env.emplace_back(*e);
    std::vector<char*> envp;
    for (std::string& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);

    const int spawned = posix_spawn(&pid_, DECANT_CLI_PATH, &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    close(pipe_fds[1]);
    if (spawned != 0) throw Error(std::string("cannot start ") + DECANT_CLI_PATH);
    const std::string line = readLineContaining("listening on ", 60.0 * kSlowdown);
    const auto at = line.find("listening on ") + std::string("listening on ").size();
    address_ = line.substr(at, line.find(' ', at) - at);
  }
  ~ServeProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) close(out_);
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  /// "127.0.0.1:PORT" as the server printed it.
  const std::string& address() const { return address_; }

  /// Sends a signal and waits for the process; returns its wait status.
  int signalAndWait(int signal) {
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

  /// Everything the process wrote to stdout after the listening line, up to its end.
  std::string rest() {
    std::string text = pending_;
    char buffer[4096];
    ssize_t n = 0;
    while ((n = read(out_, buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<std::size_t>(n));
    return text;
  }

private:
  std::string readLineContaining(const std::string& needle, double timeout) {
    const auto start = Clock::now();
    while (secondsSince(start) < timeout) {
      for (auto end = pending_.find('\n'); end != std::string::npos; end = pending_.find('\n')) {
        const std::string line = pending_.substr(0, end);
        pending_.erase(0, end + 1);
        if (line.find(needle) != std::string::npos) return line;
      }
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 100) > 0) {
        char buffer[4096];
        const ssize_t n = read(out_, buffer, sizeof buffer);
        if (n <= 0) throw Error("decant serve exited before printing '" + needle + "'");
        pending_.append(buffer, static_cast<std::size_t>(n));
      }
    }
    throw Error("decant serve printed no '" + needle + "' within " + std::to_string(timeout) + " s");
  }

  pid_t pid_ = -1;
  int out_ = -1;
  std::string pending_;
  std::string address_;
};

/// Report number `i`: alternately a success and a grasp-stage failure (a poison entry), with
/// parameters inside the grasp planner's box that differ from report to report.
v1::ReportOutcomeRequest report(int client, int i) {
  v1::ReportOutcomeRequest r;
  r.set_planner("grasp");
  r.mutable_situation()->set_scene("iiwa14_default");
  r.add_parameters(-1.0 + 0.001 * i);
  r.add_parameters(0.1 * client);
  r.add_parameters(0.5);
  r.set_score(0.5);
  r.set_success(i % 2 == 0);
  if (!r.success()) {
    r.set_stage("grasp");
    r.set_reason("client " + std::to_string(client) + " report " + std::to_string(i));
  }
  return r;
}

/// Every entry id in a store file, read by a fresh connection (which recovers the WAL journal).
std::set<std::int64_t> storedIds(const std::string& path) {
  SqliteExperienceStore store(path);
  std::ostringstream lines;
  store.exportJsonLines(lines);
  std::set<std::int64_t> ids;
  std::istringstream in(lines.str());
  const std::string prefix = "{\"id\":";
  for (std::string line; std::getline(in, line);) {
    EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
    ids.insert(std::stoll(line.substr(prefix.size())));
  }
  EXPECT_EQ(ids.size(), store.count());
  return ids;
}

TEST(ServiceDurability, EveryAcknowledgedOutcomeSurvivesASigkill) {
  TempDir dir;
  const std::string store = dir.file("store.sqlite");
  const auto launched = Clock::now();
  ServeProcess server(store);
  std::cout << "decant serve listening on " << server.address() << " after " << secondsSince(launched) << " s\n";
  ASSERT_EQ(server.address().rfind("127.0.0.1:", 0), 0u) << server.address();
  const auto stub =
      v1::PlanningService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));

  std::mutex mutex;
  std::vector<std::int64_t> acknowledged;
  std::atomic<bool> killed{false};
  std::vector<std::string> errors_before_kill;
  std::atomic<int> attempts{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      for (int i = 0;; ++i) {
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
        v1::ReportOutcomeResponse response;
        ++attempts;
        const grpc::Status status = stub->ReportOutcome(&context, report(c, i), &response);
        std::lock_guard lock(mutex);
        if (status.ok()) {
          acknowledged.push_back(response.experience_id());
          continue;
        }
        if (!killed.load()) errors_before_kill.push_back(status.error_message());
        return;  // the server is gone (or refused): this client's stream ends
      }
    });
  }
  // Kill the server mid-stream, once enough reports were acknowledged.
  const auto start = Clock::now();
  while (secondsSince(start) < 60.0 * kSlowdown) {
    {
      std::lock_guard lock(mutex);
      if (acknowledged.size() >= kAcknowledgedBeforeKill || !errors_before_kill.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  killed = true;
  const double streamed = secondsSince(start);
  const int status = server.signalAndWait(SIGKILL);
  for (std::thread& t : clients) t.join();
  std::cout << "SIGKILL after " << acknowledged.size() << " acknowledged reports in " << streamed << " s ("
            << attempts.load() << " sent)\n";
  ASSERT_TRUE(errors_before_kill.empty()) << errors_before_kill.front();
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "wait status " << status;
  ASSERT_GE(acknowledged.size(), kAcknowledgedBeforeKill);
  // The kill came while reports were still being sent: some call of the stream failed on it.
  EXPECT_GT(attempts.load(), static_cast<int>(acknowledged.size()));

  // Every acknowledged id is on disk; at most the calls in flight at the kill were stored unacknowledged.
  const std::set<std::int64_t> ids = storedIds(store);
  std::cout << ids.size() << " entries in the store file\n";
  for (const std::int64_t id : acknowledged) {
    EXPECT_EQ(ids.count(id), 1u) << "acknowledged experience " << id << " lost";
  }
  const std::set<std::int64_t> unique(acknowledged.begin(), acknowledged.end());
  EXPECT_EQ(unique.size(), acknowledged.size()) << "an id was acknowledged twice";
  EXPECT_GE(ids.size(), acknowledged.size());
  EXPECT_LE(ids.size(), acknowledged.size() + kClients);

  // A server restarted on the file serves every entry and numbers new ones after them.
  ServeProcess restarted(store);
  const auto again =
      v1::PlanningService::NewStub(grpc::CreateChannel(restarted.address(), grpc::InsecureChannelCredentials()));
  v1::StatsResponse stats;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    const grpc::Status s = again->Stats(&context, v1::StatsRequest(), &stats);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_EQ(stats.store_entries(), static_cast<std::int64_t>(ids.size()));
  EXPECT_EQ(stats.store_by_planner().at("grasp"), static_cast<std::int64_t>(ids.size()));
  v1::ReportOutcomeResponse next;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    const grpc::Status s = again->ReportOutcome(&context, report(9, 0), &next);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_GT(next.experience_id(), *ids.rbegin());
  // SIGTERM: a clean shutdown.
  const auto stopping = Clock::now();
  const int clean = restarted.signalAndWait(SIGTERM);
  const double stop_seconds = secondsSince(stopping);
  std::cout << "SIGTERM: stopped after " << stop_seconds << " s\n";
  // Promptly, although this test's client is still connected (idle): it does not hold the
  // shutdown for the server's grace period.
  EXPECT_LT(stop_seconds, 2.0 * kSlowdown);
  EXPECT_TRUE(WIFEXITED(clean) && WEXITSTATUS(clean) == 0) << "wait status " << clean;
  EXPECT_NE(restarted.rest().find("stopped"), std::string::npos);
  EXPECT_EQ(storedIds(store).size(), ids.size() + 1);
}

}  // namespace
}  // namespace decant
