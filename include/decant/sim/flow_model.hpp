#pragma once
// A fast flow model of material leaving a source container (REFERENCE §5; simulator only):
// retained volume versus tilt from the container's inner geometry (InnerVolume); liquids leave
// over the lip by the weir law, granular material and powder through the opening by Beverloo's
// law (capped by what the head over the lip can feed); grains clog the opening with a
// probability that rises as opening / grain falls below about 5 (certain near 3); arches break
// under shaking and tapping with a probability that depends on the shake direction and amplitude
// relative to a container-specific best direction (so the best shaking axis phi is a property of
// the container). A granular or powder surface stands tilted up to its static angle of repose
// (atan of the material's friction) before it avalanches, relaxes to the lower dynamic angle while
// flowing (the initial burst of seed 001 §8.1.1) and is held by the static angle again once the
// flow stops; such a stream leaves at about Beverloo's discharge speed. Seeded; the same seed and
// inputs give the same outflow. See docs/flow_model.md.

#include "decant/core/pose.hpp"
#include "decant/core/random.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/material_model.hpp"
#include "decant/sim/outflow_model.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>

namespace decant {

/// Named constants of the flow model; sources in the comments (REFERENCE §5 unless "ours").
/// The "ours" values are chosen so that seed 001 Table 2's ordering emerges (docs/flow_model.md).
struct FlowModelParameters {
  double weir_discharge = 0.62;       ///< C_d of the weir law q = 2/3 C_d b sqrt(2 g) h^1.5.
  double beverloo_c = 0.58;           ///< C of Beverloo's W = C rho_b sqrt(g) (D - k d)^2.5.
  double beverloo_k = 1.5;            ///< k of Beverloo's law (1.4 - 2.9).
  double clog_free_ratio = 5.0;       ///< D / d above which the opening never clogs.
  double clog_certain_ratio = 3.0;    ///< D / d below which a stop always leaves an arch.
  double jam_rate = 2.0;              ///< Ours: arches forming per second of flow at D/d = clog_certain_ratio [1/s].
  double arch_break_acceleration = 1.25; ///< Ours: effective shaking acceleration [m/s^2] that breaks an arch with probability 1/2 per second.
  double arch_break_exponent = 3.0;   ///< Ours: the break rate grows as (a_eff / arch_break_acceleration)^exponent.
  double shake_selectivity = 0.46;    ///< Ours: angular width [rad] of the shaking efficiency exp(-(alpha / w)^2) for a round hole (times sqrt(aspect) for slots).
  double shake_shear_ratio = 0.8;     ///< Ours: kappa of the best shaking angle atan(kappa (1 - D / D_body) / sqrt(aspect)).
  double tilt_break_per_rad = 2.0;    ///< Ours: arches broken per radian of increasing tilt (a spontaneous collapse) [1/rad].
  double small_opening_trickle = 0.5; ///< Ours: flow fraction of the grain-scale regime (D - k d <= d) relative to Beverloo at D - k d = d.
  double cohesion_head = 0.002;       ///< Ours: head [m] a cohesive solid stands above the lip per cohesion class before a clump breaks off.
  double repose_drop = 0.07;          ///< Ours: the dynamic angle of repose lies this far below the static one, atan(friction) [rad] (a few degrees for dry grains).
  double avalanche_time = 0.25;       ///< Ours: what a dropping granular surface brings above the lip runs out with this time constant [s] (an avalanche crossing a few centimetres of surface at a few tenths of a metre per second), at most at Beverloo's rate.
  double fluidizing_onset = 4.9;      ///< Ours: container accelerations below this [m/s^2] (0.5 g: the jerks of starting and stopping a tilt) leave a granular surface at its angle.
  double fluidizing_acceleration = 9.81; ///< Ours: shaking or tapping at |a| >= this [m/s^2] (1 g: vibrated beds fluidize) flattens a granular surface; in between its angle scales down linearly.
  double viscous_reference = 0.001;   ///< Ours: viscosity [Pa s] at which liquids follow the weir law unslowed.
  double viscous_exponent = 0.25;     ///< Ours: liquids flow at (viscous_reference / viscosity)^exponent of the weir law when more viscous.
  double amount_noise = 0.0005;       ///< Ours: std of the observed poured amount [kg].
  double flow_noise = 0.002;          ///< Ours: std of the observed flow rate [kg/s].
  int volume_cells = 32;              ///< Footprint grid of the volume integrals.
  bool use_calibration = true;        ///< Apply the material's flow_calibration (false: the uncalibrated model, as `bench flow --cross-check` reports before the fit).
};

/// What the robot feeds the model each step.
struct FlowInput {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity(); ///< Source container frame in the world.
  Vec3 acceleration = Vec3::Zero();   ///< Container acceleration in the world (shaking, tapping) [m/s^2].
};

/// Material leaving one source container. One per simulated robot: not safe to share between
/// threads (centreOfMass fills a cache).
class FlowModel : public OutflowModel {
public:
  /// A container holding `fill_mass` [kg] (<= its capacity times the bulk density) of `material`;
  /// throws InvalidArgument naming "container", "material", "fill_mass" or "parameters.FIELD".
  FlowModel(const ContainerModel& container, const MaterialModel& material, double fill_mass, std::uint64_t seed,
            FlowModelParameters parameters = {});

