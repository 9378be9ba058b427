#include "decant/skills/flow_skills.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace decant {

namespace {

void requireParameters(const FlowSkillParameters& p) {
  requirePositive(p.control_step, "parameters.control_step");
  requirePositive(p.max_tilt_velocity, "parameters.max_tilt_velocity");
  requirePositive(p.pour_tilt_velocity, "parameters.pour_tilt_velocity");
  requireNonNegative(p.pour_hold_flow, "parameters.pour_hold_flow");
  requirePositive(p.tipping_patience, "parameters.tipping_patience");
  requirePositive(p.shaking_timer, "parameters.shaking_timer");
  requirePositive(p.jam_detection, "parameters.jam_detection");
  requirePositive(p.shake_a_frequency, "parameters.shake_a_frequency");
  requirePositive(p.shake_a_stroke, "parameters.shake_a_stroke");
  requirePositive(p.shake_b_frequency, "parameters.shake_b_frequency");
  requirePositive(p.shake_b_stroke, "parameters.shake_b_stroke");
  requireNonNegative(p.shake_b_past_onset, "parameters.shake_b_past_onset");
  requirePositive(p.tap_tilt_velocity, "parameters.tap_tilt_velocity");
  requirePositive(p.tap_tilt_time, "parameters.tap_tilt_time");
  requirePositive(p.tap_duration, "parameters.tap_duration");
  requirePositive(p.tap_stroke, "parameters.tap_stroke");
  requirePositive(p.tap_impulse, "parameters.tap_impulse");
  require(std::isfinite(p.tap_interval) && p.tap_interval >= p.tap_impulse, "parameters.tap_interval",
          "must be finite and at least tap_impulse");
  requirePositive(p.max_vibration_speed, "parameters.max_vibration_speed");
  requireNonNegative(p.min_phi_bout, "parameters.min_phi_bout");
  requirePositive(p.angle_tolerance, "parameters.angle_tolerance");
  require(p.max_back_refusals >= 0, "parameters.max_back_refusals", "must not be negative");
  requireNonNegative(p.escape_rise, "parameters.escape_rise");
  requireNonNegative(p.max_escape_rise, "parameters.max_escape_rise");
  requireNonNegative(p.settle_time, "parameters.settle_time");
  requireNonNegative(p.sensor_lag, "parameters.sensor_lag");
  require(std::isfinite(p.resume_shortfall) && p.resume_shortfall >= 0.0 && p.resume_shortfall < 1.0,
          "parameters.resume_shortfall", "must lie in [0, 1)");
}

void requireSetup(const FlowSkillSetup& s) {
  requireValidPose(s.source_in_tool, "setup.source_in_tool");
  requireValidPose(s.edge_in_source, "setup.edge_in_source");
  requirePositive(s.capacity_mass, "setup.capacity_mass");
  requireNonNegative(s.goal.target_amount, "setup.goal.target_amount");
  requirePositive(s.goal.max_duration, "setup.goal.max_duration");
  requireFinite(s.landing_height, "setup.landing_height");
  if (s.known_fill) requireNonNegative(*s.known_fill, "setup.known_fill");
  if (s.tilt_limit) requireNonNegative(*s.tilt_limit, "setup.tilt_limit");
  require(std::isfinite(s.fixed_phi) && s.fixed_phi >= kShakingAxisLower && s.fixed_phi <= kShakingAxisUpper,
          "setup.fixed_phi", "must lie in [0, pi/2]");
}

/// The tilt in [0, pi] at which the source's z axis points most downward when `rotation` (the
/// source at theta = 0) turns about the world axis `axis`: theta_max of seed 001 §5.2.1. The z
/// component of the rotated axis is c0 + c1 cos(theta) + c2 sin(theta) (Rodrigues), least at
/// atan2(-c2, -c1).

}  // namespace

// ---- Vibration -------------------------------------------------------------------------------

