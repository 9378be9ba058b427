#pragma once
// Named parameters of the joint-space fallback (OMPL's RRTConnect; seed 001 §7.3) and their
// table; all ours unless marked.

#include "decant/core/units.hpp"
#include "decant/planners/parameter_table.hpp"

#include <string>

namespace decant {

/// Named parameters of the joint-space fallback.
struct OmplParameters {
  double time_limit = 1.0;           ///< Planning time when the termination has no deadline [s].
  double range = 0.0;                ///< RRTConnect step in joint space [rad]; 0 lets OMPL choose.
  double max_joint_step = deg2rad(1.0); ///< Motion check resolution per joint [rad] (the validation world's 1 deg).
  double max_tool_step = 0.005;      ///< Motion check resolution of the tool [m] (the validation world's 5 mm).
  double simplify_fraction = 0.3;    ///< Share of the remaining time spent simplifying and shortcutting (a safety net).
  int shortcut_attempts = 100;       ///< Random shortcuts tried; this budget binds before the time, so answers depend on the seed only.
  /// Distance every shortcut keeps from non-allowed bodies in the planning world [m]: shortcuts otherwise
  /// graze obstacles, where states between the checked ones (or the other engine) touch by ~0.1 mm.
  double shortcut_clearance = 0.002;
  double joint_speed = 0.5;          ///< Timing: joint speed limit used when the URDF gives none [rad/s].
  double speed_scale = 0.5;          ///< Timing: fraction of each joint's velocity limit used.
  /// Timing: largest acceleration of any arm joint [rad/s^2 or m/s^2], from rest to rest
  /// (limitAccelerations). URDF gives none; ours, below every shipped arm's drives (Universal Robots'
  /// default joint acceleration is 1.4 rad/s^2 = 80 deg/s^2, Franka's limits are 7.5-20 rad/s^2), so
  /// a drive's effort limit holds (docs/physics_simulator.md).
  double joint_acceleration = 2.0;
};

/// OmplParameters by name.
const ParameterTable<OmplParameters>& omplParameterTable();

/// Checks `parameters` against omplParameterTable(), naming a field as PREFIX + name; time_limit
/// only when `needs_time_limit` (a query with a deadline plans until the deadline instead).
void requireOmplParameters(const OmplParameters& parameters, bool needs_time_limit, const std::string& prefix);

}  // namespace decant
