#pragma once
// Spreading-pattern planning (seed 001 §7.3, Fig. 20): the centre of the receiver's surface
// polygon, the main direction by PCA (of the polygon's area, so vertex density does not matter),
// a start point on the main line far from the centre inside the polygon, and a repeated
// single-cycle sine template along the main direction whose two amplitudes (first and second
// peak) are maximized for each cycle subject to every sample staying edge_margin inside the
// polygon. Reports how much of the polygon's area the pattern covers.

#include "decant/planners/plan_status.hpp"
#include "decant/planners/situation.hpp"

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <optional>
#include <vector>

namespace decant {

/// Named parameters of the spreading pattern (seed 001 §7.3 gives no values; these are ours).
struct SpreadingParameters {
  double cycle_length = 0.03;      ///< Template period along the main direction [m].
  int samples_per_cycle = 16;      ///< Samples of one template cycle.
  double edge_margin = 0.005;      ///< Samples stay this far inside the polygon [m].
  double stream_width = 0.02;      ///< Width of the material stream, for the covered fraction [m].
  int amplitude_iterations = 30;   ///< Bisection steps when maximizing each amplitude.
  double coverage_cell = 0.001;    ///< Grid cell for the covered-area estimate [m].
};

/// When a spreading plan must give up early. The planner is geometry, not optimization, but fine
/// parameters make it long (cycles x samples x bisection steps x polygon edges, and the coverage
/// grid), so it checks both between cycles and between pattern segments.
struct SpreadingLimits {
  std::optional<std::chrono::steady_clock::time_point> deadline; ///< Wall-clock limit.
  const std::atomic<bool>* cancel = nullptr; ///< Raised by another thread to stop.
};

/// A spreading pattern in the polygon's plane.
struct SpreadingPlan {
  /// Success; Infeasible when no cycle fits; TimedOut or Cancelled (no pattern) when a limit struck.
  PlanReport report;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();    ///< Area centroid of the polygon.
  /// Main direction (unit): major axis of the area's second moments, x (else y) component >= 0;
  /// +x when both moments are equal (circle, square).
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  /// Start of the pattern: the chord's end at the negative side of `direction`, edge_margin inside.
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  /// Per cycle: amplitudes of the first peak (left of `direction`) and of the second (right) [m].
  std::vector<Eigen::Vector2d> amplitudes;
  /// The samples in order: samples_per_cycle per cycle, the last cycle's end, then a straight tail
  /// to the chord's other end at the same spacing.
  std::vector<Eigen::Vector2d> points;
  double covered_fraction = 0.0;           ///< Share of the polygon's area within stream_width/2 of the pattern.
};

/// Plans a pattern over a simple polygon (counter-clockwise or clockwise; repeated consecutive or
/// closing points are dropped). Throws InvalidArgument ("polygon") for fewer than 3 points,
/// non-finite points, zero area or self-intersection, and ("parameters.FIELD") for bad parameters.
/// Infeasible when the chord (the main line's part edge_margin inside the polygon that holds the
/// centre, else its longest such part) is shorter than one cycle.
SpreadingPlan planSpreading(const std::vector<Eigen::Vector2d>& polygon, const SpreadingParameters& parameters = {},
                            const SpreadingLimits& limits = {});

/// The pattern over the receiver's mouth polygon (its container-frame x, y; the plan's 2-D fields
/// stay in that frame), with the points returned in the world at the mouth's mean height by
/// receiver_pose. Misuse names "situation.receiver.mouth" or "situation.receiver_pose".
SpreadingPlan planSpreading(const Situation& situation, std::vector<Vec3>& world_points,
                            const SpreadingParameters& parameters = {}, const SpreadingLimits& limits = {});

}  // namespace decant
