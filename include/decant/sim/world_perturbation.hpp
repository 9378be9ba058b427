#pragma once
// The world unlike the robot's belief (issue 19 §2): the simulator's truth drawn from a documented
// perturbation of what the robot is told. The robot plans and pours from the told situation,
// material and fill; the simulator runs the perturbed ones.
//
// The perturbation (every draw from the caller's stream, in the order listed):
// - poses of the source and the receiver (perception error): a normal horizontal offset of std
//   position_sigma on each of x and y, a normal turn about the vertical of std yaw_sigma; both
//   still stand on the table (z, roll and pitch unchanged, as a perception system that finds the
//   table plane exactly would report);
// - dimensions of both containers: radial and vertical changes uniform in +-dimension, applied as
//   scale factors about the container frame (resizedContainer);
// - the fill: the told fill times a factor uniform in 1 +- fill, at most the true capacity;
// - the material: bulk density, friction and (liquids) viscosity each times 1 +- material, uniform;
// - the flow model's constants (weir discharge, Beverloo's C): each times 1 +- flow_constants;
// - the receiver's scale: a constant bias uniform in +-scale_bias and a first-order lag of
//   scale_lag seconds (not drawn).
// With every spread at 0 (PerturbationParameters::none()) the truth is what the robot is told.

#include "decant/core/random.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/sim/flow_model.hpp"

namespace decant {

/// The spreads of the perturbation (the header comment); issue 19 §2's figures, ours where marked.
struct PerturbationParameters {
  double position_sigma = 0.005;         ///< Std of each horizontal pose offset [m] (issue 19 §2: 5 mm).
  double yaw_sigma = 0.03490658503988659;///< Std of the turn about the vertical [rad] (issue 19 §2: 2 deg).
  double dimension = 0.002;              ///< Largest radial and vertical change of a container [m] (issue 19 §2: +-2 mm).
  double fill = 0.25;                    ///< Largest relative change of the fill (issue 19 §2: +-25 %).
  double material = 0.30;                ///< Largest relative change of density, friction, viscosity (issue 19 §2: +-30 %).
  double flow_constants = 0.30;          ///< Largest relative change of the flow model's discharge constants (issue 19 §2: +-30 %).
  double scale_bias = 0.01;              ///< Ours: largest constant bias of the receiver's scale [kg].
  double scale_lag = 0.2;                ///< First-order lag of the receiver's scale [s] (issue 19 §2: 0.2 s).
  /// No perturbation at all: the truth is what the robot is told, scale bias and lag included (0).
  static PerturbationParameters none();
};

/// The simulator's truth of one trial.
struct TrueWorld {
  Situation situation;          ///< Where the containers really stand, and their real dimensions.
  MaterialModel material;       ///< The real material.
  double fill = 0.0;            ///< The real fill [kg].
  FlowModelParameters flow;     ///< The real flow constants.
  double scale_bias = 0.0;      ///< The scale's bias [kg].
  double scale_lag = 0.0;       ///< The scale's lag [s].
};

/// `container` with its horizontal extents grown by `radial` [m] and its vertical ones by
/// `vertical` [m], as scale factors about the container frame's origin: 1 + radial / R and
/// 1 + vertical / H, R the largest horizontal distance of the collision bounding box from the axis,
/// H its height. Collision shapes (sizes along their own axes, and origins), the mouth, the
/// graspable cylinder, the inner geometry and the bounding box all follow. Throws InvalidArgument
/// ("radial", "vertical") when a factor would not stay positive or a value is not finite.
ContainerModel resizedContainer(const ContainerModel& container, double radial, double vertical);

/// Draws the truth of a trial from what the robot is told (`told`, `material`, `fill` [kg], the
/// flow constants `flow`) with `parameters`' spreads, from `random`. Throws InvalidArgument naming
/// "parameters.FIELD" for a negative or non-finite spread, or one of 1 or more for a relative one.
TrueWorld perturbWorld(const Situation& told, const MaterialModel& material, double fill,
                       const FlowModelParameters& flow, const PerturbationParameters& parameters,
                       RandomStream& random);

}  // namespace decant
