// Path planning by optimization (seed 001 §7.2.3 with footnote b; REFERENCE §1 "path"): a cubic
// Hermite spline through four coplanar knots, evaluated by IK continuity and collision at every
// sample, optimized by the stack (CMA-ES), timed, re-checked densely in both collision worlds,
// with the OMPL joint-space planner as fallback (seed 001 §7.3).

#include "decant/planners/path_planner.hpp"

#include "planner_support.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/core/json.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/kinematics/trajectory_limits.hpp"
#include "decant/learners/cmaes.hpp"
#include "decant/planners/ompl_planner.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <optional>
#include <sstream>

namespace decant {

const char* toString(PathMethod method) {
  switch (method) {
    case PathMethod::Auto: return "auto";
    case PathMethod::Hermite: return "hermite";
    case PathMethod::Ompl: return "ompl";
  }
  return "unknown";
}

namespace {

/// Stream ids derived from the request seed (children of RandomStream(request.stack.seed)).
constexpr std::uint64_t kIkStream = 11;
constexpr std::uint64_t kOmplStream = 12;
/// Knots closer than this are one knot [m] (their chord would give a zero knot interval).
constexpr double kCoincidentKnots = 1e-9;
/// Round-off allowed below the straight line's score of 1.
constexpr double kStraightScoreSlack = 1e-9;

/// Fills out with `samples` + 1 points of the Hermite spline through knots[0 .. count): knots
/// closer than kCoincidentKnots to the previous kept knot are dropped, knot times are cumulative
/// chord lengths, and the tangents are cardinal with c = 0 (non-uniform Catmull-Rom): interior
/// m_i = (P_{i+1} - P_{i-1}) / (t_{i+1} - t_{i-1}), one-sided differences at the ends.
void sampleHermiteInto(const Vec3* knots, int count, int samples, std::vector<Vec3>& out) {
  Vec3 kept[4];
  double t[4];
  int n = 0;
  for (int i = 0; i < count && i < 4; ++i) {
    if (n > 0 && (knots[i] - kept[n - 1]).norm() <= kCoincidentKnots) continue;
    kept[n] = knots[i];
    t[n] = n == 0 ? 0.0 : t[n - 1] + (kept[n] - kept[n - 1]).norm();
    ++n;
  }
  // A goal that coincides with a dropped knot still ends the spline exactly.
  if (count > 0 && n > 0) kept[n - 1] = knots[count - 1];
  out.resize(static_cast<std::size_t>(samples) + 1);
  if (n < 2) {
    std::fill(out.begin(), out.end(), n == 1 ? kept[0] : Vec3::Zero());
    return;
  }
  Vec3 m[4];
  m[0] = (kept[1] - kept[0]) / (t[1] - t[0]);
  m[n - 1] = (kept[n - 1] - kept[n - 2]) / (t[n - 1] - t[n - 2]);
  for (int i = 1; i + 1 < n; ++i) m[i] = (kept[i + 1] - kept[i - 1]) / (t[i + 1] - t[i - 1]);
  const double total = t[n - 1];
  int segment = 0;
  for (int k = 0; k <= samples; ++k) {
    const double s = total * static_cast<double>(k) / static_cast<double>(samples);
    while (segment + 2 < n && s > t[segment + 1]) ++segment;
    const double h = t[segment + 1] - t[segment];
    const double u = std::clamp((s - t[segment]) / h, 0.0, 1.0);
    const double u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    out[static_cast<std::size_t>(k)] =
        h00 * kept[segment] + h10 * h * m[segment] + h01 * kept[segment + 1] + h11 * h * m[segment + 1];
  }
  out.front() = kept[0];
  out.back() = kept[n - 1];
}

/// Writes the four knots of seed 001 §7.2.3 into out.
void knotsInto(const Vec3& start, const Vec3& goal, const Eigen::VectorXd& p, double unit, double near_vertical,
               std::vector<Vec3>& out) {
  out.resize(4);
  const Vec3 line = goal - start;
  const double d = line.norm();
  out[0] = start;
  out[3] = goal;
  if (d <= kCoincidentKnots) {
    out[1] = start;
    out[2] = goal;
    return;
  }
  const Vec3 e1 = line / d;
  const Vec3 up = std::abs(e1.z()) > near_vertical ? Vec3::UnitX() : Vec3::UnitZ();
  const Vec3 e2_0 = (up - up.dot(e1) * e1).normalized();
  // Rotating the plane about the line by p[0]: at p[0] = 0, e2 is the vertical's (or x's) normal part.
  const Vec3 e2 = std::cos(p[0]) * e2_0 + std::sin(p[0]) * e1.cross(e2_0);
  out[1] = start + p[1] * unit * d * (std::cos(p[2]) * e1 + std::sin(p[2]) * e2);
  out[2] = goal + p[3] * unit * d * (std::cos(kPi - p[4]) * e1 + std::sin(kPi - p[4]) * e2);
}

/// Length of the polyline through points; fills arc with cumulative lengths.
double polyline(const std::vector<Vec3>& points, std::vector<double>& arc) {
  arc.resize(points.size());
  double length = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) length += (points[i] - points[i - 1]).norm();
    arc[i] = length;
  }
  return length;
}

