// The state-machine runtime of seed 001 §5.1 and Fig. 7: (condition, action) pairs with else and
// entry, nested machines between [BEGIN] and [END], threads (th) and timers on the robot's clock.
// Closing rules of the trace: a transition closes with the next state's name (or setOutcome's
// label); a failure with "failed: REASON" down the running children; a time-out with "timed out";
// threads that end with their parent with "parent ended" / "parent failed" / "parent timed out".
#include "decant/skills/state_machine.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace decant {

namespace {

// The run() contract (state_machine.hpp): more state changes than this in a row without a control
// step passing is a loop of instantaneous states, a modelling error rather than a behaviour.
constexpr long kMaxChangesWithoutTime = 10000;

}  // namespace

const char* toString(MachineStatus status) {
  switch (status) {
    case MachineStatus::Running: return "running";
    case MachineStatus::Ended: return "ended";
    case MachineStatus::Failed: return "failed";
    case MachineStatus::TimedOut: return "timed_out";
  }
  return "unknown";
}

// ---- StateBuilder -------------------------------------------------------------------------------

StateBuilder& StateBuilder::entry(std::function<void()> action) {
  require(static_cast<bool>(action), "action", "the entry action of state '" + name_ + "' is empty");
  require(!entry_, "action", "state '" + name_ + "' already has an entry action");
  entry_ = std::move(action);
  return *this;
}

StateBuilder& StateBuilder::when(std::function<bool()> condition, std::string next, std::function<void()> action) {
  require(static_cast<bool>(condition), "condition", "a condition of state '" + name_ + "' is empty");
  pairs_.push_back(Pair{std::move(condition), std::move(action), std::move(next)});
  return *this;
}

StateBuilder& StateBuilder::otherwise(std::string next, std::function<void()> action) {
  require(!has_else_, "otherwise", "state '" + name_ + "' already has an else pair");
  has_else_ = true;
  else_ = Pair{{}, std::move(action), std::move(next)};
  return *this;
}

StateBuilder& StateBuilder::sub(std::shared_ptr<StateMachine> machine, std::string next) {
  require(machine != nullptr, "machine", "the nested machine of state '" + name_ + "' is null");
  require(sub_ == nullptr && !sub_factory_, "machine", "state '" + name_ + "' already has a nested machine");
  sub_ = std::move(machine);
  sub_next_ = std::move(next);
  return *this;
}

StateBuilder& StateBuilder::sub(std::function<std::shared_ptr<StateMachine>()> factory, std::string next) {
  require(static_cast<bool>(factory), "factory", "the nested-machine factory of state '" + name_ + "' is empty");
  require(sub_ == nullptr && !sub_factory_, "factory", "state '" + name_ + "' already has a nested machine");
  sub_factory_ = std::move(factory);
  sub_next_ = std::move(next);
  return *this;
}

StateBuilder& StateBuilder::thread(std::shared_ptr<StateMachine> machine) {
  require(machine != nullptr, "machine", "a thread of state '" + name_ + "' is null");
  require(std::find(threads_.begin(), threads_.end(), machine) == threads_.end(), "machine",
          "thread '" + machine->name() + "' is already started by state '" + name_ + "'");
  threads_.push_back(std::move(machine));
  return *this;
}

// ---- StateMachine: building ---------------------------------------------------------------------

StateMachine::StateMachine(std::string name) : name_(std::move(name)) {
  require(!name_.empty(), "name", "a state machine needs a name");
  require(name_.find('/') == std::string::npos, "name",
          "'" + name_ + "' contains '/', which separates machines in trace paths");
}

StateBuilder& StateMachine::state(const std::string& name) {
  require(!name.empty(), "name", "a state of machine '" + name_ + "' needs a name");
  require(name != kEndState, "name", std::string("'") + kEndState + "' is the terminal state, not one to add");
  const bool duplicate = std::any_of(states_.begin(), states_.end(),
                                     [&](const std::unique_ptr<StateBuilder>& s) { return s->name_ == name; });
  require(!duplicate, "name", "machine '" + name_ + "' already has a state '" + name + "'");
  states_.push_back(std::unique_ptr<StateBuilder>(new StateBuilder(name)));
  return *states_.back();
}

