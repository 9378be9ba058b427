#include "planner_support.hpp"

#include "decant/core/error.hpp"
#include "decant/core/json.hpp"
#include "decant/learners/cmaes.hpp"
#include "decant/collision/collision_request.hpp"
#include "decant/learners/nlopt_search.hpp"

#include <cmath>

namespace decant::planners_detail {

Eigen::Matrix3d graspToTool(const GripperModel& gripper) {
  const Vec3 a = gripper.approach_axis.normalized();
  const Vec3 o = orthogonalPart(gripper.opening_axis, a).normalized();
  Eigen::Matrix3d r;  // Rows: the grasp axes in tool coordinates, so r * v_tool = v_grasp.
  r.row(0) = a.transpose();
  r.row(1) = o.transpose();
  r.row(2) = a.cross(o).transpose();
  return r;
}

double angleBetween(const Vec3& a, const Vec3& b) {
  const double na = a.norm(), nb = b.norm();
  if (na < 1e-12 || nb < 1e-12) return 0.0;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double signedAngle(const Vec3& a, const Vec3& b, const Vec3& n) {
  const Vec3 pa = orthogonalPart(a, n), pb = orthogonalPart(b, n);
  if (pa.norm() < 1e-12 || pb.norm() < 1e-12) return 0.0;
  return std::atan2(n.dot(pa.cross(pb)), pa.dot(pb));
}

void describeContainerSituation(ProblemDescription& description, const Situation& situation, const Pose& source_pose) {
  const Pose to_base = situation.base_pose.inverse(Eigen::Isometry);
  const Pose src = to_base * source_pose;
  const Pose rcv = to_base * situation.receiver_pose;
  Eigen::VectorXd f(12);
  f << src.translation(), rotationVector(src.linear()), rcv.translation(), rotationVector(rcv.linear());
  description.features = f;
  const int n = description.dimension();
  description.metric = MaxNormMetric(n + 12, {{0, n, 1.0, false},
                                              {n, 3, 1.0, false},
                                              {n + 3, 3, 0.2, false},
                                              {n + 6, 3, 1.0, false},
                                              {n + 9, 3, 0.2, false}});
  description.situation_json = situationJson(situation, source_pose);
  description.container = situation.source.name;
}

std::string situationJson(const Situation& situation, const Pose& source_pose) {
  const Vec3 source = source_pose.translation(), receiver = situation.receiver_pose.translation();
  JsonWriter w(JsonLayout::Spaced);
  w.beginObject();
  w.key("robot").string(situation.robot).key("source").string(situation.source.name);
  w.key("receiver").string(situation.receiver.name);
  w.key("source_position").numbers(source.data(), 3).key("receiver_position").numbers(receiver.data(), 3);
  w.key("held").boolean(situation.source_in_tool.has_value());
  return w.endObject().take();
}

bool segmentValid(PlannerContext& context, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double opening,
                  const ContactFilter& ignore) {
  const double largest = (q1 - q0).cwiseAbs().maxCoeff();
  const int steps = static_cast<int>(std::ceil(largest / kEvaluationJointStep));
  for (int i = 1; i < steps; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(steps);
    if (!context.stateValid(q0 + t * (q1 - q0), opening, ignore)) return false;
  }
  return true;
}

AllowedContactsGuard::AllowedContactsGuard(PlannerContext& context,
                                           const std::vector<std::pair<std::string, std::string>>& pairs)
    : context_(context) {
  for (const auto& [a, b] : pairs)
    saved_.push_back({a, b, context.world().allowed().allowed(a, b), context.validation().allowed().allowed(a, b)});
  for (const auto& [a, b] : pairs) {
    context.world().allowed().setAllowed(a, b, true);
    context.validation().allowed().setAllowed(a, b, true);
  }
}

AllowedContactsGuard::~AllowedContactsGuard() {
  // In reverse, so that a pair listed twice ends at its first (original) saved value.
  for (auto it = saved_.rbegin(); it != saved_.rend(); ++it) {
    context_.world().allowed().setAllowed(it->a, it->b, it->in_world);
    context_.validation().allowed().setAllowed(it->a, it->b, it->in_validation);
  }
}

Eigen::VectorXd timedJointSpeeds(const KinematicModel& model, double joint_speed, double speed_scale) {
  const std::vector<int> arm = model.robot().armJoints();
  Eigen::VectorXd speed(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const double limit = model.robot().joints[static_cast<std::size_t>(arm[static_cast<std::size_t>(j)])].max_velocity;
    speed[j] = (limit > 0.0 ? limit : joint_speed) * speed_scale;
  }
  return speed;
}

StackResult runStack(const PlanningProblem& problem, const ExperienceStore* store, const StackRequest& request,
                     const Termination& termination) {
  CmaesOptimizer global;
  NloptSearch polish(NloptAlgorithm::Bobyqa);
  OptimizerStack stack(global, &polish);
  return stack.plan(problem, store, request, termination);
}

std::string collidingPair(PlannerContext& context, const Eigen::VectorXd& q, double opening) {
  context.world().setState(q, opening);
  CollisionRequest request;
  request.contacts = true;
  request.max_contacts = 1;
  const CollisionResult result = context.world().check(request);
  if (result.contacts.empty()) return "unknown pair";
  return result.contacts.front().body_a + " - " + result.contacts.front().body_b;
}


}  // namespace decant::planners_detail