void requirePathParameters(const PathParameters& p) {
  requireParameters(p, pathParameterTable(), "request.parameters.");
}

/// Restores the context's IK attempt budget on exit.
struct IkAttemptsGuard {
  PlannerContext& context;
  int saved;
  IkAttemptsGuard(PlannerContext& c, int attempts) : context(c), saved(c.ikOptions().max_attempts) {
    context.ikOptions().max_attempts = attempts;
  }
  ~IkAttemptsGuard() { context.ikOptions().max_attempts = saved; }
  IkAttemptsGuard(const IkAttemptsGuard&) = delete;
  IkAttemptsGuard& operator=(const IkAttemptsGuard&) = delete;
};

std::string pairText(const std::string& a, const std::string& b) { return "'" + a + "' / '" + b + "'"; }

}  // namespace

std::vector<Vec3> hermiteKnots(const Vec3& start, const Vec3& goal, const Eigen::VectorXd& p,
                               double via_distance_unit, double near_vertical_cosine) {
  require(p.size() == 5 && p.allFinite(), "p", "must have 5 finite values");
  require(start.allFinite(), "start", "must be finite");
  require(goal.allFinite(), "goal", "must be finite");
  require(std::isfinite(via_distance_unit) && via_distance_unit > 0.0, "via_distance_unit", "must be positive");
  std::vector<Vec3> knots;
  knotsInto(start, goal, p, via_distance_unit, near_vertical_cosine, knots);
  return knots;
}

std::vector<Vec3> sampleHermite(const std::vector<Vec3>& knots, int samples) {
  require(!knots.empty() && knots.size() <= 4, "knots", "must hold 1 to 4 points");
  require(samples >= 1, "samples", "must be at least 1");
  for (const Vec3& k : knots) require(k.allFinite(), "knots", "must be finite");
  std::vector<Vec3> out;
  sampleHermiteInto(knots.data(), static_cast<int>(knots.size()), samples, out);
  return out;
}

Eigen::Matrix3d interpolateRotation(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double t) {
  require(std::isfinite(t), "t", "must be finite");
  // Seed 001 footnote b: the axis and angle psi taking a to b, then a rotated by t psi about it.
  const Vec3 relative = rotationVector(a.transpose() * b);
  const double angle = relative.norm();
  if (angle == 0.0) return a;
  return a * Eigen::AngleAxisd(t * angle, relative / angle).toRotationMatrix();
}

// --- PathProblem ----------------------------------------------------------------------------

