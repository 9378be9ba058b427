#include "decant/planners/ompl_planner.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/kinematics/trajectory_limits.hpp"
#include "decant/kinematics/trajectory_sampling.hpp"
#include "planner_support.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

// Where randomness enters OMPL 1.5 and how each source is pinned to the request's seed here:
// - RRTConnect draws every sample from its StateSampler (sampleUniform); the space's sampler
//   allocator is replaced by SeededSampler, which draws from a decant::RandomStream. (RRTConnect's
//   own RNG member is never used by solve().)
// - The default nearest-neighbour structure (GNAT) picks pivots with GreedyKCenters, whose RNG
//   cannot be seeded; NearestNeighborsLinear is exact and deterministic (first minimum wins).
// - PathSimplifier's reduceVertices and shortcutPath draw from a private, unseedable RNG, so both
//   are implemented below: a deterministic greedy vertex reduction and seeded random shortcuts.
// - The goal is a single state (GoalState) and the range comes from the space extent: no draws.
// What remains time-dependent is only where the deadline cuts a run short.

namespace decant {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// Stream ids of the request seed's children, one per consumer.
constexpr std::uint64_t kSamplerStream = 1;
constexpr std::uint64_t kShortcutStream = 2;
/// States checked between two looks at the clock inside one motion check.
constexpr long kStopCheckInterval = 8;
/// Longest piece of a timed path on any joint [rad] for the acceleration ramps (ours: a ramp to
/// 0.7 rad/s at 2 rad/s^2 covers 0.12 rad, so it spans a few pieces).
constexpr double kRampStep = 0.05;
/// Joint-space lengths below this are treated as zero [rad].
constexpr double kSameConfiguration = 1e-12;
/// Tolerance on the goal's joint limits [rad or m].
constexpr double kLimitTolerance = 1e-9;

/// OMPL logs every solve at INFORM level to stderr; keep its warnings and errors only.
void quietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); });
}

Eigen::VectorXd toVector(const ob::State* state, int dof) {
  const double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const Eigen::VectorXd>(values, dof);
}

void copyInto(const Eigen::VectorXd& q, ob::State* state) {
  double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (Eigen::Index i = 0; i < q.size(); ++i) values[i] = q[i];
}

/// Why the planner should stop: the deadline passed or the cancel flag was raised (the planner's
/// own termination always has a deadline: the caller's, else its time limit).
using StopCondition = Termination;

/// A stop condition at `deadline` with the caller's cancellation flag.
StopCondition stopAt(std::chrono::steady_clock::time_point deadline, const std::atomic<bool>* cancel) {
  StopCondition stop;
  stop.deadline = deadline;
  stop.cancel = cancel;
  return stop;
}

/// Checks straight joint-space segments in the planning world at the validation world's
/// resolution (forEachTrajectoryState: no joint moves more than max_joint_step and the tool no
/// more than max_tool_step between checked states), so that the planner accepts exactly the
/// motions the validation world will sample.
class SegmentChecker {
public:
  SegmentChecker(PlannerContext& context, const OmplParameters& parameters, double opening)
      : context_(context), data_(context.model()), opening_(opening) {
    options_.max_joint_step = parameters.max_joint_step;
    options_.max_tool_step = parameters.max_tool_step;
    options_.gripper_opening = opening;
  }

  /// The condition that aborts a check (the check then reports the motion invalid).
  void setStop(const StopCondition* stop) { stop_ = stop; }
  /// States tilting the held source more than this are invalid (none: no such limit).
  void setMaxSourceTilt(std::optional<double> tilt) { max_tilt_ = tilt; }

  /// True when q is collision-free.
  bool stateValid(const Eigen::VectorXd& q) {
    ++states_checked_;
    const bool valid = (!max_tilt_ || context_.sourceTilt(context_.toolPose(q)) <= *max_tilt_) &&
                       context_.stateValid(q, opening_);
    if (valid) ++states_valid_;
    return valid;
  }

