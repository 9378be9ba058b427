#include "decant/sim/tilt_run.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"

#include "tilt_run_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

using test::halfFull;

TEST(TiltRun, TheScheduleSettlesRampsAndHolds) {
  TiltRunRequest r = halfFull("cup_wide", "rice", 20.0);
  EXPECT_DOUBLE_EQ(tiltAt(r, 0.3), 0.0);
  EXPECT_NEAR(tiltAt(r, 0.5 + 2.0), deg2rad(40.0), 1e-12);
  EXPECT_DOUBLE_EQ(tiltAt(r, 100.0), r.max_tilt);
  EXPECT_NEAR(tiltRunDuration(r), 0.5 + 5.5 + 1.0, 1e-12);
  r.angular_speed = 0.0;
  EXPECT_THROW(modelTiltRun(r), InvalidArgument);
  r = halfFull("cup_wide", "rice", 20.0);
  r.max_tilt = 4.0;
  EXPECT_THROW(particleTiltRun(r), InvalidArgument);
}

TEST(TiltRun, TheFlowModelPoursLaterWhenItsSurfaceStandsSteeper) {
  TiltRunRequest r = halfFull("cup_wide", "rice", 20.0);
  const TiltRunResult plain = modelTiltRun(r);
  ASSERT_TRUE(std::isfinite(plain.onset_tilt));
  EXPECT_GT(plain.onset_tilt, deg2rad(20.0));
  EXPECT_LT(plain.onset_tilt, r.max_tilt);
  EXPECT_GT(plain.total_poured, 0.2 * r.fill_mass);
  EXPECT_LE(plain.total_poured, r.fill_mass * (1.0 + 1e-9));
  for (std::size_t k = 1; k < plain.curve.size(); ++k) {
    EXPECT_GE(plain.curve[k].poured, plain.curve[k - 1].poured);
    EXPECT_NEAR(plain.curve[k].time - plain.curve[k - 1].time, r.sample_period, 1e-9);
  }
  // A calibrated steeper surface holds the material back for longer and keeps more in.
  r.material.flow_calibration.static_repose = staticReposeAngle(r.material) + deg2rad(10.0);
  const TiltRunResult steeper = modelTiltRun(r);
  EXPECT_GT(steeper.onset_tilt, plain.onset_tilt + deg2rad(3.0));
  // ...unless the calibration is switched off.
  FlowModelParameters raw;
  raw.use_calibration = false;
  EXPECT_DOUBLE_EQ(modelTiltRun(r, raw).onset_tilt, plain.onset_tilt);
}

TEST(TiltRun, ParticlesPourFromATiltedCupTheSameWayTwice) {
  const TiltRunRequest r = halfFull("cup_wide", "rice", 40.0);
  TiltRigOptions options;
  options.particles.count = 150;
  const TiltRunResult a = particleTiltRun(r, options);
  EXPECT_EQ(a.particles, 150);
  ASSERT_TRUE(std::isfinite(a.onset_tilt));
  EXPECT_GT(a.onset_tilt, deg2rad(15.0));
  EXPECT_LT(a.onset_tilt, deg2rad(100.0));
  EXPECT_GT(a.total_poured, 0.2 * r.fill_mass);
  EXPECT_LE(a.total_poured, r.fill_mass * (1.0 + 1e-9));
  EXPECT_DOUBLE_EQ(a.curve.front().poured, 0.0);  // nothing leaves while the cup stands
  const TiltRunResult b = particleTiltRun(r, options);
  EXPECT_EQ(a.onset_tilt, b.onset_tilt);
  EXPECT_EQ(a.total_poured, b.total_poured);
  // The flow model and the particles are compared sample by sample.
  const TiltRunError e = compareTiltRuns(a, modelTiltRun(r));
  EXPECT_FALSE(e.onset_missing);
  EXPECT_TRUE(std::isfinite(e.onset_error));
  EXPECT_GE(e.curve_error_rel, 0.0);
}

TEST(TiltRun, ComparisonsMeasureAgainstTheParticles) {
  TiltRunResult particles, model;
  particles.fill_mass = model.fill_mass = 1.0;
  particles.onset_tilt = 0.5;
  model.onset_tilt = 0.6;
  particles.total_poured = 0.4;
  model.total_poured = 0.5;
  particles.curve = {{0.0, 0.0, 0.0}, {1.0, 0.5, 0.4}};
  model.curve = {{0.0, 0.0, 0.0}, {1.0, 0.5, 0.5}};
  TiltRunError e = compareTiltRuns(particles, model);
  EXPECT_NEAR(e.onset_error, 0.1, 1e-12);
  EXPECT_NEAR(e.total_error_rel, 0.25, 1e-12);
  EXPECT_NEAR(e.curve_error_rel, std::sqrt(0.01 / 2.0), 1e-12);
  // Nothing poured by the particles: the error is relative to 5 % of the fill.
  particles.total_poured = 0.0;
  particles.onset_tilt = std::nan("");
  e = compareTiltRuns(particles, model);
  EXPECT_TRUE(e.onset_missing);
  EXPECT_NEAR(e.total_error_rel, 10.0, 1e-12);
  model.curve.pop_back();
  EXPECT_THROW(compareTiltRuns(particles, model), InvalidArgument);
}

}  // namespace
}  // namespace decant
