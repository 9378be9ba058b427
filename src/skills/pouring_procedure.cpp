#include "decant/skills/pouring_procedure.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/collision/collision_request.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/planners/outcome.hpp"
#include "decant/planners/tipping_check.hpp"
#include "decant/skills/collision_guard.hpp"
#include "decant/skills/onset_controller.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <utility>

namespace decant {

const char* toString(PouringFailure failure) {
  switch (failure) {
    case PouringFailure::None: return "none";
    case PouringFailure::Planning: return "planning";
    case PouringFailure::Execution: return "execution";
    case PouringFailure::FlowControl: return "flow_control";
    case PouringFailure::InvalidRequest: return "invalid_request";
  }
  return "unknown";
}

namespace {

/// Tilt allowed beyond a path's start and target tilts, for IK tolerance [rad].
constexpr double kTiltSlack = 0.02;

/// A tool pose moved vertically by dz.
Pose raised(const Pose& pose, double dz) {
  Pose out = pose;
  out.translation().z() += dz;
  return out;
}

}  // namespace

/// The procedure's clock: the robot's, except while flow control runs, whose own clock turns the
/// arm's refusals to tilt further into the tilt limit (FlowController::clock()).
class ProcedureClock : public MachineClock {
public:
  explicit ProcedureClock(RobotInterface& robot) : robot_(robot) {}
  double now() const override { return robot_.time(); }
  bool wait(double seconds) override {
    if (flow_ != nullptr) return flow_->clock().wait(seconds);  // flow control keeps its own (FlowControlResult::failure)
    const MotionResult r = robot_.wait(seconds);
    if (!r.ok) stopped_ = r.reason;
    return r.ok;
  }
  /// Flow control's clock takes over while `flow` is set (null: the robot's again).
  void delegateTo(FlowController* flow) { flow_ = flow; }
  /// Why the robot last stopped a wait of this clock's own ("" when none did).
  const std::string& stopped() const noexcept { return stopped_; }

private:
  RobotInterface& robot_;
  FlowController* flow_ = nullptr;
  std::string stopped_;
};

/// The procedure's state: its plans, the perception it keeps up to date, and the machines.
struct PouringProcedure::Impl {
  RobotInterface& robot;
  PlannerContext& context;
  Situation situation;     ///< Perception: containers and scene; joints and holding read from the robot.
  PouringRequest request;
  PouringParameters parameters;
  ProcedureClock clock;
  RandomStream seeds;
  PouringResult result;

  // Plans and the requests (situation and parameters) they were made for: what storing an
  // outcome or poisoning needs (describeProblem), no collision world.
  GraspPlan grasp;
  GraspRequest grasp_request;
  PourPlan pour;
  PourRequest pour_request;        ///< The situation and parameters of the kept pouring location.
  double pour_tilt = -1.0;         ///< The tilt the kept pouring location was checked to reach [rad] (< 0: unchecked).
  RegraspPlan regrasp;
  RegraspRequest regrasp_request;
  bool regrasp_used = false;
  /// Hermite paths executed successfully: their request and plan (stored on success).
  struct PathRecord {
    PathRequest request;
    PathPlan plan;
  };
  std::vector<PathRecord> paths;
  std::vector<Vec3> spreading_points;
  JointTrajectory last_trajectory;  ///< The last motion executed.
  JointTrajectory lift;             ///< The lift off the table after the grasp (reversed to put the source back).
  std::unique_ptr<CollisionGuardedRobot> guard;  ///< Flow control's robot: the robot behind a collision guard.
  std::unique_ptr<FlowController> flow;
  Pose place_source_pose;  ///< Where the source goes back to.
  int grasp_attempts = 0, pour_attempts = 0;
  std::string next;        ///< The state the last action chose.
  std::shared_ptr<StateMachine> top, preparation, post;

  Impl(RobotInterface& r, PlannerContext& c, const Situation& s, PouringRequest q, PouringParameters p)
      : robot(r), context(c), situation(s), request(std::move(q)), parameters(std::move(p)), clock(r),
        seeds(request.seed), place_source_pose(s.source_pose) {
    capInitialAngle();
  }

  /// Caps the source's initial pouring angle below the onset of flow for the amount held (see
  /// PouringParameters::onset_margin): the lowest onset over tipping directions, upright start.
  void capInitialAngle() {
    double& angle = situation.source.initial_pouring_angle;
    angle = std::min(angle, std::max(parameters.min_initial_angle, spillFreeTilt()));
  }

