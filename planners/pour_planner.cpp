#include "decant/planners/pour_planner.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/planners/stream_landing.hpp"
#include "planner_support.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace decant {

using namespace planners_detail;

namespace {

constexpr const char* kForward = "tipping axis vs forward";
constexpr const char* kGripper = "tipping axis vs gripper";
constexpr const char* kIkPrepour = "ik prepour";
constexpr const char* kIkPour = "ik pour";
constexpr const char* kCollisionPrepour = "collision prepour";
constexpr const char* kLoweringJump = "lowering joint jump";
constexpr const char* kCollisionPour = "collision pour";
constexpr const char* kCollisionLowering = "collision lowering";
constexpr const char* kStreamOutside = "stream lands outside the receiver";
/// A true-size copy of the receiver in the planning world while the problem lives.
constexpr const char* kReceiverTrue = "receiver_true";

/// Centroid of a closed polygon's vertices (the mouth polygons are regular enough for this).
Vec3 vertexCentroid(const std::vector<Vec3>& polygon) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : polygon) c += p;
  return c / static_cast<double>(polygon.size());
}

}  // namespace

Eigen::Vector2d bodyAxis(const ContainerModel& container) {
  const std::vector<Eigen::Vector2d>& footprint = container.inner.footprint;
  if (footprint.size() < 3) return Eigen::Vector2d::Zero();
  // Area centroid of the footprint polygon (shoelace).
  double twice_area = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (std::size_t i = 0, j = footprint.size() - 1; i < footprint.size(); j = i++) {
    const double cross = footprint[j].x() * footprint[i].y() - footprint[i].x() * footprint[j].y();
    twice_area += cross;
    moment += cross * (footprint[j] + footprint[i]);
  }
  return std::abs(twice_area) > 1e-15 ? Eigen::Vector2d(moment / (3.0 * twice_area)) : Eigen::Vector2d::Zero();
}

MouthLocation mouthLocation(const std::vector<Vec3>& mouth, double angle, const std::optional<Eigen::Vector2d>& axis) {
  require(mouth.size() >= 3, "mouth", "needs at least 3 points");
  require(std::isfinite(angle), "angle", "is not finite");
  const Vec3 centre = vertexCentroid(mouth);
  const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
  // Farthest intersection of the ray centre + t d (t > 0) with the polygon's edges, in xy.
  double best_t = -1.0;
  Vec3 best = centre;
  for (std::size_t i = 0; i < mouth.size(); ++i) {
    const Vec3& a = mouth[i];
    const Vec3& b = mouth[(i + 1) % mouth.size()];
    const Eigen::Vector2d e = (b - a).head<2>();
    const Eigen::Vector2d w = (a - centre).head<2>();
    const double den = d.x() * (-e.y()) - d.y() * (-e.x());
    if (std::abs(den) < 1e-15) continue;
    // Solve centre + t d = a + s e.
    const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
    const double s = (d.x() * w.y() - d.y() * w.x()) / den;
    if (t > 0.0 && s >= -1e-12 && s <= 1.0 + 1e-12 && t > best_t) {
      best_t = t;
      best = a + std::clamp(s, 0.0, 1.0) * (b - a);
    }
  }
  MouthLocation location;
  location.point = best_t > 0.0 ? best : centre;
  // Seed 001 §7.2.2: z the polygon normal (container z), y from the centre (or the body's axis) to
  // the point, x = y cross z.
  const Vec3 z = Vec3::UnitZ();
  const Vec3 from = axis ? Vec3(axis->x(), axis->y(), centre.z()) : centre;
  Vec3 y = orthogonalPart(location.point - from, z);
  if (y.norm() <= 1e-12) y = orthogonalPart(location.point - centre, z);
  y = y.norm() > 1e-12 ? Vec3(y.normalized()) : Vec3(d.x(), d.y(), 0.0);
  location.frame.col(0) = y.cross(z);
  location.frame.col(1) = y;
  location.frame.col(2) = z;
  return location;
}

