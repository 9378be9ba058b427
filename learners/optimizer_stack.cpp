#include "decant/learners/optimizer_stack.hpp"

#include "decant/core/error.hpp"
#include "decant/core/logging.hpp"
#include "decant/core/random.hpp"
#include "decant/core/stopwatch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

namespace decant {

const char* toString(StartSource source) {
  switch (source) {
    case StartSource::None: return "none";
    case StartSource::Database: return "database";
    case StartSource::Random: return "random";
  }
  return "unknown";
}

std::string StackStatistics::mostCommonInvalidReason() const {
  std::string best;
  long count = 0;
  for (const auto& [reason, n] : invalid_reasons)
    if (n > count) best = reason, count = n;
  return best;
}

namespace {

/// Stream ids of the run's random draws (children of the request seed).
constexpr std::uint64_t kRandomStartStream = 1;
constexpr std::uint64_t kGlobalStream = 2;
constexpr std::uint64_t kPolishStream = 3;

void requireStackParameters(const StackParameters& p) {
  require(p.max_evaluations > 0, "parameters.max_evaluations", "must be positive");
  require(std::isfinite(p.sigma0) && p.sigma0 > 0.0, "parameters.sigma0", "must be positive");
  require(p.init_guess_num > 0 && p.init_guess_tries >= 0 && p.init_guess_more_tries >= 0,
          "parameters.init_guess_*", "must be non-negative (num positive)");
  require(p.db_search_num > 0 && p.max_db_search >= 0, "parameters.db_search_*", "must be non-negative (num positive)");
  require(p.max_situation_distance > 0.0, "parameters.max_situation_distance", "must be positive (or +inf)");
  require(p.novelty >= 0.0 && p.warm_sigma_factor > 0.0 && p.cold_sigma_factor > 0.0, "parameters",
          "novelty must be >= 0 and the sigma factors positive");
}

bool inBox(const Eigen::VectorXd& p, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  return p.allFinite() && (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

}  // namespace

OptimizerStack::OptimizerStack(Optimizer& global, Optimizer* polish) : global_(global), polish_(polish) {}

StackResult OptimizerStack::plan(const PlanningProblem& problem, const ExperienceStore* store,
                                 const StackRequest& request, const Termination& termination) {
  const ProblemDescription& description = problem.description();
  requireValidDescription(description);
  const StackParameters params = request.parameters.value_or(description.stack);
  requireStackParameters(params);
  require(request.polish_evaluations > 0, "request.polish_evaluations", "must be positive");
  requireValidTermination(termination);
  const Stopwatch total;
  StackResult result;
  StackStatistics& stats = result.statistics;
  const int n = description.dimension();
  const Eigen::VectorXd& lo = description.lower;
  const Eigen::VectorXd& hi = description.upper;
  const Eigen::VectorXd& features = description.features;
  const MaxNormMetric& metric = description.metric;
  const RandomStream root(request.seed);

  // Poisoning wraps the evaluation (seed 001 §7.4).
  std::optional<PoisonIndex> loaded;
  const PoisonIndex* poison = request.poison;
  if (poison == nullptr && store != nullptr) {
    loaded.emplace(loadPoisonIndex(*store, description));
    poison = &*loaded;
  }
  Objective inner = [&problem](const Eigen::VectorXd& p) { return problem.evaluate(p); };
  const Objective wrapped = poison != nullptr && poison->size() > 0 ? poisonedObjective(inner, *poison, features) : inner;

  // Every evaluation is counted here, and the best valid one kept, whichever stage asked for it;
  // the termination's evaluation cap binds them all together.
  const long cap = termination.max_evaluations.value_or(std::numeric_limits<long>::max());
  const auto remaining = [&] { return cap - stats.evaluations; };
  auto stopRequested = [&] { return termination() || remaining() <= 0; };
  long last_improvement = 0;  // evaluation count when the best improved by more than tolfun
  double improved_score = -std::numeric_limits<double>::infinity();
  const Objective counted = [&](const Eigen::VectorXd& p) {
    ++stats.evaluations;
    Evaluation e = wrapped(p);
    if (!e.valid) {
      ++stats.invalid_reasons[e.reason.empty() ? "invalid" : e.reason];
      return e;
    }
    ++stats.valid_evaluations;
    if (e.value > improved_score + params.tolfun) improved_score = e.value, last_improvement = stats.evaluations;
    if (!result.found || e.value > result.score) {
      result.found = true;
      result.score = e.value;
      result.parameters = p;
    }
    return e;
  };

  // 1. Warm start from the store (REFERENCE §1): nearest situations first; skip parameters within
  // `novelty` of one already tried; re-evaluate in the current situation; stop after
  // db_search_num valid ones or max_db_search evaluations.
  Eigen::VectorXd start;
  double start_score = 0.0;
  double sigma_factor = params.cold_sigma_factor;
  if (store != nullptr && request.use_store && params.max_db_search > 0) {
    const Stopwatch watch;
    ExperienceQuery query;
    query.planner = description.planner;
    query.features = features;
    query.limit = static_cast<std::size_t>(params.max_db_search);
    std::vector<Eigen::VectorXd> tried;
    for (const Experience& candidate : store->search(query)) {
      if (stopRequested() || stats.database_candidates >= params.max_db_search) break;
      if (candidate.parameters.size() != n || !inBox(candidate.parameters, lo, hi)) continue;
      if (std::isfinite(params.max_situation_distance) && candidate.features.size() == features.size()) {
        Eigen::VectorXd here(n + features.size()), there(n + features.size());
        here << candidate.parameters, features;  // same p: only the situation terms count
        there << candidate.parameters, candidate.features;
        if (metric.distance(here, there) > params.max_situation_distance) continue;
      }
      const bool seen = std::any_of(tried.begin(), tried.end(), [&](const Eigen::VectorXd& t) {
        return (t - candidate.parameters).norm() < params.novelty;
      });
      if (seen) continue;
      tried.push_back(candidate.parameters);
      ++stats.database_candidates;
      const Evaluation e = counted(candidate.parameters);
      if (!e.valid) continue;
      ++stats.database_valid;
      if (start.size() == 0 || e.value > start_score) start = candidate.parameters, start_score = e.value;
      if (stats.database_valid >= params.db_search_num) break;
    }
    if (start.size() > 0) {
      stats.start = StartSource::Database;
      sigma_factor = params.warm_sigma_factor;
    }
    stats.warm_start_seconds = watch.seconds();
  }

  // 2. Otherwise x0 and random valid samples: init_guess_num within init_guess_tries, then up to
  // init_guess_more_tries for a single one (REFERENCE §1).
  if (start.size() == 0) {
    const Stopwatch watch;
    RandomStream random = root.child(kRandomStartStream);
    int valid = 0;
    auto draw = [&] {
      const Eigen::VectorXd p = random.uniformVector(lo, hi);
      ++stats.random_tries;
      const Evaluation e = counted(p);
      if (!e.valid) return;
      ++valid;
      if (start.size() == 0 || e.value > start_score) start = p, start_score = e.value;
    };
    // The problem's x0 (REFERENCE §1 table) is the first candidate; it counts as one try (when the
    // warm start left evaluations to spend).
    if (remaining() > 0) {
      const Eigen::VectorXd x0 = description.initial_guess.cwiseMax(lo).cwiseMin(hi);
      ++stats.random_tries;
      const Evaluation e = counted(x0);
      if (e.valid) ++valid, start = x0, start_score = e.value;
    }
    for (long i = 1; i < params.init_guess_tries && valid < params.init_guess_num && !stopRequested(); ++i) draw();
    for (long i = 0; i < params.init_guess_more_tries && valid == 0 && !stopRequested(); ++i) draw();
    if (start.size() > 0) stats.start = StartSource::Random;
    stats.random_start_seconds = watch.seconds();
  }

  // 3. The global optimizer from the start, within the budget and deadline.
  const Eigen::VectorXd sigma = params.sigma0 * sigma_factor * description.step_scaling;
  // The global optimizer also stops, without a status change, once `patience` evaluations brought
  // no improvement; the caller's cancellation is passed through the same flag.
  std::atomic<bool> stop_global{false};
  bool out_of_patience = false;
  const Objective patient = [&](const Eigen::VectorXd& p) {
    const Evaluation e = counted(p);
    if (params.patience > 0 && stats.evaluations - last_improvement >= params.patience) {
      out_of_patience = true;
      stop_global.store(true, std::memory_order_relaxed);
    }
    if (termination.cancelled()) stop_global.store(true, std::memory_order_relaxed);
    return e;
  };
  auto optimizeWith = [&](Optimizer& optimizer, const Objective& objective, const Eigen::VectorXd& x0, long budget,
                          std::uint64_t stream, const std::atomic<bool>* cancel) {
    OptimizationRequest r;
    r.x0 = x0;
    r.sigma0 = sigma;
    r.lower = lo;
    r.upper = hi;
    r.direction = Direction::Maximize;
    r.stop.max_evaluations = std::min(budget, remaining());
    r.stop.tolfun = params.tolfun;
    r.stop.tolx = params.tolx;
    r.stop.deadline = termination.deadline;
    r.stop.cancel = cancel;
    r.seed = root.child(stream).seed();
    return optimizer.optimize(objective, r);
  };
  if (start.size() > 0 && !stopRequested()) {
    const Stopwatch watch;
    last_improvement = stats.evaluations;  // patience counts from the global optimizer's start
    const OptimizationResult global =
        optimizeWith(global_, patient, start, params.max_evaluations, kGlobalStream, &stop_global);
    stats.optimizer_stop = out_of_patience ? "patience" : toString(global.stop);
    stats.optimizer_seconds = watch.seconds();
  }

  // 4. Optional local polish inside the valid region, from the best point so far.
  if (request.polish && polish_ != nullptr && result.found && !stopRequested()) {
    const Stopwatch watch;
    optimizeWith(*polish_, counted, result.parameters, request.polish_evaluations, kPolishStream, termination.cancel);
    stats.polish_seconds = watch.seconds();
  }

  if (termination.cancelled()) {
    result.status = PlanStatus::Cancelled;
  } else if (termination.expired()) {
    result.status = PlanStatus::TimedOut;
  } else {
    result.status = result.found ? PlanStatus::Success : PlanStatus::Infeasible;
  }
  stats.poisoned = stats.invalid_reasons.count("poisoned") ? stats.invalid_reasons.at("poisoned") : 0;
  stats.seconds = total.seconds();
  return result;
}

PoisonIndex loadPoisonIndex(const ExperienceStore& store, const ProblemDescription& description) {
  PoisonIndex index(description.metric, kPoisonThreshold);
  const int n = description.dimension();
  const int dimension = index.metric().dimension();
  for (const Experience& bad : store.poisonExamples(description.planner)) {
    // Another container's geometry: the same parameters mean another pose there.
    if (!description.container.empty() && bad.container != description.container) continue;
    // Another feature count: the same planner for another arm (a path with other joints).
    if (bad.features.size() != description.features.size()) continue;
    if (bad.parameters.size() != n || bad.parameters.size() + bad.features.size() != dimension) {
      log(LogLevel::Warn, "skipping poison entry " + std::to_string(bad.id) + " of planner '" + bad.planner +
                              "': its sizes do not match the planner's metric");
      continue;
    }
    Eigen::VectorXd point(dimension);
    point << bad.parameters, bad.features;
    index.add(point);
  }
  return index;
}

namespace {
Experience experienceOf(const ProblemDescription& description, const Eigen::VectorXd& parameters, double score,
                        const std::string& robot) {
  require(parameters.size() == description.dimension(), "parameters",
          "must have " + std::to_string(description.dimension()) + " values for the " + description.planner +
              " planner, got " + std::to_string(parameters.size()));
  Experience e;
  e.planner = description.planner;
  e.features = description.features;
  e.situation_json = description.situation_json;
  e.parameters = parameters;
  e.score = score;
  e.robot = robot;
  e.container = description.container;
  return e;
}
}  // namespace

std::int64_t recordSuccess(ExperienceStore& store, const ProblemDescription& description,
                           const Eigen::VectorXd& parameters, double score, const std::string& robot) {
  Experience e = experienceOf(description, parameters, score, robot);
  e.outcome = "success";
  return store.add(e);
}

std::int64_t recordFailure(ExperienceStore& store, const ProblemDescription& description,
                           const Eigen::VectorXd& parameters, const Assessment& assessment, const std::string& robot) {
  Experience e = experienceOf(description, parameters, 0.0, robot);
  e.outcome = "failure";
  e.poison = true;
  Assessment bad = assessment;
  bad.bad = true;
  e.assessments.push_back(bad);
  return store.add(e);
}

}  // namespace decant