  /// True when every state from a (excluded, assumed valid) to b (included) is collision-free and,
  /// when `clearance` > 0, at least that far from every non-allowed body [m]; `last_valid` receives
  /// the fraction of the last valid state along the segment. False as well when the stop condition
  /// fires during the check.
  bool segmentValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double clearance = 0.0,
                    double* last_valid = nullptr) {
    // Contact first along the whole segment; the dearer distances only for segments without contact.
    return visitSegment(a, b, last_valid, [this](const Eigen::VectorXd& q) { return stateValid(q); }) &&
           (clearance <= 0.0 ||
            visitSegment(a, b, last_valid, [&](const Eigen::VectorXd& q) { return clear(q, clearance); }));
  }

  /// True when q keeps `clearance` from every non-allowed body in the planning world.
  bool clear(const Eigen::VectorXd& q, double clearance) {
    context_.world().setState(q, opening_);
    CollisionRequest request;
    request.distance = true;
    return context_.world().check(request).min_distance >= clearance;
  }

  long statesChecked() const { return states_checked_; }
  long statesValid() const { return states_valid_; }

private:
  /// Runs `test` on the segment's states after the first; false at the first failure or stop.
  template <class Test>
  bool visitSegment(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double* last_valid, const Test& test) {
    JointTrajectory segment;
    segment.times = {0.0, 1.0};
    segment.positions = {a, b};
    double valid_until = 0.0;
    long visited = 0;
    const bool valid = forEachTrajectoryState(
        context_.model(), data_, segment, options_, [&](const Eigen::VectorXd& q, double, double t) {
          if (visited++ == 0) return true;  // the segment's first state: checked when it was added
          if (stop_ != nullptr && visited % kStopCheckInterval == 0 && (*stop_)()) return false;
          if (!test(q)) return false;
          valid_until = t;
          return true;
        });
    if (last_valid != nullptr) *last_valid = valid ? 1.0 : valid_until;
    return valid;
  }

  PlannerContext& context_;
  KinematicData data_;  ///< Own scratch: the context's is used by the collision checks.
  TrajectoryCheckOptions options_;
  double opening_;
  const StopCondition* stop_ = nullptr;
  std::optional<double> max_tilt_;
  long states_checked_ = 0, states_valid_ = 0;
};

/// OMPL's motion validator over SegmentChecker.
class JointMotionValidator : public ob::MotionValidator {
public:
  JointMotionValidator(ob::SpaceInformation* si, SegmentChecker& checker, int dof)
      : ob::MotionValidator(si), checker_(checker), dof_(dof) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool valid = checker_.segmentValid(toVector(s1, dof_), toVector(s2, dof_));
    (valid ? valid_ : invalid_)++;
    return valid;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    double fraction = 0.0;
    const bool valid = checker_.segmentValid(toVector(s1, dof_), toVector(s2, dof_), 0.0, &fraction);
    if (!valid) {
      last_valid.second = fraction;
      if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, fraction, last_valid.first);
    }
    (valid ? valid_ : invalid_)++;
    return valid;
  }

private:
  SegmentChecker& checker_;
  int dof_;
};

/// Uniform, near and Gaussian sampling within the bounds, drawn from a seeded RandomStream.
class SeededSampler : public ob::StateSampler {
public:
  SeededSampler(const ob::StateSpace* space, RandomStream random)
      : ob::StateSampler(space), random_(std::move(random)),
        bounds_(space->as<ob::RealVectorStateSpace>()->getBounds()) {}

  void sampleUniform(ob::State* state) override {
    double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_.low.size(); ++i) values[i] = random_.uniform(bounds_.low[i], bounds_.high[i]);
  }

  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* centre = near->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_.low.size(); ++i) {
      const double lo = std::max(bounds_.low[i], centre[i] - distance);
      const double hi = std::min(bounds_.high[i], centre[i] + distance);
      values[i] = lo < hi ? random_.uniform(lo, hi) : std::clamp(centre[i], bounds_.low[i], bounds_.high[i]);
    }
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* centre = mean->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_.low.size(); ++i)
      values[i] = std::clamp(centre[i] + std_dev * random_.normal(), bounds_.low[i], bounds_.high[i]);
  }

