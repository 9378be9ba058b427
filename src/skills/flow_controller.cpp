#include "decant/skills/flow_controller.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/model/inner_volume.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace decant {

namespace {

/// Initial mean score of a skill in a fresh selector (REFERENCE §2; tapping ours).
double initialMean(const std::string& skill, const FlowControlParameters& p) {
  if (skill == "tipping") return 1.0;
  if (skill == "tapping") return p.tapping_initial_mean;
  return 0.5;
}

void requireParameters(const FlowControlParameters& p) {
  requirePositive(p.head_speed, "parameters.head_speed");
  requireNonNegative(p.head_gain, "parameters.head_gain");
  requireNonNegative(p.head_deadband, "parameters.head_deadband");
  requireNonNegative(p.table_clearance, "parameters.table_clearance");
  requireNonNegative(p.spreading_gain, "parameters.spreading_gain");
  requireNonNegative(p.spreading_max_speed, "parameters.spreading_max_speed");
  requirePositive(p.spreading_tolerance, "parameters.spreading_tolerance");
  requireNonNegative(p.tapping_initial_mean, "parameters.tapping_initial_mean");
  requireNonNegative(p.stop_allowance, "parameters.stop_allowance");
}

std::vector<std::string> allowedSkills(const FlowControlRequest& r) {
  // Seed 001 §5.4: spreading uses only tipping (unless a jam-prone material needs shaking; ours).
  if (!r.spreading_points.empty() && !r.spread_with_skills) return {"tipping"};
  require(!r.skills.empty(), "request.skills", "must name at least one skill");
  std::set<std::string> seen;
  const auto& known = flowSkillNames();
  for (const std::string& s : r.skills) {
    require(std::find(known.begin(), known.end(), s) != known.end(), "request.skills",
            "unknown skill '" + s + "' (tipping, shaking_a, shaking_b, tapping)");
    require(seen.insert(s).second, "request.skills", "names '" + s + "' twice");
  }
  return r.skills;
}

}  // namespace

struct FlowController::Impl {
  RobotInterface& robot;
  FlowControlParameters p;
  std::shared_ptr<FlowSkillContext> ctx;
  std::optional<SkillSelector> own_selector;
  SkillSelector* selector = nullptr;
  std::vector<std::size_t> allowed;  ///< Indices into the selector's skills.
  RandomStream random;
  std::shared_ptr<StateMachine> machine;

  ContainerModel source;
  Pose source_in_tool = Pose::Identity();
  double table_height = 0.0;
  std::vector<Vec3> points;
  std::optional<double> head_target_request;
  double head_target = 0.0;
  std::size_t next_point = 0;

  bool started = false, ended = false;
  double start_time = 0.0, end_time = 0.0;
  std::string chosen;
  std::optional<std::size_t> running;     ///< Selector index of the skill whose run is open.
  double run_amount = 0.0, run_time = 0.0;
  bool last_run_instant = false;
  std::vector<std::string> skills_used;
  std::vector<double> scores;
  std::optional<double> predicted_onset;

  Impl(RobotInterface& r, const FlowControlParameters& parameters, std::uint64_t seed)
      : robot(r), p(parameters), random(seed) {}

  void onStart() {
    ctx->begin();
    started = true;
    start_time = robot.time();
    head_target = head_target_request.value_or(robot.edgePose().translation().z());
    if (ctx->setup().onset && ctx->setup().onset->active()) predicted_onset = ctx->setup().onset->onset();
  }

  /// update(i): the skill that just returned learns its run's score.
  void credit() {
    if (!running) return;
    const double seconds = robot.time() - run_time;
    last_run_instant = seconds < 0.5 * p.control_step;
    const double score = ctx->monitor().score(ctx->monitor().amount() - run_amount, seconds);
    if (seconds > 0.0) selector->update(*running, score);
    scores.push_back(score);
    running.reset();
  }

