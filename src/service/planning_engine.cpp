// The planning service's engine (issue 7 §1). Every call: decode (InvalidArgument -> gRPC
// INVALID_ARGUMENT with the field's path), wait for a planning slot in arrival order, borrow a
// workspace for the robot, plan with the request's seed and budget under the client's deadline
// and cancellation, encode. Nothing a client sends reaches a planner unchecked; anything a
// planner throws is caught here and answered as a status, so no request can take the server down.

#include "decant/service/planning_engine.hpp"

#include "admission_queue.hpp"
#include "call_stats.hpp"
#include "context_pool.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/learners/skill_selection.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/outcome.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/regrasp_planner.hpp"
#include "decant/planners/spreading_planner.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/service/response_encoder.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/skills/forwarding_robot.hpp"
#include "decant/skills/pouring_procedure.hpp"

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

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// The simulated robot as the procedure sees it over the service: motions are refused once the
/// client has gone or the simulated-time limit is reached, so that the procedure ends promptly.
class GuardedRobot : public ForwardingRobot {
public:
  GuardedRobot(RobotInterface& robot, const std::atomic<bool>* cancel, const bool* client_gone, double time_limit)
      : ForwardingRobot(robot), cancel_(cancel), client_gone_(client_gone), time_limit_(time_limit) {}

  MotionResult wait(double s) override { return stopped() ? refused() : ForwardingRobot::wait(s); }
  MotionResult executeTrajectory(const JointTrajectory& t) override {
    return stopped() ? refused() : ForwardingRobot::executeTrajectory(t);
  }
  MotionResult moveGripper(double opening) override {
    return stopped() ? refused() : ForwardingRobot::moveGripper(opening);
  }
  MotionResult gripWithForce(double force) override {
    return stopped() ? refused() : ForwardingRobot::gripWithForce(force);
  }

  /// Why motions are refused ("" while they are not).
  std::string stopReason() const {
    if (cancel_ != nullptr && cancel_->load()) return "cancelled by the client";
    if (*client_gone_) return "the client stopped reading the stream";
    if (time() >= time_limit_) return "the simulated-time limit was reached";
    return {};
  }

private:
  bool stopped() const { return !stopReason().empty(); }
  MotionResult refused() const {
    MotionResult r;
    r.ok = false;
    r.reason = stopReason();
    return r;
  }

  const std::atomic<bool>* cancel_;
  const bool* client_gone_;
  double time_limit_;
};

}  // namespace

struct PlanningEngine::Impl {
  Impl(std::shared_ptr<const ModelCatalog> c, std::shared_ptr<ExperienceStore> s, ServiceLimits l, int workers)
      : catalog(std::move(c)), store(std::move(s)), limits(l), decoder(*catalog, limits), queue(workers) {}

