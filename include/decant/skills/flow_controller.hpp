#pragma once
// The general flow controller "Flow Ctrl" of seed 001 §5.2.4 and Fig. 7 (seed 003 §II-E, §III-C):
// a higher-level machine whose skills (tipping, shaking A, shaking B, tapping) are sub-machines
// with their Stop states removed, so that each skill's terminal condition returns to the
// selection, where the skill-selection learner is updated with the last skill's score and picks
// the next (update(i), select(i); REFERENCE §2: softmax over UCB). Head-height control (headctrl)
// runs as a parallel thread started in Start. The Common stop condition (a_trg or t_max) holds on
// the whole and ends with the back-rotation to theta = 0.
//
// States: "start" (entry: the pouring edge is set; thread "headctrl") -> "select" (entry: update
// and select; seed 003 calls this state Start, seed 001 splits it from Start as here) -> one of
// "tipping", "shaking_a", "shaking_b", "tapping" (nested skill machines) -> back to "select"; the
// Common condition, checked in "select" and in every skill state before the skill ticks, goes to
// "stop" (theta back to 0, then [END]).
//
// Premature stops (ours): with the onset controller the Common condition stops on the reading plus
// the flow predicted still to arrive. While "stop" turns back, the stream settles (settle_time
// past the predicted arrival without flow, FlowSkillContext::checkStop()); when the settled reading
// is then more than resume_shortfall of the capacity below the target and t_max has not passed, the
// prediction was too high: flow control goes back to "select" from the tilt it has reached, with
// later predictions scaled by what actually arrived (the stop's trace outcome reads "short").
// Reaching theta = 0 first ends flow control as before. A material that flows only while shaken
// (a cohesive powder turned over) stops with the strokes, so its arrival falls far short of a
// prediction made from the turn back.
//
// Scores (REFERENCE §2, seed 001 §6.3): a skill's score is 100 * (amount poured during its run as
// a fraction of the receiver's capacity mass) / (its run's duration); the last skill's run is also
// credited when the Common stop ends flow control, so a skill that poured to the target is learnt.
//
// Head-height control (seed 001 §5.2.4): the edge moves toward a target height (default: its
// height at the start, so it only corrects drift) at up to 0.02 m/s (REFERENCE §2), is never moved
// down so that the source's lowest point comes closer to the table than a clearance, and rises when
// it is closer; it leaves the edge alone while shaking or tapping strokes move it. Spreading mode
// (seed 001 §5.4): only tipping (the request's skills with spread_with_skills, for a material that
// may jam; ours), and the same thread moves the edge through the given world points (in the
// horizontal plane; the height stays head control's) at a speed proportional to the observed flow.
//
// Nesting machine() in another machine: run that machine on clock() (FlowClock), so that the arm's
// "ik" refusals become the tilt limit instead of ending the run; read result() after it ended.

#include "decant/core/pose.hpp"
#include "decant/learners/online_parameter_learner.hpp"
#include "decant/learners/skill_selection.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/skills/flow_skills.hpp"
#include "decant/skills/onset_controller.hpp"
#include "decant/skills/robot_interface.hpp"
#include "decant/skills/state_machine.hpp"
#include "decant/skills/trace.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant {

/// Named constants of flow control: the skills' (control step, tilt velocity, timers, strokes;
/// FlowSkillParameters) and these; REFERENCE §2 unless marked ours.
struct FlowControlParameters : FlowSkillParameters {
  OnsetParameters onset;               ///< The onset controller's constants.
  double head_speed = 0.02;            ///< Head-height control's largest edge speed [m/s], REFERENCE §2.
  double head_gain = 2.0;              ///< Ours: head-height control's proportional gain [1/s].
  double head_deadband = 0.002;        ///< Ours: height errors below this are left alone [m].
  double table_clearance = 0.01;       ///< Ours: the source's lowest point stays this far above the table [m].
  double spreading_gain = 2.0;         ///< Ours: spreading speed per observed flow [m/s per kg/s] (seed 001 §5.4: proportional).
  double spreading_max_speed = 0.05;   ///< Ours: cap of the spreading speed [m/s].
  double spreading_tolerance = 0.005;  ///< Ours: a spreading point counts as reached within this (horizontal) [m].
  double tapping_initial_mean = 0.5;   ///< Ours: tapping's initial mean score when the fresh selector includes it (as shaking's, REFERENCE §2).
  double stop_allowance = 10.0;        ///< Ours: a standalone run's time limit is t_max plus the back-rotation plus this [s].
};

