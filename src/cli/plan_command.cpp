// `decant plan KIND --scene FILE|NAME [...]`: a planning query against a running server (--server)
// or an engine in this process, printed readably or as one JSON object (issue 7 §2). Also the
// pieces `decant report` shares: the options, the two clients, the situation of a scene with the
// source held where a grasp plan puts it, and the path request.

#include "commands.hpp"
#include "option_checks.hpp"

#include "decant/core/error.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/model/model_library.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_engine.hpp"
#include "decant/service/scene_encoder.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <CLI/CLI.hpp>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/client_context.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace decant::cli {
namespace {

/// Worker threads of the in-process engine: the command line runs one query at a time.
constexpr int kLocalWorkers = 1;

/// A pose "x,y,z" or "x,y,z,qx,qy,qz,qw" (unit quaternion, checked by the service).
std::vector<double> parsePose(const std::string& option, const std::string& text) {
  std::vector<double> values = parseList(option, text);
  if (values.size() != 3 && values.size() != 7)
    throw InvalidArgument(option, "expects x,y,z or x,y,z,qx,qy,qz,qw (metres), got " +
                                      std::to_string(values.size()) + " numbers");
  return values;
}

/// --server's check: an address with a port.
CLI::Validator hostAndPort() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.find(':') == std::string::npos ? "expects HOST:PORT, got '" + text + "'" : std::string();
      },
      "");
}

/// "x,y;x,y;..." as the flattened coordinates.
std::vector<double> parsePolygon(const std::string& option, const std::string& text) {
  std::vector<double> flat;
  std::size_t start = 0;
  while (true) {
    const std::size_t semicolon = text.find(';', start);
    const std::vector<double> point = parseList(option, text.substr(start, semicolon - start));
    if (point.size() != 2)
      throw InvalidArgument(option, "expects points x,y separated by ';', got a point with " +
                                        std::to_string(point.size()) + " numbers");
    flat.insert(flat.end(), point.begin(), point.end());
    if (semicolon == std::string::npos) break;
    start = semicolon + 1;
  }
  return flat;
}

void setPose(const std::vector<double>& values, v1::Pose* out) {
  out->mutable_position()->set_x(values[0]);
  out->mutable_position()->set_y(values[1]);
  out->mutable_position()->set_z(values[2]);
  if (values.size() == 7) {
    out->mutable_orientation()->set_x(values[3]);
    out->mutable_orientation()->set_y(values[4]);
    out->mutable_orientation()->set_z(values[5]);
    out->mutable_orientation()->set_w(values[6]);
  }
}

// ---------------------------------------------------------------------------------------------
// The two clients.

/// The PlanningEngine in this process.
class LocalClient : public ServiceClient {
public:
  explicit LocalClient(const std::string& store_path)
      : engine_(std::make_shared<const ModelCatalog>(), openStore(store_path), ServiceLimits{}, kLocalWorkers),
        store_path_(store_path) {}

  grpc::Status planGrasp(const v1::PlanGraspRequest& q, v1::PlanGraspResponse* r) override {
    return engine_.planGrasp(q, r);
  }
  grpc::Status planPourLocation(const v1::PlanPourLocationRequest& q, v1::PlanPourLocationResponse* r) override {
    return engine_.planPourLocation(q, r);
  }
  grpc::Status planPath(const v1::PlanPathRequest& q, v1::PlanPathResponse* r) override {
    return engine_.planPath(q, r);
  }
  grpc::Status planRegrasp(const v1::PlanRegraspRequest& q, v1::PlanRegraspResponse* r) override {
    return engine_.planRegrasp(q, r);
  }
  grpc::Status planSpreading(const v1::PlanSpreadingRequest& q, v1::PlanSpreadingResponse* r) override {
    return engine_.planSpreading(q, r);
  }
  grpc::Status reportOutcome(const v1::ReportOutcomeRequest& q, v1::ReportOutcomeResponse* r) override {
    return engine_.reportOutcome(q, r);
  }
  grpc::Status listRobots(const v1::ListRobotsRequest& q, v1::ListRobotsResponse* r) override {
    return engine_.listRobots(q, r);
  }
  std::string where() const override {
    return store_path_.empty() ? "in process, no store" : "in process, store " + store_path_;
  }

private:
  static std::shared_ptr<ExperienceStore> openStore(const std::string& path) {
    if (path.empty()) return nullptr;
    return std::make_shared<SqliteExperienceStore>(path);
  }