  std::shared_ptr<const ModelCatalog> catalog;
  std::shared_ptr<ExperienceStore> store;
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
    } catch (const InvalidArgument& e) {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, e.what());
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
    return status;
  }

  /// The planning deadline: the request's budget (or the default), and at most kDeadlinePlanningShare
  /// of the time left before the client's deadline.
  Clock::time_point planningDeadline(const QueryOptions& options, const CallControl& control) const {
    const Clock::time_point now = Clock::now();
    Clock::time_point deadline = now + seconds(options.deadline_seconds.value_or(limits.default_deadline_seconds));
    if (control.deadline) {
      const auto left = std::max(Clock::duration::zero(), *control.deadline - now);
      deadline = std::min(deadline, now + std::chrono::duration_cast<Clock::duration>(left * kDeadlinePlanningShare));
    }
    return deadline;
  }

  /// Waits for a planning slot until `deadline`; the status says why none came.
  grpc::Status admit(AdmissionQueue::Slot& slot, Clock::time_point deadline, const CallControl& control) {
    slot = queue.acquire(deadline, control.cancel);
    if (slot) return grpc::Status::OK;
    if (control.cancel != nullptr && control.cancel->load())
      return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled while waiting for a planning slot");
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                        "the deadline passed while waiting for a planning slot (" + std::to_string(queue.slots()) +
                            " busy, " + std::to_string(queue.waiting()) + " waiting)");
  }

  /// The stack request of a query.
  StackRequest stack(const QueryOptions& options, Clock::time_point deadline, const CallControl& control) const {
    StackRequest r;
    r.seed = options.seed;
    r.use_store = options.use_store && store != nullptr;
    r.polish = options.polish;
    r.deadline = deadline;
    r.cancel = control.cancel;
    return r;
  }

  const ExperienceStore* storeFor(const QueryOptions& options) const {
    return options.use_store ? store.get() : nullptr;
  }

  /// The common course of an optimizing plan query: the request's evaluation budget into
  /// `stack_parameters`, a planning slot until the deadline, the robot's workspace set to the
  /// query's situation, then `run(context, stack request, store or null)`.
  template <class Query, class Run>
  grpc::Status plan(Query& query, StackParameters& stack_parameters, const CallControl& control, Run&& run) {
    if (query.options.max_evaluations) stack_parameters.max_evaluations = *query.options.max_evaluations;
    const Clock::time_point deadline = planningDeadline(query.options, control);
    AdmissionQueue::Slot slot;
    if (grpc::Status s = admit(slot, deadline, control); !s.ok()) return s;
    auto context = contexts.borrow(query.situation.situation.robot, query.situation.model);
    context->setSituation(query.situation.situation);
    run(*context, stack(query.options, deadline, control), storeFor(query.options));
    return grpc::Status::OK;
  }
};

PlanningEngine::PlanningEngine(std::shared_ptr<const ModelCatalog> catalog, std::shared_ptr<ExperienceStore> store,
                               ServiceLimits limits, int worker_threads) {
  require(catalog != nullptr, "catalog", "must not be null");
  if (worker_threads <= 0) worker_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  impl_ = std::make_unique<Impl>(std::move(catalog), std::move(store), limits, worker_threads);
}

PlanningEngine::~PlanningEngine() = default;

grpc::Status PlanningEngine::planGrasp(const v1::PlanGraspRequest& request, v1::PlanGraspResponse* response,
                                       const CallControl& control) {
  return impl_->call("PlanGrasp", [&] {
    GraspQuery query = impl_->decoder.grasp(request);
    return impl_->plan(query, query.parameters.stack, control, [&](PlannerContext& context, const StackRequest& stack,
                                                                   const ExperienceStore* store) {
      GraspRequest r;
      r.parameters = query.parameters;
      r.stack = stack;
      r.store = store;
      encodeGraspPlan(decant::planGrasp(context, r), *query.situation.model, response);
    });
  });
}

grpc::Status PlanningEngine::planPourLocation(const v1::PlanPourLocationRequest& request,
                                              v1::PlanPourLocationResponse* response, const CallControl& control) {
  return impl_->call("PlanPourLocation", [&] {
    PourQuery query = impl_->decoder.pour(request);
    return impl_->plan(query, query.parameters.stack, control, [&](PlannerContext& context, const StackRequest& stack,
                                                                   const ExperienceStore* store) {
      PourRequest r;
      r.parameters = query.parameters;
      r.stack = stack;
      r.store = store;
      encodePourPlan(planPour(context, r), *query.situation.model, response);
    });
  });
}

grpc::Status PlanningEngine::planPath(const v1::PlanPathRequest& request, v1::PlanPathResponse* response,
                                      const CallControl& control) {
  return impl_->call("PlanPath", [&] {
    PathQuery query = impl_->decoder.path(request);
    return impl_->plan(query, query.request.parameters.stack, control,
                       [&](PlannerContext& context, const StackRequest& stack, const ExperienceStore* store) {
                         query.request.stack = stack;
                         query.request.store = store;
                         encodePathPlan(decant::planPath(context, query.request), *query.situation.model, response);
                       });
  });
}

