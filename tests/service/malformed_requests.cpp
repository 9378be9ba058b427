#include "malformed_requests.hpp"

#include "decant/service/scene_encoder.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/service/model_catalog.hpp"

#include <Eigen/Geometry>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>

// How the catalogue works: a kind names the methods it applies to and what its base must have
// (a situation without a scene, a polygon, path fields, ...); makeBase() builds a valid request of
// the drawn method with random but valid variations (scene or explicit situation, inline YAML
// containers, extra obstacles, joint names in another order, named parameters, budgets), and the
// kind's apply() changes one thing and returns the field the decoder must name.

namespace decant {
namespace {

using google::protobuf::Message;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const std::string kGrasp = "PlanGrasp";
const std::string kPour = "PlanPourLocation";
const std::string kPath = "PlanPath";
const std::string kRegrasp = "PlanRegrasp";
const std::string kSpreading = "PlanSpreading";
const std::string kOutcome = "ReportOutcome";

/// Each planner's parameter box with its default constants (REFERENCE §1 bounds; the pouring
/// location's windows at their full turn): where a reported plan's parameters may lie.
std::vector<std::pair<double, double>> parameterBox(const std::string& planner) {
  if (planner == "grasp") return {{-kPi, kPi}, {-kPi / 2, kPi / 2}, {0.05, 0.95}};
  if (planner == "pour") return {{-kPi, kPi}, {-kPi, kPi}, {0.1, 0.5}};
  if (planner == "regrasp") return {{-0.04, 0.04}, {-0.04, 0.04}, {-kPi, kPi}};
  return {{-kPi / 2, kPi / 2}, {0.0, 2.0}, {0.0, 0.75 * kPi}, {0.0, 2.0}, {0.0, 0.75 * kPi}};  // path
}
const std::string kSimulate = "SimulatePour";

/// A small deterministic stream (splitmix64), so the requests are the same on every platform.
class Rng {
public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [0, n).
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  /// Uniform integer in [lo, hi].
  long between(long lo, long hi) { return lo + static_cast<long>(index(static_cast<std::size_t>(hi - lo + 1))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <typename T>
  const T& pick(const std::vector<T>& values) {
    return values[index(values.size())];
  }

private:
  std::uint64_t state_;
};

const ModelCatalog& models() {
  static const ModelCatalog catalog;
  return catalog;
}

std::string join(const std::string& prefix, const std::string& field) {
  return prefix.empty() ? field : prefix + "." + field;
}

std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

double nonFinite(Rng& rng) {
  switch (rng.index(4)) {
    case 0: return kNaN;
    case 1: return kInf;
    case 2: return -kInf;
    default: return -kNaN;
  }
}

std::string oversizeText(const ServiceLimits& limits, Rng& rng) {
  return std::string(limits.max_text_bytes + 1 + rng.index(200), 'x');
}

// ---------------------------------------------------------------------------------------------
// Valid pieces.

/// An inline source container (the format of models/containers/*.yaml).
const char* const kSourceYaml = R"(name: inline_cup
role: source
description: a plain cup given inline
empty_mass: 0.1
graspable:
  p1: [0, 0, 0.02]
  p2: [0, 0, 0.08]
  width: 0.07
mouth:
  circle: {center: [0, 0, 0.09], radius: 0.033, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.035, length: 0.09}, position: [0, 0, 0.045]}
inner:
  radius: 0.032
  height: 0.085
  mouth_opening: 0.066
)";

/// An inline source given by revolved profiles, with a raised inner bottom and a handle (issue 18).
const char* const kRevolvedSourceYaml = R"(name: inline_mug
role: source
empty_mass: 0.3
graspable: {p1: [0, 0, 0.02], p2: [0, 0, 0.08], width: 0.076}
revolved:
  outer: [[0.038, 0], [0.038, 0.095]]
  inner: [[0.034, 0.006], [0.034, 0.095]]
  segments: 24
handle: {p1: [-0.05, 0, 0.03], p2: [-0.05, 0, 0.08], width: 0.012, approach: [1, 0, 0], window_deg: 45}
collision:
  - {name: handle_bar, box: {size: [0.012, 0.012, 0.05]}, position: [-0.05, 0, 0.055]}
)";

/// An inline carton with a chamfered footprint and an off-axis spout (issue 18).
const char* const kCartonSourceYaml = R"(name: inline_carton
role: source
empty_mass: 0.03
graspable: {p1: [0, 0, 0.03], p2: [0, 0, 0.15], width: 0.07}
carton: {size: [0.07, 0.07, 0.195], wall: 0.001, chamfer: 0.006}
mouth: {circle: {center: [0.02, 0, 0.195], radius: 0.01, segments: 12}}
)";

/// An inline receiver container.
const char* const kReceiverYaml = R"(name: inline_bowl
role: receiver
empty_mass: 0.3
mouth:
  points: [[0.07, 0, 0.06], [0, 0.07, 0.06], [-0.07, 0, 0.06], [0, -0.07, 0.06]]
collision:
  - {name: body, cylinder: {radius: 0.07, length: 0.06}, position: [0, 0, 0.03]}
inner:
  radius: 0.06
  height: 0.055
  mouth_opening: 0.13
)";

void setVector(v1::Vector3* out, const Vec3& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

void setQuaternion(v1::Quaternion* out, const Eigen::Quaterniond& q) {
  out->set_x(q.x());
  out->set_y(q.y());
  out->set_z(q.z());
  out->set_w(q.w());
}

void setPose(v1::Pose* out, const Vec3& position, const Eigen::Quaterniond& orientation) {
  setVector(out->mutable_position(), position);
  setQuaternion(out->mutable_orientation(), orientation.normalized());
}

void setPose(v1::Pose* out, const Pose& pose) { setPose(out, pose.translation(), Eigen::Quaterniond(pose.linear())); }

Eigen::Quaterniond randomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  if (q.norm() < 1e-3) return Eigen::Quaterniond::Identity();
  return q.normalized();
}

/// A pose near `pose`: shifted by up to 2 cm, turned about the vertical.
void setNearPose(v1::Pose* out, const Pose& pose, Rng& rng) {
  const Vec3 shift(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 0.0);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(rng.uniform(-kPi, kPi), Vec3::UnitZ()));
  setPose(out, pose.translation() + shift, Eigen::Quaterniond(pose.linear()) * turn);
}

/// A random valid shape of each kind, up to 20 cm.
void setRandomShape(v1::Shape* out, Rng& rng) {
  switch (rng.index(4)) {
    case 0: setVector(out->mutable_box()->mutable_size(), Vec3(rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2))); break;
    case 1: out->mutable_sphere()->set_radius(rng.uniform(0.01, 0.1)); break;
    case 2:
      out->mutable_cylinder()->set_radius(rng.uniform(0.01, 0.1));
      out->mutable_cylinder()->set_length(rng.uniform(0.01, 0.2));
      break;
    default:
      out->mutable_capsule()->set_radius(rng.uniform(0.01, 0.1));
      out->mutable_capsule()->set_length(rng.uniform(0.01, 0.2));
      break;
  }
}

/// A valid obstacle with a name not used by the scenes ("crate_N").
void addObstacle(v1::Situation* s, Rng& rng) {
  v1::SceneObject* o = s->add_obstacles();
  o->set_name("crate_" + std::to_string(s->obstacles_size()));
  setPose(o->mutable_pose(), Vec3(rng.uniform(0.3, 1.0), rng.uniform(-0.6, 0.6), rng.uniform(0.3, 0.6)), randomRotation(rng));
  const int shapes = static_cast<int>(rng.between(1, 3));
  for (int i = 0; i < shapes; ++i) {
    v1::ObjectShape* shape = o->add_shapes();
    if (rng.chance(0.7)) shape->set_name("part" + std::to_string(i));  // else "shape<i>" by default
    setRandomShape(shape->mutable_shape(), rng);
    if (rng.chance(0.5)) setPose(shape->mutable_origin(), Vec3(rng.uniform(-0.1, 0.1), 0, rng.uniform(0, 0.1)), randomRotation(rng));
  }
}

/// Joint values inside the limits: `q` (or the middle of the limits) moved by up to 0.05 rad.
Eigen::VectorXd validJoints(const KinematicModel& model, const Eigen::VectorXd& q, Rng& rng) {
  Eigen::VectorXd out = q.size() == model.dof() ? q : model.midConfiguration();
  for (int i = 0; i < model.dof(); ++i) {
    out[i] += rng.uniform(-0.05, 0.05);
    if (!model.isContinuous(i))
      out[i] = std::clamp(out[i], model.lowerLimits()[i] + 1e-3, model.upperLimits()[i] - 1e-3);
  }
  return out;
}

std::pair<double, double> openingRange(const KinematicModel& model) {
  const auto& gripper = model.robot().gripper;
  return gripper ? std::pair{gripper->min_opening, gripper->max_opening} : std::pair{0.0, 0.0};
}

/// A valid robot state: every joint, in the model's order or (with names) shuffled.
void setRobotState(v1::RobotState* out, const KinematicModel& model, const SceneModel& scene, Rng& rng) {
  out->Clear();
  const Eigen::VectorXd q = validJoints(model, scene.initial_joints, rng);
  std::vector<int> order(static_cast<std::size_t>(model.dof()));
  for (int i = 0; i < model.dof(); ++i) order[static_cast<std::size_t>(i)] = i;
  const bool named = rng.chance(0.4);
  if (named)
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.index(i)]);
  for (const int v : order) {
    out->add_joint_positions(q[v]);
    if (named) out->add_joint_names(model.jointNames()[static_cast<std::size_t>(v)]);
  }
  const auto [lo, hi] = openingRange(model);
  out->set_gripper_opening(rng.uniform(lo, hi));
}

/// Which shipped containers a slot may take.
enum class Slot { Source, Receiver, NotGraspable };

