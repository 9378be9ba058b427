#include "decant/sim/simulated_robot.hpp"

#include "decant/collision/collision_request.hpp"
#include "decant/collision/collision_world.hpp"
#include "decant/collision/situation_scene.hpp"
#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/kinematics/trajectory_limits.hpp"
#include "decant/kinematics/trajectory_sampling.hpp"
#include "decant/model/container_rim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

namespace decant {
namespace {

/// A trajectory's first waypoint must match the current joints this closely [rad] (issue 5 §3 brief).
constexpr double kStartTolerance = 1e-3;
/// A released source counts as standing, and a held one as resting on the table (the grip model),
/// when its z axis is within this of the vertical [rad] (see SimulatedRobotOptions::support_tolerance).
constexpr double kUprightTolerance = 0.1;
/// Finger travel between collision checks while the gripper moves [m] (the 5 mm tool step of
/// TrajectoryCheckOptions).
constexpr double kFingerCheckStep = 0.005;
/// Joint change between collision checks within one pouring control step [rad] (1 deg, as
/// TrajectoryCheckOptions).
constexpr double kPouringCheckJointStep = 0.017453292519943295;
/// A held or standing source may touch the table this deep without it counting as a collision [m]
/// (ours): the source stands on the table top, and lifting it starts in contact; IK tolerances
/// (1e-4 m) put it a hair inside. A held source at most this far above the table top still rests
/// on it, so the table, not the grip, carries it (the grip model).
constexpr double kRestingDepth = 1e-3;
/// Times closer than this count as equal when cutting motions into control steps [s].
constexpr double kTimeEpsilon = 1e-9;
/// Mixes options.seed with the control-step count into the IK restart seed of each pouring step.
constexpr std::uint64_t kSeedMix = 0x9E3779B97F4A7C15ULL;

/// Even-odd test of a point against a polygon, both in the world xy plane.
bool insidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

/// Parameter along the segment [a, b] (in [0, 1]) and along the line o + s d of their closest
/// points; returns the distance between them.
double lineSegmentDistance(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, double* along_line) {
  const Vec3 u = b - a;
  const Vec3 w = a - o;
  const double dd = d.dot(d), du = d.dot(u), uu = u.dot(u), dw = d.dot(w), uw = u.dot(w);
  const double denominator = dd * uu - du * du;
  // Segment parameter minimising the distance to the line; parallel lines take the segment's start.
  double t = denominator > 1e-12 ? (du * dw - dd * uw) / denominator : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 q = a + t * u;
  const double s = d.dot(q - o) / dd;
  if (along_line != nullptr) *along_line = s;
  return (o + s * d - q).norm();
}

MotionResult failure(std::string reason, double seconds) {
  MotionResult r;
  r.ok = false;
  r.reason = std::move(reason);
  r.seconds = seconds;
  return r;
}

void requireOptions(const SimulatedRobotOptions& o) {
  requirePositive(o.control_step, "options.control_step");
  requirePositive(o.gripper_speed, "options.gripper_speed");
  requireNonNegative(o.grasp_tolerance, "options.grasp_tolerance");
  requireNonNegative(o.support_tolerance, "options.support_tolerance");
  requireNonNegative(o.link_padding, "options.link_padding");
  requirePositive(o.max_joint_step, "options.max_joint_step");
  requirePositive(o.max_grip_force, "options.max_grip_force");
  requirePositive(o.grip_friction, "options.grip_friction");
  requireNonNegative(o.scale_lag, "options.scale_lag");
  require(std::isfinite(o.scale_bias), "options.scale_bias", "is not finite");
  requireNonNegative(o.min_stream_width, "options.min_stream_width");
  requireNonNegative(o.stream_width_share, "options.stream_width_share");
  require(std::isfinite(o.max_grasp_tilt) && o.max_grasp_tilt >= 0.0 && o.max_grasp_tilt <= 0.5 * kPi,
          "options.max_grasp_tilt", "must lie in [0, pi/2]");
}

}  // namespace

struct SimulatedRobot::Impl {
  std::shared_ptr<const KinematicModel> model;
  SimulatedRobotOptions options;
  GripperModel gripper;
  CollisionWorld world;      ///< The scene's truth, robot links padded by options.link_padding.
  SituationScene scene;      ///< Keeps `world` in step with `state`.
  IkSolver ik;               ///< Pouring control's IK, with the planners' settings.
  IkSettings ik_settings;
  KinematicData data;        ///< FK scratch of the robot itself.
  KinematicData sampling;    ///< Scratch of forEachTrajectoryState (kept apart from `data`).
  Situation state;           ///< The truth: joints, opening, source pose or source_in_tool.
  FlowModel flow;

