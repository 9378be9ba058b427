// Inverse kinematics in the spirit of TRAC-IK (REFERENCE §6): a damped-least-squares Newton
// iteration (Levenberg-Marquardt damping, joint limits by clamping) from the seed, then, while it
// stalls, NLopt SLSQP attempts (joint limits as bounds, analytic gradient -J^T e) interleaved
// with Newton runs from random restarts, all within one time and attempt budget; the time budget
// is thread CPU time, so load on the machine does not change how much search a query gets. TRAC-IK runs
// its two solvers concurrently; here they take turns on one thread, which keeps every answer a
// deterministic function of the request when the attempt budget binds.

#include "decant/kinematics/inverse_kinematics.hpp"

#include "decant/core/error.hpp"
#include "decant/core/logging.hpp"
#include "decant/core/random.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"

#include <nlopt.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace decant {

namespace {

using Clock = std::chrono::steady_clock;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Weight of the rotation error [m/rad] against the position error in the Newton step and the
/// SLSQP objective; 1 is TRAC-IK's (and KDL's) unweighted twist.
constexpr double kRotationWeight = 1.0;

// Levenberg-Marquardt damping of the Newton step dq = J^T (J J^T + lambda I)^-1 e: lambda shrinks
// after a step that lowers the error and grows after one that does not (Nocedal & Wright §10.3).
constexpr double kInitialDamping = 1e-3;   ///< [m^2] lambda at the start of every run.
constexpr double kMinDamping = 1e-12;      ///< Floor, keeps J J^T + lambda I positive definite.
constexpr double kMaxDamping = 1e3;        ///< Beyond this the run has stalled.
constexpr double kDampingDecrease = 0.3;   ///< lambda factor after an accepted step.
constexpr double kDampingIncrease = 8.0;   ///< lambda factor after a rejected step.
constexpr double kMaxStepNorm = 1.0;       ///< [rad or m] largest joint change per iteration (inf-norm).
/// A run whose accepted steps lower the cost by less than this fraction ...
constexpr double kStallReduction = 1e-2;
/// ... this many times in a row has stalled in a local minimum (or on a joint limit).
constexpr int kStallSteps = 4;
/// Newton iterations per local solve. A converging run needs 5-30; on the shipped robots 50 spends
/// less in total than 30 or 100 (measured over 5,000 TRAC-IK protocol targets each).
constexpr int kNewtonIterations = 50;

/// SLSQP objective evaluations per local solve.
constexpr int kSlsqpEvaluations = 100;
/// SLSQP relative step tolerance: below it the local solve has converged (or stalled).
constexpr double kSlsqpXtolRel = 1e-12;
/// The finite value reported to NLopt in place of a NaN or infinite objective (REFERENCE §6:
/// SLSQP passes NaN straight through).
constexpr double kInvalidObjective = 1e10;

/// Newton iterations of the limit-free run that tells JointLimits from BudgetExhausted.
constexpr int kLimitFreeIterations = 100;
/// Relative slack of the reach bound, so targets exactly at full stretch are not refused.
constexpr double kReachSlack = 1e-9;

/// 0.5 |[e_p; w e_r]|^2: the cost every local solver minimises.
double cost(const Vec6& e) {
  return 0.5 * (e.head<3>().squaredNorm() + kRotationWeight * kRotationWeight * e.tail<3>().squaredNorm());
}

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::Solved: return "solved";
    case IkStatus::Unreachable: return "unreachable";
    case IkStatus::JointLimits: return "joint_limits";
    case IkStatus::BudgetExhausted: return "budget_exhausted";
  }
  return "unknown";
}

struct IkSolver::Impl {
  explicit Impl(const KinematicModel& kinematic_model);

  IkResult solve(const IkRequest& request);

