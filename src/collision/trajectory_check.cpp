#include "decant/collision/trajectory_check.hpp"

#include <limits>

namespace decant {

TrajectoryCheck checkTrajectory(CollisionScene& world, KinematicData& scratch, const JointTrajectory& trajectory,
                                const TrajectoryCheckOptions& options) {
  TrajectoryCheck report;
  // Checks one state; on a collision fills the report with the pair and depth of the deepest contact.
  const auto visit = [&](const Eigen::VectorXd& q, double opening, double t) {
    ++report.states_checked;
    if (!world.inCollision(q, opening)) return true;
    CollisionRequest request;
    request.contacts = true;
    request.max_contacts = std::numeric_limits<std::size_t>::max();
    const CollisionResult result = world.check(request);
    report.valid = false;
    report.first_invalid_time = t;
    const Contact* deepest = nullptr;
    for (const Contact& c : result.contacts)
      if (deepest == nullptr || c.depth > deepest->depth) deepest = &c;
    if (deepest != nullptr) {
      report.body_a = deepest->body_a;
      report.body_b = deepest->body_b;
      report.penetration_depth = deepest->depth;
    }
    return false;
  };
  forEachTrajectoryState(world.model(), scratch, trajectory, options, visit);
  return report;
}

}  // namespace decant
