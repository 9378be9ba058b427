#pragma once
// The onset controller (issue 5 §2, "beyond the seeds"): seed 001 §8.1.1 notes that humans slow
// the tilt down before the flow starts, keeping the initial burst small, and that the robot could
// not because it did not know where the flow starts ("we have not yet implemented this behavior");
// its tipping overshot the smallest target (0.1) by the initial burst alone. This controller
// predicts that tilt from the container geometry and the amount held: the smallest theta about the
// pour edge's tipping axis (x of the edge frame, in the source frame, from the source's rotation
// at theta = 0) at which the retained volume V_s(theta) of the inner geometry falls below the held
// volume (InnerVolume::onsetTilt, the same geometry the simulator's flow model uses). A granular
// or powder surface is not horizontal: it stands at up to the static angle of repose, atan of the
// material's friction, before it avalanches (the Coulomb slope a grain slides down), so such a
// material starts to flow where the container turned back by that angle about its tipping axis
// would hold less than the volume; the prediction takes that in. Find Flow
// then tips at full speed up to (onset - margin), slowly through [onset - margin, onset + band],
// and at full speed again beyond (the prediction was wrong, or the material jammed).
//
// It also anticipates the stop: flow still arrives after the stop is decided, namely what is in
// flight between lip and receiver (free fall from the lip, sqrt(2 h / g), for a sensor that weighs
// what landed), the control step until the back-rotation is commanded, and what leaves while the
// container turns back past the onset tilt of the mass left (the flow decays roughly linearly over
// that back-rotation, so on average a share of the current flow). The Common stop then fires when
// amount + flow * lead_time >= target.
//
// The held amount: a known fill (minus what was poured since), else the robot's estimate
// (heldMaterialMass(), the tactile layer), else none: then there is no prediction and Find Flow
// behaves as plain tipping (the seed's behaviour).

#include "decant/core/pose.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/material_model.hpp"
#include "decant/planners/tipping_check.hpp"  // tippingFrame, turnOverTilt

#include <Eigen/Core>

#include <memory>
#include <optional>

namespace decant {

/// Named constants of the onset controller; all ours (beyond the seeds).
struct OnsetParameters {
  double margin = 0.08;             ///< Full-speed tipping ends this far before the predicted onset [rad].
  double band = 0.2;                ///< Past onset + band without flow, full speed again [rad].
  double slow_velocity = 0.05;      ///< Tilt velocity inside [onset - margin, onset + band] [rad/s].
  double in_flight_share = 1.0;     ///< Share of the free-fall time counted as in flight (0: the sensor sees the stream leave, e.g. a held-mass estimate).
  double command_delay = 0.02;      ///< From the stop decision to the back-rotation command [s] (one control step).
  double back_rotation_share = 0.1; ///< Share of the current flow that continues on average while turning back to the onset tilt (measured in the simulator: the flow stops within a few control steps; a weir flow over a linearly falling head would give 0.4).
  double tolerance = 1e-3;          ///< Bisection tolerance of the onset tilt [rad].
  bool use_repose = true;           ///< Granular and powder surfaces stand at the static angle of repose staticReposeAngle (atan(friction) unless calibrated; false: horizontal, as a liquid).
  double refresh_period = 0.2;      ///< While pouring, the onset is re-predicted for the mass left this often [s].
  /// How far the held mass may exceed the estimate, as a share of it (0: the estimate is exact). A
  /// fuller source flows earlier: the slow band starts at the onset for (1 + this) x the estimate.
  double mass_uncertainty = 0.0;
  /// How far the material's friction may fall short of the model's, as a share (0: exact). A
  /// lower friction lowers the angle of repose: the slow band starts where such a surface would flow.
  double friction_uncertainty = 0.0;
};

/// Predicts where the flow starts and when to stop early.
class OnsetController {
public:
  /// For `source` (with inner geometry) holding `material` (bulk density > 0), tipped about the x
  /// axis of tippingFrame(edge_in_source) (edge_in_source as PourPlan::source_edge); throws
  /// InvalidArgument naming "source", "material", "edge_in_source" or "parameters.FIELD".
  OnsetController(const ContainerModel& source, const MaterialModel& material, const Pose& edge_in_source,
                  OnsetParameters parameters = {});

  /// Starts a prediction: the source's world rotation at theta = 0 and the mass held now [kg]
  /// (nullopt: no prediction, plain tipping).
  void start(const Eigen::Matrix3d& source_rotation_at_zero, std::optional<double> held_mass);
  /// Re-predicts for the mass held now (nullopt keeps the last prediction).
  void update(std::optional<double> held_mass);
  /// True when a prediction exists.
  bool active() const noexcept { return onset_.has_value(); }
  /// The predicted onset tilt [rad] (0 when the held mass flows already at theta = 0); requires active().
  double onset() const;
  /// The onset tilt for `held_mass` [kg] from the rotation given to start() [rad].
  double onsetFor(double held_mass) const;

  /// The earliest onset the uncertainties allow: held mass (1 + mass_uncertainty) x the estimate,
  /// friction (1 - friction_uncertainty) x the model's [rad]; onset() when both are 0; requires active().
  double earliestOnset() const;
  /// Find Flow's tilt velocity at `theta` [rad] with `max_velocity` the skill's theta-dot_max
  /// (max_velocity when not active): slow_velocity inside [earliestOnset() - margin, onset() + band].
  double findFlowVelocity(double theta, double max_velocity) const;
  /// Seconds of flow still to arrive after a stop decided now at `theta` [rad], with the stream
  /// falling `fall_height` [m] and the container turning back at `back_velocity` [rad/s] (> 0):
  /// in_flight_share * sqrt(2 h / g) + command_delay + back_rotation_share * (theta - onset) / back_velocity.
  double leadTime(double theta, double fall_height, double back_velocity) const;

  /// The parameters.
  const OnsetParameters& parameters() const noexcept { return parameters_; }
  /// The inner geometry used.
  const InnerVolume& volume() const noexcept { return *volume_; }
  /// The static angle of repose assumed for the material: staticReposeAngle (atan(friction) unless
  /// calibrated) for granular and powder materials (with use_repose), else 0 [rad].
  double reposeAngle() const noexcept { return repose_; }

private:
  std::shared_ptr<const InnerVolume> volume_;
  bool retains(double volume, double theta, double repose) const;
  double onsetWith(double held_mass, double repose) const;
  double density_ = 0.0;
  double repose_ = 0.0;
  double low_repose_ = 0.0;            ///< The angle of repose at the lowest friction the uncertainty allows [rad].
  std::optional<double> earliest_;
  Vec3 axis_ = Vec3::UnitX();          ///< Tipping axis in the source frame.
  Eigen::Matrix3d upright_ = Eigen::Matrix3d::Identity();
  bool started_ = false;
  std::optional<double> onset_;
  OnsetParameters parameters_;
};

}  // namespace decant
