// The physics robot (physics_robot.hpp): a PhysicsWorld holding the scene, a PhysicsArm, the two
// container shells and the source's particles, driven per control period.

#include "decant/sim/physics_robot.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/kinematics/trajectory_limits.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace decant {

namespace {

constexpr double kTimeEpsilon = 1e-9;
/// Seeds of the robot's streams (the particles take options.seed itself).
constexpr std::uint64_t kNoiseStream = 0x6e6f697365ULL;
constexpr std::uint64_t kIkStream = 0x696bULL;

MotionResult failure(std::string reason, double seconds) {
  MotionResult r;
  r.ok = false;
  r.reason = std::move(reason);
  r.seconds = seconds;
  return r;
}

/// The world pose at which a container's shell stands on what its model frame stands on: the
/// shell reaches below the model's base (its bottom plate), so the body is raised by that much.
Pose standingPose(const ContainerModel& container, const Pose& pose, const PhysicsContainerOptions& options) {
  const double below = -std::min(0.0, boundingBox(containerShellShapes(container, options)).min().z());
  Pose raised = pose;
  raised.translation() += pose.linear().col(2) * below;
  return raised;
}

}  // namespace

struct PhysicsRobot::Impl {
  std::shared_ptr<const KinematicModel> model;
  Situation situation;
  PhysicsRobotOptions options;
  double start_time = 0.0;
  std::unique_ptr<PhysicsWorld> world;  // declared first: destroyed last
  std::unique_ptr<PhysicsArm> arm;
  std::unique_ptr<ParticleSet> particles;
  int table = -1, source = -1, receiver = -1;
  std::set<int> scene;   ///< Table, obstacles, receiver.
  std::set<int> hand;    ///< Link bodies of the hand (fingers and the links they hang from).
  std::vector<int> fingers;
  int steps_per_period = 1;

  // Grip.
  bool gripped = false;                ///< A grasp is established (and not released).
  bool holding_now = false;            ///< Both fingers press on the source (the last period).
  Pose source_in_tool = Pose::Identity();  ///< At the grasp.
  double grip_force = 0.0;             ///< gripWithForce's force; 0 after a position grasp.

  // Pouring control.
  std::optional<Pose> edge_in_tool;
  PouringCommand command;
  Pose edge_reference = Pose::Identity();
  bool reference_stale = true;
  double theta = 0.0;
  Eigen::VectorXd q_command;           ///< The last commanded joints (IK seed).
  IkSolver ik;
  IkSettings ik_settings;
  long ik_calls = 0;

  // Sensors and truth.
  mutable RandomStream noise;
  double lagged = 0.0, reading = 0.0, previous_reading = 0.0;
  bool collided = false, slipped = false;
  double off_fingers = 0.0;            ///< How long the held source has been off a finger [s].
  std::string collision_a, collision_b;

  Impl(std::shared_ptr<const KinematicModel> m, const Situation& s, const PhysicsRobotOptions& o)
      : model(std::move(m)), situation(s), options(o), ik(*model), noise(o.seed ^ kNoiseStream) {}

  double period() const { return options.control_step; }

  Pose toolPose() const { return arm->toolPose(); }

