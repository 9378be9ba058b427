// The planning service's engine (issue 7 §1). Every plan call: decode (InvalidArgument -> gRPC
// INVALID_ARGUMENT with the field's path), wait for a planning slot in arrival order, borrow a
// workspace for the robot, plan with the request's seed and budget under the client's deadline
// and cancellation, encode. Nothing a client sends reaches a planner unchecked; anything a
// planner throws is caught here and answered as a status, so no request can take the server down.
// SimulatePour goes the same way up to the workspace, then to the engine's PourSimulator.

#include "decant/service/planning_engine.hpp"

#include "admission_queue.hpp"
#include "call_stats.hpp"
#include "context_pool.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/outcome.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/regrasp_planner.hpp"
#include "decant/planners/spreading_planner.hpp"
#include "decant/service/client_text.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/service/response_encoder.hpp"

#include <algorithm>
#include <exception>
#include <thread>

namespace decant {

namespace {

using Clock = std::chrono::steady_clock;
using service_detail::AdmissionQueue;
using service_detail::CallStats;
using service_detail::ContextPool;

/// The version the Health call reports.
constexpr const char* kVersion = "0.1.0";

/// Which deadline a planning deadline is: the query's own (its budget or the server's default) or
/// the share of the client's gRPC deadline.
enum class DeadlineBound { Query, Client };

/// A request the decoder refused: carried out of the call's body as its status. Only these become
/// INVALID_ARGUMENT; an InvalidArgument from anywhere else (a planner refusing what the decoder
/// let through) is a decoder bug and answered INTERNAL, so that no refusal names a field that is
/// not the request's.
struct Refusal {
  std::string message;  ///< "argument 'FIELD.PATH': REASON".
};

/// `decode()`'s query, or a Refusal for what it refused.
template <class Decode>
auto decoded(Decode&& decode) {
  try {
    return decode();
  } catch (const InvalidArgument& e) {
    throw Refusal{e.what()};
  }
}

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

struct PlanningEngine::Impl {
  Impl(std::shared_ptr<const ModelCatalog> c, std::shared_ptr<ExperienceStore> s, ServiceLimits l, int workers,
       std::shared_ptr<PourSimulator> sim)
      : catalog(std::move(c)), store(std::move(s)), simulator(std::move(sim)), limits(l), decoder(*catalog, limits),
        queue(workers) {}

  std::shared_ptr<const ModelCatalog> catalog;
  std::shared_ptr<ExperienceStore> store;
  std::shared_ptr<PourSimulator> simulator;
  ServiceLimits limits;
  RequestDecoder decoder;
  AdmissionQueue queue;
  ContextPool contexts;
  CallStats stats;
  std::atomic<long> in_flight{0};
  Clock::time_point started = Clock::now();

  /// Runs a call's body, turning every exception into a status and recording the call.
  template <class Body>
  grpc::Status call(const char* method, Body&& body) {
    const Stopwatch watch;
    in_flight.fetch_add(1);
    grpc::Status status;
    try {
      status = body();
    } catch (const Refusal& e) {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, e.message);
    } catch (const InvalidArgument& e) {
      status = grpc::Status(grpc::StatusCode::INTERNAL,
                            std::string(method) + ": a planner refused a request the decoder accepted: " + e.what());
    } catch (const Error& e) {
      status = grpc::Status(grpc::StatusCode::INTERNAL, e.what());
    } catch (const std::bad_alloc&) {
      status = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "out of memory");
    } catch (const std::exception& e) {
      status = grpc::Status(grpc::StatusCode::INTERNAL, e.what());
    } catch (...) {
      status = grpc::Status(grpc::StatusCode::INTERNAL, std::string(method) + ": an exception of unknown type");
    }
    in_flight.fetch_sub(1);
    stats.record(method, 1e3 * watch.seconds(), !status.ok());
    if (status.error_message().size() > kMaxStatusMessageBytes)
      status = grpc::Status(status.error_code(), boundedMessage(status.error_message()));
    // Never an empty message: the server tells gRPC's own parse failures (INTERNAL, empty) by it.
    if (!status.ok() && status.error_message().empty())
      status = grpc::Status(status.error_code(), std::string(method) + ": failed without a message");
    return status;
  }