ProblemDescription describeProblem(const KinematicModel&, const PathRequest& request) {
  const Eigen::VectorXd& start_joints = request.situation.joints;
  ProblemDescription d;
  d.planner = "path";
  d.lower = Eigen::VectorXd(5);
  d.upper = Eigen::VectorXd(5);
  d.step_scaling = Eigen::VectorXd(5);
  // REFERENCE §1 "path": bounds and scaling.
  d.lower << -kPi / 2, 0.0, 0.0, 0.0, 0.0;
  d.upper << kPi / 2, 2.0, 0.75 * kPi, 2.0, 0.75 * kPi;
  d.step_scaling << 1.0, 0.7, 1.0, 0.7, 1.0;
  d.initial_guess = Eigen::VectorXd::Zero(5);
  d.stack = request.parameters.stack;
  const Vec3 position = request.target.translation();
  const Vec3 rotation = rotationVector(request.target.linear());
  d.features = Eigen::VectorXd(6 + start_joints.size());
  d.features << position, rotation, start_joints;
  // Seed 001 eq. (3): max(|dp|, |d pos_target|, |d rot_target|, max_i |wrap(d q_i)|).
  std::vector<DistanceGroup> groups{{0, 5, 1.0, false}, {5, 3, 1.0, false}, {8, 3, 1.0, false}};
  const int dof = static_cast<int>(start_joints.size());
  for (int i = 0; i < dof; ++i) groups.push_back({11 + i, 1, 1.0, true});
  d.metric = MaxNormMetric(11 + dof, std::move(groups));
  JsonWriter w(JsonLayout::Compact);
  w.beginObject().key("robot").string(request.situation.robot);
  w.key("target_position").numbers(position.data(), 3).key("target_rotation").numbers(rotation.data(), 3);
  w.key("start_joints").numbers(start_joints.data(), static_cast<std::size_t>(start_joints.size()));
  w.key("gripper_opening").number(request.gripper_opening);
  d.situation_json = w.endObject().take();
  return d;
}

PathProblem::PathProblem(PlannerContext& context, const PathRequest& request)
    : PlanningProblem(describeProblem(context.model(), request)), context_(context), target_(request.target),
      gripper_opening_(request.gripper_opening), max_source_tilt_(request.max_source_tilt),
      parameters_(request.parameters) {
  requireValidPose(request.target, "request.target");
  requirePathParameters(request.parameters);
  context.setSituation(request.situation, "request.situation");
  start_joints_ = context_.situation().joints;
  start_ = context_.toolPose(start_joints_);
  distance_ = (request.target.translation() - start_.translation()).norm();
  ik_seed_ = RandomStream(request.stack.seed).child(kIkStream).seed();
  const std::size_t n = static_cast<std::size_t>(request.parameters.samples) + 1;
  knots_.reserve(4);
  positions_.reserve(n);
  arc_.reserve(n);
  joints_.assign(n, Eigen::VectorXd::Zero(start_joints_.size()));
  seed_ = start_joints_;
  lower_ = context_.model().lowerLimits();
  upper_ = context_.model().upperLimits();
}

double PathProblem::splinePositions(const Eigen::VectorXd& p) const {
  const PathParameters& params = parameters_;
  knotsInto(start_.translation(), target_.translation(), p, params.via_distance_unit,
            params.near_vertical_cosine, knots_);
  sampleHermiteInto(knots_.data(), 4, params.samples, positions_);
  return polyline(positions_, arc_);
}

Eigen::Matrix3d PathProblem::sampleRotation(std::size_t i) const {
  const double total = arc_.back();
  const double t = total > 0.0 ? arc_[i] / total : static_cast<double>(i) / static_cast<double>(arc_.size() - 1);
  return interpolateRotation(start_.linear(), target_.linear(), t);
}

std::vector<Pose> PathProblem::toolPoses(const Eigen::VectorXd& p) const {
  require(p.size() == 5 && p.allFinite(), "p", "must have 5 finite values");
  splinePositions(p);
  std::vector<Pose> poses(positions_.size(), Pose::Identity());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses[i].linear() = sampleRotation(i);
    poses[i].translation() = positions_[i];
  }
  poses.front() = start_;
  poses.back() = target_;
  return poses;
}