  /// Once per control period: contacts (grip, collisions, slip) and the scale. Returns why the
  /// motion must stop, or "".
  std::string update(bool releasing = false) {
    const std::vector<PhysicsContact> contacts = world->contacts();
    std::vector<double> finger_force(fingers.size(), 0.0);
    std::string why;
    for (const PhysicsContact& c : contacts) {
      for (std::size_t f = 0; f < fingers.size(); ++f)
        if ((c.body_a == fingers[f] && c.body_b == source) || (c.body_b == fingers[f] && c.body_a == source))
          finger_force[f] += c.normal_force;
    }
    holding_now = !fingers.empty() &&
                  std::all_of(finger_force.begin(), finger_force.end(), [&](double f) { return f >= options.hold_force; });
    for (const PhysicsContact& c : contacts) {
      if (collided) break;
      const bool deep = c.depth > options.collision_depth;
      if (!deep && !(c.normal_force > options.touch_force)) continue;
      const auto kind = [&](int body) { return world->bodyKind(body); };
      const auto isScene = [&](int body) { return scene.count(body) > 0; };
      const auto isLink = [&](int body) { return kind(body) == PhysicsBodyKind::Link; };
      bool hit = false;
      for (int k = 0; k < 2 && !hit; ++k) {
        const int a = k == 0 ? c.body_a : c.body_b, b = k == 0 ? c.body_b : c.body_a;
        if (isLink(a) && isScene(b)) hit = true;                                // the arm hits the scene
        if (isLink(a) && b == source && !hand.count(a)) hit = true;             // the arm hits the source
        if (a == source && isScene(b) && b != table) hit = true;                 // the source hits the scene
        if (a == source && b == table && holding_now && deep) hit = true;        // pressed into the table
      }
      if (hit) {
        collided = true;
        collision_a = world->bodyName(c.body_a);
        collision_b = world->bodyName(c.body_b);
        why = "collision";
      }
    }
    if (gripped && !releasing) {
      // The grasped point (the tool origin at the grasp, fixed in the source) and the turn.
      const Pose now = toolPose().inverse() * world->bodyPose(source);
      const Vec3 grasped_in_source = source_in_tool.inverse().translation();
      const double slid = (now * grasped_in_source).norm();
      const double turned = Eigen::AngleAxisd(source_in_tool.linear().transpose() * now.linear()).angle();
      off_fingers = holding_now ? 0.0 : off_fingers + period();
      const bool lost = off_fingers > options.lost_time - 1e-9;
      if (lost || slid > options.slip_distance) {
        gripped = false;
        slipped = true;
        if (why.empty())
          why = lost ? "source slipped from the grip: the fingers lost it for " + std::to_string(off_fingers) + " s"
                             : "source slipped from the grip: it slid " + std::to_string(slid) + " m and turned " +
                                   std::to_string(turned) + " rad in the hand";
      }
    }
    // The scale: a first-order lag of the particles in the receiver, its bias and noise.
    const double truth = particles->massInside(receiver, situation.receiver);
    const double dt = period();
    lagged = options.scale_lag > 0.0 ? lagged + (1.0 - std::exp(-dt / options.scale_lag)) * (truth - lagged) : truth;
    previous_reading = reading;
    reading = lagged + options.scale_bias + options.scale_noise * noise.normal();
    return why;
  }

  /// Steps one control period with the arm's reference moving linearly from `from` to `to`.
  std::string runPeriod(const Eigen::VectorXd& from, const Eigen::VectorXd& to, bool releasing = false) {
    const Eigen::VectorXd velocity = (to - from) / period();
    for (int k = 1; k <= steps_per_period; ++k) {
      arm->setArmReference(from + (to - from) * (static_cast<double>(k) / steps_per_period), velocity);
      arm->step();
    }
    return update(releasing);
  }

  /// Grip established when both fingers press: the source's place in the hand from now on.
  void noteGrip() {
    if (holding_now && !gripped) {
      gripped = true;
      off_fingers = 0.0;
      source_in_tool = toolPose().inverse() * world->bodyPose(source);
    }
  }

  /// Moves the fingers towards `opening` with at most `force`, until they get there or stall.
  MotionResult moveFingers(double opening, double force) {
    const double start = world->time();
    const bool opening_wider = opening > arm->gripperOpening() + 1e-4;
    if (opening_wider) gripped = false;  // a release
    arm->setGripperReference(opening, options.gripper_speed, force);
    const Eigen::VectorXd q = q_command;
    const double distance = std::abs(opening - arm->gripperOpening());
    const long max_periods = static_cast<long>(std::ceil((distance / options.gripper_speed + 0.5) / period()));
    double last = arm->gripperOpening();
    for (long p = 0; p < max_periods; ++p) {
      const std::string why = runPeriod(q, q, opening_wider);
      if (!why.empty()) return failure(why, world->time() - start);
      if (!opening_wider) noteGrip();
      const double now = arm->gripperOpening();
      const bool arrived = std::abs(now - opening) < 5e-4;
      const bool stalled = p >= 2 && std::abs(now - last) < 1e-5;
      last = now;
      if (arrived || stalled) break;
    }
    MotionResult r;
    r.seconds = world->time() - start;
    return r;
  }
};