  double time = 0.0;
  std::uint64_t steps = 0;   ///< Control steps run.
  SimulatedTruth truth;

  // Grip (the header's grip model).
  double finger_force = 0.0; ///< Normal force of each finger on the held source [N]; 0 while nothing is held.
  std::string slip;          ///< Why the held source slipped at the last control step; "" when it did not.
  Vec3 last_acceleration = Vec3::Zero(); ///< The source's acceleration at the last control step [m/s^2].

  // Pouring control.
  std::optional<Pose> edge_in_tool;
  std::optional<GraspCylinder> rim_part;  ///< The rim's wall the fingers last closed on (closingPart).
  PouringCommand command;
  double theta = 0.0;
  Pose edge_reference = Pose::Identity(); ///< Integrated desired edge pose (no IK drift accumulates).
  bool reference_stale = true;            ///< Re-based on the actual edge at the next pouring step.

  // Sensors, drawn once per control step.
  double scale = 0.0, last_scale_change = 0.0, last_dt = 0.0; ///< The scale's lagged reading of the landed mass [kg] and its last change.
  std::deque<std::pair<double, double>> in_flight;  ///< (landing time, mass) of the stream in the air, oldest first.
  double amount_noise = 0.0, flow_noise = 0.0, held_noise = 0.0;

  // Source position history for the acceleration (second difference).
  Vec3 history[2] = {Vec3::Zero(), Vec3::Zero()};
  double history_dt = 0.0;
  int history_size = 0;

  // Static geometry.
  std::vector<Eigen::Vector2d> receiver_mouth;  ///< World xy of the receiver's mouth polygon.
  double receiver_mouth_z = 0.0;                ///< Mean world height of the receiver's mouth [m].
  double stream_width = 0.0;                    ///< Diameter of the stream's footprint at landing [m] (the header).
  Eigen::AlignedBox3d table_box;                ///< World bounding box of the table.

  Impl(std::shared_ptr<const KinematicModel> m, const Situation& situation, const MaterialModel& material,
       double fill_mass, const SimulatedRobotOptions& o)
      : model(std::move(m)), options(o), gripper(*model->robot().gripper), world(model, o.link_padding),
        scene({&world}), ik(*model), data(*model), sampling(*model), state(situation),
        flow(situation.source, material, fill_mass, o.seed, o.flow) {
    rebuildWorlds();
    for (const Vec3& p : state.receiver.mouth) {
      const Vec3 w = state.receiver_pose * p;
      receiver_mouth.emplace_back(w.x(), w.y());
      receiver_mouth_z += w.z() / static_cast<double>(state.receiver.mouth.size());
    }
    stream_width = std::max(options.min_stream_width, options.stream_width_share * state.source.inner.mouth_opening);
    table_box.setEmpty();
    for (const CollisionShape& s : state.table.shapes)
      table_box.extend(s.shape.boundingBox(state.table.pose * s.origin));
    history[1] = sourcePose().translation();
    history_size = 1;
    if (holding()) finger_force = options.max_grip_force;  // held from the start: as by a position grasp
    truth.held = flow.materialMass();
    drawNoise();
  }

  bool holding() const { return state.source_in_tool.has_value(); }

  Pose toolPose(const Eigen::VectorXd& q) { return state.base_pose * tipPose(*model, data, q); }

  Pose sourcePose() { return holding() ? toolPose(state.joints) * *state.source_in_tool : state.source_pose; }

  void drawNoise() {
    amount_noise = flow.amountNoise();
    flow_noise = flow.flowNoise();
    held_noise = flow.amountNoise();
  }

