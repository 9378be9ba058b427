#pragma once
// Fits a material's analytic flow constants (FlowCalibration: the static angle of repose, the
// drop to the dynamic angle, a factor on the discharge law) to tilting runs of its particles
// (tilt_run.hpp), so the flow model the planner, the onset controller and the kinematic
// simulator share agrees with the physics simulator (issue 20; `decant models calibrate-flow`).
//
// The cost of a calibration is the mean over the runs of
//   (onset error / onset_scale)^2 + (total error / total_scale)^2 + (curve error / curve_scale)^2
// (compareTiltRuns; each error measured against the tolerance, so 1 is "at the limit"),
// with an onset present in one run and missing in the other counted as missing_onset_cost. It is
// minimized by NLopt's BOBYQA (learners/nlopt_search.hpp) over x = [static angle [rad], drop as a
// fraction of it, ln(discharge scale)] within the bounds below, from the uncalibrated model.

#include "decant/model/material_model.hpp"
#include "decant/sim/flow_model.hpp"
#include "decant/sim/tilt_run.hpp"

#include <vector>

namespace decant {

/// A particle run the fit is made on: its request and what the particles did.
struct CalibrationRun {
  TiltRunRequest request;
  TiltRunResult particles;
};

/// Settings of the fit (ours, with the reason for each).
struct FlowFitOptions {
  double onset_scale = 0.0873;      ///< 5 deg: the issue's onset tolerance [rad].
  double total_scale = 0.15;        ///< The issue's tolerance on the total poured (relative).
  double curve_scale = 0.15;        ///< The outflow against angle, RMS of the fill, weighted as the total.
  double missing_onset_cost = 4.0;  ///< An onset only one run has: as a 10 deg error.
  double min_static_repose = 0.087; ///< 5 deg: below any dry solid's.
  double max_static_repose = 1.22;  ///< 70 deg: a cohesive powder standing almost upright.
  double max_drop_fraction = 0.8;   ///< The dynamic angle keeps at least a fifth of the static one.
  double min_discharge_scale = 0.2; ///< The discharge laws' constants vary by less than 5x between materials.
  double max_discharge_scale = 5.0; ///< See min_discharge_scale.
  long max_evaluations = 60;        ///< Cost evaluations (each runs the flow model over every run).
  double model_time_step = 0.01;    ///< modelTiltRun's step [s].
  FlowModelParameters parameters;   ///< The flow model's other constants (use_calibration is forced on).
};

/// The fitted calibration and how well it does.
struct FlowFitResult {
  FlowCalibration calibration;  ///< All three fields set.
  double cost_before = 0.0;     ///< Of the uncalibrated model.
  double cost_after = 0.0;      ///< Of the fit (never above cost_before: the start is kept otherwise).
  long evaluations = 0;
};

/// The cost (header comment) of `material` (its flow_calibration applied) over `runs`, each run's
/// request taken with this material. Throws InvalidArgument("runs") when empty.
double flowFitCost(const std::vector<CalibrationRun>& runs, const MaterialModel& material,
                   const FlowFitOptions& options = {});

/// Fits `material`'s calibration to `runs` (all of this material; solids only). Deterministic.
/// Throws InvalidArgument("runs") when empty or a run is of another material, ("material") for a
/// liquid, ("options.FIELD") for bad bounds.
FlowFitResult fitFlowCalibration(const std::vector<CalibrationRun>& runs, const MaterialModel& material,
                                 const FlowFitOptions& options = {});

}  // namespace decant
