#include "decant/model/robot_model.hpp"

#include "decant/model/model_error.hpp"
#include "decant/model/srdf.hpp"
#include "yaml_reader.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

namespace decant {

int RobotModel::findLink(const std::string& link) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link) return static_cast<int>(i);
  return -1;
}

int RobotModel::findJoint(const std::string& joint) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint) return static_cast<int>(i);
  return -1;
}

int RobotModel::linkIndex(const std::string& link) const {
  const int index = findLink(link);
  if (index < 0) throw InvalidArgument("link", "robot '" + name + "' has no link named '" + link + "'");
  return index;
}

int RobotModel::jointIndex(const std::string& joint) const {
  const int index = findJoint(joint);
  if (index < 0) throw InvalidArgument("joint", "robot '" + name + "' has no joint named '" + joint + "'");
  return index;
}

std::vector<int> RobotModel::chainJoints() const {
  std::vector<int> chain;
  const int base = linkIndex(base_link);
  for (int link = linkIndex(tip_link); link != base;) {
    const int joint = links[static_cast<std::size_t>(link)].parent_joint;
    if (joint < 0) throw InvalidArgument("tip_link", "'" + tip_link + "' is not below base_link '" + base_link + "'");
    chain.insert(chain.begin(), joint);
    link = joints[static_cast<std::size_t>(joint)].parent_link;
  }
  return chain;
}

std::vector<int> RobotModel::armJoints() const {
  std::vector<int> arm;
  for (const int j : chainJoints()) {
    const JointModel& joint = joints[static_cast<std::size_t>(j)];
    if (joint.movable() && !joint.mimic) arm.push_back(j);
  }
  return arm;
}

namespace {

/// Collects urdfdom's console_bridge messages during one parse so that they reach the ModelError.
class CapturingHandler : public console_bridge::OutputHandler {
public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

/// 1-based line of the first occurrence of `needle` in text, or 0.
int lineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

struct UrdfContext {
  const std::string& text;
  const std::string& source;
  [[noreturn]] void fail(const std::string& element, const std::string& name, const std::string& field,
                         const std::string& reason) const {
    const int line = lineOf(text, "<" + element + " name=\"" + name + "\"");
    throw ModelError(source, line, element + " '" + name + "'" + (field.empty() ? "" : "." + field), reason);
  }
};

Pose toPose(const urdf::Pose& p) {
  return makePose(Vec3(p.position.x, p.position.y, p.position.z),
                  Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z));
}

bool finitePose(const urdf::Pose& p) {
  return std::isfinite(p.position.x) && std::isfinite(p.position.y) && std::isfinite(p.position.z) &&
         std::isfinite(p.rotation.x) && std::isfinite(p.rotation.y) && std::isfinite(p.rotation.z) &&
         std::isfinite(p.rotation.w);
}

/// A <collision> whose name is "capsule" or starts with "capsule" and whose geometry is a cylinder is a capsule.
bool namesCapsule(const std::string& collision_name) { return collision_name.rfind("capsule", 0) == 0; }

CollisionShape toShape(const urdf::Collision& collision, const std::string& link, std::size_t index,
                       const UrdfContext& context) {
  const std::string field = "collision[" + std::to_string(index) + "]";
  if (!collision.geometry) context.fail("link", link, field, "collision without geometry");
  if (!finitePose(collision.origin)) context.fail("link", link, field + ".origin", "NaN or infinite value");
  CollisionShape out;
  out.name = collision.name.empty() ? link + "_" + std::to_string(index) : collision.name;
  out.origin = toPose(collision.origin);
  auto positive = [&](double value, const char* what) {
    if (!std::isfinite(value) || value <= 0.0)
      context.fail("link", link, field + ".geometry." + what, "must be positive and finite, got " + std::to_string(value));
    return value;
  };
  switch (collision.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*collision.geometry);
      out.shape = Shape::box(positive(box.dim.x, "size.x"), positive(box.dim.y, "size.y"), positive(box.dim.z, "size.z"));
      break;
    }
    case urdf::Geometry::SPHERE:
      out.shape = Shape::sphere(positive(static_cast<const urdf::Sphere&>(*collision.geometry).radius, "radius"));
      break;
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision.geometry);
      const double radius = positive(cylinder.radius, "radius");
      const double length = positive(cylinder.length, "length");
      out.shape = namesCapsule(collision.name) ? Shape::capsule(radius, length) : Shape::cylinder(radius, length);
      break;
    }
    case urdf::Geometry::MESH:
      context.fail("link", link, field + ".geometry", "mesh collision geometry is not supported; use box, sphere or cylinder");
  }
  return out;
}

