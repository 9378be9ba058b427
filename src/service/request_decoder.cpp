#include "decant/service/request_decoder.hpp"

#include "decant/core/error.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/planners/parameter_table.hpp"
#include "decant/service/client_text.hpp"

#include "message_walk.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

// Every check runs before the data it guards is iterated or copied: repeated fields are measured
// against the limits first, strings before they are looked up, so a fuzzed request costs at most
// what its (gRPC-bounded) byte size allows. Field paths use the proto field names.

namespace decant {
namespace {

/// |ReportOutcome.score| at most: planners' scores are of order one (penalties included); a
/// larger one is no score a planner gave.
constexpr double kMaxOutcomeScore = 1e6;
/// Tolerance of a quaternion's norm (planning.proto, Quaternion).
constexpr double kQuaternionTolerance = 1e-6;
/// Slack of joint limits and the gripper range for values that went through a float round trip.
constexpr double kLimitSlack = 1e-9;
/// Names the planners give their own bodies; an obstacle may not take them.
const char* const kReservedNames[] = {"table", "source", "receiver", "source_put", "receiver_true"};
/// Largest nesting of an inline YAML document (yaml-cpp parses recursively).
constexpr int kMaxYamlNesting = 64;
/// Spreading over a polygon: at most this many coverage cells and template cycles across its
/// bounding box, so that a huge polygon with a fine grid cannot exhaust memory.
constexpr double kMaxCoverageCells = 4e7;
constexpr double kMaxCycles = 1e5;
/// Spreading: at most this many pattern points (cycles times samples_per_cycle; 16 MB).
constexpr double kMaxPatternPoints = 1e6;
/// Spreading: at most this many elementary steps of the planner (polygon-edge tests of the amplitude
/// bisection, grid cells visited by the coverage estimate; planners/spreading_planner.cpp): 1e9 of
/// the bisection's took 2 s on one core of the development machine, and the estimate of the
/// coverage's is pessimistic. The planner also stops at the deadline; the bound keeps the work finite.
constexpr double kMaxSpreadingSteps = 1e9;
/// |value| of a continuous joint at most [rad] (about 16 turns either way): beyond it a value is
/// no joint reading, and interpolating from it would cost the planners without bound.
constexpr double kMaxContinuousJoint = 100.0;
/// SimulatePour defaults and bounds (planning.proto, SimulatePourRequest).
constexpr double kDefaultFlowDuration = 60.0;
constexpr double kMaxFlowDuration = 3600.0;
constexpr double kDefaultRobotSeconds = 600.0;
/// The largest grip force SimulatePour accepts [N]: the simulated parallel gripper's range
/// (SimulatedRobotOptions::max_grip_force, which the sim_service tests hold it to; the service
/// itself links no simulator).
constexpr double kMaxGripForce = 100.0;

std::string join(const std::string& prefix, const std::string& field) {
  return prefix.empty() ? field : prefix + "." + field;
}

std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

/// The longest field path a refusal names, and the longest reason [bytes]: together with the
/// "argument '...': " frame they stay within kMaxStatusMessageBytes.
constexpr std::size_t kMaxFieldBytes = 256;
constexpr std::size_t kMaxReasonBytes = kMaxStatusMessageBytes - kMaxFieldBytes - 32;

/// Every refusal: client text in the field or the reason is made printable (printableText), and
/// both are bounded, so that the message fits a gRPC status whatever the client sent. Client text
/// is quoted with quotedText() where it is built into a message.
[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw InvalidArgument(boundedMessage(printableText(field), kMaxFieldBytes),
                        boundedMessage(printableText(reason), kMaxReasonBytes));
}

void check(bool condition, const std::string& field, const std::string& reason) {
  if (!condition) fail(field, reason);
}

void finite(double value, const std::string& field) { check(std::isfinite(value), field, "must be finite"); }

/// The reason of an InvalidArgument without the "argument 'X': " prefix.
std::string reasonOf(const InvalidArgument& error) {
  const std::string message = error.what();
  const std::string prefix = "argument '" + error.argument() + "': ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

void checkText(const std::string& text, const std::string& field, std::size_t max_bytes) {
  check(text.size() <= max_bytes, field,
        "is " + std::to_string(text.size()) + " bytes long; at most " + std::to_string(max_bytes) + " allowed");
}

void checkCount(int count, std::size_t limit, const std::string& field, const char* what) {
  check(count >= 0 && static_cast<std::size_t>(count) <= limit, field,
        "has " + std::to_string(count) + " " + what + "; at most " + std::to_string(limit) + " allowed");
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

void inRange(double value, const ParameterRange& range, const std::string& field) {
  finite(value, field);
  check(range.contains(value), field, "must be within " + range.text() + ", got " + number(value));
}

// ---------------------------------------------------------------------------------------------
// Geometry.

Vec3 decodePosition(const v1::Vector3& message, const std::string& field, double max_coordinate) {
  const Vec3 p(message.x(), message.y(), message.z());
  check(p.allFinite(), field, "must be finite");
  check(p.cwiseAbs().maxCoeff() <= max_coordinate, field,
        "is beyond the limit of " + number(max_coordinate) + " m from the origin in a coordinate");
  return p;
}

double positiveSize(double value, const std::string& field, double max_size) {
  finite(value, field);
  check(value > 0.0, field, "must be positive, got " + number(value));
  check(value <= max_size, field, "must be at most " + number(max_size) + " m, got " + number(value));
  return value;
}

Shape decodeShape(const v1::Shape& message, const std::string& path, double max_size) {
  switch (message.geometry_case()) {
    case v1::Shape::kBox: {
      const std::string field = path + ".box.size";
      check(message.box().has_size(), field, "is required (full extents, each > 0)");
      const auto& s = message.box().size();
      return Shape::box(positiveSize(s.x(), field, max_size), positiveSize(s.y(), field, max_size),
                        positiveSize(s.z(), field, max_size));
    }
    case v1::Shape::kSphere:
      return Shape::sphere(positiveSize(message.sphere().radius(), path + ".sphere.radius", max_size));
    case v1::Shape::kCylinder:
      return Shape::cylinder(positiveSize(message.cylinder().radius(), path + ".cylinder.radius", max_size),
                             positiveSize(message.cylinder().length(), path + ".cylinder.length", max_size));
    case v1::Shape::kCapsule:
      return Shape::capsule(positiveSize(message.capsule().radius(), path + ".capsule.radius", max_size),
                            positiveSize(message.capsule().length(), path + ".capsule.length", max_size));
    case v1::Shape::GEOMETRY_NOT_SET: break;
  }
  fail(path, "has no geometry (box, sphere, cylinder or capsule)");
}

/// Nesting depth estimate of YAML text: open flow brackets plus block indicators on one line.
int yamlNesting(const std::string& text) {
  int flow = 0, deepest = 0, line_indicators = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      line_indicators = 0;
      continue;
    }
    if (c == '[' || c == '{') ++flow;
    if ((c == ']' || c == '}') && flow > 0) --flow;
    if ((c == '-' || c == '?' || c == ':') && (i + 1 == text.size() || text[i + 1] == ' ')) ++line_indicators;
    deepest = std::max(deepest, flow + line_indicators);
  }
  return deepest;
}

}  // namespace

Pose decodePose(const v1::Pose& message, const std::string& path, double max_coordinate) {
  const Vec3 position = decodePosition(message.position(), path + ".position", max_coordinate);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (message.has_orientation()) {
    const std::string field = path + ".orientation";
    const auto& o = message.orientation();
    q = Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z());
    check(q.coeffs().allFinite(), field, "must be finite");
    const double norm = q.norm();
    check(norm > 0.0, field, "is all zero; a rotation needs a unit quaternion (identity: w = 1)");
    check(std::abs(norm - 1.0) <= kQuaternionTolerance, field,
          "must be a unit quaternion (norm 1 within 1e-6), norm is " + number(norm));
    q.normalize();
  }
  return makePose(position, q);
}