  // --- helpers over the per-query state below ---
  /// Tip pose (and Jacobian when `jacobian`) at q; error e = poseError(tip, target); returns cost(e).
  double measure(const Eigen::VectorXd& q, Vec6& e, bool jacobian);
  /// True when e is within the request's position and rotation tolerances.
  bool withinTolerance(const Vec6& e) const {
    return e.head<3>().norm() <= request->position_tolerance && e.tail<3>().norm() <= request->rotation_tolerance;
  }
  /// True once the thread has used the request's timeout in CPU time. The thread's CPU time never
  /// exceeds the wall time since the start, so the cheap steady clock answers "no" until the wall
  /// deadline passes; only then is the CPU clock (a system call) read.
  bool outOfTime() const {
    if (Clock::now() < deadline) return false;
    return threadCpuSeconds() >= cpu_deadline;
  }
  /// Clamps q into the joint limits (continuous joints are left alone).
  void clampToLimits(Eigen::VectorXd& q) const {
    q = q.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
  }
  /// Remembers q as the best attempt when its cost is the lowest so far.
  void recordAttempt(const Eigen::VectorXd& q, double c) {
    if (c < best_cost) {
      best_cost = c;
      best_q = q;
    }
  }
  /// Moves continuous joints of q into (seed - pi, seed + pi].
  void wrapNearSeed(Eigen::VectorXd& q) const;
  /// Joint-space distance to the seed, continuous joints wrapped.
  double distanceToSeed(const Eigen::VectorXd& q) const;

  /// A damped-least-squares Newton run from `start`; true with `q` holding a solution when it converges.
  bool newton(const Eigen::VectorXd& start, bool clamp, int max_iterations, bool timed);
  /// An SLSQP run from `start`; true with `q` holding a solution when it converges.
  bool slsqp(const Eigen::VectorXd& start);
  /// NLopt callback: cost and gradient at x.
  static double objective(unsigned n, const double* x, double* gradient, void* data);

  const KinematicModel& model;
  const int dof;
  KinematicData data;
  nlopt::opt optimizer;
  Vec3 first_joint = Vec3::Zero();  ///< Origin of the first movable chain joint (base frame, constant).
  double reach = kInfinity;         ///< Upper bound of |tip - first_joint| over all configurations.

  // Per-query state, sized once so the Newton iteration allocates nothing.
  const IkRequest* request = nullptr;
  Pose target = Pose::Identity();
  Clock::time_point deadline;  ///< Wall-clock start + timeout: no earlier can the CPU budget run out.
  double cpu_deadline = 0.0;   ///< Thread CPU time at which the budget runs out [s].
  Eigen::VectorXd seed, q, trial, step, best_q, solution, closest, x_buffer;
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian;  ///< Weighted Jacobian at the accepted iterate.
  std::vector<double> x, lower, upper;
  double best_cost = kInfinity;
  int iterations = 0;
  // SLSQP bookkeeping, written by the objective.
  bool slsqp_solved = false;
  double slsqp_best_cost = kInfinity;
  std::exception_ptr objective_error;
};

IkSolver::Impl::Impl(const KinematicModel& kinematic_model)
    : model(kinematic_model),
      dof(kinematic_model.dof()),
      data(kinematic_model),
      optimizer(nlopt::LD_SLSQP, static_cast<unsigned>(std::max(kinematic_model.dof(), 1))),
      seed(dof), q(dof), trial(dof), step(dof), best_q(dof), solution(dof), closest(dof), x_buffer(dof),
      jacobian(6, dof),
      x(static_cast<std::size_t>(dof)), lower(static_cast<std::size_t>(dof)), upper(static_cast<std::size_t>(dof)) {
  optimizer.set_min_objective(&Impl::objective, this);
  optimizer.set_maxeval(kSlsqpEvaluations);
  optimizer.set_xtol_rel(kSlsqpXtolRel);

  // Workspace bound for the Unreachable status: everything before the first movable chain joint
  // is rigid, so that joint's origin is fixed in the base frame, and the tip lies at most the sum
  // of the offsets after it (plus the prismatic strokes) away from it.
  const std::vector<int>& chain = model.chainSteps();
  std::size_t first = chain.size();
  for (std::size_t i = 0; i < chain.size(); ++i)
    if (model.steps()[static_cast<std::size_t>(chain[i])].type != JointType::Fixed) {
      first = i;
      break;
    }
  if (first == chain.size()) return;  // no movable joint: the tip never moves
  tipPose(model, data, model.midConfiguration());
  first_joint = data.chain_frames[first].translation();
  reach = 0.0;
  for (std::size_t i = first; i < chain.size(); ++i) {
    const KinematicStep& s = model.steps()[static_cast<std::size_t>(chain[i])];
    if (i > first) reach += s.origin.translation().norm();
    if (s.type != JointType::Prismatic) continue;
    if (s.source != JointSource::Arm) {
      reach = kInfinity;  // a mimic or held slide: no cheap bound
      return;
    }
    reach += std::max(std::abs(model.lowerLimits()[s.index]), std::abs(model.upperLimits()[s.index]));
  }
}