  /// The colliding pair at (q, opening), or false when free. Contacts between the source and the
  /// hand links are allowed in the world (allowSourceInHand), so they never count; nor does the
  /// source resting on the table (a contact shallower than kRestingDepth).
  bool collides(const Eigen::VectorXd& q, double opening, std::string& a, std::string& b) {
    world.setState(q, opening);
    if (!world.inCollision()) return false;
    CollisionRequest request;
    request.contacts = true;
    request.max_contacts = std::numeric_limits<std::size_t>::max();
    const CollisionResult result = world.check(request);
    for (const Contact& c : result.contacts) {
      const bool resting = ((c.body_a == kSourceBody && c.body_b == kTableBody) || (c.body_a == kTableBody && c.body_b == kSourceBody)) &&
                           c.depth <= kRestingDepth;
      if (resting) continue;
      a = c.body_a;
      b = c.body_b;
      return true;
    }
    return false;
  }

  MotionResult collision(const std::string& a, const std::string& b, double seconds) {
    if (!truth.collided) {
      truth.collided = true;
      truth.collision_a = a;
      truth.collision_b = b;
    }
    MotionResult r = failure("collision", seconds);
    r.body_a = a;
    r.body_b = b;
    return r;
  }

  /// One control step of dt ending at the robot's current state: the flow model steps with the
  /// source's rotation and acceleration, the outflow lands in the receiver or is spilled, the
  /// sensors draw their noise, the clock advances.
  void controlStep(double dt) {
    const Pose source = sourcePose();
    const Vec3 position = source.translation();
    FlowInput input;
    input.rotation = source.linear();
    if (history_size >= 2 && history_dt > 0.0) {
      // Three-point second difference with unequal steps.
      const Vec3 v1 = (history[1] - history[0]) / history_dt;
      const Vec3 v2 = (position - history[1]) / dt;
      input.acceleration = 2.0 * (v2 - v1) / (history_dt + dt);
    }
    history[0] = history[1];
    history[1] = position;
    history_dt = dt;
    history_size = std::min(history_size + 1, 2);
    last_acceleration = input.acceleration;
    if (holding()) checkGrip(source, input.acceleration);

    flow.step(input, dt);
    const double out = flow.lastOutflow();
    if (out > 0.0) {
      double fall_time = 0.0;
      const double landing = out * shareInReceiver(source, fall_time);
      if (landing > 0.0) {
        // It reaches the receiver (and its scale) after the fall.
        in_flight.emplace_back(time + dt + fall_time, landing);
        truth.in_flight += landing;
      }
      truth.spilled += out - landing;
    }
    double inflow = 0.0;
    while (!in_flight.empty() && in_flight.front().first <= time + dt + kTimeEpsilon) {
      inflow += in_flight.front().second;
      in_flight.pop_front();
    }
    truth.in_receiver += inflow;
    truth.in_flight = std::max(0.0, truth.in_flight - inflow);
    if (in_flight.empty()) truth.in_flight = 0.0;
    truth.held = flow.materialMass();
    // The scale: a first-order lag of the landed mass.
    const double follow = options.scale_lag > 0.0 ? 1.0 - std::exp(-dt / options.scale_lag) : 1.0;
    last_scale_change = follow * (truth.in_receiver - scale);
    scale += last_scale_change;
    last_dt = dt;
    drawNoise();
    time += dt;
    ++steps;
  }

