#include "decant/planners/grasp_planner.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "planner_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace decant {

using namespace planners_detail;

namespace {

/// Invalid reasons.
constexpr const char* kTilt = "tilt";
constexpr const char* kMargin = "mouth margin";
constexpr const char* kBase = "hand below base";
constexpr const char* kIkPregrasp = "ik pregrasp";
constexpr const char* kIkGrasp = "ik grasp";
constexpr const char* kCollisionPregrasp = "collision pregrasp";
constexpr const char* kCollisionGrasp = "collision grasp";
constexpr const char* kApproachJump = "approach joint jump";
constexpr const char* kCollisionApproach = "collision approach";
constexpr const char* kNoRim = "no rim there";
constexpr const char* kRimShallow = "rim too shallow for the fingers";
/// Ours: the stream of GraspParameters::arm_candidates' fixed IK seeds (fixed, so that one
/// parameter vector always evaluates the same).
constexpr std::uint64_t kArmSeedStream = 0x6a72a5;

/// Corners of the links' collision boxes in the grasp frame, gripper fully open.
std::vector<Vec3> linkCorners(const KinematicModel& model, const Eigen::Matrix3d& grasp_to_tool,
                              const std::vector<std::string>& links) {
  std::vector<Vec3> corners;
  const RobotModel& robot = model.robot();
  if (!robot.gripper) return corners;
  KinematicData data(model);
  forwardKinematics(model, data, model.midConfiguration(), robot.gripper->max_opening);
  const Pose tool_inv = data.link_poses[static_cast<std::size_t>(model.tipLink())].inverse(Eigen::Isometry);
  for (const std::string& finger : links) {
    const int link = robot.linkIndex(finger);
    const Pose in_tool = tool_inv * data.link_poses[static_cast<std::size_t>(link)];
    for (const CollisionShape& shape : robot.links[static_cast<std::size_t>(link)].collision) {
      const Eigen::AlignedBox3d box = shape.shape.boundingBox(in_tool * shape.origin);
      for (int k = 0; k < 8; ++k)
        corners.push_back(grasp_to_tool * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    }
  }
  return corners;
}

/// The cylinder `family` (body or handle) closes on; throws InvalidArgument naming `argument` when
/// the source has none.
const GraspCylinder& familyCylinder(const ContainerModel& source, GraspFamily family, const char* argument) {
  require(family != GraspFamily::Rim, argument, "the rim family closes on no cylinder");
  if (family == GraspFamily::Handle) {
    require(source.handle.has_value(), argument, "'" + source.name + "' has no handle");
    return source.handle->bar;
  }
  require(source.graspable.has_value(), argument, "'" + source.name + "' has no graspable cylinder");
  return *source.graspable;
}

/// a1 = 0's approach direction for a cylinder with world axis ends p1, p2: from the robot's base
/// towards the cylinder, orthogonal to its axis.
Vec3 referenceDirection(const Situation& s, const Vec3& p1, const Vec3& p2) {
  const Vec3 axis = (p2 - p1).normalized();
  Vec3 reference = orthogonalPart(0.5 * (p1 + p2) - s.base_pose.translation(), axis);
  if (reference.norm() < 1e-6) reference = orthogonalPart(s.base_pose.linear().col(0), axis);
  if (reference.norm() < 1e-6) reference = orthogonalPart(Vec3::UnitY(), axis);
  return reference.normalized();
}

/// A length for messages: metres with millimetre digits ("0.200 m").
std::string metres(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f m", value);
  return text;
}

/// The widest of the finger links' collision boxes across the closing axis (y of the grasp frame) [m].
double fingerThickness(const KinematicModel& model, const Eigen::Matrix3d& grasp_to_tool) {
  double thickest = 0.0;
  for (const std::string& finger : model.robot().gripper->finger_links) {
    const std::vector<Vec3> corners = linkCorners(model, grasp_to_tool, {finger});
    for (std::size_t i = 0; i + 8 <= corners.size(); i += 8) {
      double lo = corners[i].y(), hi = lo;
      for (std::size_t j = i; j < i + 8; ++j) lo = std::min(lo, corners[j].y()), hi = std::max(hi, corners[j].y());
      thickest = std::max(thickest, hi - lo);
    }
  }
  return thickest;
}

/// The rim's angle (container frame, about the mouth's centre) facing the robot's base.
double rimReferenceAngle(const Situation& s, const Pose& source_pose) {
  const Vec3 towards = source_pose.linear().transpose() *
                       (s.base_pose.translation() - source_pose * s.source.mouthCentre());
  return towards.head<2>().norm() > 1e-9 ? std::atan2(towards.y(), towards.x()) : 0.0;
}

}  // namespace

const char* toString(GraspFamily family) {
  switch (family) {
    case GraspFamily::Body: return "body";
    case GraspFamily::Handle: return "handle";
    case GraspFamily::Rim: return "rim";
  }
  return "unknown";
}

/// graspFamilyRefusal for the rim, given the source's rim.
static std::string rimRefusal(const KinematicModel& model, const ContainerModel& source, const ContainerRim& rim,
                       const GraspParameters& k);

std::string graspFamilyRefusal(const KinematicModel& model, const ContainerModel& source, GraspFamily family,
                               const GraspParameters& k) {
  if (!model.robot().gripper) return "robot '" + model.robot().name + "' has no gripper";
  if (family != GraspFamily::Rim) {
    const bool handle = family == GraspFamily::Handle;
    if (handle ? !source.handle : !source.graspable) return handle ? "it has no handle" : "it has no graspable body";
    const double width = handle ? source.handle->bar.width : source.graspable->width;
    if (width > k.max_width)
      return std::string("its ") + (handle ? "handle's" : "graspable") + " width " + metres(width) +
             " exceeds the widest grasp, max_width " + metres(k.max_width);
    return "";
  }
  return rimRefusal(model, source, containerRim(source), k);
}

static std::string rimRefusal(const KinematicModel& model, const ContainerModel& source, const ContainerRim& rim,
                       const GraspParameters& k) {
  const GripperModel& gripper = *model.robot().gripper;
  if (rim.sites.empty()) return "its rim: " + rim.why_none;
  double thinnest = rim.sites.front().wall, thickest = thinnest;
  for (const RimSite& site : rim.sites) thinnest = std::min(thinnest, site.wall), thickest = std::max(thickest, site.wall);
  if (k.close_factor * thickest < gripper.min_opening)
    return "its rim's wall (" + metres(thickest) + ") is thinner than the gripper closes (" +
           metres(gripper.min_opening) + ")";
  const double opening = std::min(thickest + k.rim_approach_clearance, gripper.max_opening);
  const double inner_finger =
      0.5 * (opening - thinnest) + fingerThickness(model, graspToTool(gripper)) + k.rim_finger_clearance;
  if (inner_finger > source.inner.mouth_opening)
    return "its mouth (" + metres(source.inner.mouth_opening) + ") is too narrow for a finger inside the rim (" +
           metres(inner_finger) + ")";
  return "";
}

ProblemDescription describeProblem(const KinematicModel& model, const GraspRequest& request) {
  const Situation& s = request.situation;
  ProblemDescription d;
  d.planner = "grasp";
  d.lower = Eigen::Vector3d(-kPi, -0.5 * kPi, 0.05);
  d.upper = Eigen::Vector3d(kPi, 0.5 * kPi, 0.95);
  d.initial_guess = Eigen::Vector3d(0.0, 0.0, 0.9);
  d.step_scaling = Eigen::Vector3d(1.0, 0.5, 0.2);
  if (request.family == GraspFamily::Handle) {
    // a1 within the handle's window about its approach direction (ours, issue 18 §4).
    require(s.source.handle.has_value(), "request.family", "'" + s.source.name + "' has no handle");
    const GraspHandle& handle = *s.source.handle;
    const Pose pose = currentSourcePose(model, s);
    const Vec3 p1 = pose * handle.bar.p1, p2 = pose * handle.bar.p2;
    const Vec3 axis = (p2 - p1).normalized();
    const Vec3 approach = orthogonalPart(pose.linear() * handle.approach, axis);
    const double centre =
        approach.norm() > 1e-9 ? signedAngle(referenceDirection(s, p1, p2), approach.normalized(), axis) : 0.0;
    d.planner = "grasp_handle";
    d.lower[0] = centre - handle.window;
    d.upper[0] = centre + handle.window;
    d.initial_guess[0] = centre;
    d.step_scaling[0] = handle.window / kPi;
  }
  if (request.family == GraspFamily::Rim) {
    // Ours (issue 18 §4): the place on the rim, the lean along it, the depth share.
    const double lean = request.parameters.max_rim_tilt;
    d.planner = "grasp_rim";
    d.lower = Eigen::Vector3d(-kPi, -lean, 0.0);
    d.upper = Eigen::Vector3d(kPi, lean, 1.0);
    d.initial_guess = Eigen::Vector3d(0.0, 0.0, 0.5);
    d.step_scaling = Eigen::Vector3d(1.0, std::max(lean, 1e-3) / kPi, 0.3);
  }
  d.stack = request.parameters.stack;
  describeContainerSituation(d, s, currentSourcePose(model, s));
  return d;
}

GraspProblem::GraspProblem(PlannerContext& context, const GraspRequest& request)
    : PlanningProblem(describeProblem(context.model(), request)),
      context_(context), parameters_(request.parameters), family_(request.family.value_or(GraspFamily::Body)) {
  context.setSituation(request.situation, "request.situation");
  const Situation& s = context.situation();
  const KinematicModel& model = context.model();
  const GraspParameters& parameters = parameters_;
  require(!s.source_in_tool.has_value(), "request.situation.source_in_tool",
          "the source is already held; a grasp is planned for a source standing free");
  require(model.robot().gripper.has_value(), "model", "robot '" + model.robot().name + "' has no gripper");
  const GripperModel& gripper = *model.robot().gripper;
  grasp_to_tool_ = graspToTool(gripper);
  finger_corners_ = linkCorners(model, grasp_to_tool_, gripper.finger_links);
  hand_corners_ = linkCorners(model, grasp_to_tool_, context.handLinks());
  RandomStream seeds(kArmSeedStream);
  for (int k = 0; k < parameters.arm_candidates; ++k) arm_seeds_.push_back(model.randomConfiguration(seeds));
  mouth_centre_ = s.source_pose * s.source.mouthCentre();
  const Pose tool = context.toolPose(s.joints);
  const Vec3 approach = tool.linear() * gripper.approach_axis;
  wrist_direction_ = Vec3(approach.x(), approach.y(), 0.0);
  if (wrist_direction_.norm() > 1e-6) wrist_direction_.normalize();
  else wrist_direction_.setZero();

  if (family_ == GraspFamily::Rim) {
    rim_ = containerRim(s.source);
    const std::string refusal = rimRefusal(model, s.source, rim_, parameters);
    require(refusal.empty(), "request.family", "the rim of '" + s.source.name + "' cannot be gripped: " + refusal);
    source_pose_ = s.source_pose;
    rim_reference_angle_ = rimReferenceAngle(s, source_pose_);
    width_ = 0.0;
    for (const RimSite& site : rim_.sites) width_ = std::max(width_, site.wall);
    approach_opening_ = std::clamp(width_ + parameters.rim_approach_clearance, gripper.min_opening, gripper.max_opening);
    finger_tip_ = 0.0;
    finger_root_ = 0.0;
    for (const Vec3& c : finger_corners_) finger_tip_ = std::max(finger_tip_, c.x()), finger_root_ = std::max(finger_root_, -c.x());
    axis_p1_ = s.source_pose.translation();
    axis_p2_ = axis_p1_ + s.source_pose.linear().col(2);
    return;
  }
  const GraspCylinder& cylinder = familyCylinder(s.source, family_, "request.family");
  width_ = cylinder.width;
  require(width_ > 0.0 && width_ <= parameters.max_width, "request.situation.source",
          "graspable width " + std::to_string(width_) + " m of '" + s.source.name + "' is outside (0, " +
              std::to_string(parameters.max_width) + "]");
  require((cylinder.p2 - cylinder.p1).norm() > 1e-6, "request.situation.source", "graspable axis has zero length");
  approach_opening_ = std::clamp(width_ + parameters.approach_clearance, gripper.min_opening, gripper.max_opening);

  axis_p1_ = s.source_pose * cylinder.p1;
  axis_p2_ = s.source_pose * cylinder.p2;
  const Vec3 axis = (axis_p2_ - axis_p1_).normalized();
  mouth_top_ = -1e9;
  for (const Vec3& m : s.source.mouth) mouth_top_ = std::max(mouth_top_, (s.source_pose * m - axis_p1_).dot(axis));
  base_height_ = (s.source_pose.translation() - axis_p1_).dot(axis);

  // a1 = 0 approaches from the robot: the base-to-container direction orthogonal to the axis.
  reference_direction_ = referenceDirection(s, axis_p1_, axis_p2_);
}

GraspGeometry GraspProblem::rimGeometry(const Eigen::VectorXd& p) const {
  GraspGeometry g;
  g.width = width_;
  const std::optional<RimSite> site = rim_.at(rim_reference_angle_ + p[0]);
  if (!site) {
    g.on_part = false;
    return g;
  }
  const GraspParameters& k = parameters_;
  const Eigen::Matrix3d& rotation = source_pose_.linear();
  const Vec3 up = rotation.col(2);
  // Straight down onto the wall, leaning by a2 about the closing axis (along the rim), so the
  // fingers always close across the wall.
  const Vec3 y = rotation * site->outward;
  const Vec3 x = rotationAbout(y, p[1]) * Vec3(-up);
  Eigen::Matrix3d frame;
  frame << x, y, x.cross(y);
  // The pads between rim_min_depth below the rim and as deep as both the free wall (fingertips
  // included) and the palm allow.
  const double deepest = std::min(site->depth - finger_tip_, finger_root_ - k.rim_palm_clearance);
  const double depth = k.rim_min_depth + p[2] * (deepest - k.rim_min_depth);
  const Vec3 point = source_pose_ * site->point - depth * up;
  g.grasp_frame.linear() = frame;
  g.grasp_frame.translation() = point;
  g.grasp_pose.linear() = frame * grasp_to_tool_;
  g.grasp_pose.translation() = point;
  // Back up the approach until the fingertips clear the rim, as high as the planning scale makes it.
  const double rim_height = site->point.z();
  const double back = depth + finger_tip_ + k.rim_pregrasp_clearance + std::max(0.0, k.margin_factor - 1.0) * rim_height;
  g.pregrasp_pose = g.grasp_pose;
  g.pregrasp_pose.translation() = point - back * x;
  g.tilt = std::abs(p[1]);
  g.margin = deepest - k.rim_min_depth;  // the room the fingers have on the wall
  g.base_clearance = rim_height - depth - finger_tip_;
  g.width = site->wall;
  return g;
}

GraspGeometry GraspProblem::geometry(const Eigen::VectorXd& p) const {
  if (family_ == GraspFamily::Rim) return rimGeometry(p);
  const Vec3 axis = (axis_p2_ - axis_p1_).normalized();
  // Seed 001 §7.2.1: the approach orthogonal to the cylinder axis, rotated by a1 about it, then tilted by a2.
  const Vec3 x0 = rotationAbout(axis, p[0]) * reference_direction_;
  const Vec3 y = axis.cross(x0).normalized();
  const Vec3 x = rotationAbout(y, p[1]) * x0;
  const Vec3 z = x.cross(y);
  Eigen::Matrix3d frame;
  frame << x, y, z;
  const Vec3 point = p[2] * axis_p1_ + (1.0 - p[2]) * axis_p2_;

  GraspGeometry g;
  g.grasp_frame.linear() = frame;
  g.grasp_frame.translation() = point;
  g.grasp_pose.linear() = frame * grasp_to_tool_;
  g.grasp_pose.translation() = point;
  g.pregrasp_pose = g.grasp_pose;
  g.pregrasp_pose.translation() = point - parameters_.pregrasp_factor * width_ * x;
  g.tilt = std::asin(std::clamp(x.z(), -1.0, 1.0));
  double finger_top = 0.0, hand_bottom = 0.0;
  for (const Vec3& c : finger_corners_) finger_top = std::max(finger_top, (frame * c).dot(axis));
  for (const Vec3& c : hand_corners_) hand_bottom = std::min(hand_bottom, (frame * c).dot(axis));
  const double height = (point - axis_p1_).dot(axis);
  g.margin = mouth_top_ - (height + finger_top);
  g.base_clearance = height + hand_bottom - base_height_;
  g.width = width_;
  return g;
}

Evaluation GraspProblem::evaluate(const Eigen::VectorXd& p) const { return evaluateInto(p, nullptr); }

Evaluation GraspProblem::evaluateInto(const Eigen::VectorXd& p, GraspPlan* plan) const {
  const GraspParameters& k = parameters_;
  const GraspGeometry g = geometry(p);
  double score = 1.0;
  if (family_ == GraspFamily::Rim) {
    // The rim's own aspects: a grippable place, the lean, room for the pads; then the arm as below.
    if (!g.on_part) return Evaluation::invalid(kNoRim);
    if (g.tilt > k.max_rim_tilt) return Evaluation::invalid(kTilt);
    if (g.margin < 0.0) return Evaluation::invalid(kRimShallow);
    score -= k.rim_penalty + k.tilt_penalty * g.tilt / kPi;
    return armAspect(g, p, score, plan);
  }
  // Cheap geometric aspects first: (3) tilt and (4) margin.
  if (std::abs(g.tilt) > k.max_tilt) return Evaluation::invalid(kTilt);
  if (g.margin < k.min_margin) return Evaluation::invalid(kMargin);
  if (g.base_clearance < k.min_base_clearance) return Evaluation::invalid(kBase);

  score -= k.tilt_penalty * std::abs(g.tilt) / kPi;
  if (g.margin < k.good_margin) score -= (k.good_margin - g.margin) / k.good_margin;
  // (1) An off-centre mouth should lie on the pouring side of the gripper (a handle's mouth lies
  // ahead of the hand whatever the approach: no preference).
  const Vec3 axis = (axis_p2_ - axis_p1_).normalized();
  const Vec3 offset = orthogonalPart(mouth_centre_ - axis_p1_, axis);
  if (family_ == GraspFamily::Body && offset.norm() > k.offcentre_fraction * approach_opening_) {
    const Vec3 side = orthogonalPart(g.grasp_frame.linear() * k.pouring_side, axis);
    score -= k.offcentre_penalty * angleBetween(offset, side) / kPi;
  }
  // (2) The approach close to the current wrist direction in the xy plane.
  const Vec3 x = g.grasp_frame.linear().col(0);
  if (wrist_direction_.squaredNorm() > 0.0)
    score -= k.wrist_penalty * std::abs(signedAngle(wrist_direction_, x, Vec3::UnitZ())) / kPi;
  return armAspect(g, p, score, plan);
}

Evaluation GraspProblem::armAspect(const GraspGeometry& g, const Eigen::VectorXd& p, double score,
                                   GraspPlan* plan) const {
  const GraspParameters& k = parameters_;
  // (5) Pre-grasp and grasp IK-solvable and collision-free: from the current joints first; when
  // the pose is reachable but that arm shape fails, from the fixed seeds (ours).
  const Situation& s = context_.situation();
  std::vector<Eigen::VectorXd> path;
  const char* failure = armAt(g, s.joints, 1, path);
  if (failure != nullptr && failure != kIkPregrasp) {
    for (std::size_t c = 0; c < arm_seeds_.size() && failure != nullptr; ++c)
      if (armAt(g, arm_seeds_[c], 3 + c, path) == nullptr) failure = nullptr;
    // The arm shape near the current joints, where one serves, is the one later motions expect.
    if (failure == nullptr) score -= k.arm_penalty;
  }
  if (failure != nullptr) return Evaluation::invalid(failure);

  if (plan != nullptr) {
    plan->parameters = p;
    plan->score = score;
    plan->family = family_;
    plan->grasp_pose = g.grasp_pose;
    plan->pregrasp_pose = g.pregrasp_pose;
    plan->grasp_joints = path.back();
    plan->pregrasp_joints = path.front();
    plan->approach_joints = path;
    plan->approach_opening = approach_opening_;
    plan->close_opening = context_.model().clampOpening(k.close_factor * g.width);
    plan->source_in_tool = g.grasp_pose.inverse(Eigen::Isometry) * s.source_pose;
  }
  return Evaluation::of(score);
}

const char* GraspProblem::armAt(const GraspGeometry& g, const Eigen::VectorXd& seed, std::uint64_t random_seed,
                                std::vector<Eigen::VectorXd>& path) const {
  const GraspParameters& k = parameters_;
  path.clear();
  const IkResult pre = context_.solveIk(g.pregrasp_pose, seed, random_seed);
  if (!pre.ok()) return kIkPregrasp;
  if (!context_.stateValid(pre.q, approach_opening_)) return kCollisionPregrasp;
  const auto jumps = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& from) {
    return (q - from).cwiseAbs().maxCoeff() > k.max_approach_joint_step;
  };
  path.push_back(pre.q);
  const IkResult at = context_.solveIk(g.grasp_pose, pre.q, 2);
  if (at.ok() && !jumps(at.q, pre.q)) {
    path.push_back(at.q);
  } else {
    // Follow the straight approach in steps, each seeded from the last (ours): near the arm's reach
    // the solver's restarts land on another branch, and the arm may need more than one step's joint
    // change to go the whole way.
    for (int i = 1; i <= k.approach_steps; ++i) {
      Pose waypoint = g.grasp_pose;
      const double t = static_cast<double>(i) / static_cast<double>(k.approach_steps);
      waypoint.translation() = (1.0 - t) * g.pregrasp_pose.translation() + t * g.grasp_pose.translation();
      const IkResult step = context_.solveIk(waypoint, path.back(), 2);
      if (!step.ok()) return at.ok() ? kApproachJump : kIkGrasp;
      if (jumps(step.q, path.back())) return kApproachJump;
      path.push_back(step.q);
    }
  }
  const ContactFilter in_hand{"source", context_.handLinks()};
  if (!context_.stateValid(path.back(), approach_opening_, in_hand)) return kCollisionGrasp;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (i + 1 < path.size() && !context_.stateValid(path[i], approach_opening_, in_hand)) return kCollisionApproach;
    if (!segmentValid(context_, path[i - 1], path[i], approach_opening_, in_hand)) return kCollisionApproach;
  }
  return nullptr;
}

