#pragma once
// A tilting rig (issue 20, `decant bench flow --cross-check`): a filled source container turned
// about its pouring edge at a constant angular speed up to a final tilt and held there, run twice
// on the same schedule: with the material as particles in the physics world (the container a
// kinematic shell, no arm, no gripper) and with the analytic flow model. What left the container
// is recorded against the tilt, so the two can be compared: the outflow onset angle, the outflow
// against angle and the total poured.
//
// Schedule (both runs): `settle` upright (the particles come to rest), then the tilt rises at
// `angular_speed` about the container's +y axis (so its +x side goes down, as FlowModel::advance)
// to `max_tilt`, then `hold` at it. In the physics world the axis passes through the mouth's
// farthest +x point at the inner top, where a real pour pivots; the flow model has no position.
//
// Measures: poured = mass outside the container's inner volume (particles: ParticleSet::massOutside;
// the model: totalOutflow). The onset is the tilt at which poured first reaches onset_fraction
// of the fill (the same threshold for both runs; 2 % is 12 of 600 particles); NaN when it never
// does.

#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/sim/flow_model.hpp"
#include "decant/sim/particle_material.hpp"
#include "decant/sim/physics_container.hpp"

#include <cstdint>
#include <vector>

namespace decant {

/// One tilting run's schedule and contents.
struct TiltRunRequest {
  ContainerModel container;       ///< A source with inner geometry and a mouth.
  MaterialModel material;
  double fill_mass = 0.0;         ///< [kg], > 0 and within the capacity at the bulk density.
  double angular_speed = 0.349;   ///< [rad/s] (20 deg/s), > 0.
  double max_tilt = 1.92;         ///< [rad] (110 deg), in (0, pi].
  double settle = 0.5;            ///< Upright before the tilt starts [s], >= 0.
  double hold = 2.0;              ///< At max_tilt after it [s], >= 0.
  double sample_period = 0.02;    ///< Curve samples every this [s], > 0.
  double onset_fraction = 0.02;   ///< Onset threshold, fraction of the fill (header comment), in (0, 1).
  std::uint64_t seed = 1;         ///< Particle placement and the flow model's draws.
};

/// One sample of a run's curve.
struct TiltSample {
  double time = 0.0;    ///< Since the run started [s].
  double tilt = 0.0;    ///< [rad].
  double poured = 0.0;  ///< Mass outside the container [kg].
};

/// What a tilting run gave.
struct TiltRunResult {
  std::vector<TiltSample> curve;   ///< Every sample_period from 0 to the end.
  double onset_tilt = 0.0;         ///< [rad]; NaN when the threshold was never reached.
  double total_poured = 0.0;       ///< At the end [kg].
  double fill_mass = 0.0;          ///< [kg].
  double threshold = 0.0;          ///< The onset threshold used [kg].
  double simulated_seconds = 0.0;  ///< Length of the schedule [s].
  int particles = 0;               ///< Particles simulated (0 for the flow model).
};

/// Particle settings of the rig (ours): ParticleOptions and the shell's.
struct TiltRigOptions {
  ParticleOptions particles;           ///< count: 600 as the physics robot's fills.
  PhysicsContainerOptions container;   ///< Spouts are refused as in the physics robot.
};

/// The schedule's tilt at time t [s] (header comment).
double tiltAt(const TiltRunRequest& request, double t);
/// Total length of the schedule [s].
double tiltRunDuration(const TiltRunRequest& request);

/// Runs the schedule with the material as particles in a new physics world (particleWorldOptions)
/// on this thread. Throws InvalidArgument("request.FIELD") for a bad schedule, and as
/// addContainerBody / ParticleSet for a container or fill the physics world cannot hold.
TiltRunResult particleTiltRun(const TiltRunRequest& request, const TiltRigOptions& options = {});

/// Runs the schedule with the analytic flow model (FlowModel, steps of `time_step` [s]). Throws as
/// particleTiltRun for the schedule and as FlowModel's constructor.
TiltRunResult modelTiltRun(const TiltRunRequest& request, const FlowModelParameters& parameters = {},
                           double time_step = 0.01);

/// How one model run differs from a particle run of the same request.
struct TiltRunError {
  double onset_error = 0.0;   ///< model - particles [rad]; NaN unless both reached the threshold.
  bool onset_missing = false; ///< Exactly one of the two reached the threshold.
  double total_error_rel = 0.0;  ///< (model - particles) / max(particles, 5 % of the fill), signed.
  double curve_error_rel = 0.0;  ///< RMS over the samples of (model - particles) / fill.
};

/// The differences of `model` from `particles` (same request, same sample times). Throws
/// InvalidArgument("model") when the curves do not share their sample times.
TiltRunError compareTiltRuns(const TiltRunResult& particles, const TiltRunResult& model);

}  // namespace decant