double Vibration::displacement(double t) const {
  if (t <= 0.0) return 0.0;
  const double w = std::fmod(t, period);
  if (w >= cycle) return 0.0;
  return 0.5 * stroke * (1.0 - std::cos(2.0 * kPi * w / cycle));
}

// ---- FlowSkillContext ------------------------------------------------------------------------

FlowSkillContext::FlowSkillContext(RobotInterface& robot, FlowSkillSetup setup, FlowSkillParameters parameters)
    : robot_(robot),
      setup_((requireSetup(setup), std::move(setup))),
      parameters_((requireParameters(parameters), parameters)),
      monitor_(robot, setup_.capacity_mass, parameters_.monitor),
      clock_(std::make_unique<FlowClock>(*this)) {
  phi_ = setup_.fixed_phi;
}

FlowSkillContext::~FlowSkillContext() = default;

Eigen::Matrix3d FlowSkillContext::sourceRotation() const {
  return robot_.toolPose().linear() * setup_.source_in_tool.linear();
}

void FlowSkillContext::begin() {
  if (begun_) return;
  begun_ = true;
  const Pose edge = tippingFrame(setup_.edge_in_source);
  robot_.setPouringEdge(setup_.source_in_tool * edge);
  monitor_.reset();
  start_time_ = robot_.time();
  edge_start_ = robot_.edgePose().translation();
  const Eigen::Matrix3d rotation = sourceRotation();
  const Vec3 axis = (rotation * edge.linear().col(0)).normalized();
  upside_down_ = turnOverTilt(rotation, axis);
  if (setup_.tilt_limit) arm_limit_ = std::max(0.0, *setup_.tilt_limit);
  if (setup_.onset) {
    setup_.onset->start(rotation, heldEstimate());
    last_onset_refresh_ = robot_.time();
  }
  observe();
}

void FlowSkillContext::end() {
  if (!begun_ || ended_) return;
  halt();
  ended_ = true;
}

double FlowSkillContext::theta() const { return robot_.pouringAngle(); }

double FlowSkillContext::tiltLimit() const { return arm_limit_ ? std::min(upside_down_, *arm_limit_) : upside_down_; }

bool FlowSkillContext::atTiltLimit() {
  observe();
  return at_limit_;
}

double FlowSkillContext::atLimitSince() {
  observe();
  return at_limit_since_;
}

bool FlowSkillContext::noteRefusal(double theta) {
  const bool head = applied_head_.squaredNorm() > 0.0;
  const bool shaking = applied_vibration_.squaredNorm() > 0.0;
  if (head || shaking) {
    // The edge motion was too much for the arm: drop it, keep the tilt.
    const double z = robot_.edgePose().translation().z();
    if (applied_head_.z() < 0.0) head_floor_ = z;
    if (applied_head_.z() > 0.0) head_ceiling_ = z;
    if (applied_head_.head<2>().squaredNorm() > 0.0) spreading_refused_ = true;
    if (shaking) {
      vibration_refused_ = true;
      vibration_active_ = vibration_stopping_ = false;
    }
    head_velocity_ = Vec3::Zero();
  } else if (applied_tilt_ > 0.0) {
    const double limit = std::max(0.0, theta);
    arm_limit_ = arm_limit_ ? std::min(*arm_limit_, limit) : limit;
    tilt_velocity_ = 0.0;
  } else if (applied_tilt_ < 0.0) {
    if (++back_refusals_ > parameters_.max_back_refusals) return false;
    // Turning back swings the source's far side down: first lift away from what is below, and go
    // back towards where flow control began (where the tipping was checked), up to
    // max_escape_rise in all.
    if (head_raise_ + parameters_.escape_rise > parameters_.max_escape_rise + 1e-12) return false;
    head_raise_ += parameters_.escape_rise;
    tilt_velocity_ = 0.0;
    const double speed = parameters_.escape_rise / parameters_.control_step;
    const Eigen::Vector2d home = (edge_start_ - robot_.edgePose().translation()).head<2>();
    head_velocity_ = Vec3(0.0, 0.0, speed);
    if (home.norm() > 1e-4) head_velocity_.head<2>() = home.normalized() * std::min(speed, home.norm() / parameters_.control_step);
  } else {
    return false;  // refused while standing still: nothing to give up
  }
  apply();
  return true;
}

