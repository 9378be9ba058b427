#pragma once
// NLopt local search behind the Optimizer interface: the derivative-free local algorithms
// BOBYQA, COBYLA and SBPLX, and SLSQP where a gradient exists (DESIGN.md step 4: an optional
// polish after CMA-ES inside the valid region). NLopt's traps are handled here, not by callers
// (REFERENCE §6 "NLopt 2.7 pitfalls"):
// - invalid and non-finite evaluations never reach the algorithm raw: it sees a finite penalty,
//   the worst valid value seen so far plus a margin (NloptOptions); the result is always the best
//   VALID point seen, tracked here, never NLopt's own answer;
// - roundoff_limited and forced_stop keep the best point found (StopReason::RoundoffLimited, or
//   the reason that forced the stop);
// - an exception thrown by the objective stops the search and reaches the caller unchanged (same
//   type, same message), not NLopt's message-less rethrow;
// - each optimize() call builds its own nlopt::opt and keeps its state on the stack, so separate
//   calls may run on separate threads, even on one NloptSearch (then they share its gradient
//   callback, which must be thread-safe; do not call setGradient while a search runs).
//
// Stop conditions (OptimizationRequest::stop) map as follows:
// - max_evaluations: every evaluation of the objective (finite-difference ones included) counts;
//   never exceeded; also NLopt's maxeval;
// - deadline: NLopt's maxtime (the time remaining) and a check before and after every evaluation;
// - target: checked after every valid evaluation (a value at least as good ends the search);
// - cancel: checked before and after every evaluation;
// - tolfun: NLopt's ftol_abs and ftol_rel (stop once a step changes f by less than
//   tolfun * max(1, |f|)); tolx: NLopt's xtol_abs (parameter units, per coordinate) and xtol_rel.
// sigma0 becomes NLopt's initial step (clamped to half the box width where bounded).

#include "decant/learners/optimizer.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>

namespace decant {

/// The NLopt algorithms offered (all local).
enum class NloptAlgorithm {
  Bobyqa,  ///< LN_BOBYQA: quadratic models from bound-constrained interpolation (derivative-free).
  Cobyla,  ///< LN_COBYLA: linear approximations in a trust region (derivative-free).
  Sbplx,   ///< LN_SBPLX: Nelder-Mead on subspaces (derivative-free, tolerant of noise and cliffs).
  Slsqp,   ///< LD_SLSQP: sequential quadratic programming; needs a gradient (see NloptSearch::setGradient).
};

/// Short name of an algorithm ("bobyqa", "cobyla", "sbplx", "slsqp").
const char* toString(NloptAlgorithm algorithm);

/// An objective that also returns its gradient d value / d x (in the caller's direction, i.e. not
/// negated for maximization); `gradient` arrives sized to x and must stay that size.
using GradientObjective = std::function<Evaluation(const Eigen::VectorXd& x, Eigen::VectorXd& gradient)>;

/// Tuning of the NLopt wrapper (none of these are from the seeds; they are this wrapper's choices).
struct NloptOptions {
  /// An invalid evaluation is shown to NLopt as worst + margin * (1 + (worst - best)), worst and best
  /// being the valid values seen so far (in minimization form); > 0.
  double invalid_penalty_margin = 1.0;
  /// What NLopt sees for an invalid evaluation before any valid one (finite: NLopt's algorithms
  /// misbehave on infinities; in minimization form).
  double no_valid_penalty = 1e10;
  /// SLSQP without a gradient callback uses central finite differences with step
  /// h_i = finite_difference_step * max(1, |x_i|) (one-sided at a bound or next to an invalid point); > 0.
  double finite_difference_step = 1e-6;
};

/// A local search with one NLopt algorithm.
class NloptSearch : public Optimizer {
public:
  /// A search with `algorithm`; throws InvalidArgument("options", ...) on non-positive options.
  explicit NloptSearch(NloptAlgorithm algorithm, NloptOptions options = {});

  /// "nlopt_bobyqa", "nlopt_cobyla", "nlopt_sbplx" or "nlopt_slsqp".
  std::string name() const override;
  /// The algorithm.
  NloptAlgorithm algorithm() const noexcept { return algorithm_; }
  /// The options.
  const NloptOptions& options() const noexcept { return options_; }

  /// Gives SLSQP an analytic gradient: it then evaluates value and gradient with `gradient`
  /// wherever NLopt asks for a gradient, and the Objective passed to optimize() wherever it asks
  /// for the value only (the two must agree). Without one, SLSQP uses central finite differences
  /// (NloptOptions::finite_difference_step), each costing one evaluation of the budget. An empty
  /// function clears it; throws InvalidArgument("gradient", ...) for an algorithm other than Slsqp.
  void setGradient(GradientObjective gradient);
  /// True when an analytic gradient is set.
  bool hasGradient() const noexcept { return static_cast<bool>(gradient_); }

protected:
  /// Runs NLopt from request.x0; result.iterations counts NLopt's objective calls.
  OptimizationResult doOptimize(const Objective& objective, const OptimizationRequest& request) override;

private:
  NloptAlgorithm algorithm_;
  NloptOptions options_;
  GradientObjective gradient_;
};

}  // namespace decant