/// One flow-control query.
struct FlowControlRequest {
  double target_amount = 0.0;          ///< a_trg [kg] in the receiver.
  double max_duration = 60.0;          ///< t_max [s].
  ContainerModel source;               ///< The container poured from (inner geometry for the onset).
  ContainerModel receiver;             ///< The container poured into (inner geometry for the capacity).
  Pose receiver_pose = Pose::Identity(); ///< Receiver frame in the world.
  double table_height = 0.0;           ///< World z of the table top [m].
  MaterialModel material;              ///< Bulk density: capacity mass = InnerVolume(receiver).capacity() * density.
  Pose source_in_tool = Pose::Identity(); ///< How the source is held.
  Pose edge_in_source = Pose::Identity(); ///< The pour edge (PourPlan::source_edge): tipping about tippingFrame() of it.
  std::optional<double> known_fill;    ///< [kg] held at the start when known.
  bool use_onset = true;               ///< The onset controller (false: plain tipping, seed behaviour).
  std::vector<std::string> skills = {"tipping", "shaking_a", "shaking_b"}; ///< Those allowed.
  std::optional<double> fixed_phi;     ///< Shaking B axis when not learned (default pi/4).
  SkillSelector* selector = nullptr;   ///< Learning state in/out (null: a fresh flowControl()).
  OnlineParameterLearner* phi_learner = nullptr; ///< Null: fixed_phi.
  std::vector<Vec3> spreading_points;  ///< World; non-empty: spreading mode.
  /// Ours: spreading may use `skills` (shaking, tapping) rather than tipping alone; for a material
  /// that may jam, which tipping alone cannot free (seed 001 §5.4 spreads sauce, which never jams).
  bool spread_with_skills = false;
  std::optional<double> head_target_height; ///< World z for the edge (default: its height at the start).
  std::optional<double> tilt_limit;    ///< Largest tilt known to be reachable (planning's check) [rad]; none: the arm's refusals tell.
  std::uint64_t seed = 0;              ///< Seeds the skill selection.
};

/// How flow control ended.
struct FlowControlResult {
  MachineStatus status = MachineStatus::Running; ///< Ended (target reached), TimedOut (t_max first), Failed.
  bool target_reached = false;         ///< The Common stop fired on the target and the settled reading held it (within resume_shortfall).
  double poured = 0.0;                 ///< Amount reading at the end minus at the start [kg].
  double duration = 0.0;               ///< Robot time from start to end, back-rotation included [s].
  std::string failure;                 ///< Why it failed ("" unless Failed).
  std::vector<std::string> skills_used;///< Skills selected, in order.
  int selections = 0;                  ///< Selections made.
  double max_theta = 0.0;              ///< Largest theta [rad].
  bool tilt_limited = false;           ///< The arm refused to tilt further at some point.
  double tilt_limit = 0.0;             ///< The tilt limit at the end [rad].
  int refusals = 0;                    ///< Velocity steps the arm refused with reason "ik" (FlowClock).
  std::vector<double> skill_scores;    ///< The score credited to each selected skill's run, in order.
  std::vector<PhiReport> phi_reports;  ///< Shaking-B bouts scored.
  int spreading_points_reached = 0;    ///< Spreading points passed.
  std::optional<double> predicted_onset; ///< The onset controller's first prediction [rad], when it had one.
};

/// The general flow controller.
class FlowController {
public:
  /// A controller of `robot` (which must outlive it); throws InvalidArgument naming "request.FIELD"
  /// or "parameters.FIELD" for invalid values, unknown skills or a selector without them.
  FlowController(RobotInterface& robot, FlowControlRequest request, FlowControlParameters parameters = {});
  ~FlowController();
  FlowController(const FlowController&) = delete;
  FlowController& operator=(const FlowController&) = delete;

  /// The machine "flow_ctrl", to nest in the pouring procedure (run the parent on clock()).
  std::shared_ptr<StateMachine> machine();
  /// The clock to run flow control (or a machine nesting it) on.
  MachineClock& clock();
  /// Standalone: sets the pouring edge and runs the machine to its end on clock(); returns
  /// result(). A controller runs one flow control (make a new one for the next).
  FlowControlResult run(Trace& trace);
  /// The outcome so far (final once the machine ended).
  FlowControlResult result() const;
  /// The skills' shared state (monitor, limits, shaking records).
  const FlowSkillContext& context() const;
  /// The selector in use (the request's or the controller's own).
  const SkillSelector& selector() const;
  /// The request.
  const FlowControlRequest& request() const noexcept { return request_; }

private:
  struct Impl;
  FlowControlRequest request_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
