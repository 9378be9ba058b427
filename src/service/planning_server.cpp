// The gRPC server (issue 7 §1). The synchronous gRPC API gives each call its own thread; planning
// concurrency is bounded by the engine's slots, not by gRPC's thread pool (which would refuse calls
// with RESOURCE_EXHAUSTED instead of queueing them). A watcher thread turns client cancellation and
// passed deadlines (ServerContext::IsCancelled) into the atomic flags the optimizers poll, so a
// cancelled query stops at its next evaluation.

#include "decant/service/planning_server.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <grpcpp/grpcpp.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/support/server_interceptor.h>

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <list>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

namespace decant {

void applyServerMemoryPolicy() {
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) mallopt(M_ARENA_MAX, kServerMallocArenas);
}

namespace {

using Clock = std::chrono::steady_clock;

/// How often the watcher looks at the running calls.
constexpr std::chrono::milliseconds kWatchPeriod{2};
/// How long shutdown() waits for the running calls, cancelled, to be answered.
constexpr std::chrono::seconds kShutdownGrace{5};
/// gRPC's own grace once no handler runs: enough to write the last answers. An idle client that
/// has not read the GOAWAY yet (its channel polls only while it has calls) would otherwise hold a
/// graceful gRPC shutdown until the deadline.
constexpr std::chrono::milliseconds kFlushGrace{250};

std::string readFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read the " + std::string(what) + " '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Raises a call's cancel flag once its client cancels, its deadline passes or the server stops.
class CancellationWatcher {
public:
  struct Entry {
    grpc::ServerContext* context;
    std::atomic<bool> cancel{false};
  };

  /// A registration for the duration of one call.
  class Registration {
  public:
    Registration(CancellationWatcher& watcher, grpc::ServerContext* context) : watcher_(watcher) {
      std::lock_guard lock(watcher_.mutex_);
      entry_ = watcher_.entries_.emplace(watcher_.entries_.end());
      entry_->context = context;
      if (watcher_.stopping_) entry_->cancel = true;
    }
    ~Registration() {
      std::lock_guard lock(watcher_.mutex_);
      watcher_.entries_.erase(entry_);
    }
    Registration(const Registration&) = delete;
    Registration& operator=(const Registration&) = delete;
    /// The call's flag.
    const std::atomic<bool>* flag() const { return &entry_->cancel; }

  private:
    CancellationWatcher& watcher_;
    std::list<Entry>::iterator entry_;
  };

  CancellationWatcher() : thread_([this] { loop(); }) {}
  ~CancellationWatcher() {
    {
      std::lock_guard lock(mutex_);
      finished_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  /// Cancels every running call and every call that registers from now on.
  void cancelAll() {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (Entry& e : entries_) e.cancel = true;
  }

private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (!finished_) {
      for (Entry& e : entries_)
        if (!e.cancel.load(std::memory_order_relaxed) && e.context->IsCancelled()) e.cancel = true;
      wake_.wait_for(lock, kWatchPeriod);
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::list<Entry> entries_;
  bool stopping_ = false;
  bool finished_ = false;
  std::thread thread_;
};

/// The call's deadline on the steady clock, when the client set one.
std::optional<Clock::time_point> deadlineOf(const grpc::ServerContext& context) {
  const auto deadline = context.deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return std::nullopt;
  const auto left = deadline - std::chrono::system_clock::now();
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

/// Constant-time comparison, so the token cannot be guessed byte by byte from response times.
bool sameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  return difference == 0;
}

/// Turns gRPC's own refusal of bytes that do not parse as the call's request message (INTERNAL with
/// an empty message, or "No payload" for a call without one: gRPC answers before any handler runs)
/// into INVALID_ARGUMENT naming the request. The engine never answers INTERNAL with either message.
class ParseFailureInterceptor final : public grpc::experimental::Interceptor {
public:
  explicit ParseFailureInterceptor(grpc::experimental::ServerRpcInfo* info) : method_(info->method()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      if (status.error_code() == grpc::StatusCode::INTERNAL &&
          (status.error_message().empty() || status.error_message() == "No payload"))
        methods->ModifySendStatus(grpc::Status(
            grpc::StatusCode::INVALID_ARGUMENT,
            "argument 'request': is not a valid request message of " + method_ + " (protobuf parsing failed)"));
    }
    methods->Proceed();
  }

private:
  std::string method_;
};

/// Creates a ParseFailureInterceptor for every call.
class ParseFailureInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
public:
  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override {
    return new ParseFailureInterceptor(info);
  }
};

/// The PlanningService over the engine.
class Service final : public v1::PlanningService::Service {
public:
  Service(PlanningEngine& engine, CancellationWatcher& watcher, std::string token)
      : engine_(engine), watcher_(watcher), token_(std::move(token)) {}

