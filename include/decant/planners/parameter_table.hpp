#pragma once
// The planners' named parameters (DESIGN.md, after OMPL: a name, a range hint, the member it
// sets), one table per parameter struct. The planners check their parameters against these
// tables, and the service sets request parameters by name through the same tables, so a value a
// planner refuses is refused over gRPC with the same range, and a configuration file or a
// benchmark sweep can set any parameter without code.

#include "decant/learners/optimizer_stack.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/ompl_planner.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/regrasp_planner.hpp"
#include "decant/planners/spreading_planner.hpp"

#include <functional>
#include <string>
#include <vector>

namespace decant {

/// An interval with each end open or closed.
struct ParameterRange {
  double lo = 0.0;       ///< Lower end.
  double hi = 0.0;       ///< Upper end.
  bool lo_open = false;  ///< True when lo itself is outside.
  bool hi_open = false;  ///< True when hi itself is outside.

  /// True when value lies in the interval (never for NaN).
  bool contains(double value) const;
  /// "[lo, hi]", "(lo, hi]", ... for messages.
  std::string text() const;
};

/// [lo, hi].
ParameterRange closedRange(double lo, double hi);
/// (lo, hi].
ParameterRange leftOpenRange(double lo, double hi);
/// (lo, hi).
ParameterRange openRange(double lo, double hi);

/// One named parameter of a parameter struct T.
template <typename T>
struct NamedParameter {
  std::string name;                        ///< As configuration files and requests spell it.
  ParameterRange range;                    ///< Values outside are refused.
  bool integral = false;                   ///< True for integer (and boolean 0/1) members.
  std::function<double(const T&)> get;     ///< Reads the member.
  std::function<void(T&, double)> set;     ///< Writes the member (integers and booleans converted).
};

/// The named parameters of T, in a fixed order.
template <typename T>
using ParameterTable = std::vector<NamedParameter<T>>;

/// GraspParameters, with the optimizer-stack constants as "stack.NAME".
const ParameterTable<GraspParameters>& graspParameterTable();
/// PourParameters, with "stack.NAME".
const ParameterTable<PourParameters>& pourParameterTable();
/// RegraspParameters, with "stack.NAME".
const ParameterTable<RegraspParameters>& regraspParameterTable();
/// PathParameters (the Hermite path), with "stack.NAME".
const ParameterTable<PathParameters>& pathParameterTable();
/// OmplParameters (the joint-space fallback).
const ParameterTable<OmplParameters>& omplParameterTable();
/// SpreadingParameters.
const ParameterTable<SpreadingParameters>& spreadingParameterTable();

/// Throws InvalidArgument(prefix + name) for `value` outside `parameter`'s range, not finite, or
/// not an integer where one is needed.
template <typename T>
void requireParameterValue(const NamedParameter<T>& parameter, double value, const std::string& prefix);

/// Throws InvalidArgument(prefix + name) for the first member of `parameters` outside its range.
template <typename T>
void requireParameters(const T& parameters, const ParameterTable<T>& table, const std::string& prefix) {
  for (const NamedParameter<T>& p : table) requireParameterValue(p, p.get(parameters), prefix);
}

/// The range check behind requireParameterValue, for any table.
void requireInRange(const std::string& field, const ParameterRange& range, bool integral, double value);

template <typename T>
void requireParameterValue(const NamedParameter<T>& parameter, double value, const std::string& prefix) {
  requireInRange(prefix + parameter.name, parameter.range, parameter.integral, value);
}

}  // namespace decant