void StateMachine::validate(std::vector<const StateMachine*>& stack) const {
  if (states_.empty()) throw std::logic_error("state machine '" + name_ + "' has no states");
  if (std::find(stack.begin(), stack.end(), this) != stack.end())
    throw std::logic_error("state machine '" + name_ + "' is nested in itself");
  stack.push_back(this);
  for (const auto& s : states_) {
    auto check = [&](const std::string& next) {
      if (next.empty() || next == kEndState) return;
      const bool known = std::any_of(states_.begin(), states_.end(),
                                     [&](const std::unique_ptr<StateBuilder>& t) { return t->name_ == next; });
      if (!known)
        throw std::logic_error("state machine '" + name_ + "', state '" + s->name_ + "': unknown next state '" +
                               next + "'");
    };
    for (const StateBuilder::Pair& pair : s->pairs_) check(pair.next);
    if (s->has_else_) check(s->else_.next);
    if (s->sub_ || s->sub_factory_) check(s->sub_next_);
    if (s->sub_ && !s->sub_factory_) s->sub_->validate(stack);  // a factory's child is checked when it starts
    for (const auto& thread : s->threads_) thread->validate(stack);
  }
  stack.pop_back();
}

std::size_t StateMachine::indexOf(const std::string& name) const {
  for (std::size_t i = 0; i < states_.size(); ++i)
    if (states_[i]->name_ == name) return i;
  throw std::logic_error("state machine '" + name_ + "', state '" + current_name_ + "': unknown next state '" +
                         name + "'");
}

// ---- StateMachine: running ----------------------------------------------------------------------

MachineStatus StateMachine::run(MachineClock& clock, Trace& trace, double control_step, double time_limit) {
  require(std::isfinite(control_step) && control_step > 0.0, "control_step", "must be positive and finite");
  require(!std::isnan(time_limit), "time_limit", "must not be NaN (<= 0 means no limit)");
  start(clock, trace, "");
  long changes_without_time = 0;
  while (true) {
    const bool changed = tick();
    if (finished()) break;
    if (changed) {
      // A changing tick costs no time (chains of instantaneous states); an endless chain is a bug.
      if (++changes_without_time > kMaxChangesWithoutTime) {
        const std::string where = activeState();
        failNow("no time passed in " + std::to_string(kMaxChangesWithoutTime) + " state changes");
        throw std::logic_error("state machine '" + name_ + "': more than " +
                               std::to_string(kMaxChangesWithoutTime) +
                               " state changes without time passing, last in state '" + where + "'");
      }
      continue;
    }
    changes_without_time = 0;
    if (!clock.wait(control_step)) {
      failNow("robot stopped");
      break;
    }
    if (time_limit > 0.0 && clock.now() - machine_start_ >= time_limit) {
      finish(MachineStatus::TimedOut, "timed out", true, "parent timed out");
      break;
    }
  }
  return status_;
}

void StateMachine::start(MachineClock& clock, Trace& trace, const std::string& path) {
  std::vector<const StateMachine*> stack;
  validate(stack);
  clock_ = &clock;
  trace_ = &trace;
  path_ = path.empty() ? name_ : path + "/" + name_;
  status_ = MachineStatus::Running;
  failure_reason_.clear();
  failed_flag_ = false;
  entry_open_ = false;
  child_started_ = false;
  running_threads_.clear();
  machine_start_ = clock.now();
  enter(0);
}