namespace {

// ---------------------------------------------------------------------------------------------
// Named parameters (OMPL-style: a name, a range, the member it sets).

/// A planner's table (planners/parameter_table.hpp) as the service applies it: the same names and
/// ranges, with the service's own caps on the evaluation budget and the OMPL time.
template <typename T>
ParameterTable<T> capped(ParameterTable<T> table, const ServiceLimits& limits) {
  for (NamedParameter<T>& p : table) {
    if (p.name == "stack.max_evaluations") p.range.hi = std::min(p.range.hi, static_cast<double>(limits.max_evaluations));
    if (p.name == "ompl.time_limit") p.range.hi = std::min(p.range.hi, limits.max_deadline_seconds);
  }
  return table;
}

/// `parameter` of the member struct `owner` of T, named prefix + its name.
template <typename T, typename M>
NamedParameter<T> member(const NamedParameter<M>& parameter, M T::*owner, const std::string& prefix) {
  NamedParameter<T> p;
  p.name = prefix + parameter.name;
  p.range = parameter.range;
  p.integral = parameter.integral;
  p.get = [owner, get = parameter.get](const T& target) { return get(target.*owner); };
  p.set = [owner, set = parameter.set](T& target, double value) { set(target.*owner, value); };
  return p;
}

/// PlanPath's parameters: the Hermite path's by name, the OMPL fallback's as "ompl.NAME".
ParameterTable<PathRequest> pathTable(const ServiceLimits& limits) {
  ParameterTable<PathRequest> table;
  for (const auto& p : pathParameterTable()) table.push_back(member(p, &PathRequest::parameters, ""));
  for (const auto& p : omplParameterTable()) table.push_back(member(p, &PathRequest::ompl, "ompl."));
  return capped(std::move(table), limits);
}

/// Applies options.parameters to `target` by the table; names in sorted order, so the first bad
/// one reported does not depend on the map's iteration order.
template <typename T>
void applyParameters(const google::protobuf::Map<std::string, double>& map, const std::string& options_path,
                     const ParameterTable<T>& table, const ServiceLimits& limits, T& target) {
  const std::string field = join(options_path, "parameters");
  checkCount(static_cast<int>(map.size()), limits.max_parameters, field, "entries");
  std::vector<std::pair<std::string, double>> entries;
  entries.reserve(map.size());
  for (const auto& [name, value] : map) {
    checkText(name, field, limits.max_text_bytes);
    entries.emplace_back(name, value);
  }
  std::sort(entries.begin(), entries.end());
  for (const auto& entry : entries) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in the lambda below.
    const std::string& name = entry.first;
    const double value = entry.second;
    const std::string entry_field = field + "[\"" + quotedText(name) + "\"]";
    const auto it = std::find_if(table.begin(), table.end(), [&](const auto& p) { return p.name == name; });
    if (it == table.end()) {
      std::vector<std::string> known;
      for (const auto& p : table) known.push_back(p.name);
      fail(entry_field, "unknown parameter; known: " + joined(known));
    }
    inRange(value, it->range, entry_field);
    if (it->integral) check(value == std::floor(value), entry_field, "must be an integer, got " + number(value));
    it->set(target, value);
  }
}

QueryOptions decodeOptions(const v1::PlanOptions& message, const std::string& path, const ServiceLimits& limits) {
  QueryOptions options;
  options.seed = message.seed();
  options.use_store = message.has_use_store() ? message.use_store() : true;
  options.polish = message.polish();
  if (message.has_budget()) {
    const auto& budget = message.budget();
    const std::string evaluations = join(path, "budget.max_evaluations");
    check(budget.max_evaluations() >= 0 && budget.max_evaluations() <= limits.max_evaluations, evaluations,
          "must be within [0, " + std::to_string(limits.max_evaluations) + "] (0 keeps the planner's), got " +
              std::to_string(budget.max_evaluations()));
    if (budget.max_evaluations() > 0) options.max_evaluations = static_cast<long>(budget.max_evaluations());
    const std::string deadline = join(path, "budget.deadline_seconds");
    finite(budget.deadline_seconds(), deadline);
    check(budget.deadline_seconds() >= 0.0 && budget.deadline_seconds() <= limits.max_deadline_seconds, deadline,
          "must be within [0, " + number(limits.max_deadline_seconds) + "] s (0 keeps the default), got " +
              number(budget.deadline_seconds()));
    if (budget.deadline_seconds() > 0.0) options.deadline_seconds = budget.deadline_seconds();
  }
  return options;
}