Evaluation PathProblem::solve(const Eigen::VectorXd& p, std::vector<Eigen::VectorXd>& joints) const {
  splinePositions(p);
  const std::size_t n = positions_.size();
  joints.resize(n);
  joints[0] = start_joints_;
  Pose pose = Pose::Identity();
  // Sample by sample: IK (continuity needs the previous one), then the sample and the midpoint
  // from the previous one collision-free (ours: midpoints too where a joint moves more than
  // midpoint_joint_step, so that the optimizer does not settle on splines that graze an obstacle
  // between samples, which the dense re-check rejects). Stopping
  // at the first failure keeps invalid splines cheap.
  for (std::size_t i = 1; i < n; ++i) {
    if (i + 1 == n) {
      pose = target_;
    } else {
      pose.linear() = sampleRotation(i);
      pose.translation() = positions_[i];
    }
    // Seeded from the previous sample, extrapolated linearly along the path (a predictor step,
    // so that the corrector usually converges in one iteration); continuity is judged against
    // the previous sample itself.
    if (i >= 2) {
      seed_ = 2.0 * joints[i - 1] - joints[i - 2];
      seed_ = seed_.cwiseMax(lower_).cwiseMin(upper_);
    } else {
      seed_ = joints[i - 1];
    }
    if (max_source_tilt_ && context_.sourceTilt(pose) > *max_source_tilt_) return Evaluation::invalid("source tilt");
    IkResult ik = context_.solveIk(pose, seed_, ik_seed_ + i);
    if (!ik.ok()) return Evaluation::invalid("ik");
    if ((ik.q - joints[i - 1]).cwiseAbs().maxCoeff() > parameters_.max_joint_step)
      return Evaluation::invalid("joint jump");
    joints[i].swap(ik.q);
    if (!context_.stateValid(joints[i], gripper_opening_)) return Evaluation::invalid("collision");
    if ((joints[i] - joints[i - 1]).cwiseAbs().maxCoeff() < parameters_.midpoint_joint_step) continue;
    seed_ = 0.5 * (joints[i - 1] + joints[i]);
    if (!context_.stateValid(seed_, gripper_opening_)) return Evaluation::invalid("collision between samples");
  }
  // REFERENCE §1: score = 1 - (polyline length / straight distance - 1); a pure turn scores 1.
  return Evaluation::of(distance_ < parameters_.min_distance ? 1.0 : 1.0 - (arc_.back() / distance_ - 1.0));
}

Evaluation PathProblem::evaluate(const Eigen::VectorXd& p) const {
  require(p.size() == 5, "p", "must have 5 values");
  Evaluation e = solve(p, joints_);
  if (e.valid) evaluated_.push_back({p, e.value});
  return e;
}


std::vector<PathCandidate> PathProblem::candidates(int count, double spacing) const {
  std::vector<const PathCandidate*> order;
  order.reserve(evaluated_.size());
  for (const PathCandidate& c : evaluated_) order.push_back(&c);
  std::stable_sort(order.begin(), order.end(), [](const PathCandidate* a, const PathCandidate* b) {
    return a->score > b->score;
  });
  std::vector<PathCandidate> chosen;
  for (const PathCandidate* c : order) {
    if (static_cast<int>(chosen.size()) >= count) break;
    const bool near = std::any_of(chosen.begin(), chosen.end(), [&](const PathCandidate& k) {
      return (k.parameters - c->parameters).norm() < spacing;
    });
    if (!near) chosen.push_back(*c);
  }
  return chosen;
}

Evaluation PathProblem::decode(const Eigen::VectorXd& p, std::vector<Eigen::VectorXd>& joints) const {
  require(p.size() == 5 && p.allFinite(), "p", "must have 5 finite values");
  return solve(p, joints);
}

// --- planPath ---------------------------------------------------------------------------------

namespace {

/// Times joint waypoints along tool positions: each segment takes the longest of the tool's time
/// at tool_speed, each joint's at its velocity limit times speed_scale, and min_segment_time.
JointTrajectory timeSpline(const KinematicModel& model, const std::vector<Eigen::VectorXd>& joints,
                           const std::vector<Vec3>& positions, const PathParameters& params) {
  const Eigen::VectorXd speed = planners_detail::timedJointSpeeds(model, params.joint_speed, params.speed_scale);
  JointTrajectory trajectory;
  trajectory.times.reserve(joints.size());
  trajectory.positions = joints;
  double t = 0.0;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (i > 0) {
      const double tool = (positions[i] - positions[i - 1]).norm() / params.tool_speed;
      const double joint = ((joints[i] - joints[i - 1]).cwiseAbs().array() / speed.array()).maxCoeff();
      t += std::max({tool, joint, params.min_segment_time});
    }
    trajectory.times.push_back(t);
  }
  return trajectory;
}