private:
  RandomStream random_;
  ob::RealVectorBounds bounds_;
};

/// A body either world knows: a robot link or an object.
bool knownBody(PlannerContext& context, const std::string& name) {
  return context.model().robot().findLink(name) >= 0 || context.world().hasObject(name) ||
         context.validation().hasObject(name);
}

/// The first arm joint (by name) of q outside the model's limits, or "" when within.
std::string jointOutsideLimits(const KinematicModel& model, const Eigen::VectorXd& q) {
  for (int i = 0; i < model.dof(); ++i) {
    if (model.isContinuous(i)) continue;
    if (q[i] < model.lowerLimits()[i] - kLimitTolerance || q[i] > model.upperLimits()[i] + kLimitTolerance)
      return model.jointNames()[static_cast<std::size_t>(i)];
  }
  return {};
}

/// Joint limits as state-space bounds: continuous joints span [-pi, pi]; both widened to hold the
/// start and goal (a start slightly outside its limits may still move back in).
ob::RealVectorBounds planningBounds(const KinematicModel& model, const Eigen::VectorXd& start,
                                    const Eigen::VectorXd& goal) {
  ob::RealVectorBounds bounds(static_cast<unsigned>(model.dof()));
  for (int i = 0; i < model.dof(); ++i) {
    double lo = model.isContinuous(i) ? -kPi : model.lowerLimits()[i];
    double hi = model.isContinuous(i) ? kPi : model.upperLimits()[i];
    lo = std::min({lo, start[i], goal[i]});
    hi = std::max({hi, start[i], goal[i]});
    if (hi - lo < 1e-9) hi = lo + 1e-9;  // OMPL refuses empty intervals
    bounds.setLow(static_cast<unsigned>(i), lo);
    bounds.setHigh(static_cast<unsigned>(i), hi);
  }
  return bounds;
}

double polylineLength(const std::vector<Eigen::VectorXd>& path) {
  double length = 0.0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) length += (path[k + 1] - path[k]).norm();
  return length;
}

/// Greedy vertex reduction: from each kept vertex, jump to the farthest later vertex reachable in a
/// straight valid segment keeping `clearance` (tried farthest first); the path's own segments stay
/// where no jump is possible. Deterministic, unlike OMPL's PathSimplifier::reduceVertices, which
/// draws its pairs at random.
std::vector<Eigen::VectorXd> reduceVertices(const std::vector<Eigen::VectorXd>& path, SegmentChecker& checker,
                                            const StopCondition& stop, double clearance) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::VectorXd> reduced{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && (stop() || !checker.segmentValid(path[i], path[j], clearance))) --j;
    reduced.push_back(path[j]);
    i = j;
  }
  return reduced;
}

/// The point at arc length s along the path and the index of the segment holding it.
std::pair<Eigen::VectorXd, std::size_t> pointAt(const std::vector<Eigen::VectorXd>& path,
                                                const std::vector<double>& cumulative, double s) {
  const auto upper = std::upper_bound(cumulative.begin(), cumulative.end(), s);
  std::size_t k = upper == cumulative.begin() ? 0 : static_cast<std::size_t>(upper - cumulative.begin()) - 1;
  k = std::min(k, path.size() - 2);
  const double span = cumulative[k + 1] - cumulative[k];
  const double fraction = span > 0.0 ? std::clamp((s - cumulative[k]) / span, 0.0, 1.0) : 0.0;
  return {path[k] + fraction * (path[k + 1] - path[k]), k};
}

