#pragma once
// Named parameters of the grasp planner (seed 001 §7.2.1; REFERENCE §1 "grasp" row and text)
// and their table of names and ranges; defaults from REFERENCE §1 unless marked ours.

#include "decant/core/pose.hpp"
#include "decant/core/units.hpp"
#include "decant/learners/stack_parameters.hpp"
#include "decant/planners/parameter_table.hpp"

namespace decant {

/// Named parameters of the grasp planner.
struct GraspParameters {
  double pregrasp_factor = 1.5;        ///< Pre-grasp offset = factor * width back along the approach.
  double close_factor = 0.9;           ///< Commanded closing opening = factor * width.
  double approach_clearance = 0.02;    ///< Ours: opening while approaching = width + clearance (clamped to the gripper).
  double max_width = 0.08;             ///< Widest graspable cylinder [m].
  double offcentre_fraction = 0.2;     ///< A mouth offset beyond fraction * opening counts as off-centre.
  double offcentre_penalty = 2.0;      ///< Penalty offcentre_penalty * |angle| / pi, mouth vs pouring side.
  Vec3 pouring_side = -Vec3::UnitY();  ///< Pouring side in the grasp frame (the gripper's right, seed 001 §7.2.1 (1)).
  double wrist_penalty = 0.5;          ///< Penalty wrist_penalty * |angle| / pi, approach vs current wrist in xy.
  double max_tilt = deg2rad(45.0);     ///< Largest tilt of the approach from the horizontal [rad].
  double tilt_penalty = 3.0;           ///< Penalty tilt_penalty * |tilt| / pi.
  double min_margin = 0.03;            ///< Mouth-to-finger margin below this is invalid [m].
  double good_margin = 0.05;           ///< Margin below this costs (good - margin) / good [m].
  double margin_factor = 1.2;          ///< Container collision scale while planning.
  double max_approach_joint_step = 0.6;///< Ours: largest joint change between consecutive approach waypoints [rad].
  double min_base_clearance = 0.005;   ///< Ours: the hand stays this far above the container's base (the table) [m].
  double approach_speed = 0.05;        ///< Ours: tool speed of the approach motion [m/s].
  /// Ours: when the pre-grasp's IK solution nearest the current joints collides (an elbow on an
  /// obstacle or the table) or its approach fails, IK from this many fixed, spread-out arm
  /// configurations is tried as well (a redundant arm reaches the same pose another way).
  int arm_candidates = 8;
  double arm_penalty = 0.2;            ///< Ours: score penalty of a grasp reached only through one of those arm shapes.
  /// Ours: when the grasp's IK from the pre-grasp fails or jumps, the approach is followed in this
  /// many straight steps, each IK seeded from the one before.
  int approach_steps = 4;
  /// Ours (issue 18 §4), the rim family: the fingers straddle the wall at the mouth from above.
  double max_rim_tilt = deg2rad(30.0);  ///< The approach within this of straight down, leaning along the rim [rad].
  double rim_penalty = 0.3;            ///< Score penalty of a rim grasp (a thin wall held from above), so a valid body or handle grasp wins.
  double rim_approach_clearance = 0.012;///< Opening while approaching the rim = wall + this [m].
  double rim_pregrasp_clearance = 0.03;///< The pre-grasp's fingertips this far above the (inflated) rim [m].
  double rim_min_depth = 0.006;        ///< The rim at least this far below the tool point (the pads on the wall) [m].
  double rim_palm_clearance = 0.005;   ///< The rim stays this far below the fingers' root (the palm) [m].
  double rim_finger_clearance = 0.003; ///< The inner finger clears the mouth's far side by this [m].
  /// Stack constants: 1000 evaluations, sigma0 0.7 pi, init guess (3, [200, 4000]), db (3, 1000)
  /// (REFERENCE §1); ours: the tolerances (score changes below 1e-3 and steps below 0.02 rad or
  /// 0.02 of the height range mean nothing to a grasp), the 0.25 situation radius of warm starts
  /// and the patience of 60 evaluations.
  StackParameters stack{.max_evaluations = 1000, .sigma0 = 0.7 * kPi, .init_guess_num = 3, .init_guess_tries = 200,
                        .init_guess_more_tries = 4000, .db_search_num = 3, .max_db_search = 1000, .tolfun = 1e-3,
                        .tolx = 2e-2, .max_situation_distance = 0.25, .patience = 60};
};

/// GraspParameters by name, with the optimizer-stack constants as "stack.NAME".
const ParameterTable<GraspParameters>& graspParameterTable();

}  // namespace decant