std::vector<std::string> containerNames(Slot slot) {
  std::vector<std::string> out;
  for (const std::string& name : models().containerNames()) {
    const ContainerModel& c = models().container(name, "container");
    if (c.mouth.size() < 3) continue;
    const bool take = slot == Slot::Source     ? c.role == ContainerRole::Source && c.graspable.has_value()
                      : slot == Slot::Receiver ? c.role == ContainerRole::Receiver
                                               : !c.graspable.has_value();
    if (take) out.push_back(name);
  }
  if (out.empty()) throw std::logic_error("no shipped container fits a slot");
  return out;
}

/// A graspable source or any receiver, by name or inline.
void setContainer(v1::ContainerRef* out, bool source, Rng& rng) {
  if (rng.chance(0.25)) {
    out->set_yaml(source ? kSourceYaml : kReceiverYaml);
    return;
  }
  static const std::vector<std::string> sources = containerNames(Slot::Source), receivers = containerNames(Slot::Receiver);
  out->set_model(rng.pick(source ? sources : receivers));
}

/// The request parts a corruption may change, with their paths.
struct Base {
  std::string method;
  std::shared_ptr<Message> request;
  v1::Situation* situation = nullptr;   ///< Null for a spreading request over a polygon.
  std::string sp = "situation";         ///< The situation's path.
  bool explicit_style = false;          ///< No base scene: every field given.
  bool held = false;                    ///< source_in_tool is set.
  std::shared_ptr<const KinematicModel> robot;
  const SceneModel* scene = nullptr;    ///< The scene named, or copied by the explicit style.
  v1::PlanOptions* options = nullptr;
  std::string op;                       ///< The options' path.
  std::string planner;                  ///< The parameter table: "grasp", "pour", "regrasp", "path", "spreading".
  v1::PlanPathRequest* path = nullptr;  ///< PlanPath, or ReportOutcome's path query.
  std::string pp;                       ///< The path query's prefix ("" or "path").
  v1::PlanSpreadingRequest* spreading = nullptr;
  v1::ReportOutcomeRequest* outcome = nullptr;
  v1::SimulatePourRequest* simulation = nullptr;
};

/// What a kind needs of its base.
enum Need : unsigned {
  kAny = 0,
  kSituation = 1u << 0,  ///< A situation (spreading: over the receiver, not a polygon).
  kExplicit = 1u << 1,   ///< A situation without a base scene.
  kPolygon = 1u << 2,    ///< A spreading polygon.
  kOptions = 1u << 3,    ///< Plan options (ReportOutcome: the path planner's).
  kNotPath = 1u << 4,    ///< ReportOutcome: a planner other than path.
};

void buildSituation(Base& b, Rng& rng, bool explicit_style, bool held) {
  v1::Situation* s = b.situation;
  const ModelCatalog& cat = models();
  const SceneModel& scene = cat.scene(rng.pick(cat.sceneNames()), "scene");
  b.scene = &scene;
  b.robot = cat.robot(scene.robot, "robot");
  b.explicit_style = explicit_style;
  b.held = held;
  const KinematicModel& model = *b.robot;
  if (!explicit_style) {
    s->set_scene(scene.name);
    if (rng.chance(0.3)) s->set_robot(scene.robot);
    if (rng.chance(0.5)) setRobotState(s->mutable_robot_state(), model, scene, rng);
    if (rng.chance(0.4)) setNearPose(s->mutable_source_pose(), scene.source.pose, rng);
    if (rng.chance(0.3)) setNearPose(s->mutable_receiver_pose(), scene.receiver.pose, rng);
    if (rng.chance(0.2)) setContainer(s->mutable_source(), true, rng);
    if (rng.chance(0.2)) setContainer(s->mutable_receiver(), false, rng);
    if (rng.chance(0.15)) encodeSceneObject(scene.table, s->mutable_table());
    const int extra = rng.chance(0.4) ? static_cast<int>(rng.between(1, 3)) : 0;
    for (int i = 0; i < extra; ++i) addObstacle(s, rng);
  } else {
    s->set_robot(scene.robot);
    if (rng.chance(0.7)) setPose(s->mutable_base_pose(), scene.base_pose);
    if (rng.chance(0.8)) setRobotState(s->mutable_robot_state(), model, scene, rng);
    setContainer(s->mutable_source(), true, rng);
    setNearPose(s->mutable_source_pose(), scene.source.pose, rng);
    setContainer(s->mutable_receiver(), false, rng);
    setNearPose(s->mutable_receiver_pose(), scene.receiver.pose, rng);
    encodeSceneObject(scene.table, s->mutable_table());
    if (rng.chance(0.3)) s->mutable_table()->clear_name();  // empty means "table"
    for (const SceneObject& o : scene.obstacles) encodeSceneObject(o, s->add_obstacles());
    const int extra = rng.chance(0.5) ? static_cast<int>(rng.between(1, 3)) : 0;
    for (int i = 0; i < extra; ++i) addObstacle(s, rng);
  }
  if (held) {
    const Eigen::Quaterniond grasp(Eigen::AngleAxisd(rng.uniform(-0.3, 0.3), Vec3::UnitX()) *
                                   Eigen::AngleAxisd(kPi / 2, Vec3::UnitY()));
    setPose(s->mutable_source_in_tool(), Vec3(rng.uniform(-0.01, 0.01), 0.0, rng.uniform(0.0, 0.05)), grasp);
  }
}

/// Named parameters each planner knows: a valid value and one outside the range.
struct KnownParameter {
  const char* name;
  double valid;
  double invalid;
  bool integral = false;
};

std::vector<KnownParameter> knownParameters(const std::string& planner, const ServiceLimits& limits) {
  const double too_many = static_cast<double>(limits.max_evaluations) + 1.0;
  if (planner == "grasp")
    return {{"pregrasp_factor", 1.4, 0.0},         {"close_factor", 0.85, 1.5},
            {"approach_clearance", 0.03, 0.5},     {"wrist_penalty", 0.4, -1.0},
            {"max_tilt", 0.6, 2.0},                {"approach_speed", 0.04, 3.0},
            {"stack.sigma0", 1.5, 0.0},            {"stack.max_evaluations", 400, too_many, true},
            {"stack.patience", 40, -1.0, true},    {"stack.db_search_num", 2, 0.0, true}};
  if (planner == "pour")
    return {{"raise", 0.05, 0.8},           {"prepour_height", 0.1, 1.5},         {"forward_penalty", 1.0, -2.0},
            {"lowering_speed", 0.05, 0.0},  {"max_extra_raise", 0.1, 0.6},        {"stack.tolfun", 1e-3, 2.0},
            {"stack.init_guess_num", 2, 0.0, true}};
  if (planner == "regrasp")
    return {{"max_shift", 0.1, 0.9},         {"lift_height", 0.1, 1.2},      {"withdraw_factor", 1.5, 11.0},
            {"grasp_clearance", 0.02, 0.3},  {"stack.novelty", 0.1, 101.0},  {"max_shift", 0.2, 0.0},
            {"stack.patience", 20, 2e6, true}};
  if (planner == "path")
    return {{"samples", 24, 1, true},         {"tool_speed", 0.1, 2.5},
            {"max_joint_step", 0.1, 0.0},     {"ompl.time_limit", 2.0, limits.max_deadline_seconds + 1.0},
            {"ompl.range", 0.5, 11.0},        {"speed_scale", 0.5, 1.5},
            {"min_distance", 0.01, 0.0},      {"near_vertical_cosine", 0.9, 1.0},
            {"target_ik_attempts", 20, 0, true}, {"stack.max_evaluations", 300, 0, true}};
  return {{"cycle_length", 0.03, 0.0},          {"samples_per_cycle", 16, 3, true},
          {"edge_margin", 0.004, 0.6},          {"stream_width", 0.02, 0.0},
          {"amplitude_iterations", 20, 0, true}, {"coverage_cell", 0.002, 0.5}};
}

void buildOptions(v1::PlanOptions* o, const std::string& planner, Rng& rng, const ServiceLimits& limits) {
  o->set_seed(rng.next());
  if (rng.chance(0.5)) o->set_use_store(rng.chance(0.5));
  if (rng.chance(0.2)) o->set_polish(true);
  if (planner != "spreading" && rng.chance(0.6)) {
    v1::Budget* budget = o->mutable_budget();
    if (rng.chance(0.8)) budget->set_max_evaluations(rng.between(1, std::min<long>(2000, limits.max_evaluations)));
    if (rng.chance(0.8)) budget->set_deadline_seconds(rng.uniform(0.1, std::min(30.0, limits.max_deadline_seconds)));
  }
  const auto known = knownParameters(planner, limits);
  const int n = static_cast<int>(rng.between(0, 3));
  for (int i = 0; i < n; ++i) {
    const KnownParameter& p = rng.pick(known);
    (*o->mutable_parameters())[p.name] = p.valid;
  }
}

/// A convex polygon: a regular k-gon, possibly turned, shifted, clockwise, or closed by repeating
/// its first point (which the decoder drops).
void setPolygon(google::protobuf::RepeatedPtrField<v1::Vector2>* out, Rng& rng) {
  out->Clear();
  const int k = static_cast<int>(rng.between(3, 24));
  const double radius = rng.uniform(0.04, 0.15), phase = rng.uniform(0, 2 * kPi);
  const double cx = rng.uniform(-1, 1), cy = rng.uniform(-1, 1);
  const bool clockwise = rng.chance(0.3);
  for (int i = 0; i < k; ++i) {
    const double angle = phase + (clockwise ? -1 : 1) * 2 * kPi * i / k;
    v1::Vector2* p = out->Add();
    p->set_x(cx + radius * std::cos(angle));
    p->set_y(cy + radius * std::sin(angle));
  }
  if (rng.chance(0.2)) *out->Add() = out->Get(0);
}

