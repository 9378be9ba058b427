#include "decant/service/response_encoder.hpp"

#include "decant/core/error.hpp"

#include <google/protobuf/repeated_field.h>

#include <string>

namespace decant {
namespace {

void encodeVector(const Eigen::VectorXd& values, google::protobuf::RepeatedField<double>* out) {
  out->Clear();
  out->Reserve(static_cast<int>(values.size()));
  for (Eigen::Index i = 0; i < values.size(); ++i) out->Add(values[i]);
}

void encodeVector2(const Eigen::Vector2d& value, v1::Vector2* out) {
  out->set_x(value.x());
  out->set_y(value.y());
}

void encodeVector3(const Vec3& value, v1::Vector3* out) {
  out->set_x(value.x());
  out->set_y(value.y());
  out->set_z(value.z());
}

v1::PathMethod encodeMethod(PathMethod method) {
  switch (method) {
    case PathMethod::Auto: return v1::PATH_METHOD_AUTO;
    case PathMethod::Hermite: return v1::PATH_METHOD_HERMITE;
    case PathMethod::Ompl: return v1::PATH_METHOD_OMPL;
  }
  return v1::PATH_METHOD_AUTO;
}

}  // namespace

void encodePose(const Pose& pose, v1::Pose* out) {
  encodeVector3(pose.translation(), out->mutable_position());
  // The rotation of a valid pose is orthonormal; the quaternion of its matrix is unit up to
  // rounding, and normalizing keeps it within the decoder's 1e-6 tolerance for any input.
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  // One representative of +-q: w >= 0, so that equal rotations encode equally.
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  v1::Quaternion* orientation = out->mutable_orientation();
  orientation->set_x(q.x());
  orientation->set_y(q.y());
  orientation->set_z(q.z());
  orientation->set_w(q.w());
}

void encodeTrajectory(const JointTrajectory& trajectory, const KinematicModel& model, v1::JointTrajectory* out) {
  out->Clear();
  for (const std::string& name : model.jointNames()) out->add_joint_names(name);
  require(trajectory.positions.size() == trajectory.times.size(), "trajectory",
          "has " + std::to_string(trajectory.positions.size()) + " configurations for " +
              std::to_string(trajectory.times.size()) + " times");
  for (std::size_t i = 0; i < trajectory.times.size(); ++i) {
    require(trajectory.positions[i].size() == model.dof(), "trajectory",
            "waypoint " + std::to_string(i) + " has " + std::to_string(trajectory.positions[i].size()) +
                " joints, the robot " + std::to_string(model.dof()));
    v1::JointTrajectoryPoint* point = out->add_points();
    encodeVector(trajectory.positions[i], point->mutable_positions());
    point->set_time_from_start(trajectory.times[i]);
  }
}

v1::PlanStatus encodeStatus(PlanStatus status) {
  switch (status) {
    case PlanStatus::Success: return v1::SUCCESS;
    case PlanStatus::Infeasible: return v1::INFEASIBLE;
    case PlanStatus::NoIkSolution: return v1::NO_IK_SOLUTION;
    case PlanStatus::StartInCollision: return v1::START_STATE_IN_COLLISION;
    case PlanStatus::TimedOut: return v1::TIMED_OUT;
    case PlanStatus::Cancelled: return v1::CANCELLED;
    case PlanStatus::ValidationFailed: return v1::VALIDATION_FAILED;
    case PlanStatus::InvalidRequest: return v1::INVALID_REQUEST;
  }
  return v1::PLAN_STATUS_UNSPECIFIED;
}

void encodeReport(const PlanResult& result, v1::PlanReport* out) {
  const PlanReport& report = result.report;
  out->set_status(encodeStatus(result.status));
  out->set_message(report.message);
  out->set_validation_body_a(report.validation_body_a);
  out->set_validation_body_b(report.validation_body_b);
  out->set_validation_seconds(report.validation_seconds);
  out->set_seconds(report.seconds);

  const StackStatistics& s = report.statistics;
  v1::Statistics* stats = out->mutable_statistics();
  stats->set_evaluations(s.evaluations);
  stats->set_valid_evaluations(s.valid_evaluations);
  stats->set_poisoned(s.poisoned);
  stats->set_start_source(toString(s.start));
  stats->set_database_candidates(s.database_candidates);
  stats->set_database_valid(s.database_valid);
  stats->set_random_tries(s.random_tries);
  stats->mutable_invalid_reasons()->clear();
  for (const auto& [reason, count] : s.invalid_reasons) (*stats->mutable_invalid_reasons())[reason] = count;
  stats->set_warm_start_seconds(s.warm_start_seconds);
  stats->set_random_start_seconds(s.random_start_seconds);
  stats->set_optimizer_seconds(s.optimizer_seconds);
  stats->set_polish_seconds(s.polish_seconds);
  stats->set_optimizer_stop(s.optimizer_stop);
}

void encodeGraspPlan(const GraspPlan& plan, const KinematicModel& model, v1::PlanGraspResponse* out) {
  encodeReport(plan, out->mutable_report());
  encodeVector(plan.parameters, out->mutable_parameters());
  out->set_score(plan.score);
  encodePose(plan.grasp_pose, out->mutable_grasp_pose());
  encodePose(plan.pregrasp_pose, out->mutable_pregrasp_pose());
  encodeVector(plan.grasp_joints, out->mutable_grasp_joints());
  encodeVector(plan.pregrasp_joints, out->mutable_pregrasp_joints());
  out->set_approach_opening(plan.approach_opening);
  out->set_close_opening(plan.close_opening);
  encodePose(plan.source_in_tool, out->mutable_source_in_tool());
  encodeTrajectory(plan.approach, model, out->mutable_approach());
  out->set_family(toString(plan.family));
}

void encodePourPlan(const PourPlan& plan, const KinematicModel& model, v1::PlanPourLocationResponse* out) {
  encodeReport(plan, out->mutable_report());
  encodeVector(plan.parameters, out->mutable_parameters());
  out->set_score(plan.score);
  encodePose(plan.pour_frame, out->mutable_pour_frame());
  encodePose(plan.source_edge, out->mutable_source_edge());
  encodePose(plan.source_pose, out->mutable_source_pose());
  encodePose(plan.pour_pose, out->mutable_pour_pose());
  encodePose(plan.prepour_pose, out->mutable_prepour_pose());
  encodeVector(plan.pour_joints, out->mutable_pour_joints());
  encodeVector(plan.prepour_joints, out->mutable_prepour_joints());
  encodeTrajectory(plan.lowering, model, out->mutable_lowering());
}

void encodePathPlan(const PathPlan& plan, const KinematicModel& model, v1::PlanPathResponse* out) {
  encodeReport(plan, out->mutable_report());
  out->set_method(encodeMethod(plan.method));
  encodeVector(plan.parameters, out->mutable_parameters());
  out->set_score(plan.score);
  encodeTrajectory(plan.trajectory, model, out->mutable_trajectory());
  out->clear_tool_poses();
  for (const Pose& pose : plan.tool_poses) encodePose(pose, out->add_tool_poses());
}

void encodeRegraspPlan(const RegraspPlan& plan, v1::PlanRegraspResponse* out) {
  encodeReport(plan, out->mutable_report());
  encodeVector(plan.parameters, out->mutable_parameters());
  out->set_score(plan.score);
  out->set_put_angle(plan.put_angle);
  encodePose(plan.put_source_pose, out->mutable_put_source_pose());
  encodePose(plan.put_pose, out->mutable_put_pose());
  encodePose(plan.above_pose, out->mutable_above_pose());
  encodePose(plan.withdraw_pose, out->mutable_withdraw_pose());
  encodePose(plan.regrasp_pose, out->mutable_regrasp_pose());
  encodeVector(plan.above_joints, out->mutable_above_joints());
  encodeVector(plan.put_joints, out->mutable_put_joints());
  encodeVector(plan.withdraw_joints, out->mutable_withdraw_joints());
  encodeVector(plan.regrasp_joints, out->mutable_regrasp_joints());
}

void encodeSpreadingPlan(const SpreadingPlan& plan,
                         v1::PlanSpreadingResponse* out) {
  encodeReport(plan, out->mutable_report());
  encodeVector2(plan.centre, out->mutable_centre());
  encodeVector2(plan.direction, out->mutable_direction());
  encodeVector2(plan.start, out->mutable_start());
  out->clear_amplitudes();
  for (const Eigen::Vector2d& a : plan.amplitudes) encodeVector2(a, out->add_amplitudes());
  out->clear_points();
  for (const Eigen::Vector2d& p : plan.points) encodeVector2(p, out->add_points());
  out->clear_world_points();
  for (const Vec3& p : plan.world_points) encodeVector3(p, out->add_world_points());
  out->set_covered_fraction(plan.covered_fraction);
}

}  // namespace decant
