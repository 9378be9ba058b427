#include "decant/learners/online_parameter_learner.hpp"

#include "decant/core/error.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <system_error>
#include <utility>

namespace decant {

namespace {

constexpr const char* kJsonFormat = "decant.online_parameter_learner";
constexpr int kJsonVersion = 1;

/// Largest standard deviation of a bounded parameter, as a fraction of its box width. With 4
/// individuals a generation, a distribution wider than the box (the shaking axis starts with std
/// 1.0 on a box 1.57 wide) samples the box almost uniformly through the boundary transform, and its
/// step size then drifts upwards instead of focusing: over 200 seeds of the noise-free synthetic
/// score of the tests, the mean ends within 0.1 of the optimum after 11 generations in 84 % of the
/// runs without a cap and 99 % with this one (decant's choice, measured; not from the seeds).
constexpr double kMaxStdBoxFraction = 0.3;

/// The options of an online learner's CMA-ES: lambda as given, no function-value tolerance (noisy
/// real-world scores), the std cap above, the rest CMA-ES's defaults.
CmaesOptions learnerOptions(int population) {
  CmaesOptions options;
  options.lambda = population;
  options.tolfun = 0.0;
  options.max_std_box_fraction = kMaxStdBoxFraction;
  return options;
}

void appendVector(std::string& out, const Eigen::VectorXd& v) {
  out += '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    char buffer[64];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v[i]);
    out.append(buffer, end);
  }
  out += ']';
}

Eigen::VectorXd readVector(const YAML::Node& node, const char* name) {
  if (!node || !node.IsSequence()) throw Error(std::string("online learner state: field '") + name + "' is not an array");
  Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string& text = node[i].Scalar();
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size())
      throw Error(std::string("online learner state: field '") + name + "' holds a non-number '" + text + "'");
    v[static_cast<Eigen::Index>(i)] = value;
  }
  return v;
}

}  // namespace

OnlineParameterLearner::OnlineParameterLearner(const Eigen::VectorXd& mean, const Eigen::VectorXd& stddev,
                                               const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                               int population, std::uint64_t seed)
    : cmaes_(mean, stddev, lower, upper, learnerOptions(population), seed), initial_mean_(mean) {}

OnlineParameterLearner::OnlineParameterLearner(Cmaes cmaes, Eigen::VectorXd initial_mean)
    : cmaes_(std::move(cmaes)), initial_mean_(std::move(initial_mean)) {}

OnlineParameterLearner OnlineParameterLearner::shakingAxis(std::uint64_t seed) {
  return OnlineParameterLearner(Eigen::VectorXd::Constant(1, kShakingAxisMean), Eigen::VectorXd::Constant(1, kShakingAxisStd),
                                Eigen::VectorXd::Constant(1, kShakingAxisLower), Eigen::VectorXd::Constant(1, kShakingAxisUpper),
                                kShakingAxisPopulation, seed);
}

Eigen::VectorXd OnlineParameterLearner::next() { return cmaes_.ask(); }

void OnlineParameterLearner::report(const Eigen::VectorXd& parameters, double score) {
  require(std::isfinite(score), "score", "must be finite (use reportFailure for a trial without a score)");
  cmaes_.tell(parameters, Evaluation::of(-score));  // maximize the score = minimize -score
}

void OnlineParameterLearner::reportFailure(const Eigen::VectorXd& parameters, const char* reason) {
  cmaes_.tell(parameters, Evaluation::invalid(reason ? reason : "failed"));
}

Eigen::VectorXd OnlineParameterLearner::best() const { return cmaes_.hasBest() ? cmaes_.bestX() : initial_mean_; }

double OnlineParameterLearner::bestScore() const {
  return cmaes_.hasBest() ? -cmaes_.bestValue() : -std::numeric_limits<double>::infinity();
}

std::string OnlineParameterLearner::toJson() const {
  std::string out = std::string("{\"format\":\"") + kJsonFormat + "\",\"version\":" + std::to_string(kJsonVersion) +
                    ",\"initial_mean\":";
  appendVector(out, initial_mean_);
  out += ",\"cmaes\":";
  out += cmaes_.toJson();
  out += '}';
  return out;
}

OnlineParameterLearner OnlineParameterLearner::fromJson(const std::string& json) {
  YAML::Node root;
  try {
    root = YAML::Load(json);
  } catch (const YAML::Exception& e) {
    throw Error(std::string("online learner state: not JSON: ") + e.what());
  }
  if (!root.IsMap()) throw Error("online learner state: not a JSON object");
  if (!root["format"] || root["format"].Scalar() != kJsonFormat)
    throw Error(std::string("online learner state: field 'format' must be \"") + kJsonFormat + "\"");
  if (!root["version"] || root["version"].Scalar() != std::to_string(kJsonVersion))
    throw Error("online learner state: field 'version' must be " + std::to_string(kJsonVersion));
  const Eigen::VectorXd initial_mean = readVector(root["initial_mean"], "initial_mean");
  if (!root["cmaes"] || !root["cmaes"].IsMap()) throw Error("online learner state: field 'cmaes' is not an object");
  // The nested state goes back through YAML text (scalars keep their exact spelling).
  Cmaes cmaes = Cmaes::fromJson(YAML::Dump(root["cmaes"]));
  if (initial_mean.size() != cmaes.dimension())
    throw Error("online learner state: field 'initial_mean' has " + std::to_string(initial_mean.size()) +
                " values, the learner " + std::to_string(cmaes.dimension()));
  return OnlineParameterLearner(std::move(cmaes), initial_mean);
}

}  // namespace decant