/// The stack run of seed 001 §7.2, after the straight line when request.parameters.straight_line_first.
StackResult optimizePath(const PathProblem& problem, const PathRequest& request, const Termination& termination) {
  const ProblemDescription& description = problem.description();
  StackRequest stack_request = request.stack;
  std::optional<PoisonIndex> loaded;
  StackResult straight;
  if (request.parameters.straight_line_first) {
    const Stopwatch watch;
    if (stack_request.poison == nullptr && request.store != nullptr) {
      loaded.emplace(loadPoisonIndex(*request.store, description));
      stack_request.poison = &*loaded;  // loaded once for both stages
    }
    const Eigen::VectorXd& x0 = description.initial_guess;
    Eigen::VectorXd point(x0.size() + description.features.size());
    point << x0, description.features;
    StackStatistics& stats = straight.statistics;
    stats.evaluations = 1;
    if (stack_request.poison != nullptr && stack_request.poison->poisoned(point)) {
      stats.invalid_reasons["poisoned"] = stats.poisoned = 1;
    } else {
      const Evaluation e = problem.evaluate(x0);
      if (e.valid && e.value >= 1.0 - kStraightScoreSlack) {
        stats.valid_evaluations = 1;
        stats.optimizer_stop = "straight_line";
        stats.seconds = watch.seconds();
        straight.status = PlanStatus::Success;
        straight.found = true;
        straight.parameters = x0;
        straight.score = e.value;
        return straight;
      }
      if (e.valid) ++stats.valid_evaluations;
      else ++stats.invalid_reasons[e.reason.empty() ? "invalid" : e.reason];
    }
    stats.seconds = watch.seconds();
  }
  // The straight line's evaluation counts against the termination's cap like any other.
  Termination rest = termination;
  if (rest.max_evaluations) {
    *rest.max_evaluations -= straight.statistics.evaluations;
    if (*rest.max_evaluations <= 0) return straight;
  }
  CmaesOptimizer cmaes;
  OptimizerStack stack(cmaes);
  StackResult result = stack.plan(problem, request.store, stack_request, rest);
  // The straight line's evaluation counts like any other.
  StackStatistics& stats = result.statistics;
  stats.evaluations += straight.statistics.evaluations;
  stats.valid_evaluations += straight.statistics.valid_evaluations;
  stats.poisoned += straight.statistics.poisoned;
  for (const auto& [reason, count] : straight.statistics.invalid_reasons) stats.invalid_reasons[reason] += count;
  stats.seconds += straight.statistics.seconds;
  return result;
}

}  // namespace

