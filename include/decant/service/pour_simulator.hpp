#pragma once
// What the planning engine asks of a pour simulator, so that the service itself never links a
// simulator (an executive that embeds the engine needs none): SimulatePour is decoded and admitted
// by the engine, which lends the simulator a planner workspace and the store; the simulator runs
// the whole pouring procedure and emits its events. decant::sim_service provides the kinematic
// simulator's implementation (decant/sim_service/kinematic_pour_simulator.hpp), which `decant
// serve` plugs in; an engine without one answers SimulatePour with UNIMPLEMENTED.

#include "decant/learners/experience_store.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/v1/planning.pb.h"

#include <grpcpp/support/status.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>

namespace decant {

/// How long a call may run, and whether its client has gone.
struct CallControl {
  std::optional<std::chrono::steady_clock::time_point> deadline; ///< The client's deadline, when it set one.
  const std::atomic<bool>* cancel = nullptr;                     ///< Raised when the client cancelled.
};

/// Receives each event of a simulated pour; returns false when the client has gone (the run then stops).
using PourEventSink = std::function<bool(const v1::SimulatePourEvent&)>;

/// Runs SimulatePour's procedure in some simulator.
class PourSimulator {
public:
  virtual ~PourSimulator() = default;
  /// Runs the pouring procedure for `query` with the borrowed workspace `context` (its robot's)
  /// and `store` (null: none), emitting every state visit as it ends and finally the result;
  /// returns the call's status (CANCELLED when the client cancelled or stopped reading). The
  /// engine always sets control.deadline (the client's, else now plus limits.max_deadline_seconds):
  /// the procedure's planner queries and motions stop there, and the result reports the failure.
  virtual grpc::Status simulate(const PourSimulationQuery& query, PlannerContext& context, ExperienceStore* store,
                                const CallControl& control, const PourEventSink& emit) = 0;
};

}  // namespace decant
