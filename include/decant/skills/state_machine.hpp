#pragma once
// The hierarchical state-machine runtime of the skills (seed 001 §5.1, Fig. 7): states made of
// (condition, action) pairs tried in order, an `else` pair, entry actions, nested machines whose
// [BEGIN] and [END] connect to a parent state, parallel threads (th: head-height control beside
// flow control) and timers. Time is the robot's clock: a tick that stays in its state lets one
// control step pass (RobotClock::wait); a tick that changes state does not, so chains of
// instantaneous states cost no time. Every run writes a trace.

#include "decant/skills/trace.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// The clock a machine runs on (the robot interface's time and wait).
class MachineClock {
public:
  virtual ~MachineClock() = default;
  /// Now [s].
  virtual double now() const = 0;
  /// Lets `seconds` pass; false when the robot had to stop (the machine then ends as failed).
  virtual bool wait(double seconds) = 0;
};

/// Name of the terminal state: going there ends the machine.
inline constexpr const char* kEndState = "[END]";

/// How a machine run ended.
enum class MachineStatus {
  Running,   ///< Not ended yet (during a run).
  Ended,     ///< Reached [END].
  Failed,    ///< An action called fail(), or the clock stopped.
  TimedOut,  ///< The run's time limit passed.
};

/// Name of a status ("running", "ended", "failed", "timed_out").
const char* toString(MachineStatus status);

class StateMachine;

/// One state under construction; the methods chain.
class StateBuilder {
public:
  /// Entry action: runs once each time the state is entered, before any condition.
  StateBuilder& entry(std::function<void()> action);
  /// A (condition, action) pair: when `condition` holds, `action` runs (may be empty) and the
  /// machine goes to `next` ("" stays; kEndState ends). Pairs are tried in the order added.
  StateBuilder& when(std::function<bool()> condition, std::string next, std::function<void()> action = {});
  /// The else pair: runs when no condition holds; `next` as in when().
  StateBuilder& otherwise(std::string next, std::function<void()> action = {});
  /// Makes the state a nested machine: on entry (after the entry action) `machine` starts at its
  /// first state; each tick the state's own pairs are tried first (a parent's stop condition
  /// pre-empts the child), then the child ticks; when the child reaches [END] the state goes to
  /// `next`, and when the child fails the parent fails. While the child runs the else pair is not
  /// used, and a pair whose next is "" only runs its action (the child still ticks).
  StateBuilder& sub(std::shared_ptr<StateMachine> machine, std::string next);
  /// Like sub(machine, next), with the child made by `factory` on each entry (after the entry
  /// action), for children that depend on what earlier states planned (flow control after planpour).
  /// A factory that cannot make the child calls fail() (it may then return nullptr).
  StateBuilder& sub(std::function<std::shared_ptr<StateMachine>()> factory, std::string next);
  /// Starts `machine` as a parallel thread on entry of this state; it ticks after the main
  /// thread on every tick until it ends or until the machine that started it ends (a thread still
  /// running when the state is entered again is not restarted). A failing thread fails the machine.
  StateBuilder& thread(std::shared_ptr<StateMachine> machine);

private:
  friend class StateMachine;
  explicit StateBuilder(std::string name) : name_(std::move(name)) {}
  struct Pair {
    std::function<bool()> condition;  ///< Empty for else.
    std::function<void()> action;
    std::string next;
  };
  std::string name_;
  std::function<void()> entry_;
  std::vector<Pair> pairs_;
  bool has_else_ = false;
  Pair else_;
  std::shared_ptr<StateMachine> sub_;
  std::function<std::shared_ptr<StateMachine>()> sub_factory_;
  std::string sub_next_;
  std::vector<std::shared_ptr<StateMachine>> threads_;
};

/// A state machine: named states, the first added is [BEGIN]'s successor.
class StateMachine {
public:
  /// An empty machine; `name` (non-empty, no '/') names it in traces.
  explicit StateMachine(std::string name);
  StateMachine(const StateMachine&) = delete;
  StateMachine& operator=(const StateMachine&) = delete;

  /// The machine's name.
  const std::string& name() const noexcept { return name_; }
  /// Adds a state (unique non-empty name, not kEndState) and returns it for building.
  StateBuilder& state(const std::string& name);