  /// select(i): softmax over UCB among the allowed skills.
  void choose() {
    std::size_t index = 0;
    if (allowed.size() == selector->size()) {
      index = selector->select(random);
    } else {
      const std::vector<double> probabilities = selector->probabilities();
      double total = 0.0;
      for (std::size_t i : allowed) total += probabilities[i];
      double u = random.uniform() * total;
      index = allowed.back();
      for (std::size_t i : allowed) {
        if (u < probabilities[i]) {
          index = i;
          break;
        }
        u -= probabilities[i];
      }
      if (!(total > 0.0)) index = allowed.front();
    }
    chosen = selector->names()[index];
    running = index;
    run_amount = ctx->monitor().amount();
    run_time = robot.time();
    skills_used.push_back(chosen);
  }

  double lowestSourcePoint() const {
    const Pose pose = robot.toolPose() * source_in_tool;
    double low = std::numeric_limits<double>::infinity();
    if (source.bounding_box.isEmpty()) return low;
    for (int i = 0; i < 8; ++i)
      low = std::min(low, (pose * source.bounding_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i))).z());
    return low;
  }

  /// headctrl() (seed 001 §5.2.4), and the spreading motion (§5.4).
  void headStep() {
    if (!ctx->begun() || ended) return;
    const double dt = p.control_step;
    const Vec3 edge = robot.edgePose().translation();
    Vec3 v = Vec3::Zero();
    if (!ctx->vibrating()) {
      const double error = head_target + ctx->headRaise() - edge.z();
      if (std::abs(error) > p.head_deadband) v.z() = std::clamp(p.head_gain * error, -p.head_speed, p.head_speed);
      const double room = lowestSourcePoint() - (table_height + p.table_clearance);
      if (room < 0.0)
        v.z() = p.head_speed;
      else if (v.z() < 0.0)
        v.z() = std::max(v.z(), -room / dt);
      // Where the arm refused to go lower or higher (FlowClock), head control stays.
      if (const auto floor = ctx->headFloor(); floor && v.z() < 0.0) v.z() = std::max(v.z(), std::min(0.0, (*floor - edge.z()) / dt));
      if (const auto ceiling = ctx->headCeiling(); ceiling && v.z() > 0.0)
        v.z() = std::min(v.z(), std::max(0.0, (*ceiling - edge.z()) / dt));
    }
    if (ctx->takeSpreadingRefusal() && next_point < points.size()) ++next_point;  // the arm cannot go there
    while (next_point < points.size() && (points[next_point] - edge).head<2>().norm() <= p.spreading_tolerance) ++next_point;
    if (next_point < points.size()) {
      const Eigen::Vector2d d = (points[next_point] - edge).head<2>();
      const double speed = std::min(p.spreading_max_speed, p.spreading_gain * std::max(0.0, ctx->monitor().observedFlow()));
      const double step = std::min(speed, d.norm() / dt);
      v.head<2>() = d.normalized() * step;
    }
    ctx->setHeadVelocity(v);
  }

  void build(const std::vector<std::string>& skill_names) {
    machine = std::make_shared<StateMachine>("flow_ctrl");
    auto head = std::make_shared<StateMachine>("headctrl");
    head->state("control").otherwise("", [this] { headStep(); });

    const double vmax = p.max_tilt_velocity, tol = p.angle_tolerance;
    StateMachine* m = machine.get();
    auto c = ctx;

    // Start: the pouring edge is set (theta = 0) and headctrl() starts in parallel.
    machine->state("start").entry([this] { onStart(); }).thread(head).when([] { return true; }, "select");

    // Select: update(i) of the skill that returned, then select(i).
    StateBuilder& select = machine->state("select").entry([this] {
      ctx->stopShaking();
      credit();
      choose();
      machine->setOutcome(chosen);
    });
    select.when([c] { return c->commonStop(); }, "stop");
    for (const std::string& name : skill_names) {
      // A skill that returned without time passing waits one control step (no busy loop).
      select.when([this, m, name] { return chosen == name && (!last_run_instant || m->elapsedInState() > 0.0); }, name);
    }

    // The skills, their Stop states removed; the Common condition pre-empts them.
    for (const std::string& name : skill_names) {
      machine->state(name).when([c] { return c->commonStop(); }, "stop").sub(makeFlowSkill(name, ctx, SkillMode::Nested), "select");
    }

    // Stop: the last run is credited, then back to theta = 0 (a running stroke finishes). When the
    // stream settles on the way back after a stop on the target and the reading falls short of it
    // (the prediction of what was still to arrive was too high), flow control resumes. theta = 0
    // ends it undecided: the source may still pour there (the pouring location's initial tilt).
    machine->state("stop")
        .entry([this] {
          ctx->stopShaking();
          credit();
          machine->setOutcome(ctx->targetWasReached() ? "target" : "t_max");
        })
        .when([c] { return c->checkStop() == StopCheck::Short && !c->timeUp(); }, "select",
              [this] { machine->setOutcome("short"); })
        .when([c, tol] { return c->theta() <= tol && !c->vibrating(); }, kEndState,
              [this] {
                machine->setOutcome(ctx->targetWasReached() ? "target" : "t_max");  // a late shortfall counts
                ctx->end();
                ended = true;
                end_time = robot.time();
              })
        .otherwise("", [c, vmax] { c->tiltToward(0.0, vmax); });
  }
};