  PlanningEngine engine_;
  std::string store_path_;
};

/// A gRPC channel to a server (insecure), with the bearer token and deadline of the options.
class RemoteClient : public ServiceClient {
public:
  explicit RemoteClient(const ClientOptions& options)
      : address_(options.server),
        token_(options.token),
        deadline_(options.deadline),
        stub_(v1::PlanningService::NewStub(grpc::CreateChannel(options.server, grpc::InsecureChannelCredentials()))) {}

  grpc::Status planGrasp(const v1::PlanGraspRequest& q, v1::PlanGraspResponse* r) override {
    return call(&Stub::PlanGrasp, q, r);
  }
  grpc::Status planPourLocation(const v1::PlanPourLocationRequest& q, v1::PlanPourLocationResponse* r) override {
    return call(&Stub::PlanPourLocation, q, r);
  }
  grpc::Status planPath(const v1::PlanPathRequest& q, v1::PlanPathResponse* r) override {
    return call(&Stub::PlanPath, q, r);
  }
  grpc::Status planRegrasp(const v1::PlanRegraspRequest& q, v1::PlanRegraspResponse* r) override {
    return call(&Stub::PlanRegrasp, q, r);
  }
  grpc::Status planSpreading(const v1::PlanSpreadingRequest& q, v1::PlanSpreadingResponse* r) override {
    return call(&Stub::PlanSpreading, q, r);
  }
  grpc::Status reportOutcome(const v1::ReportOutcomeRequest& q, v1::ReportOutcomeResponse* r) override {
    return call(&Stub::ReportOutcome, q, r);
  }
  grpc::Status listRobots(const v1::ListRobotsRequest& q, v1::ListRobotsResponse* r) override {
    return call(&Stub::ListRobots, q, r);
  }
  std::string where() const override { return "server " + address_; }

private:
  using Stub = v1::PlanningService::Stub;

  /// One unary call of the stub with this client's deadline and token.
  template <class Request, class Response>
  grpc::Status call(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*), const Request& q,
                    Response* r) const {
    grpc::ClientContext context;
    prepare(context);
    return (stub_.get()->*method)(&context, q, r);
  }

  void prepare(grpc::ClientContext& context) const {
    if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
    if (deadline_)
      context.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::duration_cast<std::chrono::system_clock::duration>(
                               std::chrono::duration<double>(*deadline_)));
  }

  std::string address_;
  std::string token_;
  std::optional<double> deadline_;
  std::unique_ptr<Stub> stub_;
};

// ---------------------------------------------------------------------------------------------
// Situations.