void setPathQuery(v1::PlanPathRequest* p, Base& b, Rng& rng, const ServiceLimits& limits) {
  const KinematicModel& model = *b.robot;
  setPose(p->mutable_target(), Vec3(rng.uniform(0.4, 0.7), rng.uniform(-0.3, 0.3), rng.uniform(0.4, 0.7)),
          randomRotation(rng));
  if (rng.chance(0.4)) {
    const Eigen::VectorXd q = validJoints(model, model.midConfiguration(), rng);
    for (int i = 0; i < model.dof(); ++i) p->add_target_joints(q[i]);
  }
  const auto [lo, hi] = openingRange(model);
  p->set_gripper_opening(rng.uniform(lo, hi));
  p->set_method(static_cast<v1::PathMethod>(rng.index(3)));
  if (rng.chance(0.3)) p->set_max_source_tilt(rng.uniform(0.1, 1.5));
  const int contacts = static_cast<int>(rng.between(0, 2));
  for (int i = 0; i < contacts; ++i) {
    v1::AllowedContact* c = p->add_allowed_contacts();
    c->set_body_a(i == 0 ? "source" : "table");
    c->set_body_b("receiver");
  }
  buildOptions(p->mutable_options(), "path", rng, limits);
  b.path = p;
  b.options = p->mutable_options();
  b.planner = "path";
}

template <typename T>
T* start(Base& b) {
  auto request = std::make_shared<T>();
  T* raw = request.get();
  b.request = std::move(request);
  return raw;
}

Base makeBase(const std::string& method, Rng& rng, unsigned needs, const ServiceLimits& limits) {
  Base b;
  b.method = method;
  const bool explicit_style = (needs & kExplicit) != 0 || rng.chance(0.4);
  if (method == kGrasp || method == kPour || method == kRegrasp) {
    const std::string planner = method == kGrasp ? "grasp" : method == kPour ? "pour" : "regrasp";
    if (method == kGrasp) {
      auto* r = start<v1::PlanGraspRequest>(b);
      b.situation = r->mutable_situation();
      b.options = r->mutable_options();
    } else if (method == kPour) {
      auto* r = start<v1::PlanPourLocationRequest>(b);
      b.situation = r->mutable_situation();
      b.options = r->mutable_options();
    } else {
      auto* r = start<v1::PlanRegraspRequest>(b);
      b.situation = r->mutable_situation();
      b.options = r->mutable_options();
    }
    buildSituation(b, rng, explicit_style, method != kGrasp);
    b.op = "options";
    b.planner = planner;
    buildOptions(b.options, planner, rng, limits);
  } else if (method == kPath) {
    auto* r = start<v1::PlanPathRequest>(b);
    b.situation = r->mutable_situation();
    buildSituation(b, rng, explicit_style, rng.chance(0.3));
    setPathQuery(r, b, rng, limits);
    b.op = "options";
  } else if (method == kSpreading) {
    auto* r = start<v1::PlanSpreadingRequest>(b);
    b.spreading = r;
    const bool over_situation = (needs & kSituation) != 0 || ((needs & kPolygon) == 0 && rng.chance(0.4));
    if (over_situation) {
      b.situation = r->mutable_situation();
      buildSituation(b, rng, explicit_style, false);
    } else {
      setPolygon(r->mutable_polygon(), rng);
    }
    b.options = r->mutable_options();
    b.op = "options";
    b.planner = "spreading";
    buildOptions(b.options, "spreading", rng, limits);
  } else if (method == kOutcome) {
    auto* r = start<v1::ReportOutcomeRequest>(b);
    b.outcome = r;
    b.situation = r->mutable_situation();
    std::string planner;
    if ((needs & kOptions) != 0) planner = "path";
    else if ((needs & kNotPath) != 0) planner = rng.pick(std::vector<std::string>{"grasp", "pour", "regrasp"});
    else planner = rng.pick(std::vector<std::string>{"grasp", "pour", "regrasp", "path"});
    r->set_planner(planner);
    buildSituation(b, rng, explicit_style, planner == "pour" || planner == "regrasp" || (planner == "path" && rng.chance(0.3)));
    for (const auto& [lo, hi] : parameterBox(planner)) r->add_parameters(rng.uniform(lo, hi));
    r->set_score(rng.uniform(-2, 1));
    r->set_success(rng.chance(0.5));
    if (!r->success()) {
      if (planner == "grasp") r->set_stage(rng.pick(std::vector<std::string>{"pregrasp", "grasp", "after_grasp", "operator"}));
      if (planner == "pour") r->set_stage(rng.pick(std::vector<std::string>{"prepour", "flow_control", "postpour", "operator"}));
      if (planner == "regrasp") r->set_stage(rng.pick(std::vector<std::string>{"regrasp_twice", "operator"}));
      if (planner == "path") r->set_stage(rng.pick(std::vector<std::string>{"path", "operator"}));
      r->set_reason("the executive said so");
    }
    if (planner == "path") {
      v1::PlanPathRequest* p = r->mutable_path();
      // The path query either repeats the situation or leaves it to the outcome's.
      if (rng.chance(0.3)) *p->mutable_situation() = *b.situation;
      setPathQuery(p, b, rng, limits);
      b.pp = "path";
      b.op = "path.options";
    }
  } else if (method == kSimulate) {
    auto* r = start<v1::SimulatePourRequest>(b);
    b.simulation = r;
    b.situation = r->mutable_situation();
    buildSituation(b, rng, explicit_style, false);
    if (explicit_style || rng.chance(0.5)) r->set_material(rng.pick(models().materialNames()));
    // At most 90 % of what the source holds of the material, the target below the fill.
    const DecodedSituation decoded = RequestDecoder(models(), limits).situation(*b.situation, "situation");
    const std::string material = !r->material().empty() ? r->material() : decoded.scene->material;
    const double capacity = InnerVolume(decoded.situation.source, InnerVolumeOptions{4}).capacity() *
                            models().material(material, "material").bulk_density;
    const double fill = std::min(rng.uniform(0.1, 0.3), 0.9 * capacity);
    // The scene's own fill may not fit another source or material: then the request sets one.
    const bool set_fill = explicit_style || rng.chance(0.5) || decoded.scene->fill_mass > 0.9 * capacity;
    if (set_fill) r->set_fill_mass(fill);
    const double held = set_fill ? fill : decoded.scene->fill_mass;
    if (explicit_style || rng.chance(0.5) || decoded.scene->target_amount > 0.9 * held)
      r->set_target_amount(std::min(rng.uniform(0.01, 0.09), 0.9 * held));
    r->set_known_fill(rng.chance(0.5));
    r->set_spreading(rng.chance(0.3));
    if (rng.chance(0.5)) r->set_max_flow_duration(rng.uniform(1, 120));
    r->set_seed(rng.next());
    if (rng.chance(0.5)) r->set_use_store(rng.chance(0.5));
    if (rng.chance(0.5)) r->set_max_robot_seconds(rng.uniform(10, std::min(900.0, limits.max_robot_seconds)));
  } else {
    throw std::invalid_argument("unknown method '" + method + "'");
  }
  return b;
}

// ---------------------------------------------------------------------------------------------
// Corruptions.

/// The field a corruption made bad, and what it did.
struct Damage {
  std::string field;
  std::string description;
};

using Apply = std::function<Damage(Base&, Rng&, const ServiceLimits&)>;

/// One catalogue entry.
struct Corruption {
  std::string kind;
  std::vector<std::string> methods;
  unsigned needs;
  Apply apply;
};

const std::vector<std::string> kSituationMethods = {kGrasp, kPour, kPath, kRegrasp, kSpreading, kOutcome, kSimulate};
const std::vector<std::string> kOptionMethods = {kGrasp, kPour, kPath, kRegrasp, kSpreading, kOutcome};
const std::vector<std::string> kBudgetMethods = {kGrasp, kPour, kPath, kRegrasp, kOutcome, kSpreading};
const std::vector<std::string> kPathMethods = {kPath, kOutcome};

std::string P(const Base& b, const std::string& field) { return join(b.sp, field); }
std::string PP(const Base& b, const std::string& field) { return join(b.pp, field); }
std::string OP(const Base& b, const std::string& field) { return join(b.op, field); }

v1::RobotState* ensureRobotState(Base& b, Rng& rng) {
  if (!b.situation->has_robot_state() || b.situation->robot_state().joint_positions_size() == 0)
    setRobotState(b.situation->mutable_robot_state(), *b.robot, *b.scene, rng);
  return b.situation->mutable_robot_state();
}

/// A request obstacle (one is added when the base has none).
int ensureObstacle(Base& b, Rng& rng) {
  if (b.situation->obstacles_size() == 0) addObstacle(b.situation, rng);
  return static_cast<int>(rng.index(static_cast<std::size_t>(b.situation->obstacles_size())));
}

/// An object of the request to change: an obstacle, or the table when the request gives one.
std::pair<v1::SceneObject*, std::string> pickObject(Base& b, Rng& rng) {
  if (b.situation->has_table() && rng.chance(0.35)) return {b.situation->mutable_table(), P(b, "table")};
  const int i = ensureObstacle(b, rng);
  return {b.situation->mutable_obstacles(i), indexed(P(b, "obstacles"), static_cast<std::size_t>(i))};
}

/// A shape of the request: object `path`.shapes[j].
std::pair<v1::ObjectShape*, std::string> pickShape(Base& b, Rng& rng) {
  auto [object, path] = pickObject(b, rng);
  const int j = static_cast<int>(rng.index(static_cast<std::size_t>(object->shapes_size())));
  return {object->mutable_shapes(j), indexed(path + ".shapes", static_cast<std::size_t>(j))};
}

/// A pose of the request to change, created valid when the base left it unset.
std::pair<v1::Pose*, std::string> pickPose(Base& b, Rng& rng) {
  std::vector<std::function<std::pair<v1::Pose*, std::string>()>> slots = {
      [&] { return std::pair{b.situation->mutable_base_pose(), P(b, "base_pose")}; },
      [&] { return std::pair{b.situation->mutable_source_pose(), P(b, "source_pose")}; },
      [&] { return std::pair{b.situation->mutable_receiver_pose(), P(b, "receiver_pose")}; },
      [&] {
        auto [object, path] = pickObject(b, rng);
        return std::pair{object->mutable_pose(), path + ".pose"};
      },
      [&] {
        auto [shape, path] = pickShape(b, rng);
        return std::pair{shape->mutable_origin(), path + ".origin"};
      },
  };
  if (b.held) slots.push_back([&] { return std::pair{b.situation->mutable_source_in_tool(), P(b, "source_in_tool")}; });
  if (b.path) slots.push_back([&] { return std::pair{b.path->mutable_target(), PP(b, "target")}; });
  return slots[rng.index(slots.size())]();
}

