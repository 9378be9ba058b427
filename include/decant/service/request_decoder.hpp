#pragma once
// Decoding and validation of service requests (issue 7 §1): every protobuf request becomes the
// planner's own request struct, or InvalidArgument naming the field's path ("situation.obstacles[2]
// .shapes[0].box.size.x") and the reason. Every request is first walked field by field (a NaN, an
// infinity or an oversize string is refused wherever it sits, used or not); fields a call does not
// take are refused; client text in a refusal is quoted short and escaped (client_text.hpp).
// Nothing here plans, reads a file or touches the store, so it is the whole attack surface the
// fuzz target fuzz_requests exercises (benchmarks/fuzz; fuzz_service drives the engine behind it).

#include "decant/learners/planning_problem.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/outcome.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/model/situation.hpp"
#include "decant/planners/regrasp_planner.hpp"
#include "decant/planners/spreading_planner.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/service_config.hpp"
#include "decant/v1/planning.pb.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant {

/// A decoded situation with the robot it is for.
struct DecodedSituation {
  std::shared_ptr<const KinematicModel> model; ///< The robot's kinematic model (shared, read-only).
  Situation situation;                         ///< Valid for the model (requireValidSituation passed).
  const SceneModel* scene = nullptr;           ///< The base scene when the request named one.
};

/// Options common to the optimizing planners.
struct QueryOptions {
  std::uint64_t seed = 0;                ///< PlanOptions.seed.
  bool use_store = true;                 ///< PlanOptions.use_store (default true).
  bool polish = false;                   ///< PlanOptions.polish.
  std::optional<long> max_evaluations;   ///< Budget.max_evaluations when set.
  std::optional<double> deadline_seconds;///< Budget.deadline_seconds when set [s].
};

/// A plan call, decoded: the robot's model, the planner's own request (its situation and named
/// parameters; the engine adds the stack request and the store) and the call's options.
template <class Request>
struct PlanQuery {
  std::shared_ptr<const KinematicModel> model; ///< The robot's kinematic model (null: a spreading polygon).
  const SceneModel* scene = nullptr;           ///< The base scene when the request named one.
  Request request;                             ///< Defaults with the request's fields and named overrides applied.
  QueryOptions options;                        ///< Seed, store use, polish and budget.
};

using GraspQuery = PlanQuery<GraspRequest>;       ///< PlanGrasp, decoded (nothing held).
using PourQuery = PlanQuery<PourRequest>;         ///< PlanPourLocation, decoded (the source held).
using PathQuery = PlanQuery<PathRequest>;         ///< PlanPath, decoded.
using RegraspQuery = PlanQuery<RegraspRequest>;   ///< PlanRegrasp, decoded (the source held).
/// PlanSpreading, decoded: a polygon, or a situation's receiver; only the budget's deadline applies
/// (geometry: no seed, store or evaluation budget).
using SpreadingQuery = PlanQuery<SpreadingRequest>;

/// ReportOutcome, decoded: what the store needs, checked against the planner's box.
struct OutcomeQuery {
  std::string planner;                   ///< "grasp", "pour", "regrasp" or "path".
  std::string robot;                     ///< The situation's robot.
  ProblemDescription description;        ///< The problem the reported plan was made for (describeProblem).
  Eigen::VectorXd parameters;            ///< Inside the description's box.
  double score = 0.0;                    ///< Success only.
  bool success = false;                  ///< A success stores an experience, a failure a bad example.
  ExecutionStage stage = ExecutionStage::Operator; ///< Failures only; the rules blame `planner`.
  std::string reason;                    ///< Free text.
};

/// SimulatePour, decoded.
struct PourSimulationQuery {
  DecodedSituation situation;            ///< Nothing held.
  MaterialModel material;
  double fill_mass = 0.0;                ///< [kg] > 0.
  double target_amount = 0.0;            ///< [kg], 0 < target <= fill.
  bool known_fill = false;
  bool spreading = false;
  double max_flow_duration = 60.0;       ///< [s].
  std::uint64_t seed = 0;
  bool use_store = true;
  double max_robot_seconds = 600.0;      ///< [s].
  std::optional<double> grip_force;      ///< [N] when the grasp closes by force.
};

/// Turns requests into planner queries against a catalog, within limits.
class RequestDecoder {
public:
  /// A decoder over `catalog` (which must outlive it) enforcing `limits`.
  RequestDecoder(const ModelCatalog& catalog, ServiceLimits limits);

  /// Decodes a situation; `path` prefixes field names in errors ("situation").
  DecodedSituation situation(const v1::Situation& message, const std::string& path) const;
  /// Decodes PlanGrasp; throws InvalidArgument(field path, reason).
  GraspQuery grasp(const v1::PlanGraspRequest& request) const;
  /// Decodes PlanPourLocation.
  PourQuery pour(const v1::PlanPourLocationRequest& request) const;
  /// Decodes PlanPath; `path` prefixes field names ("" for the request itself, "path" inside ReportOutcome).
  PathQuery path(const v1::PlanPathRequest& request, const std::string& path = {}) const;
  /// Decodes PlanRegrasp.
  RegraspQuery regrasp(const v1::PlanRegraspRequest& request) const;
  /// Decodes PlanSpreading.
  SpreadingQuery spreading(const v1::PlanSpreadingRequest& request) const;
  /// Decodes ReportOutcome.
  OutcomeQuery outcome(const v1::ReportOutcomeRequest& request) const;
  /// Decodes SimulatePour.
  PourSimulationQuery simulation(const v1::SimulatePourRequest& request) const;

  /// The limits in force.
  const ServiceLimits& limits() const { return limits_; }

private:
  // The situation and options of a plan call; `held`, when set, says whether the source must be
  // held (true) or standing free (false) for `planner`; `path` prefixes field names.
  template <class Request>
  PlanQuery<Request> planQuery(const v1::Situation& message, const v1::PlanOptions& options, const std::string& path,
                               const char* planner, std::optional<bool> held) const;

  const ModelCatalog& catalog_;
  ServiceLimits limits_;
};

/// Decodes a pose (unset: identity); throws InvalidArgument naming `path` for non-finite values,
/// a position beyond max_coordinate, or a quaternion whose norm is not 1 within 1e-6.
Pose decodePose(const v1::Pose& message, const std::string& path, double max_coordinate);

}  // namespace decant