grpc::Status PlanningEngine::planRegrasp(const v1::PlanRegraspRequest& request, v1::PlanRegraspResponse* response,
                                         const CallControl& control) {
  return impl_->call("PlanRegrasp", [&] {
    RegraspQuery query = impl_->decoder.regrasp(request);
    return impl_->plan(query, query.parameters.stack, control, [&](PlannerContext& context, const StackRequest& stack,
                                                                   const ExperienceStore* store) {
      RegraspRequest r;
      r.parameters = query.parameters;
      r.stack = stack;
      r.store = store;
      encodeRegraspPlan(decant::planRegrasp(context, r), response);
    });
  });
}

grpc::Status PlanningEngine::planSpreading(const v1::PlanSpreadingRequest& request,
                                           v1::PlanSpreadingResponse* response, const CallControl& control) {
  return impl_->call("PlanSpreading", [&] {
    const SpreadingQuery query = impl_->decoder.spreading(request);
    // Geometry, not optimization, but fine parameters make it seconds of work: it takes a
    // planning slot like the other planners and stops at the same deadline or cancellation.
    const Clock::time_point deadline = impl_->planningDeadline(query.options, control);
    AdmissionQueue::Slot slot;
    if (grpc::Status s = impl_->admit(slot, deadline, control); !s.ok()) return s;
    const SpreadingLimits limits{deadline, control.cancel};
    std::vector<Vec3> world_points;
    const SpreadingPlan plan =
        query.situation ? decant::planSpreading(query.situation->situation, world_points, query.parameters, limits)
                        : decant::planSpreading(query.polygon, query.parameters, limits);
    encodeSpreadingPlan(plan, world_points, response);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningEngine::reportOutcome(const v1::ReportOutcomeRequest& request,
                                           v1::ReportOutcomeResponse* response, const CallControl& control) {
  return impl_->call("ReportOutcome", [&] {
    if (impl_->store == nullptr)
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server runs without an experience store");
    const OutcomeQuery query = impl_->decoder.outcome(request);
    const Situation& situation = query.situation.situation;
    // The reported situation is evaluated in a workspace: like a plan, the report waits for a slot,
    // so that workspaces stay one per slot and robot however many reports arrive at once.
    const Clock::time_point deadline =
        control.deadline ? *control.deadline : Clock::now() + seconds(impl_->limits.default_deadline_seconds);
    AdmissionQueue::Slot slot;
    if (grpc::Status s = impl_->admit(slot, deadline, control); !s.ok()) return s;
    auto context = impl_->contexts.borrow(situation.robot, query.situation.model);
    context->setSituation(situation);
    // The problem in the reported situation gives the features and situation the entry is stored with.
    std::unique_ptr<PlanningProblem> problem;
    if (query.planner == "grasp") problem = std::make_unique<GraspProblem>(*context);
    else if (query.planner == "pour") problem = std::make_unique<PourProblem>(*context);
    else if (query.planner == "regrasp") problem = std::make_unique<RegraspProblem>(*context);
    else problem = std::make_unique<PathProblem>(*context, query.path->request);
    // Parameters outside the planner's box are no plan it could have made: refused before they
    // reach the store (the bounds depend on the situation, so the decoder cannot check them).
    const Eigen::VectorXd lower = problem->lowerBounds(), upper = problem->upperBounds();
    for (Eigen::Index i = 0; i < query.parameters.size(); ++i)
      if (query.parameters[i] < lower[i] || query.parameters[i] > upper[i])
        throw InvalidArgument("parameters[" + std::to_string(i) + "]",
                              "is " + std::to_string(query.parameters[i]) + ", outside the " + query.planner +
                                  " planner's range [" + std::to_string(lower[i]) + ", " + std::to_string(upper[i]) +
                                  "] in this situation");
    ExperienceStore& store = *impl_->store;
    const std::string& container = situation.source.name;
    std::int64_t id = 0;
    if (query.success) {
      id = reportSuccess(store, *problem, query.parameters, query.score, situation.robot, container);
    } else {
      id = reportFailure(store, *problem, query.parameters, query.stage, query.reason, situation.robot, container);
    }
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

grpc::Status PlanningEngine::simulatePour(const v1::SimulatePourRequest& request,
                                          const std::function<bool(const v1::SimulatePourEvent&)>& emit,
                                          const CallControl& control) {
  return impl_->call("SimulatePour", [&] {
    const PourSimulationQuery query = impl_->decoder.simulation(request);
    const Situation& situation = query.situation.situation;
    // The whole procedure may plan for a while: it waits for a slot as long as the client allows.
    const Clock::time_point deadline =
        control.deadline ? *control.deadline : Clock::now() + seconds(impl_->limits.max_deadline_seconds);
    AdmissionQueue::Slot slot;
    if (grpc::Status s = impl_->admit(slot, deadline, control); !s.ok()) return s;
    auto context = impl_->contexts.borrow(situation.robot, query.situation.model);

    SimulatedRobotOptions options;
    options.seed = query.seed;
    SimulatedRobot simulator(query.situation.model, situation, query.material, query.fill_mass, options);
    bool client_gone = false;
    GuardedRobot robot(simulator, control.cancel, &client_gone, simulator.time() + query.max_robot_seconds);

    ExperienceStore* store = query.use_store ? impl_->store.get() : nullptr;
    const std::string selection_key = skillSelectionKey(situation.source.name, query.material.name);
    SkillSelector selector = SkillSelector::flowControl();
    if (store != nullptr)
      if (const auto saved = store->loadState(selection_key)) selector = SkillSelector::fromJson(*saved);

    PouringRequest pour;
    pour.target_amount = query.target_amount;
    pour.max_flow_duration = query.max_flow_duration;
    pour.material = query.material;
    if (query.known_fill) pour.known_fill = query.fill_mass;
    pour.spreading = query.spreading;
    pour.store = store;
    pour.selector = &selector;
    pour.seed = query.seed;
    pour.cancel = control.cancel;
    double grip_force = 0.0;  // as the grasp left it
    pour.on_state = [&](const TraceEntry& entry) {
      if (entry.state == "grasp" && simulator.holding()) grip_force = simulator.truth().grip_force;
      if (client_gone) return;
      v1::SimulatePourEvent event;
      encodeStateEvent(entry, event.mutable_state());
      if (!emit(event)) client_gone = true;
    };
    PouringParameters parameters;
    parameters.grip_force = query.grip_force;
    PouringProcedure procedure(robot, *context, situation, pour, parameters);
    const PouringResult result = procedure.run();
    if (store != nullptr) store->saveState(selection_key, selector.toJson());

    if (const std::string stop = robot.stopReason(); !stop.empty() && stop != "the simulated-time limit was reached")
      return grpc::Status(grpc::StatusCode::CANCELLED, stop);
    v1::SimulatePourEvent event;
    v1::PourResult* out = event.mutable_result();
    const SimulatedTruth truth = simulator.truth();
    out->set_success(result.success);
    out->set_failure(toString(result.failure));
    out->set_failed_state(result.failed_state);
    out->set_reason(result.reason);
    out->set_poured(result.poured);
    out->set_in_receiver(truth.in_receiver);
    out->set_spilled(truth.spilled);
    out->set_duration(result.duration);
    out->set_plan_ms(result.plan_ms);
    out->set_regrasps(result.regrasps);
    out->set_grip_force(grip_force);
    for (const std::string& planner : result.poisoned) out->add_poisoned(planner);
    if (!emit(event)) return grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading the stream");
    return grpc::Status::OK;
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