void FlowSkillContext::observe() {
  if (!begun_) return;
  monitor_.sample();
  const double now = robot_.time();
  const double theta = robot_.pouringAngle();
  max_theta_ = std::max(max_theta_, theta);
  if (theta >= tiltLimit() - parameters_.angle_tolerance) {
    if (!at_limit_) {
      at_limit_ = true;
      at_limit_since_ = now;
    }
  } else {
    at_limit_ = false;
    at_limit_since_ = std::numeric_limits<double>::infinity();
  }
  if (setup_.onset && now - last_onset_refresh_ >= setup_.onset->parameters().refresh_period) {
    last_onset_refresh_ = now;
    setup_.onset->update(heldEstimate());
  }
}

void FlowSkillContext::setTilt(double velocity) {
  const double vmax = parameters_.max_tilt_velocity;
  double v = std::clamp(std::isfinite(velocity) ? velocity : 0.0, -vmax, vmax);
  if (begun_) {
    observe();
    const double theta = robot_.pouringAngle();
    const double dt = parameters_.control_step;
    if (v > 0.0) v = std::min(v, std::max(0.0, (tiltLimit() - theta) / dt));
    if (v < 0.0) v = std::max(v, -std::max(0.0, theta) / dt);
  }
  tilt_velocity_ = v;
  apply();
}

void FlowSkillContext::tiltToward(double target, double speed) {
  const double step = (target - robot_.pouringAngle()) / parameters_.control_step;
  const double s = std::abs(speed);
  setTilt(std::clamp(step, -s, s));
}

double FlowSkillContext::findFlowVelocity() const {
  const double vmax = parameters_.max_tilt_velocity;
  if (!setup_.onset) return vmax;
  return setup_.onset->findFlowVelocity(robot_.pouringAngle(), vmax);
}

double FlowSkillContext::shakeTilt() const {
  double tilt = tiltLimit();
  if (setup_.onset && setup_.onset->active()) tilt = std::min(tilt, setup_.onset->onset() + parameters_.shake_b_past_onset);
  return tilt;
}

void FlowSkillContext::prepareFindFlow() {
  if (!setup_.onset || !begun_) return;
  setup_.onset->update(heldEstimate());
  last_onset_refresh_ = robot_.time();
}

std::optional<double> FlowSkillContext::heldEstimate() {
  if (setup_.known_fill) return std::max(0.0, *setup_.known_fill - (begun_ ? monitor_.poured() : 0.0));
  return robot_.heldMaterialMass();
}

// ---- edge motion ---------------------------------------------------------------------------

void FlowSkillContext::setHeadVelocity(const Vec3& velocity) {
  head_velocity_ = velocity.allFinite() ? velocity : Vec3::Zero();
  apply();
}

void FlowSkillContext::startVibration(const Vibration& vibration, ShakeKind kind) {
  shake_kind_ = kind;
  if (vibration_refused_) return;  // the arm could not follow the strokes in this skill run
  vibration_ = vibration;
  // A stroke still finishing keeps its base: the new one starts where the edge rests.
  if (!vibration_active_) vibration_base_ = robot_.edgePose().translation();
  vibration_active_ = true;
  vibration_stopping_ = false;
  vibration_start_ = robot_.time();
}