/// A link's <inertial>; a massless one (a frame-only link) gives none. Refuses a negative or
/// non-finite mass and an inertia that is not finite, symmetric and positive semi-definite.
std::optional<LinkInertial> toInertial(const urdf::Inertial& inertial, const std::string& link,
                                       const UrdfContext& context) {
  if (!std::isfinite(inertial.mass) || inertial.mass < 0.0)
    context.fail("link", link, "inertial.mass", "must be finite and >= 0, got " + std::to_string(inertial.mass));
  if (inertial.mass == 0.0) return std::nullopt;
  if (!finitePose(inertial.origin)) context.fail("link", link, "inertial.origin", "NaN or infinite value");
  LinkInertial out;
  out.mass = inertial.mass;
  out.origin = toPose(inertial.origin);
  out.inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz, inertial.ixz,
      inertial.iyz, inertial.izz;
  if (!out.inertia.allFinite()) context.fail("link", link, "inertial.inertia", "NaN or infinite value");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(out.inertia);
  const Vec3 principal = eigen.eigenvalues();
  const double tolerance = 1e-9 * std::max(1.0, principal.cwiseAbs().maxCoeff());
  if (principal.minCoeff() < -tolerance)
    context.fail("link", link, "inertial.inertia", "is not positive semi-definite (a principal moment is negative)");
  if (principal(2) > principal(0) + principal(1) + tolerance)
    context.fail("link", link, "inertial.inertia",
                 "violates the triangle inequality of principal moments (no rigid body has it)");
  return out;
}

JointType toJointType(const urdf::Joint& joint, const UrdfContext& context) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    case urdf::Joint::FIXED: return JointType::Fixed;
    case urdf::Joint::FLOATING: context.fail("joint", joint.name, "type", "floating joints are not supported");
    case urdf::Joint::PLANAR: context.fail("joint", joint.name, "type", "planar joints are not supported");
    default: context.fail("joint", joint.name, "type", "unknown joint type");
  }
}

}  // namespace