FlowController::FlowController(RobotInterface& robot, FlowControlRequest request, FlowControlParameters parameters)
    : request_(std::move(request)) {
  const FlowControlRequest& r = request_;
  requireParameters(parameters);
  requireNonNegative(r.target_amount, "request.target_amount");
  requirePositive(r.max_duration, "request.max_duration");
  require(std::isfinite(r.material.bulk_density) && r.material.bulk_density > 0.0, "request.material",
          "bulk density must be finite and positive");
  requireValidPose(r.receiver_pose, "request.receiver_pose");
  requireValidPose(r.source_in_tool, "request.source_in_tool");
  requireValidPose(r.edge_in_source, "request.edge_in_source");
  require(std::isfinite(r.table_height), "request.table_height", "must be finite");
  if (r.known_fill) requireNonNegative(*r.known_fill, "request.known_fill");
  if (r.tilt_limit) requireNonNegative(*r.tilt_limit, "request.tilt_limit");
  if (r.fixed_phi)
    require(std::isfinite(*r.fixed_phi) && *r.fixed_phi >= kShakingAxisLower && *r.fixed_phi <= kShakingAxisUpper,
            "request.fixed_phi", "must lie in [0, pi/2]");
  if (r.head_target_height) require(std::isfinite(*r.head_target_height), "request.head_target_height", "must be finite");
  for (const Vec3& point : r.spreading_points) require(point.allFinite(), "request.spreading_points", "must be finite");
  const std::vector<std::string> skills = allowedSkills(r);

  double capacity = 0.0;
  try {
    capacity = InnerVolume(r.receiver).capacity();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("request.receiver", std::string("has no usable inner geometry (") + e.what() + ")");
  }
  require(capacity > 0.0, "request.receiver", "has no inner capacity");

  impl_ = std::make_unique<Impl>(robot, parameters, r.seed);
  Impl& impl = *impl_;

  FlowSkillSetup setup;
  setup.source_in_tool = r.source_in_tool;
  setup.edge_in_source = r.edge_in_source;
  setup.capacity_mass = capacity * r.material.bulk_density;
  setup.goal = {r.target_amount, r.max_duration};
  setup.landing_height = r.receiver_pose.translation().z();
  setup.known_fill = r.known_fill;
  setup.tilt_limit = r.tilt_limit;
  if (r.use_onset) {
    try {
      setup.onset = std::make_shared<OnsetController>(r.source, r.material, r.edge_in_source, parameters.onset);
    } catch (const InvalidArgument& e) {
      if (e.argument() != "source") throw;
      throw InvalidArgument("request.source", std::string("cannot predict the onset: ") + e.what());
    }
  }
  setup.phi_learner = r.phi_learner;
  setup.fixed_phi = r.fixed_phi.value_or(0.25 * kPi);
  impl.ctx = std::make_shared<FlowSkillContext>(robot, std::move(setup), parameters);

  // The selector: the request's (it must know every allowed skill), else a fresh one.
  if (r.selector) {
    impl.selector = r.selector;
  } else {
    SkillSelector fresh = SkillSelector::flowControl();
    bool covers = true;
    for (const std::string& s : skills) covers = covers && std::find(fresh.names().begin(), fresh.names().end(), s) != fresh.names().end();
    if (!covers) {
      std::vector<double> means;
      for (const std::string& s : skills) means.push_back(initialMean(s, parameters));
      fresh = SkillSelector(skills, means, flowControlSelectionOptions());
    }
    impl.own_selector.emplace(std::move(fresh));
    impl.selector = &*impl.own_selector;
  }
  for (const std::string& s : skills) {
    const auto& names = impl.selector->names();
    const auto it = std::find(names.begin(), names.end(), s);
    require(it != names.end(), "request.selector", "does not know the skill '" + s + "'");
    impl.allowed.push_back(static_cast<std::size_t>(it - names.begin()));
  }

  impl.source = r.source;
  impl.source_in_tool = r.source_in_tool;
  impl.table_height = r.table_height;
  impl.points = r.spreading_points;
  impl.head_target_request = r.head_target_height;
  impl.build(skills);
}