/// Sets orientation to a valid unit quaternion unless it has one.
v1::Quaternion* orientationOf(v1::Pose* pose, Rng& rng) {
  if (!pose->has_orientation()) setQuaternion(pose->mutable_orientation(), randomRotation(rng));
  return pose->mutable_orientation();
}

void setComponent(v1::Vector3* v, std::size_t axis, double value) {
  if (axis == 0) v->set_x(value);
  if (axis == 1) v->set_y(value);
  if (axis == 2) v->set_z(value);
}

void setComponent(v1::Quaternion* q, std::size_t axis, double value) {
  if (axis == 0) q->set_x(value);
  if (axis == 1) q->set_y(value);
  if (axis == 2) q->set_z(value);
  if (axis == 3) q->set_w(value);
}

/// A joint that has limits (not continuous).
int limitedJoint(const KinematicModel& model, Rng& rng) {
  std::vector<int> limited;
  for (int i = 0; i < model.dof(); ++i)
    if (!model.isContinuous(i)) limited.push_back(i);
  return rng.pick(limited);
}

/// The request index of arm variable `v` in a robot state (names may reorder them).
int requestIndexOf(const v1::RobotState& state, const KinematicModel& model, int v) {
  if (state.joint_names_size() == 0) return v;
  for (int i = 0; i < state.joint_names_size(); ++i)
    if (state.joint_names(i) == model.jointNames()[static_cast<std::size_t>(v)]) return i;
  throw std::logic_error("joint not named in the base");
}

/// Corrupts one shape size dimension with `value`; returns the field.
std::string setShapeSize(v1::Shape* shape, const std::string& path, double value, Rng& rng) {
  switch (shape->geometry_case()) {
    case v1::Shape::kBox:
      setComponent(shape->mutable_box()->mutable_size(), rng.index(3), value);
      return path + ".box.size";
    case v1::Shape::kSphere:
      shape->mutable_sphere()->set_radius(value);
      return path + ".sphere.radius";
    case v1::Shape::kCylinder:
      if (rng.chance(0.5)) {
        shape->mutable_cylinder()->set_radius(value);
        return path + ".cylinder.radius";
      }
      shape->mutable_cylinder()->set_length(value);
      return path + ".cylinder.length";
    case v1::Shape::kCapsule:
      if (rng.chance(0.5)) {
        shape->mutable_capsule()->set_radius(value);
        return path + ".capsule.radius";
      }
      shape->mutable_capsule()->set_length(value);
      return path + ".capsule.length";
    case v1::Shape::GEOMETRY_NOT_SET: break;
  }
  throw std::logic_error("a base shape without geometry");
}

Damage shapeSize(Base& b, Rng& rng, double value, const char* what) {
  auto [shape, path] = pickShape(b, rng);
  const std::string field = setShapeSize(shape->mutable_shape(), path + ".shape", value, rng);
  return {field, std::string(what) + " shape size"};
}

/// A container slot of the situation: source or receiver.
std::pair<v1::ContainerRef*, std::string> pickContainer(Base& b, Rng& rng) {
  if (rng.chance(0.5)) return {b.situation->mutable_source(), P(b, "source")};
  return {b.situation->mutable_receiver(), P(b, "receiver")};
}

/// Sets one inline YAML container text; returns its field.
Damage inlineYaml(Base& b, Rng& rng, const std::function<std::string(const std::string&)>& make, const char* what) {
  const bool source = rng.chance(0.5);
  v1::ContainerRef* ref = source ? b.situation->mutable_source() : b.situation->mutable_receiver();
  ref->set_yaml(make(source ? kSourceYaml : kReceiverYaml));
  return {P(b, source ? "source.yaml" : "receiver.yaml"), what};
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("'" + from + "' is not in the inline YAML");
  return text.replace(at, from.size(), to);
}

/// Removes the line holding `key` at the start of a line, and its indented continuation.
std::string withoutKey(const std::string& text, const std::string& key) {
  std::string out;
  bool skipping = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos + 1);
    pos = end == std::string::npos ? text.size() : end + 1;
    if (line.rfind(key + ":", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && !line.empty() && line[0] == ' ') continue;
    skipping = false;
    out += line;
  }
  return out;
}

/// The known parameters of the base's planner (for the options being changed).
std::vector<KnownParameter> baseParameters(const Base& b, const ServiceLimits& limits) {
  return knownParameters(b.planner, limits);
}

std::string parameterField(const Base& b, const std::string& name) { return OP(b, "parameters") + "[\"" + name + "\"]"; }

v1::Budget* budgetOf(Base& b) { return b.options->mutable_budget(); }

/// The polygon of a spreading base over a polygon.
google::protobuf::RepeatedPtrField<v1::Vector2>* polygonOf(Base& b) { return b.spreading->mutable_polygon(); }

void addPoint(google::protobuf::RepeatedPtrField<v1::Vector2>* polygon, double x, double y) {
  v1::Vector2* p = polygon->Add();
  p->set_x(x);
  p->set_y(y);
}