  /// The tilt from upright, in any direction, up to which the material held now does not flow:
  /// the lowest onset over tipping directions minus onset_margin [rad].
  double spillFreeTilt() const {
    const InnerVolume volume(situation.source);
    std::optional<double> held = robot.heldMaterialMass();
    if (!held && request.known_fill) held = std::max(0.0, *request.known_fill - robot.pouredAmount());
    const double mass = held.value_or(volume.capacity() * request.material.bulk_density);
    const double v = mass / request.material.bulk_density;
    double onset = kPi;
    constexpr int kDirections = 12;
    for (int k = 0; k < kDirections; ++k) {
      const double a = 2.0 * kPi * k / kDirections;
      onset = std::min(onset, volume.onsetTilt(v, Eigen::Matrix3d::Identity(), Vec3(std::cos(a), std::sin(a), 0.0)));
    }
    return onset - parameters.onset_margin;
  }

  // ---- Perception and planning helpers ---------------------------------------------------------

  /// The situation now: the robot's joints and gripper, the source held or where it stands.
  Situation now() const {
    Situation s = situation;
    s.joints = robot.jointPositions();
    if (!last_trajectory.positions.empty() &&
        (last_trajectory.positions.back() - s.joints).cwiseAbs().maxCoeff() <= parameters.snap_to_planned)
      s.joints = last_trajectory.positions.back();
    s.gripper_opening = robot.gripperOpening();
    if (!robot.holding()) s.source_in_tool.reset();
    return s;
  }

  /// The wall-clock limit of one planning call started now (parameters.plan_time_limit).
  std::chrono::steady_clock::time_point planningDeadline() const {
    return std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(parameters.plan_time_limit));
  }

  StackRequest stack() {
    StackRequest r;
    r.seed = seeds.nextWord();
    r.use_store = request.store != nullptr;
    return r;
  }

  /// When one planning call started now must stop: parameters.plan_time_limit, or the request's cancellation.
  Termination termination() const {
    Termination t;
    t.deadline = planningDeadline();
    t.cancel = request.cancel;
    return t;
  }

  void recordPlanning(StateMachine& machine, const PlanReport& report) {
    const double ms = 1e3 * report.seconds;
    machine.recordPlanning(ms, report.statistics.evaluations);
    result.plan_ms += ms;
  }

  /// True when the source left the hand while the procedure held it (it slipped from the grip).
  bool dropped() const { return situation.source_in_tool.has_value() && !robot.holding(); }

  /// Poisons the parameters `p` of the problem `planned` posed, for a failure at `stage` (when a
  /// store is given); not for a dropped source, which the grip lost, not the plan.
  template <class Request>
  void poison(const Request& planned, const Eigen::VectorXd& p, ExecutionStage stage, const std::string& why) {
    if (request.store == nullptr || p.size() == 0 || dropped()) return;
    const ProblemDescription description = describeProblem(context.model(), planned);
    reportFailure(*request.store, description, p, stage, why, situation.robot);
    result.poisoned.push_back(description.planner);
  }
  void poisonGrasp(ExecutionStage stage, const std::string& why) { poison(grasp_request, grasp.parameters, stage, why); }
  void poisonPour(ExecutionStage stage, const std::string& why) { poison(pour_request, pour.parameters, stage, why); }
  void poisonRegrasp(const std::string& why) {
    poison(regrasp_request, regrasp.parameters, ExecutionStage::RegraspTwice, why);
  }

  /// For a failed straight move: what the planning world finds at the target, " (at the target:
  /// A/B)", or "" (diagnostics for the failure message).
  std::string blockingPair(const Pose& target, const Situation& s) {
    const Eigen::VectorXd q = solveNear(target, s.joints);
    if (q.size() == 0) return " (no IK at the target)";
    context.world().setState(q, s.gripper_opening);
    CollisionRequest request;
    request.contacts = true;
    const CollisionResult result = context.world().check(request);
    for (const Contact& c : result.contacts)
      if (!((c.body_a == "source" && c.body_b == "table") || (c.body_a == "table" && c.body_b == "source")))
        return " (at the target: " + c.body_a + "/" + c.body_b + ")";
    return "";
  }

  /// An IK solution of `pose` seeded at `seed` (the arm shape of a known configuration near it);
  /// empty when there is none (the path planner then solves from the current joints).
  Eigen::VectorXd solveNear(const Pose& pose, const Eigen::VectorXd& seed) {
    const IkResult ik = context.solveIk(pose, seed, seeds.nextWord());
    return ik.ok() ? ik.q : Eigen::VectorXd();
  }

  /// How a motion may go.
  struct Move {
    std::vector<std::string> with_source; ///< Bodies the source may touch on the way ("table").
    bool hand = false;                    ///< The source may touch the hand links (around a released source).
    bool straight = false;                ///< The straight line or nothing (lifts and put-downs).
    std::optional<PathMethod> method;     ///< Overrides parameters.path_method.
  };