PathPlan PathPlanner::doSolve(const PathRequest& request, const Termination& termination) {
  PlannerContext& context = this->context();
  const KinematicModel& model = context.model();
  requireValidPose(request.target, "request.target");
  require(std::isfinite(request.gripper_opening) && request.gripper_opening >= 0.0, "request.gripper_opening",
          "must be finite and non-negative");
  if (request.target_joints.size() != 0) model.requireConfiguration(request.target_joints, "request.target_joints");
  requirePathParameters(request.parameters);
  requireOmplParameters(request.ompl, !termination.deadline.has_value(), "request.ompl.");
  for (const auto& [a, b] : request.allowed_contacts)
    require(!a.empty() && !b.empty(), "request.allowed_contacts", "body names must not be empty");
  context.setSituation(request.situation, "request.situation");
  const Eigen::VectorXd start = request.situation.joints;

  PathPlan plan;
  plan.method = request.method == PathMethod::Ompl ? PathMethod::Ompl : PathMethod::Hermite;
  const planners_detail::AllowedContactsGuard allowed(context, request.allowed_contacts);
  auto finish = [&](PlanStatus status, const std::string& message) {
    plan.status = status;
    plan.report.message = message;
    return plan;
  };

  // 1. The start state at true size, then everything else with the margin (REFERENCE §1: 1.1).
  if (!context.stateValid(start, request.gripper_opening))
    return finish(PlanStatus::StartInCollision,
                  "the start state is in collision (" + planners_detail::collidingPair(context, start, request.gripper_opening) + ")");

  // 2. The target must have an IK solution (from the start); a given goal must reach the target.
  Eigen::VectorXd goal = request.target_joints;
  if (goal.size() != 0) {
    const Eigen::Matrix<double, 6, 1> e = poseError(context.toolPose(goal), request.target);
    // Ten times the IK tolerance: a goal from another solver or a file is still accepted. A goal
    // that does not reach the target is well-formed input contradicting the request: a status.
    if (e.head<3>().norm() > 10.0 * context.ikOptions().position_tolerance ||
        e.tail<3>().norm() > 10.0 * context.ikOptions().rotation_tolerance)
      return finish(PlanStatus::InvalidRequest, "target_joints do not reach the target (tool pose error " +
                                                    std::to_string(e.head<3>().norm()) + " m, " +
                                                    std::to_string(e.tail<3>().norm()) + " rad)");
  } else {
    const IkAttemptsGuard attempts(context, request.parameters.target_ik_attempts);
    const IkResult ik = context.solveIk(request.target, start, RandomStream(request.stack.seed).child(kIkStream).seed());
    if (!ik.ok())
      return finish(PlanStatus::NoIkSolution, std::string("the target has no IK solution (") + toString(ik.status) + ")");
    goal = ik.q;
  }

  std::string hermite_message;
  std::vector<Eigen::VectorXd> last_joints;
  // 3. Hermite: the optimizer stack, then timing and the dense re-checks, with the containers
  // scaled by the margin factor.
  if (request.method != PathMethod::Ompl) {
    const IkAttemptsGuard sample_attempts(context, request.parameters.sample_ik_attempts);
    PathProblem problem(context, request);
    const planners_detail::ContainerScaleGuard scale(context, request.parameters.margin_factor);
    const StackResult result = optimizePath(problem, request, termination);
    setFromStack(plan, result);
    plan.parameters = result.parameters;
    plan.score = result.score;
    hermite_message = plan.report.message;
    if (result.found) {
      // The best spline first, then the next best distinct ones, until one passes both dense checks.
      std::vector<PathCandidate> candidates =
          problem.candidates(request.parameters.dense_check_candidates, request.parameters.candidate_spacing);
      if (candidates.empty() || candidates.front().parameters != result.parameters)
        candidates.insert(candidates.begin(), PathCandidate{result.parameters, result.score});
      PlanResult first_failure;
      int tried = 0;
      for (const PathCandidate& candidate : candidates) {
        if (tried > 0 && termination()) break;
        ++tried;
        PlanResult failure;
        std::vector<Eigen::VectorXd> joints;
        const Evaluation decoded = problem.decode(candidate.parameters, joints);
        if (!decoded.valid) {
          failure.status = PlanStatus::Infeasible;
          failure.report.message = "the best parameters no longer decode (" + decoded.reason + ")";
        } else {
          plan.tool_poses = problem.toolPoses(candidate.parameters);
          std::vector<Vec3> positions(plan.tool_poses.size());
          for (std::size_t i = 0; i < positions.size(); ++i) positions[i] = plan.tool_poses[i].translation();
          // Velocity- and tool-speed-limited timing, then within joint_acceleration; the samples stay
          // the waypoints (one per tool pose), so the ramps span whole sample intervals.
          plan.trajectory = limitAccelerations(timeSpline(model, joints, positions, request.parameters),
                                               Eigen::VectorXd::Constant(model.dof(), request.parameters.joint_acceleration),
                                               std::numeric_limits<double>::infinity());
          last_joints = joints;
          // Linear joint interpolation between samples can cut corners: check densely (FCL), then
          // re-check in the independent validation world (Bullet, true sizes).
          const TrajectoryCheck dense = context.checkTrajectory(plan.trajectory, request.gripper_opening);
          if (!dense.valid) {
            failure.status = PlanStatus::Infeasible;
            failure.report.message = "the spline's samples are valid but the path between them collides (" +
                                     pairText(dense.body_a, dense.body_b) +
                                     " at t = " + std::to_string(dense.first_invalid_time) + " s)";
          } else {
            const Stopwatch watch;
            const TrajectoryCheck check = context.validateTrajectory(plan.trajectory, request.gripper_opening);
            plan.report.validation_seconds += watch.seconds();
            if (check.valid) {
              plan.parameters = candidate.parameters;
              plan.score = candidate.score;
              // A valid path found before a deadline is a valid answer (the stack reports TimedOut then).
              std::string message = "hermite path, score " + std::to_string(candidate.score);
              if (tried > 1)
                message += " (candidate " + std::to_string(tried) +
                           "; the better ones failed: " + first_failure.report.message + ")";
              if (result.status != PlanStatus::Success)
                message += std::string(" (stack: ") + toString(result.status) + ")";
              return finish(PlanStatus::Success, message);
            }
            failure.status = PlanStatus::ValidationFailed;
            failure.report.validation_body_a = check.body_a;
            failure.report.validation_body_b = check.body_b;
            failure.report.message = "the validation world rejects the path (" + pairText(check.body_a, check.body_b) +
                                     " at t = " + std::to_string(check.first_invalid_time) + " s)";
          }
        }
        if (tried == 1) first_failure = failure;
      }
      // Every candidate failed: report the best one's failure.
      plan.status = first_failure.status;
      plan.report.validation_body_a = first_failure.report.validation_body_a;
      plan.report.validation_body_b = first_failure.report.validation_body_b;
      hermite_message = first_failure.report.message;
      if (tried > 1) hermite_message += " (and " + std::to_string(tried - 1) + " more candidates failed)";
    }
    if (request.method == PathMethod::Hermite) {
      plan.trajectory = {};
      plan.tool_poses.clear();
      return finish(plan.status, hermite_message);
    }
    if (plan.status == PlanStatus::Cancelled || plan.status == PlanStatus::TimedOut)
      return finish(plan.status, "hermite: " + hermite_message);
  }

  // 4. The joint-space fallback (seed 001 §7.3), to the last Hermite configuration when one was
  // decoded (it is continuous with the start), else to the target's IK solution. It checks
  // densely, so it plans without the margin factor (which belongs to the Hermite planner's 20
  // coarse samples, REFERENCE §1, and would move a scaled source against the hand), but with an
  // additive clearance around the containers when start and goal are valid with it.
  const PlanReport hermite_report = plan.report;
  JointPathRequest joint_request;
  joint_request.situation = request.situation;
  joint_request.goal = last_joints.empty() ? goal : last_joints.back();
  joint_request.gripper_opening = request.gripper_opening;
  joint_request.max_source_tilt = request.max_source_tilt;
  joint_request.parameters = request.ompl;  // allowed contacts are already applied by the guard
  joint_request.seed = RandomStream(request.stack.seed).child(kOmplStream).seed();
  // A path that grazes the table with the held source at true size touches it in a world a few
  // millimetres off the belief: the fallback keeps a clearance where its ends allow one.
  joint_request.container_clearance = request.parameters.fallback_container_clearance;
  JointPathPlan joint = JointPathPlanner(context).solve(joint_request, termination);
  plan.method = PathMethod::Ompl;
  plan.parameters.resize(0);
  plan.score = 0.0;
  plan.tool_poses.clear();
  plan.trajectory = {};
  plan.report.statistics = hermite_report.statistics;
  plan.report.validation_seconds = hermite_report.validation_seconds;
  plan.report.validation_body_a.clear();
  plan.report.validation_body_b.clear();
  const std::string prefix = hermite_message.empty() ? "" : "hermite: " + hermite_message + "; ";
  if (!joint.ok()) return finish(joint.status, prefix + "ompl: " + joint.report.message);
  const Stopwatch watch;
  const TrajectoryCheck check = context.validateTrajectory(joint.trajectory, request.gripper_opening);
  plan.report.validation_seconds += watch.seconds();
  if (!check.valid) {
    plan.report.validation_body_a = check.body_a;
    plan.report.validation_body_b = check.body_b;
    return finish(PlanStatus::ValidationFailed, prefix + "ompl: the validation world rejects the path (" +
                                                    pairText(check.body_a, check.body_b) + ")");
  }
  plan.trajectory = std::move(joint.trajectory);
  for (const Eigen::VectorXd& q : plan.trajectory.positions) plan.tool_poses.push_back(context.toolPose(q));
  return finish(PlanStatus::Success, prefix + "ompl path");
}

}  // namespace decant