  grpc::Status PlanGrasp(grpc::ServerContext* c, const v1::PlanGraspRequest* q, v1::PlanGraspResponse* r) override {
    return serve(c, "PlanGrasp", [&](const CallControl& k) { return engine_.planGrasp(*q, r, k); });
  }
  grpc::Status PlanPourLocation(grpc::ServerContext* c, const v1::PlanPourLocationRequest* q,
                                v1::PlanPourLocationResponse* r) override {
    return serve(c, "PlanPourLocation", [&](const CallControl& k) { return engine_.planPourLocation(*q, r, k); });
  }
  grpc::Status PlanPath(grpc::ServerContext* c, const v1::PlanPathRequest* q, v1::PlanPathResponse* r) override {
    return serve(c, "PlanPath", [&](const CallControl& k) { return engine_.planPath(*q, r, k); });
  }
  grpc::Status PlanRegrasp(grpc::ServerContext* c, const v1::PlanRegraspRequest* q,
                           v1::PlanRegraspResponse* r) override {
    return serve(c, "PlanRegrasp", [&](const CallControl& k) { return engine_.planRegrasp(*q, r, k); });
  }
  grpc::Status PlanSpreading(grpc::ServerContext* c, const v1::PlanSpreadingRequest* q,
                             v1::PlanSpreadingResponse* r) override {
    return serve(c, "PlanSpreading", [&](const CallControl& k) { return engine_.planSpreading(*q, r, k); });
  }
  grpc::Status ReportOutcome(grpc::ServerContext* c, const v1::ReportOutcomeRequest* q,
                             v1::ReportOutcomeResponse* r) override {
    return serve(c, "ReportOutcome", [&](const CallControl& k) { return engine_.reportOutcome(*q, r, k); });
  }
  grpc::Status ListContainers(grpc::ServerContext* c, const v1::ListContainersRequest* q,
                              v1::ListContainersResponse* r) override {
    return serve(c, "ListContainers", [&](const CallControl&) { return engine_.listContainers(*q, r); });
  }
  grpc::Status ListRobots(grpc::ServerContext* c, const v1::ListRobotsRequest* q, v1::ListRobotsResponse* r) override {
    return serve(c, "ListRobots", [&](const CallControl&) { return engine_.listRobots(*q, r); });
  }
  grpc::Status SimulatePour(grpc::ServerContext* c, const v1::SimulatePourRequest* q,
                            grpc::ServerWriter<v1::SimulatePourEvent>* writer) override {
    return serve(c, "SimulatePour", [&](const CallControl& k) {
      return engine_.simulatePour(*q, [&](const v1::SimulatePourEvent& e) { return writer->Write(e); }, k);
    });
  }
  grpc::Status Health(grpc::ServerContext* c, const v1::HealthRequest* q, v1::HealthResponse* r) override {
    return serve(c, "Health", [&](const CallControl&) { return engine_.health(*q, r); });
  }
  grpc::Status Stats(grpc::ServerContext* c, const v1::StatsRequest* q, v1::StatsResponse* r) override {
    return serve(c, "Stats", [&](const CallControl&) { return engine_.stats(*q, r); });
  }

  /// Handlers running now.
  int active() const { return active_.load(); }

private:
  /// Counts a handler for its duration.
  struct Active {
    explicit Active(std::atomic<int>& n) : count(n) { ++count; }
    ~Active() { --count; }
    std::atomic<int>& count;
  };

  template <class Call>
  grpc::Status serve(grpc::ServerContext* context, const char* method, Call&& call) {
    const Active counted(active_);
    if (!token_.empty() && !authorized(*context)) {
      engine_.recordRejected(method, 0.0);
      return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "missing or wrong bearer token (metadata 'authorization')");
    }
    CancellationWatcher::Registration registration(watcher_, context);
    CallControl control;
    control.deadline = deadlineOf(*context);
    control.cancel = registration.flag();
    return call(control);
  }