  /// Plans a path from the robot's current state to `target` (with `target_joints` as the joint
  /// goal when given) and executes it; false with the reason in `why`. Straight moves are where the
  /// source may touch the table: a detour allowed to touch it could go through it.
  bool moveTo(StateMachine& machine, const Pose& target, const Eigen::VectorXd& target_joints, const Move& move,
              std::string& why) {
    PathRequest r;
    r.situation = now();
    const Situation& s = r.situation;
    r.target = target;
    r.target_joints = target_joints;
    r.gripper_opening = s.gripper_opening;
    for (const std::string& body : move.with_source) r.allowed_contacts.emplace_back("source", body);
    if (move.hand)
      for (const std::string& link : context.handLinks()) r.allowed_contacts.emplace_back("source", link);
    r.method = move.method.value_or(parameters.path_method);
    r.parameters = parameters.path;
    r.ompl = parameters.ompl;
    r.stack = stack();
    r.store = request.store;
    if (s.source_in_tool) {
      // Carried material must not pour on the way: no state tilts the held source past the onset
      // of flow (or past the start's and the target's own tilts, when those are larger).
      const double end_tilt = sourceTilt(s, target);
      const double start_tilt = sourceTilt(s, toolPose(context.model(), context.data(), s, s.joints));
      r.max_source_tilt = std::max({spillFreeTilt(), start_tilt + kTiltSlack, end_tilt + kTiltSlack});
    }
    if (move.straight) {
      r.method = PathMethod::Hermite;
      r.parameters.straight_line_first = true;
      r.parameters.stack.max_evaluations = 1;
      r.parameters.stack.init_guess_tries = 0;
      r.parameters.stack.init_guess_more_tries = 0;
      r.store = nullptr;
    }
    const PathPlan plan = PathPlanner(context).solve(r, termination());
    recordPlanning(machine, plan.report);
    if (!plan.ok()) {
      why = std::string("path planning: ") + toString(plan.status) + ": " + plan.report.message;
      if (move.straight) why += blockingPair(target, s);
      return false;
    }
    const MotionResult motion = robot.executeTrajectory(plan.trajectory);
    if (!motion.ok) {
      why = std::string("path execution (") + toString(plan.method) + "): " + motion.reason +
            (motion.body_a.empty() ? "" : " " + motion.body_a + "/" + motion.body_b);
      if (plan.method == PathMethod::Hermite) poison(r, plan.parameters, ExecutionStage::Path, why);
      return false;
    }
    last_trajectory = plan.trajectory;
    if (plan.method == PathMethod::Hermite && plan.parameters.size() > 0) paths.push_back({r, plan});
    return true;
  }

  /// A straight move on which the source may touch the table (lifts and put-downs).
  static Move offTable() {
    Move move;
    move.with_source = {"table"};
    move.straight = true;
    return move;
  }
  /// A move with the hand around the source (approach, withdrawal).
  static Move around() {
    Move move;
    move.hand = true;
    return move;
  }

  /// Moves to the configuration `q` exactly (its tool pose by a path, then, when that path ended on
  /// another IK solution of the pose, a joint-space hop to q), so that a motion recorded from q
  /// (a lift to reverse, a planned put-down) starts where it was planned.
  bool reach(StateMachine& machine, const Eigen::VectorXd& q, std::string& why) {
    const Pose target = toolPose(context.model(), context.data(), situation, q);
    if (!moveTo(machine, target, q, {}, why)) return false;
    if ((robot.jointPositions() - q).cwiseAbs().maxCoeff() <= parameters.max_rebase_offset) return true;
    Move hop;
    hop.method = PathMethod::Ompl;
    return moveTo(machine, target, q, hop, why);
  }

  /// Executes a planned trajectory (an approach, a lowering, a lift reversed) from the robot's
  /// current joints. When the arm stands a little off its first waypoint (the path before it
  /// ended on another IK solution of the same pose) the first waypoint becomes the current joints;
  /// when it stands far off, the motion to its end is planned afresh as `move` says.
  bool execute(StateMachine& machine, const JointTrajectory& trajectory, const Move& move, std::string& why) {
    JointTrajectory t = trajectory;
    const Eigen::VectorXd q = robot.jointPositions();
    const double offset = t.positions.empty() ? 0.0 : (t.positions.front() - q).cwiseAbs().maxCoeff();
    if (offset > parameters.max_rebase_offset)
      return moveTo(machine, toolPose(context.model(), context.data(), situation, t.positions.back()),
                    t.positions.back(), move, why);
    if (!t.positions.empty()) t.positions.front() = q;
    const MotionResult motion = robot.executeTrajectory(t);
    if (!motion.ok)
      why = "execution: " + motion.reason + (motion.body_a.empty() ? "" : " " + motion.body_a + "/" + motion.body_b);
    else
      last_trajectory = t;
    return motion.ok;
  }

  bool gripper(double opening, std::string& why) {
    const MotionResult motion = robot.moveGripper(opening);
    if (!motion.ok) why = "gripper: " + motion.reason;
    return motion.ok;
  }

