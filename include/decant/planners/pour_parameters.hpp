#pragma once
// Named parameters of the pouring-location planner (seed 001 §7.2.2; REFERENCE §1 "pouring
// location" row and text) and their table; defaults from REFERENCE §1 unless marked ours.

#include "decant/core/units.hpp"
#include "decant/learners/stack_parameters.hpp"
#include "decant/planners/parameter_table.hpp"

#include <Eigen/Core>

namespace decant {

/// Named parameters of the pouring-location planner.
struct PourParameters {
  Eigen::Vector2d source_window{-kPi, kPi};   ///< Angle window on the source mouth [rad].
  Eigen::Vector2d receiver_window{-kPi, kPi}; ///< Angle window on the receiver mouth [rad].
  double min_ratio = 0.1;                ///< Edge-to-centre ratio bounds.
  double max_ratio = 0.5;                ///< See min_ratio.
  double raise = 0.03;                   ///< Pouring location above the receiver's mouth [m].
  double prepour_height = 0.12;          ///< Pre-pour location above the pouring location [m].
  double max_forward_angle = deg2rad(70.0); ///< Tipping axis vs the robot's forward x axis, at most [rad].
  double forward_penalty = 0.5;          ///< Penalty per radian of that angle.
  double max_gripper_angle = deg2rad(45.0); ///< Source tipping axis vs the gripper's approach axis, at most [rad].
  double gripper_penalty = 1.0;          ///< Penalty per radian of that angle.
  /// Ours (issue 18 §3-4): the source may also tip about the fingers' closing axis (a wrist pitch,
  /// as a kettle held by its handle pours from the spout ahead of the hand); the gripper angle is
  /// then the smaller of the two. The pouring procedure sets it for a handle grasp.
  bool tip_about_closing_axis = false;
  /// Ours (issue 18 §4): the source may also tip about the tool axis across the approach and the
  /// closing axes, over the lip on the mouth's far side from the fingers (a bowl held at its rim
  /// tipped away from the hand; the stream leaves the fingers dry). The procedure sets it for a
  /// rim grasp.
  bool tip_away_from_fingers = false;
  double margin_factor = 1.15;           ///< Container collision scale while planning.
  double max_lowering_joint_step = 0.6;  ///< Ours: largest joint change between pre-pour and pour [rad].
  double lowering_speed = 0.05;          ///< Ours: tool speed from pre-pour down to the pour location [m/s].
  double max_extra_raise = 0.08;         ///< Ours: the pour pose may rise this much more when the source would touch the receiver [m].
  double extra_raise_step = 0.02;        ///< Ours: in steps of this [m].
  double extra_raise_penalty = 2.0;      ///< Ours: score penalty per metre of extra raise.
  /// Ours: the stream's footprint where it lands, as a share of the source's mouth opening (the
  /// simulator's default form; a wide mouth pours a wide stream) ...
  double stream_width_share = 0.5;
  double min_stream_width = 0.005;       ///< Ours: ... and at least this wide [m] (a thin jet).
  /// Ours: the stream's horizontal speed off the lip [m/s]: Torricelli's sqrt(2 g h) at a 5 mm head
  /// over the lip; it carries the landing point sqrt(2 drop / g) times this towards the receiver's far side.
  double stream_exit_speed = 0.3;
  double landing_margin = 0.005;         ///< Ours: the landing footprint kept this far inside the receiver's mouth [m].
  /// Stack constants: 1000 evaluations, sigma0 0.5 pi, init guess (5, [200, 1000]), db (5, 1000)
  /// (REFERENCE §1); ours: the tolerances, the 0.25 situation radius of warm starts and the
  /// patience of 60 evaluations.
  StackParameters stack{.max_evaluations = 1000, .sigma0 = 0.5 * kPi, .init_guess_num = 5, .init_guess_tries = 200,
                        .init_guess_more_tries = 1000, .db_search_num = 5, .max_db_search = 1000, .tolfun = 1e-3,
                        .tolx = 1e-2, .max_situation_distance = 0.25, .patience = 60};
};

/// PourParameters by name (the two windows are not named parameters), with "stack.NAME".
const ParameterTable<PourParameters>& pourParameterTable();

}  // namespace decant