  bool authorized(const grpc::ServerContext& context) const {
    const auto& metadata = context.client_metadata();
    const auto found = metadata.find("authorization");
    if (found == metadata.end()) return false;
    return sameSecret(std::string(found->second.data(), found->second.size()), "Bearer " + token_);
  }

  PlanningEngine& engine_;
  CancellationWatcher& watcher_;
  std::string token_;
  std::atomic<int> active_{0};
};

}  // namespace

struct PlanningServer::Impl {
  std::shared_ptr<const ModelCatalog> catalog;
  std::shared_ptr<ExperienceStore> store;
  std::unique_ptr<PlanningEngine> engine;
  std::unique_ptr<CancellationWatcher> watcher;
  std::unique_ptr<Service> service;
  std::unique_ptr<grpc::Server> server;
  std::string host;
  int port = 0;
  std::mutex mutex;
  bool shut_down = false;
};

namespace {

std::shared_ptr<ExperienceStore> openStore(const std::string& path) {
  return std::make_shared<SqliteExperienceStore>(path);
}

}  // namespace

PlanningServer::PlanningServer(const ServiceConfig& config, std::shared_ptr<PourSimulator> simulator)
    : PlanningServer(config, std::make_shared<const ModelCatalog>(config.model_dir), openStore(config.store_path),
                     std::move(simulator)) {}

PlanningServer::PlanningServer(const ServiceConfig& config, std::shared_ptr<const ModelCatalog> catalog,
                               std::shared_ptr<ExperienceStore> store, std::shared_ptr<PourSimulator> simulator)
    : impl_(std::make_unique<Impl>()) {
  requireValidServiceConfig(config);
  require(catalog != nullptr, "catalog", "must not be null");
  Impl& s = *impl_;
  s.catalog = std::move(catalog);
  s.store = std::move(store);
  s.engine = std::make_unique<PlanningEngine>(s.catalog, s.store, config.limits, config.worker_threads,
                                              std::move(simulator));
  s.watcher = std::make_unique<CancellationWatcher>();
  s.service = std::make_unique<Service>(*s.engine, *s.watcher, config.bearer_token);

  std::shared_ptr<grpc::ServerCredentials> credentials;
  if (!config.tls_certificate_file.empty()) {
    grpc::SslServerCredentialsOptions tls;
    tls.pem_key_cert_pairs.push_back({readFile(config.tls_key_file, "TLS key file"),
                                      readFile(config.tls_certificate_file, "TLS certificate file")});
    credentials = grpc::SslServerCredentials(tls);
  } else {
    credentials = grpc::InsecureServerCredentials();
  }
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.listen_address, credentials, &s.port);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config.limits.max_request_bytes));
  builder.RegisterService(s.service.get());
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<ParseFailureInterceptorFactory>());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  s.server = builder.BuildAndStart();
  if (!s.server || s.port == 0)
    throw Error("cannot listen on '" + config.listen_address + "' (address in use or not local?)");
  s.host = config.listen_address.substr(0, config.listen_address.rfind(':'));
}

PlanningServer::~PlanningServer() { shutdown(); }

int PlanningServer::port() const { return impl_->port; }

std::string PlanningServer::address() const { return impl_->host + ":" + std::to_string(impl_->port); }

PlanningEngine& PlanningServer::engine() { return *impl_->engine; }

void PlanningServer::shutdown() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->shut_down) return;
  impl_->shut_down = true;
  impl_->watcher->cancelAll();
  // Running calls see their flags and stop at their next evaluation (calls arriving now are
  // cancelled as they register); wait for them to be answered, then stop gRPC, which cancels what
  // is left after the flush grace and closes idle connections.
  const auto until = Clock::now() + kShutdownGrace;
  while (impl_->service->active() > 0 && Clock::now() < until) std::this_thread::sleep_for(kWatchPeriod);
  impl_->server->Shutdown(std::chrono::system_clock::now() + kFlushGrace);
}

void PlanningServer::wait() { impl_->server->Wait(); }

}  // namespace decant
