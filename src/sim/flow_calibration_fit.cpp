// The flow-constant fit (flow_calibration_fit.hpp).

#include "decant/sim/flow_calibration_fit.hpp"

#include "decant/core/error.hpp"
#include "decant/learners/nlopt_search.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {

/// The material with its calibration replaced by the one x stands for (header comment).
MaterialModel calibrated(const MaterialModel& material, const Eigen::VectorXd& x) {
  MaterialModel m = material;
  m.flow_calibration.static_repose = x[0];
  m.flow_calibration.repose_drop = x[0] * x[1];
  m.flow_calibration.discharge_scale = std::exp(x[2]);
  return m;
}

}  // namespace

double flowFitCost(const std::vector<CalibrationRun>& runs, const MaterialModel& material, const FlowFitOptions& options) {
  require(!runs.empty(), "runs", "no runs to fit to");
  FlowModelParameters parameters = options.parameters;
  parameters.use_calibration = true;
  double sum = 0.0;
  for (const CalibrationRun& run : runs) {
    TiltRunRequest request = run.request;
    request.material = material;
    const TiltRunError e = compareTiltRuns(run.particles, modelTiltRun(request, parameters, options.model_time_step));
    if (e.onset_missing) sum += options.missing_onset_cost;
    else if (std::isfinite(e.onset_error)) sum += std::pow(e.onset_error / options.onset_scale, 2.0);
    sum += std::pow(e.total_error_rel / options.total_scale, 2.0);
    sum += std::pow(e.curve_error_rel / options.curve_scale, 2.0);
  }
  return sum / static_cast<double>(runs.size());
}

FlowFitResult fitFlowCalibration(const std::vector<CalibrationRun>& runs, const MaterialModel& material,
                                 const FlowFitOptions& options) {
  require(!runs.empty(), "runs", "no runs to fit to");
  require(material.kind != MaterialKind::Liquid, "material",
          "'" + material.name + "' is a liquid: its surface has no angle of repose to fit");
  for (const CalibrationRun& run : runs)
    require(run.request.material.name == material.name, "runs",
            "a run of '" + run.request.material.name + "' among runs of '" + material.name + "'");
  require(options.min_static_repose > 0.0 && options.min_static_repose < options.max_static_repose &&
              options.max_static_repose < 1.5,
          "options.min_static_repose", "the static angle's bounds must satisfy 0 < min < max < 1.5 rad");
  require(options.max_drop_fraction > 0.0 && options.max_drop_fraction < 1.0, "options.max_drop_fraction",
          "must lie in (0, 1)");
  require(options.min_discharge_scale > 0.0 && options.min_discharge_scale < 1.0 && options.max_discharge_scale > 1.0,
          "options.min_discharge_scale", "the discharge scale's bounds must satisfy 0 < min < 1 < max");
  require(options.max_evaluations >= 1, "options.max_evaluations", "must be at least 1");

  // The start: the uncalibrated model (atan(friction), the default drop, scale 1), inside the box.
  MaterialModel plain = material;
  plain.flow_calibration = {};
  const double repose = std::clamp(std::atan(material.friction), options.min_static_repose, options.max_static_repose);
  Eigen::VectorXd x0(3), lower(3), upper(3), sigma(3);
  x0 << repose, std::clamp(options.parameters.repose_drop / repose, 0.0, options.max_drop_fraction), 0.0;
  lower << options.min_static_repose, 0.0, std::log(options.min_discharge_scale);
  upper << options.max_static_repose, options.max_drop_fraction, std::log(options.max_discharge_scale);
  sigma << 0.1, 0.1, 0.3;

  FlowFitResult out;
  out.cost_before = flowFitCost(runs, plain, options);
  OptimizationRequest request;
  request.x0 = x0;
  request.sigma0 = sigma;
  request.lower = lower;
  request.upper = upper;
  request.stop.max_evaluations = options.max_evaluations;
  request.stop.tolx = 1e-3;
  NloptSearch search(NloptAlgorithm::Bobyqa);
  const OptimizationResult r = search.optimize(
      [&](const Eigen::VectorXd& x) { return Evaluation::of(flowFitCost(runs, calibrated(material, x), options)); },
      request);
  out.evaluations = r.evaluations + 1;
  const bool better = r.found && r.value < out.cost_before;
  out.calibration = calibrated(material, better ? r.x : x0).flow_calibration;
  out.cost_after = better ? r.value : flowFitCost(runs, calibrated(material, x0), options);
  return out;
}

}  // namespace decant