/// Random shortcuts (the scheme of OMPL's shortcutPath, drawn from a seeded stream): two points at
/// uniform arc lengths on different segments are joined straight when that segment is valid and
/// keeps `clearance`. The pieces of the old segments up to and from the two points are checked as
/// well: their states are not the states checked along the whole segments.
std::vector<Eigen::VectorXd> shortcut(std::vector<Eigen::VectorXd> path, SegmentChecker& checker,
                                      const StopCondition& stop, int attempts, double clearance,
                                      RandomStream& random) {
  for (int attempt = 0; attempt < attempts && path.size() > 2 && !stop(); ++attempt) {
    std::vector<double> cumulative{0.0};
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      cumulative.push_back(cumulative.back() + (path[k + 1] - path[k]).norm());
    const double total = cumulative.back();
    if (total <= kSameConfiguration) break;
    double s1 = random.uniform(0.0, total), s2 = random.uniform(0.0, total);
    if (s1 > s2) std::swap(s1, s2);
    const auto [a, ia] = pointAt(path, cumulative, s1);
    const auto [b, ib] = pointAt(path, cumulative, s2);
    if (ia == ib) continue;  // on one straight segment already
    const bool head = (a - path[ia]).norm() > kSameConfiguration;     // a is not the vertex ia itself
    const bool tail = (path[ib + 1] - b).norm() > kSameConfiguration; // b is not the vertex ib + 1 itself
    if ((head && !checker.segmentValid(path[ia], a)) || (tail && !checker.segmentValid(b, path[ib + 1])) ||
        !checker.segmentValid(a, b, clearance) || stop())
      continue;
    std::vector<Eigen::VectorXd> shorter(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(ia) + 1);
    if (head) shorter.push_back(a);
    if (tail) shorter.push_back(b);
    shorter.insert(shorter.end(), path.begin() + static_cast<std::ptrdiff_t>(ib) + 1, path.end());
    path = std::move(shorter);
  }
  return path;
}

/// Runs RRTConnect from the request's start to its goal (seed 001 §7.3: "a sampling based planning
/// approach like RRT") over the arm joints, sampled from the request's seed; the raw path with the
/// exact start and goal at its ends, or empty when no path was found before `stop`.
std::vector<Eigen::VectorXd> searchPath(const KinematicModel& model, SegmentChecker& checker,
                                        const Eigen::VectorXd& start_joints, const JointPathRequest& request,
                                        const StopCondition& stop, const RandomStream& seeds,
                                        StackStatistics& statistics) {
  quietOmpl();
  const int dof = model.dof();
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  space->setBounds(planningBounds(model, start_joints, request.goal));
  space->setStateSamplerAllocator([stream = seeds.child(kSamplerStream), count = std::uint64_t{0}](
                                      const ob::StateSpace* s) mutable -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, stream.child(count++));
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&checker, dof](const ob::State* state) { return checker.stateValid(toVector(state, dof)); });
  si->setMotionValidator(std::make_shared<JointMotionValidator>(si.get(), checker, dof));
  si->setup();

  ob::ScopedState<> start(space), goal(space);
  copyInto(start_joints, start.get());
  copyInto(request.goal, goal.get());
  auto problem = std::make_shared<ob::ProblemDefinition>(si);
  problem->setStartAndGoalStates(start, goal);

  auto planner = std::make_shared<og::RRTConnect>(si);
  if (request.parameters.range > 0.0) planner->setRange(request.parameters.range);
  planner->setProblemDefinition(problem);
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();

  const Stopwatch planning;
  const ob::PlannerStatus solved = planner->solve(ob::PlannerTerminationCondition([&stop] { return stop(); }));
  statistics.optimizer_seconds = planning.seconds();
  statistics.optimizer_stop = solved.asString();
  std::vector<Eigen::VectorXd> path;
  if (solved != ob::PlannerStatus::EXACT_SOLUTION || !problem->hasExactSolution()) return path;
  for (const ob::State* state : problem->getSolutionPath()->as<og::PathGeometric>()->getStates())
    path.push_back(toVector(state, dof));
  path.front() = start_joints;
  path.back() = request.goal;
  return path;
}

double secondsUntil(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(t - std::chrono::steady_clock::now()).count();
}

}  // namespace

