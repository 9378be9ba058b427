#pragma once
// Dense re-checking of a timed joint trajectory in a collision world (either of the two: the same
// sampling and the same report, so the planning world's check and the validation world's agree on
// what they look at and differ only in the checker underneath).

#include "decant/collision/collision_scene.hpp"
#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/kinematics/trajectory_sampling.hpp"

#include <cstddef>
#include <string>

namespace decant {

/// The first problem found along a trajectory, or that there was none.
struct TrajectoryCheck {
  bool valid = true;                ///< False when some state collides.
  double first_invalid_time = 0.0;  ///< [s] of the first colliding sample.
  std::string body_a, body_b;       ///< The deepest colliding pair at that time.
  double penetration_depth = 0.0;   ///< Depth of that pair's deepest contact [m].
  std::size_t states_checked = 0;   ///< Interpolated states checked.
};

/// Visits the trajectory's states densely (forEachTrajectoryState) in `world`, stopping at the first
/// colliding one; `scratch` is a kinematic workspace of world.model() for the sampling. Leaves the
/// world at the last state visited. Throws InvalidArgument as forEachTrajectoryState does.
TrajectoryCheck checkTrajectory(CollisionScene& world, KinematicData& scratch, const JointTrajectory& trajectory,
                                const TrajectoryCheckOptions& options = {});

}  // namespace decant