/// True when --scene names a file rather than a shipped scene.
bool isSceneFile(const std::string& scene) {
  const auto endsWith = [&](const std::string& suffix) {
    return scene.size() >= suffix.size() && scene.compare(scene.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  std::error_code ignored;
  return scene.find('/') != std::string::npos || endsWith(".yaml") || endsWith(".yml") ||
         std::filesystem::is_regular_file(scene, ignored);
}

void setJoints(const std::vector<double>& joints, v1::RobotState* out) {
  out->clear_joint_names();
  out->clear_joint_positions();
  for (const double q : joints) out->add_joint_positions(q);
}

/// Throws CallFailed unless the call succeeded.
void check(const char* call, const grpc::Status& status) {
  if (!status.ok()) throw CallFailed(call, status);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Shared with `decant report`.

/// A finite number, or InvalidArgument naming the option.
double parseNumber(const std::string& option, const std::string& text) {
  const std::optional<double> value = readFiniteNumber(text);
  if (!value) throw InvalidArgument(option, "expects a finite number, got '" + text + "'");
  return *value;
}

/// Comma-separated finite numbers.
std::vector<double> parseList(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    values.push_back(parseNumber(option, text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}


CallFailed::CallFailed(std::string call, grpc::Status status)
    : Error(call + " failed: " + statusCodeName(status.error_code()) + ": " + status.error_message()),
      call_(std::move(call)),
      status_(std::move(status)) {}

std::string statusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    default: return "STATUS_" + std::to_string(static_cast<int>(code));
  }
}

void addClientOptions(CLI::App& command, ClientOptions& o, const ClientOptionSet& set) {
  // A value that is a list, a pose or a polygon is read by the same functions as ever, which
  // throw InvalidArgument naming the option while the command line is parsed.
  const auto list = [&command](const std::string& name, std::optional<std::vector<double>>& to,
                               std::vector<double> (*read)(const std::string&, const std::string&),
                               const std::string& description) {
    return command.add_option_function<std::string>(
        name, [name, &to, read](const std::string& text) { to = read(name, text); }, description);
  };
  const char* const query = "where the query goes";
  command.add_option("--server", o.server, "a running `decant serve` (insecure channel); without it, plan in this process")
      ->type_name("HOST:PORT")->check(hostAndPort())->group(query);
  command.add_option("--token", o.token, "send \"authorization: Bearer T\" (servers with a bearer token)")
      ->type_name("T")->group(query);
  command.add_option("--store", o.store, "in process: the experience store file (plan warm-starts from it, report reports into it; "
                     "default: none)")
      ->type_name("FILE")->group(query);

  const char* const situation = "the situation";
  CLI::Option* scene = command.add_option("--scene", o.scene, "a scene YAML file, or the name of a shipped scene in models/scenes")
                           ->type_name("FILE|NAME")->group(situation);
  if (set.scene_required) scene->required();
  list("--joints", o.joints, parseList, "the arm's joints [rad] (default: the scene's)")->type_name("Q1,...")->group(situation);
  command.add_option("--opening", o.opening, "the gripper opening [m] (default: fully open)")
      ->type_name("W")->transform(finiteNumber())->group(situation);
  if (set.held)
    list("--source-in-tool", o.source_in_tool, parsePose,
         "the held source in the tool frame, x,y,z[,qx,qy,qz,qw]; default: where a grasp plan with the same seed "
         "and budget holds it")
        ->type_name("POSE")->group(situation);

  const char* const planner = "the planner";
  command.add_option("--seed", o.seed, "seeds every random draw (default 0)")->type_name("N")->transform(nonNegativeInteger())
      ->group(planner);
  command.add_option("--evaluations", o.evaluations, "evaluation budget (default 0: the planner's)")
      ->type_name("N")->transform(nonNegativeInteger())->group(planner);
  command.add_option("--deadline", o.deadline, "wall-clock budget [s]; with --server also the gRPC deadline")
      ->type_name("S")->transform(positiveNumber())->group(planner);
  command.add_flag("--no-store", o.no_store, "neither warm-start from nor be poisoned by the store")->group(planner);
  command.add_flag("--polish", o.polish, "run the NLopt polish after CMA-ES")->group(planner);
  command
      .add_option_function<std::vector<std::string>>(
          "--param",
          [&o](const std::vector<std::string>& entries) {
            for (const std::string& entry : entries) {
              const std::size_t equals = entry.find('=');
              if (equals == std::string::npos || equals == 0)
                throw InvalidArgument("--param", "expects NAME=VALUE, got '" + entry + "'");
              o.parameters[entry.substr(0, equals)] = parseNumber("--param " + entry.substr(0, equals), entry.substr(equals + 1));
            }
          },
          "a named planner parameter (repeatable); unknown names are refused")
      ->type_name("NAME=VALUE")->allow_extra_args(false)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->group(planner);

  if (set.path) {
    const char* const path = "path";
    list("--target", o.target, parsePose, "target tool pose x,y,z[,qx,qy,qz,qw] (default: a grasp plan's pre-grasp pose)")
        ->type_name("POSE")->group(path);
    list("--target-joints", o.target_joints, parseList, "goal configuration for OMPL [rad]")->type_name("Q1,...")->group(path);
    command.add_option("--method", o.method, "hermite, ompl or both (Hermite first, then OMPL; the default)")
        ->type_name("M")->check(CLI::IsMember({"hermite", "ompl", "both"}))->group(path);
    command.add_option("--max-source-tilt", o.max_source_tilt, "tilt bound of a held source [rad]")
        ->type_name("RAD")->transform(finiteNumber())->group(path);
  }
  if (set.polygon)
    list("--polygon", o.polygon, parsePolygon, "plan over this polygon [m] (default: the receiver's mouth in the scene)")
        ->type_name("X,Y;X,Y;...")->group("spreading");

  command.add_flag("--json", o.json, "print the response as one JSON object (proto field names)")->group("output");
}

std::unique_ptr<ServiceClient> connectClient(const ClientOptions& options) {
  if (!options.server.empty()) {
    if (!options.store.empty())
      throw InvalidArgument("--store", "is the in-process engine's store; a server (--server) uses its own");
    return std::make_unique<RemoteClient>(options);
  }
  if (!options.token.empty()) throw InvalidArgument("--token", "needs --server (the in-process engine has no token)");
  return std::make_unique<LocalClient>(options.store);
}

v1::PlanOptions buildPlanOptions(const ClientOptions& options) {
  v1::PlanOptions out;
  out.set_seed(options.seed);
  out.set_use_store(!options.no_store);
  out.set_polish(options.polish);
  if (options.evaluations > 0) out.mutable_budget()->set_max_evaluations(options.evaluations);
  if (options.deadline) out.mutable_budget()->set_deadline_seconds(*options.deadline);
  for (const auto& [name, value] : options.parameters) (*out.mutable_parameters())[name] = value;
  return out;
}

v1::Situation buildSituation(ServiceClient& client, const ClientOptions& options, bool held,
                             v1::PlanGraspResponse* held_from) {
  if (options.scene.empty()) throw InvalidArgument("--scene", "is required (a scene file or a shipped scene's name)");
  v1::Situation situation;
  if (isSceneFile(options.scene)) {
    const SceneModel scene = loadScene(options.scene);  // ModelError naming the file, line and field
    encodeScene(scene, &situation);
  } else {
    situation.set_scene(options.scene);
  }
  if (options.joints) setJoints(*options.joints, situation.mutable_robot_state());
  // Without --opening the gripper is open, as a scene starts (an unset opening).
  if (options.opening) situation.mutable_robot_state()->set_gripper_opening(*options.opening);
  if (!held) return situation;

  if (options.source_in_tool) {
    setPose(*options.source_in_tool, situation.mutable_source_in_tool());
    return situation;
  }
  // Held where a grasp plan in the scene puts it: at the grasp joints, closed on the source.
  v1::PlanGraspRequest grasp;
  *grasp.mutable_situation() = situation;
  *grasp.mutable_options() = buildPlanOptions(options);
  grasp.mutable_options()->clear_parameters();  // --param names the requested planner's parameters
  v1::PlanGraspResponse response;
  check("PlanGrasp", client.planGrasp(grasp, &response));
  if (response.report().status() != v1::SUCCESS)
    throw Error("holding the source: the grasp plan ended " + v1::PlanStatus_Name(response.report().status()) + ": " +
                response.report().message() + " (give --source-in-tool and --joints to hold it without one)");
  v1::RobotState* state = situation.mutable_robot_state();
  state->clear_joint_names();
  state->mutable_joint_positions()->CopyFrom(response.grasp_joints());
  state->set_gripper_opening(response.close_opening());
  *situation.mutable_source_in_tool() = response.source_in_tool();
  if (held_from != nullptr) *held_from = response;
  return situation;
}

v1::PlanPathRequest buildPathRequest(ServiceClient& client, const ClientOptions& options,
                                     const v1::Situation& situation) {
  v1::PlanPathRequest request;
  *request.mutable_situation() = situation;
  std::optional<double> opening;  // unset: the situation's (open, or the held grasp's)
  if (options.target) {
    setPose(*options.target, request.mutable_target());
  } else {
    // The scene's natural target: the pre-grasp pose of a grasp plan, approached open.
    if (situation.has_source_in_tool())
      throw InvalidArgument("--target", "is required when the source is held (there is no grasp to approach)");
    v1::PlanGraspRequest grasp;
    *grasp.mutable_situation() = situation;
    *grasp.mutable_options() = buildPlanOptions(options);
    grasp.mutable_options()->clear_parameters();
    v1::PlanGraspResponse response;
    check("PlanGrasp", client.planGrasp(grasp, &response));
    if (response.report().status() != v1::SUCCESS)
      throw Error("the default path target: the grasp plan ended " + v1::PlanStatus_Name(response.report().status()) +
                  ": " + response.report().message() + " (give --target)");
    *request.mutable_target() = response.pregrasp_pose();
    opening = response.approach_opening();
  }
  if (options.opening) opening = *options.opening;
  if (opening) request.set_gripper_opening(*opening);
  if (options.target_joints)
    for (const double q : *options.target_joints) request.add_target_joints(q);
  if (options.method == "hermite") request.set_method(v1::PATH_METHOD_HERMITE);
  else if (options.method == "ompl") request.set_method(v1::PATH_METHOD_OMPL);
  else request.set_method(v1::PATH_METHOD_AUTO);
  if (options.max_source_tilt) request.set_max_source_tilt(*options.max_source_tilt);
  *request.mutable_options() = buildPlanOptions(options);
  return request;
}

// ---------------------------------------------------------------------------------------------
// `decant plan`.

namespace {

/// Parameter names of each planner's vector (planning.proto, the responses' `parameters`).
std::vector<std::string> parameterNames(const std::string& kind) {
  if (kind == "grasp") return {"a1", "a2", "ratio"};
  if (kind == "pour") return {"source_angle", "receiver_angle", "ratio"};
  if (kind == "regrasp") return {"dx", "dy", "dtheta"};
  if (kind == "path") return {"plane_angle", "via1_distance", "via1_angle", "via2_distance", "via2_angle"};
  return {};
}

std::string fixed(double value, int digits = 4) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

// Built with streams: GCC 12 warns falsely (-Wrestrict) about long chains of string additions.
std::string pose(const v1::Pose& p) {
  const auto& t = p.position();
  const auto& q = p.orientation();
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << "position (" << t.x() << ", " << t.y() << ", " << t.z()
      << ") m, quaternion (" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << ")";
  return out.str();
}

std::string list(const google::protobuf::RepeatedField<double>& values) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << '[';
  for (int i = 0; i < values.size(); ++i) out << (i ? ", " : "") << values[i];
  out << ']';
  return out.str();
}

std::string trajectory(const v1::JointTrajectory& t) {
  const double duration = t.points().empty() ? 0.0 : t.points(t.points_size() - 1).time_from_start();
  std::ostringstream out;
  out << t.points_size() << " points over " << std::fixed << std::setprecision(2) << duration << " s";
  return out.str();
}

std::string point(const v1::Vector2& p) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << '(' << p.x() << ", " << p.y() << ')';
  return out.str();
}

void printParameters(std::ostream& out, const std::string& kind, const google::protobuf::RepeatedField<double>& values) {
  const std::vector<std::string> names = parameterNames(kind);
  out << "  parameters:";
  for (int i = 0; i < values.size(); ++i) {
    const auto index = static_cast<std::size_t>(i);
    out << (i ? ", " : " ");
    if (index < names.size()) out << names[index];
    else out << 'p' << i;
    out << " = " << fixed(values[i]);
  }
  out << (values.empty() ? " none\n" : "\n");
}

void printReport(std::ostream& out, const std::string& kind, const std::string& where, const v1::PlanReport& report) {
  out << "plan " << kind << ": " << v1::PlanStatus_Name(report.status()) << " (" << where << ")\n";
  if (!report.message().empty()) out << "  message: " << report.message() << '\n';
  if (!report.validation_body_a().empty())
    out << "  validation: " << report.validation_body_a() << " touches " << report.validation_body_b() << '\n';
}

void printStatistics(std::ostream& out, const v1::PlanReport& report) {
  const v1::Statistics& s = report.statistics();
  const auto ms = [](double seconds) { return fixed(1e3 * seconds, 1) + " ms"; };
  if (s.evaluations() == 0 && s.random_tries() == 0) {  // no optimizer ran (spreading)
    out << "  timings: total " << ms(report.seconds()) << '\n';
    return;
  }
  out << "  evaluations: " << s.evaluations() << " (" << s.valid_evaluations() << " valid, " << s.poisoned()
      << " poisoned); start source: " << (s.start_source().empty() ? "none" : s.start_source()) << " ("
      << s.database_valid() << " of " << s.database_candidates() << " stored candidates valid, " << s.random_tries()
      << " random tries)\n";
  if (!s.optimizer_stop().empty()) out << "  optimizer stop: " << s.optimizer_stop() << '\n';
  if (!s.invalid_reasons().empty()) {
    std::map<std::string, std::int64_t> sorted(s.invalid_reasons().begin(), s.invalid_reasons().end());
    out << "  invalid evaluations:";
    bool first = true;
    for (const auto& [reason, count] : sorted) out << (first ? " " : ", ") << reason << " " << count, first = false;
    out << '\n';
  }
  out << "  timings: total " << ms(report.seconds()) << "; warm start " << ms(s.warm_start_seconds())
      << ", random start " << ms(s.random_start_seconds()) << ", optimizer " << ms(s.optimizer_seconds())
      << ", polish " << ms(s.polish_seconds()) << ", validation " << ms(report.validation_seconds()) << '\n';
}

/// Prints the response (JSON or readable) and returns the exit code of its status.
}  // namespace

std::string toJson(const google::protobuf::Message& message) {
  std::string json;
  google::protobuf::util::JsonPrintOptions print;
  print.preserve_proto_field_names = true;
  print.always_print_primitive_fields = true;
  if (const auto status = google::protobuf::util::MessageToJsonString(message, &json, print); !status.ok())
    throw Error("encoding the response as JSON: " + std::string(status.message()));
  return json;
}

namespace {

template <class Response, class Details>
int finish(const ClientOptions& options, const std::string& kind, const std::string& where, const Response& response,
           Details&& details) {
  if (options.json) {
    std::cout << toJson(response) << '\n';
  } else {
    printReport(std::cout, kind, where, response.report());
    if (response.report().status() == v1::SUCCESS) details(std::cout);  // a failed plan's poses are empty
    printStatistics(std::cout, response.report());
  }
  return response.report().status() == v1::SUCCESS ? 0 : kExitFailure;
}

void printHeld(std::ostream& out, const ClientOptions& options, const v1::PlanGraspResponse& grasp) {
  if (options.source_in_tool) out << "  held: at --source-in-tool\n";
  else
    out << "  held: where a grasp plan (score " << fixed(grasp.score()) << ") holds it; source in tool "
        << pose(grasp.source_in_tool()) << '\n';
}

}  // namespace

CLI::App* addPlanCommand(CLI::App& app, PlanSettings& settings) {
  CLI::App* plan = app.add_subcommand("plan", "plan against a running server (or in this process without --server)");
  plan->require_subcommand(0, 1);  // none: main names the planners
  struct Kind {
    const char* name;
    const char* description;
    ClientOptionSet options;
  };
  const Kind kinds[] = {
      {"grasp", "a grasp of the scene's source container", {}},
      {"pour", "where to pour from the held source into the receiver", {.held = true}},
      {"path", "an arm path to a target pose (Hermite, then OMPL)", {.held = true, .path = true}},
      {"regrasp", "putting the held source down and grasping it again", {.held = true}},
      {"spreading", "a spreading pattern over the receiver's mouth or a polygon", {.polygon = true, .scene_required = false}},
  };
  for (const Kind& kind : kinds) {
    CLI::App* command = plan->add_subcommand(kind.name, std::string("plan ") + kind.description);
    if (std::string(kind.name) == "grasp")
      command->add_option("--family", settings.grasp_family,
                          "plan only this grasp family: body, handle or rim (default: every family the source offers)")
          ->type_name("NAME");
    addClientOptions(*command, settings.options, kind.options);
    command->footer("Exit status: 0 a plan, 1 planning failed or the call failed, 2 usage, 3 a bad model file.");
    command->parse_complete_callback([&settings, name = std::string(kind.name)] { settings.kind = name; });
  }
  return plan;
}

int runPlan(const PlanSettings& settings) {
  const std::string& kind = settings.kind;
  const ClientOptions& options = settings.options;
  if (kind != "grasp" && kind != "pour" && kind != "path" && kind != "regrasp" && kind != "spreading")
    throw InvalidArgument("plan", "unknown planner '" + kind + "'; expects grasp, pour, path, regrasp or spreading");
  const bool path = kind == "path";
  if (options.scene.empty() && !(kind == "spreading" && options.polygon))
    throw InvalidArgument("--scene", "is required (a scene file or a shipped scene's name)");

  const std::unique_ptr<ServiceClient> client = connectClient(options);
  const std::string where = client->where();

  if (kind == "grasp") {
    v1::PlanGraspRequest request;
    *request.mutable_situation() = buildSituation(*client, options, false);
    *request.mutable_options() = buildPlanOptions(options);
    request.set_family(settings.grasp_family);
    v1::PlanGraspResponse r;
    check("PlanGrasp", client->planGrasp(request, &r));
    return finish(options, kind, where, r, [&](std::ostream& out) {
      out << "  family: " << r.family() << "\n  score: " << fixed(r.score()) << '\n';
      printParameters(out, kind, r.parameters());
      out << "  grasp pose: " << pose(r.grasp_pose()) << "\n  pre-grasp pose: " << pose(r.pregrasp_pose())
          << "\n  grasp joints: " << list(r.grasp_joints()) << "\n  pre-grasp joints: " << list(r.pregrasp_joints())
          << "\n  openings: approach " << fixed(r.approach_opening()) << " m, close " << fixed(r.close_opening())
          << " m\n  approach: " << trajectory(r.approach()) << '\n';
    });
  }
  if (kind == "pour") {
    v1::PlanGraspResponse grasp;
    v1::PlanPourLocationRequest request;
    *request.mutable_situation() = buildSituation(*client, options, true, &grasp);
    *request.mutable_options() = buildPlanOptions(options);
    v1::PlanPourLocationResponse r;
    check("PlanPourLocation", client->planPourLocation(request, &r));
    return finish(options, kind, where, r, [&](std::ostream& out) {
      printHeld(out, options, grasp);
      out << "  score: " << fixed(r.score()) << '\n';
      printParameters(out, kind, r.parameters());
      out << "  pour pose: " << pose(r.pour_pose()) << "\n  pre-pour pose: " << pose(r.prepour_pose())
          << "\n  source at pouring: " << pose(r.source_pose()) << "\n  pour frame: " << pose(r.pour_frame())
          << "\n  pour joints: " << list(r.pour_joints()) << "\n  pre-pour joints: " << list(r.prepour_joints())
          << "\n  lowering: " << trajectory(r.lowering()) << '\n';
    });
  }
  if (kind == "regrasp") {
    v1::PlanGraspResponse grasp;
    v1::PlanRegraspRequest request;
    *request.mutable_situation() = buildSituation(*client, options, true, &grasp);
    *request.mutable_options() = buildPlanOptions(options);
    v1::PlanRegraspResponse r;
    check("PlanRegrasp", client->planRegrasp(request, &r));
    return finish(options, kind, where, r, [&](std::ostream& out) {
      printHeld(out, options, grasp);
      out << "  score: " << fixed(r.score()) << '\n';
      printParameters(out, kind, r.parameters());
      out << "  put angle: " << fixed(r.put_angle()) << " rad\n  put source pose: " << pose(r.put_source_pose())
          << "\n  put pose: " << pose(r.put_pose()) << "\n  above pose: " << pose(r.above_pose())
          << "\n  withdraw pose: " << pose(r.withdraw_pose()) << "\n  re-grasp pose: " << pose(r.regrasp_pose())
          << "\n  re-grasp joints: " << list(r.regrasp_joints()) << '\n';
    });
  }
  if (path) {
    const v1::Situation situation = buildSituation(*client, options, options.source_in_tool.has_value());
    const v1::PlanPathRequest request = buildPathRequest(*client, options, situation);
    v1::PlanPathResponse r;
    check("PlanPath", client->planPath(request, &r));
    return finish(options, kind, where, r, [&](std::ostream& out) {
      out << "  method: " << v1::PathMethod_Name(r.method()) << "\n  target: " << pose(request.target())
          << "\n  score: " << fixed(r.score()) << '\n';
      if (r.method() == v1::PATH_METHOD_HERMITE) printParameters(out, kind, r.parameters());
      out << "  trajectory: " << trajectory(r.trajectory()) << '\n';
      if (!r.trajectory().points().empty())
        out << "  end joints: " << list(r.trajectory().points(r.trajectory().points_size() - 1).positions()) << '\n';
    });
  }
  // spreading
  v1::PlanSpreadingRequest request;
  if (options.polygon) {
    for (std::size_t k = 0; k + 1 < options.polygon->size(); k += 2) {
      v1::Vector2* p = request.add_polygon();
      p->set_x((*options.polygon)[k]);
      p->set_y((*options.polygon)[k + 1]);
    }
  } else {
    *request.mutable_situation() = buildSituation(*client, options, false);
  }
  *request.mutable_options() = buildPlanOptions(options);
  v1::PlanSpreadingResponse r;
  check("PlanSpreading", client->planSpreading(request, &r));
  return finish(options, kind, where, r, [&](std::ostream& out) {
    out << "  over: " << (options.polygon ? "--polygon" : "the receiver's mouth") << "\n  centre: " << point(r.centre())
        << " m, direction " << point(r.direction()) << ", start " << point(r.start()) << " m\n  cycles: "
        << r.amplitudes_size() << ", pattern points: " << r.points_size() << ", world points: " << r.world_points_size()
        << "\n  covered fraction: " << fixed(r.covered_fraction(), 3) << '\n';
  });
}

}  // namespace decant::cli
