#pragma once
// A planning problem as the optimizer stack sees it (DESIGN.md "Interfaces"): a parameter box,
// an evaluation in the current situation returning a score (higher is better) or invalid with a
// reason, the situation's feature vector and the poisoning metric. Each planner implements one.

#include "decant/learners/optimizer.hpp"
#include "decant/learners/poisoning.hpp"

#include <Eigen/Core>

#include <limits>
#include <string>

namespace decant {

/// The optimizer-stack constants of one planner (REFERENCE §1 table; seed 001 §7.2).
struct StackParameters {
  long max_evaluations = 1000;    ///< CMA-ES evaluation budget ("max evals").
  double sigma0 = 0.5;            ///< Initial step size before scaling ("sigma0").
  int init_guess_num = 3;         ///< Valid random samples wanted ("init guess num").
  long init_guess_tries = 200;    ///< Tries for init_guess_num valid samples ("max_init_guess[0]").
  long init_guess_more_tries = 4000; ///< Then tries for a single valid one ("max_init_guess[1]").
  int db_search_num = 3;          ///< Valid warm starts wanted from the store ("db_search_num").
  long max_db_search = 1000;      ///< Re-evaluations of stored parameters at most ("max_db_search").
  double novelty = 0.1;           ///< Skip stored parameters within this (Euclidean) of one collected.
  double warm_sigma_factor = 0.005; ///< sigma0 multiplier after a warm start.
  double cold_sigma_factor = 0.2;   ///< sigma0 multiplier after a random start.
  double tolfun = 1e-12;            ///< Global optimizer's function-value tolerance (planners use coarser ones).
  double tolx = 1e-12;              ///< Global optimizer's step-size tolerance, parameter units.
  /// Ours: stored experiences whose situation lies farther than this from the current one (the
  /// poison metric's situation terms) are not re-evaluated; +inf walks the whole store as the seed does.
  double max_situation_distance = std::numeric_limits<double>::infinity();
  /// Ours: stop the global optimizer once this many evaluations passed without the best valid
  /// score improving by more than tolfun (CMA-ES's own TolFun waits 10 + 30 n / lambda
  /// generations); 0 disables.
  long patience = 0;
};

/// One planner's optimization problem in its current situation.
class PlanningProblem {
public:
  virtual ~PlanningProblem() = default;
  /// Planner id used in the experience store ("grasp", "pour", "path", "regrasp", ...).
  virtual std::string plannerId() const = 0;
  /// Number of parameters.
  virtual int dimension() const = 0;
  /// Lower corner of the parameter box.
  virtual Eigen::VectorXd lowerBounds() const = 0;
  /// Upper corner of the parameter box.
  virtual Eigen::VectorXd upperBounds() const = 0;
  /// Start point when nothing better is known ("x0").
  virtual Eigen::VectorXd initialGuess() const = 0;
  /// Per-coordinate scaling of sigma0 ("scaling"): CMA-ES starts with sigma0 * scaling_i.
  virtual Eigen::VectorXd stepScaling() const = 0;
  /// Score (higher is better, seed 001: 1.0 minus penalties) or invalid with a reason, in the current situation.
  virtual Evaluation evaluate(const Eigen::VectorXd& p) const = 0;
  /// The current situation's feature vector (nearest-situation search and poisoning).
  virtual Eigen::VectorXd features() const = 0;
  /// The current situation as JSON, stored with experiences for people and tools.
  virtual std::string situationJson() const { return "{}"; }
  /// The container model the parameters refer to ("" when they refer to none): bad examples stored
  /// for another container do not poison this problem, since the same parameters mean another
  /// pose on another container's geometry.
  virtual std::string containerId() const { return {}; }
  /// Max-norm metric over [p; features] for poisoning (seed 001 eqs. (1)-(4)).
  virtual MaxNormMetric poisonMetric() const = 0;
  /// The planner's stack constants (REFERENCE §1 defaults); callers may override any of them.
  virtual StackParameters stackParameters() const = 0;
};

}  // namespace decant