void FlowSkillContext::startBout() {
  const double now = robot_.time();
  bout_start_time_ = now;
  bout_start_amount_ = monitor_.amount();
  bout_open_ = true;
  Vibration v;
  if (shake_kind_ == ShakeKind::ShakingA) {
    v.direction = Vec3::UnitZ();
    v.stroke = parameters_.shake_a_stroke;
    v.cycle = v.period = 1.0 / parameters_.shake_a_frequency;
  } else {
    if (setup_.phi_learner) {
      phi_candidate_ = setup_.phi_learner->next();
      phi_ = phi_candidate_[0];
      phi_pending_ = true;
    } else {
      phi_ = setup_.fixed_phi;
    }
    // shakeB(phi): [sin phi, 0, -cos phi] in the source frame (seed 001 §5.2.2) with x the
    // container's downhill side (see the header), taken in its rising sense.
    const Eigen::Matrix3d rotation = sourceRotation();
    const Vec3 up = rotation.transpose() * Vec3::UnitZ();  // the world's up in the container frame
    Vec3 downhill(-up.x(), -up.y(), 0.0);
    downhill = downhill.norm() > 1e-9 ? Vec3(downhill.normalized()) : Vec3::UnitX();
    Vec3 direction = rotation * (std::sin(phi_) * downhill - std::cos(phi_) * Vec3::UnitZ());
    if (direction.z() < 0.0) direction = -direction;
    v.direction = direction.normalized();
    v.stroke = parameters_.shake_b_stroke;
    v.cycle = v.period = 1.0 / parameters_.shake_b_frequency;
  }
  // The bout lasts the shaking timer rounded up to whole strokes, so it ends at rest.
  const double strokes = std::ceil(parameters_.shaking_timer / v.period - 1e-9);
  bout_end_ = now + strokes * v.period;
  startVibration(v, shake_kind_);
}

void FlowSkillContext::endBout(bool report) {
  if (!bout_open_) return;
  bout_open_ = false;
  if (shake_kind_ != ShakeKind::ShakingB) return;
  const double seconds = robot_.time() - bout_start_time_;
  const double score = monitor_.score(monitor_.amount() - bout_start_amount_, seconds);
  const bool usable = report && seconds >= parameters_.min_phi_bout;
  if (phi_pending_) {
    if (usable)
      setup_.phi_learner->report(phi_candidate_, score);
    else
      setup_.phi_learner->reportFailure(phi_candidate_, "shaking bout too short");
    phi_pending_ = false;
  }
  if (usable) phi_reports_.push_back({phi_, score, seconds});
}

void FlowSkillContext::startShakingA() {
  if (shake_kind_ != ShakeKind::None) stopShaking();
  vibration_refused_ = false;
  shake_kind_ = ShakeKind::ShakingA;
  startBout();
}

void FlowSkillContext::startShakingB() {
  if (shake_kind_ != ShakeKind::None) stopShaking();
  vibration_refused_ = false;
  shake_kind_ = ShakeKind::ShakingB;
  startBout();
}

void FlowSkillContext::startTapping() {
  if (shake_kind_ != ShakeKind::None) stopShaking();
  vibration_refused_ = false;
  Vibration v;
  v.direction = Vec3::UnitZ();
  v.stroke = parameters_.tap_stroke;
  v.cycle = parameters_.tap_impulse;
  v.period = parameters_.tap_interval;
  startVibration(v, ShakeKind::Tapping);
}

void FlowSkillContext::stepShaking() {
  if (shake_kind_ != ShakeKind::ShakingA && shake_kind_ != ShakeKind::ShakingB) return;
  if (robot_.time() < bout_end_ - 1e-9) return;
  endBout(true);
  startBout();
}

void FlowSkillContext::stopShaking() {
  if (shake_kind_ == ShakeKind::None) return;
  endBout(true);
  shake_kind_ = ShakeKind::None;
  if (!vibration_active_ || vibration_stopping_) return;
  // Let the running stroke finish: stop at its end (now, when resting between strokes).
  const double u = robot_.time() - vibration_start_;
  const double w = std::fmod(std::max(0.0, u), vibration_.period);
  const double stop_at = w >= vibration_.cycle ? u : u - w + vibration_.cycle;
  vibration_stopping_ = true;
  bout_end_ = vibration_start_ + stop_at;  // reused as the stroke's end while stopping
}