Evaluation GraspProblem::decode(const Eigen::VectorXd& p, GraspPlan& plan) const { return evaluateInto(p, &plan); }

GraspPlan GraspPlanner::doSolve(const GraspRequest& request, const Termination& termination) {
  PlannerContext& context = this->context();
  GraspPlan plan;
  const GraspParameters& k = request.parameters;
  requireParameters(k, graspParameterTable(), "request.parameters.");
  require(k.min_margin <= k.good_margin, "request.parameters.good_margin", "must not be below min_margin");
  context.setSituation(request.situation, "request.situation");
  const Situation& s = context.situation();
  // The current state is judged at true size: the margin factor keeps plans away from obstacles,
  // it does not make the robot's present pose invalid.
  if (!context.stateValid(s.joints, s.gripper_opening)) {
    plan.status = PlanStatus::StartInCollision;
    plan.report.message = "the current state collides in the planning world";
    return plan;
  }
  // The families to plan: the request's, else every part the source offers, the rim last. A part
  // no grasp can hold is an outcome, not misuse: with no family left the grasp is refused with why.
  std::vector<GraspFamily> order;
  if (request.family) {
    if (*request.family != GraspFamily::Rim) familyCylinder(s.source, *request.family, "request.family");
    order = {*request.family};
  } else {
    order = {GraspFamily::Body};
    if (s.source.handle) order.push_back(GraspFamily::Handle);
    order.push_back(GraspFamily::Rim);
  }
  {
    bool found = false;
    int planned = 0;
    std::string refused, failures;
    for (GraspFamily family : order) {
      // The rim is the last resort: a thin wall held from above by friction carries less than a
      // body or a handle, so it is considered (its rim derived) only when neither gave a valid plan.
      if (family == GraspFamily::Rim && found) break;
      const std::string why = graspFamilyRefusal(context.model(), s.source, family, k);
      if (!why.empty()) {
        refused += std::string(refused.empty() ? "" : "; ") + toString(family) + ": " + why;
        continue;
      }
      GraspRequest one = request;
      one.family = family;
      const GraspProblem problem(context, one);  // sets the situation, so before the scale
      const ContainerScaleGuard scale(context, k.margin_factor);
      GraspPlan candidate;
      ++planned;
      if (!optimizeInto(problem, request.store, request.stack, termination, candidate)) {
        failures += std::string(failures.empty() ? "" : "; ") + toString(family) + ": " + candidate.report.message;
        if (!found && planned == 1) plan = candidate;
        continue;
      }
      if (!found || candidate.score > plan.score + 1e-12) plan = candidate;
      found = true;
    }
    if (planned == 0) {
      plan.status = PlanStatus::Infeasible;
      plan.report.message = "no grasp can hold '" + s.source.name + "': " + refused;
      return plan;
    }
    if (!found) {
      if (planned > 1) plan.report.message = failures;
      return plan;
    }
  }

  // Re-check in the validation world at true size: pre-grasp, the approach, and the grasp.
  const Stopwatch validation_watch;
  const double distance = (plan.grasp_pose.translation() - plan.pregrasp_pose.translation()).norm();
  const double duration = std::max(distance / k.approach_speed, 1e-3);
  const std::size_t n = plan.approach_joints.size();
  plan.approach.times.clear();
  for (std::size_t i = 0; i < n; ++i)
    plan.approach.times.push_back(duration * static_cast<double>(i) / static_cast<double>(n - 1));
  plan.approach.positions = plan.approach_joints;
  const StateCheck pre = context.validateState(plan.pregrasp_joints, plan.approach_opening);
  if (!pre.valid) {
    setValidationFailure(plan, "pre-grasp state", pre.body_a, pre.body_b);
  } else {
    context.allowSourceInHand(true);
    const TrajectoryCheck approach = context.validateTrajectory(plan.approach, plan.approach_opening);
    const TrajectoryCheck planning = context.checkTrajectory(plan.approach, plan.approach_opening);
    context.allowSourceInHand(false);
    if (!approach.valid) setValidationFailure(plan, "approach motion", approach.body_a, approach.body_b);
    else if (!planning.valid) {
      plan.status = PlanStatus::Infeasible;
      plan.report.message = "the approach motion collides between its ends: '" + planning.body_a + "' touches '" +
                            planning.body_b + "'";
    }
  }
  plan.report.validation_seconds = validation_watch.seconds();
  return plan;
}

}  // namespace decant