JointTrajectory timeJointPath(const KinematicModel& model, const std::vector<Eigen::VectorXd>& waypoints,
                              const OmplParameters& parameters) {
  require(!waypoints.empty(), "waypoints", "is empty");
  for (std::size_t k = 0; k < waypoints.size(); ++k)
    model.requireConfiguration(waypoints[k], ("waypoints[" + std::to_string(k) + "]").c_str());
  require(std::isfinite(parameters.joint_speed) && parameters.joint_speed > 0.0, "parameters.joint_speed",
          "must be finite and > 0");
  require(parameters.speed_scale > 0.0 && parameters.speed_scale <= 1.0, "parameters.speed_scale",
          "must lie in (0, 1]");
  require(std::isfinite(parameters.joint_acceleration) && parameters.joint_acceleration > 0.0,
          "parameters.joint_acceleration", "must be finite and > 0");

  const Eigen::VectorXd speed = planners_detail::timedJointSpeeds(model, parameters.joint_speed, parameters.speed_scale);

  JointTrajectory trajectory;
  trajectory.times.push_back(0.0);
  trajectory.positions.push_back(waypoints.front());
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    const double dt = ((waypoints[k] - trajectory.positions.back()).cwiseAbs().array() / speed.array()).maxCoeff();
    if (!(trajectory.times.back() + dt > trajectory.times.back())) continue;  // a repeated waypoint
    trajectory.times.push_back(trajectory.times.back() + dt);
    trajectory.positions.push_back(waypoints[k]);
  }
  // Then ramps and slowed corners within joint_acceleration (pieces of at most kRampStep, so the
  // speed can rise and fall inside a long segment).
  return limitAccelerations(trajectory, Eigen::VectorXd::Constant(model.dof(), parameters.joint_acceleration), kRampStep);
}

