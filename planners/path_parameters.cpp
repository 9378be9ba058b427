#include "decant/planners/path_parameters.hpp"

#include "decant/core/units.hpp"

namespace decant {

const ParameterTable<PathParameters>& pathParameterTable() {
  using P = PathParameters;
  static const ParameterTable<P> table = withStackParameters<P>(
      {
          namedParameter("samples", closedRange(2, 1000), &P::samples),
          namedParameter("margin_factor", closedRange(1, 3), &P::margin_factor),
          namedParameter("fallback_container_clearance", closedRange(0, 0.05), &P::fallback_container_clearance),
          namedParameter("via_distance_unit", leftOpenRange(0, 10), &P::via_distance_unit),
          namedParameter("max_joint_step", leftOpenRange(0, kPi), &P::max_joint_step),
          namedParameter("midpoint_joint_step", leftOpenRange(0, kPi), &P::midpoint_joint_step),
          namedParameter("tool_speed", leftOpenRange(0, 2), &P::tool_speed),
          namedParameter("speed_scale", leftOpenRange(0, 1), &P::speed_scale),
          namedParameter("joint_acceleration", leftOpenRange(0, 1000), &P::joint_acceleration),
          namedParameter("joint_speed", leftOpenRange(0, 10), &P::joint_speed),
          namedParameter("min_segment_time", leftOpenRange(0, 1), &P::min_segment_time),
          namedParameter("min_distance", leftOpenRange(0, 0.1), &P::min_distance),
          namedParameter("near_vertical_cosine", openRange(0, 1), &P::near_vertical_cosine),
          namedParameter("target_ik_attempts", closedRange(1, 1000), &P::target_ik_attempts),
          namedParameter("sample_ik_attempts", closedRange(1, 100), &P::sample_ik_attempts),
          namedParameter("dense_check_candidates", closedRange(1, 100), &P::dense_check_candidates),
          namedParameter("candidate_spacing", closedRange(0, 10), &P::candidate_spacing),
          namedParameter("straight_line_first", closedRange(0, 1), &P::straight_line_first),
      },
      &P::stack);
  return table;
}

}  // namespace decant