  // OutflowModel: tilt is a rotation by `tilt` about the container's +y axis (right-handed), so its
  // +x side goes down; no acceleration.
  void reset() override;
  void advance(double tilt, double dt) override;
  double materialMass() const override;
  Vec3 centreOfMass() const override;
  bool flowing() const override;
  std::unique_ptr<OutflowModel> clone() const override;

  /// Advances by dt [s] (> 0) with the container at input.rotation, shaken by input.acceleration.
  void step(const FlowInput& input, double dt);
  /// Mass that left during the last step [kg].
  double lastOutflow() const;
  /// Mass that left since reset [kg].
  double totalOutflow() const;
  /// True while an arch blocks the opening (granular materials only).
  bool jammed() const;
  /// Where the stream leaves the container, container frame (the lowest mouth point) [m].
  Vec3 lipPoint() const;
  /// Speed of the stream leaving the lip [m/s] while flowing, else 0: sqrt(2 g max(head, 1 mm))
  /// (Torricelli), for solids at most Beverloo's mean discharge speed (4 C / pi) sqrt(g D_eff).
  double exitSpeed() const;
  /// Beverloo's mean discharge speed of a solid through this opening [m/s]: W / (rho_b pi D_eff^2 / 4)
  /// = (4 C / pi) sqrt(g D_eff), D_eff = max(D - k d, d); infinite for liquids (no cap).
  double dischargeSpeed() const;
  /// The static angle of repose of a granular or powder material [rad] (staticReposeAngle, or
  /// atan(friction) without calibration); 0 for liquids.
  double staticRepose() const;
  /// The dynamic angle of repose, max(0, static - repose_drop) [rad] (the material's calibrated
  /// repose_drop where set); 0 for liquids.
  double dynamicRepose() const;
  /// The free surface's inclination to the horizontal at the last step [rad], about the tipping
  /// axis, in the sense that holds material back from the lip: min(static or, while flowing,
  /// dynamic angle, flattened by vibration; the tilt from vertical); 0 for liquids.
  double surfaceAngle() const;
  /// The best shaking direction of this container, as the angle phi of seed 001 §5.2.2's
  /// [sin phi, 0, -cos phi] in the source frame [rad] (x the downhill side): atan(shake_shear_ratio
  /// (1 - D / D_body) / sqrt(mouth aspect ratio)); see docs/flow_model.md.
  double bestShakeAngle() const;
  /// How well a shake along `direction` (container frame, any length) breaks arches at the current
  /// rotation: exp(-(alpha / w)^2), alpha the angle between the shake's line and the best one; 0..1.
  double shakeEfficiency(const Vec3& direction) const;
  /// Arch-breaking rate [1/s] under the world acceleration `acceleration` at the current rotation.
  double archBreakRate(const Vec3& acceleration) const;
  /// Arches forming per second of flow through this opening [1/s] (0 when D/d >= clog_free_ratio).
  double jamRate() const;
  /// Beverloo's discharge through this opening [kg/s] (the grain-scale trickle when D - k d <= d;
  /// 0 when grains are larger than the opening or for liquids).
  double beverlooRate() const;
  /// The inner geometry's volumes.
  const InnerVolume& volume() const;
  /// The parameters.
  const FlowModelParameters& parameters() const;
  /// Observation noise: a normal sample with std amount_noise from the model's noise stream (a
  /// child of the seed, so observing does not change the flow).
  double amountNoise();
  /// Observation noise: a normal sample with std flow_noise from the model's noise stream.
  double flowNoise();

private:
  double dischargeRate(double head) const;
  std::shared_ptr<const InnerVolume> volume_;
  ContainerModel container_;
  MaterialModel material_;
  FlowModelParameters parameters_;
  double fill_mass_ = 0.0;
  std::uint64_t seed_ = 0;
  RandomStream random_;  // the flow's own draws (jams, breaks)
  RandomStream noise_;   // observation noise
  double mass_ = 0.0, last_outflow_ = 0.0, total_outflow_ = 0.0, exit_speed_ = 0.0;
  bool jammed_ = false, flowing_ = false;
  bool releasing_ = false;  // a cohesive clump is breaking off
  double avalanche_ = 0.0;     // material above the lip an avalanche released, still to leave [kg]
  double excess_left_ = 0.0;   // material above the lip after the last step [kg]
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Vec3 lip_ = Vec3::Zero();
  double tilt_ = 0.0;       // angle of the container axis from the vertical at the last step [rad]
  // The granular surface: its inclination about the tipping axis (container frame) and the rotation
  // at which a horizontal surface would lie where it lies (rotation_ turned back by surface_angle_);
  // the volume queries (level, lip, head, centre of mass) use surface_rotation_.
  double surface_angle_ = 0.0;
  Vec3 tip_axis_ = Vec3::UnitY();
  Eigen::Matrix3d surface_rotation_ = Eigen::Matrix3d::Identity();
  double static_repose_ = 0.0, dynamic_repose_ = 0.0;
  // Constants of the container and material.
  double ratio_ = 0.0;      // D / d (infinite for liquids)
  double discharge_scale_ = 1.0;  // the material's calibrated factor on the discharge laws
  double best_angle_ = 0.0, selectivity_ = 1.0;
  // The level of the held volume at rotation_ (warm start and centre-of-mass cache).
  mutable double level_ = 0.0;
  mutable bool level_valid_ = false;
  mutable Vec3 com_ = Vec3::Zero();
  mutable bool com_valid_ = false;
};

}  // namespace decant