  /// Runs from the first state until [END], a failure or `time_limit` [s] of clock time (<= 0: none),
  /// one tick per `control_step` [s] (> 0). Throws std::logic_error when a state names an unknown
  /// next state, or when more than 10000 transitions happen without time passing. Resets the machine
  /// and appends to `trace`; a stopped clock fails the run ("robot stopped"); a timed-out run closes
  /// its entries (and its children's) "timed out", marked failed.
  MachineStatus run(MachineClock& clock, Trace& trace, double control_step, double time_limit = 0.0);

  // ---- For actions and conditions while the machine runs --------------------------------------
  /// Time since the current state was entered [s] (timer "elapsed(dt)": elapsedInState() > dt).
  double elapsedInState() const;
  /// Time since the machine started [s].
  double elapsedInMachine() const;
  /// The current state's name ("" before a run).
  const std::string& currentState() const noexcept { return current_name_; }
  /// Marks the run failed with a reason (checked after the action returns); the trace records it.
  /// Throws std::logic_error outside a run (never started, or already ended).
  void fail(const std::string& reason);
  /// Adds planner statistics to the current state's trace entry (planning wall time, evaluations).
  void recordPlanning(double plan_ms, long evaluations);
  /// Sets the outcome text of the current state's trace entry (default: the next state's name).
  void setOutcome(const std::string& outcome);
  /// The status of the last (or current) run.
  MachineStatus status() const noexcept { return status_; }
  /// The failure reason of the last run ("" unless failed).
  const std::string& failureReason() const noexcept { return failure_reason_; }

  // ---- Used by a parent machine (nested machines and threads) --------------------------------
  /// Starts at the first state at the clock's current time; `path` is the parent's trace path.
  void start(MachineClock& clock, Trace& trace, const std::string& path);
  /// One tick: tries the current state's pairs (and ticks a nested child and the threads);
  /// returns true when the tick changed state (no time should pass for it).
  bool tick();
  /// True once [END] was reached or the run failed.
  bool finished() const noexcept { return status_ != MachineStatus::Running; }
  /// Ends a running machine from outside (its children and threads too): the current entries are
  /// closed with `outcome`, not marked failed, and the status becomes Ended.
  void stop(const std::string& outcome);

private:
  void enter(std::size_t index);
  void exitCurrent(const std::string& outcome);
  std::size_t indexOf(const std::string& name) const;
  // Goes to `next` from the current state ("" stays, kEndState ends, own name re-enters).
  void transition(const std::string& next);
  // Ends the run with `status`: a running child gets the same closing, threads `thread_outcome`.
  void finish(MachineStatus status, const std::string& outcome, bool failed, const std::string& thread_outcome);
  // Ends the run as failed with `reason`.
  void failNow(const std::string& reason);
  // True (and the run failed) when an action called fail() since the last check.
  bool takeFailure();
  // Ticks the running threads; returns true when one failed the machine.
  bool tickThreads();
  // The current state's nested machine while it runs, else nullptr.
  StateMachine* runningChild() const;
  // Throws std::logic_error for unknown next states, empty machines and machines nested in themselves.
  void validate(std::vector<const StateMachine*>& stack) const;
  // "path/state" of the deepest running machine of the main thread (for messages).
  std::string activeState() const;

  std::string name_;
  std::vector<std::unique_ptr<StateBuilder>> states_;
  std::string current_name_;
  std::size_t current_ = 0;
  MachineStatus status_ = MachineStatus::Running;
  std::string failure_reason_;
  std::string pending_outcome_;
  bool failed_flag_ = false;
  MachineClock* clock_ = nullptr;
  Trace* trace_ = nullptr;
  std::string path_;
  double machine_start_ = 0.0, state_start_ = 0.0;
  std::size_t trace_index_ = 0;   ///< Index of the current state's entry in the trace.
  bool entry_open_ = false;       ///< True while the entry at trace_index_ is open.
  bool child_started_ = false;    ///< True once the current state's nested machine was started.
  std::vector<std::shared_ptr<StateMachine>> running_threads_;
};

}  // namespace decant