  /// Closes on the source: to the grasp plan's opening, or with parameters.grip_force when set.
  bool closeOnSource(std::string& why) {
    if (!parameters.grip_force) return gripper(grasp.close_opening, why);
    const MotionResult motion = robot.gripWithForce(*parameters.grip_force);
    if (!motion.ok) why = "gripper: " + motion.reason;
    return motion.ok;
  }

  /// After a failed stage: go back to `retry` while attempts remain, else fail the machine. A
  /// dropped source fails at once: no plan starts from where it fell, and the same grip would lose
  /// it again.
  void retryOrFail(StateMachine& machine, int& attempts, const std::string& retry, const std::string& why,
                   PouringFailure failure) {
    if (!dropped() && ++attempts < parameters.max_attempts) {
      machine.setOutcome("retry: " + why);
      next = retry;
      return;
    }
    result.failure = failure;
    result.reason = why;
    machine.fail(why);
  }

  void failWith(StateMachine& machine, PouringFailure failure, const std::string& why) {
    result.failure = failure;
    result.reason = why;
    machine.fail(why);
  }

  // ---- Preparation (seed 001 Fig. 7 "Preparation") ---------------------------------------------

  void planGrasp(StateMachine& m) {
    GraspRequest& r = grasp_request;
    r.situation = now();
    r.parameters = parameters.grasp;
    r.stack = stack();
    r.store = request.store;
    grasp = GraspPlanner(context).solve(r, termination());
    recordPlanning(m, grasp.report);
    if (!grasp.ok())
      return failWith(m, PouringFailure::Planning,
                      std::string("grasp planning: ") + toString(grasp.status) + ": " + grasp.report.message);
    next = "pregrasp";
  }

  void pregrasp(StateMachine& m) {
    std::string why;
    if (!gripper(grasp.approach_opening, why) ||
        !moveTo(m, grasp.pregrasp_pose, grasp.pregrasp_joints, {}, why)) {
      poisonGrasp(ExecutionStage::PreGrasp, why);
      return retryOrFail(m, grasp_attempts, "plan_grasp", why, PouringFailure::Execution);
    }
    next = "grasp";
  }

  void graspSource(StateMachine& m) {
    std::string why;
    bool ok = execute(m, grasp.approach, around(), why) && closeOnSource(why);
    if (ok && !robot.holding()) ok = false, why = "grasp: the gripper closed on nothing";
    if (ok) {
      situation.source_in_tool = grasp.source_in_tool;
      // Lift off the table: the only path on which the held source may touch it (half as high
      // when the arm cannot go the whole way).
      const Pose at_grasp = robot.toolPose();
      ok = moveTo(m, raised(at_grasp, parameters.lift_height), {}, offTable(), why) ||
           (robot.holding() && moveTo(m, raised(at_grasp, 0.5 * parameters.lift_height), {}, offTable(), why));
      lift = last_trajectory;
      if (!ok && dropped()) return failWith(m, PouringFailure::Execution, "lift: " + why);
      if (!ok) {
        poisonGrasp(ExecutionStage::AfterGrasp, why);
        // Put it down where the hand holds it and let go, then plan the grasp again.
        situation.source_pose = robot.toolPose() * grasp.source_in_tool;
        std::string released;
        if (!gripper(grasp.approach_opening, released))
          return failWith(m, PouringFailure::Execution, why + "; then " + released);
        situation.source_in_tool.reset();
        place_source_pose = situation.source_pose;
        withdraw();
        return retryOrFail(m, grasp_attempts, "plan_grasp", why, PouringFailure::Execution);
      }
      next = "plan_pour";
      return;
    }
    poisonGrasp(ExecutionStage::Grasp, why);
    std::string ignored;
    gripper(grasp.approach_opening, ignored);  // let go of whatever is in the hand
    situation.source_in_tool.reset();
    withdraw();
    retryOrFail(m, grasp_attempts, "plan_grasp", why, PouringFailure::Execution);
  }

  /// The tilt flow control may need from `plan` (neededPourTilt), for the known fill or a full source.
  double neededTilt(const PourPlan& plan) const {
    const double fill = request.known_fill.value_or(InnerVolume(situation.source).capacity() * request.material.bulk_density);
    return neededPourTilt(situation.source, request.material, plan, fill, request.target_amount, parameters);
  }

  /// The procedure's constants of the tipping check (planners/tipping_check.hpp).
  TippingCheckParameters tippingCheck() const {
    TippingCheckParameters p;
    p.tilt_step = parameters.tilt_check_step;
    p.arm_candidates = parameters.pour_arm_candidates;
    p.max_rebase_offset = parameters.max_rebase_offset;
    p.path = parameters.path;
    return p;
  }