  /// The planning deadline: the request's budget (or the default), and at most kDeadlinePlanningShare
  /// of the time left before the client's deadline; `bound` says which of the two it is.
  Clock::time_point planningDeadline(const QueryOptions& options, const CallControl& control,
                                     DeadlineBound& bound) const {
    const Clock::time_point now = Clock::now();
    Clock::time_point deadline = now + seconds(options.deadline_seconds.value_or(limits.default_deadline_seconds));
    bound = DeadlineBound::Query;
    if (control.deadline) {
      const auto left = std::max(Clock::duration::zero(), *control.deadline - now);
      const Clock::time_point share = now + std::chrono::duration_cast<Clock::duration>(left * kDeadlinePlanningShare);
      if (share < deadline) deadline = share, bound = DeadlineBound::Client;
    }
    return deadline;
  }

  /// Waits for a planning slot until `deadline`; the status says why none came: CANCELLED,
  /// DEADLINE_EXCEEDED when the client's own gRPC deadline is what passed, else UNAVAILABLE (the
  /// request's budget, or the server's default deadline, ran out in the queue: retry later).
  grpc::Status admit(AdmissionQueue::Slot& slot, Clock::time_point deadline, DeadlineBound bound,
                     const CallControl& control) {
    slot = queue.acquire(deadline, control.cancel);
    if (slot) return grpc::Status::OK;
    if (control.cancel != nullptr && control.cancel->load())
      return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled while waiting for a planning slot");
    const std::string queue_state =
        " (" + std::to_string(queue.slots()) + " slots busy, " + std::to_string(queue.waiting()) + " waiting)";
    if (bound == DeadlineBound::Client)
      return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                          "the call's deadline passed while it waited for a planning slot" + queue_state);
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        "no planning slot came free before the query's deadline" + queue_state +
                            "; retry later, or with a longer budget.deadline_seconds");
  }

  /// The termination of a plan started now: the deadline, the client's cancellation, and the
  /// server's evaluation limit on everything the run evaluates.
  Termination termination(Clock::time_point deadline, const CallControl& control) const {
    Termination t;
    t.deadline = deadline;
    t.cancel = control.cancel;
    t.max_evaluations = limits.max_evaluations;
    return t;
  }

  /// The common course of an optimizing plan call, whichever the planner: decode, the request's
  /// evaluation budget into its stack constants, seed, store and polish into its stack request,
  /// a planning slot until the deadline, the robot's workspace, then `encode(plan, query)`.
  template <class PlannerType, class Decode, class Encode>
  grpc::Status plan(const char* method, const CallControl& control, Decode&& decode, Encode&& encode) {
    return call(method, [&] {
      auto query = decoded(decode);
      auto& request = query.request;
      const QueryOptions& options = query.options;
      if (options.max_evaluations) request.parameters.stack.max_evaluations = *options.max_evaluations;
      request.stack.seed = options.seed;
      request.stack.use_store = options.use_store && store != nullptr;
      request.stack.polish = options.polish;
      request.store = options.use_store ? store.get() : nullptr;
      DeadlineBound bound;
      const Clock::time_point deadline = planningDeadline(options, control, bound);
      AdmissionQueue::Slot slot;
      if (grpc::Status s = admit(slot, deadline, bound, control); !s.ok()) return s;
      auto context = contexts.borrow(request.situation.robot, query.model);
      encode(PlannerType(*context).solve(request, termination(deadline, control)), query);
      return grpc::Status::OK;
    });
  }
};

PlanningEngine::PlanningEngine(std::shared_ptr<const ModelCatalog> catalog, std::shared_ptr<ExperienceStore> store,
                               ServiceLimits limits, int worker_threads, std::shared_ptr<PourSimulator> simulator) {
  require(catalog != nullptr, "catalog", "must not be null");
  if (worker_threads <= 0) worker_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  impl_ = std::make_unique<Impl>(std::move(catalog), std::move(store), limits, worker_threads, std::move(simulator));
}