JointPathPlan JointPathPlanner::doSolve(const JointPathRequest& request, const Termination& termination) {
  PlannerContext& context = this->context();
  const Stopwatch clock;
  const auto started = std::chrono::steady_clock::now();
  const KinematicModel& model = context.model();
  model.requireConfiguration(request.goal, "request.goal");
  require(std::isfinite(request.gripper_opening) && request.gripper_opening >= 0.0, "request.gripper_opening",
          "must be finite and >= 0");
  const OmplParameters& parameters = request.parameters;
  requireOmplParameters(parameters, !termination.deadline.has_value(), "request.parameters.");
  context.setSituation(request.situation, "request.situation");
  const Eigen::VectorXd& start = request.situation.joints;
  for (const auto& [a, b] : request.allowed_contacts)
    for (const std::string* body : {&a, &b})
      require(knownBody(context, *body), "request.allowed_contacts",
              "names '" + *body + "', neither a robot link nor an object of the situation");

  const double opening = request.gripper_opening;
  const StopCondition stop =
      stopAt(termination.deadline.value_or(started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(parameters.time_limit))),
             termination.cancel);
  const planners_detail::AllowedContactsGuard allowed(context, request.allowed_contacts);
  // A clearance around the containers where both ends allow one, else true sizes.
  require(std::isfinite(request.container_clearance) && request.container_clearance >= 0.0,
          "request.container_clearance", "must be finite and >= 0");
  const ContainerPaddingScope padding(context, request.container_clearance);
  if (request.container_clearance > 0.0 &&
      !(context.stateValid(start, opening) && context.stateValid(request.goal, opening)))
    context.setContainerPadding(0.0);
  SegmentChecker checker(context, parameters, opening);
  if (request.max_source_tilt) {
    require(std::isfinite(*request.max_source_tilt) && *request.max_source_tilt >= 0.0, "request.max_source_tilt",
            "must be a non-negative angle [rad]");
    checker.setMaxSourceTilt(request.max_source_tilt);
  }

  JointPathPlan result;
  PlanReport& report = result.report;
  const auto finish = [&](PlanStatus status, std::string message) {
    result.status = status;
    report.message = std::move(message);
    report.statistics.evaluations = checker.statesChecked();
    report.statistics.valid_evaluations = checker.statesValid();
    report.statistics.seconds = clock.seconds();
    return result;
  };

  // The two ends, named the way MoveIt reports them (START_STATE_IN_COLLISION, GOAL_IN_COLLISION).
  // A state the tilt bound refuses is not a collision: say which it is.
  const auto tilted = [&](const Eigen::VectorXd& q) {
    return request.max_source_tilt && context.sourceTilt(context.toolPose(q)) > *request.max_source_tilt;
  };
  if (tilted(start))
    return finish(PlanStatus::InvalidRequest, "the start tilts the held source beyond max_source_tilt");
  if (!checker.stateValid(start))
    return finish(PlanStatus::StartInCollision,
                  "start state in collision (" + planners_detail::collidingPair(context, start, opening) + ")");
  if (const std::string joint = jointOutsideLimits(model, request.goal); !joint.empty())
    return finish(PlanStatus::Infeasible, "goal outside joint limits (" + joint + ")");
  if (tilted(request.goal)) return finish(PlanStatus::Infeasible, "the goal tilts the held source beyond max_source_tilt");
  if (!checker.stateValid(request.goal))
    return finish(PlanStatus::Infeasible,
                  "goal in collision (" + planners_detail::collidingPair(context, request.goal, opening) + ")");

  const RandomStream seeds(request.seed);
  std::vector<Eigen::VectorXd> path{start};  // start == goal: nothing to plan
  if ((request.goal - start).norm() > kSameConfiguration) {
    checker.setStop(&stop);
    path = searchPath(model, checker, start, request, stop, seeds, report.statistics);
    if (path.empty()) {
      if (stop.cancelled()) return finish(PlanStatus::Cancelled, "cancelled before a path was found");
      if (stop.expired()) return finish(PlanStatus::TimedOut, "deadline passed before a path was found");
      return finish(PlanStatus::Infeasible, "RRTConnect ended with " + report.statistics.optimizer_stop);
    }
  }
  const std::size_t found_waypoints = path.size();

  // Simplification within its share of the remaining time; the attempt budget normally binds first.
  const Stopwatch simplifying;
  const double remaining = std::max(0.0, secondsUntil(*stop.deadline));
  const StopCondition simplify_stop =
      stopAt(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                    std::chrono::duration<double>(parameters.simplify_fraction * remaining)),
             termination.cancel);
  checker.setStop(&simplify_stop);
  RandomStream shortcut_random = seeds.child(kShortcutStream);
  const double clearance = parameters.shortcut_clearance;
  path = reduceVertices(path, checker, simplify_stop, clearance);
  path = shortcut(std::move(path), checker, simplify_stop, parameters.shortcut_attempts, clearance, shortcut_random);
  path = reduceVertices(path, checker, simplify_stop, clearance);
  checker.setStop(nullptr);
  report.statistics.polish_seconds = simplifying.seconds();

  result.trajectory = timeJointPath(model, path, parameters);
  result.joint_length = polylineLength(result.trajectory.positions);

  // Every returned path is re-checked densely in the independent validation world.
  const Stopwatch validating;
  const TrajectoryCheck check = context.validateTrajectory(result.trajectory, opening);
  report.validation_seconds = validating.seconds();
  if (!check.valid) {
    report.validation_body_a = check.body_a;
    report.validation_body_b = check.body_b;
    return finish(PlanStatus::ValidationFailed, "validation world found " + check.body_a + " - " + check.body_b +
                                                       " at t = " + std::to_string(check.first_invalid_time) + " s (depth " +
                                                       std::to_string(check.penetration_depth) + " m)");
  }
  return finish(PlanStatus::Success, "path found: " + std::to_string(result.trajectory.size()) + " waypoints (" +
                                            std::to_string(found_waypoints) + " before simplification), " +
                                            std::to_string(result.joint_length) + " rad, " +
                                            std::to_string(result.trajectory.duration()) + " s");
}

}  // namespace decant