  /// Ballistic stream (see the header): from the lip at the exit speed along the mouth's normal
  /// (launched horizontally when the normal points up, as a stream over a weir; along the normal
  /// when it points down, as from an inverted bottle), falling to the receiver's mouth height; the
  /// share of its footprint disc that lands inside the mouth polygon (0..1).
  double shareInReceiver(const Pose& source, double& fall_time) const {
    const Vec3 lip = source * flow.lipPoint();
    // Outwards from the container's centre (not the mouth's, whose direction flips at 90 deg of tilt).
    Vec3 outward = lip - source * state.source.bounding_box.center();
    outward.z() = 0.0;
    if (outward.norm() > 1e-9) outward.normalize();
    else outward.setZero();
    Vec3 direction = source.linear() * Vec3::UnitZ();
    if (direction.z() > 0.0) direction.z() = 0.0;
    direction = direction.norm() > 1e-9 ? Vec3(direction.normalized()) : outward;
    const Vec3 velocity = flow.exitSpeed() * direction;
    const double fall = lip.z() - receiver_mouth_z;
    // z(t) = lip.z + v_z t - g t^2 / 2 reaches the mouth height (v_z <= 0).
    fall_time =
        fall > 0.0 ? (velocity.z() + std::sqrt(velocity.z() * velocity.z() + 2.0 * kGravity * fall)) / kGravity : 0.0;
    const Vec3 landing = lip + fall_time * Vec3(velocity.x(), velocity.y(), 0.0);
    const double radius = 0.5 * stream_width;
    // The footprint's points: the centre, then rings of 6 at a third and two thirds of the radius
    // and of 6 on the rim, turned by 30 deg against each other.
    int inside = 0, points = 0;
    for (int ring = 0; ring <= 3; ++ring) {
      const int count = ring == 0 ? 1 : 6;
      for (int k = 0; k < count; ++k) {
        const double a = kPi / 3.0 * k + (ring % 2 == 0 ? kPi / 6.0 : 0.0);
        const double r = radius * ring / 3.0;
        inside += insidePolygon(Eigen::Vector2d(landing.x() + r * std::cos(a), landing.y() + r * std::sin(a)),
                                receiver_mouth);
        ++points;
      }
    }
    return static_cast<double>(inside) / points;
  }

  /// The grip model (header): the held source at `source`, accelerated by `acceleration`, slips
  /// when its load m |a + g z| exceeds the friction capacity 2 mu F of the two finger contacts; it
  /// is then let go, truth.slipped is set and `slip` says why. False when it slipped.
  bool checkGrip(const Pose& source, const Vec3& acceleration) {
    if (restsOnTable(source)) return true;
    const double mass = state.source.empty_mass + flow.materialMass();
    const double load = mass * (acceleration + kGravity * Vec3::UnitZ()).norm();
    const double capacity = 2.0 * options.grip_friction * finger_force;
    if (load <= capacity) return true;
    char why[160];
    std::snprintf(why, sizeof why,
                  "source slipped from the grip: load %.3g N exceeds the friction capacity 2 * %.3g * %.3g N = %.3g N",
                  load, options.grip_friction, finger_force, capacity);
    slip = why;
    truth.slipped = true;
    letGo();
    return false;
  }

  /// The motion's failure after the control step at which the source slipped (clears `slip`).
  MotionResult slipped(double seconds) {
    MotionResult r = failure(std::move(slip), seconds);
    slip.clear();
    return r;
  }

  /// Lets the held source go where it is: onto the table top when it stands on the table (true),
  /// else detached where it was (false).
  bool letGo() {
    const Pose pose = sourcePose();
    state.source_in_tool.reset();
    truth.grip_force = 0.0;
    finger_force = 0.0;
    state.source_pose = pose;
    const bool supported = standsOnTable(pose);
    if (supported) state.source_pose.translation().z() = table_box.max().z();
    rebuildWorlds();
    return supported;
  }

  /// Runs control steps over `seconds` with the robot standing.
  void stand(double seconds) {
    double done = 0.0;
    while (seconds - done > kTimeEpsilon) {
      const double dt = std::min(options.control_step, seconds - done);
      controlStep(dt);
      done += dt;
    }
  }

  /// Brings the collision world to the current truth (after a grasp or a release): the source
  /// attached to the tool or standing; the hand may always touch it.
  void rebuildWorlds() {
    scene.update(state);
    scene.allowSourceInHand(true);
  }

  /// The part of the source (its body's cylinder or its handle's bar) that closing from `from` to
  /// `to` holds (see moveGripper in the header), or none.
  const GraspCylinder* closingPart(double from, double to) {
    if (closesOn(*state.source.graspable, from, to)) return &*state.source.graspable;
    if (state.source.handle && closesOn(state.source.handle->bar, from, to)) return &state.source.handle->bar;
    rim_part = rimPart(from, to);
    return rim_part ? &*rim_part : nullptr;
  }