RobotModel parseUrdf(const std::string& urdf_text, const std::string& source, const std::string& base_link,
                     const std::string& tip_link) {
  urdf::ModelInterfaceSharedPtr urdf_model;
  std::string parser_messages;
  {
    static std::mutex console_mutex;  // console_bridge's handler is process-global
    std::lock_guard<std::mutex> lock(console_mutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf_model = urdf::parseURDF(urdf_text);
    console_bridge::restorePreviousOutputHandler();
    parser_messages = handler.messages;
  }
  const UrdfContext context{urdf_text, source};
  if (!urdf_model) {
    const std::string reason = "invalid URDF: " + (parser_messages.empty() ? "parse failed" : parser_messages);
    // urdfdom names the element as "joint [NAME]" or "link [NAME]"; point at it when it does.
    static const std::regex element(R"((joint|link) \[([^\]]+)\])");
    std::smatch match;
    if (std::regex_search(parser_messages, match, element)) context.fail(match[1], match[2], "", reason);
    throw ModelError(source, 0, "", reason);
  }

  RobotModel robot;
  robot.name = urdf_model->getName();
  robot.source_file = source;
  robot.base_link = base_link;
  robot.tip_link = tip_link;

  // Depth-first from the root so that parents precede children; children in name order for a stable layout.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& link, int parent_joint) {
    LinkModel out;
    out.name = link->name;
    out.parent_joint = parent_joint;
    for (std::size_t i = 0; i < link->collision_array.size(); ++i)
      out.collision.push_back(toShape(*link->collision_array[i], link->name, i, context));
    if (link->collision_array.empty() && link->collision) out.collision.push_back(toShape(*link->collision, link->name, 0, context));
    std::set<std::string> shape_names;
    for (const auto& shape : out.collision)
      if (!shape_names.insert(shape.name).second)
        context.fail("link", link->name, "collision", "duplicate collision name '" + shape.name + "'");
    if (link->inertial) out.inertial = toInertial(*link->inertial, link->name, context);
    const int link_index = static_cast<int>(robot.links.size());
    robot.links.push_back(std::move(out));
    if (parent_joint >= 0) robot.joints[static_cast<std::size_t>(parent_joint)].child_link = link_index;

    std::vector<urdf::LinkSharedPtr> children = link->child_links;
    std::sort(children.begin(), children.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& child : children) {
      const urdf::Joint& joint = *child->parent_joint;
      JointModel j;
      j.name = joint.name;
      j.type = toJointType(joint, context);
      j.parent_link = link_index;
      if (!finitePose(joint.parent_to_joint_origin_transform)) context.fail("joint", joint.name, "origin", "NaN or infinite value");
      j.origin = toPose(joint.parent_to_joint_origin_transform);
      j.axis = Vec3(joint.axis.x, joint.axis.y, joint.axis.z);
      if (j.movable()) {
        if (!j.axis.allFinite() || j.axis.norm() < 1e-9) context.fail("joint", joint.name, "axis", "axis must be finite and non-zero");
        j.axis.normalize();
      }
      if (j.type == JointType::Continuous) {
        j.lower = -std::numeric_limits<double>::infinity();
        j.upper = std::numeric_limits<double>::infinity();
      } else if (j.movable()) {
        if (!joint.limits) context.fail("joint", joint.name, "limit", "revolute and prismatic joints need <limit>");
        j.lower = joint.limits->lower;
        j.upper = joint.limits->upper;
        if (!std::isfinite(j.lower) || !std::isfinite(j.upper) || j.lower > j.upper)
          context.fail("joint", joint.name, "limit", "need finite lower <= upper");
      }
      if (joint.limits) {
        if (!std::isfinite(joint.limits->velocity) || joint.limits->velocity < 0.0)
          context.fail("joint", joint.name, "limit.velocity", "must be finite and >= 0");
        j.max_velocity = joint.limits->velocity;
        if (!std::isfinite(joint.limits->effort) || joint.limits->effort < 0.0)
          context.fail("joint", joint.name, "limit.effort", "must be finite and >= 0");
        j.max_effort = joint.limits->effort;
      }
      if (joint.mimic) {
        MimicJoint mimic;
        mimic.multiplier = joint.mimic->multiplier;
        mimic.offset = joint.mimic->offset;
        if (!std::isfinite(mimic.multiplier) || !std::isfinite(mimic.offset))
          context.fail("joint", joint.name, "mimic", "NaN or infinite value");
        j.mimic = mimic;  // joint index resolved below, once every joint is known
      }
      robot.joints.push_back(std::move(j));
      visit(child, static_cast<int>(robot.joints.size()) - 1);
    }
  };
  visit(urdf_model->getRoot(), -1);

  for (auto& joint : robot.joints) {
    if (!joint.mimic) continue;
    const auto& source_joint = urdf_model->getJoint(joint.name)->mimic->joint_name;
    joint.mimic->joint = robot.findJoint(source_joint);
    if (joint.mimic->joint < 0) context.fail("joint", joint.name, "mimic", "mimics unknown joint '" + source_joint + "'");
    if (robot.joints[static_cast<std::size_t>(joint.mimic->joint)].mimic)
      context.fail("joint", joint.name, "mimic", "mimics joint '" + source_joint + "', which is itself a mimic");
  }

  if (robot.findLink(base_link) < 0) throw ModelError(source, 0, "base_link", "URDF has no link named '" + base_link + "'");
  if (robot.findLink(tip_link) < 0) throw ModelError(source, 0, "tip_link", "URDF has no link named '" + tip_link + "'");
  try {
    robot.chainJoints();
  } catch (const InvalidArgument&) {
    throw ModelError(source, 0, "tip_link", "the chain from '" + base_link + "' does not reach '" + tip_link + "'");
  }
  return robot;
}

