#pragma once
// Observing the flow during flow control (seed 001 §5.2.1): flow() ("true if flow observed") and
// noflowin(dt) ("true if no flow observed in dt") from the robot's flowRate() readings, the amount
// poured since flow control started, and the skill score of REFERENCE §2 (seed 001 §6.3): 100 *
// (amount poured as a fraction of the receiver's capacity mass) / time.
//
// Flow is "observed" when the mean observed flow rate over a short window exceeds a threshold
// (a burst is seen at once) or the mean over a long window exceeds a lower one (a trickle through
// a small opening, far below one reading's noise, is still seen). Readings are taken once per
// robot time: every query samples first, so the monitor works on any clock.

#include "decant/skills/robot_interface.hpp"

#include <deque>

namespace decant {

/// Named constants of flow detection; all ours (the seeds' vision sensor had no stated threshold).
struct FlowMonitorParameters {
  double short_window = 0.1;      ///< Ours: window of the burst detector [s] (5 readings at 0.02 s).
  double short_threshold = 0.004; ///< Ours: burst detector's mean flow threshold [kg/s] (> 4 sigma of the simulator's 0.002 kg/s reading noise over 5 readings).
  double long_window = 1.0;       ///< Ours: window of the trickle detector [s] (50 readings).
  double long_threshold = 0.001;  ///< Ours: trickle detector's mean flow threshold [kg/s] (3.5 sigma of that noise over 50 readings; a jam bottle's shaken trickle is 1-3 g/s).
};

/// Watches the robot's amount and flow readings for the flow-control skills.
class FlowMonitor {
public:
  /// A monitor of `robot` (which must outlive it) pouring into a receiver whose capacity holds
  /// `capacity_mass` [kg] (> 0) of the material; throws InvalidArgument naming "capacity_mass" or
  /// "parameters.FIELD".
  FlowMonitor(RobotInterface& robot, double capacity_mass, FlowMonitorParameters parameters = {});

  /// Starts over: the amount and time now become the start, the flow history is cleared.
  void reset();
  /// Takes a reading when the robot's time moved since the last one (idempotent otherwise).
  void sample();

  /// flow(): true if flow is observed now (either detector).
  bool flow();
  /// noflowin(dt): true if no flow was observed during the last `dt` [s] since reset().
  bool noflowin(double dt);
  /// noflowin(dt) counted from `since` [s, robot time] at the earliest: true when neither flow
  /// was observed nor `since` is within the last `dt` seconds.
  bool noflowin(double dt, double since);

  /// Mean observed flow over the short window [kg/s] (the current flow for anticipation).
  double observedFlow();
  /// Robot time of the last reading at which flow was observed (-inf when never since reset()).
  double lastFlowTime();
  /// The robot's amount reading now [kg] (material in the receiver).
  double amount();
  /// Amount reading at reset() [kg].
  double startAmount() const noexcept { return start_amount_; }
  /// Amount poured since reset() [kg] (reading now minus the reading at reset()).
  double poured();
  /// Robot time at reset() [s].
  double startTime() const noexcept { return start_time_; }
  /// Robot time since reset() [s].
  double elapsed() const;

  /// The receiver's capacity mass [kg].
  double capacityMass() const noexcept { return capacity_mass_; }
  /// A skill's score (REFERENCE §2, seed 001 §6.3): 100 * (amount / capacity mass) / seconds;
  /// 0 for seconds <= 0.
  double score(double amount, double seconds) const;
  /// The parameters.
  const FlowMonitorParameters& parameters() const noexcept { return parameters_; }

private:
  struct Reading {
    double time, rate;
  };
  double windowMean(double window) const;

  RobotInterface& robot_;
  double capacity_mass_;
  FlowMonitorParameters parameters_;
  std::deque<Reading> readings_;
  double last_sample_time_ = 0.0;
  bool sampled_ = false;
  bool flow_now_ = false;
  double last_flow_time_ = 0.0;
  bool any_flow_ = false;
  double start_amount_ = 0.0, start_time_ = 0.0;
};

}  // namespace decant