Vec3 FlowSkillContext::vibrationVelocity() {
  if (!vibration_active_) return Vec3::Zero();
  const double now = robot_.time();
  const double dt = parameters_.control_step;
  double next = now + dt - vibration_start_;
  if (vibration_stopping_) {
    if (now >= bout_end_ - 1e-9) {
      vibration_active_ = false;
      vibration_stopping_ = false;
      return Vec3::Zero();
    }
    next = std::min(next, bout_end_ - vibration_start_);
  }
  const Vec3 target = vibration_base_ + vibration_.direction * vibration_.displacement(next);
  Vec3 v = (target - robot_.edgePose().translation()) / dt;
  const double speed = v.norm();
  if (speed > parameters_.max_vibration_speed) v *= parameters_.max_vibration_speed / speed;
  return v;
}

void FlowSkillContext::apply() {
  applied_tilt_ = tilt_velocity_;
  applied_head_ = head_velocity_;
  applied_vibration_ = vibrationVelocity();
  PouringCommand command;
  command.tilt_velocity = applied_tilt_;
  command.edge_velocity = applied_head_ + applied_vibration_;
  robot_.commandPouring(command);
}

void FlowSkillContext::halt() {
  tilt_velocity_ = 0.0;
  head_velocity_ = Vec3::Zero();
  applied_tilt_ = 0.0;
  applied_head_ = applied_vibration_ = Vec3::Zero();
  robot_.commandPouring(PouringCommand{});
}

// ---- Common ----------------------------------------------------------------------------------

double FlowSkillContext::leadTime() const {
  if (!setup_.onset) return 0.0;
  const double fall = robot_.edgePose().translation().z() - setup_.landing_height;
  return setup_.onset->leadTime(robot_.pouringAngle(), fall, parameters_.max_tilt_velocity);
}

bool FlowSkillContext::targetReached() {
  const double amount = monitor_.poured();
  const double lead = leadTime();
  // A burst rises faster than the short window's mean follows: the latest reading when higher.
  const double flow = std::max({0.0, monitor_.observedFlow(), robot_.flowRate()});
  // A lagging sensor has not shown flow x lag of what already landed (a first-order lag in steady flow).
  const double unseen = flow * parameters_.sensor_lag;
  const double arriving = (setup_.onset ? lead_scale_ * flow * lead : 0.0) + unseen;
  const bool reached = amount + arriving >= setup_.goal.target_amount;
  if (reached) {
    target_was_reached_ = true;
    stop_time_ = robot_.time();
    stop_amount_ = amount;
    stop_arriving_ = arriving;
    // The reading settles within about three time constants of the sensor's lag after the last landing.
    stop_lead_ = lead + 3.0 * parameters_.sensor_lag;
    stop_settled_ = false;
  }
  return reached;
}

StopCheck FlowSkillContext::checkStop() {
  if (!target_was_reached_ || stop_settled_) return StopCheck::Settled;
  const double settle = parameters_.settle_time;
  if (robot_.time() - stop_time_ < stop_lead_ + settle - 1e-9 || !monitor_.noflowin(settle, stop_time_))
    return StopCheck::Settling;
  // Decided once per stop: the readings are noisy, and a check repeated over them would find a low one.
  stop_settled_ = true;
  const double amount = monitor_.poured();
  if (amount >= setup_.goal.target_amount - parameters_.resume_shortfall * setup_.capacity_mass) return StopCheck::Settled;
  if (stop_arriving_ > 0.0) lead_scale_ *= std::clamp((amount - stop_amount_) / stop_arriving_, 0.0, 1.0);
  target_was_reached_ = false;
  return StopCheck::Short;
}

bool FlowSkillContext::timeUp() const {
  return begun_ && robot_.time() - start_time_ >= setup_.goal.max_duration - 1e-9;
}