std::vector<Corruption> catalogue() {
  std::vector<Corruption> c;
  const auto add = [&](std::string kind, std::vector<std::string> methods, unsigned needs, Apply apply) {
    c.push_back({std::move(kind), std::move(methods), needs, std::move(apply)});
  };

  // --- Robot state.
  add("nonfinite_joint", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    v1::RobotState* state = ensureRobotState(b, rng);
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(state->joint_positions_size())));
    state->set_joint_positions(i, nonFinite(rng));
    return {indexed(P(b, "robot_state.joint_positions"), static_cast<std::size_t>(i)), "non-finite joint value"};
  });
  add("joint_out_of_limits", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    v1::RobotState* state = ensureRobotState(b, rng);
    const KinematicModel& model = *b.robot;
    const bool continuous = rng.chance(0.25) && [&] {
      for (int v = 0; v < model.dof(); ++v)
        if (model.isContinuous(v)) return true;
      return false;
    }();
    int v = 0;
    double value = 0.0;
    if (continuous) {
      while (!model.isContinuous(v)) ++v;
      value = (rng.chance(0.5) ? 1 : -1) * rng.pick(std::vector<double>{1e3, 1e9, 1e300});
    } else {
      v = limitedJoint(model, rng);
      value = rng.chance(0.5) ? model.upperLimits()[v] + rng.uniform(1e-6, 1.0)
                              : model.lowerLimits()[v] - rng.uniform(1e-6, 1.0);
    }
    const int i = requestIndexOf(*state, model, v);
    state->set_joint_positions(i, value);
    return {indexed(P(b, "robot_state.joint_positions"), static_cast<std::size_t>(i)),
            continuous ? "continuous joint far beyond any turn" : "joint value outside its limits"};
  });
  add("wrong_joint_count", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    v1::RobotState* state = ensureRobotState(b, rng);
    state->clear_joint_names();
    const int dof = b.robot->dof();
    int n = dof;
    while (n == dof) n = static_cast<int>(rng.between(1, dof + 4));
    state->clear_joint_positions();
    for (int i = 0; i < n; ++i) state->add_joint_positions(0.0);
    return {P(b, "robot_state.joint_positions"), std::to_string(n) + " joint values for " + std::to_string(dof) + " joints"};
  });
  add("oversize_joints", {kGrasp, kPour, kPath, kRegrasp, kSpreading, kOutcome, kSimulate}, kSituation,
      [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
        const int n = static_cast<int>(limits.max_joints + 1 + rng.index(50));
        if (b.path && rng.chance(0.4)) {
          b.path->clear_target_joints();
          for (int i = 0; i < n; ++i) b.path->add_target_joints(0.0);
          return {PP(b, "target_joints"), "oversize target_joints"};
        }
        v1::RobotState* state = ensureRobotState(b, rng);
        if (rng.chance(0.5)) {
          for (int i = state->joint_positions_size(); i < n; ++i) state->add_joint_positions(0.0);
          return {P(b, "robot_state.joint_positions"), "oversize joint_positions"};
        }
        for (int i = state->joint_names_size(); i < n; ++i) state->add_joint_names("j" + std::to_string(i));
        return {P(b, "robot_state.joint_names"), "oversize joint_names"};
      });
  add("bad_joint_names", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    v1::RobotState* state = ensureRobotState(b, rng);
    const KinematicModel& model = *b.robot;
    if (state->joint_names_size() == 0)
      for (const std::string& name : model.jointNames()) state->add_joint_names(name);
    const std::string names = P(b, "robot_state.joint_names");
    switch (rng.index(4)) {
      case 0: {
        const int i = static_cast<int>(rng.index(static_cast<std::size_t>(model.dof())));
        state->set_joint_names(i, rng.pick(std::vector<std::string>{"elbow_9", "", "IIWA_JOINT_1", "joint\n1"}));
        return {indexed(names, static_cast<std::size_t>(i)), "unknown joint name"};
      }
      case 1: {
        const int i = static_cast<int>(rng.between(1, model.dof() - 1));
        state->set_joint_names(i, state->joint_names(static_cast<int>(rng.index(static_cast<std::size_t>(i)))));
        return {indexed(names, static_cast<std::size_t>(i)), "duplicate joint name"};
      }
      case 2:
        state->mutable_joint_names()->RemoveLast();
        return {names, "one joint name too few"};
      default:
        state->clear_joint_positions();
        return {names, "joint names without joint positions"};
    }
  });
  add("nonfinite_gripper", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    ensureRobotState(b, rng)->set_gripper_opening(nonFinite(rng));
    return {P(b, "robot_state.gripper_opening"), "non-finite gripper opening"};
  });
  add("gripper_out_of_range", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const auto [lo, hi] = openingRange(*b.robot);
    ensureRobotState(b, rng)->set_gripper_opening(rng.chance(0.5) ? lo - rng.uniform(1e-6, 0.1) : hi + rng.uniform(1e-6, 0.1));
    return {P(b, "robot_state.gripper_opening"), "gripper opening outside the gripper's range"};
  });

  // --- Poses.
  add("nonfinite_position", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [pose, path] = pickPose(b, rng);
    setComponent(pose->mutable_position(), rng.index(3), nonFinite(rng));
    return {path + ".position", "non-finite position"};
  });
  add("position_out_of_range", kSituationMethods, kSituation,
      [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
        auto [pose, path] = pickPose(b, rng);
        const double magnitude = rng.chance(0.3) ? 1e300 : limits.max_coordinate * rng.uniform(1.001, 10.0);
        setComponent(pose->mutable_position(), rng.index(3), rng.chance(0.5) ? magnitude : -magnitude);
        return {path + ".position", "position beyond max_coordinate"};
      });
  add("nonfinite_quaternion", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [pose, path] = pickPose(b, rng);
    setComponent(orientationOf(pose, rng), rng.index(4), nonFinite(rng));
    return {path + ".orientation", "non-finite quaternion"};
  });
  add("zero_quaternion", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [pose, path] = pickPose(b, rng);
    setQuaternion(pose->mutable_orientation(), Eigen::Quaterniond(0, 0, 0, 0));
    return {path + ".orientation", "all-zero quaternion"};
  });
  add("scaled_quaternion", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [pose, path] = pickPose(b, rng);
    const double scale = rng.pick(std::vector<double>{1e-3, 0.5, 0.99, 1.0 + 1e-5, 1.01, 2.0, 1e10});
    v1::Quaternion* q = orientationOf(pose, rng);
    setQuaternion(q, Eigen::Quaterniond(scale * q->w(), scale * q->x(), scale * q->y(), scale * q->z()));
    return {path + ".orientation", "quaternion of norm " + std::to_string(scale)};
  });

  // --- Names.
  add("unknown_robot", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    std::string name = rng.pick(std::vector<std::string>{"ur5", "iiwa7", "../robots/iiwa14", "IIWA14"});
    if (!b.explicit_style && rng.chance(0.4))  // a known robot that is not the scene's
      for (const std::string& other : models().robotNames())
        if (other != b.scene->robot) name = other;
    b.situation->set_robot(name);
    return {P(b, "robot"), "robot '" + name + "'"};
  });
  add("unknown_container", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [ref, path] = pickContainer(b, rng);
    ref->set_model(rng.pick(std::vector<std::string>{"teapot", "", "cup_wide.yaml", "/etc/passwd", "../containers/mug",
                                                     std::string("cup_wide\0", 9), "mug\x1b[2J"}));
    return {path + ".model", "container '" + ref->model() + "'"};
  });
  add("unknown_scene", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.situation->set_scene(rng.pick(std::vector<std::string>{"kitchen", "iiwa14_default ", "../scenes/iiwa14_default", "."}));
    return {P(b, "scene"), "scene '" + b.situation->scene() + "'"};
  });
  add("unknown_material", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_material(rng.pick(std::vector<std::string>{"sand", "Rice", "water\n", "../materials/rice"}));
    return {"material", "material '" + b.simulation->material() + "'"};
  });
  add("not_graspable_source", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    if (rng.chance(0.3)) {
      b.situation->mutable_source()->set_yaml(kReceiverYaml);
    } else {
      static const std::vector<std::string> ungraspable = containerNames(Slot::NotGraspable);
      b.situation->mutable_source()->set_model(rng.pick(ungraspable));
    }
    return {P(b, "source"), "a source without a graspable part"};
  });
  add("empty_container_ref", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [ref, path] = pickContainer(b, rng);
    ref->Clear();
    return {path, "container reference with neither model nor yaml"};
  });

  // --- Oversize strings, one field at a time.
  add("oversize_string", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const std::string text = oversizeText(limits, rng);
    std::vector<std::function<Damage()>> slots = {
        [&]() -> Damage { b.situation->set_scene(text); return {P(b, "scene"), "oversize scene name"}; },
        [&]() -> Damage { b.situation->set_robot(text); return {P(b, "robot"), "oversize robot name"}; },
        [&]() -> Damage {
          auto [ref, path] = pickContainer(b, rng);
          ref->set_model(text);
          return {path + ".model", "oversize container name"};
        },
        [&]() -> Damage {
          const int i = ensureObstacle(b, rng);
          b.situation->mutable_obstacles(i)->set_name(text);
          return {indexed(P(b, "obstacles"), static_cast<std::size_t>(i)) + ".name", "oversize obstacle name"};
        },
        [&]() -> Damage {
          auto [shape, path] = pickShape(b, rng);
          shape->set_name(text);
          return {path + ".name", "oversize shape name"};
        },
        [&]() -> Damage {
          v1::RobotState* state = ensureRobotState(b, rng);
          if (state->joint_names_size() == 0)
            for (const std::string& name : b.robot->jointNames()) state->add_joint_names(name);
          const int i = static_cast<int>(rng.index(static_cast<std::size_t>(state->joint_names_size())));
          state->set_joint_names(i, text);
          return {indexed(P(b, "robot_state.joint_names"), static_cast<std::size_t>(i)), "oversize joint name"};
        },
    };
    if (b.options)
      slots.push_back([&]() -> Damage {
        (*b.options->mutable_parameters())[text] = 1.0;
        return {OP(b, "parameters"), "oversize parameter name"};
      });
    if (b.outcome)
      slots.push_back([&]() -> Damage {
        if (rng.chance(0.5)) {
          b.outcome->set_reason(text);
          return {"reason", "oversize reason"};
        }
        b.outcome->set_stage(text);
        return {"stage", "oversize stage"};
      });
    if (b.simulation)
      slots.push_back([&]() -> Damage { b.simulation->set_material(text); return {"material", "oversize material"}; });
    if (b.path && b.path->allowed_contacts_size() > 0)
      slots.push_back([&]() -> Damage {
        b.path->mutable_allowed_contacts(0)->set_body_b(text);
        return {PP(b, "allowed_contacts[0].body_b"), "oversize body name"};
      });
    return slots[rng.index(slots.size())]();
  });

  // --- Objects and shapes.
  add("oversize_obstacles", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const auto n = static_cast<int>(limits.max_obstacles + 1 + rng.index(20));
    while (b.situation->obstacles_size() < n) addObstacle(b.situation, rng);
    return {P(b, "obstacles"), std::to_string(n) + " obstacles"};
  });
  add("oversize_shapes", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    auto [object, path] = pickObject(b, rng);
    const auto n = static_cast<int>(limits.max_shapes + 1 + rng.index(20));
    while (object->shapes_size() < n) setRandomShape(object->add_shapes()->mutable_shape(), rng);
    return {path + ".shapes", std::to_string(n) + " shapes"};
  });
  add("empty_shapes", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [object, path] = pickObject(b, rng);
    object->clear_shapes();
    return {path + ".shapes", "an object without shapes"};
  });
  add("missing_geometry", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto [shape, path] = pickShape(b, rng);
    switch (rng.index(3)) {
      case 0: shape->clear_shape(); return {path + ".shape", "shape message missing"};
      case 1: shape->mutable_shape()->Clear(); return {path + ".shape", "shape without geometry"};
      default: shape->mutable_shape()->mutable_box()->clear_size(); return {path + ".shape.box.size", "box without size"};
    }
  });
  add("nonfinite_shape_size", kSituationMethods, kSituation,
      [](Base& b, Rng& rng, const ServiceLimits&) { return shapeSize(b, rng, nonFinite(rng), "non-finite"); });
  add("nonpositive_shape_size", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    return shapeSize(b, rng, rng.pick(std::vector<double>{0.0, -0.0, -0.05, -1e300}), "non-positive");
  });
  add("oversize_shape_size", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits& limits) {
    return shapeSize(b, rng, rng.chance(0.3) ? 1e300 : 2.0 * limits.max_coordinate * rng.uniform(1.001, 100.0), "oversize");
  });
  add("bad_object_name", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const int variant = static_cast<int>(rng.index(5));
    if (variant == 0 && b.situation->has_table()) {
      b.situation->mutable_table()->set_name(rng.pick(std::vector<std::string>{"desk", "Table", "table "}));
      return {P(b, "table.name"), "table named otherwise"};
    }
    if (variant == 1) {  // two shapes of one object with the same name
      auto [object, path] = pickObject(b, rng);
      v1::ObjectShape* copy = object->add_shapes();
      *copy = object->shapes(0);
      if (copy->name().empty()) copy->set_name("shape0");
      return {indexed(path + ".shapes", static_cast<std::size_t>(object->shapes_size() - 1)) + ".name",
              "duplicate shape name"};
    }
    const int i = ensureObstacle(b, rng);
    v1::SceneObject* o = b.situation->mutable_obstacles(i);
    const std::string field = indexed(P(b, "obstacles"), static_cast<std::size_t>(i)) + ".name";
    if (variant == 2) {
      o->set_name(rng.pick(std::vector<std::string>{"table", "source", "receiver", "source_put", "receiver_true"}));
      return {field, "reserved obstacle name"};
    }
    if (variant == 3) {
      o->clear_name();
      return {field, "empty obstacle name"};
    }
    // A name used before: an earlier obstacle of the request or one of the base scene.
    std::vector<std::string> used;
    for (int k = 0; k < i; ++k) used.push_back(b.situation->obstacles(k).name());
    if (!b.explicit_style)
      for (const SceneObject& s : b.scene->obstacles) used.push_back(s.name);
    if (used.empty()) {
      addObstacle(b.situation, rng);
      const int last = b.situation->obstacles_size() - 1;
      b.situation->mutable_obstacles(last)->set_name(b.situation->obstacles(0).name());
      return {indexed(P(b, "obstacles"), static_cast<std::size_t>(last)) + ".name", "duplicate obstacle name"};
    }
    o->set_name(rng.pick(used));
    return {field, "duplicate obstacle name"};
  });

  // --- Inline container YAML.
  add("yaml_syntax_error", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    const int variant = static_cast<int>(rng.index(4));
    return inlineYaml(b, rng, [variant](const std::string& yaml) {
      switch (variant) {
        case 0: return replaced(yaml, "empty_mass:", "empty_mass: [0.1,");
        case 1: return yaml + "collision: {name: \"open\n";
        case 2: return replaced(yaml, "inner:", "inner: : :\n  - x\n");
        default: return std::string("{{{ name: ]");
      }
    }, "YAML syntax error");
  });
  add("yaml_unknown_key", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    const bool nested = rng.chance(0.5);
    return inlineYaml(b, rng, [nested](const std::string& yaml) {
      return nested ? replaced(yaml, "inner:\n", "inner:\n  volume_litres: 0.3\n") : yaml + "colour: red\n";
    }, "unknown key in the container model");
  });
  add("yaml_deep_nesting", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    const int depth = static_cast<int>(rng.between(70, 3000));
    const int variant = static_cast<int>(rng.index(3));
    return inlineYaml(b, rng, [depth, variant](const std::string& yaml) {
      std::string deep;
      if (variant == 0) deep = std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']');
      if (variant == 1) {
        for (int i = 0; i < depth; ++i) deep += "{a: ";
        deep += "1" + std::string(static_cast<std::size_t>(depth), '}');
      }
      if (variant == 2)
        for (int i = 0; i < depth; ++i) deep += "- ";
      return yaml + "description: " + deep + "\n";
    }, "deeply nested YAML");
  });
  add("yaml_oversize", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits& limits) {
    const std::size_t size = limits.max_yaml_bytes + 1 + rng.index(1000);
    return inlineYaml(b, rng, [size](const std::string& yaml) {
      std::string padded = yaml;
      while (padded.size() < size) padded += "# padding padding padding padding padding padding padding\n";
      return padded;
    }, "oversize inline YAML");
  });
  add("yaml_bad_value", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    const int variant = static_cast<int>(rng.index(8));
    return inlineYaml(b, rng, [variant](const std::string& yaml) {
      switch (variant) {
        case 0: return replaced(yaml, "empty_mass: 0.", "empty_mass: -0.");
        case 1: return replaced(yaml, "empty_mass: 0.", "empty_mass: .nan #");
        case 2: return replaced(yaml, "empty_mass: 0.", "empty_mass: heavy #");
        case 3: return replaced(yaml, "role: ", "role: sieve #");
        case 4: return replaced(yaml, "height: 0.0", "height: -0.0");
        case 5: return std::string("- 1\n- 2\n");
        case 6: return std::string();
        default: return replaced(yaml, "mouth_opening: 0.", "mouth_opening: .inf #");
      }
    }, "bad value in the container model");
  });
  add("yaml_missing_key", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) {
    const std::string key = rng.pick(std::vector<std::string>{"name", "role", "empty_mass", "mouth", "collision", "inner"});
    return inlineYaml(b, rng, [key](const std::string& yaml) { return withoutKey(yaml, key); },
                      "container model without a required key");
  });

  // --- Missing messages and held state.
  add("missing_required", kSituationMethods, kSituation, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    std::vector<std::function<Damage()>> slots;
    if (b.method != kSpreading)
      slots.push_back([&]() -> Damage { b.situation->Clear(); return {b.sp, "empty situation"}; });
    if (b.explicit_style) {
      slots.push_back([&]() -> Damage { b.situation->clear_robot(); return {P(b, "robot"), "no robot"}; });
      slots.push_back([&]() -> Damage { b.situation->clear_source(); return {P(b, "source"), "no source"}; });
      slots.push_back([&]() -> Damage { b.situation->clear_receiver(); return {P(b, "receiver"), "no receiver"}; });
      slots.push_back([&]() -> Damage { b.situation->clear_table(); return {P(b, "table"), "no table"}; });
    }
    if (b.path)
      slots.push_back([&]() -> Damage { b.path->clear_target(); return {PP(b, "target"), "no target"}; });
    if (b.outcome && b.outcome->planner() == "path")
      slots.push_back([&]() -> Damage { b.outcome->clear_path(); return {"path", "no path query"}; });
    if (b.method == kSpreading)
      slots.push_back([&]() -> Damage {
        b.spreading->clear_situation();
        return {"polygon", "neither polygon nor situation"};
      });
    return slots[rng.index(slots.size())]();
  });
  add("held_mismatch", {kGrasp, kPour, kRegrasp, kOutcome, kSimulate}, kSituation | kNotPath,
      [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
        if (b.held) {
          b.situation->clear_source_in_tool();
          return {P(b, "source_in_tool"), "the source not held for a planner that needs it held"};
        }
        setPose(b.situation->mutable_source_in_tool(), Vec3(0, 0, 0.05), Eigen::Quaterniond::Identity());
        return {P(b, "source_in_tool"), "the source held for a call that needs it free"};
      });

  // --- Spreading polygons.
  add("polygon_empty", {kSpreading}, kPolygon, [](Base& b, Rng&, const ServiceLimits&) -> Damage {
    polygonOf(b)->Clear();
    return {"polygon", "empty polygon and no situation"};
  });
  add("polygon_too_few_points", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto* polygon = polygonOf(b);
    const int keep = static_cast<int>(rng.between(1, 2));
    while (polygon->size() > keep) polygon->RemoveLast();
    return {"polygon", std::to_string(keep) + " polygon points"};
  });
  add("polygon_duplicate_points", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto* polygon = polygonOf(b);
    if (rng.chance(0.4)) {  // every point the same, or two distinct points repeated
      const v1::Vector2 a = polygon->Get(0), c = polygon->Get(1);
      const bool two = rng.chance(0.5);
      for (int i = 0; i < polygon->size(); ++i) *polygon->Mutable(i) = (two && i % 2 == 1) ? c : a;
      return {"polygon", "polygon of repeated points"};
    }
    // A point repeated later, not next to itself: the boundary touches itself there.
    while (polygon->size() > 3 && polygon->Get(polygon->size() - 1).x() == polygon->Get(0).x() &&
           polygon->Get(polygon->size() - 1).y() == polygon->Get(0).y())
      polygon->RemoveLast();
    const int n = polygon->size();
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(n)));
    const int at = (i + 2 + static_cast<int>(rng.index(static_cast<std::size_t>(std::max(1, n - 3))))) % n;
    const v1::Vector2 copy = polygon->Get(i);
    polygon->Add();
    for (int k = polygon->size() - 1; k > at; --k) *polygon->Mutable(k) = polygon->Get(k - 1);
    *polygon->Mutable(at) = copy;
    return {"polygon", "polygon point " + std::to_string(i) + " repeated at " + std::to_string(at)};
  });
  add("polygon_self_intersecting", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto* polygon = polygonOf(b);
    // Distinct points: a closed polygon repeats its first at the end.
    const int n = polygon->size() - (polygon->size() > 1 && polygon->Get(polygon->size() - 1).x() == polygon->Get(0).x() ? 1 : 0);
    if (n < 4 || rng.chance(0.3)) {  // a bow-tie (swapping two points of a triangle only turns it)
      polygon->Clear();
      const double s = rng.uniform(0.05, 0.3), skew = rng.uniform(0.0, 0.5);
      addPoint(polygon, 0, 0);
      addPoint(polygon, s, s * (1 + skew));
      addPoint(polygon, s, 0);
      addPoint(polygon, 0, s);
      return {"polygon", "bow-tie polygon"};
    }
    // Two neighbouring points of a convex polygon swapped: the edges around them cross.
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(n - 1)));
    polygon->SwapElements(i, i + 1);
    if (n < polygon->size()) *polygon->Mutable(n) = polygon->Get(0);
    return {"polygon", "polygon points " + std::to_string(i) + " and " + std::to_string(i + 1) + " swapped"};
  });
  add("polygon_zero_area", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto* polygon = polygonOf(b);
    polygon->Clear();
    const int n = static_cast<int>(rng.between(3, 8));
    const double dx = rng.uniform(-1, 1), dy = rng.uniform(-1, 1);
    for (int i = 0; i < n; ++i) addPoint(polygon, 0.1 + i * dx * 0.01, 0.2 + i * dy * 0.01);
    return {"polygon", "collinear polygon"};
  });
  add("nonfinite_polygon", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto* polygon = polygonOf(b);
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(polygon->size())));
    if (rng.chance(0.5)) polygon->Mutable(i)->set_x(nonFinite(rng));
    else polygon->Mutable(i)->set_y(nonFinite(rng));
    return {indexed("polygon", static_cast<std::size_t>(i)), "non-finite polygon point"};
  });
  add("polygon_out_of_range", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    auto* polygon = polygonOf(b);
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(polygon->size())));
    const double far = (rng.chance(0.5) ? 1 : -1) * limits.max_coordinate * rng.uniform(1.001, 1e6);
    if (rng.chance(0.5)) polygon->Mutable(i)->set_x(far);
    else polygon->Mutable(i)->set_y(far);
    return {indexed("polygon", static_cast<std::size_t>(i)), "polygon point beyond max_coordinate"};
  });
  add("oversize_polygon", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    auto* polygon = polygonOf(b);
    polygon->Clear();
    const int n = static_cast<int>(limits.max_polygon_points + 1 + rng.index(100));
    for (int i = 0; i < n; ++i) addPoint(polygon, 0.1 * std::cos(2 * kPi * i / n), 0.1 * std::sin(2 * kPi * i / n));
    return {"polygon", std::to_string(n) + " polygon points"};
  });
  add("polygon_too_large", {kSpreading}, kPolygon, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    // Within max_coordinate, but too large for the coverage grid or the pattern's cycles.
    auto* polygon = polygonOf(b);
    polygon->Clear();
    const double h = limits.max_coordinate * rng.uniform(0.6, 1.0);
    addPoint(polygon, -h, -h);
    addPoint(polygon, h, -h);
    addPoint(polygon, h, h);
    addPoint(polygon, -h, h);
    b.options->mutable_parameters()->clear();
    if (rng.chance(0.5)) (*b.options->mutable_parameters())["coverage_cell"] = 1e-4;
    return {"polygon", "a square of " + std::to_string(2 * h) + " m"};
  });

  // --- Budgets.
  add("budget_evaluations_out_of_range", kBudgetMethods, kOptions,
      [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
        const std::vector<long long> values = {-1, -1000, std::numeric_limits<long long>::min(),
                                               static_cast<long long>(limits.max_evaluations) + 1,
                                               std::numeric_limits<long long>::max()};
        budgetOf(b)->set_max_evaluations(rng.pick(values));
        return {OP(b, "budget.max_evaluations"), "max_evaluations " + std::to_string(budgetOf(b)->max_evaluations())};
      });
  add("budget_deadline_out_of_range", kBudgetMethods, kOptions,
      [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
        const std::vector<double> values = {-1e-9, -0.5, -1e300, limits.max_deadline_seconds * 1.0001,
                                            limits.max_deadline_seconds + 1.0, 1e300};
        budgetOf(b)->set_deadline_seconds(rng.pick(values));
        return {OP(b, "budget.deadline_seconds"), "deadline " + std::to_string(budgetOf(b)->deadline_seconds())};
      });
  add("nonfinite_budget", kBudgetMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    budgetOf(b)->set_deadline_seconds(nonFinite(rng));
    return {OP(b, "budget.deadline_seconds"), "non-finite deadline"};
  });

  // --- Named parameters.
  add("unknown_parameter", kOptionMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    std::vector<std::string> names = {"pregrasp_factr", "", "stack.", "stack.unknown", "ompl.", "SAMPLES", "raise ",
                                      std::string("samples\0", 8)};
    // A name of another planner's table.
    names.push_back(b.planner == "grasp" ? "raise" : "pregrasp_factor");
    const std::string name = rng.pick(names);
    (*b.options->mutable_parameters())[name] = 1.0;
    return {parameterField(b, printableText(name)), "unknown parameter '" + printableText(name) + "'"};
  });
  add("parameter_out_of_range", kOptionMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const KnownParameter p = rng.pick(baseParameters(b, limits));
    b.options->mutable_parameters()->clear();
    (*b.options->mutable_parameters())[p.name] = p.invalid;
    return {parameterField(b, p.name), std::string(p.name) + " = " + std::to_string(p.invalid)};
  });
  add("nonfinite_parameter", kOptionMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const KnownParameter p = rng.pick(baseParameters(b, limits));
    b.options->mutable_parameters()->clear();
    (*b.options->mutable_parameters())[p.name] = nonFinite(rng);
    return {parameterField(b, p.name), std::string("non-finite ") + p.name};
  });
  add("non_integer_parameter", kOptionMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    std::vector<KnownParameter> integral;
    for (const KnownParameter& p : baseParameters(b, limits))
      if (p.integral) integral.push_back(p);
    const KnownParameter p = rng.pick(integral);
    b.options->mutable_parameters()->clear();
    (*b.options->mutable_parameters())[p.name] = p.valid + rng.pick(std::vector<double>{0.5, 1e-9, 0.25});
    return {parameterField(b, p.name), std::string("fractional ") + p.name};
  });
  add("oversize_parameters", kOptionMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const std::size_t n = limits.max_parameters + 1 + rng.index(20);
    for (std::size_t i = 0; b.options->parameters().size() < n; ++i) {
      std::string name = "p";  // appended, not "p" + ...: GCC 12 warns falsely (-Wrestrict) on that
      name.append(std::to_string(i));
      (*b.options->mutable_parameters())[name] = 1.0;
    }
    return {OP(b, "parameters"), std::to_string(n) + " named parameters"};
  });
  add("inconsistent_parameters", {kGrasp, kPour}, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    auto& map = *b.options->mutable_parameters();
    map.clear();
    if (b.planner == "grasp") {
      if (rng.chance(0.5)) map["good_margin"] = 0.02;  // below the default min_margin 0.03
      else map["min_margin"] = 0.06;                   // above the default good_margin 0.05
      return {parameterField(b, "good_margin"), "good_margin below min_margin"};
    }
    const double ratio = rng.uniform(0.2, 0.9);
    map["min_ratio"] = ratio;
    map["max_ratio"] = rng.chance(0.5) ? ratio : ratio - 0.1;
    return {parameterField(b, "max_ratio"), "max_ratio not above min_ratio"};
  });

  // --- Path queries.
  add("bad_enum", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const int value = rng.pick(std::vector<int>{3, 4, 99, -1, std::numeric_limits<int>::max()});
    b.path->set_method(static_cast<v1::PathMethod>(value));
    return {PP(b, "method"), "path method " + std::to_string(value)};
  });
  add("bad_target_joints", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const KinematicModel& model = *b.robot;
    const std::string field = PP(b, "target_joints");
    if (rng.chance(0.4)) {
      b.path->clear_target_joints();
      int n = model.dof();
      while (n == model.dof()) n = static_cast<int>(rng.between(1, model.dof() + 3));
      for (int i = 0; i < n; ++i) b.path->add_target_joints(0.0);
      return {field, std::to_string(n) + " target joints"};
    }
    if (b.path->target_joints_size() == 0) {
      const Eigen::VectorXd q = validJoints(model, model.midConfiguration(), rng);
      for (int i = 0; i < model.dof(); ++i) b.path->add_target_joints(q[i]);
    }
    const int v = limitedJoint(model, rng);
    b.path->set_target_joints(v, model.upperLimits()[v] + rng.uniform(1e-6, 2.0));
    return {indexed(field, static_cast<std::size_t>(v)), "target joint beyond its limit"};
  });
  add("nonfinite_path_value", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    switch (rng.index(3)) {
      case 0: b.path->set_gripper_opening(nonFinite(rng)); return {PP(b, "gripper_opening"), "non-finite opening"};
      case 1: b.path->set_max_source_tilt(nonFinite(rng)); return {PP(b, "max_source_tilt"), "non-finite tilt"};
      default: {
        if (b.path->target_joints_size() == 0)
          for (int i = 0; i < b.robot->dof(); ++i) b.path->add_target_joints(b.robot->midConfiguration()[i]);
        const int i = static_cast<int>(rng.index(static_cast<std::size_t>(b.path->target_joints_size())));
        b.path->set_target_joints(i, nonFinite(rng));
        return {indexed(PP(b, "target_joints"), static_cast<std::size_t>(i)), "non-finite target joint"};
      }
    }
  });
  add("path_value_out_of_range", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    if (rng.chance(0.5)) {
      const auto [lo, hi] = openingRange(*b.robot);
      b.path->set_gripper_opening(rng.chance(0.5) ? lo - rng.uniform(1e-6, 1.0) : hi + rng.uniform(1e-6, 1.0));
      return {PP(b, "gripper_opening"), "opening outside the gripper's range"};
    }
    b.path->set_max_source_tilt(rng.pick(std::vector<double>{0.0, -0.1, 3.2, 100.0}));
    return {PP(b, "max_source_tilt"), "tilt bound outside (0, pi]"};
  });
  add("bad_allowed_contact", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    v1::AllowedContact* c = b.path->add_allowed_contacts();
    const std::string field = indexed(PP(b, "allowed_contacts"), static_cast<std::size_t>(b.path->allowed_contacts_size() - 1));
    switch (rng.index(3)) {
      case 0: c->set_body_b("table"); return {field + ".body_a", "contact pair without body_a"};
      case 1: c->set_body_a("table"); return {field + ".body_b", "contact pair without body_b"};
      default: {
        // A body neither world has: no robot link, container, table or obstacle of that name.
        c->set_body_a("source");
        c->set_body_b(rng.pick(std::vector<std::string>{"teapot", "Table", "source_put", "iiwa_link_99", "shape0"}));
        return {field + ".body_b", "contact with unknown body '" + c->body_b() + "'"};
      }
    }
  });
  add("oversize_allowed_contacts", kPathMethods, kOptions, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const auto n = static_cast<int>(limits.max_allowed_contacts + 1 + rng.index(20));
    while (b.path->allowed_contacts_size() < n) {
      v1::AllowedContact* c = b.path->add_allowed_contacts();
      c->set_body_a("source");
      c->set_body_b("obstacle_" + std::to_string(b.path->allowed_contacts_size()));
    }
    return {PP(b, "allowed_contacts"), std::to_string(n) + " allowed contacts"};
  });

  // --- Outcomes.
  add("bad_planner", {kOutcome}, kAny, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    const std::string name = rng.pick(std::vector<std::string>{"", "grasping", "GRASP", "spreading", "path ", oversizeText(limits, rng)});
    b.outcome->set_planner(name);
    return {"planner", "planner '" + name.substr(0, 20) + "'"};
  });
  add("bad_outcome_parameters", {kOutcome}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const int dimension = b.outcome->parameters_size();
    int n = dimension;
    while (n == dimension) n = static_cast<int>(rng.between(0, 8));
    b.outcome->clear_parameters();
    for (int i = 0; i < n; ++i) b.outcome->add_parameters(0.1);
    return {"parameters", std::to_string(n) + " parameters for " + std::to_string(dimension)};
  });
  add("nonfinite_outcome_value", {kOutcome}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    if (rng.chance(0.3)) {
      b.outcome->set_score(nonFinite(rng));
      return {"score", "non-finite score"};
    }
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(b.outcome->parameters_size())));
    b.outcome->set_parameters(i, nonFinite(rng));
    return {indexed("parameters", static_cast<std::size_t>(i)), "non-finite parameter"};
  });
  add("outcome_parameter_outside_box", {kOutcome}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    // Finite, but no plan the planner could have made: beyond its box by up to its width.
    const auto box = parameterBox(b.outcome->planner());
    const auto i = rng.index(box.size());
    const auto [lo, hi] = box[i];
    b.outcome->set_parameters(static_cast<int>(i), rng.chance(0.5) ? hi + rng.uniform(1e-6, 1.0) * (hi - lo)
                                                                    : lo - rng.uniform(1e-6, 1.0) * (hi - lo));
    return {indexed("parameters", i), "parameter outside the planner's box"};
  });
  add("bad_stage", {kOutcome}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.outcome->set_success(false);
    if (rng.chance(0.5)) {
      b.outcome->set_stage(rng.pick(std::vector<std::string>{"", "exploded", "Grasp", "grasp ", std::string("grasp\0", 6)}));
      return {"stage", "unknown stage '" + b.outcome->stage() + "'"};
    }
    // A stage whose failure the rules blame on another planner.
    const std::string planner = b.outcome->planner();
    const std::string stage = planner == "grasp" ? "flow_control" : planner == "pour" ? "pregrasp" : planner == "regrasp" ? "path" : "regrasp_twice";
    b.outcome->set_stage(stage);
    return {"stage", "stage '" + stage + "' for the " + planner + " planner"};
  });

  // --- Pouring simulations.
  add("nonfinite_fill_mass", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_fill_mass(nonFinite(rng));
    return {"fill_mass", "non-finite fill mass"};
  });
  add("bad_fill_mass", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_fill_mass(rng.pick(std::vector<double>{-1e-9, -0.1, -1e300}));
    return {"fill_mass", "negative fill mass"};
  });
  add("nonfinite_target_amount", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_target_amount(nonFinite(rng));
    return {"target_amount", "non-finite target amount"};
  });
  add("bad_target_amount", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_target_amount(rng.pick(std::vector<double>{-1e-9, -0.05, -1e300}));
    return {"target_amount", "negative target amount"};
  });
  add("target_exceeds_fill", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    const double fill = b.simulation->fill_mass() > 0.0 ? b.simulation->fill_mass() : b.scene->fill_mass;
    b.simulation->set_target_amount(fill * rng.uniform(1.0001, 100.0));
    return {"target_amount", "target above the fill mass"};
  });
  add("bad_simulation_time", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits& limits) -> Damage {
    if (rng.chance(0.5)) {
      b.simulation->set_max_flow_duration(rng.pick(std::vector<double>{-1.0, 3600.5, 1e300, kNaN, kInf}));
      return {"max_flow_duration", "flow duration " + std::to_string(b.simulation->max_flow_duration())};
    }
    b.simulation->set_max_robot_seconds(rng.pick(std::vector<double>{-1.0, limits.max_robot_seconds + 1.0, 1e300, -kInf, kNaN}));
    return {"max_robot_seconds", "robot seconds " + std::to_string(b.simulation->max_robot_seconds())};
  });
  add("bad_grip_force", {kSimulate}, kAny, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    b.simulation->set_grip_force(rng.pick(std::vector<double>{-1.0, -1e-9, 100.5, 1e300, kNaN, kInf}));
    return {"grip_force", "grip force " + std::to_string(b.simulation->grip_force())};
  });
  add("missing_simulation_value", {kSimulate}, kExplicit, [](Base& b, Rng& rng, const ServiceLimits&) -> Damage {
    switch (rng.index(3)) {
      case 0: b.simulation->clear_material(); return {"material", "no material without a scene"};
      case 1: b.simulation->clear_fill_mass(); return {"fill_mass", "no fill mass without a scene"};
      default: b.simulation->clear_target_amount(); return {"target_amount", "no target amount without a scene"};
    }
  });
  return c;
}