bool failedOnOrientationOnly(const PourPlan& plan) {
  if (plan.ok()) return false;
  const std::map<std::string, long>& reasons = plan.report.statistics.invalid_reasons;
  if (reasons.empty()) return false;
  for (const auto& [reason, count] : reasons)
    if (count > 0 && reason != kForward && reason != kGripper) return false;
  return plan.report.statistics.valid_evaluations == 0;
}

ProblemDescription describeProblem(const KinematicModel& model, const PourRequest& request) {
  const PourParameters& k = request.parameters;
  ProblemDescription d;
  d.planner = "pour";
  d.lower = Eigen::Vector3d(k.source_window[0], k.receiver_window[0], k.min_ratio);
  d.upper = Eigen::Vector3d(k.source_window[1], k.receiver_window[1], k.max_ratio);
  d.initial_guess = Eigen::Vector3d(k.source_window.mean(), k.receiver_window.mean(), 0.3);
  const double b = k.source_window[1] - k.source_window[0];
  const double c = k.receiver_window[1] - k.receiver_window[0];
  d.step_scaling = Eigen::Vector3d(b / (2.0 * kPi), c / (2.0 * kPi), 0.01);
  d.stack = k.stack;
  describeContainerSituation(d, request.situation, currentSourcePose(model, request.situation));
  return d;
}

PourProblem::PourProblem(PlannerContext& context, const PourRequest& request)
    : PlanningProblem(describeProblem(context.model(), request)), context_(context), parameters_(request.parameters) {
  const PourParameters& parameters = parameters_;
  const auto window = [](const Eigen::Vector2d& w, const char* name) {
    require(w.allFinite() && w[0] < w[1] && w[1] - w[0] <= 2.0 * kPi + 1e-12, name, "must be finite with lo < hi, at most 2 pi wide");
  };
  window(parameters.source_window, "request.parameters.source_window");
  window(parameters.receiver_window, "request.parameters.receiver_window");
  require(parameters.min_ratio >= 0.0 && parameters.min_ratio < parameters.max_ratio && parameters.max_ratio <= 1.0,
          "request.parameters.min_ratio", "need 0 <= min_ratio < max_ratio <= 1");
  context.setSituation(request.situation, "request.situation");
  const Situation& s = context.situation();
  require(s.source_in_tool.has_value(), "request.situation.source_in_tool",
          "the source is not held; plan and execute a grasp before planning the pouring location");
  require(context.model().robot().gripper.has_value(), "model", "robot has no gripper");
  tool_in_source_ = s.source_in_tool->inverse(Eigen::Isometry);
  approach_in_source_ = tool_in_source_.linear() * context.model().robot().gripper->approach_axis;
  closing_in_source_ = tool_in_source_.linear() * context.model().robot().gripper->opening_axis;
  across_in_source_ = approach_in_source_.cross(closing_in_source_).normalized();
  forward_ = s.base_pose.linear().col(0);
  forward_.z() = 0.0;
  require(forward_.norm() > 1e-6, "request.situation.base_pose", "the robot's forward axis is vertical");
  forward_.normalize();
  require(parameters.stream_width_share >= 0.0 && parameters.min_stream_width >= 0.0 &&
              parameters.stream_exit_speed >= 0.0 && parameters.landing_margin >= 0.0,
          "request.parameters.stream_width_share", "the stream's width, speed and margin must be >= 0");
  receiver_mouth_ = MouthOutline::of(s.receiver, s.receiver_pose);
  landing_radius_ = landingRadius(StreamParameters{parameters.stream_width_share, parameters.min_stream_width,
                                                   parameters.landing_margin},
                                  s.source.inner.mouth_opening);
  context.world().addObject(kReceiverTrue, s.receiver.collision, s.receiver_pose);  // last: the destructor removes it
}

PourProblem::~PourProblem() { context_.world().removeObject(kReceiverTrue); }

bool PourProblem::streamLandsInside(const Vec3& lip, const Eigen::Vector2d& towards) const {
  const Vec3 velocity = parameters_.stream_exit_speed * Vec3(towards.x(), towards.y(), 0.0);
  return receiver_mouth_.clearance(ballisticLanding(lip, velocity, receiver_mouth_.height), landing_radius_) >= 0.0;
}