double IkSolver::Impl::measure(const Eigen::VectorXd& at, Vec6& e, bool with_jacobian) {
  if (with_jacobian)
    tipJacobian(model, data, at);
  else
    tipPose(model, data, at);
  e = poseError(data.tip_pose, target);
  return cost(e);
}

void IkSolver::Impl::wrapNearSeed(Eigen::VectorXd& values) const {
  for (int i = 0; i < dof; ++i)
    if (model.isContinuous(i)) {
      // std::remainder gives [-pi, pi]; fold -pi onto +pi to land in (seed - pi, seed + pi].
      double delta = std::remainder(values[i] - seed[i], kTwoPi);
      if (delta <= -kPi) delta += kTwoPi;
      values[i] = seed[i] + delta;
    }
}

double IkSolver::Impl::distanceToSeed(const Eigen::VectorXd& values) const {
  double sum = 0.0;
  for (int i = 0; i < dof; ++i) {
    double delta = values[i] - seed[i];
    if (model.isContinuous(i)) delta = std::remainder(delta, kTwoPi);
    sum += delta * delta;
  }
  return std::sqrt(sum);
}

bool IkSolver::Impl::newton(const Eigen::VectorXd& start, bool clamp, int max_iterations, bool timed) {
  q = start;
  if (clamp) clampToLimits(q);
  Vec6 e;
  double current = measure(q, e, true);
  if (clamp) recordAttempt(q, current);
  if (withinTolerance(e)) return true;
  jacobian = data.jacobian;
  jacobian.bottomRows<3>() *= kRotationWeight;
  Vec6 weighted = e;
  weighted.tail<3>() *= kRotationWeight;

  double damping = kInitialDamping;
  int slow_steps = 0;
  Vec6 trial_error;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    if (timed && outOfTime()) break;
    ++iterations;
    Mat6 normal = jacobian * jacobian.transpose();
    normal.diagonal().array() += damping;
    const Vec6 y = normal.ldlt().solve(weighted);
    step.noalias() = jacobian.transpose() * y;
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > kMaxStepNorm) step *= kMaxStepNorm / largest;
    trial = q + step;
    if (clamp) clampToLimits(trial);
    const double next = measure(trial, trial_error, true);
    if (std::isfinite(next) && next < current) {
      slow_steps = (current - next) < kStallReduction * current ? slow_steps + 1 : 0;
      q = trial;
      e = trial_error;
      current = next;
      if (clamp) recordAttempt(q, current);
      if (withinTolerance(e)) return true;
      if (slow_steps >= kStallSteps) break;
      jacobian = data.jacobian;
      jacobian.bottomRows<3>() *= kRotationWeight;
      weighted = e;
      weighted.tail<3>() *= kRotationWeight;
      damping = std::max(damping * kDampingDecrease, kMinDamping);
    } else {
      damping *= kDampingIncrease;
      if (damping > kMaxDamping) break;
    }
  }
  return false;
}