const std::vector<Corruption>& corruptions() {
  static const std::vector<Corruption> all = catalogue();
  return all;
}

}  // namespace

const std::vector<std::string>& malformedMethods() {
  static const std::vector<std::string> methods = {kGrasp, kPour, kPath, kRegrasp, kSpreading, kOutcome, kSimulate};
  return methods;
}

std::vector<std::string> malformedKinds() {
  std::vector<std::string> kinds;
  for (const Corruption& c : corruptions()) kinds.push_back(c.kind);
  return kinds;
}

std::vector<MalformedRequest> generateMalformedRequests(std::uint64_t seed, std::size_t count,
                                                        const ServiceLimits& limits) {
  Rng rng(seed);
  std::vector<MalformedRequest> out;
  out.reserve(count);
  const auto& all = corruptions();
  for (std::size_t k = 0; k < count; ++k) {
    const Corruption& c = all[k % all.size()];
    const std::string& method = rng.pick(c.methods);
    Base base = makeBase(method, rng, c.needs, limits);
    const Damage damage = c.apply(base, rng, limits);
    out.push_back({method, base.request, damage.field, c.kind,
                   c.kind + " (" + method + ", request " + std::to_string(k) + "): " + damage.description});
  }
  return out;
}

MalformedRequest validRequest(const std::string& method, std::uint64_t seed) {
  Rng rng(seed);
  Base base = makeBase(method, rng, kAny, ServiceLimits{});
  return {method, base.request, "", "valid", "valid " + method + " from seed " + std::to_string(seed)};
}

