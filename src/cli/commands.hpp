#pragma once
// The `decant` subcommands beyond models and bench: serving, the planning client, outcome
// reports and the experience-store tools. Each declares its options on the command line (CLI11),
// bound to its settings struct, and has a run function over those settings that returns the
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

namespace CLI {
class App;
}

namespace decant::cli {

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
/// Comma-separated finite numbers; throws InvalidArgument naming `option` otherwise.
std::vector<double> parseList(const std::string& option, const std::string& text);

/// Which of the ClientOptions a subcommand takes besides the common ones (where the query goes,
/// the scene, joints and opening, the planner's budget and parameters, --json).
struct ClientOptionSet {
  bool held = false;            ///< --source-in-tool: a held source (pour, regrasp, path).
  bool path = false;            ///< --target, --target-joints, --method, --max-source-tilt.
  bool polygon = false;         ///< --polygon (plan spreading).
  bool scene_required = true;   ///< --scene is required (plan spreading may take --polygon instead).
};

/// Declares the ClientOptions of `set` on `command`, bound to `options`; a malformed value throws
/// InvalidArgument naming the option while the command line is parsed.
void addClientOptions(CLI::App& command, ClientOptions& options, const ClientOptionSet& set);

// ---------------------------------------------------------------------------------------------
// The subcommands.

/// Options of `decant serve`; those given override the --config file's.
struct ServeSettings {
  std::string config;           ///< --config FILE: the service's YAML configuration.
  std::string listen;           ///< --listen HOST:PORT.
  std::string store;            ///< --store FILE: the experience store.
  std::optional<int> workers;   ///< --workers N: planning queries at once (0: the machine's cores).
};
/// Adds `decant serve` to `app`, its options bound to `settings`; returns the subcommand.
CLI::App* addServeCommand(CLI::App& app, ServeSettings& settings);
/// The planning server until SIGINT or SIGTERM, then a clean shutdown; returns the exit code.
int runServe(const ServeSettings& settings);

/// Options of `decant plan KIND`.
struct PlanSettings {
  std::string kind;             ///< grasp, pour, path, regrasp or spreading (the subcommand given).
  ClientOptions options;        ///< Where the query goes, the situation and the planner.
  std::string grasp_family;     ///< grasp: --family NAME, the one grasp family to plan (empty: every one).
};
/// Adds `decant plan` and its planners to `app`, their options bound to `settings`; returns `plan`.
CLI::App* addPlanCommand(CLI::App& app, PlanSettings& settings);
/// One planning query, printed; returns 0 for a plan, 1 when planning or the call failed.
int runPlan(const PlanSettings& settings);

/// Options of `decant report KIND`.
struct ReportSettings {
  std::string kind;                          ///< grasp, pour, path or regrasp (the subcommand given).
  ClientOptions options;                     ///< Where the report goes and the plan's situation.
  std::vector<double> parameters;            ///< --parameters P,..: the executed plan's.
  bool success = false;                      ///< --success.
  std::optional<double> score;               ///< --score S (with --success).
  std::string stage;                         ///< --stage STAGE: where the execution failed.
  std::string reason;                        ///< --reason TEXT.
  std::string grasp_family;                  ///< --family NAME (grasp): the family the plan was made for.
};
/// Adds `decant report` and its planners to `app`, their options bound to `settings`; returns `report`.
CLI::App* addReportCommand(CLI::App& app, ReportSettings& settings);
/// Reports an executed plan's outcome (ReportOutcome); returns the exit code.
int runReport(const ReportSettings& settings);

/// Options of `decant store ACTION`.
struct StoreSettings {
  std::string action;                        ///< export, import, stats or prune (the subcommand given).
  std::string store;                         ///< --store FILE: the experience store's SQLite file.
  std::string out;                           ///< export: --out FILE (empty: standard output).
  std::string in;                            ///< import: --in FILE.
  bool json = false;                         ///< stats: --json.
  std::optional<double> older_than;          ///< prune: --older-than SECONDS.
  std::optional<std::size_t> keep;           ///< prune: --keep N.
};
/// Adds `decant store` and its actions to `app`, their options bound to `settings`; returns `store`.
CLI::App* addStoreCommand(CLI::App& app, StoreSettings& settings);
/// Runs the store action; returns the exit code.
int runStore(const StoreSettings& settings);

/// Options of `decant tactile calibrate`.
struct TactileSettings {
  std::string lifts;                         ///< --lifts FILE.jsonl: recorded calibration holds.
  std::string out;                           ///< --out FILE.yaml: the calibration to write.
  std::string method = "seed";               ///< --method seed|fingertip.
  bool json = false;                         ///< --json.
};
/// Adds `decant tactile calibrate` to `app`, its options bound to `settings`; returns `tactile`.
CLI::App* addTactileCommand(CLI::App& app, TactileSettings& settings);
/// Fits and saves the mass calibration; returns the exit code.
int runTactile(const TactileSettings& settings);

// ---------------------------------------------------------------------------------------------
// The clients of `decant plan` and `decant report`.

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