double IkSolver::Impl::objective(unsigned n, const double* x, double* gradient, void* opaque) {
  auto& self = *static_cast<Impl*>(opaque);
  try {
    self.x_buffer = Eigen::Map<const Eigen::VectorXd>(x, static_cast<Eigen::Index>(n));
    Vec6 e;
    const double c = self.measure(self.x_buffer, e, gradient != nullptr);
    ++self.iterations;
    if (!std::isfinite(c)) {
      if (gradient != nullptr) std::fill(gradient, gradient + n, 0.0);
      return kInvalidObjective;
    }
    if (gradient != nullptr) {
      // d/dq 0.5 |e|^2 with e = target - f(q): -J^T e, exact for position, first order for rotation.
      Vec6 weighted = e;
      weighted.tail<3>() *= kRotationWeight * kRotationWeight;
      Eigen::Map<Eigen::VectorXd>(gradient, static_cast<Eigen::Index>(n)).noalias() =
          -(self.data.jacobian.transpose() * weighted);
    }
    self.recordAttempt(self.x_buffer, c);
    if (c < self.slsqp_best_cost) {
      self.slsqp_best_cost = c;
      self.q = self.x_buffer;
    }
    if (self.withinTolerance(e)) {
      self.slsqp_solved = true;
      self.q = self.x_buffer;
      self.optimizer.force_stop();
    } else if (self.outOfTime()) {
      self.optimizer.force_stop();
    }
    return c;
  } catch (...) {
    // NLopt would rethrow a bare "nlopt failure"; keep the real exception for solve() to rethrow.
    self.objective_error = std::current_exception();
    self.optimizer.force_stop();
    return kInvalidObjective;
  }
}

bool IkSolver::Impl::slsqp(const Eigen::VectorXd& start) {
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // Continuous joints get a window of one turn either way around the start (TRAC-IK does the same).
    lower[k] = model.isContinuous(i) ? start[i] - kTwoPi : model.lowerLimits()[i];
    upper[k] = model.isContinuous(i) ? start[i] + kTwoPi : model.upperLimits()[i];
    x[k] = std::clamp(start[i], lower[k], upper[k]);
  }
  optimizer.set_lower_bounds(lower);
  optimizer.set_upper_bounds(upper);
  slsqp_solved = false;
  slsqp_best_cost = kInfinity;
  objective_error = nullptr;
  double value = 0.0;
  try {
    optimizer.optimize(x, value);
  } catch (const nlopt::forced_stop&) {
    // Solved, out of time, or the objective failed (rethrown below); the best point is kept in q.
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as floating point allows; the best point is kept in q.
  } catch (const std::invalid_argument& error) {
    throw Error(std::string("IkSolver: NLopt SLSQP refused its arguments: ") + error.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::runtime_error& error) {
    // NLOPT_FAILURE (e.g. a singular least-squares subproblem) ends this local solve only.
    log(LogLevel::Debug, std::string("IkSolver: SLSQP attempt failed: ") + error.what());
  }
  if (objective_error) std::rethrow_exception(objective_error);
  return slsqp_solved;
}

