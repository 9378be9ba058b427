#include "decant/planners/ompl_parameters.hpp"

namespace decant {

namespace {

/// Longest OMPL time limit [s] (a day): a bound on misuse (the service caps it by its deadline limit).
constexpr double kMaxOmplTimeLimit = 86400.0;

}  // namespace

const ParameterTable<OmplParameters>& omplParameterTable() {
  using O = OmplParameters;
  static const ParameterTable<O> table = {
      namedParameter("time_limit", leftOpenRange(0, kMaxOmplTimeLimit), &O::time_limit),
      namedParameter("range", closedRange(0, 10), &O::range),
      namedParameter("max_joint_step", leftOpenRange(0, 1), &O::max_joint_step),
      namedParameter("max_tool_step", leftOpenRange(0, 0.1), &O::max_tool_step),
      namedParameter("simplify_fraction", closedRange(0, 1), &O::simplify_fraction),
      namedParameter("shortcut_attempts", closedRange(0, 100000), &O::shortcut_attempts),
      namedParameter("shortcut_clearance", closedRange(0, 0.1), &O::shortcut_clearance),
      namedParameter("joint_speed", leftOpenRange(0, 10), &O::joint_speed),
      namedParameter("speed_scale", leftOpenRange(0, 1), &O::speed_scale),
      namedParameter("joint_acceleration", leftOpenRange(0, 1000), &O::joint_acceleration),
  };
  return table;
}

void requireOmplParameters(const OmplParameters& parameters, bool needs_time_limit, const std::string& prefix) {
  for (const NamedParameter<OmplParameters>& parameter : omplParameterTable())
    if (needs_time_limit || parameter.name != "time_limit") requireParameterValue(parameter, parameter.get(parameters), prefix);
}

}  // namespace decant
