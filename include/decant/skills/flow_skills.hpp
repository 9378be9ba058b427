#pragma once
// The flow-control skills of seed 001 §5.2 (Fig. 7; seed 003 §II) as state machines: tipping
// (To Init, Find Flow, Pour, Stop), shaking A (To Max, then shakeA()), shaking B(phi) (tilt until
// flow, then shakeB(phi)) and tapping (tilt and vibrate with elapsed timers), each with the Common
// stop condition (target amount a_trg or t_max), tipping's patience noflowin(5) and shaking's jam
// detection noflowin(2) (REFERENCE §2). A FlowSkillContext holds what the machines share: the
// robot, the flow monitor, the goal, the tilt limits, the shaking state and the composed
// velocity command; FlowClock is the clock the machines run on.
//
// Conventions:
// - The pour edge is given as PourPlan::source_edge; the robot tips about tippingFrame() of it
//   (the same edge point, turned half a turn about z so that positive rotations pour).
// - theta is the robot's pouringAngle() about that frame's x axis, 0 at flow control's start
//   (the pouring location, initial pouring angle included); it never goes below 0, and never above
//   the tilt limit: the upside-down tilt (seed 001 §5.2.1's theta_max), lowered to where the arm
//   refused to tilt further (a velocity step refused with reason "ik" or "blocked" is the limit).
// - Shaking and tapping displacements are one-sided: the edge leaves its start position along the
//   stroke direction taken in its rising sense and comes back, A/2 (1 - cos(2 pi t / T)), so the
//   edge never goes below its start height and shaking never drives the source into the receiver.
//   The edge is position-tracked along the profile (the velocity command of each control step
//   reaches the profile's next point), so refused or imprecise steps do not accumulate; a stop
//   request lets the current stroke finish.
// - Shaking bouts last the 3 s shaking timer (REFERENCE §2), rounded up to whole strokes; shaking
//   B draws phi right before a bout and reports 100 * da / dt right after it (seed 001 §6.3).
//   shakeB(phi) moves along [sin phi, 0, -cos phi] in the source frame (seed 001 §5.2.2). The
//   seed's source frames have x towards the pouring side; our container frames may turn freely
//   about their axis, so x is taken as the container's downhill side at the bout's start (the
//   world's down projected on the container's x-y plane, towards the lip), as the flow model does.
//   Without flow, shaking B's Find Flow stops past the predicted onset (shake_b_past_onset) rather
//   than tilting on to the limit: a jammed bottle shows no flow to stop at.
// - The arm may refuse a velocity step ("ik"; a collision guard in front of it, "blocked"; see
//   FlowClock and noteRefusal()); that is a limit the skills respect, not a failure. A "collision" (or any other refusal) fails flow control.
// - Tapping (seed 001 §5.2.3) used the PR2's second gripper to tap the source (rtotap(), vibrate(),
//   rtoinit()). Our robots have one arm, so the tap is emulated by short vertical impulses of the
//   holding arm itself through the edge velocity (one-sided, a few millimetres, a tenth of a
//   second, twice a second): rtotap() and rtoinit() have nothing to move and only mark the states.
// - Standalone machines (SkillMode::Standalone) carry the Common stop condition and a Stop state
//   (back to theta = 0, then [END]; a stop on the target that checkStop() finds premature goes
//   back to the skill's Find Flow, To Max or Tilt state); under the flow controller
//   (SkillMode::Nested, seed 001 §5.2.4) their Stop is removed and their terminal conditions go
//   to [END], i.e. back to the controller's selection, and the controller's own Common condition
//   pre-empts them.

