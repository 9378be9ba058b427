#pragma once
// The whole pouring procedure (seed 001 §5.3, Fig. 7 "Pouring"): Preparation (plangrasp,
// pregrasp, grasp, planpour, regrasp when no pouring location exists, prepour), Flow Ctrl, and
// Post Proc (postpour, release, postgrasp), as nested state machines on the robot interface.
// Planning happens in the states that need it; every motion is planned from the robot's current
// joints. Assessments after each motion follow REFERENCE §1's rules: a failed pre-grasp or grasp
// motion, or a collision after grasping, poisons the grasp; a failed pre-pour, flow control or
// post-pour poisons the pouring location; a second re-grasp poisons the re-grasp; a failed motion
// sends the procedure back to the planning state it came from (at most max_attempts times). A
// finished pour stores every plan it used as an experience (seed 001 §7.4).
//
// Ours beyond the seed: the source is lifted lift_height off the table after grasping and put
// down from lift_height above its place (the contact with the table is allowed only on those two
// short paths), and it is put back where it was grasped (after a re-grasp: where it was put). A
// source that leaves the hand while held (the robot no longer holding it after a motion: it
// slipped from the grip) fails the pour at once as an execution failure (a lost grasp) with the
// motion's reason: no retry, since no plan starts from where it fell and the same grip would lose
// it again, and nothing is poisoned, since the grip lost it, not a plan.

#include "decant/learners/experience_store.hpp"
#include "decant/learners/online_parameter_learner.hpp"
#include "decant/learners/skill_selection.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/ompl_parameters.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/regrasp_planner.hpp"
#include "decant/planners/spreading_planner.hpp"
#include "decant/skills/flow_controller.hpp"
#include "decant/skills/robot_interface.hpp"
#include "decant/skills/state_machine.hpp"
#include "decant/skills/trace.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant {

/// Named parameters of the procedure; the planners' and flow control's own structs inside.
struct PouringParameters {
  GraspParameters grasp;            ///< Grasp planner (REFERENCE §1).
  PourParameters pour;              ///< Pouring-location planner (REFERENCE §1).
  PathParameters path;              ///< Hermite path planner (REFERENCE §1).
  OmplParameters ompl;              ///< The joint-space fallback.
  PathMethod path_method = PathMethod::Auto; ///< Hermite first, OMPL when no spline is valid.
  RegraspParameters regrasp;        ///< Re-grasp planner (REFERENCE §1).
  SpreadingParameters spreading;    ///< Spreading pattern (seed 001 §7.3).
  FlowControlParameters flow;       ///< Flow control (REFERENCE §2).
  int max_attempts = 3;             ///< Ours: plan-and-move attempts of each preparation stage.
  int max_regrasps = 1;             ///< Re-grasps per pour; needing another is a failure (REFERENCE §1).
  double lift_height = 0.05;        ///< Ours: lift after grasping, and height above the place before putting down [m].
  double put_clearance = 0.003;     ///< Ours: the source is released this far above its place, so it never presses into the table [m].
  double plan_time_limit = 10.0;    ///< Ours: wall-clock deadline of each planner query [s].
  /// Ours: when set, the grasp closes with this force through RobotInterface::gripWithForce [N]
  /// (a force-controlled hand holding a cup that a planned width would crush or let slip) instead
  /// of to the grasp plan's close_opening.
  std::optional<double> grip_force;
  /// Ours: beyond the seed's pouring-location check, the tipping about the edge is checked in the
  /// planning world (IK and collisions in tilt_check_step steps, up to turned over). Flow control
  /// may need the tilt where fill minus target would flow out (the onset controller's prediction,
  /// a granular material's angle of repose included) plus tilt_margin, or turned over when the
  /// material may jam (opening below jam_ratio grains; neededPourTilt); when the arm or the scene
  /// stops the tipping before that, or when no location at a height is free of collisions (a tall
  /// source tipped over a flat receiver reaches below the table), the pouring location is planned
  /// again raise_step higher, up to max_raise, and the plan that serves the need best is kept
  /// (bottles are poured turned over, seed 001 §8.1.2); a height the arm cannot reach at all ends
  /// the rising, and so does one where no attempt found a tipping axis the wrist can roll about
  /// (failedOnOrientationOnly: no height changes that, a re-grasp may). Flow control never tilts
  /// beyond the checked tilt.
  double tilt_check_step = 0.02;    ///< [rad] (near the arm's steps under flow control, so both IK paths agree).
  double tilt_margin = 0.3;         ///< [rad].
  double jam_ratio = 5.0;           ///< Opening / grain below which a material may jam (REFERENCE §5).
  double raise_step = 0.04;         ///< [m].
  double max_raise = 0.15;          ///< [m].
  int pour_attempts_per_raise = 2;  ///< Pouring locations planned per height (new seeds, the first warm-started).
  int pour_arm_candidates = 8;      ///< Other arm configurations at the pouring pose tried when the tipping falls short.
  /// Ours: the source is carried to the pouring location tilted by its initial pouring angle
  /// (REFERENCE §1); that angle is capped at the tilt where the amount held would start to flow
  /// (InnerVolume::onsetTilt, the lowest over tipping directions) minus onset_margin, so that
  /// nothing pours on the way there and back.
  double onset_margin = 0.1;        ///< [rad].
  double min_initial_angle = 0.1;   ///< The cap never goes below this [rad].
  /// (Paths carrying the source are planned with that tilt, or their start's and target's tilts when
  /// larger, as PathRequest::max_source_tilt.)
  /// Ours: a mouth whose centre lies more than this share of the inner radius off the container's
  /// axis (a soda can's opening) pours over its outer rim only: the pouring location's source
  /// window is narrowed to +-offcentre_window about the direction of the mouth's offset (after a
  /// re-grasp that still leaves no such location, the full window is tried before giving up).
  double offcentre_share = 0.3;
  double offcentre_window = 0.5;    ///< [rad].
  /// Ours: a planned approach or lowering starts from the current joints when they are at most this
  /// far from its first waypoint (any joint) [rad]; farther off, the motion is planned afresh.
  double max_rebase_offset = 0.05;
  /// Ours: a robot standing at most this far from where its last trajectory ended (any joint)
  /// [rad] plans from that end. The planned state was checked clear of everything by the padded
  /// planning world; the measured one differs by the drives' tracking error (a physical arm sags
  /// by 1e-4 to 1e-3 rad under load), which can put a hand resting by the table inside the
  /// padding and make the next plan's start "in collision". Within the executors' own start
  /// tolerance (1e-3 rad), so the plan's first waypoint is still accepted.
  double snap_to_planned = 1e-3;
};