PlanningEngine::~PlanningEngine() = default;

grpc::Status PlanningEngine::planGrasp(const v1::PlanGraspRequest& request, v1::PlanGraspResponse* response,
                                       const CallControl& control) {
  return impl_->plan<GraspPlanner>(
      "PlanGrasp", control, [&] { return impl_->decoder.grasp(request); },
      [&](const GraspPlan& plan, const GraspQuery& query) { encodeGraspPlan(plan, *query.model, response); });
}

grpc::Status PlanningEngine::planPourLocation(const v1::PlanPourLocationRequest& request,
                                              v1::PlanPourLocationResponse* response, const CallControl& control) {
  return impl_->plan<PourPlanner>(
      "PlanPourLocation", control, [&] { return impl_->decoder.pour(request); },
      [&](const PourPlan& plan, const PourQuery& query) { encodePourPlan(plan, *query.model, response); });
}

grpc::Status PlanningEngine::planPath(const v1::PlanPathRequest& request, v1::PlanPathResponse* response,
                                      const CallControl& control) {
  return impl_->plan<PathPlanner>(
      "PlanPath", control, [&] { return impl_->decoder.path(request); },
      [&](const PathPlan& plan, const PathQuery& query) { encodePathPlan(plan, *query.model, response); });
}

grpc::Status PlanningEngine::planRegrasp(const v1::PlanRegraspRequest& request, v1::PlanRegraspResponse* response,
                                         const CallControl& control) {
  return impl_->plan<RegraspPlanner>(
      "PlanRegrasp", control, [&] { return impl_->decoder.regrasp(request); },
      [&](const RegraspPlan& plan, const RegraspQuery&) { encodeRegraspPlan(plan, response); });
}