bool FlowSkillContext::commonStop() { return targetReached() || timeUp(); }

// ---- FlowClock -------------------------------------------------------------------------------

double FlowClock::now() const { return context_.robot().time(); }

bool FlowClock::wait(double seconds) {
  RobotInterface& robot = context_.robot();
  const double start = robot.time();
  MotionResult result = robot.wait(seconds);
  for (int attempt = 0; !result.ok; ++attempt) {
    // Only "ik" (the arm cannot) and "blocked" (a collision guard will not) while flow control
    // runs are limits; a robot that refuses without letting time pass gets up to three more tries
    // with what the context gave up each time.
    if ((result.reason != "ik" && result.reason != "blocked") || !context_.active()) {
      last_failure_ = result;
      return false;
    }
    if (attempt >= 3 || !context_.noteRefusal(robot.pouringAngle())) {
      last_failure_ = result;
      last_failure_.reason = result.reason == "blocked"
                                 ? "blocked: the collision guard refuses every motion flow control has left"
                                 : "ik: the arm cannot turn the source back";
      return false;
    }
    ++refusals_;
    const double remaining = seconds - (robot.time() - start);
    if (remaining <= 1e-9) break;
    result = robot.wait(remaining);
  }
  if (result.ok) context_.noteStep();
  if (context_.active()) context_.observe();
  return true;
}

// ---- the skill machines (seed 001 Fig. 7) ------------------------------------------------------

namespace {

using Context = std::shared_ptr<FlowSkillContext>;

/// What a skill machine's states share while being built.
struct Build {
  Context c;
  StateMachine* m;  // the machine owns its states' closures; a raw pointer avoids a cycle
  bool standalone;
  /// Where a terminal condition goes: Stop standalone, [END] (the controller's selection) nested.
  std::string done() const { return standalone ? "stop" : kEndState; }
  /// The Common stop condition of seed 001 Fig. 7 (standalone only; the controller has its own).
  void common(StateBuilder& state) const {
    if (!standalone) return;
    Context ctx = c;
    state.when([ctx] { return ctx->commonStop(); }, "stop");
  }
  /// Robot time at which the current state was entered.
  double entered() const { return c->robot().time() - m->elapsedInState(); }
  /// The standalone Stop state: back to theta = 0 (the stroke finishing), then [END]; a stop on
  /// the target that checkStop() finds premature goes back to `resume` (as the controller's does).
  void stop(const std::string& resume, std::function<void()> entry = {}) const {
    if (!standalone) return;
    Context ctx = c;
    const double vmax = ctx->parameters().max_tilt_velocity;
    const double tol = ctx->parameters().angle_tolerance;
    m->state("stop")
        .entry([ctx, entry] {
          ctx->stopShaking();
          if (entry) entry();
        })
        .when([ctx] { return ctx->checkStop() == StopCheck::Short && !ctx->timeUp(); }, resume)
        .when([ctx, tol] { return ctx->theta() <= tol && !ctx->vibrating(); }, kEndState, [ctx] { ctx->end(); })
        .otherwise("", [ctx, vmax] { ctx->tiltToward(0.0, vmax); });
  }
};

Build builder(const std::shared_ptr<StateMachine>& machine, const Context& context, SkillMode mode) {
  require(context != nullptr, "context", "must not be null");
  return Build{context, machine.get(), mode == SkillMode::Standalone};
}

}  // namespace