  /// Backs the open hand out to the pre-grasp pose (before planning a grasp again; the next plan
  /// starts from wherever this ends when it cannot).
  void withdraw() {
    std::string ignored;
    const Pose back = robot.toolPose() * (grasp.grasp_pose.inverse() * grasp.pregrasp_pose);
    Move move = around();
    move.straight = true;
    if (preparation) moveTo(*preparation, back, {}, move, ignored);
  }

  void planPour(StateMachine& m) {
    const Situation pour_situation = now();
    PourParameters k = parameters.pour;
    // Held by a handle, the source pours by a wrist pitch as well as a roll (a kettle's spout ahead);
    // held at the rim from above, it tips about the fingers' closing line, pouring to the side, or
    // away from the hand over the far lip.
    if (grasp.family != GraspFamily::Body) k.tip_about_closing_axis = true;
    if (grasp.family == GraspFamily::Rim) k.tip_away_from_fingers = true;
    const Vec3 mouth = situation.source.mouthCentre();
    const double radius = std::sqrt(InnerVolume(situation.source).footprintArea() / kPi);  // equivalent inner radius
    if (mouth.head<2>().norm() > parameters.offcentre_share * radius) {
      const double offset = std::atan2(mouth.y(), mouth.x());
      k.source_window = Eigen::Vector2d(offset - parameters.offcentre_window, offset + parameters.offcentre_window);
    }
    // After a re-grasp the mouth should stand where the narrowed window wants it; when it does not,
    // pouring over an inner rim beats giving up.
    const bool relax = regrasp_used && k.source_window != parameters.pour.source_window;
    if (planPourRising(m, pour_situation, k) || !relax) return afterPourPlanning(m);
    k.source_window = parameters.pour.source_window;
    planPourRising(m, pour_situation, k);
    afterPourPlanning(m);
  }

  /// Plans the pouring location with `k`, checks the tilt range, and rises while the arm or the
  /// scene cuts the tilt short (see PouringParameters); keeps the best plan in `pour`. True when a
  /// plan was found.
  bool planPourRising(StateMachine& m, const Situation& pour_situation, PourParameters k) {
    // Plan, check the tilt range, and rise while the arm or the scene cuts the tilt short.
    PourPlan best;
    PourParameters best_parameters = k;
    double best_tilt = -1.0;
    bool done = false;
    for (double raise = k.raise; raise <= parameters.max_raise + 1e-9 && !done; raise += parameters.raise_step) {
     bool orientation_only = true;  // every attempt at this height failed on the orientation checks
     for (int attempt = 0; attempt < parameters.pour_attempts_per_raise && !done; ++attempt) {
      k.raise = raise;
      PourRequest r;
      r.situation = pour_situation;
      r.parameters = k;
      r.stack = stack();
      r.store = attempt == 0 ? request.store : nullptr;  // later attempts search afresh
      PourPlan plan = PourPlanner(context).solve(r, termination());
      recordPlanning(m, plan.report);
      if (!plan.ok()) {
        if (best_tilt < 0.0) best = plan;
        // No location at this height. When the arm reached none of them, higher ones are no easier
        // to reach; when the source or hand hit the receiver, the table or an obstacle (a tall
        // bottle tipped over a flat plate reaches below the table), higher ones may be free.
        done = attempt == 0 && plan.status == PlanStatus::NoIkSolution;
        orientation_only = orientation_only && failedOnOrientationOnly(plan);
        continue;
      }
      orientation_only = false;
      // Checked up to turned over, so that flow control may tilt past the need when it must.
      const double needed = neededTilt(plan);
      const double reached =
          bestArmForTipping(context, pour_situation, plan, needed, turnOverTilt(plan), tippingCheck(), seeds);
      if (best_tilt < 0.0 || std::min(reached, needed) > std::min(best_tilt, needed) + 1e-9)
        best = plan, best_tilt = reached, best_parameters = k;
      if (reached + parameters.tilt_check_step > needed) done = true;
     }
     // No attempt found a tipping axis the wrist can roll about with this grasp: no height changes
     // that (a re-grasp may).
     if (orientation_only) done = true;
    }
    pour = best;
    pour_request.situation = pour_situation;
    pour_request.parameters = best_parameters;
    pour_tilt = best_tilt;
    return pour.ok();
  }

