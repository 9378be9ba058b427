#include "decant/planners/grasp_parameters.hpp"

#include "decant/core/units.hpp"

namespace decant {

const ParameterTable<GraspParameters>& graspParameterTable() {
  using G = GraspParameters;
  static const ParameterTable<G> table = withStackParameters<G>(
      {
          namedParameter("pregrasp_factor", leftOpenRange(0, 10), &G::pregrasp_factor),
          namedParameter("close_factor", leftOpenRange(0, 1), &G::close_factor),
          namedParameter("approach_clearance", closedRange(0, 0.2), &G::approach_clearance),
          namedParameter("max_width", leftOpenRange(0, 1), &G::max_width),
          namedParameter("offcentre_fraction", closedRange(0, 1), &G::offcentre_fraction),
          namedParameter("offcentre_penalty", closedRange(0, 100), &G::offcentre_penalty),
          namedParameter("wrist_penalty", closedRange(0, 100), &G::wrist_penalty),
          namedParameter("max_tilt", closedRange(0, kPi / 2), &G::max_tilt),
          namedParameter("tilt_penalty", closedRange(0, 100), &G::tilt_penalty),
          namedParameter("min_margin", closedRange(0, 0.5), &G::min_margin),
          namedParameter("good_margin", leftOpenRange(0, 0.5), &G::good_margin),
          namedParameter("margin_factor", closedRange(1, 3), &G::margin_factor),
          namedParameter("max_approach_joint_step", leftOpenRange(0, kPi), &G::max_approach_joint_step),
          namedParameter("min_base_clearance", closedRange(0, 0.5), &G::min_base_clearance),
          namedParameter("approach_speed", leftOpenRange(0, 2), &G::approach_speed),
          namedParameter("arm_candidates", closedRange(0, 64), &G::arm_candidates),
          namedParameter("arm_penalty", closedRange(0, 100), &G::arm_penalty),
          namedParameter("approach_steps", closedRange(1, 64), &G::approach_steps),
          namedParameter("max_rim_tilt", closedRange(0, kPi / 2), &G::max_rim_tilt),
          namedParameter("rim_penalty", closedRange(0, 100), &G::rim_penalty),
          namedParameter("rim_approach_clearance", closedRange(0, 0.2), &G::rim_approach_clearance),
          namedParameter("rim_pregrasp_clearance", closedRange(0, 0.5), &G::rim_pregrasp_clearance),
          namedParameter("rim_min_depth", closedRange(0, 0.2), &G::rim_min_depth),
          namedParameter("rim_palm_clearance", closedRange(0, 0.2), &G::rim_palm_clearance),
          namedParameter("rim_finger_clearance", closedRange(0, 0.2), &G::rim_finger_clearance),
      },
      &G::stack);
  return table;
}

}  // namespace decant