#include "decant/core/pose.hpp"
#include "decant/core/units.hpp"
#include "decant/learners/online_parameter_learner.hpp"
#include "decant/skills/flow_monitor.hpp"
#include "decant/skills/onset_controller.hpp"
#include "decant/skills/robot_interface.hpp"
#include "decant/skills/state_machine.hpp"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// Named constants of the flow-control skills; REFERENCE §2 unless marked ours.
struct FlowSkillParameters {
  double control_step = 0.02;                ///< Control step [s], REFERENCE §2.
  double max_tilt_velocity = 0.1 * kPi;      ///< theta-dot_max [rad/s], REFERENCE §2 (+-0.1 pi rad/s).
  double pour_tilt_velocity = 0.025 * kPi;   ///< Ours: Pour's tilt velocity while no flow is observed (seed 001 §5.2.1 Phase 2 "slows down") [rad/s].
  double pour_hold_flow = 0.02;              ///< Ours: Pour holds theta while the observed flow is at least this many receiver capacities per second, and tilts on below it (a dying trickle is no pour).
  double tipping_patience = 5.0;             ///< Tipping's noflowin(5) [s], REFERENCE §2.
  double shaking_timer = 3.0;                ///< One shaking bout [s], REFERENCE §2.
  double jam_detection = 2.0;                ///< Shaking's noflowin(2) [s], REFERENCE §2.
  double shake_a_frequency = 2.5;            ///< Shaking A strokes per second [Hz], REFERENCE §2.
  double shake_a_stroke = 0.08;              ///< Shaking A vertical stroke [m], REFERENCE §2.
  double shake_b_frequency = 2.5;            ///< Shaking B strokes per second [Hz], REFERENCE §2.
  double shake_b_stroke = 0.032;             ///< Shaking B stroke along its axis [m], REFERENCE §2.
  double shake_b_past_onset = 0.3;           ///< Ours: with an onset prediction and no flow seen, shaking B starts this far past the predicted onset (where a jam sits; docs/flow_model.md fits seed 001 Table 2 there) instead of at the tilt limit [rad].
  double tap_tilt_velocity = 0.05;           ///< Ours: tapping's tilt velocity between taps [rad/s].
  double tap_tilt_time = 0.5;                ///< Ours: tapping tilts this long (elapsed) before tapping again [s].
  double tap_duration = 1.5;                 ///< Ours: tapping taps this long (elapsed) before tilting on when no flow comes [s].
  double tap_stroke = 0.006;                 ///< Ours: one tap impulse's vertical stroke [m].
  double tap_impulse = 0.1;                  ///< Ours: one tap impulse's duration [s].
  double tap_interval = 0.5;                 ///< Ours: a tap impulse starts every this [s].
  double max_vibration_speed = 1.0;          ///< Ours: cap of the edge speed while tracking a stroke [m/s].
  double min_phi_bout = 0.5;                 ///< Ours: a shaking-B bout shorter than this reports no score (reportFailure) [s].
  double angle_tolerance = 1e-3;             ///< Ours: theta within this of 0 or the limit counts as there [rad].
  int max_back_refusals = 50;                ///< Ours: refused back-rotation steps in a row (1 s) that fail flow control.
  double escape_rise = 0.005;                ///< Ours: each refused back-rotation step lifts the edge this much in one control step instead, and raises head control's target as much [m].
  double max_escape_rise = 0.1;              ///< Ours: back-rotation refusals lift the edge at most this much in all before they fail flow control [m].
  double settle_time = 0.3;                  ///< Ours: after a stop on the target, the stream has settled once no flow was seen this long, and the predicted arrival is this long past [s].
  double resume_shortfall = 0.01;            ///< Ours: a settled reading more than this share of the receiver's capacity mass below the target makes a stop on the target premature (checkStop()) [-].
  double sensor_lag = 0.0;                   ///< Ours: the time constant of the amount sensor's first-order lag [s] (a scale's settling, from its datasheet or a step test); the stop counts flow x sensor_lag as landed but not yet read.
  FlowMonitorParameters monitor;             ///< Flow detection.
};

/// The Common stop condition's goal (seed 001 Fig. 7).
struct FlowGoal {
  double target_amount = 0.0;  ///< a_trg: material to pour into the receiver, counted from the reading when flow control began [kg].
  double max_duration = 60.0;  ///< t_max since flow control started [s].
};