std::shared_ptr<StateMachine> makeTipping(std::shared_ptr<FlowSkillContext> context, SkillMode mode) {
  auto machine = std::make_shared<StateMachine>("tipping");
  const Build b = builder(machine, context, mode);
  const Context c = context;
  const FlowSkillParameters& p = c->parameters();
  const double vmax = p.max_tilt_velocity, tol = p.angle_tolerance, patience = p.tipping_patience;
  const double pour_velocity = p.pour_tilt_velocity;
  const std::string done = b.done();

  // To Init: back to theta = 0 when a previous skill or try left the container tilted.
  StateBuilder& to_init = machine->state("to_init").entry([c] { c->begin(); });
  b.common(to_init);
  to_init.when([c, tol] { return c->theta() <= tol; }, "find_flow", [c] { c->setTilt(0.0); })
      .otherwise("", [c, vmax] { c->tiltToward(0.0, vmax); });

  // Find Flow (Phase 1): increase theta until flow is observed; at the tilt limit the patience
  // noflowin(5) gives up.
  StateBuilder& find_flow = machine->state("find_flow").entry([c] { c->prepareFindFlow(); });
  b.common(find_flow);
  find_flow.when([c] { return c->monitor().flow(); }, "pour", [c] { c->setTilt(0.0); })
      .when([c, patience] { return c->atTiltLimit() && c->monitor().noflowin(patience, c->atLimitSince()); }, done,
            [c] { c->setTilt(0.0); })
      .otherwise("", [c] { c->setTilt(c->findFlowVelocity()); });

  // Pour (Phase 2): hold theta while flow is observed, tilt on slowly while it is not (a trickle
  // below pour_hold_flow counts as not: it would take forever); no flow at all for 5 s (a jam, or
  // nothing left) ends tipping.
  StateBuilder& pour = machine->state("pour");
  b.common(pour);
  const Build bb = b;
  const double hold_flow = p.pour_hold_flow * c->setup().capacity_mass;
  pour.when([c, bb, patience] { return c->monitor().noflowin(patience, bb.entered()); }, done, [c] { c->setTilt(0.0); })
      .when([c, hold_flow] { return c->monitor().flow() && c->monitor().observedFlow() >= hold_flow; }, "",
            [c] { c->setTilt(0.0); })
      .otherwise("", [c, pour_velocity] { c->setTilt(pour_velocity); });

  // Stop (Phase 3): back to theta = 0.
  b.stop("find_flow");
  return machine;
}

namespace {

/// The "shake" state shaking A and B share: `start` on entry, strokes at a held tilt, the Common
/// condition, and jam detection (noflowin(jam_detection) since entry) going to `done`.
void addShakeState(StateMachine& machine, const Build& b, const Context& c, const std::string& done,
                   std::function<void()> start) {
  const double jam = c->parameters().jam_detection;
  StateBuilder& shake = machine.state("shake").entry(std::move(start));
  b.common(shake);
  const Build bb = b;
  shake.when([c, bb, jam] { return c->monitor().noflowin(jam, bb.entered()); }, done, [c] { c->stopShaking(); })
      .otherwise("", [c] {
        c->stepShaking();
        c->setTilt(0.0);
      });
}

}  // namespace

std::shared_ptr<StateMachine> makeShakingA(std::shared_ptr<FlowSkillContext> context, SkillMode mode) {
  auto machine = std::make_shared<StateMachine>("shaking_a");
  const Build b = builder(machine, context, mode);
  const Context c = context;
  const double vmax = c->parameters().max_tilt_velocity;
  const std::string done = b.done();

  // To Max: upside down (or as far as the arm tilts); flow is ignored but for the Common stop.
  StateBuilder& to_max = machine->state("to_max").entry([c] { c->begin(); });
  b.common(to_max);
  to_max.when([c] { return c->atTiltLimit(); }, "shake", [c] { c->setTilt(0.0); })
      .otherwise("", [c, vmax] { c->tiltToward(c->tiltLimit(), vmax); });

  // Shake: shakeA() in bouts of the shaking timer; no flow for 2 s (jam detection) ends it.
  addShakeState(*machine, b, c, done, [c] { c->startShakingA(); });

  b.stop("to_max");
  return machine;
}

