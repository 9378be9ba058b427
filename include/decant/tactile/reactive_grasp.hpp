#pragma once
// The phase-based reactive grasp of seed 002 §3.3 for a 3-finger, 2-phalanx hand with a tactile
// matrix per phalanx: make_contact (proximal, then distal), load, lift/hold, place (a force monitor
// on the arm detects the support surface), unload. Each phalanx runs the bang-bang pressure loop of
// seed 002 Fig. 4: joint velocity = v while the highest tactel is below P_ref, else 0. Additions of
// ours (seed 002 §5 lists them as future work): a stalled joint counts as stopped, a pad force read
// from the motor stops a phalanx whose contact the matrix cannot see, and a slip seen
// as a shift of the strongest region's centroid during lift/hold raises the load reference (by
// re-running load, or continuously with the PR2 gripper controller's rule of REFERENCE §4).

#include "decant/tactile/sensor_monitor.hpp"
#include "decant/tactile/tactile_image.hpp"

#include <array>
#include <limits>
#include <optional>

namespace decant {

/// Phalanges of the hand: finger f's proximal is 2f, its distal 2f + 1 (thumb is finger 0).
inline constexpr int kPhalanges = 6;
/// ReactiveGraspInput::joint_effort of a hand that reports no motor force.
inline constexpr double kNoEffort = std::numeric_limits<double>::quiet_NaN();

/// Phases of seed 002 Fig. 3.
enum class GraspPhase {
  MakeContactProximal,  ///< proximal phalanges close until contact
  MakeContactDistal,    ///< distal phalanges close until contact
  Load,                 ///< every phalanx regulates to the load pressure
  LiftHold,             ///< the arm lifts and holds
  Place,                ///< the arm lowers until the force monitor sees the support
  Unload,               ///< the hand opens
  Done,                 ///< released
};

/// Lower-case name of a phase.
const char* toString(GraspPhase phase);

/// What the load phase's bang-bang loop compares with its reference.
enum class LoadMeasure {
  PeakPressure,  ///< seed 002 Fig. 4: the highest tactel against load_threshold
  RegionForce,   ///< ours: the strongest region's F = P * A against load_force (soft objects with
                 ///< wide contacts never reach a peak-pressure reference within the motor limit)
};

/// How lift/hold reacts to a detected slip.
enum class SlipResponse {
  ForceGrowth,  ///< REFERENCE §4 (PR2 gripper controller): while slip persists the load reference grows
                ///< slip_growth_per_ms per millisecond up to max_load_*; the hand follows it during lift/hold
  Reload,       ///< ours (earlier): the arm stops, the reference is multiplied by load_increase, load runs again
};

/// Configuration of ReactiveGrasp (tactel values are 12-bit counts, 4095 = 250 kPa).
struct ReactiveGraspParameters {
  /// P_ref of make_contact [counts] (~3 kPa, eight times the simulated tactel noise).
  int contact_threshold = 50;
  /// make_contact also stops a phalanx whose strongest region carries this force [N].
  double contact_force = 0.3;
  /// Ours (seed 002 §5 asks for contacts the matrices cannot see): where the hand reports a pad
  /// force from its motor (ReactiveGraspInput::joint_effort), a phalanx also stops once that force
  /// exceeds the phase's region-force reference (contact_force, load_force) by this margin [N]:
  /// four standard deviations of the simulated motor estimate, so noise alone does not stop it.
  double effort_margin = 1.0;
  /// Which quantity load regulates.
  LoadMeasure load_measure = LoadMeasure::RegionForce;
  /// P_ref of load for PeakPressure [counts] (~37 kPa).
  int load_threshold = 600;
  /// Largest load reference the slip reaction may reach [counts] (~150 kPa).
  int max_load_threshold = 2400;
  /// Load reference per phalanx for RegionForce [N].
  double load_force = 0.8;
  /// Largest load_force the slip reaction may reach [N].
  double max_load_force = 8.0;
  /// Ours: load closes a phalanx at most this far beyond where make_contact stopped it [rad], so a
  /// soft object whose wide, faint contact the matrices under-read is not squeezed to the motor
  /// limit; each slip reaction widens it by load_increase.
  double load_travel = 0.04;
  /// Factor applied to the load reference on each slip (SlipResponse::Reload).
  double load_increase = 1.5;
  /// What a detected slip does (Reload stays the default: ForceGrowth measured worse on
  /// `decant bench tactile`, see docs/tactile.md).
  SlipResponse slip_response = SlipResponse::Reload;
  /// SlipResponse::ForceGrowth: relative growth of the load reference per millisecond of persisting
  /// slip (REFERENCE §4, PR2 gripper controller: 0.2 % per ms); capped by max_load_threshold /
  /// max_load_force, the grasp's damage-safe limits. load_travel grows in the same proportion.
  double slip_growth_per_ms = 0.002;
  /// Joint closing speed of make_contact [rad/s].
  double contact_speed = 0.4;
  /// Joint speed of the load loop [rad/s] (slower: pressure builds quickly once in contact).
  double load_speed = 0.15;
  /// Opening speed of unload [rad/s].
  double open_speed = 0.8;
  /// A commanded joint that moved less than stall_motion [rad] in stall_time [s] counts as stopped.
  double stall_time = 0.15;
  /// See stall_time.
  double stall_motion = 0.005;
  /// Every joint stopped for this long ends load [s].
  double settle_time = 0.1;
  /// Arm lifting speed [m/s] and height [m] of lift/hold. The height counts from where the latest
  /// lift began: after a slip reaction the lift starts over (ours), since the pads may have slid
  /// along an object that never left the support, and the travel before the slip lifted nothing.
  double lift_speed = 0.05;
  /// See lift_speed.
  double lift_height = 0.05;
  /// Hold time after lifting [s].
  double hold_time = 0.5;
  /// Centroid shift [tactels] of a phalanx's strongest region, relative to the start of the lift,
  /// that counts as slip.
  double slip_shift = 0.6;
  /// Consecutive frames the shift must persist to count as slip (noise on faint contacts).
  int slip_confirm = 3;
  /// Arm lowering speed in place [m/s].
  double place_speed = 0.03;
  /// Force monitor: a drop of the wrist's vertical load by this much [N] is the support contact.
  double place_force_drop = 0.5;
  /// When false, place and unload are skipped: the grasp ends after lift/hold (seed 002 §4.2's protocol).
  bool place_and_unload = true;
};

/// One tick of sensor input.
struct ReactiveGraspInput {
  /// Time [s].
  double time = 0.0;
  /// Tactile frames, phalanx order (proximal 14x6, distal 13x6).
  std::array<TactileImage, kPhalanges> images;
  /// Joint positions [rad], phalanx order.
  std::array<double, kPhalanges> joints{};
  /// True where a joint is at its closing limit.
  std::array<bool, kPhalanges> at_limit{};
  /// Normal force on each phalanx's pad estimated from its motor current [N], phalanx order; NaN
  /// where the hand reports none (then only the matrices, stalls and limits stop a phalanx).
  std::array<double, kPhalanges> joint_effort{kNoEffort, kNoEffort, kNoEffort, kNoEffort, kNoEffort, kNoEffort};
  /// Vertical load on the wrist force sensor [N] (the arm's force monitor).
  double wrist_load = 0.0;
  /// Arm height above the start of the lift [m].
  double arm_height = 0.0;
};

/// One tick's commands.
struct ReactiveGraspCommand {
  /// Joint velocities [rad/s], positive closes.
  std::array<double, kPhalanges> joint_velocity{};
  /// Arm vertical velocity [m/s].
  double arm_velocity = 0.0;
  /// Phase after this tick.
  GraspPhase phase = GraspPhase::MakeContactProximal;
  /// Worst tactile frame status; while not Ok the hand does not close further.
  SensorStatus status = SensorStatus::Ok;
  /// True on a tick where slip was detected.
  bool slip = false;
};

/// Seed 002's reactive grasp as a state machine fed by the executive at the tactile frame rate.
class ReactiveGrasp {
public:
  /// A grasp; throws InvalidArgument for non-positive speeds or thresholds outside (0, 4095].
  explicit ReactiveGrasp(ReactiveGraspParameters parameters = {});
  /// One tick.
  ReactiveGraspCommand update(const ReactiveGraspInput& input);
  /// The current phase.
  GraspPhase phase() const noexcept { return phase_; }
  /// The peak-pressure load reference in use [counts] (raised by slip reactions).
  int loadThreshold() const noexcept { return load_threshold_; }
  /// The region-force load reference in use [N] (raised by slip reactions).
  double loadForce() const noexcept { return load_force_; }
  /// Slip reactions so far (Reload: load re-runs; ForceGrowth: onsets of a persisting slip).
  int slipReactions() const noexcept { return slip_reactions_; }
  /// Factor by which slip has raised the load reference so far (1 without slip).
  double loadScale() const noexcept { return load_scale_; }
  /// Time the current phase began [s].
  double phaseStart() const noexcept { return phase_start_; }
  /// Arm height where the current lift began [m] (0, or where the latest slip reaction struck).
  double liftBase() const noexcept { return lift_base_; }
  /// The configuration.
  const ReactiveGraspParameters& parameters() const noexcept { return parameters_; }

private:
  void enter(GraspPhase phase, double time);
  bool stalled(int phalanx, const ReactiveGraspInput& input);
  void growLoad(double elapsed);
  void bangBang(const ReactiveGraspInput& input, int threshold, double force, double speed, bool proximal, bool distal,
                ReactiveGraspCommand& command, bool& all_stopped);

  ReactiveGraspParameters parameters_;
  std::array<SensorMonitor, kPhalanges> monitors_;
  GraspPhase phase_ = GraspPhase::MakeContactProximal;
  double phase_start_ = 0.0;
  bool started_ = false;
  int load_threshold_ = 0;
  double load_force_ = 0.0;
  int slip_reactions_ = 0;
  double load_scale_ = 1.0;
  double last_tick_time_ = 0.0;
  bool slipping_ = false;
  std::array<double, kPhalanges> stall_reference_{};
  std::array<double, kPhalanges> stall_since_{};
  std::array<bool, kPhalanges> stopped_{};
  std::array<double, kPhalanges> contact_joint_{};
  double load_travel_ = 0.0;
  double stopped_since_ = -1.0;
  std::array<std::optional<std::pair<double, double>>, kPhalanges> lift_centroid_;
  double hold_since_ = -1.0;
  double lift_base_ = 0.0;
  int slip_frames_ = 0;
  double place_reference_load_ = 0.0;
};

}  // namespace decant