grpc::Status PlanningEngine::planSpreading(const v1::PlanSpreadingRequest& request,
                                           v1::PlanSpreadingResponse* response, const CallControl& control) {
  return impl_->call("PlanSpreading", [&] {
    const SpreadingQuery query = decoded([&] { return impl_->decoder.spreading(request); });
    // Geometry, not optimization, but fine parameters make it seconds of work: it takes a
    // planning slot like the other planners and stops at the same deadline or cancellation.
    DeadlineBound bound;
    const Clock::time_point deadline = impl_->planningDeadline(query.options, control, bound);
    AdmissionQueue::Slot slot;
    if (grpc::Status s = impl_->admit(slot, deadline, bound, control); !s.ok()) return s;
    encodeSpreadingPlan(SpreadingPlanner().solve(query.request, impl_->termination(deadline, control)), response);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::reportOutcome(const v1::ReportOutcomeRequest& request,
                                           v1::ReportOutcomeResponse* response, const CallControl&) {
  return impl_->call("ReportOutcome", [&] {
    if (impl_->store == nullptr)
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server runs without an experience store");
    // The decoder has described the problem from the reported situation and checked the
    // parameters against its box: storing needs no workspace, so no planning slot either.
    const OutcomeQuery query = decoded([&] { return impl_->decoder.outcome(request); });
    ExperienceStore& store = *impl_->store;
    const std::int64_t id =
        query.success ? reportSuccess(store, query.description, query.parameters, query.score, query.robot)
                      : reportFailure(store, query.description, query.parameters, query.stage, query.reason,
                                      query.robot);
    response->set_experience_id(id);
    response->set_poison(!query.success);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::listContainers(const v1::ListContainersRequest&, v1::ListContainersResponse* response) {
  return impl_->call("ListContainers", [&] {
    const ModelCatalog& catalog = *impl_->catalog;
    for (const std::string& name : catalog.containerNames()) {
      const ContainerModel& c = catalog.container(name, "name");
      v1::ContainerInfo* info = response->add_containers();
      info->set_name(c.name);
      info->set_role(c.role == ContainerRole::Source ? "source" : "receiver");
      info->set_graspable(c.graspable.has_value());
      if (c.graspable) info->set_grasp_width(c.graspable->width);
      info->set_height(c.bounding_box.isEmpty() ? 0.0 : c.bounding_box.sizes().z());
      info->set_mouth_points(static_cast<int>(c.mouth.size()));
      info->set_empty_mass(c.empty_mass);
    }
    for (const std::string& name : catalog.materialNames()) response->add_materials(name);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::listRobots(const v1::ListRobotsRequest&, v1::ListRobotsResponse* response) {
  return impl_->call("ListRobots", [&] {
    const ModelCatalog& catalog = *impl_->catalog;
    for (const std::string& name : catalog.robotNames()) {
      const auto model = catalog.robot(name, "name");
      const RobotModel& robot = model->robot();
      v1::RobotInfo* info = response->add_robots();
      info->set_name(name);
      for (const std::string& joint : model->jointNames()) info->add_joint_names(joint);
      for (int i = 0; i < model->dof(); ++i) {
        info->add_lower_limits(model->lowerLimits()[i]);
        info->add_upper_limits(model->upperLimits()[i]);
      }
      info->set_base_link(robot.links[static_cast<std::size_t>(model->baseLink())].name);
      info->set_tool_link(robot.links[static_cast<std::size_t>(model->tipLink())].name);
      if (robot.gripper) {
        info->set_gripper_min_opening(robot.gripper->min_opening);
        info->set_gripper_max_opening(robot.gripper->max_opening);
      }
    }
    for (const std::string& scene : catalog.sceneNames()) response->add_scenes(scene);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::simulatePour(const v1::SimulatePourRequest& request, const PourEventSink& emit,
                                          const CallControl& control) {
  return impl_->call("SimulatePour", [&] {
    if (impl_->simulator == nullptr)
      return grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "this server runs without a pour simulator");
    const PourSimulationQuery query = decoded([&] { return impl_->decoder.simulation(request); });
    // The whole procedure may plan for a while: it waits for a slot as long as the client allows.
    const Clock::time_point deadline =
        control.deadline ? *control.deadline : Clock::now() + seconds(impl_->limits.max_deadline_seconds);
    const DeadlineBound bound = control.deadline ? DeadlineBound::Client : DeadlineBound::Query;
    AdmissionQueue::Slot slot;
    if (grpc::Status s = impl_->admit(slot, deadline, bound, control); !s.ok()) return s;
    auto context = impl_->contexts.borrow(query.situation.situation.robot, query.situation.model);
    ExperienceStore* store = query.use_store ? impl_->store.get() : nullptr;
    // The procedure runs within the client's deadline, or the server's longest one: its planner
    // queries and motions stop there, and the result says so.
    CallControl bounded = control;
    bounded.deadline = deadline;
    return impl_->simulator->simulate(query, *context, store, bounded, emit);
  });
}

grpc::Status PlanningEngine::health(const v1::HealthRequest&, v1::HealthResponse* response) {
  // Counted like every other call, so that Stats accounts for all traffic (and for refused probes).
  return impl_->call("Health", [&] {
    response->set_status("SERVING");
    response->set_version(kVersion);
    response->set_uptime_seconds(std::chrono::duration<double>(Clock::now() - impl_->started).count());
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::stats(const v1::StatsRequest&, v1::StatsResponse* response) {
  return impl_->call("Stats", [&] {
    impl_->stats.write(response);
    response->set_in_flight(impl_->in_flight.load() - 1);  // this call excluded
    response->set_uptime_seconds(std::chrono::duration<double>(Clock::now() - impl_->started).count());
    response->set_worker_threads(impl_->queue.slots());
    if (impl_->store != nullptr) {
      response->set_store_entries(static_cast<std::int64_t>(impl_->store->count()));
      for (const char* planner : {"grasp", "pour", "path", "regrasp"})
        (*response->mutable_store_by_planner())[planner] = static_cast<std::int64_t>(impl_->store->count(planner));
    }
    return grpc::Status::OK;
  });
}

void PlanningEngine::recordRejected(const char* method, double milliseconds) {
  impl_->stats.record(method, milliseconds, true);
}

int PlanningEngine::workerThreads() const { return impl_->queue.slots(); }

const ServiceLimits& PlanningEngine::limits() const { return impl_->limits; }

}  // namespace decant
