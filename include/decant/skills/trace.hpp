#pragma once
// The trace every state-machine run writes (seed 001 Table 3): per state visit the machine path,
// the state, enter and exit times on the robot's clock, the outcome and the planner statistics.
// Benchmarks aggregate it into per-state tables; tests assert on it.

#include <functional>
#include <string>
#include <vector>

namespace decant {

/// One visit of one state.
struct TraceEntry {
  std::string machine;        ///< Path of the machine, parents first ("pouring/preparation").
  std::string state;          ///< The state's name.
  double enter_time = 0.0;    ///< Robot clock at entry [s].
  double exit_time = -1.0;    ///< Robot clock at exit [s]; -1 while the state is current.
  std::string outcome;        ///< The next state's name, kEndState, "failed: REASON", or a label set by the action.
  bool failed = false;        ///< True when the run failed in this visit.
  double plan_ms = 0.0;       ///< Planning wall time spent in the visit [ms].
  long evaluations = 0;       ///< Planner evaluations in the visit.
  /// exit_time - enter_time (0 while current).
  double duration() const { return exit_time < 0.0 ? 0.0 : exit_time - enter_time; }
};

/// Aggregate of one state over many visits (a row of seed 001 Table 3).
struct TraceStateSummary {
  std::string state;          ///< "machine/state".
  long executions = 0;        ///< Visits.
  long failures = 0;          ///< Visits that failed.
  double total_seconds = 0.0; ///< Summed robot-clock duration [s].
  double total_plan_ms = 0.0; ///< Summed planning wall time [ms].
};

/// The entries of one or more runs, in the order states were entered.
class Trace {
public:
  /// Appends an entry and returns its index.
  std::size_t open(const std::string& machine, const std::string& state, double time);
  /// Closes entry `index` at `time` with `outcome` (failed marks a failure).
  void close(std::size_t index, double time, const std::string& outcome, bool failed = false);
  /// Adds planner statistics to entry `index`.
  void addPlanning(std::size_t index, double plan_ms, long evaluations);
  /// Sets the outcome of an open entry (kept when closed with an empty outcome).
  void setOutcome(std::size_t index, const std::string& outcome);
  /// All entries.
  const std::vector<TraceEntry>& entries() const noexcept { return entries_; }
  /// The entries of one state ("machine/state" or just "state"), in order.
  std::vector<TraceEntry> visits(const std::string& state) const;
  /// The sequence of state names entered (for asserting transitions in tests).
  std::vector<std::string> stateSequence() const;
  /// Per "machine/state" totals, in order of first visit.
  std::vector<TraceStateSummary> summarize() const;
  /// Appends another trace's entries.
  void append(const Trace& other);
  /// All entries as a JSON array.
  std::string toJson() const;
  /// Removes every entry.
  void clear() { entries_.clear(); }
  /// Calls `listener` with each entry as it is closed (progress streaming); empty: none.
  void setListener(std::function<void(const TraceEntry&)> listener) { listener_ = std::move(listener); }

private:
  std::vector<TraceEntry> entries_;
  std::function<void(const TraceEntry&)> listener_;
};

}  // namespace decant
