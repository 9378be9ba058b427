#pragma once
// Where a poured stream lands (ours, issue 18 §5): the robot's estimate of its stream, which the
// pour planner aims inside the receiver's mouth. The
// stream leaves the lip along the mouth's outward normal: horizontally (the normal's horizontal
// part) while the mouth faces up, as over a weir; along the normal once it faces down, as from an
// inverted bottle. It then falls freely; it lands as a disc of width_share of the source's mouth
// opening (at least min_width), which should stay margin inside the receiver's mouth polygon.
// The simulator's truth has its own stream (sim/simulated_robot.hpp); this is what the robot
// believes, from what it is told.

#include "decant/core/pose.hpp"
#include "decant/model/container_model.hpp"

#include <Eigen/Core>

#include <vector>

namespace decant {

/// The robot's model of its stream's footprint (all ours).
struct StreamParameters {
  double width_share = 0.5;  ///< The footprint's width as a share of the source's mouth opening.
  double min_width = 0.005;  ///< ... and at least this [m] (a thin jet).
  double margin = 0.005;     ///< The footprint is kept this far inside the receiver's mouth [m].
};

/// Half the stream's width plus the margin: the radius of the disc kept inside the receiver [m].
double landingRadius(const StreamParameters& parameters, double mouth_opening);

/// The velocity of a stream leaving a mouth of outward normal `normal` (world, unit) at `speed`
/// [m/s]: horizontal along the normal's horizontal part while it faces up, along it facing down.
Vec3 streamVelocity(const Vec3& normal, double speed);

/// The horizontal point where a stream leaving `lip` (world) with `velocity` falls to height `z`
/// (the lip's own point when it starts below z).
Eigen::Vector2d ballisticLanding(const Vec3& lip, const Vec3& velocity, double z);

/// A container's mouth seen from above: its polygon in world xy, centroid and mean height.
struct MouthOutline {
  std::vector<Eigen::Vector2d> polygon; ///< World xy, in order.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(); ///< Vertex centroid, world xy.
  double height = 0.0;                  ///< Mean world height of the mouth points [m].

  /// The outline of `container`'s mouth at `pose`; throws InvalidArgument("container") for a mouth
  /// of fewer than 3 points.
  static MouthOutline of(const ContainerModel& container, const Pose& pose);
  /// How far a disc of `radius` at `point` stays inside the polygon: the distance from the point to
  /// the nearest edge less the radius, negative when the disc reaches outside (or the point lies
  /// outside: minus the distance plus the radius) [m].
  double clearance(const Eigen::Vector2d& point, double radius) const;
};

}  // namespace decant