  /// What follows the pouring-location planning: pre-pour, a re-grasp, or failure.
  void afterPourPlanning(StateMachine& m) {
    if (pour.ok()) {
      if (request.spreading) {
        // The stream lands as wide as the mouth it leaves, at most: the pattern keeps half that
        // (and its own margin) inside the polygon, less where the polygon is too small for it.
        SpreadingRequest r;
        r.situation = pour_request.situation;
        r.parameters = parameters.spreading;
        const double half_stream = 0.5 * situation.source.inner.mouth_opening;
        SpreadingPlan plan;
        for (const double share : {1.0, 0.5, 0.0}) {
          r.parameters.edge_margin = parameters.spreading.edge_margin + share * half_stream;
          plan = SpreadingPlanner().solve(r, termination());
          if (plan.ok()) break;
        }
        if (!plan.ok()) return failWith(m, PouringFailure::Planning, "spreading pattern: " + plan.report.message);
        spreading_points = plan.world_points;
      }
      next = "prepour";
      return;
    }
    const std::string why = std::string("pouring location planning: ") + toString(pour.status) + ": " + pour.report.message;
    if (pour.status == PlanStatus::Infeasible || pour.status == PlanStatus::NoIkSolution) {
      if (regrasp_used) {
        // Needing a second re-grasp: the re-grasp was bad (REFERENCE §1 assessment rules).
        poisonRegrasp("re-grasp executed twice");
        return failWith(m, PouringFailure::Planning, why + " (after a re-grasp)");
      }
      if (result.regrasps < parameters.max_regrasps) {
        next = "regrasp";
        return;
      }
    }
    failWith(m, PouringFailure::Planning, why);
  }

  void doRegrasp(StateMachine& m) {
    // The re-grasp planner starts from the source standing on the table in the hand: back down
    // from the lift onto the place it was grasped at.
    std::string why;
    if (!execute(m, lift.reversed(), offTable(), why))
      return failWith(m, PouringFailure::Execution, "re-grasp: back onto the table: " + why);
    RegraspRequest& r = regrasp_request;
    r.situation = now();
    r.parameters = parameters.regrasp;
    r.stack = stack();
    r.store = request.store;
    regrasp = RegraspPlanner(context).solve(r, termination());
    recordPlanning(m, regrasp.report);
    if (!regrasp.ok())
      return failWith(m, PouringFailure::Planning,
                      std::string("re-grasp planning: ") + toString(regrasp.status) + ": " + regrasp.report.message);
    regrasp_used = true;
    ++result.regrasps;
    // Put the source down turned by theta_put, release it and withdraw (seed 001 §7.2.4).
    // Up along the lift that came down (it is valid from here), over, and straight down.
    bool ok = (execute(m, lift, offTable(), why) || (why = "lift: " + why, false)) &&
              (reach(m, regrasp.above_joints, why) || (why = "over the put pose: " + why, false)) &&
              (moveTo(m, raised(regrasp.put_pose, parameters.put_clearance), {}, offTable(), why) ||
               (why = "down to the put pose: " + why, false)) &&
              gripper(grasp.approach_opening, why);
    if (ok) {
      situation.source_in_tool.reset();
      situation.source_pose = regrasp.put_source_pose;
      place_source_pose = regrasp.put_source_pose;
      ok = moveTo(m, regrasp.withdraw_pose, regrasp.withdraw_joints, around(), why) || (why = "withdraw: " + why, false);
    }
    if (!ok) {
      // A re-grasp whose motion cannot be done is a bad re-grasp (ours, as the pre-grasp rule).
      poisonRegrasp(why);
      return failWith(m, PouringFailure::Execution, "re-grasp motion: " + why);
    }
    next = "plan_grasp";
  }

  void prepour(StateMachine& m) {
    std::string why;
    // To the pre-pour joints exactly, so the lowering ends at the pouring joints whose tipping was checked.
    if (reach(m, pour.prepour_joints, why) && execute(m, pour.lowering, {}, why)) {
      next = kEndState;
      return;
    }
    poisonPour(ExecutionStage::PrePour, why);
    retryOrFail(m, pour_attempts, "plan_pour", why, PouringFailure::Execution);
  }

  // ---- Flow control --------------------------------------------------------------------------

  std::shared_ptr<StateMachine> makeFlow() {
    FlowControlRequest f;
    f.target_amount = request.target_amount;
    f.max_duration = request.max_flow_duration;
    f.source = situation.source;
    f.receiver = situation.receiver;
    f.receiver_pose = situation.receiver_pose;
    f.table_height = topHeight(situation.table);
    f.material = request.material;
    f.source_in_tool = grasp.source_in_tool;
    f.edge_in_source = pour.source_edge;
    f.known_fill = request.known_fill;
    if (pour_tilt >= 0.0) f.tilt_limit = pour_tilt;
    f.use_onset = request.use_onset;
    f.selector = request.selector;
    f.phi_learner = request.phi_learner;
    f.spreading_points = spreading_points;
    // Shaking and tapping break arches (seed 001 §8.1.2); a material that cannot jam in this
    // opening (a liquid, or grains at most 1/jam_ratio of it, REFERENCE §5) is tipped only. Spread
    // (seed 001 §5.4: tipping alone), a material that may jam keeps the other skills (ours).
    const bool may_jam = mayJam(situation.source, request.material, parameters.jam_ratio);
    if (!may_jam) f.skills = {"tipping"};
    f.spread_with_skills = request.spreading && may_jam;
    f.seed = seeds.nextWord();
    // Flow control moves the arm by velocity commands no planner checked: a guard refuses every
    // step that would collide in the planning world, the source held as planned.
    context.setSituation(now());
    CollisionGuardOptions guard_options;
    guard_options.control_step = parameters.flow.control_step;
    guard = std::make_unique<CollisionGuardedRobot>(robot, context, guard_options);
    flow = std::make_unique<FlowController>(*guard, f, parameters.flow);
    clock.delegateTo(flow.get());
    return flow->machine();
  }

