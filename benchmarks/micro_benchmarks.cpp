// Google Benchmark micro timings of the kinematics hot paths on the shipped iiwa14. Models come
// from $DECANT_MODEL_DIR, else "models/" relative to the working directory.

#include "decant/core/random.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace {

/// Configurations cycled through by the timing loops.
constexpr int kConfigurations = 256;

/// The shipped iiwa14, loaded once.
const decant::KinematicModel& iiwa() {
  static const decant::KinematicModel model = [] {
    const char* directory = std::getenv("DECANT_MODEL_DIR");
    const std::string root = directory != nullptr ? directory : "models";
    return decant::KinematicModel(decant::loadRobot(root + "/robots/iiwa14.yaml"));
  }();
  return model;
}

std::vector<Eigen::VectorXd> configurations(const decant::KinematicModel& model) {
  decant::RandomStream random(1);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < kConfigurations; ++i) out.push_back(model.randomConfiguration(random));
  return out;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const auto& model = iiwa();
  decant::KinematicData data(model);
  const auto qs = configurations(model);
  std::size_t i = 0;
  for (auto _ : state) {
    decant::forwardKinematics(model, data, qs[i++ % qs.size()], 0.05);
    benchmark::DoNotOptimize(data.link_poses.data());
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_TipJacobian(benchmark::State& state) {
  const auto& model = iiwa();
  decant::KinematicData data(model);
  const auto qs = configurations(model);
  std::size_t i = 0;
  for (auto _ : state) {
    decant::tipJacobian(model, data, qs[i++ % qs.size()]);
    benchmark::DoNotOptimize(data.jacobian.data());
  }
}
BENCHMARK(BM_TipJacobian);

/// IK under the TRAC-IK protocol (REFERENCE §6): FK targets of random configurations, mid-limit seed.
void BM_IkSolve(benchmark::State& state) {
  const auto& model = iiwa();
  decant::KinematicData data(model);
  std::vector<decant::Pose> targets;
  for (const auto& q : configurations(model)) targets.push_back(decant::tipPose(model, data, q));
  decant::IkSolver solver(model);
  decant::IkRequest request;
  request.seed = model.midConfiguration();
  std::size_t i = 0;
  long solved = 0;
  for (auto _ : state) {
    request.target = targets[i % targets.size()];
    request.random_seed = i++;
    const decant::IkResult result = solver.solve(request);
    solved += result.ok() ? 1 : 0;
    benchmark::DoNotOptimize(result.q.data());
  }
  state.counters["solve_rate"] = benchmark::Counter(static_cast<double>(solved) / static_cast<double>(std::max<std::size_t>(i, 1)));
}
BENCHMARK(BM_IkSolve);

}  // namespace
