#include "decant/planners/parameter_table.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

namespace decant {

namespace {

/// Most evaluations a planner's stack may be given: a bound on misuse, not a budget (the service
/// caps it lower, by its own limit).
constexpr double kMaxStackEvaluations = 1e9;
/// Longest OMPL time limit [s] (a day): a bound on misuse (the service caps it by its deadline limit).
constexpr double kMaxOmplTimeLimit = 86400.0;

std::string number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

/// The parameter `name`, member `member` of the struct T.
template <typename T, typename M>
NamedParameter<T> direct(std::string name, ParameterRange range, M T::*member) {
  NamedParameter<T> p;
  p.name = std::move(name);
  p.range = range;
  p.integral = !std::is_floating_point_v<M>;
  p.get = [member](const T& target) { return static_cast<double>(target.*member); };
  p.set = [member](T& target, double value) {
    if constexpr (std::is_same_v<M, bool>) target.*member = value != 0.0;
    else target.*member = static_cast<M>(value);
  };
  return p;
}

/// The optimizer-stack constants (REFERENCE §1 names), without a prefix.
const ParameterTable<StackParameters>& stackTable() {
  using S = StackParameters;
  static const ParameterTable<S> table = {
      direct("max_evaluations", closedRange(1, kMaxStackEvaluations), &S::max_evaluations),
      direct("sigma0", leftOpenRange(0, 10), &S::sigma0),
      direct("init_guess_num", closedRange(1, 1000), &S::init_guess_num),
      direct("init_guess_tries", closedRange(0, 1e6), &S::init_guess_tries),
      direct("init_guess_more_tries", closedRange(0, 1e6), &S::init_guess_more_tries),
      direct("db_search_num", closedRange(1, 1000), &S::db_search_num),
      direct("max_db_search", closedRange(0, 1e6), &S::max_db_search),
      direct("novelty", closedRange(0, 100), &S::novelty),
      direct("warm_sigma_factor", leftOpenRange(0, 10), &S::warm_sigma_factor),
      direct("cold_sigma_factor", leftOpenRange(0, 10), &S::cold_sigma_factor),
      direct("tolfun", closedRange(0, 1), &S::tolfun),
      direct("tolx", closedRange(0, 1), &S::tolx),
      direct("max_situation_distance", leftOpenRange(0, std::numeric_limits<double>::infinity()),
             &S::max_situation_distance),
      direct("patience", closedRange(0, 1e6), &S::patience),
  };
  return table;
}

/// `table` followed by the stack constants of T::*stack as "stack.NAME".
template <typename T>
ParameterTable<T> withStack(ParameterTable<T> table, StackParameters T::*stack) {
  for (const NamedParameter<StackParameters>& s : stackTable()) {
    NamedParameter<T> p;
    p.name = "stack." + s.name;
    p.range = s.range;
    p.integral = s.integral;
    p.get = [stack, get = s.get](const T& target) { return get(target.*stack); };
    p.set = [stack, set = s.set](T& target, double value) { set(target.*stack, value); };
    table.push_back(std::move(p));
  }
  return table;
}

}  // namespace

bool ParameterRange::contains(double value) const {
  return (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
}

std::string ParameterRange::text() const {
  std::string out(1, lo_open ? '(' : '[');
  out += number(lo);
  out += ", ";
  out += number(hi);
  out += hi_open ? ')' : ']';
  return out;
}

ParameterRange closedRange(double lo, double hi) { return {lo, hi, false, false}; }
ParameterRange leftOpenRange(double lo, double hi) { return {lo, hi, true, false}; }
ParameterRange openRange(double lo, double hi) { return {lo, hi, true, true}; }

void requireInRange(const std::string& field, const ParameterRange& range, bool integral, double value) {
  const char* argument = field.c_str();
  // Infinity passes only where the range holds it (max_situation_distance's default).
  require(std::isfinite(value) || range.contains(value), argument, "must be finite");
  require(range.contains(value), argument, "must be within " + range.text() + ", got " + number(value));
  if (integral) require(value == std::floor(value), argument, "must be an integer, got " + number(value));
}

const ParameterTable<GraspParameters>& graspParameterTable() {
  using G = GraspParameters;
  static const ParameterTable<G> table = withStack<G>(
      {
          direct("pregrasp_factor", leftOpenRange(0, 10), &G::pregrasp_factor),
          direct("close_factor", leftOpenRange(0, 1), &G::close_factor),
          direct("approach_clearance", closedRange(0, 0.2), &G::approach_clearance),
          direct("max_width", leftOpenRange(0, 1), &G::max_width),
          direct("offcentre_fraction", closedRange(0, 1), &G::offcentre_fraction),
          direct("offcentre_penalty", closedRange(0, 100), &G::offcentre_penalty),
          direct("wrist_penalty", closedRange(0, 100), &G::wrist_penalty),
          direct("max_tilt", closedRange(0, kPi / 2), &G::max_tilt),
          direct("tilt_penalty", closedRange(0, 100), &G::tilt_penalty),
          direct("min_margin", closedRange(0, 0.5), &G::min_margin),
          direct("good_margin", leftOpenRange(0, 0.5), &G::good_margin),
          direct("margin_factor", closedRange(1, 3), &G::margin_factor),
          direct("max_approach_joint_step", leftOpenRange(0, kPi), &G::max_approach_joint_step),
          direct("min_base_clearance", closedRange(0, 0.5), &G::min_base_clearance),
          direct("approach_speed", leftOpenRange(0, 2), &G::approach_speed),
      },
      &G::stack);
  return table;
}

const ParameterTable<PourParameters>& pourParameterTable() {
  using P = PourParameters;
  static const ParameterTable<P> table = withStack<P>(
      {
          direct("min_ratio", closedRange(0, 1), &P::min_ratio),
          direct("max_ratio", closedRange(0, 1), &P::max_ratio),
          direct("raise", closedRange(0, 0.5), &P::raise),
          direct("prepour_height", closedRange(0, 1), &P::prepour_height),
          direct("max_forward_angle", closedRange(0, kPi), &P::max_forward_angle),
          direct("forward_penalty", closedRange(0, 100), &P::forward_penalty),
          direct("max_gripper_angle", closedRange(0, kPi), &P::max_gripper_angle),
          direct("gripper_penalty", closedRange(0, 100), &P::gripper_penalty),
          direct("margin_factor", closedRange(1, 3), &P::margin_factor),
          direct("max_lowering_joint_step", leftOpenRange(0, kPi), &P::max_lowering_joint_step),
          direct("lowering_speed", leftOpenRange(0, 2), &P::lowering_speed),
          direct("max_extra_raise", closedRange(0, 0.5), &P::max_extra_raise),
          direct("extra_raise_step", leftOpenRange(0, 0.5), &P::extra_raise_step),
          direct("extra_raise_penalty", closedRange(0, 1000), &P::extra_raise_penalty),
      },
      &P::stack);
  return table;
}

const ParameterTable<RegraspParameters>& regraspParameterTable() {
  using R = RegraspParameters;
  static const ParameterTable<R> table = withStack<R>(
      {
          direct("max_shift", leftOpenRange(0, 0.5), &R::max_shift),
          direct("lift_height", closedRange(0, 1), &R::lift_height),
          direct("withdraw_factor", closedRange(0, 10), &R::withdraw_factor),
          direct("grasp_clearance", closedRange(0, 0.2), &R::grasp_clearance),
      },
      &R::stack);
  return table;
}

const ParameterTable<PathParameters>& pathParameterTable() {
  using P = PathParameters;
  static const ParameterTable<P> table = withStack<P>(
      {
          direct("samples", closedRange(2, 1000), &P::samples),
          direct("margin_factor", closedRange(1, 3), &P::margin_factor),
          direct("via_distance_unit", leftOpenRange(0, 10), &P::via_distance_unit),
          direct("max_joint_step", leftOpenRange(0, kPi), &P::max_joint_step),
          direct("midpoint_joint_step", leftOpenRange(0, kPi), &P::midpoint_joint_step),
          direct("tool_speed", leftOpenRange(0, 2), &P::tool_speed),
          direct("speed_scale", leftOpenRange(0, 1), &P::speed_scale),
          direct("joint_speed", leftOpenRange(0, 10), &P::joint_speed),
          direct("min_segment_time", leftOpenRange(0, 1), &P::min_segment_time),
          direct("min_distance", leftOpenRange(0, 0.1), &P::min_distance),
          direct("near_vertical_cosine", openRange(0, 1), &P::near_vertical_cosine),
          direct("target_ik_attempts", closedRange(1, 1000), &P::target_ik_attempts),
          direct("sample_ik_attempts", closedRange(1, 100), &P::sample_ik_attempts),
          direct("dense_check_candidates", closedRange(1, 100), &P::dense_check_candidates),
          direct("candidate_spacing", closedRange(0, 10), &P::candidate_spacing),
          direct("straight_line_first", closedRange(0, 1), &P::straight_line_first),
      },
      &P::stack);
  return table;
}

const ParameterTable<OmplParameters>& omplParameterTable() {
  using O = OmplParameters;
  static const ParameterTable<O> table = {
      direct("time_limit", leftOpenRange(0, kMaxOmplTimeLimit), &O::time_limit),
      direct("range", closedRange(0, 10), &O::range),
      direct("max_joint_step", leftOpenRange(0, 1), &O::max_joint_step),
      direct("max_tool_step", leftOpenRange(0, 0.1), &O::max_tool_step),
      direct("simplify_fraction", closedRange(0, 1), &O::simplify_fraction),
      direct("shortcut_attempts", closedRange(0, 100000), &O::shortcut_attempts),
      direct("shortcut_clearance", closedRange(0, 0.1), &O::shortcut_clearance),
      direct("joint_speed", leftOpenRange(0, 10), &O::joint_speed),
      direct("speed_scale", leftOpenRange(0, 1), &O::speed_scale),
  };
  return table;
}

const ParameterTable<SpreadingParameters>& spreadingParameterTable() {
  using S = SpreadingParameters;
  static const ParameterTable<S> table = {
      direct("cycle_length", leftOpenRange(0, 1), &S::cycle_length),
      direct("samples_per_cycle", closedRange(4, 1000), &S::samples_per_cycle),
      direct("edge_margin", closedRange(0, 0.5), &S::edge_margin),
      direct("stream_width", leftOpenRange(0, 1), &S::stream_width),
      direct("amplitude_iterations", closedRange(1, 200), &S::amplitude_iterations),
      direct("coverage_cell", closedRange(1e-4, 0.1), &S::coverage_cell),
  };
  return table;
}

}  // namespace decant
