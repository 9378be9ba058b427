#pragma once
// The `decant` subcommands beyond models and bench: serving, the planning client, outcome
// reports and the experience-store tools. Each takes the arguments after its name and returns the
// process exit code; bad usage throws decant::InvalidArgument naming the option.

#include "decant/core/error.hpp"
#include "decant/v1/planning.pb.h"

#include <grpcpp/support/status.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant::cli {

/// `decant serve [--config FILE] [--listen ADDR] [--store FILE] [--workers N]`.
int serveCommand(const std::vector<std::string>& args);
/// `decant plan grasp|pour|path|regrasp|spreading --scene FILE [...]`.
int planCommand(const std::vector<std::string>& args);
/// `decant report ...`.
int reportCommand(const std::vector<std::string>& args);
/// `decant store export|import|stats|prune ...`.
int storeCommand(const std::vector<std::string>& args);
/// `decant tactile calibrate --lifts FILE --out FILE [--method seed|fingertip] [--json]`.
int tactileCommand(const std::vector<std::string>& args);

/// Prints `help` to standard output and returns true when args[0] is "help" or "--help" (the
/// subcommand then exits 0).
bool printedHelp(const std::vector<std::string>& args, const char* help);

// ---------------------------------------------------------------------------------------------
// What `decant plan` and `decant report` share (plan_command.cpp).

/// Exit code of a usage error (main.cpp's for InvalidArgument).
inline constexpr int kExitUsage = 2;
/// Exit code of a planning failure or a gRPC error.
inline constexpr int kExitFailure = 1;

/// Options of the planning clients: where the query goes, the situation and the planner options.
struct ClientOptions {
  std::string server;                     ///< --server HOST:PORT; empty: an engine in this process.
  std::string token;                      ///< --token T: sends "authorization: Bearer T".
  std::optional<double> deadline;         ///< --deadline S: the budget's deadline and the gRPC deadline [s].
  std::string store;                      ///< --store FILE: the in-process engine's experience store.
  std::string scene;                      ///< --scene FILE|NAME.
  std::optional<std::vector<double>> joints;         ///< --joints Q1,..: the robot's arm joints [rad].
  std::optional<double> opening;                     ///< --opening W: the gripper opening [m].
  std::optional<std::vector<double>> source_in_tool; ///< --source-in-tool POSE: the source held so.
  std::uint64_t seed = 0;                 ///< --seed N.
  long evaluations = 0;                   ///< --evaluations N (0: the planner's budget).
  bool no_store = false;                  ///< --no-store.
  bool polish = false;                    ///< --polish.
  std::map<std::string, double> parameters; ///< --param NAME=VALUE, repeatable.
  bool json = false;                      ///< --json.
  std::string method;                     ///< path: --method hermite|ompl|both.
  std::optional<std::vector<double>> target;        ///< path: --target POSE.
  std::optional<std::vector<double>> target_joints; ///< path: --target-joints Q1,...
  std::optional<double> max_source_tilt;            ///< path: --max-source-tilt RAD.
  std::optional<std::vector<double>> polygon;       ///< spreading: --polygon X,Y;X,Y;... (flattened).
};

/// A finite number; throws InvalidArgument naming `option` otherwise.
double parseNumber(const std::string& option, const std::string& text);
/// A non-negative integer; throws InvalidArgument naming `option` otherwise.
long long parseCount(const std::string& option, const std::string& text);
/// Comma-separated finite numbers; throws InvalidArgument naming `option` otherwise.
std::vector<double> parseList(const std::string& option, const std::string& text);

/// Consumes args[i] (advancing i past its value) when it is one of the ClientOptions; false when
/// it is not; throws InvalidArgument naming the option for a missing or malformed value.
bool parseClientOption(const std::vector<std::string>& args, std::size_t& i, ClientOptions& options);

/// The planning service as a client calls it: a gRPC channel, or a PlanningEngine in this process.
class ServiceClient {
public:
  virtual ~ServiceClient() = default;
  /// PlanGrasp.
  virtual grpc::Status planGrasp(const v1::PlanGraspRequest& request, v1::PlanGraspResponse* response) = 0;
  /// PlanPourLocation.
  virtual grpc::Status planPourLocation(const v1::PlanPourLocationRequest& request,
                                        v1::PlanPourLocationResponse* response) = 0;
  /// PlanPath.
  virtual grpc::Status planPath(const v1::PlanPathRequest& request, v1::PlanPathResponse* response) = 0;
  /// PlanRegrasp.
  virtual grpc::Status planRegrasp(const v1::PlanRegraspRequest& request, v1::PlanRegraspResponse* response) = 0;
  /// PlanSpreading.
  virtual grpc::Status planSpreading(const v1::PlanSpreadingRequest& request, v1::PlanSpreadingResponse* response) = 0;
  /// ReportOutcome.
  virtual grpc::Status reportOutcome(const v1::ReportOutcomeRequest& request, v1::ReportOutcomeResponse* response) = 0;
  /// ListRobots.
  virtual grpc::Status listRobots(const v1::ListRobotsRequest& request, v1::ListRobotsResponse* response) = 0;
  /// "server HOST:PORT" or "in process", for messages.
  virtual std::string where() const = 0;
};

/// The client the options ask for: --server's channel, else an engine over the models of
/// $DECANT_MODEL_DIR with --store's experience store (none without it).
std::unique_ptr<ServiceClient> connectClient(const ClientOptions& options);

/// A call answered with a non-OK gRPC status; the message reads "CALL failed: CODE: MESSAGE", and
/// main's handler for decant::Error prints it and exits 1.
class CallFailed : public Error {
public:
  /// The failure of `call` ("PlanGrasp", ...) with `status`.
  CallFailed(std::string call, grpc::Status status);
  /// The call that failed.
  const std::string& call() const noexcept { return call_; }
  /// Its status.
  const grpc::Status& status() const noexcept { return status_; }

private:
  std::string call_;
  grpc::Status status_;
};

/// A response as one JSON object with the proto's field names and every field (--json).
std::string toJson(const google::protobuf::Message& message);

/// The name of a gRPC status code ("INVALID_ARGUMENT").
std::string statusCodeName(grpc::StatusCode code);

/// The situation of --scene with --joints and --opening applied, the source held when `held`
/// (at --source-in-tool, else where a grasp plan with the options' seed and budget puts it).
/// `held_from` receives the grasp plan when one was made.
v1::Situation buildSituation(ServiceClient& client, const ClientOptions& options, bool held,
                             v1::PlanGraspResponse* held_from = nullptr);
/// PlanOptions from --seed, --evaluations, --deadline, --no-store, --polish and --param.
v1::PlanOptions buildPlanOptions(const ClientOptions& options);
/// A PlanPath request in `situation`: --target (default: a grasp plan's pre-grasp pose and its
/// approach opening), --target-joints, --method, --max-source-tilt, --opening.
v1::PlanPathRequest buildPathRequest(ServiceClient& client, const ClientOptions& options,
                                     const v1::Situation& situation);

}  // namespace decant::cli