RobotModel loadUrdf(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link) {
  std::ifstream in(urdf_path);
  if (!in) throw ModelError(urdf_path, 0, "", "cannot open URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseUrdf(buffer.str(), urdf_path, base_link, tip_link);
}

namespace {

/// Reads the unit axis at `key` of the gripper block, or `fallback` when absent.
Vec3 readAxis(const detail::YamlField& gripper, const char* key, const Vec3& fallback) {
  auto field = gripper.optional(key);
  if (!field) return fallback;
  const Vec3 v = field->vec3();
  if (!(v.norm() > 1e-9)) field->fail("must be a non-zero vector");
  return v.normalized();
}

/// A gripper given by a URDF joint (gripper.joint, opening, ...): checks it against the URDF.
GripperModel readUrdfGripper(const detail::YamlField& gripper_field, const RobotModel& robot) {
  using detail::YamlField;
  GripperModel gripper;
  const YamlField joint_field = gripper_field.required("joint");
  gripper.joint = joint_field.string();
  const int joint = robot.findJoint(gripper.joint);
  if (joint < 0) joint_field.fail("URDF has no joint named '" + gripper.joint + "'");
  if (robot.joints[static_cast<std::size_t>(joint)].type != JointType::Prismatic)
    joint_field.fail("the gripper joint must be prismatic");
  const YamlField opening_field = gripper_field.required("opening");
  const auto opening_items = opening_field.elements();
  if (opening_items.size() != 2) opening_field.fail("expected 2 numbers, got " + std::to_string(opening_items.size()));
  const double opening[2] = {opening_items[0].nonNegativeLength(), opening_items[1].nonNegativeLength()};
  if (opening[1] <= opening[0]) opening_field.fail("need 0 <= min < max");
  gripper.min_opening = opening[0];
  gripper.max_opening = opening[1];
  if (auto per = gripper_field.optional("joint_per_opening")) gripper.joint_per_opening = per->positive();
  if (auto fingers = gripper_field.optional("finger_links")) {
    for (const auto& finger : fingers->elements()) {
      const std::string link = finger.string();
      if (robot.findLink(link) < 0) finger.fail("URDF has no link named '" + link + "'");
      gripper.finger_links.push_back(link);
    }
  }
  gripper.approach_axis = readAxis(gripper_field, "approach_axis", gripper.approach_axis);
  gripper.opening_axis = readAxis(gripper_field, "opening_axis", gripper.opening_axis);
  if (std::abs(gripper.opening_axis.dot(gripper.approach_axis)) > 1e-6) {
    if (gripper_field.has("opening_axis")) gripper_field.required("opening_axis").fail("must be orthogonal to approach_axis");
    gripper_field.fail("approach_axis is not orthogonal to the default opening_axis [0, 1, 0]; give opening_axis");
  }
  return gripper;
}

/// A generated gripper (gripper.parametric): reads the sizes and attaches it to robot; every
/// refusal names the description's line and field.
void attachDescribedGripper(const detail::YamlField& gripper_field, const detail::YamlField& parametric_field,
                            RobotModel& robot) {
  using detail::YamlField;
  for (const char* urdf_key : {"joint", "opening", "joint_per_opening", "finger_links"})
    if (gripper_field.has(urdf_key))
      gripper_field.required(urdf_key).fail(
          "a gripper is either a URDF one (joint, opening, ...) or parametric, not both; the parametric gripper sets " +
          std::string(urdf_key) + " itself");
  parametric_field.requireMap();
  ParametricGripper gripper;
  const YamlField flange_field = parametric_field.required("flange");
  gripper.flange = flange_field.string();
  if (robot.findLink(gripper.flange) < 0) flange_field.fail("URDF has no link named '" + gripper.flange + "'");
  const std::string tip = robot.tip_link;
  robot.tip_link = gripper.flange;
  try {
    robot.chainJoints();
  } catch (const InvalidArgument&) {
    flange_field.fail("link '" + gripper.flange + "' is not below base_link '" + robot.base_link + "'");
  }
  robot.tip_link = tip;
  gripper.stroke = parametric_field.required("stroke").length();
  gripper.finger_length = parametric_field.required("finger_length").length();
  gripper.finger_width = parametric_field.required("finger_width").length();
  gripper.finger_thickness = parametric_field.required("finger_thickness").length();
  const YamlField tool_field = parametric_field.required("tool_offset");
  gripper.tool_offset = tool_field.length();
  std::optional<YamlField> palm_field = parametric_field.optional("palm");
  if (palm_field) gripper.palm = palm_field->lengths();
  if (auto velocity = parametric_field.optional("finger_velocity")) gripper.finger_velocity = velocity->positive();
  parametric_field.finish();
  const Vec3 palm = gripper.palmSize();
  if (!palm_field && !(palm.z() > 0.0)) tool_field.fail("must exceed finger_length / 2 when palm is not given");
  if (!(gripper.tool_offset > palm.z() && gripper.tool_offset <= palm.z() + gripper.finger_length + 1e-12))
    tool_field.fail("the tool frame must lie between the palm face (" + std::to_string(palm.z()) +
                    " m) and the fingertips (" + std::to_string(palm.z() + gripper.finger_length) + " m)");
  const Vec3 approach = readAxis(gripper_field, "approach_axis", Vec3::UnitZ());
  const Vec3 opening = readAxis(gripper_field, "opening_axis", Vec3::UnitY());
  if (std::abs(opening.dot(approach)) > 1e-6) {
    if (gripper_field.has("opening_axis")) gripper_field.required("opening_axis").fail("must be orthogonal to approach_axis");
    gripper_field.fail("approach_axis is not orthogonal to the default opening_axis [0, 1, 0]; give opening_axis");
  }
  try {
    attachParametricGripper(robot, gripper, approach, opening);
  } catch (const InvalidArgument& error) {
    parametric_field.fail(error.what());  // a generated name already taken in the URDF
  }
}

}  // namespace

RobotModel loadRobot(const std::string& description_path, const ModelLimits& limits) {
  using detail::YamlField;
  const YamlField root = YamlField::load(description_path, limits);
  root.requireMap();
  const YamlField name_field = root.required("name");
  const std::string name = name_field.string();
  detail::requireNameMatchesFile(name_field, name);
  const YamlField urdf_field = root.required("urdf");
  std::filesystem::path urdf_path = urdf_field.string();
  if (urdf_path.is_relative()) urdf_path = std::filesystem::path(description_path).parent_path() / urdf_path;
  if (!std::filesystem::exists(urdf_path)) urdf_field.fail("URDF file '" + urdf_path.string() + "' does not exist");
  const YamlField base_field = root.required("base_link");
  const std::optional<YamlField> gripper_field = root.optional("gripper");
  if (gripper_field) gripper_field->requireMap();
  const std::optional<YamlField> parametric_field =
      gripper_field ? gripper_field->optional("parametric") : std::optional<YamlField>();
  // A parametric gripper generates the tool frame, so tip_link may be left out (or name it).
  const std::optional<YamlField> tip_field = parametric_field ? root.optional("tip_link") : root.required("tip_link");
  if (parametric_field && tip_field && tip_field->string() != ParametricGripperNames::tool_frame)
    tip_field->fail("with a parametric gripper the tip is its tool frame '" +
                    std::string(ParametricGripperNames::tool_frame) + "'; leave tip_link out or name that");
  const std::string base = base_field.string();
  RobotModel robot = loadUrdf(urdf_path.string(), base, parametric_field ? base : tip_field->string());
  robot.name = name;
  robot.description_file = description_path;

  if (parametric_field) {
    attachDescribedGripper(*gripper_field, *parametric_field, robot);
    gripper_field->finish();
  } else if (gripper_field) {
    robot.gripper = readUrdfGripper(*gripper_field, robot);
    gripper_field->finish();
  }
  if (auto pairs = root.optional("allowed_pairs")) {
    for (const auto& pair : pairs->elements()) {
      const auto items = pair.elements();
      if (items.size() != 2) pair.fail("expected a pair [link_a, link_b]");
      for (const auto& item : items)
        if (robot.findLink(item.string()) < 0) item.fail("robot has no link named '" + item.string() + "'");
      robot.allowed_pairs.emplace_back(items[0].string(), items[1].string());
    }
  }
  if (auto counterbalanced = root.optional("counterbalanced"))
    robot.counterbalanced = counterbalanced->oneOf({"true", "false"}) == "true";
  if (auto srdf_field = root.optional("srdf")) {
    std::filesystem::path srdf_path = srdf_field->string();
    if (srdf_path.is_relative()) srdf_path = std::filesystem::path(description_path).parent_path() / srdf_path;
    if (!std::filesystem::exists(srdf_path)) srdf_field->fail("SRDF file '" + srdf_path.string() + "' does not exist");
    robot.srdf_file = srdf_path.string();
    for (const SrdfDisabledCollision& pair : loadSrdfDisabledCollisions(robot.srdf_file, robot))
      robot.allowed_pairs.emplace_back(pair.link1, pair.link2);
  }
  root.finish();
  return robot;
}

std::vector<std::string> RobotModel::handLinks() const {
  std::vector<std::string> hand;
  if (!gripper) return hand;
  const auto add = [&](const std::string& name) {
    if (std::find(hand.begin(), hand.end(), name) == hand.end()) hand.push_back(name);
  };
  for (const std::string& finger : gripper->finger_links) {
    add(finger);
    const LinkModel& link = links[static_cast<std::size_t>(linkIndex(finger))];
    if (link.parent_joint >= 0) {
      const JointModel& joint = joints[static_cast<std::size_t>(link.parent_joint)];
      add(links[static_cast<std::size_t>(joint.parent_link)].name);
    }
  }
  return hand;
}

}  // namespace decant