/// What the skills know about the pour.
struct FlowSkillSetup {
  Pose source_in_tool = Pose::Identity();   ///< The source in the tool frame (how it is held).
  Pose edge_in_source = Pose::Identity();   ///< The pour edge in the source frame as PourPlan::source_edge (tipping about tippingFrame(edge_in_source)'s x).
  double capacity_mass = 0.0;               ///< The receiver's capacity times the bulk density [kg] (scores).
  FlowGoal goal;                            ///< Target and t_max.
  double landing_height = 0.0;              ///< World z where the stream lands (the receiver's inner bottom) [m].
  std::optional<double> known_fill;         ///< Material held at the start when known [kg].
  std::shared_ptr<OnsetController> onset;   ///< Null: plain tipping (the seed's behaviour).
  OnlineParameterLearner* phi_learner = nullptr; ///< Learns shaking B's phi; null: fixed_phi.
  double fixed_phi = 0.25 * kPi;            ///< Shaking B's phi without a learner [rad] (seed 001 §8.1.2: pi/4).
  /// A tilt known beforehand not to be exceeded (e.g. where planning found the arm or the scene
  /// stops the tipping) [rad]; it bounds tiltLimit() from the start, as an arm refusal would.
  std::optional<double> tilt_limit;
};

/// One-sided periodic edge displacement s(t) = stroke/2 (1 - cos(2 pi w / cycle)) for
/// w = t mod period < cycle, else 0, along a world direction.
struct Vibration {
  Vec3 direction = Vec3::UnitZ();  ///< World unit direction, taken in its rising sense.
  double stroke = 0.0;             ///< Peak displacement [m].
  double cycle = 0.4;              ///< Duration of one stroke [s].
  double period = 0.4;             ///< A stroke starts every period [s] (>= cycle).
  /// Displacement t [s] after the start [m].
  double displacement(double t) const;
};

/// One reported shaking-B bout.
struct PhiReport {
  double phi = 0.0;      ///< The axis angle used [rad].
  double score = 0.0;    ///< 100 * (da / capacity mass) / dt.
  double seconds = 0.0;  ///< The bout's duration [s].
};

/// Which skill is shaking the edge (none, shaking A, shaking B, tapping).
enum class ShakeKind { None, ShakingA, ShakingB, Tapping };

/// Where flow control stands after a Common stop (FlowSkillContext::checkStop()).
enum class StopCheck {
  Settling,  ///< Stopped on the target; material may still arrive.
  Settled,   ///< Nothing more to wait for: the settled reading holds the target, or the stop was on t_max.
  Short,     ///< Stopped on the target, and the settled reading fell short of it: the stop was premature.
};

class FlowClock;

/// State shared by the skill machines of one flow control.
class FlowSkillContext {
public:
  /// A context for `robot` (which must outlive it); throws InvalidArgument naming "setup.FIELD" or
  /// "parameters.FIELD" for non-finite or out-of-range values.
  FlowSkillContext(RobotInterface& robot, FlowSkillSetup setup, FlowSkillParameters parameters = {});
  ~FlowSkillContext();
  FlowSkillContext(const FlowSkillContext&) = delete;
  FlowSkillContext& operator=(const FlowSkillContext&) = delete;

  /// Starts flow control once (later calls do nothing): sets the pouring edge (theta = 0), resets
  /// the monitor, computes the upside-down tilt and starts the onset prediction.
  void begin();
  /// True once begin() ran.
  bool begun() const noexcept { return begun_; }
  /// Ends flow control (the machines call it at their [END]): the command is zeroed and FlowClock
  /// behaves like RobotClock again.
  void end();
  /// True between begin() and end().
  bool active() const noexcept { return begun_ && !ended_; }

