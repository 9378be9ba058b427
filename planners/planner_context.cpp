#include "decant/planners/planner_context.hpp"

#include "decant/collision/situation_scene.hpp"
#include "decant/core/error.hpp"
#include "decant/kinematics/situation_kinematics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace decant {

struct PlannerContext::Impl {
  std::shared_ptr<const KinematicModel> model;
  IkSolver ik;
  KinematicData data;
  CollisionWorld world;
  std::unique_ptr<ValidationWorld> validation;
  SituationScene scene;
  IkSettings ik_options;
  double container_scale = 1.0;
  double container_padding = 0.0;

  Impl(std::shared_ptr<const KinematicModel> m, double link_padding)
      : model(std::move(m)), ik(*model), data(*model), world(model, link_padding),
        validation(std::make_unique<ValidationWorld>(model)), scene({&world, validation.get()}) {}
};

PlannerContext::PlannerContext(std::shared_ptr<const KinematicModel> model, double link_padding) {
  require(model != nullptr, "model", "is null");
  require(std::isfinite(link_padding) && link_padding >= 0.0, "link_padding", "must be finite and >= 0");
  impl_ = std::make_unique<Impl>(std::move(model), link_padding);
}

PlannerContext::~PlannerContext() = default;

const KinematicModel& PlannerContext::model() const { return *impl_->model; }
const std::shared_ptr<const KinematicModel>& PlannerContext::sharedModel() const { return impl_->model; }

void PlannerContext::setSituation(const Situation& situation, const std::string& name) {
  Impl& c = *impl_;
  // True sizes first, so that bodies kept from the last situation are compared and moved as built.
  if (c.scene.hasSituation()) {
    setContainerScale(1.0);
    setContainerPadding(0.0);
  }
  c.scene.update(situation, name);
}

const Situation& PlannerContext::situation() const {
  if (!impl_->scene.hasSituation()) throw std::logic_error("PlannerContext::situation: setSituation was not called");
  return impl_->scene.situation();
}

long PlannerContext::rebuilds() const { return impl_->scene.rebuilds(); }

void PlannerContext::setContainerScale(double factor) {
  require(std::isfinite(factor) && factor > 0.0, "factor", "must be finite and > 0");
  Impl& c = *impl_;
  situation();  // Throws before setSituation.
  if (factor == c.container_scale) return;
  c.world.setObjectPadding(kSourceBody, c.container_padding, factor);
  c.world.setObjectPadding(kReceiverBody, c.container_padding, factor);
  c.container_scale = factor;
}

void PlannerContext::setContainerPadding(double padding) {
  require(std::isfinite(padding) && padding >= 0.0, "padding", "must be finite and >= 0");
  Impl& c = *impl_;
  situation();  // Throws before setSituation.
  if (padding == c.container_padding) return;
  c.world.setObjectPadding(kSourceBody, padding, c.container_scale);
  c.world.setObjectPadding(kReceiverBody, padding, c.container_scale);
  c.container_padding = padding;
}

CollisionWorld& PlannerContext::world() { return impl_->world; }
ValidationWorld& PlannerContext::validation() { return *impl_->validation; }
IkSolver& PlannerContext::ik() { return impl_->ik; }
KinematicData& PlannerContext::data() { return impl_->data; }
IkSettings& PlannerContext::ikOptions() { return impl_->ik_options; }
const std::vector<std::string>& PlannerContext::handLinks() const { return impl_->scene.handLinks(); }

Pose PlannerContext::toolPose(const Eigen::VectorXd& q) {
  return decant::toolPose(*impl_->model, impl_->data, situation(), q);
}

double PlannerContext::sourceTilt(const Pose& tool_in_world) const {
  return decant::sourceTilt(situation(), tool_in_world);
}

IkResult PlannerContext::solveIk(const Pose& tool_in_world, const Eigen::VectorXd& seed, std::uint64_t random_seed) {
  Impl& c = *impl_;
  return c.ik.solve(worldIkRequest(situation().base_pose, tool_in_world, seed, random_seed, c.ik_options));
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

void PlannerContext::allowSourceInHand(bool allowed) { impl_->scene.allowSourceInHand(allowed); }

}  // namespace decant