bool expectedFieldMatches(const std::string& argument, const std::string& field) {
  if (argument.rfind(field, 0) != 0) return false;
  return argument.size() == field.size() || argument[field.size()] == '.' || argument[field.size()] == '[';
}

std::vector<std::string> inlineContainerTexts() {
  return {kSourceYaml, kReceiverYaml, kRevolvedSourceYaml, kCartonSourceYaml};
}

void decodeMalformed(const RequestDecoder& decoder, const MalformedRequest& request) {
  decodeRequest(decoder, request.method, *request.request);
}

void decodeRequest(const RequestDecoder& decoder, const std::string& method, const Message& m) {
  if (method == kGrasp) (void)decoder.grasp(dynamic_cast<const v1::PlanGraspRequest&>(m));
  else if (method == kPour) (void)decoder.pour(dynamic_cast<const v1::PlanPourLocationRequest&>(m));
  else if (method == kPath) (void)decoder.path(dynamic_cast<const v1::PlanPathRequest&>(m));
  else if (method == kRegrasp) (void)decoder.regrasp(dynamic_cast<const v1::PlanRegraspRequest&>(m));
  else if (method == kSpreading) (void)decoder.spreading(dynamic_cast<const v1::PlanSpreadingRequest&>(m));
  else if (method == kOutcome) (void)decoder.outcome(dynamic_cast<const v1::ReportOutcomeRequest&>(m));
  else if (method == kSimulate) (void)decoder.simulation(dynamic_cast<const v1::SimulatePourRequest&>(m));
  else throw std::invalid_argument("unknown method '" + method + "'");
}