void StateMachine::enter(std::size_t index) {
  current_ = index;
  current_name_ = states_[index]->name_;
  const double now = clock_->now();
  state_start_ = now;
  pending_outcome_.clear();
  child_started_ = false;
  trace_index_ = trace_->open(path_, current_name_, now);
  entry_open_ = true;
  // Seed 001 Fig. 7: the entry action first, then a nested machine from its [BEGIN], then threads (th).
  StateBuilder& s = *states_[index];
  if (s.entry_) {
    s.entry_();
    if (takeFailure()) return;
  }
  if (s.sub_factory_) {
    std::shared_ptr<StateMachine> made = s.sub_factory_();
    if (takeFailure()) return;  // the factory could not make the child and said why
    if (made == nullptr)
      throw std::logic_error("state machine '" + name_ + "', state '" + current_name_ +
                             "': the nested-machine factory returned no machine");
    s.sub_ = std::move(made);
  }
  if (s.sub_) {
    s.sub_->start(*clock_, *trace_, path_);
    child_started_ = true;
    if (takeFailure()) return;
    if (s.sub_->finished()) {  // its first state's entry action failed
      failNow(s.sub_->failureReason());
      return;
    }
  }
  for (const std::shared_ptr<StateMachine>& thread : s.threads_) {
    if (std::find(running_threads_.begin(), running_threads_.end(), thread) != running_threads_.end()) continue;
    thread->start(*clock_, *trace_, path_);
    if (takeFailure()) return;
    if (thread->finished()) {
      failNow(thread->failureReason());
      return;
    }
    running_threads_.push_back(thread);
  }
}

void StateMachine::exitCurrent(const std::string& outcome) {
  if (StateMachine* child = runningChild()) child->stop("pre-empted");
  if (entry_open_) {
    trace_->close(trace_index_, clock_->now(), outcome, false);
    entry_open_ = false;
  }
}

void StateMachine::transition(const std::string& next) {
  if (next.empty()) return;
  const std::string target = next;  // `next` may live in a pair that an entry action could touch
  const std::string outcome = pending_outcome_.empty() ? target : pending_outcome_;
  if (target == kEndState) {
    finish(MachineStatus::Ended, outcome, false, "parent ended");
    return;
  }
  const std::size_t index = indexOf(target);
  exitCurrent(outcome);
  enter(index);  // the own name re-enters: exit, then entry again (a self-loop)
}

bool StateMachine::tick() {
  if (clock_ == nullptr) throw std::logic_error("state machine '" + name_ + "': tick() before start()");
  if (finished()) return false;
  bool changed = false;
  StateBuilder& s = *states_[current_];
  // The first pair whose condition holds (pairs_.size() when none).
  auto firstTrue = [&]() {
    std::size_t i = 0;
    while (i < s.pairs_.size() && !s.pairs_[i].condition()) ++i;
    return i;
  };
  auto runAction = [&](const StateBuilder::Pair& pair) {
    if (pair.action) pair.action();
  };

  if (StateMachine* child = runningChild()) {
    // The state's own pairs first: one that fires with a next state pre-empts the child.
    const std::size_t fired = firstTrue();
    if (takeFailure()) return true;
    if (fired < s.pairs_.size() && !s.pairs_[fired].next.empty()) {
      child->stop("pre-empted");
      const std::string next = s.pairs_[fired].next;
      runAction(s.pairs_[fired]);
      if (takeFailure() || finished()) return true;  // failed, or stopped from the action
      transition(next);
      changed = true;
    } else {
      if (fired < s.pairs_.size()) {
        runAction(s.pairs_[fired]);
        if (takeFailure() || finished()) return true;
      }
      changed = child->tick();
      if (takeFailure() || finished()) return true;
      if (child->status() == MachineStatus::Ended) {  // the child's [END] connects to `sub_next_`
        transition(s.sub_next_);
        changed = true;
      } else if (child->finished()) {
        failNow(child->failureReason());
        return true;
      }
    }
  } else {
    const std::size_t fired = firstTrue();
    if (takeFailure()) return true;
    const StateBuilder::Pair* pair = fired < s.pairs_.size() ? &s.pairs_[fired] : (s.has_else_ ? &s.else_ : nullptr);
    if (pair != nullptr) {
      const std::string next = pair->next;
      runAction(*pair);
      if (takeFailure() || finished()) return true;
      if (!next.empty()) {
        transition(next);
        changed = true;
      }
    }
  }
  if (finished()) return true;
  // Threads tick after the main thread; their state changes do not stop time from passing.
  if (tickThreads()) return true;
  return changed;
}