/// True when `material` may jam in `source`'s opening: grains (not a liquid) with the opening
/// narrower than `jam_ratio` grain diameters (REFERENCE §5).
bool mayJam(const ContainerModel& source, const MaterialModel& material, double jam_ratio);

/// The tilt flow control may need from `plan`'s pouring location, which the procedure checks
/// before it pours (PouringParameters::tilt_margin): turned over (turnOverTilt) when the material
/// may jam, else the onset controller's prediction (parameters.flow.onset, the angle of repose
/// included) for the `fill` [kg] less `target` [kg] still held, plus tilt_margin; at most turned
/// over [rad].
double neededPourTilt(const ContainerModel& source, const MaterialModel& material, const PourPlan& plan, double fill,
                      double target, const PouringParameters& parameters);

/// One pouring task.
struct PouringRequest {
  double target_amount = 0.0;       ///< a_trg: material to pour into the receiver [kg] (> 0).
  double max_flow_duration = 60.0;  ///< t_max of flow control [s] (> 0).
  MaterialModel material;           ///< What the source holds.
  std::optional<double> known_fill; ///< Material in the source [kg], when the executive knows it.
  bool spreading = false;           ///< Spread over the receiver's mouth polygon (seed 001 §5.4) instead of pouring.
  bool use_onset = true;            ///< The onset controller in tipping (false: the seed's plain tipping).
  ExperienceStore* store = nullptr; ///< Warm starts and poison; plans and outcomes are stored here (null: none).
  SkillSelector* selector = nullptr;            ///< Skill-selection state for this (container, material); null: fresh.
  OnlineParameterLearner* phi_learner = nullptr;///< Shaking-B axis learner; null: phi fixed at pi/4.
  std::uint64_t seed = 0;           ///< Seeds every planner query (each query gets its own child seed).
  const std::atomic<bool>* cancel = nullptr; ///< Raised by another thread: planner queries stop at their next evaluation.
  std::function<void(const TraceEntry&)> on_state; ///< Called with each state visit as it ends (progress); may be empty.
};

/// Broad class of a procedure's failure (the success benchmark's columns).
enum class PouringFailure {
  None,          ///< It succeeded.
  Planning,      ///< A planner found no valid plan (after the allowed attempts).
  Execution,     ///< A motion failed (collision, lost grasp) after the allowed attempts.
  FlowControl,   ///< Flow control ended without the target (t_max, or a fault while pouring).
  InvalidRequest,///< The request contradicts the situation.
};

/// Name of a failure class ("none", "planning", "execution", "flow_control", "invalid_request").
const char* toString(PouringFailure failure);

/// How one pour went.
struct PouringResult {
  bool success = false;             ///< The whole procedure ran and the target amount was reached.
  PouringFailure failure = PouringFailure::None;
  std::string failed_state;         ///< "machine/state" where it failed ("" on success).
  std::string reason;               ///< One line for people.
  double poured = 0.0;              ///< The robot's amount reading at the end minus at the start [kg] (a tared scale).
  double duration = 0.0;            ///< Robot-clock duration [s].
  double plan_ms = 0.0;             ///< Planning wall time summed over all queries [ms].
  int regrasps = 0;                 ///< Re-grasps executed.
  std::vector<std::string> poisoned;///< Planner ids given a bad example, in order.
  FlowControlResult flow;           ///< Flow control's own result (when it ran).
  Trace trace;                      ///< Every state visit.
};

/// The pouring procedure on one robot, for one situation.
class PouringProcedure {
public:
  /// A procedure for `situation` (the perception of the scene at the start: joints, containers,
  /// nothing held) planned in `context`; robot and context must outlive it. Throws
  /// InvalidArgument naming the field ("request.target_amount", "situation.source_in_tool", ...).
  PouringProcedure(RobotInterface& robot, PlannerContext& context, const Situation& situation, PouringRequest request,
                   PouringParameters parameters = {});
  ~PouringProcedure();
  PouringProcedure(const PouringProcedure&) = delete;
  PouringProcedure& operator=(const PouringProcedure&) = delete;

  /// Runs the whole procedure on the robot's clock and returns what happened.
  PouringResult run();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