namespace {

/// `request` as the concrete v1 type T; throws when it is another.
template <typename T>
const T& as(const Message& request, const std::string& method) {
  const T* typed = dynamic_cast<const T*>(&request);
  if (typed == nullptr) throw Error("request of " + method + " has type " + request.GetTypeName());
  return *typed;
}

}  // namespace

grpc::Status sendRequest(v1::PlanningService::Stub& stub, const std::string& method, const Message& request,
                         std::chrono::system_clock::time_point deadline, int* events) {
  grpc::ClientContext context;
  context.set_deadline(deadline);
  return sendRequestWith(stub, context, method, request, events);
}

grpc::Status sendRequestWith(v1::PlanningService::Stub& stub, grpc::ClientContext& context, const std::string& method,
                             const Message& request, int* events) {
  *events = 0;
  if (method == "PlanGrasp") {
    v1::PlanGraspResponse r;
    return stub.PlanGrasp(&context, as<v1::PlanGraspRequest>(request, method), &r);
  }
  if (method == "PlanPourLocation") {
    v1::PlanPourLocationResponse r;
    return stub.PlanPourLocation(&context, as<v1::PlanPourLocationRequest>(request, method), &r);
  }
  if (method == "PlanPath") {
    v1::PlanPathResponse r;
    return stub.PlanPath(&context, as<v1::PlanPathRequest>(request, method), &r);
  }
  if (method == "PlanRegrasp") {
    v1::PlanRegraspResponse r;
    return stub.PlanRegrasp(&context, as<v1::PlanRegraspRequest>(request, method), &r);
  }
  if (method == "PlanSpreading") {
    v1::PlanSpreadingResponse r;
    return stub.PlanSpreading(&context, as<v1::PlanSpreadingRequest>(request, method), &r);
  }
  if (method == "ReportOutcome") {
    v1::ReportOutcomeResponse r;
    return stub.ReportOutcome(&context, as<v1::ReportOutcomeRequest>(request, method), &r);
  }
  if (method == "SimulatePour") {
    auto reader = stub.SimulatePour(&context, as<v1::SimulatePourRequest>(request, method));
    v1::SimulatePourEvent event;
    while (reader->Read(&event)) ++*events;
    return reader->Finish();
  }
  if (method == "ListContainers") {
    v1::ListContainersResponse r;
    return stub.ListContainers(&context, as<v1::ListContainersRequest>(request, method), &r);
  }
  if (method == "ListRobots") {
    v1::ListRobotsResponse r;
    return stub.ListRobots(&context, as<v1::ListRobotsRequest>(request, method), &r);
  }
  if (method == "Health") {
    v1::HealthResponse r;
    return stub.Health(&context, as<v1::HealthRequest>(request, method), &r);
  }
  if (method == "Stats") {
    v1::StatsResponse r;
    return stub.Stats(&context, as<v1::StatsRequest>(request, method), &r);
  }
  throw Error("unknown method " + method);
}

std::string argumentOf(const std::string& message) {
  const std::string prefix = "argument '";
  if (message.rfind(prefix, 0) != 0) return {};
  const auto end = message.find("': ", prefix.size());
  if (end == std::string::npos) return {};
  return message.substr(prefix.size(), end - prefix.size());
}

}  // namespace decant