  /// The robot.
  RobotInterface& robot() noexcept { return robot_; }
  /// The flow monitor.
  FlowMonitor& monitor() noexcept { return monitor_; }
  /// The setup.
  const FlowSkillSetup& setup() const noexcept { return setup_; }
  /// The parameters.
  const FlowSkillParameters& parameters() const noexcept { return parameters_; }
  /// The clock the machines run on (also the one to run a parent machine on; see FlowClock).
  FlowClock& clock() noexcept { return *clock_; }

  // ---- tilt ------------------------------------------------------------------------------------
  /// theta now [rad].
  double theta() const;
  /// The largest theta allowed now: min(upside-down tilt, the arm's refusal limit) [rad].
  double tiltLimit() const;
  /// The upside-down tilt (theta_max of seed 001 §5.2.1) [rad].
  double upsideDownTilt() const noexcept { return upside_down_; }
  /// True when theta is within angle_tolerance of tiltLimit().
  bool atTiltLimit();
  /// Robot time since which theta has stayed at its limit (+inf when not at it) [s].
  double atLimitSince();
  /// True once the arm refused to tilt further; the refused theta is then tiltLimit()'s bound.
  bool tiltLimited() const noexcept { return arm_limit_.has_value(); }
  /// Called by FlowClock when the robot refused a step with reason "ik" or "blocked" (a collision
  /// guard, CollisionGuardedRobot) at theta = `theta`; says
  /// whether flow control can carry on. The refused command tells what the arm cannot do: an
  /// edge motion (head height: that height becomes a floor or ceiling; spreading: the point is
  /// skipped; shaking or tapping: the strokes stop for this skill run) is dropped and the tilt
  /// kept; a pure tilt increase makes theta the arm's limit (the tilt is held); a refused
  /// back-rotation (something below the turning source: the table, a flat receiver's rim) lifts
  /// the edge instead for this step, and moves it back towards where begin() found it (the
  /// location whose tipping was checked), head control's target raised by escape_rise, and is retried;
  /// max_back_refusals in a row, or lifting beyond max_escape_rise, fail flow control.
  bool noteRefusal(double theta);
  /// How far refused back-rotations raised head control's target height [m].
  double headRaise() const noexcept { return head_raise_; }
  /// Called by FlowClock after every step the robot took.
  void noteStep() { back_refusals_ = 0; }
  /// Lowest edge height head-height control may command (where the arm refused to go lower) [m].
  std::optional<double> headFloor() const noexcept { return head_floor_; }
  /// Highest edge height head-height control may command [m].
  std::optional<double> headCeiling() const noexcept { return head_ceiling_; }
  /// True once since the last call when a spreading motion was refused (the point is to be skipped).
  bool takeSpreadingRefusal() noexcept { return std::exchange(spreading_refused_, false); }
  /// The largest theta seen [rad].
  double maxTheta() const noexcept { return max_theta_; }
  /// Commands d theta / dt = `velocity`, capped to theta-dot_max and kept within [0, tiltLimit()].
  void setTilt(double velocity);
  /// Turns toward `target` at up to `speed` [rad/s], landing on it (no overshoot).
  void tiltToward(double target, double speed);
  /// Find Flow's velocity now: theta-dot_max, or the onset controller's profile.
  double findFlowVelocity() const;
  /// Where shaking B's Find Flow stops tilting without flow: the tilt limit, or the predicted
  /// onset plus shake_b_past_onset when that is lower [rad].
  double shakeTilt() const;
  /// Re-predicts the onset for the mass held now (called on entering a Find Flow state).
  void prepareFindFlow();
  /// The material held now as far as known: the known fill minus what was poured, else the
  /// robot's estimate, else none [kg].
  std::optional<double> heldEstimate();

