#pragma once
// Inverse kinematics for a 6-D tool pose: a damped-least-squares Newton iteration with random
// restarts beside NLopt SLSQP (joint limits as bounds, analytic gradient from the Jacobian),
// interleaved within a time and iteration budget, in the spirit of TRAC-IK (REFERENCE §6).

#include "decant/kinematics/kinematic_data.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

namespace decant {

/// Why an IK query ended.
enum class IkStatus {
  Solved,          ///< Within tolerance and joint limits.
  Unreachable,     ///< The target lies outside the chain's workspace bound.
  JointLimits,     ///< Reachable if joint limits were ignored, not within them.
  BudgetExhausted, ///< No solution within the time or iteration budget.
};

/// Name of a status ("solved", "unreachable", ...).
const char* toString(IkStatus status);

/// Which solution to return.
enum class IkMode {
  Speed,    ///< The first solution found.
  Distance, ///< Keep searching for the whole budget; return the solution closest to the seed.
};

/// An IK query.
struct IkRequest {
  Pose target = Pose::Identity();   ///< Tip pose in the base frame.
  Eigen::VectorXd seed;             ///< Start configuration (dof values); empty means mid-limits.
  double position_tolerance = 1e-5; ///< [m], norm of the position error.
  double rotation_tolerance = 1e-5; ///< [rad], norm of the rotation-vector error.
  /// Time budget [s], in CPU time of the solving thread (CLOCK_THREAD_CPUTIME_ID), so a thread
  /// descheduled on a busy machine loses no budget; wall time is only read while below it.
  double timeout = 0.005;
  int max_attempts = 200;           ///< Budget in local solves (restarts included); bounds the work deterministically.
  std::uint64_t random_seed = 0;    ///< Seed of the restart stream.
  IkMode mode = IkMode::Speed;
  /// After a failed search, spend up to two short limit-free runs telling JointLimits from
  /// BudgetExhausted. Planners that only need "solved or not" switch this off to fail fast.
  bool classify_failure = true;
};

/// The answer to an IK query.
struct IkResult {
  IkStatus status = IkStatus::BudgetExhausted;
  Eigen::VectorXd q;                ///< Solution (or best attempt) in variable order.
  double position_error = 0.0;      ///< [m] of q.
  double rotation_error = 0.0;      ///< [rad] of q.
  int attempts = 0;                 ///< Local solves started.
  int iterations = 0;               ///< Total iterations over all attempts.
  double seconds = 0.0;             ///< Wall time spent.
  double cpu_seconds = 0.0;         ///< CPU time of the solving thread spent (what the timeout bounds).
  /// True when status is Solved.
  bool ok() const { return status == IkStatus::Solved; }
};

/// An IK solver bound to one model; holds its own workspace and NLopt state, so use one per thread.
class IkSolver {
public:
  /// A solver for `model`, which must outlive it.
  explicit IkSolver(const KinematicModel& model);
  ~IkSolver();
  IkSolver(const IkSolver&) = delete;
  IkSolver& operator=(const IkSolver&) = delete;

  /// Solves the request; throws InvalidArgument for a non-finite target or a seed of the wrong size.
  IkResult solve(const IkRequest& request);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// IK settings of code that solves many poses inside a search (the planners' evaluations, the
/// simulator's pouring control): the attempt budget binds before the time budget, so that answers
/// depend on the seed only, not on machine load.
struct IkSettings {
  double position_tolerance = 1e-4; ///< [m].
  double rotation_tolerance = 1e-3; ///< [rad].
  int max_attempts = 3;             ///< Local solves per query: Newton and SLSQP from the seed, one restart.
  double timeout = 1.0;             ///< Safety net only [s]; far above what max_attempts needs, so that a
                                    ///< thread descheduled on a loaded machine still gets the same answer.
};

/// The request for the tool at `tool_in_world` of a robot whose base stands at `base_pose`, from
/// `seed`, with `settings` and failures left unclassified (solved or not is all such code needs).
IkRequest worldIkRequest(const Pose& base_pose, const Pose& tool_in_world, const Eigen::VectorXd& seed,
                         std::uint64_t random_seed, const IkSettings& settings);

}  // namespace decant