IkResult IkSolver::Impl::solve(const IkRequest& req) {
  const Clock::time_point started = Clock::now();
  const double cpu_started = threadCpuSeconds();
  requireValidPose(req.target, "request.target");
  if (req.seed.size() != 0) model.requireConfiguration(req.seed, "request.seed");
  require(req.position_tolerance > 0.0, "request.position_tolerance", "must be positive");
  require(req.rotation_tolerance > 0.0, "request.rotation_tolerance", "must be positive");
  require(req.timeout >= 0.0 && !std::isnan(req.timeout), "request.timeout", "must be >= 0");
  require(req.max_attempts >= 1, "request.max_attempts", "must be at least 1");

  request = &req;
  target = req.target;
  deadline = started + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(std::min(req.timeout, 1e9)));
  cpu_deadline = cpu_started + std::min(req.timeout, 1e9);
  seed = req.seed.size() != 0 ? req.seed : model.midConfiguration();
  best_cost = kInfinity;
  best_q = seed;
  clampToLimits(best_q);
  iterations = 0;

  IkResult result;
  auto finish = [&](IkStatus status, const Eigen::VectorXd& answer) {
    result.status = status;
    result.q = answer;
    wrapNearSeed(result.q);
    Vec6 e;
    measure(result.q, e, false);
    result.position_error = e.head<3>().norm();
    result.rotation_error = e.tail<3>().norm();
    result.iterations = iterations;
    result.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    result.cpu_seconds = threadCpuSeconds() - cpu_started;
    request = nullptr;
    return result;
  };

  if ((target.translation() - first_joint).norm() > reach * (1.0 + kReachSlack) + req.position_tolerance)
    return finish(IkStatus::Unreachable, best_q);
  if (dof == 0) {
    Vec6 e;
    measure(seed, e, false);
    return finish(withinTolerance(e) ? IkStatus::Solved : IkStatus::Unreachable, seed);
  }

  // The schedule: Newton from the seed, SLSQP from the seed, then alternating Newton and SLSQP
  // runs from random restarts drawn from the request's stream.
  std::optional<RandomStream> random;  // seeded on the first restart only: most queries need none
  bool found = false;
  double found_distance = kInfinity;
  Eigen::VectorXd start = seed;
  for (int attempt = 0; attempt < req.max_attempts; ++attempt) {
    if (attempt > 0 && outOfTime()) break;
    if (attempt >= 2) {
      if (!random) random.emplace(req.random_seed);
      start = model.randomConfiguration(*random);
    }
    ++result.attempts;
    const bool converged = attempt % 2 == 0 ? newton(start, true, kNewtonIterations, true) : slsqp(start);
    if (!converged) continue;
    solution.swap(q);  // q is scratch of the local solvers; keep the answer apart
    wrapNearSeed(solution);
    const double distance = distanceToSeed(solution);
    if (!found || distance < found_distance) {
      found = true;
      found_distance = distance;
      closest = solution;
    }
    if (req.mode == IkMode::Speed) break;
  }
  if (found) return finish(IkStatus::Solved, closest);
  if (!req.classify_failure) return finish(IkStatus::BudgetExhausted, best_q);

  // Tell "blocked by the joint limits" from "not found in time": a short Newton run that ignores
  // the limits, from the seed and from the best attempt. Should it end inside the limits after
  // all, it is a genuine solution the budget was too short for, and is returned as such.
  const Eigen::VectorXd best_attempt = best_q;
  const int search_iterations = iterations;
  const bool free_solution = newton(seed, false, kLimitFreeIterations, false) ||
                             newton(best_attempt, false, kLimitFreeIterations, false);
  iterations = search_iterations;
  if (free_solution && model.withinLimits(q)) return finish(IkStatus::Solved, q);
  return finish(free_solution ? IkStatus::JointLimits : IkStatus::BudgetExhausted, best_attempt);
}

IkSolver::IkSolver(const KinematicModel& model) : impl_(std::make_unique<Impl>(model)) {}

IkSolver::~IkSolver() = default;

IkResult IkSolver::solve(const IkRequest& request) { return impl_->solve(request); }

IkRequest worldIkRequest(const Pose& base_pose, const Pose& tool_in_world, const Eigen::VectorXd& seed,
                         std::uint64_t random_seed, const IkSettings& settings) {
  IkRequest request;
  request.target = base_pose.inverse(Eigen::Isometry) * tool_in_world;
  request.seed = seed;
  request.position_tolerance = settings.position_tolerance;
  request.rotation_tolerance = settings.rotation_tolerance;
  request.max_attempts = settings.max_attempts;
  request.timeout = settings.timeout;
  request.random_seed = random_seed;
  request.classify_failure = false;
  return request;
}

}  // namespace decant