  // ---- edge motion -----------------------------------------------------------------------------
  /// The head-height / spreading thread's edge velocity (world) [m/s]; applied with the rest.
  void setHeadVelocity(const Vec3& velocity);
  /// Starts shaking A bouts (vertical, seed 001 §5.2.2).
  void startShakingA();
  /// Starts shaking B bouts (phi from the learner or fixed, along [sin phi, 0, -cos phi] in the source frame).
  void startShakingB();
  /// Starts tap impulses (the one-armed emulation of tapping).
  void startTapping();
  /// While shaking: ends a finished bout (shaking B reports it) and starts the next.
  void stepShaking();
  /// Ends shaking: shaking B reports the running bout; the current stroke finishes, then the edge rests.
  void stopShaking();
  /// True while a vibration moves the edge (including a finishing stroke).
  bool vibrating() const noexcept { return vibration_active_; }
  /// The skill shaking now.
  ShakeKind shakeKind() const noexcept { return shake_kind_; }
  /// The phi of the current (or last) shaking-B bout [rad].
  double currentPhi() const noexcept { return phi_; }
  /// Every shaking-B bout reported, in order.
  const std::vector<PhiReport>& phiReports() const noexcept { return phi_reports_; }
  /// Composes tilt, shaking and head velocities into one command and sends it to the robot.
  void apply();
  /// Zero velocity command (tilt, shaking and head).
  void halt();

  // ---- Common stop condition (seed 001 Fig. 7) ----------------------------------------------------
  /// True once the receiver holds a_trg: the amount poured since begin() (the reading less the
  /// reading then, so a scale's bias cancels) plus flow * sensor_lag (landed, not yet read) and,
  /// with the onset controller, the flow still to arrive, leadScale() * flow * leadTime(); flow is
  /// the larger of the short window's mean and the latest reading (a burst rises faster than the
  /// window follows).
  bool targetReached();
  /// True once t_max passed since begin().
  bool timeUp() const;
  /// Common: targetReached() or timeUp().
  bool commonStop();
  /// True when targetReached() fired (the reason of the last Common stop) and no later
  /// checkStop() found the settled reading short of the target.
  bool targetWasReached() const noexcept { return target_was_reached_; }
  /// Seconds of flow still to arrive after a stop now (onset controller; 0 without).
  double leadTime() const;
  /// After a Common stop: Settling while the stop was on the target and either the lead time
  /// predicted at the decision plus settle_time has not passed or flow was seen within the last
  /// settle_time. Then, decided once per stop on one reading, Short when it is more than
  /// resume_shortfall * capacity_mass below the target: the target no longer counts as reached,
  /// and leadScale() is multiplied by what arrived after the decision over what was predicted to
  /// (at most 1). Otherwise, and ever after until the next stop, Settled.
  /// (A prediction made while shaking a material that flows only when shaken is the usual case:
  /// the stream stops with the strokes, not with the turn back.)
  StopCheck checkStop();
  /// The factor on the predicted flow still to arrive: 1, lowered by premature stops.
  double leadScale() const noexcept { return lead_scale_; }

  /// Bookkeeping after time passed (monitor reading, max theta, limit timer); FlowClock calls it.
  void observe();

private:
  void startVibration(const Vibration& vibration, ShakeKind kind);
  void startBout();
  void endBout(bool report);
  Vec3 vibrationVelocity();
  Eigen::Matrix3d sourceRotation() const;

  RobotInterface& robot_;
  FlowSkillSetup setup_;
  FlowSkillParameters parameters_;
  FlowMonitor monitor_;
  std::unique_ptr<FlowClock> clock_;
  bool begun_ = false, ended_ = false;
  double start_time_ = 0.0;
  double upside_down_ = kPi;
  std::optional<double> arm_limit_;
  double max_theta_ = 0.0;
  bool at_limit_ = false;
  double at_limit_since_ = std::numeric_limits<double>::infinity();
  bool target_was_reached_ = false;
  double lead_scale_ = 1.0;
  double stop_time_ = 0.0, stop_amount_ = 0.0;  ///< When targetReached() last fired, and the reading then.
  double stop_arriving_ = 0.0, stop_lead_ = 0.0; ///< What it predicted still to arrive [kg], and within [s].
  bool stop_settled_ = false;                    ///< checkStop() has decided on the last stop.
  double last_onset_refresh_ = -std::numeric_limits<double>::infinity();

