#include "decant/planners/planner_context.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace decant {
namespace {

constexpr const char* kSource = "source";
constexpr const char* kReceiver = "receiver";
constexpr const char* kTable = "table";

/// The links a grasped container may touch: the finger links and the link(s) they hang from.
std::vector<std::string> findHandLinks(const RobotModel& robot) {
  std::vector<std::string> links;
  if (!robot.gripper) return links;
  const auto add = [&](const std::string& name) {
    if (std::find(links.begin(), links.end(), name) == links.end()) links.push_back(name);
  };
  for (const std::string& finger : robot.gripper->finger_links) {
    add(finger);
    const LinkModel& link = robot.links[static_cast<std::size_t>(robot.linkIndex(finger))];
    if (link.parent_joint >= 0) {
      const JointModel& joint = robot.joints[static_cast<std::size_t>(link.parent_joint)];
      add(robot.links[static_cast<std::size_t>(joint.parent_link)].name);
    }
  }
  return links;
}

}  // namespace

struct PlannerContext::Impl {
  std::shared_ptr<const KinematicModel> model;
  IkSolver ik;
  KinematicData data;
  CollisionWorld world;
  std::unique_ptr<ValidationWorld> validation;
  PlannerIkOptions ik_options;
  std::optional<Situation> situation;
  std::vector<std::string> objects;  ///< Names added for the situation, in order.
  std::vector<std::string> hand_links;
  bool source_attached = false;
  double container_scale = 1.0;

  Impl(std::shared_ptr<const KinematicModel> m, double link_padding)
      : model(std::move(m)), ik(*model), data(*model), world(model, link_padding),
        validation(std::make_unique<ValidationWorld>(model)), hand_links(findHandLinks(model->robot())) {}

  void addBoth(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose) {
    world.addObject(name, shapes, pose);
    validation->addObject(name, shapes, pose);
    objects.push_back(name);
  }

  void clearObjects() {
    for (const std::string& name : objects) {
      if (world.hasObject(name)) world.removeObject(name);
      if (validation->hasObject(name)) validation->removeObject(name);
    }
    objects.clear();
    source_attached = false;
  }

  const std::string& tipName() const { return model->robot().tip_link; }
};

PlannerContext::PlannerContext(std::shared_ptr<const KinematicModel> model, double link_padding) {
  require(model != nullptr, "model", "is null");
  require(std::isfinite(link_padding) && link_padding >= 0.0, "link_padding", "must be finite and >= 0");
  impl_ = std::make_unique<Impl>(std::move(model), link_padding);
}

PlannerContext::~PlannerContext() = default;

const KinematicModel& PlannerContext::model() const { return *impl_->model; }
const std::shared_ptr<const KinematicModel>& PlannerContext::sharedModel() const { return impl_->model; }

void PlannerContext::setSituation(const Situation& situation) {
  Impl& c = *impl_;
  requireValidSituation(situation, *c.model);
  c.clearObjects();
  c.container_scale = 1.0;
  c.situation = situation;
  c.world.setBasePose(situation.base_pose);
  c.validation->setBasePose(situation.base_pose);
  c.world.setState(situation.joints, situation.gripper_opening);
  c.validation->setState(situation.joints, situation.gripper_opening);
  c.addBoth(kTable, situation.table.shapes, situation.table.pose);
  c.addBoth(kReceiver, situation.receiver.collision, situation.receiver_pose);
  for (const SceneObject& obstacle : situation.obstacles) c.addBoth(obstacle.name, obstacle.shapes, obstacle.pose);
  if (situation.source_in_tool) {
    c.addBoth(kSource, situation.source.collision, situation.currentSourcePose(*c.model));
    c.world.attachObject(kSource, c.tipName(), c.hand_links);
    c.validation->attachObject(kSource, c.tipName(), c.hand_links);
    c.source_attached = true;
  } else {
    c.addBoth(kSource, situation.source.collision, situation.source_pose);
  }
}

const Situation& PlannerContext::situation() const {
  if (!impl_->situation) throw std::logic_error("PlannerContext::situation: setSituation was not called");
  return *impl_->situation;
}

void PlannerContext::setContainerScale(double factor) {
  require(std::isfinite(factor) && factor > 0.0, "factor", "must be finite and > 0");
  Impl& c = *impl_;
  situation();  // Throws before setSituation.
  if (factor == c.container_scale) return;
  c.world.setObjectPadding(kSource, 0.0, factor);
  c.world.setObjectPadding(kReceiver, 0.0, factor);
  c.container_scale = factor;
}

CollisionWorld& PlannerContext::world() { return impl_->world; }
ValidationWorld& PlannerContext::validation() { return *impl_->validation; }
IkSolver& PlannerContext::ik() { return impl_->ik; }
KinematicData& PlannerContext::data() { return impl_->data; }
PlannerIkOptions& PlannerContext::ikOptions() { return impl_->ik_options; }
const std::vector<std::string>& PlannerContext::handLinks() const { return impl_->hand_links; }

Pose PlannerContext::toolPose(const Eigen::VectorXd& q) {
  return situation().base_pose * tipPose(*impl_->model, impl_->data, q);
}

double PlannerContext::sourceTilt(const Pose& tool_in_world) const {
  const std::optional<Pose>& held = situation().source_in_tool;
  if (!held) return 0.0;
  const double up = (tool_in_world.linear() * held->linear().col(2)).z();
  return std::acos(std::clamp(up, -1.0, 1.0));
}