  // ---- Post process (seed 001 Fig. 7 "Post Proc") --------------------------------------------

  void postpour(StateMachine& m) {
    clock.delegateTo(nullptr);
    std::string why;
    // Back up, up to where the lift after the grasp ended, and that lift backwards: the source
    // goes back where it was grasped (after a re-grasp: where it was put) as it came.
    const bool ok = (execute(m, pour.lowering.reversed(), {}, why) || (why = "back up: " + why, false)) &&
                    (reach(m, lift.positions.back(), why) || (why = "to above the place: " + why, false)) &&
                    (execute(m, lift.reversed(), offTable(), why) || (why = "down to the place: " + why, false));
    if (!ok) {
      poisonPour(ExecutionStage::PostPour, why);
      return failWith(m, PouringFailure::Execution, "post-pour: " + why);
    }
    next = "release";
  }

  void release(StateMachine& m) {
    std::string why;
    if (!gripper(grasp.approach_opening, why) || robot.holding())
      return failWith(m, PouringFailure::Execution, "release: " + (why.empty() ? std::string("still holding") : why));
    situation.source_in_tool.reset();
    situation.source_pose = place_source_pose;
    next = "postgrasp";
  }

  void postgrasp(StateMachine& m) {
    // The source stands where it was grasped, so the way back is to the grasp's pre-grasp pose.
    std::string why;
    if (!moveTo(m, grasp.pregrasp_pose, grasp.pregrasp_joints, around(), why))
      return failWith(m, PouringFailure::Execution, "post-grasp: " + why);
    next = kEndState;
  }

  // ---- Machines ------------------------------------------------------------------------------

  /// A state whose entry runs `action` and whose pairs follow the `next` it chose.
  void step(StateMachine& machine, const std::string& name, void (Impl::*action)(StateMachine&),
            const std::vector<std::string>& targets) {
    StateBuilder& b = machine.state(name);
    b.entry([this, &machine, action] {
      next.clear();
      (this->*action)(machine);
    });
    for (const std::string& target : targets) b.when([this, target] { return next == target; }, target);
  }

  void build() {
    preparation = std::make_shared<StateMachine>("preparation");
    step(*preparation, "plan_grasp", &Impl::planGrasp, {"pregrasp"});
    step(*preparation, "pregrasp", &Impl::pregrasp, {"grasp", "plan_grasp"});
    step(*preparation, "grasp", &Impl::graspSource, {"plan_pour", "plan_grasp"});
    step(*preparation, "plan_pour", &Impl::planPour, {"prepour", "regrasp"});
    step(*preparation, "regrasp", &Impl::doRegrasp, {"plan_grasp"});
    step(*preparation, "prepour", &Impl::prepour, {kEndState, "plan_pour"});

    post = std::make_shared<StateMachine>("post_proc");
    step(*post, "postpour", &Impl::postpour, {"release"});
    step(*post, "release", &Impl::release, {"postgrasp"});
    step(*post, "postgrasp", &Impl::postgrasp, {kEndState});

    top = std::make_shared<StateMachine>("pouring");
    top->state("preparation").sub(preparation, "flow_ctrl");
    top->state("flow_ctrl").sub(std::function<std::shared_ptr<StateMachine>()>([this] { return makeFlow(); }), "post_proc");
    top->state("post_proc").sub(post, kEndState);
  }

  /// Stores every plan of a finished pour as an experience (seed 001 §7.4).
  void storeSuccesses() {
    if (request.store == nullptr) return;
    ExperienceStore& store = *request.store;
    const KinematicModel& model = context.model();
    const std::string& robot_name = situation.robot;
    reportSuccess(store, describeProblem(model, grasp_request), grasp.parameters, grasp.score, robot_name);
    reportSuccess(store, describeProblem(model, pour_request), pour.parameters, pour.score, robot_name);
    if (regrasp_used)
      reportSuccess(store, describeProblem(model, regrasp_request), regrasp.parameters, regrasp.score, robot_name);
    for (const PathRecord& path : paths)
      reportSuccess(store, describeProblem(model, path.request), path.plan.parameters, path.plan.score, robot_name);
  }
};