  double tilt_velocity_ = 0.0;
  Vec3 head_velocity_ = Vec3::Zero();
  double applied_tilt_ = 0.0;                 ///< The components of the last command sent.
  Vec3 applied_head_ = Vec3::Zero(), applied_vibration_ = Vec3::Zero();
  std::optional<double> head_floor_, head_ceiling_;
  bool spreading_refused_ = false, vibration_refused_ = false;
  int back_refusals_ = 0;
  double head_raise_ = 0.0;
  Vec3 edge_start_ = Vec3::Zero();   ///< The pouring edge's world position at begin() [m].

  ShakeKind shake_kind_ = ShakeKind::None;
  bool vibration_active_ = false, vibration_stopping_ = false;
  Vibration vibration_;
  Vec3 vibration_base_ = Vec3::Zero();
  double vibration_start_ = 0.0, bout_end_ = 0.0;
  double bout_start_time_ = 0.0, bout_start_amount_ = 0.0;
  bool bout_open_ = false;
  double phi_ = 0.25 * kPi;
  Eigen::VectorXd phi_candidate_;
  bool phi_pending_ = false;
  std::vector<PhiReport> phi_reports_;
};

/// The clock of flow control: the robot's time and wait(), where, while the context is active(), a
/// step the robot refuses with reason "ik" or "blocked" (the arm cannot, or a collision guard will
/// not, tilt further; the robot stayed where it was) is the tilt limit: the context remembers it, the rest of the step runs with the tilt held
/// (and, if refused again, with the edge still). Any other refusal ("collision", ...) stops the
/// clock, and with it the machine, as failed. Outside flow control it behaves like RobotClock, so
/// a machine that nests a flow-control machine can run on it throughout.
class FlowClock : public MachineClock {
public:
  /// The clock of `context` (which owns it).
  explicit FlowClock(FlowSkillContext& context) : context_(context) {}
  double now() const override;
  bool wait(double seconds) override;
  /// The result of the last refused step that stopped the clock (ok when none did).
  const MotionResult& lastFailure() const noexcept { return last_failure_; }
  /// Steps refused with reason "ik" or "blocked" so far.
  int refusals() const noexcept { return refusals_; }

private:
  FlowSkillContext& context_;
  MotionResult last_failure_;
  int refusals_ = 0;
};

/// Whether a skill machine runs on its own (Common and Stop included) or under the flow controller.
enum class SkillMode { Standalone, Nested };

/// Tipping (seed 001 §5.2.1, Fig. 7): "to_init", "find_flow", "pour" (and "stop" standalone).
std::shared_ptr<StateMachine> makeTipping(std::shared_ptr<FlowSkillContext> context, SkillMode mode = SkillMode::Standalone);
/// Shaking A (seed 001 §5.2.2): "to_max", "shake" (and "stop").
std::shared_ptr<StateMachine> makeShakingA(std::shared_ptr<FlowSkillContext> context, SkillMode mode = SkillMode::Standalone);
/// Shaking B(phi) (seed 001 §5.2.2): "find_flow", "shake" (and "stop").
std::shared_ptr<StateMachine> makeShakingB(std::shared_ptr<FlowSkillContext> context, SkillMode mode = SkillMode::Standalone);
/// Tapping (seed 001 §5.2.3, emulated with one arm): "to_tap", "tilt", "tap" (and "stop").
std::shared_ptr<StateMachine> makeTapping(std::shared_ptr<FlowSkillContext> context, SkillMode mode = SkillMode::Standalone);
/// The skill machine by name ("tipping", "shaking_a", "shaking_b", "tapping"); throws
/// InvalidArgument("name", ...) for another name.
std::shared_ptr<StateMachine> makeFlowSkill(const std::string& name, std::shared_ptr<FlowSkillContext> context,
                                            SkillMode mode = SkillMode::Standalone);
/// The names makeFlowSkill() knows, in the order of SkillSelector::flowControl() then "tapping".
const std::vector<std::string>& flowSkillNames();

}  // namespace decant
