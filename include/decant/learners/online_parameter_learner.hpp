#pragma once
// Online learning of continuous skill parameters across real-world trials (seed 001 §6, seed 003
// §III; REFERENCE §2): CMA-ES through ask/tell, one trial being one individual evaluated on the
// robot, maximizing the trial's score. The state is JSON that the caller persists (e.g. with
// ExperienceStore::saveState), so learning continues across process runs.

#include "decant/learners/cmaes.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace decant {

/// Shaking-B axis phi: initial mean pi/4 [rad] (REFERENCE §2, seed 003 §III).
inline constexpr double kShakingAxisMean = 0.7853981633974483;
/// Shaking-B axis phi: initial standard deviation 1.0 [rad] (REFERENCE §2).
inline constexpr double kShakingAxisStd = 1.0;
/// Shaking-B axis phi: lower bound 0 [rad] (REFERENCE §2).
inline constexpr double kShakingAxisLower = 0.0;
/// Shaking-B axis phi: upper bound pi/2 [rad] (REFERENCE §2).
inline constexpr double kShakingAxisUpper = 1.5707963267948966;
/// Shaking-B axis: 4 individuals per generation (seed 003: "11 trials of 4 individuals").
inline constexpr int kShakingAxisPopulation = 4;

/// CMA-ES over trials, maximizing a score. next() proposes parameters to try (inside the bounds);
/// report() gives the trial's score. Deterministic per seed, and bit-identical across toJson/fromJson.
class OnlineParameterLearner {
public:
  /// A learner starting at mean (inside the bounds) with per-parameter standard deviations stddev
  /// (> 0), in the box [lower, upper] (both empty: unbounded), population individuals per
  /// generation (0: CMA-ES's default 4 + floor(3 ln n), else >= 2). Throws InvalidArgument on misuse.
  OnlineParameterLearner(const Eigen::VectorXd& mean, const Eigen::VectorXd& stddev, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper, int population, std::uint64_t seed = 0);

  /// The shaking-B axis phi of seed 003 (REFERENCE §2): mean pi/4, std 1.0, bounds [0, pi/2], population 4.
  static OnlineParameterLearner shakingAxis(std::uint64_t seed = 0);

  /// Parameters for the next trial (each call proposes a new individual).
  Eigen::VectorXd next();
  /// The score of a trial run with parameters returned by next() (higher is better); throws
  /// InvalidArgument for parameters not pending or a non-finite score.
  void report(const Eigen::VectorXd& parameters, double score);
  /// A trial that gave no usable score (e.g. aborted): the individual is dropped and resampled.
  void reportFailure(const Eigen::VectorXd& parameters, const char* reason);

  /// The distribution mean: the learner's current estimate of the best parameters.
  Eigen::VectorXd current() const { return cmaes_.mean(); }
  /// The parameters of the best score reported (the initial mean before any report).
  Eigen::VectorXd best() const;
  /// The best score reported (-inf before any).
  double bestScore() const;
  /// Trials reported (scores and failures).
  long trials() const noexcept { return cmaes_.told(); }
  /// Completed generations (distribution updates).
  long generations() const noexcept { return cmaes_.generation(); }
  /// Individuals per generation.
  int population() const noexcept { return cmaes_.parameters().lambda; }
  /// The CMA-ES underneath (minimizing -score).
  const Cmaes& cmaes() const noexcept { return cmaes_; }

  /// The whole state as JSON.
  std::string toJson() const;
  /// A learner restored from toJson() text; throws Error naming the bad field.
  static OnlineParameterLearner fromJson(const std::string& json);

private:
  explicit OnlineParameterLearner(Cmaes cmaes, Eigen::VectorXd initial_mean);

  Cmaes cmaes_;
  Eigen::VectorXd initial_mean_;
};

}  // namespace decant
