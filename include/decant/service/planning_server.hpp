#pragma once
// The gRPC server of `decant serve`: the PlanningService of proto/decant/v1/planning.proto over
// a PlanningEngine, bound to the configured address (loopback by default), with TLS and a bearer
// token when configured, the request size limit, and the client's deadline and cancellation
// passed on to the planners.

#include "decant/learners/experience_store.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_engine.hpp"
#include "decant/service/service_config.hpp"

#include <memory>
#include <string>

namespace decant {

/// A running planning server.
/// Process-wide memory policy for a process whose job is serving (`decant serve`, `bench hostile`):
/// limits glibc's malloc arenas to kServerMallocArenas unless MALLOC_ARENA_MAX is set. gRPC's
/// synchronous server runs each call on a thread of a pool that grows and shrinks with the load,
/// and glibc gives threads arenas of their own (up to 8 per core) that it seldom returns: 32
/// hostile clients for 60 s grew the resident set by 11.6 MB with the default arenas and by 3.8 MB
/// with two (the heap itself did not grow). A library embedding the service is left alone.
void applyServerMemoryPolicy();

/// Arenas of a serving process (applyServerMemoryPolicy).
constexpr int kServerMallocArenas = 2;

class PlanningServer {
public:
  /// Loads the models, opens the store (config.store_path) and starts serving; throws Error when
  /// the address cannot be bound, the TLS files cannot be read, or a model or the store is bad.
  /// `simulator` answers SimulatePour (null: UNIMPLEMENTED).
  explicit PlanningServer(const ServiceConfig& config, std::shared_ptr<PourSimulator> simulator = nullptr);
  /// A server over an existing catalog and store (tests, benchmarks); the store may be null.
  PlanningServer(const ServiceConfig& config, std::shared_ptr<const ModelCatalog> catalog,
                 std::shared_ptr<ExperienceStore> store, std::shared_ptr<PourSimulator> simulator = nullptr);
  /// Shuts down (see shutdown()).
  ~PlanningServer();
  PlanningServer(const PlanningServer&) = delete;
  PlanningServer& operator=(const PlanningServer&) = delete;

  /// The port bound (the chosen one when the address asked for port 0).
  int port() const;
  /// "host:port" as bound, for clients.
  std::string address() const;
  /// The engine behind the server.
  PlanningEngine& engine();
  /// Stops accepting calls, cancels running ones (each stops at its next evaluation) and waits
  /// for them; idempotent.
  void shutdown();
  /// Blocks until shutdown() is called from another thread (or a signal handler's thread).
  void wait();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