PhysicsRobot::PhysicsRobot(std::shared_ptr<const KinematicModel> model, const Situation& situation,
                           const MaterialModel& material, double fill_mass, PhysicsRobotOptions options) {
  require(model != nullptr, "model", "must not be null");
  require(model->robot().gripper.has_value(), "model", "robot '" + model->robot().name + "' has no gripper");
  requireValidSituation(situation);
  require(!situation.source_in_tool, "situation.source_in_tool",
          "the physics simulator starts with the source standing (a grasp is made by closing the fingers)");
  requirePositive(options.control_step, "options.control_step");
  requirePositive(options.gripper_speed, "options.gripper_speed");
  requirePositive(options.max_grip_force, "options.max_grip_force");
  requirePositive(options.hold_force, "options.hold_force");
  requireNonNegative(options.collision_depth, "options.collision_depth");
  requirePositive(options.touch_force, "options.touch_force");
  requirePositive(options.slip_distance, "options.slip_distance");
  requirePositive(options.lost_time, "options.lost_time");
  requireNonNegative(options.flight_speed, "options.flight_speed");
  requirePositive(options.max_joint_step, "options.max_joint_step");
  requireNonNegative(options.scale_lag, "options.scale_lag");
  requireFinite(options.scale_bias, "options.scale_bias");
  requireNonNegative(options.scale_noise, "options.scale_noise");
  impl_ = std::make_unique<Impl>(model, situation, options);
  Impl& r = *impl_;
  r.world = std::make_unique<PhysicsWorld>(options.world);
  r.steps_per_period = std::max(1, static_cast<int>(std::lround(options.control_step / options.world.time_step)));

  PhysicsWorld& w = *r.world;
  r.table = w.addStaticBody(kTableBody, situation.table.shapes, situation.table.pose);
  r.scene.insert(r.table);
  for (std::size_t k = 0; k < situation.obstacles.size(); ++k)
    r.scene.insert(w.addStaticBody(situation.obstacles[k].name, situation.obstacles[k].shapes, situation.obstacles[k].pose));
  r.receiver = addContainerBody(w, kReceiverBody, situation.receiver,
                                standingPose(situation.receiver, situation.receiver_pose, options.containers),
                                ContainerBodyKind::Static, options.containers);
  r.scene.insert(r.receiver);
  r.source = addContainerBody(w, kSourceBody, situation.source,
                              standingPose(situation.source, situation.source_pose, options.containers),
                              ContainerBodyKind::Dynamic, options.containers);
  r.particles = std::make_unique<ParticleSet>(w, r.source, situation.source, material, fill_mass, options.seed,
                                              options.particles);
  ParticleSet* particles = r.particles.get();
  w.setBeforeStep([particles] { particles->applyForces(); });
  r.arm = std::make_unique<PhysicsArm>(w, model, situation.base_pose, situation.joints, situation.gripper_opening,
                                       options.arm);
  r.arm->setGripperReference(situation.gripper_opening, options.gripper_speed, options.max_grip_force);
  for (const std::string& link : model->robot().handLinks())
    if (const int body = r.arm->linkBody(link); body >= 0) r.hand.insert(body);
  for (const std::string& link : model->robot().gripper->finger_links)
    if (const int body = r.arm->linkBody(link); body >= 0) r.fingers.push_back(body);
  r.q_command = situation.joints;
  r.start_time = w.time();
  r.update();
}

PhysicsRobot::~PhysicsRobot() {
  if (impl_ && impl_->world) impl_->world->setBeforeStep({});
}

int PhysicsRobot::dof() const { return impl_->model->dof(); }

Eigen::VectorXd PhysicsRobot::jointPositions() const { return impl_->arm->jointPositions(); }

Pose PhysicsRobot::toolPose() const { return impl_->toolPose(); }

