#include "decant/sim_service/kinematic_pour_simulator.hpp"

#include "decant/learners/skill_selection.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/skills/forwarding_robot.hpp"
#include "decant/skills/pouring_procedure.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace decant {
namespace {

using Clock = std::chrono::steady_clock;

/// A flag raised once the call's cancel flag is raised or its wall-clock deadline passes, for the
/// procedure's planner queries (which poll one flag): the whole procedure stops within the call's
/// time, whatever its own per-query limits are.
class StopFlag {
public:
  StopFlag(const std::atomic<bool>* cancel, std::optional<Clock::time_point> deadline)
      : cancel_(cancel), deadline_(deadline), watcher_([this] { watch(); }) {}
  ~StopFlag() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    watcher_.join();
  }
  StopFlag(const StopFlag&) = delete;
  StopFlag& operator=(const StopFlag&) = delete;

  /// The flag the planners poll.
  const std::atomic<bool>* flag() const { return &raised_; }
  /// True once the deadline (not a cancel) raised it.
  bool expired() const { return deadline_ && Clock::now() >= *deadline_; }

private:
  /// How often the watcher looks at the cancel flag.
  static constexpr std::chrono::milliseconds kPoll{5};

  void watch() {
    std::unique_lock lock(mutex_);
    while (!done_) {
      if ((cancel_ != nullptr && cancel_->load()) || expired()) {
        raised_ = true;
        return;
      }
      wake_.wait_for(lock, kPoll);
    }
  }

  const std::atomic<bool>* cancel_;
  std::optional<Clock::time_point> deadline_;
  std::atomic<bool> raised_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread watcher_;
};

/// The simulated robot as the procedure sees it over the service: motions are refused once the
/// client has gone, the call's time is up or the simulated-time limit is reached, so that the
/// procedure ends promptly.
/// Why a guarded robot stops when the procedure itself ran out of time: the result is still sent.
constexpr const char* kSimulatedTimeUp = "the simulated-time limit was reached";
constexpr const char* kCallTimeUp = "the call's time on the server was up";

class GuardedRobot : public ForwardingRobot {
public:
  GuardedRobot(RobotInterface& robot, const std::atomic<bool>* cancel, const StopFlag& stop, const bool* client_gone,
               double time_limit)
      : ForwardingRobot(robot), cancel_(cancel), stop_(stop), client_gone_(client_gone), time_limit_(time_limit) {}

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
    if (stop_.expired()) return kCallTimeUp;
    if (time() >= time_limit_) return kSimulatedTimeUp;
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
  const StopFlag& stop_;
  const bool* client_gone_;
  double time_limit_;
};

}  // namespace

void encodeStateEvent(const TraceEntry& entry, v1::StateEvent* out) {
  out->set_machine(entry.machine);
  out->set_state(entry.state);
  out->set_enter_time(entry.enter_time);
  out->set_exit_time(entry.exit_time);
  out->set_outcome(entry.outcome);
  out->set_failed(entry.failed);
  out->set_plan_ms(entry.plan_ms);
  out->set_evaluations(entry.evaluations);
}

grpc::Status KinematicPourSimulator::simulate(const PourSimulationQuery& query, PlannerContext& context,
                                              ExperienceStore* store, const CallControl& control,
                                              const PourEventSink& emit) {
  const Situation& situation = query.situation.situation;
  SimulatedRobotOptions options;
  options.seed = query.seed;
  SimulatedRobot simulator(query.situation.model, situation, query.material, query.fill_mass, options);
  bool client_gone = false;
  const StopFlag stop(control.cancel, control.deadline);
  GuardedRobot robot(simulator, control.cancel, stop, &client_gone, simulator.time() + query.max_robot_seconds);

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
  pour.cancel = stop.flag();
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
  PouringProcedure procedure(robot, context, situation, pour, parameters);
  const PouringResult result = procedure.run();
  if (store != nullptr) store->saveState(selection_key, selector.toJson());

  if (const std::string why = robot.stopReason(); !why.empty() && why != kSimulatedTimeUp && why != kCallTimeUp)
    return grpc::Status(grpc::StatusCode::CANCELLED, why);
  v1::SimulatePourEvent event;
  v1::PourResult* out = event.mutable_result();
  const SimulatedTruth truth = simulator.truth();
  out->set_success(result.success);
  out->set_failure(toString(result.failure));
  out->set_failed_state(result.failed_state);
  // A planner stopped by the call's deadline reports CANCELLED: say why it was stopped.
  out->set_reason(stop.expired() && !result.success ? std::string(kCallTimeUp) + ": " + result.reason : result.reason);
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
}

}  // namespace decant