Evaluation PourProblem::evaluate(const Eigen::VectorXd& p) const { return evaluateInto(p, nullptr); }

Evaluation PourProblem::evaluateInto(const Eigen::VectorXd& p, PourPlan* plan) const {
  const PourParameters& k = parameters_;
  const Situation& s = context_.situation();

  // x_pe on the source's mouth edge, in the source frame.
  const MouthLocation edge = mouthLocation(s.source.mouth, p[0], bodyAxis(s.source));
  Pose source_edge = Pose::Identity();
  source_edge.linear() = edge.frame;
  source_edge.translation() = edge.point;
  // (2) The source's tipping axis close to the gripper's approach axis (wrist roll tips the source).
  const auto angleTo = [&](const Vec3& axis) {
    return std::acos(std::clamp(std::abs(edge.frame.col(0).dot(axis)), 0.0, 1.0));
  };
  double gripper_angle = angleTo(approach_in_source_);
  if (k.tip_about_closing_axis) gripper_angle = std::min(gripper_angle, angleTo(closing_in_source_));
  if (k.tip_away_from_fingers) {
    // Only over the lip on the mouth's far side from the fingers (the tool point), in the mouth's plane.
    const Vec3 centre = s.source.mouthCentre();
    const Eigen::Vector2d lip = (edge.point - centre).head<2>();
    const Eigen::Vector2d fingers = (tool_in_source_.translation() - centre).head<2>();
    if (lip.dot(fingers) < 0.0) gripper_angle = std::min(gripper_angle, angleTo(across_in_source_));
  }
  if (gripper_angle > k.max_gripper_angle) return Evaluation::invalid(kGripper);

  // x_pl on the receiver: between its edge point and its centre, raised, then tilted about x.
  const MouthLocation rim = mouthLocation(s.receiver.mouth, p[1]);
  const Vec3 centre = vertexCentroid(s.receiver.mouth);
  Pose frame = Pose::Identity();
  frame.linear() = s.receiver_pose.linear() * rim.frame;
  frame.translation() = s.receiver_pose * (rim.point + p[2] * (centre - rim.point)) + k.raise * Vec3::UnitZ();
  // (1) The receiver's tipping axis within the window around the robot's forward axis.
  const double forward_angle = std::abs(signedAngle(forward_, frame.linear().col(0), Vec3::UnitZ()));
  if (forward_angle > k.max_forward_angle) return Evaluation::invalid(kForward);
  // The stream is thrown from the lip towards the receiver's inside: against the frame's y axis.
  Eigen::Vector2d towards = -frame.linear().col(1).head<2>();
  towards = towards.norm() > 1e-9 ? Eigen::Vector2d(towards.normalized()) : Eigen::Vector2d::UnitX();
  if (!streamLandsInside(frame.translation(), towards)) return Evaluation::invalid(kStreamOutside);
  // The initial pouring rotation about x turns the source's top towards -y, into the receiver.
  frame.linear() = frame.linear() * rotationAbout(Vec3::UnitX(), s.source.initial_pouring_angle);

  double score = 1.0 - k.forward_penalty * forward_angle - k.gripper_penalty * gripper_angle;

  // (3) The pre-pour state valid with the source held; the pour pose reachable from it.
  // The source's lip frame turned half a turn about z: its centre-to-lip direction points into the
  // receiver, so the lip hangs over the receiver and the body stays outside it.
  const Pose first_source_pose = frame * Eigen::AngleAxisd(kPi, Vec3::UnitZ()) * source_edge.inverse(Eigen::Isometry);
  const Pose first_pour_pose = first_source_pose * tool_in_source_;
  Pose prepour_pose = first_pour_pose;
  prepour_pose.translation() += k.prepour_height * Vec3::UnitZ();
  const IkResult pre = context_.solveIk(prepour_pose, s.joints, 1);
  if (!pre.ok()) return Evaluation::invalid(kIkPrepour);
  if (!context_.stateValid(pre.q, s.gripper_opening)) return Evaluation::invalid(kCollisionPrepour);
  // The pour pose, raised further in steps when the source or hand would touch the receiver there
  // (ours, beyond the seed: a bottle's shoulder reaches below its lip), each step costing a penalty.
  // At the pouring state the source is meant to be near the receiver: there the inflated receiver
  // does not count, its true-size copy does.
  const ContactFilter inflated_receiver{"receiver", {}};
  const char* failure = kCollisionPour;
  Pose pour_pose = first_pour_pose;
  IkResult at;
  bool found = false;
  for (double extra = 0.0; extra <= k.max_extra_raise + 1e-12; extra += k.extra_raise_step) {
    pour_pose = first_pour_pose;
    pour_pose.translation().z() += extra;
    at = context_.solveIk(pour_pose, pre.q, 2);
    if (!at.ok()) {
      failure = kIkPour;
      break;  // higher is not easier to reach
    }
    if ((at.q - pre.q).cwiseAbs().maxCoeff() > k.max_lowering_joint_step) {
      failure = kLoweringJump;
      break;
    }
    if (!context_.stateValid(at.q, s.gripper_opening, inflated_receiver)) {
      failure = kCollisionPour;
      continue;
    }
    if (!segmentValid(context_, pre.q, at.q, s.gripper_opening, inflated_receiver)) {
      failure = kCollisionLowering;
      continue;
    }
    if (extra > 0.0 && !streamLandsInside(frame.translation() + extra * Vec3::UnitZ(), towards)) {
      failure = kStreamOutside;  // a higher lip throws the stream further
      break;
    }
    score -= k.extra_raise_penalty * extra;
    frame.translation().z() += extra;
    found = true;
    break;
  }
  if (!found) return Evaluation::invalid(failure);
  const Pose source_pose = frame * Eigen::AngleAxisd(kPi, Vec3::UnitZ()) * source_edge.inverse(Eigen::Isometry);

  if (plan != nullptr) {
    plan->parameters = p;
    plan->score = score;
    plan->pour_frame = frame;
    plan->source_edge = source_edge;
    plan->source_pose = source_pose;
    plan->pour_pose = pour_pose;
    plan->prepour_pose = prepour_pose;
    plan->pour_joints = at.q;
    plan->prepour_joints = pre.q;
  }
  return Evaluation::of(score);
}