double PhysicsRobot::gripperOpening() const { return impl_->arm->gripperOpening(); }

// Held from the grip until it is released or lost: a pad briefly off the source (lost_time) is
// still a hold, as the slip rule counts it.
bool PhysicsRobot::holding() const { return impl_->gripped; }

double PhysicsRobot::time() const { return impl_->world->time() - impl_->start_time; }

MotionResult PhysicsRobot::wait(double seconds) {
  require(std::isfinite(seconds) && seconds > 0.0, "seconds", "must be finite and > 0");
  Impl& r = *impl_;
  const long count = std::max(1L, static_cast<long>(std::ceil(seconds / r.period() - kTimeEpsilon)));
  const bool moving = r.edge_in_tool && (r.command.tilt_velocity != 0.0 || !r.command.edge_velocity.isZero(0.0));
  const double start = r.world->time();
  for (long i = 0; i < count; ++i) {
    if (!moving) {
      if (std::string why = r.runPeriod(r.q_command, r.q_command); !why.empty())
        return failure(why, r.world->time() - start);
      continue;
    }
    if (!holding()) {
      r.runPeriod(r.q_command, r.q_command);
      return failure("not holding", r.world->time() - start);
    }
    if (r.reference_stale) {
      r.edge_reference = r.toolPose() * *r.edge_in_tool;
      r.reference_stale = false;
    }
    const double angle = r.command.tilt_velocity * r.period();
    Pose desired = r.edge_reference;
    desired.linear() = r.edge_reference.linear() * Eigen::AngleAxisd(angle, Vec3::UnitX()).toRotationMatrix();
    desired.translation() += r.command.edge_velocity * r.period();
    const Pose tool_target = desired * r.edge_in_tool->inverse(Eigen::Isometry);
    const IkResult ik = r.ik.solve(worldIkRequest(r.situation.base_pose, tool_target, r.q_command,
                                                  (r.options.seed ^ kIkStream) + static_cast<std::uint64_t>(r.ik_calls++),
                                                  r.ik_settings));
    const double jump = ik.q.size() == r.q_command.size() ? (ik.q - r.q_command).cwiseAbs().maxCoeff() : 1e9;
    if (!ik.ok() || jump > r.options.max_joint_step) {
      r.runPeriod(r.q_command, r.q_command);
      return failure("ik", r.world->time() - start);
    }
    const Eigen::VectorXd from = r.q_command;
    r.q_command = ik.q;
    r.edge_reference = desired;
    r.theta += angle;
    if (std::string why = r.runPeriod(from, r.q_command); !why.empty()) {
      r.arm->hold();
      r.q_command = r.arm->jointPositions();
      return failure(why, r.world->time() - start);
    }
  }
  MotionResult result;
  result.seconds = r.world->time() - start;
  return result;
}

MotionResult PhysicsRobot::executeTrajectory(const JointTrajectory& trajectory) {
  Impl& r = *impl_;
  trajectory.requireValid(r.model->dof(), "trajectory");
  r.reference_stale = true;
  JointTrajectory run = trajectory;
  if (r.gripped) run.gripper_openings.clear();  // the fingers keep squeezing the source
  long steps = 0;
  const auto monitor = [&]() -> std::string {
    if (++steps % r.steps_per_period != 0) return "";
    return r.update();
  };
  const TrackingResult tracked = r.arm->track(run, r.period(), monitor);
  r.q_command = tracked.ok ? trajectory.positions.back() : r.arm->jointPositions();
  if (!tracked.ok) {
    MotionResult out = failure(tracked.reason, tracked.seconds);
    if (tracked.reason == "collision") {
      out.body_a = r.collision_a;
      out.body_b = r.collision_b;
    }
    return out;
  }
  if (!r.gripped) r.noteGrip();
  MotionResult out;
  out.seconds = tracked.seconds;
  return out;
}