  /// The source's wall at its rim when the fingers straddle it from above (containerRim): the tool
  /// point within grasp_tolerance of the wall's middle line and below the rim by at most the free
  /// depth, the fingers closing across the wall and the approach within max_grasp_tilt of straight
  /// down along the rim, the wall's thickness between `to` and `from`. As a short bar along the rim
  /// at the tool's height; none when the fingers are not at the rim so.
  std::optional<GraspCylinder> rimPart(double from, double to) {
    const Pose inverse = state.source_pose.inverse(Eigen::Isometry);
    const Pose tool = toolPose(state.joints);
    const Vec3 at = inverse * tool.translation();
    const Vec3 closing = inverse.linear() * (tool.linear() * gripper.opening_axis);
    const Vec3 approach = inverse.linear() * (tool.linear() * gripper.approach_axis);
    const RimSite* site = nullptr;  // the rim's place nearest the tool point
    const ContainerRim rim = containerRim(state.source);
    for (const RimSite& candidate : rim.sites)
      if (!site || (at - candidate.point).head<2>().norm() < (at - site->point).head<2>().norm()) site = &candidate;
    if (site == nullptr || !(to <= site->wall && site->wall <= from)) return std::nullopt;
    const Vec3 offset = at - site->point;
    const double below = -offset.z();
    const double tilt = options.max_grasp_tilt;
    if (std::abs(offset.dot(site->outward)) > options.grasp_tolerance || below < 0.0 || below > site->depth)
      return std::nullopt;
    if (std::abs(closing.dot(site->outward)) < std::cos(tilt) - 1e-9) return std::nullopt;
    if (std::abs(approach.dot(site->outward)) > std::sin(tilt) + 1e-9 || -approach.z() < std::cos(tilt) - 1e-9)
      return std::nullopt;
    const Vec3 tangent = Vec3::UnitZ().cross(site->outward);
    const Vec3 middle = site->point - below * Vec3::UnitZ();
    return GraspCylinder{middle - 0.01 * tangent, middle + 0.01 * tangent, site->wall};
  }

  /// True when closing from `from` to `to` holds `cylinder`, a part of the source.
  bool closesOn(const GraspCylinder& cylinder, double from, double to) {
    if (!(to <= cylinder.width && cylinder.width <= from)) return false;
    const Pose tool = toolPose(state.joints);
    const Vec3 closing = tool.linear() * gripper.opening_axis;
    const Vec3 approach = tool.linear() * gripper.approach_axis;
    const Vec3 a = state.source_pose * cylinder.p1;
    const Vec3 b = state.source_pose * cylinder.p2;
    const Vec3 axis = (b - a).normalized();
    // The grasp planner's rule (seed 001 §7.2.1): the approach orthogonal to the axis, then tilted
    // by at most max_grasp_tilt; the fingers close across the axis.
    const double max_tilt = options.max_grasp_tilt;
    if (std::abs(approach.dot(axis)) > std::sin(max_tilt) + 1e-9) return false;
    if (std::abs(closing.dot(axis)) > std::sin(max_tilt) + 1e-9) return false;
    double along = 0.0;
    const double distance = lineSegmentDistance(tool.translation(), closing, a, b, &along);
    return distance <= options.grasp_tolerance && std::abs(along) <= 0.5 * from;
  }

  /// True when a source at `pose` has its frame origin over the table and stands upright within
  /// kUprightTolerance.
  bool uprightOverTable(const Pose& pose) const {
    const Vec3 p = pose.translation();
    const bool over = p.x() >= table_box.min().x() && p.x() <= table_box.max().x() &&
                      p.y() >= table_box.min().y() && p.y() <= table_box.max().y();
    const double tilt = std::acos(std::clamp(pose.linear().col(2).z(), -1.0, 1.0));
    return over && tilt <= kUprightTolerance;
  }

  /// True when a source at `pose` stands on the table top (within support_tolerance of it).
  bool standsOnTable(const Pose& pose) const {
    return uprightOverTable(pose) && std::abs(pose.translation().z() - table_box.max().z()) <= options.support_tolerance;
  }

  /// True while a source at `pose` rests on the table, which then carries its weight: upright over
  /// it and at most kRestingDepth above its top.
  bool restsOnTable(const Pose& pose) const {
    return uprightOverTable(pose) && pose.translation().z() - table_box.max().z() <= kRestingDepth;
  }

  /// Closes the fingers onto `part` of the source and holds it where it stands.
  MotionResult graspSource(const GraspCylinder& part) {
    MotionResult result = moveFingers(part.width);
    if (!result.ok) return result;
    state.source_in_tool = toolPose(state.joints).inverse(Eigen::Isometry) * state.source_pose;
    finger_force = options.max_grip_force;  // a position grasp; gripWithForce sets its own force
    rebuildWorlds();
    return result;
  }

