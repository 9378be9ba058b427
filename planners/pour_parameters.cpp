#include "decant/planners/pour_parameters.hpp"

#include "decant/core/units.hpp"

namespace decant {

const ParameterTable<PourParameters>& pourParameterTable() {
  using P = PourParameters;
  static const ParameterTable<P> table = withStackParameters<P>(
      {
          namedParameter("min_ratio", closedRange(0, 1), &P::min_ratio),
          namedParameter("max_ratio", closedRange(0, 1), &P::max_ratio),
          namedParameter("raise", closedRange(0, 0.5), &P::raise),
          namedParameter("prepour_height", closedRange(0, 1), &P::prepour_height),
          namedParameter("max_forward_angle", closedRange(0, kPi), &P::max_forward_angle),
          namedParameter("forward_penalty", closedRange(0, 100), &P::forward_penalty),
          namedParameter("max_gripper_angle", closedRange(0, kPi), &P::max_gripper_angle),
          namedParameter("gripper_penalty", closedRange(0, 100), &P::gripper_penalty),
          namedParameter("margin_factor", closedRange(1, 3), &P::margin_factor),
          namedParameter("max_lowering_joint_step", leftOpenRange(0, kPi), &P::max_lowering_joint_step),
          namedParameter("lowering_speed", leftOpenRange(0, 2), &P::lowering_speed),
          namedParameter("max_extra_raise", closedRange(0, 0.5), &P::max_extra_raise),
          namedParameter("extra_raise_step", leftOpenRange(0, 0.5), &P::extra_raise_step),
          namedParameter("extra_raise_penalty", closedRange(0, 1000), &P::extra_raise_penalty),
          namedParameter("stream_width_share", closedRange(0, 1), &P::stream_width_share),
          namedParameter("min_stream_width", closedRange(0, 0.5), &P::min_stream_width),
          namedParameter("stream_exit_speed", closedRange(0, 10), &P::stream_exit_speed),
          namedParameter("landing_margin", closedRange(0, 0.5), &P::landing_margin),
      },
      &P::stack);
  return table;
}

}  // namespace decant