void requireHeld(const Situation& situation, const std::string& path, const char* planner) {
  check(situation.source_in_tool.has_value(), join(path, "source_in_tool"),
        std::string("must be set: the ") + planner + " planner plans for a source held in the gripper");
}

/// The grasp family `name` names at `field` (none when empty), one the source in `situation` can be
/// held by: a handle it has, a rim it offers (graspFamilyRefusal); else the field is refused.
std::optional<GraspFamily> graspFamily(const std::string& name, const std::string& field, const KinematicModel& model,
                                       const Situation& situation, std::size_t max_bytes) {
  checkText(name, field, max_bytes);
  if (name.empty()) return std::nullopt;
  std::optional<GraspFamily> family;
  for (GraspFamily f : {GraspFamily::Body, GraspFamily::Handle, GraspFamily::Rim})
    if (name == toString(f)) family = f;
  check(family.has_value(), field, "must be one of body, handle, rim; got '" + quotedText(name) + "'");
  if (*family == GraspFamily::Handle)
    check(situation.source.handle.has_value(), field, "the source '" + situation.source.name + "' has no handle");
  if (*family == GraspFamily::Rim) {
    const std::string refusal = graspFamilyRefusal(model, situation.source, *family, GraspParameters{});
    check(refusal.empty(), field, "the source '" + situation.source.name + "' cannot be held at its rim: " + refusal);
  }
  return family;
}

void requireFree(const Situation& situation, const std::string& path, const char* what) {
  check(!situation.source_in_tool.has_value(), join(path, "source_in_tool"),
        std::string("must not be set: ") + what + " starts with the source standing free");
}

/// The gripper's opening range of a model ([0, 0] without a gripper).
std::pair<double, double> openingRange(const KinematicModel& model) {
  const auto& gripper = model.robot().gripper;
  if (!gripper) return {0.0, 0.0};
  return {gripper->min_opening, gripper->max_opening};
}

void checkOpening(double opening, const KinematicModel& model, const std::string& field) {
  finite(opening, field);
  const auto [lo, hi] = openingRange(model);
  check(opening >= lo - kLimitSlack && opening <= hi + kLimitSlack, field,
        "must be within the gripper's range [" + number(lo) + ", " + number(hi) + "] m, got " + number(opening));
}

/// executionStageFromString(), whose error quotes the name as it is: a name that is not printable
/// is refused here (it is no stage's name either).
ExecutionStage stageNamed(const std::string& name) {
  check(printableText(name) == name, "stage", "unknown execution stage '" + quotedText(name) + "'");
  return executionStageFromString(name);
}

/// A body the path planner's worlds know: a robot link, the table, the containers or an obstacle.
bool knownBody(const Situation& situation, const KinematicModel& model, const std::string& name) {
  if (name == "table" || name == "source" || name == "receiver") return true;
  if (model.robot().findLink(name) >= 0) return true;
  return std::any_of(situation.obstacles.begin(), situation.obstacles.end(),
                     [&](const SceneObject& o) { return o.name == name; });
}

void checkJoint(double value, int variable, const KinematicModel& model, const std::string& field) {
  finite(value, field);
  if (model.isContinuous(variable)) {
    check(std::abs(value) <= kMaxContinuousJoint, field,
          "continuous joint '" + model.jointNames()[static_cast<std::size_t>(variable)] + "' must be within +-" +
              number(kMaxContinuousJoint) + " rad, got " + number(value));
    return;
  }
  const double lo = model.lowerLimits()[variable], hi = model.upperLimits()[variable];
  check(value >= lo - kLimitSlack && value <= hi + kLimitSlack, field,
        "joint '" + model.jointNames()[static_cast<std::size_t>(variable)] + "' is outside its limits [" +
            number(lo) + ", " + number(hi) + "], got " + number(value));
}

/// A simple polygon's checks: at least three distinct points, non-zero area, no crossing edges.
std::vector<Eigen::Vector2d> decodePolygon(const google::protobuf::RepeatedPtrField<v1::Vector2>& points,
                                           const ServiceLimits& limits) {
  const std::string field = "polygon";
  checkCount(points.size(), limits.max_polygon_points, field, "points");
  std::vector<Eigen::Vector2d> polygon;
  polygon.reserve(static_cast<std::size_t>(points.size()));
  for (int i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d p(points[i].x(), points[i].y());
    const std::string point_field = indexed(field, static_cast<std::size_t>(i));
    check(p.allFinite(), point_field, "must be finite");
    check(p.cwiseAbs().maxCoeff() <= limits.max_coordinate, point_field,
          "is beyond the limit of " + number(limits.max_coordinate) + " m from the origin in a coordinate");
    if (polygon.empty() || polygon.back() != p) polygon.push_back(p);
  }
  while (polygon.size() > 1 && polygon.front() == polygon.back()) polygon.pop_back();
  const std::size_t n = polygon.size();
  check(n >= 3, field, "needs at least 3 distinct points, got " + std::to_string(n));
  double area2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % n];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  check(std::abs(area2) > 1e-12, field, "has zero area");
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double c = (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
    return c > 0.0 ? 1 : c < 0.0 ? -1 : 0;
  };
  const auto onSegment = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
           p.y() <= std::max(a.y(), b.y());
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % n];
    // The next edge folding back onto this one.
    const auto& c = polygon[(i + 2) % n];
    check(!(cross(a, b, c) == 0 && (b - a).dot(c - b) < 0.0), field,
          "is self-intersecting (edges " + std::to_string(i) + " and " + std::to_string((i + 1) % n) + " overlap)");
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // Adjacent through the closing vertex.
      const auto& p = polygon[j];
      const auto& q = polygon[(j + 1) % n];
      const int d1 = cross(a, b, p), d2 = cross(a, b, q), d3 = cross(p, q, a), d4 = cross(p, q, b);
      const bool crossing = (d1 * d2 < 0 && d3 * d4 < 0) || (d1 == 0 && onSegment(a, b, p)) ||
                            (d2 == 0 && onSegment(a, b, q)) || (d3 == 0 && onSegment(p, q, a)) ||
                            (d4 == 0 && onSegment(p, q, b));
      check(!crossing, field,
            "is self-intersecting (edges " + std::to_string(i) + " and " + std::to_string(j) + " cross)");
    }
  }
  return polygon;
}