FlowController::~FlowController() = default;

std::shared_ptr<StateMachine> FlowController::machine() { return impl_->machine; }

MachineClock& FlowController::clock() { return impl_->ctx->clock(); }

const FlowSkillContext& FlowController::context() const { return *impl_->ctx; }

const SkillSelector& FlowController::selector() const { return *impl_->selector; }

FlowControlResult FlowController::run(Trace& trace) {
  Impl& impl = *impl_;
  const FlowSkillParameters& s = impl.p;
  const double limit = request_.max_duration + kPi / s.max_tilt_velocity + impl.p.stop_allowance;
  impl.machine->run(clock(), trace, s.control_step, limit);
  impl.ctx->end();
  return result();
}

FlowControlResult FlowController::result() const {
  const Impl& impl = *impl_;
  FlowSkillContext& ctx = *impl.ctx;
  FlowControlResult r;
  const MachineStatus status = impl.machine->status();
  if (status == MachineStatus::Failed) {
    r.status = MachineStatus::Failed;
    const MotionResult& failure = ctx.clock().lastFailure();
    if (!failure.ok) {
      r.failure = failure.reason.empty() ? "robot stopped" : failure.reason;
      if (!failure.body_a.empty()) r.failure += ": " + failure.body_a + " / " + failure.body_b;
    } else {
      r.failure = impl.machine->failureReason().empty() ? "failed" : impl.machine->failureReason();
    }
  } else if (status == MachineStatus::TimedOut) {
    r.status = MachineStatus::TimedOut;
  } else if (impl.ended) {
    r.status = ctx.targetWasReached() ? MachineStatus::Ended : MachineStatus::TimedOut;
  } else {
    r.status = status == MachineStatus::Ended ? MachineStatus::Ended : MachineStatus::Running;
  }
  r.target_reached = ctx.targetWasReached();
  if (impl.started) {
    r.poured = ctx.robot().pouredAmount() - ctx.monitor().startAmount();
    r.duration = (impl.ended ? impl.end_time : ctx.robot().time()) - impl.start_time;
  }
  r.skills_used = impl.skills_used;
  r.selections = static_cast<int>(impl.skills_used.size());
  r.max_theta = ctx.maxTheta();
  r.tilt_limited = ctx.tiltLimited();
  r.tilt_limit = ctx.tiltLimit();
  r.refusals = ctx.clock().refusals();
  r.skill_scores = impl.scores;
  r.phi_reports = ctx.phiReports();
  r.spreading_points_reached = static_cast<int>(impl.next_point);
  r.predicted_onset = impl.predicted_onset;
  return r;
}

}  // namespace decant