std::shared_ptr<StateMachine> makeShakingB(std::shared_ptr<FlowSkillContext> context, SkillMode mode) {
  auto machine = std::make_shared<StateMachine>("shaking_b");
  const Build b = builder(machine, context, mode);
  const Context c = context;
  const std::string done = b.done();

  // Find Flow: tilt until flow is observed (or, without flow, up to shakeTilt(): past the
  // predicted onset, or as far as the arm tilts), then shake there.
  const double tol = c->parameters().angle_tolerance;
  StateBuilder& find_flow = machine->state("find_flow").entry([c] {
    c->begin();
    c->prepareFindFlow();
  });
  b.common(find_flow);
  find_flow
      .when([c, tol] { return c->monitor().flow() || c->atTiltLimit() || c->theta() >= c->shakeTilt() - tol; }, "shake",
            [c] { c->setTilt(0.0); })
      .otherwise("", [c] { c->tiltToward(c->shakeTilt(), c->findFlowVelocity()); });

  // Shake: shakeB(phi) in bouts (phi drawn before and scored after each); jam detection ends it.
  addShakeState(*machine, b, c, done, [c] { c->startShakingB(); });

  b.stop("find_flow");
  return machine;
}

std::shared_ptr<StateMachine> makeTapping(std::shared_ptr<FlowSkillContext> context, SkillMode mode) {
  auto machine = std::make_shared<StateMachine>("tapping");
  const Build b = builder(machine, context, mode);
  const Context c = context;
  const FlowSkillParameters& p = c->parameters();
  const double tilt_time = p.tap_tilt_time, tap_time = p.tap_duration, patience = p.tipping_patience;
  const double tap_velocity = p.tap_tilt_velocity;
  const std::string done = b.done();
  StateMachine* m = machine.get();

  // To Tap: rtotap(); with one arm there is no tapping gripper to move (see the header).
  machine->state("to_tap").entry([c] { c->begin(); }).when([] { return true; }, "tilt");

  // Tilt: a short slow tilt (elapsed timer), then tap again; flow found: tap there.
  StateBuilder& tilt = machine->state("tilt").entry([c] { c->prepareFindFlow(); });
  b.common(tilt);
  tilt.when([c, m, tilt_time] { return c->monitor().flow() || c->atTiltLimit() || m->elapsedInState() >= tilt_time; },
            "tap", [c] { c->setTilt(0.0); })
      .otherwise("", [c, tap_velocity] { c->setTilt(std::min(c->findFlowVelocity(), tap_velocity)); });

  // Tap: vibrate() with theta held; while flow comes, keep tapping; after the tapping time without
  // flow, tilt on; at the tilt limit the tipping patience gives up.
  StateBuilder& tap = machine->state("tap").entry([c] { c->startTapping(); });
  b.common(tap);
  tap.when([c, patience] { return c->atTiltLimit() && c->monitor().noflowin(patience, c->atLimitSince()); }, done,
           [c] { c->stopShaking(); })
      .when([c, m, tap_time] { return m->elapsedInState() >= tap_time && !c->monitor().flow() && !c->atTiltLimit(); },
            "tilt", [c] { c->stopShaking(); })
      .otherwise("", [c] { c->setTilt(0.0); });

  // Stop: rtoinit() (nothing to move with one arm), back to theta = 0.
  b.stop("tilt");
  return machine;
}

const std::vector<std::string>& flowSkillNames() {
  static const std::vector<std::string> names = {"tipping", "shaking_a", "shaking_b", "tapping"};
  return names;
}

std::shared_ptr<StateMachine> makeFlowSkill(const std::string& name, std::shared_ptr<FlowSkillContext> context, SkillMode mode) {
  if (name == "tipping") return makeTipping(std::move(context), mode);
  if (name == "shaking_a") return makeShakingA(std::move(context), mode);
  if (name == "shaking_b") return makeShakingB(std::move(context), mode);
  if (name == "tapping") return makeTapping(std::move(context), mode);
  throw InvalidArgument("name", "unknown flow skill '" + name + "' (tipping, shaking_a, shaking_b, tapping)");
}

}  // namespace decant