Evaluation PourProblem::decode(const Eigen::VectorXd& p, PourPlan& plan) const { return evaluateInto(p, &plan); }

PourPlan PourPlanner::doSolve(const PourRequest& request, const Termination& termination) {
  PlannerContext& context = this->context();
  PourPlan plan;
  const PourParameters& k = request.parameters;
  requireParameters(k, pourParameterTable(), "request.parameters.");
  require(k.min_ratio < k.max_ratio, "request.parameters.max_ratio", "must be above min_ratio");
  {
    const PourProblem problem(context, request);
    const ContainerScaleGuard scale(context, k.margin_factor);
    if (!optimizeInto(problem, request.store, request.stack, termination, plan)) return plan;
  }
  const Situation& s = context.situation();
  // Re-check at true size in the validation world: the pre-pour state and the lowering motion.
  const Stopwatch validation_watch;
  plan.lowering.times = {0.0, std::max(k.prepour_height / k.lowering_speed, 1e-3)};
  plan.lowering.positions = {plan.prepour_joints, plan.pour_joints};
  const StateCheck pre = context.validateState(plan.prepour_joints, s.gripper_opening);
  if (!pre.valid) {
    setValidationFailure(plan, "pre-pour state", pre.body_a, pre.body_b);
  } else {
    const TrajectoryCheck lowering = context.validateTrajectory(plan.lowering, s.gripper_opening);
    if (!lowering.valid) setValidationFailure(plan, "lowering motion", lowering.body_a, lowering.body_b);
  }
  plan.report.validation_seconds = validation_watch.seconds();
  return plan;
}

}  // namespace decant