IkResult PlannerContext::solveIk(const Pose& tool_in_world, const Eigen::VectorXd& seed, std::uint64_t random_seed) {
  Impl& c = *impl_;
  IkRequest request;
  request.target = situation().base_pose.inverse(Eigen::Isometry) * tool_in_world;
  request.seed = seed;
  request.position_tolerance = c.ik_options.position_tolerance;
  request.rotation_tolerance = c.ik_options.rotation_tolerance;
  request.max_attempts = c.ik_options.max_attempts;
  request.timeout = c.ik_options.timeout;
  request.random_seed = random_seed;
  request.classify_failure = false;
  return c.ik.solve(request);
}

bool PlannerContext::stateValid(const Eigen::VectorXd& q, double gripper_opening) {
  return !impl_->world.inCollision(q, gripper_opening);
}

StateCheck PlannerContext::validateState(const Eigen::VectorXd& q, double gripper_opening) {
  ValidationWorld& v = *impl_->validation;
  StateCheck check;
  v.setState(q, gripper_opening);
  if (!v.inCollision()) return check;
  CollisionRequest request;
  request.contacts = true;
  const CollisionResult result = v.check(request);
  check.valid = false;
  if (!result.contacts.empty()) {
    check.body_a = result.contacts.front().body_a;
    check.body_b = result.contacts.front().body_b;
  }
  return check;
}

namespace {

/// The first contact the filter does not ignore, or null.
const Contact* firstForeignContact(const CollisionResult& result, const ContactFilter& ignore) {
  for (const Contact& c : result.contacts)
    if (!ignore.ignores(c.body_a, c.body_b)) return &c;
  return nullptr;
}

CollisionRequest allContacts() {
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = std::numeric_limits<std::size_t>::max();
  return request;
}

}  // namespace

bool ContactFilter::ignores(const std::string& a, const std::string& b) const {
  const auto listed = [&](const std::string& name) {
    return others.empty() || std::find(others.begin(), others.end(), name) != others.end();
  };
  return (a == body && listed(b)) || (b == body && listed(a));
}

bool PlannerContext::stateValid(const Eigen::VectorXd& q, double gripper_opening, const ContactFilter& ignore) {
  Impl& c = *impl_;
  c.world.setState(q, gripper_opening);
  if (!c.world.inCollision()) return true;
  return firstForeignContact(c.world.check(allContacts()), ignore) == nullptr;
}

StateCheck PlannerContext::validateState(const Eigen::VectorXd& q, double gripper_opening,
                                         const ContactFilter& ignore) {
  Impl& c = *impl_;
  StateCheck check;
  c.validation->setState(q, gripper_opening);
  if (!c.validation->inCollision()) return check;
  const CollisionResult result = c.validation->check(allContacts());  // outlives the pointer below
  if (const Contact* contact = firstForeignContact(result, ignore)) {
    check.valid = false;
    check.body_a = contact->body_a;
    check.body_b = contact->body_b;
  }
  return check;
}

TrajectoryCheck PlannerContext::checkTrajectory(const JointTrajectory& trajectory, double gripper_opening) {
  Impl& c = *impl_;
  TrajectoryCheck report;
  TrajectoryCheckOptions options;
  options.gripper_opening = gripper_opening;
  KinematicData scratch(*c.model);
  forEachTrajectoryState(*c.model, scratch, trajectory, options, [&](const Eigen::VectorXd& q, double o, double t) {
    ++report.states_checked;
    c.world.setState(q, o);
    if (!c.world.inCollision()) return true;
    CollisionRequest request;
    request.contacts = true;
    const CollisionResult result = c.world.check(request);
    report.valid = false;
    report.first_invalid_time = t;
    if (!result.contacts.empty()) {
      report.body_a = result.contacts.front().body_a;
      report.body_b = result.contacts.front().body_b;
      report.penetration_depth = result.contacts.front().depth;
    }
    return false;
  });
  return report;
}

TrajectoryCheck PlannerContext::validateTrajectory(const JointTrajectory& trajectory, double gripper_opening) {
  TrajectoryCheckOptions options;
  options.gripper_opening = gripper_opening;
  return impl_->validation->checkTrajectory(trajectory, options);
}

void PlannerContext::attachSource(const Pose& source_in_tool) {
  Impl& c = *impl_;
  requireValidPose(source_in_tool, "source_in_tool");
  const Situation& s = situation();
  if (c.source_attached) detachSource();
  // Place the source where the tool holds it at the current state, then attach it there.
  c.world.setState(s.joints, s.gripper_opening);
  c.validation->setState(s.joints, s.gripper_opening);
  const Pose pose = toolPose(s.joints) * source_in_tool;
  c.world.setObjectPose(kSource, pose);
  c.validation->setObjectPose(kSource, pose);
  c.world.attachObject(kSource, c.tipName(), c.hand_links);
  c.validation->attachObject(kSource, c.tipName(), c.hand_links);
  c.source_attached = true;
}

void PlannerContext::detachSource() {
  Impl& c = *impl_;
  const Situation& s = situation();
  if (!c.source_attached) return;
  c.world.detachObject(kSource);
  c.validation->detachObject(kSource);
  c.world.setObjectPose(kSource, s.source_pose);
  c.validation->setObjectPose(kSource, s.source_pose);
  c.source_attached = false;
}

void PlannerContext::allowSourceInHand(bool allowed) {
  Impl& c = *impl_;
  for (const std::string& link : c.hand_links) {
    c.world.allowed().setAllowed(kSource, link, allowed);
    c.validation->allowed().setAllowed(kSource, link, allowed);
  }
}

}  // namespace decant