PouringProcedure::PouringProcedure(RobotInterface& robot, PlannerContext& context, const Situation& situation,
                                   PouringRequest request, PouringParameters parameters) {
  require(std::isfinite(request.target_amount) && request.target_amount > 0.0, "request.target_amount",
          "must be a positive mass [kg]");
  require(std::isfinite(request.max_flow_duration) && request.max_flow_duration > 0.0, "request.max_flow_duration",
          "must be positive [s]");
  require(!request.known_fill || (std::isfinite(*request.known_fill) && *request.known_fill >= 0.0),
          "request.known_fill", "must be a non-negative mass [kg]");
  require(request.material.bulk_density > 0.0, "request.material", "needs a positive bulk density");
  require(!situation.source_in_tool, "situation.source_in_tool", "the procedure starts with nothing held");
  require(parameters.max_attempts >= 1, "parameters.max_attempts", "must be at least 1");
  require(parameters.max_regrasps >= 0, "parameters.max_regrasps", "must not be negative");
  require(std::isfinite(parameters.lift_height) && parameters.lift_height >= 0.0, "parameters.lift_height",
          "must be a non-negative length [m]");
  require(std::isfinite(parameters.plan_time_limit) && parameters.plan_time_limit > 0.0, "parameters.plan_time_limit",
          "must be positive [s]");
  require(!parameters.grip_force || (std::isfinite(*parameters.grip_force) && *parameters.grip_force > 0.0),
          "parameters.grip_force", "must be a positive force [N] when set");
  require(std::isfinite(parameters.snap_to_planned) && parameters.snap_to_planned >= 0.0 &&
              parameters.snap_to_planned <= 0.01,
          "parameters.snap_to_planned", "must lie in [0, 0.01] rad");
  requireValidSituation(situation, context.model());
  impl_ = std::make_unique<Impl>(robot, context, situation, std::move(request), std::move(parameters));
  impl_->build();
}

PouringProcedure::~PouringProcedure() = default;

bool mayJam(const ContainerModel& source, const MaterialModel& material, double jam_ratio) {
  return material.kind != MaterialKind::Liquid && material.grain_diameter * jam_ratio > source.inner.mouth_opening;
}

double neededPourTilt(const ContainerModel& source, const MaterialModel& material, const PourPlan& plan, double fill,
                      double target, const PouringParameters& parameters) {
  requireNonNegative(fill, "fill");
  requireNonNegative(target, "target");
  const double turned_over = turnOverTilt(plan);
  if (mayJam(source, material, parameters.jam_ratio)) return turned_over;
  OnsetController onset(source, material, plan.source_edge, parameters.flow.onset);
  onset.start(plan.source_pose.linear(), fill);
  return std::min(turned_over, onset.onsetFor(std::max(0.0, fill - target)) + parameters.tilt_margin);
}

PouringResult PouringProcedure::run() {
  Impl& s = *impl_;
  s.result = PouringResult{};
  const double start = s.robot.time();
  const double tare = s.robot.pouredAmount();  // the receiver's scale before anything was poured
  s.result.trace.setListener(s.request.on_state);
  const MachineStatus status = s.top->run(s.clock, s.result.trace, s.parameters.flow.control_step);
  s.result.trace.setListener({});
  s.result.duration = s.robot.time() - start;
  s.result.poured = s.robot.pouredAmount() - tare;
  if (s.flow) s.result.flow = s.flow->result();
  // The innermost failed visit: children are entered after their parents.
  for (const TraceEntry& e : s.result.trace.entries())
    if (e.failed) s.result.failed_state = e.machine + "/" + e.state;
  if (status != MachineStatus::Ended) {
    if (s.result.failure == PouringFailure::None) {
      // Failed outside the procedure's own actions: in flow control, or the robot stopped (a
      // source that slipped from the grip while pouring is a lost grasp: execution).
      s.result.failure = s.flow && s.result.failed_state.find("flow_ctrl") != std::string::npos && !s.dropped()
                             ? PouringFailure::FlowControl
                             : PouringFailure::Execution;
      s.result.reason = s.top->failureReason();
      // "robot stopped" says the clock failed; say why the robot stopped (a slip, a collision).
      const std::string why = s.result.failed_state.find("flow_ctrl") != std::string::npos ? s.result.flow.failure
                                                                                            : s.clock.stopped();
      if (s.result.reason == "robot stopped" && !why.empty() && why != s.result.reason)
        s.result.reason += ": " + why;
      if (s.result.failure == PouringFailure::FlowControl) s.poisonPour(ExecutionStage::FlowControl, s.result.reason);
    }
    return s.result;
  }
  if (!s.result.flow.target_reached) {
    s.result.failure = PouringFailure::FlowControl;
    s.result.reason = "flow control ended without the target: " +
                      (s.result.flow.failure.empty() ? std::string("t_max") : s.result.flow.failure);
    s.poisonPour(ExecutionStage::FlowControl, s.result.reason);
    return s.result;
  }
  s.result.success = true;
  s.storeSuccesses();
  return s.result;
}

}  // namespace decant