  /// Moves the fingers from the current opening towards `target`, checking every 5 mm of travel;
  /// stops at the last free opening on a collision. Returns the seconds elapsed.
  MotionResult moveFingers(double target) {
    const double from = state.gripper_opening;
    const double travel = std::abs(target - from);
    const int checks = std::max(1, static_cast<int>(std::ceil(travel / kFingerCheckStep)));
    double reached = from;
    std::string a, b;
    bool hit = false;
    for (int i = 1; i <= checks && travel > 0.0; ++i) {
      const double o = from + (target - from) * static_cast<double>(i) / checks;
      if (collides(state.joints, o, a, b)) {
        hit = true;
        break;
      }
      reached = o;
    }
    const double seconds = std::abs(reached - from) / options.gripper_speed;
    state.gripper_opening = reached;
    stand(seconds);
    reference_stale = true;
    if (hit) return collision(a, b, seconds);
    MotionResult r;
    r.seconds = seconds;
    return r;
  }
};

SimulatedRobot::SimulatedRobot(std::shared_ptr<const KinematicModel> model, const Situation& situation,
                               const MaterialModel& material, double fill_mass, SimulatedRobotOptions options) {
  require(model != nullptr, "model", "is null");
  require(model->robot().gripper.has_value(), "model", "robot '" + model->robot().name + "' has no gripper");
  requireOptions(options);
  requireValidSituation(situation, *model);
  const GripperModel& gripper = *model->robot().gripper;
  require(situation.gripper_opening >= gripper.min_opening - 1e-9 && situation.gripper_opening <= gripper.max_opening + 1e-9,
          "situation.gripper_opening", "lies outside the gripper's range");
  require(std::isfinite(fill_mass) && fill_mass >= 0.0, "fill_mass", "must be finite and >= 0");
  impl_ = std::make_unique<Impl>(std::move(model), situation, material, fill_mass, options);
}

SimulatedRobot::~SimulatedRobot() = default;

int SimulatedRobot::dof() const { return impl_->model->dof(); }
Eigen::VectorXd SimulatedRobot::jointPositions() const { return impl_->state.joints; }
Pose SimulatedRobot::toolPose() const { return impl_->toolPose(impl_->state.joints); }
double SimulatedRobot::gripperOpening() const { return impl_->state.gripper_opening; }
bool SimulatedRobot::holding() const { return impl_->holding(); }
double SimulatedRobot::time() const { return impl_->time; }

MotionResult SimulatedRobot::wait(double seconds) {
  require(std::isfinite(seconds) && seconds > 0.0, "seconds", "must be finite and > 0");
  Impl& r = *impl_;
  const double dt = r.options.control_step;
  const long count = std::max(1L, static_cast<long>(std::ceil(seconds / dt - kTimeEpsilon)));
  const bool moving = r.edge_in_tool && (r.command.tilt_velocity != 0.0 || !r.command.edge_velocity.isZero(0.0));
  MotionResult result;
  for (long i = 0; i < count; ++i) {
    if (!moving) {
      r.controlStep(dt);
      result.seconds += dt;
      if (!r.slip.empty()) return r.slipped(result.seconds);
      continue;
    }
    if (!r.holding()) {
      r.controlStep(dt);
      return failure("not holding", result.seconds + dt);
    }
    if (r.reference_stale) {
      r.edge_reference = r.toolPose(r.state.joints) * *r.edge_in_tool;
      r.reference_stale = false;
    }
    // The desired edge: rotated about its own x axis through the edge point, then translated.
    const double angle = r.command.tilt_velocity * dt;
    Pose desired = r.edge_reference;
    desired.linear() = r.edge_reference.linear() * Eigen::AngleAxisd(angle, Vec3::UnitX()).toRotationMatrix();
    desired.translation() += r.command.edge_velocity * dt;
    const Pose tool_target = desired * r.edge_in_tool->inverse(Eigen::Isometry);
    const IkResult ik = r.ik.solve(
        worldIkRequest(r.state.base_pose, tool_target, r.state.joints, r.options.seed * kSeedMix + r.steps, r.ik_settings));
    const double jump = ik.q.size() == r.state.joints.size() ? (ik.q - r.state.joints).cwiseAbs().maxCoeff() : 1e9;
    if (!ik.ok() || jump > r.options.max_joint_step) {
      r.controlStep(dt);  // the robot stands for this step
      if (!r.slip.empty()) return r.slipped(result.seconds + dt);
      return failure("ik", result.seconds + dt);
    }
    const int checks = std::max(1, static_cast<int>(std::ceil(jump / kPouringCheckJointStep)));
    std::string a, b;
    for (int k = 1; k <= checks; ++k) {
      const Eigen::VectorXd q = r.state.joints + (ik.q - r.state.joints) * (static_cast<double>(k) / checks);
      if (r.collides(q, r.state.gripper_opening, a, b)) {
        r.controlStep(dt);  // stays at the last free control state
        if (!r.slip.empty()) return r.slipped(result.seconds + dt);
        return r.collision(a, b, result.seconds + dt);
      }
    }
    r.state.joints = ik.q;
    r.edge_reference = desired;
    r.theta += angle;
    r.controlStep(dt);
    result.seconds += dt;
    if (!r.slip.empty()) return r.slipped(result.seconds);
  }
  return result;
}

MotionResult SimulatedRobot::executeTrajectory(const JointTrajectory& trajectory) {
  Impl& r = *impl_;
  trajectory.requireValid(r.model->dof(), "trajectory");
  if ((trajectory.positions.front() - r.state.joints).cwiseAbs().maxCoeff() > kStartTolerance)
    return failure("trajectory does not start at the current state", 0.0);
  if (const auto violation = findVelocityLimitViolation(*r.model, trajectory)) return failure(violation->message(), 0.0);
  r.reference_stale = true;

  const double dt = r.options.control_step;
  const double t0 = trajectory.times.front();
  const double t_end = trajectory.times.back();
  const bool held = r.holding();  // while holding, the fingers stay on the source
  const double held_opening = r.state.gripper_opening;
  const auto opening_at = [&](double t) { return held ? held_opening : trajectory.openingAt(t, held_opening); };

  long ticks = 0;            // control steps done
  double last_tick = t0;     // trajectory time of the last control step's end
  Eigen::VectorXd free_q = r.state.joints;
  double free_opening = r.state.gripper_opening, free_t = t0;
  std::string a, b;
  bool hit = false;
  bool dropped = false;  // the source slipped from the grip at the last control step run

  TrajectoryCheckOptions sampling;
  sampling.gripper_opening = held_opening;
  forEachTrajectoryState(*r.model, r.sampling, trajectory, sampling,
                         [&](const Eigen::VectorXd& q, double o, double t) {
                           const double opening = held ? held_opening : o;
                           if (r.collides(q, opening, a, b)) {
                             hit = true;
                             return false;
                           }
                           // Control steps that end by this (free) state.
                           for (double tick = t0 + static_cast<double>(ticks + 1) * dt; tick <= t + kTimeEpsilon;
                                tick = t0 + static_cast<double>(ticks + 1) * dt) {
                             r.state.joints = trajectory.positionAt(tick);
                             r.state.gripper_opening = opening_at(tick);
                             r.controlStep(tick - last_tick);
                             last_tick = tick;
                             ++ticks;
                             if (!r.slip.empty()) {
                               dropped = true;  // the motion stops here, with the source let go
                               return false;
                             }
                           }
                           free_q = q;
                           free_opening = opening;
                           free_t = t;
                           return true;
                         });
  if (dropped) return r.slipped(last_tick - t0);  // stands at that control step's state
  // The last partial step up to where the robot stopped (the end or the last free state).
  r.state.joints = free_q;
  r.state.gripper_opening = free_opening;
  if (free_t - last_tick > kTimeEpsilon) r.controlStep(free_t - last_tick);
  const double seconds = free_t - t0;
  if (!r.slip.empty()) return r.slipped(seconds);
  if (hit) return r.collision(a, b, seconds);
  r.state.joints = trajectory.positions.back();
  r.state.gripper_opening = held ? held_opening : opening_at(t_end);
  MotionResult result;
  result.seconds = seconds;
  return result;
}

MotionResult SimulatedRobot::moveGripper(double opening) {
  Impl& r = *impl_;
  require(std::isfinite(opening) && opening >= r.gripper.min_opening - 1e-12 && opening <= r.gripper.max_opening + 1e-12,
          "opening",
          "must lie within the gripper's range [" + std::to_string(r.gripper.min_opening) + ", " +
              std::to_string(r.gripper.max_opening) + "] m");
  const double from = r.state.gripper_opening;
  if (r.holding()) {
    if (opening <= from) return MotionResult{};  // the fingers already rest on the source
    // Opening beyond the width releases the source where it is.
    const bool supported = r.letGo();
    MotionResult result = r.moveFingers(opening);
    if (result.ok && !supported) return failure("source not supported", result.seconds);
    return result;
  }
  if (opening < from)
    if (const GraspCylinder* part = r.closingPart(from, opening)) return r.graspSource(*part);
  return r.moveFingers(opening);
}

MotionResult SimulatedRobot::gripWithForce(double force) {
  Impl& r = *impl_;
  require(std::isfinite(force) && force > 0.0 && force <= r.options.max_grip_force, "force",
          "must be positive and at most options.max_grip_force (" + std::to_string(r.options.max_grip_force) + " N)");
  if (r.holding()) {  // the fingers already rest on the source: only the force changes
    r.truth.grip_force = force;
    r.finger_force = force;
    if (!r.checkGrip(r.sourcePose(), r.last_acceleration)) return r.slipped(0.0);
    return MotionResult{};
  }
  const double closed = r.gripper.min_opening;
  if (const GraspCylinder* part = r.closingPart(r.state.gripper_opening, closed)) {
    MotionResult result = r.graspSource(*part);
    if (!result.ok) return result;
    r.truth.grip_force = force;
    r.finger_force = force;
    if (!r.checkGrip(r.sourcePose(), r.last_acceleration)) return r.slipped(result.seconds);
    return result;
  }
  const MotionResult result = r.moveFingers(closed);
  if (!result.ok) return result;
  return failure("nothing between the fingers", result.seconds);
}

void SimulatedRobot::setPouringEdge(const Pose& edge_in_tool) {
  requireValidPose(edge_in_tool, "edge_in_tool");
  Impl& r = *impl_;
  r.edge_in_tool = edge_in_tool;
  r.command = PouringCommand{};
  r.theta = 0.0;
  r.reference_stale = true;
}

void SimulatedRobot::commandPouring(const PouringCommand& command) {
  Impl& r = *impl_;
  if (!r.edge_in_tool) throw std::logic_error("SimulatedRobot::commandPouring: setPouringEdge was not called");
  require(std::isfinite(command.tilt_velocity), "command.tilt_velocity", "is not finite");
  require(command.edge_velocity.allFinite(), "command.edge_velocity", "is not finite");
  r.command = command;
}

double SimulatedRobot::pouringAngle() const { return impl_->theta; }

Pose SimulatedRobot::edgePose() const {
  return impl_->toolPose(impl_->state.joints) * impl_->edge_in_tool.value_or(Pose::Identity());
}

double SimulatedRobot::pouredAmount() const { return impl_->scale + impl_->options.scale_bias + impl_->amount_noise; }

double SimulatedRobot::flowRate() const {
  const Impl& r = *impl_;
  const double rate = r.last_dt > 0.0 ? r.last_scale_change / r.last_dt : 0.0;
  return rate + r.flow_noise;
}

std::optional<double> SimulatedRobot::heldMaterialMass() const {
  if (!impl_->holding() || !impl_->options.held_mass_sensor) return std::nullopt;
  return impl_->flow.materialMass() + impl_->held_noise;
}

SimulatedTruth SimulatedRobot::truth() const { return impl_->truth; }

Pose SimulatedRobot::sourcePose() const { return impl_->sourcePose(); }

Situation SimulatedRobot::currentSituation() const {
  Situation s = impl_->state;
  s.source_pose = impl_->sourcePose();
  return s;
}

const FlowModel& SimulatedRobot::flow() const { return impl_->flow; }
const SimulatedRobotOptions& SimulatedRobot::options() const { return impl_->options; }

}  // namespace decant
