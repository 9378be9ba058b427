#pragma once
// Named parameters of the Hermite path planner (seed 001 §7.2.3; REFERENCE §1 "path" row and
// text) and their table; defaults from REFERENCE §1 unless marked ours.

#include "decant/core/units.hpp"
#include "decant/learners/stack_parameters.hpp"
#include "decant/planners/parameter_table.hpp"

namespace decant {

/// Cosine of the angle between the straight line and the world vertical above which the line
/// counts as vertical, so the plane at angle 0 contains the world x axis instead of the vertical (ours).
inline constexpr double kPathNearVerticalCosine = 0.99;

/// Named parameters of the Hermite path planner.
struct PathParameters {
  int samples = 20;                 ///< Sample intervals along the spline (REFERENCE §1: 20 sample points).
  double margin_factor = 1.1;       ///< Container collision scale while planning (REFERENCE §1: 1.1).
  double fallback_container_clearance = 0.005; ///< Ours: the joint-space fallback keeps source and receiver this far from everything when its start and goal allow it [m] (perception error, issue 19 §2).
  double via_distance_unit = 1.0 / 3.0; ///< Ours: a via distance of 1 is this fraction of the straight distance.
  double max_joint_step = 0.35;     ///< Ours: largest change of any joint between consecutive samples [rad].
  double midpoint_joint_step = 0.03; ///< Ours: also check the midpoint of consecutive samples a joint moves more than this apart [rad].
  double tool_speed = 0.15;         ///< Ours: timing, tool speed along the spline [m/s].
  double speed_scale = 0.5;         ///< Ours: timing, fraction of each joint's velocity limit at most.
  double joint_speed = 0.5;         ///< Ours: timing, joint speed used where the URDF gives no limit [rad/s].
  /// Timing: largest acceleration of any arm joint [rad/s^2 or m/s^2], from rest to rest
  /// (limitAccelerations). URDF gives none; ours, below every shipped arm's drives (Universal Robots'
  /// default joint acceleration is 1.4 rad/s^2 = 80 deg/s^2, Franka's limits are 7.5-20 rad/s^2), so
  /// a drive's effort limit holds (docs/physics_simulator.md).
  double joint_acceleration = 2.0;
  double min_segment_time = 1e-3;   ///< Ours: timing, shortest time between two samples [s] (times strictly increase).
  double min_distance = 1e-4;       ///< Ours: below this straight distance [m] the path only turns the tool (score 1).
  double near_vertical_cosine = kPathNearVerticalCosine; ///< See kPathNearVerticalCosine.
  int target_ik_attempts = 50;      ///< Ours: IK attempts for the target check before NO_IK_SOLUTION is reported.
  /// Ours: IK attempts per spline sample (Newton and SLSQP from the predicted seed); a random
  /// restart could only land on a discontinuous solution, which the joint-jump test rejects anyway.
  int sample_ik_attempts = 2;
  /// Ours: valid splines re-checked densely at most, best first, when the best fails the dense
  /// checks (the optimizer sees only the samples, and may graze an obstacle between them).
  int dense_check_candidates = 5;
  /// Ours: parameters closer than this (Euclidean) to a candidate already tried are not tried again.
  double candidate_spacing = 0.1;
  /// Ours: evaluate the straight line (x0 = 0 of REFERENCE §1) first and, when it is valid and not
  /// poisoned, skip the stack: its score 1 is the largest any spline can reach.
  bool straight_line_first = true;
  /// Stack constants: 200 evaluations, sigma0 0.25 pi, init guess (5, [100, 2000]), db (5, 200)
  /// (REFERENCE §1); ours: the tolerances, the 0.25 situation radius of warm starts and the
  /// patience of 40 evaluations (five generations).
  StackParameters stack{.max_evaluations = 200, .sigma0 = 0.25 * kPi, .init_guess_num = 5, .init_guess_tries = 100,
                        .init_guess_more_tries = 2000, .db_search_num = 5, .max_db_search = 200, .tolfun = 1e-3,
                        .tolx = 2e-2, .max_situation_distance = 0.25, .patience = 40};
};

/// PathParameters (the Hermite path) by name, with "stack.NAME".
const ParameterTable<PathParameters>& pathParameterTable();

}  // namespace decant
