#include "decant/sim/flow_calibration_fit.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"

#include "tilt_run_test_util.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

using test::halfFull;

TEST(FlowCalibrationFit, RecoversTheConstantsOfRunsMadeWithKnownOnes) {
  // "Particle" runs made by the flow model itself with known constants: the fit from the
  // uncalibrated model must find them again.
  MaterialModel truth = halfFull("cup_wide", "rice", 20.0).material;
  truth.flow_calibration.static_repose = deg2rad(36.0);
  truth.flow_calibration.repose_drop = deg2rad(8.0);
  truth.flow_calibration.discharge_scale = 0.6;
  std::vector<CalibrationRun> runs;
  for (const char* container : {"cup_wide", "mug", "bottle_water"})
    for (double speed : {20.0, 40.0}) {
      TiltRunRequest r = halfFull(container, "rice", speed);
      TiltRunRequest made = r;
      made.material = truth;
      runs.push_back({r, modelTiltRun(made)});
    }
  MaterialModel start = truth;
  start.flow_calibration = {};
  const FlowFitResult fit = fitFlowCalibration(runs, start);
  EXPECT_GT(fit.cost_before, 0.5);
  EXPECT_LT(fit.cost_after, 0.05 * fit.cost_before);
  EXPECT_NEAR(rad2deg(*fit.calibration.static_repose), 36.0, 1.5);
  // The discharge scale and the drop are not pinned down by tilting runs (the tilt, not the
  // discharge law, limits most of the outflow), so only the curves they give are checked: the
  // fitted model reproduces the runs well within the tolerances the cost is scaled by.
  EXPECT_LT(fit.cost_after, 0.05) << "scale " << *fit.calibration.discharge_scale << ", drop "
                                  << rad2deg(*fit.calibration.repose_drop);
  // Misuse is named.
  EXPECT_THROW(fitFlowCalibration({}, start), InvalidArgument);
  MaterialModel water = ModelLibrary().material("water");
  EXPECT_THROW(fitFlowCalibration(runs, water), InvalidArgument);
}

}  // namespace
}  // namespace decant
