#include "decant/planners/planner_context.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <array>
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

  /// The planning world and the validation world, which every change of the scene reaches alike.
  std::array<CollisionScene*, 2> both() { return {&world, validation.get()}; }

  void addBoth(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose) {
    for (CollisionScene* w : both()) w->addObject(name, shapes, pose);
    objects.push_back(name);
  }

  void clearObjects() {
    for (const std::string& name : objects)
      for (CollisionScene* w : both())
        if (w->hasObject(name)) w->removeObject(name);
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
  for (CollisionScene* w : c.both()) {
    w->setBasePose(situation.base_pose);
    w->setState(situation.joints, situation.gripper_opening);
  }
  c.addBoth(kTable, situation.table.shapes, situation.table.pose);
  c.addBoth(kReceiver, situation.receiver.collision, situation.receiver_pose);
  for (const SceneObject& obstacle : situation.obstacles) c.addBoth(obstacle.name, obstacle.shapes, obstacle.pose);
  if (situation.source_in_tool) {
    c.addBoth(kSource, situation.source.collision, situation.currentSourcePose(*c.model));
    for (CollisionScene* w : c.both()) w->attachObject(kSource, c.tipName(), c.hand_links);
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

/// The state in `world`: valid unless a contact that `ignore` does not let pass touches.
StateCheck checkState(CollisionScene& world, const Eigen::VectorXd& q, double gripper_opening,
                      const ContactFilter& ignore) {
  StateCheck check;
  if (!world.inCollision(q, gripper_opening)) return check;
  const CollisionResult result = world.check(allContacts());  // outlives the pointer below
  if (const Contact* contact = firstForeignContact(result, ignore)) {
    check.valid = false;
    check.body_a = contact->body_a;
    check.body_b = contact->body_b;
  }
  return check;
}

}  // namespace

bool ContactFilter::ignores(const std::string& a, const std::string& b) const {
  const auto listed = [&](const std::string& name) {
    return others.empty() || std::find(others.begin(), others.end(), name) != others.end();
  };
  return (a == body && listed(b)) || (b == body && listed(a));
}

bool PlannerContext::stateValid(const Eigen::VectorXd& q, double gripper_opening, const ContactFilter& ignore) {
  return checkState(impl_->world, q, gripper_opening, ignore).valid;
}

StateCheck PlannerContext::validateState(const Eigen::VectorXd& q, double gripper_opening,
                                         const ContactFilter& ignore) {
  return checkState(*impl_->validation, q, gripper_opening, ignore);
}

TrajectoryCheck PlannerContext::checkTrajectory(const JointTrajectory& trajectory, double gripper_opening) {
  TrajectoryCheckOptions options;
  options.gripper_opening = gripper_opening;
  KinematicData scratch(*impl_->model);
  return decant::checkTrajectory(impl_->world, scratch, trajectory, options);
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
  const Pose pose = toolPose(s.joints) * source_in_tool;
  for (CollisionScene* w : c.both()) {
    w->setState(s.joints, s.gripper_opening);
    w->setObjectPose(kSource, pose);
    w->attachObject(kSource, c.tipName(), c.hand_links);
  }
  c.source_attached = true;
}

void PlannerContext::detachSource() {
  Impl& c = *impl_;
  const Situation& s = situation();
  if (!c.source_attached) return;
  for (CollisionScene* w : c.both()) {
    w->detachObject(kSource);
    w->setObjectPose(kSource, s.source_pose);
  }
  c.source_attached = false;
}

void PlannerContext::allowSourceInHand(bool allowed) {
  Impl& c = *impl_;
  for (const std::string& link : c.hand_links)
    for (CollisionScene* w : c.both()) w->allowed().setAllowed(kSource, link, allowed);
}

}  // namespace decant