bool StateMachine::tickThreads() {
  for (std::size_t i = 0; i < running_threads_.size();) {
    const std::shared_ptr<StateMachine> thread = running_threads_[i];
    thread->tick();
    if (takeFailure() || finished()) return true;  // the thread may have stopped its parent
    if (thread->status() == MachineStatus::Ended) {
      running_threads_.erase(running_threads_.begin() + static_cast<std::ptrdiff_t>(i));
      continue;
    }
    if (thread->finished()) {
      failNow(thread->failureReason());
      return true;
    }
    ++i;
  }
  return false;
}

void StateMachine::stop(const std::string& outcome) {
  if (clock_ == nullptr || finished()) return;
  finish(MachineStatus::Ended, outcome, false, outcome);
}

void StateMachine::finish(MachineStatus status, const std::string& outcome, bool failed,
                          const std::string& thread_outcome) {
  if (StateMachine* child = runningChild()) {
    if (status == MachineStatus::Failed) child->failure_reason_ = failure_reason_;
    child->finish(status, outcome, failed, thread_outcome);
  }
  status_ = status;
  if (entry_open_) {
    trace_->close(trace_index_, clock_->now(), outcome, failed);
    entry_open_ = false;
  }
  // Threads end with the machine that started them; they did not fail themselves.
  for (const std::shared_ptr<StateMachine>& thread : running_threads_)
    if (!thread->finished()) thread->finish(MachineStatus::Ended, thread_outcome, false, thread_outcome);
  running_threads_.clear();
}

void StateMachine::failNow(const std::string& reason) {
  const std::string copy = reason;  // may alias failure_reason_
  failure_reason_ = copy;
  failed_flag_ = false;
  finish(MachineStatus::Failed, "failed: " + copy, true, "parent failed");
}

bool StateMachine::takeFailure() {
  if (!failed_flag_) return false;
  failed_flag_ = false;
  if (status_ == MachineStatus::Running) failNow(failure_reason_);
  return true;
}

StateMachine* StateMachine::runningChild() const {
  if (clock_ == nullptr || !child_started_) return nullptr;
  const StateBuilder& s = *states_[current_];
  return s.sub_ != nullptr && !s.sub_->finished() ? s.sub_.get() : nullptr;
}

std::string StateMachine::activeState() const {
  const StateMachine* machine = this;
  while (const StateMachine* child = machine->runningChild()) machine = child;
  return machine->path_ + "/" + machine->current_name_;
}

// ---- StateMachine: for actions and conditions ---------------------------------------------------

double StateMachine::elapsedInState() const { return clock_ == nullptr ? 0.0 : clock_->now() - state_start_; }

double StateMachine::elapsedInMachine() const { return clock_ == nullptr ? 0.0 : clock_->now() - machine_start_; }

void StateMachine::fail(const std::string& reason) {
  require(!reason.empty(), "reason", "a failure needs a reason");
  if (clock_ == nullptr || finished())
    throw std::logic_error("state machine '" + name_ + "': fail(\"" + reason + "\") outside a run");
  failure_reason_ = reason;
  failed_flag_ = true;
}

void StateMachine::recordPlanning(double plan_ms, long evaluations) {
  if (trace_ == nullptr) throw std::logic_error("state machine '" + name_ + "': recordPlanning() before a run");
  trace_->addPlanning(trace_index_, plan_ms, evaluations);
}

void StateMachine::setOutcome(const std::string& outcome) {
  if (trace_ == nullptr) throw std::logic_error("state machine '" + name_ + "': setOutcome() before a run");
  pending_outcome_ = outcome;
  if (entry_open_) trace_->setOutcome(trace_index_, outcome);
}

}  // namespace decant