/// The spreading planner's grid and pattern stay bounded over the polygon's extent.
void checkSpreadingExtent(const std::vector<Eigen::Vector2d>& polygon, const SpreadingParameters& parameters,
                          const std::string& field) {
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector2d extent = hi - lo;
  const double cells = (extent.x() / parameters.coverage_cell + 1.0) * (extent.y() / parameters.coverage_cell + 1.0);
  check(cells <= kMaxCoverageCells, field,
        "is too large for coverage_cell " + number(parameters.coverage_cell) + " m (" + number(cells) +
            " cells; at most " + number(kMaxCoverageCells) + ")");
  const double diagonal = extent.norm();
  check(diagonal / parameters.cycle_length <= kMaxCycles, field,
        "is too large for cycle_length " + number(parameters.cycle_length) + " m");
  // The chord along the main direction lies in the bounding box: at most diagonal / cycle_length
  // cycles. Amplitudes stay below the diagonal, so consecutive samples are at most
  // (cycle_length + 2 pi diagonal) / samples_per_cycle apart.
  const double cycles = std::floor(diagonal / parameters.cycle_length) + 1.0;
  const double samples = parameters.samples_per_cycle;
  const double points = cycles * samples;
  check(points <= kMaxPatternPoints, field,
        "would get a pattern of about " + number(points) + " points with cycle_length " +
            number(parameters.cycle_length) + " m and samples_per_cycle " + number(samples) + "; at most " +
            number(kMaxPatternPoints));
  const double bisection = (parameters.amplitude_iterations + 2.0) * 2.0 * static_cast<double>(polygon.size());
  const double segment = (parameters.cycle_length + 2.0 * kPi * diagonal) / samples + parameters.stream_width;
  const double per_segment = std::min(cells, std::pow(segment / parameters.coverage_cell + 2.0, 2.0));
  const double steps = points * (bisection + per_segment);
  check(steps <= kMaxSpreadingSteps, field,
        "would take the spreading planner about " + number(steps) + " steps with these parameters; at most " +
            number(kMaxSpreadingSteps) +
            " (use a coarser coverage_cell, a longer cycle_length, fewer samples_per_cycle or amplitude_iterations)");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// RequestDecoder.

RequestDecoder::RequestDecoder(const ModelCatalog& catalog, ServiceLimits limits)
    : catalog_(catalog), limits_(limits) {}

namespace {

/// The situation decoding, with the decoder's catalog and limits at hand.
class SituationDecoder {
public:
  SituationDecoder(const ModelCatalog& catalog, const ServiceLimits& limits) : catalog_(catalog), limits_(limits) {}

  DecodedSituation decode(const v1::Situation& m, const std::string& path) const {
    const double max_size = 2.0 * limits_.max_coordinate;
    checkText(m.scene(), join(path, "scene"), limits_.max_text_bytes);
    checkText(m.robot(), join(path, "robot"), limits_.max_text_bytes);
    DecodedSituation out;
    Situation& s = out.situation;
    if (!m.scene().empty()) {
      const SceneModel& scene = catalog_.scene(m.scene(), join(path, "scene"));
      out.scene = &scene;
      if (!m.robot().empty())
        check(m.robot() == scene.robot, join(path, "robot"),
              "must be the scene's robot '" + scene.robot + "' (or empty), got '" + quotedText(m.robot()) + "'");
      out.model = catalog_.robot(scene.robot, join(path, "scene"));
      s = sceneSituation(scene, *out.model, join(path, "scene"));
    } else {
      check(!m.robot().empty(), join(path, "robot"), "is required without a scene");
      out.model = catalog_.robot(m.robot(), join(path, "robot"));
      check(m.has_source(), join(path, "source"), "is required without a scene");
      check(m.has_receiver(), join(path, "receiver"), "is required without a scene");
      check(m.has_table(), join(path, "table"), "is required without a scene");
      s.robot = m.robot();
      s.joints = out.model->midConfiguration();
      s.gripper_opening = openingRange(*out.model).second;
    }
    const KinematicModel& model = *out.model;

    if (m.has_base_pose()) s.base_pose = decodePose(m.base_pose(), join(path, "base_pose"), limits_.max_coordinate);
    if (m.has_robot_state()) decodeRobotState(m.robot_state(), join(path, "robot_state"), model, s);
    if (m.has_source()) s.source = container(m.source(), join(path, "source"));
    if (m.has_source_pose())
      s.source_pose = decodePose(m.source_pose(), join(path, "source_pose"), limits_.max_coordinate);
    if (m.has_receiver()) s.receiver = container(m.receiver(), join(path, "receiver"));
    if (m.has_receiver_pose())
      s.receiver_pose = decodePose(m.receiver_pose(), join(path, "receiver_pose"), limits_.max_coordinate);
    check(s.source.graspable.has_value(), join(path, "source"),
          "container '" + quotedText(s.source.name) + "' has no graspable part");
    check(s.source.mouth.size() >= 3, join(path, "source"),
          "container '" + quotedText(s.source.name) + "' has no mouth polygon");
    check(s.receiver.mouth.size() >= 3, join(path, "receiver"),
          "container '" + quotedText(s.receiver.name) + "' has no mouth polygon");
    if (m.has_table()) {
      const std::string table = join(path, "table");
      check(m.table().name().empty() || m.table().name() == "table", table + ".name",
            "must be 'table' or empty, got '" + quotedText(m.table().name()) + "'");
      s.table = sceneObject(m.table(), table, max_size);
      s.table.name = "table";
    }

    const std::string obstacles = join(path, "obstacles");
    checkCount(m.obstacles_size(), limits_.max_obstacles, obstacles, "obstacles");
    std::set<std::string> names;
    for (const SceneObject& o : s.obstacles) names.insert(o.name);
    s.obstacles.reserve(s.obstacles.size() + static_cast<std::size_t>(m.obstacles_size()));
    for (int i = 0; i < m.obstacles_size(); ++i) {
      const std::string field = indexed(obstacles, static_cast<std::size_t>(i));
      const auto& name = m.obstacles(i).name();
      checkText(name, field + ".name", limits_.max_text_bytes);
      check(!name.empty(), field + ".name", "must not be empty");
      for (const char* reserved : kReservedNames)
        check(name != reserved, field + ".name", std::string("'") + reserved + "' is reserved");
      check(names.insert(name).second, field + ".name", "duplicate obstacle name '" + quotedText(name) + "'");
      s.obstacles.push_back(sceneObject(m.obstacles(i), field, max_size));
    }
    if (m.has_source_in_tool())
      s.source_in_tool = decodePose(m.source_in_tool(), join(path, "source_in_tool"), limits_.max_coordinate);

    try {
      requireValidSituation(s, model);
    } catch (const InvalidArgument& e) {
      std::string argument = e.argument();
      if (argument.rfind("situation", 0) == 0) argument = path + argument.substr(std::string("situation").size());
      fail(argument, reasonOf(e));
    }
    return out;
  }

private:
  /// situationFromScene() with the catalog's loaded containers: no file is read per request.
  Situation sceneSituation(const SceneModel& scene, const KinematicModel& model, const std::string& field) const {
    return situationFromScene(scene, catalog_.container(scene.source.container, field),
                              catalog_.container(scene.receiver.container, field), model);
  }

  void decodeRobotState(const v1::RobotState& m, const std::string& path, const KinematicModel& model,
                        Situation& s) const {
    const std::string positions = path + ".joint_positions";
    const std::string names = path + ".joint_names";
    checkCount(m.joint_positions_size(), limits_.max_joints, positions, "entries");
    checkCount(m.joint_names_size(), limits_.max_joints, names, "entries");
    const int dof = model.dof();
    if (m.joint_positions_size() > 0) {
      check(m.joint_positions_size() == dof, positions,
            "expected " + std::to_string(dof) + " values (the arm's joints " + joined(model.jointNames()) +
                "), got " + std::to_string(m.joint_positions_size()));
      // variable[i]: the arm variable the i-th given value belongs to.
      std::vector<int> variable(static_cast<std::size_t>(dof));
      for (int i = 0; i < dof; ++i) variable[static_cast<std::size_t>(i)] = i;
      if (m.joint_names_size() > 0) {
        check(m.joint_names_size() == dof, names,
              "must list the arm's " + std::to_string(dof) + " joints (" + joined(model.jointNames()) + "), got " +
                  std::to_string(m.joint_names_size()));
        std::vector<bool> seen(static_cast<std::size_t>(dof), false);
        for (int i = 0; i < dof; ++i) {
          const std::string field = indexed(names, static_cast<std::size_t>(i));
          const std::string& name = m.joint_names(i);
          checkText(name, field, limits_.max_text_bytes);
          const auto& arm = model.jointNames();
          const auto it = std::find(arm.begin(), arm.end(), name);
          check(it != arm.end(), field, "unknown joint '" + quotedText(name) + "'; arm joints: " + joined(arm));
          const auto v = static_cast<std::size_t>(it - arm.begin());
          check(!seen[v], field, "duplicate joint '" + quotedText(name) + "'");
          seen[v] = true;
          variable[static_cast<std::size_t>(i)] = static_cast<int>(v);
        }
      }
      Eigen::VectorXd q(dof);
      for (int i = 0; i < dof; ++i) {
        const int v = variable[static_cast<std::size_t>(i)];
        checkJoint(m.joint_positions(i), v, model, indexed(positions, static_cast<std::size_t>(i)));
        q[v] = m.joint_positions(i);
      }
      s.joints = q;
    } else {
      check(m.joint_names_size() == 0, names, "given without joint_positions");
    }
    if (m.has_gripper_opening()) {
      checkOpening(m.gripper_opening(), model, path + ".gripper_opening");
      s.gripper_opening = m.gripper_opening();
    }
  }

  ContainerModel container(const v1::ContainerRef& m, const std::string& path) const {
    switch (m.kind_case()) {
      case v1::ContainerRef::kModel:
        checkText(m.model(), path + ".model", limits_.max_text_bytes);
        return catalog_.container(m.model(), path + ".model");
      case v1::ContainerRef::kYaml: {
        const std::string field = path + ".yaml";
        check(m.yaml().size() <= limits_.max_yaml_bytes, field,
              "is " + std::to_string(m.yaml().size()) + " bytes long; at most " +
                  std::to_string(limits_.max_yaml_bytes) + " allowed");
        check(yamlNesting(m.yaml()) <= kMaxYamlNesting, field,
              "nests deeper than " + std::to_string(kMaxYamlNesting) + " levels");
        try {
          // Named without a ".yaml" extension: the model readers require a file's name to match
          // the model's, which an inline text has no reason to.
          return parseContainer(m.yaml(), path + " (inline)", inlineModelLimits(limits_));
        } catch (const ModelError& e) {
          std::string where = e.line() > 0 ? "line " + std::to_string(e.line()) : std::string();
          if (!e.field().empty())
            where += (where.empty() ? "" : ", ") + std::string("field '") + quotedText(e.field()) + "'";
          fail(field, (where.empty() ? std::string() : where + ": ") + e.reason());
        } catch (const InvalidArgument& e) {
          fail(field, reasonOf(e));
        } catch (const std::exception& e) {
          fail(field, std::string("is not a container model: ") + e.what());
        }
      }
      case v1::ContainerRef::KIND_NOT_SET: break;
    }
    fail(path, "must name a model or give one inline as yaml");
  }

  SceneObject sceneObject(const v1::SceneObject& m, const std::string& path, double max_size) const {
    SceneObject o;
    checkText(m.name(), path + ".name", limits_.max_text_bytes);
    o.name = m.name();
    o.pose = decodePose(m.pose(), path + ".pose", limits_.max_coordinate);
    const std::string shapes = path + ".shapes";
    checkCount(m.shapes_size(), limits_.max_shapes, shapes, "shapes");
    check(m.shapes_size() > 0, shapes, "must have at least one shape");
    o.shapes.reserve(static_cast<std::size_t>(m.shapes_size()));
    std::set<std::string> names;
    for (int i = 0; i < m.shapes_size(); ++i) {
      const auto& shape = m.shapes(i);
      const std::string field = indexed(shapes, static_cast<std::size_t>(i));
      checkText(shape.name(), field + ".name", limits_.max_text_bytes);
      CollisionShape c;
      c.name = shape.name().empty() ? "shape" + std::to_string(i) : shape.name();
      check(names.insert(c.name).second, field + ".name", "duplicate shape name '" + quotedText(c.name) + "'");
      check(shape.has_shape(), field + ".shape", "is required");
      c.shape = decodeShape(shape.shape(), field + ".shape", max_size);
      c.origin = decodePose(shape.origin(), field + ".origin", limits_.max_coordinate);
      o.shapes.push_back(std::move(c));
    }
    return o;
  }

  const ModelCatalog& catalog_;
  const ServiceLimits& limits_;
};

}  // namespace

DecodedSituation RequestDecoder::situation(const v1::Situation& message, const std::string& path) const {
  return SituationDecoder(catalog_, limits_).decode(message, path);
}

template <class Request>
PlanQuery<Request> RequestDecoder::planQuery(const v1::Situation& message, const v1::PlanOptions& options,
                                             const std::string& path, const char* planner,
                                             std::optional<bool> held) const {
  PlanQuery<Request> query;
  DecodedSituation decoded = situation(message, join(path, "situation"));
  if (held && *held) requireHeld(decoded.situation, join(path, "situation"), planner);
  if (held && !*held) requireFree(decoded.situation, join(path, "situation"), planner);
  query.model = std::move(decoded.model);
  query.scene = decoded.scene;
  query.request.situation = std::move(decoded.situation);
  query.options = decodeOptions(options, join(path, "options"), limits_);
  return query;
}

GraspQuery RequestDecoder::grasp(const v1::PlanGraspRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  GraspQuery query = planQuery<GraspRequest>(request.situation(), request.options(), {}, "grasp planning", false);
  GraspParameters& k = query.request.parameters;
  applyParameters(request.options().parameters(), "options", capped(graspParameterTable(), limits_), limits_, k);
  check(k.min_margin <= k.good_margin, "options.parameters[\"good_margin\"]", "must not be below min_margin");
  query.request.family = graspFamily(request.family(), "family", *query.model, query.request.situation,
                                     limits_.max_text_bytes);
  return query;
}

PourQuery RequestDecoder::pour(const v1::PlanPourLocationRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  PourQuery query = planQuery<PourRequest>(request.situation(), request.options(), {}, "pouring-location", true);
  PourParameters& k = query.request.parameters;
  applyParameters(request.options().parameters(), "options", capped(pourParameterTable(), limits_), limits_, k);
  check(k.min_ratio < k.max_ratio, "options.parameters[\"max_ratio\"]", "must be above min_ratio");
  return query;
}

PathQuery RequestDecoder::path(const v1::PlanPathRequest& request, const std::string& path) const {
  if (path.empty()) service_detail::requireWellFormed(request, limits_);  // else its outer request was
  PathQuery query = planQuery<PathRequest>(request.situation(), request.options(), path, "path", std::nullopt);
  const KinematicModel& model = *query.model;
  PathRequest& r = query.request;
  check(request.has_target(), join(path, "target"), "is required (the target tool pose)");
  r.target = decodePose(request.target(), join(path, "target"), limits_.max_coordinate);
  const std::string target_joints = join(path, "target_joints");
  checkCount(request.target_joints_size(), limits_.max_joints, target_joints, "entries");
  if (request.target_joints_size() > 0) {
    check(request.target_joints_size() == model.dof(), target_joints,
          "expected " + std::to_string(model.dof()) + " values (the arm's joints) or none, got " +
              std::to_string(request.target_joints_size()));
    r.target_joints.resize(model.dof());
    for (int i = 0; i < model.dof(); ++i) {
      checkJoint(request.target_joints(i), i, model, indexed(target_joints, static_cast<std::size_t>(i)));
      r.target_joints[i] = request.target_joints(i);
    }
  }
  if (request.has_gripper_opening()) {
    checkOpening(request.gripper_opening(), model, join(path, "gripper_opening"));
    r.gripper_opening = request.gripper_opening();
  } else {
    r.gripper_opening = r.situation.gripper_opening;
  }
  switch (request.method()) {
    case v1::PATH_METHOD_AUTO: r.method = PathMethod::Auto; break;
    case v1::PATH_METHOD_HERMITE: r.method = PathMethod::Hermite; break;
    case v1::PATH_METHOD_OMPL: r.method = PathMethod::Ompl; break;
    default:
      fail(join(path, "method"), "unknown path method " + std::to_string(static_cast<int>(request.method())) +
                                     "; expects PATH_METHOD_AUTO, PATH_METHOD_HERMITE or PATH_METHOD_OMPL");
  }
  if (request.has_max_source_tilt()) {
    inRange(request.max_source_tilt(), leftOpenRange(0.0, kPi), join(path, "max_source_tilt"));
    r.max_source_tilt = request.max_source_tilt();
  }
  const std::string contacts = join(path, "allowed_contacts");
  checkCount(request.allowed_contacts_size(), limits_.max_allowed_contacts, contacts, "pairs");
  r.allowed_contacts.reserve(static_cast<std::size_t>(request.allowed_contacts_size()));
  for (int i = 0; i < request.allowed_contacts_size(); ++i) {
    const std::string field = indexed(contacts, static_cast<std::size_t>(i));
    const auto& pair = request.allowed_contacts(i);
    for (const auto& [name, suffix] : {std::pair{&pair.body_a(), ".body_a"}, std::pair{&pair.body_b(), ".body_b"}}) {
      check(!name->empty(), field + suffix, "must name a body");
      checkText(*name, field + suffix, limits_.max_text_bytes);
      check(knownBody(r.situation, model, *name), field + suffix,
            "names '" + quotedText(*name) +
                "', neither a robot link nor an object of the situation (table, source, receiver, " +
                "an obstacle)");
    }
    r.allowed_contacts.emplace_back(pair.body_a(), pair.body_b());
  }
  applyParameters(request.options().parameters(), join(path, "options"), pathTable(limits_), limits_, r);
  return query;
}

RegraspQuery RequestDecoder::regrasp(const v1::PlanRegraspRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  RegraspQuery query = planQuery<RegraspRequest>(request.situation(), request.options(), {}, "re-grasp", true);
  applyParameters(request.options().parameters(), "options", capped(regraspParameterTable(), limits_), limits_,
                  query.request.parameters);
  return query;
}

SpreadingQuery RequestDecoder::spreading(const v1::PlanSpreadingRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  SpreadingQuery query;
  SpreadingRequest& r = query.request;
  // The named parameters and the budget's deadline apply; the rest must be valid all the same.
  query.options = decodeOptions(request.options(), "options", limits_);
  applyParameters(request.options().parameters(), "options", spreadingParameterTable(), limits_, r.parameters);
  if (request.polygon_size() > 0) {
    // A polygon is planned alone: a situation beside it would be ignored, so it is refused.
    check(!request.has_situation(), "situation", "must not be set together with a polygon (give one or the other)");
    r.polygon = decodePolygon(request.polygon(), limits_);
    checkSpreadingExtent(r.polygon, r.parameters, "polygon");
    return query;
  }
  check(request.has_situation(), "polygon", "give a polygon (3 or more points) or a situation");
  DecodedSituation decoded = situation(request.situation(), "situation");
  query.model = std::move(decoded.model);
  query.scene = decoded.scene;
  r.situation = std::move(decoded.situation);
  std::vector<Eigen::Vector2d> mouth;
  for (const Vec3& p : r.situation->receiver.mouth) mouth.emplace_back(p.x(), p.y());
  checkSpreadingExtent(mouth, r.parameters, "situation.receiver");
  return query;
}

OutcomeQuery RequestDecoder::outcome(const v1::ReportOutcomeRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  OutcomeQuery query;
  checkText(request.planner(), "planner", limits_.max_text_bytes);
  query.planner = request.planner();
  const bool path_planner = query.planner == "path";
  check(query.planner == "grasp" || query.planner == "pour" || query.planner == "regrasp" || path_planner, "planner",
        "must be one of grasp, pour, regrasp, path; got '" + quotedText(query.planner) + "'");
  checkText(request.stage(), "stage", limits_.max_text_bytes);
  checkText(request.reason(), "reason", limits_.max_text_bytes);
  DecodedSituation decoded = situation(request.situation(), "situation");
  const Situation& s = decoded.situation;
  if (query.planner == "pour") requireHeld(s, "situation", "pouring-location");
  if (query.planner == "regrasp") requireHeld(s, "situation", "re-grasp");
  if (query.planner == "grasp") requireFree(s, "situation", "grasp planning");
  const int dimension = path_planner ? 5 : 3;
  check(request.parameters_size() == dimension, "parameters",
        "expected " + std::to_string(dimension) + " values for planner '" + query.planner + "', got " +
            std::to_string(request.parameters_size()));
  query.parameters.resize(dimension);
  for (int i = 0; i < dimension; ++i) {
    finite(request.parameters(i), indexed("parameters", static_cast<std::size_t>(i)));
    query.parameters[i] = request.parameters(i);
  }
  inRange(request.score(), closedRange(-kMaxOutcomeScore, kMaxOutcomeScore), "score");
  query.score = request.score();
  query.success = request.success();
  query.reason = request.reason();
  query.robot = s.robot;
  // The stage is checked whenever it is given; a failure needs one and it must blame `planner`.
  if (!request.stage().empty() || !query.success) query.stage = stageNamed(request.stage());
  if (!query.success) {
    const std::string blamed = blamedPlanner(query.stage, query.planner);
    check(blamed == query.planner, "stage",
          "a failure at stage '" + request.stage() + "' blames the " + blamed + " planner, not " + query.planner);
  }
  check(query.planner == "grasp" || request.grasp_family().empty(), "grasp_family",
        "must not be set for planner '" + query.planner + "' (only a grasp outcome names its family)");
  check(path_planner || !request.has_path(), "path",
        "must not be set for planner '" + query.planner + "' (only a path outcome carries its path query)");
  // The problem the plan was made for, with the planner's default constants: what the store files
  // the outcome under. It needs no collision world.
  const KinematicModel& model = *decoded.model;
  if (path_planner) {
    check(request.has_path(), "path", "is required for planner 'path' (the path query: target and options)");
    PathQuery path_query;
    if (request.path().has_situation()) {
      path_query = path(request.path(), "path");
      // Both parts describe one plan: the same robot, the same base scene, the same arm.
      const DecodedSituation& outer = decoded;
      const Situation& inner = path_query.request.situation;
      check(inner.robot == s.robot, "path.situation.robot",
            "is robot '" + inner.robot + "', but the outcome's situation is for robot '" + s.robot + "'");
      check(request.path().situation().scene() == request.situation().scene(), "path.situation.scene",
            "is scene '" + quotedText(request.path().situation().scene()) +
                "', but the outcome's situation is scene '" +
                quotedText(request.situation().scene()) + "' (leave path.situation unset to plan in the outcome's)");
      check(path_query.model->dof() == outer.model->dof(), "path.situation",
            "has " + std::to_string(path_query.model->dof()) + " joints, the outcome's situation " +
                std::to_string(outer.model->dof()));
    } else {
      // The path was planned in the outcome's situation.
      v1::PlanPathRequest with_situation = request.path();
      *with_situation.mutable_situation() = request.situation();
      path_query = path(with_situation, "path");
    }
    query.description = describeProblem(*path_query.model, path_query.request);
  } else if (query.planner == "grasp") {
    GraspRequest r;
    r.situation = s;
    r.family = graspFamily(request.grasp_family(), "grasp_family", model, s, limits_.max_text_bytes);
    query.description = describeProblem(model, r);
  } else if (query.planner == "pour") {
    PourRequest r;
    r.situation = s;
    query.description = describeProblem(model, r);
  } else {
    RegraspRequest r;
    r.situation = s;
    query.description = describeProblem(model, r);
  }
  // Parameters outside the planner's box are no plan it could have made: refused before they reach the store.
  const ProblemDescription& d = query.description;
  for (Eigen::Index i = 0; i < query.parameters.size(); ++i)
    check(query.parameters[i] >= d.lower[i] && query.parameters[i] <= d.upper[i],
          indexed("parameters", static_cast<std::size_t>(i)),
          "is " + number(query.parameters[i]) + ", outside the " + query.planner + " planner's range [" +
              number(d.lower[i]) + ", " + number(d.upper[i]) + "] in this situation");
  return query;
}

PourSimulationQuery RequestDecoder::simulation(const v1::SimulatePourRequest& request) const {
  service_detail::requireWellFormed(request, limits_);
  PourSimulationQuery query;
  query.situation = situation(request.situation(), "situation");
  requireFree(query.situation.situation, "situation", "the pouring procedure");
  const SceneModel* scene = query.situation.scene;
  checkText(request.material(), "material", limits_.max_text_bytes);
  std::string material = request.material();
  if (material.empty()) {
    check(scene != nullptr, "material", "is required without a scene");
    material = scene->material;
  }
  query.material = catalog_.material(material, "material");

  finite(request.fill_mass(), "fill_mass");
  check(request.fill_mass() >= 0.0, "fill_mass", "must be positive (0: the scene's), got " + number(request.fill_mass()));
  query.fill_mass = request.fill_mass();
  if (query.fill_mass == 0.0) {
    check(scene != nullptr, "fill_mass", "is required without a scene");
    query.fill_mass = scene->fill_mass;
  }
  check(query.fill_mass > 0.0, "fill_mass", "must be positive");
  finite(request.target_amount(), "target_amount");
  check(request.target_amount() >= 0.0, "target_amount",
        "must be positive (0: the scene's), got " + number(request.target_amount()));
  query.target_amount = request.target_amount();
  if (query.target_amount == 0.0) {
    check(scene != nullptr, "target_amount", "is required without a scene");
    query.target_amount = scene->target_amount;
  }
  check(query.target_amount > 0.0, "target_amount", "must be positive");
  // The material must fit in the source (the flow model's own condition, checked here so that the
  // refusal names the request's field). The capacity is exact on any grid (cells are scaled to the
  // footprint's area), so the coarsest one serves.
  try {
    const double capacity = InnerVolume(query.situation.situation.source, InnerVolumeOptions{4}).capacity() *
                            query.material.bulk_density;
    check(query.fill_mass <= capacity * (1.0 + 1e-9), "fill_mass",
          "exceeds the capacity of the source '" + quotedText(query.situation.situation.source.name) + "' (" +
              number(capacity) + " kg of " + query.material.name + "), got " + number(query.fill_mass));
  } catch (const InvalidArgument& e) {
    if (e.argument() == "fill_mass") throw;
    fail("situation.source", "has no inner volume to hold material: " + reasonOf(e));
  }
  check(query.target_amount <= query.fill_mass, "target_amount",
        "must not exceed fill_mass (" + number(query.fill_mass) + " kg), got " + number(query.target_amount));

  finite(request.max_flow_duration(), "max_flow_duration");
  if (request.max_flow_duration() == 0.0) {
    query.max_flow_duration = kDefaultFlowDuration;
  } else {
    inRange(request.max_flow_duration(), leftOpenRange(0.0, kMaxFlowDuration), "max_flow_duration");
    query.max_flow_duration = request.max_flow_duration();
  }
  finite(request.max_robot_seconds(), "max_robot_seconds");
  if (request.max_robot_seconds() == 0.0) {
    query.max_robot_seconds = std::min(kDefaultRobotSeconds, limits_.max_robot_seconds);
  } else {
    inRange(request.max_robot_seconds(), leftOpenRange(0.0, limits_.max_robot_seconds), "max_robot_seconds");
    query.max_robot_seconds = request.max_robot_seconds();
  }
  finite(request.grip_force(), "grip_force");
  if (request.grip_force() != 0.0) {
    inRange(request.grip_force(), leftOpenRange(0.0, kMaxGripForce), "grip_force");
    query.grip_force = request.grip_force();
  }
  query.known_fill = request.known_fill();
  query.spreading = request.spreading();
  query.seed = request.seed();
  query.use_store = request.has_use_store() ? request.use_store() : true;
  return query;
}

}  // namespace decant