MotionResult PhysicsRobot::moveGripper(double opening) {
  const GripperModel& gripper = *impl_->model->robot().gripper;
  require(std::isfinite(opening) && opening >= gripper.min_opening - 1e-9 && opening <= gripper.max_opening + 1e-9,
          "opening", "must lie in the gripper's range [" + std::to_string(gripper.min_opening) + ", " +
                         std::to_string(gripper.max_opening) + "] m");
  impl_->grip_force = 0.0;
  return impl_->moveFingers(opening, impl_->options.max_grip_force);
}

MotionResult PhysicsRobot::gripWithForce(double force) {
  Impl& r = *impl_;
  require(std::isfinite(force) && force > 0.0 && force <= r.options.max_grip_force, "force",
          "must lie in (0, " + std::to_string(r.options.max_grip_force) + "] N");
  MotionResult result = r.moveFingers(r.model->robot().gripper->min_opening, force);
  if (!result.ok) return result;
  if (!holding()) return failure("nothing between the fingers", result.seconds);
  r.grip_force = force;
  return result;
}

void PhysicsRobot::setPouringEdge(const Pose& edge_in_tool) {
  requireValidPose(edge_in_tool, "edge_in_tool");
  impl_->edge_in_tool = edge_in_tool;
  impl_->command = PouringCommand{};
  impl_->theta = 0.0;
  impl_->reference_stale = true;
}

void PhysicsRobot::commandPouring(const PouringCommand& command) {
  if (!impl_->edge_in_tool) throw std::logic_error("commandPouring before setPouringEdge");
  requireFinite(command.tilt_velocity, "command.tilt_velocity");
  require(command.edge_velocity.allFinite(), "command.edge_velocity", "must be finite");
  impl_->command = command;
}

double PhysicsRobot::pouringAngle() const { return impl_->theta; }

Pose PhysicsRobot::edgePose() const {
  return impl_->edge_in_tool ? impl_->toolPose() * *impl_->edge_in_tool : impl_->toolPose();
}

double PhysicsRobot::pouredAmount() const { return impl_->reading; }

double PhysicsRobot::flowRate() const { return (impl_->reading - impl_->previous_reading) / impl_->period(); }

std::optional<double> PhysicsRobot::heldMaterialMass() const {
  const Impl& r = *impl_;
  if (!r.options.held_mass_sensor || !holding()) return std::nullopt;
  return r.particles->massInside(r.source, r.situation.source) + r.options.scale_noise * r.noise.normal();
}

SimulatedTruth PhysicsRobot::truth() const {
  const Impl& r = *impl_;
  SimulatedTruth t;
  t.in_receiver = r.particles->massInside(r.receiver, r.situation.receiver);
  t.held = r.particles->massInside(r.source, r.situation.source);
  const double outside = r.particles->totalMass() - t.in_receiver - t.held;
  // Of the rest, what still moves is falling (towards the receiver or not); the rest lies spilled.
  double moving = 0.0;
  for (int i = 0; i < r.particles->count(); ++i) {
    const int body = r.particles->body(i);
    if (r.world->linearVelocity(body).norm() <= r.options.flight_speed) continue;
    const Pose in_receiver = r.world->bodyPose(r.receiver).inverse() * r.world->bodyPose(body);
    const Pose in_source = r.world->bodyPose(r.source).inverse() * r.world->bodyPose(body);
    if (innerVolumeContains(r.situation.receiver, in_receiver.translation()) ||
        innerVolumeContains(r.situation.source, in_source.translation()))
      continue;
    moving += r.particles->material().mass;
  }
  t.in_flight = std::min(std::max(0.0, outside), moving);
  t.spilled = std::max(0.0, outside - t.in_flight);
  t.grip_force = r.gripped ? r.grip_force : 0.0;
  t.slipped = r.slipped;
  t.collided = r.collided;
  t.collision_a = r.collision_a;
  t.collision_b = r.collision_b;
  return t;
}

Pose PhysicsRobot::sourcePose() const { return impl_->world->bodyPose(impl_->source); }

const PhysicsWorld& PhysicsRobot::world() const { return *impl_->world; }

const ParticleSet& PhysicsRobot::particles() const { return *impl_->particles; }

const PhysicsRobotOptions& PhysicsRobot::options() const { return impl_->options; }

}  // namespace decant
